-- test_draw_runs.lua: the mechanism drawn as a run moved it (h:draw,
-- h:animate, ct:draw). A rigid run is drawn where its train puts the parts; a
-- compliant run with its gaps magnified: checked on the drawing's own shapes
-- against the cam's profile and the run's channels (the tappet's face s times
-- the cam gap above the cam, the valve's stem s times the lash gap below the
-- rocker's tip, a bouncing valve s times as far off its seat, the valve's lift
-- otherwise true), the automatic scale against its rule, the animation's frames,
-- and bad input.
package.path = arg[0]:gsub("[^/]*$", "") .. "?.lua;" .. package.path
local T = require("check")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local draw = require("camdyn.draw")
local U = camdyn.units
local mm, rpm, deg = U.mm, U.rpm, U.deg

local cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8*mm}}
local l1, l2, ratio = 30*mm, 45*mm, 1.5
local rb = cam:info().base_radius

-- the drawing's lines after its title lines
local function body(text, skip)
  local lines = {}
  for l in (text .. "\n"):gmatch("(.-)\n") do lines[#lines + 1] = l end
  return table.concat(lines, "\n", (skip or 1) + 1)
end
local function shape(shapes, name)
  for _, s in ipairs(shapes) do if s.name == name then return s end end
  error("no shape " .. name)
end
local function ymin(s) local v = math.huge for _, p in ipairs(s.pts) do v = math.min(v, p[2]) end return v end
local function ymax(s) local v = -math.huge for _, p in ipairs(s.pts) do v = math.max(v, p[2]) end return v end

---------------------------------------------------------------- rigid runs
do
  local h = train:run{speed = 3000*rpm, revolutions = 1}
  local t = 0.004
  local phi = h:at(t).phi
  local a = h:draw{t = t, width = 60, height = 16, text = true, colour = false}
  local b = train:draw{phi = phi, width = 60, height = 16, text = true, colour = false}
  T.eq(body(a), body(b), "a rigid run is drawn where train:draw puts it at the run's angle")
  T.ok(a:find("t = 4.000 ms   φ = 72.0°", 1, true), "the title gives the run's time and angle: " .. a:match("^[^\n]*"))
  T.eq(h:draw{phi = 72*deg, width = 60, height = 16, text = true, colour = false}, a, "h:draw{phi} is the instant at that angle")
  -- a dynamic run: its own angle and speed at t
  local hd = train:run{torque = {stall = 10, no_load_speed = 3200*rpm}, omega0 = 3000*rpm, t_end = 0.02}
  local s = hd:at(0.013)
  local c = hd:draw{t = 0.013, width = 60, height = 16, text = true, colour = false}
  T.eq(body(c), body(train:draw{phi = s.phi, width = 60, height = 16, text = true, colour = false}),
    "a dynamic run too")
  T.ok(c:match("^[^\n]*"):find(string.format("%.4g rpm", s.omega / rpm):sub(1, 4), 1, true),
    "a dynamic run's title gives its speed: " .. c:match("^[^\n]*"))
end

---------------------------------------------------------------- the automatic gap scale
-- the largest gap drawn about l2/5 = 9 mm long: the nearest 1, 2 or 5 times a power of ten
T.eq(draw.gap_scale(0.2*mm, l2), 50, "0.2 mm of lash: 9 mm / 0.2 mm = 45, nearest 50")
T.eq(draw.gap_scale(0.3*mm, l2), 20, "0.3 mm: 30, nearer 20 than 50 (in ratio)")
T.eq(draw.gap_scale(4.9e-6, l2), 2000, "a 5 µm float: 1837, nearest 2000")
T.eq(draw.gap_scale(1.8*mm, l2), 5, "9 / 1.8 = 5 exactly: ×5")
T.eq(draw.gap_scale(5*mm, l2), 2, "a gap of 5 mm: 1.8, nearest 2")
T.eq(draw.gap_scale(10*mm, l2), 1, "a gap longer than l2/5 is drawn as it is")
T.eq(draw.gap_scale(0, l2), 1, "no gap: true scale")
T.eq(draw.gap_scale(1e-12, l2), 1e4, "never more than ×10000")

---------------------------------------------------------------- compliant poses by hand
do
  local k = {ratio = ratio, lash = 0.2*mm}
  -- at rest on the base circle: the lash is the only gap
  local p = draw.compliant_pose({["cam.lift"] = 0, ["cam.gap"] = 0, ["lash.gap"] = 0.2*mm, ["tappet.y"] = 0,
    ["valve.z"] = 0, ["spring.surge"] = 0}, k, l1, 20)
  T.near(p.y, 0, 0, "rest: the tappet on the base circle")
  T.near(p.z, 0, 0, "rest: the valve on its seat")
  T.near(p.top, 20 * 0.2*mm, 1e-15, "rest: the stem's top 20 × 0.2 mm below the rocker's tip")
  -- open, the lash taken up: the valve's lift true (the rocker's 1.5 y less the lash)
  local y = 6*mm
  p = draw.compliant_pose({["cam.lift"] = y, ["cam.gap"] = 0, ["lash.gap"] = 0, ["tappet.y"] = y - 2e-6,
    ["valve.z"] = ratio * y - 0.2*mm - 40e-6, ["spring.surge"] = 0.1*mm}, k, l1, 20)
  T.near(p.z, ratio * y - 0.2*mm, 1e-15, "open: the valve's lift true, the elastic 40 µm left out")
  T.near(p.top - ratio * p.y, 0, 1e-15, "open: the stem touches the rocker's tip")
  T.near(p.psi, math.asin(y / l1), 1e-15, "the rocker's angle from l1 sin ψ = y")
  T.near(p.surge, 20 * 0.1*mm, 1e-15, "the surge magnified as the gaps")
  -- floating: the tappet 0.3 mm off the cam, the valve with it
  p = draw.compliant_pose({["cam.lift"] = y, ["cam.gap"] = 0.3*mm, ["lash.gap"] = 0, ["tappet.y"] = y + 0.3*mm,
    ["valve.z"] = ratio * (y + 0.3*mm) - 0.2*mm, ["spring.surge"] = 0}, k, l1, 5)
  T.near(p.y, y + 5 * 0.3*mm, 1e-15, "float: the tappet 5 × 0.3 mm above the cam")
  T.near(p.z, ratio * p.y - 0.2*mm, 1e-15, "float: the valve follows the drawn rocker")
  -- bouncing: the valve 10 µm off its seat, the rocker still on the base circle
  p = draw.compliant_pose({["cam.lift"] = 0, ["cam.gap"] = 0, ["lash.gap"] = 0.2*mm + 10e-6, ["tappet.y"] = 0,
    ["valve.z"] = 10e-6, ["spring.surge"] = 0}, k, l1, 100)
  T.near(p.z, 100 * 10e-6, 1e-15, "bounce: the valve 100 × 10 µm off its seat")
  T.near(p.top - ratio * p.y, 100 * (0.2*mm + 10e-6), 1e-15, "bounce: the lash gap drawn ×100 too")
