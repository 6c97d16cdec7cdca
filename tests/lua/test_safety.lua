-- Memory safety and robustness (issues 13 and 14): each check here failed, or
-- crashed, before its fix. Runs in the camdyn program and in a stock lua5.4
-- with the camdyn module (CTest: lua_test_safety and module_safety); the
-- use-after-free checks are caught by the sanitized build (make asan).
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local mm = camdyn.units.mm

local function ecc(extra)
  local o = {radius = 20 * mm, eccentricity = 4 * mm}
  for k, v in pairs(extra or {}) do o[k] = v end
  return camdyn.cam.eccentric(o)
end
local function train_on(cam)
  return camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.1, rocker = {l1 = 40 * mm, l2 = 50 * mm},
    spring = {stiffness = 2e4}}
end

---------------------------------------------------------------- 14.1
-- keep_params wrote the user value into the options table, not the cam.
do
  local opts = {radius = 20 * mm, eccentricity = 4 * mm}
  local c = camdyn.cam.eccentric(opts)
  T.ok(c:params() ~= opts and c:params().eccentricity == opts.eccentricity and c:params().radius == opts.radius,
    "14.1: cam:params() gives the options (a copy of them)")
  T.eq(getmetatable(opts), nil, "14.1: the options table is left alone")
  local seg = {base_radius = 30 * mm, {"rise", math.pi, lift = 5 * mm}, {"return", math.pi}}
  local sp = camdyn.cam.segments(seg):params()
  T.ok(sp.base_radius == seg.base_radius and sp[1][1] == "rise" and sp[1].lift == seg[1].lift and sp[2][2] == math.pi,
    "14.1: segments keep their options")
  -- re-used option tables with the collector running: crashed within a second
  for i = 1, 3000 do
    local cc = camdyn.cam.eccentric(opts)
    if i % 100 == 0 then collectgarbage("step") end
  end
  T.eq(getmetatable(opts), nil, "14.1: still untouched after many cams")
end

---------------------------------------------------------------- 14.4
-- GSL's default error handler aborted the process (rc 134) in a run whose
-- driver refused its step limits; the handler is off from luaopen on.
do
  local tr = train_on(ecc())
  for _, o in ipairs{{torque = 1, t_end = 1e-13, step = 1}, {torque = 1, t_end = 1e-320, step = 1e-323}} do
    local ok, err = pcall(tr.run, tr, o)
    T.ok(ok or tostring(err):find("^train:run: "), "14.4: a run GSL refuses is a clean result or error: " .. tostring(err))
  end
end

---------------------------------------------------------------- 14.5
-- read_follower popped follower.kind and compared it after reading other
-- fields, whose __index may drop the string and run the collector.
do
  -- the kind string is made here, so only the follower table holds it
  local function hostile(...)
    return setmetatable({kind = table.concat{...}}, {__index = function(t, k)
      rawset(t, "kind", nil)
      collectgarbage(); collectgarbage()
    end})
  end
  local c = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm, follower = hostile("kni", "fe")}
  T.eq(c:info().follower.kind, "knife", "14.5: the kind read before __index ran is the kind used")
  local long = ("x"):rep(60)   -- a long string is not interned: freed once the table lets go
  T.raises(function() camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 4 * mm, follower = hostile(long, "y")} end,
    "unknown follower kind '" .. long .. "y'")
end

---------------------------------------------------------------- 13: formats
-- lua_pushfstring has no precision formats: tostring(law) raised.
do
  local ok, s = pcall(tostring, camdyn.law("cycloidal"))
  T.ok(ok and s:find("^law cycloidal"), "13: tostring(law) names the law: " .. tostring(s))
  ok, s = pcall(tostring, camdyn.law("poly", {0, 0, 0}, {1, 0, 0}))
  T.ok(ok and s:find("^law poly%(3,3%)"), "13: tostring of a polynomial law: " .. tostring(s))
end

