-- LuaRocks: `luarocks make` in this folder builds the camdyn C module (and the
-- camdyn program) with CMake and installs them into the rocks tree; CMake's
-- install rules put the Lua language server's definitions in the rock's folder
-- (`luarocks show --rock-dir camdyn`/share/camdyn/luals, docs/guide.md).
rockspec_format = "3.0"
package = "camdyn"
version = "0.1.0-1"
source = {
  url = "git+file://./",   -- `luarocks make` builds the folder it runs in
}
description = {
  summary = "Cam and valve-train dynamics: a C11 + GSL kernel for Lua 5.4",
  detailed = [[
    camdyn simulates cam and valve-train mechanisms (cam profiles from motion
    laws, follower geometry, rigid and compliant dynamics, parameter studies
    on every core) with an integration loop entirely in C. require "camdyn".
  ]],
  license = "GPL-3.0",
  labels = {"engineering", "simulation", "cam", "dynamics"},
}
dependencies = {
  "lua >= 5.4, < 5.5",
}
external_dependencies = {
  GSL = {header = "gsl/gsl_odeiv2.h", library = "gsl"},
  NLOPT = {header = "nlopt.h", library = "nlopt"},
}
build = {
  type = "cmake",
  variables = {
    CMAKE_BUILD_TYPE = "Release",
    CMAKE_INSTALL_PREFIX = "$(PREFIX)",
    CAMDYN_LUA_CMOD_DIR = "$(LIBDIR)",
    CAMDYN_READLINE = "ON",
    BUILD_TESTING = "OFF",   -- the module and the program, not the test programs
  },
}
