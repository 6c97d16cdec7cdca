/*
 * main.c — the camdyn program: `camdyn [options] [script [args]]`, with the
 * habits of the lua5.4 program (-e, -l, -i, -v, -h, -, --, the global `arg`),
 * camdyn preloaded as a global, and the REPL when stdin is a terminal.
 */
#include <errno.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "app.h"
#include "cd_base.h"
#include "cdlua.h"

static const char *progname = "camdyn";
static lua_State *globalL = NULL;

/* ------------------------------------------------------------ Ctrl-C */

/* As lua.c: the signal handler only sets a hook; the hook raises the error at
 * a safe point. The kernel polls its own flag. A hook belongs to one Lua
 * thread, so the handler sets it on the main thread and on the coroutine
 * running now (`running`, kept by coroutine.resume and the functions of
 * coroutine.wrap: track_coroutines). The hook raises only while the flag is
 * up: a sweep that stops cleanly lowers it. */
static _Atomic(lua_State *) running = NULL;

/* How many cd_app_docall calls are under way. Only inside one may the hook
 * raise: a Ctrl-C that lands while the REPL works between entries (its own
 * protected calls, or pmain returning after Ctrl-D) has nothing to stop, and
 * an error there would end the session (the REPL fuzzer's "camdyn:
 * interrupted!", exit 1). */
static int docall_depth = 0;

static void lstop(lua_State *L, lua_Debug *ar) {
  (void)ar;
  lua_sethook(L, NULL, 0, 0);
  if (docall_depth > 0 && cd_interrupt_pending()) luaL_error(L, "interrupted!");
}

/* Async-signal-safe: a lock-free atomic, lua_sethook (as lua.c), errno kept. */
void cd_app_sigint(int sig) {
  (void)sig;
  int saved = errno;
  int flag = LUA_MASKCALL | LUA_MASKRET | LUA_MASKLINE | LUA_MASKCOUNT;
  cd_interrupt_request();
  lua_State *co = atomic_load(&running);
  if (co) lua_sethook(co, lstop, flag, 1);
  if (globalL) lua_sethook(globalL, lstop, flag, 1);
  errno = saved;
}

void cd_app_interrupt_done(lua_State *L) {
  cd_interrupt_clear();
  if (lua_gethook(L) == lstop) lua_sethook(L, NULL, 0, 0);
}

/* Calls the function at fidx (coroutine.resume, or coroutine.wrap's function
 * for co) with the arguments on the stack, with co as the running coroutine;
 * errors pass through unchanged. */
static int call_running(lua_State *L, lua_State *co, int fidx) {
  lua_State *prev = atomic_load(&running);
  lua_pushvalue(L, fidx);
  lua_insert(L, 1);
  atomic_store(&running, co);
  int st = lua_pcall(L, lua_gettop(L) - 1, LUA_MULTRET, 0);
  atomic_store(&running, prev);
  if (st != LUA_OK) return lua_error(L);
  return lua_gettop(L);
}

/* coroutine.resume; upvalue: the original. */
static int tracked_resume(lua_State *L) {
  luaL_checktype(L, 1, LUA_TTHREAD);
  return call_running(L, lua_tothread(L, 1), lua_upvalueindex(1));
}

/* A function of coroutine.wrap; upvalues: the original's function, its coroutine. */
static int tracked_wrapped(lua_State *L) {
  return call_running(L, lua_tothread(L, lua_upvalueindex(2)), lua_upvalueindex(1));
}

/* coroutine.wrap; upvalue: the original. */
static int tracked_wrap(lua_State *L) {
  luaL_checktype(L, 1, LUA_TFUNCTION);
  lua_settop(L, 1);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, 1, 1);
  if (!lua_getupvalue(L, 1, 1) || !lua_isthread(L, -1)) {   /* not lcorolib's: leave it */
    lua_settop(L, 1);
    return 1;
  }
  lua_pushcclosure(L, tracked_wrapped, 2);
  return 1;
}

