/* l_law.c — camdyn.law: normalized motion laws as Lua values. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cd_law.h"
#include "cdlua.h"

struct cd_law *cdL_tolaw(lua_State *L, int idx) { return luaL_testudata(L, idx, CD_LAW_MT); }
const struct cd_law *cdL_checklaw(lua_State *L, int idx) { return luaL_checkudata(L, idx, CD_LAW_MT); }

/* Reads a list of 1..5 boundary values {s, s', s'', s''', s''''}. */
static int read_conditions(lua_State *L, int idx, const char *which, double out[5]) {
  if (!lua_istable(L, idx))
    cdL_error(L, "camdyn.law", "%s must be a list {s, s', s'', s''', s''''} of 1 to 5 numbers (got %s)", which,
              luaL_typename(L, idx));
  int n = (int)luaL_len(L, idx);
  if (n < 1 || n > 5)
    cdL_error(L, "camdyn.law", "%s must hold 1 to 5 values (got %d)", which, n);
  for (int i = 0; i < n; i++) {
    lua_geti(L, idx, i + 1);
    if (lua_type(L, -1) != LUA_TNUMBER)
      cdL_error(L, "camdyn.law", "%s[%d] must be a number (got %s)", which, i + 1, luaL_typename(L, -1));
    out[i] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  return n;
}

/* camdyn.law(name) or camdyn.law("poly", {s0, v0, a0, j0, q0}, {s1, v1, a1, j1, q1}) */
static int l_law(lua_State *L) {
  const char *name = luaL_checkstring(L, 1);
  cd_law *law = lua_newuserdatauv(L, sizeof *law, 0);
  memset(law, 0, sizeof *law);
  luaL_setmetatable(L, CD_LAW_MT);
  cd_error err;
  int st;
  if (strcmp(name, "poly") == 0) {
    double a0[5], a1[5];
    int n0 = read_conditions(L, 2, "the conditions at u = 0", a0);
    int n1 = read_conditions(L, 3, "the conditions at u = 1", a1);
    st = cd_law_poly(law, a0, n0, a1, n1, &err);
  } else {
    st = cd_law_named(law, name, &err);
  }
  if (st) return cdL_error(L, "camdyn.law", "%s", err.msg);
  return 1;
}

static int l_laws(lua_State *L) {
  const char *const *names = cd_law_names();
  lua_newtable(L);
  for (int i = 0; names[i]; i++) {
    lua_pushstring(L, names[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

static int law_eval(lua_State *L) {
  const cd_law *law = cdL_checklaw(L, 1);
  double u = luaL_checknumber(L, 2);
  if (!(u >= 0.0 && u <= 1.0)) return cdL_error(L, "law:eval", "u must be in [0, 1] (got %f)", u);
  double s[4];
  cd_law_eval(law, u, s);
  for (int i = 0; i < 4; i++) lua_pushnumber(L, s[i]);
  return 4;
}

static int law_peaks(lua_State *L) {
  const cd_law *law = cdL_checklaw(L, 1);
  double cv, ca, cj;
  cd_law_peaks(law, &cv, &ca, &cj);
  lua_pushnumber(L, cv);
  lua_pushnumber(L, ca);
  lua_pushnumber(L, cj);
  return 3;
}

static int law_name(lua_State *L) {
  lua_pushstring(L, cdL_checklaw(L, 1)->name);
  return 1;
}

static int law_coefficients(lua_State *L) {
  const cd_law *law = cdL_checklaw(L, 1);
  if (law->kind != CD_LAW_POLY) {
    lua_pushnil(L);
    return 1;
  }
  lua_createtable(L, law->ncoef, 0);
  for (int i = 0; i < law->ncoef; i++) {
    lua_pushnumber(L, law->coef[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

static int law_tostring(lua_State *L) {
  const cd_law *law = cdL_checklaw(L, 1);
  double cv, ca, cj;
  cd_law_peaks(law, &cv, &ca, &cj);
  char buf[160];   /* lua_pushfstring has no precision: format here */
  snprintf(buf, sizeof buf, "law %s  Cv %.4f  Ca %.4f  Cj %.4f", law->name, cv, ca, cj);
  lua_pushstring(L, buf);
  return 1;
}

static int law_close(lua_State *L) { (void)L; return 0; }

void cdL_open_law(lua_State *L, int camdyn) {
  static const luaL_Reg methods[] = {
    {"eval", law_eval}, {"peaks", law_peaks}, {"name", law_name},
    {"coefficients", law_coefficients}, {NULL, NULL}
  };
  static const luaL_Reg meta[] = {
    {"__tostring", law_tostring}, {"__gc", law_close}, {"__close", law_close}, {NULL, NULL}
  };
  cdL_new_type(L, CD_LAW_MT, methods, meta);
  lua_pushcfunction(L, l_law);
  lua_setfield(L, camdyn, "law");
  lua_pushcfunction(L, l_laws);
  lua_setfield(L, camdyn, "laws");
}
