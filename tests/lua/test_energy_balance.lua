-- The energy bookkeeping with a gas force, in closed form: a free-running
-- compliant train (no drive torque) under a constant gas force F on the valve
-- has energy.input = -F (z - z0) exactly (the gas's work; the drive gives none),
-- and energy.total - energy.input stays constant; driven at a constant speed,
-- total - input stays constant too (input = the drive's work - F (z - z0)).
-- The rigid train under a constant torque M2 and gas force: energy.total
-- (with its F z term) gains M2 (phi - phi0). A sign slip in the gas's work
-- was caught only by the fuzzer's energy check before this file.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local F = 120   -- N, closing the valve
local train = camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
  cam_inertia = 1e-3, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}, gas_force = F}
local ct = train:compliant{}

local function drift(h)
  local E, I = h:get("energy.total"), h:get("energy.input")
  local worst, scale = 0, 0
  for i = 1, #E do
    worst = math.max(worst, math.abs((E[i] - I[i]) - (E[1] - I[1])))
    scale = math.max(scale, math.abs(E[i]), math.abs(I[i]))
  end
  return worst, scale
end

-- free running: the gas force's work alone
do
  local h = ct:run{torque = 0, omega0 = 3000 * rpm, t_end = 0.02}
  local z, I = h:get("valve.z"), h:get("energy.input")
  local worst = 0
  for i = 1, #z do worst = math.max(worst, math.abs(I[i] - (-F * (z[i] - z[1])))) end
  T.ok(h:max("valve.z") > 10 * mm, "the valve opens")
  T.ok(worst < 1e-9, "free running: energy.input = -F (z - z0), worst " .. worst .. " J")
  local d, scale = drift(h)
  T.ok(d < 1e-6 * scale, string.format("free running: total - input constant (drift %.3g J of %.3g J)", d, scale))
end

-- at a constant speed: the drive's work and the gas's
do
  local h = ct:run{speed = 4000 * rpm, revolutions = 1}
  local d, scale = drift(h)
  T.ok(d < 1e-6 * scale, string.format("at a constant speed: total - input constant (drift %.3g J of %.3g J)", d, scale))
end

-- the rigid train: E = Ek + G3 y - G5 z + c (z + b)^2 / 2 + F z gains M2 (phi - phi0)
do
  local M = 1.5
  local h = train:run{torque = M, omega0 = 2000 * rpm, t_end = 0.03}
  local E, phi = h:get("energy.total"), h:get("phi")
  local worst = 0
  for i = 1, #E do worst = math.max(worst, math.abs(E[i] - E[1] - M * (phi[i] - phi[1]))) end
  T.ok(worst < 1e-6 * math.abs(E[#E]), "rigid: energy.total gains M2 (phi - phi0) with a gas force, worst " .. worst .. " J")
  -- the potential's F z term, at one state
  local s, s0 = train:state(2, 0), train:with{gas_force = 0}:state(2, 0)
  T.near(s["energy.potential"] - s0["energy.potential"], F * s["valve.z"], 1e-12, "rigid: the gas force's F z in energy.potential")
end
T.done()
