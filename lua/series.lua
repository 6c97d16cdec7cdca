-- camdyn.series: a time series held in Lua arrays, with the same query
-- methods as a simulation history (channels, get, at, max, min, csv, plot).
-- cam:svaj{} returns one; an optional exact evaluator makes at(), max() and
-- min() exact between samples.
local camdyn, internal = ...
local M = {}
local Series = {}
Series.__name = "camdyn.Series"
Series.methods = Series      -- where help() and completion find the methods
M.Series = Series

-- A sequence of samples: #s, s[i] (every channel at sample i, a table),
-- ipairs(s); names are methods.
Series.__index = function(self, k)
  local i = math.type(k) == "float" and math.tointeger(k) or k
  if math.type(i) == "integer" then
    if i < 1 or i > rawget(self, "_n") then return nil end
    local row = {}
    for _, name in ipairs(rawget(self, "_order")) do row[name] = rawget(self, "_c")[name][i] end
    return row
  end
  return Series[k]
end

-- M.new{columns = {t = {...}, ...}, order = {"t", ...}, units = {t = "s", ...},
--       eval = function(t) -> {name = value, ...} (optional), title = "..."}
-- camdyn.series checks what it is given (the fuzzer found it took anything):
-- columns of numbers, all as long, an order naming each once, "t" among them.
function M.new(def)
  local function fail(fmt, ...) internal.raise("camdyn.series: " .. string.format(fmt, ...)) end
  if type(def) ~= "table" then fail("give a table {columns = {t = {...}, ...}, order = {\"t\", ...}} (got %s)", type(def)) end
  for k in pairs(def) do
    if k ~= "columns" and k ~= "order" and k ~= "units" and k ~= "eval" and k ~= "title" then
      fail("unknown option '%s' (allowed: columns, order, units, eval, title)", tostring(k))
    end
  end
  local cols, order, units = def.columns, def.order, def.units
  if type(cols) ~= "table" then fail("columns must be a table of arrays {t = {...}, ...} (got %s)", type(cols)) end
  if type(order) ~= "table" or rawlen(order) < 1 then fail("order must list the channels, e.g. {\"t\", \"x\"}") end
  if units ~= nil and type(units) ~= "table" then fail("units must be a table {t = \"s\", ...} (got %s)", type(units)) end
  if def.eval ~= nil and type(def.eval) ~= "function" then fail("eval must be a function of t (got %s)", type(def.eval)) end
  if def.title ~= nil and type(def.title) ~= "string" then fail("title must be a string (got %s)", type(def.title)) end
  local c, u, o, seen, n = {}, {}, {}, {}, nil
  for i = 1, rawlen(order) do
    local name = rawget(order, i)
    if type(name) ~= "string" or seen[name] then fail("order[%d] must be a channel name, once (got %s)", i, tostring(name)) end
    seen[name] = true
    local col = rawget(cols, name)
    if type(col) ~= "table" then fail("columns.%s must be an array of numbers (got %s)", name, type(col)) end
    local m = rawlen(col)
    if n and m ~= n then fail("columns differ in length (%s has %d, %s %d)", o[1], n, name, m) end
    n = m
    local copy = {}
    for j = 1, m do
      local v = rawget(col, j)
      if type(v) ~= "number" then fail("columns.%s[%d] must be a number (got %s)", name, j, type(v)) end
      copy[j] = v
    end
    o[i], c[name] = name, copy
    local un = units and rawget(units, name)
    u[name] = type(un) == "string" and un or ""
  end
  if not c.t then fail("the channels need t, the time in s") end
  return setmetatable({_c = c, _order = o, _units = u, _eval = def.eval, _n = n, title = def.title}, Series)
end

local function check_channel(self, name, fname)
  if type(name) ~= "string" or not self._c[name] then
    internal.raise(string.format("%s: unknown channel '%s' (channels: %s)", fname, tostring(name),
      table.concat(self._order, ", ")))
  end
end

Series.__len = function(self) return self._n end

function Series:channels()
  local out = {}
  for i, k in ipairs(self._order) do out[i] = k end
  return out
end

function Series:unit(name)
  check_channel(self, name, "series:unit")
  return self._units[name]
end

function Series:get(name)
  check_channel(self, name, "series:get")
  local out = {}
  for i, v in ipairs(self._c[name]) do out[i] = v end
  return out
end

-- Index i with t[i] <= t <= t[i+1].
local function locate(t, x)
  local lo, hi = 1, #t
  while hi - lo > 1 do
    local mid = (lo + hi) // 2
    if t[mid] <= x then lo = mid else hi = mid end
  end
  return lo
end

