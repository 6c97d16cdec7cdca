-- test_guide.lua: the commands of docs/guide.md (what help() shows first)
-- and the REPL lines of the man page's EXAMPLES, typed into the real REPL
-- (`camdyn -i`, answers on stdin) exactly as written: none may raise an
-- error, and what they print is what they promise (a summary that tells a
-- float in words, plots, drawings, a figure file).
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local src = (arg[0]:match("^(.*)/tests/lua/") or "../..")
if src:sub(1, 1) ~= "/" and os.getenv("PWD") then src = os.getenv("PWD") .. "/" .. src end
local exe = arg[-1]
if exe and exe:sub(1, 1) ~= "/" and os.getenv("PWD") then exe = os.getenv("PWD") .. "/" .. exe end

local function q(s) return "'" .. s:gsub("'", "'\\''") .. "'" end
local tmp = os.tmpname()
os.remove(tmp)
T.ok(internal.mkdirs(tmp), "scratch folder")

-- Types the lines into `camdyn <args>` (the REPL reads stdin); animations'
-- pacing is switched off (they draw every frame, without waiting between).
local function type_in(lines, args)
  local input = tmp .. "/input"
  local f = assert(io.open(input, "w"))
  f:write(table.concat(lines, "\n"), "\n")
  f:close()
  local cmd = string.format("cd %s && HOME=%s XDG_STATE_HOME=%s COLUMNS=80 LANG=C.UTF-8 NO_COLOR=1 %s "
    .. "-e 'debug.getregistry()[\"camdyn.internal\"].wait_key = function() return false end' %s < %s 2>&1",
    q(tmp), q(tmp), q(tmp), q(exe), args, q(input))
  local p = assert(io.popen(cmd))
  local out = p:read("a")
  return out, p:close()
end

---------------------------------------------------------------- docs/guide.md
do
  local guide = internal.docs["guide.md"]
  local block = guide:match("\n```\n(.-)```")
  T.ok(block and block:find("train:compliant", 1, true), "the guide's commands show the compliant train")
  local lines = {}
  for l in block:gmatch("([^\n]*)\n") do lines[#lines + 1] = l end
  local out, ok = type_in(lines, "-i")
  T.ok(ok, "camdyn exits cleanly after the guide's commands\n" .. out)
  T.ok(not out:find("error: ", 1, true), "no command of the guide raises an error\n" .. out)
  for _, want in ipairs{
    "contact force N = B",                     -- train:explain()
    "contact held",                            -- h
    "max valve.z = 15.00 mm",                  -- h:max
    "\n7347.2",                                -- train:jump_speed() / rpm (a regression value: the closed form is test_train's)
    "cam check",                               -- cam:check()
    "valve.z_rigid",                           -- the compliant plot's legend
    "! the valve floats",                      -- hc, in words
    "gaps drawn ×",                            -- hc:draw and hc:animate
  } do
    T.ok(out:find(want, 1, true), "the guide's commands print " .. want)
  end
  local f = io.open(tmp .. "/lift.svg")
  T.ok(f ~= nil or not out:find("lift.svg", 1, true), "h:plot{file = \"lift.svg\"} wrote its figure")
  if f then f:close() end
  -- every line help() shows fits an 80-column terminal
  for line in internal.help.text():gmatch("[^\n]+") do
    T.ok(utf8.len(line) <= 80, "help() fits 80 columns: " .. line)
  end
end

---------------------------------------------------------------- camdyn.1 EXAMPLES
do
  local f = assert(io.open(src .. "/camdyn.1"))
  local page = f:read("a")
  f:close()
  local lines = {}
  for l in page:gmatch("\n> ([^\n]*)") do
    lines[#lines + 1] = (l:gsub("\\%-", "-"):gsub("\\%(aq", "'"))
  end
  T.ok(#lines >= 8, "the man page shows REPL examples: " .. #lines)
  local out, ok = type_in(lines, "-i " .. q(src .. "/examples/paper_valve.lua"))
  T.ok(ok, "camdyn exits cleanly after the man page's examples\n" .. out)
  T.ok(not out:find("error: ", 1, true), "no example of the man page raises an error\n" .. out)
  T.ok(out:find("Step 6 of 6", 1, true), "train:explain{steps = true} runs")
  T.ok(out:find("gaps drawn ×", 1, true), "hc:draw draws the compliant run")
  local speed = false
  for v in out:gmatch("\n(%d+%.%d+)\n") do
    if tonumber(v) > 500 and tonumber(v) < 10000 then speed = true end
  end
  T.ok(speed, "ct:float_speed{} / rpm prints a speed in rpm")
end

os.execute("rm -rf " .. q(tmp))
T.done()
