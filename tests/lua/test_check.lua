-- cam:check() against independent truth: closed forms of the harmonic law's
-- curvature, one-sided limits at segment boundaries, and every undercut and
-- concave interval of cams built to have several.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local mm, deg, pi = camdyn.units.mm, camdyn.units.deg, math.pi

-- The issue's reproducer: harmonic rise and return next to dwells.
local Rb, h, beta = 15 * mm, 10 * mm, 100 * deg
local function program(follower)
  return camdyn.cam.segments{base_radius = Rb, follower = follower,
    {"rise", beta, lift = h, law = "harmonic"}, {"dwell", 60 * deg},
    {"return", beta, law = "harmonic"}, {"dwell", 100 * deg}}
end

-- the harmonic law in Lua, segment by segment (u in [0, 1] closed: one-sided limits at the ends)
local function harmonic_y(seg, u)
  local k = pi / beta
  if seg == 1 then return h / 2 * (1 - math.cos(pi * u)), h / 2 * k * math.sin(pi * u), h / 2 * k * k * math.cos(pi * u) end
  if seg == 3 then return h - h / 2 * (1 - math.cos(pi * u)), -h / 2 * k * math.sin(pi * u), -h / 2 * k * k * math.cos(pi * u) end
  return (seg == 2) and h or 0, 0, 0
end
local starts, lens = {0, beta, beta + 60 * deg, 2 * beta + 60 * deg}, {beta, 60 * deg, beta, 100 * deg}

-- the smallest value of f(y, y', y'') over every segment, ends included
local function true_min(f)
  local best, at = math.huge, nil
  for seg = 1, 4 do
    for i = 0, 20000 do
      local u = i / 20000
      local v = f(harmonic_y(seg, u))
      if v and v < best then best, at = v, starts[seg] + u * lens[seg] end
    end
  end
  return best, at
end

-- flat follower: rho = Rb + y + y''; closed form of the minimum at the ends of the rise and return
local flat = program("flat"):check()
local want = Rb + h / 2 - h / 2 * ((pi / beta) ^ 2 - 1)
-- the closed form is the law's own: the sampled minimum of Rb + y + y'' (Lua's
-- harmonic law above) and the cam's lift just inside the end of the rise
T.near(true_min(function(y, _, y2) return Rb + y + y2 end), want, 1e-12, "flat: Rb + y + y'' is smallest where the closed form says")
local ye, _, y2e = program("flat"):eval(beta - 1e-9)
T.near(Rb + ye + y2e, want, 1e-9, "flat: the cam's y + y'' at the end of the rise (1e-9 rad before it)")
T.near(flat.min_curvature_radius, want, 1e-12, "flat: the true minimum radius, a one-sided limit at a boundary")
T.ok(math.abs(flat.min_curvature_radius_at - 100 * deg) < 1e-9 or math.abs(flat.min_curvature_radius_at - 160 * deg) < 1e-9,
  "flat: at 100° (end of the rise) or 160° (start of the return), got " .. flat.min_curvature_radius_at / deg)

