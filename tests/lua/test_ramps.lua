-- Ramps in segment programs: the lash taken up at a low, known velocity
-- seats the valve gently (issue 23.1), cam:check() reports each ramp and its
-- lash, rigid and compliant runs and sweeps take ramp cams, and impossible
-- ramps are refused naming the segment.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

-- The paper's train with a 10 mm poly4567 lift over 120 deg (and back over
-- 120), without and with 0.3 mm constant-velocity ramps of 30 deg.
local function program(ramp)
  local s = {base_radius = 15 * mm}
  if ramp then s[#s + 1] = {"ramp", 30 * deg, height = 0.3 * mm, velocity = ramp} end
  s[#s + 1] = {"rise", 120 * deg, lift = 10 * mm, law = "poly4567"}
  s[#s + 1] = {"return", 120 * deg, law = "poly4567"}
  if ramp then s[#s + 1] = {"ramp", 30 * deg, height = 0.3 * mm, velocity = ramp} end
  s[#s + 1] = {"dwell", (ramp and 60 or 120) * deg}
  return camdyn.cam.segments(s)
end
local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
    rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
    spring = {stiffness = 30e3, preload = 8 * mm}}
end
local v = 0.012 * mm / deg
local plain, ramped = train_on(program()), train_on(program(v))

-- the rigid jump speed of the flank (the issue's 3828 rpm): the smallest
-- w = sqrt(L(y) / (-B y'')) over the poly4567 rise's deceleration, y = h s(u),
-- y'' = h s''(u) / beta^2, L = G3 - k (G5 - c (k y + b)); the return mirrors it.
-- Sampled here on the law's polynomial, then narrowed by golden sections.
do
  local kt, h, beta, kk = plain:terms(), 10 * mm, 120 * deg, 1.5
  local function w(u)
    local y = h * (35 * u ^ 4 - 84 * u ^ 5 + 70 * u ^ 6 - 20 * u ^ 7)
    local y2 = h * (420 * u ^ 2 - 1680 * u ^ 3 + 2100 * u ^ 4 - 840 * u ^ 5) / beta ^ 2
    return math.sqrt((kt.G3 - kk * (kt.G5 - 30e3 * (kk * y + 8 * mm))) / (-kt.B * y2))
  end
  local best, ub = math.huge, nil
  for i = 1, 9999 do
    local u = 0.5 + 0.5 * i / 10000
    if w(u) < best then best, ub = w(u), u end
  end
  local a, b = ub - 1e-4, ub + 1e-4
  for _ = 1, 80 do
    local m1, m2 = b - 0.618034 * (b - a), a + 0.618034 * (b - a)
    if w(m1) < w(m2) then b = m2 else a = m1 end
  end
  local wj, at = plain:jump_speed()
  T.near(wj, w((a + b) / 2), 1e-9 * wj, "plain cam's rigid jump speed: the law's closed form (" .. wj / rpm .. " rpm)")
  T.ok(math.abs(at - (a + b) / 2 * beta) < 1e-5 or math.abs(at - (240 * deg - (a + b) / 2 * beta)) < 1e-5,
    "where: in the rise's deceleration or its mirror in the return (" .. at / deg .. " deg)")
end

-- below the jump speed, 0.2 mm lash at the valve: the ramp seats the valve
-- at least twice as gently, at the speed the ramp promises (r y' omega)
local lash = 0.2 * mm
local ratio = 45 / 30
for _, w in ipairs{2000 * rpm, 3000 * rpm} do
  local h0 = plain:compliant{link = {lash = lash}}:run{speed = w, revolutions = 2}
  local h1 = ramped:compliant{link = {lash = lash}}:run{speed = w, revolutions = 2}
  local s0, s1 = h0:measure("seating_velocity"), h1:measure("seating_velocity")
  print(string.format("%.0f rpm: seating %.3f m/s plain, %.3f m/s with the ramp (%.2fx)", w / rpm, s0, s1, s0 / s1))
  T.ok(s0 / s1 >= 2, string.format("%.0f rpm: ramp seats %.2fx more gently (%.3f against %.3f m/s)",
    w / rpm, s0 / s1, s1, s0))
  T.near(s1, ratio * v * w, 0.03 * ratio * v * w, "the valve seats at the ramp's velocity, r v omega")
end

-- a program without ramps is unchanged: the same lift as the laws give
local law = camdyn.law("poly4567")
for _, a in ipairs{0, 17, 60, 119} do
  local y = program():eval(a * deg)
  T.eq(y, 10 * mm * law:eval(a * deg / (120 * deg)), "no ramps: lift at " .. a .. " deg is the law's")
end

-- cam:check() lists each ramp, and with a lash where it is taken up
local cam = ramped:cam()
local r = cam:check{lash = lash / ratio, speed = 3000 * rpm}
T.eq(#r.jumps, 0, "ramps join their flanks without a jump")
T.eq(#r.ramps, 2, "two ramps")
T.eq(r.ramps[1].kind, "opening", "the first opens")
T.eq(r.ramps[2].kind, "closing", "the second closes")
T.eq(r.ramps[2].segment, 4, "segment 4")
T.near(r.ramps[1].height, 0.3 * mm, 1e-15, "ramp height")
T.near(r.ramps[1].velocity, v, 1e-15, "ramp velocity")
T.eq(r.ramps[1].lash_on_ramp, true, "the lash is taken up on the ramp")
-- closed form: velocity built up over a = 2 (1 - h / (v beta)) of the ramp,
-- then y = v beta (a/2 + u - a) = lash
local b, a = 30 * deg, 2 * (1 - 0.3 / 0.36)
local u = (lash / ratio) / (v * b) + a / 2
T.near(r.ramps[1].lash_at, u * b, 1e-9, "where the opening ramp takes the lash up")
T.near(r.ramps[2].lash_at, 300 * deg - u * b, 1e-9, "where the closing ramp gives it back")
T.near(r.ramps[1].meet_speed, v * 3000 * rpm, 1e-9, "tappet meets the valve at v omega")
T.ok(tostring(r):find("takes up 0.133 mm lash at 16.1°, 0.216 m/s at 3000 rpm", 1, true), "printed report")
local r2 = cam:check{lash = 0.5 * mm}
T.eq(r2.ramps[1].lash_on_ramp, false, "a lash above the ramp is taken up on the flank")
T.ok(tostring(r2):find("on the flank", 1, true), "and the report says so")
T.eq(cam:check().ramps[1].lash_at, nil, "no lash, no crossing")
T.eq(program():check().ramps, nil, "no ramps, no list")
T.raises(function() cam:check{lash = -1} end, "cam:check", "lash must be >= 0")
T.raises(function() cam:check{lsh = 1} end, "cam:check", "lsh")
T.ok(tostring(cam):find("opening ramp 30.0° 0.300 mm", 1, true) and tostring(cam):find("closing ramp", 1, true),
  "print(cam) names its ramps: " .. tostring(cam))
local info = cam:info().segments[1]
T.eq(info.kind, "ramp", "info: a ramp")
T.eq(info.ramp, "opening", "info: opening")
T.eq(info.law, "constant_velocity", "info: its law")

-- the rigid model runs on it, and a sweep over the ramp's velocity
local hr = ramped:run{speed = 3000 * rpm, revolutions = 1}
T.near(hr:max("valve.z"), ratio * 10.3 * mm, 1e-9, "rigid run: the valve lifts r (ramp + flank)")
local res = camdyn.sweep{
  model = function(p) return train_on(program(p.v)):compliant{link = {lash = lash}} end,
  vary = {v = {0.011 * mm / deg, 0.015 * mm / deg, 0.019 * mm / deg}},
  run = {speed = 3000 * rpm, revolutions = 2},
  measure = {"seating_velocity"},
}
T.eq(#res, 3, "a sweep over ramp velocity")
T.ok(res.rows[1].seating_velocity < res.rows[3].seating_velocity, "a slower ramp seats more gently")

-- every ramp law builds, and cosine takes its own velocity
for _, lw in ipairs{"constant_velocity", "cosine", "poly"} do
  local c = camdyn.cam.segments{base_radius = 15 * mm,
    {"ramp", 30 * deg, height = 0.3 * mm, law = lw}, {"rise", 120 * deg, lift = 10 * mm, law = "poly4567"},
    {"return", 120 * deg, law = "poly4567"}, {"ramp", 30 * deg, height = 0.3 * mm, law = lw}, {"dwell", 60 * deg}}
  T.near(c:eval(150 * deg), 10.3 * mm, 1e-15, lw .. " ramp: peak lift is ramp + flank")
end

-- bad input: each names the function and the segment
local function seg(extra)
  local s = {base_radius = 15 * mm}
  for _, x in ipairs(extra) do s[#s + 1] = x end
  return function() camdyn.cam.segments(s) end
end
local rise = {"rise", 120 * deg, lift = 10 * mm, law = "poly4567"}
local back = {"return", 120 * deg, law = "poly4567"}
local function rp(t) return {"ramp", 30 * deg, height = t.h or 0.3 * mm, velocity = t.v, law = t.law} end
T.raises(seg{rp{v = v}, {"dwell", 10 * deg}, {"rise", 110 * deg, lift = 10 * mm}, back, {"dwell", 90 * deg}},
  "camdyn.cam.segments", "segment 1 (ramp) cannot meet a flank with finite acceleration")
T.raises(seg{rp{v = 0.05 * mm / deg}, rise, back, rp{v = v}, {"dwell", 60 * deg}},
  "camdyn.cam.segments", "segment 1 (ramp)", "overshoots its height")
T.raises(seg{rp{v = v}, {"rise", 40 * deg, lift = 0.1 * mm, law = "poly4567"}, {"return", 40 * deg},
  rp{v = v}, {"dwell", 220 * deg}}, "segment 2 (rise", "more than this flank can carry", "keep the ramp's velocity below")
T.raises(seg{rp{v = v, law = "linear"}, rise, back, rp{v = v}, {"dwell", 60 * deg}},
  "segment 1", "unknown ramp law 'linear'", "constant_velocity, cosine, poly")
T.raises(seg{{"ramp", 30 * deg, velocity = v}, rise, back, rp{v = v}, {"dwell", 60 * deg}},
  "segment 1", "a ramp needs height = h")
T.raises(seg{{"ramp", 30 * deg, lift = 0.3 * mm}, rise, back, rp{v = v}, {"dwell", 60 * deg}},
  "segment 1", "a ramp takes height = h")
T.raises(seg{rp{v = -1}, rise, back, rp{v = v}, {"dwell", 60 * deg}}, "segment 1", "velocity must be > 0")
T.raises(seg{rp{v = v}, {"rise", 120 * deg, lift = 10 * mm, height = 1}, back, rp{v = v}, {"dwell", 60 * deg}},
  "segment 2", "height and velocity belong to a ramp")
T.raises(seg{rp{v = v}, {"rise", 120 * deg, lift = 10 * mm, law = camdyn.law("poly", {0, 1}, {1, 0})}, back, rp{v = v},
  {"dwell", 60 * deg}}, "segment 2 (rise, law 'poly(2,2)') cannot meet the ramp (segment 1) with finite acceleration")

-- the reference's example program runs as written and is the cam tested here
do
  local block = debug.getregistry()["camdyn.internal"].docs["reference.md"]:match("```lua\n(valve_cam = .-)```")
  T.ok(block, "docs/reference.md shows a ramp program")
  local env = setmetatable({camdyn = camdyn, mm = mm, deg = deg}, {__index = _G})
  assert(load(block, "reference.md", "t", env))()
  for _, a in ipairs{5, 29, 31, 150, 285} do
    T.eq(env.valve_cam:eval(a * deg), (ramped:cam():eval(a * deg)), "the reference's ramp program at " .. a .. " deg")
  end
end

T.done()