static void track_coroutines(lua_State *L) {
  lua_getglobal(L, "coroutine");
  if (lua_istable(L, -1)) {
    lua_getfield(L, -1, "resume");
    lua_pushcclosure(L, tracked_resume, 1);
    lua_setfield(L, -2, "resume");
    lua_getfield(L, -1, "wrap");
    lua_pushcclosure(L, tracked_wrap, 1);
    lua_setfield(L, -2, "wrap");
  }
  lua_pop(L, 1);
}

static int msghandler(lua_State *L) {
  const char *msg = lua_tostring(L, 1);
  if (msg == NULL) {
    if (luaL_callmeta(L, 1, "__tostring") && lua_type(L, -1) == LUA_TSTRING) return 1;
    msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
  }
  luaL_traceback(L, L, msg, 1);
  /* camdyn's own lua/ files are not where the user's mistake is: drop their frames */
  const char *tb = lua_tostring(L, -1);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (const char *p = tb; *p;) {
    const char *nl = strchr(p, '\n');
    size_t len = nl ? (size_t)(nl - p + 1) : strlen(p);
    if (strncmp(p, "\tlua/", 5) != 0) luaL_addlstring(&b, p, len);
    p += len;
  }
  luaL_pushresult(&b);
  return 1;
}

int cd_app_docall(lua_State *L, int nargs, int nres) {
  int base = lua_gettop(L) - nargs;
  lua_pushcfunction(L, msghandler);
  lua_insert(L, base);
  globalL = L;
  cd_interrupt_clear();
  struct sigaction sa, old;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = cd_app_sigint;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old);
  docall_depth++;
  int status = lua_pcall(L, nargs, nres, base);
  docall_depth--;
  sigaction(SIGINT, &old, NULL);   /* the REPL's own handler, or the default for a script */
  lua_sethook(L, NULL, 0, 0);
  cd_interrupt_clear();
  lua_remove(L, base);
  return status;
}

int cd_app_pcall(lua_State *L, int nargs, int nres) {
  docall_depth++;
  int status = lua_pcall(L, nargs, nres, 0);
  docall_depth--;
  return status;
}

void cd_app_push_module(lua_State *L, const char *name) {
  luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_LOADED_TABLE);
  lua_pushstring(L, name);
  if (lua_rawget(L, -2) != LUA_TTABLE) {
    lua_pop(L, 1);
    luaL_getsubtable(L, LUA_REGISTRYINDEX, LUA_PRELOAD_TABLE);
    lua_pushstring(L, name);
    if (lua_rawget(L, -2) != LUA_TFUNCTION) luaL_error(L, "module '%s' is not embedded", name);
    lua_pushstring(L, name);
    lua_pushliteral(L, ":preload:");
    lua_call(L, 2, 1);
    if (!lua_istable(L, -1)) luaL_error(L, "module '%s' did not load", name);
    lua_pushstring(L, name);
    lua_pushvalue(L, -2);
    lua_rawset(L, -5);   /* LOADED[name] = the module */
    lua_remove(L, -2);   /* PRELOAD */
  }
  lua_remove(L, -2);     /* LOADED */
}

void cd_app_report(lua_State *L, const char *name) {
  /* lua_tostring would convert a number, an allocation that may raise */
  const char *msg = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
  if (!msg) msg = "(error object is not a string)";
  fprintf(stderr, "%s: %s\n", name ? name : progname, msg);
  fflush(stderr);
  lua_pop(L, 1);
}

/* ------------------------------------------------------------ options */

