/* l_history.c — time histories of any model: channels, interpolation,
 * extremes, events, CSV. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cd_history.h"
#include "cd_rigid.h"
#include "cd_sweep.h"
#include "cdlua.h"

enum { MAXCH = 256 };

/* A history is a cdL_handle (cdlua.h) on a cd_history, which borrows its
 * model. User value 1: the model (train) the history came from, kept alive. */

static void hist_free(void *h) { cd_history_destroy(h); }

static cd_history *checkhist(lua_State *L, int idx) {
  return cdL_handle_check(L, idx, CD_HISTORY_MT, "history");
}

/* The userdata comes first, empty, so an allocation error cannot leak the
 * kernel history; cdL_set_history fills it. */
void cdL_new_history(lua_State *L, int model_idx) {
  model_idx = lua_absindex(L, model_idx);
  cdL_handle_new(L, CD_HISTORY_MT, 1, hist_free);
  lua_pushvalue(L, model_idx);
  lua_setiuservalue(L, -2, 1);
}

/* h borrows the model of user value 1 (open or closed: h's run held it).
 * Its memory is the kernel's, which Lua's collector does not see: a step of
 * the collector as if h's bytes had been allocated in Lua, so that a loop of
 * runs frees the histories it no longer holds at the pace it makes them (a
 * compliant run's history is about 1 MB: 41 runs in a loop held 41 MB and
 * faulted in fresh pages for each, a third of the run's processor time). */
void cdL_set_history(lua_State *L, int idx, cd_history *h) {
  cdL_handle *x = luaL_checkudata(L, idx, CD_HISTORY_MT);
  lua_getiuservalue(L, idx, 1);
  cdL_handle *model = cdL_tohandle(L, -1);
  lua_pop(L, 1);
  cdL_handle_set(x, h, model);
  size_t kb = h ? cd_history_bytes(h) / 1024 : 0;
  if (kb > 0) lua_gc(L, LUA_GCSTEP, kb > INT_MAX ? INT_MAX : (int)kb);
}

/* model:run{...} for any model at index 1 (its type's run): the options
 * read (a Lua torque function held on the stack while it runs), a history
 * userdata made first so nothing leaks, the model held open while Lua code
 * may run, and a Lua torque's error appended to the run's. */
int cdL_run_model(lua_State *L, const char *fn, int kinematic_options) {
  luaL_checktype(L, 2, LUA_TTABLE);
  lua_settop(L, 2);
  cd_run_def r;
  cdL_torque_cb cb;
  cdL_read_run_model(L, 2, fn, &r, &cb, kinematic_options);
  cdL_new_history(L, 1);
  int hidx = lua_gettop(L);
  /* held while a Lua torque may run (and close it), fetched after the last allocation */
  cdL_guard_hold(L, cdL_guard_new(L), 1);
  const cd_model *m = cdL_tomodel(L, 1);
  if (!m) return luaL_argerror(L, 1, "model is closed");
  cd_error err;
  cd_history *h = m->type->run(m, &r, &err);
  if (!h) {
    if (err.status == CD_ECALLBACK && cb.errref != LUA_NOREF) {
      lua_rawgeti(L, LUA_REGISTRYINDEX, cb.errref);
      luaL_unref(L, LUA_REGISTRYINDEX, cb.errref);
      return cdL_error(L, fn, "%s: %s", err.msg, cdL_errtext(L, -1));
    }
    if (cb.errref != LUA_NOREF) luaL_unref(L, LUA_REGISTRYINDEX, cb.errref);
    return cdL_error(L, fn, "%s", err.msg);
  }
  if (cb.errref != LUA_NOREF) luaL_unref(L, LUA_REGISTRYINDEX, cb.errref);
  cdL_set_history(L, hidx, h);
  lua_pushvalue(L, hidx);   /* returning closes the guard above hidx */
  return 1;
}

