-- The program's Lua side: version, units, require, help() texts, pretty printing.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)

T.ok(type(camdyn.version) == "string" and camdyn.version:match("^%d+%.%d+"), "camdyn.version is a version string")
T.eq(require("camdyn"), camdyn, "require returns the preloaded table")
T.near(camdyn.units.mm, 1e-3, 0, "mm")
T.near(camdyn.units.deg, math.pi / 180, 1e-18, "deg")
T.near(3000 * camdyn.units.rpm, 100 * math.pi, 1e-12, "3000 rpm in rad/s")
T.near(mm, camdyn.units.mm, 0, "mm is a global in the program")
T.near(rpm, camdyn.units.rpm, 0, "rpm is a global in the program")
T.ok(m == nil and s == nil, "one-letter units are not globals")
T.eq(type(arg), "table", "arg exists")
T.ok(arg[0]:match("test_host%.lua$"), "arg[0] is the script")

-- Every public function and method has its help text, from docs/.
local help = internal.help
local missing = {}
for k, v in pairs(camdyn) do
  if type(v) == "function" and k:sub(1, 1) ~= "_" then
    if help.text(v):find("^help: nothing") then missing[#missing + 1] = "camdyn." .. k end
  elseif type(v) == "table" and k:sub(1, 1) ~= "_" and k ~= "units" then
    for k2, v2 in pairs(v) do
      if type(v2) == "function" and help.text(v2):find("^help: nothing") then
        missing[#missing + 1] = "camdyn." .. k .. "." .. k2
      end
    end
  end
end
for tname, mt in pairs(internal.types) do
  local methods = type(mt.__index) == "table" and mt.__index or mt.methods
  for k, v in pairs(methods) do
    if type(v) == "function" and k:sub(1, 1) ~= "_" and help.text(v):find("^help: nothing") then missing[#missing + 1] = tname .. ":" .. k end
  end
end
table.sort(missing)
T.eq(#missing, 0, "undocumented: " .. table.concat(missing, ", "))
T.ok(help.text():find("help"), "help() has a guide")
T.ok(help.text(camdyn.cam.eccentric):find("eccentricity"), "help(camdyn.cam.eccentric) documents it")
cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
T.ok(help.text(cam):find("cam:eval"), "help(cam) lists the cam's methods")
T.ok(help.text(cam.eval):find("y'''"), "help(cam.eval) is the method's entry")
-- a word no heading names: the entries whose text mentions it
local w = help.text("stress")
T.ok(w:find("^help: 'stress' is mentioned in cam, ") and w:find("ct:run"), "help(\"stress\") lists where it is documented: " .. w)
T.ok(help.text("coil_release"):find("^### ct:run"), "a word in one entry only shows that entry")
T.ok(help.text("qwertyuiop"):find("^help: nothing documented"), "an unknown word still says so")
-- a channel that does not apply says why in a history's summary, not "nan … nan"
local tr = camdyn.valvetrain{cam = cam, tappet_mass = 0.08, rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
local sum = tostring(tr:run{speed = 3000 * rpm, revolutions = 1})
T.ok(sum:find("contact%.stress%s+— +needs the follower's width") and not sum:find("nan"), "stress without a width: " .. sum)
local wide_cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm, follower = {kind = "flat", width = 12 * mm}}
sum = tostring(tr:with{cam = wide_cam}:run{speed = 3000 * rpm, revolutions = 1})
T.ok(sum:find("contact%.stress%s+[%d.]+ … [%d.]+%s+MPa"), "stress with a width has its range in MPa")
for line in sum:gmatch("[^\n]+") do T.ok(utf8.len(line) <= 80, "summary lines fit 80 columns: " .. line) end

-- pretty printing: nested, cycle-safe, width-aware
local pretty = require("camdyn.pretty")
local t = {1, 2, {a = 1}, name = "x"}
T.eq(pretty.render(t, 80), '{1, 2, {a = 1}, name = "x"}', "one line when it fits")
local c = {}; c.self = c
T.ok(pretty.render(c):find("<cycle>"), "cycles are marked")
local wide = {}
for i = 1, 40 do wide[i] = i * 1000 end
local r = pretty.render(wide, 60)
T.ok(r:find("\n"), "a wide table breaks into lines")
for line in r:gmatch("[^\n]+") do T.ok(#line <= 60, "lines fit the width") end

-- completion never runs user code and walks __index chains
local repl = require("camdyn.repl")
local hits = repl.complete("camdyn.un")
T.eq(hits[1], "camdyn.units", "camdyn.un completes")
trap = setmetatable({}, {__index = function() error("completion ran user code") end})
T.eq(#repl.complete("trap.x"), 0, "no candidates, and no call, through an __index function")
local cands = repl.complete("cam:ev")
T.eq(cands[1], "cam:eval", "methods complete through the metatable")
local sc = repl.complete_string("min:contact.f")
T.eq(sc[1], "min:contact.force", "inside a string, measures complete")
local vc = repl.complete_string("valve.")
T.eq(#vc, 3, "valve.z, valve.v, valve.a")
-- the channel list the completer offers is the kernel's
local cam2 = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local h = camdyn.valvetrain{cam = cam2, cam_inertia = 1e-3, rocker = {l1 = 0.03, l2 = 0.045},
  spring = {stiffness = 1e4}}:run{speed = 100}
local all = repl.complete_string("")
for _, c in ipairs(h:channels()) do
  local found = false
  for _, x in ipairs(all) do if x == c then found = true end end
  T.ok(found, "completion knows channel " .. c)
end
T.done()
