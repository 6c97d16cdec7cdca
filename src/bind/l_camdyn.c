/* l_camdyn.c — the camdyn table: C types, the private table of internals, and
 * the embedded Lua library. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include "cd_base.h"
#include "cd_util.h"
#include "cdlua.h"
#include "embedded.h"

/* internal.interrupt(): raises the kernel's interrupt flag (tests use it);
 * internal.clear_interrupt() lowers it; internal.interrupt_pending() reads it.
 * The flag, not an error's text, is what tells a Ctrl-C: the program's SIGINT
 * handler raises it before its hook raises any error, and it stays up until
 * the call ends or a study that stopped cleanly lowers it (lua/sweep.lua). */
static int l_interrupt(lua_State *L) { (void)L; cd_interrupt_request(); return 0; }
static int l_clear_interrupt(lua_State *L) { (void)L; cd_interrupt_clear(); return 0; }
static int l_interrupt_pending(lua_State *L) { lua_pushboolean(L, cd_interrupt_pending()); return 1; }

/* internal.minimize(f, a, m, b) -> x, f(x): Brent's method (GSL) on a Lua
 * function, from an interior point m with f(m) <= f(a), f(b). For the Lua
 * side's "true extreme between samples"; errors in f propagate. */
typedef struct { lua_State *L; int failed; } minctx;

static double call_lua(double x, void *ctx) {
  minctx *c = ctx;
  lua_State *L = c->L;
  if (c->failed) return HUGE_VAL;
  lua_pushvalue(L, 1);
  lua_pushnumber(L, x);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    c->failed = 1;
    lua_replace(L, 5);     /* keep the message in slot 5 */
    return HUGE_VAL;
  }
  double v = lua_tonumber(L, -1);
  lua_pop(L, 1);
  return isfinite(v) ? v : HUGE_VAL;
}

static int l_minimize(lua_State *L) {
  luaL_checktype(L, 1, LUA_TFUNCTION);
  double a = luaL_checknumber(L, 2), m = luaL_checknumber(L, 3), b = luaL_checknumber(L, 4);
  lua_settop(L, 4);
  lua_pushnil(L);    /* slot 5: an error message */
  minctx c = {L, 0};
  double fmin;
  double x = cd_refine_min(call_lua, &c, a, m, b, &fmin);
  if (c.failed) return lua_error(L);
  lua_pushnumber(L, x);
  lua_pushnumber(L, fmin);
  return 2;
}

/* ---------------------------------------------------------- files */

typedef struct text_out { const char *s; size_t n; } text_out;

static int write_text(FILE *fp, void *ud) {
  const text_out *t = ud;
  return t->n && fwrite(t->s, 1, t->n, fp) != t->n ? -1 : 0;
}

/* internal.write_atomic(path, text, fname) -> path: the Lua side's files
 * through cdL_write_atomic (a temporary file made exclusively beside path,
 * renamed over it; errors name fname and say why). */
static int l_write_atomic(lua_State *L) {
  const char *fname = luaL_optstring(L, 3, "camdyn");
  const char *path = cdL_checkpath(L, 1, fname);
  text_out t;
  t.s = luaL_checklstring(L, 2, &t.n);
  char msg[512];
  if (cdL_write_atomic(path, write_text, &t, msg, sizeof msg) != 0) return cdL_error(L, fname, "%s", msg);
  lua_pushvalue(L, 1);
  return 1;
}

/* internal.tempfile(path, fname) -> name, target: an empty file made
 * exclusively (mkstemp) beside the file path names, for a program (gnuplot)
 * to write into and the caller to rename over target (path itself, or the
 * file a symbolic link at path names). A figure is only ever a regular file:
 * a FIFO or device at path is refused, never replaced. */
