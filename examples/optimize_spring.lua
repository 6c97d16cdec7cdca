-- The lightest valve spring that keeps the paper's train on its cam to
-- 7500 rpm. A spring's mass grows with the energy it stores at full lift,
-- F_max² / (2 c), so that is minimized over its stiffness c and preload b,
-- subject to a contact force of at least 50 N at 7500 rpm (the worst speed:
-- the inertia grows with ω²). camdyn.optimize runs a grid of the box on every
-- core, then COBYLA refines; the compliant model then checks where the
-- optimum spring really lets the valve float.
-- camdyn -i examples/optimize_spring.lua keeps best for best:plot{}, best:csv(...).
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local train = camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
  cam_inertia = 1.0e-3, tappet_mass = 0.080, rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}}

-- the seat force c b must stay >= 200 N (the valve held shut); the contact
-- force >= margin at 7500 rpm in the rigid model
local function seat_force(h)
  local s = h:train():params().spring
  return s.stiffness * s.preload
end
local function lightest(margin)
  return camdyn.optimize{
    model = function(p) return train:with{spring = {stiffness = p.stiffness, preload = p.preload}} end,
    vary = {stiffness = {10e3, 80e3}, preload = {2 * mm, 15 * mm}},
    run = {speed = 7500 * rpm, revolutions = 1},
    minimize = function(h)
      local c = h:train():params().spring.stiffness
      return h:max("spring.force") ^ 2 / (2 * c)   -- J, the energy at full lift
    end,
    subject_to = {"min:contact.force >= " .. margin, {seat_force, ">=", 200}},
    max_evals = 120,
  }
end

-- the rigid model's optimum, then the compliant model's verdict: raise the
-- margin until the compliant train holds to 7500 rpm as well
print(string.format("%8s  %10s  %8s  %8s  %11s  %15s", "margin", "stiffness", "preload", "energy", "jump speed",
  "compliant float"))
print(string.format("%8s  %10s  %8s  %8s  %11s  %15s", "N", "kN/m", "mm", "J", "rpm", "rpm"))
for _, margin in ipairs{50, 100, 200, 300, 400, 500} do
  best = lightest(margin)
  local spring = train:with{spring = {stiffness = best.x.stiffness, preload = best.x.preload}}
  local float = spring:compliant{}:float_speed{from = 5000 * rpm, to = 10000 * rpm, tolerance = 20 * rpm}
  print(string.format("%8d  %10.2f  %8.3f  %8.3f  %11.0f  %15.0f", margin, best.x.stiffness / 1e3, best.x.preload / mm,
    best.f, spring:jump_speed() / rpm, float / rpm))
  assert(best.feasible and spring:jump_speed() >= 7500 * rpm, "the optimum keeps the rigid contact to 7500 rpm")
  if float >= 7500 * rpm then break end
end
print()
print(best)
best:plot{height = 8}
print(string.format("the paper's 30 kN/m, 8 mm spring stores %.2f J at full lift",
  (30e3 * (8 * mm + 15 * mm)) ^ 2 / (2 * 30e3)))
