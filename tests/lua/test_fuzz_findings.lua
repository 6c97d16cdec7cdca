-- What the fuzzer (tests/fuzz/fuzz.lua) found, one check each; each failed
-- (or crashed under make asan) before its fix.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local mm = camdyn.units.mm

local function ecc() return camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm} end

-- cd_compliant_create freed the model, then wrote the masses of its message
-- from it (heap-use-after-free under ASan; seed 11).
do
  local tr = camdyn.valvetrain{cam = ecc(), tappet_mass = 0.1, rocker = {l1 = 40 * mm, l2 = 50 * mm},
    spring = {stiffness = 2e4}}
  T.raises(function() return tr:compliant{} end, "train:compliant", "mass on both sides", "0.1 kg", "(got 0 kg)")
end

local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.1, valve_mass = 0.1,
    rocker = {l1 = 40 * mm, l2 = 50 * mm}, spring = {stiffness = 2e4}}
end
local function close(x) local c <close> = x end
-- a clean error: names the function, never a lua/ file or "(null)"
local function clean(f, name)
  local ok, err = pcall(f)
  T.ok(not ok, name .. ": raises")
  err = tostring(err)
  T.ok(err:find(name, 1, true) ~= nil, name .. ": the error names it: " .. err)
  T.ok(not err:find("lua/%w+%.lua:%d+:") and not err:find("(null)", 1, true), name .. ": a clean message: " .. err)
  return err
end

-- camdyn.series took anything: "lua/series.lua:28: attempt to index a nil value"
clean(function() return camdyn.series(nil) end, "camdyn.series")
clean(function() return camdyn.series{columns = {t = {0, 1}}, order = {}} end, "camdyn.series")
clean(function() return camdyn.series{columns = {t = {0, 1}, x = {1}}, order = {"t", "x"}} end, "camdyn.series")
clean(function() return camdyn.series{order = {"t"}} end, "camdyn.series")
do
  local s = camdyn.series{columns = {t = {0, 1, 2}, x = {1, 2, 3}}, order = {"t", "x"}}
  T.eq(s:unit("x"), "", "a series channel without a unit has the unit ''")
  T.eq(s:max("x"), 3, "and works")
  -- series:plot's default for a series without s-v-a-j dropped the options: text = true printed
  T.eq(type(s:plot{text = true}), "string", "series:plot{text = true} returns the text")
  clean(function() return s:plot{text = true, width = 1e9} end, "series:plot")
end

-- camdyn.range(a, b, -inf): "bad argument #2 to 'format' (number has no integer representation)"
clean(function() return camdyn.range(0, 1, -math.huge) end, "camdyn.range")
clean(function() return camdyn.range(0, 1, 1e300) end, "camdyn.range")

-- a plot title that is not a string: "attempt to concatenate a function value"
do
  local h = train_on(ecc()):run{speed = 100, revolutions = 0.5}
  clean(function() return h:plot{"valve.z", text = true, title = function() end} end, "h:plot")
end

-- an error value that is not a string printed as "(null)"
do
  local tag = setmetatable({}, {__tostring = function() return "tag" end})
  clean(function() return camdyn.cam.fn{base_radius = 20 * mm, lift = function() error(tag) end} end, "camdyn.cam.fn")
  clean(function() return camdyn.valvetrain{cam = ecc(), rocker = {l1 = 0.04, l2 = 0.05}, spring = {stiffness = 2e4},
    gas_force = function() error({}) end} end, "camdyn.valvetrain")
  local tr = train_on(ecc())
  clean(function() return tr:run{torque = function() error({}) end, t_end = 0.01} end, "train:run")
  local res = camdyn.sweep{model = tr, points = {{x = 1}}, run = {torque = function() error({}) end, t_end = 0.01},
    measure = {"max:omega"}}
  T.ok(not tostring(res.rows[1].error):find("(null)", 1, true), "a serial sweep's row error: " .. tostring(res.rows[1].error))
end

