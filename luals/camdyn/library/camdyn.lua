---@meta camdyn
-- camdyn for the Lua language server (LuaLS, lua-language-server): the
-- camdyn module's functions, their option tables and what they return, for an
-- editor's completion, hover and checks. Not code: camdyn is written in C and
-- lua/. docs/reference.md is the reference; tests/lua/test_luals_meta.lua holds
-- this file against it and against the options camdyn accepts, both ways.
-- SI units throughout; every number says its unit in brackets: [m], [rad/s].
-- docs/guide.md says how to point an editor at it.

---------------------------------------------------------------- camdyn

---@class camdyn.lib
---@field version string camdyn's version, e.g. "0.1.0"
---@field units camdyn.Units the conversion factors to SI: multiply to convert in (`8*mm`), divide to convert out (`w / rpm`)
---@field cam camdyn.cams the cam profiles: eccentric, segments, table, fn
---@field lesson camdyn.lessons the guided lessons (the program's global `lesson`)
local camdyn = {}

---@class camdyn.Units
---@field m number one metre [m]
---@field cm number one centimetre [m]
---@field mm number one millimetre [m]
---@field um number one micrometre [m]
---@field rad number one radian [rad]
---@field deg number one degree [rad]
---@field rev number one revolution, 2π [rad]
---@field s number one second [s]
---@field ms number one millisecond [s]
---@field us number one microsecond [s]
---@field rpm number one revolution a minute [rad/s]
---@field hz number one revolution a second [rad/s]
---@field kg number one kilogram [kg]
---@field gram number one gram [kg]
---@field g number one gram [kg]
---@field N number one newton [N]
---@field kN number one kilonewton [N]
---@field Nm number one newton metre [N m]
---@field Nmm number one newton millimetre [N m]
---@field N_per_mm number one newton a millimetre [N/m]
---@field kN_per_m number one kilonewton a metre [N/m]
---@field g0 number standard gravity, 9.80665 [m/s²]

---The guide (no argument), or the entry of docs/ for a function, an object or a keyword: `help(h)`, `help("jump_speed")`.
---@param x? any a function, an object, a table or a keyword
function camdyn.help(x) end

---------------------------------------------------------------- laws

---@alias camdyn.LawName "harmonic"|"cycloidal"|"modtrap"|"modsine"|"poly345"|"poly4567"|"poly456789"|"poly"

---A normalized motion law s(u), u in [0, 1], s(0) = 0, s(1) = 1; `camdyn.law("poly", {s0, v0, a0, j0, q0}, {s1, v1, a1, j1, q1})` builds Norton's polynomial from boundary conditions.
---@param name camdyn.LawName
---@param start? number[] for "poly": 1 to 5 conditions at u = 0 (lift, velocity, acceleration, jerk, fourth derivative) [ratio]
---@param finish? number[] for "poly": 1 to 5 conditions at u = 1 [ratio]
---@return camdyn.Law
function camdyn.law(name, start, finish) end

---The names of the named laws.
---@return string[]
function camdyn.laws() end

---@class camdyn.Law
local Law = {}

---s, s', s'', s''' at u (derivatives with respect to u).
---@param u number the normalized rise, 0 to 1 [ratio]
---@return number s the normalized lift [ratio]
---@return number s1 ds/du [ratio]
---@return number s2 d²s/du² [ratio]
---@return number s3 d³s/du³ [ratio]
function Law:eval(u) end

---The peak factors Cv, Ca, Cj: the largest |s'|, |s''|, |s'''|.
---@return number Cv [ratio]
---@return number Ca [ratio]
---@return number Cj [ratio]
function Law:peaks() end

---The law's name.
---@return string
function Law:name() end

---A polynomial law's coefficients {a0, a1, ...} of s = Σ a_k u^k; nil for the others.
---@return number[]|nil
function Law:coefficients() end

---------------------------------------------------------------- cams

---@class camdyn.cams
camdyn.cam = {}

---@alias camdyn.FollowerKind "flat"|"knife"|"roller"|"oscillating"
---@alias camdyn.Follower camdyn.FollowerKind|camdyn.FollowerOptions

---@class (exact) camdyn.FollowerOptions
---@field kind? camdyn.FollowerKind "flat" (default), "knife", "roller" or "oscillating"
---@field radius? number the roller's radius (0: a knife tip) [m]
---@field offset? number the follower's line of motion off the shaft, x = offset [m]
---@field pivot? number[] an oscillating follower's pivot {x, y} in the ground frame [m]
---@field arm? number an oscillating follower's arm length [m]
---@field width? number the follower's face width, for contact stresses [m]
---@field E? number Young's modulus of follower and cam, default 210e9 [Pa]
---@field nu? number Poisson's ratio, default 0.3 [ratio]

---@class (exact) camdyn.EccentricOptions
---@field radius number the disc's radius R [m]
---@field eccentricity number its centre's distance e from the shaft, 0 < e < R [m]
---@field follower? camdyn.Follower default "flat"

---The paper's circular cam: base radius R − e, lift 2e.
---@param opts camdyn.EccentricOptions
---@return camdyn.Cam
function camdyn.cam.eccentric(opts) end

---@alias camdyn.SegmentKind "rise"|"dwell"|"return"|"ramp"
---@alias camdyn.RampLaw "constant_velocity"|"cosine"|"poly"

---{"rise", beta, lift = h, law = "cycloidal"}, {"dwell", beta}, {"return", beta [, lift = h]},
---{"ramp", beta, height = h, velocity = v, law = "constant_velocity"} right before a rise or after a return.
---@class (exact) camdyn.Segment
---@field [1] camdyn.SegmentKind
---@field [2] number the segment's angle beta [rad]
---@field lift? number a rise's lift (above its ramp), a return's fall (default: all the lift) [m]
---@field law? camdyn.LawName|camdyn.Law|camdyn.RampLaw default "cycloidal" ("constant_velocity" for a ramp)
---@field height? number a ramp's height above the base circle [m]
---@field velocity? number a ramp's velocity where it meets the flank, lift per cam angle [m/rad]

---@class (exact) camdyn.SegmentsOptions
---@field base_radius number the base circle's radius Rb [m]
---@field follower? camdyn.Follower default "flat"
---@field [integer] camdyn.Segment the segments, their angles adding up to 2π

---A rise–dwell–return program.
---@param opts camdyn.SegmentsOptions
---@return camdyn.Cam
function camdyn.cam.segments(opts) end

---@class (exact) camdyn.TableOptions
---@field angle number[]|string|number the angles [rad], strictly increasing; with `file`, their column's unit ("deg", "rad" or a factor to SI)
---@field lift number[]|string|number the lift at each angle [m]; with `file`, its column's unit ("mm", "m", "cm", "um", "in" or a factor)
---@field base_radius number the base circle's radius Rb [m]
---@field follower? camdyn.Follower default "flat"
---@field file? string read the points from this text file (CSV, tabs or spaces; a header or none; # comments)
---@field columns? (integer|string)[] the file's two columns, by number or by the header's names, default {1, 2}

---Measured lift through a periodic cubic spline (the points given, or read from a file).
---@param opts camdyn.TableOptions
---@return camdyn.Cam
function camdyn.cam.table(opts) end

---@class (exact) camdyn.FnOptions
---@field lift fun(phi: number): number the lift [m] at the cam angle phi [rad], sampled once
---@field samples? integer the angles sampled, 16 to 1000000, default 720 [count]
---@field base_radius number the base circle's radius Rb [m]
---@field follower? camdyn.Follower default "flat"

---Any Lua function of phi, sampled once into a periodic spline.
---@param opts camdyn.FnOptions
---@return camdyn.Cam
function camdyn.cam.fn(opts) end

---@class camdyn.Cam
local Cam = {}

---y, y', y'', y''' at phi.
---@param phi number the cam angle [rad]
---@return number y the lift [m]
---@return number y1 dy/dφ [m/rad]
---@return number y2 d²y/dφ² [m/rad²]
---@return number y3 d³y/dφ³ [m/rad³]
function Cam:eval(phi) end

---The pressure angle at phi, signed.
---@param phi number the cam angle [rad]
---@return number angle [rad]
function Cam:pressure_angle(phi) end

---The working surface's radius of curvature at the contact, negative where concave.
---@param phi number the cam angle [rad]
---@return number radius [m]
function Cam:curvature_radius(phi) end

---n points {x, y} of the working surface in the cam's frame.
---@param n? integer default 360 [count]
---@return number[][] points each {x, y} [m]
function Cam:surface(n) end

---Writes the surface as CSV (phi [rad], x [m], y [m]), atomically; returns the path.
---@param path string
---@param n? integer default 360 [count]
---@return string path
function Cam:write_profile(path, n) end

---@class (exact) camdyn.CheckOptions
---@field lash? number the lash at the follower, for where each ramp takes it up [m]
---@field speed? number the cam's speed, for the speed the lash closes at [rad/s]

---The cam's geometry over the revolution: pressure angle, curvature, undercut, jumps, ramps.
---@param opts? camdyn.CheckOptions
---@return camdyn.CamCheck
function Cam:check(opts) end

---@class camdyn.CamCheck
---@field max_pressure_angle number [rad]
---@field max_pressure_angle_at number [rad]
---@field min_curvature_radius number the smallest convex radius outside undercuts [m]
---@field min_curvature_radius_at number [rad]
---@field concave boolean
---@field min_concave_radius? number [m]
---@field min_concave_radius_at? number [rad]
---@field undercut boolean the follower cannot follow the profile
---@field undercut_from? number the first undercut stretch's start [rad]
---@field undercut_to? number its end [rad]
---@field undercut_intervals {from: number, to: number}[] every undercut stretch, angles in rad
---@field concave_intervals {from: number, to: number, min_radius: number, min_radius_at: number}[] every concave stretch, angles in rad, radii in m
---@field max_lift number the largest lift (an oscillating follower's swing in rad) [m]
---@field max_lift_at number [rad]
---@field face_width? number a flat face's minimum width [m]
---@field face_min? number [m]
---@field face_max? number [m]
---@field jumps {angle: number, what: string, left: number, right: number}[] lift, velocity or acceleration jumps at segment boundaries
---@field infinite_jerk boolean a jump exists
---@field ramps? camdyn.Ramp[] a program's ramps
---@field note? string

---@class camdyn.Ramp
---@field segment integer the ramp's segment [count]
---@field kind "opening"|"closing"
---@field law camdyn.RampLaw
---@field from number [rad]
---@field to number [rad]
---@field height number [m]
---@field velocity number [m/rad]
---@field lash_at? number where the lift reaches the lash (cam:check{lash = l}) [rad]
---@field lash_velocity? number y' there [m/rad]
---@field lash_on_ramp? boolean false when the lash closes on the flank
---@field meet_speed? number y' ω there, with `speed` [m/s]

---@class (exact) camdyn.SvajOptions
---@field speed number the cam's constant speed [rad/s]
---@field samples? integer intervals over the revolution, default 720 [count]

---Lift, velocity, acceleration and jerk in time over one revolution: channels t, phi, s, v, a, j.
---@param opts camdyn.SvajOptions
---@return camdyn.Series
function Cam:svaj(opts) end

---@class (exact) camdyn.DrawOptions
---@field phi? number the cam angle drawn, default 0 [rad]
---@field width? integer default the terminal's, up to 80 (SVG: pixels) [characters or pixels]
---@field height? integer [rows or pixels]
---@field ascii? boolean plain ASCII instead of Unicode braille
---@field text? boolean return the drawing instead of printing it
---@field file? string write SVG to this file instead
---@field title? string
---@field colour? boolean colour (default: on a terminal, NO_COLOR unset)

---Draws the working surface and base circle in the terminal, or as SVG (`file`).
---@param opts? camdyn.DrawOptions
---@return string|nil text the drawing with `text = true`, the path with `file`
function Cam:plot(opts) end

---@class camdyn.CamInfo
---@field kind "eccentric"|"segments"|"spline"
---@field base_radius number [m]
---@field max_lift number [m]
---@field follower camdyn.FollowerOptions
---@field radius? number an eccentric disc's radius [m]
---@field eccentricity? number [m]
---@field segments? table[] a program's segments
---@field points? integer a spline's points [count]

---The cam's description.
---@return camdyn.CamInfo
function Cam:info() end

---The table the cam was built from.
---@return table
function Cam:params() end

---@class (exact) camdyn.TimingOptions
---@field check? number the check lift the timing is measured at, default 0 (the base circle) [m]
---@field four_stroke? boolean crank angles twice the cam's (default true)
---@field tdc? number the cam angle at the cycle's top dead centre: crank angles measured from it [rad]

---@class (exact) camdyn.ValveTimingOptions
---@field check? number the check lift at the valve, default 0 [m]
---@field lash? number the lash at the valve (a compliant train: its link.lash) [m]
---@field four_stroke? boolean crank angles twice the cam's (default true)
---@field tdc? number the cam angle at top dead centre [rad]

---@class camdyn.Timing
---@field open number where the lift rises through the check lift [rad]
---@field close number where it falls back through it [rad]
---@field duration number from opening to closing, with the rotation [rad]
---@field centre number the lobe's centre [rad]
---@field max_lift number [m]
---@field max_lift_at number [rad]
---@field open_velocity number y' at opening [m/rad]
---@field close_velocity number y' at closing [m/rad]
---@field open_ca number in crank angle [rad]
---@field close_ca number [rad]
---@field duration_ca number [rad]
---@field centre_ca number [rad]
---@field max_lift_at_ca number [rad]
---@field crank_factor number crank angle per cam angle (2 in a four-stroke engine) [ratio]
---@field check number the check lift [m]

---Valve timing as engines quote it, at a check lift.
---@param opts? camdyn.TimingOptions
---@return camdyn.Timing
function Cam:timing(opts) end

---@class camdyn.Overlap
---@field overlap number the crank angle while both valves are open above the check lift [rad]
---@field overlap_cam number the same in cam angle [rad]
---@field separation number the lobe separation angle, exhaust centre to intake centre [rad]
---@field check number [m]
---@field intake camdyn.Timing
---@field exhaust camdyn.Timing

---Two cams (or trains, timed at the valve) on one crank: their overlap and lobe separation.
---@param intake camdyn.Cam|camdyn.Train|camdyn.Compliant
---@param exhaust camdyn.Cam|camdyn.Train|camdyn.Compliant
---@param opts? camdyn.TimingOptions
---@return camdyn.Overlap
function camdyn.overlap(intake, exhaust, opts) end

---@class (exact) camdyn.PolydyneOptions
---@field train camdyn.Compliant|camdyn.Train the train it is designed for (its link, lash, valve mass, spring, ratio)
---@field speed number the design speed [rad/s]
---@field valve camdyn.Segment[]|camdyn.Cam the valve's wanted lift z_w(φ), a program at the valve; laws "poly456789" (the cam's acceleration continuous) or "poly4567" (it jumps where the valve lifts off)
---@field take_up? number the dwell taken to take up the lash and the link's deflection, default 30° [rad]

---@class camdyn.PolydyneDesign
---@field train camdyn.Compliant the compliant train on the new cam
---@field valve camdyn.Cam the wanted valve lift as a cam
---@field deviation fun(h: camdyn.History): number, number the largest |z − z_w| of a run (m) and where (rad)
---@field take_up_lift number y0, the lift that takes up lash and deflection [m]
---@field take_up number [rad]
---@field speed number [rad/s]
---@field link number the link's stiffness [N/m]
---@field lash number [m]
---@field ratio number l2/l1 [ratio]

---A cam designed for one speed (polydyne): at `speed` the valve follows `valve` despite the elastic link.
---@param opts camdyn.PolydyneOptions
---@return camdyn.Cam cam
---@return camdyn.PolydyneDesign design
function camdyn.cam.polydyne(opts) end

---The largest |z − z_w| of a run's valve.z from a wanted valve lift, and where.
---@param h camdyn.History
---@param valve camdyn.Cam a cam whose lift is the valve's
---@return number deviation [m]
---@return number phi [rad]
function camdyn.deviation(h, valve) end

---------------------------------------------------------------- trains

---@class (exact) camdyn.RockerOptions
---@field inertia? number I40, the rocker's inertia about O4, default 0 [kg m²]
---@field l1 number the arm at the tappet [m]
---@field l2 number the arm at the valve [m]
---@field small_angle? boolean the paper's ψ' = y' φ'/l1 (true, default) or the exact ψ' = y' φ'/(l1 cos ψ)

---@class (exact) camdyn.SpringOptions
---@field stiffness number c [N/m]
---@field preload? number b, the compression at zero lift, default 0 [m]

---@class (exact) camdyn.ValvetrainOptions
---@field cam camdyn.Cam y(φ)
---@field cam_inertia? number I20, default 0 [kg m²]
---@field tappet_mass? number m3, default 0 [kg]
---@field rocker camdyn.RockerOptions
---@field valve_mass? number m5, default 0 [kg]
---@field spring camdyn.SpringOptions
---@field gas_force? number|fun(phi: number): number F on the valve, a number or a function of the cam angle [N]
---@field gravity? number g, default 9.81 [m/s²]
---@field lash? number valve lash at the valve: its lift is max(0, (l2/l1) y − lash), default 0 [m]

---The paper's one-degree-of-freedom cam–tappet–rocker–valve mechanism.
---@param opts camdyn.ValvetrainOptions
---@return camdyn.Train
function camdyn.valvetrain(opts) end

---@alias camdyn.Method "rk8pd"|"rkf45"|"rkck"|"msadams"|"msbdf"|"rk4"

---@class (exact) camdyn.Motor
---@field stall number the torque at rest, M0 [N m]
---@field no_load_speed number w0, where M = M0 (1 − ω/w0) falls to 0 [rad/s]

---@class (exact) camdyn.RunOptions
---@field speed? number kinematic drive: the cam's constant speed [rad/s]
---@field crank_speed? number kinematic drive by the engine's speed: the cam turns at half of it (four-stroke) [rad/s]
---@field revolutions? number the run's length in revolutions of the cam [rev]
---@field t_end? number the run's length [s]
---@field torque? number|camdyn.Motor|fun(t: number, phi: number, omega: number): number dynamic drive: the torque on the cam shaft [N m]
---@field omega0? number a dynamic run's initial speed [rad/s]
---@field phi0? number the initial cam angle [rad]
---@field method? camdyn.Method the integrator, default "rk8pd"
---@field rtol? number relative tolerance, default 1e-9 [ratio]
---@field atol? number absolute tolerance, default 1e-9 [SI]
---@field h? number rk4's fixed step [s]
---@field max_steps? integer default 1000000 [count]
---@field step? number the output spacing [s]
---@field step_angle? number the output spacing as a cam angle [rad]
---@field max_samples? integer default 10000000 [count]
---@field max_bytes? integer the bytes its history may take, default a quarter of the memory [count]

---@class camdyn.Train
local Train = {}

---Runs the train: `{speed = w, revolutions = n}` (kinematic) or `{torque = M, t_end = T}` (dynamic).
---@param opts camdyn.RunOptions
---@return camdyn.History
function Train:run(opts) end

---The lowest constant speed at which the contact force turns negative, and where.
---@return number speed 0 if lost at rest, math.huge if never [rad/s]
---@return number phi [rad]
function Train:jump_speed() end

---@class (exact) camdyn.ExplainOptions
---@field text? boolean return the text instead of printing it
---@field steps? boolean the paper's derivation in six steps
---@field step? integer one step alone, 1 to 6 [count]
---@field format? "text"|"latex" "latex": beamer frames
---@field file? string write the text to this file (atomically)
---@field phi? number the worked instant's cam angle, default 120° [rad]
---@field speed? number its speed, default 3000 rpm [rad/s]
---@field alpha? number its angular acceleration, default 0 [rad/s²]

---Prints the equation of motion with this train's numbers.
---@param opts? camdyn.ExplainOptions
---@return string|nil text with `text = true`, the path with `file`
function Train:explain(opts) end

---Draws the mechanism at a cam angle, to scale, in the terminal or as SVG: `train:draw(phi)` or `train:draw{...}`.
---@param opts? number|camdyn.DrawOptions the cam angle [rad], or the options
---@return string|nil text with `text = true`, the path with `file`
function Train:draw(opts) end

---@class (exact) camdyn.AnimateOptions
---@field speed? number the cam's speed, default 30 rpm [rad/s]
---@field revolutions? number default 1, at most 100 [rev]
---@field fps? number frames a second, 1 to 60, default 20 [Hz]
---@field frames? integer the frames drawn [count]
---@field width? integer default the terminal's, up to 80 [characters]
---@field height? integer default the terminal's rows less three [rows]
---@field ascii? boolean
---@field colour? boolean

---Plays the mechanism in the terminal; any key or Ctrl-C stops it.
---@param opts? camdyn.AnimateOptions
function Train:animate(opts) end

---@class (exact) camdyn.ContactOptions
---@field stiffness? number k of the contact law k δ^e [N/m^e]
---@field exponent? number e: 1 linear, 1.5 Hertz's point contact, ~10/9 a line contact [ratio]
---@field damping? number a dashpot, clamped so the force never pulls [N s/m]
---@field damping_ratio? number the dashpot as a fraction of critical [ratio]
---@field restitution? number Hunt–Crossley damping from this restitution, (0, 1] [ratio]

---@class (exact) camdyn.LinkOptions
---@field stiffness? number the rocker's stiffness, reduced to the valve, default 2e7 [N/m^e]
---@field exponent? number [ratio]
---@field damping? number [N s/m]
---@field damping_ratio? number default 0.05 [ratio]
---@field restitution? number [ratio]
---@field lash? number the valve lash, reduced to the valve, default 0 [m]

---@class (exact) camdyn.CompliantSpringOptions
---@field mass? number m_s, the spring's mass, default 0 [kg]
---@field elements? integer interior masses, 0 to 100 (0: massless) [count]
---@field damping_ratio? number the first surge mode's damping ratio, default 0.02 [ratio]
---@field travel_to_solid? number the valve's lift from its seat at which the coils bind (installed minus solid height) [m]
---@field coil_bind? number travel_to_solid's older name, the same length [m]

---@class (exact) camdyn.CompliantOptions
---@field contact? camdyn.ContactOptions the cam–tappet contact (stiffness 1e8, damping_ratio 0.05)
---@field link? camdyn.LinkOptions the rocker between tappet and valve, with lash
---@field seat? camdyn.ContactOptions the valve seat (stiffness 5e7, restitution 0.3)
---@field spring? camdyn.CompliantSpringOptions the valve spring's mass and surge

---The compliant valve train built from this train (`camdyn.compliant(train, opts)`).
---@param opts? camdyn.CompliantOptions
---@return camdyn.Compliant
function Train:compliant(opts) end

---A changed copy: nested tables merge, anything not named is kept.
---@param changes camdyn.ValvetrainOptions|table
---@return camdyn.Train
function Train:with(changes) end

---The table the train was built from.
---@return camdyn.ValvetrainOptions
function Train:params() end

---@class camdyn.TrainTerms
---@field A number I20 [kg m²]
---@field B number m3 + I40/l1² + m5 (l2/l1)² [kg]
---@field B_tappet number [kg]
---@field B_rocker number [kg]
---@field B_valve number [kg]
---@field ratio number l2/l1 [ratio]
---@field G3 number the tappet's weight [N]
---@field G5 number the valve's weight [N]

---The constant terms of the equation of motion.
---@return camdyn.TrainTerms
function Train:terms() end

---Every channel at one state, no run needed.
---@param phi number the cam angle [rad]
---@param omega? number its speed, default 0 [rad/s]
---@param alpha? number its acceleration, default 0 [rad/s²]
---@return camdyn.State
function Train:state(phi, omega, alpha) end

---The gas force at phi.
---@param phi number the cam angle [rad]
---@return number force [N]
function Train:gas_force(phi) end

---The train's cam.
---@return camdyn.Cam
function Train:cam() end

---The timing at the valve: the cam's lift crosses (check + lash)/r.
---@param opts? camdyn.ValveTimingOptions
---@return camdyn.Timing
function Train:timing(opts) end

---------------------------------------------------------------- compliant trains

---The compliant valve train built from a rigid one: masses apart on contacts that can open (float, seat bounce, lash, surge).
---@param train camdyn.Train
---@param opts? camdyn.CompliantOptions
---@return camdyn.Compliant
function camdyn.compliant(train, opts) end

---@class camdyn.Compliant
local Compliant = {}

---Runs it: the options of train:run; the model starts at rest in balance at phi0.
---@param opts camdyn.RunOptions
---@return camdyn.History
function Compliant:run(opts) end

---@class (exact) camdyn.DropOptions
---@field height number the valve's height above its seat, let go at rest [m]
---@field t_end? number default 0.02 [s]
---@field step? number the output spacing [s]
---@field rtol? number [ratio]
---@field atol? number [SI]
---@field method? camdyn.Method
---@field max_steps? integer [count]

---The valve let go above its seat, the cam at rest: its fall and bounces.
---@param opts camdyn.DropOptions
---@return camdyn.History
function Compliant:drop(opts) end

---@class (exact) camdyn.CompliantDrawOptions
---@field phi? number the cam angle drawn, default 0 [rad]
---@field gaps? number the lash drawn this many times its size, 1 to 1e6 [ratio]
---@field width? integer [characters or pixels]
---@field height? integer [rows or pixels]
---@field ascii? boolean
---@field text? boolean
---@field file? string
---@field title? string
---@field colour? boolean

---The compliant train at rest at a cam angle, every contact closed: `ct:draw(phi)` or `ct:draw{...}`.
---@param opts? number|camdyn.CompliantDrawOptions the cam angle [rad], or the options
---@return string|nil text with `text = true`, the path with `file`
function Compliant:draw(opts) end

---@class (exact) camdyn.FloatSpeedOptions
---@field from? number the scan's lowest speed, default half the rigid jump speed [rad/s]
---@field to? number its highest, default one and a half times it [rad/s]
---@field scan? integer the speeds run before bisecting, default 12 [count]
---@field tolerance? number default 1 rpm [rad/s]
---@field revolutions? number each run's length, default 2 [rev]
---@field step_angle? number each run's output spacing, default 0.5 deg [rad]
---@field rtol? number [ratio]
---@field atol? number [SI]
---@field method? camdyn.Method
---@field max_steps? integer [count]

---@class camdyn.FloatChange
---@field speed number where the state changes, to the tolerance [rad/s]
---@field floats boolean the state from that speed up
---@field phi number where a run at that speed first floats, unwrapped (nan when it holds) [rad]

---The lowest cam speed at which the valve floats (above the cam's ramps),
---where a run at that speed first floats, and every change the scan found.
---@param opts? camdyn.FloatSpeedOptions
---@return number speed math.huge if it does not float up to `to` [rad/s]
---@return number phi unwrapped: 535 deg is in the second revolution [rad]
---@return camdyn.FloatChange[] changes
function Compliant:float_speed(opts) end

---@class camdyn.Mode
---@field f number the natural frequency [Hz]
---@field seat "open"|"closed" the valve off its seat (as during a lift) or on it
---@field shape {tappet: number, valve: number, spring: number[]} the mode shape, largest component 1

---@class (exact) camdyn.ModesOptions
---@field seat? "open"|"closed" one set: the valve off its seat (the modes of a lift) or on it; both by default

---The natural frequencies, ascending, and mode shapes: valve open, then seated.
---@param opts? camdyn.ModesOptions
---@return camdyn.Mode[]
function Compliant:modes(opts) end

---@class camdyn.ContactTerms
---@field stiffness number [N/m^e]
---@field exponent number [ratio]
---@field damping? number [N s/m]
---@field restitution? number [ratio]
---@field alpha? number Hunt–Crossley's λ v [ratio]

---@class camdyn.CompliantTerms
---@field m1 number the tappet side's mass [kg]
---@field m2 number the valve side's mass [kg]
---@field me number one spring element's mass [kg]
---@field ratio number l2/l1 [ratio]
---@field kseg number a spring segment's stiffness [N/m]
---@field cseg number a spring segment's damping [N s/m]
---@field lash number [m]
---@field contact camdyn.ContactTerms
---@field link camdyn.ContactTerms
---@field seat camdyn.ContactTerms
---@field ramp number the top of the cam's ramps, of cam lift: a separation above it is float [m]
---@field spring {mass: number, elements: integer, damping_ratio: number, travel_to_solid: number, coil_bind: number} the spring (kg, count, ratio, m, m)

---The model's constants.
---@return camdyn.CompliantTerms
function Compliant:terms() end

---The options it was built from.
---@return camdyn.CompliantOptions
function Compliant:params() end

---The rigid train it was built from.
---@return camdyn.Train
function Compliant:train() end

---The timing at the valve with the train's own link.lash.
---@param opts? camdyn.ValveTimingOptions
---@return camdyn.Timing
function Compliant:timing(opts) end

---------------------------------------------------------------- histories

---@alias camdyn.Channel
---| "t" # time [s]
---| "phi" # cam angle [rad]
---| "omega" # cam speed [rad/s]
---| "alpha" # cam acceleration [rad/s²]
---| "tappet.y" # [m]
---| "tappet.v" # [m/s]
---| "tappet.a" # [m/s²]
---| "tappet.j" # [m/s³]
---| "rocker.psi" # [rad]
---| "valve.z" # [m]
---| "valve.v" # [m/s]
---| "valve.a" # [m/s²]
---| "spring.force" # [N]
---| "spring.deformation" # z + b [m]
---| "spring.velocity" # [m/s]
---| "contact.force" # [N]
---| "cam.torque" # [N m]
---| "contact.normal_force" # [N]
---| "contact.side_force" # [N]
---| "contact.stress" # [Pa]
---| "energy.kinetic" # [J]
---| "energy.potential" # [J]
---| "energy.total" # [J]
---| "valve.z_rigid" # the rigid model's valve lift (compliant runs) [m]
---| "valve.deviation" # z − z_rigid [m]
---| "cam.lift" # y(φ) [m]
---| "cam.force" # [N]
---| "cam.gap" # [m]
---| "link.force" # [N]
---| "lash.gap" # [m]
---| "seat.force" # [N]
---| "spring.base_force" # [N]
---| "spring.surge" # the middle coil's departure [m]
---| "coil_bind.force" # [N]
---| "energy.dissipated" # [J]
---| "energy.input" # [J]
---| string

---Every channel at one instant, SI numbers by channel name (printed with units at the REPL).
---@class camdyn.State
---@field [camdyn.Channel] number the channel's value in its SI unit [SI]

---@class camdyn.Event
---@field kind string "contact_lost", "seat.impact", "lash.close", ...
---@field t number [s]
---@field phi number [rad]
---@field speed number the parts' relative speed [m/s]
---@field value? number what the model gives with the event [SI]

---@class camdyn.HistoryInfo
---@field model "valvetrain"|"compliant"
---@field drive "speed"|"torque"|"motor"|"function"
---@field speed? number [rad/s]
---@field torque? number [N m]
---@field stall? number [N m]
---@field no_load_speed? number [rad/s]
---@field omega0? number [rad/s]
---@field t0 number [s]
---@field t1 number [s]
---@field step number [s]
---@field samples integer [count]
---@field bytes integer memory [count]
---@field events integer [count]
---@field method? camdyn.Method
---@field steps? integer accepted steps [count]
---@field rejected? integer [count]
---@field evaluations? integer of the right-hand side [count]
---@field rtol? number [ratio]
---@field atol? number [SI]

---A run's time history: `#h` samples, `h[i]` sample i as a table of channels.
---@class camdyn.History
---@field contact_lost {t: number, phi: number}|nil the first contact loss (t in s, phi in rad)
---@field [integer] camdyn.State
local History = {}

---The channel names.
---@return camdyn.Channel[]
function History:channels() end

---A channel's SI unit.
---@param name camdyn.Channel
---@return string unit
function History:unit(name) end

---A channel's samples.
---@param name camdyn.Channel
---@return number[] values in the channel's SI unit
function History:get(name) end

---Every channel at time t (exact, or Hermite-interpolated between samples).
---@param t number [s]
---@return camdyn.State
function History:at(t) end

---Every channel at the first instant the cam's total angle is phi.
---@param phi number [rad]
---@return camdyn.State
function History:at_angle(phi) end

---The true maximum and its time.
---@param name camdyn.Channel
---@return number value in the channel's SI unit
---@return number t [s]
function History:max(name) end

---The true minimum and its time.
---@param name camdyn.Channel
---@return number value in the channel's SI unit
---@return number t [s]
function History:min(name) end

---The smallest and largest samples.
---@param name camdyn.Channel
---@return number lo in the channel's SI unit
---@return number hi in the channel's SI unit
function History:range(name) end

---Every channel's smallest and largest sample: {name = {lo, hi}}.
---@return table<camdyn.Channel, number[]>
function History:ranges() end

---The part between t0 and t1 as a new history.
---@param t0 number [s]
---@param t1 number [s]
---@return camdyn.History
function History:slice(t0, t1) end

---@class (exact) camdyn.CsvOptions
---@field units? table<string|integer, string> a channel's unit in the file, as a study's (`{["valve.z"] = "mm", phi = "deg"}`), or units for every channel of their kind (`{"mm", "deg"}`)

---Writes channels (all, or those named) as CSV with a `name [unit]` header, atomically; returns the path.
---@param path string
---@param names? camdyn.Channel[]
---@param opts? camdyn.CsvOptions
---@return string path
function History:csv(path, names, opts) end

---@class (exact) camdyn.PlotOptions
---@field [integer] camdyn.Channel|camdyn.Channel[] a panel: a channel, or channels sharing it
---@field x? camdyn.Channel the x axis, default "t" (phi is shown in degrees, t in ms)
---@field unit? string|string[] show lengths, angles, ... in "mm", "deg", "ms", "kN", "rpm", "Nmm", ...
---@field title? string
---@field width? integer default the terminal's (a file: pixels, 900) [characters or pixels]
---@field height? integer rows a panel (a file: pixels) [rows or pixels]
---@field ascii? boolean plain ASCII instead of braille (automatic without a UTF-8 locale)
---@field text? boolean return the plot instead of printing it
---@field file? string draw with gnuplot into .svg, .png or .pdf
---@field window? boolean an interactive gnuplot window
---@field colour? boolean colour (default: on a terminal, NO_COLOR unset)

---Plots channels: `h:plot()`, `h:plot("valve.z", "valve.v")`, `h:plot{"valve.z", {"spring.force", "contact.force"}, x = "phi"}`.
---@param spec? camdyn.Channel|camdyn.PlotOptions
---@param ... camdyn.Channel|camdyn.PlotOptions more channel names, then optionally an options table
---@return string|nil text with `text = true`, the path with `file`
function History:plot(spec, ...) end

---@class (exact) camdyn.HistoryDrawOptions
---@field t? number the instant drawn, within the run [s]
---@field phi? number or the first instant the cam's total angle is phi [rad]
---@field gaps? number a compliant run's gaps drawn this many times their size, 1 to 1e6 [ratio]
---@field width? integer [characters or pixels]
---@field height? integer [rows or pixels]
---@field ascii? boolean
---@field text? boolean
---@field file? string
---@field title? string
---@field colour? boolean

---The mechanism at an instant of the run: `h:draw(t)` or `h:draw{phi = ...}`.
---@param opts? number|camdyn.HistoryDrawOptions the time [s], or the options
---@return string|nil text with `text = true`, the path with `file`
function History:draw(opts) end

---@class (exact) camdyn.HistoryAnimateOptions
---@field from? number the first cam angle played, default the run's start [rad]
---@field to? number the last [rad]
---@field duration? number the playing time, default 4 [s]
---@field fps? number frames a second, 1 to 60, default 20 [Hz]
---@field frames? integer [count]
---@field gaps? number [ratio]
---@field width? integer [characters]
---@field height? integer [rows]
---@field ascii? boolean
---@field colour? boolean

---Plays the run in slow motion; any key or Ctrl-C stops it.
---@param opts? camdyn.HistoryAnimateOptions
function History:animate(opts) end

---The train the history came from (the same as h:model()).
---@return camdyn.Train|camdyn.Compliant
function History:train() end

---The model the history came from.
---@return camdyn.Train|camdyn.Compliant
function History:model() end

---The events the run located, in time order.
---@return camdyn.Event[]
function History:events() end

---A measure of this run: "max:valve.z", "contact_lost.phi", "seating_velocity", ...
---@param name string
---@return number value in the measure's SI unit
function History:measure(name) end

---The names of the model's own measures.
---@return string[]
function History:measures() end

---Facts about the run.
---@return camdyn.HistoryInfo
function History:info() end

---@class (exact) camdyn.CompareOptions
---@field [integer] camdyn.Channel|camdyn.Channel[] a panel
---@field [string] camdyn.History|camdyn.Series|camdyn.Train|camdyn.Compliant a curve, named by its key
---@field run? camdyn.RunOptions how trains given instead of histories are run
---@field x? camdyn.Channel
---@field unit? string|string[]
---@field title? string
---@field width? integer [characters or pixels]
---@field height? integer [rows or pixels]
---@field ascii? boolean
---@field text? boolean
---@field file? string
---@field window? boolean
---@field colour? boolean

---The same channels of several histories, series or trains in one plot: `camdyn.plot{soft = h1, stiff = h2, "valve.z"}`.
---@param spec camdyn.CompareOptions
---@return string|nil text with `text = true`, the path with `file`
function camdyn.plot(spec) end

---------------------------------------------------------------- series

---@class (exact) camdyn.SeriesOptions
---@field columns table<string, number[]> the samples by channel; columns.t is the time [s]
---@field order? string[] the channels' order, "t" among them
---@field units? table<string, string> each channel's unit
---@field eval? fun(t: number): table<string, number> every channel exactly at t [s]
---@field title? string

---A series from Lua arrays.
---@param opts camdyn.SeriesOptions
---@return camdyn.Series
function camdyn.series(opts) end

---Columns of samples with a history's query methods: `#s`, `s[i]`, `ipairs(s)`.
---@class camdyn.Series
---@field [integer] table<string, number>
local Series = {}

---The channel names, in order.
---@return string[]
function Series:channels() end

---A channel's unit.
---@param name string
---@return string unit
function Series:unit(name) end

---A copy of a channel's samples.
---@param name string
---@return number[]
function Series:get(name) end

---Every channel at t: exact with an evaluator, else linear.
---@param t number [s]
---@return table<string, number>
function Series:at(t) end

---The largest value and its time.
---@param name string
---@return number value in the channel's unit
---@return number t [s]
function Series:max(name) end

---The smallest value and its time.
---@param name string
---@return number value in the channel's unit
---@return number t [s]
function Series:min(name) end

---The smallest and largest samples.
---@param name string
---@return number lo in the channel's unit
---@return number hi in the channel's unit
function Series:range(name) end

---Every channel's smallest and largest sample.
---@return table<string, number[]>
function Series:ranges() end

---Every channel at the first instant the series' phi channel equals phi.
---@param phi number [rad]
---@return table<string, number>
function Series:at_angle(phi) end

---The part between t0 and t1 as a new series.
---@param t0 number [s]
---@param t1 number [s]
---@return camdyn.Series
function Series:slice(t0, t1) end

---As h:plot; a cam's s-v-a-j series draws s, v, a, j against the cam angle by default.
---@param spec? string|camdyn.PlotOptions
---@param ... string|camdyn.PlotOptions
---@return string|nil text with `text = true`, the path with `file`
function Series:plot(spec, ...) end

---Writes the channels as CSV with a `name [unit]` header, atomically; returns the path.
---@param path string
---@param names? string[]
---@param opts? camdyn.CsvOptions
---@return string path
function Series:csv(path, names, opts) end

---------------------------------------------------------------- studies

---@class (exact) camdyn.SweepOptions
---@field model camdyn.Train|camdyn.Compliant|fun(p: table<string, number>): camdyn.Train|camdyn.Compliant the model of a point p
---@field vary? table<string, number[]>|{[1]: string, [2]: number[]}[] the values of each parameter (full factorial)
---@field points? table<string, number>[] or an explicit list of points
---@field run camdyn.RunOptions|fun(p: table<string, number>): camdyn.RunOptions the run of a point
---@field measure (string|fun(h: camdyn.History): number|boolean)[] "max:valve.z", "contact_lost", ... or Lua functions of the history
---@field threads? integer default: every core [count]
---@field shard? string run the k-th of n parts: "k/n"
---@field batch? integer points built and run together, default 256 [count]
---@field units? table<string, string> how columns are shown, e.g. {speed = "rpm"}

---A parameter study, run on every core.
---@param opts camdyn.SweepOptions
---@return camdyn.SweepResult
function camdyn.sweep(opts) end

---@class (exact) camdyn.GasForceOptions
---@field crank? number[] crank angles of the pressure table, increasing, within one cycle [rad]
---@field pressure? number[]|string cylinder pressures at them [Pa]; with `file`: their unit, "bar", "Pa", "kPa", "MPa" or "psi"
---@field area? number the valve head's area exposed to the gas, m² [SI]
---@field back? number the port's pressure behind the valve, default 0 (gauge pressures) [Pa]
---@field tdc? number the cam angle where the table's crank angle is 0, default 0 [rad]
---@field four_stroke? boolean crank angle = 2 cam angle (true, default) or = cam angle
---@field file? string a pressure table file (CSV or whitespace, header, comments)
---@field angle? "deg"|"rad" with `file`: the unit of its crank angles
---@field columns? integer[]|string[] with `file`: the angle's and the pressure's columns
---@field crank_force? fun(theta: number): number the force as a function of the crank angle [N]

---The gas force on a valve as a function of the cam angle, for a train's gas_force.
---@param opts camdyn.GasForceOptions
---@return fun(phi: number): number force closing the valve [N]
function camdyn.gas_force(opts) end

---@alias camdyn.Constraint string|{[1]: fun(h: camdyn.History|table): number, [2]: ">="|"<=", [3]: number}

---@class (exact) camdyn.OptimizeOptions
---@field model? camdyn.Train|camdyn.Compliant|fun(p: table<string, number>): (camdyn.Train|camdyn.Compliant) none: a closed-form problem in p
---@field vary table<string, number[]> each variable's bounds {lo, hi} [SI]
---@field run? table|fun(p: table<string, number>): table the run's options
---@field minimize? string|fun(h: camdyn.History|table<string, number>): number a measure, or a function of the history (of p without a model)
---@field maximize? string|fun(h: camdyn.History|table<string, number>): number
---@field subject_to? camdyn.Constraint[] "measure >= number", "measure <= number", or {function, ">=", number}
---@field start? table<string, number> a start that meets every constraint
---@field grid? integer points per variable of the first stage, 0 for none [count]
---@field max_evals? integer default 200 [count]
---@field xtol? number the step, a fraction of each range, below which the search stops, default 1e-4 [ratio]
---@field threads? integer the grid's, default every core [count]
---@field progress? boolean a progress line on a terminal, default true

---@class camdyn.OptimizeResult
---@field x table<string, number> the optimum
---@field f number its objective [SI]
---@field feasible boolean
---@field constraints {text: string, value: number, bound: number, margin: number}[]
---@field evals integer evaluations made [count]
---@field grid_evals integer of them on the grid [count]
---@field history table[] each evaluation: p, f, values, feasible, error
---@field failed integer runs that failed [count]
---@field first_error? string
---@field stop "converged"|"max_evals"|"stopped"|"failed"
---@field interrupted boolean Ctrl-C: the best so far
---@field plot fun(self: camdyn.OptimizeResult, opts?: table) the objective and the best so far against the evaluation
---@field series fun(self: camdyn.OptimizeResult): camdyn.Series the evaluations as a series
---@field csv fun(self: camdyn.OptimizeResult, path: string): string every evaluation, written atomically

---The best design within bounds and constraints: a grid on every core, then NLopt's COBYLA.
---@param opts camdyn.OptimizeOptions
---@return camdyn.OptimizeResult
function camdyn.optimize(opts) end

---n evenly spaced values from a to b, both included.
---@param a number [SI]
---@param b number [SI]
---@param n integer [count]
---@return number[]
function camdyn.range(a, b, n) end

---A study's results: `#res` rows, `res[i]` a row {index, parameters..., measures..., error?}.
---@class camdyn.SweepResult
---@field rows table[] the rows
---@field params string[] the parameters' names
---@field measures string[] the measures' names
---@field partial boolean interrupted (Ctrl-C) before the end
---@field failed integer rows that failed [count]
---@field note? string
---@field shard? string
---@field total integer points in the whole study [count]
---@field [integer] table
local SweepResult = {}

---Writes the rows as CSV, atomically; a shard's part gets "-k-of-n" in its name. Returns the path.
---@param path string
---@return string path
function SweepResult:csv(path) end

---@class (exact) camdyn.ResultPlotOptions
---@field title? string
---@field width? integer [characters or pixels]
---@field height? integer [rows or pixels]
---@field ascii? boolean
---@field text? boolean
---@field file? string
---@field window? boolean
---@field colour? boolean

---Plots column y against column x, a curve for each combination of the other parameters.
---@param x string
---@param y string
---@param opts? camdyn.ResultPlotOptions
---@return string|nil text with `text = true`, the path with `file`
function SweepResult:plot(x, y, opts) end

---The row with the smallest or largest value of a measure.
---@param measure string
---@param sense? "min"|"max" default "max"
---@return table|nil row
function SweepResult:best(measure, sense) end

---A column as an array (NaN where the row failed).
---@param name string
---@return number[]
function SweepResult:get(name) end

---The columns: parameters then measures.
---@return string[]
function SweepResult:channels() end

---A column's unit as shown.
---@param name string
---@return string unit
function SweepResult:unit(name) end

---------------------------------------------------------------- lessons

---Guided lessons in the REPL: `lesson()` resumes or starts one, `lesson("float")`.
---@class camdyn.lessons
---@overload fun(name?: string)
camdyn.lesson = {}

---Starts (or resumes) a lesson: an embedded one's name, or a file ending in .lua.
---@param name? string
function camdyn.lesson.start(name) end

---Prints every lesson, its time and where you are in it.
function camdyn.lesson.list() end

---Shows the step's next hint.
function camdyn.lesson.hint() end

---Skips the step and shows its proposed command.
function camdyn.lesson.skip() end

---Goes back one step.
function camdyn.lesson.back() end

---Shows the step again.
function camdyn.lesson.again() end

---Stops the lesson; lesson() resumes it.
function camdyn.lesson.stop() end

---Forgets a lesson's progress (every lesson's without a name).
---@param name? string
function camdyn.lesson.reset(name) end

return camdyn
