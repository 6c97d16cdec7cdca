-- oom.lua: allocation-failure injection over camdyn's main paths, run by
-- test_oom (tests/c/test_oom.c): each scenario for k = 1, 2, ... -- its k-th
-- Lua allocation failing (and every one after it), then its k-th kernel
-- allocation (cd_alloc.h) -- until it succeeds. Every failure must be a clean
-- "out of memory" / "not enough memory" error and camdyn must work after it;
-- ASan and LSan (make asan) see any crash or leak.
--   test_oom tests/fuzz/oom.lua [--full]   (every k; without --full about 60 a scenario)
local full = arg[1] == "--full"
local camdyn = require("camdyn")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local mm = camdyn.units.mm

local function train(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.1, valve_mass = 0.1,
    rocker = {l1 = 40 * mm, l2 = 50 * mm, inertia = 4e-5}, spring = {stiffness = 2e4, preload = 5 * mm}}
end
local CAM = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm}
local TR = train(CAM)
local CT = TR:compliant{}
local H = TR:run{speed = 300, revolutions = 1}
local JUMP = TR:jump_speed()   -- above it the contact is lost: events to record

local scenarios = {
  {"build a cam and a train", function()
    local c = camdyn.cam.segments{base_radius = 20 * mm, follower = {kind = "roller", radius = 5 * mm},
      {"rise", math.pi, lift = 8 * mm}, {"return", math.pi}}
    return train(c)
  end, "Train"},
  {"a table cam", function()
    return camdyn.cam.fn{base_radius = 20 * mm, samples = 64, lift = function(phi) return 4 * mm * (1 - math.cos(phi)) end}
  end, "Cam"},
  {"an eccentric cam", function() return camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm, follower = "knife"} end, "Cam"},
  {"a rigid run", function() return TR:run{speed = 300, revolutions = 1} end, "History"},
  {"a run losing contact", function() return TR:run{speed = 1.5 * JUMP, revolutions = 2} end, "History"},
  {"a slice", function() return H:slice(0.002, 0.01) end, "History"},
  {"a dynamic run", function() return TR:run{torque = 0.2, t_end = 0.01, omega0 = 100} end, "History"},
  {"a compliant run", function() return CT:run{speed = 300, revolutions = 0.25} end, "History"},
  {"a floating compliant run", function() return CT:run{speed = 1.5 * JUMP, revolutions = 1} end, "History"},
  {"a dynamic compliant run", function() return CT:run{torque = 0.5, t_end = 0.005, omega0 = 300} end, "History"},
  {"a sweep", function()
    return camdyn.sweep{model = function(p) return TR:with{spring = {stiffness = p.k}} end,
      vary = {k = {2e4, 3e4}, speed = {100, 300}}, run = function(p) return {speed = p.speed, revolutions = 0.5} end,
      measure = {"max:valve.z", "min:contact.force", peak = function(h) return h:max("valve.v") end}, threads = 2, batch = 2}
  end, "SweepResult"},
  {"a plot", function() return H:plot{"valve.z", "contact.force", text = true, width = 60, x = "phi"} end, "string"},
  {"a summary", function() return tostring(H) .. tostring(TR) .. tostring(CT) end, "string"},
}

local function kind(v)
  if type(v) ~= "userdata" and type(v) ~= "table" then return type(v) end
  for tn, view in pairs(internal.types) do if getmetatable(v) == view then return tn end end
  return type(v)
end

local failures, injected, runs = 0, 0, 0
local function fail(fmt, ...)
  failures = failures + 1
  io.stderr:write("FAIL ", string.format(fmt, ...), "\n")
end

-- camdyn still works: a train built and run, its result right
local function usable(what)
  local ok, h = pcall(function() return train(CAM):run{speed = 300, revolutions = 0.5} end)
  if not ok or kind(h) ~= "History" or not (math.abs(h:max("valve.z") - 8 * mm * 50 / 40) < 1e-9) then
    fail("%s: camdyn unusable afterwards: %s", what, tostring(h))
  end
end

for _, which in ipairs{"kernel", "lua"} do
  for _, sc in ipairs(scenarios) do
    local name, f, want = sc[1], sc[2], sc[3]
    collectgarbage()
    local ok, r, n = oom.run(which, math.maxinteger, false, f)
    if not ok then fail("%s (%s): fails without injection: %s", name, which, tostring(r)) end
    -- every k up to n when full, else about 60 spread over them (always the first 20)
    local stride = full and 1 or math.max(1, n // 40)
    local k, tried = 1, 0
    while true do
      collectgarbage()
      local okk, res, _, failed = oom.run(which, k, which == "lua", f)
      runs = runs + 1
      injected = injected + failed
      tried = tried + 1
      if okk and failed == 0 then break end   -- the k-th allocation never came: done
      if okk then
        if kind(res) ~= want then fail("%s (%s, k = %d): returned a %s", name, which, k, kind(res)) end
      else
        local msg = tostring(res)
        if not (msg:find("out of memory", 1, true) or msg:find("not enough memory", 1, true)) then
          fail("%s (%s, k = %d): not an out-of-memory error: %s", name, which, k, msg)
        end
      end
      if tried % 10 == 1 then usable(name .. " (" .. which .. ", k = " .. k .. ")") end
      if k > n + 5 then fail("%s (%s): still failing at k = %d (%d allocations uninjected)", name, which, k, n) break end
      k = k + (k < 20 and 1 or stride)
    end
    usable(name .. " (" .. which .. ")")
    print(string.format("%-24s %-6s %6d allocations, %4d runs", name, which, n, tried))
  end
end
print(string.format("oom: %d runs, %d allocations failed, %d failures", runs, injected, failures))
os.exit(failures == 0 and 0 or 1)
