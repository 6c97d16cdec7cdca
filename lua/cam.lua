-- camdyn.cam: the Lua side of cams and their motion laws: a cam's summary
-- (print(cam)), cam:svaj{} (the s-v-a-j series), cam:check()'s report in mm
-- and degrees, and how a law prints. cam:plot, the drawing, is in draw.lua;
-- cam:eval's REPL label in labels.lua.
local camdyn, internal = ...
local T = internal.types
local fmt = internal.fmt
local units = camdyn.units
local series = require("camdyn.series")
local mm, deg = fmt.mm, fmt.deg

---------------------------------------------------------------- summary
local cam_mt = T.Cam

local function follower_text(f)
  if f.kind == "oscillating" then
    return string.format("oscillating (arm %s about (%s, %s)%s)", mm(f.arm), mm(f.pivot[1]), mm(f.pivot[2]),
      f.radius > 0 and (", roller r " .. mm(f.radius)) or ", knife tip")
  end
  if f.kind == "roller" then
    return string.format("roller r %s%s", mm(f.radius), f.offset ~= 0 and (", offset " .. mm(f.offset)) or "")
  elseif f.kind == "knife" then
    return "knife-edge" .. (f.offset ~= 0 and (" offset " .. mm(f.offset)) or "")
  end
  return "flat-faced"
end

