-- The paper's valve mechanism: a circular (eccentric) cam lifting a flat
-- tappet, a rocker that turns the tappet's lift y into the valve's travel
-- z = (l2/l1) y, and a valve closed by a preloaded spring.
--
-- The paper gives no numbers; these are a small single-cylinder engine's:
--   cam: disc R = 20 mm, eccentricity 5 mm -> 10 mm tappet lift (2 e)
--   cam_inertia 1.0e-3 kg m²: a short camshaft with its sprocket, reduced to
--     the cam (a bare 20 mm disc is ~1e-5; the drive's inertia dominates)
--   tappet 80 g (a bucket tappet with its shim)
--   rocker I40 = 4.0e-5 kg m² about its pivot, arms 30 mm and 45 mm:
--     ratio 1.5, so the valve opens 15 mm
--   valve 100 g: the valve, its retainer and collets, and a third of the
--     spring's mass (the usual lumped-spring allowance)
--   spring 30 kN/m, preloaded 8 mm: 240 N on the seat, 690 N at full lift
local units = camdyn.units
local mm, deg, rpm = units.mm, units.deg, units.rpm

cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm, follower = "flat"}

train = camdyn.valvetrain{
  cam = cam,
  cam_inertia = 1.0e-3,
  tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30*mm, l2 = 45*mm},
  valve_mass = 0.100,
  spring = {stiffness = 30e3, preload = 8*mm},
  gas_force = 0,
}

print(train)
train:explain()

-- Kinematic analysis at 3000 rpm: the cam turns at constant speed, as the
-- paper's Adams model was driven.
h = train:run{speed = 3000*rpm, revolutions = 2}
print(h)

-- The paper's measures, every 30 degrees of the first revolution.
print(string.format("\n%6s %9s %9s %9s %11s %9s %9s %9s",
  "phi", "omega", "z", "v", "a", "F_spring", "deform", "v_spring"))
print(string.format("%6s %9s %9s %9s %11s %9s %9s %9s",
  "deg", "rpm", "mm", "m/s", "m/s²", "N", "mm", "m/s"))
for a = 0, 360, 30 do
  local s = h:at_angle(a*deg)
  print(string.format("%6.0f %9.1f %9.3f %9.4f %11.2f %9.2f %9.3f %9.4f",
    a, s.omega / rpm, s["valve.z"] / mm, s["valve.v"], s["valve.a"],
    s["spring.force"], s["spring.deformation"] / mm, s["spring.velocity"]))
end

local nmin, tmin = h:min("contact.force")
print(string.format("\nsmallest contact force %.1f N at t = %.2f ms; jump speed %.0f rpm",
  nmin, tmin / units.ms, train:jump_speed() / rpm))

-- Dynamic analysis: an electric drive (stall 10 N m, no-load 3200 rpm)
-- starting at 3000 rpm; the cam's speed now breathes with the valve load.
hd = train:run{torque = {stall = 10, no_load_speed = 3200*rpm}, omega0 = 3000*rpm, t_end = 0.2}
local wlo, whi = hd:range("omega")
local last = hd:slice(0.15, 0.2)
local llo, lhi = last:range("omega")
print(string.format("dynamic run: speed %.1f ... %.1f rpm over 0.2 s,\n  %.1f ... %.1f rpm in the last 50 ms",
  wlo / rpm, whi / rpm, llo / rpm, lhi / rpm))