---------------------------------------------------------------- 13: lifetimes
-- The three use-after-free reproducers of issue 13, then the rules they
-- break: finalizers idempotent and safe under resurrection, closed objects
-- refused everywhere, children keeping what they borrow.
local function close(x) local c <close> = x end
local function gc(x) debug.getmetatable(x).__gc(x) end   -- the finalizer, by hand
local function closed_error(f, ...)
  local ok, err = pcall(f, ...)
  return not ok and tostring(err):find("is closed", 1, true) ~= nil, err
end

do -- 1. a finalizer builds a train on a cam that is being collected
  local c = ecc()
  setmetatable({c}, {__gc = function(o) RESURRECTED = train_on(o[1]) end})
  c = nil; collectgarbage(); collectgarbage()
  local ok, h = pcall(RESURRECTED.run, RESURRECTED, {speed = 100})
  T.ok(ok and h:max("valve.z") > 0, "13.1: the train built in a finalizer runs: " .. tostring(h))
  T.ok(closed_error(RESURRECTED:cam().eval, RESURRECTED:cam(), 1), "13.1: its cam, finalized, is closed")
  T.eq(tostring(RESURRECTED:cam()), "cam (closed)", "13.1: a closed cam still prints")
  RESURRECTED = nil
end

do -- 2. a history outlives its train when the train's __gc is called by hand
  local tr = train_on(ecc())
  local h = tr:run{speed = 100}
  gc(tr); gc(tr)
  T.near(h:max("valve.z"), 8 * mm * 50 / 40, 1e-9, "13.2: the history still reads its closed train")
  T.ok(closed_error(tr.run, tr, {speed = 100}), "13.2: the closed train refuses to run")
  T.ok(h:slice(0, 0.01):max("valve.z") > 0, "13.2: a slice of it borrows the train too")
  T.eq(h:train(), tr, "13.2: h:train() is the (closed) train")
  T.eq(tostring(tr), "valvetrain (closed)", "13.2: a closed train prints")
end

do -- 3. the same for a cam under a train
  local cam = ecc()
  local tr = train_on(cam)
  gc(cam)
  local w = tr:jump_speed()
  T.ok(w > 0 and w < math.huge, "13.3: the train still reads its closed cam: " .. tostring(w))
  T.ok(tr:run{speed = 100}:max("valve.z") > 0, "13.3: and runs")
  T.ok(closed_error(cam.eval, cam, 1), "13.3: the closed cam refuses eval")
  T.ok(closed_error(train_on, cam), "13.3: and refuses a new train")
end

do -- finalizers and __close are idempotent, in any order; <close> works
  local cam = ecc()
  local tr = train_on(cam)
  local h = tr:run{speed = 100}
  close(h); gc(h); close(h)
  T.ok(closed_error(h.max, h, "valve.z"), "13: a closed history refuses max")
  T.eq(tostring(h), "history (closed)", "13: a closed history prints")
  close(cam); gc(tr); gc(cam); close(tr)
  T.ok(closed_error(tr.jump_speed, tr), "13: train closed")
  collectgarbage(); collectgarbage()
end

