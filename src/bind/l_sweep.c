/* l_sweep.c — the C half of camdyn.sweep: a batch of runs on worker threads,
 * measures computed in C, a progress bar on stderr. lua/sweep.lua drives it. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cd_compliant.h"
#include "cd_rigid.h"
#include "cd_sweep.h"
#include "cdlua.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* internal.now(): a monotonic clock, s. */
static int l_now(lua_State *L) {
  lua_pushnumber(L, now());
  return 1;
}

static int l_cpu_count(lua_State *L) {
  lua_pushinteger(L, cd_cpu_count());
  return 1;
}

/* internal.check_measure(name [, model]) -> unit, or an error listing the
 * known forms; for the model's type (the paper's train by default). */
static const cd_model_type *type_arg(lua_State *L, int idx) {
  const cd_model *mo = lua_isnoneornil(L, idx) ? NULL : cdL_tomodel(L, idx);
  return mo ? mo->type : cd_rigid_type();
}

static int l_check_measure(lua_State *L) {
  cd_measure m;
  cd_error err;
  if (cd_measure_parse(luaL_checkstring(L, 1), type_arg(L, 2), &m, &err))
    return cdL_error(L, "camdyn.sweep", "%s", err.msg);
  lua_pushstring(L, cd_measure_unit(&m));
  return 1;
}

/* ------------------------------------------------------------- progress */

typedef struct progress {
  double t0;          /* when the study started */
  size_t base, total; /* runs finished before this batch, runs in the study */
} progress;

static int bar_shown = 0;

/* [#########.......]  1652/2201  640 runs/s  0.9 s left — only on a terminal,
 * and only once the study has taken a second. */
static void show_progress(void *ud, size_t done, size_t n) {
  (void)n;
  const progress *p = ud;
  double el = now() - p->t0;
  if (!isatty(2) || el < 1.0 || p->total == 0) return;
  size_t d = p->base + done;
  double rate = d / el;
  double left = rate > 0 ? (p->total - d) / rate : 0;
  char bar[41];
  int filled = (int)fmin(40.0, 40.0 * d / p->total);
  for (int i = 0; i < 40; i++) bar[i] = i < filled ? '#' : '.';
  bar[40] = '\0';
  fprintf(stderr, "\r  [%s]  %zu/%zu  %.0f runs/s  %.1f s left ", bar, d, p->total, rate, left);
  fflush(stderr);
  bar_shown = 1;
}

/* internal.progress_done(): ends the bar's line if one was drawn. */
static int l_progress_done(lua_State *L) {
  (void)L;
  if (bar_shown) {
    fputs("\n", stderr);
    fflush(stderr);
  }
  bar_shown = 0;
  return 0;
}

/* ------------------------------------------------------------- batches */

/* Reads one job's run options under lua_pcall, so a bad option marks only
 * that row. Arguments: run table, job userdata pointer. */
static int read_job(lua_State *L) {
  cd_job *j = lua_touserdata(L, 2);
  cdL_torque_cb cb;
  cdL_read_run_model(L, 1, "camdyn.sweep: run", &j->run, &cb, j->model->type == cd_compliant_type());
  return 0;
}

static void push_values(lua_State *L, const double *v, int nm) {
  lua_createtable(L, nm, 0);
  for (int k = 0; k < nm; k++) {
    lua_pushnumber(L, v[k]);
    lua_rawseti(L, -2, k + 1);
  }
}

/* One serial run, under lua_pcall (arguments: the job's table, the job, the
 * measures, their count, keep, the model it runs): reads the options (a Lua
 * torque function stays on this stack while the run calls it), runs,
 * measures, and returns the history userdata when it is kept, so nothing can
 * leak on an error. */
static int serial_job(lua_State *L) {
  cd_job *j = lua_touserdata(L, 2);
  const cd_measure *m = lua_touserdata(L, 3);
  int nm = (int)lua_tointeger(L, 4), keep = lua_toboolean(L, 5);
  lua_settop(L, 6);
  int model_idx = 6;
  lua_getfield(L, 1, "run");
  cdL_torque_cb cb;
  cdL_read_run_model(L, -1, "camdyn.sweep: run", &j->run, &cb, j->model->type == cd_compliant_type());
  if (keep) cdL_new_history(L, model_idx);
  else lua_pushnil(L);
  int hidx = lua_gettop(L);
  cd_history *h = j->model->type->run(j->model, &j->run, &j->err);
  if (cb.errref != LUA_NOREF) {
    lua_rawgeti(L, LUA_REGISTRYINDEX, cb.errref);
    luaL_unref(L, LUA_REGISTRYINDEX, cb.errref);
    if (!h) {
      size_t len = strlen(j->err.msg);
      snprintf(j->err.msg + len, sizeof j->err.msg - len, ": %s", cdL_errtext(L, -1));
    }
    lua_pop(L, 1);
  }
  if (!h) {
    j->status = j->err.status;
    lua_pushnil(L);
    return 1;
  }
  if (keep) cdL_set_history(L, hidx, h);
  cd_measure_eval_all(m, nm, h, j->values);
  j->status = CD_OK;
  if (!keep) cd_history_destroy(h);
  lua_pushvalue(L, hidx);
  return 1;
}

