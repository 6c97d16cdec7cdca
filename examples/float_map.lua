-- Which spring keeps the paper's valve train on its cam? A study of spring
-- stiffness against speed; contact is lost where the minimum contact force
-- goes negative. Runs on every core; try `camdyn examples/float_map.lua --shard 1/4`.
local U = camdyn.units
local mm, rpm = U.mm, U.rpm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
  spring = {stiffness = 30e3, preload = 8 * mm}}

local res = camdyn.sweep{
  model = function(p) return train:with{spring = {stiffness = p.stiffness}} end,
  vary = {stiffness = camdyn.range(10e3, 40e3, 7), speed = camdyn.range(2000 * rpm, 9000 * rpm, 15)},
  run = function(p) return {speed = p.speed, revolutions = 1} end,
  measure = {"min:contact.force", "contact_lost"},
}

-- the lowest speed that loses contact, for each spring, against the closed form
print(string.format("%12s %16s %16s", "stiffness", "first float rpm", "jump speed rpm"))
for _, k in ipairs(camdyn.range(10e3, 40e3, 7)) do
  local first
  for _, row in ipairs(res.rows) do
    if row.stiffness == k and row.contact_lost and not first then first = row.speed end
  end
  local js = train:with{spring = {stiffness = k}}:jump_speed()
  print(string.format("%9.0f N/m %16s %16.0f", k, first and string.format("%.0f", first / rpm) or "-", js / rpm))
end
local safest = res:best("min:contact.force", "max")
print(string.format("largest margin: %.0f N at %.0f rpm with %.0f N/m", safest["min:contact.force"],
  safest.speed / rpm, safest.stiffness))