-- The evaluator's every channel at x, checked: a user's eval may return
-- anything (the fuzzer's returned {t = t} for a series of t and x).
local function evaluate(self, x, fname)
  local r = self._eval(x)
  if type(r) ~= "table" then
    internal.raise(string.format("%s: the series' eval returned %s at t = %g, not a table of channels", fname, type(r), x))
  end
  local out = {}
  for _, k in ipairs(self._order) do
    local v = r[k]
    if type(v) ~= "number" then
      internal.raise(string.format("%s: the series' eval gave %s for channel '%s' at t = %g (needs a number)",
        fname, type(v), k, x))
    end
    out[k] = v
  end
  return out
end

function Series:at(x)
  local t = self._c.t
  if type(x) ~= "number" or not (x >= t[1] and x <= t[#t]) then
    internal.raise(string.format("series:at: t must be within [%g, %g] s (got %s)", t[1], t[#t], tostring(x)))
  end
  if self._eval then return evaluate(self, x, "series:at") end
  local i = locate(t, x)
  local j = math.min(i + 1, #t)
  local u = (j > i) and (x - t[i]) / (t[j] - t[i]) or 0
  local out = {}
  for _, k in ipairs(self._order) do out[k] = self._c[k][i] + u * (self._c[k][j] - self._c[k][i]) end
  return out
end

-- The true extreme: the extreme sample, then Brent's method (GSL) between its
-- neighbours when an exact evaluator exists.
local function extreme(self, name, sign, fname)
  check_channel(self, name, fname)
  local col, t = self._c[name], self._c.t
  local best, ib = -math.huge, 1
  for i = 1, self._n do
    if sign * col[i] > best then best, ib = sign * col[i], i end
  end
  if self._eval and ib > 1 and ib < self._n then
    local x, f = internal.minimize(function(tt) return -sign * evaluate(self, tt, fname)[name] end, t[ib - 1], t[ib], t[ib + 1])
    if -f >= best then return -sign * f, x end
  end
  return sign * best, t[ib]
end

function Series:max(name) return extreme(self, name, 1, "series:max") end
function Series:min(name) return extreme(self, name, -1, "series:min") end

function Series:range(name)
  check_channel(self, name, "series:range")
  local lo, hi = math.huge, -math.huge
  for _, v in ipairs(self._c[name]) do
    if v < lo then lo = v end
    if v > hi then hi = v end
  end
  return lo, hi
end

-- Every channel's smallest and largest sample: {name = {lo, hi}, ...}.
function Series:ranges()
  local out = {}
  for _, k in ipairs(self._order) do out[k] = {self:range(k)} end
  return out
end

-- Every channel at the first time the channel phi reaches the angle (phi
-- grows with time): exact with an evaluator, else linear between samples.
function Series:at_angle(angle)
  local phi, t = self._c.phi, self._c.t
  if not phi then internal.raise("series:at_angle: this series has no phi channel") end
  if type(angle) ~= "number" or not (angle >= phi[1] and angle <= phi[#phi]) then
    internal.raise(string.format("series:at_angle: phi must be within [%g, %g] rad (got %s)", phi[1], phi[#phi],
      tostring(angle)))
  end
  local i = locate(phi, angle)
  local j = math.min(i + 1, #phi)
  local u = (j > i and phi[j] > phi[i]) and (angle - phi[i]) / (phi[j] - phi[i]) or 0
  local x = t[i] + u * (t[j] - t[i])
  if self._eval and u > 0 and u < 1 then
    -- the time at which the exact phi equals the angle, by Brent on (phi - angle)^2
    x = internal.minimize(function(tt) return (evaluate(self, tt, "series:at_angle").phi - angle) ^ 2 end, t[i], x, t[j])
  end
  return self:at(x)
end

-- The samples between t0 and t1 as a new series, its ends interpolated (a
-- sample within round-off of an end is that end, not a second sample).
function Series:slice(t0, t1)
  local t = self._c.t
  if type(t0) ~= "number" or type(t1) ~= "number" or not (t0 < t1) or t0 < t[1] or t1 > t[#t] then
    internal.raise(string.format("series:slice: give t0 < t1 within [%g, %g] s (got %s, %s)", t[1], t[#t],
      tostring(t0), tostring(t1)))
  end
  local eps = 1e-12 * (t[#t] - t[1])
  local cols = {}
  for _, k in ipairs(self._order) do cols[k] = {} end
  local function add(row) for _, k in ipairs(self._order) do local c = cols[k]; c[#c + 1] = row[k] end end
  add(self:at(t0))
  for i = 1, self._n do
    if t[i] > t0 + eps and t[i] < t1 - eps then add(self[i]) end
  end
  add(self:at(t1))
  return setmetatable({_c = cols, _order = self._order, _units = self._units, _eval = self._eval,
    _n = #cols.t, title = self.title}, Series)
end

---------------------------------------------------------------- CSV files: series:csv and h:csv

-- The CSV's arguments, checked: (path [, names [, {units = ...}]]), nothing
-- more. units as a sweep's: {["valve.z"] = "mm", phi = "deg"}, and names
-- alone in the list part ({"mm", "deg"}) for every channel whose SI unit
-- they measure, as h:plot's unit. Returns names (or nil) and, per channel,
-- {factor, unit shown} where a unit applies.
local function csv_args(fname, src, nargs, path, names, opts)
  if nargs > 3 then
    internal.raise(string.format("%s: takes (path [, names [, {units = ...}]]) (got %d arguments)", fname, nargs))
  end
  if type(path) ~= "string" or path == "" then internal.raise(fname .. ": path must be a file name") end
  if names ~= nil and type(names) ~= "table" then
    internal.raise(string.format("%s: names must be a list of channels such as {\"t\", \"valve.z\"} (got %s)", fname,
      type(names)))
  end
  if opts == nil then return names, nil end
  if type(opts) ~= "table" then
    internal.raise(string.format("%s: options must be a table such as {units = {[\"valve.z\"] = \"mm\"}} (got %s)",
      fname, type(opts)))
  end
  for k in pairs(opts) do
    if k ~= "units" then internal.raise(string.format("%s: unknown option '%s' (allowed: units)", fname, tostring(k))) end
  end
  local u = opts.units
  if u == nil then return names, nil end
  if type(u) ~= "table" then
    internal.raise(string.format("%s: units must be a table such as {[\"valve.z\"] = \"mm\", phi = \"deg\"} (got %s)",
      fname, type(u)))
  end
  local plot = require("camdyn.plot")
  local channels = {}
  for _, c in ipairs(src:channels()) do channels[c] = true end
  local function factor(ch, unit)
    local f = internal.sweep_unit_factor(unit)
    if not f then
      internal.raise(string.format("%s: units.%s: unknown unit '%s' (use camdyn.units' names, e.g. \"mm\", \"deg\", \"rpm\")",
        fname, ch, tostring(unit)))
    end
    local si = src:unit(ch)
    if si ~= "" and plot.dimension_of[unit] and plot.dimension_of[unit] ~= si then
      internal.raise(string.format("%s: units.%s: '%s' does not measure %s's unit %s", fname, ch, unit, ch, si))
    end
    return f
  end
  local out = {}
  for k, unit in pairs(u) do
    if type(k) == "string" then
      if not channels[k] then
        internal.raise(string.format("%s: units.%s: no such channel (channels: %s)", fname, k,
          table.concat(src:channels(), ", ")))
      end
      out[k] = {factor(k, unit), unit}
    end
  end
  for _, unit in ipairs(u) do   -- {"mm", "deg"}: every channel of that dimension
    if type(unit) ~= "string" or not plot.dimension_of[unit] then
      internal.raise(string.format("%s: units[%s]: a unit for every channel of its kind must be one of h:plot's "
        .. "(mm, deg, ms, rpm, kN, ...) (got %s)", fname, tostring(_), tostring(unit)))
    end
    for _, c in ipairs(src:channels()) do
      if not out[c] and src:unit(c) == plot.dimension_of[unit] then out[c] = {factor(c, unit), unit} end
    end
  end
  return names, out
end

-- The CSV text: "name [unit]" headers, values in the units shown.
local function csv_text(src, names, shown)
  local cols, head = {}, {}
  for i, k in ipairs(names) do
    local d = shown and shown[k]
    head[i] = string.format("%s [%s]", k, d and d[2] or src:unit(k))
    cols[i] = src:get(k)
    if d then for j, v in ipairs(cols[i]) do cols[i][j] = v / d[1] end end
  end
  local lines = {table.concat(head, ",")}
  local row = {}
  for r = 1, #cols[1] do
    for j = 1, #names do row[j] = string.format("%.10g", cols[j][r]) end
    lines[#lines + 1] = table.concat(row, ",")
  end
  return table.concat(lines, "\n") .. "\n"
end

-- Written to path.tmp and renamed, so a failure leaves no half-written file.
function Series:csv(...)
  local path, names, shown = ...
  names, shown = csv_args("series:csv", self, select("#", ...), ...)
  names = names or self._order
  for _, k in ipairs(names) do check_channel(self, k, "series:csv") end
  require("camdyn.plot").write_atomic(path, csv_text(self, names, shown), "series:csv")
  return path
end

-- h:csv(path [, names [, {units = ...}]]): the C writer (fast, SI) unless
-- units are given; more arguments, or options it does not know, are errors.
do
  local hm = internal.types.History.methods
  local c_csv = hm.csv
  hm.csv = function(h, ...)
    local path = ...
    local names, shown = csv_args("h:csv", h, select("#", ...), ...)
    if not shown then return c_csv(h, path, names) end
    names = names or h:channels()
    local have = {}
    for _, c in ipairs(h:channels()) do have[c] = true end
    for _, k in ipairs(names) do
      if not have[k] then
        internal.raise(string.format("h:csv: unknown channel '%s' (channels: %s)", tostring(k),
          table.concat(h:channels(), ", ")))
      end
    end
    require("camdyn.plot").write_atomic(path, csv_text(h, names, shown), "h:csv")
    return path
  end
end

Series.__tostring = function(self)
  local fmt = internal.fmt
  local lines = {string.format("series  %s%d samples, %d channels", self.title and (self.title .. ", ") or "",
    self._n, #self._order)}
  for _, k in ipairs(self._order) do
    local lo, hi = self:range(k)
    lines[#lines + 1] = string.format("  %-8s %12s … %-12s %s", k, fmt.num(lo, 4), fmt.num(hi, 4), self._units[k] or "")
  end
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- camdyn.series
camdyn.series = M.new
internal.types.Series = Series

return M
