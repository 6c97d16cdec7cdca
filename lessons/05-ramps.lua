-- Lesson 5: ramps and lash. Why valve cams begin and end on a ramp: the lash
-- closes on it at a low, known velocity, so the valve seats gently. A ramp
-- in a segment program, cam:check's report of where the lash is taken up,
-- the seating velocity with and without the ramp on the compliant train,
-- and the ramp's velocity as the designer's knob. About 15 minutes.
return {
  title = "Ramps and lash",
  minutes = 15,
  setup = [[
    function valve_train(cam)
      return camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
        rocker = {inertia = 4.0e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.100,
        spring = {stiffness = 30e3, preload = 8*mm}}
    end
    function lobe(...) return camdyn.cam.segments{base_radius = 15*mm, ...} end
    rise = {"rise", 120*deg, lift = 10*mm, law = "poly4567"}
    fall = {"return", 120*deg, law = "poly4567"}
    bare = lobe(rise, fall, {"dwell", 120*deg})
  ]],
  steps = {
    {text = [[
      A rocker with lash leaves a gap between its tip and the valve: the
      cam must lift the tappet by the lash before the valve moves, and the
      rocker hits the valve when the gap closes. Lesson 4 showed the knock
      this makes on a disc cam. Here the cam is bare: a 10 mm poly4567
      lobe, 120° up (rise) and 120° down (fall), on the paper's train
      (valve_train(cam) builds it; the rocker ratio is 1.5). lobe(...)
      builds a program of the segments given.
    ]]},
    {text = [[
      Build the compliant train of the bare cam with 0.2 mm of lash at the
      valve and keep it as c0.
    ]],
      try = "c0 = valve_train(bare):compliant{link = {lash = 0.2*mm}}",
      check = {global = "c0", test = function(v)
        local ok, k = pcall(v.terms, v)
        if not ok then return false, "that is not a compliant train" end
        if math.abs(k.lash - 0.2e-3) > 1e-9 then
          return false, string.format("that lash is %g mm: use 0.2*mm", k.lash * 1e3)
        end
        return true
      end},
      wrong = "c0 = valve_train(bare):compliant{link = {lash = 0.2}}",
      hint = "Lengths are in metres: link = {lash = 0.2*mm}",
      ok = "The rigid jump speed of this train is 3828 rpm."},
    {text = [[
      How hard does the valve land at 3000 rpm, below the jump speed? Run
      c0 for two revolutions and ask its seating_velocity (m/s).
    ]],
      try = [[c0:run{speed = 3000*rpm, revolutions = 2}:measure("seating_velocity")]],
      check = {value = 0.7567, tol = 0.005},
      wrong = [[c0:run{speed = 3000*rpm, revolutions = 2}:max("valve.v")]],
      hint = [[:measure("seating_velocity") after the run]],
      ok = [[
        0.76 m/s: the valve meets the seat while the flank still comes down
        at speed, where the lift is the lash.]]},
    {text = [[
      Now the remedy: a ramp. {"ramp", beta, height = h, velocity = v}
      right before a rise is an opening ramp, right after a return a
      closing one, its mirror image. Keep as r a ramp of 30° rising 0.3 mm
      and meeting the flank at 0.012 mm per degree of cam.
    ]],
      try = [[r = {"ramp", 30*deg, height = 0.3*mm, velocity = 0.012*mm/deg}]],
      check = {global = "r", test = function(v)
        if type(v) ~= "table" or v[1] ~= "ramp" then return false, "a ramp is a table {\"ramp\", beta, ...}" end
        if math.abs((v.velocity or 0) - 0.012e-3 * 180 / math.pi) > 1e-12 then
          return false, "its velocity is 0.012*mm/deg"
        end
        return true
      end},
      wrong = [[r = {"ramp", 30*deg, height = 0.3*mm, velocity = 0.012}]],
      hint = "Units: velocity = 0.012*mm/deg (lift per cam angle)",
      ok = "A constant-velocity ramp: its speed builds up, then stays."},
    {text = [[
      Put one ramp each side of the same flank: lobe(r, rise, fall, r, ...)
      and a 60° dwell to close the revolution (30 + 120 + 120 + 30 + 60 =
      360). Keep it as ramped.
    ]],
      try = [[ramped = lobe(r, rise, fall, r, {"dwell", 60*deg})]],
      check = {global = "ramped", test = function(v)
        local ok, rep = pcall(v.check, v)
        if not ok then return false, "that is not a cam" end
        if not rep.ramps or #rep.ramps ~= 2 then return false, "it needs two ramps, one each side of the flank" end
        return true
      end},
      wrong = [[ramped = lobe(r, rise, fall, {"dwell", 90*deg})]],
      hint = {"Two ramps, one before the rise, one after the return.",
        [[ramped = lobe(r, rise, fall, r, {"dwell", 60*deg})]]},
      ok = "The flank now starts at the ramp's velocity: no jump where they meet."},
    {text = [[
      Ask the cam where its ramp takes the lash up. cam:check takes the
      lash at the tappet (the valve's 0.2 mm over the ratio 1.5) and a speed.
    ]],
      try = "ramped:check{lash = 0.2*mm/1.5, speed = 3000*rpm}",
      check = function(r)
        local v = r.value
        return type(v) == "table" and v.ramps ~= nil and v.ramps[1].lash_at ~= nil,
          "give lash (and speed) in the option table"
      end,
      wrong = "ramped:check()",
      hint = "ramped:check{lash = 0.2*mm/1.5, speed = 3000*rpm}",
      ok = [[
        The opening ramp takes up the 0.133 mm at 16.1°, 0.216 m/s at
        3000 rpm: the closing ramp gives it back at the same speed.]]},
    {text = [[
      At the valve that speed is the ratio times it. Compute 1.5 times the
      ramp's velocity times the cam speed, in m/s.
    ]],
      try = "1.5 * 0.012*mm/deg * 3000*rpm",
      check = {value = 0.324, tol = 0.002},
      wrong = "0.012*mm/deg * 3000*rpm",
      hint = {"At the valve: multiply by the rocker ratio 1.5.", "1.5 * 0.012*mm/deg * 3000*rpm"},
      ok = "0.324 m/s: the speed the ramp promises the valve will seat at."},
    {text = [[
      Does it keep that promise? Build the ramped train with the same
      lash and keep it as c1.
    ]],
      try = "c1 = valve_train(ramped):compliant{link = {lash = 0.2*mm}}",
      check = {global = "c1", test = function(v)
        local ok, k = pcall(v.terms, v)
        if not ok then return false, "that is not a compliant train" end
        if not v:train():cam():check().ramps then return false, "that train's cam has no ramps: use ramped" end
        return math.abs(k.lash - 0.2e-3) < 1e-9, "give it 0.2*mm of lash"
      end},
      wrong = "c1 = valve_train(bare):compliant{link = {lash = 0.2*mm}}",
      hint = "Build it on ramped: valve_train(ramped):compliant{...}",
      ok = "Now run it."},
    {text = [[
      Run c1 at 3000 rpm for two revolutions and ask its seating_velocity.
    ]],
      try = [[c1:run{speed = 3000*rpm, revolutions = 2}:measure("seating_velocity")]],
      check = {value = 0.3264, tol = 0.003},
      wrong = [[c0:run{speed = 3000*rpm, revolutions = 2}:measure("seating_velocity")]],
      hint = "Run c1, the ramped train, not c0.",
      ok = [[
        0.326 m/s against the promised 0.324, and 2.3 times gentler than
        the bare cam's 0.757.]]},
    {text = [[
      The ramp's height must be more than the lash at the tappet. How much
      lash at the valve does a 0.3 mm ramp cover (the ratio is 1.5)?
    ]],
      try = "0.3*mm * 1.5 / mm",
      check = {value = 0.45, tol = 0.001},
      wrong = "0.3*mm / 1.5 / mm",
      hint = {"The valve moves 1.5 times the tappet.", "0.3*mm * 1.5 / mm"},
      ok = [[
        0.45 mm: a valve lash above that closes on the flank, at flank speed
        (cam:check says "on the flank"). Ramps are made higher than the
        largest lash a worn engine reaches.]]},
  },
  finish = [[
    A ramp takes the lash up at a velocity the designer picks, and the valve
    seats at the ratio times it: the seating speed no longer grows with the
    flank. The tutorial's step 11 and examples/ramps.lua sweep the ramp's
    velocity; the design side also gives valve timing (cam:timing), cams
    designed for one speed (camdyn.cam.polydyne) and camdyn.optimize.
  ]],
}
