-- train:explain: the short form, the derivation step by step (text and
-- LaTeX) with the train's own numbers, checked against hand computation.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}

local function has(text, s, what) T.ok(text:find(s, 1, true), (what or s) .. " in:\n" .. text) end
local function fits(text, what)
  for line in (text .. "\n"):gmatch("(.-)\n") do
    T.ok(utf8.len(line) <= 80, what .. ": line longer than 80 columns: " .. line)
  end
end

-- the short form keeps its content and fits 80 columns
local short = train:explain{text = true}
has(short, "B = m3 + I40/l1² + m5 (l2/l1)² = 0.08000 + 0.04444 + 0.2250 = 0.3494 kg")
has(short, "G3 = m3 g = 0.7848 N")
fits(short, "explain()")
local exact = train:with{rocker = {small_angle = false}}
fits(exact:explain{text = true}, "explain() of the exact rocker")

-- by hand: e = 5 mm, y = e (1 - cos phi), y' = e sin phi, y'' = e cos phi
local e, w, phi = 5 * mm, 3000 * rpm, 120 * deg
local m3, I40, l1, l2, m5, c, b, g = 0.08, 4e-5, 0.03, 0.045, 0.1, 30e3, 8 * mm, 9.81
local B = m3 + I40 / l1 ^ 2 + m5 * (l2 / l1) ^ 2
local y, y1, y2 = e * (1 - math.cos(phi)), e * math.sin(phi), e * math.cos(phi)
local ydd = y2 * w ^ 2
local N = B * ydd + m3 * g - (l2 / l1) * (m5 * g - c * ((l2 / l1) * y + b))
local M2 = y1 * N
local st = train:state(phi, w)
T.near(st["contact.force"], N, 1e-9 * N, "train:state's N at 120 deg, 3000 rpm is the hand computation's")
T.near(st["cam.torque"], M2, 1e-9, "and its torque y' N (alpha = 0)")

local steps = train:explain{steps = true, text = true}
fits(steps, "explain{steps = true}")
for i = 1, 6 do has(steps, string.format("Step %d of 6:", i)) end
for _, s in ipairs{"Kinetic energy", "The reduced masses A and B", "Lagrange's equation",
  "The generalized force from virtual work", "The equation of motion", "The contact force"} do
  has(steps, s)
end
has(steps, "= 0.08000 + 4.000e-05 / 0.03000² + 0.1000 × 1.500²", "B from the masses")
has(steps, string.format("= 0.08000 + 0.04444 + 0.2250 = %.4f kg", B), "B")
has(steps, "G3 = m3 g = 0.08000 × 9.810 = 0.7848 N")
has(steps, "(0.001000 + 0.3494 y'²) φ'' + 0.3494 y' y'' φ'² = Q", "the equation with numbers")
has(steps, "y = 7.500 mm,  y' = 4.330 mm/rad,  y'' = -2.500 mm/rad²,  z = 11.25 mm")
has(steps, string.format("= %.1f m/s²", ydd), "the tappet's acceleration " .. ydd)
has(steps, string.format("= %.1f N ", N), "N by hand " .. N)
has(steps, string.format("= %.3f N m", M2), "M2 by hand " .. M2)

-- another instant, with the cam accelerating
local s2 = train:explain{steps = true, text = true, phi = 60 * deg, speed = 2000 * rpm, alpha = 100}
local w2, p2, a2 = 2000 * rpm, 60 * deg, 100
local yb, y1b, y2b = e * (1 - math.cos(p2)), e * math.sin(p2), e * math.cos(p2)
local ydd2 = y2b * w2 ^ 2 + y1b * a2
local N2 = B * ydd2 + m3 * g - 1.5 * (m5 * g - c * (1.5 * yb + b))
local M22 = 1e-3 * a2 + y1b * N2
T.near(train:state(p2, w2, a2)["contact.force"], N2, 1e-9, "state agrees with the hand N")
T.near(train:state(p2, w2, a2)["cam.torque"], M22, 1e-9, "state's torque is A alpha + y' N at alpha = 100")
has(s2, string.format("= %s N ", internal.fmt.num(N2, 4)), "N at 60 deg " .. N2)
has(s2, string.format("= %s N m", internal.fmt.num(M22, 4)), "M2 at 60 deg " .. M22)
fits(s2, "explain{phi, speed, alpha}")

