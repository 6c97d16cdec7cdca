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

-- A channel's value for a person: engineering unit where known; round-off
-- (below fmt.ROUNDOFF of the channel's scale, if known) as 0.
local function shown(name, v, si_unit, scale)
  v = fmt.clean(v, scale)
  local d = display[name]
  if d then return fmt.num(v / d[1], 4) .. " " .. d[2] end
  return fmt.num(v, 4) .. (si_unit and si_unit ~= "" and (" " .. unit_text(si_unit)) or "")
end

local source_of = setmetatable({}, {__mode = "k"})   -- labelled table -> what made it

-- "name value unit" in two columns that fit 80 characters.
local function channel_table(t, title, unit_of, scale_of)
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
  local wide = 18
  for _, name in ipairs(order) do
    if type(t[name]) == "number" then
      local v = shown(name, t[name], unit_of(name), scale_of and scale_of(name))
      cells[#cells + 1] = string.format("%-" .. wide .. "s ", name) .. v .. string.rep(" ", math.max(0, 17 - utf8.len(v)))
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
  local scales = src.scales and src.scales() or {}
  return channel_table(t, src.title or "state", function(name) return src.unit and src.unit(name) or "" end,
    function(name) return scales[name] end)
end

-- scales: a function giving {channel = its scale}, called only when the
-- table is printed.
local function labelled_state(t, title, unit, scales)
  setmetatable(t, State)
  source_of[t] = {title = title, unit = unit, scales = scales}
  return t
end

-- Each channel's scale in a history: its largest magnitude over the run.
local function history_scales(h)
  return function()
    local ok, r = pcall(h.ranges, h)
    local out = {}
    if ok then
      for name, lr in pairs(r) do out[name] = math.max(math.abs(lr[1]), math.abs(lr[2])) end
    end
    return out
  end
end

-- Each channel's scale in a train's state at (omega, alpha): its largest
-- magnitude over a turn of the cam at that speed.
local function state_scales(tr, state, omega, alpha)
  return function()
    local out = {}
    for i = 0, 71 do
      local ok, st = pcall(state, tr, i * 2 * math.pi / 72, omega, alpha)
      if ok then
        for name, v in pairs(st) do
          if type(v) == "number" and v == v then out[name] = math.max(out[name] or 0, math.abs(v)) end
        end
      end
    end
    return out
  end
end

local hm = hist_mt.methods
do
  local function hunit(h) return function(name) local ok, u = pcall(h.unit, h, name) return ok and u or "" end end
  local at, at_angle = hm.at, hm.at_angle
  hm.at = function(h, t)
    return labelled_state(at(h, t), "at t = " .. fmt.num(t * 1e3, 4) .. " ms", hunit(h), history_scales(h))
  end
  hm.at_angle = function(h, phi)
    return labelled_state(at_angle(h, phi), "at φ = " .. deg(phi), hunit(h), history_scales(h))
  end
  local state = tmethods.state
  tmethods.state = function(tr, phi, ...)
    local st = state(tr, phi, ...)
    local omega, alpha = ...
    return labelled_state(st, string.format("state at φ = %s%s", deg(phi),
      omega and (", " .. fmt.num(omega / units.rpm, 4) .. " rpm") or " (at rest)"), function() return "" end,
      state_scales(tr, state, omega, alpha))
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
      local ok, lo, hi = pcall(src.range, src, name)
      local scale = ok and type(lo) == "number" and type(hi) == "number" and math.max(math.abs(lo), math.abs(hi)) or nil
      return string.format("%s %s = %s at t = %s ms", kind, name, shown(name, v, src:unit(name), scale),
        fmt.num(t * 1e3, 4))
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
  -- y and each derivative's scale: its largest magnitude over a turn
  local function cam_scales(c)
    local sc = {0, 0, 0, 0}
    for i = 0, 359 do
      local v = table.pack(ev(c, i * 2 * math.pi / 360))
      for k = 1, 4 do
        local x = v[k]
        if type(x) == "number" and x == x and math.abs(x) ~= math.huge then sc[k] = math.max(sc[k], math.abs(x)) end
      end
    end
    return sc
  end
  cam_mt.__index.eval = function(c, phi)
    local osc = c:info().follower.kind == "oscillating"
    return note(function(y, y1, y2, y3)
      local u = osc and "rad" or "mm"
      local f = osc and 1 or 1e3
      local sc = cam_scales(c)
      local function n(v, k) return fmt.num(fmt.clean(v, sc[k]) * f, 4) end
      return string.format("φ = %s:  y = %s %s,  y' = %s %s/rad,  y'' = %s %s/rad²,  y''' = %s %s/rad³",
        deg(phi), n(y, 1), u, n(y1, 2), u, n(y2, 3), u, n(y3, 4), u)
    end, ev(c, phi))
  end
end

---------------------------------------------------------------- a speed that forgot its rpm
-- train:run{speed = 3000} runs at 3000 rad/s = 28648 rpm. A speed far
-- beyond the train's jump speed that would be an ordinary one read as rpm
-- gets a note, in the run's summary and, at a terminal, as a line when it
-- runs; never an error (a study may mean it).
local function speed_note(model, speed)
  if type(speed) ~= "number" or not (speed > 0) then return nil end
  local tr = model
  if getmetatable(model) == T.Compliant then
    local ok, t = pcall(model.train, model)
    if not ok then return nil end
    tr = t
  end
  local ok, wj = pcall(tmethods.jump_speed, tr)
  if not ok or type(wj) ~= "number" or not (wj > 0) or wj == math.huge then return nil end
  if speed > 2 * wj and speed * units.rpm < 2 * wj then
    return string.format("note: %.6g rad/s = %.0f rpm, %.2g times the jump speed (%.0f rpm):\n  did you mean %.6g*rpm?",
      speed, speed / units.rpm, speed / wj, wj / units.rpm, speed)
  end
  return nil
end
internal.speed_note = speed_note

do
  local function warn(model, opts)
    if type(opts) == "table" and internal.isatty(2) then
      local note = speed_note(model, rawget(opts, "speed"))
      if note then io.stderr:write(note, "\n") io.stderr:flush() end
    end
  end
  local run = tmethods.run
  tmethods.run = function(tr, opts, ...)
    local h = run(tr, opts, ...)
    warn(tr, opts)
    return h
  end
  local cmethods = T.Compliant.__index
  local crun = cmethods.run
  cmethods.run = function(ct, opts, ...)
    local h = crun(ct, opts, ...)
    warn(ct, opts)
    return h
  end
  local summary = hist_mt.__tostring
  hist_mt.__tostring = function(h)
    local text = summary(h)
    local oki, info = pcall(h.info, h)
    if oki and info.drive == "speed" and info.speed and info.speed > 0 then
      local okm, model = pcall(h.model, h)
      local note = okm and speed_note(model, info.speed)
      if note then text = text .. "\n  " .. note:gsub("\n", "\n  ") end
    end
    return text
  end
end
