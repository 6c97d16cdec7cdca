-- test_compliant_measures.lua: what a compliant run's measures and searches
-- mean. Float is no-follow as valve-train engineers define it, a separation
-- above the cam's ramps, told apart from the ramp hop after the lash's knock
-- (issue 19.6c); ct:float_speed finds every change between floating and
-- holding, not one (19.6c), and says where a run at that speed first floats,
-- unwrapped (19.3); a rigid study's measures work on a compliant train (20);
-- ct:drop drops the valve alone, and the history knows it is a drop (19.5,
-- 20.14); absurd inputs are refused naming what was given (20.15, 20.16).
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg
local pi = math.pi

local ecc = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local function paper(over)
  local p = {cam = ecc, cam_inertia = 1e-3, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
  for k, v in pairs(over or {}) do p[k] = v end
  return camdyn.valvetrain(p)
end
local train = paper()

---------------------------------------------------------------- a valve cam with ramps
-- A direct-acting bucket (a 1:1 rocker): 30 g bucket, 48 g valve, 45 N/mm,
-- 250 N installed, on a cam with 0.3 mm constant-velocity ramps (40 to 80
-- deg from the base circle) and quintic flanks to a 9.5 mm nose, tabulated
-- at 0.5 deg.
local function ramp_lift(p)
  local a = 180 - math.abs(math.deg(p) % 360 - 180)
  local rh, L, a0, a1 = 0.3*mm, 9.5*mm, 40, 80
  local vr = rh / (a1 - a0 - 2.5)
  if a < a0 then return 0 end
  if a < a0 + 5 then return vr * (a - a0)^2 / 10 end
  if a < a1 then return vr * (a - a0 - 2.5) end
  local u, D = (a - a1) / (180 - a1), 180 - a1
  local A, B = L - rh - vr * D, -vr * D
  return rh + vr * D * u + (10 * A - 4 * B) * u^3 + (-15 * A + 7 * B) * u^4 + (6 * A - 3 * B) * u^5
end
local ramp_cam = camdyn.cam.fn{lift = ramp_lift, samples = 720, base_radius = 18*mm}
local bucket = camdyn.valvetrain{cam = ramp_cam, cam_inertia = 1e-3, tappet_mass = 0.030,
  rocker = {inertia = 0, l1 = 30*mm, l2 = 30*mm}, valve_mass = 0.048, spring = {stiffness = 45e3, preload = 250 / 45e3}}

-- the ramp's top, where the flank's acceleration pulse begins
do
  local top = bucket:compliant{}:terms().ramp
  T.ok(top > 0.3*mm and top < 0.45*mm, "the ramps end just above their 0.3 mm: " .. top / mm .. " mm")
  T.eq(train:compliant{}:terms().ramp, 0, "an eccentric cam has none (its largest acceleration at its lowest point)")
end

-- the knock as the lash closes on the ramp throws the bucket off the cam: a
-- ramp hop, not float (it counted as float, at 0.1 mm of valve lift)
local ctl = bucket:compliant{link = {lash = 0.3*mm}, seat = {restitution = 0.3}}
do
  local h = ctl:run{speed = 5000*rpm, revolutions = 3, step_angle = 0.125*deg}
  T.eq(h:measure("ramp_hop"), 1, "at 5000 rpm the bucket hops on the ramp")
  T.eq(h:measure("float"), 0, "and does not float")
  local phi = h:measure("ramp_hop.phi")
  T.ok(ramp_lift(phi) <= ctl:terms().ramp, "the hop is on the ramp: lift " .. ramp_lift(phi) / mm .. " mm")
  T.ok(h:measure("separation.phi") ~= h:measure("separation.phi"), "separation.phi (the float's) is nan")
  -- the rigid study's measures: contact_lost and where, the first separation of any kind
  T.eq(h:measure("contact_lost"), 1, "contact_lost")
  local first
  for _, e in ipairs(h:events()) do if e.kind == "cam.separation" then first = first or e end end
  T.eq(h:measure("contact_lost.t"), first.t, "contact_lost.t: the first separation")
  T.eq(h:measure("contact_lost.phi"), first.phi, "contact_lost.phi")
  local hf = ctl:run{speed = 6500*rpm, revolutions = 3, step_angle = 0.125*deg}
  T.eq(hf:measure("float"), 1, "at 6500 rpm it floats")
  T.ok(ramp_lift(hf:measure("separation.phi")) > ctl:terms().ramp, "above the ramp")
end

-- float is not monotone in speed here: it floats in a band near 4200 rpm,
-- holds above it, floats again from about 6000 rpm. The search finds each
-- change; a run on either side of each has the state it says.
do
  local w, phi, sw = ctl:float_speed{from = 3500*rpm, to = 6500*rpm, scan = 16, tolerance = 2*rpm,
    revolutions = 3, step_angle = 0.125*deg}
  T.eq(#sw, 3, "three changes: float, hold, float")
  T.eq(w, sw[1].speed, "the float speed is the first change to floating")
  for i, x in ipairs(sw) do
    local above = ctl:run{speed = x.speed, revolutions = 3, step_angle = 0.125*deg}
    local below = ctl:run{speed = x.speed - 2*rpm, revolutions = 3, step_angle = 0.125*deg}
    T.eq(above:measure("float"), x.floats and 1 or 0, string.format("change %d at %.1f rpm: its state there", i,
      x.speed / rpm))
    T.eq(below:measure("float"), x.floats and 0 or 1, string.format("change %d: the other state 2 rpm below", i))
    if x.floats then
      T.eq(x.phi, above:measure("separation.phi"), "where a run at that speed first floats, unwrapped")
    end
  end
  T.ok(phi > 2 * pi, "the first float there is in the second revolution: " .. phi / deg .. " deg")
  T.ok(sw[2].phi ~= sw[2].phi, "a change to holding has no angle")
end

-- a rigid study's measure list runs on a compliant train ("unknown measure"
-- before): each row as the same run alone gives it
do
  local list = {"contact_lost", "contact_lost.t", "contact_lost.phi", "min:contact.force"}
  local ct = train:compliant{}
  for _, model in ipairs{train, ct} do
    local res = camdyn.sweep{model = model, vary = {speed = {8000*rpm}}, threads = 1,
      run = function(p) return {speed = p.speed, revolutions = 1} end, measure = list}
    T.eq(res.rows[1].contact_lost, true, model == ct and "compliant: contact_lost" or "rigid: contact_lost")
    local h = model:run{speed = 8000*rpm, revolutions = 1}
    T.eq(res.rows[1]["contact_lost.phi"], h:measure("contact_lost.phi"), "contact_lost.phi as the run's")
    T.eq(res.rows[1]["contact_lost.t"], h:measure("contact_lost.t"), "contact_lost.t as the run's")
  end
end

---------------------------------------------------------------- the float speed's angle, unwrapped
-- The paper's train floats from 6614.7 rpm, first in its second revolution:
-- the angle was wrapped to 175.3 deg, where a run at that speed does not
-- separate in its first revolution.
do
  local ct = train:compliant{}
  local w, phi = ct:float_speed{}
  local h = ct:run{speed = w, revolutions = 2}
  T.eq(phi, h:measure("separation.phi"), "the angle is where a run at that speed first floats")
  T.ok(phi > 2 * pi, "unwrapped: " .. phi / deg .. " deg")
  T.raises(function() ct:float_speed{step_angle = 0} end, "ct:float_speed", "step_angle must be in (0, 30] deg")
  T.raises(function() ct:float_speed{to = 1e300} end, "ct:float_speed", "needs 0 < from < to <= 1e6 rad/s")
end

---------------------------------------------------------------- the drop
-- The valve alone: the rocker is lifted clear (its link held open), so the
-- rebound with no lash is the one with lash (before, the rocker met the
-- valve as it met the seat: 0.650 for restitution 0.8). Against a one-degree
-- model of the valve on the seat's Hunt-Crossley law under the spring and
-- its weight (the valve opens downwards: gravity pulls it open), integrated
-- here by RK4: m z'' = -c (z + b) + m g + F_s.
do
  local e = 0.8
  local alpha = debug.getregistry()["camdyn.internal"].hunt_crossley(e)
  local m, c, b, g, ks, h0 = 0.1, 30e3, 8*mm, 9.81, 5e7, 1*mm
  local function acc(z, v, vi)
    local F = -c * (z + b) + m * g
    if z < 0 then F = F + math.max(0, ks * -z * (1 + alpha / vi * -v)) end
    return F / m
  end
  -- the fall and the impact, by RK4 with a fine step; the impact's speed
  -- from energy: v^2 = 2 (c (b + h0/2) - m g) h0 / m
  local vin = math.sqrt(2 * (c * (b + h0 / 2) - m * g) * h0 / m)
  local z, v, dt = 0, -vin, 1e-9
  while true do
    local k1z, k1v = v, acc(z, v, vin)
    local k2z, k2v = v + dt / 2 * k1v, acc(z + dt / 2 * k1z, v + dt / 2 * k1v, vin)
    local k3z, k3v = v + dt / 2 * k2v, acc(z + dt / 2 * k2z, v + dt / 2 * k2v, vin)
    local k4z, k4v = v + dt * k3v, acc(z + dt * k3z, v + dt * k3v, vin)
    local zn = z + dt / 6 * (k1z + 2 * k2z + 2 * k3z + k4z)
    v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    if zn >= 0 and v > 0 then break end
    z = zn
  end
  local ref = v / vin
  for _, lash in ipairs{0, 0.2*mm} do
    local ct = train:compliant{seat = {restitution = e}, link = {lash = lash}}
    local d = ct:drop{height = h0}
    local ev = d:events()
    T.eq(ev[1].kind, "seat.impact", "lash " .. lash .. ": the valve lands on its seat")
    T.near(ev[1].speed, vin, 1e-6 * vin, "at the energy's speed")
    T.eq(ev[2].kind, "seat.lift", "and leaves it: no link in the way")
    T.near(ev[2].speed / ev[1].speed, ref, 2e-4, string.format("lash %g: rebound %.4f, the one-degree model's %.4f",
      lash, ev[2].speed / ev[1].speed, ref))
    T.eq(d:max("link.force"), 0, "the rocker never touches it")
    T.eq(d:info().speed, 0, "the cam stands still: speed 0, and the history knows it is a drop")
    T.ok(tostring(d):find("the valve let go above its seat", 1, true), "its summary says so")
  end
  T.ok(ref < e - 0.01, "the preload keeps pressing: the rebound (" .. ref .. ") is below the restitution")
  -- a short slice of a slow run is no drop
  local slow = train:run{speed = 1e-3, t_end = 1e-3, step = 1e-5}
  T.ok(not tostring(slow):find("let go above its seat", 1, true), "a very slow run is not told as a drop")
  local sl = train:compliant{}:run{speed = 3000*rpm, revolutions = 1}:slice(0.001, 0.001 + 1e-9)
  T.ok(not tostring(sl):find("let go above its seat", 1, true), "nor a short slice of a run")
end

---------------------------------------------------------------- the summary's story
-- It says what the events say: a valve that did not reseat (issue 19.7), a
-- hop on a ramp told as one, separations "only while the valve was shut"
-- only when they were, an unusual train noted (19.6).
do
  local h = train:compliant{spring = {mass = 0.04, elements = 6}}:run{speed = 8000*rpm, revolutions = 2}
  local s = tostring(h)
  T.ok(h[#h]["valve.z"] > 0.2*mm and h[#h]["valve.z_rigid"] == 0, "at 720 deg the valve is open, the cam closed")
  T.ok(s:find("the valve did not reseat after φ = ", 1, true), "the summary says it did not reseat:\n" .. s)
  T.ok(s:find("it never landed: no seating_velocity", 1, true), "and why seating_velocity is nan")
  T.ok(h:measure("seating_velocity") ~= h:measure("seating_velocity"), "(it is nan)")
  -- a run that ends with the cam still lifting the valve ends mid-lift
  local mid = tostring(train:compliant{}:run{speed = 3000*rpm, revolutions = 1, phi0 = 90*deg})
  T.ok(not mid:find("did not reseat", 1, true), "a run ending mid-lift is no valve left open:\n" .. mid)
  local hop = tostring(ctl:run{speed = 5000*rpm, revolutions = 3, step_angle = 0.125*deg})
  T.ok(hop:find("hopped off the cam on a ramp", 1, true) and not hop:find("the valve floats", 1, true)
    and not hop:find("only while the valve was shut", 1, true), "a ramp hop is told as one:\n" .. hop)
  local shut = tostring(train:compliant{}:run{speed = 6000*rpm, revolutions = 2})
  T.ok(shut:find("only while the valve was shut", 1, true), "the landing's jolt is told so:\n" .. shut)
  -- the lecture's soft link started where the valve is open: pressed 2.9 mm
  local soft = paper{spring = {stiffness = 30e3, preload = 200 / 30e3}}:compliant{link = {stiffness = 127.9e3}}
  local ss = tostring(soft:run{speed = 1000*rpm, revolutions = 1, phi0 = 180*deg})
  T.ok(ss:find("note: at rest the link is pressed", 1, true) and ss:find("a soft link", 1, true),
    "a soft link runs, with a note:\n" .. ss)
end

---------------------------------------------------------------- absurd inputs
do
  local ct = train:compliant{}
  T.raises(function() ct:drop{height = 1*mm, t_end = 5e-324} end, "ct:drop", "t_end must be from 1e-6 to 100 s",
    "4.94")
  T.raises(function() ct:run{speed = 1e18, revolutions = 1} end, "ct:run", "speed must be at most 1e+06 rad/s")
  T.raises(function() ct:run{speed = 3000*rpm, revolutions = 1, phi0 = 1e17} end, "ct:run", "phi0 must be within")
  T.raises(function() ct:run{speed = 3000*rpm, revolutions = 1, atol = 1e18} end, "ct:run", "atol must be at most")
  T.raises(function() ct:run{torque = 1, omega0 = 1e18, t_end = 1e-3} end, "ct:run", "omega0 must be at most")
  T.raises(function() ct:run{speed = 5e-324, revolutions = 1} end, "ct:run", "speed = 4.94", "too slow for revolutions = 1")
  T.raises(function() ct:run{speed = 5e-324, t_end = 0.01} end, "ct:run", "too slow for the samples", "give step")
  -- (the rigid train's worked instant: N = -inf at 1e160 rad/s, and train:state "agreed")
  T.raises(function() train:explain{speed = 1e160, text = true} end, "train:explain", "speed must be at most 1e6 rad/s")
  local ok, msg = pcall(ct.run, ct, {speed = 3000*rpm, revolutions = 1e300})
  T.ok(not ok and #msg < 200 and msg:find("7.2e+302 samples", 1, true), "revolutions = 1e300: a short number: " .. msg)
end

T.done()
