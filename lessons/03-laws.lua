-- Lesson 3: cam motion laws, why jerk matters, cam:check() and undercut.
-- About 12 minutes.
return {
  title = "Motion laws, jerk and undercut",
  minutes = 12,
  setup = [[
    -- a rise-dwell-return-dwell program with the given law: 8 mm in 110°
    function program(law, base)
      return camdyn.cam.segments{base_radius = base or 18*mm,
        follower = {kind = "roller", radius = 6*mm},
        {"rise", 110*deg, lift = 8*mm, law = law}, {"dwell", 40*deg},
        {"return", 110*deg, law = law}, {"dwell", 100*deg}}
    end
    -- a steep one: 20 mm in 60° on a 12 mm roller
    function steep(base)
      return camdyn.cam.segments{base_radius = base,
        follower = {kind = "roller", radius = 12*mm},
        {"rise", 60*deg, lift = 20*mm, law = "cycloidal"}, {"dwell", 60*deg},
        {"return", 60*deg}, {"dwell", 180*deg}}
    end
  ]],
  steps = {
    {text = [[
      A valve cam lifts, holds and returns: a rise, a dwell, a return and a
      dwell. The motion law says how the follower moves within a rise.
      I defined program(law): it builds an 8 mm rise over 110° of cam
      angle with the law you name, on a roller follower. camdyn.laws()
      lists the laws.
    ]],
      try = "camdyn.laws()",
      check = {type = "table"},
      hint = "Type camdyn.laws() as shown.",
      ok = "harmonic is the simplest: a half cosine."},
    {text = [[
      Build the program with the harmonic law and keep it as harm.
    ]],
      try = [[harm = program("harmonic")]],
      check = {global = "harm", type = "cam"},
      wrong = [[program("harmonic")]],
      hint = "Keep the cam: start the line with  harm = ",
      ok = "Type harm to see its summary, if you like."},
    {text = [[
      Draw its s-v-a-j diagram at 3000 rpm: lift, velocity, acceleration
      and jerk against the cam angle. Look at the acceleration where the
      rise meets the dwells.
    ]],
      try = "harm:svaj{speed = 3000*rpm}:plot()",
      check = {plot = true},
      hint = "Copy the command: harm:svaj{speed = 3000*rpm}:plot()",
      ok = [[
        The acceleration jumps from 0 to its peak at the start of the
        rise: a step. The jerk, its derivative, is infinite there.]]},
    {text = [[
      cam:check() finds such jumps (and the pressure angle, curvature and
      undercut). Does the harmonic program violate the fundamental law of
      cam design (infinite jerk)? Ask for check().infinite_jerk.
    ]],
      try = "harm:check().infinite_jerk",
      check = {type = "boolean", test = function(v) return v == true, "that should be true" end},
      wrong = "#harm:check().jumps == 0",
      hint = "harm:check() is a table; its field infinite_jerk answers.",
      ok = [[
        true: four acceleration jumps (start and end of rise and return).
        The follower gets a hammer blow there, and the spring surges.]]},
    {text = [[
      The cycloidal law starts and ends with zero acceleration. Build it
      as cyc and check it the same way.
    ]],
      try = [[cyc = program("cycloidal")]],
      check = {global = "cyc", type = "cam", test = function(c)
        return not c:check().infinite_jerk, "that cam still has acceleration jumps"
      end},
      wrong = [[cyc = program("harmonic")]],
      hint = "program(\"cycloidal\"), kept as cyc.",
      ok = "cyc:check().jumps is empty: finite jerk everywhere."},
    {text = [[
      The price: a higher peak acceleration. What is the cycloidal cam's
      largest follower acceleration at 3000 rpm, in m/s²?
    ]],
      try = [[cyc:svaj{speed = 3000*rpm}:max("a")]],
      check = {value = 1345.95, tol = 1},
      wrong = [[harm:svaj{speed = 3000*rpm}:max("a")]],
      hint = "Ask cyc, not harm: cyc:svaj{speed = 3000*rpm}:max(\"a\")",
      ok = [[
        1346 m/s² against the harmonic's 1057: 27 % more. The peak
        factors say the same: camdyn.law("cycloidal"):peaks() gives
        Cv = 2, Ca = 2π, Cj = 4π² (harmonic: 1.57, 4.93, and jumps).]]},
    {text = [[
      A smaller base circle makes a compact cam but steepens the profile.
      Build the same cycloidal program on a 4 mm base circle as small.
    ]],
      try = [[small = program("cycloidal", 4*mm)]],
      check = {global = "small", type = "cam", test = function(c)
        return c:info().base_radius < 6e-3, "that base circle is not small: use 4*mm"
      end},
      wrong = [[small = program("cycloidal")]],
      hint = "program's second argument is the base radius: program(\"cycloidal\", 4*mm)",
      ok = "Now look at its geometry with small:check()."},
    {text = [[
      Read its largest pressure angle in degrees: the angle between the
      contact force and the follower's motion. Above about 30° a
      translating follower starts to jam in its guide.
    ]],
      try = "small:check().max_pressure_angle / deg",
      check = {test = function(v)
        return type(v) == "number" and v > 30 and v < 40, "that is not the pressure angle in degrees"
      end},
      wrong = "small:check().max_pressure_angle",
      hint = "It is in rad: divide by deg.",
      ok = [[
        About 32°, over the limit; on the 18 mm base circle it is 17°.]]},
    {text = [[
      Steeper still: I defined steep(base), a 20 mm rise in only 60° on a
      12 mm roller. On a 4 mm base circle the roller cannot follow the
      profile: the cam is undercut. Ask cam:check() whether it is.
    ]],
      try = "steep(4*mm):check().undercut",
      check = {test = function(v) return v == true, "that should say true" end},
      wrong = "steep(25*mm):check().undercut",
      hint = "steep(4*mm):check() is a table; its field undercut answers.",
      ok = [[
        true: where the pitch curve bends tighter than the roller's
        radius, the cutter would remove the profile itself (see
        steep(4*mm):check().undercut_from / deg).]]},
    {text = [[
      The cure is a larger base circle. Find one that is not undercut:
      type steep(R):check().undercut with a radius R of your choice.
    ]],
      try = "steep(25*mm):check().undercut",
      check = {test = function(v, r)
        return v == false and r.chunk:find("steep") ~= nil, "still undercut: try a larger base radius"
      end},
      wrong = "steep(4*mm):check().undercut",
      hint = "A base radius of 20 or 25 mm does it: steep(25*mm):check().undercut",
      ok = [[
        A larger base circle flattens the pitch curve: no undercut, and a
        smaller pressure angle too (steep(25*mm):check().max_pressure_angle).]]},
  },
  finish = [[
    Motion laws trade peak acceleration for smoothness; a jump in
    acceleration (infinite jerk) is what cam:check() reports first.
    The tutorial (docs/tutorial.md) compares all the laws in one table.
  ]],
}
