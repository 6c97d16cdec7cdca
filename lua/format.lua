-- camdyn.format: how numbers, angles, lengths and units read in summaries,
-- labels, plots and explain(): internal.fmt (num, clean, sci, pair, deg, mm, wrap),
-- internal.display (each channel's engineering unit), internal.unit_text.
local camdyn, internal = ...

---------------------------------------------------------------- numbers
local fmt = {}
internal.fmt = fmt

function fmt.num(v, digits)
  digits = digits or 4
  if v ~= v then return "nan" end
  if v == math.huge then return "inf" elseif v == -math.huge then return "-inf" end
  if v == 0 then return "0" end
  local a = math.abs(v)
  if a >= 1e-3 and a < 1e6 then
    local d = math.max(0, digits - 1 - math.floor(math.log(a, 10)))
    local s = string.format("%." .. d .. "f", v)
    -- 9.99996 rounds up to 10.000: one digit too many
    if d > 0 and #s:gsub("[^%d]", ""):gsub("^0+", "") > digits then s = string.format("%." .. (d - 1) .. "f", v) end
    return s
  end
  return string.format("%." .. (digits - 1) .. "e", v)
end

-- Round-off as 0: a value whose magnitude is below ROUNDOFF times its
-- quantity's scale (the largest magnitude the quantity takes: a channel's
-- over the run, a cam derivative's over the turn) is floating-point noise,
-- not a value (cam:eval(90*deg)'s y'' = e cos(pi/2) = 3e-19 m of a 5 mm
-- cam), and prints as 0. Without a scale the value is kept.
fmt.ROUNDOFF = 1e-12
function fmt.clean(v, scale)
  if type(v) == "number" and scale and scale == scale and scale > 0 and math.abs(v) < fmt.ROUNDOFF * scale then
    return 0
  end
  return v
end

-- A number in e-notation with a short exponent: 4.00e-5.
function fmt.sci(v, digits)
  local m, e = string.format("%." .. ((digits or 3) - 1) .. "e", v):match("^(.-)e([-+]%d+)$")
  return m .. "e" .. tostring(math.tointeger(tonumber(e)))
end

-- A pair lo … hi where round-off noise next to the other end prints as 0
-- (1.9e-16 … 1.571 reads 0 … 1.571).
function fmt.pair(lo, hi, digits)
  local scale = math.max(math.abs(lo), math.abs(hi))
  local function clean(v) return (math.abs(v) < 1e-9 * scale) and 0 or v end
  return fmt.num(clean(lo), digits), fmt.num(clean(hi), digits)
end

-- An angle in degrees with one decimal, the way every summary shows angles.
function fmt.deg(v) return string.format("%.1f°", v * 180 / math.pi) end

-- A length in mm with three digits, the way every summary shows lengths.
function fmt.mm(v) return fmt.num(v / 1e-3, 3) .. " mm" end

-- Breaks a summary line at ", " so no line is wider than width (80), the
-- continuation indented.
function fmt.wrap(line, width, indent)
  width, indent = width or 80, indent or "    "
  if utf8.len(line) <= width then return line end
  local out, cur = {}, ""
  for piece in (line .. ", "):gmatch("(.-), ") do
    local cand = cur == "" and piece or (cur .. ", " .. piece)
    if cur ~= "" and utf8.len(cand) + 1 > width then
      out[#out + 1] = cur .. ","
      cur = indent .. piece
    else
      cur = cand
    end
  end
  out[#out + 1] = cur
  return table.concat(out, "\n")
end

---------------------------------------------------------------- channels
-- Engineering display of each channel: factor from SI and the unit shown.
local display = {
  t = {1e-3, "ms"}, phi = {math.pi / 180, "deg"}, omega = {2 * math.pi / 60, "rpm"},
  alpha = {1, "rad/s²"},
  ["tappet.y"] = {1e-3, "mm"}, ["tappet.v"] = {1, "m/s"}, ["tappet.a"] = {1, "m/s²"},
  ["tappet.j"] = {1, "m/s³"}, ["rocker.psi"] = {math.pi / 180, "deg"},
  ["valve.z"] = {1e-3, "mm"}, ["valve.v"] = {1, "m/s"}, ["valve.a"] = {1, "m/s²"},
  ["spring.force"] = {1, "N"}, ["spring.deformation"] = {1e-3, "mm"}, ["spring.velocity"] = {1, "m/s"},
  ["contact.force"] = {1, "N"}, ["cam.torque"] = {1, "N m"},
  ["energy.kinetic"] = {1, "J"}, ["energy.potential"] = {1, "J"}, ["energy.total"] = {1, "J"},
}
internal.display = display

---------------------------------------------------------------- units
-- "m/s^2" as people read it: m/s².
local function unit_text(u) return (u:gsub("%^2", "²"):gsub("%^3", "³")) end
internal.unit_text = unit_text

return fmt
