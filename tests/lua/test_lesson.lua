-- The guided lessons, non-interactively: every embedded lesson is played
-- through the real REPL (`camdyn --lesson name` with its answers on stdin).
-- For each step the lesson's wrong answers (or `nil`) must get the hint and
-- not advance, and the proposed command must pass; progress must survive a
-- restart in the middle; lesson.list() must say where the student is.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local lesson = internal.lesson
local exe = arg[-1]
if exe and exe:sub(1, 1) ~= "/" and os.getenv("PWD") then exe = os.getenv("PWD") .. "/" .. exe end
T.ok(exe and exe:find("camdyn"), "the test runs under camdyn: " .. tostring(exe))

local function q(s) return "'" .. s:gsub("'", "'\\''") .. "'" end
local tmp = os.tmpname()
os.remove(tmp)
T.ok(internal.mkdirs(tmp .. "/work"), "scratch folder")

local function list_of(v)
  if v == nil then return {} end
  if type(v) == "string" then return {v} end
  return v
end
local function first_line(s) return (lesson.dedent(s):match("^[^\n]*")) end

-- Runs camdyn with the given lines on stdin; returns what it printed.
local function play(args, lines, state)
  local input = tmp .. "/input"
  local f = assert(io.open(input, "w"))
  f:write(table.concat(lines, "\n"), #lines > 0 and "\n" or "")
  f:close()
  local cmd = string.format("cd %s && XDG_STATE_HOME=%s HOME=%s COLUMNS=80 LANG=C.UTF-8 NO_COLOR=1 %s %s < %s 2>&1",
    q(tmp .. "/work"), q(state), q(state), q(exe), args, q(input))
  local p = assert(io.popen(cmd))
  local out = p:read("a")
  local ok = p:close()
  return out, ok
end

-- Splits the output at the echo of each input line ("> line").
local function segments(out, lines)
  local segs, pos = {}, 1
  local start = out:find("> ", 1, true)
  segs[0] = out:sub(1, (start or #out + 1) - 1)
  for i, line in ipairs(lines) do
    local echo = "\n> " .. line .. "\n"
    local a, b = out:find(echo, pos, true)
    if not a and pos == 1 and out:sub(1, #echo - 1) == echo:sub(2) then a, b = 0, #echo - 1 end
    if not a then return segs, "no echo of input " .. i .. ": " .. line end
    if i > 1 then segs[i - 1] = out:sub(pos, a) end
    pos = b + 1
    if i == #lines then segs[i] = out:sub(pos) end
  end
  return segs
end

-- The scripted answers of a lesson from step `from` on: for each step its
-- wrong answers then its proposed command (Enter for a reading step).
local function script(def, from)
  local lines, meta = {}, {}
  for i = from or 1, #def.steps do
    local st = def.steps[i]
    if st.try then
      local wrongs = list_of(st.wrong)
      if #wrongs == 0 and st.check ~= nil then wrongs = {"nil"} end   -- no check: anything that runs passes
      for k, w in ipairs(wrongs) do
        lines[#lines + 1] = w
        meta[#lines] = {step = i, wrong = k}
      end
      lines[#lines + 1] = st.try
    else
      lines[#lines + 1] = ""
    end
    meta[#lines] = {step = i}
  end
  return lines, meta
end

local function header(name, i, n) return string.format("%s · step %d of %d", name, i, n) end

-- Every step: wrong answers get the hint and stay, right ones advance.
local function check_steps(name, def, out, lines, meta)
  local segs, err = segments(out, lines)
  T.ok(not err, name .. ": " .. tostring(err) .. "\n" .. out)
  if err then return end
  local n = #def.steps
  for li, m in ipairs(meta) do
    local seg = segs[li] or ""
    local st = def.steps[m.step]
    local nxt = m.step < n and header(name, m.step + 1, n) or "Lesson complete"
    local where = string.format("%s step %d, input %q:\n%s", name, m.step, lines[li], seg)
    if m.wrong then
      T.ok(seg:find("✗ Not yet", 1, true), "a wrong answer is refused: " .. where)
      local hints = list_of(st.hint)
      if #hints > 0 then
        local h = first_line(hints[math.min(m.wrong, #hints)])
        T.ok(seg:find(h, 1, true), "the hint is shown (" .. h .. "): " .. where)
      end
      T.ok(not seg:find(nxt, 1, true), "a wrong answer does not advance: " .. where)
    else
      T.ok(seg:find(nxt, 1, true), "the right answer advances to " .. nxt .. ": " .. where)
      T.ok(not seg:find("✗", 1, true), "the right answer is not refused: " .. where)
      if st.try then T.ok(seg:find("✓", 1, true), "the right answer is confirmed: " .. where) end
    end
  end
end

---------------------------------------------------------------- each lesson

local names = lesson.names()
T.ok(#names >= 3, "at least three lessons: " .. table.concat(names, ", "))
T.eq(names[1], "basics", "the first lesson is basics")

for _, name in ipairs(names) do
  local def = lesson.load(name)
  -- the texts fit an 80-column terminal (with the two-space indent)
  for i, st in ipairs(def.steps) do
    for _, field in ipairs{"text", "ok"} do
      if st[field] then
        for line in (lesson.dedent(st[field]) .. "\n"):gmatch("(.-)\n") do
          T.ok(utf8.len(line) <= 76, string.format("%s step %d %s fits 80 columns: %s", name, i, field, line))
        end
      end
    end
    if st.try then T.ok(utf8.len(st.try) <= 72, string.format("%s step %d: try fits a line", name, i)) end
    for _, h in ipairs(list_of(st.hint)) do   -- shown as "  hint: ..."
      for line in (lesson.dedent(h) .. "\n"):gmatch("(.-)\n") do
        T.ok(utf8.len(line) <= 72, string.format("%s step %d hint fits 80 columns: %s", name, i, line))
      end
    end
  end
  local state = tmp .. "/state-" .. name
  local lines, meta = script(def)
  local out, ok = play("--lesson " .. name, lines, state)
  T.ok(ok, name .. ": camdyn exits cleanly\n" .. out)
  T.ok(out:find(header(name, 1, #def.steps), 1, true), name .. ": shows step 1")
  T.ok(not out:find("error: lesson", 1, true) and not out:find("stack traceback", 1, true),
    name .. ": no error inside the lesson\n" .. out)
  check_steps(name, def, out, lines, meta)
  local f = io.open(state .. "/camdyn/lessons")
  local saved = f and f:read("a") or ""
  if f then f:close() end
  T.ok(saved:find("^" .. name .. "\t" .. #def.steps .. "\t" .. #def.steps .. "\tdone"), name .. ": saved as done: " .. saved)
end

---------------------------------------------------------------- stop and resume

do
  local def = lesson.load("basics")
  local state = tmp .. "/state-resume"
  local all = script(def)
  -- answer the first six steps, then the input ends (the student leaves)
  local first = {}
  local upto = 6
  for i = 1, upto do
    local st = def.steps[i]
    first[#first + 1] = st.try or ""
  end
  local out = play("--lesson basics", first, state)
  T.ok(out:find(header("basics", upto + 1, #def.steps), 1, true), "the first session reaches step 7")
  local f = io.open(state .. "/camdyn/lessons")
  local saved = f and f:read("a") or ""
  if f then f:close() end
  T.ok(saved:find("^basics\t7\t16\topen\t"), "progress on disk: " .. saved)
  -- a new session: camdyn --lesson (no name) resumes there; the earlier
  -- steps' variables (h from step 6) exist again
  local rest, meta = script(def, upto + 1)
  local out2 = play("--lesson", rest, state)
  T.ok(out2:find("Welcome back: step 7 of 16", 1, true), "the second session resumes at step 7:\n" .. out2)
  T.ok(not out2:find(header("basics", 1, #def.steps), 1, true), "and does not start over")
  check_steps("basics", def, out2, rest, meta)
  -- lesson.list() in a third session says what is done and what is not
  local out3 = play("-i", {"lesson.list()"}, state)
  T.ok(out3:find("basics%s+First steps[^\n]*done"), "list: basics done\n" .. out3)
  T.ok(out3:find("laws%s+Motion laws[^\n]*not started"), "list: laws not started\n" .. out3)
  -- a lesson left in the middle shows its step in the list, and lesson()
  -- resumes the one left open last
  local out4 = play("-i", {"lesson('laws')", "camdyn.laws()", "lesson.stop()", "lesson.list()", "lesson()"}, state)
  T.ok(out4:find("Stopped at step 2 of", 1, true), "stop says where\n" .. out4)
  T.ok(out4:find("laws%s+Motion laws[^\n]*at step 2 of"), "list: laws at step 2\n" .. out4)
  T.ok(out4:find("Welcome back: step 2 of", 1, true), "lesson() resumes laws\n" .. out4)
  local out5 = play("-i", {"lesson.reset('laws')", "lesson.list()"}, state)
  T.ok(out5:find("laws%s+Motion laws[^\n]*not started"), "reset forgets\n" .. out5)
end

---------------------------------------------------------------- commands and errors

do
  local state = tmp .. "/state-commands"
  local out = play("--lesson basics", {"", "lesson.hint()", "lesson.skip()", "lesson.back()", "lesson.again()",
    "error('boom')", "x = (", ")", "lesson.skip()", "", "lesson.stop()", "lesson.hint()", "1 + 1"}, state)
  T.ok(out:find("hint: Type just the word train", 1, true), "lesson.hint() on step 2\n" .. out)
  T.ok(out:find("Skipped. The proposed command was:  train", 1, true), "lesson.skip()")
  local _, n2 = out:gsub("basics · step 2 of 16", "")
  T.ok(n2 >= 3, "back and again show step 2 again (" .. n2 .. " times)")
  T.ok(out:find("error: stdin:1: boom", 1, true), "an error is reported as in the REPL")
  T.ok(out:find("✗ Not yet: that gave an error", 1, true), "and counts as a wrong answer")
  T.ok(out:find("Stopped at step 3 of 16", 1, true), "stop after the error and a skip\n" .. out)
  T.ok(out:find("lesson.hint: no lesson is under way", 1, true), "commands need a lesson")
  T.ok(out:find("\n2\n", 1, true), "the REPL goes on after stop")
  -- unknown lessons and bad lesson files are clear errors
  local bad = play("--lesson nosuch", {}, state)
  T.ok(bad:find("no lesson 'nosuch' (lessons: basics, derivation, laws", 1, true), "unknown lesson\n" .. bad)
  local f = io.open(tmp .. "/work/mine.lua", "w")
  f:write([[return {title = "mine", steps = {{text = "Two and two?", try = "2 + 2", check = {value = 4}}}}]])
  f:close()
  local bad2 = play("--lesson mine.lua", {}, state)
  T.ok(bad2:find("lesson mine: step 1: check.value needs tol or rel", 1, true), "a bad lesson file\n" .. bad2)
end

---------------------------------------------------------------- a teacher's own lesson

do
  -- the example lesson of docs/lessons.md, as a file
  local doc = internal.docs["lessons.md"]
  T.ok(doc ~= nil, "docs/lessons.md is embedded")
  local code = doc and doc:match("```lua\n(.-)```")
  T.ok(code and code:find("return {", 1, true), "docs/lessons.md has an example lesson")
  local f = io.open(tmp .. "/work/springs.lua", "w")
  f:write(code or "")
  f:close()
  local def = lesson.load(tmp .. "/work/springs.lua")
  local lines, meta = script(def)
  local state = tmp .. "/state-teacher"
  local out = play("--lesson springs.lua", lines, state)
  check_steps("springs", def, out, lines, meta)
  local out2 = play("-i", {"lesson.list()"}, state)
  T.ok(out2:find("springs%s+" .. def.title:sub(1, 20):gsub("%p", "%%%0") .. "[^\n]*done"), "a lesson file appears in the list\n" .. out2)
end

os.execute("rm -rf " .. q(tmp))
T.done()
