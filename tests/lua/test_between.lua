-- test_between.lua: a history's answers between its samples are the run's
-- (issue 19.1). A history keeps the engine's own interpolant of every step,
-- and its discrete state (which contacts a compliant run holds closed, their
-- impact speeds) is never interpolated: between two output points it is the
-- one in force since the last event. So h:at(t) anywhere, and everything
-- built on it (h:min, h:max, h:at_angle, h:slice, h:measure, a sweep's
-- measures), agrees with a run at a 100x tighter tolerance as well as the
-- samples themselves do. Before: the compliant model's held-contact bits were
-- Hermite-interpolated and truncated, and `cam.force` read 0 N at about 3 %
-- of the instants between samples.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = "flat"}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
  spring = {stiffness = 30e3, preload = 8 * mm}, gas_force = 0}
local ct = train:compliant{}

---------------------------------------------------------------- the issue's cases
do
  local h = ct:run{speed = 6000 * rpm, revolutions = 1}
  local a, b = h:at(14 * 0.01e-3)["cam.force"], h:at(0.14e-3)["cam.force"]
  T.ok(a > 700, "cam.force at 14*0.01e-3 s is the contact's, not 0 (" .. a .. " N)")
  T.near(a, b, 1e-9 * b, "and the same at the literal 0.14e-3")
