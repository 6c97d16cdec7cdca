/*
 * main.c — the camdyn program: `camdyn [options] [script [args]]`, with the
 * habits of the lua5.4 program (-e, -l, -i, -v, -h, -, --, the global `arg`),
 * camdyn preloaded as a global, and the REPL when stdin is a terminal. As in
 * lua.c: the command line is read once (collect_args), then pmain runs what
 * it asked for in a protected call.
 */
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
#include "lineedit.h"

static const char *progname = "camdyn";

/* ------------------------------------------------------------ running code */

/* The traceback, without the frames of camdyn's own lua/ files: they are not
 * where the user's mistake is. */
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
  cd_sigint_enter();
  int status = lua_pcall(L, nargs, nres, base);
  cd_sigint_leave();
  lua_remove(L, base);
  return status;
}

int cd_app_pcall(lua_State *L, int nargs, int nres) {
  cd_sigint_enter();
  int status = lua_pcall(L, nargs, nres, 0);
  cd_sigint_leave();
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

/* ------------------------------------------------------------ the command line */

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
  printf("line editor: %s\n", cd_le_name());
}

/* What the command line asks for, read once by collect_args. */
struct args {
  int interactive, version, help, lesson, has_e;
  const char *lesson_name;   /* --lesson's name (or lesson file); NULL resumes the last */
  const char *shard;         /* --shard's value, before or after the script */
  int script;                /* argv's index of the script; argc if none */
  int script_stdin;          /* the script is "-", not after "--": stdin */
  int nrun;                  /* -e and -l, in order: run[i] is "-e" or "-l" with value */
  struct { char opt; const char *value; } *run;
  char **sargv;              /* argv without a --shard after the script: the global arg */
  int sargc;
};

/* An option's value: the rest of the word (-estat) or the next word, which
 * must not be an option (as lua5.4 has it). */
static const char *option_value(char **argv, int *i, size_t len) {
  if (argv[*i][len] != '\0') return argv[*i] + len;
  if (argv[*i + 1] == NULL || argv[*i + 1][0] == '-') return NULL;
  return argv[++*i];
}

/* --shard k/n or --shard=k/n at argv[*i] (*i moves past its value): 1 if it
 * is one, 0 if not, -1 if it is a second, different one. */
static int shard_option(char **argv, int *i, struct args *a) {
  const char *w = argv[*i], *v;
  if (strncmp(w, "--shard=", 8) == 0) v = w + 8;
  else if (strcmp(w, "--shard") == 0 && argv[*i + 1]) v = argv[++*i];
  else return 0;
  if (a->shard && strcmp(a->shard, v) != 0) {
    fprintf(stderr, "%s: --shard given twice (%s and %s); give one\n", progname, a->shard, v);
    return -1;
  }
  a->shard = v;
  return 1;
}

enum { ARGS_OK, ARGS_USAGE, ARGS_BAD };

/* The options up to the script, then the script's arguments, from which a
 * --shard is taken out (up to a "--", after which all is the script's; a
 * last "--shard" without a value stays too). Prints what is wrong. */
static int collect_args(int argc, char **argv, struct args *a) {
  int i;
  for (i = 1; i < argc; i++) {
    const char *w = argv[i];
    int s;
    if (w[0] != '-') break;                                   /* the script */
    if (strcmp(w, "-") == 0) { a->script_stdin = 1; break; }  /* stdin as the script */
    if (strcmp(w, "--") == 0) { i++; break; }                 /* then the script */
    if ((s = shard_option(argv, &i, a)) != 0) {
      if (s < 0) return ARGS_BAD;
    } else if (strcmp(w, "--shard") == 0) {
      fprintf(stderr, "%s: '%s' needs an argument\n", progname, w);
      return ARGS_USAGE;
    } else if (strcmp(w, "-i") == 0) {
      a->interactive = 1;
    } else if (strcmp(w, "-v") == 0 || strcmp(w, "--version") == 0) {
      a->version = 1;
    } else if (strcmp(w, "-h") == 0 || strcmp(w, "--help") == 0) {
      a->help = 1;
    } else if (strcmp(w, "--lesson") == 0) {
      a->lesson = 1;
      if (argv[i + 1] && argv[i + 1][0] != '-') a->lesson_name = argv[++i];
    } else if (strncmp(w, "--lesson=", 9) == 0) {
      a->lesson = 1;
      a->lesson_name = w + 9;
    } else if (w[1] == 'e' || w[1] == 'l') {
      const char *v = option_value(argv, &i, 2);
      if (!v) {
        fprintf(stderr, "%s: '%s' needs an argument\n", progname, w);
        return ARGS_USAGE;
      }
      a->run[a->nrun].opt = w[1];
      a->run[a->nrun++].value = v;
      a->has_e |= w[1] == 'e';
    } else {
      fprintf(stderr, "%s: unrecognized option '%s'\n", progname, w);
      return ARGS_USAGE;
    }
  }
  a->script = i;
  for (int k = 0; k <= i && k < argc; k++) a->sargv[a->sargc++] = argv[k];
  int dashes = 0;
  for (int k = i + 1; k < argc; k++) {
    int s = dashes ? 0 : shard_option(argv, &k, a);
    if (s < 0) return ARGS_BAD;
    if (s == 0) {
      dashes |= strcmp(argv[k], "--") == 0;
      a->sargv[a->sargc++] = argv[k];
    }
  }
  a->sargv[a->sargc] = NULL;
  return ARGS_OK;
}

