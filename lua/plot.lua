-- camdyn.plot: terminal plots (Unicode braille, 2x4 dots a character, or
-- plain ASCII) and figure files drawn by gnuplot, and the plotting methods:
-- h:plot, series:plot and camdyn.plot (at the end). Its canvas also draws
-- cam:plot and the mechanism (draw.lua) and res:plot (sweep.lua).
local camdyn, internal = ...
local P = {}
local units = camdyn.units

---------------------------------------------------------------- environment

-- Braille needs a UTF-8 locale; otherwise plots fall back to ASCII.
function P.utf8_locale()
  for _, var in ipairs{"LC_ALL", "LC_CTYPE", "LANG"} do
    local v = os.getenv(var)
    if v and v ~= "" then return v:upper():find("UTF%-?8") ~= nil end
  end
  return false
end

-- COLUMNS first, then the terminal's own width, then 80.
function P.columns()
  local c = tonumber(os.getenv("COLUMNS"))
  if c and c >= 20 then return math.floor(c) end
  return internal.term_columns() or 80
end

-- LINES first, then the terminal's own height, then 24: the smallest
-- terminal a class has (80x24), so a plot's default height fits it.
function P.rows()
  local r = tonumber(os.getenv("LINES"))
  if r and r >= 8 then return math.floor(r) end
  return internal.term_rows() or 24
end

