-- bench_sweep.lua: a sweep of a few hundred dynamic runs on 1 thread and on
-- every core: throughput (runs/s) and speedup; then issue 10's study of
-- 100,000 runs against the plain C loop of bench/bench_sweep_peer.c (issue
-- 21, goal 3). Run on demand: make bench
--   camdyn bench/bench_sweep.lua [path/to/bench_sweep_peer] [big]
-- ("big": the 100,000-run study alone; CAMDYN_BENCH_RUNS=n runs n of it)
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, rpm = U.mm, U.rpm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}

local function study(threads, kinematic)
  return camdyn.sweep{
    model = function(p) return train:with{spring = {stiffness = p.stiffness}} end,
    vary = {stiffness = camdyn.range(15e3, 40e3, 20), speed = camdyn.range(1000 * rpm, 7000 * rpm, kinematic and 100 or 20)},
    run = function(p)
      if kinematic then return {speed = p.speed, revolutions = 2} end
      return {torque = {stall = 20, no_load_speed = p.speed * 1.05}, omega0 = p.speed, t_end = 0.05}
    end,
    measure = {"min:contact.force", "contact_lost", "max:valve.z", "range:omega"},
    threads = threads,
  }
end

local peer = arg[1] ~= "big" and arg[1] or nil
local big_only = arg[1] == "big" or arg[2] == "big"
local cores = internal.cpu_count()
print(string.format("%d cores", cores))
for _, kin in ipairs(big_only and {} or {false, true}) do
  local times = {}
  local n
  for _, th in ipairs{1, cores} do
    local best = math.huge
    for _ = 1, 3 do
      local t0 = internal.now()
      local res = study(th, kin)
      best = math.min(best, internal.now() - t0)
      n = #res
    end
    times[th] = best
    print(string.format("%-34s threads %d: %7.3f s  %8.0f runs/s", kin and "kinematic, 2 rev, 2000 runs" or
      "dynamic motor drive 50 ms, 400 runs", th, best, n / best))
  end
  print(string.format("  speedup on %d threads: %.2f (ideal %d)", cores, times[1] / times[cores], cores))
end

-- Issue 10's study: 100,000 dynamic runs (motor drive from the point's speed,
-- 2 revolutions each, the default 0.5-degree samples: 1441 a run) with two
-- measures, on every core. Goal (issue 21): <= 4 s on 2 cores, and >= 80 % of
-- the throughput of the plain C loop bench_sweep_peer.c.
local N = tonumber(os.getenv("CAMDYN_BENCH_RUNS") or "") or 100000
local ns = 100
local big = {
  model = function(p) return train:with{spring = {stiffness = p.stiffness}} end,
  vary = {stiffness = camdyn.range(15e3, 40e3, ns), speed = camdyn.range(1000 * rpm, 7000 * rpm, N // ns)},
  run = function(p)
    return {torque = {stall = 20, no_load_speed = p.speed * 1.05}, omega0 = p.speed, t_end = 2 * 2 * math.pi / p.speed}
  end,
  measure = {"min:contact.force", "max:valve.z"},
  threads = cores,
}
collectgarbage()
local t0, c0 = internal.now(), os.clock()
local res = camdyn.sweep(big)
local el, cpu = internal.now() - t0, os.clock() - c0
local bad = 0
for _, r in ipairs(res) do if r.error then bad = bad + 1 end end
print(string.format("\n%d dynamic runs (2 rev, 1441 samples, 2 measures) on %d threads: %.2f s, %.0f runs/s, "
  .. "%.0f runs/s/core, %d failed", #res, cores, el, #res / el, #res / el / cores, bad))
print(string.format("  time for 100,000 runs on %d cores: %.2f s   (goal <= 4 s on 2 cores)", cores, el * 100000 / #res))
-- the machine may be shared: the processor time the study took (all threads)
-- says what it costs whatever else runs; on idle cores the wall time is about
-- this over the cores
print(string.format("  processor time: %.2f s, %.1f us a run (%.2f s over %d idle cores)", cpu, cpu / #res * 1e6,
  cpu / cores, cores))
if peer then
  -- the plain C loop of the same runs and measures on as many threads
  local p = io.popen(string.format("%s %d %d", peer, #res, cores))
  local line = p:read("a")
  p:close()
  io.write(line)
  local wall_c, cpu_c = line:match("threads: (%S+) s wall.-processor (%S+) s")
  if wall_c then
    print(string.format("  camdyn's throughput / the C loop's: %.2f (wall), %.2f (processor time)   (goal >= 0.80)",
      tonumber(wall_c) / el, tonumber(cpu_c) / cpu))
  end
end
