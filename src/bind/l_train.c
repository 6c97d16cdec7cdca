/* l_train.c — camdyn.valvetrain: the paper's mechanism, its runs and jump speed. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cd_rigid.h"
#include "cdlua.h"

/* A train is a cdL_handle (cdlua.h) on a cd_train, which borrows its cam.
 * User values: 1 = the table it was built from, 2 = the cam. */

static void train_free(void *tr) { cd_train_destroy(tr); }

const struct cd_train *cdL_checktrain(lua_State *L, int idx) {
  return cdL_handle_check(L, idx, CD_TRAIN_MT, "train");
}

/* An open model userdata's kernel model; NULL otherwise (closed ones too). */
const struct cd_model *cdL_tomodel(lua_State *L, int idx) {
  cdL_handle *t = cdL_handle_test(L, idx, CD_TRAIN_MT);
  return t ? cd_train_model(t->obj) : cdL_tocompliant(L, idx);
}

static double sub_number(lua_State *L, int tbl, const char *fn, const char *sub, const char *field,
                         double def, int required) {
  lua_getfield(L, tbl, field);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    if (required) cdL_error(L, fn, "%s.%s is required", sub, field);
    return def;
  }
  if (lua_type(L, -1) != LUA_TNUMBER)
    cdL_error(L, fn, "%s.%s must be a number (got %s)", sub, field, luaL_typename(L, -1));
  double v = lua_tonumber(L, -1);
  lua_pop(L, 1);
  return v;
}

/* A required sub-table such as rocker = {...} or spring = {...}. */
static int sub_table(lua_State *L, int idx, const char *fn, const char *name, const char *const keys[]) {
  lua_getfield(L, idx, name);
  if (!lua_istable(L, -1))
    cdL_error(L, fn, "%s must be a table (got %s)", name, luaL_typename(L, -1));
  char prefix[32];
  snprintf(prefix, sizeof prefix, "%s.", name);
  cdL_check_keys(L, -1, fn, prefix, keys);
  return lua_gettop(L);
}

/* The options as the constructor read them, into a new plain table: each
 * known key read as lua_getfield reads it (so an options table that answers
 * through __index is kept whole), the sub-tables rocker and spring likewise
 * with their own keys; values shared (the cam, a gas-force function). */
static void push_read_options(lua_State *L, int idx, const char *const keys[], const char *const rocker_keys[],
                              const char *const spring_keys[]) {
  idx = lua_absindex(L, idx);
  lua_newtable(L);
  int out = lua_gettop(L);
  for (int i = 0; keys[i]; i++) {
    lua_getfield(L, idx, keys[i]);
    const char *const *sub = strcmp(keys[i], "rocker") == 0 ? rocker_keys
                             : strcmp(keys[i], "spring") == 0 ? spring_keys : NULL;
    if (sub && lua_istable(L, -1)) {
      int from = lua_gettop(L);
      lua_newtable(L);
      for (int j = 0; sub[j]; j++) {
        lua_getfield(L, from, sub[j]);
        lua_setfield(L, -2, sub[j]);
      }
      lua_replace(L, from);
    }
    lua_setfield(L, out, keys[i]);
  }
}

/* camdyn.valvetrain{cam = ..., cam_inertia = I20, tappet_mass = m3,
 *   rocker = {inertia = I40, l1 = .., l2 = ..}, valve_mass = m5,
 *   spring = {stiffness = c, preload = b}, gas_force = F | function(phi), gravity = g, lash = l} */
