-- The file writers (issue 14.13-14.15): every file camdyn writes goes through
-- one atomic writer (a temporary file made exclusively beside the target,
-- renamed over it), so a planted link is never followed, a failure leaves
-- nothing behind and its message gives the system's reason; a gnuplot figure
-- is kept only if gnuplot wrote it whole. Each check failed before its fix.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local plot = require("camdyn.plot")   -- camdyn's plotting internals
local mm = camdyn.units.mm

local dir = os.tmpname()
os.remove(dir)
assert(os.execute("mkdir -p '" .. dir .. "'"))
local function path(name) return dir .. "/" .. name end
local function read(p) local f = io.open(p, "rb"); if not f then return nil end local s = f:read("a"); f:close(); return s end
local function write(p, s) local f = assert(io.open(p, "wb")); f:write(s); f:close() end
local function exists(p) return read(p) ~= nil end

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local tr = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.05, valve_mass = 0.05,
  rocker = {l1 = 30 * mm, l2 = 45 * mm}, spring = {stiffness = 2e4}}
local h = tr:run{speed = 100}
local series = cam:svaj{speed = 100, samples = 16}
local best = camdyn.optimize{vary = {x = {0, 1}}, minimize = function(p) return (p.x - 0.25)^2 end,
  max_evals = 8, progress = false}
local res = camdyn.sweep{model = tr, vary = {speed = {50, 100}}, run = function(p) return {speed = p.speed} end,
  measure = {"max:valve.z"}}

-- one writer of each kind: C (h:csv, cam:write_profile) and Lua (series, res)
local writers = {
  {"h:csv", function(p) return h:csv(p) end},
  {"cam:write_profile", function(p) return cam:write_profile(p, 16) end},
  {"series:csv", function(p) return series:csv(p) end},
  {"res:csv", function(p) return res:csv(p) end},
  -- camdyn.optimize's result wrote its own <path>.tmp and renamed it over a
  -- link, a FIFO or a device (20.2 again), its errors naming camdyn.optimize
  {"result:csv", function(p) return best:csv(p) end},
}

---------------------------------------------------------------- 14.14
-- The old writers wrote to the fixed name <path>.tmp and followed a link
-- planted there, overwriting its target.
for _, w in ipairs(writers) do
  local target, victim = path("out.csv"), path("victim.txt")
  write(victim, "keep me")
  os.remove(target)
  os.remove(target .. ".tmp")
  assert(os.execute(string.format("ln -s '%s' '%s.tmp'", victim, target)))
  local ok, err = pcall(w[2], target)
  T.ok(ok, "14.14: " .. w[1] .. " writes beside a planted link: " .. tostring(err))
  T.eq(read(victim), "keep me", "14.14: " .. w[1] .. " does not follow the link planted at <path>.tmp")
  T.ok((read(target) or ""):find("^[%w%[]"), "14.14: " .. w[1] .. " wrote its file")
  os.remove(target .. ".tmp")
end

---------------------------------------------------------------- 14.15
-- A failure says why (the Lua writers said only "cannot write 'x'") and
-- leaves no temporary file behind.
for _, w in ipairs(writers) do
  local ok, err = pcall(w[2], path("no/such/dir/x.csv"))
  T.ok(not ok and tostring(err):find(w[1] .. ": cannot write '" .. path("no/such/dir/x.csv") .. "': No such file or directory", 1, true),
    "14.15: " .. w[1] .. " gives the system's reason: " .. tostring(err))
end
do   -- an existing file is replaced whole, keeping its mode
  local p = path("mode.csv")
  write(p, "old")
  assert(os.execute("chmod 640 '" .. p .. "'"))
  h:csv(p)
  local f = io.popen("stat -c %a '" .. p .. "'")
  T.eq(f:read("l"), "640", "a replaced file keeps its mode")
  f:close()
  local left = io.popen("ls -A '" .. dir .. "' | grep -c '^\\.' || true"):read("l")
  T.eq(left, "0", "no temporary file is left in the directory")
end