static int l_tempfile(lua_State *L) {
  const char *fname = luaL_optstring(L, 2, "camdyn");
  const char *path = cdL_checkpath(L, 1, fname);
  char msg[512], *target = NULL;
  int kind = cdL_write_target(path, &target, msg, sizeof msg);
  if (kind < 0) return cdL_error(L, fname, "%s", msg);
  if (kind == CDL_TARGET_IN_PLACE)
    return cdL_error(L, fname, "cannot write '%s': a figure is written to a regular file, and this is a FIFO or a device", path);
  lua_pushstring(L, target);   /* Lua owns a copy before anything can raise */
  size_t n = strlen(target) + 16;
  free(target);
  const char *tgt = lua_tostring(L, -1);
  char *tmp = lua_newuserdatauv(L, n, 0);
  int fd = cdL_tempfile(tgt, tmp, n);
  if (fd < 0) return cdL_error(L, fname, "cannot write '%s': %s", path, strerror(errno));
  close(fd);
  lua_pushstring(L, tmp);
  lua_pushvalue(L, -3);
  return 2;
}

/* ---------------------------------------------------------- terminal */

/* internal.isatty(fd): is stdin (0) / stdout (1) / stderr (2) a terminal? */
static int l_isatty(lua_State *L) {
  lua_pushboolean(L, isatty((int)luaL_checkinteger(L, 1)));
  return 1;
}

