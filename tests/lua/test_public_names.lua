-- The public names are the documented ones, both ways: every name pairs()
-- finds in camdyn (and in its tables camdyn.cam, camdyn.units, camdyn.lesson)
-- and every method of camdyn's objects has its entry in docs/reference.md (or
-- docs/studies.md and docs/lessons.md, the pages it names), and every name
-- those pages document exists. camdyn's internals (issue 22: _raise, _types,
-- _run_batch, ... were in pairs(camdyn)) are not among them. Runs in the
-- program and, as module_public_names, in a stock lua5.4 with the module.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local src = arg[0]:match("^(.*)/tests/lua/[^/]*$") or (arg[0]:match("^tests/lua/") and ".") or "../.."

---------------------------------------------------------------- what the docs name
local function read(page)
  local f = assert(io.open(src .. "/docs/" .. page, "r"))
  local text = f:read("a")
  f:close()
  return text
end

-- The lines of a page outside code blocks.
local function prose(page)
  local out, code = {}, false
  for line in (read(page) .. "\n"):gmatch("(.-)\n") do
    if line:match("^```") then code = not code elseif not code then out[#out + 1] = line end
  end
  return out
end

local documented, headings = {}, {}
-- an entry is a heading naming its function in backticks: "### `h:max(name)`"
-- documents h:max (the key help() uses, lua/help.lua)
for _, page in ipairs{"reference.md", "studies.md", "lessons.md"} do
  for _, line in ipairs(prose(page)) do
    local code = line:match("^#+%s.-`([^`]+)`")
    local key = code and code:match("^([^%s({]+)")
    if key then documented[key] = page; headings[#headings + 1] = key end
  end
end

-- The text of the section of reference.md under the heading that starts with `head`.
local function section(head)
  local lines, level = {}, nil
  for _, line in ipairs(prose("reference.md")) do
    local hashes = line:match("^(#+)%s")
    if level and hashes and #hashes <= level then break end
    if level then lines[#lines + 1] = line end
    if not level and line:find(head, 1, true) == 1 then level = #hashes end
  end
  T.ok(level ~= nil, "reference.md has the section " .. head)
  return table.concat(lines, "\n")
end

-- the library table's section lists the names that have no heading of their own
local listed = {}
for code in section("## `camdyn` — the library table"):gmatch("`([^`]+)`") do
  if code:match("^camdyn[%w_.]*$") then documented[code] = "reference.md"; listed[#listed + 1] = code end
end
-- camdyn.units' section names the units in runs of words: `m cm mm um`
local units = {}
for code in section("### `camdyn.units`"):gmatch("`([^`]+)`") do
  if code:match("^[%a_][%w_]*[%w_ ]*$") then
    for word in code:gmatch("%S+") do documented["camdyn.units." .. word] = "reference.md"; units[#units + 1] = word end
  end
end
T.ok(#listed >= 10 and #units >= 20 and #headings >= 100,
  string.format("the docs were read (%d listed, %d units, %d headings)", #listed, #units, #headings))

---------------------------------------------------------------- what camdyn has
-- Every name pairs() finds, into the tables camdyn holds.
local public = {}
local function walk(t, path, seen)
  seen[t] = true
  for k, v in pairs(t) do
    local name = path .. "." .. tostring(k)
    public[#public + 1] = name
    T.ok(type(k) == "string" and k:sub(1, 1) ~= "_", "no internal in the public table: " .. name)
    if type(v) == "table" and not seen[v] then walk(v, name, seen) end
  end
end
walk(camdyn, "camdyn", {})
table.sort(public)

local undocumented = {}
for _, name in ipairs(public) do
  if not documented[name] then undocumented[#undocumented + 1] = name end
end
T.eq(table.concat(undocumented, ", "), "", "every public name is documented")

-- The value a documented name gives, or nil.
local function resolve(name)
  local v = {camdyn = camdyn}
  for part in name:gmatch("[^.]+") do
    if type(v) ~= "table" then return nil end
    v = v[part]
  end
  return v
end
local missing = {}
for name, page in pairs(documented) do
  if name:match("^camdyn%.") and resolve(name) == nil then missing[#missing + 1] = name .. " (" .. page .. ")" end
end
table.sort(missing)
T.eq(table.concat(missing, ", "), "", "every documented camdyn name exists")

-- the private table is out of reach: no table camdyn or its modules give
-- (require "camdyn.plot", ...), nor their metatables, leads to it
local internal = debug.getregistry()["camdyn.internal"]   -- the tests' route (src/bind/cdlua.h)
T.ok(type(internal) == "table" and type(internal.raise) == "function", "camdyn's private table exists")
local reached = {}
local function reach(v, path, seen)
  if (type(v) ~= "table" and type(v) ~= "userdata") or seen[v] then return end
  seen[v] = true
  if rawequal(v, internal) then reached[#reached + 1] = path end
  if type(v) == "table" then
    for k, x in next, v do reach(x, path .. "." .. tostring(k), seen) end
  end
  reach(getmetatable(v), "getmetatable(" .. path .. ")", seen)
end
local seen = {}
reach(camdyn, "camdyn", seen)
for name in pairs(package.preload) do
  if name:match("^camdyn%.") then reach(require(name), "require(\"" .. name .. "\")", seen) end
end
T.eq(table.concat(reached, ", "), "", "no route to the private table but the registry")

---------------------------------------------------------------- the objects' methods
local mm, rpm = camdyn.units.mm, camdyn.units.rpm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}
local ct = train:compliant{}
local res = camdyn.sweep{model = train, vary = {speed = camdyn.range(1000 * rpm, 2000 * rpm, 2)},
  run = function(p) return {speed = p.speed, revolutions = 0.1} end, measure = {"max:valve.z"}, threads = 1}
local objects = {law = camdyn.law("cycloidal"), cam = cam, train = train, ct = ct,
  h = train:run{speed = 1000 * rpm, revolutions = 0.1}, series = cam:svaj{speed = 1000 * rpm}, res = res}

for prefix, obj in pairs(objects) do
  local mt = getmetatable(obj)   -- what a user reaches: the type's public view
  local methods = type(mt.__index) == "table" and mt.__index or mt.methods
  T.ok(type(methods) == "table", prefix .. ": its methods are found")
  local have, extra, absent = {}, {}, {}
  for k, v in pairs(methods or {}) do
    if type(v) == "function" and not tostring(k):match("^__") then
      have[k] = true
      if not documented[prefix .. ":" .. k] then extra[#extra + 1] = prefix .. ":" .. tostring(k) end
    end
  end
  for _, key in ipairs(headings) do
    local p, k = key:match("^([%a_]+):([%w_]+)$")
    if p == prefix and not have[k] then absent[#absent + 1] = key end
  end
  table.sort(extra)
  table.sort(absent)
  T.eq(table.concat(extra, ", "), "", prefix .. ": every method is documented")
  T.eq(table.concat(absent, ", "), "", prefix .. ": every documented method exists")
end

T.done()
