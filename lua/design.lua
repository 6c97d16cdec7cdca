-- camdyn.design: the cam designer's side (issue 23): valve timing as engines
-- quote it (cam:timing, camdyn.overlap, train:timing) and cams designed for
-- their speed (camdyn.cam.polydyne). Loaded by camdyn.lua.
local camdyn, internal = ...
local T = internal.types
local fmt = internal.fmt
local deg = math.pi / 180
local mm = 1e-3

local function fail(fname, f, ...) internal.raise(fname .. ": " .. string.format(f, ...)) end

local function check_opts(opts, fname, allowed)
  if opts == nil then return {} end
  if type(opts) ~= "table" then fail(fname, "takes an option table (got %s)", type(opts)) end
  for k in pairs(opts) do
    if not allowed[k] then
      local names = {}
      for n in pairs(allowed) do names[#names + 1] = n end
      table.sort(names)
      fail(fname, "unknown option '%s' (allowed: %s)", tostring(k), table.concat(names, ", "))
    end
  end
  return opts
end

local function wrap(a) return a % (2 * math.pi) end

---------------------------------------------------------------- timing
-- Engine people quote crank degrees (°CA): the crank turns twice per cam turn
-- in a four-stroke engine. With `tdc` (the cam angle at the cycle's top dead
-- centre) the crank angles are measured from it, in (-360°, 360°].
local Timing = {__name = "camdyn.Timing"}

local function add_crank(t, four_stroke, tdc)
  local k = four_stroke and 2 or 1
  t.crank_factor = k
  local function ca(a)
    local x = k * (a - (tdc or 0))
    if tdc then x = (x + 360 * deg) % (720 * deg) - 360 * deg end
    return tdc and x or x % (k * 2 * math.pi)
  end
  t.open_ca, t.close_ca, t.centre_ca = ca(t.open), ca(t.close), ca(t.centre)
  t.max_lift_at_ca = ca(t.max_lift_at)
  t.duration_ca = k * t.duration
  t.tdc = tdc
  return t
end

Timing.__tostring = function(t)
  local unit = t.at_valve and "valve" or "cam"
  local L = {string.format("timing at %s %s lift%s", fmt.num(t.check / mm, 3) .. " mm", unit,
    t.lash and t.lash > 0 and (" (lash " .. fmt.num(t.lash / mm, 3) .. " mm taken off)") or "")}
  local function row(k, cam, ca)
    L[#L + 1] = string.format("  %-12s %8.1f° cam  %8.1f° CA", k, cam / deg, ca / deg)
  end
  row("opens", t.open, t.open_ca)
  row("closes", t.close, t.close_ca)
  row("duration", t.duration, t.duration_ca)
  row("lobe centre", t.centre, t.centre_ca)
  L[#L + 1] = string.format("  %-12s %8s mm     at %.1f° cam", "max lift", fmt.num(t.max_lift / mm, 4),
    t.max_lift_at / deg)
  if t.tdc then L[#L + 1] = string.format("  (crank angles from TDC at %.1f° cam)", t.tdc / deg) end
  if t.crank_factor == 1 then L[#L + 1] = "  (two-stroke: crank angle = cam angle)" end
  return table.concat(L, "\n")
end

local timing_keys = {check = true, four_stroke = true, tdc = true}
local function timing_opts(opts, fname, extra)
  local allowed = {}
  for k in pairs(timing_keys) do allowed[k] = true end
  for k in pairs(extra or {}) do allowed[k] = true end
  opts = check_opts(opts, fname, allowed)
  local check = opts.check or 0
  if type(check) ~= "number" or check < 0 or check ~= check then
    fail(fname, "check must be a lift >= 0 m, e.g. 1*mm (got %s)", tostring(opts.check))
  end
  if opts.four_stroke ~= nil and type(opts.four_stroke) ~= "boolean" then
    fail(fname, "four_stroke must be true or false (got %s)", tostring(opts.four_stroke))
  end
  if opts.tdc ~= nil and (type(opts.tdc) ~= "number" or opts.tdc ~= opts.tdc) then
    fail(fname, "tdc must be the cam angle at top dead centre, rad (got %s)", tostring(opts.tdc))
  end
  return check, opts.four_stroke ~= false, opts.tdc
end

local cam_methods = T.Cam.__index
local c_timing = cam_methods.timing
-- cam:timing{check = 1*mm, four_stroke = true, tdc = phi}
function cam_methods.timing(cam, opts)
  local check, four, tdc = timing_opts(opts, "cam:timing")
  local ok, t = pcall(c_timing, cam, {check = check})
  if not ok then internal.raise(t) end
  return setmetatable(add_crank(t, four, tdc), Timing)
end

-- The same at the valve: valve lift = r y - lash, so the cam's lift crosses
-- (check + lash) / r. A rigid train takes the lash as an option; a compliant
-- train has its own.
local function valve_timing(cam, ratio, lash, opts, fname)
  local check, four, tdc = timing_opts(opts, fname, {lash = true})
  local ok, t = pcall(c_timing, cam, {check = (check + lash) / ratio})
  if not ok then internal.raise((t:gsub("^cam:timing", fname))) end
  t.check, t.lash, t.at_valve, t.ratio = check, lash, true, ratio
  t.max_lift = ratio * t.max_lift - lash
  return setmetatable(add_crank(t, four, tdc), Timing)
end

local function lash_opt(opts, fname, default)
  local lash = type(opts) == "table" and opts.lash or default or 0
  if type(lash) ~= "number" or not (lash >= 0) then fail(fname, "lash must be >= 0 m, at the valve (got %s)", tostring(lash)) end
  return lash
end

T.Train.__index.timing = function(tr, opts)
  local t = tr:terms()
  return valve_timing(tr:cam(), t.ratio, lash_opt(opts, "train:timing", tr:params().lash), opts, "train:timing")
end
T.Compliant.__index.timing = function(ct, opts)
  if type(opts) == "table" and opts.lash ~= nil then fail("ct:timing", "a compliant train has its own lash (link.lash)") end
  local t = ct:terms()
  return valve_timing(ct:train():cam(), t.ratio, t.lash, opts, "ct:timing")
end

-- camdyn.overlap(intake, exhaust, {check = c}): two cams (or trains) on one
-- crank; the overlap (°CA while both are open above the check lift) and the
-- lobe separation angle (cam degrees between the lobes' centres).
local Overlap = {__name = "camdyn.Overlap"}
Overlap.__tostring = function(o)
  return string.format("overlap %.1f° CA at %s mm (intake opens %.1f° CA, exhaust closes %.1f° CA)\n" ..
    "lobe separation %.1f° cam (intake centre %.1f°, exhaust centre %.1f° cam)",
    o.overlap / deg, fmt.num(o.check / mm, 3), o.intake.open_ca / deg, o.exhaust.close_ca / deg,
    o.separation / deg, o.intake.centre / deg, o.exhaust.centre / deg)
end

-- the length of the intersection of two arcs [a1, a1 + d1], [a2, a2 + d2]
local function arc_overlap(a1, d1, a2, d2)
  local s = 0
  for k = -1, 1 do
    local lo = math.max(a1, a2 + 2 * math.pi * k)
    local hi = math.min(a1 + d1, a2 + d2 + 2 * math.pi * k)
    if hi > lo then s = s + (hi - lo) end
  end
  return s
end

function camdyn.overlap(intake, exhaust, opts)
  local fname = "camdyn.overlap"
  local function timing_of(x, what)
    local mt = getmetatable(x)
    if mt == T.Cam then return x:timing(opts) end
    if mt == T.Train or mt == T.Compliant then return x:timing(opts) end
    fail(fname, "%s must be a cam, a valvetrain or a compliant valvetrain (got %s)", what, type(x))
  end
  local i, e = timing_of(intake, "intake"), timing_of(exhaust, "exhaust")
  local ov = arc_overlap(i.open, i.duration, e.open, e.duration)
  return setmetatable({overlap = i.crank_factor * ov, overlap_cam = ov,
    separation = wrap(i.centre - e.centre), check = i.check, intake = i, exhaust = e}, Overlap)
end

---------------------------------------------------------------- crank-angle columns
-- h:csv(path, {"crank", "valve.z", ...}): "crank" is the crank angle of a
-- four-stroke engine in degrees (°CA, twice the cam's); other names as the
-- history writes them. Without "crank", the history's own writer.
local hist_methods = T.History.methods
local c_csv = hist_methods.csv
function hist_methods.csv(h, path, names, ...)
  local wants = false
  if type(names) == "table" then for _, n in ipairs(names) do if n == "crank" then wants = true end end end
  if not wants then return c_csv(h, path, names, ...) end   -- (its options and checks: lua/series.lua)
  local cols, order, units = {t = h:get("t")}, {"t"}, {t = "s"}
  for _, n in ipairs(names) do
    if n == "crank" then
      local phi = h:get("phi")
      for i, v in ipairs(phi) do phi[i] = 2 * v / deg end
      cols.crank, units.crank = phi, "deg CA"
    elseif n ~= "t" then
      local ok, v = pcall(h.get, h, n)
      if not ok then internal.raise((tostring(v):gsub("^h:get", "h:csv"))) end
      cols[n], units[n] = v, h:unit(n)
    end
    if n ~= "t" then order[#order + 1] = n end
  end
  return camdyn.series{columns = cols, order = order, units = units}:csv(path, names, ...)
end

---------------------------------------------------------------- gas force
-- camdyn.gas_force{crank = {...}, pressure = {...}, area = A, back = p0,
-- tdc = phi, four_stroke = true} or {file = "p.csv", angle = "deg", pressure =
-- "bar", area = A, ...} or {crank_force = function(theta)}: the force the
-- cylinder's gas puts on a valve as a function of the cam angle, for a
-- train's gas_force. The gas pushes a poppet valve onto its seat with
-- (p_cylinder - p_port) A; the crank angle theta = k (phi - tdc), k = 2 in a
-- four-stroke engine, theta = 0 at the top dead centre the table starts from.
local pressure_units = {Pa = 1, kPa = 1e3, MPa = 1e6, bar = 1e5, psi = 6894.757293168}

local function interp(xs, ys, period)
  local n = #xs
  return function(x)
    x = xs[1] + (x - xs[1]) % period
    -- binary search for the interval, wrapping past the last point to the first + period
    local lo, hi = 1, n
    if x >= xs[n] then
      local x0, x1 = xs[n], xs[1] + period
      return ys[n] + (ys[1] - ys[n]) * (x - x0) / (x1 - x0)
    end
    while hi - lo > 1 do
      local mid = (lo + hi) // 2
      if xs[mid] <= x then lo = mid else hi = mid end
    end
    return ys[lo] + (ys[hi] - ys[lo]) * (x - xs[lo]) / (xs[hi] - xs[lo])
  end
end

function camdyn.gas_force(def)
  local fname = "camdyn.gas_force"
  def = check_opts(def, fname, {crank = true, pressure = true, area = true, back = true, tdc = true,
    four_stroke = true, file = true, angle = true, columns = true, crank_force = true})
  local k = def.four_stroke == false and 1 or 2
  if def.four_stroke ~= nil and type(def.four_stroke) ~= "boolean" then fail(fname, "four_stroke must be true or false") end
  local tdc = def.tdc or 0
  if type(tdc) ~= "number" or tdc ~= tdc then fail(fname, "tdc must be the cam angle at the table's top dead centre, rad") end
  local period = k * 2 * math.pi   -- one cycle of the crank
  if def.crank_force ~= nil then
    if type(def.crank_force) ~= "function" then fail(fname, "crank_force must be a function of the crank angle (rad) giving N") end
    for key in pairs(def) do
      if key ~= "crank_force" and key ~= "tdc" and key ~= "four_stroke" then
        fail(fname, "crank_force takes tdc and four_stroke only (got %s)", key)
      end
    end
    local f = def.crank_force
    return function(phi) return f((k * (phi - tdc)) % period) end
  end
  local area = def.area
  if type(area) ~= "number" or not (area > 0) or area == math.huge then
    fail(fname, "area must be the valve head's area exposed to the gas, m² > 0, e.g. math.pi * (15*mm)^2 (got %s)",
      tostring(def.area))
  end
  local back = def.back or 0
  if type(back) ~= "number" or back ~= back then fail(fname, "back must be the port's pressure behind the valve, Pa (got %s)", tostring(def.back)) end
  local xs, ps = {}, {}
  if def.file ~= nil then
    if def.crank ~= nil then fail(fname, "give file = ... or crank = {...}, not both") end
    local au = def.angle == "deg" and math.pi / 180 or def.angle == "rad" and 1 or nil
    if not au then fail(fname, "with file = ..., give angle = \"deg\" or \"rad\": the unit of its crank angles") end
    local pu = type(def.pressure) == "string" and pressure_units[def.pressure] or nil
    if not pu then fail(fname, "with file = ..., give pressure = \"bar\", \"Pa\", \"kPa\", \"MPa\" or \"psi\": the unit of its pressures") end
    local cols = def.columns or {}
    if type(cols) ~= "table" then fail(fname, "columns must be {angle, pressure}: numbers or header names") end
    local a, v = internal.read_table(fname, def.file, period / au, cols[1], cols[2])
    for i = 1, #a do xs[i], ps[i] = a[i] * au, v[i] * pu end
  else
    if type(def.crank) ~= "table" or type(def.pressure) ~= "table" or #def.crank ~= #def.pressure or #def.crank < 2 then
      fail(fname, "give crank = {angles, rad} and pressure = {Pa} of one length (at least 2), or file = ..., or crank_force")
    end
    for i = 1, #def.crank do
      local x, p = def.crank[i], def.pressure[i]
      if type(x) ~= "number" or type(p) ~= "number" or x ~= x or p ~= p then
        fail(fname, "crank[%d] and pressure[%d] must be numbers", i, i)
      end
      if i > 1 and not (x > xs[i - 1]) then fail(fname, "crank[%d] = %g does not come after %g: angles must increase", i, x, xs[i - 1]) end
      xs[i], ps[i] = x, p
    end
    if xs[#xs] - xs[1] >= period then
      fail(fname, "the crank angles span %.1f°, more than a cycle (%.0f°)", (xs[#xs] - xs[1]) / deg, period / deg)
    end
  end
  local p = interp(xs, ps, period)
  return function(phi) return (p(k * (phi - tdc)) - back) * area end
end

-- What a story says when the gas force is what takes the tappet off the cam:
-- it pulls the valve open (F < 0) and at the angle and speed where the tappet
-- left, the rigid train's contact force with the gas force is not positive
-- (~0: the loss's root), and without it it would be. nil otherwise.
function internal.gas_lift_note(train, phi, omega, alpha)
  local F = train:gas_force(phi)
  if F == 0 then return nil end
  local with = train:state(phi, omega, alpha or 0)["contact.force"]
  local ok, bare = pcall(function() return train:with{gas_force = 0} end)
  if not ok then return nil end
  local without = bare:state(phi, omega, alpha or 0)["contact.force"]
  -- at the angle of the loss the contact force with the gas force is ~0 (the event's root)
  if F < 0 and with <= 1e-6 * math.abs(without) and without > 0 then
    return string.format("the gas force is what lifts the tappet off the cam, %s N on the valve, without which " ..
      "the contact force there would be %s N", fmt.num(F, 4), fmt.num(without, 4))
  end
  return nil
end

---------------------------------------------------------------- polydyne
-- camdyn.cam.polydyne{train = ct, speed = w, valve = {...}, take_up = 30*deg}
--
-- With the cam contact rigid (x1 = y) the valve obeys
--   m2 z'' w^2 = k (r y - z - lash) - c (z + b) + G5
-- so asking z = z_w(phi) gives the lift the cam must have while the valve is
-- open (DESIGN.md, "Designing against float"; docs/theory.md):
--   y = [z_w (1 + c/k) + m2 w^2 z_w'' / k + lash + (c b - G5) / k] / r.
-- For a polynomial valve segment z_w = z0 + H s(u) over beta this is again a
-- polynomial segment: lift H (1 + c/k) / r and law p = s + kappa s'', kappa =
-- m2 w^2 / (k beta^2 (1 + c/k)), of the law's degree: Norton's polynomial
-- with conditions p^(j) = s^(j) + kappa s^(j+2) at both ends, j < 4 for a
-- law of degree 7 ({0, 0, kappa s4(0), kappa s5(0)} and {1, 0, kappa s4(1),
-- kappa s5(1)} when s', s'', s''' vanish at the ends), j < 5 for degree 9.
-- So the cam is an exact segment program. Its acceleration at the ends is
-- kappa s4: it jumps where the valve lifts off and seats unless s4 vanishes
-- there too (poly456789, not poly4567). Before the
-- valve lifts the cam takes up the lash and the link's deflection under the
-- preload, y0 = (lash + (c b - G5) / k) / r, on a poly4567 rise over
-- `take_up` at the end of the dwell before the event, and gives it back after
-- the valve seats.

-- The k-th derivative of sum c[i+1] u^i at u.
local function poly_deriv(coef, k, u)
  local s = 0
  for i = k, #coef - 1 do
    local f = 1
    for j = 0, k - 1 do f = f * (i - j) end
    s = s + coef[i + 1] * f * u ^ (i - k)
  end
  return s
end

-- s', s'', s''' zero at both ends, and a polynomial (its higher derivatives)
local function law_is_smooth(law)
  for _, u in ipairs{0, 1} do
    local _, v, a, j = law:eval(u)
    if math.abs(v) > 1e-9 or math.abs(a) > 1e-9 or math.abs(j) > 1e-6 then return false end
  end
  return law:coefficients() ~= nil
end

-- and s'''' zero at both ends too: the cam's acceleration does not jump
-- where the valve lifts off and seats
local function law_is_smoother(law)
  if not law_is_smooth(law) then return false end
  local cf = law:coefficients()
  return math.abs(poly_deriv(cf, 4, 0)) <= 1e-6 and math.abs(poly_deriv(cf, 4, 1)) <= 1e-6
end

-- the named laws that are smooth enough, the smoother first, each with what it gives
local function smooth_laws()
  local best, ok = {}, {}
  for _, n in ipairs(camdyn.laws()) do
    local L = camdyn.law(n)
    if law_is_smoother(L) then
      best[#best + 1] = n .. " (the cam's acceleration continuous where the valve lifts off and seats)"
    elseif law_is_smooth(L) then
      local q = poly_deriv(L:coefficients(), 4, 0)
      ok[#ok + 1] = string.format("%s (s'''' = %g at its ends: the cam's acceleration jumps there)", n, q)
    end
  end
  table.move(ok, 1, #ok, #best + 1, best)
  return best
end

local function segment_list(valve, fname)
  if getmetatable(valve) == T.Cam then
    if valve:info().kind ~= "segments" then
      fail(fname, "valve must be a segment program of polynomial laws (the cam's lift holds the valve's " ..
        "acceleration, so a spline's jerk, which jumps at every knot, would make the cam's velocity jump)")
    end
    local list = {}
    for i, s in ipairs(valve:params()) do list[i] = s end
    return list
  end
  if type(valve) ~= "table" or #valve == 0 then
    fail(fname, "valve must be the valve's wanted lift as a program, e.g. {{\"dwell\", 60*deg}, {\"rise\", " ..
      "120*deg, lift = 15*mm, law = \"poly4567\"}, ...} (got %s)", type(valve))
  end
  return valve
end

function camdyn.cam.polydyne(def)
  local fname = "camdyn.cam.polydyne"
  def = check_opts(def, fname, {train = true, speed = true, valve = true, take_up = true})
  local ct = def.train
  if getmetatable(ct) == T.Train then ct = ct:compliant{} end
  if getmetatable(ct) ~= T.Compliant then
    fail(fname, "train must be a compliant valvetrain (train:compliant{link = {stiffness = k}}) or a valvetrain " ..
      "(with the compliant model's default link) (got %s)", type(def.train))
  end
  local w = def.speed
  if type(w) ~= "number" or not (w > 0) or w == math.huge then
    fail(fname, "speed must be the design speed > 0 rad/s, e.g. 3000*rpm (got %s)", tostring(w))
  end
  local tu = def.take_up or 30 * deg
  if type(tu) ~= "number" or not (tu > 0 and tu < math.pi) then
    fail(fname, "take_up must be an angle in (0, 180°): where the cam takes up the lash and the link's " ..
      "deflection under the preload before the valve lifts (got %s)", tostring(def.take_up))
  end
  local tr = ct:train()
  local ci = tr:cam():info()
  if ci.follower.kind == "oscillating" then fail(fname, "a polydyne needs a translating follower") end
  local terms, tt, p = ct:terms(), tr:terms(), tr:params()
  local r, k, lash, m2 = terms.ratio, terms.link.stiffness, terms.lash, terms.m2
  local c, b = p.spring.stiffness, p.spring.preload or 0
  if (terms.spring.elements or 0) > 0 then
    fail(fname, "the train's spring has %d masses: a polydyne is designed on a massless spring (give " ..
      "valve_mass its third of the spring's mass)", terms.spring.elements)
  end
  for i = 0, 35 do
    if tr:gas_force(i * 10 * deg) ~= 0 then
      fail(fname, "the train has a gas force: this polydyne is designed against the spring, the preload and the " ..
        "valve's inertia only; design on the train without gas_force")
    end
  end
  local list = segment_list(def.valve, fname)
  local n = #list
  local function kind(i) return type(list[i]) == "table" and list[i][1] or nil end
  local function angle(i) return type(list[i]) == "table" and type(list[i][2]) == "number" and list[i][2] or 0 end
  if kind(1) ~= "dwell" or kind(n) ~= "dwell" or angle(1) < tu or angle(n) < tu then
    fail(fname, "valve must start and end with a dwell on its seat of at least take_up (%.1f°): the cam takes " ..
      "up the lash and the link's deflection there (got %s %.1f° first and %s %.1f° last)", tu / deg,
      tostring(kind(1)), angle(1) / deg, tostring(kind(n)), angle(n) / deg)
  end
  local gain = 1 + c / k
  local y0 = (lash + (c * b - tt.G5) / k) / r
  if y0 < 0 then fail(fname, "the valve's weight exceeds the spring's preload: it would hang open") end
  -- the cam for a speed wd (0: the slow cam, the valve's lift through the link's static gain)
  local function program(wd)
    local prog = {base_radius = ci.base_radius}
    prog[#prog + 1] = {"dwell", angle(1) - tu}
    prog[#prog + 1] = {"rise", tu, lift = y0, law = "poly4567"}
    local z = 0
    for i = 2, n - 1 do
      local s = list[i]
      if type(s) ~= "table" then fail(fname, "valve segment %d must be a table like {\"rise\", beta, lift = h}", i) end
      local kd, beta = s[1], s[2]
      if type(beta) ~= "number" or not (beta > 0) then fail(fname, "valve segment %d: angle must be > 0 rad", i) end
      if kd == "dwell" then
        prog[#prog + 1] = {"dwell", beta}
      elseif kd == "rise" or kd == "return" then
        local law = s.law or "cycloidal"
        local ok, L = pcall(function() return type(law) == "string" and camdyn.law(law) or law end)
        if not ok or getmetatable(L) ~= T.Law then
          fail(fname, "valve segment %d: law must be a law name or a camdyn.law (%s)", i, tostring(L))
        end
        if not law_is_smooth(L) then
          local _, _, a0, j0 = L:eval(0)
          fail(fname, "valve segment %d (%s, law '%s') is not smooth enough: the cam's acceleration holds the " ..
            "valve's fourth derivative, so the valve law must be a polynomial with velocity, acceleration and jerk " ..
            "zero at both ends (this one starts with acceleration %g and jerk %g, normalized); use %s; or a " ..
            "polynomial of your own such as camdyn.law(\"poly\", {0, 0, 0, 0, 0}, {1, 0, 0, 0, 0})",
            i, kd, L:name(), a0, j0, table.concat(smooth_laws(), ", or "))
        end
        local H = s.lift
        if kd == "return" and H == nil then H = z end
        if type(H) ~= "number" or not (H > 0) then fail(fname, "valve segment %d: lift must be > 0 m", i) end
        if kd == "return" and H > z * (1 + 1e-9) then
          fail(fname, "valve segment %d: the return's lift %.4g mm is more than the %.4g mm the valve has", i, H / mm, z / mm)
        end
        local kappa = m2 * wd * wd / (k * beta * beta * gain)
        local cf = L:coefficients()
        -- p = s + kappa s'' of the law's degree (7 or 9): p^(j) at both ends, j < 4 or 5;
        -- p(0) = 0, p(1) = 1 and p'(0) = p'(1) = 0 exactly (s' and s''' vanish there)
        local m = #cf > 8 and 5 or 4
        local a0, a1 = {0, 0}, {1, 0}
        for j = 2, m - 1 do
          a0[j + 1] = poly_deriv(cf, j, 0) + kappa * poly_deriv(cf, j + 2, 0)
          a1[j + 1] = poly_deriv(cf, j, 1) + kappa * poly_deriv(cf, j + 2, 1)
        end
        local okp, PL = pcall(camdyn.law, "poly", a0, a1)
        if not okp then fail(fname, "valve segment %d: %s", i, tostring(PL)) end
        prog[#prog + 1] = {kd, beta, lift = H * gain / r, law = PL}
        z = z + (kd == "rise" and H or -H)
      else
        fail(fname, "valve segment %d: kind must be \"rise\", \"dwell\" or \"return\" (got %s)", i, tostring(kd))
      end
    end
    if math.abs(z) > 1e-9 * mm then
      fail(fname, "the valve program leaves the valve %.4g mm open before its last dwell: it must seat", z / mm)
    end
    prog[#prog + 1] = {"return", tu, lift = y0, law = "poly4567"}
    prog[#prog + 1] = {"dwell", angle(n) - tu}
    if prog[1][2] <= 1e-12 then table.remove(prog, 1) end
    if prog[#prog][2] <= 1e-12 then table.remove(prog, #prog) end
    return prog
  end
  local prog = program(w)
  local follower = ci.follower
  prog.follower = follower.kind == "flat" and "flat" or
    {kind = follower.kind, radius = follower.radius, offset = follower.offset}
  local okc, cam = pcall(camdyn.cam.segments, prog)
  if not okc then
    local why = tostring(cam):gsub("^camdyn%.cam%.segments: ", "")
    if why:find("below the base circle", 1, true) then
      fail(fname, "at %.0f rpm the required cam is not a cam: %s (the valve's deceleration needs more than the " ..
        "spring and the preload give); design for a lower speed or a stiffer spring", w / (math.pi / 30), why)
    end
    fail(fname, "%s", why)
  end
  local chk = cam:check()
  if chk.undercut then
    local sp = chk.undercut_intervals[1]
    -- a lower speed helps only if the slow cam (the valve's lift alone) can be followed
    local slow_prog = program(0)
    slow_prog.follower = prog.follower
    local oks, slow = pcall(camdyn.cam.segments, slow_prog)
    local remedy = "design for a lower speed, a larger base circle or a longer valve event"
    if oks and slow:check().undercut then
      remedy = "a lower speed will not help: the cam the valve's lift needs at low speed, z (1 + c/k) / r, is " ..
        "undercut too (the lift is too steep for this base circle); a larger base circle, a longer valve event or " ..
        "a smaller lift"
    end
    fail(fname, "at %.0f rpm the required cam is not a cam: it is undercut from %.1f° to %.1f° (its radius of " ..
      "curvature falls below %s there); %s", w / (math.pi / 30), sp.from / deg, (sp.to % (2 * math.pi)) / deg,
      follower.kind == "flat" and "zero: Rb + y + y'' < 0" or "the roller's radius", remedy)
  end
  -- the wanted valve lift as a cam of its own, and the design
  local vdef = {base_radius = ci.base_radius}
  for i, s in ipairs(list) do vdef[i] = s end
  local vc = camdyn.cam.segments(vdef)
  local design = {speed = w, take_up = tu, valve = vc, link = k, lash = lash, ratio = r, take_up_lift = y0}
  design.train = tr:with{cam = cam}:compliant(ct:params())
  function design.deviation(h) return camdyn.deviation(h, vc) end
  -- a run's valve against the wanted lift, as a series (plots, csv)
  function design.series(h)
    local t, phis, zs = h:get("t"), h:get("phi"), h:get("valve.z")
    local want, dev = {}, {}
    for i = 1, #phis do
      want[i] = (vc:eval(phis[i]))
      dev[i] = zs[i] - want[i]
    end
    return camdyn.series{columns = {t = t, phi = phis, ["valve.z"] = zs, ["valve.wanted"] = want,
      ["valve.off"] = dev}, order = {"t", "phi", "valve.z", "valve.wanted", "valve.off"},
      units = {t = "s", phi = "rad", ["valve.z"] = "m", ["valve.wanted"] = "m", ["valve.off"] = "m"},
      title = string.format("the valve against the wanted lift (polydyne for %.0f rpm)", w / (math.pi / 30))}
  end
  return cam, design
end

-- the wanted motion's deviation for any run: camdyn.deviation(h, valve)
function camdyn.deviation(h, valve)
  if getmetatable(h) ~= T.History then fail("camdyn.deviation", "h must be a run's history (got %s)", type(h)) end
  if getmetatable(valve) ~= T.Cam then fail("camdyn.deviation", "valve must be a cam whose lift is the valve's wanted lift") end
  local phis, zs = h:get("phi"), h:get("valve.z")
  local worst, at = 0, 0
  for i = 1, #phis do
    local d = math.abs(zs[i] - (valve:eval(phis[i])))
    if d > worst then worst, at = d, phis[i] end
  end
  return worst, at
end

return true