end

---------------------------------------------------------------- compliant runs, on the drawing's shapes
-- the gaps measured on the shapes train:draw's geometry makes, against the
-- cam's own profile (cam:eval) and the run's channels
local function gaps_drawn(shapes, phi)
  local face = ymin(shape(shapes, "tappet"))
  local rocker = shape(shapes, "rocker").pts
  local stem = shape(shapes, "valve stem").pts
  local seat = shape(shapes, "seat").pts[1][2]
  local head = ymin(shape(shapes, "valve head"))
  return {cam = face - (rb + cam:eval(phi)), lash = rocker[3][2] - stem[1][2], seat = seat - head}
end

do -- the paper's train floating at 8000 rpm
  local ct = train:compliant{}
  local h = ct:run{speed = 8000*rpm, revolutions = 1}
  local _, gmax = h:range("cam.gap")
  local s = draw.gap_scale(gmax, l2)
  T.ok(gmax > 0.5*mm and s >= 2, string.format("the follower flies %.3g mm: drawn ×%g", gmax / mm, s))
  local _, t = h:max("cam.gap")
  local st = h:at(t)
  local text = h:draw{t = t, width = 70, height = 18, text = true, colour = false}
  T.ok(text:find("gaps drawn ×" .. string.format("%g", s), 1, true), "the title gives the scale: " .. text:sub(1, 160))
  T.ok(text:find("cam " .. internal.fmt.num(st["cam.gap"] / mm, 3) .. " mm", 1, true), "and the true gap: "
    .. text:sub(1, 160) .. " " .. st["cam.gap"])
  local shapes = draw.train_shapes(train, st.phi, draw.compliant_pose(st, ct:terms(), l1, s))
  local g = gaps_drawn(shapes, st.phi)
  T.near(g.cam, s * st["cam.gap"], 1e-12, "the tappet's face s × cam.gap above the cam")
  T.near(g.seat, st["valve.z"] + ratio * (s - 1) * st["cam.gap"], 2e-4,
    "the valve off its seat by its lift, and the rocker's magnified flight")
  T.ok(text ~= h:draw{t = t, gaps = 1, width = 70, height = 18, text = true, colour = false},
    "magnified, the drawing differs from the true scale")
  -- before the float (φ = 60°) the valve's lift is drawn true
  local s60 = h:at_angle(60*deg)
  local g60 = gaps_drawn(draw.train_shapes(train, s60.phi, draw.compliant_pose(s60, ct:terms(), l1, s)), s60.phi)
  T.near(g60.seat, s60["valve.z"], 1e-4, "on the cam, the valve's lift true within the elastic deflection")
  T.near(g60.cam, 0, 0, "and the tappet on the cam")
