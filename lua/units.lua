-- camdyn.units: the conversion factors to SI (camdyn.units.mm, .rpm, ...)
-- and which of them the camdyn program makes global.
local camdyn, internal = ...

-- SI inside; multiply to convert in (8*mm), divide to convert out (w/rpm).
local units = {
  m = 1, cm = 1e-2, mm = 1e-3, um = 1e-6,
  rad = 1, deg = math.pi / 180, rev = 2 * math.pi,
  s = 1, ms = 1e-3, us = 1e-6,
  rpm = 2 * math.pi / 60, hz = 2 * math.pi,   -- angular speeds, rad/s
  kg = 1, gram = 1e-3, g = 1e-3,
  N = 1, kN = 1e3, Nm = 1, Nmm = 1e-3,
  N_per_mm = 1e3, kN_per_m = 1e3,
  g0 = 9.80665,                                -- standard gravity, m/s^2
}
camdyn.units = units

-- The units made global in the camdyn program (not by require "camdyn"):
-- one- and two-letter names such as m, s, g are left to the user.
internal.global_units = {"mm", "cm", "um", "deg", "rad", "rev", "rpm", "hz", "ms", "us", "kg", "gram", "N", "kN",
  "Nm", "Nmm", "N_per_mm", "kN_per_m", "g0"}

return units