---------------------------------------------------------------- names with NUL
-- fopen stopped at the NUL: h:csv("a\0b") wrote a file named "a".
for _, w in ipairs(writers) do
  T.raises(function() w[2](path("a\0b")) end, w[1], "NUL")
  T.ok(not exists(path("a")), "13: " .. w[1] .. " wrote no file named after the part before the NUL")
end
T.raises(function() h:plot{file = path("p\0.svg")} end, "h:plot", "NUL")

---------------------------------------------------------------- 14.13
-- gnuplot exits 0 when its write fails (a full disk): the figure must be
-- whole (its format's trailer) or not kept at all. A fake gnuplot on PATH
-- writes half a figure; a stock one writes a whole one.
do
  local bin = path("bin")
  assert(os.execute("mkdir -p '" .. bin .. "'"))
  write(bin .. "/gnuplot", [[#!/bin/sh
case "$2" in "set terminal") echo "svg png pdfcairo"; exit 0;; esac
out=$(printf '%s' "$2" | sed -n "s/^outfile='\(.*\)'$/\1/p")
printf '<svg xmlns="http://www.w3.org/2000/svg"><path d="M0 0' > "$out"
exit 0
]])
  assert(os.execute("chmod +x '" .. bin .. "/gnuplot'"))
  local script = path("plot.lua")
  write(script, string.format([[
local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local tr = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, valve_mass = 0.05, rocker = {l1 = 30*mm, l2 = 45*mm},
  spring = {stiffness = 2e4}}
local ok, err = pcall(function() return tr:run{speed = 100}:plot{file = %q} end)
io.write(tostring(ok), "\n", tostring(err), "\n")
]], path("fig.svg")))
  local p = io.popen(string.format("PATH='%s':\"$PATH\" '%s' '%s' 2>&1", bin, arg[-1], script))
  local out = p:read("a")
  p:close()
  T.ok(out:find("^false\n") and out:find("gnuplot wrote an incomplete file", 1, true) and out:find("disk full", 1, true),
    "14.13: a figure gnuplot left unfinished is an error: " .. out)
  T.ok(not exists(path("fig.svg")), "14.13: and no figure is kept")
  local left = io.popen("ls -A '" .. dir .. "' | grep -c '^\\.fig' || true"):read("l")
  T.eq(left, "0", "14.13: nor its temporary file")
  if plot.have_gnuplot() then
    T.eq(h:plot{file = path("real.svg")}, path("real.svg"), "a whole figure from the real gnuplot is kept")
    T.ok((read(path("real.svg")) or ""):find("</svg>%s*$"), "and it is whole")
  else
    T.skip("gnuplot not installed: a whole figure from the real gnuplot not tested")
  end
end

---------------------------------------------------------------- 20.2
-- Every writer renamed its temporary file over whatever the path named: a
-- symbolic link became a plain file (its target untouched) and, as root,
-- h:csv("/dev/null") replaced /dev/null. Now a link is written through to the
-- file it names, a FIFO or a character device is written in place, and a
-- directory, a socket or a dangling link is refused; none is ever replaced.
local function kind(p)
  local f = io.popen("stat -c %F '" .. p .. "' 2>/dev/null")
  local k = f:read("l")
  f:close()
  return k
