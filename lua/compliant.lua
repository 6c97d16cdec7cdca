-- camdyn.compliant: the Lua side of the compliant valve train: its summary
-- (print(ct)), the units of its channels, the story a compliant run's summary
-- tells in words (float, seating, bounces, lash knocks, coil bind:
-- internal.compliant_story, which history.lua's summary calls) and ct:modes{}
-- as a table. ct:draw is in draw.lua.
local camdyn, internal = ...
local T = internal.types
local fmt, display = internal.fmt, internal.display
local mm, deg = fmt.mm, fmt.deg

---------------------------------------------------------------- summary
local ct_mt = T.Compliant

local function law_text(c)
  local k = c.exponent == 1 and (fmt.sci(c.stiffness, 2) .. " N/m")
    or string.format("%s N/m^%s", fmt.sci(c.stiffness, 2), fmt.num(c.exponent, 3))
  if c.restitution then return k .. ", Hunt–Crossley e = " .. fmt.num(c.restitution, 3) end
  return k .. ", dashpot " .. fmt.num(c.damping, 3) .. " N s/m"
end

ct_mt.__tostring = function(ct)
  local k, tr = ct:terms(), ct:train()
  local p = tr:params()
  local s = k.spring
  local spring
  if s.elements > 0 then
    spring = string.format("spring %s kN/m, %s g in %d elements, %s %% damping", fmt.num(p.spring.stiffness / 1e3, 4),
      fmt.num(s.mass * 1e3, 3), s.elements, fmt.num(s.damping_ratio * 100, 3))
  elseif s.mass > 0 then
    spring = string.format("spring %s kN/m, massless (a third of its %s g on the valve)",
      fmt.num(p.spring.stiffness / 1e3, 4), fmt.num(s.mass * 1e3, 3))
  else
    spring = string.format("spring %s kN/m, massless", fmt.num(p.spring.stiffness / 1e3, 4))
  end
  local lines = {
    fmt.wrap("compliant valvetrain  " .. tostring(tr:cam()):gsub("^cam%s+", ""):gsub("\n", " ")),
    string.format("  tappet side %s g  on the cam: %s", fmt.num(k.m1 * 1e3, 3), law_text(k.contact)),
    string.format("  valve side  %s g  link: %s%s", fmt.num(k.m2 * 1e3, 3), law_text(k.link),
      k.lash > 0 and (", lash " .. mm(k.lash)) or ""),
    string.format("  seat: %s", law_text(k.seat)),
    string.format("  %s, preload %s%s", spring, mm(p.spring.preload or 0),
      s.coil_bind > 0 and (", coil bind at " .. mm(s.coil_bind)) or ""),
  }
  -- the natural frequencies: with the valve open first (those ring during
  -- a lift, where float happens), then on its seat
  local ok, modes = pcall(ct.modes, ct)
  if ok then
    local f = {open = {}, closed = {}}
    for _, m in ipairs(modes) do table.insert(f[m.seat], m.f) end
    for _, seat in ipairs{"open", "closed"} do
      local list = {}
      for i = 1, math.min(#f[seat], 4) do list[i] = fmt.num(f[seat][i], 4) end
      if #list > 0 then
        lines[#lines + 1] = fmt.wrap((seat == "open" and "  natural frequencies, valve open (these ring during a lift): "
          or "  natural frequencies, valve on its seat: ") .. table.concat(list, ", ") .. " Hz" ..
          (#f[seat] > 4 and ", ..." or ""), 80, "    ")
      end
    end
  end
  return table.concat(lines, "\n")
end

---------------------------------------------------------------- channels
for name, d in pairs{
  ["valve.z_rigid"] = {1e-3, "mm"}, ["valve.deviation"] = {1e-3, "mm"}, ["cam.lift"] = {1e-3, "mm"},
  ["cam.gap"] = {1e-3, "mm"}, ["lash.gap"] = {1e-3, "mm"}, ["spring.surge"] = {1e-3, "mm"},
  ["cam.force"] = {1, "N"}, ["link.force"] = {1, "N"}, ["seat.force"] = {1, "N"}, ["spring.base_force"] = {1, "N"},
  ["coil_bind.force"] = {1, "N"}, ["energy.dissipated"] = {1, "J"}, ["energy.input"] = {1, "J"},
  ["contact.normal_force"] = {1, "N"}, ["contact.side_force"] = {1, "N"}, ["contact.stress"] = {1e6, "MPa"},
} do display[name] = d end

---------------------------------------------------------------- the run's story
-- What a compliant run's events say, in words: where the follower left the
-- cam and landed again, how the valve seated, how often and how high it
-- bounced, the lash's knocks, coil bind.
local function times(n, one, many)
  return string.format("%d %s", n, n == 1 and one or (many or one .. "s"))
end

-- A summary line at most 80 columns wide: broken at ", " as every summary
-- is, and a piece still too long between words (never inside one).
local function wrap(line)
  local out = {}
  for piece in (fmt.wrap(line, 80, "    ") .. "\n"):gmatch("(.-)\n") do
    while utf8.len(piece) > 80 do
      local cut
      for i in piece:gmatch("() ") do
        if utf8.len(piece:sub(1, i - 1)) <= 80 and i > 5 then cut = i end
      end
      if not cut then break end
      out[#out + 1] = piece:sub(1, cut - 1)
      piece = "    " .. piece:sub(cut + 1)
    end
    out[#out + 1] = piece
  end
  return table.concat(out, "\n")
end

-- A separation with the valve off its seat: is the valve open just after it?
local function valve_open_at(h, e)
  local ok, s = pcall(h.at, h, e.t)
  return ok and s["valve.z"] > 0
end

local function compliant_story(h)
  local ev = h:events()
  local lines = {}
  local by = {}
  for _, e in ipairs(ev) do
    by[e.kind] = by[e.kind] or {}
    table.insert(by[e.kind], e)
  end
  local function add(s) lines[#lines + 1] = wrap(s) end
  -- (the model's terms: nil if it was closed by hand, and then less is said)
  local okt, terms = pcall(function() return h:model():terms() end)
  if not okt then terms = nil end
  local lash = terms and terms.lash
  local first, last = h[1], h[#h]
  -- unusual trains run, with a note: a contact pressed at rest by more than
  -- a twentieth of the valve's lift (a soft link, the lecture's follower of
  -- low natural frequency) makes the valve lag the cam by that much
  if terms and h:info().speed ~= 0 then
    local zl = h:max("valve.z_rigid")
    local pressed = {
      {"the cam contact", first["cam.lift"] - first["tappet.y"], terms.ratio},
      {"the link", terms.ratio * first["tappet.y"] - first["valve.z"] - lash, 1},
      {"the seat", -first["valve.z"], 1}}
    for _, p in ipairs(pressed) do
      if zl > 0 and p[2] * p[3] > zl / 20 then
        add(string.format("  note: at rest %s is pressed %s deep, %s %% of the valve's lift: the valve lags the cam by "
          .. "it (a soft %s)", p[1], mm(p[2]), fmt.num(100 * p[2] * p[3] / zl, 2),
          p[1] == "the seat" and "seat" or p[1] == "the link" and "link" or "contact"))
      end
    end
  end
  -- the follower and the cam: float (above the ramps, while the cam lifts
  -- the valve), a hop on a ramp after the lash's knock, and separations with
  -- the valve shut (a landing's jolt): each told as what it is
  local seps = by["cam.separation"] or {}
  local shut, first_shut = 0, nil
  for _, e in ipairs(seps) do
    if not valve_open_at(h, e) then
      shut = shut + 1
      first_shut = first_shut or e
    end
  end
  if h:measure("float") == 1 then
    -- a separation within a few periods of the stiffest mode after the lash
    -- closed is the knock's rebound, not the inertia of the nose: say which
    local ts, cause = h:measure("separation.t"), ""
    local knock
    for _, e in ipairs(by["lash.close"] or {}) do if e.t <= ts then knock = e end end
    -- (the rebound's time scale: the stiffest mode in which the tappet or
    -- the valve moves, not a coil of a finely divided spring; no modes, as
    -- for a Hertzian link with lash, or a closed model: nothing said)
    local ok, modes = false, nil
    -- (the take-up's knock rings the valve on its seat, where it is then)
    if knock and terms then ok, modes = pcall(function() return h:model():modes{seat = "closed"} end) end
    if ok then
      local fmax = 0
      for _, m in ipairs(modes) do
        local big = math.max(math.abs(m.shape.tappet), math.abs(m.shape.valve))
        local all = big
        for _, v in ipairs(m.shape.spring) do all = math.max(all, math.abs(v)) end
        if all > 0 and big >= 0.5 * all then fmax = math.max(fmax, m.f) end
      end
      if fmax > 0 and ts - knock.t < 3 / fmax then
        cause = string.format(" (%s ms after %s: its knock threw the follower off)",
          fmt.num((ts - knock.t) * 1e3, 2), lash > 0 and "the lash closed" or "the rocker closed on the valve")
      end
    end
    if cause == "" then   -- the gas force's doing (lua/design.lua)
      local s = h:at(ts)
      local gas = internal.gas_lift_note(h:model():train(), h:measure("separation.phi"), s.omega, s.alpha)
      if gas then cause = " (" .. gas .. ")" end
    end
    add(string.format("  ! the valve floats: the follower left the cam at t = %s ms, φ = %s%s, %s in all",
      fmt.num(ts * 1e3, 4), deg(h:measure("separation.phi")), cause, times(#seps, "separation")))
  end
  if h:measure("ramp_hop") == 1 then
    add(string.format("  the follower hopped off the cam on a ramp (the lash's knock as the valve opened), first at "
      .. "φ = %s: no float, which is a separation above the ramps", deg(h:measure("ramp_hop.phi"))))
  end
  if h:measure("float") ~= 1 and h:measure("ramp_hop") ~= 1 then
    if #seps == 0 then
      add("  the follower stayed on the cam (cam force > 0 throughout)")
    elseif shut == #seps then
      add(string.format("  the follower left the cam %s, only while the valve was shut, first at φ = %s",
        times(#seps, "time"), deg(seps[1].phi)))
    else
      add(string.format("  the follower left the cam %s, first at φ = %s (with the valve open but no float: "
        .. "the cam was not lifting it)", times(#seps, "time"), deg(seps[1].phi)))
    end
  end
  -- the valve on its seat: landings (a seat's damper taking hold again of a
  -- valve still pressed in is none), bounces, and whether it reseated
  local landings = {}
  for _, e in ipairs(by["seat.impact"] or {}) do if not e.value then landings[#landings + 1] = e end end
  if #landings > 0 then
    local b = h:measure("bounces")
    add(string.format("  the valve seated %s, at up to %s m/s, first at φ = %s%s", times(#landings, "time"),
      fmt.num(h:measure("seating_velocity"), 3), deg(landings[1].phi),
      b > 0 and string.format(", %s, up to %s", times(b, "bounce"), mm(h:measure("bounce_height"))) or ", no bounce"))
  end
  -- (a run ending with the cam still lifting the valve ends mid-lift: the
  -- valve is open at the end only when the cam has closed it)
  local open_at_end = last["valve.z"] > 0 and last["seat.force"] == 0 and last["valve.z_rigid"] <= 0
  if open_at_end and h:info().speed ~= 0 then
    -- where it last left the seat, after its last landing
    local lift
    for _, e in ipairs(by["seat.lift"] or {}) do
      if not landings[#landings] or e.t > landings[#landings].t then lift = lift or e end
    end
    if lift then
      add(string.format("  ! the valve did not reseat after φ = %s: still %s open where the run ends (φ = %s) "
        .. "with the cam closed%s", deg(lift.phi), mm(last["valve.z"]), deg(last.phi),
        #landings == 0 and "; it never landed: no seating_velocity (nan)" or ""))
    end
  end
  local lc = by["lash.close"]
  if lc then
    local v = 0
    for _, e in ipairs(lc) do v = math.max(v, e.speed) end
    add(string.format((lash or 1) > 0 and "  the lash closed %s, knocking at up to %s m/s"
      or "  the rocker parted from the valve and closed on it again %s, at up to %s m/s",
      times(#lc, "time"), fmt.num(v, 3)))
  end
  if by["coil_bind"] then
    add(string.format("  ! coil bind %s (first at φ = %s)", times(#by["coil_bind"], "time"), deg(by["coil_bind"][1].phi)))
  end
  return lines
end
internal.compliant_story = compliant_story

---------------------------------------------------------------- modes
-- ct:modes{seat = ...}: a list of {f, seat, shape}; printed in the REPL as a
-- table, each mode labelled with where the valve is.
local Modes = {__name = "camdyn.Modes"}
Modes.__tostring = function(list)
  local lines = {"  mode    f [Hz]  valve   tappet   valve  spring (coils from the retainer)"}
  for i, m in ipairs(list) do
    local sp = {}
    for j = 1, math.min(#m.shape.spring, 6) do sp[j] = string.format("%5.2f", m.shape.spring[j]) end
    if #m.shape.spring > 6 then sp[#sp + 1] = "…" end
    lines[#lines + 1] = string.format("  %4d  %8s  %-6s  %6.3f  %6.3f  %s", i, fmt.num(m.f, 5),
      m.seat == "open" and "open" or "seated", m.shape.tappet, m.shape.valve, table.concat(sp, " "))
  end
  return table.concat(lines, "\n")
end
local c_modes = ct_mt.__index.modes
function ct_mt.__index.modes(ct, opts)
  return setmetatable(c_modes(ct, opts), Modes)
end
