/* l_compliant.c — train:compliant{...}: the valve train that floats, its
 * runs, float speed and natural modes. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cd_compliant.h"
#include "cdlua.h"

/* A compliant train is a cdL_handle (cdlua.h) on a cd_compliant, which
 * borrows its train. User values: 1 = the options it was built from, 2 = the
 * train. */

static void compliant_free(void *ct) { cd_compliant_destroy(ct); }

static const cd_compliant *checkct(lua_State *L, int idx) {
  return cdL_handle_check(L, idx, CD_COMPLIANT_MT, "compliant train");
}

const struct cd_model *cdL_tocompliant(lua_State *L, int idx) {
  cdL_handle *h = cdL_handle_test(L, idx, CD_COMPLIANT_MT);
  return h ? cd_compliant_model(h->obj) : NULL;
}

/* A number in a sub-table, absent -> def; present -> finite. */
static double field(lua_State *L, int tbl, const char *fn, const char *sub, const char *name, double def) {
  lua_getfield(L, tbl, name);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return def;
  }
  if (lua_type(L, -1) != LUA_TNUMBER)
    cdL_error(L, fn, "%s.%s must be a number (got %s)", sub, name, luaL_typename(L, -1));
  double v = lua_tonumber(L, -1);
  lua_pop(L, 1);
  if (!isfinite(v)) cdL_error(L, fn, "%s.%s must be finite (got %f)", sub, name, v);
  return v;
}

/* An optional sub-table of the options; 0 when absent. */
static int sub(lua_State *L, int opts, const char *fn, const char *name, const char *const keys[]) {
  lua_getfield(L, opts, name);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return 0;
  }
  if (!lua_istable(L, -1)) cdL_error(L, fn, "%s must be a table (got %s)", name, luaL_typename(L, -1));
  char prefix[32];
  snprintf(prefix, sizeof prefix, "%s.", name);
  cdL_check_keys(L, -1, fn, prefix, keys);
  return lua_gettop(L);
}

/* contact = {stiffness, exponent, damping | damping_ratio | restitution} */
static void read_law(lua_State *L, int opts, const char *fn, const char *name, cd_contact_def *c, int lash,
                     double *lash_out) {
  static const char *const keys[] = {"stiffness", "exponent", "damping", "damping_ratio", "restitution", NULL};
  static const char *const lkeys[] = {"stiffness", "exponent", "damping", "damping_ratio", "restitution", "lash",
                                      NULL};
  int t = sub(L, opts, fn, name, lash ? lkeys : keys);
  if (!t) return;
  c->stiffness = field(L, t, fn, name, "stiffness", c->stiffness);
  c->exponent = field(L, t, fn, name, "exponent", c->exponent);
  lua_getfield(L, t, "damping");
  int has_d = !lua_isnil(L, -1);
  lua_getfield(L, t, "damping_ratio");
  int has_z = !lua_isnil(L, -1);
  lua_getfield(L, t, "restitution");
  int has_r = !lua_isnil(L, -1);
  lua_pop(L, 3);
  if (has_d + has_z + has_r > 1)
    cdL_error(L, fn, "%s: give one of damping (N s/m), damping_ratio or restitution", name);
  if (has_d || has_z || has_r) {
    c->damping = -1.0;
    c->restitution = 0.0;
  }
  if (has_d) {
    c->damping = field(L, t, fn, name, "damping", 0.0);
    if (!(c->damping >= 0)) cdL_error(L, fn, "%s.damping must be >= 0 N s/m (got %f)", name, c->damping);
  }
  if (has_z) c->damping_ratio = field(L, t, fn, name, "damping_ratio", 0.0);
  if (has_r) {
    c->restitution = field(L, t, fn, name, "restitution", 0.0);
    if (!(c->restitution > 0.0 && c->restitution <= 1.0))
      cdL_error(L, fn, "%s.restitution must be in (0, 1] (got %f)", name, c->restitution);
  }
  if (lash) *lash_out = field(L, t, fn, name, "lash", *lash_out);
  lua_pop(L, 1);
}

/* train:compliant{contact = {...}, link = {...}, seat = {...}, spring = {...}}
 * camdyn.compliant(train, {...}) is the same function. */
