-- Cams through the Lua API: constructors, geometry, tables and functions,
-- and the errors bad input gets.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local mm, deg, pi = camdyn.units.mm, camdyn.units.deg, math.pi

-- laws
local names = camdyn.laws()
T.eq(#names, 7, "seven named laws")
local cyc = camdyn.law("cycloidal")
local s, v, a, j = cyc:eval(0.25)
T.near(s, 0.25 - 1 / (2 * pi), 1e-15, "cycloidal s(1/4)")
T.near(a, 2 * pi, 1e-12, "cycloidal s''(1/4)")
-- the peak coefficients (the largest |s'|, |s''|, |s'''|) in closed form:
-- harmonic pi^k / 2; cycloidal 2, 2 pi, 4 pi^2; modified trapezoid 2,
-- 8 pi / (pi + 2) and 4 pi times that; modified sine 4 pi / (pi + 4),
-- 4 pi^2 / (pi + 4), 16 pi^3 / (pi + 4); 3-4-5: 15/8, 10/sqrt(3), 60;
-- 4-5-6-7: 35/16, s'' where 5 u^2 - 5 u + 1 = 0, and |s'''(1/2)| = 52.5;
-- 4-5-6-7-8-9 (s' = 630 u^4 (1 - u)^4, t = u - 1/2): 630/256, 5040 t (1/4 - t^2)^3
-- at t^2 = 1/28, and |s'''(1/2)| = 5040/64
local u7 = (5 - math.sqrt(5)) / 10
local t9 = 1 / math.sqrt(28)
local peaks = {harmonic = {pi / 2, pi ^ 2 / 2, pi ^ 3 / 2}, cycloidal = {2, 2 * pi, 4 * pi ^ 2},
  modtrap = {2, 8 * pi / (pi + 2), 32 * pi ^ 2 / (pi + 2)},
  modsine = {4 * pi / (pi + 4), 4 * pi ^ 2 / (pi + 4), 16 * pi ^ 3 / (pi + 4)},
  poly345 = {15 / 8, 10 / math.sqrt(3), 60},
  poly4567 = {35 / 16, 420 * u7 ^ 2 - 1680 * u7 ^ 3 + 2100 * u7 ^ 4 - 840 * u7 ^ 5, 52.5},
  poly456789 = {630 / 256, 5040 * t9 * (0.25 - t9 ^ 2) ^ 3, 5040 / 64}}
for name, want in pairs(peaks) do
  local got = {camdyn.law(name):peaks()}
  for i, what in ipairs{"Cv", "Ca", "Cj"} do
    -- (the kernel samples 20001 points: a peak inside is found within 1e-7)
    T.near(got[i], want[i], 1e-7 * want[i], name .. " " .. what .. " in closed form")
  end
end
local p = camdyn.law("poly", {0, 0, 0}, {1, 0, 0})
local c = p:coefficients()
T.near(c[4], 10, 1e-9, "poly from conditions: 10 u^3")
T.near(c[5], -15, 1e-9, "-15 u^4")
T.near(c[6], 6, 1e-9, "6 u^5")
-- five conditions at each end: the 4-5-6-7-8-9 polynomial, the named law
local c9, n9 = camdyn.law("poly", {0, 0, 0, 0, 0}, {1, 0, 0, 0, 0}):coefficients(), camdyn.law("poly456789"):coefficients()
for i, want in ipairs{0, 0, 0, 0, 0, 126, -420, 540, -315, 70} do
  T.near(c9[i], want, 1e-9, "poly from five conditions: a" .. (i - 1))
  T.near(n9[i], want, 1e-9, "poly456789: a" .. (i - 1))
end
T.raises(function() camdyn.law("poly", {0, 0, 0, 0, 0, 0}, {1}) end, "camdyn.law", "1 to 5 values (got 6)")
T.raises(function() camdyn.law("sinus") end, "camdyn.law", "unknown law 'sinus'", "cycloidal")
T.raises(function() camdyn.law("poly", {0.5}, {1}) end, "s(0) = 0")
T.raises(function() cyc:eval(1.5) end, "law:eval", "[0, 1]")

-- eccentric
local ecc = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local y = ecc:eval(pi / 3)
T.near(y, 5 * mm * (1 - math.cos(pi / 3)), 1e-15, "flat follower: e (1 - cos phi)")
T.near(ecc:curvature_radius(1.0), 20 * mm, 1e-15, "disc curvature is R")
T.ok(tostring(ecc):find("eccentric disc R 20.0 mm"), "tostring(cam) summarizes")
local roller = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm,
  follower = {kind = "roller", radius = 10 * mm, offset = 2 * mm}}
