-- test_compliant.lua: the compliant valve train against independent truth:
-- the rigid limit, closed-form natural frequencies, Hunt-Crossley and
-- dashpot restitution, the base-excited oscillator's residual vibration,
-- energy balance, float near the rigid jump speed, and bad input.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg
local pi, sqrt = math.pi, math.sqrt

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local function paper(over)
  local p = {cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
  for k, v in pairs(over or {}) do p[k] = v end
  return camdyn.valvetrain(p)
end
local train = paper()

---------------------------------------------------------------- the rigid limit
-- Stiff contacts and link, no lash, a massless spring: the valve's lift
-- converges to the rigid kinematic run's at first order in 1/k (the parts'
-- static deflection), and the cam's force to the rigid contact force while
-- the valve is open (on the base circle the seat, not the cam, carries the
-- spring's preload: there the rigid model's permanent contact is the idealization).
do
  local w = 3000*rpm
  local r = train:run{speed = w, revolutions = 1}
  local ez, eN = {}, {}
  for i, k in ipairs{1e8, 1e9, 1e10} do
    local ct = train:compliant{contact = {stiffness = k}, link = {stiffness = k}, seat = {stiffness = k}}
    local h = ct:run{speed = w, revolutions = 1}
    local z, N = 0, 0
    for j = 1, #h, 3 do
      local s = h[j]
      local q = r:at(s.t)
      z = math.max(z, math.abs(s["valve.z"] - q["valve.z"]))
      if q["valve.z"] > 0.5*mm then N = math.max(N, math.abs(s["cam.force"] - q["contact.force"])) end
    end
    ez[i], eN[i] = z, N
  end
  T.near(ez[1] / ez[2], 10, 1, "rigid limit: valve.z error falls tenfold per decade of stiffness (1e8 -> 1e9)")
  T.near(ez[2] / ez[3], 10, 1, "rigid limit: valve.z error falls tenfold per decade of stiffness (1e9 -> 1e10)")
  T.ok(ez[3] < 1e-6, "rigid limit: valve.z within a micrometre at 1e10 N/m: " .. ez[3])
  T.ok(eN[2] < eN[1] / 3 and eN[3] < eN[2] / 3, "rigid limit: the open valve's cam force converges: " ..
    table.concat(eN, ", "))
  -- the rigid contact force's peak, at the nose (phi = pi, y'' = -e):
  -- N = -B e w^2 + G3 + r (c (2 r e + b) - G5), 862.0 N at 3000 rpm
  local B, kr, e, g = 0.08 + 4e-5 / (30*mm)^2 + 0.1 * 1.5^2, 1.5, 5*mm, 9.81
  local Npeak = -B * e * w^2 + 0.08 * g + kr * (30e3 * (2 * kr * e + 8*mm) - 0.1 * g)
  T.near(r:max("contact.force"), Npeak, 1e-9 * Npeak, "the rigid run's peak contact force is the closed form's")
  T.ok(eN[3] < 0.01 * Npeak, "rigid limit: cam force within 1 % of the peak at 1e10 N/m: " .. eN[3])
end

-- Float begins at the rigid jump speed as the contacts stiffen.
do
  local wj = train:jump_speed()
  local stiff = train:compliant{contact = {stiffness = 1e9}, link = {stiffness = 1e9}, seat = {stiffness = 1e9}}
  local w, phi = stiff:float_speed{revolutions = 1}
  T.near(w / wj, 1, 0.01, "float speed of a stiff train within 1 % of the rigid jump speed")
  T.near(phi, pi, 10*deg, "it floats where the rigid contact force vanishes first (180 deg)")
  local soft = train:compliant{}
  local ws = soft:float_speed{revolutions = 1}
  T.ok(ws < w, "a compliant train floats earlier than a stiff one")
  local hf = soft:run{speed = ws * 1.05, revolutions = 1}
  local hh = soft:run{speed = ws * 0.9, revolutions = 1}
  T.eq(hf:measure("float"), 1, "5 % above its float speed it floats")
  T.eq(hh:measure("float"), 0, "10 % below it does not")
  T.ok(hf:measure("separation.phi") > 0, "separation.phi of a floating run")
end

