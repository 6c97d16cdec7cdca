-- Plots are tested for what they show: where a known curve's extremes land,
-- what the tick labels bracket, the bytes of the ASCII fallback, the width,
-- and the files gnuplot and the SVG writer make.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local plot = require("camdyn.plot")   -- camdyn's plotting internals
local U = camdyn.units
local mm, deg, rpm, pi = U.mm, U.deg, U.rpm, math.pi
local exe = arg[-1]
if exe and exe:find("/") and exe:sub(1, 1) ~= "/" and os.getenv("PWD") then exe = os.getenv("PWD") .. "/" .. exe end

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
  -- issue 19.11: labels are literal (an underscore is no subscript), and the
  -- script names its data and figure as given: absolute stays absolute, so it
  -- re-runs from anywhere; relative, from the folder camdyn ran in
  local sr = camdyn.series{columns = {t = {0, 1, 2}, ["spring.base_force"] = {0, 1, 0}, ["max:cam.gap"] = {1, 0, 1}},
    order = {"t", "spring.base_force", "max:cam.gap"}, units = {t = "s", ["spring.base_force"] = "N", ["max:cam.gap"] = "N"}}
  local lit = dir .. "/lit.svg"
  sr:plot{{"spring.base_force", "max:cam.gap"}, file = lit}
  local text = io.open(lit):read("a")
  T.ok(text:find(">spring.base_force<", 1, true) and text:find(">max:cam.gap<", 1, true),
    "the legend's names are literal in the SVG (no subscript tspans)")
  T.ok(not text:find("baseline%-shift") and not text:find("dy=", 1, true), "no subscript in the SVG")
  local gp = io.open(dir .. "/lit.gp"):read("a")
  T.ok(gp:find("'" .. dir .. "/lit.dat'", 1, true) and gp:find("outfile = '" .. lit .. "'", 1, true),
    "the script names its data and figure by their absolute paths:\n" .. gp)
  os.remove(lit)
  T.ok(os.execute("cd / && gnuplot " .. dir .. "/lit.gp 2>/dev/null"), "the script re-runs from another folder")
  T.ok(io.open(lit) ~= nil, "and writes the figure where it was")
  -- a relative path: as given, from the folder camdyn ran in
  local out = run("cd " .. dir .. " && mkdir -p rel && LANG=C", [[
local s = camdyn.series{columns = {t = {0, 1, 2}, y_z = {0, 1, 0}}, order = {"t", "y_z"}}
print(s:plot{"y_z", file = "rel/r.svg"})
]])
  T.ok(out:find("rel/r.svg", 1, true), "a relative figure: " .. out)
  local rgp = io.open(dir .. "/rel/r.gp"):read("a")
  T.ok(rgp:find("'rel/r.dat'", 1, true) and rgp:find("outfile = 'rel/r.svg'", 1, true), "named as given:\n" .. rgp)
  os.remove(dir .. "/rel/r.svg")
  T.ok(os.execute("cd " .. dir .. " && gnuplot rel/r.gp 2>/dev/null") and io.open(dir .. "/rel/r.svg") ~= nil,
    "the script re-runs from the folder camdyn ran in")
else
  T.skip("gnuplot not installed: file plots (SVG, PNG, PDF) not tested")
end

