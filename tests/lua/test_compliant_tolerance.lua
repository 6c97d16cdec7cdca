-- test_compliant_tolerance.lua: a compliant train's motion is integrated even
-- under a prescribed speed, so ct:run{speed = ...} (and a sweep of compliant
-- trains) takes the integrator's options rtol, atol and method, and they do
-- what they say: a tighter tolerance takes more steps and lands closer to a
-- much tighter run. The rigid train's kinematic run, exact from the cam, still
-- refuses them.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
local ct = train:compliant{}
local w = 6000*rpm

-- the largest valve.z error over the samples against a run at 1e-12
local ref = ct:run{speed = w, revolutions = 1, rtol = 1e-12, atol = 1e-12}
local function zerr(h)
  local e = 0
  for i = 1, #h do
    local s = h[i]
    e = math.max(e, math.abs(s["valve.z"] - ref:at(s.t)["valve.z"]))
  end
  return e
end
local loose = ct:run{speed = w, revolutions = 1, rtol = 1e-5, atol = 1e-5}
local tight = ct:run{speed = w, revolutions = 1, rtol = 1e-9, atol = 1e-9}
T.eq(loose:info().rtol, 1e-5, "ct:run{speed = ..., rtol = 1e-5} keeps its rtol")
T.eq(loose:info().atol, 1e-5, "and its atol")
T.ok(loose:info().steps < tight:info().steps, "a looser tolerance takes fewer steps: " ..
  loose:info().steps .. " < " .. tight:info().steps)
local el, et = zerr(loose), zerr(tight)
T.ok(et < el / 30, string.format("rtol 1e-9 lands much closer to the 1e-12 run than rtol 1e-5 (%.3g, %.3g m)", et, el))
T.ok(et < 1e-10, "rtol 1e-9: valve.z within 1e-10 m of the 1e-12 run: " .. et)

-- another method is another integration of the same motion
local ck = ct:run{speed = w, revolutions = 1, method = "rkck"}
T.eq(ck:info().method, "rkck", "method applies to a compliant speed run")
T.ok(zerr(ck) < 1e-8, "rkck at the default tolerance agrees with rk8pd's tight run: " .. zerr(ck))

-- a sweep of compliant trains passes them on: each row measures what the
-- same run gives alone
local res = camdyn.sweep{model = ct, vary = {speed = {5000*rpm, w}}, threads = 1,
  run = function(p) return {speed = p.speed, revolutions = 1, rtol = 1e-5, atol = 1e-5} end,
  measure = {"max:valve.z"}}
T.eq(res.rows[2]["max:valve.z"], loose:max("valve.z"), "a sweep's run takes rtol/atol for a compliant train")

-- what still does not apply
T.raises(function() ct:run{speed = w, omega0 = 3} end, "ct:run", "omega0 applies to dynamic runs")
T.raises(function() train:run{speed = w, rtol = 1e-6} end, "train:run", "rtol applies to dynamic runs")
T.raises(function() ct:run{speed = w, rtol = -1} end, "ct:run", "rtol must be in (0, 1) (got -1)")
T.raises(function() ct:run{speed = w, atol = 0} end, "ct:run", "atol must be > 0 (got 0)")
T.raises(function() ct:drop{height = 1*mm, rtol = 2} end, "rtol must be in (0, 1) (got 2)")
T.raises(function() ct:float_speed{atol = -1} end, "atol must be > 0 (got -1)")
T.raises(function() ct:run{speed = w, method = "euler"} end, "ct:run", "unknown method 'euler'")
T.raises(function() ct:run{speed = w, h = 1e-6} end, "h is rk4's fixed step")

T.done()
