-- names_log.lua: which of camdyn's functions, options and unit factors a test
-- script really uses. Loaded by tests/lua/check.lua when CAMDYN_NAMES_LOG
-- names a file (tests/lint/untested_names.py sets it, runs the Lua tests and
-- reads the file); never in the suite's own runs.
--
-- Every public function (camdyn.*, camdyn.cam.*) and every method of camdyn's
-- types is wrapped: a call appends "call <name>", each key of a table
-- argument "opt <name> <key>" (one level deeper as key.sub), a string value
-- "val <name> <key>=<value>", a string argument "arg <name> <value>"; a unit
-- factor read is "unit <name>". Each line once a process.
local path = os.getenv("CAMDYN_NAMES_LOG")
if not path or not camdyn then return end
local internal = debug.getregistry()["camdyn.internal"]
local seen = {}
local function note(line)
  if seen[line] then return end
  seen[line] = true
  local f = io.open(path, "a")
  if f then f:write(line, "\n") f:close() end
end

local function record(name, ...)
  note("call " .. name)
  for i = 1, select("#", ...) do
    local a = select(i, ...)
    if type(a) == "string" and #a < 60 then note("arg " .. name .. " " .. a) end
    if type(a) == "table" and getmetatable(a) == nil then
      for k, v in next, a do
        if type(k) == "string" then
          note("opt " .. name .. " " .. k)
          if type(v) == "string" and #v < 60 then note("val " .. name .. " " .. k .. "=" .. v) end
          if type(v) == "table" and getmetatable(v) == nil then
            for k2, v2 in next, v do
              if type(k2) == "string" then
                note("opt " .. name .. " " .. k .. "." .. k2)
                if type(v2) == "string" and #v2 < 60 then note("val " .. name .. " " .. k .. "." .. k2 .. "=" .. v2) end
              end
            end
          end
        end
      end
    end
  end
end

-- only the test scripts' own calls count: camdyn's library calls its methods too
local function from_test(level)
  local info = debug.getinfo(level + 1, "S")
  return info ~= nil and info.source:find("/tests/", 1, true) ~= nil
end

local function wrap(name, f)
  return function(...)
    if from_test(2) then record(name, ...) end
    return f(...)
  end
end

-- the methods, under the names the reference gives them
local PREFIX = {Law = "law", Cam = "cam", Train = "train", Compliant = "ct", History = "h", Series = "series",
  SweepResult = "res"}
for tn, view in pairs(internal.types) do
  local methods = type(view.__index) == "table" and view.__index or view.methods
  local prefix = PREFIX[tn] or tn
  if type(methods) == "table" then
    for k, f in pairs(methods) do
      if type(f) == "function" then methods[k] = wrap(prefix .. ":" .. k, f) end
    end
  end
end
for _, lib in ipairs{{"camdyn", camdyn}, {"camdyn.cam", camdyn.cam}} do
  for k, f in pairs(lib[2]) do
    if type(f) == "function" then lib[2][k] = wrap(lib[1] .. "." .. k, f) end
  end
end
-- the unit factors: read through a metatable once their values are moved aside
local units, values = camdyn.units, {}
for k, v in pairs(units) do values[k] = v end
for k in pairs(values) do units[k] = nil end
setmetatable(units, {__index = function(_, k)
    if type(k) == "string" and from_test(2) then note("unit " .. k) end
    return values[k]
  end,
  __pairs = function() return next, values, nil end, __newindex = values})