-- without gnuplot on the PATH: a clear error, and terminal plots still work
out = run("PATH=/nonexistent LANG=C", [[
local s = camdyn.series{columns = {t = {0, 1, 2}, y = {0, 1, 0}}, order = {"t", "y"}, units = {t = "s", y = "m"}}
print(pcall(s.plot, s, {"y", file = "/tmp/never.svg"}))
print(pcall(s.plot, s, {"y", file = "/tmp/never.bmp"}))
print(pcall(s.plot, s, {"y", file = "/tmp/p\0.svg"}))
s:plot{"y", width = 40, height = 4}
]])
T.ok(out:find("gnuplot is not installed: apt-get install gnuplot-nox", 1, true), "without gnuplot: says how to install it")
-- a bad name is named as such with or without gnuplot (the test of the
-- extension, and test_files' of a NUL, failed on a machine without it)
T.ok(out:find("series:plot: file must end in .svg, .png or .pdf (got '/tmp/never.bmp')", 1, true),
  "without gnuplot: a bad extension is still named: " .. out)
T.ok(out:find("series:plot: the file name must not contain a NUL byte", 1, true), "without gnuplot: a NUL is still named")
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
  -- a legend too wide for one line goes on the next: it names every curve (issue 19.9)
  local narrow = h9:plot{{"spring.force", "contact.force"}, width = 40, text = true, colour = false}
  T.ok(narrow:find("* spring.force", 1, true) and narrow:find("\n            o contact.force\n", 1, true)
    and not narrow:find("more)", 1, true), "the legend names both curves, on two lines:\n" .. narrow)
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
  else
    T.skip("gnuplot not installed: the overlay's figure not tested")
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

-- issue 19.9: legends never rely on colour alone, and the key names every curve
do
  local cam9 = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
  local tr9 = camdyn.valvetrain{cam = cam9, cam_inertia = 1e-3, tappet_mass = 0.08,
    rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
  local h9 = tr9:run{speed = 3000 * rpm, revolutions = 1}
  local function plain(t) return (t:gsub("\27%[%d*m", "")) end
  -- with colour: braille curves, each with its own mark along it, the key by mark and colour
  local col = h9:plot{{"spring.force", "contact.force"}, x = "phi", width = 80, height = 10, text = true, colour = true}
  local pc = plain(col)
  T.ok(pc:find("* spring.force", 1, true) and pc:find("o contact.force", 1, true), "the key shows each curve's mark:\n" .. pc)
  local body = pc:match("\n(.*)\n[^\n]*\n[^\n]*phi %[deg%]")
  local _, stars = body:gsub("%*", "")
  local _, os_ = body:gsub("o", "")
  T.ok(stars >= 4 and os_ >= 4, "both marks stand along the curves (" .. stars .. " *, " .. os_ .. " o):\n" .. pc)
  T.ok(pc:find("[\226][\160-\163]"), "and the curves are still braille")
  T.ok(col:find("\27%[34m%*\27%[0m") and col:find("\27%[31mo\27%[0m"), "each mark in its curve's colour")
  -- a study's plot with 7 curves names all 7 (it said "(+6 more)")
  local res = camdyn.sweep{model = function(p) return tr9:with{spring = {stiffness = p.stiffness}} end,
    vary = {{"stiffness", camdyn.range(20e3, 50e3, 7)}, {"speed", camdyn.range(1000 * rpm, 3000 * rpm, 3)}},
    run = function(p) return {speed = p.speed, revolutions = 0.5} end, measure = {"min:contact.force"},
    units = {stiffness = "kN/m", speed = "rpm"}}
  for _, colour in ipairs{false, true} do
    local pl = plain(res:plot("speed", "min:contact.force", {text = true, width = 80, colour = colour}))
    T.ok(not pl:find("more)", 1, true), "no curve left out of the key")
    local marks = {}
    for i, k in ipairs{"20", "25", "30", "35", "40", "45", "50"} do
      local m = pl:match("(%S) stiffness=" .. k .. " kN/m")
      T.ok(m ~= nil, "the key names stiffness=" .. k .. " kN/m (colour " .. tostring(colour) .. "):\n" .. pl)
      if m then
        T.ok(not marks[m], "a mark of its own: " .. m)
        marks[m] = true
      end
    end
    local widest = 0
    for l in pl:gmatch("[^\n]+") do widest = math.max(widest, utf8.len(l)) end
    T.ok(widest <= 80, "the key fits 80 columns (" .. widest .. ")")
  end
end

-- issue 19.9: default heights fit the terminal: the tutorial's three panels
-- (step 5) in 80x24 and in 120x40, with the prompt's two lines to spare
for _, size in ipairs{{80, 24}, {120, 40}, {100, 60}} do
  local out = run(string.format("COLUMNS=%d LINES=%d LANG=C.UTF-8 NO_COLOR=1", size[1], size[2]), [[
local cam = camdyn.cam.eccentric{radius = 0.02, eccentricity = 0.005}
local tr = camdyn.valvetrain{cam = cam, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 0.03, l2 = 0.045},
  valve_mass = 0.1, spring = {stiffness = 30e3, preload = 0.008}}
local h = tr:run{speed = 3000*camdyn.units.rpm, revolutions = 2}
h:plot{"spring.force", "spring.deformation", "spring.velocity", unit = "mm"}
h:plot{"valve.z"}
h:plot{{"valve.z", "tappet.y"}, "valve.v", unit = "mm"}]])
  local plots = {}
  for p in (out .. "\n"):gmatch("(.-%[ms%]\n)") do plots[#plots + 1] = p end
  T.eq(#plots, 3, "three plots")
  for i, p in ipairs(plots) do
    local _, n = p:gsub("\n", "")
    T.ok(n <= size[2] - 2, string.format("plot %d: %d rows fit %dx%d:\n%s", i, n, size[1], size[2], p))
    T.ok(n >= math.min(size[2] - 2, 3 * 4 + 6) - 8, string.format("plot %d uses the room (%d rows)", i, n))
  end
end
T.done()

