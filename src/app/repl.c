/*
 * repl.c — the interactive loop, as lua.c's doREPL: read a line (the line
 * editor, lineedit.h), try "return <line>" so that bare expressions print,
 * continue an incomplete chunk on the ">>" prompt and keep it as one history
 * entry, run it (Ctrl-C stops it and the session keeps its state), print the
 * results through camdyn.repl, let a lesson see the entry. Completion asks
 * camdyn.repl, which reads tables and never runs the user's code.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lauxlib.h>
#include <lua.h>

#include "app.h"
#include "lineedit.h"

#define PROMPT "> "
#define PROMPT2 ">> "
#define EOFMARK "<eof>"

static lua_State *replL = NULL;

/* ------------------------------------------------------------ completion */

/* camdyn.repl.complete(word, what comes before), or complete_string inside
 * a string literal (channel names), in a protected call (arguments: the two
 * strings as light userdata): nothing here may raise through the line
 * editor's frames, not even "not enough memory". */
static int complete_lua(lua_State *L) {
  const char *before = lua_touserdata(L, 1), *word = lua_touserdata(L, 2);
  size_t n = strlen(before);
  int in_string = n > 0 && (before[n - 1] == '"' || before[n - 1] == '\'');
  cd_app_push_module(L, "camdyn.repl");
  lua_getfield(L, -1, in_string ? "complete_string" : "complete");
  lua_pushstring(L, word);
  lua_pushstring(L, before);
  lua_call(L, 2, 1);
  return 1;
}

/* The line editor's completer (lineedit.h). */
static char **complete(const char *before, const char *word) {
  lua_State *L = replL;
  int top = lua_gettop(L);
  lua_pushcfunction(L, complete_lua);
  lua_pushlightuserdata(L, (void *)before);
  lua_pushlightuserdata(L, (void *)word);
  if (lua_pcall(L, 2, 1, 0) != LUA_OK || !lua_istable(L, -1)) {
    lua_settop(L, top);
    return NULL;
  }
  int n = (int)lua_rawlen(L, -1), k = 0;
  char **out = calloc((size_t)n + 1, sizeof *out);
  for (int i = 0; out && i < n; i++) {
    lua_rawgeti(L, -1, i + 1);
    const char *s = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
    if (s && (out[k] = strdup(s)) != NULL) k++;
    lua_pop(L, 1);
  }
  lua_settop(L, top);
  return out;
}

/* ------------------------------------------------------------ reading */

/* Reads one line; NULL at the end of input. Sets *cancelled on Ctrl-C (and
 * returns an empty line). */
static char *read_line(const char *prompt, int *cancelled) {
  cd_prompt_begin();
  char *line = cd_le_read(prompt, cancelled);
  cd_prompt_end();
  if (*cancelled && !line) line = calloc(1, 1);
  if (*cancelled && !line) *cancelled = 0;   /* no memory even for that: as an end of input */
  return line;
}

/* ------------------------------------------------------------ evaluation */

static int incomplete(lua_State *L, int status) {
  if (status == LUA_ERRSYNTAX) {
    size_t lmsg;
    const char *msg = lua_tolstring(L, -1, &lmsg);
    if (lmsg >= sizeof(EOFMARK) - 1 && strcmp(msg + lmsg - (sizeof(EOFMARK) - 1), EOFMARK) == 0) {
      lua_pop(L, 1);
      return 1;
    }
  }
  return 0;
}

/* Tries "return <line>" first, so bare expressions print. */
/* (Built with malloc: luaL_loadbuffer reports a memory error as a status, a
 * lua_pushfstring would raise it out of the REPL.) */
static int try_return(lua_State *L, const char *code) {
  size_t n = strlen(code) + 9;
  char *ret = malloc(n);
  if (!ret) return LUA_ERRMEM;
  snprintf(ret, n, "return %s;", code);
  int status = luaL_loadbuffer(L, ret, strlen(ret), "=stdin");
  free(ret);
  if (status != LUA_OK) lua_pop(L, 1);
  return status;
}

