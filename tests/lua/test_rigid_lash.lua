-- The rigid model takes a lash (issue 23.2): the valve's lift is
-- max(0, (l2/l1) y - lash), the seat holds the valve and its spring until the
-- rocker takes the lash up, the timing at the valve follows, and the
-- compliant train built from it keeps the lash.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local e, r, lash = 5 * mm, 1.5, 0.2 * mm
local def = {cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = e}, cam_inertia = 1.0e-3, tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}}
local plain = camdyn.valvetrain(def)
def.lash = lash
local train = camdyn.valvetrain(def)
local w = 3000 * rpm
local h = train:run{speed = w, revolutions = 1}
local h0 = plain:run{speed = w, revolutions = 1}
-- the take-up angle: r e (1 - cos phi) = lash
local up = math.acos(1 - lash / (r * e))
for _, a in ipairs{5, 10, 13, 14, 60, 180, 300, 350} do
  local s = h:at_angle(a * deg)
  local y = e * (1 - math.cos(a * deg))
  T.near(s["valve.z"], math.max(0, r * y - lash), 1e-12, a .. " deg: valve.z = max(0, r y - lash)")
  if a * deg < up or a * deg > 2 * math.pi - up then
    T.near(s["spring.force"], 30e3 * 8 * mm, 1e-9, a .. " deg: the seat holds the spring at its preload")
    T.eq(s["valve.v"], 0, a .. " deg: the valve stands")
    -- the contact carries only the tappet side: (m3 + I40/l1^2) y'' w^2 + G3
    local ya = e * math.cos(a * deg) * w * w
    T.near(s["contact.force"], (0.080 + 4e-5 / (30 * mm) ^ 2) * ya + 0.080 * 9.81, 1e-9, a .. " deg: contact force")
  else
    T.near(s["valve.v"], r * e * math.sin(a * deg) * w, 1e-9, a .. " deg: the valve moves with the rocker")
  end
end
-- past the take-up everything matches the lash-free train with the lift shifted by the lash
local s1, s0 = h:at_angle(90 * deg), h0:at_angle(90 * deg)
T.near(s1["spring.force"], s0["spring.force"] - 30e3 * lash, 1e-9, "the spring is lash less compressed")
T.near(s1["contact.force"], s0["contact.force"] - r * 30e3 * lash, 1e-9, "the contact force by r c lash less")
-- the valve opens where train:timing (at the valve, with the train's own lash) says
local t = train:timing{check = 0}
T.near(t.open, up, 1e-6, "train:timing uses the train's lash")
local opened
for i = 1, #h do if h[i]["valve.z"] > 0 then opened = h[i].phi break end end
T.ok(opened >= up and opened - up <= 0.5 * deg + 1e-9, "the run opens the valve in the sample after the take-up")
-- the jump speed and sweeps see it; without lash nothing changes
T.ok(train:jump_speed() > 0, "jump speed with lash")
local res = camdyn.sweep{model = train, vary = {speed = {2000 * rpm, 3000 * rpm}}, run = function(p)
  return {speed = p.speed, revolutions = 1} end, measure = {"max:valve.z", "min:contact.force", "max:spring.force"}}
T.eq(res.rows[2]["max:valve.z"], (h:max("valve.z")), "a sweep's measure equals the run's")
T.near(res.rows[2]["max:valve.z"], r * 2 * e - lash, 1e-9, "the valve opens r 2e - lash")
T.eq(plain:run{speed = w, revolutions = 1}:max("contact.force"), (h0:max("contact.force")), "lash 0 is the old model")
-- a dynamic run with lash
local hd = train:run{torque = {stall = 10, no_load_speed = 3200 * rpm}, omega0 = 3000 * rpm, t_end = 0.05}
T.ok(hd:max("valve.z") > 14 * mm, "a dynamic run with lash lifts the valve")
-- the compliant train keeps the lash unless told otherwise
T.near(train:compliant{}:terms().lash, lash, 1e-15, "train:compliant{} keeps the rigid lash")
T.near(train:compliant{link = {lash = 0.1 * mm}}:terms().lash, 0.1 * mm, 1e-15, "link.lash overrides it")
-- an engine speed: the cam at half of it
local hc = train:run{crank_speed = 2 * w, revolutions = 1}
T.eq(hc:max("contact.force"), (h:max("contact.force")), "crank_speed = 2 w is speed = w")
T.near(hc:info().speed or hc:get("omega")[1], w, 1e-9, "the cam turns at half the crank's speed")
local hcc = train:compliant{}:run{crank_speed = 2 * w, revolutions = 1}
T.near(hcc:get("omega")[1], w, 1e-9, "a compliant run too")
local rs = camdyn.sweep{model = train, vary = {n = {6000 * rpm}}, run = function(p) return {crank_speed = p.n} end,
  measure = {"max:valve.v"}}
T.eq(rs.rows[1]["max:valve.v"], (h:max("valve.v")), "and a sweep's runs")
T.raises(function() train:run{speed = w, crank_speed = w} end, "train:run", "not both")
T.raises(function() train:run{crank_speed = -1} end, "train:run", "crank_speed must be > 0")
-- bad input
def.lash = -1
T.raises(function() camdyn.valvetrain(def) end, "camdyn.valvetrain", "lash must be >= 0 m")
def.lash = 16 * mm
T.raises(function() camdyn.valvetrain(def) end, "camdyn.valvetrain", "below the valve's lift")
T.done()
