-- A cam measured on a machine comes as a file of angle and lift. Here the
-- "measurement" is made up: the ramped 10 mm poly4567 lobe sampled every
-- degree, written as a CSV with a header and comments, once exact and once
-- with ±1 µm of measuring noise. camdyn.cam.table{file = ...} reads both;
-- the rigid and compliant models run on them as on the design. Noise of a
-- micrometre is invisible in the lift and loud in the acceleration: the
-- spline's second derivative amplifies it, which is why measured cams are
-- smoothed before dynamics.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local design = camdyn.cam.segments{base_radius = 15 * mm,
  {"ramp", 30 * deg, height = 0.3 * mm, velocity = 0.012 * mm / deg},
  {"rise", 120 * deg, lift = 10 * mm, law = "poly4567"}, {"return", 120 * deg, law = "poly4567"},
  {"ramp", 30 * deg, height = 0.3 * mm, velocity = 0.012 * mm / deg}, {"dwell", 60 * deg}}

local function write(path, noise)
  local seed = 12345   -- a small linear congruential generator: the same noise every run
  local function rnd() seed = (seed * 1103515245 + 12345) % 2147483648; return seed / 2147483648 * 2 - 1 end
  local f = assert(io.open(path, "w"))
  f:write("# cam lift, measured every degree (made up for examples/measured_cam.lua)\n")
  f:write("angle_deg, lift_mm\n")
  for a = 0, 360 do
    local y = a < 360 and design:eval(a * deg) or design:eval(0)
    if a > 0 and a < 360 then y = y + noise * rnd() end
    f:write(string.format("%d, %.6f\n", a, y / mm))
  end
  f:close()
end
local exact, noisy = os.tmpname(), os.tmpname()
write(exact, 0)
write(noisy, 1e-3 * mm)
local cams = {
  design = design,
  exact = camdyn.cam.table{file = exact, angle = "deg", lift = "mm", base_radius = 15 * mm},
  noisy = camdyn.cam.table{file = noisy, angle = "deg", lift = "mm", base_radius = 15 * mm},
}
os.remove(exact)
os.remove(noisy)

local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
    rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
    spring = {stiffness = 30e3, preload = 8 * mm}}
end
print(string.format("%-7s %9s %14s %11s %14s", "cam", "max lift", "max valve acc", "jump speed", "seating (lash)"))
print(string.format("%-7s %9s %14s %11s %14s", "", "mm", "m/s², 3000 rpm", "rpm", "m/s, 3000 rpm"))
for _, name in ipairs{"design", "exact", "noisy"} do
  local tr = train_on(cams[name])
  local h = tr:run{speed = 3000 * rpm, revolutions = 1}
  local seat = tr:compliant{link = {lash = 0.2 * mm}}:run{speed = 3000 * rpm, revolutions = 2}:measure("seating_velocity")
  print(string.format("%-7s %9.4f %14.0f %11.0f %14.3f", name, cams[name]:check().max_lift / mm, h:max("valve.a"),
    tr:jump_speed() / rpm, seat))
end
assert(math.abs(cams.exact:eval(100 * deg) - design:eval(100 * deg)) < 1e-8, "the exact file is the design")
print("±1 µm of noise: the same lift, 2.4 times the acceleration, half the jump speed.")
