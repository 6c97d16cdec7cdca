-- Values as the REPL prints them (lua/labels.lua, lua/format.lua): round-off
-- shows as 0, relative to the quantity's scale (issue 19.12), and only
-- round-off: a small true value keeps its digits.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}

-- cam:eval at 90 deg: y'' = e cos(pi/2) is 0 exactly; the double is 3e-19 m
local y, y1, y2, y3 = cam:eval(90 * deg)
T.ok(y2 ~= 0 and math.abs(y2) < 1e-18, "the raw y'' is round-off, not 0 (" .. y2 .. ")")
local label = internal.label_of(y, y1, y2, y3)
T.ok(label and label:find("y'' = 0 mm/rad²", 1, true), "printed as 0: " .. tostring(label))
T.ok(label:find("y = 5.000 mm,  y' = 5.000 mm/rad", 1, true) and label:find("y''' = -5.000 mm/rad³", 1, true),
  "the others as they are: " .. label)
-- a small true value is no round-off: 1e-6 rad past 90 deg, y'' = -e sin(1e-6) = -5e-9 m/rad²
local a, b, c, d = cam:eval(90 * deg + 1e-6)
local small = internal.label_of(a, b, c, d)
T.ok(small:find("y'' = -5.000e-06 mm/rad²", 1, true), "a small true value keeps its digits: " .. small)

-- train:state: tappet.a = y'' w^2 and valve.a are 0 at 90 deg, the rest as computed
local st = train:state(90 * deg, 3000 * rpm)
T.ok(st["tappet.a"] ~= 0 and math.abs(st["tappet.a"]) < 1e-12, "raw tappet.a is round-off (" .. st["tappet.a"] .. ")")
local text = tostring(st)
T.ok(text:find("tappet.a%s+0 m/s²"), "state: tappet.a prints 0\n" .. text)
T.ok(text:find("valve.a%s+0 m/s²"), "state: valve.a prints 0\n" .. text)
T.ok(text:find("contact.force%s+696.8 N"), "N = B y'' w^2 + G3 + r c (z + b) - r G5 = 696.8 N at 90 deg\n" .. text)
T.ok(st["tappet.a"] ~= 0, "the table's values stay as computed (only the print cleans)")
-- and a history's h:at_angle, against the run's own scale of each channel
local h = train:run{speed = 3000 * rpm, revolutions = 1}
local at = tostring(h:at_angle(90 * deg))
T.ok(at:find("tappet.a%s+0 m/s²"), "h:at_angle: tappet.a prints 0\n" .. at)
T.ok(at:find("tappet.j%s+%-155031 m/s³"), "y''' w^3 = -5 mm x 314.16^3 = -155031 m/s³\n" .. at)
-- every printed line fits 80 columns
for line in at:gmatch("[^\n]+") do T.ok(utf8.len(line) <= 80, "fits 80: " .. line) end
-- explain's instant by hand at 90 deg
local ex = train:explain{step = 6, phi = 90 * deg, text = true}
T.ok(ex:find("y'' = 0 mm/rad²", 1, true) and ex:find("ÿ = 0 × 314.2² + 0.005000 × 0 = 0 m/s²", 1, true),
  "explain's numbers: round-off as 0\n" .. ex)
-- the rule itself: below 1e-12 of the scale, and only with a scale
local fmt = internal.fmt
T.eq(fmt.clean(3e-19, 5e-3), 0, "3e-19 of 5e-3 is round-off")
T.eq(fmt.clean(1e-14, 5e-3), 1e-14, "1e-14 of 5e-3 (2e-12) is a value")
T.eq(fmt.clean(1e-30, nil), 1e-30, "no scale: kept")
T.eq(fmt.clean(1e-30, 0), 1e-30, "scale 0: kept")
-- issue 19.16: a speed in rad/s that was meant in rpm gets a note, never an error
do
  local fast = train:run{speed = 3000, revolutions = 0.25}
  local text = tostring(fast)
  T.ok(text:find("note: 3000 rad/s = 28648 rpm, 3.9 times the jump speed (7347 rpm):\n    did you mean 3000*rpm?", 1, true),
    "the summary says what 3000 rad/s is (3000 x 60 / 2 pi = 28648 rpm; jump speed 7347 rpm):\n" .. text)
  for line in text:gmatch("[^\n]+") do T.ok(utf8.len(line) <= 80, "fits 80: " .. line) end
  T.ok(not tostring(train:run{speed = 3000 * rpm, revolutions = 0.25}):find("note:", 1, true), "3000*rpm: no note")
  T.ok(not tostring(train:run{speed = 1200, revolutions = 0.25}):find("note:", 1, true),
    "1200 rad/s (1.6 times the jump speed): no note")
  local ct = train:compliant{}
  T.ok(tostring(ct:run{speed = 3000, revolutions = 0.05}):find("did you mean 3000*rpm?", 1, true), "a compliant run too")
  T.ok(not tostring(train:run{torque = 0.5, t_end = 0.01, omega0 = 10}):find("note:", 1, true), "a torque-driven run: none")
end
T.done()
