-- Plots are tested for what they show: where a known curve's extremes land,
-- what the tick labels bracket, the bytes of the ASCII fallback, the width,
-- and the files gnuplot and the SVG writer make.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local plot = require("camdyn.plot")   -- camdyn's plotting internals
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi
local exe = arg[-1]

-- a sine over one period, 201 samples
local t, y = {}, {}
for i = 0, 200 do t[i + 1] = i / 200; y[i + 1] = math.sin(2 * pi * i / 200) end
local sine = camdyn.series{columns = {t = t, y = y}, order = {"t", "y"}, units = {t = "s", y = "m"}}

local function lines_of(text)
  local out = {}
  for l in (text .. "\n"):gmatch("(.-)\n") do out[#out + 1] = l end
  return out
end

-- ASCII: one mark a cell, so rows and columns are exact to read
local W, H = 80, 11
local text = sine:plot{"y", width = W, height = H, ascii = true, text = true, colour = false}
local L = lines_of(text)
T.ok(not text:find("[\128-\255]"), "the ASCII fallback has no non-ASCII bytes")
-- L[1] is the panel label; L[2 .. H+1] the rows; margin 10 characters
T.ok(L[1]:find("y %[m%]"), "panel label names the channel and unit")
local top_row, bottom_row, top_col, bottom_col
for r = 1, H do
  local row = L[1 + r]:sub(11)
  local c = row:find("*", 1, true)
  if c and not top_row then top_row, top_col = r, c end
  if c then bottom_row = r end
end
local last = L[1 + bottom_row]:sub(11)
local cols = W - 11
T.eq(top_row, 1, "the maximum is in the top row")
T.eq(bottom_row, H, "the minimum is in the bottom row")
-- the axis spans the data's t in [0, 1] exactly: max at t = 1/4, min at 3/4
local top_cols, bot_cols = {}, {}
for c = 1, #L[2]:sub(11) do if L[2]:sub(11):sub(c, c) == "*" then top_cols[#top_cols + 1] = c end end
for c = 1, #last do if last:sub(c, c) == "*" then bot_cols[#bot_cols + 1] = c end end
local function mid(cs) return (cs[1] + cs[#cs]) / 2 end
T.near(mid(top_cols), 1 + 0.25 * (cols - 1), 1.5, "maximum's column at t = 1/4")
T.near(mid(bot_cols), 1 + 0.75 * (cols - 1), 1.5, "minimum's column at t = 3/4")
-- tick labels bracket the data range [-1, 1]
local labels = {}
for r = 1, H do
  local v = tonumber(L[1 + r]:sub(1, 9))
  if v then labels[#labels + 1] = v end
end
table.sort(labels)
T.ok(#labels >= 2, "at least two y tick labels")
T.ok(labels[1] <= -1 and labels[#labels] >= 1, "y ticks bracket [-1, 1]: " .. table.concat(labels, " "))
T.ok(L[#L - 1]:find("%f[%d]0%f[%D]") and L[#L - 1]:find("1000"), "x tick labels in ms: 0 ... 1000")
for _, l in ipairs(L) do T.ok(#l <= W, "no line is wider than width") end

-- braille: the same curve through dots; decode the characters back to dots
local btext = sine:plot{"y", width = W, height = H, text = true, colour = false, ascii = false}
T.ok(btext:find("\226\160", 1, true) ~= nil or not plot.utf8_locale(), "braille characters (U+28xx) in a UTF-8 locale")

-- widths follow COLUMNS when not given
local function run(env, code)
  local p = io.popen(string.format("%s %s -e %q 2>&1", env, exe, code))
  local out = p:read("a")
  p:close()
  return out
end
local out = run("COLUMNS=60 LANG=C.UTF-8",
  'local s = camdyn.series{columns = {t = {0, 1, 2}, y = {0, 1, 0}}, order = {"t", "y"}, units = {t = "s", y = "m"}}; s:plot("y")')
local widest = 0
for l in out:gmatch("[^\n]+") do widest = math.max(widest, utf8.len(l) or #l) end
T.ok(widest <= 60 and widest >= 50, "COLUMNS=60 gives lines up to 60 characters (got " .. widest .. ")")
out = run("COLUMNS= LANG=C", 'local s = camdyn.series{columns = {t = {0, 1, 2}, y = {0, 1, 0}}, order = {"t", "y"}, units = {t = "s", y = "m"}}; s:plot("y")')
T.ok(not out:find("[\128-\255]"), "a non-UTF-8 locale falls back to ASCII")
widest = 0
for l in out:gmatch("[^\n]+") do widest = math.max(widest, #l) end
T.ok(widest <= 80 and widest >= 70, "80 columns when not a terminal (got " .. widest .. ")")

-- histories, options and errors
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
local h = train:run{speed = 3000 * rpm, revolutions = 2}
local ht = h:plot{"valve.z", {"spring.force", "contact.force"}, x = "phi", unit = "mm", text = true, ascii = true, colour = false}
T.ok(ht:find("valve.z [mm]", 1, true), "unit = mm shows lengths in mm")
T.ok(ht:find("phi [deg]", 1, true), "x = phi in degrees")
T.ok(ht:find("* spring.force", 1, true) and ht:find("o contact.force", 1, true), "a legend when curves share a panel")
T.ok(ht:find("720", 1, true), "x axis reaches 720 degrees")
local dflt = h:plot{text = true, ascii = true, colour = false}
T.ok(dflt:find("valve.z [mm]", 1, true) and dflt:find("valve.a [m/s^2]", 1, true) and dflt:find("phi [deg]", 1, true),
  "h:plot() shows the valve's lift, velocity and acceleration against the cam angle")
T.raises(function() h:plot{"valve.q"} end, "h:plot", "unknown channel 'valve.q'")
T.raises(function() h:plot{"valve.z", colour_map = 1} end, "unknown option 'colour_map'")
T.raises(function() h:plot{"valve.z", unit = "furlong"} end, "unit must be one of")
T.raises(function() h:plot{"valve.z", width = -3} end, "width must be a whole number")
T.raises(function() h:plot{"valve.z", file = "/tmp/x.bmp"} end, "file must end in .svg, .png or .pdf")

-- files through gnuplot
local dir = os.tmpname()
os.remove(dir)
os.execute("mkdir -p " .. dir)
if plot.have_gnuplot() then
  local svg = dir .. "/lift.svg"
  T.eq(h:plot{"valve.z", "valve.v", file = svg, title = "Valve lift"}, svg, "plot returns the file")
  local s = io.open(svg):read("a")
  T.ok(os.execute(string.format("python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' %s", svg)),
    "the SVG parses as XML")
  T.ok(s:find("valve.z [m]", 1, true) and s:find("Valve lift", 1, true) and s:find("t [ms]", 1, true),
    "the SVG holds the axis labels and title")
  T.ok(io.open(dir .. "/lift.gp") and io.open(dir .. "/lift.dat"), "the script and data are kept beside the figure")
  T.eq(io.open(svg .. ".tmp"), nil, "no temporary file left")
  local png = dir .. "/lift.png"
  h:plot{"valve.z", file = png, width = 640, height = 480}
  local b = io.open(png, "rb"):read(24)
  T.eq(b:sub(1, 8), "\137PNG\r\n\26\n", "PNG signature")
  T.eq(string.unpack(">I4", b, 17), 640, "PNG width")
  T.eq(string.unpack(">I4", b, 21), 480, "PNG height")
  local pdf = dir .. "/lift.pdf"
  h:plot{"valve.z", file = pdf}
  T.eq(io.open(pdf, "rb"):read(5), "%PDF-", "PDF signature")
else
  print("gnuplot not installed: file plots not tested")
end

-- without gnuplot on the PATH: a clear error, and terminal plots still work
out = run("PATH=/nonexistent LANG=C", [[
local s = camdyn.series{columns = {t = {0, 1, 2}, y = {0, 1, 0}}, order = {"t", "y"}, units = {t = "s", y = "m"}}
print(pcall(s.plot, s, {"y", file = "/tmp/never.svg"}))
s:plot{"y", width = 40, height = 4}
]])
T.ok(out:find("gnuplot is not installed: apt-get install gnuplot-nox", 1, true), "without gnuplot: says how to install it")
T.ok(out:find("y [m]", 1, true), "and terminal plots still work")

-- the cam drawing at phi and phi + pi is the same picture turned half a turn
local function dots(text)
  local rows = {}
  for l in (text .. "\n"):gmatch("(.-)\n") do rows[#rows + 1] = l end
  table.remove(rows, 1)   -- title
  local grid = {}
  for r, l in ipairs(rows) do
    local c = 0
    for _, cp in utf8.codes(l) do
      local bits = (cp >= 0x2800 and cp <= 0x28ff) and cp - 0x2800 or 0
      local map = {{0x01, 0x08}, {0x02, 0x10}, {0x04, 0x20}, {0x40, 0x80}}
      for dy = 1, 4 do
        for dx = 1, 2 do
          local key = ((r - 1) * 4 + dy) .. ":" .. (c * 2 + dx)
          if bits & map[dy][dx] ~= 0 then grid[key] = true end
        end
      end
      c = c + 1
    end
  end
  return grid, #rows * 4
end
local a = cam:plot{phi = 0.7, width = 40, height = 20, text = true, ascii = false, colour = false}
local b = cam:plot{phi = 0.7 + pi, width = 40, height = 20, text = true, ascii = false, colour = false}
local ga, nrow = dots(a)
local gb = dots(b)
local total, hit = 0, 0
for key in pairs(ga) do
  local r, c = key:match("(%d+):(%d+)")
  total = total + 1
  local near = false
  for dr = -1, 1 do for dc = -1, 1 do
    if gb[(nrow + 1 - r + dr) .. ":" .. (81 - c + dc)] then near = true end
  end end
  if near then hit = hit + 1 end
end
T.ok(total > 100, "the cam drawing has dots")
T.ok(hit / total > 0.97, string.format("phi + pi mirrors phi through the shaft (%d of %d dots)", hit, total))

-- the mechanism drawing: terminal text and an SVG that parses
local m = train:draw{phi = 1, text = true, width = 70, colour = false}
T.ok(m:find("φ = 57.3°", 1, true), "the drawing's title gives the angle")
local msvg = dir .. "/mech.svg"
T.eq(train:draw{phi = 1, file = msvg}, msvg, "train:draw writes an SVG")
T.ok(os.execute(string.format("python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' %s", msvg)),
  "the mechanism SVG parses as XML")
local ms = io.open(msvg):read("a")
for _, part in ipairs{"cam surface", "tappet", "rocker", "pivot O4", "valve stem", "spring"} do
  T.ok(ms:find("<title>" .. part .. "</title>", 1, true), "the SVG draws the " .. part)
end
T.raises(function() train:draw{phi = 0 / 0} end, "train:draw: phi must be a finite number")
-- animate stops by itself after its frames, restoring the terminal
T.ok(pcall(train.animate, train, {speed = 600 * rpm, frames = 2, fps = 60, width = 40}), "animate runs")
T.raises(function() train:animate{speed = 0} end, "speed must be a number > 0")
os.execute("rm -rf " .. dir)
-- h:plot("valve.z", "valve.v") plots both channels (issue 9, item 8): nothing is silently dropped
do
  local cam8 = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
  local tr8 = camdyn.valvetrain{cam = cam8, tappet_mass = 0.08, rocker = {l1 = 30 * mm, l2 = 45 * mm},
    valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
  local h8 = tr8:run{speed = 3000 * rpm, revolutions = 1}
  local two = h8:plot("valve.z", "valve.v", {text = true, ascii = true, width = 80})
  T.ok(two:find("valve.z [m]", 1, true) and two:find("valve.v [m/s]", 1, true), "two names, two panels")
  T.eq(two, h8:plot{"valve.z", "valve.v", text = true, ascii = true, width = 80}, "the same as the table form")
  local three = sine:plot("y", "y", {text = true, ascii = true})
  local _, n = three:gsub("y %[m%]", "")
  T.eq(n, 2, "series:plot takes names too")
  T.raises(function() h8:plot("valve.z", 3) end, "h:plot: argument 2 must be a channel name")
  T.raises(function() h8:plot("valve.z", {"valve.v"}) end, "options only")
  T.raises(function() h8:plot({"valve.z"}, "valve.v") end, "h:plot: give one table")
end
-- Plots a user can trust (issue 9): true tick labels, legends that say what is
-- left out, marks without colour, rpm as a unit, one unit a panel, gnuplot
-- figures that end at 360°, and several histories overlaid in one plot.
do
  T.eq(plot.tick_label(2.5, 2.5), "2.5", "a 2.5 tick reads 2.5")
  T.eq(plot.tick_label(5, 2.5), "5.0", "5.0 on a 2.5 step")
  T.eq(plot.tick_label(7.5, 2.5), "7.5", "not 8")
  T.eq(plot.tick_label(0.75, 0.25), "0.75", "two decimals for a 0.25 step")
  T.eq(plot.tick_label(180, 90), "180", "no decimals for whole steps")
  local cam9 = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
  local tr9 = camdyn.valvetrain{cam = cam9, cam_inertia = 1e-3, tappet_mass = 0.08,
    rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
  local h9 = tr9:run{speed = 3000 * rpm, revolutions = 1}
  -- 0 .. 20 ms: ticks every 2.5 ms at 80 columns are labelled with their true values
  local tt = h9:plot{"valve.z", width = 120, text = true, ascii = true}
  local axis = tt:match("\n([^\n]*)\n[^\n]*t %[ms%]")
  for lab in axis:gmatch("%S+") do
    local v = tonumber(lab)
    T.ok(v and math.abs(v / 2.5 - math.floor(v / 2.5 + 0.5)) < 1e-9, "tick label " .. lab .. " is a multiple of the step")
  end
  -- without colour two curves in a panel get two different marks, and the legend shows them
  local two = h9:plot{{"spring.force", "contact.force"}, width = 80, text = true, colour = false}
  T.ok(two:find("* spring.force", 1, true) and two:find("o contact.force", 1, true), "distinct marks in the legend")
  T.ok(two:find("o", 1, true) and select(2, two:gsub("%*", "")) > 20, "and on the curves")
  T.ok(two:find("[N]", 1, true) and not two:find("N, N", 1, true), "one unit in the y label")
  T.raises(function() h9:plot{{"valve.z", "valve.v"}} end, "h:plot: the curves of one panel share one unit")
  -- a legend too wide for the plot says how many it leaves out
  local narrow = h9:plot{{"spring.force", "contact.force"}, width = 40, text = true, colour = false}
  T.ok(narrow:find("(+1 more)", 1, true) or narrow:find("(+2 more)", 1, true), "the legend says curves are left out:\n" .. narrow)
  -- rpm as a plot unit
  local om = h9:plot{"omega", unit = "rpm", text = true, ascii = true, width = 80}
  T.ok(om:find("omega [rpm]", 1, true) and om:find("3000", 1, true), "omega in rpm")
  local both = h9:plot{"omega", "valve.z", unit = {"rpm", "mm"}, text = true, ascii = true, width = 80}
  T.ok(both:find("omega [rpm]", 1, true) and both:find("valve.z [mm]", 1, true), "a list of units")
  -- overlay: one curve per history, named by its key
  local soft = tr9:with{spring = {stiffness = 15e3}}
  local ov = camdyn.plot{soft = soft:run{speed = 3000 * rpm}, stiff = h9, "contact.force", x = "phi",
    text = true, colour = false, width = 80}
  T.ok(ov:find("* soft", 1, true) and ov:find("o stiff", 1, true), "camdyn.plot overlays histories with a legend")
  local ovt = camdyn.plot{soft = soft, stiff = tr9, "contact.force", run = {speed = 3000 * rpm}, x = "phi",
    text = true, colour = false, width = 80}
  T.eq(ovt, ov, "trains are run with run = {...}: the same plot")
  T.raises(function() camdyn.plot{soft = soft, "contact.force"} end, "camdyn.plot: 'soft' is a train: give run")
  T.raises(function() camdyn.plot{soft = 3, "valve.z"} end, "camdyn.plot: 'soft' must be a history")
  if plot.have_gnuplot() then
    local d = os.tmpname(); os.remove(d); os.execute("mkdir -p " .. d)
    camdyn.plot{soft = soft, stiff = tr9, "contact.force", run = {speed = 3000 * rpm}, x = "phi", file = d .. "/ov.svg"}
    local gp = io.open(d .. "/ov.gp"):read("a")
    T.ok(gp:find("set xrange [0:360]", 1, true), "a 0-360° figure ends at 360°")
    T.ok(gp:find("set xtics 90", 1, true), "ticks every 90°")
    T.ok(gp:find("lmargin at screen", 1, true), "panels share a left margin: aligned")
    T.ok(gp:find("using 2:3", 1, true) and gp:find("using 4:5", 1, true), "each overlaid history has its own x column")
    T.ok(io.open(d .. "/ov.svg") ~= nil, "the figure is written")
    os.execute("rm -rf " .. d)
  end
end
-- a last tick label wider than the space after the axis's end ends at the axis
-- (the float map's 10000 rpm stuck out one column past an 80-column plot)
do
  local s = camdyn.series{columns = {t = {0, 1}, x = {2000, 10000}, y = {0, 1}}, order = {"t", "x", "y"}}
  for _, w in ipairs{40, 61, 80, 97} do
    local out = s:plot{"y", x = "x", width = w, height = 6, text = true, ascii = true, colour = false}
    local widest = 0
    for l in out:gmatch("[^\n]+") do widest = math.max(widest, #l) end
    T.ok(widest <= w, "width " .. w .. ": no line wider (got " .. widest .. ")")
    T.ok(out:find("10000", 1, true), "width " .. w .. ": the last label is shown")
  end
end

T.done()