/* The caller's Lua work while the workers run (camdyn.sweep builds its next
 * batch): called once, protected, on this thread; an error is kept at slot
 * errslot of the stack and given back as the batch's fourth result. Worker
 * threads never touch the Lua state, and the batch's models are held, so
 * Lua code here cannot free what they run on. */
typedef struct idle_ctx {
  lua_State *L;
  int fidx, errslot;
} idle_ctx;

static void lua_idle(void *ud) {
  idle_ctx *c = ud;
  if (!c->fidx) return;
  lua_State *L = c->L;
  lua_pushvalue(L, c->fidx);
  if (lua_pcall(L, 0, 0, 0) != LUA_OK) lua_replace(L, c->errslot);
}

/* internal.run_batch(jobs, measures, opts [, prepare]) -> results, interrupted, serial, prepare_error
 *   jobs     {{train = <model>, run = {...}}, ...}   (one model type)
 *   measures {"max:valve.z", ...}  (C measures)
 *   opts     {threads = n, keep = bool, base = done so far, total = n, t0 = start}
 * results[i] = {values = {...}, error = "..." | nil, history = <history> | nil};
 * the third result is true when the batch ran serially. prepare (a function)
 * is called while the batch runs (after it, when it runs serially); its error,
 * if any, is the fourth result.
 * A run with a Lua torque function makes the batch run serially here (worker
 * threads never touch the Lua state). */