static int l_compliant(lua_State *L) {
  static const char *const keys[] = {"contact", "link", "seat", "spring", NULL};
  static const char *const spring_keys[] = {"mass", "elements", "damping_ratio", "travel_to_solid", "coil_bind", NULL};
  const char *fn = "train:compliant";
  cdL_checktrain(L, 1);
  if (lua_isnoneornil(L, 2)) {
    lua_settop(L, 1);
    lua_newtable(L);
  }
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 2);
  cdL_check_keys(L, 2, fn, "", keys);
  cd_compliant_def d = cd_compliant_def_default();
  d.lash = cd_train_get_def(cdL_checktrain(L, 1))->lash;   /* the rigid train's lash, unless link.lash says */
  read_law(L, 2, fn, "contact", &d.cam, 0, NULL);
  read_law(L, 2, fn, "link", &d.link, 1, &d.lash);
  read_law(L, 2, fn, "seat", &d.seat, 0, NULL);
  int s = sub(L, 2, fn, "spring", spring_keys);
  if (s) {
    d.spring_mass = field(L, s, fn, "spring", "mass", 0.0);
    double e = field(L, s, fn, "spring", "elements", 0.0);
    if (!(e >= 0 && e <= 100 && e == floor(e)))
      cdL_error(L, fn, "spring.elements must be a whole number from 0 to 100 (got %f)", e);
    d.elements = (int)e;
    d.spring_damping_ratio = field(L, s, fn, "spring", "damping_ratio", d.spring_damping_ratio);
    /* coil bind as engineers give it: the travel to solid from the installed
       (valve closed) height, the valve lift at which the coils close up;
       coil_bind is its older name, the same length */
    int given = (lua_getfield(L, s, "travel_to_solid") != LUA_TNIL) + (lua_getfield(L, s, "coil_bind") != LUA_TNIL);
    lua_pop(L, 2);
    if (given == 2) cdL_error(L, fn, "give spring.travel_to_solid or spring.coil_bind (its older name), not both");
    d.coil_bind = field(L, s, fn, "spring", "coil_bind", 0.0);
    d.coil_bind = field(L, s, fn, "spring", "travel_to_solid", d.coil_bind);
    if (given && !(d.coil_bind > 0))
      cdL_error(L, fn, "spring.travel_to_solid must be > 0 m: the valve's lift from its seat at which the coils bind "
                "(installed height minus solid height) (got %f)", d.coil_bind);
    lua_pop(L, 1);
  }
  cdL_handle *h = cdL_handle_new(L, CD_COMPLIANT_MT, 2, compliant_free);
  cdL_push_copy(L, 2, "the compliant options");   /* kept apart from the caller's table */
  lua_setiuservalue(L, -2, 1);
  lua_pushvalue(L, 1);
  lua_setiuservalue(L, -2, 2);
  /* the options' metamethods ran Lua code: the train may be closed now */
  cdL_handle *th = cdL_handle_test(L, 1, CD_TRAIN_MT);
  if (!th) return cdL_error(L, fn, "the train is closed (its __close or __gc has run)");
  d.train = th->obj;
  cd_error err;
  cd_compliant *ct = cd_compliant_create(&d, &err);
  if (!ct) return cdL_error(L, fn, "%s", err.msg);
  cdL_handle_set(h, ct, th);
  return 1;
}

/* ct:run{...}: train:run's options. */
static int ct_run(lua_State *L) {
  checkct(L, 1);
  return cdL_run_model(L, "ct:run", 1);
}

/* rtol, atol, method and max_steps of the options at idx into r. */
static void read_solver(lua_State *L, int idx, const char *fn, cd_run_def *r) {
  r->rtol = cdL_opt_number(L, idx, fn, "rtol", r->rtol, 0);
  r->atol = cdL_opt_number(L, idx, fn, "atol", r->atol, 0);
  double ms = cdL_opt_number(L, idx, fn, "max_steps", (double)r->max_steps, 0);
  if (!(ms >= 1 && ms <= 1e12 && ms == floor(ms)))
    cdL_error(L, fn, "max_steps must be a whole number from 1 to 1e12 (got %f)", ms);
  r->max_steps = (size_t)ms;
  lua_getfield(L, idx, "method");
  if (!lua_isnil(L, -1)) {
    int m = lua_type(L, -1) == LUA_TSTRING ? cd_method_find(lua_tostring(L, -1)) : -1;
    if (m < 0) cdL_error(L, fn, "unknown method (allowed: rk8pd, rkf45, rkck, rk4, msadams, msbdf)");
    r->method = (cd_method)m;
  }
  lua_pop(L, 1);
}