cam_mt.__tostring = function(c)
  local i = c:info()
  local f = follower_text(i.follower)
  if i.kind == "eccentric" then
    return fmt.wrap(string.format("cam  eccentric disc R %s e %s, %s follower, lift %s",
      mm(i.radius), mm(i.eccentricity), f, mm(i.max_lift)))
  elseif i.kind == "segments" then
    local s = {}
    for _, g in ipairs(i.segments) do
      if g.kind == "ramp" then   -- "opening ramp 30.0° 0.300 mm"
        s[#s + 1] = string.format("%s ramp %s %s", g.ramp, deg(g.beta), mm(g.height))
      else
        s[#s + 1] = string.format("%s %s%s", g.kind, deg(g.beta), g.law and (" " .. g.law) or "")
      end
    end
    local lift = i.follower.kind == "oscillating" and ("swing " .. deg(i.max_lift)) or ("lift " .. mm(i.max_lift))
    return fmt.wrap(string.format("cam  %d segments (%s), base radius %s, %s follower, %s",
      #i.segments, table.concat(s, ", "), mm(i.base_radius), f, lift))
  end
  local lift = i.follower.kind == "oscillating" and deg(i.max_lift) or mm(i.max_lift)
  return fmt.wrap(string.format("cam  spline through %d points, base radius %s, %s follower, lift %s",
    i.points, mm(i.base_radius), f, lift))
end

---------------------------------------------------------------- s-v-a-j
-- cam:svaj{speed = omega [, samples = n]}: lift, velocity, acceleration and
-- jerk of the follower in time over one revolution at constant speed.

function cam_mt.__index.svaj(cam, opts)
  if type(opts) ~= "table" then internal.raise("cam:svaj: options must be a table such as {speed = 3000*rpm}") end
  for k in pairs(opts) do
    if k ~= "speed" and k ~= "samples" then
      internal.raise("cam:svaj: unknown option '" .. tostring(k) .. "' (allowed: speed, samples)")
    end
  end
  local w = opts.speed
  if type(w) ~= "number" or not (w > 0) or w == math.huge then
    internal.raise("cam:svaj: speed must be a number > 0, rad/s (got " .. tostring(w) .. ")")
  end
  local n = opts.samples or 720
  if math.type(n) == "float" and n == math.floor(n) then n = math.tointeger(n) end
  if math.type(n) ~= "integer" or n < 8 or n > 1000000 then
    internal.raise("cam:svaj: samples must be a whole number from 8 to 1000000 (got " .. tostring(opts.samples) .. ")")
  end
  local function eval(t)
    local phi = w * t
    local y, y1, y2, y3 = cam:eval(phi)
    return {t = t, phi = phi, s = y, v = y1 * w, a = y2 * w * w, j = y3 * w * w * w}
  end
  local cols = {t = {}, phi = {}, s = {}, v = {}, a = {}, j = {}}
  local T = 2 * math.pi / w
  for i = 0, n do
    local row = eval(T * i / n)
    for k, v in pairs(row) do cols[k][i + 1] = v end
  end
  -- an oscillating follower's "lift" is its arm's swing: rad, rad/s, ...
  local L = cam:info().follower.kind == "oscillating" and "rad" or "m"
  return series.new{columns = cols, order = {"t", "phi", "s", "v", "a", "j"},
    units = {t = "s", phi = "rad", s = L, v = L .. "/s", a = L .. "/s^2", j = L .. "/s^3"}, eval = eval,
    title = string.format("s-v-a-j at %s rpm", fmt.num(w / units.rpm, 4))}
end

---------------------------------------------------------------- check
local source_of = setmetatable({}, {__mode = "k"})   -- a report -> its follower

-- cam:check() as a report in mm and degrees.
local Check = {__name = "camdyn.CamCheck"}
Check.__tostring = function(r)
  local c = source_of[r] or {}
  local L = {"cam check" .. (c.follower and ("  (" .. c.follower .. " follower)") or "")}
  local function row(k, v) L[#L + 1] = string.format("  %-19s %s", k, v) end
  row("max pressure angle", deg(r.max_pressure_angle) .. " at " .. deg(r.max_pressure_angle_at))
  if r.min_curvature_radius and r.undercut and r.min_curvature_radius < 1e-6 then
    row("min convex radius", "0 at the undercut's edges (a cusp)")
  elseif r.min_curvature_radius then
    row("min convex radius", mm(r.min_curvature_radius) .. " at " .. deg(r.min_curvature_radius_at))
  end
  local function spans(list, radius)
    local parts = {}
    for i, iv in ipairs(list) do
      if i > 4 then parts[#parts + 1] = string.format("… (%d in all)", #list) break end
      parts[#parts + 1] = deg(iv.from) .. "–" .. deg(iv.to % (2 * math.pi)) ..
        (radius and (" (min " .. mm(iv.min_radius) .. ")") or "")
    end
    return table.concat(parts, ", ")
  end
  row("concave", r.concave and spans(r.concave_intervals, true) or "no")
  row("undercut", r.undercut and ("YES " .. spans(r.undercut_intervals)) or "no")
  row(c.osc and "max swing" or "max lift", (c.osc and deg(r.max_lift) or mm(r.max_lift)) .. " at " .. deg(r.max_lift_at))
  if r.face_width then
    row("face width", string.format("%s (contact from %s to %s)", mm(r.face_width), mm(r.face_min), mm(r.face_max)))
  end
  if #r.jumps == 0 then
    row("jumps", "none")
  else
    local by = {}
    for _, j in ipairs(r.jumps) do by[#by + 1] = j.what .. " at " .. deg(j.angle) end
    row("jumps", table.concat(by, ", ") .. (r.infinite_jerk and ": infinite jerk" or ""))
  end
  for _, rp in ipairs(r.ramps or {}) do
    local v = fmt.num(rp.velocity / 1e-3 * math.pi / 180, 3) .. " mm/°"
    row(rp.kind .. " ramp", string.format("%s–%s (segment %d), %s, height %s at %s", deg(rp.from), deg(rp.to),
      rp.segment, rp.law:gsub("_", " "), mm(rp.height), v))
    if rp.lash_at then
      local what = rp.kind == "opening" and "takes up" or "gives back"
      local at = rp.lash_on_ramp and "" or " (on the flank, past the ramp)"
      local speed = rp.meet_speed and (string.format(", %.3g m/s at %s rpm", rp.meet_speed,
        fmt.num(r.speed / (math.pi / 30), 4))) or ""
      row("", string.format("%s %s lash at %s%s%s", what, mm(rp.lash), deg(rp.lash_at), at, speed))
    end
  end
  if r.note then row("note", r.note) end
  for i = 2, #L do L[i] = fmt.wrap(L[i], 80, string.rep(" ", 22)) end
  return table.concat(L, "\n")
end
do
  local check = cam_mt.__index.check
  cam_mt.__index.check = function(c, opts)
    local r = setmetatable(check(c, opts), Check)
    local f = c:info().follower
    source_of[r] = {follower = f.kind == "flat" and "flat-faced" or f.kind, osc = f.kind == "oscillating"}
    return r
  end
end

---------------------------------------------------------------- laws
-- A law prints as what it is.
T.Law.__tostring = function(l) return "law " .. l:name() end
