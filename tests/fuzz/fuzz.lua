-- fuzz.lua: a seeded fuzzer of camdyn's Lua API (issue 13).
--
-- It calls every public function and method (camdyn.*, cam:*, law:*,
-- train:*, ct:*, h:*, series:*, res:*, camdyn.sweep, camdyn.plot, ...) with
-- random and hostile arguments -- wrong types, NaN, +-inf, huge and tiny
-- numbers, huge integers, empty and holed tables, option tables whose
-- __index/__len/__tostring/__pairs error or run the collector, strings with
-- NULs, callbacks that error, yield, return junk or re-enter camdyn, objects
-- of another type as self, closed objects (<close>, __gc by hand, finalizers
-- that close objects while a binding allocates, resurrection), calls inside
-- coroutines -- and checks that each failure is a clean Lua error (a string
-- naming a camdyn function, never a lua/*.lua frame or "(null)") and each
-- success a sane value. A crash is caught by the sanitizers or the shell.
--
-- Every step is a line of Lua, written (and flushed) to the log before it
-- runs, so the log of a crashing run ends at the step that crashed, and
--   camdyn tests/fuzz/fuzz.lua --replay LOG [--calls N] [--then triage.lua]
-- runs the same steps again (and then triage.lua, with the pool P in scope). The same seed gives the same steps.
--
--   camdyn tests/fuzz/fuzz.lua [--seed N] [--seconds S] [--calls N] [--log FILE] [--slow S]
--   (--calls N alone: exactly N steps, however long they take -- what the
--   suite runs, deterministic for a seed; --seconds S: a campaign's time box)
--   (--slow S: a call over S seconds is a finding; off unless given, for campaigns on a quiet machine)
--   lua5.4 tests/fuzz/fuzz.lua ...   (with the camdyn module on package.cpath)
-- Exit status: 0 no finding, 1 findings (each printed with the seed, the step
-- and the call), 2 bad usage.
local camdyn = camdyn or require("camdyn")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)

---------------------------------------------------------------- options
local opt = {seed = nil, seconds = nil, calls = nil, log = nil, replay = nil, slow = math.huge, quiet = false}
do
  local a = arg or {}
  local i = 1
  while a[i] do
    local k = a[i]
    local v = a[i + 1]
    if k == "--seed" then opt.seed = math.tointeger(tonumber(v)); i = i + 2
    elseif k == "--seconds" then opt.seconds = tonumber(v); i = i + 2
    elseif k == "--calls" then opt.calls = tonumber(v); i = i + 2
    elseif k == "--log" then opt.log = v; i = i + 2
    elseif k == "--replay" then opt.replay = v; i = i + 2
    elseif k == "--slow" then opt.slow = tonumber(v); i = i + 2
    elseif k == "--quiet" then opt.quiet = true; i = i + 1
    elseif k == "--then" then opt.after = v; i = i + 2
    else io.stderr:write("fuzz.lua: unknown argument '", tostring(k), "'\n"); os.exit(2) end
  end
  opt.seed = opt.seed or (os.time() % 1000000)
  -- --calls alone is a fixed amount of work, the same on any machine (the
  -- suite's runs); --seconds bounds a campaign's; neither: 20 s
  if not opt.seconds then opt.seconds = opt.calls and math.huge or 20 end
  opt.calls = opt.calls or math.huge
end
local SEED = opt.seed

---------------------------------------------------------------- the random stream
-- xorshift64: the same steps for a seed whatever math.random does.
local rs = (SEED * 2654435761 + 88172645463325252) | 1
local function next_int()
  local x = rs
  x = x ~ (x << 13); x = x ~ (x >> 7); x = x ~ (x << 17)
  rs = x
  return x
end
local function rand(n) return (next_int() >> 1) % n + 1 end          -- 1..n
local function chance(p) return ((next_int() >> 11) * 2.0 ^ -53) < p end
local function pick(list) return list[rand(#list)] end
local function weighted(list)   -- {{w, x}, ...}
  local total = 0
  for _, e in ipairs(list) do total = total + e[1] end
  local r = ((next_int() >> 11) * 2.0 ^ -53) * total
  for _, e in ipairs(list) do
    r = r - e[1]
    if r < 0 then
      if type(e[2]) == "function" then return e[2]() end   -- a lazy generator
      return e[2]
    end
  end
  local x = list[#list][2]
  if type(x) == "function" then return x() end
  return x
end

---------------------------------------------------------------- the environment of the steps
-- Steps are Lua source run in this environment: P the pool of objects, M the
-- method tables, H the hostile helpers.
local NPOOL = 40
local P = {}
local types = internal.types
local M = {}
for _, tn in ipairs{"Law", "Cam", "Train", "Compliant", "History", "Series", "SweepResult"} do
  local v = types[tn]
  M[tn] = type(v.__index) == "table" and v.__index or v.methods
end
local tmpdir = os.getenv("CAMDYN_FUZZ_DIR") or "/tmp"
local H = {closed = setmetatable({}, {__mode = "k"}), depth = 0, tmp = tmpdir .. "/camdyn-fuzz-" .. SEED}
local env = setmetatable({P = P, M = M, H = H, camdyn = camdyn, R = {n = 0}}, {__index = _G})

-- The type name of a camdyn value, or nil.
local function cdtype(v)
  local t = type(v)
  if t ~= "userdata" and t ~= "table" then return nil end
  local mt = getmetatable(v)
  if mt == nil then return nil end
  for tn, view in pairs(types) do
    if mt == view then return tn end
  end
  return nil
end
H.cdtype = cdtype

-- Closing: <close>, or the finalizer by hand (the debug library is a user's too).
local HANDLES = {Cam = true, Train = true, Compliant = true, History = true}
function H.close(x)
  do local c <close> = x end
  if HANDLES[cdtype(x)] then H.closed[x] = true end   -- laws and Lua tables never close
end
function H.gc(x)
  local mt = debug.getmetatable(x)
  if mt and type(mt.__gc) == "function" then
    mt.__gc(x)
    if HANDLES[cdtype(x)] then H.closed[x] = true end
  end
end

-- Values whose metamethods fail or misbehave.
H.tag = setmetatable({}, {__tostring = function() return "FUZZ error object" end})
function H.err(kind)
  if kind == 1 then error("FUZZ callback error") end
  if kind == 2 then error(H.tag) end
  if kind == 3 then error() end
  error(setmetatable({}, {__tostring = function() error("FUZZ __tostring of an error") end}))
end
function H.errmeta(t)
  return setmetatable(t or {}, {__index = function() H.err(1) end, __len = function() H.err(2) end,
    __tostring = function() H.err(1) end, __pairs = function() H.err(1) end, __name = "FUZZ"})
end
function H.errlen(t) return setmetatable(t or {1, 2, 3}, {__len = function() H.err(1) end}) end
function H.bigl(t) return setmetatable(t or {}, {__len = function() return math.maxinteger end}) end
function H.holed() return {1, nil, 3, nil, nil, 6, [100] = 7} end
-- fields reached only through __index: lua_next (key checks) sees none of them
function H.proxy(t)
  return setmetatable({}, {__index = t, __pairs = function() return next, t, nil end})
end
-- each field read runs the collector (and may close an object)
function H.noisy(t, k)
  return setmetatable({}, {__index = function(_, key)
    collectgarbage()
    if k and P[k] ~= nil and key ~= nil then pcall(H.close, P[k]) end
    return t[key]
  end, __pairs = function() return next, t, nil end})
end
function H.yielding(t)
  return setmetatable({}, {__index = function(_, key) coroutine.yield(key) return t[key] end})
end

-- Side effects a callback can have: the first few times it is called (a
-- torque function is called thousands of times a run).
local budget = setmetatable({}, {__mode = "k"})
function H.side(kind, k)
  local f = debug.getinfo(2, "f").func
  budget[f] = (budget[f] or 0) + 1
  if budget[f] > 3 then return end
  if kind == 1 then collectgarbage()
  elseif kind == 2 then if P[k] ~= nil then pcall(H.close, P[k]) end
  elseif kind == 3 then internal.interrupt()
  elseif kind == 4 then P[k] = nil; collectgarbage(); collectgarbage()
  elseif kind == 5 then H.reenter(k)
  elseif kind == 6 then return coroutine.yield(k)
  elseif kind == 7 then collectgarbage("step", 10)
  end
end
-- A callback re-entering camdyn: a few quick calls on a pool object.
function H.reenter(k)
  if H.depth > 3 then return end
  H.depth = H.depth + 1
  local x = P[k]
  pcall(tostring, x)
  local t = cdtype(x)
  if t == "Cam" then pcall(x.eval, x, 1); pcall(x.check, x)
  elseif t == "Train" then pcall(x.run, x, {speed = 100, revolutions = 0.2}); pcall(x.jump_speed, x)
  elseif t == "History" then pcall(x.max, x, "t"); pcall(x.slice, x, 0, 1e-3)
  elseif t == "Compliant" then pcall(x.modes, x)
  else pcall(camdyn.cam.eccentric, {radius = 0.02, eccentricity = 0.004}) end
  H.depth = H.depth - 1
end
-- Objects whose finalizers close (or use) pool objects: they run later, at
-- whatever allocation a binding makes when the collector gets to them.
function H.bomb(n, k, how)
  for _ = 1, n do
    setmetatable({}, {__gc = function()
      local x = P[k]
      if x == nil then return end
      if how == 1 then pcall(H.close, x)
      elseif how == 2 then pcall(H.gc, x)
      else pcall(H.reenter, k) end
    end})
  end
end
-- An object finalized then brought back (issue 13's first reproducer).
function H.resurrect(k, into)
  local x = P[k]
  if x == nil then return end
  setmetatable({x}, {__gc = function(o)
    P[into] = o[1]
    pcall(H.reenter, into)
  end})
end
function H.path(kind)
  if kind == 1 then return H.tmp .. ".out" end
  if kind == 2 then return H.tmp .. "-missing/dir/x.csv" end
  if kind == 3 then return "/" end
  if kind == 4 then return H.tmp .. ".svg" end
  if kind == 5 then return H.tmp .. "-nul\0b" end   -- in the scratch directory: a writer may cut it at the NUL
  if kind == 6 then return ("x"):rep(5000) end
  if kind >= 8 and H.special_paths[kind - 7] then return H.special_dir .. "/" .. H.special_paths[kind - 7] end
  return H.tmp .. ".csv"
end
-- Special files in a scratch folder, for the writers (issue 20.2): a link to
-- a regular file, a link to nothing, a FIFO nobody reads, a directory, a link
-- to a directory, a FIFO and a link named like figures. Whatever a writer
-- does to them (write through, in place, or refuse), each stays what it was:
-- checked after every call that was given one (H.check_special).
H.special_dir = H.tmp .. "-special"
H.special = {
  {"target.csv", "regular file", "echo old > target.csv"}, {"target.svg", "regular file", "echo old > target.svg"},
  {"link.csv", "symbolic link", "ln -s target.csv link.csv"}, {"dangling.csv", "symbolic link", "ln -s missing.csv dangling.csv"},
  {"fifo.csv", "fifo", "mkfifo fifo.csv"}, {"dir.csv", "directory", "mkdir dir.csv"},
  {"linkdir.csv", "symbolic link", "ln -s dir.csv linkdir.csv"}, {"fifo.svg", "fifo", "mkfifo fifo.svg"},
  {"link.svg", "symbolic link", "ln -s target.svg link.svg"},
}
local function sh_quote(x) return "'" .. tostring(x):gsub("'", "'\\''") .. "'" end
function H.make_special()
  local cmds = {"rm -rf " .. sh_quote(H.special_dir), "mkdir -p " .. sh_quote(H.special_dir), "cd " .. sh_quote(H.special_dir)}
  for _, f in ipairs(H.special) do cmds[#cmds + 1] = f[3] end
  os.execute(table.concat(cmds, " && "))
end
-- What is no longer what it was, or nil.
function H.check_special()
  local p = io.popen("cd " .. sh_quote(H.special_dir) .. " && stat -c '%n|%F' * 2>&1")
  local out = p:read("a")
  p:close()
  local kind = {}
  for name, k in out:gmatch("([^|\n]+)|([^\n]+)") do kind[name] = k:gsub("regular empty file", "regular file") end
  for _, f in ipairs(H.special) do
    if kind[f[1]] ~= f[2] then
      H.make_special()
      return string.format("%s was a %s, is now %s", f[1], f[2], tostring(kind[f[1]] or "gone"))
    end
  end
  -- a link's target is written through: it must stay readable (whole or old)
  return nil
end
H.special_paths = {"link.csv", "dangling.csv", "fifo.csv", "dir.csv", "linkdir.csv", "fifo.svg", "link.svg"}

function H.lift(kind)
  local f = ({
    function(phi) return 0.004 * (1 - math.cos(phi)) end,
    function(phi) return 0.004 * math.sin(phi / 2) ^ 2 end,
    function(phi) return 0 end,
  })[kind] or function(phi) return 0.001 * phi end
  return f
end

---------------------------------------------------------------- value generators (source text)
-- Every generator returns Lua source; the pool's objects are P[k].
local HOSTILE_NUM = {"0/0", "1/0", "-1/0", "0", "-0.0", "1e308", "-1e308", "5e-324", "1e-300", "math.maxinteger",
  "math.mininteger", "2^53+1", "-1", "1e18", "3e19", "2^31", "-2^31", "0.5", "1e-9", "1e9", "7"}
local typical = {
  len = {"0.02", "0.004", "0.03", "0.001", "0.05", "0.01", "0.015"},
  small = {"0.001", "0.004", "0.008", "0.0005"},
  speed = {"100", "300", "10", "628.3", "50", "1000"},
  angle = {"0", "1", "3.14159", "6.2831853", "-1", "100", "0.5"},
  mass = {"0.1", "0.05", "0", "0.2"},
  inertia = {"1e-3", "1e-5", "0", "4e-5"},
  stiff = {"2e4", "3e4", "1e5", "1e8", "5e7"},
  time = {"0.01", "0.005", "0.02", "1e-3"},
  u = {"0", "0.5", "1", "0.25", "0.999"},
  count = {"16", "64", "360", "4", "3", "100", "20"},
  ratio = {"0.05", "0.3", "1", "0.5"},
  rev = {"0.5", "1", "2", "0.25"},
}
local function hostile_value()
  return weighted{
    {3, "nil"}, {1, "true"}, {1, "false"}, {2, "'abc\\0def'"}, {1, "'12'"}, {1, "''"}, {1, "('x'):rep(300)"},
    {2, "{}"}, {1, "H.holed()"}, {2, "H.errmeta()"}, {1, "H.errlen()"}, {1, "H.bigl()"}, {1, "function() end"},
    {1, "function() H.err(1) end"}, {1, "coroutine.create(function() end)"}, {4, "P[" .. rand(NPOOL) .. "]"},
    {1, "io.stdout"}, {1, "print"}, {2, pick(HOSTILE_NUM)}, {1, "'" .. pick({"valve.z", "t", "x", "rpm"}) .. "'"},
  }
end
-- p: the chance of something hostile instead of a typical value
local P_HOSTILE = 0.08
local function num(kind, p)
  p = p or P_HOSTILE
  if chance(p) then return chance(0.6) and pick(HOSTILE_NUM) or hostile_value() end
  return pick(typical[kind] or typical.len)
end
local function str(list, p)
  if chance(p or P_HOSTILE) then return hostile_value() end
  return string.format("%q", pick(list))
end
local function obj(tn)   -- a pool slot holding an object of type tn, if any
  local slots = {}
  for k = 1, NPOOL do if cdtype(P[k]) == tn then slots[#slots + 1] = k end end
  if #slots == 0 then return nil end
  return pick(slots)
end
local function objref(tn, p)
  if chance(p or P_HOSTILE) then return hostile_value() end
  local k = obj(tn)
  return k and ("P[" .. k .. "]") or hostile_value()
end

-- A table from {{key, gen, required}, ...}: fields dropped, unknown keys
-- added, and the whole wrapped (proxy, noisy, erroring metatable) now and then.
local function tbl(fields, p)
  p = p or P_HOSTILE
  local parts = {}
  for _, f in ipairs(fields) do
    local key, gen, req = f[1], f[2], f[3]
    if req == "pin" or not chance(req and p / 2 or 0.35) then
      local v = type(gen) == "function" and gen() or gen
      if type(key) == "number" then parts[#parts + 1] = v
      else parts[#parts + 1] = key .. " = " .. v end
    end
  end
  if chance(p / 2) then parts[#parts + 1] = pick{"bogus = 1", "[1.5] = 2", "[true] = 3", "[{}] = 4", "['a\\0b'] = 5"} end
  local src = "{" .. table.concat(parts, ", ") .. "}"
  if chance(p) then
    local w = rand(5)
    if w == 1 then src = "H.proxy(" .. src .. ")"
    elseif w == 2 then src = "H.noisy(" .. src .. ", " .. rand(NPOOL) .. ")"
    elseif w == 3 then src = "H.errmeta(" .. src .. ")"
    elseif w == 4 then src = "H.yielding(" .. src .. ")"
    else src = "H.errlen(" .. src .. ")" end
  end
  return src
end

-- A callback returning `ret` (source), sometimes with a side effect or a failure.
local function cb(params, ret, p)
  p = p or P_HOSTILE
  local body = ""
  if chance(p) then body = "H.side(" .. rand(7) .. ", " .. rand(NPOOL) .. "); " end
  if chance(p) then
    ret = weighted{{3, "H.err(" .. rand(4) .. ")"}, {2, hostile_value()}, {1, "coroutine.yield(1)"},
      {1, "0/0"}, {1, "1e308"}, {1, "nil, 2"}}
  end
  return "function(" .. params .. ") " .. body .. "return " .. ret .. " end"
end

---------------------------------------------------------------- argument recipes
local function follower()
  return weighted{
    {6, "nil"}, {2, str({"flat", "knife"})}, {1, str({"roller", "oscillating", "bogus"})},
    {2, function() return tbl{{"kind", function() return str({"roller", "knife", "flat"}) end, true},
      {"radius", function() return num("small") end}, {"offset", function() return num("small") end},
      {"width", function() return num("small") end}, {"E", "210e9"}, {"nu", "0.3"}} end},
    {1, function() return tbl{{"kind", "'oscillating'", true}, {"pivot", function() return "{" .. num("len") .. ", " .. num("len") .. "}" end, true},
      {"arm", function() return num("len") end, true}, {"radius", function() return num("small") end}} end},
  }
end
local function gen(x) if type(x) == "function" then return x() end return x end
local function law_arg()
  return weighted{{4, str({"cycloidal", "harmonic", "poly345", "modtrap", "modsine", "poly4567"})},
    {2, function() return objref("Law") end}, {1, hostile_value}}
end
local function cam_ctor()
  return weighted{
    {5, function() return "camdyn.cam.eccentric(" .. tbl{{"radius", function() return num("len") end, true},
      {"eccentricity", function() return num("small") end, true}, {"follower", follower}} .. ")" end},
    {4, function()
      local n = rand(3)
      local segs = {}
      if n == 1 then segs = {"{'rise', math.pi, lift = " .. num("small") .. ", law = " .. gen(law_arg()) .. "}",
        "{'return', math.pi, law = " .. gen(law_arg()) .. "}"}
      elseif n == 2 then segs = {"{'rise', 2, lift = " .. num("small") .. "}", "{'dwell', " .. num("angle") .. "}",
        "{'return', 2}", "{'dwell', 2*math.pi - 4 - " .. num("angle") .. "}"}
      else segs = {"{'rise', 2*math.pi/3, lift = 0.008, law = " .. gen(law_arg()) .. "}", "{'dwell', 2*math.pi/3}",
        "{'return', 2*math.pi/3, lift = " .. num("small") .. "}"} end
      if chance(P_HOSTILE) then segs[rand(#segs)] = hostile_value() end
      local fields = {{"base_radius", function() return num("len") end, true}, {"follower", follower}}
      for i, s in ipairs(segs) do fields[#fields + 1] = {i, s, "pin"} end
      return "camdyn.cam.segments(" .. tbl(fields) .. ")" end},
    {2, function()
      local n = pick{4, 8, 12, 3}
      local a, y = {}, {}
      for i = 1, n do a[i] = string.format("%.6g", 2 * math.pi * (i - 1) / n); y[i] = string.format("%.6g", 0.004 * (1 - math.cos(2 * math.pi * (i - 1) / n))) end
      if chance(P_HOSTILE) then a[rand(n)] = pick(HOSTILE_NUM) end
      if chance(P_HOSTILE) then y[rand(n)] = pick(HOSTILE_NUM) end
      return "camdyn.cam.table(" .. tbl{{"base_radius", function() return num("len") end, true},
        {"angle", "{" .. table.concat(a, ", ") .. "}", true}, {"lift", "{" .. table.concat(y, ", ") .. "}", true},
        {"follower", follower}} .. ")" end},
    {2, function() return "camdyn.cam.fn(" .. tbl{{"base_radius", function() return num("len") end, true},
      {"lift", function() return chance(0.85) and ("H.lift(" .. rand(4) .. ")") or cb("phi", "0.004*(1-math.cos(phi))") end, true},
      {"samples", function() return num("count", 0.05) end}, {"follower", follower}} .. ")" end},
  }
end
local function train_fields()
  return {{"cam", function() return objref("Cam") end, true},
    {"cam_inertia", function() return num("inertia") end}, {"tappet_mass", function() return num("mass") end},
    {"rocker", function() return tbl{{"l1", function() return num("len") end, true}, {"l2", function() return num("len") end, true},
      {"inertia", function() return num("inertia") end}, {"small_angle", function() return pick{"true", "false", "1"} end}} end, true},
    {"valve_mass", function() return num("mass") end},
    {"spring", function() return tbl{{"stiffness", function() return num("stiff") end, true}, {"preload", function() return num("small") end}} end, true},
    {"gas_force", function() return weighted{{3, function() return num("mass") end}, {1, function() return cb("phi", "10*math.sin(phi)") end}} end},
    {"gravity", function() return num("mass") end}}
end
local function run_opts(dynamic, integrates)
  local f = {{"max_samples", function() return num("count", 0.05) == "4" and "4" or "2e5" end}}
  if dynamic == nil then dynamic = chance(0.4) end
  -- bounded work, mostly: a stiff compliant model may otherwise take its 2e7 steps (40 s)
  if dynamic or integrates or chance(0.05) then
    f[#f + 1] = {"max_steps", function() return chance(0.05) and pick{"1", "100", "1e12", "0", "2e7"} or "1e6" end, true}
  end
  if dynamic then
    f[#f + 1] = {"torque", function() return weighted{{4, function() return num("ratio") end},
      {2, function() return tbl{{"stall", function() return num("ratio") end, true}, {"no_load_speed", function() return num("speed") end, true}} end},
      {2, function() return cb("t, phi, omega", "0.1") end}} end, true}
    f[#f + 1] = {"t_end", function() return num("time") end, true}
    f[#f + 1] = {"omega0", function() return num("speed") end}
    f[#f + 1] = {"method", function() return str({"rk8pd", "rkf45", "rkck", "rk4", "msadams", "msbdf"}) end}
    f[#f + 1] = {"rtol", function() return pick{"1e-6", "1e-9", "1e-3"} end}
  else
    f[#f + 1] = {"speed", function() return num("speed") end, true}
    f[#f + 1] = {"revolutions", function() return num("rev") end}
  end
  if chance(0.3) then f[#f + 1] = {"step_angle", function() return pick{"0.01", "0.05", "0.1"} end} end
  if chance(0.1) then f[#f + 1] = {"phi0", function() return num("angle") end} end
  if chance(0.05) then f[#f + 1] = {"step", function() return num("time") end} end
  return tbl(f)
end
local CHANNELS = {"t", "phi", "omega", "valve.z", "valve.v", "spring.force", "contact.force", "cam.torque",
  "energy.total", "tappet.y", "cam.gap", "seat.force", "lash.gap", "contact.stress", "s", "v", "a", "j"}
local function channel() return str(CHANNELS) end
local MEASURES = {"max:valve.z", "min:contact.force", "contact_lost", "contact_lost.phi", "rms:valve.v",
  "final:omega", "absmax:cam.torque", "range:spring.force", "mean:t", "float", "bounces", "seating_velocity",
  "max:bogus", "nonsense", "min:", "max:cam.gap", "separation.t"}
local function plot_opts()
  return tbl{{"text", "true", "pin"}, {"width", function() return pick{"40", "60", "4", "3", "1e9", "4000"} end},
    {"height", function() return pick{"10", "4", "2000", "0"} end}, {"ascii", "true"}, {"unit", function() return str({"mm", "rpm", "deg", "kN", "bogus"}) end},
    {"x", function() return str({"phi", "t", "omega"}) end}, {"title", function() return str({"T", "x\\0y"}) end},
    {1, channel}, {2, channel}}
end
local function anim_opts(extra)
  local f = {{"fps", "60", "pin"}, {"frames", "1", "pin"}, {"width", "20"}, {"height", "8"}}
  for _, e in ipairs(extra or {}) do f[#f + 1] = e end
  return tbl(f)
end
local function svaj_opts() return tbl{{"speed", function() return num("speed") end, true}, {"samples", function() return num("count") end}} end
local function ct_opts()
  local law = function(lash) return function() local f = {{"stiffness", function() return num("stiff") end},
    {"exponent", function() return pick{"1", "1.5", "1.111", "0", "-1"} end},
    {pick{"damping", "damping_ratio", "restitution"}, function() return num("ratio") end}}
    if lash then f[#f + 1] = {"lash", function() return pick{"0", "1e-4", "-1e-4", "0.1"} end} end
    return tbl(f) end end
  return tbl{{"contact", law()}, {"link", law(true)}, {"seat", law()},
    {"spring", function() return tbl{{"mass", function() return num("mass") end}, {"elements", function() return pick{"0", "2", "4", "101", "1.5"} end},
      {"damping_ratio", function() return num("ratio") end}, {"coil_bind", function() return pick{"0.01", "-1", "1e-3"} end}} end}}
end
-- The hostile campaign's compliant trains (issue 20): every option at the
-- ends of its range -- contacts from 1e3 to 1e12 N/m, restitutions from 1e-9
-- to 1, heavy damping, lash up to 2 mm, springs of up to 100 elements, a
-- travel to solid the valve reaches -- built and run in one call so that the
-- history's checks (finite channels, extremes, events, energy) see them.
local function ct_extreme()
  local function law(lash)
    return function()
      local f = {{"stiffness", function() return pick{"1e3", "1e5", "1e7", "1e8", "1e10", "1e12"} end},
        {"exponent", function() return pick{"1", "1.5", "10/9"} end},
        {pick{"damping", "damping_ratio", "restitution"}, function() return pick{"0", "1e-9", "1e-6", "0.01", "0.3", "0.999", "1", "2", "50"} end}}
      if lash then f[#f + 1] = {"lash", function() return pick{"0", "1e-6", "1e-4", "5e-4", "2e-3"} end} end
      return tbl(f, 0.02)
    end
  end
  return tbl({{"contact", law()}, {"link", law(true)}, {"seat", law()},
    {"spring", function() return tbl({{"mass", function() return pick{"0.001", "0.03", "0.2"} end},
      {"elements", function() return pick{"1", "2", "8", "30", "100"} end},
      {"damping_ratio", function() return pick{"0", "1e-4", "0.02", "0.5", "1"} end},
      {"travel_to_solid", function() return pick{"0.002", "0.005", "0.008", "0.02"} end}}, 0.02) end}}, 0.02)
end
local function sweep_def()
  local model = weighted{{2, function() return objref("Train") end}, {1, function() return objref("Compliant") end},
    {2, function() local k = obj("Train")
      return cb("p", k and ("P[" .. k .. "] and M.Train.with(P[" .. k .. "], {spring = {stiffness = p.k or 2e4}})") or "nil") end}}
  local vary = weighted{
    {3, function() return "{k = {1e4, 2e4, 3e4}, speed = {50, 100}}" end},
    {1, function() return "{{'speed', {100, 200}}}" end},
    {1, function() return "{speed = {}}" end},
    {1, function() return "{speed = H.holed()}" end},
    {1, hostile_value}}
  local run = weighted{{3, function() return run_opts(false) end},
    {1, function() return cb("p", "{speed = p.speed or 100, revolutions = 0.5, max_samples = 1e5}") end},
    {1, function() return "{torque = function() return 0.1 end, t_end = 0.01, omega0 = 50}" end}}
  local measure = weighted{{3, function() return "{" .. str(MEASURES) .. ", " .. str(MEASURES) .. "}" end},
    {1, function() return "{peak = " .. cb("h", "h:max('valve.z')") .. "}" end},
    {1, hostile_value}}
  local f = {{"model", model, true}, {"run", run, true}, {"measure", measure, true},
    {"threads", function() return pick{"1", "2", "3", "0", "1.5"} end}, {"batch", function() return pick{"1", "2", "4", "256"} end}}
  f[#f + 1] = chance(0.8) and {"vary", vary, true} or {"points", "{{speed = 100}, {speed = 200, k = 3e4}}", true}
  if chance(0.1) then f[#f + 1] = {"shard", function() return str({"1/2", "2/2", "3/2", "0/0", "x"}) end} end
  if chance(0.1) then f[#f + 1] = {"units", function() return "{speed = " .. str({"rpm", "mm", "bogus"}) .. "}" end} end
  return tbl(f)
end
local function series_def()
  return tbl{{"columns", function() return "{t = {0, 1, 2}, x = {" .. num("len") .. ", 2, 3}}" end, true},
    {"order", function() return pick{"{'t', 'x'}", "{'t'}", "{'x', 'nope'}", "{}"} end, true},
    {"units", "{t = 's', x = 'm'}"}, {"title", "'s'"},
    {"eval", function() return cb("t", "{t = t, x = 2}") end}}
end

---------------------------------------------------------------- targets
-- Each target: name (as the errors name it), self type (methods) or nil,
-- the callee's source, an argument recipe, and a check of its results.
local function isnum(v) return type(v) == "number" end
local function finite(v) return type(v) == "number" and v == v and v > -math.huge and v < math.huge end
local checks = {}
function checks.obj(tn) return function(r) if cdtype(r[1]) ~= tn then return "returned " .. type(r[1]) .. ", not a " .. tn end end end
function checks.nums(n, fin) return function(r)
  for i = 1, n do
    if not isnum(r[i]) then return "result " .. i .. " is a " .. type(r[i]) .. ", not a number" end
    if fin and not finite(r[i]) then return "result " .. i .. " is " .. tostring(r[i]) .. " from finite input" end
  end
end end
function checks.type(t) return function(r) if type(r[1]) ~= t then return "returned " .. type(r[1]) .. ", not a " .. t end end end
checks.list = function(r) if type(r[1]) ~= "table" then return "returned " .. type(r[1]) .. ", not a table" end
  for i, v in ipairs(r[1]) do if v == nil then return "hole at " .. i end end end
checks.none = function() end
checks.strornil = function(r) if r[1] ~= nil and type(r[1]) ~= "string" then return "returned " .. type(r[1]) end end

local targets = {}
local function T(name, self, callee, args, check, w)
  targets[#targets + 1] = {name = name, self = self, callee = callee, args = args, check = check or checks.none, w = w or 1}
end
local function args(...)
  local g = {...}
  return function() local out = {} for i, x in ipairs(g) do out[i] = gen(x) end return out end
end
local NUM = function(k) return function() return num(k) end end

-- camdyn.*
T("camdyn.law", nil, "camdyn.law", function()
  if chance(0.4) then return {"'poly'", "{" .. num("u") .. ", " .. num("u") .. "}", "{1, " .. num("u") .. ", " .. num("u") .. "}"} end
  return {str({"cycloidal", "harmonic", "poly345", "modtrap", "modsine", "poly4567", "bogus"})} end, checks.obj("Law"), 2)
T("camdyn.laws", nil, "camdyn.laws", args(), checks.list)
T("camdyn.cam", nil, "", function() return {} end, checks.obj("Cam"), 8)   -- callee is the whole constructor
T("camdyn.valvetrain", nil, "camdyn.valvetrain", function() return {tbl(train_fields())} end, checks.obj("Train"), 6)
T("camdyn.compliant", nil, "camdyn.compliant", function() return {objref("Train"), ct_opts()} end, checks.obj("Compliant"), 2)
T("camdyn.range", nil, "camdyn.range", args(NUM("len"), NUM("speed"), NUM("count")), checks.list)
T("camdyn.series", nil, "camdyn.series", function() return {series_def()} end, checks.obj("Series"))
T("camdyn.sweep", nil, "camdyn.sweep", function() return {sweep_def()} end, checks.obj("SweepResult"), 3)
T("camdyn.plot", nil, "camdyn.plot", function()
  return {tbl{{"a", function() return objref("History") end, true}, {"b", function() return weighted{{2, function() return objref("History") end}, {1, function() return objref("Train") end}} end},
    {1, channel, true}, {"text", "true", "pin"}, {"run", function() return run_opts(false) end}, {"x", "'phi'"}}}
end, checks.type("string"), 2)
T("camdyn.help", nil, "camdyn.help", function() return {weighted{{2, "'shard'"}, {1, "'jump_speed'"}, {1, "camdyn.valvetrain"},
  {2, function() return "P[" .. rand(NPOOL) .. "]" end}, {1, hostile_value}, {1, "'measure'"}}} end, nil, 0.5)
T("camdyn.units", nil, "function(k) return camdyn.units[k] end", function() return {str({"mm", "rpm", "g0"})} end)
if os.getenv("XDG_STATE_HOME") then
  T("camdyn.lesson", nil, "function(f, ...) return camdyn.lesson[f](...) end", function()
    return {str({"list", "hint", "skip", "back", "again", "stop"}), str({"01-basics", "nope", "/etc/passwd"})} end, nil, 0.3)
end

-- law:*
T("law:eval", "Law", "eval", args(NUM("u")), checks.nums(4, true))
T("law:peaks", "Law", "peaks", args(), checks.nums(3, true))
T("law:name", "Law", "name", args(), checks.type("string"))
T("law:coefficients", "Law", "coefficients", args())

-- cam:*
T("cam:eval", "Cam", "eval", args(NUM("angle")), checks.nums(4, true), 2)
T("cam:pressure_angle", "Cam", "pressure_angle", args(NUM("angle")), checks.nums(1, true))
T("cam:curvature_radius", "Cam", "curvature_radius", args(NUM("angle")), checks.nums(1))
T("cam:surface", "Cam", "surface", args(NUM("count")), checks.list)
T("cam:write_profile", "Cam", "write_profile", function() return {"H.path(" .. rand(14) .. ")", num("count")} end, checks.strornil, 0.5)
T("cam:check", "Cam", "check", args(), checks.type("table"))
T("cam:svaj", "Cam", "svaj", function() return {svaj_opts()} end, checks.obj("Series"))
T("cam:plot", "Cam", "plot", function() return {tbl{{"text", "true", "pin"}, {"phi", NUM("angle")}, {"width", function() return pick{"40", "4", "1e9", "0"} end},
  {"height", "10"}, {"ascii", "true"}}} end, checks.type("string"))
T("cam:info", "Cam", "info", args(), checks.type("table"))
T("cam:params", "Cam", "params", args())

-- train:*
T("train:run", "Train", "run", function() return {run_opts()} end, checks.obj("History"), 6)
T("train:jump_speed", "Train", "jump_speed", args(), checks.nums(2))
T("train:explain", "Train", "explain", function() return {tbl{{"text", "true", "pin"}, {"steps", "true"}, {"step", function() return pick{"1", "6", "7", "0"} end},
  {"format", function() return str({"latex", "text"}) end}, {"phi", NUM("angle")}, {"speed", NUM("speed")}}} end, checks.type("string"))
T("train:explain{file}", "Train", "explain", function() return {"{file = H.path(" .. (7 + rand(7)) .. ")}"} end, checks.strornil, 0.3)
T("train:draw", "Train", "draw", function() return {chance(0.3) and num("angle") or tbl{{"text", "true", "pin"}, {"phi", NUM("angle")}, {"width", "30"}, {"ascii", "true"}}} end)
T("train:animate", "Train", "animate", function() return {anim_opts{{"speed", "1000", "pin"}, {"revolutions", "0.01", "pin"}}} end, nil, 0.3)
T("train:compliant", "Train", "compliant", function() return {ct_opts()} end, checks.obj("Compliant"), 2)
T("train:with", "Train", "with", function() return {tbl{{"spring", function() return tbl{{"stiffness", NUM("stiff")}} end}, {"valve_mass", NUM("mass")},
  {"cam", function() return objref("Cam") end}}} end, checks.obj("Train"), 2)
T("train:params", "Train", "params", args())
T("train:terms", "Train", "terms", args(), checks.type("table"))
T("train:state", "Train", "state", args(NUM("angle"), NUM("speed"), NUM("speed")), checks.type("table"))
T("train:gas_force", "Train", "gas_force", args(NUM("angle")), checks.nums(1))
T("train:cam", "Train", "cam", args(), checks.obj("Cam"))

-- ct:*
T("ct:run", "Compliant", "run", function() return {run_opts(nil, true)} end, checks.obj("History"), 2)
T("ct:run (extreme options)", nil, "function(tr, o, r) return M.Compliant.run(M.Train.compliant(tr, o), r) end",
  function() return {objref("Train", 0), ct_extreme(), run_opts(nil, true)} end, checks.obj("History"), 3)
T("ct:drop (extreme options)", nil, "function(tr, o, r) return M.Compliant.drop(M.Train.compliant(tr, o), r) end",
  function() return {objref("Train", 0), ct_extreme(), tbl{{"height", function() return pick{"1e-4", "1e-3", "0.005"} end, true},
    {"t_end", function() return pick{"0.005", "0.02"} end}, {"max_steps", "1e6", "pin"}}} end, checks.obj("History"), 1)
T("ct:drop", "Compliant", "drop", function() return {tbl{{"height", NUM("small"), true}, {"t_end", NUM("time")}, {"step", NUM("time")}}} end, checks.obj("History"))
T("ct:draw", "Compliant", "draw", function() return {tbl{{"text", "true", "pin"}, {"phi", NUM("angle")}, {"gaps", function() return pick{"1", "10", "0", "1e7"} end}}} end)
T("ct:float_speed", "Compliant", "float_speed", function() return {tbl{{"from", NUM("speed")}, {"to", function() return pick{"1000", "2000", "5"} end},
  {"scan", function() return pick{"2", "3", "1001"} end}, {"tolerance", function() return pick{"10", "100", "0"} end}, {"revolutions", "0.5", "pin"}}} end, nil, 0.1)
T("ct:modes", "Compliant", "modes", args(), checks.list)
T("ct:terms", "Compliant", "terms", args(), checks.type("table"))
T("ct:params", "Compliant", "params", args())
T("ct:train", "Compliant", "train", args(), checks.obj("Train"))

-- h:*
T("h:channels", "History", "channels", args(), checks.list)
T("h:unit", "History", "unit", args(channel), checks.type("string"))
T("h:get", "History", "get", args(channel), checks.list)
T("h:at", "History", "at", args(NUM("time")), checks.type("table"), 2)
T("h:at_angle", "History", "at_angle", args(NUM("angle")), checks.type("table"))
T("h:max", "History", "max", args(channel), checks.nums(2), 2)
T("h:min", "History", "min", args(channel), checks.nums(2))
T("h:range", "History", "range", args(channel), checks.nums(2))
T("h:ranges", "History", "ranges", args(), checks.type("table"))
T("h:slice", "History", "slice", args(NUM("time"), NUM("time")), checks.obj("History"), 2)
T("h:csv", "History", "csv", function() return {"H.path(" .. rand(14) .. ")", chance(0.5) and "nil" or ("{" .. channel() .. "}")} end, checks.strornil, 0.5)
T("h:plot", "History", "plot", function() return {plot_opts()} end, checks.type("string"), 2)
T("h:plot{file}", "History", "plot", function() return {"{'valve.z', file = H.path(" .. pick{13, 14, 9, 11, 12} .. ")}"} end, nil, 0.15)
T("h:draw", "History", "draw", function() return {tbl{{"text", "true", "pin"}, {"phi", NUM("angle")}, {"gaps", function() return pick{"1", "10", "0"} end}}} end)
T("h:animate", "History", "animate", function() return {anim_opts{{"duration", "0.01", "pin"}, {"from", NUM("angle")}, {"to", NUM("angle")}}} end, nil, 0.3)
T("h:train", "History", "train", args())
T("h:model", "History", "model", args())
T("h:events", "History", "events", args(), checks.list)
T("h:measure", "History", "measure", function() return {str(MEASURES)} end, checks.nums(1))
T("h:measures", "History", "measures", args(), checks.list)
T("h:info", "History", "info", args(), checks.type("table"))
T("h[i]", "History", "function(h, i) return h[i] end", args(function() return pick{"1", "2", "0", "-1", "1e9", "math.maxinteger", "'contact_lost'", "1.5", "'max'"} end))
T("#h", "History", "function(h) return #h end", args(), checks.nums(1, true))
T("ipairs(h)", "History", "function(h) local n = 0 for _ in ipairs(h) do n = n + 1 if n > 50 then break end end return n end", args())

-- series:*
T("series:channels", "Series", "channels", args(), checks.list)
T("series:unit", "Series", "unit", args(channel))
T("series:get", "Series", "get", args(channel), checks.list)
T("series:at", "Series", "at", args(NUM("time")))
T("series:max", "Series", "max", args(channel), checks.nums(2))
T("series:min", "Series", "min", args(channel), checks.nums(2))
T("series:range", "Series", "range", args(channel), checks.nums(2))
T("series:ranges", "Series", "ranges", args())
T("series:at_angle", "Series", "at_angle", args(NUM("angle")))
T("series:slice", "Series", "slice", args(NUM("time"), NUM("time")), checks.obj("Series"))
T("series:plot", "Series", "plot", function() return {plot_opts()} end, checks.type("string"))
T("series:csv", "Series", "csv", function() return {"H.path(" .. rand(14) .. ")"} end, nil, 0.3)
T("series[i]", "Series", "function(s, i) return s[i] end", args(function() return pick{"1", "0", "1e9", "'x'"} end))

-- res:*
T("res:csv", "SweepResult", "csv", function() return {"H.path(" .. rand(14) .. ")"} end, nil, 0.3)
T("res:plot", "SweepResult", "plot", function() return {str({"speed", "k", "index"}), str(MEASURES), plot_opts()} end, checks.type("string"))
T("res:best", "SweepResult", "best", function() return {str(MEASURES), str({"min", "max", "mid"})} end)
T("res:get", "SweepResult", "get", function() return {str({"speed", "k", "index", "max:valve.z", "error"})} end)
T("res:channels", "SweepResult", "channels", args(), checks.list)
T("res:unit", "SweepResult", "unit", function() return {str({"speed", "k", "max:valve.z"})} end)
T("tostring(res)", "SweepResult", "tostring", args(), checks.type("string"))

-- tostring of anything in the pool, the method tables themselves
T("tostring", nil, "tostring", function() return {"P[" .. rand(NPOOL) .. "]"} end, checks.type("string"), 2)

---------------------------------------------------------------- steps
local function call_source(t)
  local a = t.args()
  if t.name == "camdyn.cam" then return cam_ctor() end
  if t.self then
    local self
    if chance(0.04) then self = hostile_value()   -- another type, a closed one, nil...
    else self = objref(t.self, 0) end
    table.insert(a, 1, self)
    local callee = t.callee
    if callee:match("^[%a_]+$") then callee = "M." .. t.self .. "." .. callee end
    if callee:match("^function") then callee = "(" .. callee .. ")" end
    return callee .. "(" .. table.concat(a, ", ") .. ")"
  end
  local callee = t.callee:match("^function") and ("(" .. t.callee .. ")") or t.callee
  return callee .. "(" .. table.concat(a, ", ") .. ")"
end

local gc_until, step_now = -1, 0
local function choose_step()
  local r = rand(1000)
  if r <= 40 then   -- close, drop, collect
    local k = rand(NPOOL)
    return "S", "pool", pick{"H.close(P[" .. k .. "])", "P[" .. k .. "] = nil", "collectgarbage()", "H.gc(P[" .. k .. "])",
      "P[" .. k .. "] = nil; collectgarbage(); collectgarbage()", "collectgarbage('step', 50)"}
  elseif r <= 55 then
    return "S", "finalizers", pick{"H.bomb(" .. rand(20) .. ", " .. rand(NPOOL) .. ", " .. rand(3) .. ")",
      "H.resurrect(" .. rand(NPOOL) .. ", " .. rand(NPOOL) .. ")"}
  elseif r <= 60 then   -- an aggressive collector for the next 10 steps (finalizers at every allocation)
    gc_until = step_now + 10
    return "S", "gcmode", pick{"collectgarbage('incremental', 0, 1000)", "collectgarbage('generational')",
      "collectgarbage('incremental', 100, 400)"}
  end
  if gc_until == step_now then return "S", "gcmode", "collectgarbage('incremental', 200, 100)" end
  local list = {}
  for _, t in ipairs(targets) do list[#list + 1] = {t.w, t} end
  local t = weighted(list)
  local src = call_source(t)
  local mode = chance(0.1) and "K" or "C"
  return mode, t.name, "return " .. src
end

---------------------------------------------------------------- checking
local target_of = {}
for _, t in ipairs(targets) do target_of[t.name] = t end

local NAMED = {"camdyn", "cam:", "law:", "train:", "ct:", "h:", "series:", "res:", "is closed", "FUZZ",
  "lesson", "help", "history", "bad argument", "valvetrain", "not enough memory", "interrupted", "stack overflow",
  "attempt to yield"}   -- a callback's own yield outside a coroutine or across a C call
local RUNTIME = {"attempt to index", "attempt to call", "attempt to compare", "attempt to perform",
  "attempt to concatenate", "attempt to get length", "has no integer representation",
  "invalid value %(at index", "table index is", "invalid key to 'next'", "got no value"}
-- names a C method's argument error may give: the methods, as called
local PUBLIC = {len = true, index = true, tostring = true}
for _, mt in pairs(M) do for k in pairs(mt) do PUBLIC[k] = true end end
for k in pairs(camdyn) do PUBLIC[k] = true end
for k in pairs(camdyn.cam) do PUBLIC[k] = true end
local function clean_error(e)
  if e == H.tag or e == nil then return true end   -- a callback's own error value, passed through
  if type(e) ~= "string" then
    if type(e) == "table" and getmetatable(e) then return true end   -- the erroring __tostring object
    return false, "the error value is a " .. type(e) .. ", not a message"
  end
  if e:match("lua/[%w_]+%.lua:%d+:") then return false, "the error points into camdyn's own lua/ files" end
  -- Lua's own runtime errors are bugs of camdyn's Lua side, wherever they are
  -- reported (camdyn names its function first); the fuzzer's own code
  -- (h[i] on a number, say) raises them bare
  local body = e:gsub("^[^:]*fuzz[^:]*:%d+: ", "")
  if not body:match("^attempt to") then
    for _, pat in ipairs(RUNTIME) do
      if body:find(pat) then return false, "a Lua runtime error inside camdyn" end
    end
    local fn = body:match("^bad argument #%d+ to '([^']*)'")
    if fn and not PUBLIC[fn] then return false, "an argument error of an internal call ('" .. fn .. "')" end
  end
  if e:find("(null)", 1, true) then return false, "the message says (null)" end
  if e:match("^fuzz:%d+:") or e:match("^attempt to") then return true end   -- raised in the fuzzer's own code
  for _, n in ipairs(NAMED) do if e:find(n, 1, true) then return true end end
  return false, "the message names no camdyn function"
end

-- A history that came back is checked against what every history promises
-- (issue 20's generators): every channel finite at its samples (but
-- contact.stress, nan without the follower's width), the events in time
-- order within the run, h:max/h:min at least the samples' extremes and the
-- channel's own value where they say, and the energy balance where the model
-- keeps one: a compliant run's energy.total - energy.input constant, a rigid
-- run under a constant torque (and gas force) gaining M2 (phi - phi0).
local MAY_BE_NAN = {["contact.stress"] = true}
local function check_history(h)
  local HM = M.History
  local okn, n = pcall(function() return #h end)
  if not okn or n == 0 then return nil end
  local info = HM.info(h)
  local chans = HM.channels(h)
  local t0, t1 = info.t0, info.t1
  local span = math.max(math.abs(t0), math.abs(t1), 1e-300)
  -- finite channels, at up to 200 samples
  local stride = math.max(1, n // 200)
  for i = 1, n, stride do
    local sm = h[i]
    for _, c in ipairs(chans) do
      if not MAY_BE_NAN[c] and not finite(sm[c]) then
        return string.format("channel %s is %s at sample %d of %d (t = %.9g s)", c, tostring(sm[c]), i, n, sm.t or 0 / 0)
      end
    end
  end
  -- events in order, inside the run
  local ev = HM.events(h)
  local last = -math.huge
  for i, e in ipairs(ev) do
    if type(e.kind) ~= "string" or not finite(e.t) or not finite(e.phi) then
      return string.format("event %d (%s) has t = %s, phi = %s", i, tostring(e.kind), tostring(e.t), tostring(e.phi))
    end
    if e.t < last then return string.format("event %d (%s at t = %.12g) before event %d (t = %.12g)", i, e.kind, e.t, i - 1, last) end
    if e.t < t0 - 1e-12 * span or e.t > t1 + 1e-12 * span then
      return string.format("event %d (%s) at t = %.12g outside the run [%.12g, %.12g]", i, e.kind, e.t, t0, t1)
    end
    last = e.t
  end
  -- extremes against the samples, for a few channels
  for _ = 1, 3 do
    local c = chans[rand(#chans)]
    if not MAY_BE_NAN[c] then
      local g = HM.get(h, c)
      local lo, hi = math.huge, -math.huge
      for i = 1, #g do lo, hi = math.min(lo, g[i]), math.max(hi, g[i]) end
      local scale = math.max(math.abs(lo), math.abs(hi), 1e-300)
      for _, which in ipairs{"max", "min"} do
        local v, tv = HM[which](h, c)
        local sample = which == "max" and hi or lo
        if not finite(v) or not finite(tv) then return string.format("h:%s('%s') is %s at %s", which, c, tostring(v), tostring(tv)) end
        if (which == "max" and v < hi - 1e-9 * scale) or (which == "min" and v > lo + 1e-9 * scale) then
          return string.format("h:%s('%s') = %.15g, but a sample is %.15g", which, c, v, sample)
        end
        if tv < t0 - 1e-12 * span or tv > t1 + 1e-12 * span then
          return string.format("h:%s('%s') at t = %.12g outside the run", which, c, tv)
        end
        -- the channel there, or its limit from either side: at an event
        -- (a contact closing) an acceleration jumps, and the extreme may be
        -- the one-sided limit
        local function near_at(tt)
          tt = math.min(math.max(tt, t0), t1)
          return math.abs(HM.at(h, tt)[c] - v) <= 1e-6 * scale
        end
        local d = 1e-12 * math.max(t1 - t0, 1e-300)
        if not (near_at(tv) or near_at(tv - d) or near_at(tv + d)) then
          return string.format("h:%s('%s') = %.15g at t = %.12g, where h:at gives %.15g", which, c, v, tv,
            HM.at(h, math.min(math.max(tv, t0), t1))[c])
        end
      end
    end
  end
  -- the energy balance
  if info.method == "rk4" or not info.rtol then return nil end
  -- relative to the energies, plus what the positions' absolute tolerance
  -- allows under the largest force (energy = force x position)
  local tol_rel = 1e-6 + 1e3 * info.rtol
  local E = HM.get(h, "energy.total")
  local fmax = 0
  for _, c in ipairs{"spring.force", "contact.force", "seat.force", "link.force"} do
    local okf, g = pcall(HM.get, h, c)
    if okf then for i = 1, #g do fmax = math.max(fmax, math.abs(g[i])) end end
  end
  local tol_abs = 1e3 * (info.atol or 0) * fmax
  if info.model == "compliant" then
    local I = HM.get(h, "energy.input")
    local scale, worst, at = 0, 0, 1
    for i = 1, #E do scale = math.max(scale, math.abs(E[i]), math.abs(I[i])) end
    for i = 1, #E do
      local d = math.abs((E[i] - I[i]) - (E[1] - I[1]))
      if d > worst then worst, at = d, i end
    end
    if worst > tol_rel * scale + tol_abs then
      return string.format("energy.total - energy.input drifts by %.3g J (at sample %d, t = %.9g s; energies up to %.3g J, rtol %g)",
        worst, at, HM.get(h, "t")[at], scale, info.rtol)
    end
  elseif info.drive == "torque" and finite(info.torque) then
    local okg, gas = pcall(function() return HM.train(h):params().gas_force end)   -- (the train may be closed)
    if okg and (gas == nil or type(gas) == "number") then
      local phi = HM.get(h, "phi")
      local scale, worst, at = 0, 0, 1
      for i = 1, #E do scale = math.max(scale, math.abs(E[i]), math.abs(info.torque * (phi[i] - phi[1]))) end
      for i = 1, #E do
        local d = math.abs(E[i] - E[1] - info.torque * (phi[i] - phi[1]))
        if d > worst then worst, at = d, i end
      end
      if worst > tol_rel * scale + tol_abs then
        return string.format("energy.total - M2 (phi - phi0) drifts by %.3g J (at sample %d; energies up to %.3g J, rtol %g)",
          worst, at, scale, info.rtol)
      end
    end
  end
  return nil
end

local function sane(name, r, src)
  local t = target_of[name]
  if not t then return nil end
  local why = t.check(r)
  if why then return why end
  if cdtype(r[1]) == "History" and not H.closed[r[1]] then
    local ok, hwhy = pcall(check_history, r[1])
    if not ok then return "checking the history raised: " .. tostring(hwhy) end
    if hwhy then return hwhy end
  end
  for i = 1, r.n do
    if cdtype(r[i]) then
      local ok, s = pcall(tostring, r[i])
      if not ok or type(s) ~= "string" then return "tostring of result " .. i .. " failed: " .. tostring(s) end
    end
  end
  return nil
end

---------------------------------------------------------------- running
local logf
local findings, counts = {}, {steps = 0, calls = 0, ok = 0, errors = 0, findings = 0}
local seen_finding = {}
local slowest = {}

local function report(step, name, src, what)
  counts.findings = counts.findings + 1
  local key = name .. ": " .. what:gsub("[%d.e+-]+", "#")
  if seen_finding[key] then return end
  seen_finding[key] = true
  findings[#findings + 1] = key
  io.stderr:write(string.format("FINDING seed %d step %d: %s: %s\n  %s\n  replay: camdyn tests/fuzz/fuzz.lua --replay %s --calls %d\n",
    SEED, step, name, what, src, opt.log or "(log)", step))
end

local function pool_results(step, r)
  for i = 1, math.min(r.n, 2) do
    local v = r[i]
    if cdtype(v) then
      local k = rand(NPOOL)
      return "P[" .. k .. "] = R[" .. i .. "]"
    end
  end
end

local function exec(step, mode, name, src)
  local f, lerr = load(src, "=fuzz", "t", env)
  if not f then report(step, name, src, "the fuzzer made bad Lua: " .. lerr) return end
  local t0 = internal.now()
  local r
  if mode == "K" then
    local co = coroutine.create(f)
    r = table.pack(coroutine.resume(co))
    local n = 0
    while r[1] and coroutine.status(co) == "suspended" and n < 3 do   -- a callback yielded: resume it
      n = n + 1
      r = table.pack(coroutine.resume(co, pick{1, "x", nil}))
    end
    if coroutine.status(co) == "suspended" then
      if chance(0.5) then r = table.pack(coroutine.close(co)) else r = table.pack(true) end   -- or left hanging
    end
  else
    r = table.pack(pcall(f))
  end
  local dt = internal.now() - t0
  internal.clear_interrupt()
  H.depth = 0
  counts.calls = counts.calls + (mode == "S" and 0 or 1)
  slowest[#slowest + 1] = {dt, step, name}
  if #slowest > 40 then table.sort(slowest, function(a, b) return a[1] > b[1] end); for i = 41, #slowest do slowest[i] = nil end end
  if dt > opt.slow then report(step, name, src, string.format("took %.1f s", dt)) end
  if mode == "S" then return end
  if r[1] then
    counts.ok = counts.ok + 1
    local res = table.pack(table.unpack(r, 2, r.n))
    env.R = res
    if mode == "C" then
      local why = sane(name, res, src)
      if why then report(step, name, src, why) end
    end
    return res
  else
    counts.errors = counts.errors + 1
    local ok, why = clean_error(r[2])
    if not ok then report(step, name, src, why .. ": " .. tostring((pcall(tostring, r[2])) and tostring(r[2]) or "?")) end
  end
end

-- A method called on an object this run closed must raise.
local function closed_self(src)
  local k = src:match("^return M%.%a+%.[%a_]+%(P%[(%d+)%]")
  if not k then return false end
  local x = P[tonumber(k)]
  return x ~= nil and H.closed[x] == true
end

local function write_log(step, mode, name, src)
  if logf then
    logf:write(step, "\t", mode, "\t", name, "\t", src, "\n")
    logf:flush()
  end
end

local function special_given(src)
  local k = tonumber(src:match("H%.path%((%d+)%)") or "")
  return k ~= nil and k >= 8
end

local function run_step(step, mode, name, src, nokeep)
  write_log(step, mode, name, src)
  local was_closed = (mode == "C") and closed_self(src) and not src:find("tostring", 1, true)
  local res = exec(step, mode, name, src)
  if special_given(src) then
    local why = H.check_special()
    if why then report(step, name, src, "a writer changed a special file: " .. why) end
  end
  if was_closed and res and not name:match("^tostring") then
    report(step, name, src, "a closed object's method succeeded")
  end
  if res and not nokeep then
    local keep = pool_results(step, res)
    if keep then
      write_log(step, "S", "keep", keep)
      exec(step, "S", "keep", keep)
    end
  end
end

-- print and io.write go nowhere (help, plots and drawings print); the
-- fuzzer reports on stderr.
_G.print = function(...) for i = 1, select("#", ...) do tostring((select(i, ...))) end end
io.output("/dev/null")
io.stdout = io.output()   -- plots write to io.stdout

H.make_special()
local t_start = internal.now()
if opt.replay then
  local fh = assert(io.open(opt.replay))
  for line in fh:lines() do
    local step, mode, name, src = line:match("^(%d+)\t(%a)\t([^\t]*)\t(.*)$")
    step = tonumber(step)
    if step and step > opt.calls then break end
    if step then
      counts.steps = step
      io.stderr:write(line, "\n")
      local was_closed = (mode == "C") and closed_self(src) and not src:find("tostring", 1, true)
      local res = exec(step, mode, name, src)
      if was_closed and res and not name:match("^tostring") then report(step, name, src, "a closed object's method succeeded") end
      if special_given(src) then
        local why = H.check_special()
        if why then report(step, name, src, "a writer changed a special file: " .. why) end
      end
    end
  end
  fh:close()
  -- triage: a file of Lua run in the steps' environment (P, M, H) after the replay
  if opt.after then assert(loadfile(opt.after, "t", env))() end
else
  opt.log = opt.log or (tmpdir .. "/camdyn-fuzz-" .. SEED .. ".log")
  logf = assert(io.open(opt.log, "w"))
  -- a few sound objects to start from
  local boot = {
    "return camdyn.cam.eccentric{radius = 0.02, eccentricity = 0.004}",
    "return camdyn.cam.segments{base_radius = 0.02, follower = {kind = 'roller', radius = 0.005}, {'rise', math.pi, lift = 0.008}, {'return', math.pi}}",
    "return camdyn.valvetrain{cam = P[1], cam_inertia = 1e-3, tappet_mass = 0.1, valve_mass = 0.1, rocker = {l1 = 0.04, l2 = 0.05, inertia = 4e-5}, spring = {stiffness = 2e4, preload = 0.005}}",
    "return camdyn.valvetrain{cam = P[2], tappet_mass = 0.1, valve_mass = 0.05, rocker = {l1 = 0.04, l2 = 0.05}, spring = {stiffness = 3e4}}",
    "return P[3]:run{speed = 300, revolutions = 1}",
    "return P[3]:run{torque = 0.2, t_end = 0.02, omega0 = 100}",
    "return P[3]:compliant{}",
    "return P[7]:run{speed = 200, revolutions = 0.5}",
    "return camdyn.law('cycloidal')",
    "return P[1]:svaj{speed = 100}",
    "return camdyn.sweep{model = P[3], vary = {speed = {100, 200}}, run = function(p) return {speed = p.speed, revolutions = 0.5} end, measure = {'max:valve.z'}, threads = 2}",
  }
  for i, src in ipairs(boot) do
    run_step(i, "C", "boot", src, true)
    if env.R and env.R[1] ~= nil then
      write_log(i, "S", "keep", "P[" .. i .. "] = R[1]")
      exec(i, "S", "keep", "P[" .. i .. "] = R[1]")
    end
  end
  local step = #boot
  while step < opt.calls and internal.now() - t_start < opt.seconds do
    step = step + 1
    counts.steps = step
    step_now = step
    local mode, name, src = choose_step()
    env.R = {n = 0}
    run_step(step, mode, name, src)
  end
  logf:close()
end
os.execute("rm -rf " .. sh_quote(H.special_dir))
collectgarbage()
collectgarbage("incremental", 200, 100)
for k = 1, NPOOL do P[k] = nil end
collectgarbage(); collectgarbage()
local el = internal.now() - t_start
io.stderr:write(string.format("fuzz: seed %d, %d steps, %d calls (%d returned, %d raised) in %.1f s, %d findings%s\n",
  SEED, counts.steps, counts.calls, counts.ok, counts.errors, el, #findings, opt.log and (", log " .. opt.log) or ""))
if not opt.quiet then
  table.sort(slowest, function(a, b) return a[1] > b[1] end)
  for i = 1, math.min(5, #slowest) do io.stderr:write(string.format("  slow: step %d %s %.2f s\n", slowest[i][2], slowest[i][3], slowest[i][1])) end
end
os.exit(#findings == 0 and 0 or 1)