T.near(roller:curvature_radius(2.0), 20 * mm, 1e-9, "roller on a disc: surface radius R")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 25 * mm} end,
  "camdyn.cam.eccentric: eccentricity must be smaller than radius (got 0.025 >= 0.02)")
T.raises(function() camdyn.cam.eccentric{radius = -1, eccentricity = 1 * mm} end, "radius must be > 0 (got -1)")
T.raises(function() camdyn.cam.eccentric{radius = 0 / 0, eccentricity = 1 * mm} end, "radius must be finite")
T.raises(function() camdyn.cam.eccentric{radius = 1 / 0, eccentricity = 1 * mm} end, "radius must be finite")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm} end, "eccentricity is required")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = "pointy"} end,
  "unknown follower kind 'pointy'", "roller")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = "roller"} end,
  "needs its radius")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = {kind = "roller", radius = -2}} end,
  "follower.radius must be > 0")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, colour = "red"} end,
  "unknown option 'colour'", "eccentricity")

-- segments
local seg = camdyn.cam.segments{base_radius = 30 * mm, follower = "knife",
  {"rise", 90 * deg, lift = 10 * mm, law = "cycloidal"}, {"dwell", 60 * deg},
  {"return", 90 * deg, law = camdyn.law("poly345")}, {"dwell", 120 * deg}}
T.near(seg:eval(45 * deg), 5 * mm, 1e-15, "half way up a cycloidal rise")
T.near(seg:eval(195 * deg), 5 * mm, 1e-15, "half way down a 3-4-5 return")
T.near(seg:eval(300 * deg), 0, 1e-15, "back on the base circle")
local chk = seg:check()
T.eq(#chk.jumps, 0, "cycloidal and 3-4-5 join dwells smoothly")
T.eq(chk.infinite_jerk, false, "no infinite jerk")
T.near(chk.max_lift, 10 * mm, 1e-12, "max lift")
-- knife pressure angle closed form at mid-rise: atan(y' / (Rb + y))
T.near(seg:pressure_angle(45 * deg), math.atan((2 * 10 * mm / (pi / 2)) / (30 * mm + 5 * mm)), 1e-12,
  "pressure angle at mid-rise")
T.near(chk.max_pressure_angle, seg:pressure_angle(chk.max_pressure_angle_at), 1e-12, "max pressure angle is where it says")
local harm = camdyn.cam.segments{base_radius = 30 * mm,
  {"rise", 90 * deg, lift = 10 * mm, law = "harmonic"}, {"dwell", 90 * deg},
  {"return", 90 * deg, law = "harmonic"}, {"dwell", 90 * deg}}
local hc = harm:check()
T.eq(#hc.jumps, 4, "harmonic rise and return next to dwells: acceleration jumps at all four ends")
for _, jp in ipairs(hc.jumps) do T.eq(jp.what, "acceleration", "what jumps") end
-- hand value: s''(0) of the harmonic law is pi^2/2, so y'' jumps by h pi^2 / (2 beta^2)
T.near(hc.jumps[1].right - hc.jumps[1].left, 10 * mm * pi ^ 2 / 2 / (pi / 2) ^ 2, 1e-12, "size of the jump at 0")
T.eq(hc.infinite_jerk, true, "infinite jerk is flagged")
-- laws that start and end at rest join dwells without jumps (round-off in a
-- solved polynomial is not a jump)
for _, law in ipairs{"poly345", "poly4567", "poly456789", "modtrap", "modsine"} do
  local c = camdyn.cam.segments{base_radius = 30 * mm, {"rise", 90 * deg, lift = 10 * mm, law = law},
    {"dwell", 90 * deg}, {"return", 90 * deg, law = law}, {"dwell", 90 * deg}}
  T.eq(#c:check().jumps, 0, law .. " has no jumps")
end
-- a program that never comes back down is refused (issue 9, item 5): see the end of this file
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"rise", 90 * deg, lift = 10 * mm}, {"dwell", 180 * deg}} end,
  "camdyn.cam.segments", "add up to 2*pi", "270")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"rise", 180 * deg}, {"return", 180 * deg}} end,
  "a rise needs lift")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"rise", 180 * deg, lift = -1}, {"return", 180 * deg}} end,
  "lift > 0")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"climb", 360 * deg}} end, "unknown kind 'climb'")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"rise", 180 * deg, lift = 1 * mm, law = "fast"}, {"return", 180 * deg}} end,
  "unknown law 'fast'")
