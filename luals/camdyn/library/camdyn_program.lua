---@meta
-- The camdyn program's globals, for the Lua language server: `camdyn`, the
-- common units, `help` and `lesson` are set by the program (camdyn script.lua,
-- the REPL) before a script runs; a stock lua5.4 with `require "camdyn"` sets
-- none of them (there use `local camdyn = require "camdyn"` and
-- `camdyn.units.mm`). Checked by tests/lua/test_luals_meta.lua.

---camdyn, as `require "camdyn"` returns it.
camdyn = require("camdyn")

---one millimetre [m]
---@type number
mm = 1e-3

---one centimetre [m]
---@type number
cm = 1e-2

---one micrometre [m]
---@type number
um = 1e-6

---one degree [rad]
---@type number
deg = math.pi / 180

---one radian [rad]
---@type number
rad = 1

---one revolution, 2π [rad]
---@type number
rev = 2 * math.pi

---one revolution a second, 2π [rad/s]
---@type number
hz = 2 * math.pi

---one newton a millimetre [N/m]
---@type number
N_per_mm = 1e3

---one kilonewton a metre [N/m]
---@type number
kN_per_m = 1e3

---standard gravity [m/s²]
---@type number
g0 = 9.80665

---one revolution a minute [rad/s]
---@type number
rpm = 2 * math.pi / 60

---one millisecond [s]
---@type number
ms = 1e-3

---one microsecond [s]
---@type number
us = 1e-6

---one kilogram [kg]
---@type number
kg = 1

---one gram [kg]
---@type number
gram = 1e-3

---one newton [N]
---@type number
N = 1

---one kilonewton [N]
---@type number
kN = 1e3

---one newton metre [N m]
---@type number
Nm = 1

---one newton millimetre [N m]
---@type number
Nmm = 1e-3

---The guide, or the entry of docs/ for a function, an object or a keyword: camdyn.help.
help = camdyn.help

---The guided lessons: camdyn.lesson.
lesson = camdyn.lesson
