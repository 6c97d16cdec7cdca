-- bench_compliant.lua: camdyn's compliant valve train (ct:run) against a
-- hand-written C + GSL program of the same equations (bench/bench_compliant.c),
-- at equal accuracy. Run on demand: make bench
--   camdyn bench/bench_compliant.lua path/to/bench_compliant [repeats]
--
-- The run: the paper's train at 6000 rpm for 2 revolutions, output every
-- 0.5 deg; two masses on Hertzian contacts (exponent 1.5, about 1e8 N/m at
-- their working loads: the cam's ~500 N, the seat's preload), the rocker's
-- link, and a spring of 8 interior masses. Every contact is a dashpot clamped
-- never to pull (5 % of critical at 1e8 N/m), so a hand-written program needs
-- no impact speeds.
--
-- Accuracy: the largest error of tappet.y and valve.z over the samples against
-- the hand C's event mode at rtol = atol = 1e-12 (camdyn at 1e-12 agrees with it
-- to the digits printed: the same equations). Each side runs a ladder of
-- tolerances; at a given error each side's run is its cheapest (fewest
-- right-hand sides) at least that accurate. Times: best CPU time of repeated
-- runs (both sides measure process CPU time), camdyn's including the rest
-- state, the history and the call from Lua; the headline pair again in turns.
--
-- With BENCH_CALLGRIND=1 (and valgrind installed) the headline pair is
-- counted in instructions too (callgrind, each side's run alone: ct:run,
-- the hand C's run_once), which a busy machine cannot blur.
-- (camdyn bench/bench_compliant.lua --one TOL: one ct:run, for that count.)
local one = arg[1] == "--one" and tonumber(arg[2])
local exe = arg[1] or "build/bench_compliant"
local reps = tonumber(arg[2]) or 9
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
local tt = train:terms()
local m1, m2 = tt.B_tappet + tt.B_rocker, 0.1
-- k d^1.5 has the stiffness 1.5 k d^0.5 = 1.5 k^(2/3) F^(1/3) at the load F
local function hertz(klin, F) return (klin / (1.5 * F^(1/3)))^1.5 end
local ct = train:compliant{
  contact = {stiffness = hertz(1e8, 500), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m1)},
  seat = {stiffness = hertz(1e8, 240), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m2)},
  spring = {mass = 0.04, elements = 8}}
local W = 6000*rpm
local function run(tol) return ct:run{speed = W, revolutions = 2, rtol = tol, atol = tol} end
if one then
  run(one)
  return
end

-- the parameters, as camdyn holds them, for the hand C
local h0 = run(1e-9)
local k = ct:terms()
local P = {m1 = k.m1, m2 = k.m2, me = k.me, ratio = k.ratio, kseg = k.kseg, cseg = k.cseg, n = 8,
  kc = k.contact.stiffness, ec = k.contact.exponent, cc = k.contact.damping,
  kl = k.link.stiffness, el = k.link.exponent, cl = k.link.damping, lash = k.lash,
  kz = k.seat.stiffness, ez = k.seat.exponent, cz = k.seat.damping,
  g = 9.81, G3 = tt.G3, G5 = tt.G5, b = 8*mm, ecc = 5*mm, w = W, phi0 = 0,
  t_end = h0:info().t1, dt = h0:info().step}
local params, reffile = os.tmpname(), os.tmpname()
local f = assert(io.open(params, "w"))
for name, v in pairs(P) do f:write(string.format("%s %.17g\n", name, v)) end
f:close()

local function hand(mode, tol, nrep, ref, out)
  local cmd = string.format("%s %s %s %.17g %d %s %s", exe, params, mode, tol, nrep, ref or "-", out or "")
  local p = io.popen(cmd)
  local line = p:read("l")
  p:close()
  if not line then error("bench: cannot run " .. exe .. " (build it: make bench)") end
  local t, steps, rej, evals, events, err = line:match("(%S+) (%S+) (%S+) (%S+) (%S+) (%S+)")
  return {time = tonumber(t), steps = tonumber(steps), rejected = tonumber(rej), evals = tonumber(evals),
    events = tonumber(events), err = tonumber(err)}
end

