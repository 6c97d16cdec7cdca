-- camdyn.lua: the Lua side of camdyn, run once when the module opens. It adds
-- units, readable summaries, what-if copies, explain(), s-v-a-j series, plots
-- and drawings, studies and help() to the table the C bindings built.
local camdyn = ...
local T = camdyn._types

---------------------------------------------------------------- errors
-- An error that names the user's call: error(msg, level) with the level of
-- the first Lua frame outside camdyn's own lua/ files, so a message never
-- points at lua/sweep.lua:170 but at the line that called camdyn.
function camdyn._raise(msg)
  local level = 2
  while true do
    local info = debug.getinfo(level, "S")
    if not info then return error(msg, 0) end
    if info.what ~= "C" and not info.source:match("^@lua/") then return error(msg, level) end
    level = level + 1
  end
end

---------------------------------------------------------------- units
-- SI inside; multiply to convert in (8*mm), divide to convert out (w/rpm).
local units = {
  m = 1, cm = 1e-2, mm = 1e-3, um = 1e-6,
  rad = 1, deg = math.pi / 180, rev = 2 * math.pi,
  s = 1, ms = 1e-3, us = 1e-6,
  rpm = 2 * math.pi / 60, hz = 2 * math.pi,   -- angular speeds, rad/s
  kg = 1, gram = 1e-3, g = 1e-3,
  N = 1, kN = 1e3, Nm = 1, Nmm = 1e-3,
  N_per_mm = 1e3, kN_per_m = 1e3,
  g0 = 9.80665,                                -- standard gravity, m/s^2
}
camdyn.units = units

-- The units made global in the camdyn program (not by require "camdyn"):
-- one- and two-letter names such as m, s, g are left to the user.
camdyn._global_units = {"mm", "cm", "um", "deg", "rad", "rpm", "ms", "us", "kg", "gram", "N", "kN", "Nm", "Nmm"}

---------------------------------------------------------------- formatting
local fmt = {}
camdyn._fmt = fmt

function fmt.num(v, digits)
  digits = digits or 4
  if v ~= v then return "nan" end
  if v == math.huge then return "inf" elseif v == -math.huge then return "-inf" end
  if v == 0 then return "0" end
  local a = math.abs(v)
  if a >= 1e-3 and a < 1e6 then
    local d = math.max(0, digits - 1 - math.floor(math.log(a, 10)))
    local s = string.format("%." .. d .. "f", v)
    -- 9.99996 rounds up to 10.000: one digit too many
    if d > 0 and #s:gsub("[^%d]", ""):gsub("^0+", "") > digits then s = string.format("%." .. (d - 1) .. "f", v) end
    return s
  end
  return string.format("%." .. (digits - 1) .. "e", v)
end

-- A number in e-notation with a short exponent: 4.00e-5.
function fmt.sci(v, digits)
  local m, e = string.format("%." .. ((digits or 3) - 1) .. "e", v):match("^(.-)e([-+]%d+)$")
  return m .. "e" .. tostring(math.tointeger(tonumber(e)))
end

-- A pair lo … hi where round-off noise next to the other end prints as 0
-- (1.9e-16 … 1.571 reads 0 … 1.571).
function fmt.pair(lo, hi, digits)
  local scale = math.max(math.abs(lo), math.abs(hi))
  local function clean(v) return (math.abs(v) < 1e-9 * scale) and 0 or v end
  return fmt.num(clean(lo), digits), fmt.num(clean(hi), digits)
end

-- An angle in degrees with one decimal, the way every summary shows angles.
function fmt.deg(v) return string.format("%.1f°", v * 180 / math.pi) end

