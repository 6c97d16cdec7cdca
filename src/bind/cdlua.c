/* cdlua.c — helpers shared by the binding files. */
#include "cdlua.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

int cdL_error(lua_State *L, const char *fname, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  lua_pushfstring(L, "%s: ", fname);
  lua_pushvfstring(L, fmt, ap);
  va_end(ap);
  lua_concat(L, 2);
  return lua_error(L);
}

void cdL_check_keys(lua_State *L, int idx, const char *fname, const char *prefix,
                    const char *const allowed[]) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);
  while (lua_next(L, idx)) {
    lua_pop(L, 1);
    if (lua_type(L, -1) == LUA_TSTRING) {
      const char *k = lua_tostring(L, -1);
      int ok = 0;
      for (int i = 0; allowed[i]; i++)
        if (strcmp(k, allowed[i]) == 0) ok = 1;
      if (!ok) {
        luaL_Buffer b;
        luaL_buffinit(L, &b);
        for (int i = 0; allowed[i]; i++) {
          if (i) luaL_addstring(&b, ", ");
          luaL_addstring(&b, allowed[i]);
        }
        luaL_pushresult(&b);
        cdL_error(L, fname, "unknown option '%s%s' (allowed: %s)", prefix, k, lua_tostring(L, -1));
      }
    } else if (lua_type(L, -1) != LUA_TNUMBER) {
      cdL_error(L, fname, "option keys must be names (got a %s key)", luaL_typename(L, -1));
    }
  }
}

double cdL_opt_number(lua_State *L, int idx, const char *fname, const char *field, double def,
                      int required) {
  lua_getfield(L, idx, field);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    if (required) cdL_error(L, fname, "%s is required", field);
    return def;
  }
  if (!lua_isnumber(L, -1) || lua_type(L, -1) == LUA_TSTRING)
    cdL_error(L, fname, "%s must be a number (got %s)", field, luaL_typename(L, -1));
  double v = lua_tonumber(L, -1);
  lua_pop(L, 1);
  if (!isfinite(v)) cdL_error(L, fname, "%s must be finite (got %f)", field, v);
  return v;
}

void cdL_new_type(lua_State *L, const char *tname, const luaL_Reg *methods, const luaL_Reg *meta) {
  luaL_newmetatable(L, tname);
  luaL_setfuncs(L, meta, 0);
  lua_newtable(L);
  luaL_setfuncs(L, methods, 0);
  lua_getfield(L, -2, "__index");
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    lua_setfield(L, -2, "__index");
  } else {
    /* keep the methods table reachable for completion and help */
    lua_pop(L, 1);
    lua_setfield(L, -2, "methods");
  }
  lua_pushstring(L, tname);
  lua_setfield(L, -2, "__name");
  lua_pop(L, 1);
}
