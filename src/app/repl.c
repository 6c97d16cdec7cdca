/*
 * repl.c — the interactive loop: readline editing and completion, history in
 * $XDG_STATE_HOME/camdyn/history written after every entry, auto-printing of
 * expressions, multi-line chunks, Ctrl-C that never loses the session.
 * Without readline (CAMDYN_READLINE=OFF) it falls back to fgets, as lua.c does.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lauxlib.h>
#include <lua.h>

#include "app.h"

#ifdef CAMDYN_USE_READLINE
#include <readline/history.h>
#include <readline/readline.h>
#endif

#define PROMPT "> "
#define PROMPT2 ">> "
#define EOFMARK "<eof>"

static lua_State *replL = NULL;
static volatile sig_atomic_t prompt_interrupted = 0;
static char history_path[4096] = "";

/* ------------------------------------------------------------ history */

static int mkdirs(char *path) {
  for (char *p = path + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    int r = mkdir(path, 0700);
    *p = '/';
    if (r != 0 && errno != EEXIST) return -1;
  }
  return 0;
}

static void history_setup(void) {
  const char *state = getenv("XDG_STATE_HOME");
  const char *home = getenv("HOME");
  if (state && state[0] == '/')
    snprintf(history_path, sizeof history_path, "%s/camdyn/history", state);
  else if (home && home[0])
    snprintf(history_path, sizeof history_path, "%s/.local/state/camdyn/history", home);
  else
    return;
  if (mkdirs(history_path) != 0) history_path[0] = '\0';
#ifdef CAMDYN_USE_READLINE
  history_write_timestamps = 1;    /* timestamps delimit multi-line entries */
  history_multiline_entries = 1;
  if (history_path[0]) read_history(history_path);
#endif
}

/* Every entry goes to disk at once, so a crash or a kill loses nothing. */
static void history_save(const char *entry) {
#ifdef CAMDYN_USE_READLINE
  HIST_ENTRY *last = history_length > 0 ? history_get(history_base + history_length - 1) : NULL;
  if (last && strcmp(last->line, entry) == 0) return;   /* repeating a line adds nothing */
  char stamp[32];
  snprintf(stamp, sizeof stamp, "#%lld", (long long)time(NULL));
  add_history(entry);
  add_history_time(stamp);   /* a timestamp line keeps a multi-line entry whole on disk */
  if (!history_path[0]) return;
  if (access(history_path, F_OK) != 0) {
    FILE *f = fopen(history_path, "w");
    if (f) fclose(f);
  }
  append_history(1, history_path);
  history_truncate_file(history_path, 2000);
#else
  (void)entry;
#endif
}

/* ------------------------------------------------------------ completion */

#ifdef CAMDYN_USE_READLINE
static char **matches = NULL;
static int nmatches = 0, match_index = 0;

static void free_matches(void) {
  for (int i = 0; i < nmatches; i++) free(matches[i]);
  free(matches);
  matches = NULL;
  nmatches = 0;
}

/* Asks camdyn.repl.complete (Lua, reads tables raw, never runs user code);
 * inside a string literal, camdyn.repl.complete_string offers channel names. */
static int in_string = 0;
static int word_start = 0;   /* where the completed word begins in rl_line_buffer */

static void collect_matches(const char *text) {
  free_matches();
  lua_State *L = replL;
  int top = lua_gettop(L);
  lua_getglobal(L, "require");
  lua_pushliteral(L, "camdyn.repl");
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) { lua_settop(L, top); return; }
  lua_getfield(L, -1, in_string ? "complete_string" : "complete");
  lua_pushstring(L, text);
  lua_pushlstring(L, rl_line_buffer, (size_t)word_start);   /* what comes before: the call it is in */
  if (lua_pcall(L, 2, 1, 0) != LUA_OK || !lua_istable(L, -1)) { lua_settop(L, top); return; }
  int n = (int)lua_rawlen(L, -1);
  matches = calloc((size_t)n + 1, sizeof *matches);
  for (int i = 0; matches && i < n; i++) {
    lua_rawgeti(L, -1, i + 1);
    const char *s = lua_tostring(L, -1);
    if (s) matches[nmatches++] = strdup(s);
    lua_pop(L, 1);
  }
  lua_settop(L, top);
}

