-- camdyn.draw: drawings to scale, in the terminal (braille or ASCII, equal
-- aspect) and as SVG, and the methods that draw and animate: the cam's
-- working surface (cam:plot), the whole mechanism at a cam angle (train:draw,
-- train:animate, ct:draw) and as a run moved it (h:draw, h:animate).
local camdyn, internal = ...
local P = require("camdyn.plot")
local D = {}

-- A shape: {pts = {{x, y}, ...}, closed = bool, colour = n, name = "..."}.
local function rot(p, phi)
  local c, s = math.cos(phi), math.sin(phi)
  return {c * p[1] - s * p[2], s * p[1] + c * p[2]}
end

local function circle(cx, cy, r, n)
  local pts = {}
  n = n or 96
  for i = 0, n - 1 do
    local a = 2 * math.pi * i / n
    pts[#pts + 1] = {cx + r * math.cos(a), cy + r * math.sin(a)}
  end
  return pts
end

local function bounds(shapes)
  local x0, x1, y0, y1 = math.huge, -math.huge, math.huge, -math.huge
  for _, s in ipairs(shapes) do
    for _, p in ipairs(s.pts) do
      x0, x1 = math.min(x0, p[1]), math.max(x1, p[1])
      y0, y1 = math.min(y0, p[2]), math.max(y1, p[2])
    end
  end
  return {x0, x1, y0, y1}
end

-- Terminal rendering with equal scales in x and y. A braille dot is square
-- (a character is 2 x 4 dots and about twice as tall as wide); an ASCII cell
-- is one dot, twice as tall as wide.
function D.render(shapes, opts)
  opts = opts or {}
  local braille = not opts.ascii and P.utf8_locale()
  local colour = opts.colour
  if colour == nil then colour = P.colour_ok() end
  local b = opts.bounds or bounds(shapes)
  local cols = opts.width or math.min(P.columns(), 100)
  local sx = braille and 2 or 1
  local aspect = braille and 1 or 0.5     -- dot height / dot width in screen units
  local w = cols * sx
  local scale = (w - 1) / math.max(b[2] - b[1], 1e-12)              -- dots per metre in x
  -- rows to keep the scales equal; without a height at most 60 (or as many
  -- as columns), the scale shrunk to fit: a mechanism thrown metres apart (a
  -- run of absurd masses) once drew 1.5 million rows
  local rows = opts.height or math.min(math.max(60, cols),
    math.max(4, math.ceil((b[4] - b[3]) * scale * aspect / (braille and 4 or 1)) + 1))
  local cv = P.canvas(cols, rows, braille)
  local hs = (cv.h - 1) / math.max(b[4] - b[3], 1e-12)
  local ys = math.min(scale * aspect, hs)      -- dots per metre in y
  local xs = ys / aspect
  local ox = ((cv.w - 1) - (b[2] - b[1]) * xs) / 2
  local oy = ((cv.h - 1) - (b[4] - b[3]) * ys) / 2
  local function map(p) return ox + (p[1] - b[1]) * xs, oy + (b[4] - p[2]) * ys end
  for i, s in ipairs(shapes) do
    local n = #s.pts
    local last = s.closed and n or n - 1
    for k = 1, last do
      local x0, y0 = map(s.pts[k])
      local x1, y1 = map(s.pts[k % n + 1])
      cv:line(x0, y0, x1, y1, s.colour or i, s.mark)
    end
    if n == 1 then cv:set(map(s.pts[1])) end
  end
  local lines = {}
  if opts.title then lines[1] = opts.title end
  for r = 0, cv.rows - 1 do lines[#lines + 1] = (cv:row(r, colour):gsub("%s+$", "")) end
  return table.concat(lines, "\n"), cv
end

local svg_colours = {"#1f4e9c", "#c0392b", "#27ae60", "#8e44ad", "#16a085", "#d68910", "#555555"}

-- An SVG of the shapes (y up), written atomically; mm on the axes' scale.
function D.svg(shapes, path, opts, fname)
  opts = opts or {}
  local b = bounds(shapes)
  local pad = 0.05 * math.max(b[2] - b[1], b[4] - b[3])
  local x0, y0 = b[1] - pad, b[3] - pad
  local w, h = b[2] - b[1] + 2 * pad, b[4] - b[3] + 2 * pad
  local px = opts.width or 800
  local out = {string.format('<?xml version="1.0" encoding="UTF-8"?>\n' ..
    '<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" viewBox="%.6f %.6f %.6f %.6f">',
    px, math.floor(px * h / w + 0.5), x0 * 1e3, -(y0 + h) * 1e3, w * 1e3, h * 1e3)}
  if opts.title then
    out[#out + 1] = string.format('<title>%s</title>', opts.title:gsub("&", "&amp;"):gsub("<", "&lt;"))
  end
  out[#out + 1] = '<rect x="' .. x0 * 1e3 .. '" y="' .. -(y0 + h) * 1e3 .. '" width="' .. w * 1e3 ..
    '" height="' .. h * 1e3 .. '" fill="#ffffff"/>'
  for i, s in ipairs(shapes) do
    local pts = {}
    for _, p in ipairs(s.pts) do pts[#pts + 1] = string.format("%.4f,%.4f", p[1] * 1e3, -p[2] * 1e3) end
    out[#out + 1] = string.format('<%s points="%s" fill="none" stroke="%s" stroke-width="%.3f"><title>%s</title></%s>',
      s.closed and "polygon" or "polyline", table.concat(pts, " "), svg_colours[((s.colour or i) - 1) % #svg_colours + 1],
      0.004 * math.max(w, h) * 1e3, s.name or "", s.closed and "polygon" or "polyline")
  end
  out[#out + 1] = "</svg>\n"
  P.write_atomic(path, table.concat(out, "\n"), fname)
  return path
end

---------------------------------------------------------------- cams

-- The cam's working surface, turned by phi into the ground frame, with its
-- base circle. Bounds are centred on the shaft so phi and phi + pi mirror.
function D.cam_shapes(cam, phi, n)
  local info = cam:info()
  local pts = {}
  for _, p in ipairs(cam:surface(n or 360)) do pts[#pts + 1] = rot(p, phi) end
  local shapes = {
    {pts = pts, closed = true, colour = 1, name = "cam surface", mark = "*"},
    {pts = circle(0, 0, info.base_radius), closed = true, colour = 7, name = "base circle", mark = "."},
    {pts = {{-0.08 * info.base_radius, 0}, {0.08 * info.base_radius, 0}}, colour = 7, name = "shaft"},
    {pts = {{0, -0.08 * info.base_radius}, {0, 0.08 * info.base_radius}}, colour = 7, name = "shaft"},
  }
  local r = 0
  for _, p in ipairs(pts) do r = math.max(r, math.sqrt(p[1] ^ 2 + p[2] ^ 2)) end
  r = r * 1.05
  return shapes, {-r, r, -r, r}
end

---------------------------------------------------------------- the mechanism

-- The mechanism at cam angle phi, to scale: cam, tappet (or roller or knife),
-- rocker with its pivot, valve, spring. `pose` says where the moving parts are
-- drawn when they are not where the rigid train puts them (a compliant run,
-- see D.compliant_pose): {y = the tappet's lift, psi = the rocker's angle,
-- z = the valve's opening, top = the depth of the valve's top below the
-- rocker's pivot (z, unless a lash gap opens above it), surge = the middle
-- coil's departure (along the valve's opening)}, in metres and radians.
function D.train_shapes(train, phi, pose)
  local p = train:params()
  local cam = train:cam()
  local info = cam:info()
  local f = info.follower
  if not pose then
    local st = train:state(phi)
    pose = {y = st["tappet.y"], psi = st["rocker.psi"], z = st["valve.z"]}
  end
  local y = pose.y
  local rb = info.base_radius
  local l1, l2 = p.rocker.l1, p.rocker.l2
  local shapes = D.cam_shapes(cam, phi)
  local eps = f.offset or 0
  local face, top0
  local tw = math.max(0.7 * rb, 8e-3)
  if f.kind == "flat" then
    face = rb + y
    local chk = cam:check()
    tw = math.max(tw, 1.2 * (chk.face_width or 0))
    top0 = rb
  else
    local rr = f.radius or 0
    local d = math.sqrt((rb + rr) ^ 2 - eps ^ 2)
    local cy = d + y
    if f.kind == "roller" then
      shapes[#shapes + 1] = {pts = circle(eps, cy, rr, 48), closed = true, colour = 2, name = "roller"}
      face = cy
    else
      shapes[#shapes + 1] = {pts = {{eps - 0.15 * tw, cy + 0.3 * tw}, {eps, cy}, {eps + 0.15 * tw, cy + 0.3 * tw}},
        colour = 2, name = "knife edge"}
      face = cy + 0.3 * tw
    end
    top0 = face - y
  end
  local th = 0.8 * tw
  shapes[#shapes + 1] = {pts = {{eps - tw / 2, face}, {eps + tw / 2, face}, {eps + tw / 2, face + th},
    {eps - tw / 2, face + th}}, closed = true, colour = 2, name = "tappet"}
  -- rocker: l1 sin(psi) = y; the pivot sits l1 beside the tappet's top at zero lift
  local psi = pose.psi
  local px, py = eps + l1, top0 + th
  local a = {px - l1 * math.cos(psi), py + l1 * math.sin(psi)}
  local v = {px + l2 * math.cos(psi), py - l2 * math.sin(psi)}
  shapes[#shapes + 1] = {pts = {a, {px, py}, v}, colour = 3, name = "rocker"}
  shapes[#shapes + 1] = {pts = circle(px, py, 0.06 * l1, 24), closed = true, colour = 3, name = "pivot O4"}
  -- valve: stem straight down from the rocker's tip, head at the bottom
  local vx = px + l2
  local z = pose.z
  local ls = 1.6 * l2
  local tip = py - z
  local foot = tip - ls
  local hw = 0.35 * l2
  shapes[#shapes + 1] = {pts = {{vx, py - (pose.top or z)}, {vx, foot}}, colour = 4, name = "valve stem"}
  shapes[#shapes + 1] = {pts = {{vx - 0.1 * hw, foot}, {vx - hw, foot - 0.12 * l2}, {vx + hw, foot - 0.12 * l2},
    {vx + 0.1 * hw, foot}}, closed = true, colour = 4, name = "valve head"}
  -- the seat: where the head rests when closed
  local seat = py - ls - 0.12 * l2
  shapes[#shapes + 1] = {pts = {{vx - 1.6 * hw, seat}, {vx - 1.05 * hw, seat}}, colour = 7, name = "seat"}
  shapes[#shapes + 1] = {pts = {{vx + 1.05 * hw, seat}, {vx + 1.6 * hw, seat}}, colour = 7, name = "seat"}
  -- spring between the retainer on the stem and the fixed spring seat
  local ret = tip - 0.15 * ls
  local base = py - 0.15 * ls - 0.6 * ls
  local sw = 0.25 * l2
  shapes[#shapes + 1] = {pts = {{vx - 1.3 * sw, ret}, {vx + 1.3 * sw, ret}}, colour = 5, name = "retainer"}
  shapes[#shapes + 1] = {pts = {{vx - 1.3 * sw, base}, {vx + 1.3 * sw, base}}, colour = 7, name = "spring seat"}
  local coil = {}
  local nz = 12
  -- a surging spring: the coils along a half sine through the middle coil's
  -- departure (the first surge mode's shape), never past a third of its length
  local surge = math.max(-1, math.min(1, (pose.surge or 0) / (0.33 * (ret - base))))
  for i = 0, nz do
    local yy = ret + (base - ret) * i / nz - surge * 0.33 * (ret - base) * math.sin(math.pi * i / nz)
    local xx = (i == 0 or i == nz) and vx or (i % 2 == 1 and vx - sw or vx + sw)
    coil[#coil + 1] = {xx, yy}
  end
  shapes[#shapes + 1] = {pts = coil, colour = 5, name = "spring"}
  return shapes
end

---------------------------------------------------------------- a compliant run

-- Gaps of a compliant run are hundredths of a millimetre, a braille dot of
-- the drawing one or two millimetres: drawn to scale they cannot be seen. The
-- factor that draws the largest gap `largest` (m) about a fifth of the
-- rocker's valve arm l2 long (several dots): the 1, 2 or 5 times a power of
-- ten nearest (in ratio) to 0.2 l2 / largest; never below 1 (true scale) nor
-- above 1e4.
function D.gap_scale(largest, l2)
  if not (largest > 0) then return 1 end
  local raw = 0.2 * l2 / largest
  if raw <= 1 then return 1 end
  local best, dist = 1, math.huge
  local p = 10 ^ math.floor(math.log(raw, 10))
  for _, m in ipairs{1, 2, 5, 10} do
    local d = math.abs(math.log(m * p / raw))
    if d < dist then best, dist = m * p, d end
  end
  return math.min(best, 1e4)
end

-- Where the parts of a compliant run's state `st` (its channels) are drawn,
-- every open gap `s` times its size and the elastic deflections (micrometres)
-- left out:
-- - the tappet rides s × cam.gap above the cam, and the rocker follows it;
-- - the valve stands where the rocker would hold it through its real lash,
--   max(0, (l2/l1) y_drawn − lash), plus s times how far it is off that:
--   a valve flying ahead of the rocker or bouncing off its seat is drawn s
--   times as far;
-- - the valve's stem ends s × lash.gap below the rocker's tip: the stem's
--   drawn length, not the valve's lift, gives up the room for the magnified
--   lash, so the lift stays true.
-- `k` is ct:terms() (ratio, lash); `l1` the rocker's tappet arm. Returns the
-- pose for D.train_shapes.
function D.compliant_pose(st, k, l1, s)
  local r, lash = k.ratio, k.lash
  local y = st["cam.lift"] + s * st["cam.gap"]
  local held = math.max(0, r * st["tappet.y"] - lash)        -- where the real rocker holds the valve
  local off = math.max(0, st["valve.z"] - held)               -- flying ahead of it, or off the seat
  local z = math.max(0, r * y - lash) + s * off
  return {y = y, psi = math.asin(math.max(-1, math.min(1, y / l1))), z = z, top = r * y + s * st["lash.gap"],
    surge = s * st["spring.surge"]}
end

---------------------------------------------------------------- drawing and animation methods
local draw, plot = D, P
local T = internal.types
local cam_mt, hist_mt, ct_mt = T.Cam, T.History, T.Compliant
local tmethods = T.Train.__index
local fmt = internal.fmt
local units = camdyn.units
local mm, deg = fmt.mm, fmt.deg

local function check_opts(opts, fname, allowed)
  if opts == nil then return {} end
  if type(opts) ~= "table" then internal.raise(fname .. ": options must be a table (got " .. type(opts) .. ")") end
  for k in pairs(opts) do
    if not allowed[k] then
      local names = {}
      for n in pairs(allowed) do names[#names + 1] = n end
      table.sort(names)
      internal.raise(string.format("%s: unknown option '%s' (allowed: %s)", fname, tostring(k), table.concat(names, ", ")))
    end
  end
  -- a drawing's size in characters (or an SVG's in pixels): bounded, so a
  -- huge width cannot grow a string of gigabytes
  for k, hi in pairs{width = 4000, height = 2000} do
    local v = opts[k]
    if v ~= nil and (type(v) ~= "number" or v ~= math.floor(v) or v < 4 or v > hi) then
      internal.raise(string.format("%s: %s must be a whole number from 4 to %d (got %s)", fname, k, hi, tostring(v)))
    end
  end
  return opts
end

local function check_phi(phi, fname)
  if type(phi) ~= "number" or phi ~= phi or math.abs(phi) == math.huge then
    internal.raise(fname .. ": phi must be a finite number, rad (got " .. tostring(phi) .. ")")
  end
end

-- cam:plot{phi = 0, width, height, ascii, text, file = "cam.svg"}: the working
-- surface (x-y, equal aspect) with the base circle.
function cam_mt.__index.plot(c, opts)
  opts = check_opts(opts, "cam:plot", {phi = true, width = true, height = true, ascii = true, text = true,
    file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "cam:plot")
  local shapes, b = draw.cam_shapes(c, phi)
  local title = opts.title or (tostring(c):gsub("^cam%s+", "") .. string.format("   (φ = %s)", deg(phi)))
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "cam:plot") end
  local text = draw.render(shapes, {bounds = b, width = opts.width or 60, height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- train:draw(phi) or train:draw{phi = ..., file = "mech.svg", width, ascii, text}
function tmethods.draw(tr, opts)
  if type(opts) == "number" then opts = {phi = opts} end
  opts = check_opts(opts, "train:draw", {phi = true, width = true, height = true, ascii = true, text = true,
    file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "train:draw")
  local shapes = draw.train_shapes(tr, phi)
  local st = tr:state(phi)
  local title = opts.title or string.format("φ = %s   lift %s   valve %s   spring %s N", deg(phi),
    mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "train:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- Checks the options animations share; the error names the caller.
local function check_animation(opts, fname)
  local fps = opts.fps or 20
  if type(fps) ~= "number" or not (fps >= 1 and fps <= 60) then
    internal.raise(fname .. ": fps must be from 1 to 60 (got " .. tostring(fps) .. ")")
  end
  for _, k in ipairs{"width", "height"} do
    local v = opts[k]
    if v ~= nil and (math.type(v) ~= "integer" and not (type(v) == "number" and v == math.floor(v)) or v < 4 or v > 1000) then
      internal.raise(string.format("%s: %s must be a whole number from 4 to 1000 (got %s)", fname, k, tostring(v)))
    end
  end
  local n = opts.frames
  if n ~= nil and (type(n) ~= "number" or n ~= math.floor(n) or n < 1 or n > 100000) then
    internal.raise(fname .. ": frames must be a whole number from 1 to 100000 (got " .. tostring(n) .. ")")
  end
  return fps
end

-- The bounds of every frame's shapes together: one fixed scale.
local function bounds_of(frames)
  local b = {math.huge, -math.huge, math.huge, -math.huge}
  for _, shapes in ipairs(frames) do
    for _, sh in ipairs(shapes) do
      for _, p in ipairs(sh.pts) do
        b[1], b[2] = math.min(b[1], p[1]), math.max(b[2], p[1])
        b[3], b[4] = math.min(b[3], p[2]), math.max(b[4], p[2])
      end
    end
  end
  return b
end

-- Plays frames in the terminal: frame(i) returns the shapes and title of
-- frame i (0-based) of n, drawn at the fixed `bounds`, each over the last with
-- every line cleared, sized to fit the terminal's rows (less the title's
-- lines and the prompt that follows); a key or Ctrl-C stops it quietly and
-- the terminal is restored.
local function play(frame, n, bounds, opts, fps, title_lines)
  local rows = opts.height or math.max(4, (internal.term_rows and internal.term_rows() or tonumber(os.getenv("LINES")) or 24)
    - 2 - title_lines)
  local width = opts.width or math.min(plot.columns(), 80)
  local tty = internal.isatty(1)
  local out = io.stdout
  local ok, err = pcall(function()
    if tty then out:write("\27[?25l\27[H\27[2J") end
    for i = 0, n - 1 do
      local shapes, title = frame(i)
      local text = draw.render(shapes, {bounds = bounds, width = width, height = rows,
        ascii = opts.ascii, colour = opts.colour, title = title})
      if tty then
        out:write("\27[H", (text:gsub("\n", "\27[K\n")), "\27[K\n\27[J")
      else
        out:write(text, "\n")
      end
      out:flush()
      if internal.wait_key(1 / fps) then break end
    end
  end)
  if tty then out:write("\27[?25h") end
  out:flush()
  if not ok then
    -- Ctrl-C is how a lecturer stops it: not an error (told by the kernel's
    -- flag, not by the words of an error: see lua/sweep.lua)
    if internal.interrupt_pending() then
      internal.clear_interrupt()
      return
    end
    error(err, 0)
  end
end

-- train:animate{speed = omega, revolutions = 1, fps = 20, width, height}: plays
-- the mechanism in the terminal at one fixed scale (the bounds of the whole
-- revolution).
function tmethods.animate(tr, opts)
  opts = check_opts(opts, "train:animate", {speed = true, revolutions = true, fps = true, width = true,
    height = true, ascii = true, frames = true, colour = true})
  local w = opts.speed or 30 * units.rpm
  if type(w) ~= "number" or not (w > 0) or w == math.huge then
    internal.raise("train:animate: speed must be a number > 0, rad/s (got " .. tostring(w) .. ")")
  end
  local fps = check_animation(opts, "train:animate")
  local rev = opts.revolutions or 1
  if type(rev) ~= "number" or not (rev > 0 and rev <= 100) then
    internal.raise("train:animate: revolutions must be in (0, 100] (got " .. tostring(rev) .. ")")
  end
  local frames = opts.frames or math.max(2, math.floor(rev * 2 * math.pi / w * fps + 0.5))
  local probe = {}
  for k = 0, 23 do probe[#probe + 1] = draw.train_shapes(tr, 2 * math.pi * k / 24) end
  play(function(i)
    local phi = rev * 2 * math.pi * i / frames
    local st = tr:state(phi)
    return draw.train_shapes(tr, phi), string.format("φ = %s   lift %s   valve %s   spring %s N", deg(phi),
      mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  end, frames, bounds_of(probe), opts, fps, 1)
end

---------------------------------------------------------------- runs drawn
-- h:draw(t) and h:animate{} draw the mechanism as a run moved it: a rigid
-- run where its train puts the parts; a compliant run with its gaps (the
-- follower off the cam, the lash, the valve off its seat) drawn `gaps` times
-- their size (draw.compliant_pose), so a float or a bounce can be seen.

local function is_compliant(h) return h:info().model == "compliant" end

-- The gap scale of a compliant history: opts.gaps, else one that makes its
-- largest gap visible (draw.gap_scale).
local function gap_scale_of(h, opts, fname)
  local s = opts.gaps
  if s ~= nil then
    if type(s) ~= "number" or not (s >= 1 and s <= 1e6) then
      internal.raise(fname .. ": gaps must be a number from 1 (true scale) to 1e6 (got " .. tostring(s) .. ")")
    end
    return s
  end
  local _, cam_gap = h:range("cam.gap")
  local _, lash_gap = h:range("lash.gap")
  local largest = math.max(cam_gap, lash_gap)
  local b = h:measure("bounce_height")
  if b == b then largest = math.max(largest, b) end
  return draw.gap_scale(largest, h:model():train():params().rocker.l2)
end

-- The shapes and title lines of a history's state st.
local function history_frame(h, st, s)
  local model = h:model()
  local head = string.format("t = %s ms   φ = %s   ", fmt.num(st.t * 1e3, 4), deg(st.phi))
  if st.omega and h:info().drive ~= "speed" then head = head .. string.format("%s rpm   ", fmt.num(st.omega / units.rpm, 4)) end
  if not is_compliant(h) then
    local pose = {y = st["tappet.y"], psi = st["rocker.psi"], z = st["valve.z"]}
    return draw.train_shapes(model, st.phi, pose), head .. string.format("lift %s   valve %s   spring %s N",
      mm(st["tappet.y"]), mm(st["valve.z"]), fmt.num(st["spring.force"], 4))
  end
  local tr = model:train()
  local pose, gaps = draw.compliant_pose(st, model:terms(), tr:params().rocker.l1, s)
  local function gap(v) return v > 0 and mm(v) or "0" end
  local z = st["valve.z"]
  local title = head .. string.format("valve %s (rigid %s)", z > 0 and mm(z) or "shut", mm(st["valve.z_rigid"]))
    .. "\n" .. string.format("gaps%s:  cam %s   lash %s", s == 1 and " (true scale)" or (" drawn ×" .. string.format("%g", s)),
      gap(st["cam.gap"]), gap(st["lash.gap"]))
  return draw.train_shapes(tr, st.phi, pose), title
end

local draw_opts = {t = true, phi = true, gaps = true, width = true, height = true, ascii = true, text = true,
  file = true, title = true, colour = true}

-- h:draw(t) or h:draw{t = ..., phi = ..., gaps = s, width, height, ascii, text, file}
function hist_mt.methods.draw(h, opts)
  if type(opts) == "number" then opts = {t = opts} end
  opts = check_opts(opts, "h:draw", draw_opts)
  local i = h:info()
  local st
  if opts.t ~= nil and opts.phi ~= nil then internal.raise("h:draw: give t or phi, not both") end
  if opts.phi ~= nil then
    check_phi(opts.phi, "h:draw")
    local lo, hi = h:range("phi")
    if opts.phi < lo - 1e-9 or opts.phi > hi + 1e-9 then
      internal.raise(string.format("h:draw: phi must be within the run's %s … %s (got %s)", deg(lo), deg(hi), deg(opts.phi)))
    end
    st = h:at_angle(opts.phi)
  else
    local t = opts.t or i.t0
    if type(t) ~= "number" or not (t >= i.t0 - 1e-12 and t <= i.t1 + 1e-12) then
      internal.raise(string.format("h:draw: t must be within the run's %s … %s s (got %s); a cam angle is h:draw{phi = ...}",
        fmt.num(i.t0, 4), fmt.num(i.t1, 4), tostring(t)))
    end
    st = h:at(math.max(i.t0, math.min(i.t1, t)))
  end
  local s = is_compliant(h) and gap_scale_of(h, opts, "h:draw") or 1
  local shapes, title = history_frame(h, st, s)
  title = opts.title or title
  if opts.file then return draw.svg(shapes, opts.file, {title = title:gsub("\n", "   "), width = opts.width}, "h:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

-- h:animate{from = phi0, to = phi1, duration = 4, fps = 20, gaps = s, width, height}: plays the run in
-- slow motion, at the run's own times, one fixed scale and one gap scale for every frame.
function hist_mt.methods.animate(h, opts)
  opts = check_opts(opts, "h:animate", {from = true, to = true, duration = true, fps = true, gaps = true,
    width = true, height = true, ascii = true, frames = true, colour = true})
  local fps = check_animation(opts, "h:animate")
  local i = h:info()
  local t0, t1 = i.t0, i.t1
  local lo, hi = h:range("phi")
  for _, k in ipairs{"from", "to"} do
    local v = opts[k]
    if v ~= nil then
      check_phi(v, "h:animate")
      if v < lo - 1e-9 or v > hi + 1e-9 then
        internal.raise(string.format("h:animate: %s must be a cam angle within the run's %s … %s (got %s)", k,
          deg(lo), deg(hi), deg(v)))
      end
    end
  end
  if opts.from then t0 = h:at_angle(opts.from).t end
  if opts.to then t1 = h:at_angle(opts.to).t end
  if not (t1 > t0) then internal.raise("h:animate: from must come before to") end
  local dur = opts.duration or 4
  if type(dur) ~= "number" or not (dur > 0 and dur <= 600) then
    internal.raise("h:animate: duration must be in (0, 600] seconds (got " .. tostring(dur) .. ")")
  end
  local n = opts.frames or math.max(2, math.floor(dur * fps + 0.5))
  local s = is_compliant(h) and gap_scale_of(h, opts, "h:animate") or 1
  local function time_of(k)   -- (clamped: t0 + (t1 - t0) k/(n - 1) can round one ulp past t1)
    return n == 1 and t0 or math.max(t0, math.min(t1, t0 + (t1 - t0) * k / (n - 1)))
  end
  -- Frames are made as they are shown (10,000 frames built first took 7.7 s
  -- and 850 MB before the first one showed). One fixed scale for all of them
  -- from a probe: up to 48 instants evenly spaced, and those where a part
  -- reaches its extreme (the lift, the rocker, the valve, the gaps, the coils).
  local probe = {}
  local m = math.min(n, 48)
  for k = 0, m - 1 do
    probe[#probe + 1] = history_frame(h, h:at(time_of(m == 1 and 0 or math.floor(k * (n - 1) / (m - 1) + 0.5))), s)
  end
  local have = {}
  for _, c in ipairs(h:channels()) do have[c] = true end
  for _, c in ipairs{"tappet.y", "rocker.psi", "valve.z", "cam.gap", "lash.gap", "spring.surge", "cam.lift"} do
    if have[c] then
      for _, f in ipairs{h.max, h.min} do
        local okx, _, t = pcall(f, h, c)
        if okx and type(t) == "number" and t >= t0 and t <= t1 then probe[#probe + 1] = history_frame(h, h:at(t), s) end
      end
    end
  end
  play(function(k) return history_frame(h, h:at(time_of(k)), s) end, n, bounds_of(probe), opts, fps,
    is_compliant(h) and 2 or 1)
end

-- ct:draw(phi) or ct:draw{phi = ..., gaps = s, ...}: the compliant train at
-- rest at cam angle phi, every contact closed; its lash drawn `gaps` times.
function ct_mt.__index.draw(ct, opts)
  if type(opts) == "number" then opts = {phi = opts} end
  opts = check_opts(opts, "ct:draw", {phi = true, gaps = true, width = true, height = true, ascii = true,
    text = true, file = true, title = true, colour = true})
  local phi = opts.phi or 0
  check_phi(phi, "ct:draw")
  local k, tr = ct:terms(), ct:train()
  local y = tr:cam():eval(phi)
  local s = opts.gaps
  if s ~= nil and (type(s) ~= "number" or not (s >= 1 and s <= 1e6)) then
    internal.raise("ct:draw: gaps must be a number from 1 (true scale) to 1e6 (got " .. tostring(s) .. ")")
  end
  s = s or draw.gap_scale(k.lash, tr:params().rocker.l2)
  local lash = math.max(0, k.lash - k.ratio * y)
  local st = {["cam.lift"] = y, ["cam.gap"] = 0, ["lash.gap"] = lash, ["spring.surge"] = 0, ["tappet.y"] = y,
    ["valve.z"] = math.max(0, k.ratio * y - k.lash)}
  local pose = draw.compliant_pose(st, k, tr:params().rocker.l1, s)
  local title = opts.title or string.format("φ = %s   lift %s   valve %s   lash %s%s", deg(phi), mm(y),
    mm(math.max(0, k.ratio * y - k.lash)), lash > 0 and mm(lash) or "0 (taken up)",
    s == 1 and "" or (", drawn ×" .. string.format("%g", s)))
  local shapes = draw.train_shapes(tr, phi, pose)
  if opts.file then return draw.svg(shapes, opts.file, {title = title, width = opts.width}, "ct:draw") end
  local text = draw.render(shapes, {width = opts.width or math.min(plot.columns(), 80), height = opts.height,
    ascii = opts.ascii, colour = opts.colour, title = title})
  if opts.text then return text end
  print(text)
end

return D