/* ct:float_speed{from = w0, to = w1, scan = 12, tolerance = 1*rpm,
 * revolutions = 2, step_angle = 0.5*deg, rtol, atol, method, max_steps}
 * -> speed (rad/s), phi (unwrapped), {{speed, floats, phi}, ...} */
static int ct_float_speed(lua_State *L) {
  static const char *const keys[] = {"from", "to", "scan", "tolerance", "revolutions", "step_angle", "rtol", "atol",
                                     "method", "max_steps", NULL};
  enum { MAXSW = 64 };
  const char *fn = "ct:float_speed";
  const cd_compliant *ct = checkct(L, 1);
  if (lua_isnoneornil(L, 2)) {
    lua_settop(L, 1);
    lua_newtable(L);
  }
  luaL_checktype(L, 2, LUA_TTABLE);
  cdL_check_keys(L, 2, fn, "", keys);
  double at, wj = cd_train_jump_speed(cd_compliant_get_def(ct)->train, &at);
  if (!isfinite(wj) || !(wj > 0)) wj = 1000.0;
  cd_float_def d;
  memset(&d, 0, sizeof d);
  d.from = cdL_opt_number(L, 2, fn, "from", 0.5 * wj, 0);
  d.to = cdL_opt_number(L, 2, fn, "to", 1.5 * wj, 0);
  double scan = cdL_opt_number(L, 2, fn, "scan", 12, 0);
  d.tolerance = cdL_opt_number(L, 2, fn, "tolerance", 2.0 * CD_PI / 60.0, 0);
  d.revolutions = cdL_opt_number(L, 2, fn, "revolutions", 2, 0);
  d.step_angle = cdL_opt_number(L, 2, fn, "step_angle", 0.5 * CD_PI / 180.0, 0);
  if (!(d.from > 0 && d.to > d.from && d.to <= CD_MAX_SPEED))
    return cdL_error(L, fn, "needs 0 < from < to <= 1e6 rad/s (got %f, %f rad/s)", d.from, d.to);
  if (!(scan >= 2 && scan <= 1000 && scan == floor(scan)))
    return cdL_error(L, fn, "scan must be a whole number from 2 to 1000 (got %f)", scan);
  d.scan = (int)scan;
  if (!(d.tolerance > 0)) return cdL_error(L, fn, "tolerance must be > 0 rad/s (got %f)", d.tolerance);
  if (!(d.revolutions > 0 && d.revolutions <= 100))
    return cdL_error(L, fn, "revolutions must be in (0, 100] (got %f)", d.revolutions);
  if (!(d.step_angle > 0 && d.step_angle <= CD_PI / 6.0))
    return cdL_error(L, fn, "step_angle must be in (0, 30] deg (got %f rad)", d.step_angle);
  d.run = cd_run_def_default();
  read_solver(L, 2, fn, &d.run);
  cd_float_switch *sw = lua_newuserdatauv(L, sizeof(cd_float_switch) * MAXSW, 0);
  ct = checkct(L, 1);   /* after allocating: a finalizer may have closed it */
  cd_error err;
  double phi;
  int nsw = 0;
  double w = cd_compliant_float_speed(ct, &d, &phi, sw, MAXSW, &nsw, &err);
  if (w != w) return cdL_error(L, fn, "%s", err.msg);
  lua_pushnumber(L, w);
  lua_pushnumber(L, phi);
  lua_createtable(L, nsw, 0);
  for (int i = 0; i < nsw; i++) {
    lua_createtable(L, 0, 3);
    lua_pushnumber(L, sw[i].speed);
    lua_setfield(L, -2, "speed");
    lua_pushboolean(L, sw[i].floats);
    lua_setfield(L, -2, "floats");
    lua_pushnumber(L, sw[i].phi);
    lua_setfield(L, -2, "phi");
    lua_rawseti(L, -2, i + 1);
  }
  return 3;
}

/* ct:drop{height = h, t_end = T, step = dt, rtol, atol, method}: the valve
 * let go above its seat, the cam standing still. */
