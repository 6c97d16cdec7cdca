-- camdyn.lesson: guided lessons in the REPL, in the spirit of vimtutor and R's
-- swirl. A lesson is a Lua file that returns a table of steps (lessons/*.lua,
-- embedded in the binary; docs/lessons.md says how to write one). Each step
-- explains, proposes a command, and checks what the student typed: the REPL
-- calls camdyn.repl.on_entry after every entry, so a lesson runs inside the
-- ordinary REPL (history, completion, Ctrl-C, errors) and never has a loop of
-- its own. Progress lives in $XDG_STATE_HOME/camdyn/lessons.
local camdyn, internal = ...
local repl = require("camdyn.repl")
local plot = require("camdyn.plot")
local draw = require("camdyn.draw")
local M = {}

local cur = nil          -- the lesson under way: {def, name, step, wrong, before, plots}

---------------------------------------------------------------- output

local function out(...)
  io.stdout:write(...)
  io.stdout:flush()
end

local function columns() return math.min(plot.columns(), 80) - 1 end

-- Text as it can be shown and measured: bytes that are not UTF-8 (a
-- teacher's title or file name in Latin-1, say) become "?", so utf8.len and
-- the terminal never meet them.
local function text_of(s)
  s = tostring(s)
  local out, pos = {}, 1
  while pos <= #s do
    local n, bad = utf8.len(s, pos)
    if n then out[#out + 1] = s:sub(pos) break end
    out[#out + 1] = s:sub(pos, bad - 1) .. "?"
    pos = bad + 1
  end
  return table.concat(out)
end
local function rule_char() return plot.utf8_locale() and "─" or "-" end

-- Removes the indentation every line shares, and blank lines at both ends.
local function dedent(text)
  local lines, common = {}, nil
  for line in (text .. "\n"):gmatch("(.-)\n") do
    lines[#lines + 1] = line
    if line:match("%S") then
      local ind = #line:match("^ *")
      if not common or ind < common then common = ind end
    end
  end
  while #lines > 0 and not lines[1]:match("%S") do table.remove(lines, 1) end
  while #lines > 0 and not lines[#lines]:match("%S") do table.remove(lines) end
  for i, l in ipairs(lines) do lines[i] = l:sub((common or 0) + 1):gsub("%s+$", "") end
  return table.concat(lines, "\n")
end

local function indent(text, by)
  return (by .. text:gsub("\n", "\n" .. by)):gsub("\n" .. by .. "\n", "\n\n"):gsub(by .. "$", "")
end

---------------------------------------------------------------- what the student ran

-- A lesson's texts and checks may use what the student actually built (the
-- run they made at 4000 rpm, the train they changed): a text is a string
-- whose {{expr}} are filled in from the student's globals, or a function of
-- them; a check's value may be a function of them too. The helpers: num(v
-- [, digits]) as summaries print numbers, rpm_of(h) a history's speed in rpm,
-- default(ct) whether a compliant train has no options of its own, sci(v)
-- a stiffness as 1e8.
local helpers = {
  num = function(v, d) return internal.fmt.num(v, d or 4) end,
  rpm_of = function(h) local i = h:info() return i.speed and i.speed / camdyn.units.rpm end,
  default = function(ct) local ok, p = pcall(ct.params, ct) return ok and type(p) == "table" and next(p) == nil end,
  -- 1e8, 2e7, 2.5e7: a stiffness as the lessons write it
  sci = function(v)
    if not (v > 0) or v == math.huge then return tostring(v) end
    local e = math.floor(math.log(v, 10) + 1e-12)
    return (string.format("%.2g", v / 10 ^ e):gsub("%.0$", "")) .. "e" .. e
  end,
}
local function student() return setmetatable({}, {__index = function(_, k)
  local v = rawget(_G, k)
  if v == nil then v = helpers[k] end
  return v
end}) end

-- The text shown: t(student) for a function, else t with {{expr}} filled in
-- (a number as summaries print it; "?" where the expression fails).
local function render(t, env)
  env = env or student()
  if type(t) == "function" then
    local ok, v = pcall(t, env)
    return ok and type(v) == "string" and v or ""
  end
  if type(t) ~= "string" then return t end
  return (t:gsub("{{(.-)}}", function(expr)
    local f = load("return " .. expr, "=lesson text", "t", env)
    local ok, v = false, nil
    if f then ok, v = pcall(f) end
    if not ok or v == nil then return "?" end
    if type(v) == "number" then return internal.fmt.num(v, 4) end
    return tostring(v)
  end))
end

---------------------------------------------------------------- the catalogue

-- "01-basics.lua" -> "basics" (as text that can be shown: see text_of)
local function name_of_file(file)
  return text_of((file:gsub("%.lua$", ""):gsub("^%d+[-_]", "")))
end

-- The embedded lessons in their files' order: {{name, file, source}, ...}.
local function catalogue()
  local files = {}
  for file in pairs(internal.lessons or {}) do files[#files + 1] = file end
  table.sort(files)
  local list = {}
  for _, file in ipairs(files) do
    list[#list + 1] = {name = name_of_file(file), file = file, source = internal.lessons[file]}
  end
  return list
end

local kinds = {"train", "history", "cam", "series", "law", "sweep", "number", "string", "table",
  "function", "boolean"}
local kind_set = {}
for _, k in ipairs(kinds) do kind_set[k] = true end

-- What a value is, in the words of the lessons' `type` check.
local function kind(v)
  local T = internal.types
  local mt = getmetatable(v)
  if mt ~= nil then
    if mt == T.Train then return "train" elseif mt == T.History then return "history"
    elseif mt == T.Cam then return "cam" elseif mt == T.Law then return "law"
    elseif mt == T.Series then return "series" elseif mt == T.SweepResult then return "sweep" end
  end
  return type(v)
end

-- Checks a lesson's table; errors name the lesson, the step and the field.
local function validate(def, where)
  local function bad(msg, ...) error(string.format("lesson %s: " .. msg, where, ...), 0) end
  if type(def) ~= "table" then bad("the file must return a table {title = ..., steps = {...}} (got %s)", type(def)) end
  if type(def.title) ~= "string" then bad("title must be a string") end
  def.title = text_of(def.title)
  if def.setup ~= nil and type(def.setup) ~= "string" and type(def.setup) ~= "function" then
    bad("setup must be Lua code (a string) or a function")
  end
  if type(def.steps) ~= "table" or #def.steps == 0 then bad("steps must be a non-empty list") end
  for i, st in ipairs(def.steps) do
    if type(st) ~= "table" then bad("step %d must be a table", i) end
    if type(st.text) ~= "string" and type(st.text) ~= "function" then
      bad("step %d: text must be a string (or a function of the student's globals)", i)
    end
    if st.try ~= nil and type(st.try) ~= "string" then bad("step %d: try must be a command (a string)", i) end
    for _, f in ipairs{"hint", "wrong"} do
      local v = st[f]
      if v ~= nil and type(v) ~= "string" and type(v) ~= "table" then
        bad("step %d: %s must be a string or a list of strings", i, f)
      end
    end
    if st.ok ~= nil and type(st.ok) ~= "string" and type(st.ok) ~= "function" then
      bad("step %d: ok must be a string (or a function of the student's globals)", i)
    end
    if st.note ~= nil and type(st.note) ~= "function" then
      bad("step %d: note must be a function of the student's globals (giving a text or nil)", i)
    end
    local c = st.check
    if c ~= nil and type(c) ~= "table" and type(c) ~= "function" then
      bad("step %d: check must be a table or a function", i)
    end
    if c ~= nil and st.try == nil then bad("step %d: a step with a check proposes a command (try = ...)", i) end
    if type(c) == "table" then
      for key in pairs(c) do
        if not ({value = true, tol = true, rel = true, type = true, global = true, plot = true, test = true})[key] then
          bad("step %d: unknown check '%s' (allowed: global, plot, rel, test, tol, type, value)", i, tostring(key))
        end
      end
      if c.value ~= nil and type(c.value) ~= "number" and type(c.value) ~= "function" then
        bad("step %d: check.value must be a number (or a function of the student's globals)", i)
      end
      if c.value ~= nil and c.tol == nil and c.rel == nil then bad("step %d: check.value needs tol or rel", i) end
      if c.type ~= nil and not kind_set[c.type] then
        bad("step %d: check.type must be one of %s (got %s)", i, table.concat(kinds, ", "), tostring(c.type))
      end
      if c.global ~= nil and type(c.global) ~= "string" then bad("step %d: check.global must be a name", i) end
      if c.plot ~= nil and c.plot ~= true and type(c.plot) ~= "string" then
        bad("step %d: check.plot must be true or a channel name", i)
      end
      if c.test ~= nil and type(c.test) ~= "function" then bad("step %d: check.test must be a function", i) end
    end
  end
  return def
end

-- A lesson by name (an embedded one) or by path (a teacher's file).
local function load_def(name)
  if type(name) ~= "string" or name == "" then
    error("lesson: give a lesson's name, e.g. lesson(\"basics\"); lesson.list() shows them", 0)
  end
  for _, e in ipairs(catalogue()) do
    if e.name == name or e.file == name then
      local chunk, err = load(e.source, "@lessons/" .. e.file, "t")
      if not chunk then error("lesson " .. e.name .. ": " .. err, 0) end
      return validate(chunk(), e.name), e.name, nil
    end
  end
  if name:find("/") or name:match("%.lua$") then
    local chunk, err = loadfile(name, "t")
    if not chunk then error("lesson: cannot load '" .. text_of(name) .. "': " .. text_of(err), 0) end
    local short = name_of_file(name:match("[^/]*$"))
    local full = name
    if name:sub(1, 1) ~= "/" and os.getenv("PWD") then full = os.getenv("PWD") .. "/" .. name end
    return validate(chunk(), short), short, full
  end
  local names = {}
  for _, e in ipairs(catalogue()) do names[#names + 1] = e.name end
  error(string.format("lesson: no lesson '%s' (lessons: %s; or a file: lesson(\"my.lua\"))", text_of(name),
    table.concat(names, ", ")), 0)
end

---------------------------------------------------------------- progress

local function state_dir()
  local s = os.getenv("XDG_STATE_HOME")
  if s and s:sub(1, 1) == "/" then return s .. "/camdyn" end
  local home = os.getenv("HOME")
  if home and home ~= "" then return home .. "/.local/state/camdyn" end
  return nil
end

local function progress_file()
  local d = state_dir()
  return d and (d .. "/lessons")
end

-- A field of the progress file as a whole number from lo to hi, or nil:
-- digits only, never a float (a 20-digit step is damage, not a step).
local function whole(digits, lo, hi)
  local v = #digits <= 15 and math.tointeger(tonumber(digits)) or nil
  return v and v >= lo and v <= hi and v or nil
end

local warned = {}   -- damaged progress files already reported, by path and content

-- {name = {step = k, total = n, done = bool, time = t, path = p}}. Read
-- leniently: a line that is not a lesson's progress (hand-edited, cut short,
-- a step past its lesson's end, a name that is not UTF-8) is skipped and reported once; the
-- next save writes the file without it. Never an error.
local function read_progress()
  local t = {}
  local path = progress_file()
  local f = path and io.open(path)
  if not f then return t end
  local text = f:read("a") or ""
  f:close()
  local bad = {}
  local n = 0
  for line in text:gmatch("[^\n]+") do
    n = n + 1
    local name, step, total, done, time, file = line:match("^([^\t]+)\t(%d+)\t(%d+)\t(%a+)\t(%d+)\t?(.*)$")
    step, total, time = step and whole(step, 1, 1e6), total and whole(total, 1, 1e6), time and whole(time, 0, 1e13)
    if name and step and total and time and step <= total and (done == "done" or done == "open")
        and utf8.len(name) then
      t[name] = {step = step, total = total, done = done == "done", time = time, path = file ~= "" and file or nil}
    else
      bad[#bad + 1] = n
    end
  end
  if #bad > 0 and not warned[path .. "\0" .. text] then
    warned[path .. "\0" .. text] = true
    out(string.format("  (lesson progress: %s %s of %s %s damaged and skipped; the rest is kept)\n",
      #bad == 1 and "line" or "lines", table.concat(bad, ", ", 1, math.min(#bad, 8)) .. (#bad > 8 and ", ..." or ""),
      text_of(path), #bad == 1 and "is" or "are"))
  end
  return t
end

-- Written at every step, atomically; a failure is a warning, never fatal.
local function save_progress(name, step, total, done, path)
  local file = progress_file()
  if not file then return end
  local all = read_progress()
  local prev = all[name]
  all[name] = {step = step, total = total, done = done or (prev and prev.done) or false, time = os.time(),
    path = path}
  local ok, err = internal.mkdirs(state_dir())
  if not ok then out("  (progress not saved: ", err, ")\n") return end
  local names = {}
  for n in pairs(all) do names[#names + 1] = n end
  table.sort(names)
  local lines = {}
  for _, n in ipairs(names) do
    local p = all[n]
    lines[#lines + 1] = string.format("%s\t%d\t%d\t%s\t%d\t%s", n, p.step, p.total, p.done and "done" or "open",
      p.time or 0, p.path or "")
  end
  local okw, werr = pcall(plot.write_atomic, file, table.concat(lines, "\n") .. "\n", "lesson")
  if not okw then out("  (progress not saved: ", tostring(werr), ")\n") end
end

---------------------------------------------------------------- running code quietly

local function compile(code, name)
  local f = load("return " .. code .. ";", name, "t")
  if f then return f end
  return load(code, name, "t")
end

-- Runs f with the output suppressed (setup and the replay of earlier steps).
local function quietly(f)
  local p, w, so = print, io.write, io.stdout
  local sink = setmetatable({}, {__index = function() return function(self) return self end end})
  print, io.write, io.stdout = function() end, function() return sink end, sink
  local ok, err = pcall(f)
  print, io.write, io.stdout = p, w, so
  return ok, err
end

local function run_setup(def)
  if def.setup == nil then return true end
  local f = type(def.setup) == "function" and def.setup or compile(def.setup, "=lesson setup")
  if not f then return false, "setup does not compile" end
  return quietly(f)
end

---------------------------------------------------------------- plots seen

-- While a lesson runs, plots and drawings are noted, so a step can ask for one.
local saved_emit, saved_render, saved_svg

local function watch_plots(on)
  if on and not saved_emit then
    saved_emit, saved_render, saved_svg = plot.emit, draw.render, draw.svg
    plot.emit = function(data, opts, fname)
      local r = table.pack(saved_emit(data, opts, fname))
      if cur then
        local names = {}
        for _, pan in ipairs(data.panels or {}) do
          for _, c in ipairs(pan.curves or {}) do names[c.name] = true end
        end
        cur.plots[#cur.plots + 1] = {what = fname, channels = names, file = opts.file}
      end
      return table.unpack(r, 1, r.n)
    end
    draw.render = function(...)
      local r = table.pack(saved_render(...))
      if cur then cur.plots[#cur.plots + 1] = {what = "drawing", channels = {}} end
      return table.unpack(r, 1, r.n)
    end
    draw.svg = function(...)
      local r = table.pack(saved_svg(...))
      if cur then cur.plots[#cur.plots + 1] = {what = "drawing", channels = {}, file = true} end
      return table.unpack(r, 1, r.n)
    end
  elseif not on and saved_emit then
    plot.emit, draw.render, draw.svg = saved_emit, saved_render, saved_svg
    saved_emit, saved_render, saved_svg = nil, nil, nil
  end
end

---------------------------------------------------------------- showing a step

local function header(text)
  local w = columns()
  local r = rule_char()
  local n = math.max(3, w - utf8.len(text) - 5)
  return string.rep(r, 3) .. " " .. text .. " " .. string.rep(r, n)
end

local function list_of(v)
  if v == nil then return {} end
  if type(v) == "string" then return {v} end
  return v
end

local function show_step()
  local def, i = cur.def, cur.step
  local st = def.steps[i]
  out("\n", header(string.format("%s · step %d of %d", cur.name, i, #def.steps)), "\n")
  out(indent(dedent(render(st.text)), "  "), "\n")
  if st.try then
    out("\n  try:  ", (st.try:gsub("\n", "\n        ")), "\n")
  else
    out("\n  (press Enter to go on)\n")
  end
  cur.wrong = 0
  cur.plots = {}
  local c = st.check
  cur.before = type(c) == "table" and c.global and rawget(_G, c.global) or nil
end

local function finish()
  local def, name = cur.def, cur.name
  save_progress(name, #def.steps, #def.steps, true, cur.path)
  out("\n", header(name .. " · done"), "\n")
  if def.finish then out(indent(dedent(render(def.finish)), "  "), "\n") end
  local next_one
  local progress = read_progress()
  local after = false
  for _, e in ipairs(catalogue()) do
    if after and not (progress[e.name] and progress[e.name].done) then next_one = e.name break end
    if e.name == name then after = true end
  end
  out("\n  Lesson complete: your progress is saved.",
    next_one and ("  Next: lesson(\"" .. next_one .. "\")") or "", "\n")
  out("  lesson.list() shows every lesson; the REPL is yours again.\n")
  cur = nil
  repl.on_entry = nil
  watch_plots(false)
end

local function go_to(i)
  if i > #cur.def.steps then return finish() end
  cur.step = math.max(1, i)
  save_progress(cur.name, cur.step, #cur.def.steps, false, cur.path)
  show_step()
end

---------------------------------------------------------------- checking an entry

local function fmtv(v)
  if type(v) == "number" then return internal.fmt.num(v, 6) end
  if type(v) == "string" then return string.format("%q", v) end
  local k = kind(v)
  if k ~= type(v) then return "a " .. k end
  return tostring(v)
end

-- The value a check looks at: check.global, else what the entry returned,
-- else the global the entry assigned (`x = ...`).
local function subject(c, r)
  if type(c) == "table" and c.global then return rawget(_G, c.global), c.global end
  if r.values.n >= 1 then return r.values[1], nil end
  local assigned = r.chunk:match("^%s*([%a_][%w_]*)%s*=[^=]")
  if assigned then return rawget(_G, assigned), assigned end
  return nil, nil
end

-- true, or false and why (in words for the student).
local function passes(st, r)
  local c = st.check
  if not r.ok then return false, "that gave an error" end
  if c == nil then return true end
  if type(c) == "function" then
    local v = subject(nil, r)
    r.value = v
    local ok, why = c(r)
    if ok then return true end
    return false, why
  end
  local v, name = subject(c, r)
  if c.global then
    if v == nil then return false, c.global .. " is not set yet" end
    if rawequal(v, cur.before) and not (r.values.n >= 1 and rawequal(r.values[1], v)) then
      return false, c.global .. " is still what it was"
    end
  end
  if c.plot then
    local seen = false
    for _, p in ipairs(cur.plots) do
      if c.plot == true or p.channels[c.plot] then seen = true end
    end
    if not seen then
      return false, c.plot == true and "no plot was drawn" or ("no plot of " .. c.plot .. " was drawn")
    end
  end
  if c.type then
    if v == nil and r.values.n == 0 and not name then return false, "that gave no value to look at" end
    if kind(v) ~= c.type then return false, "that is " .. fmtv(v) .. ", not a " .. c.type end
  end
  if c.value then
    if type(v) ~= "number" then
      if v == nil and r.values.n == 0 and not name then return false, "that gave no value to look at" end
      return false, "that is " .. fmtv(v) .. ", not a number"
    end
    local want = c.value
    if type(want) == "function" then
      local ok, w = pcall(want, student())
      if not ok or type(w) ~= "number" then
        return false, "the lesson cannot compute the answer for what you built (" .. tostring(w) .. ")"
      end
      want = w
    end
    local tol = c.tol or math.abs(want) * c.rel
    if not (math.abs(v - want) <= tol) then return false, "you got " .. fmtv(v) end
  end
  if c.test then
    local ok, why = c.test(v, r)
    if not ok then return false, why end
  end
  return true
end

-- lesson(), lesson.hint() ... are commands to the lesson, not answers.
local function is_control(chunk)
  return chunk:match("^%s*lesson%f[^%w_]") ~= nil or chunk:match("^%s*camdyn%.lesson%f[^%w_]") ~= nil
end

local function on_entry(chunk, ok, res)
  if not cur then repl.on_entry = nil return end
  if is_control(chunk) then cur.plots = {} return end
  local st = cur.def.steps[cur.step]
  if chunk == "" then
    if st.try == nil then return go_to(cur.step + 1) end
    out("  try:  ", st.try, "\n  (or lesson.hint(), lesson.skip(), lesson.stop())\n")
    return
  end
  if st.try == nil then   -- a reading step: anything typed is the student's own; Enter goes on
    cur.plots = {}
    return
  end
  local r = {chunk = chunk, ok = ok, values = ok and res or {n = 0}, error = not ok and res or nil,
    plots = cur.plots}
  local good, why = passes(st, r)
  cur.plots = {}
  if good then
    out("  ✓ ", st.ok and dedent(render(st.ok)):gsub("\n", "\n    ") or "Right.", "\n")
    if st.note then
      local note = render(st.note)
      if note ~= "" then out("  note: ", (dedent(note):gsub("\n", "\n        ")), "\n") end
    end
    return go_to(cur.step + 1)
  end
  cur.wrong = cur.wrong + 1
  local c = st.check
  if type(c) == "table" and c.global then cur.before = rawget(_G, c.global) end
  local hints = list_of(st.hint)
  out("  ✗ Not yet", why and (": " .. why) or "", ".\n")
  if #hints > 0 then
    local h = hints[math.min(cur.wrong, #hints)]
    out("  hint: ", (dedent(render(h)):gsub("\n", "\n        ")), "\n")
  end
  if cur.wrong >= 3 then
    out("  The proposed command is:  ", st.try, "\n  (lesson.skip() moves on)\n")
  end
end

---------------------------------------------------------------- starting

local function begin(def, name, path, at)
  if cur then save_progress(cur.name, cur.step, #cur.def.steps, false, cur.path) end
  cur = {def = def, name = name, path = path, step = 1, wrong = 0, plots = {}}
  repl.on_entry = on_entry
  watch_plots(true)
  local ok, err = run_setup(def)
  if not ok then
    cur = nil
    repl.on_entry = nil
    watch_plots(false)
    error("lesson " .. name .. ": setup failed: " .. tostring(err), 0)
  end
  local n = #def.steps
  if at and at > 1 and at <= n then
    -- the earlier steps' commands again, so what they built exists
    for i = 1, at - 1 do
      local st = def.steps[i]
      local c = st.check
      if st.try and st.replay ~= false and not (type(c) == "table" and c.plot) then
        local f = compile(st.try, "=lesson")
        if f then quietly(f) end
      end
    end
    cur.plots = {}
    out(string.format("\ncamdyn lesson: %s\n  Welcome back: step %d of %d (the earlier steps' commands were run\n"
      .. "  again for you). lesson.back() goes back a step, lesson.stop() stops.\n", def.title, at, n))
    cur.step = at
    save_progress(name, at, n, false, path)
    show_step()
    return
  end
  out(string.format("\ncamdyn lesson: %s\n  %d steps%s.\n", def.title, n,
    def.minutes and string.format(", about %d minutes", def.minutes) or ""))
  out("  Read each step, then type the command after 'try:' (or your own variant)\n"
    .. "  and press Enter; I check the result. lesson.hint() gives a hint,\n"
    .. "  lesson.skip() skips a step, lesson.back() goes back, lesson.stop() stops.\n"
    .. "  Your progress is saved: `camdyn --lesson` or lesson() resumes.\n")
  go_to(1)
end

-- lesson("name"): starts (or resumes) that lesson; lesson(): resumes the
-- last lesson left open, else starts the first one not done.
function M.start(name)
  if name == nil then
    local progress = read_progress()
    local best
    for n, p in pairs(progress) do
      if not p.done and (not best or p.time > progress[best].time) then best = n end
    end
    if best then
      name = progress[best].path or best
    else
      for _, e in ipairs(catalogue()) do
        if not (progress[e.name] and progress[e.name].done) then name = e.name break end
      end
      if not name then
        out("  Every lesson is done. lesson(\"name\") takes one again; lesson.list() lists them.\n")
        return
      end
    end
  end
  local def, short, path = load_def(name)
  local p = read_progress()[short]
  local at = (p and not p.done) and p.step or 1
  begin(def, short, path, at)
end

local function need(fname)
  if not cur then
    error("lesson." .. fname .. ": no lesson is under way (lesson() starts one; lesson.list() lists them)", 0)
  end
end

function M.hint()
  need("hint")
  local st = cur.def.steps[cur.step]
  local hints = list_of(st.hint)
  if #hints == 0 then
    out("  No hint for this step", st.try and (": the proposed command is  " .. st.try) or "", "\n")
    return
  end
  cur.wrong = cur.wrong + 1
  out("  hint: ", (dedent(render(hints[math.min(cur.wrong, #hints)])):gsub("\n", "\n        ")), "\n")
end

function M.skip()
  need("skip")
  if cur.def.steps[cur.step].try then out("  Skipped. The proposed command was:  ", cur.def.steps[cur.step].try, "\n") end
  go_to(cur.step + 1)
end

function M.back()
  need("back")
  go_to(cur.step - 1)
end

function M.again()
  need("again")
  show_step()
end

function M.stop()
  need("stop")
  save_progress(cur.name, cur.step, #cur.def.steps, false, cur.path)
  out(string.format("  Stopped at step %d of %d of %s; lesson() resumes here.\n", cur.step, #cur.def.steps, cur.name))
  cur = nil
  repl.on_entry = nil
  watch_plots(false)
end

-- lesson.reset("name") forgets that lesson's progress; lesson.reset() all.
function M.reset(name)
  local file = progress_file()
  if not file then return end
  if name == nil then
    os.remove(file)
    out("  Progress of every lesson forgotten.\n")
    return
  end
  local all = read_progress()
  all[name] = nil
  os.remove(file)
  for n, p in pairs(all) do save_progress(n, p.step, p.total, p.done, p.path) end
  out("  Progress of ", name, " forgotten.\n")
end

-- The lessons, and where the student is in each.
function M.list()
  local progress = read_progress()
  out("  lessons (lesson(\"name\") starts or resumes one):\n")
  local function row(name, title, minutes, p)
    local where = not p and "not started" or p.done and "done"
      or string.format("at step %d of %d", p.step, p.total)
    if cur and cur.name == name then where = string.format("now: step %d of %d", cur.step, #cur.def.steps) end
    local t = text_of(title)
    if utf8.len(t) > 38 then t = t:sub(1, utf8.offset(t, 37) - 1) .. "…" end
    out(string.format("    %-12s %s%s %6s  %s\n", text_of(name), t, string.rep(" ", 38 - utf8.len(t)),
      minutes and (minutes .. " min") or "", where))
  end
  local shown = {}
  for _, e in ipairs(catalogue()) do
    local ok, def = pcall(load_def, e.name)
    row(e.name, ok and def.title or "(does not load)", ok and def.minutes, progress[e.name])
    shown[e.name] = true
  end
  for name, p in pairs(progress) do
    if not shown[name] and p.path then
      local ok, def = pcall(load_def, p.path)
      row(name, ok and def.title or ("(does not load: " .. text_of(p.path) .. ")"), ok and def.minutes, p)
    end
  end
  local file = progress_file()
  if file then out("  progress: ", file, "\n") end
end

-- The lesson under way: name, step, total (for tests and prompts).
local function status()
  if not cur then return nil end
  return {name = cur.name, step = cur.step, total = #cur.def.steps}
end

-- The names of the embedded lessons, in order.
local function names()
  local t = {}
  for _, e in ipairs(catalogue()) do t[#t + 1] = e.name end
  return t
end

-- For the tests: internal.lesson, never in camdyn.lesson.
internal.lesson = {dedent = dedent, kind = kind, load = load_def, read_progress = read_progress,
  on_entry = on_entry, validate = validate, catalogue = catalogue, progress_file = progress_file,
  status = status, names = names, helpers = helpers, render = render}

-- lesson(), lesson.list(): camdyn.lesson, the program's global `lesson`.
camdyn.lesson = setmetatable(M, {__call = function(_, name) return M.start(name) end})
return camdyn.lesson
