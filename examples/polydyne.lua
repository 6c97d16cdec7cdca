-- A cam designed for its speed (polydyne). The paper's train with a flexible
-- rocker (link 2e6 N/m): the valve should lift 15 mm along poly4567 over
-- 120 deg and come back over 120. A plain cam (the valve's lift over the
-- rocker ratio) lets the link's stretch and the valve's inertia pull the valve
-- off the wanted motion; the polydyne cam, designed for 3000 rpm, adds what
-- the link needs, z (1 + c/k) + m2 ω² z''/k, and takes up the link's preload
-- deflection on a 30° rise before the valve lifts. At its speed the valve
-- follows the wanted motion many times closer; away from it, less so.
-- Last, the same with poly456789, the valve law whose fourth derivative is
-- zero at its ends too: the cam's acceleration then no longer jumps where
-- the valve lifts off and seats.
-- camdyn -i examples/polydyne.lua keeps cam, design and the trains.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local train = camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
  cam_inertia = 1.0e-3, tappet_mass = 0.080, rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}}
local link = {stiffness = 2e6}
local valve = {{"dwell", 60 * deg}, {"rise", 120 * deg, lift = 15 * mm, law = "poly4567"},
  {"return", 120 * deg, law = "poly4567"}, {"dwell", 60 * deg}}

cam, design = camdyn.cam.polydyne{train = train:compliant{link = link}, speed = 3000 * rpm, valve = valve}
print(cam)
print(string.format("take-up: %.3f mm over %.0f° (the link's deflection under the %.0f N preload)",
  design.take_up_lift / mm, design.take_up / deg, 30e3 * 8 * mm - 0.1 * 9.81))

-- the plain cam of the same valve law: the valve's program over the ratio
local function plain_cam(v)
  local plain = {base_radius = 15 * mm}
  for i, s in ipairs(v) do plain[i] = {s[1], s[2], lift = s.lift and s.lift / 1.5, law = s.law} end
  return camdyn.cam.segments(plain)
end
plain_train = train:with{cam = plain_cam(valve)}:compliant{link = link}
poly_train = design.train

print(string.format("\n%6s  %16s  %16s  %7s", "speed", "plain cam", "polydyne", "closer"))
print(string.format("%6s  %16s  %16s  %7s", "rpm", "max |z - z_w| mm", "max |z - z_w| mm", "x"))
for _, w in ipairs{1500, 2000, 2500, 3000, 3500} do
  local dp = camdyn.deviation(plain_train:run{speed = w * rpm, revolutions = 2}, design.valve)
  local dd = design.deviation(poly_train:run{speed = w * rpm, revolutions = 2})
  print(string.format("%6d  %16.4f  %16.4f  %7.1f", w, dp / mm, dd / mm, dp / dd))
  if w == 3000 then assert(dp / dd >= 10, "at the design speed the polydyne is at least 10x closer") end
end

-- at the design speed: how far the valve is off the wanted lift, through the revolution
local s = design.series(poly_train:run{speed = 3000 * rpm, revolutions = 1})
s:plot{"valve.off", x = "phi", unit = "mm", height = 8, title = "polydyne at 3000 rpm: z - z_w"}

-- the smoother valve law. The cam's acceleration holds the valve's fourth
-- derivative, 840 at poly4567's ends and 0 at poly456789's: cam:check() finds
-- poly4567's jumps where the valve lifts off and seats, none on poly456789.
valve9 = {{"dwell", 60 * deg}, {"rise", 120 * deg, lift = 15 * mm, law = "poly456789"},
  {"return", 120 * deg, law = "poly456789"}, {"dwell", 60 * deg}}
cam9, design9 = camdyn.cam.polydyne{train = train:compliant{link = link}, speed = 3000 * rpm, valve = valve9}
local function pad(s, n) return s .. string.rep(" ", n - utf8.len(s)) end   -- "°" is two bytes
assert(#cam9:check().jumps == 0, "poly456789: the cam's acceleration is continuous")
print("\nat 3000 rpm, max |z - z_w| mm:")
print("valve law   cam's acceleration jumps    Ca   plain cam   polydyne")
for _, v in ipairs{{"poly4567", valve, cam, design}, {"poly456789", valve9, cam9, design9}} do
  local name, vv, c, d = v[1], v[2], v[3], v[4]
  local at = {}
  for _, j in ipairs(c:check().jumps) do at[#at + 1] = string.format("%.0f°", j.angle / deg) end
  local _, ca = camdyn.law(name):peaks()
  local dp = camdyn.deviation(train:with{cam = plain_cam(vv)}:compliant{link = link}:run{speed = 3000 * rpm,
    revolutions = 2}, d.valve)
  local dd = d.deviation(d.train:run{speed = 3000 * rpm, revolutions = 2})
  print(string.format("%s %s %5.2f  %10.4f %10.4f", pad(name, 11),
    pad(#at > 0 and "at " .. table.concat(at, " and ") or "none", 24), ca, dp / mm, dd / mm))
end
-- Smoother, but not closer here: the jump rings the valve on its link by only
-- about 840 H (w/w_n)^4 / beta^4 = 0.02 um (the link's w_n is 14 times the
-- design speed), while poly456789's 25 % higher peak acceleration (Ca) loads
-- the cam contact harder, and the contact's compliance, which the polydyne
-- leaves out, is what the residual is. The degree-9 law pays on soft links,
-- short events and high design speeds (docs/reference.md, camdyn.cam.polydyne).
