-- Lesson 1: the paper's valve train, from its parts to the speed where it
-- fails. About 15 minutes for a student alone. docs/lessons.md says how a
-- lesson is written; every step's `try` is also the suite's right answer.
return {
  title = "First steps: the paper's valve train",
  minutes = 15,
  setup = [[
    cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm, follower = "flat"}
    train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
      rocker = {inertia = 4.0e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.100,
      spring = {stiffness = 30e3, preload = 8*mm}}
  ]],
  steps = {
    {text = [[
      The mechanism of the paper: a cam (member 2) turns and lifts a tappet
      (3); the tappet turns a rocker (4) about its pivot; the rocker's other
      arm pushes the valve (5) open against a preloaded spring. One number
      says where everything is: the cam angle φ.

      I have built it for you as two variables, cam and train. Everything
      in camdyn is in SI units (m, kg, s, rad, N); the names mm, deg and rpm
      convert: 8*mm is 0.008 (m), and w / rpm reads a speed in rpm.
    ]]},
    {text = [[
      Look at the train: type its name. camdyn prints a summary of any
      object you name.
    ]],
      try = "train",
      check = {type = "train"},
      hint = "Type just the word train and press Enter.",
      ok = [[
        That is the paper's train: a 20 mm disc 5 mm off-centre, an 80 g
        tappet, a rocker with arms of 30 and 45 mm, a 100 g valve and a
        30 kN/m spring. B is the whole follower chain as one mass.]]},
    {text = [[
      See it to scale, with the cam turned by 90 degrees: the cam, the
      tappet on it, the rocker and its pivot, the valve and the spring.
    ]],
      try = "train:draw{phi = 90*deg, height = 18}",
      check = {plot = true},
      hint = "train:draw{phi = angle} draws the mechanism; angles in rad, so 90*deg.",
      ok = "Try other angles later: phi = 180*deg is full lift."},
    {text = [[
      The disc is 5 mm off-centre, so the tappet rises 2 × 5 = 10 mm. The
      rocker multiplies the tappet's lift by l2/l1 = 45/30. By how much does
      the valve open, in mm? Compute it (Lua is a calculator).
    ]],
      try = "2 * 5 * 45/30",
      check = {value = 15, tol = 0.01},
      wrong = {"2 * 5", "10 * 30/45"},
      hint = {"The valve's travel is z = (l2/l1) y: multiply the 10 mm by 45/30.",
        "l2 = 45 mm is the valve's arm, l1 = 30 mm the tappet's: 10 * 45/30."},
      ok = "15 mm: z = (l2/l1) y holds exactly, even for large rocker angles."},
    {text = [[
      The paper derives the equation of motion with Lagrange's equations.
      camdyn writes it with this train's numbers. Read the B line: which
      member contributes most to B?
    ]],
      try = "train:explain()",
      hint = "Type train:explain() exactly.",
      ok = [[
        The valve: 0.2250 of 0.3494 kg. The lever ratio counts squared,
        m5 (l2/l1)². The lesson "derivation" goes through it step by step.]]},
    {text = [[
      Now run it. The cam turns at a constant 3000 rpm for two revolutions,
      and h keeps every quantity at every instant (a history).
    ]],
      try = "h = train:run{speed = 3000*rpm, revolutions = 2}",
      check = {global = "h", type = "history"},
      wrong = "train:run{speed = 3000*rpm, revolutions = 2}",
      hint = "Keep the result in the variable h: start the line with  h = ",
      ok = "The run took a millisecond or so: the simulation runs in C.",
      -- a run of the student's own: the steps after this one use it
      note = function(G)
        local w = G.h:info().speed
        if w and math.abs(w / G.camdyn.units.rpm - 3000) > 0.5 then
          return string.format("You ran at %s rpm, not 3000: the steps below use your run.", G.num(w / G.camdyn.units.rpm))
        end
      end},
    {text = [[
      Type h to see the history's summary: each channel's range, in
      engineering units, and whether the tappet stayed on the cam.
    ]],
      try = "h",
      check = {type = "history"},
      hint = "Type just h.",
      ok = function(G)
        local w = G.h:info().speed
        local at = w and (" at " .. G.num(w / G.camdyn.units.rpm) .. " rpm") or ""
        if G.h.contact_lost then
          return "valve.z goes from 0 to 15 mm, as computed. The contact force crosses\n"
            .. "zero" .. at .. ": the spring cannot hold the tappet on the cam."
        end
        return "valve.z goes from 0 to 15 mm, as computed. The contact force stays\n"
          .. "positive: the spring keeps the tappet on the cam" .. at .. "."
      end},
    {text = [[
      Ask for the largest valve lift. h:max returns the value (SI, so m)
      and when it happens; divide by mm to read it in mm.
    ]],
      try = [[h:max("valve.z") / mm]],
      check = {value = 15, tol = 1e-6},
      wrong = [[h:max("valve.z")]],
      hint = "That is in metres: divide by mm, as in  h:max(\"valve.z\") / mm",
      ok = "15 mm, at half a revolution (φ = 180°), the top of the disc."},
    {text = [[
      The spring's force at full lift is c (z + b): 30 kN/m × (15 + 8) mm.
      Check it against the run: the largest spring force, in N.
    ]],
      try = [[h:max("spring.force")]],
      check = {value = 690, tol = 0.5},
      wrong = [[h:min("spring.force")]],
      hint = "max, not min: the largest force is at the largest compression.",
      ok = "690 N = 30000 × 0.023. At the seat it is 30000 × 0.008 = 240 N."},
    {text = [[
      Plot the valve's lift and the spring force against the cam angle.
      (Tab completes names: type h:pl and press Tab.)
    ]],
      try = [[h:plot{"valve.z", "spring.force", x = "phi", unit = "mm", height = 8}]],
      check = {plot = "spring.force"},
      wrong = [[h:plot("valve.z")]],
      hint = "Name spring.force among the channels: h:plot{\"valve.z\", \"spring.force\"}",
      ok = [[
        The spring force is the lift shifted by the preload: the same
        curve, scaled by c. The eccentric cam gives a pure cosine.]]},
    {text = [[
      The contact force between cam and tappet must stay ≥ 0, or the
      tappet leaves the cam. What is its smallest value in your run h
      (at {{num(rpm_of(h))}} rpm), in N?
    ]],
      try = [[h:min("contact.force")]],
      -- the truth for the student's own speed: the contact force's formula
      -- (train:state) at every degree; an eccentric cam's least is at 0 or 180°
      check = {value = function(G)
        local w, least = G.h:info().speed, math.huge
        for d = 0, 359 do least = math.min(least, G.train:state(d * G.camdyn.units.deg, w)["contact.force"]) end
        return least
      end, tol = 0.5},
      wrong = [[h:max("contact.force")]],
      hint = "The smallest value: h:min(...)",
      ok = function(G)
        local v, t = G.h:min("contact.force")
        local phi = G.h:at(t).phi / G.camdyn.units.deg % 360
        return string.format("About %s N, at φ = %s°. Speed makes it smaller where the cam\n"
          .. "decelerates the follower; at some speed it reaches zero.", G.num(v, 3), G.num(phi, 3))
      end},
    {text = [[
      That speed is the jump speed: above it the spring cannot hold the
      tappet on the cam. camdyn finds it from the contact force's formula.
      Read it in rpm.
    ]],
      try = "train:jump_speed() / rpm",
      check = {value = 7347.2, tol = 1},
      wrong = "train:jump_speed()",
      hint = "jump_speed() answers in rad/s: divide by rpm.",
      ok = "About 7350 rpm. Let us see what happens above it."},
    {text = [[
      Run one revolution at 8000 rpm, above the jump speed, and look at
      the summary's last line.
    ]],
      try = "h8 = train:run{speed = 8000*rpm, revolutions = 1}",
      check = {type = "history", test = function(h)
        return h.contact_lost ~= nil, "contact held: run faster than the jump speed"
      end},
      wrong = "h8 = train:run{speed = 6000*rpm, revolutions = 1}",
      hint = "Use a speed above the jump speed, e.g. speed = 8000*rpm.",
      ok = "h8.contact_lost says when and where the contact force crossed zero."},
    {text = [[
      Type h8 and read the last line of its summary.
    ]],
      try = "h8",
      check = {type = "history", test = function(h)
        return h.contact_lost ~= nil, "that run kept contact: look at h8"
      end},
      wrong = "h",
      hint = "Type just h8.",
      ok = [[
        The contact force crosses zero at φ = 141.6°, before full lift,
        where the cam decelerates the follower. Beyond that instant the
        paper's rigid model is not physical: the valve floats.]]},
    {text = [[
      What if the spring were half as stiff? train:with makes a changed
      copy (train itself stays as it is). Make one called soft.
    ]],
      try = "soft = train:with{spring = {stiffness = 15e3}}",
      check = {global = "soft", type = "train", test = function(t)
        return t:params().spring.stiffness < 30e3, "that spring is not softer than 30e3 N/m"
      end},
      wrong = "soft = train:with{spring = {stiffness = 60e3}}",
      hint = "spring = {stiffness = 15e3} inside train:with{...}; keep the name soft.",
      ok = "The preload (8 mm) was kept: with{} changes only what you name."},
    {text = [[
      And its jump speed, in rpm?
    ]],
      try = "soft:jump_speed() / rpm",
      check = {value = 5193.5, tol = 1},
      wrong = "train:jump_speed() / rpm",
      hint = "Ask soft, not train: soft:jump_speed() / rpm",
      ok = [[
        About 5190 rpm instead of 7350: half the stiffness, a jump speed
        about 1/√2 as high, because the spring force that holds the
        follower on the cam grows with c and inertia grows with speed².]]},
  },
  finish = [[
    In a quarter of an hour you have read the paper's whole mechanism:
    its reduced mass, a kinematic run, the paper's measures (h:max, h:plot),
    the contact force and the jump speed, and a what-if copy.
    More: lesson("derivation") for the Lagrange derivation with numbers,
    lesson("laws") for cam motion laws and why jerk matters.
  ]],
}