-- the exact rocker: B(y) and the extra term, agreeing with the kernel
local sx = exact:explain{steps = true, text = true}
local stx = exact:state(phi, w)
has(sx, "exact rocker", "the exact rocker's term")
has(sx, string.format("agrees: N = %s N", internal.fmt.num(stx["contact.force"], 4)))
local Bx = m3 + m5 * 1.5 ^ 2 + I40 / (l1 ^ 2 * (1 - (y / l1) ^ 2))
local dB = 2 * I40 * y / (l1 ^ 4 * (1 - (y / l1) ^ 2) ^ 2)
local Nx = Bx * ydd + m3 * g - 1.5 * (m5 * g - c * (1.5 * y + b)) + 0.5 * dB * (y1 * w) ^ 2
T.near(stx["contact.force"], Nx, 1e-9, "exact rocker N by hand")
has(sx, string.format("= %s N ", internal.fmt.num(Nx, 4)), "exact N")
fits(sx, "explain{steps} of the exact rocker")

-- LaTeX: the same steps as beamer frames, balanced, with the numbers
local tex = train:explain{steps = true, format = "latex", text = true}
local _, frames = tex:gsub("\\begin{frame}", "")
local _, ends = tex:gsub("\\end{frame}", "")
T.eq(frames, 6, "six frames")
T.eq(ends, 6, "six frames closed")
local _, ab = tex:gsub("\\begin{align%*}", "")
local _, ae = tex:gsub("\\end{align%*}", "")
T.eq(ab, ae, "align* balanced")
T.ok(ab >= 6, "equations in align*")
local depth, ok = 0, true
for ch in tex:gmatch("[{}]") do
  depth = depth + (ch == "{" and 1 or -1)
  if depth < 0 then ok = false end
end
T.ok(ok and depth == 0, "braces balanced")
has(tex, "0.08000 + 0.04444 + 0.2250 = 0.3494\\ \\mathrm{kg}", "B in LaTeX")
has(tex, string.format("%.1f\\ \\mathrm{N}", N), "N in LaTeX")
T.ok(not tex:find("[φψδ∂ÿ²½−×]"), "no Unicode mathematics in LaTeX")

-- printing, files, bad options
local path = os.tmpname()
T.eq(train:explain{steps = true, format = "latex", file = path}, path, "file returns the path")
local f = io.open(path)
T.eq(f:read("a"), tex .. "\n", "file holds the LaTeX")
f:close()
os.remove(path)
T.raises(function() train:explain{stesp = true} end, "train:explain", "unknown option 'stesp'", "steps")
T.raises(function() train:explain{step = 7} end, "train:explain", "step must be a whole number from 1 to 6", "7")
T.raises(function() train:explain{step = 1.5} end, "train:explain", "step", "1.5")

-- one step alone, as text and as one frame
local one = train:explain{step = 2, text = true}
T.ok(one:find("^Step 2 of 6: The reduced masses"), "step = 2 starts with step 2: " .. one)
T.ok(not one:find("Step 1 of 6", 1, true) and not one:find("Step 3 of 6", 1, true), "and shows no other step")
T.ok(steps:find(one, 1, true), "the same text as in the whole derivation")
local _, nf = train:explain{step = 6, format = "latex", text = true}:gsub("\\begin{frame}", "")
T.eq(nf, 1, "step = 6 in LaTeX is one frame")
T.raises(function() train:explain{format = "html"} end, "train:explain", "format", "latex", "html")
T.raises(function() train:explain{steps = true, speed = -1} end, "train:explain", "speed", "-1")
T.raises(function() train:explain{phi = 0 / 0} end, "train:explain", "phi", "finite")
T.raises(function() train:explain(3) end, "train:explain", "options must be a table")
T.done()