static char *generator(const char *text, int state) {
  if (state == 0) {
    collect_matches(text);
    match_index = 0;
  }
  if (matches && match_index < nmatches) return strdup(matches[match_index++]);
  return NULL;
}

static char **attempt_completion(const char *text, int start, int end) {
  (void)end;
  in_string = start > 0 && (rl_line_buffer[start - 1] == '"' || rl_line_buffer[start - 1] == '\'');
  word_start = start;
  rl_attempted_completion_over = 1;     /* never fall back to file names */
  rl_completion_append_character = '\0';
  return rl_completion_matches(text, generator);
}

/* readline's input. SIGINT stays blocked while readline works and is let in
 * only inside pselect(), so a Ctrl-C can never slip between the flag check
 * and a blocking read: it empties the line and ends it with a newline, and
 * readline returns "" (the loop then drops any pending chunk). */
static sigset_t wait_mask;   /* the mask to wait with: SIGINT unblocked */
/* The terminal opened a second time, non-blocking: a Ctrl-C flushes the
 * input queue between pselect() saying "readable" and read(), and a blocking
 * read would then wait with SIGINT blocked. Its own file description keeps
 * O_NONBLOCK away from the shell's. */
static int input_fd = -1;

static int repl_getc(FILE *stream) {
  int fd = input_fd >= 0 ? input_fd : fileno(stream);
  for (;;) {
    if (prompt_interrupted) {
      rl_replace_line("", 0);
      return '\n';
    }
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    int r = pselect(fd + 1, &fds, NULL, NULL, NULL, &wait_mask);
    if (r < 0) {
      if (errno == EINTR) continue;
      return EOF;
    }
    unsigned char c;
    ssize_t n = read(fd, &c, 1);
    if (n == 1) return c;
    if (n == 0) return EOF;
    if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) return EOF;
  }
}
#endif

static void prompt_action(int sig) {
  (void)sig;
  prompt_interrupted = 1;
}

/* Reads one line; NULL at end of input. Sets *cancelled on Ctrl-C. */
static char *read_line(const char *prompt, int *cancelled) {
  struct sigaction sa, old;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = prompt_action;   /* no SA_RESTART: read() must return EINTR */
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old);
  prompt_interrupted = 0;
  *cancelled = 0;
  char *line;
#ifdef CAMDYN_USE_READLINE
  sigset_t block, saved;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigprocmask(SIG_BLOCK, &block, &saved);
  wait_mask = saved;
  sigdelset(&wait_mask, SIGINT);
  line = readline(prompt);
  sigprocmask(SIG_SETMASK, &saved, NULL);
#else
  static char buf[8192];
  fputs(prompt, stdout);
  fflush(stdout);
  line = fgets(buf, sizeof buf, stdin) ? strdup(buf) : NULL;
  if (line) {
    size_t n = strlen(line);
    if (n && line[n - 1] == '\n') line[n - 1] = '\0';
  } else if (errno == EINTR) {
    clearerr(stdin);
    line = strdup("");
  }
#endif
  sigaction(SIGINT, &old, NULL);
  if (prompt_interrupted) {
    *cancelled = 1;
#ifndef CAMDYN_USE_READLINE
    fputs("\n", stdout);
    fflush(stdout);
#endif
  }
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
static int try_return(lua_State *L, const char *code) {
  const char *ret = lua_pushfstring(L, "return %s;", code);
  int status = luaL_loadbuffer(L, ret, strlen(ret), "=stdin");
  lua_remove(L, -2);
  if (status != LUA_OK) lua_pop(L, 1);
  return status;
}

static int ends_with_semicolon(const char *s) {
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\n')) n--;
  return n > 0 && s[n - 1] == ';';
}