-- the reference, and camdyn's samples against it
local R = hand("events", 1e-12, 1, nil, reffile)
local ref = {}
for line in io.lines(reffile) do
  local t, a, b = line:match("(%S+) (%S+) (%S+)")
  ref[#ref + 1] = {tonumber(t), tonumber(a), tonumber(b)}
end
local dt, t_end = P.dt, P.t_end
local function camdyn_error(h)
  local ts, ys, zs = h:get("t"), h:get("tappet.y"), h:get("valve.z")
  local err, seen = 0, 0
  for i = 1, #ts do
    local t = ts[i]
    local j = math.floor(t / dt + 0.5)
    -- grid samples only (events add their left and right limits)
    if j * dt == t or t == t_end then
      local r = ref[t == t_end and #ref or j + 1]
      err = math.max(err, math.abs(ys[i] - r[2]), math.abs(zs[i] - r[3]))
      seen = seen + 1
    end
  end
  assert(seen >= #ref, "bench: camdyn's history misses grid samples")
  return err
end
local function camdyn_side(tol)
  local best, h = math.huge
  for _ = 1, reps do
    local t0 = os.clock()
    h = run(tol)
    best = math.min(best, os.clock() - t0)
  end
  local i = h:info()
  return {time = best, steps = i.steps, rejected = i.rejected, evals = i.evaluations, events = #h:events(),
    err = camdyn_error(h)}
end

local tight = run(1e-12)
print(string.format("compliant valve train at %.0f rpm, 2 revolutions, %d samples; states: camdyn %d (positions, "
  .. "velocities, contact modes, energies), hand C %d", W / rpm, #ref, 2 * (2 + 8) + 3, 2 * (2 + 8)))
print(string.format("reference: hand C events at 1e-12 (%d steps, %d events); camdyn at 1e-12 is within %.2g m of it",
  R.steps, R.events, camdyn_error(tight)))
print(string.format("error = max |tappet.y - ref|, |valve.z - ref| over the samples, m; best CPU time of %d runs\n",
  reps))

local tols = {}
for e = 20, 44 do tols[#tols + 1] = 10^(-e / 4) end   -- 1e-5 .. 1e-11, four a decade
local sides = {camdyn = {}, driver = {}, events = {}}
print(string.format("%9s | %-32s | %-32s | %-32s", "rtol=atol", "camdyn ct:run", "hand C: driver per sample",
  "hand C: evolve + own events"))
print(string.format("%9s | %8s %6s %6s %9s | %8s %6s %6s %9s | %8s %6s %6s %9s", "", "ms", "steps", "evals", "error",
  "ms", "steps", "evals", "error", "ms", "steps", "evals", "error"))
for _, tol in ipairs(tols) do
  local c = camdyn_side(tol)
  local d = hand("driver", tol, reps, reffile)
  local e = hand("events", tol, reps, reffile)
  c.tol, d.tol, e.tol = tol, tol, tol
  table.insert(sides.camdyn, c)
  table.insert(sides.driver, d)
  table.insert(sides.events, e)
  local function cols(x) return string.format("%8.3f %6d %6d %9.2e", x.time * 1e3, x.steps, x.evals, x.err) end
  print(string.format("%9.2e | %s | %s | %s", tol, cols(c), cols(d), cols(e)))
end

-- each side's cheapest run at least as accurate as `err`: the fewest
-- right-hand sides (each side's cost grows with them, and they do not
-- depend on how busy the machine is)
local function cheapest(list, err)
  local best
  for _, x in ipairs(list) do
    if x.err <= err and (not best or x.evals < best.evals) then best = x end
  end
  return best
end

print(string.format("\n%10s | %-26s | %-26s | %-26s | %s", "error <=", "camdyn", "hand driver", "hand events",
  "camdyn / best hand C"))
local default_err = nil
for _, c in ipairs(sides.camdyn) do if math.abs(c.tol - 1e-9) < 1e-15 then default_err = c.err end end
local targets = {1e-7, 1e-8, 1e-9, 1e-10, 1e-11}
if default_err then table.insert(targets, 1, default_err) end
local duel
for i, err in ipairs(targets) do
  local c, d, e = cheapest(sides.camdyn, err), cheapest(sides.driver, err), cheapest(sides.events, err)
  local function col(x)
    return x and string.format("%7.3f ms %5d ev (%.1e)", x.time * 1e3, x.evals, x.tol) or string.format("%26s", "-")
  end
  local hb = (d and e) and (d.time <= e.time and d or e) or d or e
  local ratio = (c and hb) and c.time / hb.time
  print(string.format("%10.2e | %s | %s | %s | %s%s", err, col(c), col(d), col(e),
    ratio and string.format("%.2f", ratio) or "-", i == 1 and default_err and "   (camdyn's default tolerance)" or ""))
  if i == 1 and c and d and e then duel = {c = c, driver = d, events = e, err = err} end
end

-- the headline: at the accuracy camdyn's defaults give, its cheapest run and
-- each hand mode's, timed again in turns (camdyn, hand C, camdyn, ...) so
-- that a machine whose speed drifts slows both alike; the median of the
-- ratios, against the better hand mode
if duel then
  local function camdyn_time()
    local c = math.huge
    for _ = 1, 3 do
      local t0 = os.clock()
      run(duel.c.tol)
      c = math.min(c, os.clock() - t0)
    end
    return c
  end
  local med = {}
  for _, mode in ipairs{"driver", "events"} do
    local ratios = {}
    for _ = 1, 9 do
      local c = camdyn_time()
      ratios[#ratios + 1] = c / hand(mode, duel[mode].tol, 3, reffile).time
    end
    table.sort(ratios)
    med[mode] = ratios
  end
  local mode = med.driver[5] >= med.events[5] and "driver" or "events"
  local ratios, h = med[mode], duel[mode]
  print(string.format("\nat the accuracy of camdyn's defaults (error <= %.2g m): camdyn at tol %.2g (%d steps, %d "
    .. "evaluations) against the hand C's %s mode at tol %.2g (%d steps, %d evaluations), in turns:",
    duel.err, duel.c.tol, duel.c.steps, duel.c.evals, mode, h.tol, h.steps, h.evals))
  print(string.format("camdyn / best hand-written C = %.2f (median of 9; %.2f .. %.2f; against the other mode %.2f)"
    .. "   (goal <= 1.5)", ratios[5], ratios[1], ratios[9], med[mode == "driver" and "events" or "driver"][5]))
  if os.getenv("BENCH_CALLGRIND") == "1" then
    -- instructions of each side's run alone
    local function count(cmd, fn)
      local out = os.tmpname()
      local p = io.popen(string.format("valgrind --tool=callgrind --callgrind-out-file=%s --toggle-collect='%s' %s 2>&1",
        out, fn, cmd))
      local text = p:read("a")
      p:close()
      os.remove(out)
      local n = text:match("Collected : (%d+)")
      if not n then error("bench: callgrind failed: " .. text) end
      return tonumber(n)
    end
    local self = arg[-1] or "camdyn"
    local ic = count(string.format("%s %s --one %.17g", self, arg[0], duel.c.tol), "ct_run*")
    for _, m in ipairs{"driver", "events"} do
      local ih = count(string.format("%s %s %s %.17g 1", exe, params, m, duel[m].tol), "run_once*")
      print(string.format("instructions (callgrind): camdyn %.2fM, hand C %s %.2fM: %.2f", ic / 1e6, m, ih / 1e6,
        ic / ih))
    end
  end
end
-- The fair peer (issue 21, goal 2): the hand C's free mode takes rk8pd's own
-- steps to the end, holds each contact closed or open between its switches
-- as camdyn does, restarts at each switch and stops at no sample. Its
-- accuracy is its end state's; camdyn's too (its history's last point).
local function end_error(h)
  local s, r = h[#h], ref[#ref]
  return math.max(math.abs(s["tappet.y"] - r[2]), math.abs(s["valve.z"] - r[3]))
end
local fair = {camdyn = {}, free = {}}
print(string.format("\nthe fair peer: error = max |tappet.y - ref|, |valve.z - ref| at the end, m\n%9s | %-32s | %-32s",
  "rtol=atol", "camdyn ct:run (0.5 deg samples)", "hand C: free steps, held contacts"))
for _, tol in ipairs(tols) do
  local c = camdyn_side(tol)
  c.err, c.tol = end_error(run(tol)), tol
  local fr = hand("free", tol, reps, reffile)
  fr.tol = tol
  table.insert(fair.camdyn, c)
  table.insert(fair.free, fr)
  local function cols(x) return string.format("%8.3f %6d %6d %9.2e", x.time * 1e3, x.steps, x.evals, x.err) end
  print(string.format("%9.2e | %s | %s", tol, cols(c), cols(fr)))
end
print(string.format("\n%10s | %-26s | %-26s | %s", "error <=", "camdyn", "hand C free", "camdyn / hand C (evaluations, time)"))
for _, err in ipairs{1e-8, 1e-9, 1e-10, 1e-11} do
  local c, fr = cheapest(fair.camdyn, err), cheapest(fair.free, err)
  local function col(x)
    return x and string.format("%7.3f ms %5d ev (%.1e)", x.time * 1e3, x.evals, x.tol) or string.format("%26s", "-")
  end
  print(string.format("%10.2e | %s | %s | %s", err, col(c), col(fr),
    (c and fr) and string.format("%.2f, %.2f   (goal <= 1.0)", c.evals / fr.evals, c.time / fr.time) or "-"))
end
os.remove(params)
os.remove(reffile)
