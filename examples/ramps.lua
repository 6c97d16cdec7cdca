-- Ramps take up the lash gently. The paper's train on a 10 mm poly4567 lobe
-- (120 deg up, 120 deg down) with 0.2 mm of valve lash, without ramps and
-- with 0.3 mm constant-velocity ramps of 30 deg: where the ramp takes the lash
-- up and how fast the valve should then seat (cam:check), what the compliant
-- model measures across speeds, and a sweep of the ramp's velocity.
-- camdyn -i examples/ramps.lua keeps plain, ramped and res for a closer look.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local function lobe(ramp_velocity)
  local p = {base_radius = 15 * mm}
  local ramp = ramp_velocity and {"ramp", 30 * deg, height = 0.3 * mm, velocity = ramp_velocity}
  if ramp then p[#p + 1] = ramp end
  p[#p + 1] = {"rise", 120 * deg, lift = 10 * mm, law = "poly4567"}
  p[#p + 1] = {"return", 120 * deg, law = "poly4567"}
  if ramp then p[#p + 1] = ramp end
  p[#p + 1] = {"dwell", (ramp and 60 or 120) * deg}
  return camdyn.cam.segments(p)
end
local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
    rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
    spring = {stiffness = 30e3, preload = 8 * mm}}
end
local lash, ratio, v = 0.2 * mm, 45 / 30, 0.012 * mm / deg
plain = train_on(lobe())
ramped = train_on(lobe(v))

-- the ramp, and where it takes up the lash (at the tappet: lash / ratio)
print(ramped:cam():check{lash = lash / ratio, speed = 3000 * rpm})

-- the compliant train with 0.2 mm lash, below the rigid jump speed
print(string.format("\nrigid jump speed %.0f rpm (plain), %.0f rpm (ramped)",
  plain:jump_speed() / rpm, ramped:jump_speed() / rpm))
print(string.format("%6s  %15s  %15s  %7s  %14s", "speed", "seating, plain", "with ramps", "gentler", "ramp promises"))
print(string.format("%6s  %15s  %15s  %7s  %14s", "rpm", "m/s", "m/s", "x", "r v ω, m/s"))
for _, w in ipairs{1000, 2000, 3000, 3500} do
  local s0 = plain:compliant{link = {lash = lash}}:run{speed = w * rpm, revolutions = 2}:measure("seating_velocity")
  local s1 = ramped:compliant{link = {lash = lash}}:run{speed = w * rpm, revolutions = 2}:measure("seating_velocity")
  print(string.format("%6d  %15.3f  %15.3f  %7.2f  %14.3f", w, s0, s1, s0 / s1, ratio * v * w * rpm))
  assert(s0 / s1 >= 2, "the ramp seats the valve at least twice as gently")
end

-- a slower ramp seats more gently, as long as its height covers the lash
res = camdyn.sweep{
  model = function(p) return train_on(lobe(p.velocity)):compliant{link = {lash = lash}} end,
  vary = {velocity = camdyn.range(0.0105 * mm / deg, 0.019 * mm / deg, 9)},
  run = {speed = 3000 * rpm, revolutions = 2},
  measure = {"seating_velocity"},
  units = {velocity = "mm/deg"},
}
res:plot("velocity", "seating_velocity", {height = 8, title = "seating velocity at 3000 rpm against the ramp velocity"})