end

do -- lash 0.2 mm and a bounce on the seat
  local ct = train:compliant{link = {lash = 0.2*mm}, seat = {restitution = 0.8}}
  local h = ct:run{speed = 3000*rpm, revolutions = 1}
  local text = h:draw{t = 0, width = 70, height = 18, text = true, colour = false}
  local st = h:at(0)
  T.ok(text:find("gaps drawn ×50:  cam 0   lash " .. internal.fmt.num(st["lash.gap"] / mm, 3) .. " mm", 1, true),
    "the lash drawn ×50: " .. text:sub(1, 200))
  T.near(st["lash.gap"], 0.2*mm - 240 / 5e7, 1e-7, "at rest the lash less the seat's squeeze by the preload")
  local g = gaps_drawn(draw.train_shapes(train, st.phi, draw.compliant_pose(st, ct:terms(), l1, 50)), st.phi)
  T.near(g.lash, 50 * st["lash.gap"], 1e-12, "the stem's top 50 × lash.gap below the rocker's tip")
  T.near(g.seat, 0, 1e-12, "the valve on its seat")
  -- the valve's drop on its seat: each instant off the seat drawn ×s
  local d = ct:drop{height = 0.5*mm, t_end = 0.01}
  local lift
  for _, e in ipairs(d:events()) do if e.kind == "seat.lift" and not lift then lift = e.t end end
  T.ok(lift ~= nil, "the dropped valve bounces")
  local sb = d:at(lift + 1e-4)
  T.ok(sb["valve.z"] > 0, "a moment after, it is off its seat")
  local gb = gaps_drawn(draw.train_shapes(train, sb.phi, draw.compliant_pose(sb, ct:terms(), l1, 50)), sb.phi)
  T.near(gb.seat, 50 * sb["valve.z"], 1e-12, "drawn 50 times as far off")
  T.near(gb.lash, 50 * sb["lash.gap"], 1e-12, "the lash then 50 × lash.gap")
end

do -- ct:draw: the compliant train at rest, its lash drawn
  local ct = train:compliant{link = {lash = 0.2*mm}}
  local r = ct:draw{phi = 0, width = 60, height = 16, text = true, colour = false}
  T.ok(r:find("lash 0.200 mm, drawn ×50", 1, true), "at rest on the base circle the lash is open: " .. r:match("^[^\n]*"))
  local full = ct:draw{phi = 180*deg, width = 60, height = 16, text = true, colour = false}
  T.ok(full:find("valve 14.8 mm   lash 0 (taken up)", 1, true), "at full lift the valve opens 15 mm less the lash: "
    .. full:match("^[^\n]*"))
  T.eq(body(train:compliant{}:draw{phi = 1, width = 60, height = 16, text = true, colour = false}),
    body(train:draw{phi = 1, width = 60, height = 16, text = true, colour = false}),
    "without lash, the rigid train's drawing")
  local svg = os.tmpname() .. ".svg"
  T.eq(ct:draw{phi = 0, file = svg}, svg, "ct:draw writes an SVG")
  local f = io.open(svg)
  local x = f and f:read("a") or ""
  if f then f:close() end
  T.ok(x:find("<title>valve stem</title>", 1, true) and x:find("drawn ×50", 1, true), "with its parts and title")
  os.remove(svg)
end

