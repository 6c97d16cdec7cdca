-- check.lua: assertions for the Lua test scripts. Each failure names the
-- check and the values; the script exits non-zero if anything failed.
local M = {failures = 0, count = 0, skipped = {}}

-- tests/lint/untested_names.py's survey of the names the tests use (off in the suite)
if os.getenv("CAMDYN_NAMES_LOG") then
  local here = debug.getinfo(1, "S").source:match("^@(.*)/[^/]*$") or "."
  dofile(here .. "/../lint/names_log.lua")
end

local function fail(msg, level)
  M.failures = M.failures + 1
  local info = debug.getinfo(level or 3, "Sl")
  io.stderr:write(string.format("FAIL %s:%d: %s\n", info.short_src, info.currentline, msg))
end

function M.ok(cond, what)
  M.count = M.count + 1
  if not cond then fail(what or "condition is false") end
end

function M.near(got, want, tol, what)
  M.count = M.count + 1
  if type(got) ~= "number" or not (math.abs(got - want) <= tol) then
    fail(string.format("%s: got %s, want %.15g (tol %g)", what or "near", tostring(got), want, tol))
  end
end

function M.eq(got, want, what)
  M.count = M.count + 1
  if got ~= want then fail(string.format("%s: got %s, want %s", what or "eq", tostring(got), tostring(want))) end
end

-- The call must raise an error whose message contains every fragment.
function M.raises(fn, ...)
  M.count = M.count + 1
  local fragments = {...}
  local ok, err = pcall(fn)
  if ok then fail("expected an error mentioning '" .. table.concat(fragments, "', '") .. "'") return end
  err = tostring(err)
  for _, f in ipairs(fragments) do
    if not err:find(f, 1, true) then
      fail(string.format("error %q does not mention %q", err, f))
      return
    end
  end
end

-- A part of the test that needs what this machine lacks (gnuplot, root, ...):
-- named, and the script then ends as skipped (CTest's SKIP_RETURN_CODE 77)
-- unless a check failed; a missing feature is never reported as a pass.
M.SKIP_CODE = 77
function M.skip(what)
  M.skipped[#M.skipped + 1] = what
  print("SKIP " .. what)
end

-- Whether a program is on the PATH.
function M.have(program)
  local p = io.popen("command -v " .. program .. " 2>/dev/null")
  local found = p:read("l")
  p:close()
  return found ~= nil and found ~= ""
end

function M.done()
  print(string.format("%d passed, %d failed%s", M.count - M.failures, M.failures,
    #M.skipped > 0 and string.format(", %d skipped: %s", #M.skipped, table.concat(M.skipped, "; ")) or ""))
  if M.failures > 0 then os.exit(1) end
  os.exit(#M.skipped > 0 and M.SKIP_CODE or 0)
end

return M