T.raises(function() camdyn.cam.segments{base_radius = 0, {"dwell", 360 * deg}} end, "base_radius must be > 0")

-- table and fn cams reproduce a known function
local e = 5 * mm
local angles, lifts = {}, {}
for i = 0, 71 do angles[#angles + 1] = i * 5 * deg; lifts[#lifts + 1] = e * (1 - math.cos(i * 5 * deg)) end
local tab = camdyn.cam.table{angle = angles, lift = lifts, base_radius = 15 * mm}
local worst = 0
for i = 0, 359 do
  local phi = (i + 0.5) * deg
  worst = math.max(worst, math.abs(tab:eval(phi) - e * (1 - math.cos(phi))))
end
T.ok(worst < 1e-7, "table cam within 1e-7 m of the sampled function (got " .. worst .. ")")
local fcam = camdyn.cam.fn{lift = function(phi) return e * (1 - math.cos(phi)) end, samples = 360, base_radius = 15 * mm}
local _, y1, y2 = fcam:eval(1.0)
T.near(y1, e * math.sin(1.0), 1e-8, "fn cam y'")
T.near(y2, e * math.cos(1.0), 1e-6, "fn cam y''")
T.raises(function() camdyn.cam.table{angle = {0, 1, 2}, lift = {0, 1, 2}, base_radius = 1} end, "at least 4 points")
T.raises(function() camdyn.cam.table{angle = {0, 1, 2, 3}, lift = {0, 1, 2}, base_radius = 1} end, "same length")
T.raises(function() camdyn.cam.table{angle = {0, 2, 1, 3}, lift = {0, 0, 0, 0}, base_radius = 1} end, "strictly increasing")
T.raises(function() camdyn.cam.table{angle = {0, 1, 2, 7}, lift = {0, 0, 0, 0}, base_radius = 1} end, "[0, 2*pi)")
T.raises(function() camdyn.cam.table{angle = {0, 1, 2, 3}, lift = {0, 0 / 0, 0, 0}, base_radius = 1} end, "lift[2] must be finite")
T.raises(function() camdyn.cam.fn{lift = function(phi) if phi > 1 then error("boom") end return 0 end, base_radius = 1} end,
  "the lift function failed at phi = ", "boom")
T.raises(function() camdyn.cam.fn{lift = function(phi) return "high" end, base_radius = 1} end, "returned string at phi = 0")
T.raises(function() camdyn.cam.fn{lift = function(phi) return 0 end, samples = 3, base_radius = 1} end, "samples must be")
T.raises(function() camdyn.cam.fn{lift = function(phi) return 0 end, samples = 1e9, base_radius = 1} end, "samples must be")

-- an oscillating (rocker-arm) follower: the program's lift is the arm's swing
local osc = camdyn.cam.segments{base_radius = 30 * mm,
  follower = {kind = "oscillating", pivot = {60 * mm, 40 * mm}, arm = 50 * mm, radius = 8 * mm},
  {"rise", 90 * deg, lift = 15 * deg}, {"dwell", 60 * deg}, {"return", 90 * deg}, {"dwell", 120 * deg}}
T.ok(tostring(osc):find("oscillating (arm 50.0 mm", 1, true) and tostring(osc):find("swing 15.0°", 1, true),
  "tostring(cam) describes the oscillating follower")
local oi = osc:info().follower
T.eq(oi.kind, "oscillating", "info: kind")
T.eq(oi.arm, 50 * mm, "info: arm")
-- on the base circle the surface point is Rb from the shaft
local sp = osc:surface(360)[300]
T.near(math.sqrt(sp[1] ^ 2 + sp[2] ^ 2), 30 * mm, 1e-12, "oscillating: base circle in the dwell")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, follower = "oscillating", {"dwell", 2 * pi}} end,
  "needs its geometry")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, follower = {kind = "oscillating", arm = 0.05},
  {"dwell", 2 * pi}} end, "follower.pivot must be {x, y}")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, follower = {kind = "oscillating", pivot = {0.06, 0.04}},
  {"dwell", 2 * pi}} end, "arm is required")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm,
  follower = {kind = "oscillating", pivot = {0.5, 0}, arm = 0.05}, {"dwell", 2 * pi}} end, "cannot put the roller on the base circle")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, follower = {kind = "knife", arm = 0.05},
  {"dwell", 2 * pi}} end, "pivot and arm belong to an oscillating follower")
