-- One value check for each documented function, unit, option and choice that
-- no other test used (tests/lint/untested_names.py lists them): the unit
-- factors against their SI definitions, law:name, h:unit, h:model, h:measures,
-- ct:train, ct:params, series:channels/min/range, res:channels, the rkf45
-- method against the energy integral of a free-running train, table and
-- pressure files in cm, um, inches and psi, a velocity jump in cam:check,
-- plots in cm, um and ms, help's topics.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi

---------------------------------------------------------------- camdyn.units
-- every factor to SI by its definition (an angular speed in rad/s: 1 Hz is a
-- revolution a second; g is the gram, g0 standard gravity)
local SI = {m = 1, cm = 0.01, mm = 1e-3, um = 1e-6, rad = 1, deg = pi / 180, rev = 2 * pi, s = 1, ms = 1e-3,
  us = 1e-6, rpm = 2 * pi / 60, hz = 2 * pi, kg = 1, gram = 1e-3, g = 1e-3, N = 1, kN = 1e3, Nm = 1, Nmm = 1e-3,
  N_per_mm = 1e3, kN_per_m = 1e3, g0 = 9.80665}
local n = 0
for name, v in pairs(SI) do
  n = n + 1
  T.near(U[name], v, 1e-15 * v, "camdyn.units." .. name)
end
for name in pairs(U) do T.ok(SI[name] ~= nil, "a unit this test knows: " .. name) end
T.near(1500 * U.N_per_mm * (2 * U.cm), 1500 * 20, 1e-9, "1500 N/mm over 2 cm is 30 kN")

---------------------------------------------------------------- laws
for _, name in ipairs(camdyn.laws()) do T.eq(camdyn.law(name):name(), name, "law:name of " .. name) end
T.ok(camdyn.law("poly", {0, 0, 0}, {1, 0, 0}):name():find("^poly"), "a polynomial from conditions is a poly")

---------------------------------------------------------------- the paper's train
local e = 5 * mm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = e}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}
local k = train:terms()

-- h:unit: each channel's SI unit, as the reference's channels have them
local h = train:run{speed = 3000 * rpm, revolutions = 1}
local want = {t = "s", phi = "rad", omega = "rad/s", alpha = "rad/s^2", ["tappet.y"] = "m", ["tappet.v"] = "m/s",
  ["tappet.a"] = "m/s^2", ["tappet.j"] = "m/s^3", ["rocker.psi"] = "rad", ["valve.z"] = "m", ["valve.v"] = "m/s",
  ["valve.a"] = "m/s^2", ["spring.force"] = "N", ["spring.deformation"] = "m", ["spring.velocity"] = "m/s",
  ["contact.force"] = "N", ["cam.torque"] = "N m", ["contact.normal_force"] = "N", ["contact.side_force"] = "N",
  ["contact.stress"] = "Pa", ["energy.kinetic"] = "J", ["energy.potential"] = "J", ["energy.total"] = "J"}
