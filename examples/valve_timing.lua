-- Valve timing as engine people give it. An intake and an exhaust lobe on one
-- camshaft (10 mm poly4567 lobes with 0.3 mm ramps), timed at the valve through
-- a 1.5 rocker with 0.2 mm lash: opening and closing at 0 and at the
-- industry's 1 mm check lift, duration, lobe centre, in cam and crank degrees
-- from the gas-exchange TDC; the overlap and the lobe separation; a run driven
-- by the engine's speed, plotted and written against crank degrees.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

-- a lobe whose opening ramp starts at `start` (cam angle)
local function lobe(start)
  local ramp = {"ramp", 30 * deg, height = 0.3 * mm, velocity = 0.012 * mm / deg}
  return camdyn.cam.segments{base_radius = 15 * mm, {"dwell", start}, ramp,
    {"rise", 60 * deg, lift = 6 * mm, law = "poly4567"}, {"return", 60 * deg, law = "poly4567"}, ramp,
    {"dwell", 180 * deg - start}}
end
local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
    rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
    spring = {stiffness = 30e3, preload = 8 * mm}, lash = 0.2 * mm}
end
-- the exhaust lobe centred 110 cam degrees before the intake's; TDC of the
-- gas exchange half way between their centres, at 185 deg of cam
exhaust, intake = train_on(lobe(40 * deg)), train_on(lobe(150 * deg))
local tdc = 185 * deg

for _, check in ipairs{0, 1 * mm} do
  print(intake:timing{check = check, tdc = tdc})
  print(exhaust:timing{check = check, tdc = tdc})
  print(camdyn.overlap(intake, exhaust, {check = check, tdc = tdc}))
  print()
end
local t = intake:timing{check = 1 * mm, tdc = tdc}
assert(math.abs(t.duration_ca - 2 * t.duration) < 1e-12, "°CA are twice the cam's")

-- at 6000 rpm of the engine (the cam at 3000): the valve against crank degrees
local h = intake:run{crank_speed = 6000 * rpm, revolutions = 1}
h:plot{"valve.z", x = "crank", unit = "mm", height = 8, title = "intake valve lift against crank angle, 6000 rpm"}
local path = os.tmpname()
h:csv(path, {"crank", "valve.z", "contact.force"})
local f = io.open(path)
print("CSV: " .. f:read("l"))
f:close()
os.remove(path)