-- Colour only on a terminal and when NO_COLOR is not set (https://no-color.org).
function P.colour_ok()
  return internal.isatty(1) and os.getenv("NO_COLOR") == nil
end

---------------------------------------------------------------- ticks

local function nice_step(span, n, degrees)
  local raw = span / math.max(n, 1)
  if degrees and raw > 10 then
    for _, m in ipairs{15, 30, 45, 90, 180, 360, 720} do
      if m >= raw then return m end
    end
  end
  local mag = 10 ^ math.floor(math.log(raw, 10))
  for _, m in ipairs{1, 2, 2.5, 5, 10} do
    if m * mag >= raw then return m * mag end
  end
  return 10 * mag
end

-- A "nice" axis covering [lo, hi]: widened bounds and the ticks inside them.
function P.axis(lo, hi, n, degrees)
  if not (hi > lo) then
    local pad = (lo ~= 0) and math.abs(lo) * 0.1 or 1
    lo, hi = lo - pad, hi + pad
  end
  local step = nice_step(hi - lo, n or 5, degrees)
  local a, b = math.floor(lo / step + 1e-9) * step, math.ceil(hi / step - 1e-9) * step
  local ticks = {}
  for i = 0, math.floor((b - a) / step + 0.5) do ticks[#ticks + 1] = a + i * step end
  return a, b, ticks, step
end

-- A tick's label shows its true value: as many decimals as the step needs
-- (2.5 ms ticks read 2.5, 5.0, 7.5, never 2, 5, 8).
function P.tick_label(v, step)
  if math.abs(v) < step * 1e-9 then return "0" end
  local d = 0
  while d < 12 and math.abs(step * 10 ^ d - math.floor(step * 10 ^ d + 0.5)) > 1e-6 * step * 10 ^ d do d = d + 1 end
  if math.abs(v) >= 1e6 or (v ~= 0 and math.abs(v) < 1e-4) then return string.format("%.3g", v) end
  return string.format("%." .. d .. "f", v)
end

---------------------------------------------------------------- canvas

local Canvas = {}
Canvas.__index = Canvas

-- cols x rows characters; braille gives 2 x 4 dots a character.
function P.canvas(cols, rows, braille)
  local c = setmetatable({cols = cols, rows = rows, braille = braille,
    dx = braille and 2 or 1, dy = braille and 4 or 1, cells = {}, colour = {}, mark = {}}, Canvas)
  c.w, c.h = cols * c.dx, rows * c.dy
  return c
end

local braille_bit = {[0] = {[0] = 0x01, 0x02, 0x04, 0x40}, {[0] = 0x08, 0x10, 0x20, 0x80}}

-- Sets the dot (x, y), 0-based from the top left; ignores dots outside.
-- trace, if given, notes the first character row a curve reaches in each
-- character column (where its marks go: Canvas:mark_curve).
function Canvas:set(x, y, colour, mark, trace)
  x, y = math.floor(x + 0.5), math.floor(y + 0.5)
  if not (x >= 0 and y >= 0 and x < self.w and y < self.h) then return end   -- NaN too
  local cx, cy = x // self.dx, y // self.dy
  local k = cy * self.cols + cx
  local bit = self.braille and braille_bit[x % 2][y % 4] or 1
  self.cells[k] = (self.cells[k] or 0) | bit
  if colour then self.colour[k] = colour end
  if mark then self.mark[k] = mark end
  if trace and not trace[cx] then trace[cx] = cy end
end

function Canvas:line(x0, y0, x1, y1, colour, mark, trace)
  local n = math.max(math.abs(x1 - x0), math.abs(y1 - y0), 1)
  n = math.min(math.ceil(n), 4 * (self.w + self.h))
  for i = 0, n do
    local u = i / n
    self:set(x0 + u * (x1 - x0), y0 + u * (y1 - y0), colour, mark, trace)
  end
end

-- A braille curve's own mark every `every` columns from column `first`
-- (the curve's character there instead of its dots), so curves that share a
-- panel are told apart by shape as well as by colour, as gnuplot's
-- linespoints are: in print, on a monochrome screen, to a colour-blind eye.
function Canvas:mark_curve(trace, mark, colour, first, every)
  self.over = self.over or {}
  for cx = first, self.cols - 1, every do
    local cy = trace[cx]
    if cy then self.over[cy * self.cols + cx] = {mark, colour} end
  end
end

-- Dot-level copy of the grid, for tests and comparisons.
function Canvas:dots()
  local out = {}
  for y = 0, self.h - 1 do
    local row = {}
    for x = 0, self.w - 1 do
      local k = (y // self.dy) * self.cols + x // self.dx
      local bit = self.braille and braille_bit[x % 2][y % 4] or 1
      row[x + 1] = ((self.cells[k] or 0) & bit) ~= 0
    end
    out[y + 1] = row
  end
  return out
end

local palette = {"\27[34m", "\27[31m", "\27[32m", "\27[35m", "\27[36m", "\27[33m"}
-- one mark a curve: a panel draws at most 8 (a study's plot) and most 2 or 3
local ascii_marks = {"*", "o", "+", "x", "#", "@", "%", "&", "=", "$", "~", "^"}
P.marks = ascii_marks

function Canvas:row(r, colour)
  local out = {}
  for cx = 0, self.cols - 1 do
    local k = r * self.cols + cx
    local v = self.cells[k]
    local over = self.over and self.over[k]
    local ch
    if not v then
      ch = " "
    elseif over then
      ch = over[1]
    elseif self.braille then
      ch = utf8.char(0x2800 + v)
    else
      ch = self.mark[k] or "*"
    end
    local c = over and over[2] or self.colour[k]
    if v and colour and c then
      ch = palette[(c - 1) % #palette + 1] .. ch .. "\27[0m"
    end
    out[#out + 1] = ch
  end
  return table.concat(out)
end

---------------------------------------------------------------- options

-- unit = "mm" shows every length channel (SI unit "m") in mm; likewise for
-- angles ("deg"), times ("ms"), forces ("kN"), angular speeds ("rpm"), torques
-- ("Nmm"). A list, unit = {"mm", "rpm"}, sets several. Returns the factor and
-- the unit shown.
local dimension_of = {m = "m", cm = "m", mm = "m", um = "m", rad = "rad", deg = "rad",
  s = "s", ms = "s", us = "s", N = "N", kN = "N", rpm = "rad/s", ["rad/s"] = "rad/s", hz = "rad/s",
  Nm = "N m", Nmm = "N m", ["N m"] = "N m"}
P.dimension_of = dimension_of
local factor_of = {["rad/s"] = 1, ["N m"] = 1}

local function check_unit(u, fname)
  if not dimension_of[u] then
    local names = {}
    for k in pairs(dimension_of) do names[#names + 1] = k end
    table.sort(names)
    internal.raise(string.format("%s: unit must be one of %s, or a list of them (got %s)", fname,
      table.concat(names, ", "), tostring(u)))
  end
end

function P.scale(si_unit, unit_opt, fname)
  if unit_opt then
    local list = type(unit_opt) == "table" and unit_opt or {unit_opt}
    for _, u in ipairs(list) do
      check_unit(u, fname)
      if si_unit == dimension_of[u] then return units[u] or factor_of[u] or 1, u end
    end
  end
  return 1, si_unit
end

local allowed = {title = true, width = true, height = true, unit = true, ascii = true, x = true,
  file = true, window = true, text = true, colour = true}

-- Normalizes h:plot's argument: "name" or {"a", {"b", "c"}, x = ..., ...}.
function P.parse(spec, fname, default_x)
  if type(spec) == "string" then spec = {spec} end
  if type(spec) ~= "table" then
    internal.raise(string.format("%s: give a channel name or a table such as {\"valve.z\", x = \"phi\"} (got %s)",
      fname, type(spec)))
  end
  for k in pairs(spec) do
    if type(k) ~= "number" and not allowed[k] then
      internal.raise(string.format("%s: unknown option '%s' (allowed: title, width, height, unit, ascii, x, file, window, text, colour)",
        fname, tostring(k)))
    end
  end
  local panels = {}
  for i, p in ipairs(spec) do
    if type(p) == "string" then p = {p} end
    if type(p) ~= "table" or #p == 0 then
      internal.raise(string.format("%s: panel %d must be a channel name or a list of names", fname, i))
    end
    panels[#panels + 1] = p
  end
  if #panels == 0 then internal.raise(fname .. ": name at least one channel to plot") end
  P.check_sizes(spec, fname)
  return panels, spec.x or default_x, spec
end

-- The options every plot bounds: width and height (a plot of 1e9 columns is
-- a string of gigabytes), and a title that is text.
function P.check_sizes(spec, fname)
  for _, k in ipairs{"width", "height"} do
    local v = spec[k]
    if v ~= nil and (type(v) ~= "number" or v ~= math.floor(v) or v < 4 or v > 2000) then
      internal.raise(string.format("%s: %s must be a whole number from 4 to 2000 (got %s)", fname, k, tostring(v)))
    end
  end
  if spec.title ~= nil and type(spec.title) ~= "string" then
    internal.raise(string.format("%s: title must be a string (got %s)", fname, type(spec.title)))
  end
end

---------------------------------------------------------------- terminal plot

-- A panel's head: its label, then a key naming every curve by its mark (and
-- its colour, when there is colour), on as many lines as the width needs;
-- never "(+N more)". Returns the lines (without the left margin).
local function head_lines(pan, width, margin, colour, txt)
  local items = {}
  if #pan.curves > 1 then
    for _, c in ipairs(pan.curves) do
      local sym = c.mark
      if colour then sym = palette[(c.colour - 1) % #palette + 1] .. sym .. "\27[0m" end
      items[#items + 1] = {sym .. " " .. txt(c.name), 2 + utf8.len(txt(c.name))}
    end
  end
  if (pan.hidden or 0) > 0 then
    local t = string.format("(%d curves not drawn)", pan.hidden)
    items[#items + 1] = {t, #t}
  end
  local label = txt(pan.label)
  local lines, cur, used = {}, label, utf8.len(label)
  local room = width - margin
  for i, it in ipairs(items) do
    local sep = (i == 1 and cur == label) and 3 or 2
    if used + sep + it[2] > room and used > 2 then
      lines[#lines + 1] = cur
      cur, used = "  " .. it[1], 2 + it[2]
    else
      cur, used = cur .. string.rep(" ", sep) .. it[1], used + sep + it[2]
    end
  end
  lines[#lines + 1] = cur
  return lines
end

-- data = {x = {...}, xlabel = "phi [deg]", panels = {{label = "...", curves =
-- {{y = {...}, name = "..."}, ...}}, ...}}; returns the lines of the plot.
-- Without a height, the panels share the terminal's rows (P.rows, less the
-- prompt's two), from 4 to 14 rows a panel, so a plot fits an 80x24 screen.
function P.render(data, opts)
  local braille = not opts.ascii and P.utf8_locale()
  local colour = opts.colour
  if colour == nil then colour = P.colour_ok() end
  local width = opts.width or P.columns()
  local npan = #data.panels
  local margin = 10
  local cols = math.max(10, width - margin - 1)
  local x = data.x
  local xlo, xhi = math.huge, -math.huge
  local function widen(list)
    for _, v in ipairs(list) do
      if v < xlo then xlo = v end
      if v > xhi then xhi = v end
    end
  end
  widen(x)
  for _, pan in ipairs(data.panels) do
    for _, c in ipairs(pan.curves) do if c.x then widen(c.x) end end
  end
  local xa, xb, xticks, xstep = P.axis(xlo, xhi, math.max(2, cols // 12), data.xlabel:find("%[deg%]"))
  if xlo > xa + 0.25 * xstep or xhi < xb - 0.25 * xstep then xa, xb = xlo, xhi end
  if not (xb > xa) then xa, xb = xa - math.max(1, math.abs(xa) * 1e-6), xb + math.max(1, math.abs(xb) * 1e-6) end   -- 3e19 - 1 == 3e19
  local vbar = braille and "┤" or "|"
  -- plain ASCII spells units with ^ (m/s^2), as the ASCII fallback promises
  local function txt(str)
    if braille then return str end
    return (str:gsub("²", "^2"):gsub("³", "^3"):gsub("°", " deg"):gsub("…", "..."))
  end
  -- every curve its colour (counted over the plot) and its mark (in its panel)
  local ci = 0
  local heads = {}
  for p, pan in ipairs(data.panels) do
    for k, c in ipairs(pan.curves) do
      ci = ci + 1
      c.colour = ci
      c.mark = ascii_marks[(k - 1) % #ascii_marks + 1]
    end
    heads[p] = head_lines(pan, width, margin, colour, txt)
  end
  local ph = opts.height
  if not ph then
    local used = 3 + (opts.title and 1 or 0)
    for _, hl in ipairs(heads) do used = used + #hl end
    ph = math.max(4, math.min(14, (P.rows() - 2 - used) // npan))
  end
  local lines = {}
  if opts.title then lines[#lines + 1] = string.rep(" ", margin) .. opts.title end
  for p, pan in ipairs(data.panels) do
    local ylo, yhi = math.huge, -math.huge
    for _, c in ipairs(pan.curves) do
      for _, v in ipairs(c.y) do
        if v == v and math.abs(v) ~= math.huge then
          if v < ylo then ylo = v end
          if v > yhi then yhi = v end
        end
      end
    end
    if ylo == math.huge then ylo, yhi = 0, 1 end
    local ya, yb, yticks, ystep = P.axis(ylo, yhi, math.max(2, ph // 3))
    -- without colour, curves sharing a panel are drawn in their marks (one
    -- character a cell), not in braille dots that all look alike; with
    -- colour, in braille with their marks along them
    local marks = not colour and #pan.curves > 1
    local pbraille = braille and not marks
    local cv = P.canvas(cols, ph, pbraille)
    local every = math.max(8, 4 * #pan.curves)
    for k, c in ipairs(pan.curves) do
      local prevx, prevy
      local cx = c.x or x
      local trace = {}
      for i = 1, #cx do
        local v = c.y[i]
        if v == v and math.abs(v) ~= math.huge then
          local px = (cx[i] - xa) / (xb - xa) * (cv.w - 1)
          local py = (yb - v) / (yb - ya) * (cv.h - 1)
          if prevx then cv:line(prevx, prevy, px, py, c.colour, c.mark, trace)
          else cv:set(px, py, c.colour, c.mark, trace) end
          prevx, prevy = px, py
        else
          prevx = nil
        end
      end
      c.trace = trace
    end
    if pbraille and #pan.curves > 1 then
      -- the marks after every curve is drawn, so no later curve covers them
      for k, c in ipairs(pan.curves) do
        cv:mark_curve(c.trace, c.mark, c.colour, 2 + (k - 1) * (every // #pan.curves), every)
      end
    end
    for _, c in ipairs(pan.curves) do c.trace = nil end
    for _, hl in ipairs(heads[p]) do lines[#lines + 1] = string.rep(" ", margin) .. hl end
    local labels = {}
    for _, t in ipairs(yticks) do
      local r = math.floor(math.floor((yb - t) / (yb - ya) * (cv.h - 1) + 0.5) / cv.dy)
      if r >= 0 and r < ph and not labels[r] then labels[r] = P.tick_label(t, ystep) end
    end
    for r = 0, ph - 1 do
      local lab = labels[r]
      local left = lab and string.format("%" .. (margin - 1) .. "s", lab:sub(1, margin - 1)) .. vbar
        or string.rep(" ", margin - 1) .. (braille and "│" or "|")
      lines[#lines + 1] = left .. cv:row(r, colour and not marks)
    end
  end
  -- the shared x axis
  local axis, under = {}, {}
  for i = 1, cols do axis[i] = braille and "─" or "-" end
  for i = 1, cols + margin + 12 do under[i] = " " end
  for _, t in ipairs(xticks) do
    if t >= xa - 1e-9 * (xb - xa) and t <= xb + 1e-9 * (xb - xa) then
      local c = math.floor((t - xa) / (xb - xa) * (cols - 1) + 0.5) + 1
      axis[c] = braille and "┬" or "+"
      local lab = P.tick_label(t, xstep)
      local start = margin + c - (#lab // 2)
      -- the last label ends at the axis's end, so the plot keeps its width
      if start + #lab - 1 > margin + cols then start = margin + cols - #lab + 1 end
      local free = true
      for k = start - 1, start + #lab do if under[k] ~= " " and under[k] ~= nil then free = false end end
      if free and start >= 1 then
        for k = 1, #lab do under[start + k - 1] = lab:sub(k, k) end
      end
    end
  end
  lines[#lines + 1] = string.rep(" ", margin - 1) .. (braille and "└" or "+") .. table.concat(axis)
  lines[#lines + 1] = (table.concat(under):gsub("%s+$", ""))
  lines[#lines + 1] = string.rep(" ", margin) .. txt(data.xlabel)
  return lines
end

---------------------------------------------------------------- gnuplot

local function shell_quote(s) return "'" .. s:gsub("'", "'\\''") .. "'" end

function P.have_gnuplot()
  local p = io.popen("command -v gnuplot 2>/dev/null")
  local out = p and p:read("a") or ""
  if p then p:close() end
  return out:match("%S") ~= nil
end

-- Every file of the Lua side goes through the C writer (internal.write_atomic:
-- a temporary file made exclusively beside path, renamed over it; the error
-- says why, e.g. "No space left on device").
local function write_atomic(path, text, fname)
  local ok, err = pcall(internal.write_atomic, path, text, fname)
  if not ok then internal.raise(tostring(err)) end
end
P.write_atomic = write_atomic

-- gnuplot exits 0 when it cannot write its output (a full disk): a figure is
-- kept only if it is whole, by its format's trailer.
local function figure_complete(path, ext)
  local f = io.open(path, "rb")
  if not f then return false, "nothing" end
  local size = f:seek("end")
  if size == 0 then f:close() return false, "nothing" end
  f:seek("set", math.max(0, size - 1024))
  local tail = f:read("a") or ""
  f:close()
  local whole = (ext == "svg" and tail:find("</svg>%s*$")) or (ext == "png" and tail:sub(-8) == "IEND\174\066\096\130")
    or (ext == "pdf" and tail:find("%%%%EOF%s*$"))
  if whole then return true end
  return false, string.format("an incomplete file (%d bytes)", size)
end

local function gp_string(s) return "'" .. tostring(s):gsub("'", "''") .. "'" end

-- Writes base.dat and base.gp beside the figure, runs gnuplot into a
-- temporary file, and renames it into place. Labels are literal text
-- (noenhanced: valve.z_rigid keeps its underscore, never a subscript). The
-- script names its data and figure by the paths as given, so `gnuplot
-- base.gp` re-runs it from the folder camdyn ran in, and from anywhere when
-- the path was absolute; gnuplot runs here, not in the figure's folder.
function P.gnuplot(data, opts, fname)
  local file, window = opts.file, opts.window
  -- a bad file name is named as such, whether or not gnuplot is installed
  if file and file:find("\0", 1, true) then internal.raise(fname .. ": the file name must not contain a NUL byte") end
  local ext0 = file and (file:match("%.(%w+)$") or ""):lower()
  if file and ext0 ~= "svg" and ext0 ~= "png" and ext0 ~= "pdf" then
    internal.raise(string.format("%s: file must end in .svg, .png or .pdf (got '%s')", fname, file))
  end
  if not P.have_gnuplot() then
    internal.raise(fname .. ": gnuplot is not installed: apt-get install gnuplot-nox (terminal plots work without it)")
  end
  local term, ext
  if file then
    ext = file:match("%.(%w+)$")
    ext = ext and ext:lower()
    local w, h = opts.width or 900, opts.height or math.max(300, 260 * #data.panels)
    if ext == "svg" then
      term = string.format("svg size %d,%d dynamic noenhanced font 'Sans,11' background '#ffffff'", w, h)
    elseif ext == "png" then
      term = string.format("pngcairo size %d,%d noenhanced font 'Sans,10' background '#ffffff'", w, h)
    elseif ext == "pdf" then
      term = string.format("pdfcairo size %.2fin,%.2fin noenhanced font 'Sans,10'", w / 100, h / 100)
    else
      internal.raise(string.format("%s: file must end in .svg, .png or .pdf (got '%s')", fname, file))
    end
  else
    if not os.getenv("DISPLAY") and not os.getenv("WAYLAND_DISPLAY") then
      internal.raise(fname .. ": window = true needs a display (DISPLAY is not set); use file = \"plot.svg\"")
    end
    local p = io.popen("gnuplot -e 'set terminal' 2>&1")
    local terms = p:read("a")
    p:close()
    term = terms:find("%f[%w]qt%f[%W]") and "qt" or terms:find("%f[%w]wxt%f[%W]") and "wxt"
      or terms:find("%f[%w]x11%f[%W]") and "x11"
    if not term then
      internal.raise(fname .. ": this gnuplot has no window terminal: apt-get install gnuplot-qt")
    end
  end
  local base = file and file:gsub("%.%w+$", "") or os.tmpname()
  local dat, gp = base .. ".dat", base .. ".gp"
  -- data: x then every curve, one column each
  local cols, heads = {data.x}, {"# " .. data.xlabel}
  local xlo, xhi = math.huge, -math.huge
  local function widen(list) for _, v in ipairs(list) do xlo, xhi = math.min(xlo, v), math.max(xhi, v) end end
  widen(data.x)
  local nrow = #data.x
  for _, pan in ipairs(data.panels) do
    for _, c in ipairs(pan.curves) do
      if c.x then   -- an overlaid source has its own x column
        cols[#cols + 1] = c.x
        heads[#heads + 1] = "x of " .. c.name
        widen(c.x)
        nrow = math.max(nrow, #c.x)
        c.xcol = #cols
      end
      cols[#cols + 1] = c.y
      heads[#heads + 1] = c.name
      c.ycol = #cols
    end
  end
  local rows = {table.concat(heads, "\t")}
  for i = 1, nrow do
    local r = {}
    for j, col in ipairs(cols) do
      local v = col[i]
      r[j] = (v and v == v and math.abs(v) ~= math.huge) and string.format("%.10g", v) or "NaN"
    end
    rows[#rows + 1] = table.concat(r, "\t")
  end
  write_atomic(dat, table.concat(rows, "\n") .. "\n", fname)
  local s = {"# written by camdyn; restyle and run: gnuplot " .. gp
      .. (gp:sub(1, 1) ~= "/" and " (from the folder camdyn ran in)" or ""),
    "if (!exists('outfile')) outfile = " .. gp_string(file or ""),
    "set terminal " .. term, "set termoption noenhanced", file and "set output outfile" or "",
    "set datafile separator '\\t'", "set grid", "set key top right",
    -- the x axis ends where the data ends (0 to 360 deg, not 400), and every
    -- panel's plot area starts at the same place, so the panels align
    string.format("set xrange [%.10g:%.10g]", xlo, xhi > xlo and xhi or xlo + 1),
    data.xlabel:find("%[deg%]") and (xhi - xlo >= 180 and "set xtics 90" or "") or "",
    "set lmargin at screen 0.12", "set rmargin at screen 0.96",
    string.format("set multiplot layout %d,1%s", #data.panels,
      opts.title and (" title " .. gp_string(opts.title)) or "")}
  local col = 2
  local datname = dat
  for i, pan in ipairs(data.panels) do
    s[#s + 1] = "set ylabel " .. gp_string(pan.label)
    s[#s + 1] = (i == #data.panels) and ("set xlabel " .. gp_string(data.xlabel)) or "unset xlabel"
    local parts = {}
    for _, c in ipairs(pan.curves) do
      -- without colour (pdf prints, monochrome) each curve also has its own dash
      parts[#parts + 1] = string.format("%s using %d:%d with lines lw 1.5 dt %d title %s", gp_string(datname),
        c.xcol or 1, c.ycol, (col - 2) % 5 + 1, gp_string(c.name))
      col = col + 1
    end
    s[#s + 1] = "plot " .. table.concat(parts, ", ")
  end
  s[#s + 1] = "unset multiplot"
  if not file then s[#s + 1] = "pause mouse close" end
  write_atomic(gp, table.concat(s, "\n") .. "\n", fname)
  if file then
    -- gnuplot writes into a file made exclusively beside the figure (a
    -- planted link at a fixed name would be followed), checked, then renamed
    local okt, tmppath, target = pcall(internal.tempfile, file, fname)
    if not okt then internal.raise(tostring(tmppath)) end
    local cmd = string.format("gnuplot -e %s %s 2>&1", shell_quote("outfile=" .. gp_string(tmppath)),
      shell_quote(gp:sub(1, 1) == "-" and ("./" .. gp) or gp))   -- (a name that starts with - is no option)
    local p = io.popen(cmd)
    local out = p:read("a")
    local ok = p:close()
    if not ok then
      os.remove(tmppath)
      internal.raise(fname .. ": gnuplot failed: " .. out)
    end
    local whole, what = figure_complete(tmppath, ext)
    if not whole then
      os.remove(tmppath)
      internal.raise(string.format("%s: gnuplot wrote %s for '%s' (is the disk full?%s); no file was kept",
        fname, what, file, out:match("%S") and (" it said: " .. out:gsub("%s+$", "")) or ""))
    end
    local okr, rerr = os.rename(tmppath, target)   -- the file a link at `file` names
    if not okr then
      os.remove(tmppath)
      internal.raise(fname .. ": cannot write '" .. file .. "': " .. tostring(rerr))
    end
    return file
  end
  os.execute("gnuplot " .. shell_quote(gp) .. " >/dev/null 2>&1 &")
  return true
end

---------------------------------------------------------------- sources

-- The x channel: phi in degrees, t in ms (unless unit says otherwise).
local function x_channel(src, name, unit_opt, fname)
  if name == "crank" then   -- crank degrees: twice the cam angle, a four-stroke engine (issue 23.2)
    local xs = src:get("phi")
    for i, v in ipairs(xs) do xs[i] = 2 * v / units.deg end
    return xs, "crank angle, CA [deg]"
  end
  local xs = src:get(name)
  local si = src:unit(name)
  local f, shown = P.scale(si, unit_opt, fname)
  if shown == si then
    if si == "rad" then f, shown = units.deg, "deg"
    elseif si == "s" then f, shown = units.ms, "ms" end
  end
  for i, v in ipairs(xs) do xs[i] = v / f end
  return xs, string.format("%s [%s]", name, internal.unit_text(shown))
end

-- Plots channels of anything with get(name) and unit(name): histories,
-- series, sweep results; several sources overlay their curves, one each a
-- channel, named by the source ({{name = "soft", src = h1}, ...}).
function P.plot_sources(sources, spec, fname, default_x)
  local panels, xname, opts = P.parse(spec, fname, default_x or "t")
  local function check(src, name)
    for _, c in ipairs(src:channels()) do if c == name then return end end
    internal.raise(string.format("%s: unknown channel '%s' (channels: %s)", fname, tostring(name),
      table.concat(src:channels(), ", ")))
  end
  local data = {panels = {}}
  local xs = {}
  for k, so in ipairs(sources) do
    check(so.src, xname == "crank" and "phi" or xname)
    xs[k], data.xlabel = x_channel(so.src, xname, opts.unit, fname)
  end
  data.x = xs[1]
  for _, pan in ipairs(panels) do
    local curves, unit, names = {}, nil, {}
    for _, name in ipairs(pan) do
      for k, so in ipairs(sources) do
        check(so.src, name)
        local f, shown = P.scale(so.src:unit(name), opts.unit, fname)
        shown = internal.unit_text(shown)
        if unit and shown ~= unit then
          internal.raise(string.format("%s: the curves of one panel share one unit (%s is in %s, %s in %s): "
            .. "give them panels of their own, {\"%s\", \"%s\"}", fname, names[1], unit, name, shown, names[1], name))
        end
        unit = shown
        local ys = so.src:get(name)
        for i, v in ipairs(ys) do ys[i] = v / f end
        local cname = so.name and (#pan > 1 and (so.name .. " " .. name) or so.name) or name
        curves[#curves + 1] = {y = ys, name = cname, x = #sources > 1 and xs[k] or nil}
      end
      names[#names + 1] = name
    end
    -- one unit a y label; a shared panel's legend names its curves
    local label = #pan == 1 and string.format("%s [%s]", pan[1], unit) or string.format("[%s]", unit)
    data.panels[#data.panels + 1] = {label = label, curves = curves}
  end
  return P.emit(data, opts, fname)
end

function P.plot_source(src, spec, fname, default_x)
  return P.plot_sources({{src = src}}, spec, fname, default_x)
end

-- Prints the plot (or returns its text with text = true), or draws a file.
function P.emit(data, opts, fname)
  if opts.file or opts.window then return P.gnuplot(data, opts, fname) end
  local text = table.concat(P.render(data, opts), "\n")
  if opts.text then return text end
  io.stdout:write(text, "\n")
  io.stdout:flush()
end

---------------------------------------------------------------- h:plot, series:plot, camdyn.plot
local plot = P
local hist_mt = internal.types.History
local series = require("camdyn.series")

-- The plot spec from the arguments: a table as it is, or channel names one
-- panel each, optionally followed by an options table: h:plot("valve.z",
-- "valve.v", {x = "phi"}). Anything else is an error, never silently dropped.
local function plot_spec(fname, first, ...)
  local n = select("#", ...)
  if n == 0 then return first end
  if type(first) ~= "string" then
    internal.raise(string.format("%s: give one table {\"a\", \"b\", x = ...} or channel names, not a %s followed by more",
      fname, type(first)))
  end
  local spec = {first}
  for i = 1, n do
    local v = select(i, ...)
    if type(v) == "string" and #spec == i then
      spec[#spec + 1] = v
    elseif type(v) == "table" and i == n then
      for k, x in pairs(v) do
        if type(k) == "number" then
          internal.raise(fname .. ": after channel names the last table holds options only (x = ..., unit = ...)")
        end
        spec[k] = x
      end
    else
      internal.raise(string.format("%s: argument %d must be a channel name or, last, an options table (got %s)",
        fname, i + 1, type(v)))
    end
  end
  return spec
end

-- h:plot("valve.z"), h:plot("valve.z", "valve.v"), h:plot{"valve.z", {"tappet.y", "valve.z"}, x = "phi",
-- unit = "mm", file = "f.svg"}; h:plot() with no channels shows the valve's lift, velocity and acceleration.
function hist_mt.methods.plot(h, ...)
  local spec = plot_spec("h:plot", ...)
  if spec == nil or (type(spec) == "table" and spec[1] == nil) then
    local full = {"valve.z", "valve.v", "valve.a", x = "phi", unit = "mm"}
    for k, v in pairs(spec or {}) do full[k] = v end
    spec = full
  end
  return plot.plot_source(h, spec, "h:plot", "t")
end

-- series:plot(...); a cam's s-v-a-j series plots its four panels by default.
function series.Series.plot(s, ...)
  local spec = plot_spec("series:plot", ...)
  if spec == nil or (type(spec) == "table" and spec[1] == nil) then
    local t = type(spec) == "table" and spec or {}
    local full = s._c.s and {"s", "v", "a", "j", x = "phi"} or {s._order[2], x = s._order[1]}
    for k, v in pairs(t) do full[k] = v end   -- the options (text = true...) kept either way
    spec = full
  end
  return plot.plot_source(s, spec, "series:plot", "t")
end

-- camdyn.plot{soft = h1, stiff = h2, "valve.z", x = "phi"}: the same
-- channels of several histories (or series) in one plot, a curve each, named
-- by its key; trains are run first with run = {...}. What-if in one line:
-- camdyn.plot{soft = train:with{spring = {stiffness = 15e3}}, stiff = train,
--   "contact.force", run = {speed = 6000*rpm}, x = "phi"}.
local plot_options = {title = true, width = true, height = true, unit = true, ascii = true, x = true,
  file = true, window = true, text = true, colour = true}
function camdyn.plot(spec)
  if type(spec) ~= "table" then
    internal.raise("camdyn.plot: give a table such as {soft = h1, stiff = h2, \"valve.z\"} (got " .. type(spec) .. ")")
  end
  local sources, opts, names = {}, {}, {}
  for k, v in pairs(spec) do
    if type(k) == "number" or plot_options[k] then
      opts[k] = v
    elseif k ~= "run" then
      local mt = getmetatable(v)   -- the types' protected views, as getmetatable gives them
      if mt ~= internal.types.History and mt ~= series.Series and not internal.is_model(v) then
        internal.raise(string.format("camdyn.plot: '%s' must be a history, a series or a train (got %s); "
          .. "the options are %s", tostring(k), type(v), "title, width, height, unit, ascii, x, file, window, text, colour, run"))
      end
      names[#names + 1] = k
    end
  end
  if #names == 0 then internal.raise("camdyn.plot: name what to compare, e.g. {soft = h1, stiff = h2, \"valve.z\"}") end
  table.sort(names)   -- the legend's order: alphabetical
  for _, k in ipairs(names) do
    local v = spec[k]
    if internal.is_model(v) then
      if type(spec.run) ~= "table" then
        internal.raise(string.format("camdyn.plot: '%s' is a train: give run = {speed = ...} to run it", k))
      end
      v = v:run(spec.run)
    end
    sources[#sources + 1] = {name = k, src = v}
  end
  if opts[1] == nil then opts[1] = "valve.z" end
  local default_x = getmetatable(sources[1].src) == series.Series and "t" or "t"
  return plot.plot_sources(sources, opts, "camdyn.plot", default_x)
end

return P
