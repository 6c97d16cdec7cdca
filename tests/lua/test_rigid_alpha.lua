-- The rigid model with the cam accelerating: a torque-driven run's contact
-- force, acceleration and torque at every sample against DESIGN.md's closed
-- forms for the eccentric cam (y = e (1 - cos phi), y' = e sin phi,
-- y'' = e cos phi), and train:state's torque A alpha + y' N at alpha != 0.
--   N  = B (y'' phi'^2 + y' phi'') + G3 - (l2/l1) (G5 - c (z + b) - F)
--   (A + B y'^2) phi'' + B y' y'' phi'^2 = M2 - y' (G3 - (l2/l1) (G5 - c (z + b) - F))
-- Dropping the cam's angular acceleration from the contact force (in any of
-- the kernel's paths: one state, a sample, a channel of many samples) fails here.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg

local e, m3, I40, l1, l2, m5, c, b, g, A, F = 5 * mm, 0.08, 4e-5, 30 * mm, 45 * mm, 0.1, 30e3, 8 * mm, 9.81, 1e-3, 50
local k = l2 / l1
local B = m3 + I40 / l1 ^ 2 + m5 * k ^ 2
local G3, G5 = m3 * g, m5 * g
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = e}
local train = camdyn.valvetrain{cam = cam, cam_inertia = A, tappet_mass = m3,
  rocker = {inertia = I40, l1 = l1, l2 = l2}, valve_mass = m5,
  spring = {stiffness = c, preload = b}, gas_force = F, gravity = g}

local function load(phi)   -- the follower chain's load reduced to the tappet
  local y = e * (1 - math.cos(phi))
  return G3 - k * (G5 - c * (k * y + b) - F)
end
local function contact(phi, w, a)
  return B * (e * math.cos(phi) * w ^ 2 + e * math.sin(phi) * a) + load(phi)
end
local function accel(phi, w, M)
  local y1, y2 = e * math.sin(phi), e * math.cos(phi)
  return (M - y1 * load(phi) - B * y1 * y2 * w ^ 2) / (A + B * y1 ^ 2)
end

---------------------------------------------------------------- one state
-- at 60 deg, 2000 rpm, alpha = 5000 rad/s^2 the alpha term is a tenth of the tappet's acceleration
do
  local phi, w, a = 60 * deg, 2000 * rpm, 5000
  local s = train:state(phi, w, a)
  local N = contact(phi, w, a)
  T.ok(math.abs(N - contact(phi, w, 0)) > 5, "the alpha term is large here (" .. N - contact(phi, w, 0) .. " N)")
  T.near(s["contact.force"], N, 1e-9 * N, "state: N with the cam accelerating")
  T.near(s["cam.torque"], A * a + e * math.sin(phi) * N, 1e-9, "state: M2 = A alpha + y' N at alpha = 5000")
  T.near(s["tappet.a"], e * math.cos(phi) * w ^ 2 + e * math.sin(phi) * a, 1e-9, "state: the tappet's y'' w^2 + y' alpha")
  T.near(s["valve.a"], k * (e * math.cos(phi) * w ^ 2 + e * math.sin(phi) * a), 1e-9, "state: the valve's acceleration")
  -- a negative alpha on the falling flank
  local s2 = train:state(250 * deg, 3000 * rpm, -8000)
  T.near(s2["cam.torque"], A * -8000 + e * math.sin(250 * deg) * contact(250 * deg, 3000 * rpm, -8000), 1e-9,
    "state: M2 = A alpha + y' N at alpha = -8000, 250 deg")
end

