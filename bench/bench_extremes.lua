-- bench_extremes.lua: the true extremes of an exact history (a kinematic run
-- of the paper's train, 2 revolutions at 3000 rpm) against the run itself
-- (issue 21, goal 4: at most a quarter of it). CPU time per call, averaged
-- over N calls.   camdyn bench/bench_extremes.lua
dofile("examples/paper_valve.lua")
local rpm = camdyn.units.rpm
local N = 2000
local t0 = os.clock()
local h
for i = 1, N do h = train:run{speed = 3000*rpm, revolutions = 2} end
local trun = (os.clock() - t0) / N
t0 = os.clock()
for i = 1, N do h:max("valve.z") end
local tmax = (os.clock() - t0) / N
t0 = os.clock()
for i = 1, N do h:min("contact.force") end
local tmin = (os.clock() - t0) / N
t0 = os.clock()
for i = 1, N do h:measure("min:contact.force") end
local tmeas = (os.clock() - t0) / N
print(string.format("run %.1f us, max valve.z %.1f us, min contact.force %.1f us, measure %.1f us", trun*1e6, tmax*1e6, tmin*1e6, tmeas*1e6))
print(string.format("extreme / run = %.2f (goal <= 0.25)", math.max(tmax, tmin) / trun))
