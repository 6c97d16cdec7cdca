-- Cam design for a class: the same 8 mm rise-dwell-return program with four
-- motion laws. cam:check() shows why the harmonic law next to dwells is a bad
-- idea (acceleration jumps: infinite jerk) and what each law costs in peak
-- acceleration; the s-v-a-j diagram shows it.
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local function program(law)
  return camdyn.cam.segments{base_radius = 18 * mm, follower = {kind = "roller", radius = 6 * mm},
    {"rise", 110 * deg, lift = 8 * mm, law = law}, {"dwell", 40 * deg},
    {"return", 110 * deg, law = law}, {"dwell", 100 * deg}}
end

-- one line a law, within 80 columns
print("law            Cv      Ca     Cj      a max p.a. max   ρ min  acceleration jumps")
print("                                       m/s²        °      mm")
for _, name in ipairs{"harmonic", "cycloidal", "modtrap", "poly345", "poly4567", "modsine"} do
  local cam = program(name)
  local cv, ca, cj = camdyn.law(name):peaks()
  local chk = cam:check()
  local amax = cam:svaj{speed = 3000 * rpm}:max("a")
  local jumps = #chk.jumps == 0 and "none" or string.format("%d%s", #chk.jumps,
    chk.infinite_jerk and " (infinite jerk!)" or "")
  print(string.format("%-9s %7.4f %7.4f %6.2f %10.1f %8.2f %7.2f  %s", name, cv, ca, cj, amax,
    chk.max_pressure_angle / deg, chk.min_curvature_radius / mm, jumps))
end

-- A cam built to be undercut: the same lift on a tiny base circle.
local bad = camdyn.cam.segments{base_radius = 4 * mm, follower = {kind = "roller", radius = 12 * mm},
  {"rise", 60 * deg, lift = 20 * mm, law = "cycloidal"}, {"dwell", 60 * deg},
  {"return", 60 * deg}, {"dwell", 180 * deg}}
local chk = bad:check()
print(string.format("\nundercut cam: undercut = %s from %.1f° to %.1f°, max pressure angle %.1f°",
  tostring(chk.undercut), chk.undercut_from / deg, chk.undercut_to / deg, chk.max_pressure_angle / deg))

-- The classic s-v-a-j diagram of the cycloidal program, in the terminal.
program("cycloidal"):svaj{speed = 3000 * rpm}:plot{height = 6}
