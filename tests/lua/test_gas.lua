-- The gas force as engines have it (issue 23.6 of the brief, 23.5 of the
-- issue): a cylinder-pressure table against crank angle with the valve head's
-- area, or a function of the crank angle, becomes a train's gas_force; a run's
-- story says when the gas force is what takes the tappet off the cam.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

-- a table: (p - back) A, crank angle = 2 (phi - tdc) in a four-stroke engine
local A = math.pi * (15 * mm) ^ 2
local F = camdyn.gas_force{crank = {0, 180 * deg, 360 * deg, 540 * deg}, pressure = {50e5, 5e5, 1e5, 2e5},
  area = A, back = 1e5, tdc = 30 * deg}
T.near(F(30 * deg), 49e5 * A, 1e-6, "at TDC (cam 30 deg): (50 - 1) bar on the head")
T.near(F(30 * deg + 45 * deg), (27.5e5 - 1e5) * A, 1e-6, "half way to 180 deg crank: linear")
T.near(F(30 * deg + 315 * deg), (26e5 - 1e5) * A, 1e-6, "630 deg crank wraps towards 720 = 0")
local two = camdyn.gas_force{crank = {0, 180 * deg}, pressure = {2e5, 1e5}, area = A, four_stroke = false}
T.near(two(90 * deg), 1.5e5 * A, 1e-6, "two-stroke: crank angle = cam angle")
-- from a file, in bar and crank degrees
local path = os.tmpname()
local f = io.open(path, "w")
f:write("# crank_deg, p_bar\ncrank, p\n0, 60\n90, 20\n180, 4\n360, 1\n540, 1.2\n720, 60\n")
f:close()
local Ff = camdyn.gas_force{file = path, angle = "deg", pressure = "bar", area = A}
T.near(Ff(45 * deg), 20e5 * A, 1e-6, "a pressure file: 20 bar at 90 deg crank")
T.near(Ff(0), 60e5 * A, 1e-6, "60 bar at TDC")
T.raises(function() camdyn.gas_force{file = path, angle = "deg", pressure = "atm", area = A} end,
  "camdyn.gas_force", "pressure = \"bar\"")
os.remove(path)

-- a train takes it as gas_force; the paper's train below its jump speed
local function train_with(gas)
  return camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
    cam_inertia = 1.0e-3, tappet_mass = 0.080, rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm},
    valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}, gas_force = gas}
end
local held = train_with(F)
T.near(held:gas_force(30 * deg), F(30 * deg), 1e-3 * math.abs(F(30 * deg)), "the train samples it")
-- a pull that opens the valve near the nose (a port pressure above the cylinder's),
-- a smooth 600 N window around 180 deg cam
local pull = camdyn.gas_force{crank_force = function(th)
  local d = (th - 360 * deg) / (80 * deg)
  return math.abs(d) < 1 and -600 * math.cos(d * math.pi / 2) ^ 2 or 0
end}
local pulled = train_with(pull)
local w = 3000 * rpm
T.ok(train_with(0):run{speed = w, revolutions = 1}.contact_lost == nil, "without the gas force the contact holds at 3000 rpm")
local h = pulled:run{speed = w, revolutions = 1}
T.ok(h.contact_lost ~= nil, "with the pull it is lost")
T.ok(tostring(h):find("the gas force is what lifts the tappet off the cam,", 1, true),
  "the rigid story names the gas force: " .. tostring(h))
local hc = pulled:compliant{}:run{speed = w, revolutions = 2}
T.ok(tostring(hc):find("is what lifts the tappet off the cam", 1, true), "so does the compliant one: " .. tostring(hc))
-- the spring's own failure is still the spring's: no gas force, too fast
local fast = train_with(0):run{speed = 9000 * rpm, revolutions = 1}
T.ok(tostring(fast):find("the spring cannot hold the tappet on the cam", 1, true), "inertia: the spring's story")
-- a gas force that only pushes the valve shut never takes the blame
local shut = train_with(function(phi) return 200 end):run{speed = 9000 * rpm, revolutions = 1}
T.ok(not tostring(shut):find("gas force", 1, true), "a closing gas force is not the cause")

-- bad input
local function bad(d, ...) T.raises(function() camdyn.gas_force(d) end, "camdyn.gas_force", ...) end
bad({crank = {0, 1}, pressure = {1, 2}}, "area must be the valve head's area")
bad({crank = {0, 1, 0.5}, pressure = {1, 2, 3}, area = A}, "crank[3] = 0.5 does not come after 1")
bad({crank = {0, 13}, pressure = {1, 2}, area = A}, "more than a cycle")
bad({crank_force = 3}, "crank_force must be a function")
bad({crank_force = print, area = 1}, "crank_force takes tdc and four_stroke only")
bad({crank = {0, 1}, pressure = {1, 2}, area = A, presure = 1}, "unknown option 'presure'")
T.done()
