-- bench_dynamic.lua: camdyn's dynamic run against a pure-Lua RK4 of the same
-- equation and hand-written C (GSL's rk8pd called directly, and a plain RK4
-- loop), at equal accuracy: a free run, then the time to reach 1e-6 rad on
-- the paper's motor-driven model. Run on demand: make bench
--   camdyn bench/bench_dynamic.lua path/to/bench_handc
local handc = arg[1] or "build/bench_handc"
local U = camdyn.units
local mm = U.mm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}

local W0, T = 300.0, 0.5              -- rad/s (2865 rpm), s: about 24 revolutions, free run
local DT = 0.5 * U.deg / W0           -- output every 0.5 degrees, as a history stores

local function best_of(n, f)
  local best, r = math.huge
  for _ = 1, n do
    local t0 = os.clock()
    r = f()
    best = math.min(best, os.clock() - t0)
  end
  return best, r
end

-- truth: camdyn at the tightest tolerance
local ref = train:run{torque = 0, omega0 = W0, t_end = T, step = DT, rtol = 1e-13, atol = 1e-13}:at(T)
local function err(phi, w) return math.max(math.abs(phi - ref.phi), math.abs(w - ref.omega) * 1e-3) end

local rows = {}
local function report(name, time, e, note)
  rows[#rows + 1] = {name, time, e, note or ""}
end

-- camdyn, default method and tolerance
local tc, hc = best_of(5, function() return train:run{torque = 0, omega0 = W0, t_end = T, step = DT} end)
local sc = hc:at(T)
local ecam = err(sc.phi, sc.omega)
report("camdyn rk8pd rtol 1e-9", tc, ecam, string.format("%d steps, %d samples", hc:info().steps, #hc))

local function run_c(mode, a)
  local p = io.popen(string.format("%s %s %.17g %.17g %.17g %.17g", handc, mode, a, T, W0, DT))
  local line = p:read("l")
  p:close()
  if not line then error("bench: cannot run " .. handc .. " (build it: make bench)") end
  local t, phi, w = line:match("(%S+) (%S+) (%S+)")
  return tonumber(t), err(tonumber(phi), tonumber(w))
end

-- hand C through GSL rk8pd at the same tolerance
local tg, eg = run_c("gsl", 1e-9)
report("hand C, GSL rk8pd 1e-9", tg, eg)

-- hand C RK4: halve the step until it is as accurate as camdyn
local h, t4, e4 = DT
repeat
  t4, e4 = run_c("rk4", h)
  h = h / 2
until e4 <= ecam or h < DT / 1024
report(string.format("hand C, RK4 h = %.3g s", 2 * h), t4, e4)

-- pure Lua RK4 of the same equation, at the step the C RK4 needed
local A, B, k = 1e-3, 0.08 + 4e-5 / 9e-4 + 0.1 * 2.25, 1.5
local G3, G5, c, b, e = 0.08 * 9.81, 0.1 * 9.81, 30e3, 8e-3, 5e-3
local sin, cos = math.sin, math.cos
local function f(phi, w)
  local s, co = sin(phi), cos(phi)
  local y, y1, y2 = e * (1 - co), e * s, e * co
  local Q = y1 * (-G3 + k * (G5 - c * (k * y + b)))
  return w, (Q - B * y1 * y2 * w * w) / (A + B * y1 * y1)
end
local hl = 2 * h
local function lua_rk4()
  local m = math.floor(T / DT * (1 + 1e-12))
  local n = (T - m * DT > 1e-9 * DT) and m + 1 or m
  local phi, w = 0.0, W0
  local sp, sw = {0.0}, {W0}
  for i = 1, n do
    local span = (i == n and T or i * DT) - (i - 1) * DT
    local sub = math.ceil(span / hl * (1 - 1e-12))
    local hh = span / sub
    for _ = 1, sub do
      local k1p, k1w = f(phi, w)
      local k2p, k2w = f(phi + 0.5 * hh * k1p, w + 0.5 * hh * k1w)
      local k3p, k3w = f(phi + 0.5 * hh * k2p, w + 0.5 * hh * k2w)
      local k4p, k4w = f(phi + hh * k3p, w + hh * k3w)
      phi = phi + hh / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
      w = w + hh / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
    end
    sp[i + 1], sw[i + 1] = phi, w
  end
  return {phi, w}
end
local tl, rl = best_of(3, lua_rk4)
report(string.format("pure Lua RK4 h = %.3g s", hl), tl, err(rl[1], rl[2]))

print(string.format("free run of the paper's train: %.2f s at %.0f rpm, output every 0.5 deg", T, W0 / U.rpm))
print(string.format("error = max(|phi - ref| rad, |omega - ref| / 1000 s); best of repeated runs\n"))
print(string.format("%-28s %10s %10s %10s  %s", "", "time ms", "error", "x camdyn", ""))
for _, r in ipairs(rows) do
  print(string.format("%-28s %10.3f %10.2e %10.2f  %s", r[1], r[2] * 1e3, r[3], r[2] / tc, r[4]))
end
local best_c = math.min(tg, t4)
print(string.format("\ncamdyn / best hand-written C = %.2f   (goal <= 1.5)", tc / best_c))
print(string.format("pure Lua / camdyn            = %.1f", tl / tc))

---------------------------------------------------------------- time to accuracy
-- The paper's driven model (the motor: stall 10 N m, no-load 3200 rpm, from
-- 3000 rpm) over 2 s with the default samples (every 0.5 degrees: 72,001),
-- history recording included on both sides. Each side's loosest tolerance
-- (rtol = atol) whose phi(2 s) is within 1e-6 rad of the reference, and its
-- time there (issue 10: camdyn at most 1.0x GSL's rk8pd from hand-written C,
-- which needs a driver call a sample to record them). For scale, hand C with
-- no samples at all: one driver call to 2 s.
local rpm = U.rpm
local STALL, NL, WD, TD = 10, 3200 * rpm, 3000 * rpm, 2.0
local DTD = 0.5 * U.deg / WD
local motor = {stall = STALL, no_load_speed = NL}
local function c_motor(mode, tol)
  local p = io.popen(string.format("%s %s %.17g %.17g %.17g %.17g %.17g %.17g", handc, mode, tol, TD, WD, DTD, STALL, NL))
  local line = p:read("l")
  p:close()
  local t, phi = (line or ""):match("^(%S+) (%S+) (%S+)$")
  return tonumber(t), tonumber(phi)
end
local function cd_motor(tol)
  local h = train:run{torque = motor, omega0 = WD, t_end = TD, rtol = tol, atol = tol}
  return h:at(TD).phi, h
end
-- the reference: both at 1e-14, which agree far below the 1e-6 asked for
local _, refd = c_motor("gsl", 1e-14)
local ref_cd = cd_motor(1e-14)
-- the tolerances tried, from tight to loose: 10^(-k/4), 1e-13 ... 1e-3
local tols = {}
for k = 52, 12, -1 do tols[#tols + 1] = 10 ^ (-k / 4) end
-- the loosest tolerance up to which every tighter one meets the goal
local function loosest(phi_of)
  local best
  for _, tol in ipairs(tols) do
    local ok, phi = pcall(phi_of, tol)
    if not ok or not phi or math.abs(phi - refd) > 1e-6 then break end
    best = tol
  end
  return best
end
local rows2 = {}
local function side(name, mode)
  local tol = loosest(function(t) local _, phi = c_motor(mode, t) return phi end)
  local time, phi = c_motor(mode, tol)
  rows2[#rows2 + 1] = {name, tol, math.abs(phi - refd), time, "-"}
  return time
end
local time_c = side("hand C, GSL rk8pd, a driver call a sample", "gsl")
local time_free = side("hand C, GSL rk8pd, no samples", "free")
local tol_cd = loosest(function(t) return (cd_motor(t)) end)
local time_cd, hd = best_of(5, function() return train:run{torque = motor, omega0 = WD, t_end = TD, rtol = tol_cd, atol = tol_cd} end)
table.insert(rows2, 1, {"camdyn rk8pd (the engine)", tol_cd, math.abs(hd:at(TD).phi - refd), time_cd, hd:info().steps})
print(string.format("\nthe paper's driven model: motor stall %g N m, no-load %.0f rpm, from %.0f rpm, %g s, %d samples",
  STALL, NL / rpm, WD / rpm, TD, #hd))
print(string.format("reference phi(%g s) = %.12f rad (hand C at 1e-14; camdyn at 1e-14 differs by %.1e)", TD, refd,
  math.abs(ref_cd - refd)))
print(string.format("each side at its loosest tolerance with |phi(2 s) - ref| <= 1e-6 rad; best of 5\n"))
print(string.format("%-44s %9s %9s %9s %6s", "", "tolerance", "error", "time ms", "steps"))
for _, r in ipairs(rows2) do
  print(string.format("%-44s %9.2e %9.2e %9.3f %6s", r[1], r[2], r[3], r[4] * 1e3, tostring(r[5])))
end
print(string.format("\ncamdyn / hand C (samples recorded) = %.2f   (goal <= 1.0)", time_cd / time_c))
print(string.format("camdyn / hand C without samples    = %.2f", time_cd / time_free))
