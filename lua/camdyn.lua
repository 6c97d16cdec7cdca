-- camdyn.lua: the Lua side of camdyn, run once when the module opens. The C
-- bindings (src/bind) built the camdyn table and the types; this file loads
-- the files of lua/, one a subject, each adding what its subject is:
--
--   errors.lua     errors that name the user's call (internal.raise), guards
--   units.lua      camdyn.units
--   format.lua     how numbers, angles and channel units read (internal.fmt)
--   series.lua     camdyn.series and its methods
--   cam.lua        a cam's summary, cam:svaj, cam:check's report, laws
--   train.lua      train:with, a train's summary, train:explain (explain.lua)
--   history.lua    a history's summary, h:events
--   compliant.lua  a compliant train's summary, its run's story, ct:modes
--   plot.lua       terminal and gnuplot plots: h:plot, series:plot, camdyn.plot
--   draw.lua       drawings and animations: cam:plot, train:draw,
--                  train:animate, ct:draw, h:draw, h:animate
--   sweep.lua      camdyn.sweep, camdyn.range, a study's results
--   labels.lua     results labelled with units at the REPL (h:max, h:at, ...)
--   help.lua       camdyn.help, from the docs/ pages
--   lesson.lua     camdyn.lesson, the guided lessons of lessons/
--   design.lua     valve timing (cam:timing, camdyn.overlap), polydyne cams
--   optimize.lua   camdyn.optimize (NLopt COBYLA through internal.optimize)
--   repl.lua, pretty.lua   the program's REPL: printing and completion
--
-- Every file receives (camdyn, internal): `internal` is the private table the
-- files and the C bindings share (src/bind/cdlua.h, "internals"); nothing in
-- it is reachable from camdyn, so pairs(camdyn) lists only documented names.
local camdyn, internal = ...

require("camdyn.errors")
require("camdyn.units")
require("camdyn.format")
require("camdyn.series")
require("camdyn.cam")
require("camdyn.train")
require("camdyn.history")
require("camdyn.compliant")
require("camdyn.plot")
require("camdyn.draw")
require("camdyn.sweep")
require("camdyn.labels")
require("camdyn.help")
require("camdyn.lesson")
require("camdyn.design")
require("camdyn.optimize")

-- last, once every file has added its methods
internal.guard_entry_points()

return camdyn
