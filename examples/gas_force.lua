-- The gas force as engines have it. An exhaust valve opens near the end of
-- the power stroke against the cylinder's pressure; an intake valve can be
-- pulled open when the port's pressure is above the cylinder's. A made-up
-- four-stroke pressure cycle (crank degrees from the firing TDC, bar, a 30 mm
-- valve head) becomes the paper's train's gas_force; the run's story says
-- when the gas force, not the valve's inertia, takes the tappet off the cam.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

-- cylinder pressure, bar, against crank angle from the firing TDC
local crank = {0, 20, 60, 120, 180, 240, 360, 540, 720 - 20}
local bar = {60, 45, 12, 5, 3, 1.2, 1.0, 1.0, 20}
for i = 1, #crank do crank[i], bar[i] = crank[i] * deg, bar[i] * 1e5 end
local head = math.pi * (15 * mm) ^ 2
local lobe = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local function train_with(gas)
  return camdyn.valvetrain{cam = lobe, cam_inertia = 1.0e-3, tappet_mass = 0.080,
    rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
    spring = {stiffness = 30e3, preload = 8 * mm}, gas_force = gas}
end

-- the exhaust valve: its lobe's nose at 180 deg of cam; the firing TDC at cam
-- angle 60 deg puts the opening (the nose's rising flank) into the power stroke
local exhaust = train_with(camdyn.gas_force{crank = crank, pressure = bar, area = head, back = 1e5, tdc = 60 * deg})
print(string.format("gas force at cam 60° (TDC) %.0f N, at 90° %.0f N, at 180° %.0f N",
  exhaust:gas_force(60 * deg), exhaust:gas_force(90 * deg), exhaust:gas_force(180 * deg)))
local h = exhaust:run{speed = 3000 * rpm, revolutions = 1}
print(h)
local tq0 = train_with(0):run{speed = 3000 * rpm, revolutions = 1}:max("cam.torque")
print(string.format("the drive's peak torque %.2f N m with the gas force, %.2f N m without", h:max("cam.torque"), tq0))

-- the intake valve of a boosted engine: the port at 2.5 bar, the cylinder
-- below it while the piston goes down; at 6800 rpm (the rigid jump speed is
-- 7347) the pull, not the inertia, takes the tappet off the nose
local pull = train_with(camdyn.gas_force{crank = crank, pressure = bar, area = head, back = 2.5e5, tdc = 0})
local hp = pull:run{speed = 6800 * rpm, revolutions = 1}
print(hp)
assert(tostring(hp):find("gas force is what lifts the tappet off the cam", 1, true), "the story names the gas force")
