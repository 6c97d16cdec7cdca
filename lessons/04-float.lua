-- Lesson 4: float and bounce on the compliant valve train: the float speed
-- against the rigid jump speed, the valve's flight and its landing, lash and
-- its knock, a valve dropped on its seat. About 15 minutes.
return {
  title = "Float, bounce and lash",
  minutes = 15,
  setup = [[
    cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm, follower = "flat"}
    train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
      rocker = {inertia = 4.0e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.100,
      spring = {stiffness = 30e3, preload = 8*mm}}
  ]],
  steps = {
    {text = [[
      The paper's model is rigid and keeps the tappet on the cam; above the
      jump speed (7347 rpm for this train) it is no longer physical. The
      compliant model shows what happens instead: it splits the train at
      its contacts into a tappet side pressed by the cam and a valve side
      joined to it through the rocker, and every contact can open. The
      paper's train is ready as train.
    ]]},
    {text = [[
      Build the compliant train from it and keep it as ct.
    ]],
      try = "ct = train:compliant{}",
      check = {global = "ct", test = function(v)
        return tostring(v):find("^compliant valvetrain") ~= nil, "that is not a compliant train"
      end},
      wrong = "ct = train",
      hint = "train:compliant{} builds it; keep it:  ct = train:compliant{}",
      ok = "Its options (contact, link, seat, spring) all have defaults.",
      -- a train of the student's own is taken: say what follows from it
      note = function(G)
        if not G.default(G.ct) then
          return "You gave ct options of your own: the numbers this lesson quotes are\n"
            .. "for train:compliant{}, so yours will differ; the checks use your ct.\n"
            .. "(ct = train:compliant{} gives the lesson's.)"
        end
      end},
    {text = [[
      Type ct to read it.
    ]],
      try = "ct",
      check = function(r)
        return tostring(r.value):find("^compliant valvetrain") ~= nil, "type just ct"
      end,
      hint = "Type just ct and press Enter.",
      ok = function(G)
        local k = G.ct:terms()
        local open, seated = {}, {}
        for _, m in ipairs(G.ct:modes()) do
          local list = m.seat == "open" and open or seated
          if #list < 2 then list[#list + 1] = G.num(m.f, 4) end
        end
        return string.format("A %s g tappet side (the tappet and the rocker's inertia) on a\n"
          .. "%s N/m cam contact, the %s g valve on a %s N/m link, a seat, and\n"
          .. "the natural frequencies of the pair: %s Hz with the\n"
          .. "valve open, %s Hz on its seat.", G.num(k.m1 * 1e3, 3),
          G.sci(k.contact.stiffness), G.num(k.m2 * 1e3, 3), G.sci(k.link.stiffness),
          table.concat(open, " and "), table.concat(seated, " and "))
      end},
    {text = [[
      The rigid model lumps both sides into B, reduced to the tappet. Put
      the valve's 100 g back through the lever (l2/l1 = 1.5) onto the
      tappet's 124.4 g: what is B, in kg?
    ]],
      try = "0.1244 + 0.100 * 1.5^2",
      check = {value = 0.3494, tol = 0.001},
      wrong = {"0.1244 + 0.100", "0.1244 + 0.100 * 1.5"},
      hint = {"A mass behind a lever counts with the lever's ratio squared.",
        "0.1244 + 0.100 * 1.5^2"},
      ok = "0.3494 kg, the paper's B: the same train, cut in two."},
    {text = [[
      ct:float_speed{} finds the lowest cam speed at which the follower
      leaves the cam while the valve is open (rad/s, and the angle). What
      is it in rpm?
    ]],
      try = "ct:float_speed{} / rpm",
      -- the default train's 6614.7 rpm; a train of the student's own, its own
      check = {value = function(G)
        if G.default(G.ct) then return 6614.7 end
        return G.ct:float_speed{} / G.camdyn.units.rpm
      end, tol = 2},
      wrong = "ct:float_speed{}",
      hint = "It answers in rad/s: divide by rpm.",
      ok = "About {{num(ct:float_speed{} / camdyn.units.rpm)}} rpm."},
    {text = [[
      Compare it with the rigid model's jump speed: divide the float speed
      by train:jump_speed(). Above or below 1?
    ]],
      try = "ct:float_speed{} / train:jump_speed()",
      check = {value = function(G)
        if G.default(G.ct) then return 0.9003 end
        return G.ct:float_speed{} / G.train:jump_speed()
      end, tol = 0.003},
      wrong = "train:jump_speed() / ct:float_speed{}",
      hint = "Float speed over jump speed: ct:float_speed{} / train:jump_speed()",
      ok = function(G)
        local r = G.default(G.ct) and 0.9003 or G.ct:float_speed{} / G.train:jump_speed()
        local f = {}
        for _, m in ipairs(G.ct:modes{seat = "open"}) do if #f < 2 then f[#f + 1] = G.num(m.f, 4) end end
        return string.format("%s: the compliant train floats %s %% %s. While the cam lifts\n"
          .. "the valve its members ring at the valve-open frequencies (%s Hz),\n"
          .. "lightly damped; the ringing contact force reaches zero before its\n"
          .. "mean does. The jump speed is an upper bound.", G.num(r, 2), G.num(math.abs(1 - r) * 100, 2),
          r < 1 and "earlier" or "later", table.concat(f, " and "))
      end},
    {text = [[
      Run it above the float speed: 8000 rpm, two revolutions, kept as h.
    ]],
      try = "h = ct:run{speed = 8000*rpm, revolutions = 2}",
      check = {global = "h", type = "history", test = function(h)
        return h:measure("float") == 1, "that run did not float: run faster than 6615 rpm"
      end},
      wrong = "h = ct:run{speed = 6000*rpm, revolutions = 2}",
      hint = "ct:run{speed = 8000*rpm, revolutions = 2}, kept as h",
      ok = [[
        Type h later: its last lines say where the follower left the cam and
        how the valve seated.]]},
    {text = [[
      Plot the valve's lift against the rigid model's at the same cam
      angle, in one panel: the channels valve.z and valve.z_rigid.
    ]],
      try = [[h:plot{{"valve.z", "valve.z_rigid"}, x = "phi", unit = "mm", height = 8}]],
      check = {plot = "valve.z_rigid"},
      wrong = [[h:plot{"valve.z", x = "phi", unit = "mm"}]],
      hint = [[One panel for both: h:plot{{"valve.z", "valve.z_rigid"}, x = "phi"}]],
      ok = [[
        Over the nose the valve flies above the cam's lift (the follower has
        left the cam), and it comes down late.]]},
    {text = [[
      See one instant of the flight: the mechanism at φ = 250°, with its
      gaps drawn magnified (the title says by how much).
    ]],
      try = "h:draw{phi = 250*deg, height = 14}",
      check = {plot = true},
      hint = "h:draw{phi = 250*deg} draws the run at that cam angle.",
      ok = "The tappet rides above the cam. h:animate{} would play the run."},
    {text = [[
      How hard does the valve land? Ask h:measure for the run's
      seating_velocity, its fastest seat impact (m/s).
    ]],
      try = [[h:measure("seating_velocity")]],
      -- 3.844 m/s for the default train at 8000 rpm; the student's own run, its own
      check = {value = function(G)
        if G.default(G.ct) and math.abs(G.h:info().speed / G.camdyn.units.rpm - 8000) < 0.5 then return 3.844 end
        return G.h:measure("seating_velocity")
      end, tol = 0.01},
      wrong = [[h:max("valve.v")]],
      hint = [[h:measure("seating_velocity")]],
      ok = [[
        {{num(h:measure("seating_velocity"), 2)}} m/s. Below the float speed it is 0.49 m/s at 6000 rpm: the valve
        lands where the cam puts it.]]},
    {text = [[
      Check that 0.49 m/s by hand. The disc has no closing ramp, so at
      6000 rpm the valve meets its seat (at φ = 353.9°) at the cam's own
      speed there: (l2/l1) e ω |sin φ|, with e = 5 mm. Compute it.
    ]],
      try = "1.5 * 5*mm * 6000*rpm * math.abs(math.sin(353.9*deg))",
      check = {value = 0.4983, tol = 0.003},
      wrong = "1.5 * 5*mm * 6000*rpm",
      hint = {"Multiply by |sin φ|: math.abs(math.sin(353.9*deg))",
        "1.5 * 5*mm * 6000*rpm * math.abs(math.sin(353.9*deg))"},
      ok = [[
        0.498 m/s: the run's 0.490. Floating made the landing eight times
        harder.]]},
    {text = [[
      Now lash: a rocker with 0.2 mm of play at the valve. Build that
      compliant train as ctl (the link option lash, in metres).
    ]],
      try = "ctl = train:compliant{link = {lash = 0.2*mm}}",
      check = {global = "ctl", test = function(v)
        local ok, k = pcall(v.terms, v)
        if not ok then return false, "that is not a compliant train" end
        if math.abs(k.lash - 0.2e-3) > 1e-9 then
          return false, string.format("that lash is %g mm: use 0.2*mm", k.lash * 1e3)
        end
        return true
      end},
      wrong = "ctl = train:compliant{link = {lash = 0.2}}",
      hint = "Lengths are in metres: lash = 0.2*mm, inside link = {...}",
      ok = "ctl:draw{height = 16} shows the gap at rest, drawn magnified."},
    {text = [[
      The cam must lift the rocker's tip by the lash before the valve
      moves: (l2/l1) e (1 − cos φ) = lash, with (l2/l1) e = 7.5 mm. At
      what cam angle, in degrees?
    ]],
      try = "math.acos(1 - 0.2/7.5) / deg",
      check = {value = 13.26, tol = 0.05},
      wrong = "math.acos(1 - 0.2/5) / deg",
      hint = {"At the valve the 5 mm is 1.5 × 5 = 7.5 mm: math.acos(1 - 0.2/7.5)",
        "math.acos(1 - 0.2/7.5) / deg"},
      ok = [[
        13.3°; the run takes the lash up at 13.1° (the preload presses the
        valve a few micrometres into its seat), at the rocker tip's speed:
        a knock.]]},
    {text = [[
      Does the knock throw the follower off the cam? Run ctl at 3000 rpm,
      far below the float speed, for two revolutions and ask its float
      measure (1 if the valve floated).
    ]],
      try = [[ctl:run{speed = 3000*rpm, revolutions = 2}:measure("float")]],
      check = {value = 1, tol = 0},
      wrong = [[ct:run{speed = 3000*rpm, revolutions = 2}:measure("float")]],
      hint = "Run ctl, the train with lash, not ct.",
      ok = [[
        1: with lash it floats at 3000 rpm. That is why engines have lash
        adjusters, or ramps on the cam that take the lash up slowly.]]},
    {text = [[
      Last, the seat. Drop the valve on it from 1 mm, as a laboratory
      would: ctl:drop{height = 1*mm}. Keep the history as d.
    ]],
      try = "d = ctl:drop{height = 1*mm}",
      check = {global = "d", type = "history"},
      wrong = "ctl:drop{height = 1*mm}",
      hint = "Keep it: start the line with  d = ",
      ok = "d:events() lists the seat impacts and lift-offs with their speeds."},
    {text = [[
      Event 1 is the impact, event 2 the rebound. The seat's restitution
      is set to 0.3: what is the rebound's speed over the impact's?
    ]],
      try = "d:events()[2].speed / d:events()[1].speed",
      check = {value = 0.2402, tol = 0.002},
      wrong = "d:events()[1].speed",
      hint = "Divide: d:events()[2].speed / d:events()[1].speed",
      ok = [[
        0.24, not 0.30: during the 0.18 ms of contact the spring's preload
        keeps pressing the valve into the seat. On a harder seat
        (seat = {stiffness = 5e9}) the contact is shorter and it is 0.29.]]},
  },
  finish = [[
    The compliant train floats below the rigid jump speed, lands its valve
    eight times harder when it floats, knocks and floats early with lash,
    and its seat's restitution can be measured by a drop. The tutorial's
    step 10 (docs/tutorial.md) adds spring surge; examples/float_and_bounce.lua
    sweeps the speed.
  ]],
}
