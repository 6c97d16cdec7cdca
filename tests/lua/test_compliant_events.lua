-- test_compliant_events.lua: a compliant run holds each contact closed or open
-- from one of its events to the next (so no integrator step straddles a kink
-- of a contact force). What that must never change, on a run that floats,
-- knocks its lash and bounces on its seat (Hertzian contacts, a Hunt-Crossley
-- seat, a spring of 8 masses, 8000 rpm): no contact force ever pulls; between
-- a separation and the next contact the force is exactly 0 and the gap open;
-- the events of each contact alternate; the energy balance holds; and the
-- motion is the one a much tighter run gives.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
local ct = train:compliant{contact = {stiffness = 2.4e10, exponent = 1.5, damping = 350},
  seat = {stiffness = 1.7e10, exponent = 1.5, restitution = 0.3}, link = {lash = 0.05*mm},
  spring = {mass = 0.04, elements = 8}}
local h = ct:run{speed = 8000*rpm, revolutions = 2}
local ev = h:events()
local count = {}
for _, e in ipairs(ev) do count[e.kind] = (count[e.kind] or 0) + 1 end
T.ok((count["cam.separation"] or 0) >= 3 and (count["lash.open"] or 0) >= 3 and (count["seat.impact"] or 0) >= 1,
  "the run floats, knocks its lash and lands: " .. #ev .. " events")

-- no force pulls, anywhere
local worst = 0
for _, name in ipairs{"cam.force", "link.force", "seat.force"} do worst = math.min(worst, h:min(name)) end
T.ok(worst >= 0, "no contact force ever pulls (least " .. worst .. " N)")

-- each contact's events alternate, and while it is open its force is 0
local pairs_of = {{"cam.separation", "cam.contact", "cam.force", "cam.gap"},
  {"lash.open", "lash.close", "link.force", "lash.gap"}}
for _, p in ipairs(pairs_of) do
  local open_at, alternate, bad = h[1][p[4]] > 0 and 0 or nil, true, 0   -- open at the start?
  for _, e in ipairs(ev) do
    if e.kind == p[1] then
      if open_at then alternate = false end
      open_at = e.t
    elseif e.kind == p[2] then
      if not open_at then alternate = false end
      if open_at and e.t > open_at then
        -- strictly inside the open interval: no force, a gap
        local span = e.t - open_at
        for i = 1, 9 do
          local s = h:at(open_at + span * i / 10)
          if s[p[3]] ~= 0 or not (s[p[4]] >= 0) then bad = bad + 1 end
        end
      end
      open_at = nil
    end
  end
  T.ok(alternate, p[1] .. " and " .. p[2] .. " alternate")
  T.eq(bad, 0, "while " .. p[3] .. "'s contact is open it is exactly 0 and the gap is open")
end

-- the energy balance: kinetic + potential + dissipated changes only by the input
local e0 = h[1]["energy.total"] - h[1]["energy.input"]
local drift, scale = 0, 0
for i = 1, #h do
  local s = h[i]
  drift = math.max(drift, math.abs(s["energy.total"] - s["energy.input"] - e0))
  scale = math.max(scale, math.abs(s["energy.input"]))
end
T.ok(drift < 1e-6 * (scale + math.abs(e0)), "energy balance through every switch: drift " .. drift .. " J")

-- and the motion is what a 1000x tighter run gives
local ref = ct:run{speed = 8000*rpm, revolutions = 2, rtol = 1e-12, atol = 1e-12}
local rev = ref:events()
T.eq(#rev, #ev, "the tight run has the same events")
local dt = 0
for i = 1, math.min(#ev, #rev) do dt = math.max(dt, math.abs(ev[i].t - rev[i].t)) end
T.ok(dt < 1e-9, "located within a nanosecond of the tight run's: " .. dt .. " s")
local dz = 0
for i = 1, #h, 7 do
  local s = h[i]
  dz = math.max(dz, math.abs(s["valve.z"] - ref:at(s.t)["valve.z"]))
end
T.ok(dz < 1e-8, "valve.z within 1e-8 m of the tight run: " .. dz)

-- The work limit looks at the pace once every 1000 steps; the loop comes
-- round again at the same count after a step taken again (its interpolant too
-- coarse) or a restart, and a second look at the same instant saw an
-- infinite pace: these two runs of a float map stopped with "would need more
-- than 20000000 integrator steps" after a few thousand.
do
  local tt = train:terms()
  local m1, m2 = tt.B_tappet + tt.B_rocker, 0.1
  local function hertz(klin, F) return (klin / (1.5 * F^(1/3)))^1.5 end
  local options = {
    contact = {stiffness = hertz(1e8, 500), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m1)},
    seat = {stiffness = hertz(1e8, 240), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m2)},
    spring = {mass = 0.04, elements = 8}}
  local speeds = camdyn.range(4000*rpm, 10000*rpm, 40)
  local stiffs = camdyn.range(15e3, 45e3, 50)
  for _, ij in ipairs{{13, 7}, {28, 33}} do
    local ctk = train:with{spring = {stiffness = stiffs[ij[2]]}}:compliant(options)
    local ok, hk = pcall(ctk.run, ctk, {speed = speeds[ij[1]], revolutions = 2})
    T.ok(ok, string.format("%.0f rpm, %.0f N/m runs to the end: %s", speeds[ij[1]] / rpm, stiffs[ij[2]], tostring(hk)))
    if ok then T.ok(hk:info().steps < 20000, "in " .. hk:info().steps .. " steps") end
  end
end

T.done()
