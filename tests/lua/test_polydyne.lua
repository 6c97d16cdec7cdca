-- Polydyne cams (issue 23.3): the cam designed for one speed lifts the valve
-- along the wanted motion in the compliant model, ten times closer than a
-- plain cam of the same valve law at that speed and less so away from it;
-- its lift is DESIGN.md's formula; with a valve law of degree 9 (poly456789)
-- its acceleration is continuous where the valve lifts off and seats, with
-- poly4567 it jumps there by the hand-computed amount; bad valve laws and
-- impossible speeds are refused saying why and where.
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

-- poly4567 (s'''' = 840 at u = 0): the cam's acceleration jumps where the valve
-- lifts off (60°) and seats (300°). The cam's law there is p = s + kappa s'',
-- p'' = kappa s'''' at the cam's lift H (1 + c/k) / r, kappa = m2 w^2 / (k beta^2
-- (1 + c/k)): a jump of H m2 w^2 840 / (r k beta^4), m/rad^2, from 0.
local H, beta = 15 * mm, 120 * deg
local jump = H * m2 * w * w * 840 / (r * k * beta ^ 4)
local jumps = cam:check().jumps
T.eq(#jumps, 2, "poly4567: two acceleration jumps")
T.eq(jumps[1].what, "acceleration", "an acceleration jump")
T.near(jumps[1].angle, 60 * deg, 1e-12, "where the valve lifts off")
T.near(jumps[2].angle, 300 * deg, 1e-12, "where it seats")
T.near(jumps[1].right - jumps[1].left, jump, 1e-9 * jump, "poly4567: the jump is H m2 w^2 840 / (r k beta^4)")
T.near(jumps[2].left - jumps[2].right, jump, 1e-9 * jump, "the same where the valve seats")

-- poly456789 (s'''' = 0 at both ends): no jump anywhere, the lift is the formula
-- again, and the valve follows the wanted motion at the design speed >= 10x closer
local valve9 = {{"dwell", 60 * deg}, {"rise", 120 * deg, lift = 15 * mm, law = "poly456789"},
  {"return", 120 * deg, law = "poly456789"}, {"dwell", 60 * deg}}
local cam9, design9 = camdyn.cam.polydyne{train = ct, speed = w, valve = valve9}
local chk9 = cam9:check()
T.eq(#chk9.jumps, 0, "poly456789: the cam's acceleration is continuous where the valve lifts off and seats")
T.eq(chk9.infinite_jerk, false, "and its jerk finite")
for _, a in ipairs{59.9, 60, 60.1, 75, 150, 180, 280, 300} do
  local z, _, z2 = design9.valve:eval(a * deg)
  local want = (z * (1 + c / k) + m2 * w * w * z2 / k + (c * b - G5) / k) / r
  T.near(cam9:eval(a * deg), want, 1e-12, string.format("poly456789 polydyne lift at %g deg is the formula", a))
end
local y60 = {cam9:eval(60 * deg)}
T.near(y60[3], 0, 1e-12, "its acceleration is 0 where the valve lifts off")
-- the same cam from the conditions given by hand (degree 9)
local own = camdyn.law("poly", {0, 0, 0, 0, 0}, {1, 0, 0, 0, 0})
local cam9b = camdyn.cam.polydyne{train = ct, speed = w, valve = {{"dwell", 60 * deg},
  {"rise", 120 * deg, lift = 15 * mm, law = own}, {"return", 120 * deg, law = own}, {"dwell", 60 * deg}}}
T.near(cam9b:eval(100 * deg), cam9:eval(100 * deg), 1e-15, "a degree-9 law from conditions gives the same cam")
local plain9 = {base_radius = 15 * mm}
for i, s in ipairs(valve9) do plain9[i] = {s[1], s[2], lift = s.lift and s.lift / r, law = s.law} end
local pt9 = train:with{cam = camdyn.cam.segments(plain9)}:compliant{link = {stiffness = k}}
local gain9 = {}
for _, rpmv in ipairs{2000, 3000, 3500} do
  local dp = camdyn.deviation(pt9:run{speed = rpmv * rpm, revolutions = 2}, design9.valve)
  local dd = design9.deviation(design9.train:run{speed = rpmv * rpm, revolutions = 2})
  gain9[rpmv] = dp / dd
  print(string.format("poly456789 %d rpm: deviation %.4f mm plain, %.4f mm polydyne (%.1fx)", rpmv, dp / mm,
    dd / mm, dp / dd))
end
T.ok(gain9[3000] >= 10, "poly456789: at the design speed >= 10x closer than on a plain cam")
T.ok(gain9[2000] < gain9[3000] / 2 and gain9[3500] < gain9[3000] / 2, "poly456789: less so away from it")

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
  "valve segment 2 (rise, law 'cycloidal') is not smooth enough", "fourth derivative",
  "use poly456789 (the cam's acceleration continuous where the valve lifts off and seats), or poly4567 " ..
  "(s'''' = 840 at its ends: the cam's acceleration jumps there)", "camdyn.law(\"poly\", {0, 0, 0, 0, 0}, {1, 0, 0, 0, 0})")
-- at poly4567's top z'''' = -840 H / beta^4 bends the cam's nose inwards: on a soft
-- link and a short event that undercuts it where poly456789 (z'''' = 0 there) is a cam
local soft = train:compliant{link = {stiffness = 5e5}}
local function short(law)
  return {{"dwell", 60 * deg}, {"rise", 80 * deg, lift = 8 * mm, law = law}, {"return", 80 * deg, law = law},
    {"dwell", 140 * deg}}
end
T.raises(function() camdyn.cam.polydyne{train = soft, speed = w, valve = short("poly4567")} end,
  "at 3000 rpm the required cam is not a cam: it is undercut from 139")
T.eq(camdyn.cam.polydyne{train = soft, speed = w, valve = short("poly456789")}:check().undercut, false,
  "the poly456789 polydyne is a cam there")
-- a flank too steep for the base circle at low speed as well: a lower speed is not the remedy
local steep = short("poly4567")
T.ok(camdyn.cam.polydyne{train = soft, speed = 2000 * rpm, valve = steep}, "that valve program at 2000 rpm")
T.raises(function() camdyn.cam.polydyne{train = soft, speed = 1000 * rpm, valve = steep} end,
  "at 1000 rpm the required cam is not a cam: it is undercut", "a lower speed will not help",
  "at low speed, z (1 + c/k) / r, is undercut too")
bad({speed = 30000 * rpm}, "at 30000 rpm the required cam is not a cam")
bad({valve = {{"rise", 120 * deg, lift = 15 * mm, law = "poly4567"}, {"return", 120 * deg, law = "poly4567"},
  {"dwell", 120 * deg}}}, "valve must start and end with a dwell")
bad({speed = -1}, "speed must be the design speed > 0")
bad({take_up = 0}, "take_up must be an angle")
bad({spedd = 1}, "unknown option 'spedd'")
bad({train = 3}, "train must be a compliant valvetrain")
T.done()