static int l_valvetrain(lua_State *L) {
  static const char *const keys[] = {"cam", "cam_inertia", "tappet_mass", "rocker", "valve_mass",
                                     "spring", "gas_force", "gravity", "lash", NULL};
  static const char *const rocker_keys[] = {"inertia", "l1", "l2", "small_angle", NULL};
  static const char *const spring_keys[] = {"stiffness", "preload", NULL};
  const char *fn = "camdyn.valvetrain";
  luaL_checktype(L, 1, LUA_TTABLE);
  cdL_check_keys(L, 1, fn, "", keys);
  cd_train_def d = cd_train_def_default();
  lua_getfield(L, 1, "cam");
  if (!luaL_testudata(L, -1, CD_CAM_MT))
    return cdL_error(L, fn, "cam must be a camdyn cam, e.g. camdyn.cam.eccentric{...} (got %s)",
                     luaL_typename(L, -1));
  d.cam = cdL_checkcam(L, -1);
  int cam_idx = lua_gettop(L);
  if (cd_cam_follower(d.cam)->kind == CD_FOLLOWER_OSCILLATING)
    return cdL_error(L, fn, "the paper's mechanism needs a translating tappet (flat, knife or roller "
                            "follower); an oscillating follower is for cam geometry");
  d.cam_inertia = cdL_opt_number(L, 1, fn, "cam_inertia", 0.0, 0);
  d.tappet_mass = cdL_opt_number(L, 1, fn, "tappet_mass", 0.0, 0);
  d.valve_mass = cdL_opt_number(L, 1, fn, "valve_mass", 0.0, 0);
  d.gravity = cdL_opt_number(L, 1, fn, "gravity", 9.81, 0);
  d.lash = cdL_opt_number(L, 1, fn, "lash", 0.0, 0);   /* valve lash at the valve, m (issue 23.2) */
  int ri = sub_table(L, 1, fn, "rocker", rocker_keys);
  d.rocker_inertia = sub_number(L, ri, fn, "rocker", "inertia", 0.0, 0);
  d.l1 = sub_number(L, ri, fn, "rocker", "l1", 0.0, 1);
  d.l2 = sub_number(L, ri, fn, "rocker", "l2", 0.0, 1);
  lua_getfield(L, ri, "small_angle");
  if (!lua_isnil(L, -1) && !lua_isboolean(L, -1))
    return cdL_error(L, fn, "rocker.small_angle must be true (the paper's psi' = y' phi'/l1) or false (exact) (got %s)",
                     luaL_typename(L, -1));
  d.rocker_exact = lua_isboolean(L, -1) && !lua_toboolean(L, -1);
  lua_pop(L, 1);
  int si = sub_table(L, 1, fn, "spring", spring_keys);
  d.stiffness = sub_number(L, si, fn, "spring", "stiffness", 0.0, 1);
  d.preload = sub_number(L, si, fn, "spring", "preload", 0.0, 0);
  /* gas force: a number, or a function of phi sampled once */
  enum { NGAS = 720 };
  double *ga = NULL, *gv = NULL;
  lua_getfield(L, 1, "gas_force");
  if (lua_isfunction(L, -1)) {
    int fi = lua_gettop(L);
    ga = lua_newuserdatauv(L, sizeof(double) * NGAS, 0);
    gv = lua_newuserdatauv(L, sizeof(double) * NGAS, 0);
    for (int i = 0; i < NGAS; i++) {
      ga[i] = 2.0 * CD_PI * i / NGAS;
      lua_pushvalue(L, fi);
      lua_pushnumber(L, ga[i]);
      if (lua_pcall(L, 1, 1, 0) != LUA_OK)
        return cdL_error(L, fn, "gas_force failed at phi = %f rad: %s", ga[i], cdL_errtext(L, -1));
      if (lua_type(L, -1) != LUA_TNUMBER || !isfinite(lua_tonumber(L, -1)))
        return cdL_error(L, fn, "gas_force must return a finite number, N (got %s at phi = %f rad)",
                         luaL_typename(L, -1), ga[i]);
      gv[i] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    d.gas_angle = ga;
    d.gas_value = gv;
    d.gas_n = NGAS;
  } else if (!lua_isnil(L, -1)) {
    d.gas_force = cdL_opt_number(L, 1, fn, "gas_force", 0.0, 0);
  }
  /* the options as they were read: a copy, so changing the caller's table
     later changes nothing here */
  push_read_options(L, 1, keys, rocker_keys, spring_keys);
  int opts = lua_gettop(L);
  cdL_handle *t = cdL_handle_new(L, CD_TRAIN_MT, 2, train_free);
  lua_pushvalue(L, opts);
  lua_setiuservalue(L, -2, 1);
  lua_pushvalue(L, cam_idx);
  lua_setiuservalue(L, -2, 2);
  /* the options' __index and gas_force ran Lua code: the cam may be closed now */
  cdL_handle *camh = cdL_handle_test(L, cam_idx, CD_CAM_MT);
  if (!camh) return cdL_error(L, fn, "cam is closed (its __close or __gc has run)");
  d.cam = camh->obj;
  cd_error err;
  cd_train *tr = cd_train_create(&d, &err);
  if (!tr) return cdL_error(L, fn, "%s", err.msg);
  cdL_handle_set(t, tr, camh);
  return 1;
}

/* ------------------------------------------------------------------ runs */


/* Calls the user's Lua torque; a Lua error is kept for the message. */
double cdL_lua_torque(void *ud, double t, double phi, double omega, int *failed) {
  cdL_torque_cb *cb = ud;
  lua_State *L = cb->L;
  lua_pushvalue(L, cb->fidx);
  lua_pushnumber(L, t);
  lua_pushnumber(L, phi);
  lua_pushnumber(L, omega);
  if (lua_pcall(L, 3, 1, 0) != LUA_OK) {
    if (cb->errref == LUA_NOREF) cb->errref = luaL_ref(L, LUA_REGISTRYINDEX);
    else lua_pop(L, 1);
    *failed = 1;
    return 0.0;
  }
  if (lua_type(L, -1) != LUA_TNUMBER) {
    lua_pushfstring(L, "it returned %s, not a number (N m)", luaL_typename(L, -1));
    if (cb->errref == LUA_NOREF) cb->errref = luaL_ref(L, LUA_REGISTRYINDEX);
    else lua_pop(L, 1);
    lua_pop(L, 1);
    *failed = 1;
    return 0.0;
  }
  double M = lua_tonumber(L, -1);
  lua_pop(L, 1);
  return M;
}

static int opt_present(lua_State *L, int idx, const char *k) {
  lua_getfield(L, idx, k);
  int p = !lua_isnil(L, -1);
  lua_pop(L, 1);
  return p;
}

/* The integrator's options rtol, atol and method. */
static void read_integrator(lua_State *L, int idx, const char *fn, cd_run_def *r) {
  r->rtol = cdL_opt_number(L, idx, fn, "rtol", r->rtol, 0);
  r->atol = cdL_opt_number(L, idx, fn, "atol", r->atol, 0);
  lua_getfield(L, idx, "method");
  if (!lua_isnil(L, -1)) {
    const char *m = lua_tostring(L, -1);
    int mi = lua_type(L, -1) == LUA_TSTRING ? cd_method_find(m) : -1;
    if (mi < 0)
      cdL_error(L, fn, "unknown method '%s' (allowed: rk8pd, rkf45, rkck, rk4, msadams, msbdf)",
                       lua_type(L, -1) == LUA_TSTRING ? m : luaL_typename(L, -1));
    r->method = (cd_method)mi;
  }
  lua_pop(L, 1);
}

/* rk4's fixed step h (needs method = "rk4"). */
static void read_fixed_step(lua_State *L, int idx, const char *fn, cd_run_def *r) {
  if (!opt_present(L, idx, "h")) return;
  if (r->method != CD_METHOD_RK4)
    cdL_error(L, fn, "h is rk4's fixed step: it needs method = \"rk4\" (the adaptive methods choose their own steps)");
  r->h = cdL_opt_number(L, idx, fn, "h", 0, 1);
  if (!(r->h > 0)) cdL_error(L, fn, "h must be > 0 s (got %f)", r->h);
}

/* Reads train:run's options from the table at idx into out. A Lua torque
 * function is left on the stack and named in cb (its index); the caller pops
 * what this pushed with lua_settop. Shared with camdyn.sweep. */
void cdL_read_run(lua_State *L, int idx, const char *fn, cd_run_def *out, cdL_torque_cb *cb) {
  cdL_read_run_model(L, idx, fn, out, cb, 0);
}

/* As cdL_read_run, for a model that integrates its motion under a prescribed
 * speed too (speed_integrates: the compliant train), so rtol, atol, method
 * and h apply to speed = ... runs. */
void cdL_read_run_model(lua_State *L, int idx, const char *fn, cd_run_def *out, cdL_torque_cb *cb,
                        int speed_integrates) {
  static const char *const keys[] = {"speed", "revolutions", "t_end", "step", "step_angle", "torque", "omega0",
                                     "phi0", "rtol", "atol", "method", "h", "max_samples", "max_steps",
                                     "max_bytes", "crank_speed", NULL};
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx)) cdL_error(L, fn, "run options must be a table such as {speed = 3000*rpm} (got %s)",
                                      luaL_typename(L, idx));
  cdL_check_keys(L, idx, fn, "", keys);
  cd_run_def r = cd_run_def_default();
  /* crank_speed: the engine's speed, the cam turning at half of it (a four-stroke engine, issue 23.2) */
  int has_crank = opt_present(L, idx, "crank_speed");
  if (has_crank && opt_present(L, idx, "speed"))
    cdL_error(L, fn, "give speed (the cam's) or crank_speed (the engine's, twice the cam's), not both");
  int has_speed = opt_present(L, idx, "speed") || has_crank, has_torque = opt_present(L, idx, "torque");
  if (has_speed == has_torque)
    cdL_error(L, fn, has_speed ? "give speed (kinematic drive) or torque (dynamic drive), not both"
                                      : "give speed = omega (kinematic drive) or torque = M (dynamic drive)");
  r.phi0 = cdL_opt_number(L, idx, fn, "phi0", 0.0, 0);
  /* limits are checked as doubles first: 3e18 or 1e300 do not fit a size_t */
  double ms = cdL_opt_number(L, idx, fn, "max_samples", (double)r.max_samples, 0);
  if (!(ms >= 2 && ms <= 1e12 && ms == floor(ms)))
    cdL_error(L, fn, "max_samples must be a whole number from 2 to 1e12 (got %f)", ms);
  r.max_samples = (size_t)ms;
  double mst = cdL_opt_number(L, idx, fn, "max_steps", (double)r.max_steps, 0);
  if (!(mst >= 1 && mst <= 1e12 && mst == floor(mst)))
    cdL_error(L, fn, "max_steps must be a whole number from 1 to 1e12 (got %f)", mst);
  r.max_steps = (size_t)mst;
  double mb = cdL_opt_number(L, idx, fn, "max_bytes", (double)r.max_bytes, 0);
  if (!(mb >= 1e3 && mb <= 1e15 && mb == floor(mb)))
    cdL_error(L, fn, "max_bytes must be a whole number of bytes from 1e3 to 1e15 (got %f)", mb);
  r.max_bytes = (size_t)mb;
  if (opt_present(L, idx, "step") && opt_present(L, idx, "step_angle"))
    cdL_error(L, fn, "give step (s) or step_angle (rad), not both");
  cb->L = L;
  cb->fidx = 0;
  cb->errref = LUA_NOREF;
  if (has_speed) {
    r.drive = CD_DRIVE_SPEED;
    if (has_crank) {
      double wc = cdL_opt_number(L, idx, fn, "crank_speed", 0, 1);
      if (!(wc > 0)) cdL_error(L, fn, "crank_speed must be > 0 rad/s (got %f)", wc);
      r.speed = 0.5 * wc;
    } else {
      r.speed = cdL_opt_number(L, idx, fn, "speed", 0, 1);
      if (!(r.speed > 0)) cdL_error(L, fn, "speed must be > 0 rad/s (got %f)", r.speed);
    }
    static const char *const dyn_only[] = {"omega0", "rtol", "atol", "method", "h", "max_steps", NULL};
    /* the rigid model's motion under a prescribed speed is exact from the cam;
       a model that integrates it takes the integrator's options (not omega0) */
    for (int i = 0; dyn_only[i] && !(speed_integrates && i > 0); i++)
      if (opt_present(L, idx, dyn_only[i]))
        cdL_error(L, fn, "%s applies to dynamic runs (torque = ...), not to speed = ...", dyn_only[i]);
    if (speed_integrates) {
      read_integrator(L, idx, fn, &r);
      read_fixed_step(L, idx, fn, &r);
    }
    int has_rev = opt_present(L, idx, "revolutions"), has_t = opt_present(L, idx, "t_end");
    if (has_rev && has_t) cdL_error(L, fn, "give revolutions or t_end, not both");
    if (has_t) {
      r.t_end = cdL_opt_number(L, idx, fn, "t_end", 0, 1);
    } else {
      double rev = cdL_opt_number(L, idx, fn, "revolutions", 1.0, 0);
      if (!(rev > 0)) cdL_error(L, fn, "revolutions must be > 0 (got %f)", rev);
      r.t_end = rev * 2.0 * CD_PI / r.speed;
    }
    r.step = cdL_opt_number(L, idx, fn, "step", 0.5 * CD_PI / 180.0 / r.speed, 0);
    if (opt_present(L, idx, "step_angle")) {
      double a = cdL_opt_number(L, idx, fn, "step_angle", 0, 1);
      if (!(a > 0)) cdL_error(L, fn, "step_angle must be > 0 rad (got %f)", a);
      r.step = a / r.speed;
    }
    /* what the user gave, when a speed too slow makes the times it sets
       overflow (speed = 5e-324 said "t_end must be > 0 (got inf)") */
    if (!has_t && !isfinite(r.t_end))
      cdL_error(L, fn, "speed = %f rad/s is too slow for revolutions = %f: the run would last longer than any time "
                "a double holds", r.speed, cdL_opt_number(L, idx, fn, "revolutions", 1.0, 0));
    if (!isfinite(r.step))
      cdL_error(L, fn, "speed = %f rad/s is too slow for the samples %s: each would be longer than any time a "
                "double holds; give step in s", r.speed, opt_present(L, idx, "step_angle") ? "step_angle sets"
                                                                                          : "half a degree apart");
  } else {
    if (opt_present(L, idx, "revolutions"))
      cdL_error(L, fn, "revolutions needs speed = ...; a dynamic run takes t_end");
    r.t_end = cdL_opt_number(L, idx, fn, "t_end", 0, 1);
    r.omega0 = cdL_opt_number(L, idx, fn, "omega0", 0.0, 0);
    read_integrator(L, idx, fn, &r);
    double w = fabs(r.omega0);
    double def_step = w > 0 ? fmin(0.5 * CD_PI / 180.0 / w, r.t_end / 100.0) : r.t_end / 2000.0;
    r.step = cdL_opt_number(L, idx, fn, "step", def_step, 0);
    if (opt_present(L, idx, "step_angle")) {
      double a = cdL_opt_number(L, idx, fn, "step_angle", 0, 1);
      if (!(a > 0)) cdL_error(L, fn, "step_angle must be > 0 rad (got %f)", a);
      if (!(w > 0))
        cdL_error(L, fn, "step_angle needs omega0 > 0 in a dynamic run (the angle per sample is step_angle = "
                         "omega0 * step); give step in s instead");
      r.step = a / w;
    }
    read_fixed_step(L, idx, fn, &r);
    lua_getfield(L, idx, "torque");
    int ti = lua_gettop(L);
    if (lua_type(L, ti) == LUA_TNUMBER) {
      r.drive = CD_DRIVE_TORQUE;
      r.torque = lua_tonumber(L, ti);
    } else if (lua_istable(L, ti)) {
      static const char *const mkeys[] = {"stall", "no_load_speed", NULL};
      cdL_check_keys(L, ti, fn, "torque.", mkeys);
      r.drive = CD_DRIVE_MOTOR;
      r.stall = sub_number(L, ti, fn, "torque", "stall", 0, 1);
      r.no_load_speed = sub_number(L, ti, fn, "torque", "no_load_speed", 0, 1);
    } else if (lua_isfunction(L, ti)) {
      r.drive = CD_DRIVE_FUNCTION;
      cb->fidx = ti;
      r.torque_fn = cdL_lua_torque;
      r.torque_ud = cb;
    } else {
      cdL_error(L, fn, "torque must be a number (N m), {stall = M0, no_load_speed = w0} or "
                              "a function(t, phi, omega) (got %s)", luaL_typename(L, ti));
    }
  }
  *out = r;
}