T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm,
  follower = {kind = "oscillating", pivot = {0.06, 0.04}, arm = 0.05}} end, "needs a cam given by its motion program")
T.raises(function() camdyn.valvetrain{cam = osc, rocker = {l1 = 0.03, l2 = 0.045}, spring = {stiffness = 1e4}} end,
  "needs a translating tappet")

-- surface and profile file
local pts = ecc:surface(36)
T.eq(#pts, 36, "surface(n) gives n points")
for _, q in ipairs(pts) do T.near(math.sqrt(q[1] ^ 2 + (q[2] + e) ^ 2), 20 * mm, 1e-12, "surface on the disc") end
local path = os.tmpname()
T.eq(ecc:write_profile(path, 10), path, "write_profile returns the path")
local text = io.open(path):read("a")
T.ok(text:match("^phi %[rad%],x %[m%],y %[m%]\n"), "profile header")
local rows = 0
for _ in text:gmatch("\n") do rows = rows + 1 end
T.eq(rows, 11, "header + 10 rows")
os.remove(path)
T.raises(function() ecc:write_profile("/nonexistent/dir/p.csv") end, "cam:write_profile", "cannot write")
T.raises(function() ecc:eval("x") end, "cam:eval", "phi must be a number")
-- s-v-a-j of the disc at 3000 rpm: y = e (1 - cos wt), so a = e w^2 cos wt, j = -e w^3 sin wt
local w = 3000 * camdyn.units.rpm
local svaj = ecc:svaj{speed = w, samples = 100}
T.eq(#svaj, 101, "n intervals, n + 1 samples")
local amax, tam = svaj:max("a")
T.near(amax, e * w ^ 2, 1e-9, "peak acceleration e w^2")
local jmax, tj = svaj:max("j")
T.near(jmax, e * w ^ 3, 1e-6 * e * w ^ 3, "peak jerk e w^3 (between samples)")
T.near(tj, 1.5 * math.pi / w, 1e-8, "at phi = 3 pi / 2")
T.near(svaj:at(0.001).v, e * w * math.sin(w * 0.001), 1e-12, "v(t) exact between samples")
T.raises(function() ecc:svaj{speed = -1} end, "cam:svaj: speed must be a number > 0")
T.raises(function() ecc:svaj{speed = 1, step = 2} end, "unknown option 'step'")
T.raises(function() svaj:get("x") end, "series:get: unknown channel 'x'")
-- Impossible programs fail naming the segment (issue 9, item 5).
T.raises(function() camdyn.cam.segments{base_radius = 15 * mm, {"rise", 90 * deg, lift = 5 * mm}, {"dwell", 90 * deg},
  {"return", 90 * deg, lift = 8 * mm}, {"dwell", 90 * deg}} end,
  "camdyn.cam.segments: segment 3: the return's lift 0.008 m is more than the 0.005 m reached", "below its base circle")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm,
  {"rise", 90 * deg, lift = 10 * mm, law = "cycloidal"}, {"dwell", 270 * deg}} end,
  "the program ends at lift 0.01 m, not 0: segment 2 (dwell, the last)", "must close")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm, {"rise", 90 * deg, lift = 10 * mm},
  {"return", 90 * deg, lift = 4 * mm}, {"dwell", 180 * deg}} end, "ends at lift 0.006 m", "segment 3")
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm,
  follower = {kind = "oscillating", pivot = {60 * mm, 40 * mm}, arm = 50 * mm},
  {"rise", 90 * deg, lift = 10 * deg}, {"return", 90 * deg, lift = 12 * deg}, {"dwell", 180 * deg}} end,
  "segment 2: the return's lift 0.20944 rad is more than the 0.174533 rad reached")
