/* l_sweep.c — the C half of camdyn.sweep: a batch of runs on worker threads,
 * measures computed in C, a progress bar on stderr. lua/sweep.lua drives it. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cd_sweep.h"
#include "cdlua.h"

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* camdyn._now(): a monotonic clock, s. */
static int l_now(lua_State *L) {
  lua_pushnumber(L, now());
  return 1;
}

static int l_cpu_count(lua_State *L) {
  lua_pushinteger(L, cd_cpu_count());
  return 1;
}

/* camdyn._check_measure(name) -> unit, or an error listing the known forms. */
static int l_check_measure(lua_State *L) {
  cd_measure m;
  cd_error err;
  if (cd_measure_parse(luaL_checkstring(L, 1), &m, &err)) return cdL_error(L, "camdyn.sweep", "%s", err.msg);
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

/* camdyn._progress_done(): ends the bar's line if one was drawn. */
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
  cdL_read_run(L, 1, "camdyn.sweep: run", &j->run, &cb);
  return 0;
}

static void push_values(lua_State *L, const double *v, int nm) {
  lua_createtable(L, nm, 0);
  for (int k = 0; k < nm; k++) {
    lua_pushnumber(L, v[k]);
    lua_rawseti(L, -2, k + 1);
  }
}

/* camdyn._run_batch(jobs, measures, opts) -> results, interrupted
 *   jobs     {{train = <train>, run = {...}}, ...}
 *   measures {"max:valve.z", ...}  (C measures)
 *   opts     {threads = n, keep = bool, base = done so far, total = n, t0 = start}
 * results[i] = {values = {...}, error = "..." | nil, history = <history> | nil};
 * the third result is true when the batch ran serially.
 * A run with a Lua torque function makes the batch run serially here (worker
 * threads never touch the Lua state). */
