-- camdyn.errors: errors that name the user's call, never a line of camdyn's
-- own lua/ files: internal.raise for the messages the Lua side makes, and the
-- guards camdyn.lua puts around every Lua-written method and function once
-- all the files have added theirs (internal.guard_entry_points).
local camdyn, internal = ...

---------------------------------------------------------------- errors
-- An error that names the user's call: error(msg, level) with the level of
-- the first Lua frame outside camdyn's own lua/ files, so a message never
-- points at lua/sweep.lua:170 but at the line that called camdyn.
function internal.raise(msg)
  local level = 2
  while true do
    local info = debug.getinfo(level, "S")
    if not info then return error(msg, 0) end
    if info.what ~= "C" and not info.source:match("^@lua/") then return error(msg, level) end
    level = level + 1
  end
end

---------------------------------------------------------------- guarded entry points
-- What the fuzzer (tests/fuzz/fuzz.lua) taught: a method written in Lua, given
-- another type as self, a closed object, or an object whose parent was
-- closed, failed inside camdyn's own files ("lua/plot.lua:505: calling
-- 'channels' on bad self"). So every Lua-written method checks its self, and
-- an error raised in lua/ (or by a C function called from there, which
-- reports the caller's line) is re-raised at the user's call under the
-- method's name. Errors already naming the user's line, and the values a
-- user's callback raised, pass unchanged.
local function relay(fname, ok, ...)
  if ok then return ... end
  local e = ...
  local rest = type(e) == "string" and e:match("^lua/[%w_]+%.lua:%d+: (.*)$")
  if rest then
    rest = rest:gsub("^bad argument (#%d+) to '[^']*'", "bad argument %1")
      :gsub("^calling '[^']*' on bad self %((.*)%)$", "%1")
    if rest:sub(1, #fname + 1) ~= fname .. ":" then rest = fname .. ": " .. rest end
    internal.raise(rest)
  end
  error(e, 0)
end

local prefix_of = {Cam = "cam", Train = "train", History = "h", Compliant = "ct", Series = "series",
  SweepResult = "res", Law = "law"}
local what_of = {Cam = "cam", Train = "valvetrain", History = "history", Compliant = "compliant valvetrain",
  Series = "series", SweepResult = "study's results", Law = "law"}
local function is_lua(f) return type(f) == "function" and debug.getinfo(f, "S").what == "Lua" end

-- Wraps every Lua-written method of camdyn's types, and the Lua-written
-- functions of camdyn, as above; camdyn.lua calls it last, once.
function internal.guard_entry_points()
  local T = internal.types
  for tn, prefix in pairs(prefix_of) do
    local view = T[tn]
    local methods = type(view.__index) == "table" and view.__index or view.methods
    local wrapped = {}
    for k, f in pairs(methods) do
      if type(k) == "string" and is_lua(f) then
        local fname = prefix .. ":" .. k
        wrapped[k] = function(self, ...)
          if getmetatable(self) ~= internal.types[tn] then   -- (the C types' protected views, once made)
            internal.raise(string.format("%s: call it on a %s, as x:%s(...) (got %s)", fname, what_of[tn], k,
              type(self) == "userdata" and tostring(getmetatable(self) and getmetatable(self).__name or "userdata")
              or type(self)))
          end
          return relay(fname, pcall(f, self, ...))
        end
      end
    end
    for k, f in pairs(wrapped) do methods[k] = f end
    -- print(x) never fails: a summary that cannot be made says why
    local ts = view.__tostring
    if is_lua(ts) then
      view.__tostring = function(x)
        local ok, text = pcall(ts, x)
        if ok and type(text) == "string" then return text end
        local why = type(text) == "string" and text:gsub("^lua/[%w_]+%.lua:%d+: ", "") or type(text)
        return string.format("%s (cannot be described: %s)", what_of[tn], why)
      end
    end
  end
  for _, k in ipairs{"series", "plot", "sweep", "range"} do
    local f = camdyn[k]
    camdyn[k] = function(...) return relay("camdyn." .. k, pcall(f, ...)) end
  end
end
