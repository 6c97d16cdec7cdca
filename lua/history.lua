-- camdyn.history: the Lua side of a run's history: its summary (print(h):
-- the run, each channel's range in engineering units, and what happened:
-- contact held or lost, or a compliant run's story from compliant.lua) and
-- h:events() as a table. h:plot is in plot.lua; h:draw and h:animate in
-- draw.lua; h:at, h:max and the other labels in labels.lua.
local camdyn, internal = ...
local T = internal.types
local fmt, display = internal.fmt, internal.display
local units = camdyn.units
local deg = fmt.deg

---------------------------------------------------------------- summary
local hist_mt = T.History

-- Why a channel can be NaN throughout a run: the summary says so instead of "nan … nan".
local undefined_why = {
  ["contact.stress"] = "needs the follower's width: help(\"width\")",
}

hist_mt.__tostring = function(h)
  local i = h:info()
  local dur = i.t1 - i.t0
  local head
  local nch = #h:channels()
  local ranges = h:ranges()
  if i.drive == "speed" and i.speed == 0 then
    -- ct:drop: the cam stands still, at speed 0 (no run has it: a short
    -- slice or a very slow run is no drop)
    head = string.format("history  the valve let go above its seat, the cam at rest, %s s, %d samples, %d channels",
      fmt.num(dur, 3), i.samples, nch)
  elseif i.drive == "speed" then
    local rev = dur * i.speed / (2 * math.pi)
    head = string.format("history  %s rev at %s rpm, %s s, %d samples, %d channels, %s",
      fmt.num(rev, 3), fmt.num(i.speed / units.rpm, 4), fmt.num(dur, 3), i.samples, nch,
      fmt.num(i.bytes / 1024, 3) .. " KiB")
  else
    -- what drove it: the torque, the motor, or a function
    local drive
    if i.drive == "torque" then
      local M = i.torque or (ranges["cam.torque"] and ranges["cam.torque"][1])
      drive = M and ("torque " .. fmt.num(M, 4) .. " N m") or "constant torque"
    elseif i.drive == "motor" then
      drive = (i.stall and i.no_load_speed) and string.format("motor %s N m stall, no-load %s rpm",
        fmt.num(i.stall, 4), fmt.num(i.no_load_speed / units.rpm, 4)) or "motor torque"
    else
      drive = "torque from a function"
    end
    head = string.format("history  dynamic (%s, %s, %d steps), %s s, %d samples, %d channels, %s",
      drive, i.method, i.steps, fmt.num(dur, 3), i.samples, nch, fmt.num(i.bytes / 1024, 3) .. " KiB")
  end
  local lines = {fmt.wrap(head)}
  local wide = 18
  for _, name in ipairs(h:channels()) do wide = math.max(wide, #name) end
  for _, name in ipairs(h:channels()) do
    local lo, hi = ranges[name][1], ranges[name][2]
    local d = display[name] or {1, h:unit(name)}
    if name ~= "t" and lo ~= lo and hi ~= hi then
      -- a channel that does not apply to this train says why, not "nan … nan"
      lines[#lines + 1] = string.format("  %-" .. wide .. "s %10s   %s", name, "—",
        undefined_why[name] or "not defined for this train")
    elseif name ~= "t" then
      local a, b = fmt.pair(lo / d[1], hi / d[1], 4)
      lines[#lines + 1] = string.format("  %-" .. wide .. "s %10s … %-10s %s", name, a, b, d[2])
    end
  end
  if i.model == "compliant" then
    for _, l in ipairs(internal.compliant_story(h)) do lines[#lines + 1] = l end
    return table.concat(lines, "\n")
  end
  local lost = h.contact_lost
  if lost then
    -- the gas force's doing, when without it the contact would hold (lua/design.lua)
    local s = h:at(lost.t)
    local gas = internal.gas_lift_note(h:train(), lost.phi, s.omega, s.alpha)
    local line = string.format("  ! contact lost at t = %s ms, φ = %s: %s", fmt.num(lost.t * 1e3, 4),
      deg(lost.phi), gas or "the spring cannot hold the tappet on the cam")
    lines[#lines + 1] = gas and fmt.wrap(line, 80, "    ") or line
  else
    lines[#lines + 1] = "  contact held (contact force ≥ 0 throughout)"
  end
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- events
-- h:events(): the C list, printed in the REPL as a table with units (the
-- entries stay plain tables of SI numbers for scripts).
local Events = {__name = "camdyn.Events"}
Events.__tostring = function(list)
  if #list == 0 then return "no events" end
  local lines = {string.format("  %-15s %10s %10s %12s", "event", "t [ms]", "φ [deg]", "speed [m/s]")}
  local shown = 0
  for i, e in ipairs(list) do
    if i <= 30 or i > #list - 5 then
      lines[#lines + 1] = string.format("  %-15s %10s %10s %12s", e.kind, fmt.num(e.t * 1e3, 5),
        fmt.num(e.phi * 180 / math.pi, 5), fmt.num(e.speed, 4))
      shown = shown + 1
    elseif i == 31 then
      lines[#lines + 1] = string.format("  ... (%d more)", #list - 35)
    end
  end
  return table.concat(lines, "\n")
end
local c_events = hist_mt.methods.events
function hist_mt.methods.events(h)
  return setmetatable(c_events(h), Events)
end
