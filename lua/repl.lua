-- camdyn.repl: what the REPL prints and how it completes. Completion reads
-- tables raw (next, rawget, debug.getmetatable) so it never runs user code.
local camdyn, internal = ...
local pretty = require("camdyn.pretty")
local M = {}

local function width()
  local c = tonumber(os.getenv("COLUMNS"))
  if c and c >= 20 then return c end
  return internal.term_columns() or 80
end

-- An error for the REPL: the message, then only the frames of the user's Lua
-- code that say where (no C frames, none of camdyn's own lua/ files, no "main
-- chunk" of the line just typed), at most 6.
function M.format_error(msg)
  msg = tostring(msg)
  if msg:find("function arguments expected near ')'", 1, true) then
    -- help(h:max) is not an expression: a method without a call is h.max
    msg = msg .. "\n  (to name a method without calling it write a dot: help(h.max), not help(h:max))"
  end
  local text, tb = msg:match("^(.-)\nstack traceback:\n(.*)$")
  if not text then return msg end
  local frames = {}
  for line in tb:gmatch("[^\n]+") do
    line = line:gsub("^%s+", "")
    if not line:match("^%[C%]") and not line:match("^%(%.%.%.tail calls%.%.%.%)")
      and not line:match("^stdin:%d+: in main chunk") and not line:match("^lua/[%w_]+%.lua:")
      and #frames < 6 then
      frames[#frames + 1] = "  at " .. line
    end
  end
  if #frames == 0 then return text end
  return text .. "\n" .. table.concat(frames, "\n")
end

-- Auto-print: strings as they are, tables readably, objects by __tostring.
function M.print(...)
  local n = select("#", ...)
  local label = internal.label_of and internal.label_of(...)
  if label then
    io.stdout:write(label, "\n")
    io.stdout:flush()
    return
  end
  local parts = {}
  for i = 1, n do
    local v = select(i, ...)
    if type(v) == "table" then
      parts[i] = pretty.render(v, width())
    elseif type(v) == "string" then
      parts[i] = v
    else
      parts[i] = pretty.render(v, width())
    end
  end
  io.stdout:write(table.concat(parts, "\t"), "\n")
  io.stdout:flush()
end

-- The tables a value's names come from, in lookup order: the value itself
-- (a table), then its metatable's __index chain of tables, then a type's
-- `methods` table. Raw reads only, so no user code runs.
local function sources(v)
  local out, seen = {}, {}
  local function chain(t)
    while type(t) == "table" and not seen[t] do
      seen[t] = true
      out[#out + 1] = t
      local mt = debug.getmetatable(t)
      t = mt and rawget(mt, "__index")
    end
  end
  if type(v) == "table" then chain(v) end
  local mt = debug.getmetatable(v)
  if mt then
    chain(rawget(mt, "__index"))
    chain(rawget(mt, "methods"))
  end
  return out
end

local function lookup(v, key)
  for _, t in ipairs(sources(v)) do
    local x = rawget(t, key)
    if x ~= nil then return x end
  end
  return nil
end

local keywords = {"and", "break", "do", "else", "elseif", "end", "false", "for", "function",
  "goto", "if", "in", "local", "nil", "not", "or", "repeat", "return", "then", "true", "until", "while"}

-- complete("camdyn.un") -> {"camdyn.units"}
function M.complete(text)
  local path, sep, last = text:match("^(.*)([%.:])([%w_]*)$")
  local base
  if path then
    base = _G
    for part in path:gmatch("[^%.:]+") do
      base = lookup(base, part)
      if base == nil then return {} end
    end
  else
    base, sep, last, path = _G, "", text, ""
  end
  local out, seen = {}, {}
  -- camdyn's _internals and metamethods are not for typing, unless asked for
  local hidden = last:sub(1, 1) ~= "_"
  for _, t in ipairs(sources(base)) do
    for name in next, t do
      if type(name) == "string" and not seen[name] and name:sub(1, #last) == last
        and name:match("^[%a_][%w_]*$") and not (hidden and name:sub(1, 1) == "_") then
        seen[name] = true
        out[#out + 1] = path .. sep .. name
      end
    end
  end
  if sep == "" then
    for _, k in ipairs(keywords) do
      if k:sub(1, #last) == last then out[#out + 1] = k end
    end
  end
  table.sort(out)
  return out
end

-- Inside a string: what the call the string is in accepts, found from the
-- text before it without running anything. h:get(" and h:plot{" take the
-- history's channels, res:get(" its columns, res:best(" its measures, a
-- sweep's measure = {" the measure forms; a string on its own, anything.
local channels = internal.channels
local T = internal.types

local function resolve(expr)
  local base = _G
  for part in expr:gmatch("[^%.:]+") do
    base = lookup(base, part)
    if base == nil then return nil end
  end
  return base
end

local function names_of(obj)
  local mt = getmetatable(obj)   -- camdyn's types answer with their protected views
  if mt == T.History then
    -- its own model's channels (a compliant run has more); h:channels is
    -- camdyn's C code, never the user's
    local methods = T.History.methods
    local ok, list = pcall(methods and methods.channels, obj)
    return ok and list or channels
  end
  if mt == T.Series then return rawget(obj, "_order") end
  if mt == T.SweepResult then
    local out = {}
    for _, n in ipairs(rawget(obj, "params") or {}) do out[#out + 1] = n end
    for _, n in ipairs(rawget(obj, "measures") or {}) do out[#out + 1] = n end
    return out, rawget(obj, "measures")
  end
  return nil
end

local function measure_candidates(text)
  local out = {}
  local prefix, rest = text:match("^(%a+:)(.*)$")
  for _, c in ipairs(channels) do
    if prefix then
      if c:sub(1, #rest) == rest then out[#out + 1] = prefix .. c end
    end
  end
  if not prefix then
    for _, m in ipairs(internal.measure_forms) do
      if m:sub(1, #text) == text then out[#out + 1] = m end
    end
  end
  return out
end

local function starting(list, text)
  local out = {}
  for _, c in ipairs(list or {}) do
    if c:sub(1, #text) == text then out[#out + 1] = c end
  end
  return out
end

function M.complete_string(text, before)
  before = (before or ""):sub(1, -2)   -- without the opening quote
  local out
  if before:match("measure%s*=%s*{[^}]*$") then
    out = measure_candidates(text)
  else
    local expr, method = before:match("([%a_][%w_%.:]*)[:%.]([%a_][%w_]*)%s*[%({][^%(%){}]*$")
    local obj = expr and resolve(expr)
    local names, measures = nil, nil
    if obj then names, measures = names_of(obj) end
    if names then
      out = starting((method == "best") and measures or names, text)
    elseif before:match("^%s*$") then
      -- a string on its own: the channels and the measure forms
      out = starting(channels, text)
      for _, m in ipairs(measure_candidates(text)) do out[#out + 1] = m end
    else
      out = {}
    end
  end
  table.sort(out)
  return out
end

---------------------------------------------------------------- long output at the terminal

-- Is this a person at the REPL? stdin and stdout are terminals whose height
-- is known (a pseudo-terminal without a size is a program), and the REPL runs
-- this (repl = true: the REPL's own printing). The program may say so
-- (internal.in_repl, set while its REPL runs); else the call stack does: a
-- REPL entry is a chunk named "=stdin", and its "return <line>" form
-- tail-calls the function, so the chunk's frame is gone and the bottom Lua
-- frame is a tail call. A script's main chunk ("@script.lua"), -e's and a
-- module's are none of these.
function M.interactive(repl)
  if not (internal.isatty(0) and internal.isatty(1) and internal.term_rows()) then return false end
  if repl then return true end
  if internal.in_repl ~= nil then return internal.in_repl == true end
  local main, bottom
  for level = 2, 200 do
    local info = debug.getinfo(level, "St")
    if not info then break end
    if info.what == "main" then main = info.source end
    if info.what ~= "C" then bottom = info end
  end
  if main then return main == "=stdin" end
  return bottom ~= nil and bottom.istailcall == true
end

-- Breaks lines wider than width at spaces, never inside a word (a terminal
-- wraps mid-word: "h:r / anges"); the rest of a line is indented as it was
-- (two more under a list item). A word wider than the width stays whole.
function M.wrap(text, width)
  local out = {}
  for line in (text .. "\n"):gmatch("(.-)\n") do
    if utf8.len(line) and utf8.len(line) > width then
      local lead = line:match("^%s*")
      local cont = lead .. (line:match("^%s*[-*] ") and "  " or "")
      local cur = ""
      for word in line:sub(#lead + 1):gmatch("%S+") do
        local cand = cur == "" and (lead .. word) or (cur .. " " .. word)
        if cur ~= "" and utf8.len(cand) > width then
          out[#out + 1] = cur
          cur = cont .. word
        else
          cur = cand
        end
      end
      out[#out + 1] = cur
    else
      out[#out + 1] = line
    end
  end
  return table.concat(out, "\n")
end

-- A key from the terminal (nil for Ctrl-D).
local function key()
  while true do
    local got, c = internal.wait_key(10)
    if got then return c ~= "\4" and c or nil end
  end
end

-- Writes text a screen at a time (the terminal's height less one, for the
-- prompt): Enter or space for the next, q to stop. chunks, if given, are
-- shown one at a time instead (explain's steps), each paged the same way,
-- with `label(i)` saying what comes next.
function M.page(text, chunks, label)
  local rows = internal.term_rows() or 24
  local width = width()
  local out = io.stdout
  local function prompt(what)
    out:write("\27[7m-- ", what, ": Enter, q to stop --\27[0m")
    out:flush()
    local k = key()
    out:write("\r\27[K")
    out:flush()
    return k ~= nil and k ~= "q" and k ~= "Q" and k ~= "\27"
  end
  -- one chunk, a screen at a time; false if stopped
  local function screens(t)
    local lines = {}
    for l in (M.wrap(t, width) .. "\n"):gmatch("(.-)\n") do lines[#lines + 1] = l end
    local per = math.max(1, rows - 1)
    local i = 1
    while i <= #lines do
      local last = math.min(#lines, i + per - 1)
      out:write(table.concat(lines, "\n", i, last), "\n")
      i = last + 1
      if i <= #lines and not prompt(string.format("more (line %d of %d)", i, #lines)) then return false end
    end
    return true
  end
  chunks = chunks or {text}
  local ok, err = pcall(function()
    for i, c in ipairs(chunks) do
      if not screens(c) then break end
      if i < #chunks and not prompt(label and label(i + 1) or "more") then break end
    end
  end)
  if not ok then
    -- Ctrl-C (the kernel's flag, as lua/sweep.lua tells it) stops the
    -- pager, not the session
    if not internal.interrupt_pending() then error(err, 0) end
    internal.clear_interrupt()
    out:write("\r\27[K")
  end
  out:flush()
end

-- "loaded script.lua: cam, train": the globals a script run with -i defined.
local before
function M.snapshot()
  before = {}
  for k in next, _G do before[k] = true end
end

function M.loaded(script)
  if not before then return end
  local new = {}
  for k in next, _G do
    if not before[k] and type(k) == "string" then new[#new + 1] = k end
  end
  table.sort(new)
  if #new > 0 then io.stdout:write("loaded ", script, ": ", table.concat(new, ", "), "\n") end
end

return M
