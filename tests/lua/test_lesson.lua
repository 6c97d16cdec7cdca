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

-- a value that is a function of what the student built: evaluated in the
-- world the lesson's own commands build (its setup and the earlier steps'
-- proposed commands, as a resumed lesson replays them)
local function world(def, upto)
  local G = setmetatable({}, {__index = function(_, k) local v = rawget(_G, k) if v == nil then v = lesson.helpers[k] end return v end})
  if def.setup then assert(load(def.setup, "=setup", "t", G))() end
  for i = 1, upto - 1 do
    local st = def.steps[i]
    -- (not a plot's, nor one that writes a file: this runs in the test's own folder)
    if st.try and not (type(st.check) == "table" and st.check.plot) and not st.try:find("file%s*=") then
      local f = load("return " .. st.try, "=try", "t", G) or load(st.try, "=try", "t", G)
      local p, w = print, io.write
      print, io.write = function() end, function() end
      pcall(f)
      print, io.write = p, w
    end
  end
  return G
end

---------------------------------------------------------------- the lessons' numbers
-- A lesson's check value (lessons/*.lua, check = {value, tol}) is a regression
-- value: the number a build printed when the lesson was written; a lesson that
-- plays through above says camdyn still prints it, not that it is right. Those
-- with a closed form are held to it here, within the lesson's own tolerance
-- (the paper's train: e = 5 mm, k = l2/l1 = 1.5, c = 30 kN/m, b = 8 mm). The
-- compliant lesson's float speed, seating velocity and drop rebound have none
-- and stay regression values (test_compliant*.lua checks their physics).
do
  local U = camdyn.units
  local e, kk, c, b, g = 5 * U.mm, 1.5, 30e3, 8 * U.mm, 9.81
  local B = 0.08 + 4e-5 / 0.03 ^ 2 + 0.1 * kk ^ 2
  local w3 = 3000 * U.rpm
  local function C0(cs) return 0.08 * g - kk * 0.1 * g + kk * cs * (kk * e + b) end
  local function jump(cs) return math.sqrt((C0(cs) + kk ^ 2 * cs * e) / (B * e)) / U.rpm end
  local truth = {
    {"basics", "h:max(\"valve.z\")", 2 * kk * e / U.mm},                    -- the valve's lift, mm
    {"basics", "h:max(\"spring.force\")", c * (2 * kk * e + b)},            -- the spring at full lift
    {"basics", "h:min(\"contact.force\")", B * e * w3 ^ 2 - kk ^ 2 * c * e + C0(c)},   -- N at phi = 0
    {"basics", "train:jump_speed()", jump(c)},
    {"basics", "soft:jump_speed()", jump(15e3)},
    {"derivation", "0.080 + 4.0e-5", B},
    {"derivation", "0.225 / 0.3494", 0.1 * kk ^ 2 / B},
    {"derivation", "0.3494*(-5*mm)", -B * e * w3 ^ 2 + kk ^ 2 * c * e + C0(c)},   -- N at phi = pi
    {"derivation", "train:state(180*deg", -B * e * w3 ^ 2 + kk ^ 2 * c * e + C0(c)},
    {"derivation", "math.sqrt(", jump(c)},
    {"derivation", "train:jump_speed()", jump(c)},
    {"laws", "cyc:svaj", 2 * math.pi * 8 * U.mm / (110 * U.deg) ^ 2 * w3 ^ 2},   -- cycloidal: 2 pi h w^2 / beta^2
    {"float", "0.1244 + 0.100", B},
  }
  for _, tr in ipairs(truth) do
    local def, found = lesson.load(tr[1]), false
    for i, st in ipairs(def.steps) do
      if st.try and st.try:find(tr[2], 1, true) and type(st.check) == "table" and st.check.value then
        found = true
        local v = st.check.value
        if type(v) == "function" then v = v(world(def, i)) end
        T.near(v, tr[3], st.check.tol, string.format("%s step %d (%s): the lesson's number is the closed form's", tr[1], i, st.try))
      end
    end
    T.ok(found, tr[1] .. ": a step checking " .. tr[2] .. " (renamed? update this table)")
  end
end

---------------------------------------------------------------- each lesson

local names = lesson.names()
T.ok(#names >= 3, "at least three lessons: " .. table.concat(names, ", "))
T.eq(names[1], "basics", "the first lesson is basics")

for _, name in ipairs(names) do
  local def = lesson.load(name)
  -- the texts fit an 80-column terminal (with the two-space indent), as
  -- the student sees them (filled in from the lesson's own commands' world)
  local G = world(def, 1)
  for i, st in ipairs(def.steps) do
    for _, field in ipairs{"text", "ok"} do
      if st[field] then
        if field == "ok" and st.try then G = world(def, i + 1) end
        local shown = lesson.render(st[field], G)
        if type(st[field]) == "string" then
          for expr in st[field]:gmatch("{{(.-)}}") do
            local f = load("return " .. expr, "=lesson text", "t", G)
            local ok, v = false, nil
            if f then ok, v = pcall(f) end
            T.ok(ok and v ~= nil, string.format("%s step %d %s: {{%s}} fills in (%s)", name, i, field, expr, tostring(v)))
          end
        end
        T.ok(shown ~= "", string.format("%s step %d %s is text", name, i, field))
        for line in (lesson.dedent(shown) .. "\n"):gmatch("(.-)\n") do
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

---------------------------------------------------------------- damaged progress, names that are not UTF-8

-- issue 20.12: a damaged progress file (a 20-digit number, a cut line, junk)
-- is read leniently: the bad lines are skipped and reported once, the rest
-- kept; lesson.list() and lesson starts work, and the next save drops them.
do
  local state = tmp .. "/state-damaged"
  T.ok(internal.mkdirs(state .. "/camdyn"), "state folder")
  local f = io.open(state .. "/camdyn/lessons", "w")
  f:write("basics\t99999999999999999999\t16\topen\t1700000000\t\n",
    "laws\t3\t99999999999999999999\topen\t1700000000\t\n",
    "derivation\t2\t11\topen\t1700000000\t\n",
    "float\t2\t17\topen\t99999999999999999999\t\n",
    "garbage line\n", "basi")
  f:close()
  local out = play("-i", {"lesson.list()", "lesson.list()"}, state)
  T.ok(not out:find("lua/lesson.lua", 1, true) and not out:find("error", 1, true), "no error\n" .. out)
  T.ok(out:find("derivation%s+Derivation[^\n]*at step 2 of 11"), "the good line is kept\n" .. out)
  T.ok(out:find("basics%s+First steps[^\n]*not started"), "the damaged one is skipped\n" .. out)
  local _, reports = out:gsub("lesson progress: lines 1, 2, 4, 5, 6 of [^\n]* are damaged and skipped", "")
  T.eq(reports, 1, "reported once, with the lines\n" .. out)
  local out2 = play("--lesson basics", {"", "train", "lesson.stop()"}, state)
  T.ok(out2:find("basics · step 1 of 16", 1, true) and out2:find("Stopped at step 3 of 16", 1, true),
    "a lesson starts and saves\n" .. out2)
  local g = io.open(state .. "/camdyn/lessons")
  local saved = g:read("a")
  g:close()
  T.ok(saved:find("^basics\t3\t16\topen\t%d+\t\nderivation\t2\t11\topen\t1700000000\t\n$"),
    "the next save writes only good lines: " .. saved)
  T.eq(internal.lesson.read_progress == nil, false, "read_progress is there for tests")
end

-- issue 20.13: a teacher's lesson whose title is not UTF-8, in a file whose
-- name is not UTF-8: it starts, lesson.list() lists it, no error points into lua/
do
  local state = tmp .. "/state-latin1"
  local name = "le\xe7on.lua"   -- "leçon" in Latin-1
  local f = io.open(tmp .. "/work/" .. name, "w")
  f:write('return {title = "Une le\xe7on de ressorts", steps = {{text = "Deux et deux ?", try = "2 + 2", '
    .. 'check = {value = 4, tol = 0}}}}\n')
  f:close()
  local out = play("-i", {"lesson('le\\231on.lua')", "lesson.list()", "2 + 2", "lesson.list()"}, state)
  T.ok(not out:find("lua/lesson.lua", 1, true) and not out:find("error", 1, true), "no error\n" .. out)
  T.ok(out:find("camdyn lesson: Une le?on de ressorts", 1, true), "the title shown, its bad byte as ?\n" .. out)
  T.ok(out:find("le?on · step 1 of 1", 1, true), "the lesson's name too\n" .. out)
  T.ok(out:find("le%?on%s+Une le%?on de ressorts[^\n]*now: step 1 of 1"), "lesson.list() lists it\n" .. out)
  T.ok(out:find("le?on · done", 1, true), "and it can be finished\n" .. out)
  T.ok(out:find("le%?on%s+Une le%?on de ressorts[^\n]*done"), "the list says so\n" .. out)
end

---------------------------------------------------------------- what the student ran (issue 19.15)

-- basics run at 4000 rpm instead of 3000: the later steps say 4000 and check
-- the student's own run against the contact force's closed form at 4000 rpm
do
  local def = lesson.load("basics")
  local lines = {}
  for i = 1, 11 do
    local st = def.steps[i]
    local cmd = st.try or ""
    if i == 6 then cmd = "h = train:run{speed = 4000*rpm, revolutions = 2}" end
    lines[#lines + 1] = cmd
  end
  local out = play("--lesson basics", lines, tmp .. "/state-4000")
  T.ok(out:find("note: You ran at 4000 rpm, not 3000: the steps below use your run.", 1, true), "step 6 notes it\n" .. out)
  T.ok(out:find("keeps the tappet on the cam at 4000 rpm.", 1, true), "step 7 says 4000 rpm\n" .. out)
  T.ok(not out:find("at 3000 rpm", 1, true), "nothing says 3000 rpm\n" .. out)
  T.ok(out:find("smallest value in your run h\n  (at 4000 rpm)", 1, true), "step 11 asks about 4000 rpm\n" .. out)
  -- N(0) = B e w^2 - k^2 c e + m3 g - k m5 g + k c (k e + b) = 665.9 N at 4000 rpm
  local U = camdyn.units
  local B, e, kk, c, b, g = 0.08 + 4e-5 / 0.03 ^ 2 + 0.1 * 1.5 ^ 2, 5 * U.mm, 1.5, 30e3, 8 * U.mm, 9.81
  local w = 4000 * U.rpm
  local N = B * e * w ^ 2 - kk ^ 2 * c * e + 0.08 * g - kk * 0.1 * g + kk * c * (kk * e + b)
  T.near(N, 665.9, 0.05, "the closed form")
  local seg = out:match("> h:min%(\"contact.force\"%)\n(.-)\n> ") or out:match("> h:min%(\"contact.force\"%)\n(.*)$") or ""
  T.ok(seg:find("✓ About 666 N, at φ = 0°", 1, true), "the student's answer is right for their run:\n" .. seg)
end

-- the float lesson takes a train of the student's own (a soft link): it says
-- the lesson's numbers will differ, then reads and checks the student's train
do
  local lines = {"", "ct = train:compliant{link = {stiffness = 1e6}}", "ct", "0.1244 + 0.100 * 1.5^2", "ct:float_speed{} / rpm"}
  local out = play("--lesson float", lines, tmp .. "/state-soft")
  T.ok(out:find("note: You gave ct options of your own: the numbers this lesson quotes are", 1, true),
    "step 2 says the numbers will differ\n" .. out)
  T.ok(out:find("100 g valve on a 1e6 N/m link", 1, true) and out:find("505.2", 1, true),
    "step 3 reads the student's train: its link and its valve-open mode (505 Hz)\n" .. out)
  local fs = out:match("> ct:float_speed{} / rpm\n([%d.]+)\n")
  T.ok(fs ~= nil, "the student's float speed printed\n" .. out)
  local seg = out:match("> ct:float_speed{} / rpm\n(.*)$") or ""
  T.ok(seg:find("✓", 1, true) and not seg:find("✗", 1, true), "and accepted for their train\n" .. seg)
  T.ok(fs and math.abs(tonumber(fs) - 6614.7) > 100, "it is not the default's 6614.7 rpm: " .. tostring(fs))
end

os.execute("rm -rf " .. q(tmp))
T.done()