do -- every method of a closed object raises a clear error
  local cam = ecc()
  local tr = train_on(cam)
  local h = tr:run{speed = 100}
  close(h); close(tr); close(cam)
  local args = {eval = {1}, pressure_angle = {1}, curvature_radius = {1}, surface = {8},
    write_profile = {os.tmpname(), 8}, run = {{speed = 1}}, state = {1}, gas_force = {1},
    unit = {"t"}, get = {"t"}, at = {0}, at_angle = {0}, max = {"t"}, min = {"t"}, range = {"t"},
    slice = {0, 1}, csv = {os.tmpname()}, measure = {"max:t"}, with = {{}}, svaj = {{speed = 1}}, plot = {{text = true}},
    draw = {{text = true}}, animate = {{frames = 1}}, explain = {{text = true}}}
  for name, obj in pairs{Cam = cam, Train = tr, History = h} do
    local mt = getmetatable(obj)
    local methods = type(mt.__index) == "table" and mt.__index or mt.methods
    for k, f in pairs(methods) do
      local ok, err = closed_error(f, obj, table.unpack(args[k] or {}))
      T.ok(ok, "13: " .. name .. ":" .. k .. " on a closed object: " .. tostring(err))
    end
  end
  T.ok(closed_error(function() return h.contact_lost end), "13: h.contact_lost on a closed history")
  T.eq(#camdyn.laws() > 0, true, "laws are values: nothing to close")
end

do -- a Lua torque that closes its train mid-run; a run option's __index that closes the cam
  local tr = train_on(ecc())
  local h = tr:run{torque = function() close(tr); return 0.01 end, omega0 = 10, t_end = 0.01}
  T.ok(h:max("omega") > 0, "13: the run finishes on a train closed under it")
  T.ok(closed_error(tr.run, tr, {speed = 1}), "13: and the train is closed after")
  local cam = ecc()
  local opts = setmetatable({cam = cam, tappet_mass = 0.1, spring = {stiffness = 2e4}},
    {__index = function(t, k) if k == "rocker" then close(cam); return {l1 = 0.04, l2 = 0.05} end end})
  T.raises(function() camdyn.valvetrain(opts) end, "camdyn.valvetrain: cam is closed")
end

do -- a sweep whose trains are closed by its torques, or dropped by its options
  local cam = ecc()
  local trs = {train_on(cam), train_on(cam)}
  local res = camdyn.sweep{model = function(p) return trs[p.i] end, vary = {i = {1, 2}},
    run = {torque = function() close(trs[1]); close(trs[2]); return 0.01 end, omega0 = 10, t_end = 0.005},
    measure = {"max:omega"}}
  local w = res:get("max:omega")
  T.ok(w[1] > 0 and w[2] > 0, "13: a serial sweep finishes on trains closed under it")
end

do -- closing from finalizers that run inside the bindings' allocations
  collectgarbage("incremental", 0, 1000)   -- a cycle at every step, finalizers as soon as possible
  local cam = ecc({follower = "knife"})
  local tr = train_on(ecc())
  local h = tr:run{speed = 100}
  local calls = {
    function() return cam:surface(200) end, function() return cam:info() end, function() return cam:check() end,
    function() return h:get("valve.z") end, function() return h:info() end, function() return h:slice(0, 0.01) end,
    function() return h:max(1) end, function() return tr:run{speed = 100} end,
  }
  for round = 1, 4 do
    for i, f in ipairs(calls) do
      for j = 1, 30 do setmetatable({}, {__gc = function() if round == 4 then close(cam); close(h); close(tr) end end}) end
      local ok, err = pcall(f)
      T.ok(ok or tostring(err):find("is closed", 1, true) or tostring(err):find("channel", 1, true),
        "13: call " .. i .. " with closing finalizers: " .. tostring(err))
    end
  end
  collectgarbage("incremental", 200, 100)
  collectgarbage()
end

---------------------------------------------------------------- 13: internals
-- internal.run_batch and the other C helpers are reachable: any argument gives
-- a clean result or a clean error.
do
  local cam = ecc()
  local A, B = train_on(cam), train_on(cam)
  local reads = 0
  -- a job whose train changes between reads: the history must belong to the train that ran
  local job = setmetatable({run = {speed = 100}}, {__index = function(t, k)
    if k == "train" then reads = reads + 1; return reads == 1 and A or B end end})
  local res = internal.run_batch({job}, {"max:valve.z"}, {threads = 1, keep = true})
  local h = res[1].history
  T.eq(h:train(), A, "13: a kept history names the train it ran on")
  close(A); A = nil; collectgarbage(); collectgarbage()
  T.ok(h:max("valve.z") > 0, "13: and keeps it alive")
  -- a run table whose __index closes the train of an earlier job
  local C = train_on(cam)
  local hostile = setmetatable({}, {__index = function(t, k) if k == "speed" then close(C); return 100 end end})
  T.raises(function() internal.run_batch({{train = C, run = {speed = 100}}, {train = B, run = hostile}}, {"max:valve.z"}, {}) end,
    "is closed")
  local bad = {
    {{1}, {}, {}}, {{{train = 5}}, {}, {}}, {{{train = B, run = 5}}, {}, {}}, {{}, {"nonsense"}, {}},
    {{{train = B, run = {speed = 100}}}, {"max:valve.z"}, {threads = -5, base = -1, total = -7, t0 = 0 / 0}},
    {{{train = B, run = {speed = 100}}}, {"max:valve.z"}, {threads = math.maxinteger}},
    {{{train = B, run = {speed = 100}}}, {"max:valve.z"}, {threads = 1.5}},
  }
  for i, a in ipairs(bad) do
    local ok, err = pcall(internal.run_batch, table.unpack(a))
    T.ok(ok or type(err) == "string", "13: _run_batch case " .. i .. ": " .. tostring(err))
  end
  for _, x in ipairs{-1, 0 / 0, -math.huge} do
    T.eq(internal.wait_key(x), false, "13: _wait_key(" .. tostring(x) .. ") returns at once")
  end
  local ok, err = pcall(internal.minimize, function(x) error("no") end, 0, 1, 2)
  T.ok(not ok and tostring(err):find("no"), "13: _minimize passes errors on")
  ok, err = pcall(internal.minimize, function(x) return coroutine.yield(x) end, 0, 1, 2)
  T.ok(not ok, "13: _minimize refuses a yield: " .. tostring(err))
  local x = internal.minimize(function(x) return (x - 1) ^ 2 end, -math.huge, 0, math.huge)
  T.ok(type(x) == "number", "13: _minimize on an infinite bracket returns a number")
end

---------------------------------------------------------------- 13: metatables
do
  local cam = ecc()
  local mt = getmetatable(cam)
  T.eq(mt, internal.types.Cam, "13: getmetatable gives the type's public view")
  T.eq(mt.__gc, nil, "13: the finalizer is not reachable through it")
  T.ok(type(mt.__index.eval) == "function", "13: the methods are")
  T.raises(function() mt.__index = nil end, "protected")
  T.raises(function() internal.types.Train.__gc = nil end, "protected")
  T.raises(function() setmetatable(mt, nil) end, "protected metatable")
  T.eq(getmetatable(camdyn.law("cycloidal")), internal.types.Law, "13: laws too")
  T.eq(getmetatable(train_on(cam):run{speed = 100}), internal.types.History, "13: histories too")
end

---------------------------------------------------------------- fuzz campaign
-- A kinematic run at 3e19 rad/s plotted against omega: the axis of a constant
-- 3e19 has no width, the dots' x came out NaN and Canvas:set indexed a table
-- with it ("h:plot: attempt to index a nil value"; seed 5004 of the campaign).
do
  local tr = train_on(ecc())
  local h = tr:run{speed = 3e19}
  local ok, err = pcall(h.plot, h, {text = true, width = 60, height = 10, unit = "mm", x = "omega", title = "T"})
  T.ok(ok, "campaign 5004: h:plot of a constant 3e19 axis: " .. tostring(err))
end
-- A valve of 2^31 kg under gravity hangs 3.6 km open on its spring: the
-- compliant run took it (no contact pressed), and h:draw of it drew 1.5
-- million rows in 60 s (seed 3004). Such a train is refused; and a drawing
-- without a height stays a screenful whatever its shapes' bounds.
do
  local cam = camdyn.cam.segments{base_radius = 0.02, {"rise", math.pi, lift = 0.004, law = "poly4567"}, {"return", math.pi}}
  local heavy = camdyn.valvetrain{cam = cam, cam_inertia = 1e-5, tappet_mass = 0.2, valve_mass = 2^31, gravity = 0.2,
    rocker = {l1 = 0.05, l2 = 0.01, inertia = 4e-5}, spring = {stiffness = 2e4, preload = 0.0005}}
  local ct = heavy:compliant{contact = {stiffness = 1e5, damping = 0.3}, seat = {stiffness = 1e5, restitution = 0.5}}
  T.raises(function() ct:run{speed = 300, phi0 = math.pi} end, "ct:run", "at rest the valve hangs", "check valve_mass")
  local text = require("camdyn.draw").render({{pts = {{0, 0}, {0, 1e6}, {1, 0}}}}, {width = 40, ascii = true})
  local rows = select(2, text:gsub("\n", "")) + 1
  T.ok(rows <= 60, "a drawing a million times taller than wide: " .. rows .. " rows")
end

T.done()
