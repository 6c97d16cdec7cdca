-- test_limits.lua: inputs that are finite but too large (issue 14.11, 14.12):
-- each is refused with a message saying what to change, never a NaN that
-- travels on, a hang or a huge string.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local mm, deg = camdyn.units.mm, camdyn.units.deg

T.raises(function() camdyn.cam.eccentric{radius = 1e300, eccentricity = 1, follower = "knife"} end,
  "camdyn.cam.eccentric", "not a finite number")
T.raises(function() camdyn.law("poly", {0, 0, 0}, {1, 0, 1e308}) end, "camdyn.law", "not finite on [0, 1]")
local r = camdyn.range(-1e308, 1e308, 3)
T.eq(r[2], 0, "camdyn.range(-1e308, 1e308, 3) is {-1e308, 0, 1e308}")
T.eq(r[1], -1e308, "its first end")
T.eq(r[3], 1e308, "its last end")
T.raises(function()
  camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}, valve_mass = 1e308,
    rocker = {l1 = 30*mm, l2 = 45*mm}, spring = {stiffness = 3e4}}
end, "camdyn.valvetrain", "valve_mass", "overflows")

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local tr = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, valve_mass = 0.1, rocker = {l1 = 30*mm, l2 = 45*mm},
  spring = {stiffness = 3e4}}
T.raises(function() cam:plot{width = math.huge, text = true} end, "cam:plot", "width must be a whole number from 4 to 4000")
T.raises(function() cam:plot{height = 1e9, text = true} end, "cam:plot", "height must be a whole number")
T.raises(function() tr:draw{width = 1e9, text = true} end, "train:draw", "width")
T.raises(function() tr:animate{width = 0.5} end, "train:animate", "width")
T.ok(#cam:plot{width = 40, text = true} > 0, "a sensible width still draws")

-- a torque that turns NaN stops the run with the time, rather than a history
-- whose extremes would skip it
T.raises(function() tr:run{torque = function(t) return t > 0.004 and 0 / 0 or 0 end, omega0 = 100, t_end = 0.01} end,
  "train:run", "non-finite value at t = 0.004")
T.done()
