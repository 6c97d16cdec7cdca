-- camdyn.optimize: the best design within bounds and constraints (issue
-- 23.5). A coarse grid of the box runs first as a study on every core
-- (camdyn.sweep), then NLopt's COBYLA (src/kernel/cd_optimize.h says why it,
-- and not GSL's simplex) refines the best point that meets the constraints,
-- one run at a time: COBYLA is sequential. Ctrl-C keeps the best so far.
local camdyn, internal = ...

local function fail(f, ...) internal.raise("camdyn.optimize: " .. string.format(f, ...)) end
-- A Ctrl-C is told by the kernel's flag (internal.is_interrupt, sweep.lua) or
-- this loop's own marker, never by an error's text: a model may well say
-- "the oil film is interrupted" (issue 20.3).
local STOP = setmetatable({}, {__tostring = function() return "interrupted" end})
local function is_interrupt(e) return rawequal(e, STOP) or internal.is_interrupt(e) end

local allowed = {model = true, vary = true, run = true, minimize = true, maximize = true, subject_to = true,
  start = true, grid = true, max_evals = true, xtol = true, threads = true, progress = true}

-- "min:contact.force >= 50" -> the measure, the sense, the bound
local function parse_constraint(c, i, has_model)
  if type(c) == "string" then
    local what, op, num = c:match("^%s*(.-)%s*([<>]=)%s*([-+]?[%d.]+[eE]?[-+]?%d*)%s*$")
    local bound = tonumber(num or "")
    if not what or what == "" or not bound then
      fail("subject_to[%d] must read \"measure >= number\" or \"measure <= number\", e.g. \"min:contact.force >= 50\" (got %q)", i, c)
    end
    if not has_model then fail("subject_to[%d]: a measure needs a model to run; without one give {function(p), \">=\", bound}", i) end
    return {text = c, measure = what, ge = op == ">=", bound = bound}
  elseif type(c) == "table" and type(c[1]) == "function" and (c[2] == ">=" or c[2] == "<=") and type(c[3]) == "number" then
    return {text = string.format("f%d %s %g", i, c[2], c[3]), fn = c[1], ge = c[2] == ">=", bound = c[3], name = c.name}
  end
  fail("subject_to[%d] must be a string \"measure >= number\" or {function, \">=\" or \"<=\", number} (got %s)", i, type(c))
end

local Result = {__name = "camdyn.OptimizeResult"}
Result.__index = Result

local function fmtv(v) return type(v) == "number" and string.format("%.6g", v) or tostring(v) end