static int ct_drop(lua_State *L) {
  static const char *const keys[] = {"height", "t_end", "step", "rtol", "atol", "method", "max_steps", NULL};
  const char *fn = "ct:drop";
  checkct(L, 1);
  luaL_checktype(L, 2, LUA_TTABLE);
  cdL_check_keys(L, 2, fn, "", keys);
  double height = cdL_opt_number(L, 2, fn, "height", 0, 1);
  double t_end = cdL_opt_number(L, 2, fn, "t_end", 0.02, 0);
  double step = cdL_opt_number(L, 2, fn, "step", t_end / 2000.0, 0);
  if (!(t_end >= 1e-6 && t_end <= 100)) return cdL_error(L, fn, "t_end must be from 1e-6 to 100 s (got %f)", t_end);
  cd_run_def r = cd_run_def_default();
  read_solver(L, 2, fn, &r);
  cdL_new_history(L, 1);
  int hidx = lua_gettop(L);
  const cd_compliant *ct = checkct(L, 1);
  cd_error err;
  cd_history *h = cd_compliant_drop(ct, height, t_end, step, &r, &err);
  if (!h) return cdL_error(L, fn, "%s", err.msg);
  cdL_set_history(L, hidx, h);
  lua_pushvalue(L, hidx);
  return 1;
}

/* Appends one set of modes (seat open or closed) to the list at the top:
 * {f = Hz, seat = "open", shape = {tappet, valve, spring = {...}}}. Returns
 * 0, or the kernel's status with err filled. */
static int push_modes(lua_State *L, int seat_open, cd_error *err) {
  int n = cd_compliant_get_def(checkct(L, 1))->elements, m = 2 + n;
  double *freq = lua_newuserdatauv(L, sizeof(double) * (size_t)m, 0);
  double *shape = lua_newuserdatauv(L, sizeof(double) * (size_t)m * (size_t)m, 0);
  const cd_compliant *ct = checkct(L, 1);   /* after allocating: a finalizer may have closed it */
  int got = cd_compliant_modes(ct, seat_open, freq, shape, m, err);
  if (got < 0) {
    lua_pop(L, 2);
    return got;
  }
  int list = lua_gettop(L) - 2;
  lua_Integer at = (lua_Integer)luaL_len(L, list);
  for (int k = 0; k < got; k++) {
    lua_createtable(L, 0, 3);
    lua_pushnumber(L, freq[k]);
    lua_setfield(L, -2, "f");
    lua_pushstring(L, seat_open ? "open" : "closed");
    lua_setfield(L, -2, "seat");
    lua_createtable(L, 0, 3);
    lua_pushnumber(L, shape[k * m + 0]);
    lua_setfield(L, -2, "tappet");
    lua_pushnumber(L, shape[k * m + 1]);
    lua_setfield(L, -2, "valve");
    lua_createtable(L, n, 0);
    for (int j = 0; j < n; j++) {
      lua_pushnumber(L, shape[k * m + 2 + j]);
      lua_rawseti(L, -2, j + 1);
    }
    lua_setfield(L, -2, "spring");
    lua_setfield(L, -2, "shape");
    lua_rawseti(L, list, at + k + 1);
  }
  lua_pop(L, 2);
  return 0;
}

/* ct:modes{seat = "open" | "closed"} -> {{f = Hz, seat = ..., shape = {...}},
 * ...}: with the valve off its seat (the modes that ring during a lift) or on
 * it; both by default, the valve-open ones first, each labelled. */
static int ct_modes(lua_State *L) {
  static const char *const keys[] = {"seat", NULL};
  static const char *const seats[] = {"both", "open", "closed", NULL};
  const char *fn = "ct:modes";
  checkct(L, 1);
  int which = 0;
  if (!lua_isnoneornil(L, 2)) {
    if (!lua_istable(L, 2)) return cdL_error(L, fn, "takes {seat = \"open\" | \"closed\"} (got %s)", luaL_typename(L, 2));
    cdL_check_keys(L, 2, fn, "", keys);
    lua_getfield(L, 2, "seat");
    if (!lua_isnil(L, -1)) {
      const char *v = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
      for (which = 0; v && seats[which] && strcmp(seats[which], v); which++) {}
      if (!v || !seats[which])
        return cdL_error(L, fn, "seat must be \"open\" (the valve off its seat, as during a lift) or \"closed\" "
                         "(on it) (got %s)", v ? v : luaL_typename(L, -1));
    }
    lua_pop(L, 1);
  }
  lua_settop(L, 1);
  lua_newtable(L);
  cd_error err;
  for (int open = 1; open >= 0; open--) {
    if (which == (open ? 2 : 1)) continue;
    /* both: a set that cannot be had (a Hertzian link open at rest) is left
       out, the other kept */
    if (push_modes(L, open, &err) < 0 && which != 0) return cdL_error(L, fn, "%s", err.msg);
  }
  return 1;
}

static void setnum(lua_State *L, const char *k, double v) {
  lua_pushnumber(L, v);
  lua_setfield(L, -2, k);
}