static void print_usage(FILE *f) {
  fprintf(f,
          "usage: %s [options] [script [args]]\n"
          "Available options are:\n"
          "  -e stat   execute string 'stat'\n"
          "  -i        enter the REPL after running 'script'\n"
          "  -l mod    require library 'mod' into global 'mod'\n"
          "  -v        show version information\n"
          "  --shard k/n  run only the k-th of n parts of every camdyn.sweep\n"
          "             (before or after the script; or CAMDYN_SHARD=k/n)\n"
          "  --lesson [name]  a guided lesson in the REPL (resumes where you left off)\n"
          "  -h        show this help\n"
          "  --        stop handling options\n"
          "  -         execute stdin and stop handling options\n"
          "With no script: the REPL when stdin is a terminal, else stdin runs as a script.\n"
          "Manual: docs/manual.md, or help() in the REPL.\n",
          progname);
}

static void print_version(void) {
  printf("camdyn %s — cam and valve-train dynamics (%s)\n", CAMDYN_VERSION, LUA_RELEASE);
}

enum { HAS_I = 1, HAS_V = 2, HAS_E = 4, HAS_H = 8, HAS_LESSON = 16 };

/* --lesson [name]: the lesson to start in the REPL; NULL resumes the last. */
static const char *lesson_name = NULL;

/* --lesson takes the next argument as the lesson's name (or a lesson file)
 * unless it is an option; --lesson=name too. Returns how many extra
 * arguments it used. */
static int lesson_option(char **argv, int i, int *flags) {
  *flags |= HAS_LESSON;
  const char *a = argv[i];
  if (strncmp(a, "--lesson=", 9) == 0) { lesson_name = a + 9; return 0; }
  if (argv[i + 1] != NULL && argv[i + 1][0] != '-') { lesson_name = argv[i + 1]; return 1; }
  return 0;
}

/* camdyn.lesson.start(name), found through the registry (a script's
 * `camdyn = 1` cannot break it); argument: the name or nil. */
static int lesson_start_fn(lua_State *L) {
  cd_app_push_module(L, "camdyn");
  lua_getfield(L, -1, "lesson");
  lua_getfield(L, -1, "start");
  lua_pushvalue(L, 1);
  lua_call(L, 1, 0);
  return 0;
}

/* Starts the lesson; 0 if it could not start. */
static int start_lesson(lua_State *L) {
  lua_pushcfunction(L, lesson_start_fn);
  if (lesson_name) lua_pushstring(L, lesson_name); else lua_pushnil(L);
  if (cd_app_docall(L, 1, 0) != LUA_OK) { cd_app_report(L, NULL); return 0; }
  return 1;
}

/* Returns the index of the script argument (argc if none), or -1 on a bad
 * option (*bad is its index). */
static int collect_args(char **argv, int *flags, int *bad) {
  int i;
  for (i = 1; argv[i] != NULL; i++) {
    const char *a = argv[i];
    if (a[0] != '-') return i;
    if (strcmp(a, "--") == 0) return i + 1;
    if (strcmp(a, "-") == 0) return i;
    if (strcmp(a, "-i") == 0) { *flags |= HAS_I | HAS_V; continue; }
    if (strcmp(a, "-v") == 0 || strcmp(a, "--version") == 0) { *flags |= HAS_V; continue; }
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) { *flags |= HAS_H; continue; }
    if (strcmp(a, "--lesson") == 0 || strncmp(a, "--lesson=", 9) == 0) {
      i += lesson_option(argv, i, flags);
      continue;
    }
    if (strcmp(a, "--shard") == 0) {
      if (argv[i + 1] == NULL) { *bad = i; return -1; }
      i++;
      continue;
    }
    if (strncmp(a, "--shard=", 8) == 0) continue;
    if (strcmp(a, "-e") == 0 || strcmp(a, "-l") == 0) {
      if (a[1] == 'e') *flags |= HAS_E;
      if (argv[i + 1] == NULL || argv[i + 1][0] == '-') { *bad = i; return -1; }
      i++;
      continue;
    }
    if ((a[1] == 'e' || a[1] == 'l') && a[2] != '\0') {  /* -estat, -lmod */
      if (a[1] == 'e') *flags |= HAS_E;
      continue;
    }
    *bad = i;
    return -1;
  }
  return i;
}