/* internal.term_columns(): the terminal's width from ioctl, else nil. */
static int l_term_columns(lua_State *L) {
  struct winsize ws;
  if (isatty(1) && ioctl(1, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) {
    lua_pushinteger(L, ws.ws_col);
    return 1;
  }
  return 0;
}

/* internal.term_rows(): the terminal's height from ioctl, else nil. */
static int l_term_rows(lua_State *L) {
  struct winsize ws;
  if (isatty(1) && ioctl(1, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 0) {
    lua_pushinteger(L, ws.ws_row);
    return 1;
  }
  return 0;
}

/* internal.wait_key(seconds): waits up to `seconds` (at most 10: it paces
 * animation frames and the pager's prompt) for a key on a terminal stdin
 * (read without echo, the terminal restored before returning); true and the
 * key's byte if one was pressed. On a non-terminal stdin it just sleeps. */
static int l_wait_key(lua_State *L) {
  double sec = luaL_checknumber(L, 1);
  if (!(sec >= 0)) sec = 0;
  if (sec > 10) sec = 10;
  struct timeval tv = {(time_t)sec, (suseconds_t)((sec - floor(sec)) * 1e6)};
  if (!isatty(0)) {
    select(0, NULL, NULL, NULL, &tv);
    lua_pushboolean(L, 0);
    return 1;
  }
  struct termios old, raw;
  tcgetattr(0, &old);
  raw = old;
  raw.c_lflag &= ~(tcflag_t)(ICANON | ECHO);
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  tcsetattr(0, TCSANOW, &raw);
  fd_set fds;
  FD_ZERO(&fds);
  FD_SET(0, &fds);
  int r = select(1, &fds, NULL, NULL, &tv);
  int key = 0;
  char c = 0;
  if (r > 0) key = read(0, &c, 1) == 1;
  tcsetattr(0, TCSANOW, &old);
  lua_pushboolean(L, key);
  if (!key) return 1;
  lua_pushlstring(L, &c, 1);
  return 2;
}

/* internal.mkdirs(dir) -> true | nil, message: creates dir and its parents
 * (mode 0700), as `mkdir -p`; for the lessons' progress in the XDG state
 * directory, which plain Lua cannot create. */
static int l_mkdirs(lua_State *L) {
  size_t n;
  const char *dir = luaL_checklstring(L, 1, &n);
  luaL_Buffer b;
  char *p = luaL_buffinitsize(L, &b, n + 1);
  memcpy(p, dir, n + 1);
  for (size_t i = 1; i <= n; i++) {
    if (p[i] != '/' && p[i] != '\0') continue;
    char c = p[i];
    p[i] = '\0';
    if (mkdir(p, 0700) != 0 && errno != EEXIST) {
      lua_pushnil(L);
      lua_pushfstring(L, "cannot create '%s': %s", p, strerror(errno));
      return 2;
    }
    p[i] = c;
  }
  lua_pushboolean(L, 1);
  return 1;
}

/* ------------------------------------------------------- internals */

/* The private table lives in the registry, not in camdyn: what the bindings
 * and lua/ share stays out of pairs(camdyn) and out of a user's reach. */
void cdL_push_internal(lua_State *L) {
  if (lua_getfield(L, LUA_REGISTRYINDEX, CD_INTERNAL) == LUA_TTABLE) return;
  lua_pop(L, 1);
  lua_newtable(L);
  lua_pushvalue(L, -1);
  lua_setfield(L, LUA_REGISTRYINDEX, CD_INTERNAL);
}

/* One line for a C file to register an internal (cdlua.h shows how). */
void cdL_set_internal(lua_State *L, const char *name) {
  cdL_push_internal(L);
  lua_insert(L, -2);
  lua_setfield(L, -2, name);
  lua_pop(L, 1);
}

/* Loads an embedded Lua file as a module: package.preload["camdyn.<name>"].
 * Each file receives the camdyn table and the private table of internals,
 * which no other route hands out. The file runs once: a second require (its
 * package.loaded entry cleared) gets the first result, so no file installs
 * its methods twice. Upvalues: the file, camdyn, internal, the result. */
static int load_embedded(lua_State *L) {
  if (!lua_isnil(L, lua_upvalueindex(4))) {
    lua_pushvalue(L, lua_upvalueindex(4));
    return 1;
  }
  const cd_embedded *e = lua_touserdata(L, lua_upvalueindex(1));
  char chunk[96];
  snprintf(chunk, sizeof chunk, "@lua/%s", e->name);
  if (luaL_loadbuffer(L, e->data, e->len, chunk) != LUA_OK) return lua_error(L);
  lua_pushvalue(L, lua_upvalueindex(2));
  lua_pushvalue(L, lua_upvalueindex(3));
  lua_call(L, 2, 1);
  if (lua_isnil(L, -1)) {   /* as require does for a file that returns nothing */
    lua_pop(L, 1);
    lua_pushboolean(L, 1);
  }
  lua_pushvalue(L, -1);
  lua_replace(L, lua_upvalueindex(4));
  return 1;
}

/* ------------------------------------------------------- protection */

/* A closed object prints as "cam (closed)" whatever __tostring the Lua side
 * gave its type (those call methods, which raise on a closed object).
 * Upvalues: the Lua __tostring, the type's registry name, the word. */
static int tostring_guard(lua_State *L) {
  cdL_handle *h = luaL_testudata(L, 1, lua_tostring(L, lua_upvalueindex(2)));
  if (h && (h->closed || !h->obj)) {
    lua_pushfstring(L, "%s (closed)", lua_tostring(L, lua_upvalueindex(3)));
    return 1;
  }
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, lua_gettop(L) - 1, 1);
  return 1;
}

/* The public view of a metatable: what getmetatable(obj) and internal.types
 * give. It reads through to the metatable (methods, __name, __tostring) but
 * cannot change it, and hides __gc (the collector's). Upvalue: the metatable. */
static int view_index(lua_State *L) {
  if (lua_type(L, 2) == LUA_TSTRING && strcmp(lua_tostring(L, 2), "__gc") == 0) return 0;
  lua_pushvalue(L, 2);
  lua_rawget(L, lua_upvalueindex(1));
  return 1;
}

static int view_newindex(lua_State *L) {
  return luaL_error(L, "camdyn: the metatables of camdyn's objects are protected (got a change of '%s')",
                    luaL_tolstring(L, 2, NULL));
}

/* After lua/camdyn.lua has added its summaries and methods: each C type's
 * metatable is reachable only through its view (__metatable). */
static void protect_types(lua_State *L, int internal) {
  static const char *const types[][3] = {
    {"Law", CD_LAW_MT, "law"}, {"Cam", CD_CAM_MT, "cam"}, {"Train", CD_TRAIN_MT, "valvetrain"},
    {"History", CD_HISTORY_MT, "history"}, {"Compliant", CD_COMPLIANT_MT, "compliant valvetrain"}
  };
  lua_getfield(L, internal, "types");
  int t = lua_gettop(L);
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
    luaL_getmetatable(L, types[i][1]);
    int mt = lua_gettop(L);
    if (i > 0) {   /* laws own no kernel object: they never close */
      lua_getfield(L, mt, "__tostring");
      lua_pushstring(L, types[i][1]);
      lua_pushstring(L, types[i][2]);
      lua_pushcclosure(L, tostring_guard, 3);
      lua_setfield(L, mt, "__tostring");
    }
    lua_newtable(L);   /* the view */
    lua_createtable(L, 0, 3);
    lua_pushvalue(L, mt);
    lua_pushcclosure(L, view_index, 1);
    lua_setfield(L, -2, "__index");
    lua_pushcfunction(L, view_newindex);
    lua_setfield(L, -2, "__newindex");
    lua_pushboolean(L, 0);
    lua_setfield(L, -2, "__metatable");
    lua_setmetatable(L, -2);
    lua_pushvalue(L, -1);
    lua_setfield(L, mt, "__metatable");
    lua_setfield(L, t, types[i][0]);
    lua_settop(L, t);
  }
  lua_pop(L, 1);
}