---------------------------------------------------------------- natural frequencies
-- The two-mass model (massless spring) against the closed-form 2x2
-- generalized eigenproblem det(K - w^2 M) = 0: on its seat (k_s + c on the
-- valve) and off it, as during a lift (c alone): issue 19.2, float rings at
-- the valve-open modes (1817 and 5593 Hz for this train, not 3824 and 5712).
do
  local ct = train:compliant{}
  local k = ct:terms()
  local kc, kl, ks, c, kr = k.contact.stiffness, k.link.stiffness, k.seat.stiffness, 30e3, k.ratio
  local function two_mass(kv)
    local a, b, off = (kc + kl * kr * kr) / k.m1, (kl + kv) / k.m2, (kl * kr)^2 / (k.m1 * k.m2)
    return ((a + b) - sqrt((a - b)^2 + 4 * off)) / 2, ((a + b) + sqrt((a - b)^2 + 4 * off)) / 2
  end
  for _, seat in ipairs{"closed", "open"} do
    local l1, l2 = two_mass(seat == "closed" and ks + c or c)
    local modes = ct:modes{seat = seat}
    T.eq(#modes, 2, seat .. ": two masses, two modes")
    T.eq(modes[1].seat, seat, "each mode says where the valve is")
    T.near(modes[1].f, sqrt(l1) / (2 * pi), 1e-9 * modes[1].f, seat .. ": first frequency of the two-mass model")
    T.near(modes[2].f, sqrt(l2) / (2 * pi), 1e-9 * modes[2].f, seat .. ": second frequency of the two-mass model")
    -- its shape: (K11 - w^2 m1) v1 + K12 v2 = 0
    local v = modes[1].shape
    T.near((kc + kl * kr * kr - l1 * k.m1) * v.tappet - kl * kr * v.valve, 0, 1e-6 * kc, seat .. ": first mode shape")
  end
  T.near(ct:modes{seat = "open"}[1].f, 1817.5, 0.05, "the valve-open modes of the paper's train: 1817.5 Hz")
  -- both by default, the valve-open ones first
  local both = ct:modes()
  T.eq(#both, 4, "both sets by default")
  T.ok(both[1].seat == "open" and both[2].seat == "open" and both[3].seat == "closed", "the valve-open ones first")
  T.eq(both[3].f, ct:modes{seat = "closed"}[1].f, "the same modes")
  T.raises(function() ct:modes{seat = "up"} end, "ct:modes", 'seat must be "open"')
  T.raises(function() ct:modes{sea = "open"} end, "ct:modes", "unknown option 'sea'")
  -- a soft link: the valve-open mode is the link's, about sqrt((k_l + c) / m2)
  local soft = train:compliant{link = {stiffness = 1e6}}:modes{seat = "open"}
  T.near(soft[1].f, sqrt((1e6 + c) / 0.1) / (2 * pi), 0.03 * soft[1].f, "a soft link rings at its own ~510 Hz open")
  -- the valve's ringing in a 6000 rpm run: its deviation from the rigid lift
  -- crosses its mean at the valve-open mode's rate, not the seated one's
  local h = ct:run{speed = 6000*rpm, revolutions = 1, step = 2e-6}
  local d = h:slice(0.0015, 0.0035)
  local z = d:get("valve.deviation")
  local mean = 0
  for i = 1, #z do mean = mean + z[i] / #z end
  local cross = 0
  for i = 2, #z do if (z[i - 1] - mean) * (z[i] - mean) < 0 then cross = cross + 1 end end
  T.near(cross / 2 / 0.002, 1817.5, 250, "the open valve rings near 1817 Hz: " .. cross / 2 / 0.002 .. " Hz")
end

-- The spring chain between (nearly) fixed ends: a uniform chain of n masses
-- and n + 1 springs, w_r = 2 sqrt(k_seg / m_e) sin(r pi / (2 (n + 1))).
do
  local heavy = paper{valve_mass = 1e3, tappet_mass = 1e3, gravity = 0}   -- (its weight would hang it open)
  local n, ms, c = 8, 0.05, 30e3
  local ct = heavy:compliant{spring = {mass = ms, elements = n}}
  local modes = ct:modes{seat = "closed"}
  local kseg, me = (n + 1) * c, ms / n
  local chain = {}
  for _, m in ipairs(modes) do if math.abs(m.shape.valve) < 1e-3 and math.abs(m.shape.tappet) < 1e-3 then chain[#chain + 1] = m.f end end
  T.eq(#chain, n, "the chain's own modes")
  for r = 1, n do
    local w = 2 * sqrt(kseg / me) * math.sin(r * pi / (2 * (n + 1)))
    T.near(chain[r], w / (2 * pi), 1e-4 * chain[r], "chain mode " .. r .. " against the uniform chain's closed form")
  end
  -- and its first mode tends to the distributed spring's, f1 = 1/2 sqrt(c/m_s),
  -- at first order in 1/n: the n interior masses leave a chain's end masses
  -- out, f1(n) = f1 sqrt(n / (n + 1)) (1 + O(1/n^2)) ~ f1 (1 - 1/(2n))
  local f_cont = 0.5 * sqrt(c / ms)
  local err = {}
  for i, ne in ipairs{4, 8, 16} do
    local m = heavy:compliant{spring = {mass = ms, elements = ne}}:modes{seat = "closed"}
    local f1
    for _, x in ipairs(m) do if math.abs(x.shape.valve) < 1e-3 and math.abs(x.shape.tappet) < 1e-3 then f1 = x.f break end end
    err[i] = math.abs(f1 - f_cont)
  end
  T.near(err[1] / err[2], 2, 0.15, "first surge mode converges at first order (4 -> 8 elements)")
  T.near(err[2] / err[3], 2, 0.1, "first surge mode converges at first order (8 -> 16 elements)")
  T.near(err[3] / f_cont, 1 / 32, 0.004, "16 elements: about 1/(2n) below the distributed spring")
end

---------------------------------------------------------------- restitution
-- A valve dropped on its seat. No preload and no gravity: it falls by the
-- spring alone, v_in = h sqrt(c / m2), and during the short impact the
-- spring's force (c times a micrometre) is negligible, so the rebound is the
-- contact law's free restitution.
do
  local free = paper{gravity = 0, spring = {stiffness = 30e3, preload = 0}}
  local h = 1*mm
  for _, r in ipairs{0.3, 0.6, 0.9} do
    local ct = free:compliant{seat = {stiffness = 5e9, restitution = r}, link = {lash = 2*mm}}
    local hist = ct:drop{height = h, t_end = 0.03}
    local ev = hist:events()
    T.eq(ev[1].kind, "seat.impact", "the drop ends on the seat")
    T.near(ev[1].speed, h * sqrt(30e3 / 0.1), 1e-7, "seating velocity of the drop: h sqrt(c/m)")
    T.eq(ev[2].kind, "seat.lift", "and rebounds")
    T.near(ev[2].speed / ev[1].speed, r, 2e-5, "Hunt-Crossley rebound = restitution " .. r)
    T.near(ev[3].speed, ev[2].speed, 1e-6, "the next impact at the rebound's speed (no loss in flight)")
  end
  -- a linear dashpot clamped at zero force: it lets go where k d + c d' = 0,
  -- e = exp(-z w t*) |cos(wd t*) - z/sqrt(1-z^2) sin(wd t*)|, wd t* = pi - atan(2 z sqrt(1-z^2) / (1 - 2 z^2))
  local ks, m2 = 5e9, 0.1
  for _, z in ipairs{0.05, 0.2} do
    local c = 2 * z * sqrt(ks * m2)
    local ct = free:compliant{seat = {stiffness = ks, damping = c}, link = {lash = 2*mm}}
    local ev = ct:drop{height = h, t_end = 0.03}:events()
    local q = sqrt(1 - z * z)
    local th = pi - math.atan(2 * z * q / (1 - 2 * z * z))
    local w = sqrt(ks / m2)
    local e = math.exp(-z * th / q) * math.abs(math.cos(th) - z / q * math.sin(th))
    T.near(ev[2].speed / ev[1].speed, e, 2e-5, "clamped dashpot rebound, damping ratio " .. z)
    -- and the contact lasts t* = th / w_d, where the clamp lets go (to the
    -- valve spring's share of the stiffness, c / k_s = 6e-6)
    T.near(ev[2].t - ev[1].t, th / (w * q), 1e-5 * th / (w * q), "the clamped contact's duration, ratio " .. z)
  end
  -- bounces counted, and their height
  local ct = free:compliant{seat = {stiffness = 5e9, restitution = 0.5}, link = {lash = 2*mm}}
  -- a harmonic flight lasts half the spring's period, whatever its height:
  -- impacts at 1/4, 3/4, 5/4, ... periods
  local period = 2 * pi / sqrt(30e3 / 0.1)
  local hist = ct:drop{height = h, t_end = 2.4 * period}
  T.eq(hist:measure("bounces"), 4, "a drop bounces: impacts at 1/4, 3/4, 5/4, 7/4 and 9/4 periods, four after the first")
  -- after an impact at v the valve rises to (v e)^2 / (2 ...) of the spring: h e for a harmonic fall
  T.near(hist:measure("bounce_height"), 0.5 * h, 1e-3 * h, "the first bounce rises to e times the drop")
  T.near(hist:measure("seating_velocity"), h * sqrt(30e3 / 0.1), 1e-7, "seating_velocity measure")
end

---------------------------------------------------------------- residual vibration
-- After a cycloidal rise of duration T the valve on its link (stiffness kl,
-- with the valve spring c) rings like a base-excited oscillator, amplitude
-- A = h_u a^2 2|sin(w T / 2)| / (w T |a^2 - w^2|), a = 2 pi / T, w^2 = (kl + c) / m2,
-- about u = kl (l2/l1) h / (kl + c).
do
  local seg = camdyn.cam.segments{base_radius = 20*mm, {"rise", 100*deg, lift = 10*mm, law = "cycloidal"},
    {"dwell", 80*deg}, {"return", 100*deg, law = "cycloidal"}, {"dwell", 80*deg}}
  local tr = camdyn.valvetrain{cam = seg, cam_inertia = 1e-3, tappet_mass = 0.08, gravity = 0,
    rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 0}}
  local kl, c, m2, kr, lift = 1e7, 30e3, 0.1, 1.5, 10*mm
  local ct = tr:compliant{contact = {stiffness = 1e11, damping = 0}, link = {stiffness = kl, damping = 0}}
  local w = 1000*rpm
  local h = ct:run{speed = w, revolutions = 1, step_angle = 0.05*deg}
  local Tr = 100*deg / w
  local d = h:slice(Tr + 0.1*deg / w, Tr + 79.9*deg / w)
  local zmax, zmin = d:max("valve.z"), d:min("valve.z")
  local hu = kl * kr * lift / (kl + c)
  local om = sqrt((kl + c) / m2)
  local a = 2 * pi / Tr
  local A = hu * a^2 * 2 * math.abs(math.sin(om * Tr / 2)) / (om * Tr * math.abs(a^2 - om^2))
  T.near((zmax - zmin) / 2, A, 0.01 * A, "residual vibration after a cycloidal rise: the closed form's amplitude")
  T.near((zmax + zmin) / 2, hu, 1e-3 * A + 1e-8, "about the static lift of the link and spring")
end

---------------------------------------------------------------- energy
-- kinetic + potential + dissipated changes only by the input (the drive's
-- work): with lash, bounces, a damped spring chain and float.
do
  local ct = train:compliant{link = {lash = 0.2*mm}, spring = {mass = 0.04, elements = 6}}
  local h = ct:run{speed = 5000*rpm, revolutions = 2}
  local e0 = h[1]["energy.total"] - h[1]["energy.input"]
  local worst, scale = 0, 0
  for i = 1, #h do
    local s = h[i]
    worst = math.max(worst, math.abs(s["energy.total"] - s["energy.input"] - e0))
    scale = math.max(scale, math.abs(s["energy.input"]))
  end
  T.ok(#h:events() > 4, "a run with events")
  T.ok(h[#h]["energy.dissipated"] > 0, "the dampers dissipated energy")
  T.ok(worst < 1e-6 * (scale + math.abs(e0)), "energy balance holds to 1e-6: " .. worst)
  -- the spring surges
  T.ok(h:max("spring.surge") > 1e-6, "a massive spring surges")
  T.ok(#h:channels() > 25, "the compliant channels")
  -- the rigid model's lift at the same angle, and the valve's departure from it
  local wz, wd = 0, 0
  for i = 1, #h, 5 do
    local s = h[i]
    wz = math.max(wz, math.abs(s["valve.z_rigid"] - 1.5 * 5*mm * (1 - math.cos(s.phi))))
    wd = math.max(wd, math.abs(s["valve.deviation"] - (s["valve.z"] - s["valve.z_rigid"])))
  end
  T.ok(wz < 1e-12, "valve.z_rigid = (l2/l1) e (1 - cos phi): " .. wz)
  T.ok(wd == 0, "valve.deviation = valve.z - valve.z_rigid: " .. wd)
end

-- A motor drives the cam, loaded by the contact force's reaction: the speed
-- breathes as the rigid train's does, the energy balance holds with the
-- motor's work as input, and a Lua torque function gives the same run.
do
  local ct = train:compliant{}
  local motor = {stall = 10, no_load_speed = 3200*rpm}
  local h = ct:run{torque = motor, omega0 = 3000*rpm, t_end = 0.05}
  local hr = train:run{torque = motor, omega0 = 3000*rpm, t_end = 0.05}
  T.near(h:min("omega") / hr:min("omega"), 1, 1e-3, "driven: the slowest speed as the rigid train's")
  T.near(h:max("omega") / hr:max("omega"), 1, 1e-3, "driven: the fastest speed as the rigid train's")
  local e0, worst = h[1]["energy.total"] - h[1]["energy.input"], 0
  for i = 1, #h do worst = math.max(worst, math.abs(h[i]["energy.total"] - h[i]["energy.input"] - e0)) end
  T.ok(worst < 1e-7 * h[#h]["energy.input"], "driven: energy balance with the motor's work: " .. worst)
  local hf = ct:run{torque = function(t, phi, omega) return 10 * (1 - omega / (3200*rpm)) end, omega0 = 3000*rpm,
    t_end = 0.01}
  T.near(hf:at(0.01).omega, h:at(0.01).omega, 1e-9 * h:at(0.01).omega, "a Lua torque function gives the motor's run")
end

---------------------------------------------------------------- contact mechanics
-- Along the normal N / cos(alpha), across the guide N tan(alpha), and Hertz's
-- line-contact pressure sqrt(N/w E* (1/R_cam + 1/r) / pi), E* = E / (2 (1 - nu^2)):
-- an eccentric disc's surface is a circle of its radius R everywhere.
do
  local R, r, w, E, nu = 20*mm, 8*mm, 10*mm, 210e9, 0.3
  local rc = camdyn.cam.eccentric{radius = R, eccentricity = 5*mm,
    follower = {kind = "roller", radius = r, offset = 3*mm, width = w}}
  local tr = paper{cam = rc}
  local Es = E / (2 * (1 - nu * nu))
  for _, h in ipairs{tr:run{speed = 3000*rpm, revolutions = 1}, tr:compliant{}:run{speed = 3000*rpm, revolutions = 1}} do
    local worst_n, worst_s, worst_p = 0, 0, 0
    for i = 1, #h, 17 do
      local s = h[i]
      local a = rc:pressure_angle(s.phi)
      local N = s["contact.force"]
      worst_n = math.max(worst_n, math.abs(s["contact.normal_force"] - N / math.cos(a)))
      worst_s = math.max(worst_s, math.abs(s["contact.side_force"] - N * math.tan(a)))
      local p = math.sqrt(math.max(N / math.cos(a), 0) / w * Es * (1 / R + 1 / r) / pi)
      worst_p = math.max(worst_p, math.abs(s["contact.stress"] - p) / 1e6)
    end
    T.ok(worst_n < 1e-9 and worst_s < 1e-9, "normal and side forces from the pressure angle (" .. h:info().model .. ")")
    T.ok(worst_p < 1e-6, "Hertz contact pressure against the hand formula, MPa (" .. h:info().model .. "): " .. worst_p)
  end
  -- without a width there is no stress to give
  local h0 = train:run{speed = 3000*rpm, revolutions = 1}
  T.ok(h0[10]["contact.stress"] ~= h0[10]["contact.stress"], "no width: contact.stress is NaN")
  T.raises(function() camdyn.cam.eccentric{radius = R, eccentricity = 5*mm, follower = {kind = "roller", radius = r, width = -1}} end,
    "follower.width must be >= 0")
  T.raises(function() camdyn.cam.eccentric{radius = R, eccentricity = 5*mm, follower = {kind = "roller", radius = r, nu = 0.7}} end,
    "follower.nu must be in [0, 0.5)")
end

---------------------------------------------------------------- coil bind
-- The coils close up when the valve has travelled spring.travel_to_solid from
-- its seat (installed height minus solid height; coil_bind is its older
-- name): a stop with the seat's law. 12 mm on the 15 mm eccentric lift binds
-- where 1.5 e (1 - cos phi) = 12 mm, phi = 126.9 deg (a little later: the
-- members give), and the stop's force is k_s (z - 12 mm) with an undamped
-- seat law. (The code once took it as the spring's whole compression, a stop
-- at 12 - 8 = 4 mm of lift: issue 19.6d.)
do
  local ct = train:compliant{spring = {travel_to_solid = 12*mm}, seat = {damping = 0}}
  T.eq(ct:terms().spring.travel_to_solid, 12*mm, "ct:terms() gives the travel to solid")
  local h = ct:run{speed = 1000*rpm, revolutions = 1}
  local bind
  for _, e in ipairs(h:events()) do if e.kind == "coil_bind" then bind = bind or e end end
  T.ok(bind ~= nil, "the run reaches coil bind")
  T.near(bind.phi, math.acos(1 - 12 / 7.5), 1.5*deg, "where the valve reaches 12 mm: " .. bind.phi / deg .. " deg")
  T.near(h:at(bind.t)["valve.z"], 12*mm, 1e-12, "at the valve's 12 mm")
  local worst, n = 0, 0
  for i = 1, #h do
    local s = h[i]
    local want = math.max(0, 5e7 * (s["valve.z"] - 12*mm))
    worst = math.max(worst, math.abs(s["coil_bind.force"] - want))
    if want > 0 then n = n + 1 end
  end
  T.ok(n > 10, "bound over " .. n .. " samples")
  T.ok(worst < 1e-6, "coil_bind.force = k_s (z - travel to solid): " .. worst .. " N")
  T.near(h:max("valve.z"), 12*mm + h:max("coil_bind.force") / 5e7, 1e-9, "the valve stops at the stop's deflection")
  T.eq(train:compliant{spring = {coil_bind = 12*mm}}:terms().spring.travel_to_solid, 12*mm, "coil_bind is the same length")
end

---------------------------------------------------------------- value checks (issue 20's audit)
-- The spring's damping from its free decay: a valve dropped on a stiff,
-- well-damped seat stays there, and the coils ring on between fixed ends in
-- their first mode (the higher ones, damped in proportion to their
-- frequency, die first): successive peaks of the middle coil fall by
-- e^(2 pi zeta), the period is the first mode's.
do
  local free = paper{gravity = 0}
  local ct = free:compliant{spring = {mass = 0.04, elements = 6, damping_ratio = 0.02},
    seat = {stiffness = 5e9, damping_ratio = 1}}
  local d = ct:drop{height = 1*mm, t_end = 0.03, step = 2e-6}
  local ev = d:events()
  local s = d:slice(ev[#ev].t + 0.01, 0.03)
  local t, z = s:get("t"), s:get("spring.surge")
  local peaks = {}
  for i = 2, #z - 1 do if z[i] > z[i - 1] and z[i] >= z[i + 1] and z[i] > 0 then peaks[#peaks + 1] = {t[i], z[i]} end end
  local N = #peaks
  T.ok(N >= 5, "the coils ring: " .. N .. " peaks")
  local zeta = math.log(peaks[1][2] / peaks[N][2]) / (2 * pi * (N - 1))
  T.near(zeta, 0.02, 0.0006, "spring.damping_ratio from the coils' free decay: " .. zeta)
  T.near((peaks[N][1] - peaks[1][1]) / (N - 1), 1 / ct:modes{seat = "closed"}[1].f, 5e-6, "at the first mode's period")
end

-- spring.base_force: for a massless spring it is the retainer's c (z + b);
-- for a chain compressed slowly (its inertia negligible) every segment is
-- compressed at v / (n + 1), so both ends feel c (z + b) plus the segments'
-- dampers c_seg v / (n + 1), the same sign as the compression rate.
do
  local h = train:compliant{}:run{speed = 3000*rpm, revolutions = 1}
  local worst = 0
  for i = 1, #h, 7 do
    local s = h[i]
    worst = math.max(worst, math.abs(s["spring.base_force"] - 30e3 * (s["valve.z"] + 8*mm)),
      math.abs(s["spring.force"] - s["spring.base_force"]))
  end
  T.ok(worst < 1e-9, "massless: base force = retainer force = c (z + b): " .. worst)
  local n = 6
  local ct = paper{gravity = 0}:compliant{spring = {mass = 0.04, elements = n, damping_ratio = 0.9}}
  local k = ct:terms()
  local hq = ct:run{speed = 100*rpm, revolutions = 1}
  local wb, wr, damp = 0, 0, 0
  for i = 1, #hq, 5 do
    local s = hq[i]
    if s["valve.z"] < 0.2*mm then goto next end   -- (away from the lift-off's and the landing's jolts)
    local want = 30e3 * (s["valve.z"] + 8*mm) + k.cseg * s["valve.v"] / (n + 1)
    wb = math.max(wb, math.abs(s["spring.base_force"] - want))
    wr = math.max(wr, math.abs(s["spring.force"] - want))
    damp = math.max(damp, math.abs(k.cseg * s["valve.v"] / (n + 1)))
    ::next::
  end
  T.ok(damp > 0.5, "the dampers' share is felt: up to " .. damp .. " N")
  T.ok(wb < 0.02 * damp, "quasi-static chain: base force = c (z + b) + c_seg v / (n + 1): off by " .. wb .. " N")
  T.ok(wr < 0.02 * damp, "and the retainer's: off by " .. wr .. " N")
end

-- The contacts' laws on a run's own channels: a dashpot from damping_ratio
-- is c = 2 zeta sqrt(k m); a Hunt-Crossley contact closed since its last
-- touch-down at speed v_i (1 mm/s from rest) presses k d (1 + alpha d' / v_i),
-- alpha the root for its restitution; the link's the same with lash.
do
  local hc = debug.getregistry()["camdyn.internal"].hunt_crossley
  local ct = train:compliant{contact = {damping_ratio = 0.1}, link = {damping_ratio = 0.07}, seat = {damping_ratio = 0.2}}
  local k = ct:terms()
  T.near(k.contact.damping, 2 * 0.1 * sqrt(1e8 * k.m1), 1e-9, "contact.damping_ratio: c = 2 zeta sqrt(k m1)")
  T.near(k.link.damping, 2 * 0.07 * sqrt(2e7 * k.m2), 1e-9, "link.damping_ratio: c = 2 zeta sqrt(k m2)")
  T.near(k.seat.damping, 2 * 0.2 * sqrt(5e7 * k.m2), 1e-9, "seat.damping_ratio: c = 2 zeta sqrt(k m2)")
  local hd = ct:run{speed = 3000*rpm, revolutions = 1}
  local wd = 0
  for i = 1, #hd, 3 do
    local s = hd[i]
    local dc, rate = s["cam.lift"] - s["tappet.y"], 5*mm * math.sin(s.phi) * 3000*rpm - s["tappet.v"]
    if s["cam.force"] > 0 then wd = math.max(wd, math.abs(s["cam.force"] - (1e8 * dc + k.contact.damping * rate))) end
  end
  T.ok(wd < 1e-6, "the cam contact's dashpot force k d + c d': " .. wd .. " N")
  local lash = 0.1*mm
  local ch = train:compliant{contact = {restitution = 0.6}, link = {restitution = 0.4, lash = lash}}
  local kh = ch:terms()
  T.eq(kh.contact.alpha, hc(0.6), "contact.restitution: alpha for 0.6")
  T.eq(kh.link.alpha, hc(0.4), "link.restitution: alpha for 0.4")
  local h = ch:run{speed = 4000*rpm, revolutions = 1}
  local vc, vl, ev, j = 1e-3, 1e-3, h:events(), 1
  local worst_c, worst_l, nc, nl = 0, 0, 0, 0
  for i = 1, #h do
    local s = h[i]
    while ev[j] and ev[j].t <= s.t do
      if ev[j].kind == "cam.contact" and not ev[j].value then vc = ev[j].speed end
      if ev[j].kind == "lash.close" and not ev[j].value then vl = ev[j].speed end
      j = j + 1
    end
    local dc = s["cam.lift"] - s["tappet.y"]
    local rc = 5*mm * math.sin(s.phi) * 4000*rpm - s["tappet.v"]
    if s["cam.force"] > 0 then
      nc = nc + 1
      worst_c = math.max(worst_c, math.abs(s["cam.force"] - 1e8 * dc * (1 + kh.contact.alpha * rc / vc)) / s["cam.force"])
    end
    local dl = 1.5 * s["tappet.y"] - s["valve.z"] - lash
    local rl = 1.5 * s["tappet.v"] - s["valve.v"]
    if s["link.force"] > 0 then
      nl = nl + 1
      worst_l = math.max(worst_l, math.abs(s["link.force"] - 2e7 * dl * (1 + kh.link.alpha * rl / vl)) / s["link.force"])
    end
  end
  T.ok(nc > 100 and nl > 100, "samples pressed: " .. nc .. ", " .. nl)
  T.ok(worst_c < 1e-6, "the cam contact's Hunt-Crossley force, relative: " .. worst_c)
  T.ok(worst_l < 1e-6, "the link's Hunt-Crossley force, relative: " .. worst_l)
end

-- energy.kinetic and energy.potential apart: 1/2 m1 v1^2 + 1/2 m2 v2^2, and
-- the weights, the spring and each pressed contact's k d^2 / 2
do
  local ct = train:compliant{link = {lash = 0.1*mm}}
  local k = ct:terms()
  local h = ct:run{speed = 7000*rpm, revolutions = 1}
  local wk, wp = 0, 0
  for i = 1, #h, 3 do
    local s = h[i]
    local ek = 0.5 * k.m1 * s["tappet.v"]^2 + 0.5 * k.m2 * s["valve.v"]^2
    local function pe(kk, d) return d > 0 and 0.5 * kk * d * d or 0 end
    local ep = 0.08 * 9.81 * s["tappet.y"] - 0.1 * 9.81 * s["valve.z"] + 0.5 * 30e3 * (s["valve.z"] + 8*mm)^2
      + pe(1e8, s["cam.lift"] - s["tappet.y"]) + pe(2e7, 1.5 * s["tappet.y"] - s["valve.z"] - 0.1*mm)
      + pe(5e7, -s["valve.z"])
    wk = math.max(wk, math.abs(s["energy.kinetic"] - ek))
    wp = math.max(wp, math.abs(s["energy.potential"] - ep))
  end
  T.ok(wk < 1e-12, "energy.kinetic = 1/2 m1 v1^2 + 1/2 m2 v2^2: " .. wk)
  T.ok(wp < 1e-12, "energy.potential = weights + spring + pressed contacts: " .. wp)
end

---------------------------------------------------------------- bad input
T.raises(function() train:compliant{contact = {stiffness = -1}} end, "train:compliant", "contact.stiffness must be > 0")
T.raises(function() train:compliant{contact = {stiffness = 0 / 0}} end, "train:compliant", "contact.stiffness")
T.raises(function() train:compliant{link = {lash = -1e-3}} end, "link.lash must be >= 0")
T.raises(function() train:compliant{spring = {elements = 2.5, mass = 0.01}} end, "spring.elements must be a whole number")
T.raises(function() train:compliant{spring = {elements = 101, mass = 0.01}} end, "spring.elements")
T.raises(function() train:compliant{spring = {elements = 4}} end, "needs spring.mass > 0")
T.raises(function() train:compliant{spring = {mass = -1}} end, "spring.mass must be >= 0")
T.raises(function() train:compliant{seat = {restitution = 0}} end, "seat.restitution must be in (0, 1]")
T.raises(function() train:compliant{seat = {restitution = 1.5}} end, "seat.restitution must be in (0, 1]")
T.raises(function() train:compliant{seat = {restitution = 0.5, damping = 3}} end, "give one of damping")
T.raises(function() train:compliant{contact = {damping = -2}} end, "contact.damping must be >= 0")
T.raises(function() train:compliant{contact = {exponent = 0.5}} end, "contact.exponent must be from 1")
T.raises(function() train:compliant{spring = {travel_to_solid = -1*mm}} end, "spring.travel_to_solid must be > 0 m")
T.raises(function() train:compliant{spring = {coil_bind = 0}} end, "spring.travel_to_solid must be > 0 m")
T.raises(function() train:compliant{spring = {coil_bind = 1*mm, travel_to_solid = 1*mm}} end, "not both")
T.raises(function() train:compliant{springs = {}} end, "unknown option 'springs'")
T.raises(function() train:compliant{link = {lash = 0.2}} end, "link.lash (0.2 m) is not smaller than the valve's whole lift")
-- a spring far too stiff for its contacts (400 kN of preload on a 3e4 N/m
-- contact, the fuzzer's 48 s run): computed as far as the work limit allows,
-- and stopped there with the numbers (test_compliant_rest.lua runs a
-- soft link that the old "twentieth of the lift" guard refused)
T.raises(function() paper{spring = {stiffness = 5e7, preload = 8*mm}}:compliant{contact = {stiffness = 3e4}}
  :run{speed = 100, revolutions = 0.5} end, "ct:run", "needed more than 1000000 integrator steps",
  "raise max_steps")
-- lash makes the valve float far below the rigid jump speed: the search
-- looks below its default range rather than answer with the range's end
do
  local ctl = train:compliant{link = {lash = 0.2*mm}}
  local w = ctl:float_speed{revolutions = 1}
  T.ok(w < 0.5 * train:jump_speed(), "with lash it floats below half the jump speed: " .. w / rpm .. " rpm")
  T.eq(ctl:run{speed = 0.95 * w, revolutions = 1}:measure("float"), 0, "just below it the lashed train holds")
  T.eq(ctl:run{speed = 1.05 * w, revolutions = 1}:measure("float"), 1, "just above it floats")
  T.ok(tostring(ctl:modes()):find("f %[Hz%]"), "modes print as a table")
  -- and the summary says why: the separation follows the knock at take-up
  local s = tostring(ctl:run{speed = 1.05 * w, revolutions = 1})
  T.ok(s:find("after the lash closed: its knock threw the follower off", 1, true), "the summary names the knock:\n" .. s)
  -- the rebound's time scale is the tappet's and valve's, not a fine spring's coils
  local s20 = tostring(train:compliant{link = {lash = 0.2*mm}, spring = {mass = 0.005, elements = 20}}
    :run{speed = 1.05 * w, revolutions = 1})
  T.ok(s20:find("its knock threw the follower off", 1, true), "with a spring of 20 masses too:\n" .. s20)
  -- a Hertzian link with lash has no modes at rest: the summary is told without the cause
  local sh = tostring(train:compliant{link = {lash = 0.2*mm, exponent = 1.5, stiffness = 1e10}}
    :run{speed = 3000*rpm, revolutions = 1})
  T.ok(sh:find("the valve floats", 1, true) and not sh:find("cannot be described", 1, true), "Hertzian link:\n" .. sh)
  -- a lash-free train floating at its nose does not blame a knock
  local ct0 = train:compliant{}
  local s0 = tostring(ct0:run{speed = 1.1 * ct0:float_speed{revolutions = 1}, revolutions = 1})
  T.ok(s0:find("the valve floats", 1, true) and not s0:find("knock", 1, true), "no knock blamed at the nose:\n" .. s0)
end
T.raises(function() paper{cam_inertia = 0}:compliant{}:run{torque = 1, t_end = 0.01, omega0 = 100} end, "cam_inertia > 0")
T.raises(function() train:compliant{}:float_speed{from = 100, to = 50} end, "from < to")
T.ok(camdyn.compliant == train.compliant, "camdyn.compliant(train, ...) is train:compliant")

T.done()
