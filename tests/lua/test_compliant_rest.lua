-- test_compliant_rest.lua: where a compliant run starts. A run started on a
-- cam flank starts with the follower moving with the cam, no damper loaded
-- (issue 20.4); lash without gravity has a rest, or a stated convention
-- (issue 20.8); a soft link, the lecture's follower of low natural frequency,
-- runs (issue 19.6) and rings after a cycloidal rise as the closed form says.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg
local pi = math.pi

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local function paper(over)
  local p = {cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
  for k, v in pairs(over or {}) do p[k] = v end
  return camdyn.valvetrain(p)
end

---------------------------------------------------------------- a start on a flank
-- The parts start moving with the cam, in the balance of the contacts'
-- springs: no damper is loaded, so every acceleration is 0 at t = 0 (the
-- tappet held still against the moving cam loaded a Hunt-Crossley contact
-- with the cam's full velocity: "no state of rest" on most of the closing
-- flank, even at 1 rad/s).
do
  local y = function(phi) return 5*mm * (1 - math.cos(phi)) end
  local v = function(phi) return 5*mm * math.sin(phi) end
  for _, o in ipairs{{contact = {restitution = 0.3}}, {contact = {damping_ratio = 0.5}, link = {damping_ratio = 0.5}},
                     {seat = {restitution = 0.3}, spring = {mass = 0.04, elements = 4}}} do
    local ct = paper():compliant(o)
    for _, phi0 in ipairs{30*deg, 129*deg, 250*deg} do
      for _, w in ipairs{1, 300} do
        local h = ct:run{speed = w, t_end = 1e-4, step = 1e-5, phi0 = phi0}
        local s = h[1]
        local label = string.format("%s at %g deg, %g rad/s", next(o), phi0 / deg, w)
        T.near(s["tappet.v"], v(phi0) * w, 1e-12, label .. ": the tappet moves with the cam")
        T.near(s["valve.v"], 1.5 * v(phi0) * w, 1e-12, label .. ": the valve with it")
        T.near(s["tappet.a"], 0, 1e-6, label .. ": the tappet's forces balance")
        -- the valve's too, but for the coils' dampers: the spring is being
        -- compressed at the valve's speed, each of its n + 1 segments at
        -- v / (n + 1), and its first damper loads the valve
        local k = ct:terms()
        local n = k.spring.elements
        local damp = n > 0 and k.cseg * s["valve.v"] / (n + 1) or 0
        T.near(s["valve.a"] * k.m2, -damp, 1e-6, label .. ": the valve's forces balance" ..
          (n > 0 and " (less the coils' damper)" or ""))
        T.near(s["valve.z"], 1.5 * s["tappet.y"] - s["link.force"] / k.link.stiffness, 1e-12,
          label .. ": the valve rides the cam, the link pressed by the spring")
      end
    end
  end
end

---------------------------------------------------------------- lash without gravity
-- gravity < 0 pulls the tappet off the cam against the rocker: the link
-- carries its weight, m3 |g| / (l2/l1), the lash is open at the cam. gravity =
-- 0: held by neither contact, the tappet could be anywhere in the lash; by
-- convention it touches the cam (as the least weight would put it).
do
  local lash = 0.2*mm
  local h = paper{gravity = -9.81}:compliant{link = {lash = lash}}:run{speed = 3000*rpm, revolutions = 1}
  local s = h[1]
  T.near(s["link.force"], 0.08 * 9.81 / 1.5, 1e-9, "gravity < 0: the link carries the tappet's weight m3 |g| / ratio")
  T.eq(s["cam.force"], 0, "the cam carries nothing")
  T.near(s["cam.gap"] * 1.5 - s["valve.z"] - s["link.force"] / 2e7, lash, 1e-12,
    "the lash is open at the cam: the gap through the rocker = lash + z + the link's compression")
  local h0 = paper{gravity = 0}:compliant{link = {lash = lash}}:run{speed = 3000*rpm, revolutions = 1}
  local s0 = h0[1]
  T.eq(s0["cam.gap"], 0, "gravity = 0: the tappet touches the cam")
  T.eq(s0["cam.force"], 0, "with no force")
  T.near(s0["lash.gap"], lash + s0["valve.z"], 1e-15, "the lash open at the valve (on its seat, pressed in)")
  T.near(-s0["valve.z"], 240 / (5e7 + 30e3), 1e-15, "the valve on its seat under the preload")
end

---------------------------------------------------------------- a soft link
-- A valve of 0.1 kg on a link of f_n = 200 Hz with the valve spring
-- ((k_l + c) / m2 = (2 pi 200)^2), 200 N of preload, on a cam whose base circle
-- keeps the valve 7.5 mm open: the link is pressed 2.7 mm at rest, a sixth of
-- the valve's lift. It was refused ("more than a twentieth of the cam's lift"). The
-- tappet held on a stiff cam contact, the valve is a base-excited oscillator;
-- after a cycloidal rise of duration T it rings with amplitude
-- R = h_u |sin pi tau| / (pi tau |tau^2 - 1|), tau = T f_n, about the static
-- lift h_u = k_l (l2/l1) h / (k_l + c).
do
  local beta, h0, hl = 100*deg, 5*mm, 10*mm
  local function cyc(u) return u - math.sin(2 * pi * u) / (2 * pi) end
  local soft_cam = camdyn.cam.fn{base_radius = 20*mm, samples = 7200, lift = function(phi)
    local d = phi % (2 * pi)
    if d < beta then return h0 + hl * cyc(d / beta) end
    if d < pi then return h0 + hl end
    if d < pi + beta then return h0 + hl * (1 - cyc((d - pi) / beta)) end
    return h0
  end}
  local m2, c, fn, F0 = 0.1, 30e3, 200, 200
  local kl = (2 * pi * fn)^2 * m2 - c
  local tr = camdyn.valvetrain{cam = soft_cam, cam_inertia = 1e-3, tappet_mass = 0.08, gravity = 0,
    rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = m2, spring = {stiffness = c, preload = F0 / c}}
  local ct = tr:compliant{contact = {stiffness = 1e11, damping = 0}, link = {stiffness = kl, damping = 0}}
  local hu = kl * 1.5 * hl / (kl + c)
  for _, tau in ipairs{1.5, 2.5} do
    local Tr = tau / fn
    local w = beta / Tr
    local h = ct:run{speed = w, revolutions = 1, phi0 = 300*deg, step_angle = 0.0125*deg}
    if tau == 1.5 then
      -- on the base circle the link carries the spring: F0 + c (r h0 - d) = k_l d
      -- (to the cam contact's own 5 nm)
      T.near(h[1]["spring.force"] / kl, (F0 + c * 1.5 * h0) / (kl + c), 1e-8,
        "at rest the link is pressed 2.7 mm: a sixth of the valve's lift")
    end
    local t0 = 60*deg / w + Tr
    local d = h:slice(t0 + 0.1*deg / w, t0 + 79.9*deg / w)
    local R = (d:max("valve.z") - d:min("valve.z")) / 2
    local want = math.abs(math.sin(pi * tau)) / (pi * tau * math.abs(tau^2 - 1))
    if tau == 1.5 then T.near(want, 0.16977, 1e-5, "R/h at tau = 1.5 (the issue's number)") end
    T.near(R / hu / want, 1, 1e-4, string.format("tau = %g: the residual vibration R/h = %.6f, closed form %.6f", tau,
      R / hu, want))
  end
end

T.done()