/* The channel of a history named at arg, or an error listing its channels. */
static int check_channel(lua_State *L, const cd_history *h, int arg, const char *fname) {
  const char *name = luaL_checkstring(L, arg);
  int ch = cd_history_channel(h, name);
  if (ch < 0) {
    const cd_model_type *ty = cd_history_type(h);   /* static: the buffer may allocate and free h */
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    for (int i = 0; i < ty->nchannel; i++) {
      if (i) luaL_addstring(&b, ", ");
      luaL_addstring(&b, ty->channel_name[i]);
    }
    luaL_pushresult(&b);
    cdL_error(L, fname, "unknown channel '%s' (channels: %s)", name, lua_tostring(L, -1));
  }
  return ch;
}

/* The channel named at arg of the history at index 1: the name is converted
 * first (a number becomes a string: an allocation, which may run a finalizer
 * that closes the history), the history fetched after it. */
static int channel_of(lua_State *L, int arg, const char *fname) {
  luaL_checkstring(L, arg);
  return check_channel(L, checkhist(L, 1), arg, fname);
}

static int h_len(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)cd_history_size(checkhist(L, 1)));
  return 1;
}

static int h_channels(lua_State *L) {
  const cd_model_type *ty = cd_history_type(checkhist(L, 1));   /* static: outlives h */
  int nc = ty->nchannel;
  lua_createtable(L, nc, 0);
  for (int i = 0; i < nc; i++) {
    lua_pushstring(L, ty->channel_name[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

static int h_unit(lua_State *L) {
  int ch = channel_of(L, 2, "h:unit");
  lua_pushstring(L, cd_history_channel_unit(checkhist(L, 1), ch));
  return 1;
}

/* Bindings re-fetch h after allocating (a finalizer may close it: cdlua.h). */
static int h_get(lua_State *L) {
  int ch = channel_of(L, 2, "h:get");
  const cd_history *h;
  size_t n = cd_history_size(h = checkhist(L, 1));
  double out[MAXCH];
  lua_createtable(L, n < 0x7fffffff ? (int)n : 0, 0);
  h = checkhist(L, 1);
  for (size_t i = 0; i < n; i++) {
    cd_history_sample(h, i, out);
    lua_pushnumber(L, out[ch]);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

static void push_all(lua_State *L, const cd_history *h, const double *out) {
  const cd_model_type *ty = cd_history_type(h);   /* static: outlives h */
  int nc = ty->nchannel;
  lua_createtable(L, 0, nc);
  for (int i = 0; i < nc; i++) {
    lua_pushnumber(L, out[i]);
    lua_setfield(L, -2, ty->channel_name[i]);
  }
}

static double check_finite(lua_State *L, int i, const char *fname, const char *what) {
  if (lua_type(L, i) != LUA_TNUMBER) cdL_error(L, fname, "%s must be a number (got %s)", what, luaL_typename(L, i));
  double v = lua_tonumber(L, i);
  if (!isfinite(v)) cdL_error(L, fname, "%s must be finite (got %f)", what, v);
  return v;
}

static int h_at(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  double t = check_finite(L, 2, "h:at", "t");
  double out[MAXCH];
  cd_error err;
  if (cd_history_at(h, t, out, &err)) return cdL_error(L, "h:at", "%s", err.msg);
  push_all(L, h, out);
  return 1;
}

static int h_at_angle(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  double phi = check_finite(L, 2, "h:at_angle", "phi");
  double out[MAXCH];
  cd_error err;
  if (cd_history_at_angle(h, phi, out, &err)) return cdL_error(L, "h:at_angle", "%s", err.msg);
  push_all(L, h, out);
  return 1;
}

static int extreme(lua_State *L, int sign, const char *fname) {
  int ch = channel_of(L, 2, fname);
  const cd_history *h = checkhist(L, 1);
  double v, t;
  cd_history_extreme(h, ch, sign, &v, &t);
  lua_pushnumber(L, v);
  lua_pushnumber(L, t);
  return 2;
}
static int h_max(lua_State *L) { return extreme(L, +1, "h:max"); }
static int h_min(lua_State *L) { return extreme(L, -1, "h:min"); }

/* min and max over the samples only: cheap, for summaries; NaN wins */
static int h_range(lua_State *L) {
  int ch = channel_of(L, 2, "h:range");
  const cd_history *h = checkhist(L, 1);
  double lo = HUGE_VAL, hi = -HUGE_VAL, out[MAXCH];
  for (size_t i = 0; i < cd_history_size(h); i++) {
    cd_history_sample(h, i, out);
    if (out[ch] != out[ch]) { lo = hi = NAN; break; }
    if (out[ch] < lo) lo = out[ch];
    if (out[ch] > hi) hi = out[ch];
  }
  lua_pushnumber(L, lo);
  lua_pushnumber(L, hi);
  return 2;
}

/* Every channel's smallest and largest sample in one pass: {name = {lo, hi}}. */
static int h_ranges(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  const cd_model_type *ty = cd_history_type(h);   /* static: outlives h */
  int nc = cd_history_nchannel(h);
  double lo[MAXCH], hi[MAXCH], out[MAXCH];
  for (int c = 0; c < nc; c++) { lo[c] = HUGE_VAL; hi[c] = -HUGE_VAL; }
  for (size_t i = 0; i < cd_history_size(h); i++) {
    cd_history_sample(h, i, out);
    for (int c = 0; c < nc; c++) {
      if (out[c] != out[c]) lo[c] = hi[c] = NAN;
      if (out[c] < lo[c]) lo[c] = out[c];
      if (out[c] > hi[c]) hi[c] = out[c];
    }
  }
  lua_createtable(L, 0, nc);
  for (int c = 0; c < nc; c++) {
    lua_createtable(L, 2, 0);
    lua_pushnumber(L, lo[c]);
    lua_rawseti(L, -2, 1);
    lua_pushnumber(L, hi[c]);
    lua_rawseti(L, -2, 2);
    lua_setfield(L, -2, ty->channel_name[c]);
  }
  return 1;
}

static int h_slice(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  double t0 = check_finite(L, 2, "h:slice", "t0"), t1 = check_finite(L, 3, "h:slice", "t1");
  lua_getiuservalue(L, 1, 1);
  cdL_new_history(L, -1);
  h = checkhist(L, 1);
  cd_error err;
  cd_history *s = cd_history_slice(h, t0, t1, &err);
  if (!s) return cdL_error(L, "h:slice", "%s", err.msg);
  cdL_set_history(L, -1, s);
  return 1;
}

typedef struct csv_out { const cd_history *h; const int *chans; int n; } csv_out;

static int write_csv(FILE *fp, void *ud) {
  const csv_out *o = ud;
  for (int c = 0; c < o->n; c++)
    if (fprintf(fp, "%s%s [%s]", c ? "," : "", cd_history_channel_name(o->h, o->chans[c]),
                cd_history_channel_unit(o->h, o->chans[c])) < 0) return -1;
  if (fputc('\n', fp) == EOF) return -1;
  double out[MAXCH];
  for (size_t i = 0; i < cd_history_size(o->h); i++) {
    cd_history_sample(o->h, i, out);
    for (int c = 0; c < o->n; c++)
      if (fprintf(fp, "%s%.10g", c ? "," : "", out[o->chans[c]]) < 0) return -1;
    if (fputc('\n', fp) == EOF) return -1;
  }
  return 0;
}

/* h:csv(path [, names]): header "name [unit]", through cdL_write_atomic. */
static int h_csv(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  const char *path = cdL_checkpath(L, 2, "h:csv");
  int nc = cd_history_nchannel(h);
  int chans[MAXCH * 4], n = 0;
  if (lua_isnoneornil(L, 3)) {
    for (int i = 0; i < nc; i++) chans[n++] = i;
  } else {
    luaL_checktype(L, 3, LUA_TTABLE);
    lua_Integer m = (lua_Integer)lua_rawlen(L, 3);
    if (m < 1 || m > MAXCH * 4)
      return cdL_error(L, "h:csv", "names must list 1 to %d channels (got %d)", MAXCH * 4, (int)m);
    for (int i = 0; i < (int)m; i++) {
      lua_rawgeti(L, 3, i + 1);
      /* the name converted first, the history fetched after: a conversion
         allocates, and a finalizer may close the history meanwhile */
      luaL_checkstring(L, -1);
      chans[n++] = check_channel(L, checkhist(L, 1), -1, "h:csv");
      lua_pop(L, 1);
    }
  }
  csv_out o = {checkhist(L, 1), chans, n};   /* after the last allocation */
  char msg[512];
  if (cdL_write_atomic(path, write_csv, &o, msg, sizeof msg) != 0) return cdL_error(L, "h:csv", "%s", msg);
  lua_pushvalue(L, 2);
  return 1;
}

/* The model the history came from (h:train() for the paper's train). */
static int h_model(lua_State *L) {
  checkhist(L, 1);
  lua_getiuservalue(L, 1, 1);
  return 1;
}

/* h:events(): {kind, t, phi, speed [, value]} for each event, in time order. */
static int h_events(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  const cd_model_type *ty = cd_history_type(h);
  size_t n = cd_history_event_count(h);
  lua_createtable(L, n < 0x7fffffff ? (int)n : 0, 0);
  for (size_t i = 0; i < n; i++) {
    cd_event_record ec = *cd_history_event(checkhist(L, 1), i), *e = &ec;
    lua_createtable(L, 0, 5);
    lua_pushstring(L, e->kind >= 0 && e->kind < ty->nevent_kind ? ty->event_kind_name[e->kind] : "?");
    lua_setfield(L, -2, "kind");
    lua_pushnumber(L, e->t);
    lua_setfield(L, -2, "t");
    lua_pushnumber(L, e->phi);
    lua_setfield(L, -2, "phi");
    lua_pushnumber(L, e->speed);
    lua_setfield(L, -2, "speed");
    if (e->value != 0.0) {
      lua_pushnumber(L, e->value);
      lua_setfield(L, -2, "value");
    }
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

/* h:measure(name): one of the sweep's C measures on this history. */
static int h_measure(lua_State *L);

/* Plain facts about the run, for summaries. */
static int h_info(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  const cd_run_def rd = *cd_history_run_def(h), *r = &rd;   /* read before allocating */
  double t0 = cd_history_t0(h), t1 = cd_history_t1(h);
  size_t size = cd_history_size(h), bytes = cd_history_bytes(h), nev = cd_history_event_count(h);
  const cd_history_stats st = *cd_history_stats_of(h);
  static const char *const drives[] = {"speed", "torque", "motor", "function"};
  lua_newtable(L);
  lua_pushstring(L, cd_history_type(h)->name);
  lua_setfield(L, -2, "model");
  lua_pushstring(L, drives[r->drive]);
  lua_setfield(L, -2, "drive");
  lua_pushnumber(L, r->drive == CD_DRIVE_SPEED ? r->speed : r->omega0);
  lua_setfield(L, -2, r->drive == CD_DRIVE_SPEED ? "speed" : "omega0");
  if (r->drive == CD_DRIVE_TORQUE) {
    lua_pushnumber(L, r->torque);
    lua_setfield(L, -2, "torque");
  } else if (r->drive == CD_DRIVE_MOTOR) {
    lua_pushnumber(L, r->stall);
    lua_setfield(L, -2, "stall");
    lua_pushnumber(L, r->no_load_speed);
    lua_setfield(L, -2, "no_load_speed");
  }
  lua_pushnumber(L, t0);
  lua_setfield(L, -2, "t0");
  lua_pushnumber(L, t1);
  lua_setfield(L, -2, "t1");
  lua_pushnumber(L, r->step);
  lua_setfield(L, -2, "step");
  lua_pushinteger(L, (lua_Integer)size);
  lua_setfield(L, -2, "samples");
  lua_pushinteger(L, (lua_Integer)bytes);
  lua_setfield(L, -2, "bytes");
  lua_pushinteger(L, (lua_Integer)nev);
  lua_setfield(L, -2, "events");
  if (r->drive != CD_DRIVE_SPEED || st.steps > 0) {
    const cd_history_stats *s = &st;
    lua_pushstring(L, cd_method_name(r->method));
    lua_setfield(L, -2, "method");
    lua_pushinteger(L, (lua_Integer)s->steps);
    lua_setfield(L, -2, "steps");
    lua_pushinteger(L, (lua_Integer)s->rejected);
    lua_setfield(L, -2, "rejected");
    lua_pushinteger(L, (lua_Integer)s->rhs_evals);
    lua_setfield(L, -2, "evaluations");
    lua_pushnumber(L, r->rtol);
    lua_setfield(L, -2, "rtol");
    lua_pushnumber(L, r->atol);
    lua_setfield(L, -2, "atol");
  }
  return 1;
}

/* h[i]: sample i as a table of channels; h.contact_lost; methods. */
static int h_index(lua_State *L) {
  luaL_checkudata(L, 1, CD_HISTORY_MT);   /* a closed history's methods raise when called */
  int sample = lua_isinteger(L, 2);
  if ((sample || (lua_type(L, 2) == LUA_TSTRING && strcmp(lua_tostring(L, 2), "contact_lost") == 0)) &&
      !cdL_handle_test(L, 1, CD_HISTORY_MT))   /* ipairs(h) names no function: say which */
    return cdL_error(L, sample ? "h[i]" : "h.contact_lost",
                     "the history is closed (its __close or __gc has run): make a new one");
  if (sample) {
    const cd_history *h = checkhist(L, 1);
    lua_Integer i = lua_tointeger(L, 2);
    if (i < 1 || (lua_Unsigned)i > cd_history_size(h)) return 0;
    double out[MAXCH];
    cd_history_sample(h, (size_t)(i - 1), out);
    push_all(L, h, out);
    return 1;
  }
  if (lua_type(L, 2) == LUA_TSTRING && strcmp(lua_tostring(L, 2), "contact_lost") == 0) {
    double t, phi;
    if (!cd_history_contact_lost(checkhist(L, 1), &t, &phi)) return 0;
    lua_createtable(L, 0, 2);
    lua_pushnumber(L, t);
    lua_setfield(L, -2, "t");
    lua_pushnumber(L, phi);
    lua_setfield(L, -2, "phi");
    return 1;
  }
  luaL_getmetatable(L, CD_HISTORY_MT);
  lua_getfield(L, -1, "methods");
  lua_pushvalue(L, 2);
  lua_rawget(L, -2);
  return 1;
}

static int h_gc(lua_State *L) {
  cdL_handle_close(luaL_checkudata(L, 1, CD_HISTORY_MT));
  return 0;
}

static int h_tostring(lua_State *L) {
  const cd_history *h = checkhist(L, 1);
  lua_pushfstring(L, "history %d samples", (int)cd_history_size(h));
  return 1;
}

static int h_measure(lua_State *L) {
  const char *name = luaL_checkstring(L, 2);
  const cd_history *h = checkhist(L, 1);
  cd_measure m;
  cd_error err;
  if (cd_measure_parse(name, cd_history_type(h), &m, &err)) return cdL_error(L, "h:measure", "%s", err.msg);
  lua_pushnumber(L, cd_measure_eval(&m, h));
  return 1;
}

/* h:measures(): the names of this history's model's own measures. */
static int h_measures(lua_State *L) {
  const cd_model_type *ty = cd_history_type(checkhist(L, 1));
  lua_createtable(L, ty->nmeasure, 0);
  for (int i = 0; i < ty->nmeasure; i++) {
    lua_pushstring(L, ty->measure[i].name);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

void cdL_open_history(lua_State *L, int camdyn) {
  static const luaL_Reg methods[] = {
    {"channels", h_channels}, {"unit", h_unit}, {"get", h_get}, {"at", h_at}, {"at_angle", h_at_angle},
    {"max", h_max}, {"min", h_min}, {"range", h_range}, {"ranges", h_ranges}, {"slice", h_slice}, {"csv", h_csv},
    {"train", h_model}, {"model", h_model}, {"info", h_info}, {"events", h_events}, {"measure", h_measure},
    {"measures", h_measures}, {NULL, NULL}
  };
  static const luaL_Reg meta[] = {
    {"__index", h_index}, {"__len", h_len}, {"__gc", h_gc}, {"__close", h_gc},
    {"__tostring", h_tostring}, {NULL, NULL}
  };
  cdL_new_type(L, CD_HISTORY_MT, methods, meta);
  cdL_handle_type(L, CD_HISTORY_MT);
  /* internal.channels: the rigid train's channel names, for completion */
  lua_createtable(L, CD_NCHANNEL, 0);
  for (int i = 0; i < CD_NCHANNEL; i++) {
    lua_pushstring(L, cd_channel_name(i));
    lua_rawseti(L, -2, i + 1);
  }
  cdL_set_internal(L, "channels");
}