end
local all_writers = {table.unpack(writers)}
all_writers[#all_writers + 1] = {"train:explain", function(p) return tr:explain{file = p} end}
all_writers[#all_writers + 1] = {"train:draw", function(p) return tr:draw{file = p} end, svg = true}
for _, w in ipairs(all_writers) do
  local name = w.svg and "through.svg" or "through.csv"
  local real, link = path("real-" .. name), path(name)
  write(real, "old")
  os.remove(link)
  assert(os.execute(string.format("ln -s '%s' '%s'", real, link)))
  local ok, err = pcall(w[2], link)
  T.ok(ok, "20.2: " .. w[1] .. " writes through a symbolic link: " .. tostring(err))
  T.eq(kind(link), "symbolic link", "20.2: " .. w[1] .. " leaves the link a link")
  T.ok(read(real) ~= "old" and #read(real) > 10, "20.2: " .. w[1] .. " wrote the file the link names")
  -- a dangling link is refused, and nothing is created where it points
  os.remove(link)
  os.remove(real)
  assert(os.execute(string.format("ln -s '%s' '%s'", real, link)))
  T.raises(function() w[2](link) end, w[1], "symbolic link to a file that does not exist")
  T.ok(not exists(real), "20.2: " .. w[1] .. " creates nothing through a dangling link")
  T.eq(kind(link), "symbolic link", "20.2: " .. w[1] .. " leaves the dangling link alone")
  os.remove(link)
  -- a directory is refused by name
  assert(os.execute("mkdir -p '" .. path("adir") .. "'"))
  T.raises(function() w[2](path("adir")) end, w[1], "is a directory")
end
do   -- a character device is written in place. Tested on a private null
  -- device in the scratch folder (a broken writer once replaced the
  -- machine's /dev/null while testing); mknod needs root, else the case is skipped
  local dev = path("null")
  if os.execute("mknod '" .. dev .. "' c 1 3 2>/dev/null") then
    T.ok(pcall(h.csv, h, dev), "20.2: h:csv onto a null device succeeds")
    T.eq(kind(dev), "character special file", "20.2: the device is still a device after h:csv")
    T.ok(pcall(cam.write_profile, cam, dev, 16), "20.2: cam:write_profile onto a device")
    T.ok(pcall(series.csv, series, dev), "20.2: series:csv onto a device")
    T.eq(kind(dev), "character special file", "20.2: the device is still a device")
    os.remove(dev)
  else
    T.skip("20.2 device case: mknod needs root")
  end
end
do   -- a FIFO is written in place when a program reads it, refused when none does
  local fifo = path("pipe.csv")
  assert(os.execute("mkfifo '" .. fifo .. "'"))
  T.raises(function() series:csv(fifo) end, "series:csv", "a FIFO that no program is reading")
  T.raises(function() h:csv(fifo) end, "h:csv", "a FIFO that no program is reading")
  T.eq(kind(fifo), "fifo", "20.2: the unread FIFO is left a FIFO")
  -- opened read-write, the FIFO has a reader (this script) that never blocks
  -- the open; the file is smaller than the pipe's buffer
  local rd = assert(io.open(fifo, "r+"))
  local small = cam:svaj{speed = 100, samples = 8}
  T.ok(pcall(small.csv, small, fifo), "20.2: series:csv writes into a FIFO that is read")
  local first = rd:read("l")
  T.ok(first and first:find("phi"), "20.2: the reader got the CSV's header: " .. tostring(first))
  rd:close()
  T.eq(kind(fifo), "fifo", "20.2: the FIFO is still a FIFO")
  os.remove(fifo)
  if plot.have_gnuplot() then   -- a figure is only ever a regular file
    local fig = path("pipe.svg")
    assert(os.execute("mkfifo '" .. fig .. "'"))
    T.raises(function() h:plot{file = fig} end, "h:plot", "a figure is written to a regular file")
    T.eq(kind(fig), "fifo", "20.2: a figure refused onto a FIFO leaves it a FIFO")
    os.remove(fig)
  else
    T.skip("gnuplot not installed: a figure onto a FIFO not tested")
  end
end

---------------------------------------------------------------- fuzz-findings E
-- h:csv fetched the history, then converted number names (an allocation that
-- may run a finalizer closing it), then read it: a use after free under ASan.
do
  local function close(x) local c <close> = x end
  local armed, target = false, nil
  collectgarbage("incremental", 0, 1000)
  for round = 1, 200 do
    local hh = tr:run{speed = 100, revolutions = 0.05}
    target, armed = hh, false
    for _ = 1, 3 do setmetatable({}, {__gc = function() if armed and target then close(target) end end}) end
    armed = true
    local names = {}
    for q = 1, 12 do names[q] = round * 13.1 + q / 7 end
    local ok, err = pcall(hh.csv, hh, path("uaf.csv"), names)
    armed = false
    T.ok(not ok and (tostring(err):find("unknown channel", 1, true) or tostring(err):find("is closed", 1, true)),
      "E: h:csv with number names and closing finalizers: " .. tostring(err))
  end
  collectgarbage("incremental", 200, 100)
end

os.execute("rm -rf '" .. dir .. "'")
T.done()