static int ends_with_semicolon(const char *s) {
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n')) n--;
  return n > 0 && s[n - 1] == ';';
}

static void report_error(lua_State *L);

/* camdyn.repl.<name>, in a protected call (argument: name as a light userdata). */
static int repl_fn(lua_State *L) {
  const char *name = lua_touserdata(L, 1);
  cd_app_push_module(L, "camdyn.repl");
  lua_getfield(L, -1, name);
  return 1;
}

/* Pushes camdyn.repl.<name>, or reports why not and returns 0. Nothing the
 * REPL does between chunks may raise (a memory error would end the session). */
static int push_repl_fn(lua_State *L, const char *name) {
  lua_pushcfunction(L, repl_fn);
  lua_pushlightuserdata(L, (void *)name);
  if (cd_app_pcall(L, 1, 1) == LUA_OK) return 1;
  const char *msg = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "(no message)";
  fprintf(stderr, "camdyn: %s\n", msg);
  fflush(stderr);
  lua_pop(L, 1);
  return 0;
}

/* Printing runs user code (__tostring, __len, __index): it is a call like
 * the chunk's, which Ctrl-C interrupts. */
static void print_results(lua_State *L, int base) {
  int n = lua_gettop(L) - base;
  if (n <= 0) return;
  if (!lua_checkstack(L, LUA_MINSTACK)) {   /* a chunk may return as many values as the stack holds */
    fprintf(stderr, "camdyn: %d results: too many to print\n", n);
    lua_settop(L, base);
    return;
  }
  if (!push_repl_fn(L, "print")) {
    lua_settop(L, base);
    return;
  }
  lua_insert(L, base + 1);
  if (cd_app_docall(L, n, 0) != LUA_OK) report_error(L);
  lua_settop(L, base);
}

/* Prints the error on the stack through camdyn.repl.format_error (message and
 * the Lua frames that say where), or raw if that fails. */
static void report_error(lua_State *L) {
  int top = lua_gettop(L);
  const char *msg = NULL;
  if (push_repl_fn(L, "format_error")) {
    lua_pushvalue(L, top);
    if (cd_app_pcall(L, 1, 1) == LUA_OK && lua_type(L, -1) == LUA_TSTRING) msg = lua_tostring(L, -1);
  }
  if (!msg && lua_type(L, top) == LUA_TSTRING) msg = lua_tostring(L, top);
  fprintf(stderr, "error: %s\n", msg ? msg : "(error object is not a string)");
  fflush(stderr);
  lua_settop(L, top);
}

/* ------------------------------------------------------------ entry hook */

/* Pushes camdyn.repl.on_entry if a Lua hook is set there (the lessons set
 * it), else pushes nothing and returns 0. */
static int push_entry_hook(lua_State *L) {
  lua_pushcfunction(L, repl_fn);
  lua_pushlightuserdata(L, (void *)"on_entry");
  if (cd_app_pcall(L, 1, 1) == LUA_OK && lua_isfunction(L, -1)) return 1;
  lua_pop(L, 1);
  return 0;
}

static int push_string_fn(lua_State *L) {
  lua_pushstring(L, lua_touserdata(L, 1));
  return 1;
}

static int pack_fn(lua_State *L) {
  int n = lua_gettop(L);
  lua_createtable(L, n, 1);
  lua_insert(L, 1);
  for (int i = n; i >= 1; i--) lua_rawseti(L, 1, i);
  lua_pushinteger(L, n);
  lua_setfield(L, 1, "n");
  return 1;
}

/* After each entry the hook sees what was typed and how it ended:
 * on_entry(chunk, true, {n = k, results...}) or on_entry(chunk, false, err).
 * It runs like an entry (Ctrl-C stops it, an error is reported, never fatal). */