/* ct:terms(): the model's constants (masses, stiffnesses, dampings). */
static int ct_terms(lua_State *L) {
  const cd_compliant *ct = checkct(L, 1);
  cd_compliant_terms T = cd_compliant_get_terms(ct);
  const cd_compliant_def dc = *cd_compliant_get_def(ct), *d = &dc;   /* copied: allocating may free ct */
  lua_newtable(L);
  setnum(L, "m1", T.m1);
  setnum(L, "m2", T.m2);
  setnum(L, "me", T.me);
  setnum(L, "ratio", T.ratio);
  setnum(L, "kseg", T.kseg);
  setnum(L, "cseg", T.cseg);
  const struct { const char *name; const cd_contact_def *c; double alpha; } laws[] = {
    {"contact", &d->cam, T.alpha_cam}, {"link", &d->link, T.alpha_link}, {"seat", &d->seat, T.alpha_seat}};
  for (int i = 0; i < 3; i++) {
    lua_createtable(L, 0, 5);
    setnum(L, "stiffness", laws[i].c->stiffness);
    setnum(L, "exponent", laws[i].c->exponent);
    if (laws[i].c->restitution > 0) {
      setnum(L, "restitution", laws[i].c->restitution);
      setnum(L, "alpha", laws[i].alpha);
    } else {
      setnum(L, "damping", laws[i].c->damping);
    }
    lua_setfield(L, -2, laws[i].name);
  }
  setnum(L, "lash", d->lash);
  setnum(L, "ramp", T.ramp);
  lua_createtable(L, 0, 4);
  setnum(L, "mass", d->spring_mass);
  setnum(L, "elements", d->elements);
  setnum(L, "damping_ratio", d->spring_damping_ratio);
  setnum(L, "travel_to_solid", d->coil_bind);
  setnum(L, "coil_bind", d->coil_bind);
  lua_setfield(L, -2, "spring");
  return 1;
}

/* ct:params(): the options it was built from, a fresh copy each call (a
 * compliant train is immutable: a change to what a caller got shows nowhere). */
static int ct_params(lua_State *L) {
  checkct(L, 1);
  lua_getiuservalue(L, 1, 1);
  cdL_push_copy(L, -1, "the compliant options");
  return 1;
}

static int ct_train(lua_State *L) {
  checkct(L, 1);
  lua_getiuservalue(L, 1, 2);
  return 1;
}

static int ct_gc(lua_State *L) {
  cdL_handle_close(luaL_checkudata(L, 1, CD_COMPLIANT_MT));
  return 0;
}

static int ct_tostring(lua_State *L) {
  cdL_handle *h = luaL_checkudata(L, 1, CD_COMPLIANT_MT);
  lua_pushstring(L, h->obj && !h->closed ? "compliant valvetrain" : "compliant valvetrain (closed)");
  return 1;
}

static int l_hc_alpha(lua_State *L) {
  double r = luaL_checknumber(L, 1);
  if (!(r > 0 && r <= 1)) return cdL_error(L, "internal.hunt_crossley", "r must be in (0, 1] (got %f)", r);
  lua_pushnumber(L, cd_hunt_crossley_alpha(r));
  return 1;
}

void cdL_open_compliant(lua_State *L, int camdyn) {
  static const luaL_Reg methods[] = {
    {"run", ct_run}, {"drop", ct_drop}, {"float_speed", ct_float_speed}, {"modes", ct_modes}, {"terms", ct_terms},
    {"params", ct_params}, {"train", ct_train}, {NULL, NULL}
  };
  static const luaL_Reg meta[] = {
    {"__gc", ct_gc}, {"__close", ct_gc}, {"__tostring", ct_tostring}, {NULL, NULL}
  };
  cdL_new_type(L, CD_COMPLIANT_MT, methods, meta);
  cdL_handle_type(L, CD_COMPLIANT_MT);
  lua_pushcfunction(L, l_compliant);
  lua_setfield(L, camdyn, "compliant");
  /* train:compliant is the same function */
  luaL_getmetatable(L, CD_TRAIN_MT);
  lua_getfield(L, -1, "__index");
  if (!lua_istable(L, -1)) {
    lua_pop(L, 1);
    lua_getfield(L, -1, "methods");
  }
  lua_pushcfunction(L, l_compliant);
  lua_setfield(L, -2, "compliant");
  lua_pop(L, 2);
  lua_pushcfunction(L, l_hc_alpha);
  cdL_set_internal(L, "hunt_crossley");
}