---------------------------------------------------------------- the exact rocker
-- B(y) = m3 + m5 k^2 + I40 / (l1^2 cos^2 psi), sin psi = y / l1, and the term
-- 1/2 B'(y) ydot^2 in N; the state's N and torque A alpha + y' N with it
do
  local exact = train:with{rocker = {small_angle = false}}
  for _, c in ipairs{{120 * deg, 3000 * rpm, 0}, {70 * deg, 2500 * rpm, 4000}, {300 * deg, 1000 * rpm, -3000}} do
    local phi, w, a = c[1], c[2], c[3]
    local y, y1, y2 = e * (1 - math.cos(phi)), e * math.sin(phi), e * math.cos(phi)
    local g2 = 1 - (y / l1) ^ 2
    local Bx = m3 + m5 * k ^ 2 + I40 / (l1 ^ 2 * g2)
    local dB = 2 * I40 * y / (l1 ^ 4 * g2 ^ 2)
    local N = Bx * (y2 * w ^ 2 + y1 * a) + 0.5 * dB * (y1 * w) ^ 2 + load(phi)
    local s = exact:state(phi, w, a)
    local where = string.format(" at %g deg, %g rpm, alpha %g", phi / deg, w / rpm, a)
    T.near(s["contact.force"], N, 1e-9 * N, "exact rocker: N with 1/2 B' ydot^2" .. where)
    T.near(s["cam.torque"], A * a + y1 * N, 1e-9, "exact rocker: M2 = A alpha + y' N" .. where)
  end
  -- driven: (A + B y'^2) alpha + y' (B y'' + 1/2 B' y'^2) w^2 = M2 - y' L at every sample
  local hx = exact:run{torque = 2, omega0 = 1000 * rpm, t_end = 0.02}
  local worst = 0
  for i = 1, #hx do
    local sm = hx[i]
    local phi, w = sm.phi, sm.omega
    local y, y1, y2 = e * (1 - math.cos(phi)), e * math.sin(phi), e * math.cos(phi)
    local g2 = 1 - (y / l1) ^ 2
    local Bx, dB = m3 + m5 * k ^ 2 + I40 / (l1 ^ 2 * g2), 2 * I40 * y / (l1 ^ 4 * g2 ^ 2)
    local aw = (2 - y1 * load(phi) - y1 * (Bx * y2 + 0.5 * dB * y1 ^ 2) * w ^ 2) / (A + Bx * y1 ^ 2)
    worst = math.max(worst, math.abs(sm.alpha - aw) / 6000)
  end
  T.ok(worst < 1e-9, "exact rocker, driven: alpha is the equation of motion's at every sample (worst " .. worst .. ")")
end

---------------------------------------------------------------- a torque-driven run
-- 2 N m from 1000 rpm: alpha swings between about -1800 and 5700 rad/s^2
local M = 2
local h = train:run{torque = M, omega0 = 1000 * rpm, t_end = 0.05}
T.ok(h:max("alpha") > 3000 and h:min("alpha") < -1000, "the cam accelerates and decelerates")
local worst = {N = 0, a = 0, M = 0}
local Nget, aget = h:get("contact.force"), h:get("alpha")
for i = 1, #h do
  local s = h[i]
  local Nw = contact(s.phi, s.omega, s.alpha)
  local aw = accel(s.phi, s.omega, M)
  worst.N = math.max(worst.N, math.abs(s["contact.force"] - Nw) / Nw, math.abs(Nget[i] - Nw) / Nw)
  worst.a = math.max(worst.a, math.abs(s.alpha - aw) / 6000, math.abs(aget[i] - aw) / 6000)
  worst.M = math.max(worst.M, math.abs(A * s.alpha + e * math.sin(s.phi) * s["contact.force"] - M))
end
T.ok(worst.N < 1e-9, "every sample's contact force (h[i] and h:get) is the closed form's, worst " .. worst.N)
T.ok(worst.a < 1e-9, "every sample's alpha is the equation of motion's, worst " .. worst.a)
T.ok(worst.M < 1e-9, "A alpha + y' N is the drive's torque at every sample, worst " .. worst.M .. " N m")
-- the extremes are the samples' or between them, never outside the channel
local Nmax = h:max("contact.force")
local smax = -math.huge
for i = 1, #h do smax = math.max(smax, Nget[i]) end
T.ok(Nmax >= smax and Nmax < smax * 1.001, "h:max(contact.force) " .. Nmax .. " against the samples' " .. smax)
-- the extremes' values are the closed form's at their instants, as a study's
-- measures are (searched through the kernel's path for many samples at once)
local res = camdyn.sweep{model = train, vary = {torque = {M}}, run = function(p)
  return {torque = p.torque, omega0 = 1000 * rpm, t_end = 0.05} end, measure = {"max:contact.force", "min:contact.force"}}
for _, which in ipairs{"max", "min"} do
  local v, tv = h[which](h, "contact.force")
  local s = h:at(tv)
  local Nw = contact(s.phi, s.omega, s.alpha)
  T.near(v, Nw, 1e-9 * Nw, "h:" .. which .. "('contact.force') is N's closed form at its instant")
  T.near(res[1][which .. ":contact.force"], Nw, 1e-9 * Nw, "and a study's " .. which .. ":contact.force")
end
-- the work of the constant torque is the energy gained: M (phi - phi0)
local E0, last = h[1]["energy.total"], h[#h]
T.near(last["energy.total"] - E0, M * (last.phi - h[1].phi), 1e-6 * M * last.phi,
  "energy.total gains the drive's work M2 (phi - phi0)")
T.done()
