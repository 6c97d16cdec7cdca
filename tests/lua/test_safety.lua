-- Memory safety and robustness (issues 13 and 14): each check here failed, or
-- crashed, before its fix. Runs in the camdyn program and in a stock lua5.4
-- with the camdyn module (CTest: lua_test_safety and module_safety); the
-- use-after-free checks are caught by the sanitized build (make asan).
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local camdyn = camdyn or require("camdyn")
local mm = camdyn.units.mm

local function ecc(extra)
  local o = {radius = 20 * mm, eccentricity = 4 * mm}
  for k, v in pairs(extra or {}) do o[k] = v end
  return camdyn.cam.eccentric(o)
end
local function train_on(cam)
  return camdyn.valvetrain{cam = cam, tappet_mass = 0.1, rocker = {l1 = 40 * mm, l2 = 50 * mm},
    spring = {stiffness = 2e4}}
end

---------------------------------------------------------------- 14.1
-- keep_params wrote the user value into the options table, not the cam.
do
  local opts = {radius = 20 * mm, eccentricity = 4 * mm}
  local c = camdyn.cam.eccentric(opts)
  T.eq(c:params(), opts, "14.1: cam:params() is the options table")
  T.eq(getmetatable(opts), nil, "14.1: the options table is left alone")
  local seg = {base_radius = 30 * mm, {"rise", math.pi, lift = 5 * mm}, {"return", math.pi}}
  T.eq(camdyn.cam.segments(seg):params(), seg, "14.1: segments keep their table")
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
  T.ok(ok and s:find("^law cycloidal  Cv 2%.0000  Ca 6%.2832"), "13: tostring(law) formats its peaks: " .. tostring(s))
  ok, s = pcall(tostring, camdyn.law("poly", {0, 0, 0}, {1, 0, 0}))
  T.ok(ok and s:find("^law poly%(3,3%)"), "13: tostring of a polynomial law: " .. tostring(s))
end

T.done()