-- knife and roller (no offset): the pitch curve r = Rb + r_f + y in polar form,
-- rho_p = (r² + y'²)^(3/2) / (r² + 2 y'² − r y''), the surface's radius rho_p − r_f
for _, rf in ipairs{0, 5 * mm} do
  local fol = rf == 0 and "knife" or {kind = "roller", radius = rf}
  local name = rf == 0 and "knife" or "roller"
  local c = program(fol)
  local chk = c:check()
  local best, at = true_min(function(y, y1, y2)
    local r = Rb + rf + y
    local den = r * r + 2 * y1 * y1 - r * y2
    if den <= 0 then return nil end
    return (r * r + y1 * y1) ^ 1.5 / den - rf
  end)
  T.near(chk.min_curvature_radius, best, 1e-9, name .. ": min curvature radius equals the closed form's minimum")
  T.ok(chk.min_curvature_radius < 20 * mm, name .. ": not the dwell's " .. (Rb + rf + h) / mm .. " mm")
  T.ok(math.abs(chk.min_curvature_radius_at - at) < 1e-6 or math.abs(chk.min_curvature_radius_at - 160 * deg) < 1e-9
    or math.abs(chk.min_curvature_radius_at - 100 * deg) < 1e-9, name .. ": where it is")
  -- knife pressure angle atan(y' / r): its maximum, and the flat face's y' range
  local pa = -true_min(function(y, y1) return -math.abs(math.atan(y1 / (Rb + rf + y))) end)
  T.near(chk.max_pressure_angle, pa, 1e-9, name .. ": max pressure angle")
end
T.near(flat.face_max, h / 2 * pi / beta, 1e-15, "flat: face_max = max y' (closed form h pi / (2 beta))")
T.near(flat.face_width, h * pi / beta, 1e-15, "flat: face width")

-- Linear (constant-velocity) laws make the velocity jump at every boundary:
-- the largest pressure angle is a left limit, at the end of the fast return.
local linear = camdyn.law("poly", {0, 1}, {1, 1})
local lin = camdyn.cam.segments{base_radius = 20 * mm, follower = "knife",
  {"rise", 90 * deg, lift = 10 * mm, law = linear}, {"dwell", 90 * deg},
  {"return", 60 * deg, law = linear}, {"dwell", 120 * deg}}
local lc = lin:check()
T.near(lc.max_pressure_angle, math.atan((10 * mm / (60 * deg)) / (20 * mm)), 1e-12,
  "linear return: the pressure angle's left limit at its end")
T.near(lc.max_pressure_angle_at, 240 * deg, 1e-9, "at 240°")
local linf = camdyn.cam.segments{base_radius = 20 * mm,
  {"rise", 90 * deg, lift = 10 * mm, law = linear}, {"dwell", 90 * deg},
  {"return", 60 * deg, law = linear}, {"dwell", 120 * deg}}:check()
T.near(linf.face_max, 10 * mm / (90 * deg), 1e-15, "face_max: the rise's constant y'")
T.near(linf.face_min, -10 * mm / (60 * deg), 1e-15, "face_min: the return's constant y'")

-- Undercut on the rise and on the return: every interval, none marked concave.
local rf = 25 * mm
local uc = camdyn.cam.segments{base_radius = 5 * mm, follower = {kind = "roller", radius = rf},
  {"rise", 60 * deg, lift = 25 * mm}, {"dwell", 60 * deg}, {"return", 60 * deg}, {"dwell", 180 * deg}}
local u = uc:check()
-- brute force: undercut where the pitch radius (surface radius + roller) lies in (0, rf)
local function spans(pred, n)
  local out, inside = {}, false
  for i = 0, n do
    local phi = 2 * pi * i / n
    local p = pred(phi)
    if p and not inside then out[#out + 1] = {from = phi} end
    if not p and inside then out[#out].to = phi end
    inside = p
  end
  if inside then
    if out[1].from == 0 and #out > 1 then out[1].from = out[#out].from - 2 * pi; out[#out] = nil
    else out[#out].to = 2 * pi end
  end
  return out
end
local brute = spans(function(phi) local p = uc:curvature_radius(phi) + rf return p > 0 and p < rf end, 36000)
T.eq(#brute, 2, "brute force: two undercut stretches (rise and return)")
T.eq(u.undercut, true, "undercut")
T.eq(#u.undercut_intervals, 2, "two undercut intervals reported")
for i, iv in ipairs(u.undercut_intervals) do
  T.near(iv.from, brute[i].from, 0.011 * deg, "undercut interval " .. i .. " starts where brute force says")
  T.near(iv.to, brute[i].to, 0.011 * deg, "undercut interval " .. i .. " ends where brute force says")
  -- the ends are where the pitch radius equals the roller's: surface radius 0
  T.near(uc:curvature_radius(iv.from), 0, 1e-9, "surface radius 0 at the start of interval " .. i)
  T.near(uc:curvature_radius(iv.to), 0, 1e-9, "surface radius 0 at the end of interval " .. i)
end
T.ok(u.undercut_intervals[1].to < 60 * deg and u.undercut_intervals[2].from > 120 * deg, "one on the rise, one on the return")
T.eq(u.undercut_from, u.undercut_intervals[1].from, "undercut_from: the first interval, as before")
T.eq(u.undercut_to, u.undercut_intervals[1].to, "undercut_to")
for _, c in ipairs(u.concave_intervals) do
  for _, iv in ipairs(u.undercut_intervals) do
    T.ok(c.to <= iv.from or c.from >= iv.to, "no concave interval overlaps an undercut one")
  end
end
T.ok(not u.concave or u.min_concave_radius > rf, "a concave radius is never ~0 (got "
  .. tostring(u.min_concave_radius) .. ")")

-- Concave on the rise's start and the return's end (a knife on a steep
-- cycloidal cam), and one concave stretch that wraps past 0 (harmonic laws
-- meet at 0 with positive acceleration on both sides).
local knife = camdyn.cam.segments{base_radius = 20 * mm, follower = "knife",
  {"rise", 60 * deg, lift = 10 * mm}, {"dwell", 60 * deg}, {"return", 60 * deg}, {"dwell", 180 * deg}}
local kc = knife:check()
local kb = spans(function(phi) return knife:curvature_radius(phi) < 0 end, 36000)
T.eq(#kb, 2, "brute force: two concave stretches")
T.eq(#kc.concave_intervals, 2, "two concave intervals reported")
T.eq(kc.concave, true, "concave")
local gmin = math.huge
for i, iv in ipairs(kc.concave_intervals) do
  T.near(iv.from, kb[i].from, 0.011 * deg, "concave interval " .. i .. " start")
  T.near(iv.to, kb[i].to, 0.011 * deg, "concave interval " .. i .. " end")
  T.ok(math.abs(1 / knife:curvature_radius(iv.from)) < 1e-3, "straight (curvature 0) where a concave stretch begins")
  local m = math.huge
  for k = 0, 20000 do
    local r = knife:curvature_radius(iv.from + (iv.to - iv.from) * k / 20000)
    if r < 0 then m = math.min(m, -r) end
  end
  T.near(iv.min_radius, m, 1e-9, "concave interval " .. i .. ": its smallest radius")
  T.near(-knife:curvature_radius(iv.min_radius_at), iv.min_radius, 1e-12, "and where")
  gmin = math.min(gmin, iv.min_radius)
end
T.eq(kc.min_concave_radius, gmin, "min_concave_radius: the smallest over the intervals")
local wrapcam = camdyn.cam.segments{base_radius = 20 * mm, follower = "knife",
  {"rise", 60 * deg, lift = 10 * mm, law = "harmonic"}, {"dwell", 240 * deg},
  {"return", 60 * deg, law = "harmonic"}}
T.ok(wrapcam:curvature_radius(-0.1 * deg) < 0 and wrapcam:curvature_radius(0.1 * deg) < 0, "concave on both sides of 0")
local wrap = wrapcam:check()
local w1 = wrap.concave_intervals[1]
T.ok(w1 and w1.from > 180 * deg and w1.to > 2 * pi, "a stretch across 0 is one interval, from < 2π < to")
T.eq(#wrap.concave_intervals, 1, "one wrapped interval, not two halves")
T.done()
