/* module.c — the camdyn Lua C module: require "camdyn" from a stock lua5.4. */
#include "cdlua.h"

LUAMOD_API int luaopen_camdyn(lua_State *L) { return cd_luaopen_camdyn(L); }