static int run_chunk_status(lua_State *L, int status) {
  if (status == LUA_OK) status = cd_app_docall(L, 0, 0);
  if (status != LUA_OK) cd_app_report(L, NULL);
  return status;
}

/* Sets internal.shard (every camdyn.sweep then runs only that part), after
 * checking the spec; `source` names where it came from in the error. */
static int set_shard(lua_State *L, const char *spec, const char *source) {
  cdL_push_internal(L);
  lua_getfield(L, -1, "sweep_parse_shard");
  lua_pushstring(L, spec);
  lua_pushstring(L, source);
  if (lua_pcall(L, 2, 0, 0) != LUA_OK) {
    cd_app_report(L, NULL);
    lua_pop(L, 1);
    return 0;
  }
  lua_pushstring(L, spec);
  lua_setfield(L, -2, "shard");
  lua_pop(L, 1);
  return 1;
}

/* "--shard k/n" or "--shard=k/n" at argv[i]: its value (and *used, the
 * words it takes), or NULL. */
static const char *shard_option(char **argv, int i, int *used) {
  if (strcmp(argv[i], "--shard") == 0 && argv[i + 1]) { *used = 2; return argv[i + 1]; }
  if (strncmp(argv[i], "--shard=", 8) == 0) { *used = 1; return argv[i] + 8; }
  return NULL;
}

/* The shard a job runs: --shard before or after the script (the documented
 * `camdyn study.lua --shard 3/16`), else CAMDYN_SHARD from the environment.
 * After the script the option is taken out of the script's arguments (up to a
 * "--", after which everything is the script's); *nargv receives the rest.
 * Two different shards on one command line are refused. */
static int find_shard(lua_State *L, char **argv, int argc, int script, char **nargv, int *nargc) {
  const char *spec = NULL;
  int n = 0, script_dashes = 0;
  for (int i = 0; i < argc; i++) {
    int used = 0;
    const char *v = NULL;
    if (i > 0 && i < script) {
      if ((strcmp(argv[i], "-e") == 0 || strcmp(argv[i], "-l") == 0) && argv[i + 1]) {
        nargv[n++] = argv[i++];   /* its value is code or a module name, never an option */
      } else {
        v = shard_option(argv, i, &used);
      }
    } else if (i > script && !script_dashes) {
      script_dashes = strcmp(argv[i], "--") == 0;
      v = shard_option(argv, i, &used);
    }
    if (v) {
      if (spec && strcmp(spec, v) != 0) {
        fprintf(stderr, "%s: --shard given twice (%s and %s); give one\n", progname, spec, v);
        return 0;
      }
      spec = v;
      if (i > script) { i += used - 1; continue; }   /* taken out of the script's arguments */
    }
    nargv[n++] = argv[i];
  }
  nargv[n] = NULL;
  *nargc = n;
  if (spec) return set_shard(L, spec, "camdyn --shard");
  const char *env = getenv("CAMDYN_SHARD");
  if (env && env[0]) return set_shard(L, env, "CAMDYN_SHARD");
  return 1;
}

static int run_options(lua_State *L, char **argv, int script) {
  for (int i = 1; i < script; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--") == 0) break;
    if (strcmp(a, "--lesson") == 0) {   /* handled by collect_args; skip its name */
      if (argv[i + 1] == lesson_name && lesson_name) i++;
      continue;
    }
    if (strncmp(a, "--lesson=", 9) == 0) continue;
    if (strcmp(a, "--shard") == 0) { i++; continue; }   /* read by find_shard */
    if (a[0] == '-' && (a[1] == 'e' || a[1] == 'l')) {
      const char *extra = a[2] ? a + 2 : argv[++i];
      int st;
      if (a[1] == 'e') {
        st = run_chunk_status(L, luaL_loadbuffer(L, extra, strlen(extra), "=(command line)"));
      } else {
        lua_getglobal(L, "require");
        lua_pushstring(L, extra);
        st = cd_app_docall(L, 1, 1);
        if (st == LUA_OK) lua_setglobal(L, extra);
        else cd_app_report(L, NULL);
      }
      if (st != LUA_OK) return 0;
    }
  }
  return 1;
}