/* train:run{speed = w, revolutions = n | t_end = T, step = dt}            kinematic
 * train:run{torque = M | {stall, no_load_speed} | f, t_end = T, omega0, phi0,
 *           rtol, atol, method, step}                                       dynamic */
static int train_run(lua_State *L) {
  cdL_checktrain(L, 1);
  return cdL_run_model(L, "train:run", 0);
}

static int train_jump_speed(lua_State *L) {
  const cd_train *tr = cdL_checktrain(L, 1);
  double at;
  lua_pushnumber(L, cd_train_jump_speed(tr, &at));
  lua_pushnumber(L, at);
  return 2;
}

static void setnum(lua_State *L, const char *k, double v) {
  lua_pushnumber(L, v);
  lua_setfield(L, -2, k);
}

/* The constant terms of the equation of motion, for explain() and tests. */
static int train_terms(lua_State *L) {
  const cd_train *tr = cdL_checktrain(L, 1);
  cd_train_terms T = cd_train_get_terms(tr);
  lua_newtable(L);
  setnum(L, "A", T.A);
  setnum(L, "B", T.B);
  setnum(L, "B_tappet", T.B_tappet);
  setnum(L, "B_rocker", T.B_rocker);
  setnum(L, "B_valve", T.B_valve);
  setnum(L, "ratio", T.ratio);
  setnum(L, "G3", T.G3);
  setnum(L, "G5", T.G5);
  return 1;
}