-- Lua-written methods given another type as self, or an object whose parent
-- was closed, failed inside lua/ ("lua/draw.lua:133: calling 'params' on bad self")
do
  local cam = ecc()
  local tr = train_on(cam)
  local h = tr:run{speed = 100, revolutions = 0.5}
  local ct = camdyn.valvetrain{cam = cam, tappet_mass = 0.1, valve_mass = 0.1, rocker = {l1 = 0.04, l2 = 0.05},
    spring = {stiffness = 2e4}}:compliant{}
  local H, C, Tr = getmetatable(h).methods, getmetatable(cam).__index, getmetatable(tr).__index
  clean(function() return H.plot(cam, {text = true}) end, "h:plot")
  clean(function() return H.draw(nil) end, "h:draw")
  clean(function() return C.svaj(tr, {speed = 1}) end, "cam:svaj")
  clean(function() return Tr.with(h, {}) end, "train:with")
  clean(function() return Tr.explain(false, {text = true}) end, "train:explain")
  clean(function() return getmetatable(ct).__index.modes(tr) end, "ct:modes")
  clean(function() return internal.types.SweepResult.methods.best(nil, "x") end, "res:best")
  clean(function() return internal.types.Series.methods.max(5, "x") end, "series:max")
  close(tr)
  T.ok(h:max("valve.z") > 0, "the history of a closed train still reads it")
  T.ok(type(tostring(h)) == "string", "and prints: " .. tostring(h))
  clean(function() return h:draw{text = true} end, "h:draw")
  clean(function() return tr:jump_speed() end, "train:jump_speed")
  clean(function() return tr:state(1) end, "train:state")
  close(cam)
  clean(function() return cam:eval(1) end, "cam:eval")
  clean(function() return cam:plot{text = true} end, "cam:plot")
  close(h)
  -- ipairs(h) on a closed history: "bad argument #1 to '?'"
  clean(function() for _ in ipairs(h) do end end, "h[i]")
end

-- res:plot: a study whose points do not all give the x column ("table index
-- is nil"), and a plot 1e9 columns wide (res:plot did not bound its size)
do
  local tr = train_on(ecc())
  local res = camdyn.sweep{model = tr, points = {{speed = 100}, {speed = 200, k = 3}}, run = function(p)
    return {speed = p.speed, revolutions = 0.5} end, measure = {"max:valve.z"}}
  T.eq(type(res:plot("k", "max:valve.z", {text = true})), "string", "res:plot over a column some points lack")
  clean(function() return res:plot("speed", "max:valve.z", {text = true, width = 1e9}) end, "res:plot")
  clean(function() return res:plot("speed", "max:valve.z", 5) end, "res:plot")
end

-- a series whose eval leaves a channel out: its slice held nils, and at()
-- then failed "attempt to compare nil with number" (campaign seed 100)
do
  local s = camdyn.series{columns = {t = {0, 1, 2}, x = {1, 2, 3}}, order = {"t", "x"},
    eval = function(t) return {t = t} end}
  clean(function() return s:at(0.5) end, "series:at")
  clean(function() return s:slice(0.5, 1.5) end, "series:at")
  local good = camdyn.series{columns = {t = {0, 1, 2}, x = {1, 2, 3}}, order = {"t", "x"},
    eval = function(t) return {t = t, x = 1 + t} end}
  T.near(good:slice(0.5, 1.5):at(1).x, 2, 1e-12, "a good evaluator still slices")
end

-- ct:modes and ct:terms read the compliant train after allocating: a
-- finalizer run by that allocation could close (and free) it first
-- (heap-use-after-free under ASan in cd_compliant_modes and ct_terms)
do
  local tr = train_on(ecc())
  local armed, target = false, nil
  collectgarbage("incremental", 0, 1000)   -- a collection at every allocation
  for round = 1, 400 do
    local ct = tr:compliant{spring = {mass = 0.03, elements = 3}}
    target = ct
    armed = false
    for _ = 1, 3 do setmetatable({}, {__gc = function() if armed and target then close(target) end end}) end
    armed = true
    local ok, err = pcall(round % 2 == 0 and ct.modes or ct.terms, ct)
    armed = false
    if not ok then T.ok(tostring(err):find("is closed", 1, true), "closed under ct:modes/terms: " .. tostring(err)) end
  end
  collectgarbage("incremental", 200, 100)
  collectgarbage()
end

-- h:max/min/range/get/unit took the history, then converted a number channel
-- name to a string (an allocation, which may run a finalizer closing the
-- history) and read the freed history (the same path in h:csv was caught by
-- ASan: heap-use-after-free in cd_history_channel)
do
  local tr = train_on(ecc())
  local armed, target = false, nil
  collectgarbage("incremental", 0, 1000)
  for round = 1, 300 do
    local h = tr:run{speed = 100, revolutions = 0.05}
    target = h
    armed = false
    for _ = 1, 3 do setmetatable({}, {__gc = function() if armed and target then close(target) end end}) end
    armed = true
    local f = ({h.max, h.min, h.range, h.get, h.unit})[round % 5 + 1]
    for q = 1, 6 do
      local ok, err = pcall(f, h, round * 13.1 + q / 7)
      T.ok(not ok and (tostring(err):find("unknown channel", 1, true) or tostring(err):find("is closed", 1, true)),
        "a number channel name with the history closing: " .. tostring(err))
    end
    armed = false
  end
  collectgarbage("incremental", 200, 100)
  collectgarbage()
end

T.done()
