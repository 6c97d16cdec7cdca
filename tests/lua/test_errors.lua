-- Errors raised in camdyn's Lua side name the user's call and the culprit,
-- never a lua/*.lua line or frame (issue 9: no internal frames in users' errors).
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local mm, rpm = camdyn.units.mm, camdyn.units.rpm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, tappet_mass = 0.08, rocker = {l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
local h = train:run{speed = 3000 * rpm, revolutions = 1}
local res = camdyn.sweep{model = train, vary = {speed = {100, 200}}, run = function(p) return {speed = p.speed} end,
  measure = {"min:contact.force"}}
local this = debug.getinfo(1, "S").short_src

-- each call errs on the line below its comment; the message must say that line
local cases = {
  {function() res:best("min:contact.forc") end, "res:best: unknown measure 'min:contact.forc'"},
  {function() res:get("speeed") end, "res:get: unknown column 'speeed'"},
  {function() camdyn.range(1, 2) end, "camdyn.range: n must be a whole number"},
  {function() cam:svaj() end, "cam:svaj: options must be a table"},
  {function() h:plot{unit = "furlong"} end, "h:plot: unit"},
  {function() camdyn.sweep{model = train, vary = {}, run = {speed = 1}, measure = {"max:valve.z"}} end,
    "camdyn.sweep: vary names no parameter"},
  {function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.q"}} end,
    "unknown channel 'valve.q'"},
  {function() train:with{spring = {stifness = 1}} end, "train:with: unknown option 'spring.stifness'"},
  {function() h:plot("valve.q") end, "h:plot: unknown channel 'valve.q'"},
  {function() res:csv("") end, "res:csv: path must be a file name"},
  {function() train:draw{phi = "x"} end, "train:draw: phi must be a finite number"},
  {function() train:animate{fps = 0} end, "train:animate: fps must be from 1 to 60"},
  {function() cam:svaj{speed = 100}:at(-1) end, "series:at: t must be within"},
}
for i, c in ipairs(cases) do
  local line = debug.getinfo(c[1], "S").linedefined
  local ok, err = pcall(c[1])
  err = tostring(err)
  T.ok(not ok and err:find(c[2], 1, true), "case " .. i .. ": " .. err)
  T.ok(not err:find("^lua/") and not err:find("[%s:]lua/[%w_]+%.lua"), "case " .. i .. " names no lua/ file: " .. err)
  T.ok(err:find(this .. ":" .. line .. ":", 1, true) or not err:find("^[^:]+:%d+:"),
    "case " .. i .. " points at the user's line " .. line .. ": " .. err)
end

-- a script's traceback shows no lua/ frames either
local exe = arg[-1]
local path = os.tmpname()
local f = io.open(path, "w")
f:write("local r = camdyn.range(1, 2)\n")
f:close()
local p = io.popen(exe .. " " .. path .. " 2>&1")
local out = p:read("a")
p:close()
os.remove(path)
T.ok(out:find("camdyn.range: n must be", 1, true), "the script's error says what")
T.ok(not out:find("lua/", 1, true), "and its traceback has no lua/ frame: " .. out)
T.done()
