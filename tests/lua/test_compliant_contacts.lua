-- test_compliant_contacts.lua: the unilateral contacts' laws to their limits.
-- Hunt-Crossley's damping gives the restitution asked for from a plastic to
-- an elastic impact (issue 20.1); a contact lets go no later than where its
-- penetration ends, and the dissipated energy never falls (issue 19.6a), over
-- random runs; the energy balance holds to 1e-9 where a damper lets go of a
-- pressed contact and takes hold again (issue 20.5); the valve's own
-- crossing of its seat's plane is an event (issue 19.8).
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg
local sqrt = math.sqrt

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local seg = camdyn.cam.segments{base_radius = 20*mm, {"rise", 100*deg, lift = 10*mm, law = "cycloidal"},
  {"dwell", 80*deg}, {"return", 100*deg, law = "cycloidal"}, {"dwell", 80*deg}}
local function paper(over)
  local p = {cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
  for k, v in pairs(over or {}) do p[k] = v end
  return camdyn.valvetrain(p)
end

---------------------------------------------------------------- restitution to its limits
-- A valve dropped on a stiff seat, no preload and no gravity: a free impact,
-- whose rebound is the restitution asked for, whatever it is. From r = 0.0268
-- down the root of Hunt-Crossley's equation lies within e^(-1/r) of 1/r and
-- a bracket in alpha missed it: 0.01 rebounded at 0.993.
do
  local free = paper{gravity = 0, spring = {stiffness = 30e3, preload = 0}}
  for _, r in ipairs{1, 1 - 1e-9, 0.9, 0.5, 0.05, 0.0268, 0.02, 0.01, 1e-3, 1e-6, 1e-9} do
    local ct = free:compliant{seat = {stiffness = 5e9, restitution = r}, link = {lash = 2*mm}}
    local ev = ct:drop{height = 1*mm, t_end = 4e-3}:events()
    T.eq(ev[2] and ev[2].kind, "seat.lift", "restitution " .. r .. ": it rebounds")
    T.near(ev[2].speed / ev[1].speed / r, 1, 1e-5, "restitution " .. r .. ": the rebound is r times the impact")
  end
  -- alpha at its limits: 1.5 (1 - r) near 1 (Hunt and Crossley's own
  -- approximation), 1/r to the last bit for small r
  local a = debug.getregistry()["camdyn.internal"].hunt_crossley   -- camdyn's private table
  T.near(a(1 - 1e-6) / (1.5e-6), 1, 2e-6, "alpha -> 1.5 (1 - r) as r -> 1")
  T.eq(a(1), 0, "r = 1: no damping")
  for _, r in ipairs{0.02, 1e-3, 1e-9, 1e-300} do T.eq(a(r), 1 / r, "alpha = 1/r in double precision at r = " .. r) end
  T.ok(a(5e-324) == math.huge, "alpha overflows to inf (not NaN) where 1/r does")
  T.raises(function() free:compliant{seat = {restitution = 5e-324}} end, "train:compliant",
    "seat.restitution = 4.94066e-324 is too small to compute: below 1e-09")
  T.raises(function() free:compliant{contact = {restitution = 1e-12}} end, "contact.restitution = 1e-12 is too small")
  -- a small restitution is a stiff damper at rest: the explicit method runs it
  -- within its step limit (no up-front refusal), and agrees with msbdf
  local ct = paper():compliant{seat = {restitution = 0.01}}
  local ha = ct:run{speed = 3000*rpm, revolutions = 1, max_steps = 20000}
  local hb = ct:run{speed = 3000*rpm, revolutions = 1, method = "msbdf", max_steps = 20000}
  T.ok(hb:measure("seating_velocity") > 0, "and with msbdf it runs: seats at " .. hb:measure("seating_velocity") .. " m/s")
  T.near(ha:measure("seating_velocity"), hb:measure("seating_velocity"), 1e-5 * hb:measure("seating_velocity"),
    "rk8pd and msbdf seat the valve at the same speed")
end

---------------------------------------------------------------- contacts let go, dampers only dissipate
-- Every sample and many instants between samples: no contact force where its
-- parts are apart (a gap > 0); the dissipated energy never falls; kinetic +
-- potential + dissipated changes only by the input, to 1e-9 of it; each
-- contact's closings and openings alternate.
local function audit(h, label)
  local t0, t1 = h:info().t0, h:info().t1
  local e0 = h[1]["energy.total"] - h[1]["energy.input"]
  local pushed, fell, drift, scale, prev = 0, 0, 0, 0, -math.huge
  local function look(s)
    if (s["seat.force"] > 0 and s["valve.z"] > 0) or (s["cam.force"] > 0 and s["cam.gap"] > 0)
      or (s["link.force"] > 0 and s["lash.gap"] > 0) then pushed = pushed + 1 end
  end
  for i = 1, #h do
    local s = h[i]
    look(s)
    local d = s["energy.dissipated"]
    if d < prev - 1e-12 * math.abs(prev) - 1e-15 then fell = fell + 1 end
    prev = d
    drift = math.max(drift, math.abs(s["energy.total"] - s["energy.input"] - e0))
    scale = math.max(scale, math.abs(s["energy.input"]) + math.abs(e0))
  end
  for k = 1, 2000 do look(h:at(t0 + (t1 - t0) * (k - 0.5) / 2000)) end
  local alternate = true
  local pairs_of = {{"cam.separation", "cam.contact"}, {"lash.open", "lash.close"}, {"seat.lift", "seat.impact"}}
  for _, p in ipairs(pairs_of) do
    local last
    for _, e in ipairs(h:events()) do
      if e.kind == p[1] or e.kind == p[2] then
        if e.kind == last then alternate = false end
        last = e.kind
      end
    end
  end
  return pushed, fell, drift / scale, alternate
end

-- the case that pushed: a Hunt-Crossley seat whose damper let go at landing
-- and took hold again while the valve still parted took the parting speed as
-- a new impact speed, so its force pulled, and pushed once the valve was off
-- the seat (317 N with the valve above it; the energy balance off by 4 mJ)
do
  local tr = paper{cam = seg}
  local ct = tr:compliant{contact = {restitution = 0.3}, link = {restitution = 0.3}, seat = {restitution = 0.1},
    spring = {mass = 0.04, elements = 2}}
  local h = ct:run{speed = 5844*rpm, revolutions = 2}
  local pushed, fell, drift, alt = audit(h)
  T.eq(pushed, 0, "a Hunt-Crossley seat never pushes a valve above it")
  T.eq(fell, 0, "energy.dissipated never falls")
  T.ok(drift < 1e-9, "energy balance to 1e-9 of the input: " .. drift)
  T.ok(alt, "each contact's events alternate (no second impact without a lift)")
  -- such a renewed hold is told by the penetration it finds (event.value),
  -- and it is no landing: the measures count landings
  local renewed = 0
  for _, e in ipairs(h:events()) do if e.kind == "seat.impact" and e.value then renewed = renewed + 1 end end
  T.ok(renewed > 0, "the run has renewed holds of the seat: " .. renewed)
end

-- issue 20.5's case: a Hunt-Crossley cam contact with lash, at 700 rad/s
do
  local h = paper():compliant{contact = {restitution = 0.8}, link = {lash = 1e-4}}:run{speed = 700, revolutions = 2}
  local pushed, fell, drift = audit(h)
  T.ok(pushed == 0 and fell == 0 and drift < 1e-9, "contact restitution 0.8, lash 0.1 mm: balance " .. drift)
end

-- random trains: laws, lash, spring masses, cams and speeds
do
  math.randomseed(20)
  local function pick(t) return t[math.random(#t)] end
  local function law()
    if math.random() < 0.6 then return {restitution = pick{0.05, 0.3, 0.6, 0.9}} end
    return {damping_ratio = pick{0.02, 0.1, 0.5}}
  end
  local bad = {}
  for run = 1, 24 do
    local o = {contact = law(), link = law(), seat = law()}
    o.link.lash = pick{0, 0.05*mm, 0.2*mm}
    if math.random() < 0.4 then o.spring = {mass = 0.04, elements = pick{2, 6}} end
    local sp = (3000 + 7000 * math.random()) * rpm
    local h = paper{cam = pick{cam, seg}}:compliant(o):run{speed = sp, revolutions = 2}
    local pushed, fell, drift, alt = audit(h)
    if pushed > 0 or fell > 0 or drift > 1e-8 or not alt then
      bad[#bad + 1] = string.format("run %d (%.0f rpm): %d pushing, %d falls, balance %.2g%s", run, sp / rpm, pushed,
        fell, drift, alt and "" or ", events out of turn")
    end
  end
  T.eq(#bad, 0, "24 random runs: no force across a gap, no damper giving energy back, balance to 1e-8 (ten times rtol)\n" ..
    table.concat(bad, "\n"))
end

---------------------------------------------------------------- the valve leaves its seat's plane
-- seat.lift is where the seat's force ends; a damped seat lets go while the
-- valve is still pressed in (the event's value), and valve.open is where
-- valve.z itself rises through 0 (issue 19.8)
do
  local h = paper():compliant{}:run{speed = 6000*rpm, revolutions = 1}
  local lift, open
  for _, e in ipairs(h:events()) do
    if e.kind == "seat.lift" and not lift then lift = e end
    if e.kind == "valve.open" and not open then open = e end
  end
  T.ok(lift and lift.value and lift.value > 1e-6, "the seat let go with the valve pressed in: " .. tostring(lift and lift.value))
  T.ok(open and open.t > lift.t, "valve.open follows it")
  T.near(h:at(open.t)["valve.z"], 0, 1e-12, "at valve.open the valve is at its seat's plane")
  T.ok(h:at(open.t - 1e-6)["valve.z"] < 0 and h:at(open.t + 1e-6)["valve.z"] > 0, "and rises through it")
  T.eq(h:at(0.5 * (lift.t + open.t))["seat.force"], 0, "between the two the seat's force is 0")
end

T.done()
