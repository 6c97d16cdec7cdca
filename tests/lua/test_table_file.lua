-- Measured cams from files (issue 23.6): camdyn.cam.table{file = ..., angle =
-- "deg", lift = "mm"} reads CSV or whitespace text with a header or none and
-- comments, gives the same cam as the lists would, and says which line is
-- wrong and why.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, deg = U.mm, U.deg

local dir = os.tmpname()
os.remove(dir)
local function write(name, text)
  local path = dir .. "-" .. name
  local f = assert(io.open(path, "w"))
  f:write(text)
  f:close()
  return path
end

-- a cam "measured" every 2 degrees: an eccentric disc's lift e (1 - cos phi)
local e = 5 * mm
local lines, angles, lifts = {"# lift measured on the rig, 2 deg steps", "angle_deg, lift_mm"}, {}, {}
for a = 0, 360, 2 do
  local y = e * (1 - math.cos(a * deg))
  lines[#lines + 1] = string.format("%d, %.9f", a, y / mm)
  if a < 360 then angles[#angles + 1] = a * deg; lifts[#lifts + 1] = tonumber(string.format("%.9f", y / mm)) * mm end
end
local csv = write("lift.csv", table.concat(lines, "\n") .. "\n")
local cam = camdyn.cam.table{file = csv, angle = "deg", lift = "mm", base_radius = 15 * mm}
local ref = camdyn.cam.table{angle = angles, lift = lifts, base_radius = 15 * mm}
T.eq(cam:info().points, 180, "the closing point at 360 deg is dropped")
for _, a in ipairs{0, 1, 33.3, 181, 359} do
  local y1, v1 = cam:eval(a * deg)
  local y2, v2 = ref:eval(a * deg)
  T.near(y1, y2, 1e-15, "file and lists give one cam at " .. a .. " deg")
  T.near(y1, e * (1 - math.cos(a * deg)), 2e-9, "and it is the disc's lift")
end

-- whitespace, no header, starting at -180 deg, lift in m
local ws = {}
for a = -180, 178, 2 do ws[#ws + 1] = string.format("%g\t%.12g", a, e * (1 - math.cos(a * deg))) end
local cam2 = camdyn.cam.table{file = write("lift.txt", table.concat(ws, "\n")), angle = "deg", lift = "m",
  base_radius = 15 * mm}
T.near(cam2:eval(100 * deg), cam:eval(100 * deg), 1e-12, "a table from -180 deg, in m, is the same cam")
-- columns by name, in a file that has more
local multi = {"crank cam valve"}
for a = 0, 358, 2 do multi[#multi + 1] = string.format("%d %d %.9f", 2 * a, a, 1.5 * e * (1 - math.cos(a * deg)) / mm) end
local cam3 = camdyn.cam.table{file = write("multi.dat", table.concat(multi, "\n")), angle = "deg", lift = "mm",
  columns = {"cam", "valve"}, base_radius = 15 * mm}
T.near(cam3:eval(90 * deg), 1.5 * e, 1e-9, "columns picked by header name")
-- the rigid and compliant models run on it
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
  rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.100,
  spring = {stiffness = 30e3, preload = 8 * mm}}
T.near(train:run{speed = 300, revolutions = 1}:max("valve.z"), 15 * mm, 1e-8, "a rigid run on the measured cam")
T.ok(train:compliant{}:run{speed = 300, revolutions = 1}:max("valve.z") > 14 * mm, "a compliant run too")

-- bad files: the line and why, the unit, the file
local function bad(text, want, opts)
  local o = {file = write("bad.csv", text), angle = "deg", lift = "mm", base_radius = 15 * mm}
  for k, v in pairs(opts or {}) do o[k] = v end
  if o.lift == false then o.lift = nil end
  T.raises(function() camdyn.cam.table(o) end, "camdyn.cam.table", want)
end
bad("0 0\n90 1\n180 1.5mm\n270 1\n", "bad.csv: line 3: the lift '1.5mm' (column 2) is not a number")
bad("# c\nangle lift\n0 0\n90 1\n80 2\n270 1\n", "line 5: angle 80 does not come after 90 (line 4)")
bad("0 0\n90 1\n180 2\n270 1\n360 0.4\n", "does not close")
bad("0 0\n30 1\n60 2\n90 1\n", "does not cover a revolution")
bad("0 0\n90 1\n180 2\n270 1\n", "angle = 'grad' is not a unit", {angle = "grad"})
bad("0 0\n90 1\n180 2\n270 1\n", "with file = ..., give lift = the unit", {lift = false})
bad("angle lift\n0 0\n90 1\n180 2\n270 1\n", "line 1: the header has no column 'cam' (it has: angle, lift)",
  {columns = {"cam", "lift"}})
bad("0 0\n90 1\n180 2\n270 1\n", "columns are named but the file has no header line", {columns = {"cam", "lift"}})
T.raises(function() camdyn.cam.table{file = dir .. "-missing.csv", angle = "deg", lift = "mm", base_radius = 0.01} end,
  "camdyn.cam.table", "cannot read", "No such file")
T.raises(function() camdyn.cam.table{angle = {0, 1, 2, 3}, lift = {0, 1, 1, 0}, columns = {1, 2}, base_radius = 0.01} end,
  "columns belongs to a table read from a file")
for _, n in ipairs{"lift.csv", "lift.txt", "multi.dat", "bad.csv"} do os.remove(dir .. "-" .. n) end
T.done()
