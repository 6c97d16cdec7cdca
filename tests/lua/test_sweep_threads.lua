-- Sweeps on worker threads, stopped in the middle, with failing points: what
-- make tsan runs under ThreadSanitizer (issue 13). Each check holds plain too.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local mm = camdyn.units.mm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm}
local tr = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.1, valve_mass = 0.1,
  rocker = {l1 = 40 * mm, l2 = 50 * mm}, spring = {stiffness = 2e4}}
local speeds = camdyn.range(50, 400, 24)
local zmax = 8 * mm * 50 / 40

-- four threads, every kind of failing point among good ones
do
  local res = camdyn.sweep{model = function(p)
      if p.i % 7 == 3 then error("no model for this point") end
      return tr
    end, points = (function() local pts = {} for i = 1, 48 do pts[i] = {i = i, speed = speeds[(i - 1) % 24 + 1]} end return pts end)(),
    run = function(p)
      if p.i % 11 == 4 then return {speed = -1} end                      -- refused options
      if p.i % 13 == 6 then return {speed = p.speed, max_samples = 2} end -- a kernel failure
      return {speed = p.speed, revolutions = 0.5}
    end, measure = {"max:valve.z", peak = function(h) return h:max("valve.z") end}, threads = 4, batch = 8}
  T.eq(#res, 48, "every point has a row")
  local good, bad = 0, 0
  for _, r in ipairs(res) do
    if r.error then bad = bad + 1 else
      good = good + 1
      T.near(r["max:valve.z"], zmax, 1e-9, "a threaded run's measure")
      T.near(r.peak, zmax, 1e-9, "and its Lua measure")
    end
  end
  T.ok(bad > 0 and good > 0, "some points failed, the others ran: " .. good .. " good, " .. bad .. " failed")
end

-- one kind of model a study: the mix above failed per point, a compliant
-- study on threads of its own
do
  local ct = tr:compliant{}
  local res = camdyn.sweep{model = ct, vary = {speed = {100, 200, 300, 400}}, run = function(p)
    return {speed = p.speed, revolutions = 0.25} end, measure = {"max:valve.z", "float"}, threads = 3, batch = 2}
  T.eq(#res, 4, "a compliant study on three threads")
  for _, r in ipairs(res) do T.ok(not r.error and r["max:valve.z"] > 0, "row " .. r.index .. ": " .. tostring(r.error)) end
end

-- stopped in the middle: the interrupt raised while the workers run the
-- first batch (the next batch is built meanwhile, on this thread)
do
  local built = 0
  local res = camdyn.sweep{model = function(p)
      built = built + 1
      if built == 9 then internal.interrupt() end
      return tr
    end, vary = {speed = speeds}, run = function(p) return {speed = p.speed, revolutions = 2} end,
    measure = {"max:valve.z"}, threads = 3, batch = 8}
  T.ok(res.partial, "an interrupted study is partial")
  T.ok(#res < 24, "and stopped early: " .. #res .. " rows")
  for i, r in ipairs(res) do T.eq(r.index, i, "its rows are the study's first") end
  local again = camdyn.sweep{model = tr, vary = {speed = {100, 200}}, run = {speed = 100}, measure = {"max:valve.z"}, threads = 2}
  T.ok(not again.partial and #again == 2, "the next study runs whole")
end

-- a real SIGINT (Ctrl-C) in the middle, in the camdyn program (its handler
-- raises the kernel's flag; a stock lua5.4's would end the script)
if rawget(_G, "camdyn") then
  local res = camdyn.sweep{model = function(p)
      if p.speed == speeds[9] then io.popen("kill -INT $PPID"):close() end   -- (system() would block it)
      return tr
    end, vary = {speed = speeds}, run = function(p) return {speed = p.speed, revolutions = 3} end,
    measure = {"max:valve.z"}, threads = 2, batch = 8}
  T.ok(res.partial and #res < 24, "a Ctrl-C stops the study: " .. #res .. " rows, partial " .. tostring(res.partial))
end

T.done()