for _, c in ipairs(h:channels()) do T.eq(h:unit(c), want[c], "h:unit('" .. c .. "')") end
T.eq(#h:channels(), 23, "and no other channel")

-- h:model is the train; h:measures its own measures, each a value h:measure gives
T.eq(h:model(), train, "h:model() of a rigid run is its train")
local ms = h:measures()
T.eq(table.concat(ms, ","), "contact_lost,contact_lost.t,contact_lost.phi", "h:measures() of the paper's train")
-- above the jump speed the contact is lost where N = cos(phi) (B e w^2 - k^2 c e) + C0 is 0
local w = train:jump_speed() * 1.05
local lost = train:run{speed = w, revolutions = 1}
local C0 = k.G3 - 1.5 * k.G5 + 1.5 * 30e3 * (1.5 * e + 8 * mm)
local phi_loss = math.acos(-C0 / (k.B * e * w ^ 2 - 1.5 ^ 2 * 30e3 * e))
T.eq(lost:measure("contact_lost"), 1, "h:measure('contact_lost') above the jump speed")
T.near(lost:measure("contact_lost.phi"), phi_loss, 1e-9, "h:measure('contact_lost.phi') at N = 0's closed form")
T.near(lost:measure("contact_lost.t"), phi_loss / w, 1e-12, "h:measure('contact_lost.t')")
T.eq(h:measure("contact_lost"), 0, "and 0 below it")

-- the compliant train: its rigid train, its options, its history's model
local opts = {link = {lash = 0.2 * mm}, seat = {restitution = 0.4}}
local ct = train:compliant(opts)
T.eq(ct:train(), train, "ct:train() is the train it was built from")
T.eq(ct:params().link.lash, 0.2 * mm, "ct:params() keeps the link's lash")
T.eq(ct:params().seat.restitution, 0.4, "and the seat's restitution")
T.eq(ct:params().contact, nil, "and nothing it was not given")
T.eq(camdyn.compliant(train, opts):params().link.lash, 0.2 * mm, "camdyn.compliant's the same")
local hc = ct:run{speed = 3000 * rpm, revolutions = 0.25}
T.eq(hc:model(), ct, "h:model() of a compliant run is the compliant train")
local cms = {}
for _, m in ipairs(hc:measures()) do cms[m] = true; T.ok(type(hc:measure(m)) == "number", "compliant measure " .. m) end
for _, m in ipairs{"seating_velocity", "bounces", "float", "separation.phi", "contact_lost", "contact_lost.phi"} do
  T.ok(cms[m], "the compliant train's measures include " .. m)
end

---------------------------------------------------------------- rkf45
-- A free-running train (no torque, no gas force) keeps its energy:
-- 1/2 J(phi) w^2 + V(phi) = E0, J = A + B y'^2, V = G3 y - G5 z + c (z + b)^2 / 2,
-- so w(phi) is known in closed form at every angle, and the time to turn
-- once is the integral of dphi / w(phi) (Simpson's rule on 4000 intervals here).
do
  local c, b, kk = 30e3, 8 * mm, 1.5
  local function J(phi) return k.A + k.B * (e * math.sin(phi)) ^ 2 end
  local function V(phi)
    local y = e * (1 - math.cos(phi))
    return k.G3 * y - k.G5 * kk * y + 0.5 * c * (kk * y + b) ^ 2
  end
  local w0 = 3000 * rpm
  local E0 = 0.5 * J(0) * w0 ^ 2 + V(0)
  local function wof(phi) return math.sqrt(2 * (E0 - V(phi)) / J(phi)) end
  local N, period = 4000, 0
  for i = 0, N do
    local wt = (i == 0 or i == N) and 1 or (i % 2 == 1 and 4 or 2)
    period = period + wt / wof(2 * pi * i / N)
  end
  period = period * (2 * pi / N) / 3
  local hr = train:run{torque = 0, omega0 = w0, t_end = 1.2 * period, method = "rkf45", rtol = 1e-10, atol = 1e-10}
  T.ok(tostring(hr):find("rkf45", 1, true), "the run says rkf45")
  local worst = 0
  for i = 1, #hr do
    local s = hr[i]
    worst = math.max(worst, math.abs(s.omega - wof(s.phi)) / w0)
  end
  T.ok(worst < 1e-8, "rkf45: omega(phi) is the energy integral's at every sample (worst " .. worst .. ")")
  T.near(hr:at(period).phi, 2 * pi, 1e-7, "rkf45: one revolution takes the integral of dphi/omega")
  T.ok(hr:info().steps > 0, "and it stepped")
end

---------------------------------------------------------------- series
do
  local s = camdyn.series{columns = {t = {0, 1, 2, 3, 4}, x = {0, 1, 0, -1, 0}, y = {5, 6, 7, 8, 9}}, order = {"t", "x", "y"},
    units = {t = "s", x = "m"}, eval = function(t) return {t = t, x = math.sin(t * pi / 2), y = 5 + t} end}
  T.eq(table.concat(s:channels(), ","), "t,x,y", "series:channels() in order")
  local lo, at = s:min("x")
  T.near(lo, -1, 1e-12, "series:min with an evaluator: sin's minimum")
  T.near(at, 3, 1e-6, "at t = 3")
  local a, b = s:range("y")
  T.eq(a, 5, "series:range: the smallest sample")
  T.eq(b, 9, "and the largest")
  -- a cam's s-v-a-j: the cycloidal rise's smallest acceleration is -2 pi h w^2 / beta^2 at u = 3/4
  local cyc = camdyn.cam.segments{base_radius = 15 * mm, {"rise", 90 * deg, lift = 8 * mm, law = "cycloidal"},
    {"dwell", 90 * deg}, {"return", 90 * deg, law = "cycloidal"}, {"dwell", 90 * deg}}
  local sv = cyc:svaj{speed = 1000 * rpm}
  local amin = sv:min("a")
  T.near(amin, -2 * pi * 8 * mm * (1000 * rpm) ^ 2 / (pi / 2) ^ 2, 1e-6 * math.abs(amin), "svaj's min of a in closed form")
end

---------------------------------------------------------------- res:channels
do
  local res = camdyn.sweep{model = train, vary = {speed = {1000 * rpm, 2000 * rpm}},
    run = function(p) return {speed = p.speed, revolutions = 0.5} end, measure = {"max:valve.z", "min:contact.force"}}
  T.eq(table.concat(res:channels(), ","), "speed,max:valve.z,min:contact.force", "res:channels(): parameters then measures")
  T.near(res[2]["max:valve.z"], 2 * 1.5 * e, 1e-12, "a row's measure: the valve's lift 2 k e")
end

---------------------------------------------------------------- files in other units
do
  local dir = os.tmpname()
  local function write(text)
    local f = assert(io.open(dir, "w"))
    f:write(text)
    f:close()
    return dir
  end
  local pts = {}
  for a = 0, 350, 10 do pts[#pts + 1] = {a, e * (1 - math.cos(a * deg))} end
  local function file_in(af, lf)
    local l = {}
    for _, p in ipairs(pts) do l[#l + 1] = string.format("%.17g, %.17g", p[1] * deg / af, p[2] / lf) end
    return write(table.concat(l, "\n") .. "\n")
  end
  local ref = camdyn.cam.table{file = file_in(deg, mm), angle = "deg", lift = "mm", base_radius = 15 * mm}
  for _, case in ipairs{{"rad", 1, "cm", 0.01}, {"deg", deg, "um", 1e-6}, {"deg", deg, "in", 0.0254}} do
    local c = camdyn.cam.table{file = file_in(case[2], case[4]), angle = case[1], lift = case[3], base_radius = 15 * mm}
    for _, a in ipairs{0, 45, 123.4, 300} do
      T.near(c:eval(a * deg), ref:eval(a * deg), 1e-14, string.format("a table in %s and %s at %g deg", case[1], case[3], a))
    end
  end
  -- a pressure file in psi: 1 psi = 6894.757 Pa (0.45359237 kg g0 per (0.0254 m)^2)
  local psi = 0.45359237 * 9.80665 / 0.0254 ^ 2
  local A = pi * (15 * mm) ^ 2
  local F = camdyn.gas_force{file = write("0, 100\n180, 50\n360, 20\n540, 20\n720, 100\n"), angle = "deg",
    pressure = "psi", area = A}
  T.near(F(45 * deg), 75 * psi * A, 1e-9 * 75 * psi * A, "a pressure file in psi: 75 psi at 90 deg crank")
  os.remove(dir)
end

---------------------------------------------------------------- cam:check's velocity jump
-- s = u (the polynomial meeting s' = 1 at both ends) next to dwells: y' jumps by h / beta at both ends
do
  local lin = camdyn.law("poly", {0, 1, 0}, {1, 1, 0})
  local c = camdyn.cam.segments{base_radius = 20 * mm, {"rise", 90 * deg, lift = 6 * mm, law = lin}, {"dwell", 90 * deg},
    {"return", 90 * deg, law = lin}, {"dwell", 90 * deg}}
  local r = c:check()
  local v = {}
  for _, jp in ipairs(r.jumps) do if jp.what == "velocity" then v[#v + 1] = jp end end
  T.eq(#v, 4, "a linear rise and return next to dwells: four velocity jumps")
  T.near(v[1] and v[1].angle or -1, 0, 1e-12, "the first at 0")
  T.near(v[1] and (v[1].right - v[1].left) or 0, 6 * mm / (90 * deg), 1e-12, "by h / beta")
  T.ok(r.infinite_jerk, "and that is infinite jerk")
end

---------------------------------------------------------------- plots in cm, um, ms
do
  -- the same curve in mm, cm and um: its dots the same, its y ticks scaled by 10 and 1000
  local function plot(unit) return h:plot{"valve.z", unit = unit, text = true, width = 60, height = 6, colour = false} end
  local function ticks(p)
    local t = {}
    for v in p:gmatch("\n%s*([%d.]+)┤") do t[#t + 1] = tonumber(v) end
    return t
  end
  local function dots(p)   -- the braille cells, row by row
    local rows = {}
    for line in p:gmatch("[^\n]+") do
      local r = {}
      for ch in line:gmatch("\226[\160-\163][\128-\191]") do r[#r + 1] = ch end
      rows[#rows + 1] = table.concat(r)
    end
    return table.concat(rows, "\n")
  end
  local pmm, pcm, pum = plot("mm"), plot("cm"), plot("um")
  T.ok(pcm:find("valve.z [cm]", 1, true) and pum:find("valve.z [um]", 1, true), "the axes name cm and um:\n" .. pcm .. pum)
  T.ok(#dots(pmm) > 100, "the plot has a curve")
  T.eq(dots(pcm), dots(pmm), "the curve in cm is the one in mm")
  T.eq(dots(pum), dots(pmm), "and in um")
  local tm, tc, tu = ticks(pmm), ticks(pcm), ticks(pum)
  T.ok(#tm >= 2 and #tm == #tc and #tm == #tu, "as many ticks in each: " .. #tm .. " " .. #tc .. " " .. #tu)
  for i = 1, #tm do
    T.near(tc[i] or 0, tm[i] / 10, 1e-9, "a tick in cm is a tenth of the mm one")
    T.near(tu[i] or 0, tm[i] * 1000, 1e-6, "a tick in um is a thousand times it")
  end
  local pm = h:plot{"valve.z", unit = "ms", text = true, width = 60, height = 6, colour = false}
  T.ok(pm:find("t [ms]", 1, true) and pm:find("20", 1, true), "time in ms: one revolution at 3000 rpm is 20 ms:\n" .. pm)
end

---------------------------------------------------------------- options used nowhere else
-- a series' title is its summary's; a Lua-function cam under a roller: tan(pa) = y' / (Rb + rf + y)
T.ok(tostring(camdyn.series{columns = {t = {0, 1}, x = {0, 1}}, order = {"t", "x"}, title = "Bench run 7"})
  :find("^series  Bench run 7,"), "camdyn.series{title}: the summary's first line")
do
  local fc = camdyn.cam.fn{lift = function(p) return e * (1 - math.cos(p)) end, base_radius = 15 * mm,
    follower = {kind = "roller", radius = 5 * mm}}
  for _, a in ipairs{30, 90, 200} do
    local phi = a * deg
    T.near(fc:pressure_angle(phi), math.atan(e * math.sin(phi) / (20 * mm + e * (1 - math.cos(phi)))), 1e-6,
      "camdyn.cam.fn{follower = roller}: the pressure angle at " .. a .. " deg")
  end
end
-- a window needs a display: refused by name without one
do
  local p = io.popen(string.format("env -u DISPLAY -u WAYLAND_DISPLAY %q -e %q 2>&1", arg[-1],
    "local s = camdyn.series{columns = {t = {0, 1}, x = {0, 1}}, order = {'t', 'x'}} print(pcall(s.plot, s, {'x', window = true}))"))
  local out = p:read("a")
  p:close()
  T.ok(out:find("window = true needs a display (DISPLAY is not set)", 1, true) or out:find("gnuplot is not installed", 1, true),
    "h:plot{window = true} without a display says so: " .. out)
end

---------------------------------------------------------------- help's topics
for _, topic in ipairs{"shard", "contact_lost", "measure", "energy", "units"} do
  local text = internal.help.text(topic)
  T.ok(not text:find("^help: nothing"), "help('" .. topic .. "') has an entry")
  T.ok(text:lower():find(topic:gsub("_", "[_ ]"):lower()), "and it is about " .. topic .. ":\n" .. text:sub(1, 200))
end
T.done()