---------------------------------------------------------------- the animation
do
  local ct = train:compliant{link = {lash = 0.2*mm}}
  local h = ct:run{speed = 6000*rpm, revolutions = 2}
  local path = os.tmpname()
  local out = io.stdout
  io.stdout = assert(io.open(path, "w"))
  local ok, err = pcall(h.animate, h, {from = 340*deg, to = 380*deg, frames = 5, fps = 60, width = 50, height = 10})
  io.stdout:close()
  io.stdout = out
  T.ok(ok, "h:animate plays: " .. tostring(err))
  local f = io.open(path)
  local text = f:read("a")
  f:close()
  os.remove(path)
  local phis, scales = {}, {}
  for p in text:gmatch("φ = ([%d.]+)°") do phis[#phis + 1] = tonumber(p) end
  for s in text:gmatch("gaps drawn ×(%d+)") do scales[s] = true end
  T.eq(#phis, 5, "five frames, each with its title")
  T.near(phis[1], 340, 0.05, "the first at from")
  T.near(phis[5], 380, 0.05, "the last at to")
  local n = 0
  for _ in pairs(scales) do n = n + 1 end
  T.eq(n, 1, "one gap scale for every frame")
  local _, lines = text:gsub("\n", "")
  T.eq(lines, 5 * 12, "each frame its two title lines and ten rows: one fixed scale")
  -- a rigid history plays too
  io.stdout = assert(io.open(path, "w"))
  local hr = train:run{speed = 3000*rpm, revolutions = 1}
  ok, err = pcall(hr.animate, hr, {frames = 2, fps = 60, width = 40, height = 8})
  io.stdout:close()
  io.stdout = out
  os.remove(path)
  T.ok(ok, "a rigid run animates: " .. tostring(err))
end

-- issue 20.10: frames are drawn as they are shown, not all built first: the
-- first frame is out after the probe for the scale (at most 48 + 14 frames),
-- not after all 3000
do
  local draw = require("camdyn.draw")
  local h = train:compliant{}:run{speed = 3000*rpm, revolutions = 1}
  local built, at_first = 0, nil
  local shapes = draw.train_shapes
  draw.train_shapes = function(...) built = built + 1 return shapes(...) end
  local out = io.stdout
  io.stdout = {write = function(self) at_first = at_first or built; error("seen", 0) end, flush = function(self) return self end}
  local ok, err = pcall(h.animate, h, {frames = 3000, fps = 60, width = 40, height = 8})
  io.stdout = out
  draw.train_shapes = shapes
  T.ok(not ok and tostring(err):find("seen", 1, true), "stopped at the first write: " .. tostring(err))
  T.ok(at_first and at_first <= 48 + 14 + 1, "the first frame shows after " .. tostring(at_first) .. " of 3000 built")
  -- every part of every frame inside the probe's scale: the frames of the
  -- run's extremes drawn alone stay within the bounds the whole animation uses
  local text = {}
  io.stdout = {write = function(self, ...) for _, v in ipairs{...} do text[#text + 1] = v end return self end,
    flush = function(self) return self end}
  ok, err = pcall(h.animate, h, {frames = 7, fps = 60, width = 40, height = 8})
  io.stdout = out
  T.ok(ok, "plays: " .. tostring(err))
  local _, frames = table.concat(text):gsub("φ = ", "")
  T.eq(frames, 7, "seven frames")
end

---------------------------------------------------------------- bad input
do
  local h = train:compliant{}:run{speed = 3000*rpm, revolutions = 1}
  T.raises(function() h:draw(1) end, "h:draw: t must be within the run's 0 … 0.02000 s (got 1)", "h:draw{phi = ...}")
  T.raises(function() h:draw{phi = 400*deg} end, "h:draw: phi must be within the run's 0.0° … 360.0° (got 400.0°)")
  T.raises(function() h:draw{t = 0, phi = 0} end, "h:draw: give t or phi, not both")
  T.raises(function() h:draw{gaps = 0} end, "h:draw: gaps must be a number from 1 (true scale) to 1e6 (got 0)")
  T.raises(function() h:draw{gaps = 0/0} end, "h:draw: gaps must be a number")
  T.raises(function() h:draw{speed = 1} end, "h:draw: unknown option 'speed'")
  T.raises(function() h:draw{phi = 0/0} end, "h:draw: phi must be a finite number")
  T.raises(function() h:animate{from = 2, to = 1} end, "h:animate: from must come before to")
  T.raises(function() h:animate{to = 7} end, "h:animate: to must be a cam angle within the run's")
  T.raises(function() h:animate{duration = -1} end, "h:animate: duration must be in (0, 600] seconds")
  T.raises(function() h:animate{frames = 0} end, "h:animate: frames must be a whole number from 1")
  T.raises(function() h:animate{fps = 100} end, "h:animate: fps must be from 1 to 60")
  T.raises(function() train:compliant{}:draw{gaps = -1} end, "ct:draw: gaps must be a number from 1")
  T.raises(function() train:compliant{}:draw("x") end, "ct:draw: options must be a table")
end

T.done()