static void run_entry_hook(lua_State *L, const char *chunk, int ok, int outcome) {
  int top = lua_gettop(L);
  if (!push_entry_hook(L)) return;
  lua_pushcfunction(L, push_string_fn);
  lua_pushlightuserdata(L, (void *)chunk);
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {   /* out of memory: no hook this time */
    lua_settop(L, top);
    return;
  }
  lua_pushboolean(L, ok);
  if (outcome) {
    lua_pushvalue(L, outcome);
  } else {
    lua_pushcfunction(L, pack_fn);   /* {n = 0} */
    if (lua_pcall(L, 0, 1, 0) != LUA_OK) {
      lua_settop(L, top);
      return;
    }
  }
  if (cd_app_docall(L, 3, 0) != LUA_OK) report_error(L);
  lua_settop(L, top);
}

/* Puts a table {n = k, ...} of the results above base at base + 1, leaving
 * the results above it (for the hook to see them after printing); nil if
 * there is no memory for it. */
static void pack_results(lua_State *L, int base) {
  int n = lua_gettop(L) - base;
  if (!lua_checkstack(L, n + 2)) {
    lua_pushnil(L);
    lua_insert(L, base + 1);
    return;
  }
  lua_pushcfunction(L, pack_fn);
  for (int i = 1; i <= n; i++) lua_pushvalue(L, base + i);
  if (lua_pcall(L, n, 1, 0) != LUA_OK) {
    lua_pop(L, 1);
    lua_pushnil(L);
  }
  lua_insert(L, base + 1);
}

void cd_repl(lua_State *L) {
  replL = L;
  cd_sigint_session();
  cd_le_open(complete);
  cd_history_open();
  int lesson = push_entry_hook(L);   /* a lesson under way has introduced itself */
  if (lesson) lua_pop(L, 1);
  if (isatty(1) && !lesson)
    printf("camdyn %s — cam and valve-train dynamics (%s).  help() for a guide.\n",
           CAMDYN_VERSION, LUA_RELEASE);
  for (;;) {
    int cancelled;
    char *line = read_line(PROMPT, &cancelled);
    if (!line) break;
    if (cancelled || line[0] == '\0') {
      if (!cancelled) run_entry_hook(L, "", 1, 0);   /* Enter: a lesson goes on */
      free(line);
      continue;
    }
    char *chunk = line;
    int base = lua_gettop(L);
    int quiet = ends_with_semicolon(chunk);
    int status;
    if (quiet) {   /* "x;" : evaluate x, print nothing */
      char *bare = strdup(chunk);
      if (!bare) {
        free(chunk);
        continue;
      }
      char *e = bare + strlen(bare);
      while (e > bare && e[-1] != ';') e--;
      if (e > bare) e[-1] = '\0';
      status = try_return(L, bare);
      free(bare);
    } else {
      status = try_return(L, chunk);
    }
    if (status != LUA_OK) {
      for (;;) {
        status = luaL_loadbuffer(L, chunk, strlen(chunk), "=stdin");
        if (!incomplete(L, status)) break;
        char *more = read_line(PROMPT2, &cancelled);
        if (!more || cancelled) {
          free(more);
          status = -1;
          break;
        }
        size_t n = strlen(chunk) + strlen(more) + 2;
        char *joined = malloc(n);
        if (!joined) {
          free(more);
          status = -1;
          break;
        }
        snprintf(joined, n, "%s\n%s", chunk, more);
        free(chunk);
        free(more);
        chunk = joined;
      }
    }
    cd_history_add(chunk);
    if (status == -1) {          /* Ctrl-C or Ctrl-D inside a chunk: drop it */
      free(chunk);
      lua_settop(L, base);
      continue;
    }
    if (status == LUA_OK) {
      status = cd_app_docall(L, 0, LUA_MULTRET);
      if (status == LUA_OK) {
        pack_results(L, base);
        if (!quiet) print_results(L, base + 1);
        run_entry_hook(L, chunk, 1, base + 1);
      }
    }
    if (status != LUA_OK) {
      report_error(L);
      run_entry_hook(L, chunk, 0, lua_gettop(L));
    }
    lua_settop(L, base);
    free(chunk);
  }
  if (isatty(1)) fputs("\n", stdout);
  fflush(stdout);
  cd_le_close();
}