/* The model evaluated at one state: every channel, as a table. */
static int train_state(lua_State *L) {
  const cd_train *tr = cdL_checktrain(L, 1);
  double phi = luaL_checknumber(L, 2), omega = luaL_optnumber(L, 3, 0.0), alpha = luaL_optnumber(L, 4, 0.0);
  double out[CD_NCHANNEL];
  cd_train_eval(tr, 0.0, phi, omega, alpha, 0.0, cd_train_torque(tr, phi, omega, alpha), out);
  lua_createtable(L, 0, CD_NCHANNEL);
  for (int i = 1; i < CD_NCHANNEL; i++) setnum(L, cd_channel_name(i), out[i]);
  return 1;
}

static int train_gas_force(lua_State *L) {
  lua_pushnumber(L, cd_train_gas_force(cdL_checktrain(L, 1), luaL_checknumber(L, 2)));
  return 1;
}

/* train:params(): the options it was built from, as a fresh copy each call:
 * a train is immutable, so what a caller changes in the table it got shows
 * nowhere else (not in later calls, nor in train:with). */
static int train_params(lua_State *L) {
  cdL_checktrain(L, 1);
  lua_getiuservalue(L, 1, 1);
  cdL_push_copy(L, -1, "the train's options");
  return 1;
}

static int train_cam(lua_State *L) {
  cdL_checktrain(L, 1);
  lua_getiuservalue(L, 1, 2);
  return 1;
}

/* __gc and __close: histories borrow the train, so it is freed with the last. */
static int train_gc(lua_State *L) {
  cdL_handle_close(luaL_checkudata(L, 1, CD_TRAIN_MT));
  return 0;
}

static int train_tostring(lua_State *L) {
  luaL_checkudata(L, 1, CD_TRAIN_MT);
  lua_pushliteral(L, "valvetrain");
  return 1;
}

void cdL_open_train(lua_State *L, int camdyn) {
  static const luaL_Reg methods[] = {
    {"run", train_run}, {"jump_speed", train_jump_speed}, {"terms", train_terms},
    {"state", train_state}, {"gas_force", train_gas_force}, {"params", train_params},
    {"cam", train_cam}, {NULL, NULL}
  };
  static const luaL_Reg meta[] = {
    {"__gc", train_gc}, {"__close", train_gc}, {"__tostring", train_tostring}, {NULL, NULL}
  };
  cdL_new_type(L, CD_TRAIN_MT, methods, meta);
  cdL_handle_type(L, CD_TRAIN_MT);
  lua_pushcfunction(L, l_valvetrain);
  lua_setfield(L, camdyn, "valvetrain");
}
