-- camdyn.plot: terminal plots (Unicode braille, 2x4 dots a character, or
-- plain ASCII) and figure files drawn by gnuplot. Used by h:plot, series:plot,
-- cam:plot, res:plot and the mechanism drawing.
local camdyn = ...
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
  return camdyn._term_columns() or 80
end

-- Colour only on a terminal and when NO_COLOR is not set (https://no-color.org).
function P.colour_ok()
  return camdyn._isatty(1) and os.getenv("NO_COLOR") == nil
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

function P.tick_label(v, step)
  if math.abs(v) < step * 1e-9 then return "0" end
  local d = math.max(0, -math.floor(math.log(step, 10) + 1e-9))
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
function Canvas:set(x, y, colour, mark)
  x, y = math.floor(x + 0.5), math.floor(y + 0.5)
  if x < 0 or y < 0 or x >= self.w or y >= self.h then return end
  local cx, cy = x // self.dx, y // self.dy
  local k = cy * self.cols + cx
  local bit = self.braille and braille_bit[x % 2][y % 4] or 1
  self.cells[k] = (self.cells[k] or 0) | bit
  if colour then self.colour[k] = colour end
  if mark then self.mark[k] = mark end
end

function Canvas:line(x0, y0, x1, y1, colour, mark)
  local n = math.max(math.abs(x1 - x0), math.abs(y1 - y0), 1)
  n = math.min(math.ceil(n), 4 * (self.w + self.h))
  for i = 0, n do
    local u = i / n
    self:set(x0 + u * (x1 - x0), y0 + u * (y1 - y0), colour, mark)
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
local ascii_marks = {"*", "o", "+", "x", "#", "@"}

function Canvas:row(r, colour)
  local out = {}
  for cx = 0, self.cols - 1 do
    local k = r * self.cols + cx
    local v = self.cells[k]
    local ch
    if not v then
      ch = " "
    elseif self.braille then
      ch = utf8.char(0x2800 + v)
    else
      ch = self.mark[k] or "*"
    end
    if v and colour and self.colour[k] then
      ch = palette[(self.colour[k] - 1) % #palette + 1] .. ch .. "\27[0m"
    end
    out[#out + 1] = ch
  end
  return table.concat(out)
end

---------------------------------------------------------------- options

-- unit = "mm" shows every length channel (SI unit "m") in mm; likewise for
-- angles ("deg") and times ("ms"). Returns the factor and the unit shown.
local dimension_of = {m = "m", cm = "m", mm = "m", um = "m", rad = "rad", deg = "rad",
  s = "s", ms = "s", us = "s", N = "N", kN = "N"}

function P.scale(si_unit, unit_opt, fname)
  if unit_opt then
    local dim = dimension_of[unit_opt]
    if not dim then
      camdyn._raise(string.format("%s: unit must be one of mm, cm, um, m, deg, rad, ms, us, s, N, kN (got %s)",
        fname, tostring(unit_opt)))
    end
    if si_unit == dim then return units[unit_opt], unit_opt end
  end
  return 1, si_unit
end

local allowed = {title = true, width = true, height = true, unit = true, ascii = true, x = true,
  file = true, window = true, text = true, colour = true}

-- Normalizes h:plot's argument: "name" or {"a", {"b", "c"}, x = ..., ...}.
function P.parse(spec, fname, default_x)
  if type(spec) == "string" then spec = {spec} end
  if type(spec) ~= "table" then
    camdyn._raise(string.format("%s: give a channel name or a table such as {\"valve.z\", x = \"phi\"} (got %s)",
      fname, type(spec)))
  end
  for k in pairs(spec) do
    if type(k) ~= "number" and not allowed[k] then
      camdyn._raise(string.format("%s: unknown option '%s' (allowed: title, width, height, unit, ascii, x, file, window, text)",
        fname, tostring(k)))
    end
  end
  local panels = {}
  for i, p in ipairs(spec) do
    if type(p) == "string" then p = {p} end
    if type(p) ~= "table" or #p == 0 then
      camdyn._raise(string.format("%s: panel %d must be a channel name or a list of names", fname, i))
    end
    panels[#panels + 1] = p
  end
  if #panels == 0 then camdyn._raise(fname .. ": name at least one channel to plot") end
  for _, k in ipairs{"width", "height"} do
    local v = spec[k]
    if v ~= nil and (type(v) ~= "number" or v ~= math.floor(v) or v < 4 or v > 2000) then
      camdyn._raise(string.format("%s: %s must be a whole number from 4 to 2000 (got %s)", fname, k, tostring(v)))
    end
  end
  return panels, spec.x or default_x, spec
end

---------------------------------------------------------------- terminal plot

-- data = {x = {...}, xlabel = "phi [deg]", panels = {{label = "...", curves =
-- {{y = {...}, name = "..."}, ...}}, ...}}; returns the lines of the plot.
function P.render(data, opts)
  local braille = not opts.ascii and P.utf8_locale()
  local colour = opts.colour
  if colour == nil then colour = P.colour_ok() end
  local width = opts.width or P.columns()
  local npan = #data.panels
  local ph = opts.height or (npan == 1 and 14 or math.max(5, math.floor(24 / npan)))
  local margin = 10
  local cols = math.max(10, width - margin - 1)
  local x = data.x
  local xlo, xhi = math.huge, -math.huge
  for _, v in ipairs(x) do
    if v < xlo then xlo = v end
    if v > xhi then xhi = v end
  end
  local xa, xb, xticks, xstep = P.axis(xlo, xhi, math.max(2, cols // 12), data.xlabel:find("%[deg%]"))
  if xlo > xa + 0.25 * xstep or xhi < xb - 0.25 * xstep then xa, xb = xlo, xhi end
  if not (xb > xa) then xa, xb = xa - 1, xb + 1 end
  local vbar = braille and "┤" or "|"
  local lines = {}
  if opts.title then lines[#lines + 1] = string.rep(" ", margin) .. opts.title end
  local ci = 0
  for _, pan in ipairs(data.panels) do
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
    local cv = P.canvas(cols, ph, braille)
    local head = {}
    for k, c in ipairs(pan.curves) do
      ci = ci + 1
      c.colour = ci
      c.mark = ascii_marks[(k - 1) % #ascii_marks + 1]
      local prevx, prevy
      for i = 1, #x do
        local v = c.y[i]
        if v == v and math.abs(v) ~= math.huge then
          local px = (x[i] - xa) / (xb - xa) * (cv.w - 1)
          local py = (yb - v) / (yb - ya) * (cv.h - 1)
          if prevx then cv:line(prevx, prevy, px, py, ci, c.mark) else cv:set(px, py, ci, c.mark) end
          prevx, prevy = px, py
        else
          prevx = nil
        end
      end
      if #pan.curves > 1 then
        local sym = braille and "━" or c.mark
        local used = utf8.len(pan.label) + 3
        for _, hd in ipairs(head) do used = used + hd[2] + 2 end
        local item_len = 2 + utf8.len(c.name)
        if colour then sym = palette[(ci - 1) % #palette + 1] .. sym .. "\27[0m" end
        if margin + used + item_len <= width then head[#head + 1] = {sym .. " " .. c.name, item_len} end
      end
    end
    local items = {}
    for k, hd in ipairs(head) do items[k] = hd[1] end
    lines[#lines + 1] = string.rep(" ", margin) .. pan.label .. (#items > 0 and ("   " .. table.concat(items, "  ")) or "")
    local labels = {}
    for _, t in ipairs(yticks) do
      local r = math.floor(math.floor((yb - t) / (yb - ya) * (cv.h - 1) + 0.5) / cv.dy)
      if r >= 0 and r < ph and not labels[r] then labels[r] = P.tick_label(t, ystep) end
    end
    for r = 0, ph - 1 do
      local lab = labels[r]
      local left = lab and string.format("%" .. (margin - 1) .. "s", lab:sub(1, margin - 1)) .. vbar
        or string.rep(" ", margin - 1) .. (braille and "│" or "|")
      lines[#lines + 1] = left .. cv:row(r, colour)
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
      local free = true
      for k = start - 1, start + #lab do if under[k] ~= " " and under[k] ~= nil then free = false end end
      if free and start >= 1 then
        for k = 1, #lab do under[start + k - 1] = lab:sub(k, k) end
      end
    end
  end
  lines[#lines + 1] = string.rep(" ", margin - 1) .. (braille and "└" or "+") .. table.concat(axis)
  lines[#lines + 1] = (table.concat(under):gsub("%s+$", ""))
  lines[#lines + 1] = string.rep(" ", margin) .. data.xlabel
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

local function write_atomic(path, text, fname)
  local tmp = path .. ".tmp"
  local f, err = io.open(tmp, "w")
  if not f then camdyn._raise(string.format("%s: cannot write '%s': %s", fname, path, tostring(err))) end
  local ok = f:write(text)
  ok = f:close() and ok
  if not ok or not os.rename(tmp, path) then
    os.remove(tmp)
    camdyn._raise(string.format("%s: cannot write '%s'", fname, path))
  end
end
P.write_atomic = write_atomic

local function gp_string(s) return "'" .. tostring(s):gsub("'", "''") .. "'" end

-- Writes base.dat and base.gp beside the figure, runs gnuplot into a
-- temporary file, and renames it into place.
function P.gnuplot(data, opts, fname)
  local file, window = opts.file, opts.window
  if not P.have_gnuplot() then
    camdyn._raise(fname .. ": gnuplot is not installed: apt-get install gnuplot-nox (terminal plots work without it)")
  end
  local term, ext
  if file then
    ext = file:match("%.(%w+)$")
    ext = ext and ext:lower()
    local w, h = opts.width or 900, opts.height or math.max(300, 260 * #data.panels)
    if ext == "svg" then
      term = string.format("svg size %d,%d dynamic enhanced font 'Sans,11' background '#ffffff'", w, h)
    elseif ext == "png" then
      term = string.format("pngcairo size %d,%d enhanced font 'Sans,10' background '#ffffff'", w, h)
    elseif ext == "pdf" then
      term = string.format("pdfcairo size %.2fin,%.2fin enhanced font 'Sans,10'", w / 100, h / 100)
    else
      camdyn._raise(string.format("%s: file must end in .svg, .png or .pdf (got '%s')", fname, file))
    end
  else
    if not os.getenv("DISPLAY") and not os.getenv("WAYLAND_DISPLAY") then
      camdyn._raise(fname .. ": window = true needs a display (DISPLAY is not set); use file = \"plot.svg\"")
    end
    local p = io.popen("gnuplot -e 'set terminal' 2>&1")
    local terms = p:read("a")
    p:close()
    term = terms:find("%f[%w]qt%f[%W]") and "qt" or terms:find("%f[%w]wxt%f[%W]") and "wxt"
      or terms:find("%f[%w]x11%f[%W]") and "x11"
    if not term then
      camdyn._raise(fname .. ": this gnuplot has no window terminal: apt-get install gnuplot-qt")
    end
  end
  local base = file and file:gsub("%.%w+$", "") or os.tmpname()
  local dat, gp = base .. ".dat", base .. ".gp"
  -- data: x then every curve, one column each
  local cols, heads = {data.x}, {"# " .. data.xlabel}
  for _, pan in ipairs(data.panels) do
    for _, c in ipairs(pan.curves) do
      cols[#cols + 1] = c.y
      heads[#heads + 1] = c.name
    end
  end
  local rows = {table.concat(heads, "\t")}
  for i = 1, #data.x do
    local r = {}
    for j, col in ipairs(cols) do
      local v = col[i]
      r[j] = (v == v and math.abs(v) ~= math.huge) and string.format("%.10g", v) or "NaN"
    end
    rows[#rows + 1] = table.concat(r, "\t")
  end
  write_atomic(dat, table.concat(rows, "\n") .. "\n", fname)
  local s = {"# written by camdyn; restyle and run: gnuplot " .. gp:match("[^/]*$"),
    "if (!exists('outfile')) outfile = " .. gp_string(file and file:match("[^/]*$") or ""),
    "set terminal " .. term, file and "set output outfile" or "",
    "set datafile separator '\\t'", "set grid", "set key top right",
    string.format("set multiplot layout %d,1%s", #data.panels,
      opts.title and (" title " .. gp_string(opts.title)) or "")}
  local col = 2
  local datname = dat:match("[^/]*$")
  if not file then datname = dat end
  for i, pan in ipairs(data.panels) do
    s[#s + 1] = "set ylabel " .. gp_string(pan.label)
    s[#s + 1] = (i == #data.panels) and ("set xlabel " .. gp_string(data.xlabel)) or "unset xlabel"
    local parts = {}
    for _, c in ipairs(pan.curves) do
      parts[#parts + 1] = string.format("%s using 1:%d with lines lw 1.5 title %s", gp_string(datname), col, gp_string(c.name))
      col = col + 1
    end
    s[#s + 1] = "plot " .. table.concat(parts, ", ")
  end
  s[#s + 1] = "unset multiplot"
  if not file then s[#s + 1] = "pause mouse close" end
  write_atomic(gp, table.concat(s, "\n") .. "\n", fname)
  local dir = file and (file:match("^(.*)/[^/]*$") or ".") or "."
  if file then
    local tmpname = file:match("[^/]*$") .. ".tmp"
    local cmd = string.format("cd %s && gnuplot -e %s %s 2>&1", shell_quote(dir),
      shell_quote("outfile=" .. gp_string(tmpname)), shell_quote(gp:match("[^/]*$")))
    local p = io.popen(cmd)
    local out = p:read("a")
    local ok = p:close()
    local tmppath = dir .. "/" .. tmpname
    if not ok then
      os.remove(tmppath)
      camdyn._raise(fname .. ": gnuplot failed: " .. out)
    end
    if not os.rename(tmppath, file) then
      os.remove(tmppath)
      camdyn._raise(fname .. ": cannot write '" .. file .. "'")
    end
    return file
  end
  os.execute("gnuplot " .. shell_quote(gp) .. " >/dev/null 2>&1 &")
  return true
end

---------------------------------------------------------------- sources

-- The x channel: phi in degrees, t in ms (unless unit says otherwise).
local function x_channel(src, name, unit_opt, fname)
  local xs = src:get(name)
  local si = src:unit(name)
  local f, shown
  local dim = unit_opt and dimension_of[unit_opt]
  if si == "rad" and dim ~= "rad" then f, shown = units.deg, "deg"
  elseif si == "s" and dim ~= "s" then f, shown = units.ms, "ms"
  else f, shown = P.scale(si, unit_opt, fname) end
  for i, v in ipairs(xs) do xs[i] = v / f end
  return xs, string.format("%s [%s]", name, shown)
end

-- Plots channels of anything with get(name) and unit(name): histories,
-- series, sweep results.
function P.plot_source(src, spec, fname, default_x)
  local panels, xname, opts = P.parse(spec, fname, default_x or "t")
  local chans = {}
  for _, c in ipairs(src:channels()) do chans[c] = true end
  local function check(name)
    if not chans[name] then
      camdyn._raise(string.format("%s: unknown channel '%s' (channels: %s)", fname, tostring(name),
        table.concat(src:channels(), ", ")))
    end
  end
  check(xname)
  local data = {panels = {}}
  data.x, data.xlabel = x_channel(src, xname, opts.unit, fname)
  for _, pan in ipairs(panels) do
    local curves, unitset = {}, {}
    for _, name in ipairs(pan) do
      check(name)
      local f, shown = P.scale(src:unit(name), opts.unit, fname)
      local ys = src:get(name)
      for i, v in ipairs(ys) do ys[i] = v / f end
      curves[#curves + 1] = {y = ys, name = name}
      unitset[#unitset + 1] = shown
    end
    local label = #pan == 1 and string.format("%s [%s]", pan[1], unitset[1])
      or string.format("[%s]", table.concat(unitset, ", "))
    data.panels[#data.panels + 1] = {label = label, curves = curves}
  end
  return P.emit(data, opts, fname)
end

-- Prints the plot (or returns its text with text = true), or draws a file.
function P.emit(data, opts, fname)
  if opts.file or opts.window then return P.gnuplot(data, opts, fname) end
  local text = table.concat(P.render(data, opts), "\n")
  if opts.text then return text end
  io.stdout:write(text, "\n")
  io.stdout:flush()
end

return P