-- Breaks a summary line at ", " so no line is wider than width (80), the
-- continuation indented.
function fmt.wrap(line, width, indent)
  width, indent = width or 80, indent or "    "
  if utf8.len(line) <= width then return line end
  local out, cur = {}, ""
  for piece in (line .. ", "):gmatch("(.-), ") do
    local cand = cur == "" and piece or (cur .. ", " .. piece)
    if cur ~= "" and utf8.len(cand) + 1 > width then
      out[#out + 1] = cur .. ","
      cur = indent .. piece
    else
      cur = cand
    end
  end
  out[#out + 1] = cur
  return table.concat(out, "\n")
end

-- Engineering display of each channel: factor from SI and the unit shown.
local display = {
  t = {1e-3, "ms"}, phi = {math.pi / 180, "deg"}, omega = {2 * math.pi / 60, "rpm"},
  alpha = {1, "rad/s²"},
  ["tappet.y"] = {1e-3, "mm"}, ["tappet.v"] = {1, "m/s"}, ["tappet.a"] = {1, "m/s²"},
  ["tappet.j"] = {1, "m/s³"}, ["rocker.psi"] = {math.pi / 180, "deg"},
  ["valve.z"] = {1e-3, "mm"}, ["valve.v"] = {1, "m/s"}, ["valve.a"] = {1, "m/s²"},
  ["spring.force"] = {1, "N"}, ["spring.deformation"] = {1e-3, "mm"}, ["spring.velocity"] = {1, "m/s"},
  ["contact.force"] = {1, "N"}, ["cam.torque"] = {1, "N m"},
  ["energy.kinetic"] = {1, "J"}, ["energy.potential"] = {1, "J"}, ["energy.total"] = {1, "J"},
}
camdyn._display = display

-- Why a channel can be NaN throughout a run: the summary says so instead of "nan … nan".
local undefined_why = {
  ["contact.stress"] = "needs the follower's width: help(\"width\")",
}

local function mm(v) return fmt.num(v / 1e-3, 3) .. " mm" end
local deg = fmt.deg

---------------------------------------------------------------- cams
local cam_mt = T.Cam

local function follower_text(f)
  if f.kind == "oscillating" then
    return string.format("oscillating (arm %s about (%s, %s)%s)", mm(f.arm), mm(f.pivot[1]), mm(f.pivot[2]),
      f.radius > 0 and (", roller r " .. mm(f.radius)) or ", knife tip")
  end
  if f.kind == "roller" then
    return string.format("roller r %s%s", mm(f.radius), f.offset ~= 0 and (", offset " .. mm(f.offset)) or "")
  elseif f.kind == "knife" then
    return "knife-edge" .. (f.offset ~= 0 and (" offset " .. mm(f.offset)) or "")
  end
  return "flat-faced"
end

cam_mt.__tostring = function(c)
  local i = c:info()
  local f = follower_text(i.follower)
  if i.kind == "eccentric" then
    return fmt.wrap(string.format("cam  eccentric disc R %s e %s, %s follower, lift %s",
      mm(i.radius), mm(i.eccentricity), f, mm(i.max_lift)))
  elseif i.kind == "segments" then
    local s = {}
    for _, g in ipairs(i.segments) do
      s[#s + 1] = string.format("%s %s%s", g.kind, deg(g.beta), g.law and (" " .. g.law) or "")
    end
    local lift = i.follower.kind == "oscillating" and ("swing " .. deg(i.max_lift)) or ("lift " .. mm(i.max_lift))
    return fmt.wrap(string.format("cam  %d segments (%s), base radius %s, %s follower, %s",
      #i.segments, table.concat(s, ", "), mm(i.base_radius), f, lift))
  end
  local lift = i.follower.kind == "oscillating" and deg(i.max_lift) or mm(i.max_lift)
  return fmt.wrap(string.format("cam  spline through %d points, base radius %s, %s follower, lift %s",
    i.points, mm(i.base_radius), f, lift))
end

-- cam:svaj{speed = omega [, samples = n]}: lift, velocity, acceleration and
-- jerk of the follower in time over one revolution at constant speed.
local series = require("camdyn.series")
camdyn.series = series.new
T.Series = series.Series

function cam_mt.__index.svaj(cam, opts)
  if type(opts) ~= "table" then camdyn._raise("cam:svaj: options must be a table such as {speed = 3000*rpm}") end
  for k in pairs(opts) do
    if k ~= "speed" and k ~= "samples" then
      camdyn._raise("cam:svaj: unknown option '" .. tostring(k) .. "' (allowed: speed, samples)")
    end
  end
  local w = opts.speed
  if type(w) ~= "number" or not (w > 0) or w == math.huge then
    camdyn._raise("cam:svaj: speed must be a number > 0, rad/s (got " .. tostring(w) .. ")")
  end
  local n = opts.samples or 720
  if math.type(n) == "float" and n == math.floor(n) then n = math.tointeger(n) end
  if math.type(n) ~= "integer" or n < 8 or n > 1000000 then
    camdyn._raise("cam:svaj: samples must be a whole number from 8 to 1000000 (got " .. tostring(opts.samples) .. ")")
  end
  local function eval(t)
    local phi = w * t
    local y, y1, y2, y3 = cam:eval(phi)
    return {t = t, phi = phi, s = y, v = y1 * w, a = y2 * w * w, j = y3 * w * w * w}
  end
  local cols = {t = {}, phi = {}, s = {}, v = {}, a = {}, j = {}}
  local T = 2 * math.pi / w
  for i = 0, n do
    local row = eval(T * i / n)
    for k, v in pairs(row) do cols[k][i + 1] = v end
  end
  -- an oscillating follower's "lift" is its arm's swing: rad, rad/s, ...
  local L = cam:info().follower.kind == "oscillating" and "rad" or "m"
  return series.new{columns = cols, order = {"t", "phi", "s", "v", "a", "j"},
    units = {t = "s", phi = "rad", s = L, v = L .. "/s", a = L .. "/s^2", j = L .. "/s^3"}, eval = eval,
    title = string.format("s-v-a-j at %s rpm", fmt.num(w / units.rpm, 4))}
end

---------------------------------------------------------------- trains
local train_mt = T.Train
local tmethods = train_mt.__index

local function deep_merge(base, changes)
  local out = {}
  for k, v in pairs(base) do out[k] = v end
  for k, v in pairs(changes) do
    if type(v) == "table" and type(out[k]) == "table" and getmetatable(v) == nil then
      out[k] = deep_merge(out[k], v)
    else
      out[k] = v
    end
  end
  return out
end

-- train:with{...}: a changed copy; nested tables merge, the rest is kept.
function tmethods.with(train, changes)
  if type(changes) ~= "table" then
    camdyn._raise("train:with: changes must be a table such as {spring = {stiffness = 15e3}} (got " .. type(changes) .. ")")
  end
  -- the constructor's complaint, under the name the user called
  local ok, copy = pcall(camdyn.valvetrain, deep_merge(train:params(), changes))
  if not ok then camdyn._raise((tostring(copy):gsub("^camdyn%.valvetrain: ", "train:with: "))) end
  return copy
end

train_mt.__tostring = function(tr)
  local p, k = tr:params(), tr:terms()
  local r, s = p.rocker, p.spring
  local head = "valvetrain  " .. tostring(tr:cam()):gsub("^cam%s+", ""):gsub("\n", " ")
  local lines = {
    fmt.wrap(head),
    string.format("  cam_inertia  %s kg m²   tappet_mass  %s g   valve_mass  %s g",
      fmt.sci(p.cam_inertia or 0), fmt.num((p.tappet_mass or 0) * 1e3, 3), fmt.num((p.valve_mass or 0) * 1e3, 3)),
    string.format("  rocker  I %s kg m², l1 %s, l2 %s, %s", fmt.sci(r.inertia or 0), mm(r.l1), mm(r.l2),
      r.small_angle == false and "exact (ψ' = y' φ'/(l1 cos ψ))" or "small-angle (the paper's)"),
    string.format("  spring  %s kN/m, preload %s", fmt.num(s.stiffness / 1e3, 4), mm(s.preload or 0)),
    string.format("  B = %s kg reduced to the tappet%s, lever ratio l2/l1 = %s", fmt.num(k.B, 4),
      r.small_angle == false and " at zero lift" or "", fmt.num(k.ratio, 4)),
  }
  if type(p.gas_force) == "function" then
    lines[#lines + 1] = "  gas force F(phi) from a function (sampled at 720 angles)"
  elseif (p.gas_force or 0) ~= 0 then
    lines[#lines + 1] = "  gas force " .. fmt.num(p.gas_force, 4) .. " N"
  end
  return table.concat(lines, "\n")
end

-- train:explain(): the equation of motion with this train's numbers;
-- {steps = true} the paper's derivation step by step (lua/explain.lua).
tmethods.explain = require("camdyn.explain").explain

---------------------------------------------------------------- histories
local hist_mt = T.History

hist_mt.__tostring = function(h)
  local i = h:info()
  local dur = i.t1 - i.t0
  local head
  local nch = #h:channels()
  local ranges = h:ranges()
  if i.drive == "speed" and dur * i.speed < 1e-6 then
    -- ct:drop: the cam stood still
    head = string.format("history  the valve let go above its seat, the cam at rest, %s s, %d samples, %d channels",
      fmt.num(dur, 3), i.samples, nch)
  elseif i.drive == "speed" then
    local rev = dur * i.speed / (2 * math.pi)
    head = string.format("history  %s rev at %s rpm, %s s, %d samples, %d channels, %s",
      fmt.num(rev, 3), fmt.num(i.speed / units.rpm, 4), fmt.num(dur, 3), i.samples, nch,
      fmt.num(i.bytes / 1024, 3) .. " KiB")
  else
    -- what drove it: the torque, the motor, or a function
    local drive
    if i.drive == "torque" then
      local M = i.torque or (ranges["cam.torque"] and ranges["cam.torque"][1])
      drive = M and ("torque " .. fmt.num(M, 4) .. " N m") or "constant torque"
    elseif i.drive == "motor" then
      drive = (i.stall and i.no_load_speed) and string.format("motor %s N m stall, no-load %s rpm",
        fmt.num(i.stall, 4), fmt.num(i.no_load_speed / units.rpm, 4)) or "motor torque"
    else
      drive = "torque from a function"
    end
    head = string.format("history  dynamic (%s, %s, %d steps), %s s, %d samples, %d channels, %s",
      drive, i.method, i.steps, fmt.num(dur, 3), i.samples, nch, fmt.num(i.bytes / 1024, 3) .. " KiB")
  end
  local lines = {fmt.wrap(head)}
  local wide = 18
  for _, name in ipairs(h:channels()) do wide = math.max(wide, #name) end
  for _, name in ipairs(h:channels()) do
    local lo, hi = ranges[name][1], ranges[name][2]
    local d = display[name] or {1, h:unit(name)}
    if name ~= "t" and lo ~= lo and hi ~= hi then
      -- a channel that does not apply to this train says why, not "nan … nan"
      lines[#lines + 1] = string.format("  %-" .. wide .. "s %10s   %s", name, "—",
        undefined_why[name] or "not defined for this train")
    elseif name ~= "t" then
      local a, b = fmt.pair(lo / d[1], hi / d[1], 4)
      lines[#lines + 1] = string.format("  %-" .. wide .. "s %10s … %-10s %s", name, a, b, d[2])
    end
  end
  if i.model == "compliant" then
    for _, l in ipairs(camdyn._compliant_story(h)) do lines[#lines + 1] = l end
    return table.concat(lines, "\n")
  end
  local lost = h.contact_lost
  if lost then
    lines[#lines + 1] = string.format(
      "  ! contact lost at t = %s ms, φ = %s: the spring cannot hold the tappet on the cam",
      fmt.num(lost.t * 1e3, 4), deg(lost.phi))
  else
    lines[#lines + 1] = "  contact held (contact force ≥ 0 throughout)"
  end
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- compliant trains
local ct_mt = T.Compliant

-- Is x a model a run or a study can use (a train or a compliant train)?
function camdyn._is_model(x)
  local mt = getmetatable(x)
  return mt ~= nil and (mt == camdyn._types.Train or mt == camdyn._types.Compliant)
end

local function law_text(c)
  local k = c.exponent == 1 and (fmt.sci(c.stiffness, 2) .. " N/m")
    or string.format("%s N/m^%s", fmt.sci(c.stiffness, 2), fmt.num(c.exponent, 3))
  if c.restitution then return k .. ", Hunt–Crossley e = " .. fmt.num(c.restitution, 3) end
  return k .. ", dashpot " .. fmt.num(c.damping, 3) .. " N s/m"
end

ct_mt.__tostring = function(ct)
  local k, tr = ct:terms(), ct:train()
  local p = tr:params()
  local s = k.spring
  local spring
  if s.elements > 0 then
    spring = string.format("spring %s kN/m, %s g in %d elements, %s %% damping", fmt.num(p.spring.stiffness / 1e3, 4),
      fmt.num(s.mass * 1e3, 3), s.elements, fmt.num(s.damping_ratio * 100, 3))
  elseif s.mass > 0 then
    spring = string.format("spring %s kN/m, massless (a third of its %s g on the valve)",
      fmt.num(p.spring.stiffness / 1e3, 4), fmt.num(s.mass * 1e3, 3))
  else
    spring = string.format("spring %s kN/m, massless", fmt.num(p.spring.stiffness / 1e3, 4))
  end
  local lines = {
    fmt.wrap("compliant valvetrain  " .. tostring(tr:cam()):gsub("^cam%s+", ""):gsub("\n", " ")),
    string.format("  tappet side %s g  on the cam: %s", fmt.num(k.m1 * 1e3, 3), law_text(k.contact)),
    string.format("  valve side  %s g  link: %s%s", fmt.num(k.m2 * 1e3, 3), law_text(k.link),
      k.lash > 0 and (", lash " .. mm(k.lash)) or ""),
    string.format("  seat: %s", law_text(k.seat)),
    string.format("  %s, preload %s%s", spring, mm(p.spring.preload or 0),
      s.coil_bind > 0 and (", coil bind at " .. mm(s.coil_bind)) or ""),
  }
  local ok, modes = pcall(ct.modes, ct)
  if ok then
    local f = {}
    for i = 1, math.min(#modes, 4) do f[i] = fmt.num(modes[i].f, 4) end
    lines[#lines + 1] = "  natural frequencies " .. table.concat(f, ", ") .. " Hz" .. (#modes > 4 and ", ..." or "")
  end
  return table.concat(lines, "\n")
end

for name, d in pairs{
  ["valve.z_rigid"] = {1e-3, "mm"}, ["valve.deviation"] = {1e-3, "mm"}, ["cam.lift"] = {1e-3, "mm"},
  ["cam.gap"] = {1e-3, "mm"}, ["lash.gap"] = {1e-3, "mm"}, ["spring.surge"] = {1e-3, "mm"},
  ["cam.force"] = {1, "N"}, ["link.force"] = {1, "N"}, ["seat.force"] = {1, "N"}, ["spring.base_force"] = {1, "N"},
  ["coil_bind.force"] = {1, "N"}, ["energy.dissipated"] = {1, "J"}, ["energy.input"] = {1, "J"},
  ["contact.normal_force"] = {1, "N"}, ["contact.side_force"] = {1, "N"}, ["contact.stress"] = {1e6, "MPa"},
} do display[name] = d end

-- What a compliant run's events say, in words: where the follower left the
-- cam and landed again, how the valve seated, how often and how high it
-- bounced, the lash's knocks, coil bind.
local function times(n, one, many)
  return string.format("%d %s", n, n == 1 and one or (many or one .. "s"))
end

local function compliant_story(h)
  local ev = h:events()
  local lines = {}
  local by = {}
  for _, e in ipairs(ev) do
    by[e.kind] = by[e.kind] or {}
    table.insert(by[e.kind], e)
  end
  local function add(s) lines[#lines + 1] = fmt.wrap(s, 80, "    ") end
  -- (the model's terms: nil if it was closed by hand, and then less is said)
  local okt, terms = pcall(function() return h:model():terms() end)
  if not okt then terms = nil end
  local lash = terms and terms.lash
  if h:measure("float") == 1 then
    -- a separation within a few periods of the stiffest mode after the lash
    -- closed is the knock's rebound, not the inertia of the nose: say which
    local ts, cause = h:measure("separation.t"), ""
    local knock
    for _, e in ipairs(by["lash.close"] or {}) do if e.t <= ts then knock = e end end
    -- (the rebound's time scale: the stiffest mode in which the tappet or
    -- the valve moves, not a coil of a finely divided spring; no modes, as
    -- for a Hertzian link with lash, or a closed model: nothing said)
    local ok, modes = false, nil
    if knock and terms then ok, modes = pcall(function() return h:model():modes() end) end
    if ok then
      local fmax = 0
      for _, m in ipairs(modes) do
        local big = math.max(math.abs(m.shape.tappet), math.abs(m.shape.valve))
        local all = big
        for _, v in ipairs(m.shape.spring) do all = math.max(all, math.abs(v)) end
        if all > 0 and big >= 0.5 * all then fmax = math.max(fmax, m.f) end
      end
      if fmax > 0 and ts - knock.t < 3 / fmax then
        cause = string.format(" (%s ms after %s: its knock threw the follower off)",
          fmt.num((ts - knock.t) * 1e3, 2), lash > 0 and "the lash closed" or "the rocker closed on the valve")
      end
    end
    add(string.format("  ! the valve floats: the follower left the cam at t = %s ms, φ = %s%s, %s in all",
      fmt.num(ts * 1e3, 4), deg(h:measure("separation.phi")), cause,
      times(#by["cam.separation"], "separation")))
  elseif by["cam.separation"] then
    add(string.format("  the follower left the cam %s, only while the valve was shut, first at φ = %s",
      times(#by["cam.separation"], "time"), deg(by["cam.separation"][1].phi)))
  else
    add("  the follower stayed on the cam (cam force > 0 throughout)")
  end
  local imp = by["seat.impact"]
  if imp then
    local b = h:measure("bounces")
    add(string.format("  the valve seated %s, at up to %s m/s, first at φ = %s%s", times(#imp, "time"),
      fmt.num(h:measure("seating_velocity"), 3), deg(imp[1].phi),
      b > 0 and string.format(", %s, up to %s", times(b, "bounce"), mm(h:measure("bounce_height"))) or ", no bounce"))
  end
  local lc = by["lash.close"]
  if lc then
    local v = 0
    for _, e in ipairs(lc) do v = math.max(v, e.speed) end
    add(string.format((lash or 1) > 0 and "  the lash closed %s, knocking at up to %s m/s"
      or "  the rocker parted from the valve and closed on it again %s, at up to %s m/s",
      times(#lc, "time"), fmt.num(v, 3)))
  end
  if by["coil_bind"] then
    add(string.format("  ! coil bind %s (first at φ = %s)", times(#by["coil_bind"], "time"), deg(by["coil_bind"][1].phi)))
  end
  return lines
end
camdyn._compliant_story = compliant_story

-- ct:modes(): a list of {f, shape}; printed in the REPL as a table.
local Modes = {__name = "camdyn.Modes"}
Modes.__tostring = function(list)
  local lines = {"  mode      f [Hz]   tappet    valve   spring (coils from the retainer)"}
  for i, m in ipairs(list) do
    local sp = {}
    for j = 1, math.min(#m.shape.spring, 6) do sp[j] = string.format("%5.2f", m.shape.spring[j]) end
    if #m.shape.spring > 6 then sp[#sp + 1] = "…" end
    lines[#lines + 1] = string.format("  %4d  %10s  %7.3f  %7.3f   %s", i, fmt.num(m.f, 5), m.shape.tappet,
      m.shape.valve, table.concat(sp, " "))
  end
  return table.concat(lines, "\n")
end
local c_modes = ct_mt.__index.modes
function ct_mt.__index.modes(ct)
  return setmetatable(c_modes(ct), Modes)
end

---------------------------------------------------------------- plots
local plot = require("camdyn.plot")
local draw = require("camdyn.draw")
camdyn._plot = plot

-- The plot spec from the arguments: a table as it is, or channel names one
-- panel each, optionally followed by an options table: h:plot("valve.z",
-- "valve.v", {x = "phi"}). Anything else is an error, never silently dropped.
local function plot_spec(fname, first, ...)
  local n = select("#", ...)
  if n == 0 then return first end
  if type(first) ~= "string" then
    camdyn._raise(string.format("%s: give one table {\"a\", \"b\", x = ...} or channel names, not a %s followed by more",
      fname, type(first)))
  end
  local spec = {first}
  for i = 1, n do
    local v = select(i, ...)
    if type(v) == "string" and #spec == i then
      spec[#spec + 1] = v
    elseif type(v) == "table" and i == n then
      for k, x in pairs(v) do
        if type(k) == "number" then
          camdyn._raise(fname .. ": after channel names the last table holds options only (x = ..., unit = ...)")
        end
        spec[k] = x
      end
    else
      camdyn._raise(string.format("%s: argument %d must be a channel name or, last, an options table (got %s)",
        fname, i + 1, type(v)))
    end
  end
  return spec
end

-- h:plot("valve.z"), h:plot("valve.z", "valve.v"), h:plot{"valve.z", {"tappet.y", "valve.z"}, x = "phi",
-- unit = "mm", file = "f.svg"}; h:plot() with no channels shows the valve's lift, velocity and acceleration.
-- h:events(): the C list, printed in the REPL as a table with units (the
-- entries stay plain tables of SI numbers for scripts).
local Events = {__name = "camdyn.Events"}
Events.__tostring = function(list)
  if #list == 0 then return "no events" end
  local lines = {string.format("  %-15s %10s %10s %12s", "event", "t [ms]", "φ [deg]", "speed [m/s]")}
  local shown = 0
  for i, e in ipairs(list) do
    if i <= 30 or i > #list - 5 then
      lines[#lines + 1] = string.format("  %-15s %10s %10s %12s", e.kind, fmt.num(e.t * 1e3, 5),
        fmt.num(e.phi * 180 / math.pi, 5), fmt.num(e.speed, 4))
      shown = shown + 1
    elseif i == 31 then
      lines[#lines + 1] = string.format("  ... (%d more)", #list - 35)
    end
  end
  return table.concat(lines, "\n")
end
local c_events = hist_mt.methods.events
function hist_mt.methods.events(h)
  return setmetatable(c_events(h), Events)
end

function hist_mt.methods.plot(h, ...)
  local spec = plot_spec("h:plot", ...)
  if spec == nil or (type(spec) == "table" and spec[1] == nil) then
    local full = {"valve.z", "valve.v", "valve.a", x = "phi", unit = "mm"}
    for k, v in pairs(spec or {}) do full[k] = v end
    spec = full
  end
  return plot.plot_source(h, spec, "h:plot", "t")
end

-- series:plot(...); a cam's s-v-a-j series plots its four panels by default.
function series.Series.plot(s, ...)
  local spec = plot_spec("series:plot", ...)
  if spec == nil or (type(spec) == "table" and spec[1] == nil) then
    local t = type(spec) == "table" and spec or {}
    local full = s._c.s and {"s", "v", "a", "j", x = "phi"} or {s._order[2], x = s._order[1]}
    for k, v in pairs(t) do full[k] = v end   -- the options (text = true...) kept either way
    spec = full
  end
  return plot.plot_source(s, spec, "series:plot", "t")
end

-- camdyn.plot{soft = h1, stiff = h2, "valve.z", x = "phi"}: the same
-- channels of several histories (or series) in one plot, a curve each, named
-- by its key; trains are run first with run = {...}. What-if in one line:
-- camdyn.plot{soft = train:with{spring = {stiffness = 15e3}}, stiff = train,
--   "contact.force", run = {speed = 6000*rpm}, x = "phi"}.
local plot_options = {title = true, width = true, height = true, unit = true, ascii = true, x = true,
  file = true, window = true, text = true, colour = true}
function camdyn.plot(spec)
  if type(spec) ~= "table" then
    camdyn._raise("camdyn.plot: give a table such as {soft = h1, stiff = h2, \"valve.z\"} (got " .. type(spec) .. ")")
  end
  local sources, opts, names = {}, {}, {}
  for k, v in pairs(spec) do
    if type(k) == "number" or plot_options[k] then
      opts[k] = v
    elseif k ~= "run" then
      local mt = getmetatable(v)   -- the types' protected views, as getmetatable gives them
      if mt ~= camdyn._types.History and mt ~= series.Series and not camdyn._is_model(v) then
        camdyn._raise(string.format("camdyn.plot: '%s' must be a history, a series or a train (got %s); "
          .. "the options are %s", tostring(k), type(v), "title, width, height, unit, ascii, x, file, window, text, colour, run"))
      end
      names[#names + 1] = k
    end
  end
  if #names == 0 then camdyn._raise("camdyn.plot: name what to compare, e.g. {soft = h1, stiff = h2, \"valve.z\"}") end
  table.sort(names)   -- the legend's order: alphabetical
  for _, k in ipairs(names) do
    local v = spec[k]
    if camdyn._is_model(v) then
      if type(spec.run) ~= "table" then
        camdyn._raise(string.format("camdyn.plot: '%s' is a train: give run = {speed = ...} to run it", k))
      end
      v = v:run(spec.run)
    end
    sources[#sources + 1] = {name = k, src = v}
  end
  if opts[1] == nil then opts[1] = "valve.z" end
  local default_x = getmetatable(sources[1].src) == series.Series and "t" or "t"
  return plot.plot_sources(sources, opts, "camdyn.plot", default_x)
end

local function check_opts(opts, fname, allowed)
  if opts == nil then return {} end
  if type(opts) ~= "table" then camdyn._raise(fname .. ": options must be a table (got " .. type(opts) .. ")") end
  for k in pairs(opts) do
    if not allowed[k] then
      local names = {}
      for n in pairs(allowed) do names[#names + 1] = n end
      table.sort(names)
      camdyn._raise(string.format("%s: unknown option '%s' (allowed: %s)", fname, tostring(k), table.concat(names, ", ")))
    end
  end
  -- a drawing's size in characters (or an SVG's in pixels): bounded, so a
  -- huge width cannot grow a string of gigabytes
  for k, hi in pairs{width = 4000, height = 2000} do
    local v = opts[k]
    if v ~= nil and (type(v) ~= "number" or v ~= math.floor(v) or v < 4 or v > hi) then
      camdyn._raise(string.format("%s: %s must be a whole number from 4 to %d (got %s)", fname, k, hi, tostring(v)))
    end
  end
  return opts
end

local function check_phi(phi, fname)
  if type(phi) ~= "number" or phi ~= phi or math.abs(phi) == math.huge then
    camdyn._raise(fname .. ": phi must be a finite number, rad (got " .. tostring(phi) .. ")")
  end
end

-- cam:plot{phi = 0, width, height, ascii, text, file = "cam.svg"}: the working
-- surface (x-y, equal aspect) with the base circle.
function cam_mt.__index.plot(c, opts)
  opts = check_opts(opts, "cam:plot", {phi = true, width = true, height = true, ascii = true, text = true,
    file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "cam:plot")
  local shapes, b = draw.cam_shapes(c, phi)
  local title = opts.title or (tostring(c):gsub("^cam%s+", "") .. string.format("   (φ = %s)", deg(phi)))
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "cam:plot") end
  local text = draw.render(shapes, {bounds = b, width = opts.width or 60, height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- train:draw(phi) or train:draw{phi = ..., file = "mech.svg", width, ascii, text}
function tmethods.draw(tr, opts)
  if type(opts) == "number" then opts = {phi = opts} end
  opts = check_opts(opts, "train:draw", {phi = true, width = true, height = true, ascii = true, text = true,
    file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "train:draw")
  local shapes = draw.train_shapes(tr, phi)
  local st = tr:state(phi)
  local title = opts.title or string.format("φ = %s   lift %s   valve %s   spring %s N", deg(phi),
    mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "train:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- Checks the options animations share; the error names the caller.
local function check_animation(opts, fname)
  local fps = opts.fps or 20
  if type(fps) ~= "number" or not (fps >= 1 and fps <= 60) then
    camdyn._raise(fname .. ": fps must be from 1 to 60 (got " .. tostring(fps) .. ")")
  end
  for _, k in ipairs{"width", "height"} do
    local v = opts[k]
    if v ~= nil and (math.type(v) ~= "integer" and not (type(v) == "number" and v == math.floor(v)) or v < 4 or v > 1000) then
      camdyn._raise(string.format("%s: %s must be a whole number from 4 to 1000 (got %s)", fname, k, tostring(v)))
    end
  end
  local n = opts.frames
  if n ~= nil and (type(n) ~= "number" or n ~= math.floor(n) or n < 1 or n > 100000) then
    camdyn._raise(fname .. ": frames must be a whole number from 1 to 100000 (got " .. tostring(n) .. ")")
  end
  return fps
end

-- The bounds of every frame's shapes together: one fixed scale.
local function bounds_of(frames)
  local b = {math.huge, -math.huge, math.huge, -math.huge}
  for _, shapes in ipairs(frames) do
    for _, sh in ipairs(shapes) do
      for _, p in ipairs(sh.pts) do
        b[1], b[2] = math.min(b[1], p[1]), math.max(b[2], p[1])
        b[3], b[4] = math.min(b[3], p[2]), math.max(b[4], p[2])
      end
    end
  end
  return b
end

-- Plays frames in the terminal: frame(i) returns the shapes and title of
-- frame i (0-based) of n, drawn at the fixed `bounds`, each over the last with
-- every line cleared, sized to fit the terminal's rows (less the title's
-- lines and the prompt that follows); a key or Ctrl-C stops it quietly and
-- the terminal is restored.
local function play(frame, n, bounds, opts, fps, title_lines)
  local rows = opts.height or math.max(4, (camdyn._term_rows and camdyn._term_rows() or tonumber(os.getenv("LINES")) or 24)
    - 2 - title_lines)
  local width = opts.width or math.min(plot.columns(), 80)
  local tty = camdyn._isatty(1)
  local out = io.stdout
  local ok, err = pcall(function()
    if tty then out:write("\27[?25l\27[H\27[2J") end
    for i = 0, n - 1 do
      local shapes, title = frame(i)
      local text = draw.render(shapes, {bounds = bounds, width = width, height = rows,
        ascii = opts.ascii, colour = opts.colour, title = title})
      if tty then
        out:write("\27[H", (text:gsub("\n", "\27[K\n")), "\27[K\n\27[J")
      else
        out:write(text, "\n")
      end
      out:flush()
      if camdyn._wait_key(1 / fps) then break end
    end
  end)
  if tty then out:write("\27[?25h") end
  out:flush()
  if not ok then
    -- Ctrl-C is how a lecturer stops it: not an error
    if tostring(err):find("interrupted") then
      camdyn._clear_interrupt()
      return
    end
    error(err, 0)
  end
end

-- train:animate{speed = omega, revolutions = 1, fps = 20, width, height}: plays
-- the mechanism in the terminal at one fixed scale (the bounds of the whole
-- revolution).
function tmethods.animate(tr, opts)
  opts = check_opts(opts, "train:animate", {speed = true, revolutions = true, fps = true, width = true,
    height = true, ascii = true, frames = true, colour = true})
  local w = opts.speed or 30 * units.rpm
  if type(w) ~= "number" or not (w > 0) or w == math.huge then
    camdyn._raise("train:animate: speed must be a number > 0, rad/s (got " .. tostring(w) .. ")")
  end
  local fps = check_animation(opts, "train:animate")
  local rev = opts.revolutions or 1
  if type(rev) ~= "number" or not (rev > 0 and rev <= 100) then
    camdyn._raise("train:animate: revolutions must be in (0, 100] (got " .. tostring(rev) .. ")")
  end
  local frames = opts.frames or math.max(2, math.floor(rev * 2 * math.pi / w * fps + 0.5))
  local probe = {}
  for k = 0, 23 do probe[#probe + 1] = draw.train_shapes(tr, 2 * math.pi * k / 24) end
  play(function(i)
    local phi = rev * 2 * math.pi * i / frames
    local st = tr:state(phi)
    return draw.train_shapes(tr, phi), string.format("φ = %s   lift %s   valve %s   spring %s N", deg(phi),
      mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  end, frames, bounds_of(probe), opts, fps, 1)
end

---------------------------------------------------------------- runs drawn
-- h:draw(t) and h:animate{} draw the mechanism as a run moved it: a rigid
-- run where its train puts the parts; a compliant run with its gaps (the
-- follower off the cam, the lash, the valve off its seat) drawn `gaps` times
-- their size (draw.compliant_pose), so a float or a bounce can be seen.

local function is_compliant(h) return h:info().model == "compliant" end

-- The gap scale of a compliant history: opts.gaps, else one that makes its
-- largest gap visible (draw.gap_scale).
local function gap_scale_of(h, opts, fname)
  local s = opts.gaps
  if s ~= nil then
    if type(s) ~= "number" or not (s >= 1 and s <= 1e6) then
      camdyn._raise(fname .. ": gaps must be a number from 1 (true scale) to 1e6 (got " .. tostring(s) .. ")")
    end
    return s
  end
  local _, cam_gap = h:range("cam.gap")
  local _, lash_gap = h:range("lash.gap")
  local largest = math.max(cam_gap, lash_gap)
  local b = h:measure("bounce_height")
  if b == b then largest = math.max(largest, b) end
  return draw.gap_scale(largest, h:model():train():params().rocker.l2)
end

-- The shapes and title lines of a history's state st.
local function history_frame(h, st, s)
  local model = h:model()
  local head = string.format("t = %s ms   φ = %s   ", fmt.num(st.t * 1e3, 4), deg(st.phi))
  if st.omega and h:info().drive ~= "speed" then head = head .. string.format("%s rpm   ", fmt.num(st.omega / units.rpm, 4)) end
  if not is_compliant(h) then
    local pose = {y = st["tappet.y"], psi = st["rocker.psi"], z = st["valve.z"]}
    return draw.train_shapes(model, st.phi, pose), head .. string.format("lift %s   valve %s   spring %s N",
      mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  end
  local tr = model:train()
  local pose, gaps = draw.compliant_pose(st, model:terms(), tr:params().rocker.l1, s)
  local function gap(v) return v > 0 and mm(v) or "0" end
  local z = st["valve.z"]
  local title = head .. string.format("valve %s (rigid %s)", z > 0 and mm(z) or "shut", mm(st["valve.z_rigid"]))
    .. "\n" .. string.format("gaps%s:  cam %s   lash %s", s == 1 and " (true scale)" or (" drawn ×" .. string.format("%g", s)),
      gap(st["cam.gap"]), gap(st["lash.gap"]))
  return draw.train_shapes(tr, st.phi, pose), title
end

local draw_opts = {t = true, phi = true, gaps = true, width = true, height = true, ascii = true, text = true,
  file = true, title = true, colour = true}

-- h:draw(t) or h:draw{t = ..., phi = ..., gaps = s, width, height, ascii, text, file}
function hist_mt.methods.draw(h, opts)
  if type(opts) == "number" then opts = {t = opts} end
  opts = check_opts(opts, "h:draw", draw_opts)
  local i = h:info()
  local st
  if opts.t ~= nil and opts.phi ~= nil then camdyn._raise("h:draw: give t or phi, not both") end
  if opts.phi ~= nil then
    check_phi(opts.phi, "h:draw")
    local lo, hi = h:range("phi")
    if opts.phi < lo - 1e-9 or opts.phi > hi + 1e-9 then
      camdyn._raise(string.format("h:draw: phi must be within the run's %s … %s (got %s)", deg(lo), deg(hi), deg(opts.phi)))
    end
    st = h:at_angle(opts.phi)
  else
    local t = opts.t or i.t0
    if type(t) ~= "number" or not (t >= i.t0 - 1e-12 and t <= i.t1 + 1e-12) then
      camdyn._raise(string.format("h:draw: t must be within the run's %s … %s s (got %s); a cam angle is h:draw{phi = ...}",
        fmt.num(i.t0, 4), fmt.num(i.t1, 4), tostring(t)))
    end
    st = h:at(math.max(i.t0, math.min(i.t1, t)))
  end
  local s = is_compliant(h) and gap_scale_of(h, opts, "h:draw") or 1
  local shapes, title = history_frame(h, st, s)
  title = opts.title or title
  if opts.file then return draw.svg(shapes, opts.file, {title = title:gsub("\n", "   "), width = opts.width}, "h:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- h:animate{from = phi0, to = phi1, duration = 4, fps = 20, gaps = s, width, height}: plays the run in
-- slow motion, at the run's own times, one fixed scale and one gap scale for every frame.
function hist_mt.methods.animate(h, opts)
  opts = check_opts(opts, "h:animate", {from = true, to = true, duration = true, fps = true, gaps = true,
    width = true, height = true, ascii = true, frames = true, colour = true})
  local fps = check_animation(opts, "h:animate")
  local i = h:info()
  local t0, t1 = i.t0, i.t1
  local lo, hi = h:range("phi")
  for _, k in ipairs{"from", "to"} do
    local v = opts[k]
    if v ~= nil then
      check_phi(v, "h:animate")
      if v < lo - 1e-9 or v > hi + 1e-9 then
        camdyn._raise(string.format("h:animate: %s must be a cam angle within the run's %s … %s (got %s)", k,
          deg(lo), deg(hi), deg(v)))
      end
    end
  end
  if opts.from then t0 = h:at_angle(opts.from).t end
  if opts.to then t1 = h:at_angle(opts.to).t end
  if not (t1 > t0) then camdyn._raise("h:animate: from must come before to") end
  local dur = opts.duration or 4
  if type(dur) ~= "number" or not (dur > 0 and dur <= 600) then
    camdyn._raise("h:animate: duration must be in (0, 600] seconds (got " .. tostring(dur) .. ")")
  end
  local n = opts.frames or math.max(2, math.floor(dur * fps + 0.5))
  local s = is_compliant(h) and gap_scale_of(h, opts, "h:animate") or 1
  local shapes, titles = {}, {}
  for k = 0, n - 1 do
    local t = n == 1 and t0 or t0 + (t1 - t0) * k / (n - 1)
    shapes[k + 1], titles[k + 1] = history_frame(h, h:at(t), s)
  end
  play(function(k) return shapes[k + 1], titles[k + 1] end, n, bounds_of(shapes), opts, fps,
    is_compliant(h) and 2 or 1)
end

-- ct:draw(phi) or ct:draw{phi = ..., gaps = s, ...}: the compliant train at
-- rest at cam angle phi, every contact closed; its lash drawn `gaps` times.
function ct_mt.__index.draw(ct, opts)
  if type(opts) == "number" then opts = {phi = opts} end
  opts = check_opts(opts, "ct:draw", {phi = true, gaps = true, width = true, height = true, ascii = true,
    text = true, file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "ct:draw")
  local k, tr = ct:terms(), ct:train()
  local y = tr:cam():eval(phi)
  local s = opts.gaps
  if s ~= nil and (type(s) ~= "number" or not (s >= 1 and s <= 1e6)) then
    camdyn._raise("ct:draw: gaps must be a number from 1 (true scale) to 1e6 (got " .. tostring(s) .. ")")
  end
  s = s or draw.gap_scale(k.lash, tr:params().rocker.l2)
  local lash = math.max(0, k.lash - k.ratio * y)
  local st = {["cam.lift"] = y, ["cam.gap"] = 0, ["lash.gap"] = lash, ["spring.surge"] = 0, ["tappet.y"] = y,
    ["valve.z"] = math.max(0, k.ratio * y - k.lash)}
  local pose = draw.compliant_pose(st, k, tr:params().rocker.l1, s)
  local title = opts.title or string.format("φ = %s   lift %s   valve %s   lash %s%s", deg(phi), mm(y),
    mm(math.max(0, k.ratio * y - k.lash)), lash > 0 and mm(lash) or "0 (taken up)",
    s == 1 and "" or (", drawn ×" .. string.format("%g", s)))
  local shapes = draw.train_shapes(tr, phi, pose)
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "ct:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

---------------------------------------------------------------- studies
local sweep = require("camdyn.sweep")
camdyn.sweep = sweep.sweep
camdyn.range = sweep.range
camdyn._sweep_unit_factor = sweep.unit_factor
camdyn._sweep_parse_shard = function(spec, source) sweep.parse_shard(spec, source or "camdyn --shard") end
T.SweepResult = sweep.Results

---------------------------------------------------------------- labelled results
-- Scripts get plain numbers and plain tables; a person at the REPL sees them
-- labelled, with units. Tables (cam:check, h:at, h:at_angle, train:state)
-- carry a metatable whose __tostring the REPL's auto-print uses; their
-- fields stay SI numbers. Several plain numbers (h:max, jump_speed, cam:eval)
-- stay numbers: the function that produced them notes them in `last`, and the
-- REPL prints them labelled when a line returns exactly those values.
local function unit_text(u) return (u:gsub("%^2", "²"):gsub("%^3", "³")) end
camdyn._unit_text = unit_text

-- A channel's value for a person: engineering unit where known.
local function shown(name, v, si_unit)
  local d = display[name]
  if d then return fmt.num(v / d[1], 4) .. " " .. d[2] end
  return fmt.num(v, 4) .. (si_unit and si_unit ~= "" and (" " .. unit_text(si_unit)) or "")
end

local source_of = setmetatable({}, {__mode = "k"})   -- labelled table -> what made it

-- "name value unit" in two columns that fit 80 characters.
local function channel_table(t, title, unit_of)
  local order = {}
  for _, name in ipairs(camdyn._channels) do if t[name] ~= nil then order[#order + 1] = name end end
  for name in pairs(t) do
    if type(name) == "string" and not display[name] then
      local known = false
      for _, n in ipairs(order) do known = known or n == name end
      if not known then order[#order + 1] = name end
    end
  end
  local cells = {}
  for _, name in ipairs(order) do
    if type(t[name]) == "number" then
      local v = shown(name, t[name], unit_of(name))
      cells[#cells + 1] = string.format("%-18s ", name) .. v .. string.rep(" ", math.max(0, 17 - utf8.len(v)))
    end
  end
  local lines = {title}
  for i = 1, #cells, 2 do
    lines[#lines + 1] = ("  " .. cells[i] .. (cells[i + 1] and ("  " .. cells[i + 1]) or "")):gsub("%s+$", "")
  end
  return table.concat(lines, "\n")
end

local State = {__name = "camdyn.State"}
State.__tostring = function(t)
  local src = source_of[t] or {}
  return channel_table(t, src.title or "state", function(name) return src.unit and src.unit(name) or "" end)
end

local function labelled_state(t, title, unit)
  setmetatable(t, State)
  source_of[t] = {title = title, unit = unit}
  return t
end

local hm = hist_mt.methods
do
  local function hunit(h) return function(name) local ok, u = pcall(h.unit, h, name) return ok and u or "" end end
  local at, at_angle = hm.at, hm.at_angle
  hm.at = function(h, t) return labelled_state(at(h, t), "at t = " .. fmt.num(t * 1e3, 4) .. " ms", hunit(h)) end
  hm.at_angle = function(h, phi) return labelled_state(at_angle(h, phi), "at φ = " .. deg(phi), hunit(h)) end
  local state = tmethods.state
  tmethods.state = function(tr, phi, ...)
    local st = state(tr, phi, ...)
    local omega = ...
    return labelled_state(st, string.format("state at φ = %s%s", deg(phi),
      omega and (", " .. fmt.num(omega / units.rpm, 4) .. " rpm") or " (at rest)"), function() return "" end)
  end
end

-- The last labelled multi-value call: its values and how to say them.
local last = {n = 0}
local function note(label, ...)
  last.n = select("#", ...)
  for i = 1, last.n do last[i] = select(i, ...) end
  last.label = label
  return ...
end

-- Called by the REPL's auto-print: the label if these are the noted values.
function camdyn._label_of(...)
  local n = select("#", ...)
  if n == 0 or n ~= last.n or not last.label then return nil end
  for i = 1, n do
    if not rawequal(select(i, ...), last[i]) then return nil end
  end
  local ok, text = pcall(last.label, ...)
  last.label = nil
  return ok and text or nil
end

do
  local function extreme_label(kind, src, name)
    return function(v, t)
      return string.format("%s %s = %s at t = %s ms", kind, name, shown(name, v, src:unit(name)), fmt.num(t * 1e3, 4))
    end
  end
  for _, kind in ipairs{"max", "min"} do
    local f = hm[kind]
    hm[kind] = function(h, name) return note(extreme_label(kind, h, name), f(h, name)) end
    local g = series.Series[kind]
    series.Series[kind] = function(sr, name) return note(extreme_label(kind, sr, name), g(sr, name)) end
  end
  local js = tmethods.jump_speed
  tmethods.jump_speed = function(tr)
    return note(function(w, phi)
      if w == math.huge then return "jump speed: none (the contact holds at every speed)" end
      if w == 0 then return "jump speed 0: the contact is lost even at rest" end
      return string.format("jump speed %s rpm (%s rad/s), first at φ = %s", fmt.num(w / units.rpm, 5),
        fmt.num(w, 5), deg(phi))
    end, js(tr))
  end
  local ev = cam_mt.__index.eval
  cam_mt.__index.eval = function(c, phi)
    local osc = c:info().follower.kind == "oscillating"
    return note(function(y, y1, y2, y3)
      local u = osc and "rad" or "mm"
      local f = osc and 1 or 1e3
      return string.format("φ = %s:  y = %s %s,  y' = %s %s/rad,  y'' = %s %s/rad²,  y''' = %s %s/rad³",
        deg(phi), fmt.num(y * f, 4), u, fmt.num(y1 * f, 4), u, fmt.num(y2 * f, 4), u, fmt.num(y3 * f, 4), u)
    end, ev(c, phi))
  end
end

-- cam:check() as a report in mm and degrees.
local Check = {__name = "camdyn.CamCheck"}
Check.__tostring = function(r)
  local c = source_of[r] or {}
  local L = {"cam check" .. (c.follower and ("  (" .. c.follower .. " follower)") or "")}
  local function row(k, v) L[#L + 1] = string.format("  %-19s %s", k, v) end
  row("max pressure angle", deg(r.max_pressure_angle) .. " at " .. deg(r.max_pressure_angle_at))
  if r.min_curvature_radius and r.undercut and r.min_curvature_radius < 1e-6 then
    row("min convex radius", "0 at the undercut's edges (a cusp)")
  elseif r.min_curvature_radius then
    row("min convex radius", mm(r.min_curvature_radius) .. " at " .. deg(r.min_curvature_radius_at))
  end
  local function spans(list, radius)
    local parts = {}
    for i, iv in ipairs(list) do
      if i > 4 then parts[#parts + 1] = string.format("… (%d in all)", #list) break end
      parts[#parts + 1] = deg(iv.from) .. "–" .. deg(iv.to % (2 * math.pi)) ..
        (radius and (" (min " .. mm(iv.min_radius) .. ")") or "")
    end
    return table.concat(parts, ", ")
  end
  row("concave", r.concave and spans(r.concave_intervals, true) or "no")
  row("undercut", r.undercut and ("YES " .. spans(r.undercut_intervals)) or "no")
  row(c.osc and "max swing" or "max lift", (c.osc and deg(r.max_lift) or mm(r.max_lift)) .. " at " .. deg(r.max_lift_at))
  if r.face_width then
    row("face width", string.format("%s (contact from %s to %s)", mm(r.face_width), mm(r.face_min), mm(r.face_max)))
  end
  if #r.jumps == 0 then
    row("jumps", "none")
  else
    local by = {}
    for _, j in ipairs(r.jumps) do by[#by + 1] = j.what .. " at " .. deg(j.angle) end
    row("jumps", table.concat(by, ", ") .. (r.infinite_jerk and ": infinite jerk" or ""))
  end
  for _, rp in ipairs(r.ramps or {}) do
    local v = fmt.num(rp.velocity / 1e-3 * math.pi / 180, 3) .. " mm/°"
    local line = string.format("%s %s–%s, %s, height %s, %s", rp.law:gsub("_", " "), deg(rp.from), deg(rp.to),
      "segment " .. rp.segment, mm(rp.height), v)
    row(rp.kind .. " ramp", line)
    if rp.lash_at then
      local what = rp.kind == "opening" and "takes up" or "gives back"
      local at = rp.lash_on_ramp and "" or " (on the flank, past the ramp)"
      local speed = rp.meet_speed and (string.format(", %.3g m/s at %s rpm", rp.meet_speed,
        fmt.num(r.speed / (math.pi / 30), 4))) or ""
      row("", string.format("%s %s lash at %s%s%s", what, mm(rp.lash), deg(rp.lash_at), at, speed))
    end
  end
  if r.note then row("note", r.note) end
  for i = 2, #L do L[i] = fmt.wrap(L[i], 80, string.rep(" ", 22)) end
  return table.concat(L, "\n")
end
do
  local check = cam_mt.__index.check
  cam_mt.__index.check = function(c, opts)
    local r = setmetatable(check(c, opts), Check)
    local f = c:info().follower
    source_of[r] = {follower = f.kind == "flat" and "flat-faced" or f.kind, osc = f.kind == "oscillating"}
    return r
  end
end

-- A law prints as what it is.
T.Law.__tostring = function(l) return "law " .. l:name() end

---------------------------------------------------------------- help
local help = require("camdyn.help")
camdyn.help = help.help
camdyn._help = help

---------------------------------------------------------------- lessons
-- lesson(), lesson.list(): guided lessons in the REPL (lua/lesson.lua, lessons/).
camdyn.lesson = require("camdyn.lesson")

---------------------------------------------------------------- design
-- valve timing, polydyne cams (lua/design.lua, issue 23)
require("camdyn.design")

---------------------------------------------------------------- guarded entry points
-- What the fuzzer (tests/fuzz/fuzz.lua) taught: a method written in Lua, given
-- another type as self, a closed object, or an object whose parent was
-- closed, failed inside camdyn's own files ("lua/plot.lua:505: calling
-- 'channels' on bad self"). So every Lua-written method checks its self, and
-- an error raised in lua/ (or by a C function called from there, which
-- reports the caller's line) is re-raised at the user's call under the
-- method's name. Errors already naming the user's line, and the values a
-- user's callback raised, pass unchanged.
local function relay(fname, ok, ...)
  if ok then return ... end
  local e = ...
  local rest = type(e) == "string" and e:match("^lua/[%w_]+%.lua:%d+: (.*)$")
  if rest then
    rest = rest:gsub("^bad argument (#%d+) to '[^']*'", "bad argument %1")
      :gsub("^calling '[^']*' on bad self %((.*)%)$", "%1")
    if rest:sub(1, #fname + 1) ~= fname .. ":" then rest = fname .. ": " .. rest end
    camdyn._raise(rest)
  end
  error(e, 0)
end

local prefix_of = {Cam = "cam", Train = "train", History = "h", Compliant = "ct", Series = "series",
  SweepResult = "res", Law = "law"}
local what_of = {Cam = "cam", Train = "valvetrain", History = "history", Compliant = "compliant valvetrain",
  Series = "series", SweepResult = "study's results", Law = "law"}
local function is_lua(f) return type(f) == "function" and debug.getinfo(f, "S").what == "Lua" end
for tn, prefix in pairs(prefix_of) do
  local view = T[tn]
  local methods = type(view.__index) == "table" and view.__index or view.methods
  local wrapped = {}
  for k, f in pairs(methods) do
    if type(k) == "string" and is_lua(f) then
      local fname = prefix .. ":" .. k
      wrapped[k] = function(self, ...)
        if getmetatable(self) ~= camdyn._types[tn] then   -- (the C types' protected views, once made)
          camdyn._raise(string.format("%s: call it on a %s, as x:%s(...) (got %s)", fname, what_of[tn], k,
            type(self) == "userdata" and tostring(getmetatable(self) and getmetatable(self).__name or "userdata")
            or type(self)))
        end
        return relay(fname, pcall(f, self, ...))
      end
    end
  end
  for k, f in pairs(wrapped) do methods[k] = f end
  -- print(x) never fails: a summary that cannot be made says why
  local ts = view.__tostring
  if is_lua(ts) then
    view.__tostring = function(x)
      local ok, text = pcall(ts, x)
      if ok and type(text) == "string" then return text end
      local why = type(text) == "string" and text:gsub("^lua/[%w_]+%.lua:%d+: ", "") or type(text)
      return string.format("%s (cannot be described: %s)", what_of[tn], why)
    end
  end
end
for _, k in ipairs{"series", "plot", "sweep", "range"} do
  local f = camdyn[k]
  camdyn[k] = function(...) return relay("camdyn." .. k, pcall(f, ...)) end
end

return camdyn