/* The global `arg`, as lua5.4 builds it: arg[0] the script, options below. */
static void create_arg_table(lua_State *L, char **argv, int argc, int script) {
  int narg = argc - (script + 1);
  lua_createtable(L, narg, script + 1);
  for (int i = 0; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i - script);
  }
  lua_setglobal(L, "arg");
}

static int run_script(lua_State *L, char **argv, int argc, int script) {
  const char *fname = argv[script];
  if (strcmp(fname, "-") == 0 && strcmp(argv[script - 1], "--") != 0) fname = NULL;
  int status = luaL_loadfile(L, fname);
  if (status == LUA_OK) {
    int n = 0;
    for (int i = script + 1; i < argc; i++, n++) lua_pushstring(L, argv[i]);
    status = cd_app_docall(L, n, LUA_MULTRET);
  }
  if (status != LUA_OK) cd_app_report(L, NULL);
  return status == LUA_OK;
}

/* camdyn as a global, its common units as globals, help(). */
/* ------------------------------------------------------------ memory */

/* The program's allocator: Lua's own, except that
 * internal.fail_allocations(skip [, n]) lets `skip` more allocations that grow
 * memory through and fails the n (default 1) after them, so the suite can
 * show the REPL and everything under it surviving "not enough memory" at any
 * point (issue 13). A shrink or a free always goes through, as Lua needs. */
static lua_Alloc base_alloc;
static void *base_ud;
static long fail_skip = 0, fail_left = 0;

static void *app_alloc(void *ud, void *ptr, size_t osize, size_t nsize) {
  (void)ud;
  if (fail_left > 0 && nsize > 0 && (ptr == NULL || nsize > osize)) {
    if (fail_skip > 0) {
      fail_skip--;
    } else {
      fail_left--;
      return NULL;
    }
  }
  return base_alloc(base_ud, ptr, osize, nsize);
}

static int l_fail_allocations(lua_State *L) {
  lua_Integer skip = luaL_checkinteger(L, 1), n = luaL_optinteger(L, 2, 1);
  fail_skip = skip < 0 ? 0 : skip > 100000000 ? 100000000 : (long)skip;
  fail_left = n < 0 ? 0 : n > 1000000 ? 1000000 : (long)n;
  return 0;
}

static void open_camdyn(lua_State *L) {
  luaL_requiref(L, "camdyn", cd_luaopen_camdyn, 1);
  lua_pushcfunction(L, l_fail_allocations);
  cdL_set_internal(L, "fail_allocations");
  static const char setup[] =
    "local camdyn, internal = ...\n"
    "for _, k in ipairs(internal.global_units) do _G[k] = camdyn.units[k] end\n"
    "help = camdyn.help\n"
    "lesson = camdyn.lesson\n";
  if (luaL_loadstring(L, setup) == LUA_OK) {
    lua_pushvalue(L, -2);
    cdL_push_internal(L);
    if (lua_pcall(L, 2, 0, 0) != LUA_OK) cd_app_report(L, NULL);
  } else {
    cd_app_report(L, NULL);
  }
  lua_pop(L, 1);
}

/* camdyn.repl.<fn>(arg); arguments: fn as a light userdata, arg. */
static int repl_call_fn(lua_State *L) {
  const char *fn = lua_touserdata(L, 1);
  cd_app_push_module(L, "camdyn.repl");
  lua_getfield(L, -1, fn);
  lua_pushvalue(L, 2);
  lua_call(L, 1, 0);
  return 0;
}

