-- camdyn.sweep: parameter studies. Models are built here in Lua (cheap), the
-- runs execute in C on worker threads, measures named as strings are computed
-- in C; a study can be cut into shards for a cluster.
local camdyn, internal = ...
local P = require("camdyn.plot")
local M = {}

local function fail(fmt, ...) internal.raise("camdyn.sweep: " .. string.format(fmt, ...)) end

---------------------------------------------------------------- Ctrl-C

-- A Ctrl-C is told by the kernel's interrupt flag, never by an error's text
-- (a model's "the oil film is interrupted at this speed" is that row's
-- error, not a stop). The camdyn program's SIGINT handler raises the flag
-- before its hook raises any error in Lua code, and the flag stays up until
-- the call ends or a study that stopped cleanly lowers it; a run in C that
-- saw it returns its own "interrupted" status. STOP is the value this file
-- raises to end a study's loop: private, so nothing else can raise it.
local STOP = setmetatable({}, {__name = "camdyn.sweep's stop", __tostring = function() return "interrupted" end})
local function is_interrupt(e) return rawequal(e, STOP) or internal.interrupt_pending() end
M.is_interrupt = is_interrupt

---------------------------------------------------------------- ranges

-- camdyn.range(a, b, n): n evenly spaced values from a to b, both included.
function M.range(a, b, n)
  local function finite(x) return type(x) == "number" and x == x and math.abs(x) ~= math.huge end
  if not finite(a) or not finite(b) then
    internal.raise(string.format("camdyn.range: the ends must be finite numbers (got %s, %s)", tostring(a), tostring(b)))
  end
  if type(n) ~= "number" or n ~= math.floor(n) then
    internal.raise(string.format("camdyn.range: n must be a whole number >= 1 (got %s)", tostring(n)))
  end
  if n < 1 then internal.raise(string.format("camdyn.range: the range is empty: n must be >= 1 (got %s)", tostring(n))) end
  if n > 10000000 then internal.raise(string.format("camdyn.range: n must be at most 10000000 (got %s)", tostring(n))) end
  local out = {}
  if n == 1 then return {a} end
  -- a (1 - u) + b u: never b - a, which overflows for ends near the largest double
  for i = 0, n - 1 do local u = i / (n - 1); out[i + 1] = a * (1 - u) + b * u end
  out[n] = b
  return out
end

---------------------------------------------------------------- display units

-- The SI factor of a unit written as people write them: "rpm", "kN/m",
-- "N/mm", "m/s^2", "kg m²" (camdyn.units' names, products by space or *,
-- one /, powers ^n or ²/³). nil if a name is unknown.
local extra_units = {J = 1, kJ = 1e3, W = 1, kW = 1e3, Pa = 1, kPa = 1e3, MPa = 1e6, ["%"] = 0.01}
function M.unit_factor(text)
  if type(text) ~= "string" or text == "" then return nil end
  local num, den = text:match("^([^/]*)/([^/]*)$")
  if not num then num, den = text, "" end
  local function part(str)
    local f = 1
    for tok in str:gsub("²", "^2"):gsub("³", "^3"):gmatch("[^%s%*·]+") do
      local name, pow = tok:match("^(.-)%^(%-?%d+)$")
      name, pow = name or tok, tonumber(pow) or 1
      local u = camdyn.units[name] or extra_units[name]
      if not u then return nil end
      f = f * u ^ pow
    end
    return f
  end
  local a, b = part(num), part(den)
  if not a or not b then return nil end
  return a / b
end

---------------------------------------------------------------- parameters' units

-- The SI unit of the options a run and a model take, by where they stand.
-- A swept parameter passed on as one of them under its own name (speed =
-- p.speed, spring = {stiffness = p.stiffness}) has that unit in the table,
-- the CSV and the plots, as a measure has its channel's.
local run_units = {speed = "rad/s", revolutions = "rev", t_end = "s", step = "s", step_angle = "rad",
  omega0 = "rad/s", phi0 = "rad", torque = "N m", atol = "", rtol = ""}