static int l_run_batch(lua_State *L) {
  lua_settop(L, 4);
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  luaL_checktype(L, 3, LUA_TTABLE);
  lua_Unsigned un = lua_rawlen(L, 1), unm = lua_rawlen(L, 2);
  if (un > 1000000 || unm > 4096 || un * (unm ? unm : 1) > 50000000)
    return cdL_error(L, "camdyn.sweep", "a batch of %d runs with %d measures is too large (at most 1000000 runs, "
                     "4096 measures, 5e7 values): use a smaller batch", (int)(un > 0x7fffffff ? 0x7fffffff : un),
                     (int)(unm > 0x7fffffff ? 0x7fffffff : unm));
  size_t n = (size_t)un;
  int nm = (int)unm;
  lua_getfield(L, 3, "threads");
  lua_Integer th = luaL_optinteger(L, -1, cd_cpu_count());
  int threads = th < 1 ? 1 : th > 1024 ? 1024 : (int)th;
  lua_getfield(L, 3, "keep");
  int keep = lua_toboolean(L, -1);
  progress pg = {now(), 0, n};
  lua_getfield(L, 3, "base");
  lua_Integer base = luaL_optinteger(L, -1, 0);
  pg.base = base > 0 ? (size_t)base : 0;
  lua_getfield(L, 3, "total");
  lua_Integer total = luaL_optinteger(L, -1, (lua_Integer)n);
  pg.total = total > 0 ? (size_t)total : n;
  lua_getfield(L, 3, "t0");
  pg.t0 = luaL_optnumber(L, -1, pg.t0);
  lua_settop(L, 4);
  if (!lua_isnil(L, 4)) luaL_checktype(L, 4, LUA_TFUNCTION);
  lua_pushnil(L);   /* 5: prepare's error */
  idle_ctx idle = {L, lua_isnil(L, 4) ? 0 : 4, 5};

  size_t nalloc = n > 0 ? n : 1;
  cd_job *jobs = lua_newuserdatauv(L, sizeof(cd_job) * nalloc, 0);
  memset(jobs, 0, sizeof(cd_job) * nalloc);
  size_t nval = n * (size_t)nm;
  double *values = lua_newuserdatauv(L, sizeof(double) * (nval > 0 ? nval : 1), 0);
  char *bad = lua_newuserdatauv(L, nalloc, 0);   /* options that failed to read */
  memset(bad, 0, nalloc);
  /* the models first: the measures are parsed for their type. Each is held
     (and kept in `models`) until this returns: reading options and Lua
     torques run Lua code, which may close a model or drop it from its job. */
  int guard = cdL_guard_new(L);
  lua_createtable(L, n < 0x7fffffff ? (int)n : 0, 0);
  int models = lua_gettop(L);
  const cd_model_type *type = NULL;
  for (size_t i = 0; i < n; i++) {
    lua_rawgeti(L, 1, (lua_Integer)i + 1);
    if (!lua_istable(L, -1)) return cdL_error(L, "camdyn.sweep", "job %d is not a table", (int)i + 1);
    lua_getfield(L, -1, "train");
    const cd_model *mo = cdL_tomodel(L, -1);
    if (mo) {
      cdL_guard_hold(L, guard, -1);
      lua_pushvalue(L, -1);
      lua_rawseti(L, models, (lua_Integer)i + 1);
    }
    if (!mo) return cdL_error(L, "camdyn.sweep", "job %d has no model (a camdyn.valvetrain or compliant train)",
                              (int)i + 1);
    if (type && mo->type != type)
      return cdL_error(L, "camdyn.sweep", "every point of a study must build the same kind of model (point %d "
                       "gives a %s, the first a %s)", (int)i + 1, mo->type->name, type->name);
    type = mo->type;
    jobs[i].model = mo;
    lua_pop(L, 2);
  }
  cd_measure *m = lua_newuserdatauv(L, sizeof(cd_measure) * (nm > 0 ? nm : 1), 0);
  for (int k = 0; k < nm && type; k++) {
    lua_rawgeti(L, 2, k + 1);
    cd_error err;
    if (lua_type(L, -1) != LUA_TSTRING) return cdL_error(L, "camdyn.sweep", "measure %d must be a name", k + 1);
    if (cd_measure_parse(lua_tostring(L, -1), type, &m[k], &err)) return cdL_error(L, "camdyn.sweep", "%s", err.msg);
    lua_pop(L, 1);
  }
  int serial = 0;
  lua_newtable(L);   /* option errors by job index */
  int errs = lua_gettop(L);
  for (size_t i = 0; i < n; i++) {
    jobs[i].values = values + i * (size_t)nm;
    for (int k = 0; k < nm; k++) jobs[i].values[k] = NAN;
    lua_rawgeti(L, 1, (lua_Integer)i + 1);
    lua_pushcfunction(L, read_job);
    lua_getfield(L, -2, "run");
    lua_pushlightuserdata(L, &jobs[i]);
    if (lua_pcall(L, 2, 0, 0) != LUA_OK) {
      bad[i] = 1;
      lua_rawseti(L, errs, (lua_Integer)i + 1);
    } else if (jobs[i].run.drive == CD_DRIVE_FUNCTION) {
      serial = 1;
    }
    lua_settop(L, errs);
  }
  for (size_t i = 0; i < n; i++) {   /* once all option reading is done: still open? */
    lua_rawgeti(L, models, (lua_Integer)i + 1);
    if (!cdL_tomodel(L, -1)) return cdL_error(L, "camdyn.sweep", "the model of job %d is closed", (int)i + 1);
    lua_pop(L, 1);
  }
  lua_newtable(L);   /* kept histories by job index */
  int kept = lua_gettop(L);
  if (keep && !serial) {
    /* the workers' histories get their userdata now, empty: owning them after
       the batch then allocates nothing, so no error can leak one (the
       allocation-failure test found 16 lost when this came after) */
    for (size_t i = 0; i < n; i++) {
      if (bad[i]) continue;
      lua_rawgeti(L, models, (lua_Integer)i + 1);
      cdL_new_history(L, -1);
      lua_rawseti(L, kept, (lua_Integer)i + 1);
      lua_pop(L, 1);
    }
  }

  int interrupted = 0;
  if (serial) {
    /* the Lua torque functions need this thread: one run after another */
    for (size_t i = 0; i < n; i++) {
      if (bad[i]) continue;
      jobs[i].status = CD_EINTERRUPTED;
      cd_fail(&jobs[i].err, CD_EINTERRUPTED, "not run: the study was interrupted");
      if (cd_interrupt_pending()) { interrupted = 1; continue; }
      lua_pushcfunction(L, serial_job);
      lua_rawgeti(L, 1, (lua_Integer)i + 1);
      lua_pushlightuserdata(L, &jobs[i]);
      lua_pushlightuserdata(L, m);
      lua_pushinteger(L, nm);
      lua_pushboolean(L, keep);
      lua_rawgeti(L, models, (lua_Integer)i + 1);
      if (lua_pcall(L, 6, 1, 0) != LUA_OK) {
        bad[i] = 1;
        lua_rawseti(L, errs, (lua_Integer)i + 1);
      } else {
        if (!lua_isnil(L, -1)) lua_rawseti(L, kept, (lua_Integer)i + 1);
        if (jobs[i].status == CD_EINTERRUPTED) interrupted = 1;
      }
      lua_settop(L, kept);
      show_progress(&pg, i + 1, n);
    }
    lua_idle(&idle);
  } else {
    /* jobs whose options failed are not given to the pool */
    size_t good = 0;
    for (size_t i = 0; i < n; i++) if (!bad[i]) good++;
    cd_job *pool = lua_newuserdatauv(L, sizeof(cd_job) * (good > 0 ? good : 1), 0);
    size_t g = 0;
    for (size_t i = 0; i < n; i++) if (!bad[i]) pool[g++] = jobs[i];
    interrupted =
      cd_sweep_run_idle(pool, good, m, nm, threads, keep, show_progress, &pg, lua_idle, &idle) == CD_EINTERRUPTED;
    g = 0;
    for (size_t i = 0; i < n; i++) if (!bad[i]) jobs[i] = pool[g++];
    lua_settop(L, kept);
    /* own every history at once, before anything can raise (no allocation:
       their userdata were made before the batch ran) */
    for (size_t i = 0; i < n; i++) {
      if (!jobs[i].history) continue;
      lua_rawgeti(L, kept, (lua_Integer)i + 1);
      cdL_set_history(L, -1, jobs[i].history);
      jobs[i].history = NULL;
      lua_settop(L, kept);
    }
  }
  if (interrupted) {
    /* a clean stop: return what was finished, and let the caller go on. The
       flag is lowered (the program's hook raises only while it is up); hooks
       are left alone: one the user set is theirs, the program's is its own */
    cd_interrupt_clear();
  }

  lua_createtable(L, n < 0x7fffffff ? (int)n : 0, 0);
  int res = lua_gettop(L);
  for (size_t i = 0; i < n; i++) {
    lua_createtable(L, 0, 3);
    if (bad[i]) {
      lua_rawgeti(L, errs, (lua_Integer)i + 1);
      lua_setfield(L, -2, "error");
    } else if (jobs[i].status != CD_OK) {
      lua_pushstring(L, jobs[i].err.msg);
      lua_setfield(L, -2, "error");
      if (jobs[i].status == CD_EINTERRUPTED) {
        lua_pushboolean(L, 1);
        lua_setfield(L, -2, "interrupted");
      }
    } else {
      push_values(L, jobs[i].values, nm);
      lua_setfield(L, -2, "values");
      lua_rawgeti(L, kept, (lua_Integer)i + 1);
      lua_setfield(L, -2, "history");
    }
    lua_rawseti(L, res, (lua_Integer)i + 1);
  }
  lua_pushboolean(L, interrupted);
  lua_pushboolean(L, serial);
  lua_pushvalue(L, 5);
  return 4;
}

