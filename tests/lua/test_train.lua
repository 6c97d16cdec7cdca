-- The valve train and its histories through the Lua API.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local params = {
  cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm},
}
local train = camdyn.valvetrain(params)
local k = train:terms()
T.near(k.B, 0.08 + 4e-5 / 0.03 ^ 2 + 0.1 * 1.5 ^ 2, 1e-15, "B = m3 + I40/l1^2 + m5 (l2/l1)^2")
T.near(k.A, 1e-3, 0, "A = I20")
T.ok(tostring(train):find("30.00 kN/m"), "tostring(train) shows the spring")
local ex = train:explain{text = true}
T.ok(ex:find("0.08000 + 0.04444 + 0.2250 = 0.3494 kg", 1, true), "explain() shows B's parts: " .. ex)

-- what-if copies
local soft = train:with{spring = {stiffness = 15e3}}
T.eq(soft:params().spring.preload, 8 * mm, "with{} keeps the preload")
T.eq(soft:params().spring.stiffness, 15e3, "with{} changes the stiffness")
T.eq(train:params().spring.stiffness, 30e3, "the original is unchanged")
-- the jump speed of the eccentric cam in closed form: N = B e cos(phi) w^2 + C0 -
-- k^2 c e cos(phi), C0 = G3 - k G5 + k c (k e + b), is first 0 at phi = pi,
-- w^2 = (C0 + k^2 c e) / (B e) (SESSIONS.md's 5193.5 rpm for the soft spring)
for _, case in ipairs{{soft, 15e3}, {train, 30e3}, {train:with{spring = {stiffness = 60e3}}, 60e3}} do
  local e, kk, c, b = 5 * mm, 1.5, case[2], 8 * mm
  local C0 = k.G3 - kk * k.G5 + kk * c * (kk * e + b)
  local wj, at = case[1]:jump_speed()
  T.near(wj, math.sqrt((C0 + kk ^ 2 * c * e) / (k.B * e)), 1e-9 * wj, "jump speed in closed form, c = " .. c)
  T.near(at, pi, 1e-6, "at phi = pi, where y'' is most negative, c = " .. c)
end

-- the paper's measures at 3000 rpm
local h = train:run{speed = 3000 * rpm, revolutions = 2}
T.eq(#h, 1441, "0.5 degree samples over two revolutions")
T.eq(#h:channels(), 23, "23 channels")
local zmax, tz = h:max("valve.z")
T.near(zmax, 15 * mm, 1e-12, "valve lift 15 mm")
T.near(tz, pi / (3000 * rpm), 1e-9, "at phi = pi")
local s = h:at_angle(90 * deg)
T.near(s["spring.force"], 30e3 * (1.5 * 5 * mm + 8 * mm), 1e-9, "spring force at 90 deg")
T.near(s["valve.v"], 1.5 * 5 * mm * 3000 * rpm, 1e-12, "valve velocity at 90 deg")
local at = h:at(0.004)
T.near(at.phi, 0.004 * 3000 * rpm, 1e-12, "at(t) under kinematic drive is exact")
local N0 = h:get("contact.force")[1]
T.near(N0, k.B * 5 * mm * (3000 * rpm) ^ 2 + k.G3 - 1.5 * (k.G5 - 30e3 * 8 * mm), 1e-9, "contact force at phi = 0")
T.eq(h.contact_lost, nil, "contact held at 3000 rpm")
T.ok(tostring(h):find("contact held"), "summary says contact held")
local rg = h:ranges()
T.near(rg["valve.z"][2], 15 * mm, 1e-12, "h:ranges: largest valve.z sample")
T.near(rg["spring.force"][1], 240, 1e-9, "h:ranges: smallest spring force sample")
local sl = h:slice(0.01, 0.02)
T.near(sl:info().t0, 0.01, 0, "slice starts at t0")
T.near(sl:info().t1, 0.02, 0, "slice ends at t1")
T.ok(h:info().bytes < 1441 * 48 + 1024, "a history stores 40 bytes a sample")

-- contact loss above the jump speed, located between samples
local wj = train:jump_speed()
local lost = train:run{speed = wj * 1.02, revolutions = 1}
T.ok(lost.contact_lost ~= nil, "contact lost above the jump speed")
-- closed form: N = cos(phi) (B e w^2 - k^2 c e) + G3 - k G5 + k c (k e + b) = 0
local w, e, kk, c, b = wj * 1.02, 5 * mm, 1.5, 30e3, 8 * mm
local phi_loss = math.acos(-(k.G3 - kk * k.G5 + kk * c * (kk * e + b)) / (k.B * e * w ^ 2 - kk ^ 2 * c * e))
T.near(lost.contact_lost.phi, phi_loss, 1e-9, "contact lost where N = 0 by the closed form")
T.near(lost.contact_lost.t, phi_loss / w, 1e-12, "and at that instant")
T.near(train:state(lost.contact_lost.phi, wj * 1.02)["contact.force"], 0, 1e-6, "N = 0 at the reported angle")
T.ok(tostring(lost):find("! contact lost at t = "), "summary warns")
T.eq(train:run{speed = wj * 0.98, revolutions = 1}.contact_lost, nil, "held just below")

-- CSV
local path = os.tmpname()
h:csv(path, {"t", "valve.z", "spring.force"})
local f = io.open(path)
T.eq(f:read("l"), "t [s],valve.z [m],spring.force [N]", "CSV header names channels and units")
local first = f:read("l")
f:close()
T.eq(first, "0,0,240", "first row")
os.remove(path)
T.raises(function() h:csv("/nonexistent/x.csv") end, "h:csv", "cannot write")
T.raises(function() h:get("valve.q") end, "h:get", "unknown channel 'valve.q'", "valve.z")

-- dynamic runs
local free = train:run{torque = 0, omega0 = 300, t_end = 0.05}
local e0 = free:get("energy.total")
local lo, hi = free:range("energy.total")
T.ok((hi - lo) / e0[1] < 1e-7, "free run conserves energy")
local motor = train:run{torque = {stall = 10, no_load_speed = 3200 * rpm}, omega0 = 3000 * rpm, t_end = 0.05}
T.ok(motor:info().steps > 0, "integrator steps recorded")
local fn = train:run{torque = function(t, phi, w) return 0.5 end, omega0 = 300, t_end = 0.02}
local const = train:run{torque = 0.5, omega0 = 300, t_end = 0.02}
T.near(fn:at(0.02).phi, const:at(0.02).phi, 1e-9, "a Lua torque function equals the same constant")

-- bad input
T.raises(function() camdyn.valvetrain{} end, "camdyn.valvetrain", "cam must be a camdyn cam")
T.raises(function() train:with{spring = {stiffness = -3}} end, "train:with: spring.stiffness must be > 0 (got -3)")
T.raises(function() train:with{tappet_mass = -1} end, "tappet_mass must be >= 0")
T.raises(function() train:with{rocker = {l1 = 0}} end, "rocker.l1 must be > 0")
T.raises(function() train:with{spring = {preload = -1e-3}} end, "spring.preload must be >= 0")
T.raises(function() train:with{spring = {stifness = 1}} end, "unknown option 'spring.stifness'")
T.raises(function() train:with{rocker = {l1 = 5 * mm}} end, "must stay below rocker.l1")
T.raises(function() train:with{gas_force = function(phi) error("no gas") end} end, "gas_force failed at phi", "no gas")
T.raises(function() train:run{} end, "train:run", "give speed")
T.raises(function() train:run{speed = -1} end, "speed must be > 0")
T.raises(function() train:run{speed = 100, revolutions = 0} end, "revolutions must be > 0")
T.raises(function() train:run{speed = 100, step = 0} end, "step must be > 0")
T.raises(function() train:run{speed = 100, t_end = 1e3, step = 1e-6} end, "samples", "limit")
T.raises(function() train:run{speed = 100, sped = 2} end, "unknown option 'sped'")
T.raises(function() train:run{torque = 1, t_end = 0.01, rtol = 0} end, "rtol must be in (0, 1)")
T.raises(function() train:run{torque = 1, t_end = 0.01, method = "euler"} end, "unknown method 'euler'", "rk8pd")
T.raises(function() train:run{torque = 1} end, "t_end is required")
T.raises(function() train:run{torque = function() error("motor fault") end, t_end = 0.01, omega0 = 100} end,
  "the torque function failed at t = 0", "motor fault")
T.raises(function() train:run{torque = function(t) return t > 0.005 and 0 / 0 or 1 end, t_end = 0.01, omega0 = 100} end,
  "non-finite value at t = 0.005")
T.raises(function() train:run{torque = function() return "lots" end, t_end = 0.01, omega0 = 100} end,
  "returned string, not a number")
T.raises(function() train:run{torque = 1e300, t_end = 1, omega0 = 1} end, "integration failed at t = ", "diverged")
T.raises(function() train:run{torque = 0, t_end = 0.01, omega0 = 100, rtol = 1e-300, atol = 1e-300} end,
  "integration failed at t = ", "try a looser rtol")
-- an interrupt (as Ctrl-C raises it) stops a run with "interrupted"
T.raises(function()
  train:run{torque = function(t) if t > 0.001 then internal.interrupt() end return 1 end, t_end = 1, omega0 = 100}
end, "interrupted")
internal.clear_interrupt()
T.ok(train:run{speed = 100, revolutions = 1} ~= nil, "and the next run works")
-- a gas force given as a function of phi, sampled once into a periodic spline
local gas = train:with{gas_force = function(phi) return 100 + 50 * math.cos(phi) end}
for _, phi in ipairs{0.3, 1.234, 4.5} do
  T.near(gas:gas_force(phi), 100 + 50 * math.cos(phi), 1e-5, "gas force F(phi) from the function")
  -- it loads the follower chain through the lever: N grows by (l2/l1) F
  T.near(gas:state(phi, 300)["contact.force"] - train:state(phi, 300)["contact.force"],
    1.5 * (100 + 50 * math.cos(phi)), 1e-4, "contact force carries (l2/l1) F")
end
T.raises(function() train:with{gas_force = function() return "lots" end} end, "gas_force must return a finite number")
T.raises(function() train:with{gas_force = "lots"} end, "gas_force must be a number")

-- the exact rocker (small_angle = false): psi' = y' phi' / (l1 cos psi) makes the
-- reduced mass vary with the lift, the general J(phi) phi'' + 1/2 J' phi'^2 = Q
local exact = train:with{rocker = {small_angle = false}}
local st = exact:state(pi, 0)
local psi = math.asin(10 * mm / (30 * mm))
T.near(st["rocker.psi"], psi, 1e-12, "psi at full lift")
-- energy is conserved in a free run
local fe = exact:run{torque = 0, omega0 = 300, t_end = 0.05, rtol = 1e-11, atol = 1e-11}
local elo, ehi = fe:range("energy.total")
T.ok((ehi - elo) / elo < 1e-8, "exact rocker: free run conserves energy (" .. (ehi - elo) / elo .. ")")
-- and the contact force agrees with the equation of motion: 0 = A alpha + y' N
for _, t in ipairs{0.0031, 0.0107, 0.0234} do
  local s = fe:at(t)
  local _, y1 = cam:eval(s.phi)
  T.near(s["contact.force"] * y1, -k.A * s.alpha, 1e-6 * math.abs(k.A * s.alpha) + 1e-9,
    "exact rocker: y' N = -A alpha in a free run")
end
-- power balance under kinematic drive: dE/dt = M2 omega (E by finite differences)
local w = 3000 * rpm
local hk = exact:run{speed = w, revolutions = 1}
for _, t in ipairs{0.002, 0.0071, 0.013} do
  local d = 1e-7
  local dE = (hk:at(t + d)["energy.total"] - hk:at(t - d)["energy.total"]) / (2 * d)
  T.near(dE, hk:at(t)["cam.torque"] * w, 1e-5 * math.abs(dE) + 1e-3, "exact rocker: dE/dt = M2 omega")
end
-- and at the jump speed (found by bisection over runs) contact is just lost
local lo, hi = 100.0, 2000.0
for _ = 1, 40 do
  local mid = 0.5 * (lo + hi)
  if exact:run{speed = mid, revolutions = 1, step = 0.1 * deg / mid}:min("contact.force") < 0 then hi = mid else lo = mid end
end
T.near(exact:jump_speed(), 0.5 * (lo + hi), 1e-6 * hi, "exact rocker: jump speed by bisection over runs")
T.ok(exact:jump_speed() < train:jump_speed(), "the exact rocker's larger inertia at lift floats earlier")
T.raises(function() train:with{rocker = {small_angle = "no"}} end, "rocker.small_angle must be true")
-- train:params() is a fresh copy each call (lualib's finding): a train is
-- immutable, so a change to the table it gave shows in no later call, nor in
-- train:with; and a change to the constructor's table after the fact neither
do
  local opts = {cam = train:cam(), tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30e-3, l2 = 45e-3},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8e-3}}
  local tr = camdyn.valvetrain(opts)
  local p = tr:params()
  p.rocker.zz = 1
  p.spring.stiffness = 1
  T.eq(tr:params().rocker.zz, nil, "a change to params() does not show in the next call")
  T.eq(tr:params().spring.stiffness, 30e3, "nor changes the train's options")
  T.eq(tr:with{}:params().spring.stiffness, 30e3, "nor train:with's copy")
  T.ok(tr:params() ~= tr:params(), "each call a new table")
  T.eq(tr:params().cam, train:cam(), "the cam itself is shared (it is immutable)")
  opts.rocker.l2 = 90e-3
  T.eq(tr:params().rocker.l2, 45e-3, "the constructor's table changed later: the train keeps what it was built from")
  T.near(tr:jump_speed(), train:jump_speed(), 1e-9 * train:jump_speed(), "and runs as built")
end
-- ct:params() and cam:params() likewise: each call a fresh copy, kept apart
-- from the caller's table (both handed out the constructor's own table)
do
  local copts = {link = {lash = 0.1e-3}, spring = {mass = 0.02, elements = 2}}
  local ct = train:compliant(copts)
  local p = ct:params()
  p.link.lash = 1
  T.eq(ct:params().link.lash, 0.1e-3, "ct:params(): a change to it does not show in the next call")
  copts.spring.elements = 9
  T.eq(ct:params().spring.elements, 2, "ct:params(): nor a later change to the constructor's table")
  T.ok(ct:params() ~= ct:params(), "ct:params(): each call a new table")
  local sopts = {base_radius = 15e-3, {"rise", math.pi / 2, lift = 5e-3}, {"dwell", math.pi / 2},
    {"return", math.pi / 2}, {"dwell", math.pi / 2}}
  local cam = camdyn.cam.segments(sopts)
  cam:params()[1].lift = 1
  sopts.base_radius = 1
  T.eq(cam:params()[1].lift, 5e-3, "cam:params(): a change to it does not show in the next call")
  T.eq(cam:params().base_radius, 15e-3, "cam:params(): nor a later change to the constructor's table")
end
T.done()