local model_units = {cam_inertia = "kg m^2", tappet_mass = "kg", valve_mass = "kg", gravity = "m/s^2",
  gas_force = "N", ["rocker.inertia"] = "kg m^2", ["rocker.l1"] = "m", ["rocker.l2"] = "m",
  ["spring.stiffness"] = "N/m", ["spring.preload"] = "m", ["spring.mass"] = "kg", ["spring.elements"] = "",
  ["spring.damping_ratio"] = "", ["spring.travel_to_solid"] = "m", ["spring.coil_bind"] = "m",
  ["link.stiffness"] = "N/m", ["link.lash"] = "m", ["link.damping"] = "N s/m", ["link.damping_ratio"] = "",
  ["link.restitution"] = "", ["contact.damping_ratio"] = "", ["contact.restitution"] = "",
  ["contact.damping"] = "N s/m", ["contact.exponent"] = "", ["seat.restitution"] = "", ["seat.damping_ratio"] = "",
  ["seat.damping"] = "N s/m", ["seat.exponent"] = ""}

-- A parameter's unit from the first point's model and run options: the
-- option of the parameter's name holding the parameter's value, or nil.
-- (A contact's or seat's stiffness is N/m^e: N/m only when e is 1.)
local function param_unit(name, value, train, opts)
  if type(value) ~= "number" then return nil end
  if type(opts) == "table" and rawequal(rawget(opts, name), value) and run_units[name] then return run_units[name] end
  local sources = {}
  local okp, p = pcall(function() return train:params() end)
  if okp and type(p) == "table" then sources[#sources + 1] = p end
  if getmetatable(train) == internal.types.Compliant then
    local okt, tp = pcall(function() return train:train():params() end)
    if okt and type(tp) == "table" then sources[#sources + 1] = tp end
  end
  for _, src in ipairs(sources) do
    if rawequal(rawget(src, name), value) and model_units[name] then return model_units[name] end
    for sub, t in pairs(src) do
      if type(sub) == "string" and type(t) == "table" and rawequal(rawget(t, name), value) then
        local key = sub .. "." .. name
        if model_units[key] then return model_units[key] end
        if name == "stiffness" and (sub == "contact" or sub == "seat") then
          local e = rawget(t, "exponent")
          if e == nil or e == 1 then return "N/m" end
        end
      end
    end
  end
  return nil
end

---------------------------------------------------------------- shards

-- The most shards a study is cut into: a study has at most MAX_POINTS
-- points, so more shards than that would all be empty; it also keeps
-- (k - 1) N in shard_bounds far inside the integers (1e7 x 1e7 < 2^63).
local MAX_POINTS = 10000000
M.MAX_SHARDS = MAX_POINTS

-- "k/n" -> k, n (1 <= k <= n <= MAX_SHARDS), as integers. Digits are read as
-- digits: a 20-digit k or n is refused with the limit, never rounded to a
-- float that no longer says which part it was.
function M.parse_shard(spec, fname)
  local ks, ns = tostring(spec):match("^%s*(%d+)%s*/%s*(%d+)%s*$")
  local function usage(why)
    internal.raise(string.format("%s: shard must be \"k/n\" with 1 <= k <= n, e.g. \"3/16\"%s (got %s)", fname,
      why or "", tostring(spec)))
  end
  if not ks then usage() end
  for _, d in ipairs{ks, ns} do
    local digits = d:gsub("^0+", "")
    if #digits > #tostring(MAX_POINTS) or (tonumber(digits) or 0) > MAX_POINTS then
      usage(string.format(": n is at most %d, the most points a study has (more shards would all be empty)",
        MAX_POINTS))
    end
  end
  local k, n = math.tointeger(tonumber(ks)), math.tointeger(tonumber(ns))
  if not k or not n or n < 1 or k < 1 or k > n then usage() end
  return k, n
end

-- The shard this sweep runs and where it came from: the sweep's own shard
-- option, else the program's --shard (internal.shard), else CAMDYN_SHARD (read
-- here too, so `require "camdyn"` in a stock lua5.4 honours it). A "--shard"
-- still in the script's arg means nothing took it out: running the whole study
-- in every job would be a silent wrong result, so that is an error.
function M.shard_of(def)
  if def.shard ~= nil then return def.shard end
  local a = rawget(_G, "arg")
  if type(a) == "table" then
    for i = 1, #a do
      local v = a[i]
      if v == "--" then break end
      if type(v) == "string" and (v == "--shard" or v:match("^%-%-shard=")) then
        local spec = v == "--shard" and tostring(a[i + 1]) or v:sub(9)
        fail("the script's arg[%d] is '%s %s', which nothing took out, so every job would run the whole study: "
          .. "run the script with the camdyn program (camdyn study.lua --shard %s), set CAMDYN_SHARD=%s, "
          .. "or give shard = \"%s\" to camdyn.sweep", i, v, v == "--shard" and spec or "", spec, spec, spec)
      end
    end
  end
  if internal.shard then return internal.shard end
  local env = os.getenv("CAMDYN_SHARD")
  if env and env ~= "" then
    M.parse_shard(env, "CAMDYN_SHARD")
    return env
  end
  return nil
end

-- The k-th of n contiguous blocks of 1..N: concatenated in order they give
-- 1..N. Integers only (N <= MAX_POINTS and n <= MAX_SHARDS: no product wraps).
function M.shard_bounds(N, k, n)
  assert(math.type(N) == "integer" and math.type(k) == "integer" and math.type(n) == "integer"
    and N <= MAX_POINTS and n <= MAX_POINTS, "shard_bounds: integers within the limits")
  return (k - 1) * N // n + 1, k * N // n
end

---------------------------------------------------------------- points

local function points_of(def)
  if def.points then
    if type(def.points) ~= "table" or #def.points == 0 then fail("points must be a non-empty list of tables") end
    local names, seen = {}, {}
    for i, p in ipairs(def.points) do
      if type(p) ~= "table" then fail("point %d must be a table of parameters (got %s)", i, type(p)) end
      for k in pairs(p) do
        if type(k) ~= "string" then fail("point %d: parameter names must be strings", i) end
        if not seen[k] then seen[k] = true; names[#names + 1] = k end
      end
    end
    table.sort(names)
    return def.points, names
  end
  local vary = def.vary
  if type(vary) ~= "table" then fail("give vary = {name = camdyn.range(...), ...} or points = {{...}, ...}") end
  -- ordered: {{"name", values}, ...} keeps the given order; {name = values} sorts the names
  local axes = {}
  if #vary > 0 then
    for i, a in ipairs(vary) do
      if type(a) ~= "table" or type(a[1]) ~= "string" or type(a[2]) ~= "table" then
        fail("vary[%d] must be {\"name\", values}", i)
      end
      axes[#axes + 1] = {a[1], a[2]}
    end
  else
    for k, v in pairs(vary) do
      if type(k) ~= "string" then fail("vary's keys must be parameter names") end
      axes[#axes + 1] = {k, v}
    end
    table.sort(axes, function(x, y) return x[1] < y[1] end)
  end
  if #axes == 0 then fail("vary names no parameter") end
  local total, product = 1, 1.0   -- (the float product says how many, if too many)
  for _, a in ipairs(axes) do product = product * (type(a[2]) == "table" and #a[2] or 1) end
  for _, a in ipairs(axes) do
    if type(a[2]) ~= "table" or #a[2] == 0 then fail("vary.%s is empty (use camdyn.range(a, b, n) with n >= 1)", a[1]) end
    for i, v in ipairs(a[2]) do
      if type(v) ~= "number" and type(v) ~= "string" and type(v) ~= "boolean" then
        fail("vary.%s[%d] must be a number, string or boolean (got %s)", a[1], i, type(v))
      end
    end
    total = total * #a[2]
    if total > MAX_POINTS then   -- before the next product can wrap
      fail("the study has %.0f points, more than %d: make it coarser, or run it as several studies", product,
        MAX_POINTS)
    end
  end
  -- full factorial, the last axis varying fastest
  local pts, names = {}, {}
  for i, a in ipairs(axes) do names[i] = a[1] end
  local idx = {}
  for i = 1, #axes do idx[i] = 1 end
  for _ = 1, total do
    local p = {}
    for i, a in ipairs(axes) do p[a[1]] = a[2][idx[i]] end
    pts[#pts + 1] = p
    for i = #axes, 1, -1 do
      idx[i] = idx[i] + 1
      if idx[i] <= #axes[i][2] then break end
      idx[i] = 1
    end
  end
  return pts, names
end

-- probe: a model of the study (its type decides which measures exist: a
-- compliant train has seating_velocity, bounces, ...), or nil.
local function measures_of(def, probe)
  local ms = def.measure
  if type(ms) ~= "table" then fail("measure must be a list such as {\"max:valve.z\", \"min:contact.force\"}") end
  local out = {}
  for i, m in ipairs(ms) do
    if type(m) == "string" then
      out[#out + 1] = {name = m, unit = internal.check_measure(m, probe)}
    elseif type(m) == "function" then
      out[#out + 1] = {name = "f" .. i, fn = m, unit = ""}
    else
      fail("measure %d must be a name or a function of the history (got %s)", i, type(m))
    end
  end
  for k, m in pairs(ms) do
    if type(k) == "string" then
      if type(m) ~= "function" then fail("measure.%s must be a function of the history (got %s)", k, type(m)) end
      out[#out + 1] = {name = k, fn = m, unit = ""}
    end
  end
  if #out == 0 then fail("measure names nothing to measure") end
  return out
end

---------------------------------------------------------------- results

local Results = {}
Results.__name = "camdyn.SweepResult"
Results.methods = Results      -- where help() and completion find the methods
M.Results = Results

-- A sequence of rows: #res, res[i], ipairs(res); names are methods.
Results.__len = function(r) return #r.rows end
Results.__index = function(r, k)
  local i = math.type(k) == "float" and math.tointeger(k) or k
  if math.type(i) == "integer" then return rawget(r, "rows")[i] end
  return Results[k]
end

function Results:channels()
  local out = {}
  for _, n in ipairs(self.params) do out[#out + 1] = n end
  for _, m in ipairs(self.measures) do out[#out + 1] = m end
  return out
end

-- A column's unit as shown: the sweep's units = {...} for it, else its SI unit
-- ("" for a parameter without one).
function Results:unit(name)
  local d = self.display[name]
  return d and d[2] or self.units[name] or ""
end

-- A value as shown (in the column's display unit); booleans and text as they are.
local function shown_value(self, name, v)
  local d = self.display[name]
  if d and type(v) == "number" then return v / d[1] end
  return v
end

-- A column as a Lua array (NaN where a row failed).
function Results:get(name)
  if not self.units[name] and not self._is[name] then
    internal.raise(string.format("res:get: unknown column '%s' (columns: %s)", tostring(name),
      table.concat(self:channels(), ", ")))
  end
  local out = {}
  for i, row in ipairs(self.rows) do
    local v = row[name]
    if type(v) == "boolean" then v = v and 1 or 0 end
    out[i] = type(v) == "number" and v or 0 / 0
  end
  return out
end

-- The row with the smallest or largest value of a measure (failed rows skipped).
function Results:best(measure, sense)
  if not self._is[measure] then
    internal.raise(string.format("res:best: unknown measure '%s' (measures: %s)", tostring(measure),
      table.concat(self.measures, ", ")))
  end
  sense = sense or "max"
  if sense ~= "min" and sense ~= "max" then
    internal.raise("res:best: sense must be \"min\" or \"max\" (got " .. tostring(sense) .. ")")
  end
  local best, row
  for _, r in ipairs(self.rows) do
    local v = r[measure]
    if type(v) == "number" and v == v and (not best or (sense == "max" and v > best) or (sense == "min" and v < best)) then
      best, row = v, r
    end
  end
  return row
end

local function cell(v)
  if v == nil then return "" end
  if type(v) == "number" then
    if v ~= v then return "" end
    return string.format("%.10g", v)
  end
  return tostring(v)
end

local function csv_field(s)
  if s:find('[,"\n]') then return '"' .. s:gsub('"', '""') .. '"' end
  return s
end

-- The CSV of the rows: index, parameters, measures (with units), error.
local function csv_text(self, header)
  local cols = {"index"}
  for _, n in ipairs(self.params) do cols[#cols + 1] = n end
  for _, m in ipairs(self.measures) do cols[#cols + 1] = m end
  local head = {"index"}
  for i = 2, #cols do
    local u = self:unit(cols[i])
    head[i] = u ~= "" and string.format("%s [%s]", cols[i], u) or cols[i]
  end
  cols[#cols + 1] = "error"
  head[#head + 1] = "error"
  local lines = {}
  if header ~= false then lines[1] = table.concat(head, ",") end
  for _, r in ipairs(self.rows) do
    local f = {}
    for i, c in ipairs(cols) do f[i] = csv_field(cell(shown_value(self, c, r[c]))) end
    lines[#lines + 1] = table.concat(f, ",")
  end
  return table.concat(lines, "\n") .. "\n"
end

-- res:csv(path): written atomically; a shard's part gets "-k-of-n" before the
-- extension, so parts can run side by side in one folder.
function Results:csv(path)
  if type(path) ~= "string" or path == "" then internal.raise("res:csv: path must be a file name") end
  if self.shard then
    local k, n = M.parse_shard(self.shard, "res:csv")
    local stem, ext = path:match("^(.*)(%.[^./]*)$")
    if not stem then stem, ext = path, "" end
    path = string.format("%s-%0" .. #tostring(n) .. "d-of-%d%s", stem, k, n, ext)
  end
  P.write_atomic(path, csv_text(self), "res:csv")
  return path
end

-- res:plot(x, y [, opts]): y against x; one curve per combination of the
-- other parameters (a legend names them). The options are h:plot's that
-- apply (no channels, x or unit: the columns and the sweep's units say them).
local plot_options = {title = true, width = true, height = true, ascii = true, file = true, window = true, text = true,
  colour = true}
function Results:plot(x, y, opts)
  opts = opts or {}
  if type(x) ~= "string" or type(y) ~= "string" then
    internal.raise("res:plot: give the x column and the y column, e.g. res:plot(\"speed\", \"min:contact.force\")")
  end
  if type(opts) ~= "table" then internal.raise("res:plot: options must be a table such as {text = true} (got " .. type(opts) .. ")") end
  for k in pairs(opts) do
    if not plot_options[k] then
      internal.raise(string.format("res:plot: unknown option '%s' (allowed: title, width, height, ascii, file, window, text, colour)",
        tostring(k)))
    end
  end
  P.check_sizes(opts, "res:plot")
  self:get(x); self:get(y)
  local others = {}
  for _, p in ipairs(self.params) do if p ~= x then others[#others + 1] = p end end
  local groups, order = {}, {}
  for _, r in ipairs(self.rows) do
    local key = {}
    for _, o in ipairs(others) do
      local u = self.display[o]
      local v = internal.fmt.num(shown_value(self, o, r[o]), 4)
      if v:find("%.") and not v:find("[eE]") then v = v:gsub("0+$", ""):gsub("%.$", "") end   -- 0.2000 -> 0.2
      key[#key + 1] = o .. "=" .. v .. (u and (" " .. u[2]) or "")
    end
    local k = table.concat(key, " ")
    if not groups[k] then groups[k] = {}; order[#order + 1] = k end
    table.insert(groups[k], r)
  end
  local xs, seen = {}, {}
  for _, r in ipairs(self.rows) do
    local v = r[x]
    if type(v) == "number" and not seen[v] then seen[v] = true; xs[#xs + 1] = v end
  end
  table.sort(xs)
  local shown_x = {}
  for i, v in ipairs(xs) do shown_x[i] = shown_value(self, x, v) end
  local curves = {}
  for gi, k in ipairs(order) do
    if gi > 8 then break end   -- the panel's legend says how many are not drawn
    local byx = {}
    for _, r in ipairs(groups[k]) do if type(r[x]) == "number" and r[x] == r[x] then byx[r[x]] = r[y] end end
    local ys = {}
    for i, xv in ipairs(xs) do
      local v = byx[xv]
      if type(v) == "boolean" then v = v and 1 or 0 end
      ys[i] = type(v) == "number" and shown_value(self, y, v) or 0 / 0
    end
    curves[#curves + 1] = {y = ys, name = (k ~= "" and k or y)}
  end
  local ux, uy = self:unit(x), self:unit(y)
  local data = {x = shown_x, xlabel = ux ~= "" and string.format("%s [%s]", x, ux) or x,
    panels = {{label = uy ~= "" and string.format("%s [%s]", y, uy) or y, curves = curves,
      hidden = math.max(0, #order - 8)}}}
  return P.emit(data, opts, "res:plot")
end

Results.__tostring = function(r)
  local cols = {"index"}
  for _, n in ipairs(r.params) do cols[#cols + 1] = n end
  for _, m in ipairs(r.measures) do cols[#cols + 1] = m end
  local shown = {}
  local n = #r.rows
  for i = 1, n do
    if i <= 15 or i > n - 5 then shown[#shown + 1] = r.rows[i]
    elseif i == 16 then shown[#shown + 1] = false end
  end
  -- one format a column: decimals for 5 significant digits of its largest
  -- value (e-notation when that is huge or tiny), so the column lines up
  local format = {}
  for j, c in ipairs(cols) do
    local big, ints = 0, true
    for _, row in ipairs(shown) do
      local v = row and shown_value(r, c, row[c])
      if type(v) == "number" and v == v and math.abs(v) ~= math.huge then
        big = math.max(big, math.abs(v))
        ints = ints and math.type(v) == "integer"
      end
    end
    if ints then format[j] = "%d"
    elseif big >= 1e6 or (big > 0 and big < 1e-3) then format[j] = "%.4e"
    else format[j] = "%." .. math.max(0, math.min(6, 4 - math.floor(math.log(math.max(big, 1e-300), 10)))) .. "f" end
  end
  local function fmtv(j, v)
    v = shown_value(r, cols[j], v)
    if type(v) == "number" then
      if v ~= v then return "-" end
      if math.abs(v) == math.huge then return v > 0 and "inf" or "-inf" end
      if format[j] == "%d" then return string.format("%d", v) end
      return string.format(format[j], v)
    end
    if v == nil then return "-" end
    return tostring(v)
  end
  local titles = {}
  for j, c in ipairs(cols) do
    local u = j > 1 and r:unit(c) or ""
    titles[j] = u ~= "" and string.format("%s [%s]", c, u) or c
  end
  local widths = {}
  for j in ipairs(cols) do
    widths[j] = utf8.len(titles[j])
    for _, row in ipairs(shown) do
      if row then widths[j] = math.max(widths[j], #fmtv(j, row[cols[j]])) end
    end
  end
  local lines = {}
  local head = {}
  for j in ipairs(cols) do head[j] = string.rep(" ", widths[j] - utf8.len(titles[j])) .. titles[j] end
  lines[1] = table.concat(head, "  ")
  for _, row in ipairs(shown) do
    if not row then
      lines[#lines + 1] = string.format("%" .. widths[1] .. "s", "...")
    else
      local f = {}
      for j, c in ipairs(cols) do f[j] = string.format("%" .. widths[j] .. "s", fmtv(j, row[c])) end
      local line = table.concat(f, "  ")
      if row.error then line = line .. "  ! " .. row.error end
      lines[#lines + 1] = line
    end
  end
  local foot = string.format("sweep  %d rows", n)
  if r.shard then foot = foot .. string.format(" (shard %s of a study of %d points)", r.shard, r.total) end
  if r.partial then foot = foot .. string.format(", PARTIAL: interrupted after %d of %d runs (res.partial)", n, r.planned) end
  if r.failed > 0 then foot = foot .. string.format(", %d failed", r.failed) end
  if r.note then foot = foot .. "\n  note: " .. r.note end
  lines[#lines + 1] = foot
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- the study

local allowed = {model = true, vary = true, points = true, run = true, measure = true, threads = true,
  shard = true, batch = true, units = true}

function M.sweep(def)
  if type(def) ~= "table" then fail("give a table {model = ..., vary = ..., run = ..., measure = ...}") end
  for k in pairs(def) do
    if not allowed[k] then
      fail("unknown option '%s' (allowed: model, vary, points, run, measure, threads, shard, batch, units)", tostring(k))
    end
  end
  if type(def.model) ~= "function" and not internal.is_model(def.model) then
    fail("model must be a function(p) returning a camdyn.valvetrain (or a compliant train), or a train")
  end
  if type(def.run) ~= "function" and type(def.run) ~= "table" then
    fail("run must be a function(p) returning train:run's options, or an options table")
  end
  local threads = def.threads or internal.cpu_count()
  if type(threads) ~= "number" or threads ~= math.floor(threads) or threads < 1 or threads > 1024 then
    fail("threads must be a whole number from 1 to 1024 (got %s)", tostring(def.threads))
  end
  local batch = def.batch or 256
  if type(batch) ~= "number" or batch < 1 or batch ~= math.floor(batch) then
    fail("batch must be a whole number >= 1 (got %s)", tostring(def.batch))
  end
  local points, names = points_of(def)
  -- the first point's model says what kind of model the study runs
  local probe = def.model
  if type(probe) == "function" then
    local okp, mp = pcall(probe, points[1])
    probe = okp and internal.is_model(mp) and mp or nil
  end
  local measures = measures_of(def, probe)
  local shard = M.shard_of(def)
  local first, last = 1, #points
  if shard then
    local k, n = M.parse_shard(shard, "camdyn.sweep")
    first, last = M.shard_bounds(#points, k, n)
  end
  local cnames, lua_ms, mnames, units, is = {}, {}, {}, {}, {}
  for _, m in ipairs(measures) do
    mnames[#mnames + 1] = m.name
    units[m.name] = m.unit
    is[m.name] = true
    if m.fn then lua_ms[#lua_ms + 1] = m else cnames[#cnames + 1] = m.name end
  end
  for _, n in ipairs(names) do units[n] = units[n] or "" ; is[n] = true end
  -- each parameter's SI unit, from the first point built (see param_unit)
  local param_units_known = false
  local function learn_units(p, train, opts)
    param_units_known = true
    for _, n in ipairs(names) do
      if units[n] == "" then units[n] = param_unit(n, p[n], train, opts) or "" end
    end
  end
  -- units = {speed = "rpm", stiffness = "kN/m"}: how columns are shown (tables,
  -- CSV, plots); the rows keep SI values
  local display = {}
  if def.units ~= nil then
    if type(def.units) ~= "table" then fail("units must be a table such as {speed = \"rpm\"} (got %s)", type(def.units)) end
    for k, u in pairs(def.units) do
      if not is[k] then fail("units.%s: no such column (columns: %s)", tostring(k), table.concat(names, ", ")) end
      local f = M.unit_factor(u)
      if not f then fail("units.%s: unknown unit '%s' (use camdyn.units' names, e.g. \"rpm\", \"kN/m\", \"mm\")", k, tostring(u)) end
      local si = units[k]
      if si ~= "" and P.dimension_of[u] and P.dimension_of[u] ~= si then
        fail("units.%s: '%s' does not measure %s's unit %s", k, u, k, si)
      end
      display[k] = {f, u}
    end
  end
  local res = setmetatable({rows = {}, params = names, measures = mnames, units = units, display = display, _is = is,
    total = #points, planned = last - first + 1, shard = shard, partial = false, failed = 0}, Results)
  local t0 = internal.now()
  local done = 0
  local function model_of(p)
    if type(def.model) == "function" then return def.model(p) end
    return def.model
  end
  local function run_of(p)
    if type(def.run) == "function" then return def.run(p) end
    return def.run
  end
  -- the jobs of the batch from point i (its rows, and each job's row)
  local function build(i)
    local b = {jobs = {}, rows = {}, jrow = {}, after = math.min(last, i + batch - 1) + 1}
    local jobs, rows, jrow = b.jobs, b.rows, b.jrow
    for j = i, b.after - 1 do
      local p = points[j]
      local row = {index = j}
      for _, n in ipairs(names) do row[n] = p[n] end
      rows[#rows + 1] = row
      local okm, train = pcall(model_of, p)
      if okm and not internal.is_model(train) then
        okm, train = false, "model returned " .. type(train) .. ", not a camdyn.valvetrain or compliant train"
      end
      local okr, opts
      if okm then
        okr, opts = pcall(run_of, p)
        if okr and type(opts) ~= "table" then okr, opts = false, "run returned " .. type(opts) .. ", not an options table" end
      end
      if not okm or not okr then
        local e = okm and opts or train
        if is_interrupt(e) then error(STOP, 0) end
        row.error = (okm and "run: " or "model: ") .. tostring(e)
      else
        if not param_units_known then learn_units(p, train, opts) end
        jobs[#jobs + 1] = {train = train, run = opts}
        jrow[#jobs] = row
      end
    end
    return b
  end
  -- Inside a coroutine the model and run functions may yield (to a
  -- scheduler, say): they are then called only from Lua, never from inside
  -- run_batch (a C call, across which nothing yields), so each batch is built
  -- after the last one ran instead of while it runs.
  local yieldable = coroutine.isyieldable()
  local ok, err = pcall(function()
    local cur = first <= last and build(first) or nil
    while cur do
      -- the next batch is built (in Lua, on this thread) while the workers run this one
      local nxt
      local prepare = cur.after <= last and not yieldable and function() nxt = build(cur.after) end or nil
      local results, stopped, serial, perr = internal.run_batch(cur.jobs, cnames,
        {threads = threads, keep = #lua_ms > 0, base = done, total = res.planned, t0 = t0}, prepare)
      if serial then
        res.note = "runs with a Lua torque function ran one by one on the main thread (worker threads never call Lua)"
      end
      for k, r in ipairs(results) do
        local row = cur.jrow[k]
        if r.values then
          for c, name in ipairs(cnames) do
            local v = r.values[c]
            if name == "contact_lost" then row[name] = (v == 1) else row[name] = v end
          end
          for _, m in ipairs(lua_ms) do
            local okf, v = pcall(m.fn, r.history)
            if okf and (type(v) == "number" or type(v) == "boolean") then row[m.name] = v
            elseif okf then row.error = string.format("measure %s returned %s, not a number", m.name, type(v))
            else
              if is_interrupt(v) then error(STOP, 0) end
              row.error = "measure " .. m.name .. ": " .. tostring(v)
            end
          end
        elseif r.interrupted then
          row.interrupted = true
        else
          row.error = r.error
        end
      end
      -- the rows up to the first one an interrupt stopped: the result is
      -- always the study's first rows, in order
      for _, row in ipairs(cur.rows) do
        if row.interrupted then stopped = true break end
        res.rows[#res.rows + 1] = row
        if row.error then res.failed = res.failed + 1 end
      end
      done = done + #cur.rows
      if stopped then error(STOP, 0) end
      if perr ~= nil then error(perr, 0) end
      if yieldable and cur.after <= last then nxt = build(cur.after) end
      cur = nxt
    end
  end)
  internal.progress_done()
  if not ok then
    if is_interrupt(err) then
      -- a clean stop: the flag lowered (the program's hook raises only while
      -- it is up), every hook left as it is (the user's own included)
      res.partial = true
      internal.clear_interrupt()
      io.stderr:write(string.format("camdyn.sweep: interrupted after %d of %d runs (res.partial)\n", #res.rows,
        res.planned))
      io.stderr:flush()
    else
      error(err, 0)
    end
  end
  for _, r in ipairs(res.rows) do
    if r.error and r.index then
      local parts = {}
      for _, n in ipairs(names) do parts[#parts + 1] = n .. " = " .. cell(r[n]) end
      r.point = table.concat(parts, ", ")
    end
  end
  return res
end

---------------------------------------------------------------- camdyn.sweep, camdyn.range
camdyn.sweep = M.sweep
camdyn.range = M.range
internal.types.SweepResult = Results
internal.sweep_unit_factor = M.unit_factor
internal.is_interrupt = is_interrupt   -- for the other loops over runs (optimize.lua)
internal.sweep_csv_text = csv_text
internal.csv_field = csv_field   -- one quoting for every CSV of rows (optimize.lua)
internal.sweep_parse_shard = function(spec, source) M.parse_shard(spec, source or "camdyn --shard") end

return M