void cdL_open_sweep(lua_State *L, int camdyn) {
  static const luaL_Reg fns[] = {
    {"run_batch", l_run_batch}, {"check_measure", l_check_measure}, {"now", l_now},
    {"cpu_count", l_cpu_count}, {"progress_done", l_progress_done}, {NULL, NULL}
  };
  cdL_push_internal(L);   /* lua/sweep.lua's helpers: internals, not camdyn's */
  luaL_setfuncs(L, fns, 0);
  lua_newtable(L);   /* internal.measure_forms, for completion */
  const char *const *forms = cd_measure_forms();
  int nf = 0;
  for (int i = 0; forms[i]; i++) {
    lua_pushstring(L, forms[i]);
    lua_rawseti(L, -2, ++nf);
  }
  const cd_model_type *types[] = {cd_rigid_type(), cd_compliant_type()};
  for (size_t t = 0; t < sizeof types / sizeof types[0]; t++)
    for (int i = 0; i < types[t]->nmeasure; i++) {
      int seen = 0;
      for (size_t u = 0; u < t; u++)
        for (int j = 0; j < types[u]->nmeasure; j++)
          if (strcmp(types[u]->measure[j].name, types[t]->measure[i].name) == 0) seen = 1;
      if (seen) continue;
      lua_pushstring(L, types[t]->measure[i].name);
      lua_rawseti(L, -2, ++nf);
    }
  lua_setfield(L, -2, "measure_forms");
  lua_pop(L, 1);
}