/* ------------------------------------------------------------ the state */

#ifdef CAMDYN_TEST_HOOKS
/* The test build's allocator (CAMDYN_TEST_HOOKS, never in a production
 * build): Lua's own, except that fail_allocations(skip [, n]) in camdyn's
 * private table (debug.getregistry()["camdyn.internal"]) lets `skip` more
 * allocations that grow memory through and fails the n (default 1) after them, so the suite can show the REPL and everything under it
 * surviving "not enough memory" at any point (issue 13). A shrink or a free
 * always goes through, as Lua needs. */
static lua_Alloc base_alloc;
static void *base_ud;
static long fail_skip = 0, fail_left = 0;

static void *test_alloc(void *ud, void *ptr, size_t osize, size_t nsize) {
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

static void test_hooks(lua_State *L) {
  base_alloc = lua_getallocf(L, &base_ud);
  lua_setallocf(L, test_alloc, NULL);
  lua_pushcfunction(L, l_fail_allocations);
  cdL_set_internal(L, "fail_allocations");
}
#endif

/* camdyn as a global, its common units as globals, help() and lesson. */
static void open_camdyn(lua_State *L) {
  luaL_requiref(L, "camdyn", cd_luaopen_camdyn, 1);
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

/* internal.sweep_parse_shard(spec, source), then internal.shard = spec
 * (every camdyn.sweep then runs only that part), in camdyn's private table;
 * arguments: the spec and source as light userdata. */
static int shard_fn(lua_State *L) {
  const char *spec = lua_touserdata(L, 1), *source = lua_touserdata(L, 2);
  cdL_push_internal(L);
  lua_getfield(L, -1, "sweep_parse_shard");
  lua_pushstring(L, spec);
  lua_pushstring(L, source);
  lua_call(L, 2, 0);
  lua_pushstring(L, spec);
  lua_setfield(L, -2, "shard");
  return 0;
}

/* The shard every camdyn.sweep runs: --shard, else CAMDYN_SHARD. */
static int set_shard(lua_State *L, const char *spec) {
  const char *source = "camdyn --shard";
  if (!spec) {
    spec = getenv("CAMDYN_SHARD");
    source = "CAMDYN_SHARD";
  }
  if (!spec || !spec[0]) return 1;
  lua_pushcfunction(L, shard_fn);
  lua_pushlightuserdata(L, (void *)spec);
  lua_pushlightuserdata(L, (void *)source);
  if (lua_pcall(L, 2, 0, 0) == LUA_OK) return 1;
  cd_app_report(L, NULL);
  return 0;
}

/* The global `arg`, as lua5.4 builds it: arg[0] the script, options below. */
static void create_arg_table(lua_State *L, char **argv, int argc, int script) {
  int narg = argc - (script + 1);
  lua_createtable(L, narg > 0 ? narg : 0, script + 1);
  for (int i = 0; i < argc; i++) {
    lua_pushstring(L, argv[i]);
    lua_rawseti(L, -2, i - script);
  }
  lua_setglobal(L, "arg");
}

/* ------------------------------------------------------------ what to run */

static int report_status(lua_State *L, int status) {
  if (status != LUA_OK) cd_app_report(L, NULL);
  return status == LUA_OK;
}

static int dochunk(lua_State *L, int status) {
  if (status == LUA_OK) status = cd_app_docall(L, 0, 0);
  return report_status(L, status);
}

/* -e and -l, in the order given. */
static int run_options(lua_State *L, const struct args *a) {
  for (int i = 0; i < a->nrun; i++) {
    const char *v = a->run[i].value;
    if (a->run[i].opt == 'e') {
      if (!dochunk(L, luaL_loadbuffer(L, v, strlen(v), "=(command line)"))) return 0;
    } else {
      lua_getglobal(L, "require");
      lua_pushstring(L, v);
      if (!report_status(L, cd_app_docall(L, 1, 1))) return 0;
      lua_setglobal(L, v);
    }
  }
  return 1;
}

static int run_script(lua_State *L, const struct args *a) {
  int status = luaL_loadfile(L, a->script_stdin ? NULL : a->sargv[a->script]);
  if (status == LUA_OK) {
    int n = 0;
    for (int i = a->script + 1; i < a->sargc; i++, n++) lua_pushstring(L, a->sargv[i]);
    status = cd_app_docall(L, n, LUA_MULTRET);
  }
  return report_status(L, status);
}

/* camdyn.repl.<fn>(arg) (snapshot, loaded) or camdyn.lesson.start(arg);
 * arguments: fn as a light userdata, arg. */
static int app_call_fn(lua_State *L) {
  const char *fn = lua_touserdata(L, 1);
  if (strcmp(fn, "lesson") == 0) {
    cd_app_push_module(L, "camdyn");
    lua_getfield(L, -1, "lesson");
    lua_getfield(L, -1, "start");
  } else {
    cd_app_push_module(L, "camdyn.repl");
    lua_getfield(L, -1, fn);
  }
  lua_pushvalue(L, 2);
  lua_call(L, 1, 0);
  return 0;
}

/* Calls it like an entry; failures are reported. */
static int app_call(lua_State *L, const char *fn, const char *arg) {
  lua_pushcfunction(L, app_call_fn);
  lua_pushlightuserdata(L, (void *)fn);
  if (arg) lua_pushstring(L, arg); else lua_pushnil(L);
  return report_status(L, cd_app_docall(L, 2, 0));
}

static int pmain(lua_State *L) {
  int argc = (int)lua_tointeger(L, 1);
  char **argv = lua_touserdata(L, 2);
  struct args a;
  memset(&a, 0, sizeof a);
  a.run = lua_newuserdatauv(L, sizeof *a.run * (size_t)argc, 0);
  a.sargv = lua_newuserdatauv(L, sizeof(char *) * ((size_t)argc + 1), 0);
  int st = collect_args(argc, argv, &a);
  if (st != ARGS_OK) {
    if (st == ARGS_USAGE) print_usage(stderr);
    return 0;
  }
  if (a.help) {
    print_usage(stdout);
    lua_pushboolean(L, 1);
    return 1;
  }
  int has_script = a.script < argc;
  luaL_checkversion(L);
  luaL_openlibs(L);
  cd_sigint_init(L);   /* before any user code: its coroutines inherit the hook */
  open_camdyn(L);
#ifdef CAMDYN_TEST_HOOKS
  test_hooks(L);
#endif
  if (!set_shard(L, a.shard)) return 0;
  create_arg_table(L, a.sargv, a.sargc, has_script ? a.script : 0);
  if (a.version && !a.interactive) print_version();
  if (!run_options(L, &a)) return 0;
  int announce = a.interactive && has_script;
  if (announce && !app_call(L, "snapshot", NULL)) return 0;
  if (has_script && !run_script(L, &a)) return 0;
  if (a.lesson || a.interactive) {   /* a lesson: the REPL, even on a pipe (scripted answers) */
    if (announce && !app_call(L, "loaded", argv[a.script])) return 0;
    if (a.lesson && !app_call(L, "lesson", a.lesson_name)) return 0;
    cd_repl(L);
  } else if (!has_script && !a.has_e && !a.version) {
    if (isatty(0)) cd_repl(L);
    else if (!dochunk(L, luaL_loadfile(L, NULL))) return 0;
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
  if (!L) {
    fprintf(stderr, "%s: cannot create state: not enough memory\n", progname);
    return EXIT_FAILURE;
  }
  lua_pushcfunction(L, pmain);
  lua_pushinteger(L, argc);
  lua_pushlightuserdata(L, argv);
  int status = lua_pcall(L, 2, 1, 0);
  int ok = status == LUA_OK && lua_toboolean(L, -1);
  if (status != LUA_OK) cd_app_report(L, NULL);
  lua_close(L);
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
