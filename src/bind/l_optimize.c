/* l_optimize.c — internal.optimize: the kernel's COBYLA search (cd_optimize)
 * driven by a Lua function, for lua/optimize.lua's camdyn.optimize. */
#include <math.h>
#include <string.h>

#include "cd_optimize.h"
#include "cdlua.h"
#include "l_design.h"

/* What the callback needs: the Lua state, where the evaluator sits, and the
 * first error it raised (kept as a registry reference until the search ends). */
typedef struct lua_eval {
  lua_State *L;
  int fn;          /* stack index of the evaluator */
  int n, m;
  int err_ref;     /* LUA_NOREF, or the error value */
} lua_eval;

/* Calls eval(x) -> f, {c1, ..., cm}; a nil f marks a point that could not
 * be evaluated. An error (Ctrl-C, or the evaluator's own) stops the search. */
static int call_eval(const double *x, double *f, double *c, void *ud) {
  lua_eval *e = ud;
  lua_State *L = e->L;
  if (cd_interrupt_pending()) {
    if (e->err_ref == LUA_NOREF) {
      lua_pushliteral(L, "interrupted");
      e->err_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    return 1;
  }
  if (!lua_checkstack(L, 8)) return 1;
  lua_pushvalue(L, e->fn);
  lua_createtable(L, e->n, 0);
  for (int i = 0; i < e->n; i++) {
    lua_pushnumber(L, x[i]);
    lua_rawseti(L, -2, i + 1);
  }
  if (lua_pcall(L, 1, 2, 0) != LUA_OK) {
    if (e->err_ref == LUA_NOREF) e->err_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    else lua_pop(L, 1);
    return 1;
  }
  *f = lua_type(L, -2) == LUA_TNUMBER ? lua_tonumber(L, -2) : NAN;
  for (int k = 0; k < e->m; k++) {
    c[k] = NAN;
    if (lua_istable(L, -1)) {
      lua_rawgeti(L, -1, k + 1);
      if (lua_type(L, -1) == LUA_TNUMBER) c[k] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
  }
  lua_pop(L, 2);
  return 0;
}

static double *read_vec(lua_State *L, int t, const char *field, int n) {
  lua_getfield(L, t, field);
  if (!lua_istable(L, -1) || (n >= 0 && (int)lua_rawlen(L, -1) != n))
    cdL_error(L, "camdyn.optimize", "internal: %s must be a list of %d numbers", field, n);
  int m = (int)lua_rawlen(L, -1);
  double *v = lua_newuserdatauv(L, sizeof(double) * (m ? m : 1), 0);
  for (int i = 0; i < m; i++) {
    lua_rawgeti(L, -2, i + 1);
    v[i] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  lua_remove(L, -2);
  return v;
}

/* internal.optimize{lo = {...}, hi = {...}, x0 = {...}, m = m, eval = f,
 * xtol = t, step = s, max_evals = k} -> {x = {...}, f, feasible, violation,
 * evals, stop, reason}, error value or nil */
static int l_optimize(lua_State *L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  lua_getfield(L, 1, "lo");
  int n = lua_istable(L, -1) ? (int)lua_rawlen(L, -1) : 0;
  lua_pop(L, 1);
  cd_opt_def d = cd_opt_def_default();
  d.n = n;
  d.lo = read_vec(L, 1, "lo", n);
  d.hi = read_vec(L, 1, "hi", n);
  d.x0 = read_vec(L, 1, "x0", n);
  d.m = (int)cdL_opt_number(L, 1, "camdyn.optimize", "m", 0, 0);
  d.xtol = cdL_opt_number(L, 1, "camdyn.optimize", "xtol", d.xtol, 0);
  d.step = cdL_opt_number(L, 1, "camdyn.optimize", "step", d.step, 0);
  d.max_evals = (int)cdL_opt_number(L, 1, "camdyn.optimize", "max_evals", d.max_evals, 0);
  double *x = lua_newuserdatauv(L, sizeof(double) * (n ? n : 1), 0);
  lua_getfield(L, 1, "eval");
  luaL_checktype(L, -1, LUA_TFUNCTION);
  lua_eval e = {L, lua_gettop(L), n, d.m, LUA_NOREF};
  d.eval = call_eval;
  d.user = &e;
  cd_opt_result r;
  cd_error err;
  int st = cd_optimize(&d, x, &r, &err);
  if (st && e.err_ref == LUA_NOREF) return cdL_error(L, "camdyn.optimize", "%s", err.msg);
  if (st) {   /* stopped before any point was evaluated: only the error */
    lua_pushnil(L);
    lua_rawgeti(L, LUA_REGISTRYINDEX, e.err_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, e.err_ref);
    return 2;
  }
  static const char *const stops[] = {"converged", "max_evals", "stopped", "failed"};
  lua_createtable(L, 0, 8);
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_pushnumber(L, x[i]);
    lua_rawseti(L, -2, i + 1);
  }
  lua_setfield(L, -2, "x");
  lua_pushnumber(L, r.f);
  lua_setfield(L, -2, "f");
  lua_pushboolean(L, r.feasible);
  lua_setfield(L, -2, "feasible");
  lua_pushnumber(L, r.violation);
  lua_setfield(L, -2, "violation");
  lua_pushinteger(L, r.evals);
  lua_setfield(L, -2, "evals");
  lua_pushstring(L, stops[r.stop]);
  lua_setfield(L, -2, "stop");
  lua_pushstring(L, r.reason);
  lua_setfield(L, -2, "reason");
  if (e.err_ref != LUA_NOREF) {
    lua_rawgeti(L, LUA_REGISTRYINDEX, e.err_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, e.err_ref);
    return 2;
  }
  return 1;
}

void cdL_open_optimize(lua_State *L) {
  lua_pushcfunction(L, l_optimize);
  cdL_set_internal(L, "optimize");
}
