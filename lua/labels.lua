-- camdyn.labels: results labelled for a person at the REPL.
-- Scripts get plain numbers and plain tables; a person at the REPL sees them
-- labelled, with units. Tables (h:at, h:at_angle, train:state; cam:check's
-- report is cam.lua's) carry a metatable whose __tostring the REPL's
-- auto-print uses; their fields stay SI numbers. Several plain numbers (h:max, jump_speed, cam:eval)
-- stay numbers: the function that produced them notes them in `last`, and the
-- REPL prints them labelled when a line returns exactly those values.
local camdyn, internal = ...
local T = internal.types
local fmt, display, unit_text = internal.fmt, internal.display, internal.unit_text
local units = camdyn.units
local series = require("camdyn.series")
local cam_mt, hist_mt = T.Cam, T.History
local tmethods = T.Train.__index
local deg = fmt.deg

-- A channel's value for a person: engineering unit where known.
local function shown(name, v, si_unit)
  local d = display[name]
  if d then return fmt.num(v / d[1], 4) .. " " .. d[2] end
  return fmt.num(v, 4) .. (si_unit and si_unit ~= "" and (" " .. unit_text(si_unit)) or "")
end

local source_of = setmetatable({}, {__mode = "k"})   -- labelled table -> what made it

-- "name value unit" in two columns that fit 80 characters.
local function channel_table(t, title, unit_of)
  local order = {}
  for _, name in ipairs(internal.channels) do if t[name] ~= nil then order[#order + 1] = name end end
  for name in pairs(t) do
    if type(name) == "string" and not display[name] then
      local known = false
      for _, n in ipairs(order) do known = known or n == name end
      if not known then order[#order + 1] = name end
    end
  end
  local cells = {}
  for _, name in ipairs(order) do
    if type(t[name]) == "number" then
      local v = shown(name, t[name], unit_of(name))
      cells[#cells + 1] = string.format("%-18s ", name) .. v .. string.rep(" ", math.max(0, 17 - utf8.len(v)))
    end
  end
  local lines = {title}
  for i = 1, #cells, 2 do
    lines[#lines + 1] = ("  " .. cells[i] .. (cells[i + 1] and ("  " .. cells[i + 1]) or "")):gsub("%s+$", "")
  end
  return table.concat(lines, "\n")
end

local State = {__name = "camdyn.State"}
State.__tostring = function(t)
  local src = source_of[t] or {}
  return channel_table(t, src.title or "state", function(name) return src.unit and src.unit(name) or "" end)
end

local function labelled_state(t, title, unit)
  setmetatable(t, State)
  source_of[t] = {title = title, unit = unit}
  return t
end

local hm = hist_mt.methods
do
  local function hunit(h) return function(name) local ok, u = pcall(h.unit, h, name) return ok and u or "" end end
  local at, at_angle = hm.at, hm.at_angle
  hm.at = function(h, t) return labelled_state(at(h, t), "at t = " .. fmt.num(t * 1e3, 4) .. " ms", hunit(h)) end
  hm.at_angle = function(h, phi) return labelled_state(at_angle(h, phi), "at φ = " .. deg(phi), hunit(h)) end
  local state = tmethods.state
  tmethods.state = function(tr, phi, ...)
    local st = state(tr, phi, ...)
    local omega = ...
    return labelled_state(st, string.format("state at φ = %s%s", deg(phi),
      omega and (", " .. fmt.num(omega / units.rpm, 4) .. " rpm") or " (at rest)"), function() return "" end)
  end
end

-- The last labelled multi-value call: its values and how to say them.
local last = {n = 0}
local function note(label, ...)
  last.n = select("#", ...)
  for i = 1, last.n do last[i] = select(i, ...) end
  last.label = label
  return ...
end

-- Called by the REPL's auto-print: the label if these are the noted values.
function internal.label_of(...)
  local n = select("#", ...)
  if n == 0 or n ~= last.n or not last.label then return nil end
  for i = 1, n do
    if not rawequal(select(i, ...), last[i]) then return nil end
  end
  local ok, text = pcall(last.label, ...)
  last.label = nil
  return ok and text or nil
end

do
  local function extreme_label(kind, src, name)
    return function(v, t)
      return string.format("%s %s = %s at t = %s ms", kind, name, shown(name, v, src:unit(name)), fmt.num(t * 1e3, 4))
    end
  end
  for _, kind in ipairs{"max", "min"} do
    local f = hm[kind]
    hm[kind] = function(h, name) return note(extreme_label(kind, h, name), f(h, name)) end
    local g = series.Series[kind]
    series.Series[kind] = function(sr, name) return note(extreme_label(kind, sr, name), g(sr, name)) end
  end
  local js = tmethods.jump_speed
  tmethods.jump_speed = function(tr)
    return note(function(w, phi)
      if w == math.huge then return "jump speed: none (the contact holds at every speed)" end
      if w == 0 then return "jump speed 0: the contact is lost even at rest" end
      return string.format("jump speed %s rpm (%s rad/s), first at φ = %s", fmt.num(w / units.rpm, 5),
        fmt.num(w, 5), deg(phi))
    end, js(tr))
  end
  local ev = cam_mt.__index.eval
  cam_mt.__index.eval = function(c, phi)
    local osc = c:info().follower.kind == "oscillating"
    return note(function(y, y1, y2, y3)
      local u = osc and "rad" or "mm"
      local f = osc and 1 or 1e3
      return string.format("φ = %s:  y = %s %s,  y' = %s %s/rad,  y'' = %s %s/rad²,  y''' = %s %s/rad³",
        deg(phi), fmt.num(y * f, 4), u, fmt.num(y1 * f, 4), u, fmt.num(y2 * f, 4), u, fmt.num(y3 * f, 4), u)
    end, ev(c, phi))
  end
end
