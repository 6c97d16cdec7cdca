-- Where does the paper's valve start to float, and how hard does it land?
-- A speed sweep of the compliant valve train (train:compliant), without and
-- with 0.2 mm of lash: whether the valve floats, the cam angle where the
-- follower first leaves the cam, and the seating velocity, against rpm,
-- plotted in the terminal. The float onset is checked against the model's
-- own float speed (ct:float_speed) and set beside the rigid jump speed.
-- Runs in about a second; camdyn -i examples/float_and_bounce.lua keeps
-- res and the trains for a closer look (res:plot, res:csv).
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
  spring = {stiffness = 30e3, preload = 8 * mm}}

-- one compliant train a lash (0 and 0.2 mm), built once
local trains = {[0] = train:compliant{}, [0.2 * mm] = train:compliant{link = {lash = 0.2 * mm}}}
local lashes = {0.2 * mm, 0}   -- the lash-free curve drawn last, on top

local step = 500 * rpm
res = camdyn.sweep{
  model = function(p) return trains[p.lash] end,
  vary = {{"lash", lashes}, {"speed", camdyn.range(1000 * rpm, 10000 * rpm, 19)}},
  run = function(p) return {speed = p.speed, revolutions = 2} end,
  measure = {"float", "separation.phi", "seating_velocity", "bounces", "max:cam.gap"},
  units = {speed = "rpm", lash = "mm", ["separation.phi"] = "deg", ["max:cam.gap"] = "mm"},
}

-- the float onset of each train: the first speed of the sweep that floats,
-- against the model's own float speed (bisection) and the rigid jump speed
print(string.format("%8s  %14s  %16s  %15s  %14s", "lash", "first float", "float_speed", "jump speed",
  "seating"))
print(string.format("%8s  %14s  %16s  %15s  %14s", "mm", "rpm (sweep)", "rpm (ct)", "rpm (rigid)", "m/s below it"))
local jump = train:jump_speed()
for _, lash in ipairs(lashes) do
  local first, below
  for _, row in ipairs(res.rows) do
    if row.lash == lash then
      if row.float == 1 and not first then first = row end
      if not first and row.seating_velocity == row.seating_velocity then below = row.seating_velocity end
    end
  end
  local ct = trains[lash]
  local w = ct:float_speed{from = 500 * rpm, to = 10000 * rpm, tolerance = 5 * rpm}
  print(string.format("%8.1f  %14s  %16.0f  %15.0f  %14s", lash / mm,
    first and string.format("%.0f", first.speed / rpm) or "none", w / rpm, jump / rpm,
    below and string.format("%.2f", below) or "-"))
  -- the sweep brackets the float speed: the first speed that floats is not
  -- below it, the one before (which held) is not above it
  assert(first, "the valve floats within the sweep")
  assert(first.speed >= w - 5 * rpm and first.speed - step <= w + 5 * rpm, string.format(
    "ct:float_speed (%.0f rpm) lies between the sweep's last held and first floating speed", w / rpm))
end

res:plot("speed", "seating_velocity", {height = 10, title = "seating velocity against cam speed"})
res:plot("speed", "max:cam.gap", {height = 8, title = "the follower's largest flight off the cam"})
print([[
Without lash the valve lands at the cam's own closing speed (it grows like
the speed) until it floats, near 6600 rpm, 10 % below the rigid jump speed:
then it comes back from its flight and hits the seat several times harder.
With lash the knock as the rocker takes it up throws the follower off the
cam from about 1250 rpm, and the valve lands harder at every speed.]])