static void print_results(lua_State *L, int base) {
  int n = lua_gettop(L) - base;
  if (n <= 0) return;
  lua_getglobal(L, "require");
  lua_pushliteral(L, "camdyn.repl");
  if (lua_pcall(L, 1, 1, 0) != LUA_OK) {
    cd_app_report(L, "camdyn");
    lua_settop(L, base);
    return;
  }
  lua_getfield(L, -1, "print");
  lua_remove(L, -2);
  lua_insert(L, base + 1);
  if (lua_pcall(L, n, 0, 0) != LUA_OK) cd_app_report(L, "camdyn");
  lua_settop(L, base);
}

/* Prints the error on the stack through camdyn.repl.format_error (message and
 * the Lua frames that say where), or raw if that fails. */
static void report_error(lua_State *L) {
  int top = lua_gettop(L);
  const char *msg = NULL;
  lua_getglobal(L, "require");
  lua_pushliteral(L, "camdyn.repl");
  if (lua_pcall(L, 1, 1, 0) == LUA_OK) {
    lua_getfield(L, -1, "format_error");
    lua_pushvalue(L, top);
    if (lua_pcall(L, 1, 1, 0) == LUA_OK) msg = lua_tostring(L, -1);
  }
  if (!msg) msg = lua_tostring(L, top);
  fprintf(stderr, "error: %s\n", msg ? msg : "(error object is not a string)");
  fflush(stderr);
  lua_settop(L, top);
}

/* ------------------------------------------------------------ entry hook */

/* Pushes camdyn.repl.on_entry if a Lua hook is set there (the lessons set
 * it), else pushes nothing and returns 0. */
static int push_entry_hook(lua_State *L) {
  lua_getglobal(L, "require");
  lua_pushliteral(L, "camdyn.repl");
  if (lua_pcall(L, 1, 1, 0) != LUA_OK || !lua_istable(L, -1)) { lua_pop(L, 1); return 0; }
  lua_getfield(L, -1, "on_entry");
  lua_remove(L, -2);
  if (lua_isfunction(L, -1)) return 1;
  lua_pop(L, 1);
  return 0;
}

/* After each entry the hook sees what was typed and how it ended:
 * on_entry(chunk, true, {n = k, results...}) or on_entry(chunk, false, err).
 * It runs like an entry (Ctrl-C stops it, an error is reported, never fatal). */
static void run_entry_hook(lua_State *L, const char *chunk, int ok, int outcome) {
  int top = lua_gettop(L);
  if (!push_entry_hook(L)) return;
  lua_pushstring(L, chunk);
  lua_pushboolean(L, ok);
  if (outcome) lua_pushvalue(L, outcome); else lua_createtable(L, 0, 1);
  if (cd_app_docall(L, 3, 0) != LUA_OK) report_error(L);
  lua_settop(L, top);
}

/* Moves the results above base into a table {n = k, ...} at base + 1,
 * leaving the results above it (for the hook to see them after printing). */
static void pack_results(lua_State *L, int base) {
  int n = lua_gettop(L) - base;
  lua_createtable(L, n, 1);
  for (int i = 1; i <= n; i++) {
    lua_pushvalue(L, base + i);
    lua_rawseti(L, -2, i);
  }
  lua_pushinteger(L, n);
  lua_setfield(L, -2, "n");
  lua_insert(L, base + 1);
}

void cd_repl(lua_State *L) {
  replL = L;
  history_setup();
#ifdef CAMDYN_USE_READLINE
  rl_readline_name = "camdyn";
  rl_catch_signals = 0;
  rl_getc_function = repl_getc;
  const char *tty = isatty(0) ? ttyname(0) : NULL;
  if (tty) input_fd = open(tty, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  rl_attempted_completion_function = attempt_completion;
  rl_basic_word_break_characters = " \t\n\"\\'><=;+-*/%^~#{}()[],&|";
  rl_completer_word_break_characters = (char *)" \t\n\"\\'><=;+-*/%^~#{}()[],&|";
#endif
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
        snprintf(joined, n, "%s\n%s", chunk, more);
        free(chunk);
        free(more);
        chunk = joined;
      }
    }
    history_save(chunk);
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
#ifdef CAMDYN_USE_READLINE
  if (input_fd >= 0) close(input_fd);
  input_fd = -1;
#endif
}
