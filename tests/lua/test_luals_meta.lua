-- The language server's definitions (luals/camdyn/library/camdyn.lua) cannot
-- drift from camdyn: every public function and method has its definition and
-- every definition a public function documented in docs/reference.md (or
-- studies.md, lessons.md), both ways; every option table's fields are exactly
-- the options the function accepts (from its own "unknown option" error) and
-- each is named in the function's entry of the docs; the channel names are a
-- run's; every type named is defined; every number says its unit. (The
-- language server itself is not in Debian: this reads the file as text.)
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local src = arg[0]:match("^(.*)/tests/lua/[^/]*$") or (arg[0]:match("^tests/lua/") and ".") or "../.."
local U = camdyn.units

local function read(path)
  local f = assert(io.open(src .. "/" .. path, "r"))
  local text = f:read("a")
  f:close()
  return text
end

local META = "luals/camdyn/library/camdyn.lua"
local meta = read(META)
T.ok(load(meta, "@" .. META) ~= nil, "the definitions are Lua")
T.ok(meta:match("^%-%-%-@meta camdyn\n"), "a ---@meta file for require \"camdyn\"")

---------------------------------------------------------------- the definitions, read
local classes, aliases = {}, {}     -- name -> {fields = {name -> {type, text}}, exact}
local functions = {}                -- "camdyn.cam.eccentric", "camdyn.Cam:eval" -> {params, returns}
local typed = {}                    -- {kind, name, type, text, line} of every @field/@param/@return
local bound = {}                    -- local name or table path -> class
do
  local block = {}
  local n = 0
  for line in (meta .. "\n"):gmatch("(.-)\n") do
    n = n + 1
    if line:match("^%-%-%-") then
      block[#block + 1] = {line = line, n = n}
    else
      local class
      local params, returns = {}, {}
      for _, b in ipairs(block) do
        local l = b.line
        local exact, cname = l:match("^%-%-%-@class%s+(%(exact%)%s+)([%w_.]+)")
        if not cname then cname = l:match("^%-%-%-@class%s+([%w_.]+)") end
        if cname then
          class = {name = cname, fields = {}, exact = exact ~= nil, line = b.n}
          T.ok(not classes[cname], "one definition of the class " .. cname)
          classes[cname] = class
        end
        local aname = l:match("^%-%-%-@alias%s+([%w_.]+)")
        if aname then aliases[aname] = l end
        local fname, ftype, ftext = l:match("^%-%-%-@field%s+([%w_]+%??)%s+(%S+)%s*(.*)$")
        if not fname then
          fname, ftype, ftext = l:match("^%-%-%-@field%s+(%[[^%]]+%])%s+(%S+)%s*(.*)$")
        end
        if fname and class then
          class.fields[(fname:gsub("%?$", ""))] = {type = ftype, text = ftext}
          typed[#typed + 1] = {kind = "field", name = class.name .. "." .. fname, type = ftype, text = ftext, line = b.n}
        end
        local pname, ptype, ptext = l:match("^%-%-%-@param%s+([%w_.]+%??)%s+(%S+)%s*(.*)$")
        if pname then
          params[#params + 1] = pname:gsub("%?$", "")
          typed[#typed + 1] = {kind = "param", name = pname, type = ptype, text = ptext, line = b.n}
        end
        local rtype, rtext = l:match("^%-%-%-@return%s+(%S+)%s*(.*)$")
        if rtype then
          returns[#returns + 1] = rtype
          typed[#typed + 1] = {kind = "return", name = "", type = rtype, text = rtext, line = b.n}
        end
      end
      local lname = line:match("^local%s+([%w_]+)%s*=%s*{}")
      local tpath = line:match("^([%w_.]+)%s*=%s*{}")
      if class and (lname or tpath) then bound[lname or tpath] = class.name end
      local owner, sep, fn = line:match("^function%s+([%w_.]+)([.:])([%w_]+)%(")
      if owner then
        local key = (sep == ":" and bound[owner] or owner) .. sep .. fn   -- a method: its class's name
        T.ok(not functions[key], "one definition of " .. key)
        functions[key] = {params = params, returns = returns, line = n, owner = owner}
      end
      block = {}
    end
  end
end
T.ok(bound.camdyn == "camdyn.lib", "the module table is camdyn.lib")

---------------------------------------------------------------- functions: the definitions, camdyn, the docs
-- what the docs call a type's methods, and the class that defines them
local class_of = {law = "camdyn.Law", cam = "camdyn.Cam", train = "camdyn.Train", ct = "camdyn.Compliant",
  h = "camdyn.History", series = "camdyn.Series", res = "camdyn.SweepResult"}

local function lines_of(page)
  local out, code = {}, false
  for line in (read("docs/" .. page) .. "\n"):gmatch("(.-)\n") do
    if line:match("^```") then code = not code end
    out[#out + 1] = {text = line, code = code}
  end
  return out
end

-- Each heading's key (as help() reads it) and its section's text, up to the next heading.
local sections = {}
for _, page in ipairs{"reference.md", "studies.md", "lessons.md"} do
  local cur
  for _, l in ipairs(lines_of(page)) do
    local is_head = not l.code and l.text:match("^#+%s")
    if is_head then
      local code = l.text:match("`([^`]+)`")
      local key = code and code:match("^([^%s({]+)")
      cur = nil
      if key then cur = {}; sections[key] = cur end
    end
    if cur and not l.text:match("^```") then cur[#cur + 1] = l.text end   -- (a fence's backticks pair with none)
  end
end
for k, v in pairs(sections) do sections[k] = table.concat(v, "\n") end

-- the definition each documented function needs
local function def_key(doc_key)
  local prefix, name = doc_key:match("^([%a_]+):([%w_]+)$")
  if prefix then return class_of[prefix] and (class_of[prefix] .. ":" .. name) end
  return doc_key
end
local function resolve(path)
  local v = {camdyn = camdyn}
  for part in path:gmatch("[^.]+") do
    if type(v) ~= "table" then return nil end
    v = v[part]
  end
  return v
end

local undefined, undocumented = {}, {}
for key in pairs(sections) do
  local dk = def_key(key)
  local is_fn = dk and (dk:find(":", 1, true) or type(resolve(dk)) == "function")
  if is_fn and not functions[dk] then undefined[#undefined + 1] = key end
end
local doc_of = {}
for key in pairs(sections) do local dk = def_key(key) if dk then doc_of[dk] = key end end
for key in pairs(functions) do
  if not doc_of[key] then undocumented[#undocumented + 1] = key end
end
table.sort(undefined)
table.sort(undocumented)
T.eq(table.concat(undefined, ", "), "", "every documented function and method is defined")
T.eq(table.concat(undocumented, ", "), "", "every definition is a documented function")

-- and against camdyn itself: its functions (recursively) and one object of each type
local mm, rpm = U.mm, U.rpm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}
local ct = train:compliant{}
local h = train:run{speed = 1000 * rpm, revolutions = 0.2}
local hc = ct:run{speed = 1000 * rpm, revolutions = 0.2}
local svaj = cam:svaj{speed = 1000 * rpm}
local res = camdyn.sweep{model = train, vary = {speed = camdyn.range(1000 * rpm, 2000 * rpm, 2)},
  run = function(p) return {speed = p.speed, revolutions = 0.1} end, measure = {"max:valve.z"}, threads = 1}
local missing = {}
local function walk(t, path, seen)
  seen[t] = true
  for k, v in pairs(t) do
    local name = path .. "." .. k
    if type(v) == "function" and not functions[name] then missing[#missing + 1] = name end
    if type(v) == "table" and not seen[v] then walk(v, name, seen) end
  end
end
walk(camdyn, "camdyn", {})
for prefix, obj in pairs{law = camdyn.law("cycloidal"), cam = cam, train = train, ct = ct, h = h,
    series = svaj, res = res} do
  local mt = getmetatable(obj)
  local methods = type(mt.__index) == "table" and mt.__index or mt.methods
  for k, v in pairs(methods) do
    if type(v) == "function" and not k:match("^__") and not functions[class_of[prefix] .. ":" .. k] then
      missing[#missing + 1] = prefix .. ":" .. k
    end
  end
end
table.sort(missing)
T.eq(table.concat(missing, ", "), "", "every function and method camdyn has is defined")

-- the fields of camdyn and camdyn.units
for _, k in ipairs{"version", "units", "cam", "lesson"} do
  T.ok(classes["camdyn.lib"].fields[k], "camdyn." .. k .. " is a field of camdyn.lib")
end
local ufields = classes["camdyn.Units"].fields
for k in pairs(U) do T.ok(ufields[k], "camdyn.units." .. k .. " is defined") end
for k in pairs(ufields) do T.ok(U[k], "camdyn.Units." .. k .. " is a unit") end

---------------------------------------------------------------- option tables: the definitions, the code, the docs
-- The options a call accepts, from its error on an unknown one: "(allowed: a, b)".
local function accepted(call, base)
  local opts = {}
  for k, v in pairs(base) do opts[k] = v end
  opts.zz_unknown = 1
  local ok, err = pcall(call, opts)
  if ok then return nil, "no error for an unknown option" end
  err = tostring(err)
  local list = err:match("%(allowed: (.-)%)") or err:match("the options are (.-)$")
  if not list then return nil, err end
  local set = {}
  for name in list:gmatch("[%w_]+") do set[name] = true end
  return set
end

local function with(t, k, v) local c = {} for a, b in pairs(t) do c[a] = b end c[k] = v return c end
local p = train:params()
local options = {
  {"camdyn.EccentricOptions", function(o) return camdyn.cam.eccentric(o) end, {radius = 20 * mm, eccentricity = 5 * mm},
    {"camdyn.cam.eccentric"}},
  {"camdyn.FollowerOptions", function(o) return camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = o} end,
    {kind = "flat"}, {"cam"}},
  {"camdyn.SegmentsOptions", function(o) return camdyn.cam.segments(o) end, {base_radius = 20 * mm, {"dwell", 2 * math.pi}},
    {"camdyn.cam.segments"}},
  {"camdyn.Segment", function(o)
      return camdyn.cam.segments{base_radius = 20 * mm, o, {"dwell", math.pi}, {"return", math.pi / 2}, {"dwell", math.pi / 2}}
    end, {"rise", math.pi, lift = 1 * mm}, {"camdyn.cam.segments"}},
  {"camdyn.TableOptions", function(o) return camdyn.cam.table(o) end,
    {angle = {0, 1, 2, 3}, lift = {0, 1e-3, 1e-3, 0}, base_radius = 20 * mm}, {"camdyn.cam.table"}},
  {"camdyn.FnOptions", function(o) return camdyn.cam.fn(o) end, {lift = function() return 0 end, base_radius = 20 * mm},
    {"camdyn.cam.fn"}},
  {"camdyn.SvajOptions", function(o) return cam:svaj(o) end, {speed = 100}, {"cam:svaj"}},
  {"camdyn.CheckOptions", function(o) return cam:check(o) end, {}, {"cam:check"}},
  {"camdyn.TimingOptions", function(o) return cam:timing(o) end, {}, {"cam:timing"}},
  {"camdyn.TimingOptions", function(o) return camdyn.overlap(cam, cam, o) end, {}, {"cam:timing"}},
  {"camdyn.ValveTimingOptions", function(o) return train:timing(o) end, {}, {"train:timing", "cam:timing"}},
  {"camdyn.ValveTimingOptions", function(o) return ct:timing(o) end, {}, {"train:timing", "cam:timing"}},
  {"camdyn.PolydyneOptions", function(o) return camdyn.cam.polydyne(o) end, {train = ct, speed = 100},
    {"camdyn.cam.polydyne"}},
  {"camdyn.DrawOptions", function(o) return cam:plot(o) end, {text = true}, {"cam:plot"}},
  {"camdyn.ValvetrainOptions", function(o) return camdyn.valvetrain(o) end, p, {"camdyn.valvetrain"}},
  {"camdyn.ValvetrainOptions", function(o) return train:with(o) end, {}, {"camdyn.valvetrain"}},
  {"camdyn.RockerOptions", function(o) return camdyn.valvetrain(with(p, "rocker", o)) end, {l1 = 30 * mm, l2 = 45 * mm},
    {"camdyn.valvetrain"}},
  {"camdyn.SpringOptions", function(o) return camdyn.valvetrain(with(p, "spring", o)) end, {stiffness = 3e4},
    {"camdyn.valvetrain"}},
  {"camdyn.RunOptions", function(o) return train:run(o) end, {speed = 100, revolutions = 0.01}, {"train:run"}},
  {"camdyn.RunOptions", function(o) return ct:run(o) end, {speed = 100, revolutions = 0.01}, {"train:run"}},
  {"camdyn.Motor", function(o) return train:run{torque = o, t_end = 1e-4} end, {stall = 1, no_load_speed = 100},
    {"train:run"}},
  {"camdyn.ExplainOptions", function(o) return train:explain(o) end, {text = true}, {"train:explain"}},
  {"camdyn.DrawOptions", function(o) return train:draw(o) end, {text = true}, {"train:draw"}},
  {"camdyn.AnimateOptions", function(o) return train:animate(o) end, {frames = 1, width = 20}, {"train:animate"}},
  {"camdyn.CompliantOptions", function(o) return camdyn.compliant(train, o) end, {}, {"camdyn.compliant"}},
  {"camdyn.CompliantOptions", function(o) return train:compliant(o) end, {}, {"camdyn.compliant"}},
  {"camdyn.ContactOptions", function(o) return train:compliant{contact = o} end, {}, {"camdyn.compliant"}},
  {"camdyn.ContactOptions", function(o) return train:compliant{seat = o} end, {}, {"camdyn.compliant"}},
  {"camdyn.LinkOptions", function(o) return train:compliant{link = o} end, {}, {"camdyn.compliant"}},
  {"camdyn.CompliantSpringOptions", function(o) return train:compliant{spring = o} end, {}, {"camdyn.compliant"}},
  {"camdyn.DropOptions", function(o) return ct:drop(o) end, {height = 1 * mm, t_end = 1e-4}, {"ct:drop"}},
  {"camdyn.CompliantDrawOptions", function(o) return ct:draw(o) end, {text = true}, {"ct:draw"}},
  {"camdyn.TimingOptions", function(o) return cam:timing(o) end, {}, {"cam:timing"}},
  {"camdyn.ValveTimingOptions", function(o) return train:timing(o) end, {}, {"train:timing"}},
  {"camdyn.ValveTimingOptions", function(o) return ct:timing(o) end, {}, {"train:timing", "ct:timing"}},
  {"camdyn.PolydyneOptions", function(o) return camdyn.cam.polydyne(o) end, {}, {"camdyn.cam.polydyne"}},
  {"camdyn.GasForceOptions", function(o) return camdyn.gas_force(o) end, {}, {"camdyn.gas_force"}},
  {"camdyn.OptimizeOptions", function(o) return camdyn.optimize(o) end, {}, {"camdyn.optimize"}},
  {"camdyn.FloatSpeedOptions", function(o) return ct:float_speed(o) end, {}, {"ct:float_speed"}},
  {"camdyn.ModesOptions", function(o) return ct:modes(o) end, {}, {"ct:modes"}},
  {"camdyn.PlotOptions", function(o) return h:plot(o) end, {"valve.z", text = true}, {"h:plot"}},
  {"camdyn.PlotOptions", function(o) return svaj:plot(o) end, {"s", text = true}, {"h:plot"}},
  {"camdyn.CompareOptions", function(o) return camdyn.plot(o) end, {a = h, text = true}, {"camdyn.plot", "h:plot"}},
  {"camdyn.HistoryDrawOptions", function(o) return h:draw(o) end, {text = true}, {"h:draw"}},
  {"camdyn.HistoryDrawOptions", function(o) return hc:draw(o) end, {text = true}, {"h:draw"}},
  {"camdyn.HistoryAnimateOptions", function(o) return h:animate(o) end, {frames = 1, width = 20}, {"h:animate"}},
  {"camdyn.SeriesOptions", function(o) return camdyn.series(o) end, {columns = {t = {0, 1}}, order = {"t"}},
    {"camdyn.series"}},
  {"camdyn.SweepOptions", function(o) return camdyn.sweep(o) end, {model = train}, {"camdyn.sweep"}},
  {"camdyn.ResultPlotOptions", function(o) return res:plot("speed", "max:valve.z", o) end, {text = true},
    {"res:plot", "h:plot"}},
  {"camdyn.CsvOptions", function(o) return h:csv("/nonexistent/x.csv", {"t"}, o) end, {}, {"h:csv", "series:csv"}},
}

local covered = {}
for _, e in ipairs(options) do
  local cname, call, base, docs = e[1], e[2], e[3], e[4]
  local class = classes[cname]
  T.ok(class ~= nil, cname .. " is defined")
  if class then
    covered[cname] = true
    T.ok(class.exact or cname == "camdyn.CompareOptions", cname .. " is (exact): a field it lacks is an injected field")
    local fields = {}
    for k in pairs(class.fields) do if k:match("^[%a_][%w_]*$") then fields[k] = true end end
    local set, why = accepted(call, base)
    T.ok(set ~= nil, cname .. ": the call names the options it accepts: " .. tostring(why))
    local extra, lacking = {}, {}
    for k in pairs(set or {}) do if not fields[k] then lacking[#lacking + 1] = k end end
    for k in pairs(set and fields or {}) do if not set[k] then extra[#extra + 1] = k end end
    table.sort(extra)
    table.sort(lacking)
    T.eq(table.concat(lacking, ", "), "", cname .. ": every option accepted is a field (" .. docs[1] .. ")")
    T.eq(table.concat(extra, ", "), "", cname .. ": every field is an option accepted (" .. docs[1] .. ")")
    -- each option is named in the function's entry (in backticks: `name`, `a.name`, `{name = ...}`)
    local text = {}
    for _, d in ipairs(docs) do
      T.ok(sections[d] ~= nil, "the docs have the entry " .. d)
      text[#text + 1] = sections[d] or ""
    end
    local spans = {}
    for span in table.concat(text, "\n"):gmatch("`([^`]+)`") do spans[#spans + 1] = span end
    local unnamed = {}
    for k in pairs(fields) do
      local named = false
      for _, s in ipairs(spans) do named = named or s:find("%f[%w_]" .. k .. "%f[^%w_]") ~= nil end
      if not named then unnamed[#unnamed + 1] = k end
    end
    table.sort(unnamed)
    T.eq(table.concat(unnamed, ", "), "", cname .. ": every option is named in the docs' " .. table.concat(docs, " and "))
  end
end
-- every option table the definitions give is one held against a call
for name, class in pairs(classes) do
  if name:match("Options$") then T.ok(covered[name], name .. " is checked against a call") end
end

---------------------------------------------------------------- channels
local channels = {}
for line in aliases["camdyn.Channel"] and meta:match("%-%-%-@alias camdyn%.Channel\n(.-)\n[^%-]") :gmatch("[^\n]+") or function() end do
  local c = line:match('^%-%-%-| "([^"]+)"')
  if c then channels[c] = true end
end
local run_channels = {}
for _, src_h in ipairs{h, hc} do
  for _, c in ipairs(src_h:channels()) do
    run_channels[c] = true
    T.ok(channels[c], "the channel " .. c .. " is in camdyn.Channel")
  end
end
for c in pairs(channels) do T.ok(run_channels[c], "camdyn.Channel's " .. c .. " is a run's channel") end

---------------------------------------------------------------- types and units
local builtin = {["nil"] = true, boolean = true, number = true, integer = true, string = true, table = true,
  ["function"] = true, any = true, fun = true}
local units = {}
for u in ([[m|m/s|m/s²|m/s³|m/rad|m/rad²|m/rad³|rad|rad/s|rad/s²|s|kg|kg m²|N|N m|N/m|N/m^e|N s/m|Pa|J|Hz|rev|
  ratio|count|bytes|SI|characters|rows|characters or pixels|rows or pixels]]):gmatch("[^|]+") do units[u:gsub("^%s+", "")] = true end
for _, d in ipairs(typed) do
  for name in d.type:gmatch("camdyn%.[%w_]+") do
    T.ok(classes[name] or aliases[name], string.format("%s:%d: the type %s is defined", META, d.line, name))
  end
  -- a number (not a list of them, not inside a function's signature) says its unit
  local plain = d.type:gsub("fun%b()", ""):gsub(":%s*[%w_.|]+", "")
  if plain:match("%f[%w_]number%f[^%w_]") or plain:match("%f[%w_]integer%f[^%w_]") then
    if not plain:match("number%[%]") and not plain:match("integer%[%]") and not plain:match("%[%]$") and not plain:match("^table<")
        and not plain:match("^{") then
      local u = d.text:match("%[([^%]]+)%]")
      T.ok(u and units[u] or d.text:match("in the channel's") or d.text:match("in the measure's"),
        string.format("%s:%d: %s %s says its unit in brackets (%s)", META, d.line, d.kind, d.name, d.text))
    end
  end
end

---------------------------------------------------------------- the program's globals
-- camdyn_program.lua declares what the program sets before a script runs:
-- camdyn, help, lesson and the common units (lua/units.lua), at their values.
local PROGRAM = "luals/camdyn/library/camdyn_program.lua"
local prog = read(PROGRAM)
T.ok(load(prog, "@" .. PROGRAM) ~= nil and prog:match("^%-%-%-@meta\n"), "the program's globals are a ---@meta file")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local want = {camdyn = true, help = true, lesson = true}
for _, k in ipairs(internal.global_units) do want[k] = true end
local declared, last_doc = {}, nil
for line in (prog .. "\n"):gmatch("(.-)\n") do
  if line:match("^%-%-%-[^@]") then last_doc = line end
  local name, expr = line:match("^([%a_][%w_]*) = (.+)$")
  if name then
    declared[name] = true
    T.ok(want[name], PROGRAM .. ": " .. name .. " is a global the program sets")
    if camdyn.units[name] then
      local v = load("return " .. expr)()
      T.near(v, camdyn.units[name], 1e-15 * camdyn.units[name], PROGRAM .. ": " .. name .. " is camdyn.units." .. name)
      T.ok(last_doc and units[last_doc:match("%[([^%]]+)%]%s*$") or ""], PROGRAM .. ": " .. name .. " says its unit")
    end
  end
end
for k in pairs(want) do T.ok(declared[k], PROGRAM .. " declares the program's global " .. k) end
if rawget(_G, "mm") ~= nil then   -- in the program itself: its globals are these
  for k in pairs(want) do T.ok(rawget(_G, k) ~= nil, "the program sets " .. k) end
end

T.done()