Result.__tostring = function(r)
  local L = {string.format("optimum after %d evaluations (%d on the grid, %d by COBYLA): %s", r.evals, r.grid_evals,
    r.evals - r.grid_evals, r.stop)}
  if r.interrupted then L[#L + 1] = "  ! INTERRUPTED (Ctrl-C): the best so far" end
  local rows = {}
  for _, n in ipairs(r.names) do rows[#rows + 1] = {n, fmtv(r.x[n])} end
  rows[#rows + 1] = {(r.sense == "max" and "maximum " or "minimum ") .. r.objective, fmtv(r.f)}
  for _, c in ipairs(r.constraints) do
    rows[#rows + 1] = {c.text, string.format("%s  (margin %s%s)", fmtv(c.value), fmtv(c.margin),
      c.margin < 0 and ": VIOLATED" or "")}
  end
  local w = 0
  for _, row in ipairs(rows) do w = math.max(w, utf8.len(row[1]) or #row[1]) end
  for _, row in ipairs(rows) do L[#L + 1] = "  " .. row[1] .. string.rep(" ", w - (utf8.len(row[1]) or #row[1]) + 2) .. row[2] end
  if not r.feasible then L[#L + 1] = "  ! no point found meets every constraint: the one shown violates them least" end
  if r.failed > 0 then L[#L + 1] = string.format("  %d runs failed (first: %s)", r.failed, r.first_error) end
  return table.concat(L, "\n")
end

-- The evaluations as a series: eval (the count), f and the best feasible so far.
function Result:series()
  local t, f, best, feas = {}, {}, {}, {}
  local b = math.huge
  for i, e in ipairs(self.history) do
    t[i] = i
    f[i] = e.f or (0 / 0)
    if e.feasible and e.f and e.f < b then b = e.f end
    best[i] = b < math.huge and b or (0 / 0)
    feas[i] = e.feasible and 1 or 0
  end
  local s = self.sense == "max" and -1 or 1
  for i = 1, #f do f[i] = s * f[i]; best[i] = s * best[i] end
  return camdyn.series{columns = {t = t, eval = t, f = f, best = best, feasible = feas},
    order = {"t", "eval", "f", "best", "feasible"},
    title = "camdyn.optimize: " .. self.objective .. " by evaluation"}
end

function Result:plot(opts)
  opts = opts or {}
  local spec = {{"f", "best"}, x = "eval"}
  for k, v in pairs(opts) do spec[k] = v end
  spec.title = spec.title or ("the objective (" .. self.objective .. ") and the best so far, by evaluation")
  return self:series():plot(spec)
end

-- result:csv(path): every evaluation as a row, through the one file writer
-- every other CSV uses (a link written through, a FIFO or device in place,
-- never replaced: issue 20.2), fields quoted as a study's CSV quotes them.
function Result:csv(path)
  if type(path) ~= "string" or path == "" then internal.raise("result:csv: path must be a file name") end
  local names = {"eval"}
  for _, n in ipairs(self.names) do names[#names + 1] = n end
  names[#names + 1] = "f"
  for _, c in ipairs(self.constraints) do names[#names + 1] = c.text end
  names[#names + 1] = "feasible"
  names[#names + 1] = "error"
  local q = internal.csv_field
  local lines = {}
  local head = {}
  for i, n in ipairs(names) do head[i] = q(n) end
  lines[1] = table.concat(head, ",")
  for i, e in ipairs(self.history) do
    local row = {tostring(i)}
    for _, n in ipairs(self.names) do row[#row + 1] = string.format("%.12g", e.p[n]) end
    row[#row + 1] = e.f and string.format("%.12g", e.f) or ""
    for k = 1, #self.constraints do row[#row + 1] = e.values and e.values[k] and string.format("%.12g", e.values[k]) or "" end
    row[#row + 1] = e.feasible and "1" or "0"
    row[#row + 1] = e.error and q(tostring(e.error)) or ""
    lines[#lines + 1] = table.concat(row, ",")
  end
  require("camdyn.plot").write_atomic(path, table.concat(lines, "\n") .. "\n", "result:csv")
  return path
end

function camdyn.optimize(def)
  if type(def) ~= "table" then fail("give a table {model = ..., vary = {name = {lo, hi}}, run = ..., minimize = ...}") end
  for k in pairs(def) do
    if not allowed[k] then
      local names = {}
      for n in pairs(allowed) do names[#names + 1] = n end
      table.sort(names)
      fail("unknown option '%s' (allowed: %s)", tostring(k), table.concat(names, ", "))
    end
  end
  local has_model = def.model ~= nil
  if has_model and type(def.model) ~= "function" and not internal.is_model(def.model) then
    fail("model must be a function(p) returning a train (or a compliant train), or a train")
  end
  if has_model and type(def.run) ~= "function" and type(def.run) ~= "table" then
    fail("run must be a function(p) returning the run's options, or an options table")
  end
  -- the variables and their bounds
  if type(def.vary) ~= "table" or next(def.vary) == nil then
    fail("vary must name the variables with their bounds: vary = {stiffness = {10e3, 40e3}, ...}")
  end
  local names, lo, hi = {}, {}, {}
  for n in pairs(def.vary) do
    if type(n) ~= "string" then fail("vary's keys must be names (got %s)", type(n)) end
    names[#names + 1] = n
  end
  table.sort(names)
  for i, n in ipairs(names) do
    local b = def.vary[n]
    if type(b) ~= "table" or type(b[1]) ~= "number" or type(b[2]) ~= "number" or #b ~= 2 then
      fail("vary.%s must be its bounds {lo, hi} (got %s): an optimization needs bounds", n,
        type(b) == "table" and ("a list of " .. #b) or tostring(b))
    end
    if not (b[1] < b[2]) or b[1] ~= b[1] or b[2] ~= b[2] or b[1] == -math.huge or b[2] == math.huge then
      fail("vary.%s: bounds must be finite with lo < hi (got %s, %s)", n, tostring(b[1]), tostring(b[2]))
    end
    lo[i], hi[i] = b[1], b[2]
  end
  -- what to minimize
  local sense, obj = "min", def.minimize
  if def.maximize ~= nil then
    if obj ~= nil then fail("give minimize or maximize, not both") end
    sense, obj = "max", def.maximize
  end
  if type(obj) == "string" then
    if not has_model then fail("minimize = %q is a measure of a run: give a model and run, or a function(p)", obj) end
  elseif type(obj) ~= "function" then
    fail("minimize must be a measure such as \"max:valve.deviation\" or a function of the %s (got %s)",
      has_model and "history" or "parameters", type(obj))
  end
  local cons = {}
  if def.subject_to ~= nil then
    if type(def.subject_to) ~= "table" then fail("subject_to must be a list such as {\"min:contact.force >= 50\"}") end
    for i, c in ipairs(def.subject_to) do cons[i] = parse_constraint(c, i, has_model) end
  end
  local max_evals = def.max_evals or 200
  if math.type(max_evals) ~= "integer" and not (type(max_evals) == "number" and max_evals == math.floor(max_evals)) or max_evals < 1 then
    fail("max_evals must be a whole number >= 1 (got %s)", tostring(def.max_evals))
  end
  local xtol = def.xtol or 1e-4
  if type(xtol) ~= "number" or not (xtol > 0 and xtol < 1) then fail("xtol must be in (0, 1) (got %s)", tostring(def.xtol)) end
  local per = def.grid or (#names <= 2 and 5 or (#names <= 4 and 3 or 2))
  if type(per) ~= "number" or per ~= math.floor(per) or per < 0 or per ^ #names > 100000 then
    fail("grid must be a whole number of points per variable, 0 (none) to what makes 100000 runs (got %s)", tostring(def.grid))
  end
  if def.start ~= nil then
    if type(def.start) ~= "table" then fail("start must be a table {name = value, ...}") end
    for i, n in ipairs(names) do
      local v = def.start[n]
      if type(v) ~= "number" or v < lo[i] or v > hi[i] then
        fail("start.%s must be a number within its bounds [%g, %g] (got %s)", n, lo[i], hi[i], tostring(v))
      end
    end
  end
  local show = def.progress ~= false and internal.isatty(2)
  local t0, shown_at, drawn = internal.now(), 0, false

  -- one evaluation's values: objective, then each constraint (as measured)
  local measures, mindex = {}, {}
  local function add_measure(m)
    if type(m) == "string" then
      if not mindex[m] then measures[#measures + 1] = m; mindex[m] = #measures end
      return mindex[m]
    end
    measures[#measures + 1] = m
    return #measures
  end
  local obj_k = has_model and add_measure(obj) or nil
  for _, c in ipairs(cons) do if has_model then c.k = add_measure(c.measure or c.fn) end end
  local history, failed, first_error = {}, 0, nil
  local best_so_far   -- the best evaluation yet, for the progress line
  local function record(p, f, values, err)
    local e = {p = p, error = err}
    if not err then
      e.f = sense == "max" and -f or f
      e.values = values
      local ok = true
      for k, c in ipairs(cons) do
        local margin = c.ge and values[k] - c.bound or c.bound - values[k]
        if not (margin >= 0) then ok = false end
      end
      e.feasible = ok
    else
      failed = failed + 1
      first_error = first_error or err
    end
    history[#history + 1] = e
    if not e.error and (not best_so_far or (e.feasible and (not best_so_far.feasible or e.f < best_so_far.f))) then
      best_so_far = e
    end
    -- like a study's bar: on a terminal, once the search has taken a second, five times a second
    local now = internal.now()
    if show and now - t0 >= 1 and now - shown_at >= 0.2 then
      shown_at = now
      local b = best_so_far and best_so_far.f
      io.stderr:write(string.format("\r  optimize: %d evaluations, best %s%s, %.1f s ", #history,
        b and fmtv(sense == "max" and -b or b) or "-", best_so_far and best_so_far.feasible and "" or " (infeasible)",
        now - t0))
      drawn = true
    end
    return e
  end
  local function point(x)
    local p = {}
    for i, n in ipairs(names) do p[n] = x[i] end
    return p
  end
  -- evaluates a list of points (a study on every core when there is a model)
  local function evaluate(points, threads)
    local out = {}
    if not has_model then
      for i, p in ipairs(points) do
        local ok, f = pcall(obj, p)
        local values, err = {}, nil
        if not ok then
          if is_interrupt(f) then error(f, 0) end
          err = tostring(f)
        elseif type(f) ~= "number" or f ~= f then err = "the objective returned " .. tostring(f) end
        for k, c in ipairs(cons) do
          if not err then
            local okc, v = pcall(c.fn, p)
            if not okc then if is_interrupt(v) then error(v, 0) end err = tostring(v)
            elseif type(v) ~= "number" then err = c.text .. " returned " .. tostring(v) else values[k] = v end
          end
        end
        out[i] = record(p, not err and f or nil, values, err)
      end
      return out
    end
    local ms = {}
    for k, m in ipairs(measures) do ms[k] = m end
    local oks, res = pcall(camdyn.sweep, {model = def.model, points = points, run = def.run, measure = ms,
      threads = threads})
    if not oks then
      if is_interrupt(res) then error(res, 0) end
      internal.raise((tostring(res):gsub("^camdyn%.sweep: ", "camdyn.optimize: ")))
    end
    if res.partial then error(STOP, 0) end
    for i, row in ipairs(res.rows) do
      local values, err = {}, row.error
      local f
      if not err then
        f = row[type(obj) == "string" and obj or ("f" .. obj_k)]
        if type(f) == "boolean" then f = f and 1 or 0 end
        if type(f) ~= "number" or f ~= f then err = "the objective is " .. tostring(f) end
        for k, c in ipairs(cons) do
          local v = row[type(c.measure) == "string" and c.measure or ("f" .. c.k)]
          if type(v) == "boolean" then v = v and 1 or 0 end
          if type(v) ~= "number" or v ~= v then err = err or (c.text .. ": the measure is " .. tostring(v)) end
          values[k] = v
        end
      end
      out[i] = record(points[i], f, values, err)
    end
    return out
  end

  local result = setmetatable({names = names, objective = type(obj) == "string" and obj or "f(...)", sense = sense,
    history = history, constraints = {}, interrupted = false}, Result)
  local best
  local function better(a, b)
    if not a or a.error then return false end
    if not b then return true end
    if a.feasible ~= b.feasible then return a.feasible end
    if a.feasible then return a.f < b.f end
    -- both infeasible: the smaller total violation
    local function viol(e)
      local s = 0
      for k, c in ipairs(cons) do
        local m = c.ge and e.values[k] - c.bound or c.bound - e.values[k]
        if m < 0 then s = s + (-m) / math.max(math.abs(c.bound), 1e-12) end
      end
      return s
    end
    return viol(a) < viol(b)
  end
  local ok, err = pcall(function()
    -- the start: given, or the best of a grid over the box
    local start
    if def.start then
      local e = evaluate({def.start}, 1)[1]
      if e.error then fail("the start could not be evaluated: %s", e.error) end
      if not e.feasible then
        local why = {}
        for k, c in ipairs(cons) do
          local m = c.ge and e.values[k] - c.bound or c.bound - e.values[k]
          if m < 0 then why[#why + 1] = string.format("%s is %.4g", c.text, e.values[k]) end
        end
        fail("the start is infeasible (%s): give a start that meets every constraint, or leave start out and the " ..
          "grid finds one", table.concat(why, "; "))
      end
      start, best = e.p, e
    end
    if per > 0 then
      local pts = {}
      local idx = {}
      for i = 1, #names do idx[i] = 0 end
      repeat
        local p = {}
        for i, n in ipairs(names) do p[n] = per == 1 and (lo[i] + hi[i]) / 2 or lo[i] + (hi[i] - lo[i]) * idx[i] / (per - 1) end
        pts[#pts + 1] = p
        local j = 1
        while j <= #names do
          idx[j] = idx[j] + 1
          if idx[j] < per then break end
          idx[j] = 0
          j = j + 1
        end
      until j > #names
      for _, e in ipairs(evaluate(pts, def.threads)) do if better(e, best) then best = e end end
    end
    result.grid_evals = #history
    if not best then
      fail("no run of the %d evaluated succeeded (first error: %s)", #history, tostring(first_error))
    end
    -- an infeasible best still starts COBYLA, which can walk into the feasible region
    start = best.p
    local x0 = {}
    for i, n in ipairs(names) do x0[i] = start[n] end
    local r, stop_err = internal.optimize{lo = lo, hi = hi, x0 = x0, m = #cons, xtol = xtol,
      max_evals = math.max(1, max_evals - #history), step = 0.5 / math.max(per - 1, 2),
      eval = function(x)
        local e = evaluate({point(x)}, 1)[1]
        if better(e, best) then best = e end
        if e.error then return nil end
        local c = {}
        for k, cc in ipairs(cons) do
          local v = e.values[k]
          c[k] = (cc.ge and cc.bound - v or v - cc.bound) / math.max(math.abs(cc.bound), 1e-12)
        end
        return e.f, c
      end}
    if drawn then io.stderr:write("\n") drawn = false end
    if stop_err then
      if is_interrupt(stop_err) then result.interrupted = true else error(stop_err, 0) end
    end
    result.stop = r and r.stop or "stopped"
    result.reason = r and r.reason
  end)
  if drawn then io.stderr:write("\n") end
  if not ok then
    if is_interrupt(err) then
      result.interrupted = true
      result.stop = "stopped"
    else
      error(err, 0)
    end
  end
  result.grid_evals = result.grid_evals or #history
  if not best then fail("interrupted before any run finished") end
  result.evals = #history
  result.failed, result.first_error = failed, first_error
  result.x = best.p
  result.f = sense == "max" and -best.f or best.f
  result.feasible = best.feasible
  for k, c in ipairs(cons) do
    local v = best.values[k]
    result.constraints[k] = {text = c.text, value = v, bound = c.bound, margin = c.ge and v - c.bound or c.bound - v}
  end
  return result
end

return true
