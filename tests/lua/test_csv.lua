-- CSV files in the units people read (issue 19.17): h:csv and series:csv take
-- a study's units, refuse what they do not know; a study's parameters carry
-- their units too; the unit names are the program's globals; and the docs'
-- table of how many spring elements a surge study needs is what ct:modes gives.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, deg, rpm = U.mm, U.deg, U.rpm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1, spring = {stiffness = 30e3, preload = 8 * mm}}
local h = train:run{speed = 3000 * rpm, revolutions = 1}
local dir = os.tmpname(); os.remove(dir); os.execute("mkdir -p " .. dir)
local function lines(path)
  local out = {}
  for l in io.lines(path) do out[#out + 1] = l end
  return out
end

-- h:csv with units: the header says them and the values are in them
local path = dir .. "/lift.csv"
T.eq(h:csv(path, {"phi", "valve.z", "valve.v"}, {units = {phi = "deg", ["valve.z"] = "mm"}}), path, "returns the path")
local L = lines(path)
T.eq(L[1], "phi [deg],valve.z [mm],valve.v [m/s]", "the header in the units given")
local z90 = h:at_angle(90 * deg)["valve.z"]
local found = false
for i = 2, #L do
  local phi, z = L[i]:match("^([^,]+),([^,]+),")
  if math.abs(tonumber(phi) - 90) < 1e-6 then
    found = true
    T.near(tonumber(z), z90 / mm, 1e-8, "valve.z at 90 deg in mm: (l2/l1) e (1 - cos 90) = 7.5")
    T.near(tonumber(z), 7.5, 1e-6, "7.5 mm")
  end
end
T.ok(found, "a sample at 90 deg")
T.eq(#L, #h:get("t") + 1, "every sample")
-- a unit for every channel of its kind
h:csv(path, {"t", "phi", "valve.z", "tappet.y", "omega"}, {units = {"mm", "deg", "ms", "rpm"}})
T.eq(lines(path)[1], "t [ms],phi [deg],valve.z [mm],tappet.y [mm],omega [rpm]", "units by kind")
T.near(tonumber(lines(path)[3]:match(",([^,]+)$")), 3000, 1e-6, "omega in rpm")
-- without units, the C writer as before (SI)
h:csv(path, {"phi", "valve.z"})
T.eq(lines(path)[1], "phi [rad],valve.z [m]", "SI without units")
-- what it does not know is refused, naming it
T.raises(function() h:csv(path, {"phi"}, {units = {phi = "deg"}}, "extra") end, "h:csv", "got 4 arguments")
T.raises(function() h:csv(path, {"phi"}, {unit = "deg"}) end, "h:csv: unknown option 'unit' (allowed: units)")
T.raises(function() h:csv(path, {"phi"}, "deg") end, "h:csv: options must be a table")
T.raises(function() h:csv(path, {"phi"}, {units = {["valve.v"] = "mm"}}) end, "units.valve.v: 'mm' does not measure valve.v's unit m/s")
T.raises(function() h:csv(path, {"phi"}, {units = {phi = "furlong"}}) end, "units.phi: unknown unit 'furlong'")
T.raises(function() h:csv(path, {"phi"}, {units = {nope = "mm"}}) end, "units.nope: no such channel")
T.raises(function() h:csv(path, {"nope"}, {units = {phi = "deg"}}) end, "h:csv: unknown channel 'nope'")
T.raises(function() h:csv(path, "phi") end, "h:csv: names must be a list")
-- series:csv the same
local s = camdyn.series{columns = {t = {0, 1}, x = {0, 2e-3}}, order = {"t", "x"}, units = {t = "s", x = "m"}}
s:csv(path, nil, {units = {x = "mm"}})
T.eq(table.concat(lines(path), "|"), "t [s],x [mm]|0,0|1,2", "series:csv with units")
T.raises(function() s:csv(path, {"x"}, {}, 1) end, "series:csv", "got 4 arguments")

-- a study's parameters carry their units (the option they were passed as)
local res = camdyn.sweep{model = function(p) return train:with{spring = {stiffness = p.stiffness}, valve_mass = p.m} end,
  vary = {stiffness = {20e3, 30e3}, speed = {1000 * rpm}, m = {0.1}, label = {1}},
  run = function(p) return {speed = p.speed, revolutions = 0.25} end, measure = {"max:valve.z"}}
res:csv(path)
T.eq(lines(path)[1], "index,label,m,speed [rad/s],stiffness [N/m],max:valve.z [m],error",
  "parameters' units from the options they are under their names (m, passed as valve_mass, and label keep none)")
local ct = train:compliant{}
local resc = camdyn.sweep{model = function(p) return train:compliant{link = {lash = p.lash}} end,
  vary = {lash = {0, 0.1 * mm}}, run = {speed = 1000 * rpm, revolutions = 0.1}, measure = {"max:valve.z"},
  units = {["max:valve.z"] = "mm"}}
T.ok(tostring(resc):find("lash [m]", 1, true), "a compliant train's option too:\n" .. tostring(resc))

-- the unit names are the program's globals, N_per_mm among them (one-letter m, s, g excepted)
for _, k in ipairs{"N_per_mm", "kN_per_m", "rev", "hz", "g0", "mm", "deg", "rpm"} do
  T.eq(rawget(_G, k), U[k], k .. " is a global")
end
T.eq(rawget(_G, "m"), nil, "m is the user's")
T.eq(45 * N_per_mm, 45e3, "45 N/mm = 45000 N/m")

-- docs/reference.md's table: n elements read the first surge mode low by
-- (2/pi) sqrt(n (n + 1)) sin(pi / (2 (n + 1))), against 1/2 sqrt(c / m_s)
local f_cont = 0.5 * math.sqrt(30e3 / 0.05)
local doc = internal.docs["reference.md"]
for _, n in ipairs{4, 8, 16, 32, 50} do
  local f = train:compliant{spring = {mass = 0.05, elements = n}}:modes{seat = "closed"}[1].f
  local chain = f_cont * (2 / math.pi) * math.sqrt(n * (n + 1)) * math.sin(math.pi / (2 * (n + 1)))
  T.near(f, chain, 2e-3 * chain, n .. " elements: the chain's closed form")
  local row = doc:match("\n| " .. n .. " | ([%d.]+) Hz | ([%d.]+) %% |")
  T.ok(row ~= nil, "the docs' table has a row for " .. n)
  local fd, pct = doc:match("\n| " .. n .. " | ([%d.]+) Hz | ([%d.]+) %% |")
  T.near(tonumber(fd), f, 0.051, n .. " elements: the docs' frequency")
  local p = 100 * (1 - f / f_cont)
  T.near(tonumber(pct), p, tonumber(pct) >= 10 and 0.51 or 0.051, n .. " elements: the docs' " .. pct .. " %")
end
T.near(100 * (1 - train:compliant{spring = {mass = 0.05, elements = 8}}:modes{seat = "closed"}[1].f / f_cont), 6.2, 0.1,
  "8 elements: about 6 % below the continuous spring's")

os.execute("rm -rf " .. dir)
T.done()
