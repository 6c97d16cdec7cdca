-- camdyn.optimize (issue 23.5) against known optima: a closed-form minimum
-- with an active linear constraint, an active bound, and the lightest
-- spring that keeps the paper's train on its cam, which a brute-force sweep
-- settles; bad input, failing runs and Ctrl-C keep the best so far.
local T = dofile((arg[0]:match("^(.*)/") or ".") .. "/check.lua")
local U = camdyn.units
local mm, rpm = U.mm, U.rpm

-- (x - 1)^2 + (y - 2)^2 with x + y <= 2: the optimum is the projection (0.5, 1.5), f = 0.5
local r = camdyn.optimize{vary = {x = {-5, 5}, y = {-5, 5}},
  minimize = function(p) return (p.x - 1) ^ 2 + (p.y - 2) ^ 2 end,
  subject_to = {{function(p) return p.x + p.y end, "<=", 2}}}
T.near(r.x.x, 0.5, 2e-3, "closed form: x")
T.near(r.x.y, 1.5, 2e-3, "closed form: y")
T.near(r.f, 0.5, 1e-4, "closed form: f")
T.eq(r.feasible, true, "feasible")
T.ok(r.constraints[1].margin >= 0 and r.constraints[1].margin < 1e-3, "the constraint is active, its margin ~0")
T.ok(r.evals <= 200 and #r.history == r.evals, "every evaluation in the history")
-- without the constraint the free minimum (1, 2); an active bound; maximize
local free = camdyn.optimize{vary = {x = {-5, 5}, y = {-5, 5}, z = {0, 3}},
  minimize = function(p) return (p.x - 1) ^ 2 + (p.y - 2) ^ 2 + (p.z - 2.5) ^ 2 end}
T.near(free.x.x, 1, 2e-3, "free minimum x")
T.near(free.x.z, 2.5, 2e-3, "free minimum z")
local edge = camdyn.optimize{vary = {x = {2, 5}}, minimize = function(p) return p.x end}
T.near(edge.x.x, 2, 1e-9, "a bound is active")
local top = camdyn.optimize{vary = {x = {0, math.pi}}, maximize = function(p) return math.sin(p.x) end}
T.near(top.x.x, math.pi / 2, 2e-3, "maximize: sin peaks at pi/2")
T.near(top.f, 1, 1e-6, "the maximum is 1")

-- the paper's train at 7500 rpm, preload 8 mm: the softest spring whose
-- contact force stays >= 50 N. A sweep of 701 stiffnesses brackets it.
local train = camdyn.valvetrain{cam = camdyn.cam.eccentric{radius = 20 * mm, eccentricity = 5 * mm},
  cam_inertia = 1.0e-3, tappet_mass = 0.080, rocker = {inertia = 4.0e-5, l1 = 30 * mm, l2 = 45 * mm},
  valve_mass = 0.100, spring = {stiffness = 30e3, preload = 8 * mm}}
local function with_k(p) return train:with{spring = {stiffness = p.k}} end
local run = {speed = 7500 * rpm, revolutions = 1}
local res = camdyn.sweep{model = with_k, vary = {k = camdyn.range(10e3, 80e3, 701)}, run = run,
  measure = {"min:contact.force"}}
local first
for _, row in ipairs(res.rows) do if row["min:contact.force"] >= 50 then first = row.k break end end
local opt = camdyn.optimize{model = with_k, vary = {k = {10e3, 80e3}}, run = run, minimize = "max:spring.force",
  subject_to = {"min:contact.force >= 50"}}
T.ok(opt.x.k <= first and opt.x.k >= first - 100, string.format(
  "the optimum %.1f N/m lies in the sweep's last step below its first feasible %.0f N/m", opt.x.k, first))
T.near(opt.constraints[1].value, 50, 0.05, "the contact force is held at its bound")
-- a given start, threads
local opt2 = camdyn.optimize{model = with_k, vary = {k = {10e3, 80e3}}, run = run, minimize = "max:spring.force",
  subject_to = {"min:contact.force >= 50"}, start = {k = 60e3}, grid = 0, threads = 1}
T.near(opt2.x.k, opt.x.k, 100, "from a feasible start, without a grid: the same optimum")
T.eq(opt2.grid_evals, 1, "only the start was evaluated before COBYLA")

-- runs that fail are recorded and steered away from
local flaky = camdyn.optimize{vary = {x = {-2, 2}},
  minimize = function(p) if p.x < -1 then error("this run fails") end return (p.x - 0.5) ^ 2 end}
T.near(flaky.x.x, 0.5, 2e-3, "optimum despite failing runs")
T.ok(flaky.failed > 0 and flaky.first_error:find("this run fails", 1, true), "the failures are counted, with the first error")
T.ok(tostring(flaky):find("runs failed", 1, true), "and printed")
-- Ctrl-C (the kernel's interrupt flag, which Ctrl-C raises) keeps the best so far
local internal = debug.getregistry()["camdyn.internal"]
local n = 0
local cut = camdyn.optimize{vary = {x = {-2, 2}}, minimize = function(p)
  n = n + 1
  if n == 12 then internal.interrupt() end
  return (p.x - 0.5) ^ 2
end}
T.eq(cut.interrupted, true, "interrupted")
T.ok(cut.evals >= 12 and cut.evals <= 13 and cut.x.x ~= nil, "the best of the first evaluations is kept: " .. cut.evals)
T.ok(tostring(cut):find("INTERRUPTED", 1, true), "the result says so")
internal.clear_interrupt()
-- an objective that says "interrupted" in its own words is a failed run, not
-- a Ctrl-C (issue 20.3: the text was taken for one)
local said = camdyn.optimize{vary = {x = {-2, 2}}, minimize = function(p)
  if p.x < -1 then error("the oil film is interrupted here", 0) end
  return (p.x - 0.5) ^ 2
end}
T.eq(said.interrupted, false, "a run's own 'interrupted' does not stop the search")
T.near(said.x.x, 0.5, 2e-3, "and the optimum is found past it")
T.ok(said.failed > 0 and said.first_error:find("oil film", 1, true), "the run is counted as failed, with its words")

-- the result prints, plots and writes its history
local s = tostring(opt)
T.ok(s:find("k ", 1, true) and s:find("min:contact.force >= 50", 1, true) and s:find("margin", 1, true), "prints: " .. s)
T.ok(opt:plot{text = true}:find("best", 1, true), "plots the history")
local path = os.tmpname()
opt:csv(path)
local f = io.open(path)
local head = f:read("l")
f:close()
os.remove(path)
T.eq(head, "eval,k,f,min:contact.force >= 50,feasible,error", "csv header")

-- bad input
local function bad(def, ...) T.raises(function() camdyn.optimize(def) end, "camdyn.optimize", ...) end
local q = function(p) return p.x ^ 2 end
bad({vary = {x = 5}, minimize = q}, "vary.x must be its bounds {lo, hi}", "needs bounds")
bad({vary = {}, minimize = q}, "vary must name the variables with their bounds")
bad({vary = {x = {1, 1}}, minimize = q}, "vary.x: bounds must be finite with lo < hi")
bad({vary = {x = {0, math.huge}}, minimize = q}, "bounds must be finite")
bad({vary = {x = {0, 1}}, minimize = q, subject_to = {{function(p) return p.x end, ">=", 2}}, start = {x = 0.5}},
  "the start is infeasible", "f1 >= 2 is 0.5")
bad({vary = {x = {0, 1}}, minimize = q, start = {x = 3}}, "start.x must be a number within its bounds")
bad({vary = {x = {0, 1}}, minimize = function() error("always") end}, "no run of the", "always")
bad({vary = {x = {0, 1}}, minimize = "max:valve.z"}, "is a measure of a run: give a model")
bad({vary = {x = {0, 1}}, minimize = q, subject_to = {"x > 3"}}, "subject_to[1] must read")
bad({vary = {x = {0, 1}}, minimize = q, bogus = 1}, "unknown option 'bogus'")
bad({model = with_k, vary = {k = {10e3, 80e3}}, run = run, minimize = "max:spring.forse"}, "spring.forse")
-- the reference's example runs as written
do
  local block = debug.getregistry()["camdyn.internal"].docs["reference.md"]:match("```lua\n(best = camdyn.optimize.-)```")
  T.ok(block, "docs/reference.md shows an optimization")
  local env = setmetatable({camdyn = camdyn, mm = mm, rpm = rpm, train = train}, {__index = _G})
  assert(load(block, "reference.md", "t", env))()
  T.ok(env.best.feasible and env.best.constraints[1].margin >= 0, "the reference's optimization finds a feasible optimum")
end

T.done()