static int l_run_batch(lua_State *L) {
  luaL_checktype(L, 1, LUA_TTABLE);
  luaL_checktype(L, 2, LUA_TTABLE);
  luaL_checktype(L, 3, LUA_TTABLE);
  int n = (int)lua_rawlen(L, 1), nm = (int)lua_rawlen(L, 2);
  lua_getfield(L, 3, "threads");
  int threads = (int)luaL_optinteger(L, -1, cd_cpu_count());
  lua_getfield(L, 3, "keep");
  int keep = lua_toboolean(L, -1);
  progress pg = {now(), 0, (size_t)n};
  lua_getfield(L, 3, "base");
  pg.base = (size_t)luaL_optinteger(L, -1, 0);
  lua_getfield(L, 3, "total");
  pg.total = (size_t)luaL_optinteger(L, -1, n);
  lua_getfield(L, 3, "t0");
  pg.t0 = luaL_optnumber(L, -1, pg.t0);
  lua_settop(L, 3);

  cd_measure *m = lua_newuserdatauv(L, sizeof(cd_measure) * (nm > 0 ? nm : 1), 0);
  for (int k = 0; k < nm; k++) {
    lua_rawgeti(L, 2, k + 1);
    cd_error err;
    if (cd_measure_parse(luaL_checkstring(L, -1), &m[k], &err)) return cdL_error(L, "camdyn.sweep", "%s", err.msg);
    lua_pop(L, 1);
  }
  cd_job *jobs = lua_newuserdatauv(L, sizeof(cd_job) * (n > 0 ? n : 1), 0);
  double *values = lua_newuserdatauv(L, sizeof(double) * (n * nm > 0 ? n * nm : 1), 0);
  memset(jobs, 0, sizeof(cd_job) * (n > 0 ? n : 1));
  char *bad = lua_newuserdatauv(L, n > 0 ? n : 1, 0);   /* options that failed to read */
  memset(bad, 0, n > 0 ? n : 1);
  int serial = 0;
  /* the trains run, held (and kept alive) until this returns: option reading
     and Lua torques run Lua code, which may close one or drop it from jobs */
  int guard = cdL_guard_new(L);
  lua_createtable(L, n, 0);
  int trains = lua_gettop(L);
  lua_newtable(L);   /* option errors by job index */
  int errs = lua_gettop(L);
  for (int i = 0; i < n; i++) {
    lua_rawgeti(L, 1, i + 1);
    lua_getfield(L, -1, "train");
    cdL_checktrain(L, -1);
    cdL_guard_hold(L, guard, -1);
    lua_pushvalue(L, -1);
    lua_rawseti(L, trains, i + 1);
    jobs[i].values = values + (size_t)i * nm;
    for (int k = 0; k < nm; k++) jobs[i].values[k] = NAN;
    lua_pushcfunction(L, read_job);
    lua_getfield(L, -3, "run");
    lua_pushlightuserdata(L, &jobs[i]);
    if (lua_pcall(L, 2, 0, 0) != LUA_OK) {
      bad[i] = 1;
      lua_rawseti(L, errs, i + 1);
    } else if (jobs[i].run.drive == CD_DRIVE_FUNCTION) {
      serial = 1;
    }
    lua_settop(L, errs);
  }
  for (int i = 0; i < n; i++) {   /* every train once all option reading is done */
    lua_rawgeti(L, trains, i + 1);
    jobs[i].train = cdL_checktrain(L, -1);
    lua_pop(L, 1);
  }

  int interrupted = 0;
  if (serial) {
    /* the Lua torque functions need this thread: one run after another */
    for (int i = 0; i < n; i++) {
      if (bad[i]) continue;
      jobs[i].status = CD_EINTERRUPTED;
      cd_fail(&jobs[i].err, CD_EINTERRUPTED, "not run: the study was interrupted");
      if (cd_interrupt_pending()) { interrupted = 1; continue; }
      lua_rawgeti(L, 1, i + 1);
      lua_getfield(L, -1, "run");
      cdL_torque_cb cb;
      cdL_read_run(L, -1, "camdyn.sweep: run", &jobs[i].run, &cb);
      cd_history *h = cd_train_run(jobs[i].train, &jobs[i].run, &jobs[i].err);
      if (cb.errref != LUA_NOREF) {
        lua_rawgeti(L, LUA_REGISTRYINDEX, cb.errref);
        luaL_unref(L, LUA_REGISTRYINDEX, cb.errref);
        size_t len = strlen(jobs[i].err.msg);
        snprintf(jobs[i].err.msg + len, sizeof jobs[i].err.msg - len, ": %s", lua_tostring(L, -1));
      }
      if (h) {
        for (int k = 0; k < nm; k++) jobs[i].values[k] = cd_measure_eval(&m[k], h);
        jobs[i].status = CD_OK;
        if (keep) jobs[i].history = h; else cd_history_destroy(h);
      } else {
        jobs[i].status = jobs[i].err.status;
        if (jobs[i].status == CD_EINTERRUPTED) interrupted = 1;
      }
      lua_settop(L, errs);
      show_progress(&pg, (size_t)i + 1, (size_t)n);
    }
  } else {
    /* jobs whose options failed are not given to the pool */
    int good = 0;
    for (int i = 0; i < n; i++) if (!bad[i]) good++;
    cd_job *pool = lua_newuserdatauv(L, sizeof(cd_job) * (good > 0 ? good : 1), 0);
    int g = 0;
    for (int i = 0; i < n; i++) if (!bad[i]) pool[g++] = jobs[i];
    interrupted = cd_sweep_run(pool, (size_t)good, m, nm, threads, keep, show_progress, &pg) == CD_EINTERRUPTED;
    g = 0;
    for (int i = 0; i < n; i++) if (!bad[i]) jobs[i] = pool[g++];
    lua_settop(L, errs);
  }
  if (interrupted) {
    /* a clean stop: return what was finished, and let the caller go on */
    lua_sethook(L, NULL, 0, 0);
    cd_interrupt_clear();
  }

  lua_createtable(L, n, 0);
  int res = lua_gettop(L);
  for (int i = 0; i < n; i++) {
    lua_createtable(L, 0, 3);
    if (bad[i]) {
      lua_rawgeti(L, errs, i + 1);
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
      if (jobs[i].history) {
        lua_rawgeti(L, trains, i + 1);   /* the train this history ran on */
        cdL_new_history(L, -1);
        cdL_set_history(L, -1, jobs[i].history);
        jobs[i].history = NULL;
        lua_setfield(L, -3, "history");
        lua_pop(L, 1);
      }
    }
    lua_rawseti(L, res, i + 1);
  }
  lua_pushboolean(L, interrupted);
  lua_pushboolean(L, serial);
  return 3;
}

void cdL_open_sweep(lua_State *L, int camdyn) {
  static const luaL_Reg fns[] = {
    {"_run_batch", l_run_batch}, {"_check_measure", l_check_measure}, {"_now", l_now},
    {"_cpu_count", l_cpu_count}, {"_progress_done", l_progress_done}, {NULL, NULL}
  };
  lua_pushvalue(L, camdyn);
  luaL_setfuncs(L, fns, 0);
  lua_newtable(L);   /* camdyn._measure_forms, for completion */
  const char *const *forms = cd_measure_forms();
  for (int i = 0; forms[i]; i++) {
    lua_pushstring(L, forms[i]);
    lua_rawseti(L, -2, i + 1);
  }
  lua_setfield(L, -2, "_measure_forms");
  lua_pop(L, 1);
}
