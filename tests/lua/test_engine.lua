-- The run engine through train:run: dense output, fixed-step rk4, the
-- multistep methods' accuracy, contact loss as an event, output spacing as an
-- angle, exact kinematic extremes, history sequences and slices, and the
-- limits that keep bad runs from hanging or overflowing.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}
local k = train:terms()
-- the paper's motor-driven run: 2 revolutions from 3000 rpm
local motor = {stall = 10, no_load_speed = 3200 * rpm}
local function paper(extra)
  local r = {torque = motor, omega0 = 3000 * rpm, t_end = 4 * pi / (3000 * rpm)}
  for key, v in pairs(extra or {}) do r[key] = v end
  return r
end

---------------------------------------------------------------- dense output
-- h:at(t) between samples agrees with a run at 100x tighter tolerance as well
-- as the samples themselves do, and within a small multiple of rtol |y|: at
-- the default samples (filled from the engine's steps) and at coarse ones
-- (the history's own interpolation across 14 degrees).
for _, case in ipairs{{tol = 1e-9}, {tol = 1e-9, step = 0.04 / 50}, {tol = 1e-6}} do
  local opts = {rtol = case.tol, atol = case.tol, step = case.step}
  local h = train:run(paper(opts))
  opts.rtol, opts.atol = case.tol / 100, case.tol / 100
  local ref = train:run(paper(opts))
  local at_samples, between = {phi = 0, omega = 0}, {phi = 0, omega = 0}
  local scale = {phi = 0, omega = 0}
  for i = 1, #h - 1 do
    local a, b = h[i], h[i + 1]
    local ra = ref:at(a.t)
    for c in pairs(at_samples) do
      at_samples[c] = math.max(at_samples[c], math.abs(a[c] - ra[c]))
      scale[c] = math.max(scale[c], math.abs(a[c]))
    end
    for _, u in ipairs{0.13, 0.5, 0.81} do
      local t = a.t + u * (b.t - a.t)
      local x, rx = h:at(t), ref:at(t)
      for c in pairs(between) do between[c] = math.max(between[c], math.abs(x[c] - rx[c])) end
    end
  end
  local what = string.format("tol %g, %d samples", case.tol, #h)
  for c in pairs(between) do
    T.ok(between[c] <= 1.5 * at_samples[c] + 1e-3 * case.tol * scale[c],
      string.format("%s: %s between samples (%.3g) as accurate as at them (%.3g)", what, c, between[c], at_samples[c]))
    T.ok(between[c] <= 5 * case.tol * (1 + scale[c]),
      string.format("%s: %s between samples within 5 rtol |y| (%.3g)", what, c, between[c]))
  end
end
-- the samples do not set the steps
local h1, h2 = train:run(paper()), train:run(paper{step_angle = 0.05 * deg})
T.eq(#h1, 1441, "the default samples: 0.5 degrees over 2 revolutions")
T.ok(h1:info().steps < 100, "a few dozen steps for 1441 samples (" .. h1:info().steps .. ")")
T.ok(math.abs(h2:info().steps - h1:info().steps) <= 2, "ten times the samples, the same steps")
T.near(h2:at(0.04).phi, h1:at(0.04).phi, 1e-9, "and the same end")

---------------------------------------------------------------- rk4
-- rk4 is fixed-step: exactly t_end / h steps with h = ..., or one a sample;
-- each of GSL's rk4 steps is two classical RK4 half steps, so a classical RK4
-- at h / 2 written out here gives the same numbers (a free run: M = 0)
local hr = train:run{torque = 0, omega0 = 300, t_end = 0.01, method = "rk4", h = 1e-4}
T.eq(hr:info().steps, 100, "rk4: t_end / h steps")
T.eq(hr:info().rejected, 0, "rk4: none rejected")
local hs = train:run{torque = 0, omega0 = 300, t_end = 0.01, method = "rk4", step = 2e-4}
T.eq(hs:info().steps, 50, "rk4 without h: one step a sample")
do
  local A, B, kk = k.A, k.B, k.ratio
  local G3, G5, c, b, e = k.G3, k.G5, 30e3, 8 * mm, 5 * mm
  local function f(phi, w)
    local s, co = math.sin(phi), math.cos(phi)
    local y, y1, y2 = e * (1 - co), e * s, e * co
    local Q = y1 * (-G3 + kk * (G5 - c * (kk * y + b)))
    return w, (Q - B * y1 * y2 * w * w) / (A + B * y1 * y1)
  end
  local phi, w, h = 0.0, 300.0, 0.5e-4
  for _ = 1, 200 do
    local k1p, k1w = f(phi, w)
    local k2p, k2w = f(phi + 0.5 * h * k1p, w + 0.5 * h * k1w)
    local k3p, k3w = f(phi + 0.5 * h * k2p, w + 0.5 * h * k2w)
    local k4p, k4w = f(phi + h * k3p, w + h * k3w)
    phi = phi + h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p)
    w = w + h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
  end
  local s = hr[#hr]
  T.near(s.phi, phi, 1e-12, "rk4 = two classical half steps (phi)")
  T.near(s.omega, w, 1e-9, "rk4 = two classical half steps (omega)")
end
T.raises(function() train:run{torque = 0, omega0 = 1, t_end = 1, step = 0.1, method = "rk4", h = 1e-9} end,
  "rk4 with h = 1e-09 s needs", "use a larger h")
T.raises(function() train:run{torque = 0, omega0 = 300, t_end = 1, h = 1e-4} end, "h is rk4's fixed step")

---------------------------------------------------------------- multistep methods
-- msadams and msbdf reach their tolerance on the paper's run: the global error
-- over the samples within 100 (atol + rtol |y|), at the default 1e-9 and at 1e-6
local ref = train:run(paper{rtol = 1e-13, atol = 1e-13})
for _, method in ipairs{"msadams", "msbdf"} do
  for _, tol in ipairs{1e-9, 1e-6} do
    local h = train:run(paper{method = method, rtol = tol, atol = tol})
    local worst = 0
    for i = 1, #h do
      local s = h[i]
      local x = ref:at(s.t)
      worst = math.max(worst, math.abs(s.phi - x.phi) / (tol * (1 + math.abs(x.phi))),
        math.abs(s.omega - x.omega) / (tol * (1 + math.abs(x.omega))))
    end
    T.ok(worst <= 100, string.format("%s at %g: global error %.1f x the tolerance (at most 100)", method, tol, worst))
  end
end

---------------------------------------------------------------- contact loss as an event
-- The soft spring above its jump speed. Kinematic: N(phi) = cos(phi) (B e w^2
-- - k^2 c e) + G3 - k G5 + k c (k e + b) for the eccentric cam, first 0 at the
-- closed form's angle. Motor-driven: the first N = 0 of the equation of motion
-- integrated here by classical RK4 (1 us steps, the crossing by bisection on
-- the last step's cubic Hermite interpolant; RK4's error at w h = 6e-4 rad is
-- far below the 1e-9 s asked).
local soft = train:with{spring = {stiffness = 15e3}}
local kin = soft:run{speed = 6000 * rpm, revolutions = 2}
do
  local e, kk, c, b, w = 5 * mm, 1.5, 15e3, 8 * mm, 6000 * rpm
  local phi_loss = math.acos(-(k.G3 - kk * k.G5 + kk * c * (kk * e + b)) / (k.B * e * w ^ 2 - kk ^ 2 * c * e))
  T.near(kin.contact_lost.phi, phi_loss, 1e-9, "kinematic contact loss where N = 0 by the closed form")
  T.near(kin.contact_lost.t, phi_loss / w, 1e-12, "and at that instant, phi / w")
end
local dyn = soft:run{torque = {stall = 20, no_load_speed = 6500 * rpm}, omega0 = 6000 * rpm, t_end = 0.02}
do
  local e, kk, c, b, A, B = 5 * mm, 1.5, 15e3, 8 * mm, k.A, k.B
  local function L(phi) return k.G3 - kk * (k.G5 - c * (kk * e * (1 - math.cos(phi)) + b)) end
  local function f(phi, w)   -- (phi', phi'') of J phi'' + B y' y'' phi'^2 = M - y' L
    local y1, y2 = e * math.sin(phi), e * math.cos(phi)
    return w, (20 * (1 - w / (6500 * rpm)) - y1 * L(phi) - B * y1 * y2 * w * w) / (A + B * y1 * y1)
  end
  local function N(phi, w, a) return B * (e * math.cos(phi) * w * w + e * math.sin(phi) * a) + L(phi) end
  local dt, t, phi, w = 1e-6, 0, 0, 6000 * rpm
  local _, a = f(phi, w)
  local t_loss
  while t < 0.01 do
    local k1p, k1w = f(phi, w)
    local k2p, k2w = f(phi + dt / 2 * k1p, w + dt / 2 * k1w)
    local k3p, k3w = f(phi + dt / 2 * k2p, w + dt / 2 * k2w)
    local k4p, k4w = f(phi + dt * k3p, w + dt * k3w)
    local p1, w1 = phi + dt / 6 * (k1p + 2 * k2p + 2 * k3p + k4p), w + dt / 6 * (k1w + 2 * k2w + 2 * k3w + k4w)
    local _, a1 = f(p1, w1)
    if N(p1, w1, a1) < 0 then
      -- Hermite cubics of phi and w on the step, N = 0 by bisection
      local function at(s)
        local h00, h10, h01, h11 = 2 * s ^ 3 - 3 * s ^ 2 + 1, s ^ 3 - 2 * s ^ 2 + s, -2 * s ^ 3 + 3 * s ^ 2, s ^ 3 - s ^ 2
        local pp = h00 * phi + h10 * dt * w + h01 * p1 + h11 * dt * w1
        local ww = h00 * w + h10 * dt * a + h01 * w1 + h11 * dt * a1
        local _, aa = f(pp, ww)
        return N(pp, ww, aa)
      end
      local lo, hi = 0, 1
      for _ = 1, 60 do
        local mid = (lo + hi) / 2
        if at(mid) > 0 then lo = mid else hi = mid end
      end
      t_loss = t + lo * dt
      break
    end
    t, phi, w, a = t + dt, p1, w1, a1
  end
  T.ok(t_loss ~= nil, "the hand integration loses contact")
  T.near(dyn.contact_lost.t, t_loss or 0, 1e-10, "motor-driven contact loss at the first N = 0 of an RK4 integration by hand")
end
local ev = dyn:events()
T.eq(ev[1].kind, "contact_lost", "the first event: contact lost")
T.eq(ev[2].kind, "contact_regained", "then regained")
for i = 1, #ev do
  -- N = 0 there, from the model at the event's state (independent of the engine)
  local s = dyn:at(ev[i].t)
  T.near(soft:state(s.phi, s.omega, s.alpha)["contact.force"], 0, 1e-6, "N = 0 at event " .. i)
end

-- The events found where rk8pd's stages screen the steps (a step is probed
-- only where the stages' contact forces come near zero): a harmonic cam,
-- whose acceleration jumps at the ends of its rise and return, on soft
-- springs above their jump speeds. N by the model changes sign at each
-- event (through 0, or in a jump of the cam's acceleration), the events
-- alternate lost/regained, and at every sample the contact force's
-- sign is the one the events say (a pair of crossings the screen let
-- through unprobed would show as samples of N < 0 while "in contact")
do
  local hcam = camdyn.cam.segments{base_radius = 15 * mm, {"rise", 60 * deg, lift = 8 * mm, law = "harmonic"},
    {"dwell", 20 * deg}, {"return", 60 * deg, law = "harmonic"}, {"dwell", 220 * deg}}
  local seen = 0
  for _, k in ipairs{8e3, 15e3} do
    local ht = camdyn.valvetrain{cam = hcam, cam_inertia = 1e-3, tappet_mass = 0.08,
      rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = k, preload = 8 * mm}}
    for _, sp in ipairs{4000, 6000, 8000} do
      local h = ht:run{torque = {stall = 20, no_load_speed = 1.05 * sp * rpm}, omega0 = sp * rpm,
        t_end = 4 * pi / (sp * rpm), rtol = 1e-6, atol = 1e-6}
      local evs = h:events()
      local what = string.format("harmonic cam, %g N/m, %d rpm", k, sp)
      for i = 1, #evs do
        -- N by the model changes sign there: through zero, or in a jump where
        -- the cam's acceleration jumps (the harmonic law's ends)
        local te = evs[i].t
        local a, b = h:at(math.max(te - 1e-7, 0)), h:at(math.min(te + 1e-7, h[#h].t))
        local Na = ht:state(a.phi, a.omega, a.alpha)["contact.force"]
        local Nb = ht:state(b.phi, b.omega, b.alpha)["contact.force"]
        T.ok(Na * Nb <= 0 or math.min(math.abs(Na), math.abs(Nb)) < 1e-2,
          string.format("%s: N changes sign at event %d (%.4g N to %.4g N)", what, i, Na, Nb))
        T.eq(evs[i].kind, i % 2 == 1 and "contact_lost" or "contact_regained", what .. ": events alternate")
      end
      seen = seen + #evs
      local j, wrong = 1, 0
      for i = 1, #h do
        local t = h[i].t
        while j <= #evs and evs[j].t <= t do j = j + 1 end
        local lost = (j - 1) % 2 == 1   -- after an odd number of events
        local N = h[i]["contact.force"]
        -- (samples within a microsecond of an event may read either side)
        local near = (j > 1 and t - evs[j - 1].t < 1e-6) or (j <= #evs and evs[j].t - t < 1e-6)
        if not near and ((lost and N > 1e-6) or (not lost and N < -1e-6)) then wrong = wrong + 1 end
      end
      T.eq(wrong, 0, what .. ": every sample's contact force has the sign the events say")
    end
  end
  T.ok(seen >= 20, "the harmonic cam's runs lose and regain contact (" .. seen .. " events)")
end

---------------------------------------------------------------- output spacing
local ka = train:run{speed = 3000 * rpm, revolutions = 1, step_angle = 0.5 * deg}
T.eq(#ka, 721, "step_angle = 0.5 deg, kinematic: 721 samples a revolution")
T.near(ka[2].phi - ka[1].phi, 0.5 * deg, 1e-12, "0.5 degrees apart")
local da = train:run{torque = 0, omega0 = 3000 * rpm, t_end = 0.02, step_angle = 0.5 * deg}
T.eq(#da, 721, "step_angle = 0.5 deg, dynamic: spaced at omega0")
T.near(da[2].t - da[1].t, 0.5 * deg / (3000 * rpm), 1e-15, "every 0.5 degrees of the start speed")
-- issue 9.4's example: a step given as an angle, and one longer than the run
T.raises(function() train:run{speed = 7400 * rpm, revolutions = 1, step = 1 * deg} end,
  "train:run", "must be smaller than the run", "step_angle")
T.raises(function() train:run{torque = 0, omega0 = 300, t_end = 0.01, step = 0.01} end, "must be smaller than the run")
-- Samples coarser than the cam's features (a quarter of its shortest: 22.5 deg
-- for the eccentric cam, 15 deg for a segment cam whose shortest is 60 deg)
-- no longer limit a run's accuracy (issue 19.6b): the engine steps freely and
-- extremes are searched on a grid fine for the cam. Only rk4's fixed step
-- does, and its refusal advises an h that runs.
local seg = train:with{cam = camdyn.cam.segments{base_radius = 15 * mm, {"rise", 100 * deg, lift = 10 * mm, law = "cycloidal"},
  {"dwell", 60 * deg}, {"return", 100 * deg, law = "cycloidal"}, {"dwell", 100 * deg}}}
for _, case in ipairs{{train, 23}, {seg, 16}, {seg, 40}} do
  local tr, sa = case[1], case[2]
  local dyn = {torque = motor, omega0 = 3000 * rpm, t_end = 0.04}
  local fine, coarse = tr:run(dyn), tr:run{torque = motor, omega0 = 3000 * rpm, t_end = 0.04, step_angle = sa * deg}
  for _, c in ipairs{"contact.force", "valve.a", "cam.torque"} do
    local size = math.max(math.abs(fine:max(c)), math.abs(fine:min(c)))
    T.near(coarse:max(c), fine:max(c), 1e-7 * size, sa .. " deg samples: max " .. c .. " as at 0.5 deg")
    T.near(coarse:min(c), fine:min(c), 1e-7 * size, sa .. " deg samples: min " .. c .. " as at 0.5 deg")
  end
  local N = fine:at(0.0123)["contact.force"]
  T.near(coarse:at(0.0123)["contact.force"], N, 1e-8 * N, sa .. " deg: h:at between samples")
  local kc = tr:run{speed = 3000 * rpm, revolutions = 1, step_angle = sa * deg}
  T.near(kc:min("contact.force"), tr:run{speed = 3000 * rpm, revolutions = 1}:min("contact.force"), 1e-9,
    sa .. " deg samples, kinematic: the same min contact.force")
end
T.raises(function() train:run{torque = 0, omega0 = 300, t_end = 0.2, step_angle = 30 * deg, method = "rk4"} end,
  "coarser than the cam allows", "22.5 deg", "give h = ")
do
  local _, e = pcall(seg.run, seg, {torque = 0, omega0 = 300, t_end = 0.2, method = "rk4", h = 16 * deg / 300})
  T.ok(tostring(e):find("(15 deg", 1, true), "a segment cam: a quarter of 60 deg (" .. tostring(e) .. ")")
  local hv = tonumber(tostring(e):match("give h = (%S+) s"))
  T.ok(hv and pcall(seg.run, seg, {torque = 0, omega0 = 300, t_end = 0.2, method = "rk4", h = hv}),
    "the h it advises runs (" .. tostring(hv) .. ")")
end
-- a measured cam at 1 deg and a Lua-function cam at its default sampling run
-- at the default step (0.5 deg): before, "coarser than the cam allows (0.25 deg)"
do
  local ang, lift = {}, {}
  for i = 0, 359 do
    ang[i + 1] = i * deg
    lift[i + 1] = 5 * mm * (1 - math.cos(i * deg))
  end
  local tab = train:with{cam = camdyn.cam.table{angle = ang, lift = lift, base_radius = 15 * mm}}
  local fn = train:with{cam = camdyn.cam.fn{lift = function(p) return 5 * mm * (1 - math.cos(p)) end, base_radius = 15 * mm}}
  for name, tr in pairs{table = tab, fn = fn} do
    local ok, hk = pcall(tr.run, tr, {speed = 3000 * rpm, revolutions = 1})
    T.ok(ok, name .. " cam, kinematic, default step: " .. tostring(hk))
    local okd, hd = pcall(tr.run, tr, {torque = motor, omega0 = 3000 * rpm, t_end = 0.02})
    T.ok(okd, name .. " cam, dynamic, default step: " .. tostring(hd))
    local ct = tr:compliant{}
    local okc, hc = pcall(ct.run, ct, {speed = 3000 * rpm, revolutions = 1})
    T.ok(okc, name .. " cam, compliant, default step: " .. tostring(hc))
    -- the spline through 1 deg points of e (1 - cos): its extremes are the cosine's
    if ok then T.near(hk:max("valve.z"), 2 * 5 * mm * k.ratio, 1e-9, name .. " cam: max valve.z = 2 k e") end
  end
end

---------------------------------------------------------------- the ends, within rounding
-- (issues 19.13, 20.6, 20.7) h:at accepts t a few rounding errors past the
-- ends (t0 + (t1 - t0) k / n rounds an ulp past t1), and h:at_angle(2 pi n)
-- the end of an n-revolution run whose angle lands an ulp short of it (at
-- 1053 rad/s, 2 pi n / speed * speed < 2 pi n); what is refused prints digits
-- enough to show why
do
  local ct = train:compliant{}
  for _, hist in ipairs{train:run{speed = 1053, revolutions = 2}, ct:run{speed = 1053, revolutions = 2},
                        train:run{torque = motor, omega0 = 3000 * rpm, t_end = 0.01}} do
    local t1 = hist[#hist].t
    local ok, x = pcall(hist.at, hist, t1 * (1 + 4e-16))
    T.ok(ok and x.t == t1, "h:at one ulp past the end is the end: " .. tostring(ok and x.t or x))
    local frames = 0
    for kf = 0, 79 do if pcall(hist.at, hist, t1 * kf / 79) then frames = frames + 1 end end
    T.eq(frames, 80, "80 evenly spaced frames t1 k / 79, the last included")
    local ok0 = pcall(hist.at, hist, -1e-300)
    T.ok(ok0, "h:at a hair before 0")
  end
  local h2 = train:run{speed = 1053, revolutions = 2}
  T.ok(h2[#h2].phi < 4 * pi, "1053 rad/s: the run's last angle is an ulp short of 4 pi")
  local ok, x = pcall(h2.at_angle, h2, 4 * pi)
  T.ok(ok and x.t == h2[#h2].t, "h:at_angle(4 pi) is the run's end: " .. tostring(ok and x.t or x))
  local hc2 = ct:run{speed = 1053, revolutions = 2}
  T.ok(pcall(hc2.at_angle, hc2, 4 * pi), "and a compliant run's")
  T.ok(pcall(h2.draw, h2, {phi = 4 * pi, width = 40, height = 10, text = true}), "h:draw{phi = 4 pi}")
  T.raises(function() h2:at(1) end, "[0, 0.011933875227311654]", "(got 1)")
  T.raises(function() h2:at_angle(13) end, "never reaches 13 rad", "12.56637061435917")
end

---------------------------------------------------------------- exact kinematic extremes
-- Whatever the sampling, the extremes and the contact check of a kinematic run
-- come from the cam itself: a coarse (allowed) step gives the closed forms.
-- Eccentric cam, flat follower: y = e (1 - cos phi), so z peaks at 2 k e at
-- phi = pi, and N = cos(phi) (B e w^2 - k^2 c e) + G3 - k G5 + k c (k e + b)
-- is least at phi = pi when B e w^2 > k^2 c e.
local wj = train:jump_speed()
local w = 1.02 * wj
local e, kk, c, b = 5 * mm, k.ratio, 30e3, 8 * mm
local C0 = k.G3 - kk * k.G5 + kk * c * (kk * e + b)
local D = k.B * e * w * w - kk * kk * c * e
local phi_loss = math.acos(-C0 / D)
for _, sa in ipairs{0.5, 7.3, 22.4} do
  local h = train:run{speed = w, revolutions = 2, phi0 = 0.1, step_angle = sa * deg}
  local what = string.format("step_angle %.1f deg", sa)
  local zmax, tz = h:max("valve.z")
  T.near(zmax, 2 * kk * e, 1e-15, what .. ": max valve.z = 2 k e")
  T.near(tz, (pi - 0.1) / w, 1e-10, what .. ": at phi = pi")
  local nmin, tn = h:min("contact.force")
  T.near(nmin, C0 - D, 1e-9, what .. ": min contact.force at phi = pi")
  T.near(tn, (pi - 0.1) / w, 1e-8, what .. ": at phi = pi")
  T.near(h.contact_lost.phi, phi_loss, 1e-10, what .. ": contact lost where N = 0")
  T.near(h.contact_lost.t, (phi_loss - 0.1) / w, 1e-12, what .. ": and then")
  T.eq(#h:events(), 4, what .. ": lost and regained in each revolution")
end

---------------------------------------------------------------- sequences and slices
local hk = train:run{speed = 3000 * rpm, revolutions = 2}
T.eq(hk[1].t, 0.0, "h[1] is the first sample")
T.near(hk[#hk].t, 0.04, 1e-15, "h[#h] the last")
T.eq(hk[0], nil, "h[0] is nil")
T.eq(hk[#hk + 1], nil, "h[#h + 1] is nil")
local z = hk:get("valve.z")
local n = 0
for i, s in ipairs(hk) do
  n = i
  if s["valve.z"] ~= z[i] then T.ok(false, "ipairs(h) gives sample " .. i) break end
end
T.eq(n, #hk, "ipairs(h) walks every sample")
T.eq(type(h1[100]), "table", "a sample is a table of channels")
T.near(h1[100].omega, h1:get("omega")[100], 0, "h[i] of a dynamic history")
-- h:slice(a, b): no sample closer to an end than a trillionth of the slice,
-- whether the ends fall on samples (to the last bit or not) or between them
local dt = hk[2].t - hk[1].t
for _, ends in ipairs{{0.01, 0.02}, {100 * dt, 200 * dt}, {100 * dt + 1e-18, 200 * dt - 1.7e-18},
    {100.5 * dt, 200.5 * dt}, {0, 0.04}, {0.04 - dt, 0.04}} do
  for _, src in ipairs{hk, h1} do
    local s = src:slice(ends[1], ends[2])
    local ts = s:get("t")
    T.eq(ts[1], ends[1], "a slice starts at its t0")
    T.eq(ts[#ts], ends[2], "and ends at its t1")
    local gap = math.huge
    for i = 2, #ts do gap = math.min(gap, ts[i] - ts[i - 1]) end
    T.ok(gap > 1e-3 * dt, string.format("slice(%.17g, %.17g): no near-duplicate sample (closest %.3g s)",
      ends[1], ends[2], gap))
  end
end

---------------------------------------------------------------- histories dropped in a loop
-- A history's memory is the kernel's, which Lua's collector does not see: a
-- run hands it over with a step of the collector as large as its bytes, so a
-- loop of runs frees the histories it dropped as it goes (before: all 30 of
-- these compliant runs' histories, some 1 MB each, were still alive at the end)
do
  local ctg = train:compliant{}
  local alive = setmetatable({}, {__mode = "k"})
  for _ = 1, 30 do alive[ctg:run{speed = 3000 * rpm, revolutions = 2}] = true end
  local n = 0
  for _ in pairs(alive) do n = n + 1 end
  T.ok(n <= 10, "a loop of 30 runs keeps at most 10 of the histories it dropped alive (" .. n .. ")")
end

---------------------------------------------------------------- limits
-- a run that would need more steps than max_steps fails early (well before
-- its end, so at once), saying what to change
local ok, err = pcall(train.run, train, {torque = 3e19, t_end = 1e-7})
T.ok(not ok and err:find("max_steps", 1, true) and err:find("t_end", 1, true), "3e19 N m: " .. tostring(err))
local tfail = tonumber(tostring(err):match("at t = (%S+) s"))
T.ok(tfail and tfail < 0.05 * 1e-7, "it fails in the first twentieth of the run (t = " .. tostring(tfail) .. ")")
T.raises(function() train:run{torque = 0, omega0 = 300, t_end = 1, max_steps = 100} end,
  "more than 100 integrator steps", "raise max_steps")
-- the advice is a value that works: the pace so far holds on this run
do
  local _, e = pcall(train.run, train, {torque = 0, omega0 = 300, t_end = 1, max_steps = 100})
  local want = tonumber(tostring(e):match("max_steps = (%d+) would do"))
  T.ok(want and pcall(train.run, train, {torque = 0, omega0 = 300, t_end = 1, max_steps = want}),
    "the max_steps the message advises runs (" .. tostring(want) .. ")")
end
-- a run with a stiff start is not refused by its pace (issue 19.6e): the
-- README's train with lash at 100 cam rpm takes 32,000 short steps in its
-- first 22 ms, a pace that foresaw 1.7 million, and 58,902 in all
do
  local ctl = train:compliant{link = {lash = 0.2 * mm}}
  local ok, hl = pcall(ctl.run, ctl, {speed = 100 * rpm, revolutions = 2})
  T.ok(ok, "lash at 100 rpm, 2 revolutions, runs: " .. tostring(hl))
  T.ok(ok and hl:info().steps < 1e6, "within the default max_steps (" .. (ok and hl:info().steps or 0) .. ")")
end
-- the bytes a history may take (issue 20.9): refused with the number before
-- anything is allocated (a compliant run with 100 spring elements and 1e7
-- samples wanted 16.7 GB), or when its steps grow past it; raised by max_bytes
do
  local big = train:compliant{spring = {mass = 0.04, elements = 100}}
  T.raises(function() big:run{speed = 3000 * rpm, t_end = 1e4, step = 1e-3, max_samples = 1e12} end,
    "would take 16.7 GB (10000065 samples of 1672 bytes), more than max_bytes")
  -- refused before running: a driving torque function is never called
  local calls = 0
  T.raises(function() big:run{torque = function() calls = calls + 1 return 0 end, omega0 = 300, t_end = 1e4,
    step = 1e-3, max_samples = 1e12} end, "(10000065 samples of", "more than max_bytes")
  T.eq(calls, 0, "refused before the model ran (its torque function never called)")
  T.raises(function() train:run(paper{max_bytes = 1e4}) end, "samples would take 34.6 kB", "raise max_bytes above 34584")
  T.ok(pcall(train.run, train, paper{max_bytes = 34584 + 64 * 120}), "and above it by 64 steps, it runs")
  local ctb = train:compliant{}
  T.raises(function() ctb:run{speed = 3000 * rpm, revolutions = 2, max_bytes = 200e3} end,
    "history would take more than max_bytes")
  T.ok(pcall(ctb.run, ctb, {speed = 3000 * rpm, revolutions = 2, max_bytes = 3e6}), "3 MB hold it")
  T.raises(function() train:run(paper{max_bytes = 12.5}) end, "max_bytes must be a whole number of bytes")
end
-- limits that do not fit a size_t, and runs too long for any memory
T.raises(function() train:run{speed = 1, t_end = 2 ^ 61, step = 1, max_samples = 3e18} end,
  "max_samples must be a whole number from 2 to 1e12")
T.raises(function() train:run{speed = 1, t_end = 1, step = 0.1, max_samples = 1e300} end, "max_samples must be")
T.raises(function() train:run{speed = 1, t_end = 2 ^ 61, step = 1} end, "samples, more than the limit")
T.raises(function() train:run{torque = 1, t_end = 2 ^ 61, step = 1} end, "samples, more than the limit")
T.raises(function() train:run{torque = 1, t_end = 1e-320, step = 1e-323} end, "out of range for the integrator")
T.raises(function() train:run{torque = 0, t_end = 0.01, omega0 = 100, rtol = 1e-300, atol = 1e-300} end,
  "below the engine's floor", "state", "at t = ")
-- a sweep batch too large for its values is refused before anything is allocated
local jobs, ms = {}, {}
for i = 1, 65536 do jobs[i] = true end
for i = 1, 32769 do ms[i] = "max:t" end
T.raises(function() internal.run_batch(jobs, ms, {}) end, "camdyn.sweep", "too large")
T.raises(function() internal.run_batch({}, ms, {}) end, "4096 measures")

---------------------------------------------------------------- measures
-- A sweep computes its measures of a run together in one pass (channels
-- sharing the model's work); each must equal the same measure taken alone on
-- the same history (h:measure), for every kind of channel and drive
local mnames = {"min:contact.force", "max:valve.z", "max:alpha", "min:tappet.a", "max:valve.a", "max:cam.torque",
  "min:spring.force", "max:rocker.psi", "mean:omega", "rms:valve.v", "range:spring.velocity", "final:phi",
  "absmax:tappet.v", "max:spring.deformation", "min:phi", "max:t", "max:tappet.j", "max:energy.total"}
for _, run in ipairs{paper(), {torque = function(t, phi, w) return 2 - 0.01 * w end, omega0 = 300, t_end = 0.03},
    {speed = 3000 * rpm, revolutions = 1}, paper{step_angle = 3 * deg}} do
  local sw = camdyn.sweep{model = train, points = {{x = 1}}, run = run, measure = mnames}
  local h = train:run(run)
  for _, m in ipairs(mnames) do
    local alone = h:measure(m)
    T.near(sw[1][m], alone, 1e-12 * math.max(1, math.abs(alone)), m .. " in a sweep = h:measure")
  end
  -- and the two-channel pass of the big study
  local two = camdyn.sweep{model = train, points = {{x = 1}}, run = run, measure = {"min:contact.force", "max:valve.z"}}
  T.near(two[1]["min:contact.force"], h:min("contact.force"), 1e-9, "min:contact.force = h:min")
  T.near(two[1]["max:valve.z"], h:max("valve.z"), 1e-15, "max:valve.z = h:max")
end

---------------------------------------------------------------- a sweep's batches overlap its Lua
-- camdyn.sweep builds its next batch (model and run functions, in Lua) while
-- the workers run the current one: _run_batch calls it, protected, and gives
-- its error back; Lua code there may even run (and sweep) itself
local bjobs = {{train = train, run = {speed = 3000 * rpm, revolutions = 1}},
  {train = train, run = {torque = motor, omega0 = 3000 * rpm, t_end = 0.02}}}
local called, inner
local br, bstop, bserial, berr = internal.run_batch(bjobs, {"max:valve.z"}, {threads = 2}, function()
  called = true
  inner = camdyn.sweep{model = train, points = {{x = 1}, {x = 2}}, run = {speed = 1000 * rpm, revolutions = 1},
    measure = {"max:valve.z"}, threads = 2}
end)
T.ok(called and berr == nil and not bstop and not bserial, "the batch's prepare ran, without error")
T.near(br[1].values[1], 15 * mm, 1e-12, "the batch's runs are right")
T.near(inner[2]["max:valve.z"], 15 * mm, 1e-12, "and so is a sweep run inside its prepare")
local _, _, _, perr = internal.run_batch(bjobs, {"max:valve.z"}, {threads = 2}, function() error("prepare failed") end)
T.ok(perr and tostring(perr):find("prepare failed", 1, true), "prepare's error is the fourth result")
T.raises(function() internal.run_batch(bjobs, {"max:valve.z"}, {}, 42) end, "function expected")
-- an error the next batch's points raise ends the study, after the rows before it
local bad_points = {}
for i = 1, 6 do bad_points[i] = {x = i, y = i} end
bad_points[5].y = nil
setmetatable(bad_points[5], {__index = function() error("point 5 is broken") end})
T.raises(function()
  camdyn.sweep{model = train, points = bad_points, run = {speed = 1000 * rpm, revolutions = 1}, measure = {"max:valve.z"},
    batch = 2, units = {}}
end, "point 5 is broken")

---------------------------------------------------------------- the serial sweep path
-- A run with a Lua torque function runs on this thread; its options are read
-- twice (once to sort the batch, once to run). When the second read raises,
-- the row carries the error and nothing leaks (LeakSanitizer in make asan).
local function tricky()
  local reads = 0
  return setmetatable({}, {__index = function(_, key)
    if key == "torque" then return function() return 0.5 end end
    if key == "omega0" then return 300 end
    if key == "t_end" then
      reads = reads + 1
      if reads == 2 then error("t_end read twice") end
      return 0.01
    end
  end})
end
local res = camdyn.sweep{model = train, points = {{x = 1}, {x = 2}}, run = function() return tricky() end,
  measure = {"max:omega", lua = function(h) return #h end}}
T.eq(#res, 2, "both rows")
for i = 1, 2 do T.ok(res[i].error and res[i].error:find("t_end read twice", 1, true), "row " .. i .. ": the error") end
local good = camdyn.sweep{model = train, points = {{x = 1}}, run = {torque = function() return 0.5 end, omega0 = 300,
  t_end = 0.01}, measure = {"max:omega", lua = function(h) return #h end}}
T.ok(good[1].lua == #train:run{torque = 0.5, omega0 = 300, t_end = 0.01}, "and the serial path still runs")
T.done()