/* Calls camdyn.repl.<fn>(arg); failures are reported, never fatal. */
static void repl_call(lua_State *L, const char *fn, const char *arg) {
  lua_pushcfunction(L, repl_call_fn);
  lua_pushlightuserdata(L, (void *)fn);
  if (arg) lua_pushstring(L, arg); else lua_pushnil(L);
  if (cd_app_docall(L, 2, 0) != LUA_OK) cd_app_report(L, NULL);
}

static int pmain(lua_State *L) {
  int argc = (int)lua_tointeger(L, 1);
  char **argv = lua_touserdata(L, 2);
  int flags = 0, bad = 0;
  int script = collect_args(argv, &flags, &bad);
  if (script < 0) {
    const char *a = argv[bad];
    if (((a[1] == 'e' || a[1] == 'l') && a[2] == '\0') || strcmp(a, "--shard") == 0)
      fprintf(stderr, "%s: '%s' needs an argument\n", progname, a);
    else
      fprintf(stderr, "%s: unrecognized option '%s'\n", progname, a);
    print_usage(stderr);
    lua_pushboolean(L, 0);
    return 1;
  }
  if (flags & HAS_H) {
    print_usage(stdout);
    lua_pushboolean(L, 1);
    return 1;
  }
  luaL_checkversion(L);
  luaL_openlibs(L);
  track_coroutines(L);
  open_camdyn(L);
  /* the script's arguments without a --shard after the script's name */
  char **sargv = lua_newuserdatauv(L, sizeof(char *) * ((size_t)argc + 1), 0);
  int sargc;
  if (!find_shard(L, argv, argc, script, sargv, &sargc)) { lua_pushboolean(L, 0); return 1; }
  create_arg_table(L, sargv, sargc, script < argc ? script : 0);
  if ((flags & HAS_V) && !(flags & HAS_I)) print_version();
  if (!run_options(L, argv, script)) { lua_pushboolean(L, 0); return 1; }
  int announce = (flags & HAS_I) && script < argc;
  if (announce) repl_call(L, "snapshot", NULL);
  if (script < argc && !run_script(L, sargv, sargc, script)) { lua_pushboolean(L, 0); return 1; }
  if (flags & HAS_LESSON) {   /* a lesson: the REPL, even on a pipe (scripted answers) */
    if (announce) repl_call(L, "loaded", argv[script]);
    if (!start_lesson(L)) { lua_pushboolean(L, 0); return 1; }
    cd_repl(L);
  } else if (flags & HAS_I) {
    if (announce) repl_call(L, "loaded", argv[script]);
    cd_repl(L);
  } else if (script >= argc && !(flags & (HAS_E | HAS_V))) {
    if (isatty(0)) {
      cd_repl(L);
    } else {
      int st = luaL_loadfile(L, NULL);
      if (run_chunk_status(L, st) != LUA_OK) { lua_pushboolean(L, 0); return 1; }
    }
  }
  lua_pushboolean(L, 1);
  return 1;
}

int main(int argc, char **argv) {
  if (argv[0] && argv[0][0]) {
    const char *slash = strrchr(argv[0], '/');
    progname = slash ? slash + 1 : argv[0];
  }
  cd_init();   /* before anything can reach GSL, whose default error handler aborts */
  lua_State *L = luaL_newstate();
  if (L) {
    base_alloc = lua_getallocf(L, &base_ud);
    lua_setallocf(L, app_alloc, NULL);
  }
  if (!L) {
    fprintf(stderr, "%s: cannot create state: not enough memory\n", progname);
    return EXIT_FAILURE;
  }
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  int status = lua_pcall(L, 2, 1, 0);
  int ok = lua_toboolean(L, -1);
  if (status != LUA_OK) cd_app_report(L, NULL);
  lua_close(L);
  return (ok && status == LUA_OK) ? EXIT_SUCCESS : EXIT_FAILURE;
}