int cd_luaopen_camdyn(lua_State *L) {
  cd_init();   /* GSL's default handler aborts: off before any GSL call, in the program and the module */
  lua_newtable(L);
  int cd = lua_gettop(L);
  cdL_push_internal(L);
  int internal = lua_gettop(L);
  lua_pushliteral(L, CAMDYN_VERSION);
  lua_setfield(L, cd, "version");
  cdL_open_law(L, cd);
  cdL_open_cam(L, cd);
  cdL_open_train(L, cd);
  cdL_open_history(L, cd);
  cdL_open_compliant(L, cd);
  cdL_open_sweep(L, cd);
  static const luaL_Reg internal_fns[] = {
    {"interrupt", l_interrupt}, {"clear_interrupt", l_clear_interrupt},
    {"interrupt_pending", l_interrupt_pending}, {"minimize", l_minimize},
    {"isatty", l_isatty}, {"term_columns", l_term_columns}, {"term_rows", l_term_rows},
    {"wait_key", l_wait_key}, {"mkdirs", l_mkdirs}, {"write_atomic", l_write_atomic},
    {"tempfile", l_tempfile}, {NULL, NULL}
  };
  luaL_setfuncs(L, internal_fns, 0);   /* into internal, on top */

  /* the metatables, for the Lua side to add summaries and methods */
  lua_newtable(L);
  static const char *const types[][2] = {
    {"Law", CD_LAW_MT}, {"Cam", CD_CAM_MT}, {"Train", CD_TRAIN_MT}, {"History", CD_HISTORY_MT},
    {"Compliant", CD_COMPLIANT_MT}
  };
  for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
    luaL_getmetatable(L, types[i][1]);
    lua_setfield(L, -2, types[i][0]);
  }
  lua_setfield(L, internal, "types");

  /* the pages of docs/ as strings, the one source of help() */
  lua_newtable(L);
  for (const cd_embedded *e = cd_embedded_files; e->name; e++) {
    if (e->kind != 1) continue;
    lua_pushlstring(L, e->data, e->len);
    lua_setfield(L, -2, e->name);
  }
  lua_setfield(L, internal, "docs");

  /* the lessons of lessons/ as sources, for camdyn.lesson */
  lua_newtable(L);
  for (const cd_embedded *e = cd_embedded_files; e->name; e++) {
    if (e->kind != 2) continue;
    lua_pushlstring(L, e->data, e->len);
    lua_setfield(L, -2, e->name);
  }
  lua_setfield(L, internal, "lessons");

  /* the files of lua/ as preloadable modules camdyn.<name> */
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
  const cd_embedded *main = NULL;
  for (const cd_embedded *e = cd_embedded_files; e->name; e++) {
    if (e->kind != 0) continue;
    if (strcmp(e->name, "camdyn.lua") == 0) { main = e; continue; }
    char mod[96];
    size_t n = strlen(e->name);
    snprintf(mod, sizeof mod, "camdyn.%.*s", (int)(n > 4 ? n - 4 : n), e->name);
    lua_pushlightuserdata(L, (void *)e);
    lua_pushvalue(L, cd);
    lua_pushvalue(L, internal);
    lua_pushnil(L);
    lua_pushcclosure(L, load_embedded, 4);
    lua_setfield(L, -2, mod);
  }
  lua_pop(L, 1);

  /* lua/camdyn.lua completes the table: it loads the subject files in order */
  if (main) {
    if (luaL_loadbuffer(L, main->data, main->len, "@lua/camdyn.lua") != LUA_OK) return lua_error(L);
    lua_pushvalue(L, cd);
    lua_pushvalue(L, internal);
    lua_call(L, 2, 0);
  }
  protect_types(L, internal);
  lua_settop(L, cd);
  return 1;
}
