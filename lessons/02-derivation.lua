-- Lesson 2: the paper's Lagrange derivation, checked by hand with the
-- train's numbers. About 12 minutes.
return {
  title = "Derivation by hand: B, N, jump speed",
  minutes = 12,
  setup = [[
    cam = camdyn.cam.eccentric{radius = 20*mm, eccentricity = 5*mm, follower = "flat"}
    train = camdyn.valvetrain{cam = cam, cam_inertia = 1.0e-3, tappet_mass = 0.080,
      rocker = {inertia = 4.0e-5, l1 = 30*mm, l2 = 45*mm}, valve_mass = 0.100,
      spring = {stiffness = 30e3, preload = 8*mm}}
  ]],
  steps = {
    {text = [[
      The paper writes the kinetic energy of cam, tappet, rocker and valve
      with one coordinate, φ, and finds Ek = ½ φ'² (A + B y'²). Lagrange's
      equation then gives the equation of motion. camdyn walks through it
      in six steps with this train's numbers (train:explain{steps = true}
      shows them all). Read the first, the kinetic energy:
    ]],
      try = "train:explain{step = 1}",
      hint = "Type it as shown: train:explain{step = 1}",
      ok = "Each step names the paper's equations it restates."},
    {text = [[
      Step 2 gathers the masses into A (the cam) and B (everything the cam
      lifts, reduced to the tappet):
    ]],
      try = "train:explain{step = 2}",
      hint = "train:explain{step = 2}",
      ok = "The next task: compute B yourself."},
    {text = [[
      Compute B yourself: B = m3 + I40/l1² + m5 (l2/l1)², with m3 = 0.080
      kg, I40 = 4.0e-5 kg m², l1 = 30 mm, l2 = 45 mm, m5 = 0.100 kg.
      (Write 30*mm for l1: the units keep you in SI.)
    ]],
      try = "0.080 + 4.0e-5/(30*mm)^2 + 0.100*(45/30)^2",
      check = {value = 0.349444, tol = 1e-4},
      wrong = {"0.080 + 4.0e-5/30^2 + 0.100*(45/30)^2", "0.080 + 4.0e-5/(30*mm)^2 + 0.100*45/30"},
      hint = {"Lengths in metres: l1 = 30*mm, not 30.", "The lever ratio is squared: (45/30)^2."},
      ok = "0.3494 kg: the same as train:terms().B."},
    {text = [[
      The valve's share: m5 (l2/l1)² is 0.225 kg of B. What fraction of
      B is that?
    ]],
      try = "0.225 / 0.3494",
      check = {value = 0.644, tol = 0.005},
      wrong = "0.100 / 0.3494",
      hint = "Divide the valve's reduced mass, 0.225, by B.",
      ok = [[
        64 %: a light valve at the end of a long arm costs more than a
        heavy tappet. That is why engines use short rocker ratios or none.]]},
    {text = [[
      Steps 3 to 5 give the equation of motion; step 6 the contact force
      between cam and tappet, with one instant worked by hand. Read it:
    ]],
      try = "train:explain{step = 6}",
      hint = "train:explain{step = 6}",
      ok = "Now an instant of your own."},
    {text = [[
      The contact force is N = B ÿ + G3 − (l2/l1)(G5 − c (z + b)), with
      ÿ = y'' φ'² at constant speed. At φ = 180° (full lift) the disc has
      y'' = −e = −5 mm, z = 15 mm. At 3000 rpm, with G3 = 0.7848 N and
      G5 = 0.981 N, compute N.
    ]],
      try = "0.3494*(-5*mm)*(3000*rpm)^2 + 0.7848 - 1.5*(0.981 - 30e3*(15*mm + 8*mm))",
      check = {value = 861.87, tol = 0.2},
      wrong = "0.3494*(-5*mm)*3000^2 + 0.7848 - 1.5*(0.981 - 30e3*(15*mm + 8*mm))",
      hint = {"Speeds in rad/s: write (3000*rpm)^2, not 3000^2.",
        "All four terms: B y'' ω², + G3, − 1.5 × (G5 − c (z + b))."},
      ok = [[
        About 862 N: the spring pushes with 690 N through a ratio of 1.5
        (1035 N at the tappet) and inertia takes 172 N of it away.]]},
    {text = [[
      Check your number against the model: train:state(phi, omega) gives
      every channel at one state, no run needed.
    ]],
      try = [[train:state(180*deg, 3000*rpm)["contact.force"] ]],
      check = {value = 861.87, tol = 0.2},
      wrong = [[train:state(180, 3000)["contact.force"] ]],
      hint = "Angles and speeds in SI: 180*deg and 3000*rpm.",
      ok = "The same (your 0.3494 and 0.7848 were rounded)."},
    {text = [[
      N becomes zero when inertia takes all of the spring's force: at
      φ = 180°, N = −B e ω² + L with L = G3 − 1.5 (G5 − c (15 mm + 8 mm)).
      Solve N = 0 for ω and give it in rpm:  ω = √(L / (B e)).
    ]],
      try = "math.sqrt((0.7848 - 1.5*(0.981 - 30e3*23*mm)) / (0.3494*5*mm)) / rpm",
      check = {value = 7347.2, tol = 2},
      wrong = "math.sqrt((0.7848 - 1.5*(0.981 - 30e3*23*mm)) / (0.3494*5*mm))",
      hint = "That is in rad/s; divide by rpm to read it in rpm.",
      ok = "About 7347 rpm."},
    {text = [[
      camdyn finds the same number by searching the whole revolution for
      the speed where N first reaches zero:
    ]],
      try = "train:jump_speed() / rpm",
      check = {value = 7347.2, tol = 1},
      wrong = "train:jump_speed()",
      hint = "Divide by rpm.",
      ok = [[
        The jump happens at full lift, where the disc decelerates the
        follower most and the formula is exact.]]},
    {text = [[
      For slides: the same steps as LaTeX, one beamer frame a step. Write
      them to a file you can \input in a beamer document.
    ]],
      try = [[train:explain{steps = true, format = "latex", file = "derivation.tex"}]],
      check = {type = "string", test = function(path)
        local f = io.open(path)
        local text = f and f:read("a") or ""
        if f then f:close() end
        return text:find("\\begin{frame}", 1, true) ~= nil, "no LaTeX file was written"
      end},
      wrong = [[train:explain{steps = true, text = true}]],
      hint = "format = \"latex\" makes LaTeX, file = \"derivation.tex\" writes it.",
      ok = "derivation.tex holds six frames with this train's numbers."},
  },
  finish = [[
    You computed the paper's reduced mass, the contact force at full lift
    and the jump speed by hand, and camdyn agreed. Next: lesson("laws").
  ]],
}
