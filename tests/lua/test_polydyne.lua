-- Polydyne cams (issue 23.3): the cam designed for one speed lifts the valve
-- along the wanted motion in the compliant model, ten times closer than a
-- plain cam of the same valve law at that speed and less so away from it;
-- its lift is DESIGN.md's formula; bad valve laws and impossible speeds are
-- refused saying why and where.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local train = camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
  cam_inertia = 1.0e-3, tappet_mass = 0.080, rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}}
local k = 2e6
local ct = train:compliant{link = {stiffness = k}}
local valve = {{"dwell", 60 * deg}, {"rise", 120 * deg, lift = 15 * mm, law = "poly4567"},
  {"return", 120 * deg, law = "poly4567"}, {"dwell", 60 * deg}}
local w = 3000 * rpm
local cam, design = camdyn.cam.polydyne{train = ct, speed = w, valve = valve}

-- the lift is y = [z (1 + c/k) + m2 w^2 z'' / k + (c b - G5) / k] / r where the valve is open
local r, c, b, m2, G5 = 1.5, 30e3, 8 * mm, 0.100, 0.100 * 9.81
local vc = design.valve
for _, a in ipairs{61, 90, 150, 180, 230, 299} do
  local z, _, z2 = vc:eval(a * deg)
  local want = (z * (1 + c / k) + m2 * w * w * z2 / k + (c * b - G5) / k) / r
  T.near(cam:eval(a * deg), want, 1e-12, string.format("polydyne lift at %d deg is the formula", a))
end
-- the take-up: y0 = (c b - G5) / (k r) reached as the valve lifts, given back as it seats
local y0 = (c * b - G5) / (k * r)
T.near(design.take_up_lift, y0, 1e-15, "take-up lift")
T.near(cam:eval(60 * deg), y0, 1e-15, "taken up where the valve lifts")
T.near(cam:eval(30 * deg), 0, 0, "on the base circle before the take-up")
T.near(cam:eval(300 * deg), y0, 1e-12, "given back after the valve seats")

-- the plain cam of the same valve law: the valve's lift over the ratio
local plain = {base_radius = 15 * mm}
for i, s in ipairs(valve) do plain[i] = {s[1], s[2], lift = s.lift and s.lift / r, law = s.law} end
local pt = train:with{cam = camdyn.cam.segments(plain)}:compliant{link = {stiffness = k}}
local gain = {}
for _, rpmv in ipairs{2000, 3000, 3500} do
  local hp = pt:run{speed = rpmv * rpm, revolutions = 2}
  local hd = design.train:run{speed = rpmv * rpm, revolutions = 2}
  local dp, dd = camdyn.deviation(hp, vc), design.deviation(hd)
  gain[rpmv] = dp / dd
  print(string.format("%d rpm: deviation %.4f mm plain, %.4f mm polydyne (%.1fx)", rpmv, dp / mm, dd / mm, dp / dd))
end
T.ok(gain[3000] >= 10, "at the design speed the valve follows >= 10x closer than on a plain cam")
T.ok(gain[2000] < gain[3000] / 2 and gain[3500] < gain[3000] / 2, "away from it the advantage shrinks")

-- the rigid model runs it; a rigid train is taken with the compliant model's default link
local hr = design.train:train():run{speed = w, revolutions = 1}
T.near(hr:max("valve.z"), r * cam:check().max_lift, 1e-9, "rigid run on the polydyne cam")
local cam2 = camdyn.cam.polydyne{train = train, speed = w, valve = valve}
T.ok(cam2:eval(180 * deg) < cam:eval(180 * deg), "a stiffer (default) link needs less extra lift")
-- a sweep of the designed train over speed
local res = camdyn.sweep{model = design.train, vary = {speed = {2500 * rpm, 3000 * rpm}},
  run = function(p) return {speed = p.speed, revolutions = 2} end, measure = {"max:valve.z"}}
T.eq(#res, 2, "a sweep over the polydyne train")

-- bad input
local function bad(opts, ...)
  local d = {train = ct, speed = w, valve = valve}
  for kk, v in pairs(opts) do d[kk] = v end
  T.raises(function() camdyn.cam.polydyne(d) end, "camdyn.cam.polydyne", ...)
end
bad({valve = {{"dwell", 60 * deg}, {"rise", 120 * deg, lift = 15 * mm, law = "cycloidal"},
  {"return", 120 * deg, law = "poly4567"}, {"dwell", 60 * deg}}},
  "valve segment 2 (rise, law 'cycloidal') is not smooth enough", "fourth derivative", "use poly4567")
bad({speed = 30000 * rpm}, "at 30000 rpm the required cam is not a cam")
bad({valve = {{"rise", 120 * deg, lift = 15 * mm, law = "poly4567"}, {"return", 120 * deg, law = "poly4567"},
  {"dwell", 120 * deg}}}, "valve must start and end with a dwell")
bad({speed = -1}, "speed must be the design speed > 0")
bad({take_up = 0}, "take_up must be an angle")
bad({spedd = 1}, "unknown option 'spedd'")
bad({train = 3}, "train must be a compliant valvetrain")
T.done()