end
-- the contact never opens at 3000 rpm: its true minimum, from a run 1000x
-- tighter with 25x the samples
local hc = ct:run{speed = 3000 * rpm, revolutions = 2}
local fine = ct:run{speed = 3000 * rpm, revolutions = 2, rtol = 1e-12, atol = 1e-12, step_angle = 0.02 * deg}
local truth, t_truth = fine:min("contact.force")
-- (39.19 N is a regression value, issue 19.1's printout: the fine run is the truth here)
T.near(truth, 39.19, 0.01, "the fine run's minimum contact force (issue 19.1: 39.19 N)")
local v, tv = hc:min("contact.force")
T.near(v, truth, 1e-6 * truth, "h:min of the contact force")
T.near(tv, t_truth, 1e-9, "and where")
T.near(hc:measure("min:contact.force"), truth, 1e-6 * truth, "h:measure('min:contact.force')")
T.eq(hc:measure("contact_lost"), 0, "the contact is never lost")
T.near(hc:max("tappet.a"), fine:max("tappet.a"), 1e-6 * math.abs(fine:max("tappet.a")), "h:max of tappet.a")
T.near(hc:min("tappet.a"), fine:min("tappet.a"), 1e-6 * math.abs(fine:min("tappet.a")), "h:min of tappet.a")
do
  local res = camdyn.sweep{model = ct, points = {{w = 3000 * rpm}, {w = 6000 * rpm}},
    run = function(p) return {speed = p.w, revolutions = 2} end,
    measure = {"min:contact.force", "max:link.force", "contact_lost"}}
  T.near(res.rows[1]["min:contact.force"], truth, 1e-6 * truth, "a sweep's min:contact.force")
  T.ok(res.rows[1].contact_lost == false, "in the row where the contact is never lost")
  local h6 = ct:run{speed = 6000 * rpm, revolutions = 2}
  T.near(res.rows[2]["max:link.force"], h6:max("link.force"), 1e-9 * h6:max("link.force"),
    "a sweep's max:link.force is h:max's")
end

---------------------------------------------------------------- h:at_angle, h:slice
do
  local worst, at, zero = 0, 0, 0
  for i = 1, 719 do
    local phi = i * 0.5 * deg + 0.25 * deg
    local x, r = hc:at_angle(phi)["contact.force"], fine:at_angle(phi)["contact.force"]
    worst = math.max(worst, math.abs(x - r))
    if x == 0 then zero = zero + 1 end
    at = math.max(at, math.abs(hc:at_angle(i * 0.5 * deg)["contact.force"] - fine:at_angle(i * 0.5 * deg)["contact.force"]))
  end
  T.eq(zero, 0, "h:at_angle between samples never reads the contact open")
  T.ok(worst < 3 * at + 1e-6, string.format("h:at_angle's contact force between samples within 3x the samples' %.3g N " ..
    "of the fine run (%.3g N)", at, worst))
  -- a slice from an instant between samples (one the truncation read as open)
  local s = hc:slice(14 * 0.01e-3, 0.03)
  T.ok(s[1]["cam.force"] > 100, "a slice from between samples starts with the contact's force (" ..
    s[1]["cam.force"] .. " N)")
  local sv = s:min("contact.force")
  local fv = fine:slice(14 * 0.01e-3, 0.03):min("contact.force")
  T.near(sv, fv, 1e-6 * fv, "the slice's minimum is the fine run's")
end

---------------------------------------------------------------- 100,000 instants
-- Each channel at 100,000 instants between samples against a run at a 100x
-- tighter tolerance: within a few times what the samples themselves differ
-- by (the run's accuracy), with a floor of 1e-9 of the channel's size.
-- The sanitized builds (ASan + UBSan, TSan) run the scans at 2,000 instants:
-- their CMake sets CAMDYN_TEST_INSTANTS, since 100,000 instants of six
-- histories take some 170 s there against 4 s plain; the plain build, which
-- sets nothing, proves the 100,000.
local N = math.tointeger(tonumber(os.getenv("CAMDYN_TEST_INSTANTS") or "")) or 100000
assert(N >= 1000, "CAMDYN_TEST_INSTANTS must be an integer of at least 1000")
local rigid_dyn = function(o) return train:run(o) end
local function scan(name, run_fn, opts, channels)
  local h = run_fn(opts)
  local tight = {}
  for key, x in pairs(opts) do tight[key] = x end
  if opts.speed and run_fn == rigid_dyn then
    tight.step_angle = 0.05 * deg   -- exact from the cam: no tolerance, ten times the samples
  else
    tight.rtol, tight.atol = (opts.rtol or 1e-9) / 100, (opts.atol or 1e-9) / 100
  end
  local ref = run_fn(tight)
  local t0, t1 = h[1].t, h[#h].t
  local at_samples, scale, between, where = {}, {}, {}, {}
  for _, c in ipairs(channels) do at_samples[c], scale[c], between[c], where[c] = 0, 0, 0, 0 end
  for i = 1, #h do
    local s, r = h[i], ref:at(h[i].t)
    for _, c in ipairs(channels) do
      at_samples[c] = math.max(at_samples[c], math.abs(s[c] - r[c]))
      scale[c] = math.max(scale[c], math.abs(s[c]))
    end
  end
  for j = 1, N do
    -- an irrational stride: the instants fall anywhere between samples
    local t = t0 + (t1 - t0) * ((j * 0.6180339887498949) % 1.0)
    local x, r = h:at(t), ref:at(t)
    for _, c in ipairs(channels) do
      local d = math.abs(x[c] - r[c])
      if d > between[c] then between[c], where[c] = d, t end
    end
  end
  for _, c in ipairs(channels) do
    local bound = 3 * at_samples[c] + 1e-9 * scale[c]
    T.ok(between[c] <= bound,
      string.format("%s: %s at %d instants within %.3g of the tight run (worst %.3g at t = %.9g; the samples %.3g)",
        name, c, N, bound, between[c], where[c], at_samples[c]))
  end
end

local motor = {stall = 10, no_load_speed = 3200 * rpm}
scan("rigid, motor-driven", rigid_dyn, {torque = motor, omega0 = 3000 * rpm, t_end = 0.04},
  {"omega", "contact.force"})
scan("rigid, kinematic", rigid_dyn, {speed = 6000 * rpm, revolutions = 1}, {"contact.force"})
local compliant = function(o) return ct:run(o) end
scan("compliant 3000 rpm", compliant, {speed = 3000 * rpm, revolutions = 1},
  {"cam.force", "tappet.a", "valve.v", "energy.total"})
scan("compliant 6000 rpm", compliant, {speed = 6000 * rpm, revolutions = 1},
  {"cam.force", "link.force", "tappet.a"})
scan("compliant, torque-driven", compliant, {torque = motor, omega0 = 3000 * rpm, t_end = 0.02},
  {"cam.force", "omega", "energy.total"})
-- float and bounces: lash, a surging spring, a Hunt-Crossley seat, 8000 rpm
local floaty = train:compliant{link = {lash = 0.1 * mm}, spring = {mass = 0.04, elements = 4},
  seat = {restitution = 0.5}}
scan("compliant, floating at 8000 rpm", function(o) return floaty:run(o) end,
  {speed = 8000 * rpm, revolutions = 1}, {"cam.force", "seat.force", "link.force", "valve.z"})

T.done()
