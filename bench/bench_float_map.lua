-- bench_float_map.lua: a 2,000-run float map of the compliant valve train
-- (cam speed x spring stiffness, 2 revolutions each, the train of
-- bench_compliant.lua) with camdyn.sweep on 2 threads, with its progress bar
-- (drawn when stderr is a terminal). Prints the wall time (goal <= 20 s),
-- runs/s/core, the CPU time and the map itself. Run on demand: make bench
--   camdyn bench/bench_float_map.lua [threads]
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local threads = tonumber(arg[1]) or 2
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
local tt = train:terms()
local m1, m2 = tt.B_tappet + tt.B_rocker, 0.1
local function hertz(klin, F) return (klin / (1.5 * F^(1/3)))^1.5 end
local options = {
  contact = {stiffness = hertz(1e8, 500), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m1)},
  seat = {stiffness = hertz(1e8, 240), exponent = 1.5, damping = 2 * 0.05 * math.sqrt(1e8 * m2)},
  spring = {mass = 0.04, elements = 8}}

local NS, NK = 40, 50
local speeds = camdyn.range(4000*rpm, 10000*rpm, NS)
local stiffs = camdyn.range(15e3, 45e3, NK)
local function study()
  return camdyn.sweep{
    model = function(p) return train:with{spring = {stiffness = p.stiffness}}:compliant(options) end,
    vary = {stiffness = stiffs, speed = speeds},
    run = function(p) return {speed = p.speed, revolutions = 2} end,
    measure = {"float", "separation.phi", "seating_velocity", "bounces", "max:valve.z"},
    threads = threads,
  }
end

local t0, c0 = internal.now(), os.clock()
local res = study()
local wall, cpu = internal.now() - t0, os.clock() - c0
local n, failed = #res.rows, 0
for _, row in ipairs(res.rows) do if row.error then failed = failed + 1 end end

-- the map: rows of speed, columns of stiffness. The eccentric disc has no
-- base circle: its valve seats only at the bottom of the lift (360 deg),
-- where the seat's impact can bounce the tappet off the cam while the valve
-- is still off its seat, which the float measure counts too; the map tells
-- the two apart by where the follower first left the cam.
local SEATING = 330 * U.deg
local mark = {}
for _, row in ipairs(res.rows) do
  mark[row.speed] = mark[row.speed] or {}
  local c = "."
  if row.float == 1 then
    local phi = row["separation.phi"] % (2 * math.pi)
    c = phi < SEATING and "#" or "s"
  end
  mark[row.speed][row.stiffness] = c
end
print(string.format("float map: %d speeds %.0f-%.0f rpm x %d spring stiffnesses %.0f-%.0f kN/m, 2 revolutions each",
  NS, speeds[1] / rpm, speeds[NS] / rpm, NK, stiffs[1] / 1e3, stiffs[NK] / 1e3))
print("  rpm    stiffness ->   (# floats on the lift, s leaves the cam only as the valve seats)")
for i = NS, 1, -3 do
  local w = speeds[i]
  local line = {}
  for j = 1, NK do line[j] = mark[w][stiffs[j]] end
  print(string.format("  %5.0f  %s", w / rpm, table.concat(line)))
end
local first = {}
for j = 1, NK, 7 do
  local k = stiffs[j]
  for i = 1, NS do
    if mark[speeds[i]][k] == "#" then
      local rigid = train:with{spring = {stiffness = k}}:jump_speed()
      first[#first + 1] = string.format("%.1f kN/m: %.0f rpm (rigid jump %.0f)", k / 1e3, speeds[i] / rpm, rigid / rpm)
      break
    end
  end
end
print("  first float on the lift: " .. table.concat(first, ", "))
print(string.format("\n%d runs (%d failed) on %d threads in %.2f s: %.0f runs/s, %.0f runs/s/core   (goal <= 20 s)",
  n, failed, threads, wall, n / wall, n / wall / threads))
-- on a shared machine the wall time says how busy it was too: the CPU time
-- the study took (every thread's) says what a core does
print(string.format("CPU time %.2f s: %.0f runs per CPU second, %.2f ms a run", cpu, n / cpu, cpu / n * 1e3))
