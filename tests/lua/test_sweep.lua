-- Parameter studies: rows equal single runs, threads change nothing, shards
-- partition the study and merge back, bad input gets clear errors.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local internal = debug.getregistry()["camdyn.internal"]   -- camdyn's private table (src/bind/cdlua.h)
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, cam_inertia = 1e-3, tappet_mass = 0.08,
  rocker = {inertia = 4e-5, l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}

-- ranges
local r = camdyn.range(1, 2, 5)
T.eq(#r, 5, "range has n values")
T.eq(r[1], 1, "from a"); T.eq(r[5], 2, "to b"); T.near(r[2], 1.25, 1e-15, "evenly spaced")
T.eq(#camdyn.range(3, 3, 1), 1, "n = 1 gives one value")
T.raises(function() camdyn.range(0, 1, 0) end, "camdyn.range", "empty", "n must be >= 1 (got 0)")
T.raises(function() camdyn.range(0, 1, -2) end, "n must be >= 1")
T.raises(function() camdyn.range(0, 1 / 0, 3) end, "ends must be finite")
T.raises(function() camdyn.range(0 / 0, 1, 3) end, "ends must be finite")
T.raises(function() camdyn.range(0, 1, 2.5) end, "whole number")

local function study(extra)
  local def = {
    model = function(p) return train:with{spring = {stiffness = p.stiffness}} end,
    vary = {stiffness = camdyn.range(10e3, 30e3, 5), speed = camdyn.range(2000 * rpm, 8000 * rpm, 7)},
    run = function(p) return {speed = p.speed, revolutions = 1} end,
    measure = {"max:valve.z", "min:contact.force", "contact_lost", "contact_lost.phi"},
  }
  for k, v in pairs(extra or {}) do def[k] = v end
  return camdyn.sweep(def)
end

local res = study{threads = 2}
T.eq(#res, 35, "full factorial: 5 x 7 rows")
T.eq(res.partial, false, "not partial")
-- names sort: speed before stiffness, the last name varies fastest
T.eq(res.rows[1].speed, 2000 * rpm, "first row: first speed")
T.eq(res.rows[2].stiffness, 15e3, "stiffness varies fastest")
-- each row equals the same run done by itself
for _, i in ipairs{1, 9, 23, 35} do
  local row = res.rows[i]
  local h = train:with{spring = {stiffness = row.stiffness}}:run{speed = row.speed, revolutions = 1}
  T.eq(row["max:valve.z"], (h:max("valve.z")), "row " .. i .. " max:valve.z equals a single run")
  T.eq(row["min:contact.force"], (h:min("contact.force")), "row " .. i .. " min:contact.force equals a single run")
  T.eq(row.contact_lost, h.contact_lost ~= nil, "row " .. i .. " contact_lost")
  if h.contact_lost then T.eq(row["contact_lost.phi"], h.contact_lost.phi, "row " .. i .. " loss angle") end
end
-- physics: contact is lost at high speed with a soft spring, not at low speed
T.eq(res.rows[1].contact_lost, false, "2000 rpm, 10 kN/m: contact held")
local soft_fast = res.rows[31]
T.eq(soft_fast.stiffness, 10e3, "row 31 is the soft spring")
T.eq(soft_fast.contact_lost, true, "8000 rpm, 10 kN/m: contact lost")
-- threads change nothing
local one = study{threads = 1}
local same = true
for i, row in ipairs(res.rows) do
  for _, m in ipairs(res.measures) do
    local a, b = row[m], one.rows[i][m]
    if not (a == b or (a ~= a and b ~= b)) then same = false end
  end
end
T.ok(same, "threads = 1 and threads = 2 give identical numbers")
-- best
-- closed form for the disc and a flat tappet: N(phi) = cos(phi) (B e w^2 - k^2 c e) + G3 - k G5 + k c (k e + b),
-- so min N = -|B e w^2 - k^2 c e| + G3 - k G5 + k c (k e + b)
local kt = train:terms()
local function nmin(w, c)
  local k, e, b = 1.5, 5 * mm, 8 * mm
  return -math.abs(kt.B * e * w ^ 2 - k ^ 2 * c * e) + kt.G3 - k * kt.G5 + k * c * (k * e + b)
end
local want, wrow = -math.huge
for _, row in ipairs(res.rows) do
  T.near(row["min:contact.force"], nmin(row.speed, row.stiffness), 1e-6, "min contact force, closed form")
  if nmin(row.speed, row.stiffness) > want then want, wrow = nmin(row.speed, row.stiffness), row end
end
local best = res:best("min:contact.force", "max")
T.eq(best.index, wrow.index, "res:best finds the row the closed form picks")
T.raises(function() res:best("max:valve.q") end, "res:best: unknown measure")

-- CSV and shards
local dir = os.tmpname(); os.remove(dir); os.execute("mkdir -p " .. dir)
local full = dir .. "/full.csv"
res:csv(full)
local text = io.open(full):read("a")
T.ok(text:match("^index,speed %[rad/s%],stiffness %[N/m%],max:valve.z %[m%],min:contact.force %[N%],contact_lost,contact_lost.phi %[rad%],error\n"),
  "CSV header with units, the parameters' too (issue 19.17): " .. text:match("^[^\n]*"))
local parts, seen, count = {}, {}, 0
for k = 1, 4 do
  local part = study{shard = k .. "/4", threads = 2}
  local path = part:csv(dir .. "/map.csv")
  T.eq(path, dir .. "/map-" .. k .. "-of-4.csv", "a shard's CSV is named for its part")
  for _, row in ipairs(part.rows) do
    T.ok(not seen[row.index], "no point in two shards")
    seen[row.index] = true
    count = count + 1
  end
  parts[k] = io.open(path):read("a")
end
T.eq(count, 35, "the shards cover every point")
local merged = parts[1]
for k = 2, 4 do merged = merged .. parts[k]:gsub("^[^\n]*\n", "") end
T.eq(merged, text, "the shards' CSVs, concatenated with one header, are the unsharded CSV")
T.raises(function() study{shard = "5/4"} end, "shard must be \"k/n\"")
T.raises(function() study{shard = "two"} end, "shard must be")

-- a model that fails for some points: the others survive, the failed rows say why
local bad = camdyn.sweep{
  model = function(p)
    if p.stiffness < 0 then error("no such spring") end
    return train:with{spring = {stiffness = p.stiffness}}
  end,
  points = {{stiffness = 20e3}, {stiffness = -1}, {stiffness = 30e3}},
  run = {speed = 3000 * rpm, revolutions = 1},
  measure = {"max:spring.force"},
}
T.eq(#bad, 3, "three rows")
T.eq(bad.failed, 1, "one failed")
T.ok(bad.rows[2].error:find("no such spring"), "the failed row gives the error")
T.eq(bad.rows[2].point, "stiffness = -1", "and names the point")
T.near(bad.rows[3]["max:spring.force"], 30e3 * (15 * mm + 8 * mm), 1e-9, "the other rows survive")
T.ok(tostring(bad):find("1 failed"), "print(res) counts failures")
-- a run option error is a row error too
local badrun = camdyn.sweep{model = train, points = {{w = 100}, {w = -5}},
  run = function(p) return {speed = p.w, revolutions = 1} end, measure = {"max:valve.z"}}
T.ok(badrun.rows[2].error:find("speed must be > 0"), "a bad run option marks its row")
T.eq(badrun.rows[1].error, nil, "the good row is fine")

-- Lua measures and Lua torque functions (which run serially, with a note)
local lm = camdyn.sweep{model = train, points = {{m = 0.5}, {m = 1.0}},
  run = function(p) return {torque = function() return p.m end, omega0 = 100, t_end = 0.01} end,
  measure = {"final:omega", speed_gain = function(h) return h:get("omega")[#h] - h:get("omega")[1] end}}
T.ok(lm.note and lm.note:find("one by one"), "a Lua torque function makes the study serial, with a note")
T.ok(lm.rows[2].speed_gain > lm.rows[1].speed_gain, "more torque, more speed")
T.near(lm.rows[1].speed_gain, lm.rows[1]["final:omega"] - 100, 1e-9, "a Lua measure sees the history")

-- bad definitions
T.raises(function() camdyn.sweep{model = train, vary = {s = {}}, run = {speed = 1}, measure = {"max:valve.z"}} end,
  "vary.s is empty")
T.raises(function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"top:valve.z"}} end,
  "unknown measure 'top:valve.z'", "max:<channel>")
T.raises(function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.q"}} end,
  "unknown channel 'valve.q'")
T.raises(function() camdyn.sweep{model = 3, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.z"}} end,
  "model must be")
T.raises(function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.z"}, cores = 2} end,
  "unknown option 'cores'")
T.raises(function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.z"}, threads = 0} end,
  "threads must be")
T.raises(function() camdyn.sweep{model = train, vary = {s = {1}}, run = {speed = 1}, measure = {"max:valve.z"}, batch = 0.5} end,
  "batch must be a whole number")
T.raises(function() camdyn.sweep{model = train, points = {}, run = {speed = 1}, measure = {"max:valve.z"}} end,
  "points must be a non-empty list")

-- an interrupt (Ctrl-C raises the same flag) returns the rows finished so far
local n = 0
local part = camdyn.sweep{
  model = function(p)
    n = n + 1
    if n == 40 then internal.interrupt() end
    return train
  end,
  vary = {speed = camdyn.range(1000 * rpm, 2000 * rpm, 200)},
  run = function(p) return {speed = p.speed, revolutions = 1} end,
  measure = {"max:valve.z"}, batch = 16, threads = 2,
}
T.eq(part.partial, true, "marked partial")
T.ok(#part > 0 and #part < 200, "some rows, not all (got " .. #part .. ")")
for i, row in ipairs(part.rows) do T.eq(row.index, i, "the finished rows are the first ones, in order") end
T.ok(tostring(part):find("PARTIAL"), "print(res) says partial")
T.ok(train:run{speed = 100, revolutions = 1} ~= nil, "and the session goes on")

-- res:plot
local pt = res:plot("speed", "min:contact.force", {text = true, ascii = true, colour = false, width = 80})
T.ok(pt:find("stiffness=10000", 1, true), "one curve per stiffness, in the legend")

-- the program's --shard option
local exe = arg[-1]
local script = dir .. "/study.lua"
local f = io.open(script, "w")
f:write([[
local mm = camdyn.units.mm
local cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm}
local train = camdyn.valvetrain{cam = cam, rocker = {l1 = 30 * mm, l2 = 45 * mm}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 8 * mm}}
local res = camdyn.sweep{model = train, vary = {speed = camdyn.range(100, 1000, 10)},
  run = function(p) return {speed = p.speed, revolutions = 1} end, measure = {"min:contact.force"}}
print(res:csv(arg[1]))
]])
f:close()
local p = io.popen(string.format("%s --shard 2/3 %s %s/cli.csv", exe, script, dir))
local out = p:read("a")
p:close()
T.eq(out, dir .. "/cli-2-of-3.csv\n", "--shard 2/3 runs the second part and names its CSV")
local rows = 0
for line in io.lines(dir .. "/cli-2-of-3.csv") do rows = rows + 1 end
T.eq(rows, 1 + 3, "points 4..6 of 10 (plus the header)")
os.execute("rm -rf " .. dir)
-- a --shard left in the script's arg (nothing took it out) is an error, not the whole study
do
  local saved = arg
  arg = {[0] = "study.lua", "--shard", "3/16"}
  T.raises(function() camdyn.sweep{model = train, vary = {speed = {100, 200}}, run = {speed = 100, revolutions = 1},
    measure = {"max:valve.z"}} end, "camdyn.sweep: the script's arg[1] is '--shard 3/16'", "CAMDYN_SHARD=3/16")
  arg = {[0] = "study.lua", "--shard=2/4"}
  T.raises(function() camdyn.sweep{model = train, vary = {speed = {100, 200}}, run = {speed = 100, revolutions = 1},
    measure = {"max:valve.z"}} end, "'--shard=2/4", "shard = \"2/4\"")
  -- the sweep's own shard option is the script taking charge: no error
  local own = camdyn.sweep{model = train, vary = {speed = {100, 200}}, run = {speed = 100, revolutions = 1},
    measure = {"max:valve.z"}, shard = "2/2"}
  T.eq(#own, 1, "shard = ... in the sweep wins")
  arg = saved
end
-- the program takes --shard after the script out of arg; after "--" it is the script's
do
  local exe = arg[-1]
  local d = os.tmpname(); os.remove(d); os.execute("mkdir -p " .. d)
  local s = d .. "/args.lua"
  local f = io.open(s, "w")
  f:write("print(#arg, table.concat(arg, ' '), debug.getregistry()['camdyn.internal'].shard, select('#', ...))\n")
  f:close()
  local function run(cmd)
    local p = io.popen(cmd .. " 2>&1")
    local out = p:read("a")
    p:close()
    return out
  end
  T.eq(run(string.format("%s %s a --shard 3/16 b", exe, s)), "2\ta b\t3/16\t2\n", "--shard after the script is consumed")
  T.eq(run(string.format("%s %s --shard=1/2", exe, s)), "0\t\t1/2\t0\n", "--shard=k/n")
  T.eq(run(string.format("%s --shard 1/2 %s x", exe, s)), "1\tx\t1/2\t1\n", "--shard before the script")
  T.eq(run(string.format("%s %s -- --shard 1/2", exe, s)), "3\t-- --shard 1/2\tnil\t3\n", "after -- it is the script's")
  T.eq(run(string.format("CAMDYN_SHARD=2/5 %s %s", exe, s)), "0\t\t2/5\t0\n", "CAMDYN_SHARD")
  T.eq(run(string.format("CAMDYN_SHARD=2/5 %s %s --shard 4/5", exe, s)), "0\t\t4/5\t0\n", "the command line wins")
  T.ok(run(string.format("%s --shard 1/2 %s --shard 2/2", exe, s)):find("--shard given twice (1/2 and 2/2)", 1, true),
    "two different shards are refused")
  T.ok(run(string.format("%s %s --shard 0/2", exe, s)):find("camdyn --shard: shard must be", 1, true), "a bad shard")
  os.execute("rm -rf " .. d)
end
-- units for display: tables, CSV headers and values, plot axes; rows stay SI; one format a column
do
  local u = camdyn.sweep{model = function(p) return train:with{spring = {stiffness = p.stiffness}} end,
    vary = {stiffness = {10e3, 25e3}, speed = {1000 * rpm, 2500 * rpm}},
    run = function(p) return {speed = p.speed, revolutions = 1} end,
    measure = {"min:contact.force", "max:valve.z"}, units = {speed = "rpm", stiffness = "kN/m", ["max:valve.z"] = "mm"}}
  T.eq(u[1].speed, 1000 * rpm, "rows keep SI values")
  T.eq(u:unit("speed"), "rpm", "res:unit gives the display unit")
  T.eq(u:unit("min:contact.force"), "N", "a measure without one keeps its SI unit")
  local text = tostring(u)
  T.ok(text:find("speed [rpm]", 1, true) and text:find("stiffness [kN/m]", 1, true), "the table's headers say the units")
  T.ok(text:find("1000.0", 1, true) and text:find("2500.0", 1, true), "speeds in rpm")
  T.ok(text:find("10.000", 1, true) and text:find("25.000", 1, true), "stiffness in kN/m, one precision")
  T.ok(text:find("15.000", 1, true), "max:valve.z in mm")
  local csv = internal.sweep_csv_text(u)
  T.ok(csv:match("^index,speed %[rpm%],stiffness %[kN/m%],min:contact.force %[N%],max:valve.z %[mm%],error\n"),
    "CSV headers with the display units")
  T.ok(csv:find("\n1,1000,10,", 1, true), "CSV values in them")
  local pl = u:plot("speed", "max:valve.z", {text = true, ascii = true, width = 80})
  T.ok(pl:find("speed [rpm]", 1, true) and pl:find("max:valve.z [mm]", 1, true), "plot axes in the display units")
  T.ok(pl:find("stiffness=10 kN/m ", 1, true), "the legend too, without trailing zeros")
  -- every value of a column has the same number of decimals
  local decimals = {}
  for line in text:gmatch("[^\n]+") do
    local f = {}
    for w in line:gmatch("%S+") do f[#f + 1] = w end
    if tonumber(f[1]) then
      local d = #(f[4]:match("%.(%d+)$") or "")
      decimals[d] = true
    end
  end
  local nd = 0
  for _ in pairs(decimals) do nd = nd + 1 end
  T.eq(nd, 1, "min:contact.force: one precision down the column")
  T.eq(internal.sweep_unit_factor("kN/m"), 1e3, "kN/m")
  T.near(internal.sweep_unit_factor("N/mm"), 1e3, 1e-9, "N/mm")
  T.near(internal.sweep_unit_factor("m/s^2"), 1, 1e-15, "m/s^2")
  T.raises(function() camdyn.sweep{model = train, vary = {speed = {100}}, run = function(p) return {speed = p.speed} end,
    measure = {"max:valve.z"}, units = {speed = "furlongs"}} end, "units.speed: unknown unit 'furlongs'")
  T.raises(function() camdyn.sweep{model = train, vary = {speed = {100}}, run = function(p) return {speed = p.speed} end,
    measure = {"max:valve.z"}, units = {["max:valve.z"] = "rpm"}} end, "'rpm' does not measure")
  T.raises(function() camdyn.sweep{model = train, vary = {speed = {100}}, run = function(p) return {speed = p.speed} end,
    measure = {"max:valve.z"}, units = {sped = "rpm"}} end, "units.sped: no such column")
end
-- issue 20.3: a Ctrl-C is the kernel's flag, never an error's text. A model
-- that says "interrupted" in its own words fails its row; the study goes on,
-- whole, and the user's own debug hook stays.
do
  local hook = function() end
  debug.sethook(hook, "", 1000000)
  local res = camdyn.sweep{model = function(p)
      if p.speed == 200 then error("the oil film is interrupted at this speed", 0) end
      return train
    end, vary = {speed = {100, 200, 300, 400}}, run = function(p) return {speed = p.speed, revolutions = 0.5} end,
    measure = {"max:valve.z", oil = function(h)
      if h:info().speed == 300 then error("film interrupted!", 0) end
      return 1
    end}, threads = 2, batch = 2}
  T.eq(res.partial, false, "a model's own 'interrupted' is no Ctrl-C")
  T.eq(#res, 4, "every row of the study")
  T.eq(res.failed, 2, "the two rows whose functions failed")
  T.ok(tostring(res[2].error):find("oil film is interrupted", 1, true), "row 2 says why: " .. tostring(res[2].error))
  T.ok(tostring(res[3].error):find("film interrupted!", 1, true), "row 3's measure says why: " .. tostring(res[3].error))
  T.ok(res[4]["max:valve.z"] > 0, "and the rows after it ran")
  T.eq(debug.gethook(), hook, "the user's debug hook is still set")
  -- a real stop (the flag Ctrl-C raises) still stops it, partial, and keeps the hook too
  local n = 0
  local part = camdyn.sweep{model = function(p)
      n = n + 1
      if n == 3 then internal.interrupt() end
      return train
    end, vary = {speed = camdyn.range(100, 400, 40)}, run = function(p) return {speed = p.speed, revolutions = 0.5} end,
    measure = {"max:valve.z"}, threads = 2, batch = 2}
  T.ok(part.partial and #part < 40, "the flag stops the study: " .. #part .. " rows")
  T.eq(internal.interrupt_pending(), false, "and is lowered once the study stopped")
  T.eq(debug.gethook(), hook, "a stopped study leaves the user's hook alone")
  debug.sethook()
  -- issue 19.14: it says so, on the summary's last line
  T.ok(tostring(part):find(string.format("PARTIAL: interrupted after %d of 40 runs (res.partial)", #part), 1, true),
    "the summary says how far it got: " .. tostring(part):match("[^\n]*$"))
  -- an error raised while the flag is up (a Ctrl-C landing in the model) stops it too, whatever its words
  local m = 0
  local part2 = camdyn.sweep{model = function(p)
      m = m + 1
      if m == 2 then internal.interrupt(); error("stdin:1: interrupted!", 0) end
      return train
    end, vary = {speed = {100, 200, 300, 400}}, run = {speed = 100, revolutions = 0.5}, measure = {"max:valve.z"},
    threads = 1, batch = 4}
  T.ok(part2.partial, "a Ctrl-C inside the model stops the study")
  T.eq(#part2, 0, "before the batch it was building ran")
end

-- issue 19.14, in the program: a stopped study says so on stderr
do
  local exe = arg[-1]
  local script = os.tmpname()
  local f = io.open(script, "w")
  f:write([[
local internal = debug.getregistry()["camdyn.internal"]
local cam = camdyn.cam.eccentric{radius = 0.02, eccentricity = 0.005}
local tr = camdyn.valvetrain{cam = cam, rocker = {l1 = 0.03, l2 = 0.045}, valve_mass = 0.1,
  spring = {stiffness = 30e3, preload = 0.008}}
local n = 0
local res = camdyn.sweep{model = function(p) n = n + 1; if n == 5 then internal.interrupt() end return tr end,
  vary = {speed = camdyn.range(100, 1000, 12)}, run = function(p) return {speed = p.speed, revolutions = 0.25} end,
  measure = {"max:valve.z"}, threads = 1, batch = 4}
print(#res, res.partial)
]])
  f:close()
  local p = io.popen(string.format("%s %s 2>&1", exe, script))
  local out = p:read("a")
  p:close()
  os.remove(script)
  local rows = tonumber(out:match("\n(%d+)\ttrue\n$") or out:match("^(%d+)\ttrue\n"))
  T.ok(out:find("camdyn.sweep: interrupted after %d+ of 12 runs %(res.partial%)\n"), "stderr says so: " .. out)
  T.ok(rows and out:find("interrupted after " .. rows .. " of 12", 1, true), "with the rows it kept: " .. out)
end

-- issue 20's coroutine item: a model or run function that yields inside a
-- coroutine works for every batch, not the first only
do
  local yields = 0
  local co = coroutine.wrap(function()
    local res = camdyn.sweep{model = function(p) coroutine.yield("model"); return train end,
      vary = {speed = camdyn.range(100, 400, 7)},
      run = function(p) coroutine.yield("run"); return {speed = p.speed, revolutions = 0.25} end,
      measure = {"max:valve.z"}, threads = 2, batch = 2}
    return "done", res
  end)
  local what, res
  repeat
    what, res = co()
    if what ~= "done" then yields = yields + 1 end
  until what == "done" or yields > 100
  T.eq(what, "done", "the study ends")
  T.eq(#res, 7, "with every row")
  for _, r in ipairs(res) do T.ok(not r.error, "row " .. r.index .. ": " .. tostring(r.error)) end
  T.eq(yields, 2 * 7 + 1, "each point's model and run yielded (and the first model once more, for the probe)")
end

-- issue 20.11: shards past the integer range are refused with the reason
T.raises(function() study{shard = "1/99999999999999999999"} end, "shard must be \"k/n\"", "n is at most 10000000",
  "got 1/99999999999999999999")
T.raises(function() study{shard = "99999999999999999999/99999999999999999999"} end, "n is at most 10000000")
T.raises(function() study{shard = "2305843009213693952/2305843009213693952"} end, "n is at most 10000000")
T.raises(function() study{shard = "10000001/10000001"} end, "n is at most 10000000")
do
  local last = study{shard = "10000000/10000000"}
  T.eq(#last, 1, "the last of 1e7 shards of a 35-point study holds its last point")
  T.eq(last[1] and last[1].index, 35, "point 35")
  local whole = 0
  for k = 1, 7 do whole = whole + #study{shard = k .. "/7"} end
  T.eq(whole, 35, "7 shards still cover the study")
  local lo, hi = require("camdyn.sweep").shard_bounds(10000000, 10000000, 10000000)
  T.eq(lo, 10000000, "the last shard's first point at the limits")
  T.eq(hi, 10000000, "and its last")
  T.eq(math.type(lo), "integer", "integers, no float rounding")
end
T.raises(function() camdyn.sweep{model = train, vary = {a = camdyn.range(1, 2, 10000), b = camdyn.range(1, 2, 10000)},
  run = {speed = 1}, measure = {"max:valve.z"}} end, "100000000 points, more than 10000000")
do
  local exe = arg[-1]
  local p = io.popen(exe .. " --shard 1/99999999999999999999 -e '' 2>&1; echo \"rc=$?\"")
  local out = p:read("a")
  p:close()
  T.ok(out:find("n is at most 10000000", 1, true) and not out:find("rc=0", 1, true),
    "camdyn --shard 1/99999999999999999999 fails with the reason: " .. out)
end
T.done()