-- a user's polynomial that starts downwards dips below the base circle
T.raises(function() camdyn.cam.segments{base_radius = 30 * mm,
  {"rise", 180 * deg, lift = 10 * mm, law = camdyn.law("poly", {0, -3}, {1, 0})}, {"return", 180 * deg}} end,
  "segment 1 (rise, law 'poly(2,2)')", "below the base circle")
-- partial returns that add up close the program, rounding and all
local steps = camdyn.cam.segments{base_radius = 30 * mm, {"rise", 90 * deg, lift = 0.3 * mm},
  {"return", 45 * deg, lift = 0.1 * mm}, {"dwell", 45 * deg}, {"return", 90 * deg, lift = 0.2 * mm}, {"dwell", 90 * deg}}
T.eq(steps:eval(2 * pi - 1e-9), 0, "0.3 - 0.1 - 0.2 mm closes exactly")
T.eq(#steps:check().jumps, 0, "and has no lift jump where the revolution closes")
T.near(steps:eval(150 * deg), 0.2 * mm, 1e-18, "the partial return's level")
-- An oscillating follower's s-v-a-j is the arm's swing: rad, rad/s, rad/s², rad/s³ (issue 9, item 6).
do
  local arm = camdyn.cam.segments{base_radius = 30 * mm,
    follower = {kind = "oscillating", pivot = {60 * mm, 40 * mm}, arm = 50 * mm, radius = 8 * mm},
    {"rise", 90 * deg, lift = 15 * deg}, {"dwell", 60 * deg}, {"return", 90 * deg}, {"dwell", 120 * deg}}
  local sv = arm:svaj{speed = 100}
  T.eq(sv:unit("s"), "rad", "swing in rad")
  T.eq(sv:unit("v"), "rad/s", "angular velocity")
  T.eq(sv:unit("a"), "rad/s^2", "angular acceleration")
  T.eq(sv:unit("j"), "rad/s^3", "angular jerk")
  T.near(sv:max("s"), 15 * deg, 1e-12, "the swing's maximum is the program's 15°")
  local txt = sv:plot{"s", "v", text = true, ascii = true, width = 80}
  T.ok(txt:find("[rad]", 1, true) and txt:find("[rad/s]", 1, true) and not txt:find("[m]", 1, true)
    and not txt:find("[m/s]", 1, true),
    "the plot's labels say rad and rad/s")
  T.eq(ecc:svaj{speed = 100}:unit("a"), "m/s^2", "a translating follower stays in m")
end
T.done()
