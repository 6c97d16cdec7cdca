-- The rough edges of issue 9 a new user meets: sequences, summaries, units,
-- help, small API gaps. Each check states the behaviour a user relies on.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}

-- sweep results and series are Lua sequences: #, [i], ipairs
local res = camdyn.sweep{model = train, vary = {speed = camdyn.range(1000 * rpm, 3000 * rpm, 3)},
  run = function(p) return {speed = p.speed, revolutions = 1} end, measure = {"max:valve.z"}}
T.eq(#res, 3, "#res")
T.eq(res[1], res.rows[1], "res[1] is the first row")
T.eq(res[3].speed, 3000 * rpm, "res[3] is the last")
T.eq(res[4], nil, "past the end: nil")
local n = 0
for i, row in ipairs(res) do n = n + 1; T.eq(row.index, i, "ipairs(res) yields the rows in order") end
T.eq(n, 3, "ipairs(res) visits every row")
T.eq(type(res.csv), "function", "methods still work")
local sv = cam:svaj{speed = 3000 * rpm, samples = 8}
T.eq(#sv, 9, "#series")
T.eq(sv[1].t, 0, "series[1] is the first sample, every channel")
T.near(sv[9].phi, 2 * pi, 1e-12, "series[#series] the last")
T.near(sv[3].s, cam:eval(sv[3].phi), 1e-15, "a sample's channels agree")
T.eq(sv[10], nil, "past the end: nil")
n = 0
for i, s in ipairs(sv) do n = n + 1 end
T.eq(n, 9, "ipairs(series) visits every sample")
-- series:ranges, at_angle, slice, as the docs promise
local w = 3000 * rpm
local e = 5 * mm
local sv2 = cam:svaj{speed = w, samples = 100}
local rg = sv2:ranges()
T.near(rg.s[2], 2 * e, 1e-15, "ranges: the lift's largest sample")
T.near(sv2:at_angle(60 * deg).s, e * (1 - math.cos(60 * deg)), 1e-12, "at_angle: exact between samples")
T.near(sv2:at_angle(60 * deg).t, 60 * deg / w, 1e-15, "at the right time")
local part = sv2:slice(0.001, 0.002)
T.eq(part:get("t")[1], 0.001, "slice starts at t0")
T.eq(part:get("t")[#part], 0.002, "and ends at t1")
local dt = part:get("t")
local dup = false
for i = 2, #dt do if dt[i] - dt[i - 1] < 1e-9 then dup = true end end
T.ok(not dup, "no sample a hair from another")
T.near(part:max("a"), sv2:at(0.001).a, 1e-6, "a slice's extremes are its own (a falls over this stretch)")
T.raises(function() sv2:slice(0.002, 0.001) end, "series:slice: give t0 < t1")
-- summaries and explain() fit 80 columns; the constant torque is named; the exact rocker is said
local function widest(text)
  local w = 0
  for line in (text .. "\n"):gmatch("(.-)\n") do w = math.max(w, utf8.len(line)) end
  return w
end
local exact = train:with{rocker = {small_angle = false}, gas_force = 50}
local hd = train:run{torque = 2, omega0 = 3000 * rpm, t_end = 0.01}
local hm = train:run{torque = {stall = 10, no_load_speed = 3200 * rpm}, omega0 = 3000 * rpm, t_end = 0.01}
local prog = camdyn.cam.segments{base_radius = 15 * mm, follower = {kind = "roller", radius = 5 * mm, offset = 2 * mm},
  {"rise", 100 * deg, lift = 10 * mm, law = "harmonic"}, {"dwell", 60 * deg},
  {"return", 100 * deg, law = "modtrap"}, {"dwell", 100 * deg}}
for name, text in pairs{train = tostring(train), exact = tostring(exact), explain = train:explain{text = true},
    explain_exact = exact:explain{text = true}, history = tostring(train:run{speed = 3000 * rpm}),
    dynamic = tostring(hd), motor = tostring(hm), cam = tostring(prog),
    program_train = tostring(camdyn.valvetrain{cam = prog, tappet_mass = 0.1, rocker = {l1 = 30 * mm, l2 = 45 * mm},
      spring = {stiffness = 2e4}})} do
  T.ok(widest(text) <= 80, name .. " fits 80 columns (widest " .. widest(text) .. "):\n" .. text)
end
T.ok(tostring(hd):find("dynamic (torque 2.000 N m,", 1, true), "the constant torque is named: " .. tostring(hd))
T.ok(tostring(hm):find("dynamic (motor 10.00 N m stall, no-load 3200 rpm,", 1, true),
  "a motor drive names its stall torque and no-load speed: " .. tostring(hm))
T.ok(not tostring(hd):find("torque torque", 1, true), "not 'torque torque'")
T.ok(tostring(exact):find("exact", 1, true), "the summary says the exact rocker is used")
T.ok(tostring(train):find("small-angle", 1, true), "and the paper's small-angle rocker")
T.ok(tostring(prog):find("dwell 60.0°", 1, true) and tostring(prog):find("rise 100.0°", 1, true),
  "one precision for angles in a summary")
-- round-off noise next to a real value prints as 0
local a, b = internal.fmt.pair(1.9e-16, 1.571, 4)
T.eq(a, "0", "1.9e-16 next to 1.571 is 0")
T.eq(b, "1.571", "and the other end stays")
T.done()
