-- camdyn.draw: drawings to scale, in the terminal (braille or ASCII, equal
-- aspect) and as SVG: the cam's working surface (cam:plot) and the whole
-- mechanism at a cam angle (train:draw, train:animate).
local camdyn = ...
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

return D
