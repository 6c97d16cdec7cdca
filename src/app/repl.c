/*
 * repl.c — the interactive loop: readline editing and completion, history in
 * $XDG_STATE_HOME/camdyn/history written after every entry, auto-printing of
 * expressions, multi-line chunks, Ctrl-C that never loses the session.
 * Without readline (CAMDYN_READLINE=OFF) it falls back to fgets, as lua.c does.
 */
#define _GNU_SOURCE   /* RTLD_NEXT: readline's own functions that camdyn wraps */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdarg.h>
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
#include "cdlua.h"

#ifdef CAMDYN_USE_READLINE
#include <dlfcn.h>
#include <readline/history.h>
#define USE_VARARGS      /* rl_message's prototype (camdyn defines it, below) */
#define PREFER_STDARG
#include <readline/readline.h>
#endif

#define PROMPT "> "
#define PROMPT2 ">> "
#define EOFMARK "<eof>"

static lua_State *replL = NULL;
static volatile sig_atomic_t prompt_interrupted = 0;
static volatile sig_atomic_t at_prompt = 0;      /* 1 while a line is being typed */
static volatile sig_atomic_t winch = 0;          /* the terminal was resized */
static char history_path[4096] = "";

/* SIGINT for the REPL's whole life: at the prompt it cancels the line being
 * typed; anywhere else it interrupts what runs (cd_app_sigint), so a Ctrl-C
 * while results print, an error is reported or the history is saved -- or a
 * storm of them after an interrupted run -- never ends the session. */
static void repl_sigint(int sig) {
  if (at_prompt) prompt_interrupted = 1;
  else cd_app_sigint(sig);
}

static void repl_sigwinch(int sig) {
  (void)sig;
  winch = 1;
}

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

/* The history file holds one entry a line: "\\" "\n" and "\r" escaped, and a
 * leading "#" too, so a line of the file that starts with "#" is never an
 * entry (the first one names the format). readline's own format marks
 * multi-line entries with "#<digits>" timestamp lines, which an entry's own
 * line "#123" was taken for (issue 14.9); a file in that format is read once
 * and rewritten in this one. */
#define HISTORY_HEADER "#camdyn history 2"
#define HISTORY_KEEP 2000            /* entries kept */
#define HISTORY_ENTRY_MAX 65536      /* longer entries (a pasted megabyte) are not kept */

#ifdef CAMDYN_USE_READLINE
static int history_file_entries = 0;   /* entries in the file; -1: rewrite it */

static void unescape(char *s) {
  char *w = s;
  if (s[0] == '\\' && s[1] == '#') s++;
  for (char *r = s; *r; r++) {
    if (*r == '\\' && r[1]) {
      r++;
      *w++ = *r == 'n' ? '\n' : *r == 'r' ? '\r' : *r;
    } else {
      *w++ = *r;
    }
  }
  *w = '\0';
}

/* The escaped entry and its newline, in a malloc'ed buffer (*len bytes). */
static char *escape(const char *s, size_t *len) {
  size_t n = strlen(s);
  char *out = malloc(2 * n + 3), *w = out;
  if (!out) return NULL;
  if (s[0] == '#') *w++ = '\\';
  for (; *s; s++) {
    if (*s == '\\' || *s == '\n' || *s == '\r') {
      *w++ = '\\';
      *w++ = *s == '\n' ? 'n' : *s == '\r' ? 'r' : '\\';
    } else {
      *w++ = *s;
    }
  }
  *w++ = '\n';
  *len = (size_t)(w - out);
  return out;
}

static int write_history_file(FILE *fp, void *ud) {
  (void)ud;
  if (fputs(HISTORY_HEADER "\n", fp) == EOF) return -1;
  HIST_ENTRY **list = history_list();
  int n = 0;
  for (int i = 0; list && list[i]; i++) {
    size_t len;
    char *e = escape(list[i]->line, &len);
    if (!e || fwrite(e, 1, len, fp) != len) {
      free(e);
      return -1;
    }
    free(e);
    n++;
  }
  history_file_entries = n;
  return 0;
}

static void history_load(void) {
  FILE *f = fopen(history_path, "r");
  if (!f) return;
  char *line = NULL;
  size_t cap = 0;
  ssize_t n = getline(&line, &cap, f);
  if (n < 0 || strncmp(line, HISTORY_HEADER, strlen(HISTORY_HEADER)) != 0) {
    /* readline's format (or nothing): read by readline, rewritten at the next entry */
    free(line);
    fclose(f);
    history_write_timestamps = 1;
    history_multiline_entries = 1;
    read_history(history_path);
    history_write_timestamps = 0;
    history_multiline_entries = 0;
    history_file_entries = -1;
    return;
  }
  while ((n = getline(&line, &cap, f)) >= 0) {
    if (n > 0 && line[n - 1] == '\n') line[--n] = '\0';
    if (line[0] == '#' || line[0] == '\0') continue;
    unescape(line);
    add_history(line);
    history_file_entries++;
  }
  free(line);
  fclose(f);
}
#endif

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
  stifle_history(HISTORY_KEEP);
  if (history_path[0]) history_load();
#endif
}

/* Every entry goes to disk at once (one append), so a crash or a kill loses
 * nothing; the file is rewritten, atomically, when it has grown well past
 * what is kept. */
static void history_save(const char *entry) {
#ifdef CAMDYN_USE_READLINE
  HIST_ENTRY *last = history_length > 0 ? history_get(history_base + history_length - 1) : NULL;
  if (last && strcmp(last->line, entry) == 0) return;   /* repeating a line adds nothing */
  if (strlen(entry) > HISTORY_ENTRY_MAX) return;
  add_history(entry);
  if (!history_path[0]) return;
  if (history_file_entries < 0 || history_file_entries >= HISTORY_KEEP + HISTORY_KEEP / 4) {
    cdL_write_atomic(history_path, write_history_file, NULL, NULL, 0);
    return;
  }
  size_t len;
  char *e = escape(entry, &len);
  int fd = open(history_path, O_WRONLY | O_APPEND | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (e && fd >= 0) {
    struct stat st;
    if (fstat(fd, &st) == 0 && st.st_size == 0 && write(fd, HISTORY_HEADER "\n", strlen(HISTORY_HEADER) + 1) < 0) {
      /* a full disk: the entry stays in memory */
    }
    if (write(fd, e, len) == (ssize_t)len) history_file_entries++;
  }
  if (fd >= 0) close(fd);
  free(e);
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

/* camdyn.repl.complete[_string](text, what comes before), in a protected
 * call (arguments: text as a light userdata, the prefix's length): nothing
 * here may raise through readline's frames, not even "not enough memory". */
static int complete_lua(lua_State *L) {
  const char *text = lua_touserdata(L, 1);
  size_t before = (size_t)lua_tointeger(L, 2);
  cd_app_push_module(L, "camdyn.repl");
  lua_getfield(L, -1, in_string ? "complete_string" : "complete");
  lua_pushstring(L, text);
  lua_pushlstring(L, rl_line_buffer, before);   /* what comes before: the call it is in */
  lua_call(L, 2, 1);
  return 1;
}

static void collect_matches(const char *text) {
  free_matches();
  lua_State *L = replL;
  int top = lua_gettop(L);
  lua_pushcfunction(L, complete_lua);
  lua_pushlightuserdata(L, (void *)text);
  lua_pushinteger(L, word_start);
  if (lua_pcall(L, 2, 1, 0) != LUA_OK || !lua_istable(L, -1)) { lua_settop(L, top); return; }
  int n = (int)lua_rawlen(L, -1);
  matches = calloc((size_t)n + 1, sizeof *matches);
  for (int i = 0; matches && i < n; i++) {
    lua_rawgeti(L, -1, i + 1);
    const char *s = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : NULL;
    char *m = s ? strdup(s) : NULL;
    if (m) matches[nmatches++] = m;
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
 * and a blocking wait. A Ctrl-C never changes readline's state from here:
 * repl_getc hands readline keys that end the line through its own commands
 * (replacing the line from this callback, as camdyn once did, left the undo
 * list pointing into the old line: the double free in rl_do_undo under
 * rl_revert_line of issue 14.7). readline() itself, not its callback
 * interface: that one leaves _rl_top_level pointing into a returned frame
 * after a nested rl_callback_read_char (a numeric argument or a search that
 * ends with a key to run), and the next C-g jumps there. */
static sigset_t wait_mask;   /* the mask to wait with: SIGINT unblocked */
/* The terminal opened a second time, non-blocking: a Ctrl-C flushes the
 * input queue between pselect() saying "readable" and read(), and a blocking
 * read would then wait with SIGINT blocked. Its own file description keeps
 * O_NONBLOCK away from the shell's. */
static int input_fd = -1;

static int input_fileno(void) { return input_fd >= 0 ? input_fd : fileno(rl_instream ? rl_instream : stdin); }

/* The keys a Ctrl-C at the prompt becomes. Inside a read that wants more,
 * readline's bracketed paste among them, the paste's end marker comes first
 * (readline 8.2 leaves a paste that ends in EOF unterminated and
 * rl_insert_text reads past it: ASan heap-buffer-overflow under
 * rl_bracketed_paste_begin). Then C-g twice (aborts a history search, a key
 * sequence, a numeric argument, a pager) and CANCEL_KEY, bound to
 * cancel_command, which accepts the line as it stands (read_line drops it);
 * in the end EOF, which makes readline return. */
#define CANCEL_KEY 0x1e   /* C-^: does nothing when typed without a Ctrl-C */
static int paste_end_sent = 0, cancel_sent = 0;   /* since the line began */

static char bell_style[16] = "";   /* the user's, while the C-g's ring no bell */

static int interrupt_key(void) {
  static const char marker[] = "\033[201~";
  static const int keys[] = {7, 7, CANCEL_KEY};
  if (!bell_style[0]) {
    const char *v = rl_variable_value("bell-style");
    snprintf(bell_style, sizeof bell_style, "%s", v ? v : "audible");
    rl_variable_bind("bell-style", "none");
  }
  if (RL_ISSTATE(RL_STATE_MOREINPUT) && paste_end_sent < (int)sizeof marker - 1)
    return (unsigned char)marker[paste_end_sent++];
  if (cancel_sent < 9) return keys[cancel_sent++ % 3];
  return EOF;
}

/* The terminal gone: the end marker too, then EOF. */
static int end_of_input(void) {
  static const char marker[] = "\033[201~";
  if (RL_ISSTATE(RL_STATE_MOREINPUT) && paste_end_sent < (int)sizeof marker - 1)
    return (unsigned char)marker[paste_end_sent++];
  return EOF;
}

/* readline's own definition of a function camdyn defines too. */
static void *readline_own(const char *name) { return dlsym(RTLD_NEXT, name); }

/* Each bracketed paste gets its own end marker: counted per line, a second
 * paste in the line (begun from a keyboard macro's keys, say) that a Ctrl-C
 * or the end of input cut was left unterminated after all (the same overflow;
 * make fuzz-repl, seed 8088). libreadline's key bindings reach camdyn's. */
int rl_bracketed_paste_begin(int count, int key) {
  static int (*own)(int, int) = NULL;
  if (!own) own = (int (*)(int, int))readline_own("rl_bracketed_paste_begin");
  paste_end_sent = 0;
  return own ? own(count, key) : 0;
}

static int cancel_command(int count, int key) {
  (void)count;
  if (!prompt_interrupted) return rl_ding();
  rl_point = rl_end;
  return rl_newline(1, key);
}

/* Undo lists with one owner. GNU readline 8.2 hands one line's undo list to
 * up to three holders: the line being edited (rl_undo_list), the line put
 * aside while history is browsed (_rl_saved_line_for_history) and the
 * history entry the line came from (its data). It stores one list in two of
 * them (rl_maybe_save_line, rl_maybe_replace_line), lists grow at the head so
 * two holders also share tails, and rl_do_undo repairs only the aliases of a
 * list's head. Whichever holder freed first left another dangling: a
 * heap-use-after-free or double free in rl_do_undo <- rl_revert_line <-
 * readline_internal_teardown at the next Enter, reached by the REPL fuzzer
 * with a few keys (Page Up, C-u, Page Up, Backspace, Page Down, M->, Up on two
 * history lines; readline 8.2 binds Page Up/Down to the history searches
 * itself, from the terminal's kP/kN: terminal.c; issue 14.7).
 *
 * camdyn gives each list one owner. Readline's holders other than the line
 * being edited keep text, never a list: whenever readline replaces the
 * edited line (the functions below, which libreadline calls through its PLT,
 * so camdyn's definitions are the ones it reaches) that line's list is freed,
 * and the line put aside while browsing hands its list to camdyn, which gives
 * it back with the line. What is lost is undoing, after coming back to a
 * history entry, the edits made on it before leaving it. Edits written into
 * history entries while browsing are taken back once the line is accepted
 * (readline_line): the history keeps what was run. */
extern HIST_ENTRY *_rl_saved_line_for_history;

static void drop_undo_list(void) {
  if (rl_undo_list) rl_free_undo_list();
}

/* The line put aside keeps its undo list too, but in camdyn's hands, never
 * in readline's (saved_line_undo): it goes back to the line when readline
 * brings the line back (Down past the newest entry, a history search that
 * finds nothing), so undo works across browsing. readline drops a line put
 * aside without bringing it back when a search finds a line (search.c,
 * make_history_line_current): the list is freed at camdyn's next call. */
static UNDO_LIST *saved_line_undo = NULL;
static int nsearch_starting = 0;   /* a non-incremental search (M-p) is being set up */

static void free_list(UNDO_LIST *list) {
  UNDO_LIST *keep = rl_undo_list;
  rl_undo_list = list;
  rl_free_undo_list();
  rl_undo_list = keep;
}

static void saved_line_drop(void) {
  if (saved_line_undo) free_list(saved_line_undo);
  saved_line_undo = NULL;
}

static void saved_line_settle(void) {
  if (!_rl_saved_line_for_history) saved_line_drop();
}

int rl_maybe_save_line(void) {
  static int (*own)(void) = NULL;
  if (!own) own = (int (*)(void))readline_own("rl_maybe_save_line");
  saved_line_settle();
  int created = _rl_saved_line_for_history == NULL;
  int r = own ? own() : 0;
  if (_rl_saved_line_for_history) {
    _rl_saved_line_for_history->data = NULL;   /* readline's own stored rl_undo_list there */
    if (created) {             /* the list goes aside with its line */
      saved_line_undo = rl_undo_list;
      rl_undo_list = NULL;
    } else if (nsearch_starting) {
      drop_undo_list();        /* readline clears rl_undo_list next, to read the search string */
    }
  }
  nsearch_starting = 0;
  return r;
}

int rl_maybe_unsave_line(void) {
  static int (*own)(void) = NULL;
  if (!own) own = (int (*)(void))readline_own("rl_maybe_unsave_line");
  saved_line_settle();
  if (!_rl_saved_line_for_history) return own ? own() : 0;
  drop_undo_list();
  int r = own ? own() : 0;
  rl_undo_list = saved_line_undo;   /* the line is back, and its undo */
  saved_line_undo = NULL;
  return r;
}

/* Frees the line put aside. If the line being edited is still that line
 * (Up with no older entry), its undo comes back to it. */
int _rl_free_saved_history_line(void) {
  static int (*own)(void) = NULL;
  if (!own) own = (int (*)(void))readline_own("_rl_free_saved_history_line");
  saved_line_settle();
  if (_rl_saved_line_for_history && saved_line_undo && !rl_undo_list &&
      strcmp(_rl_saved_line_for_history->line, rl_line_buffer) == 0) {
    rl_undo_list = saved_line_undo;
    saved_line_undo = NULL;
  }
  saved_line_drop();
  return own ? own() : 0;
}

/* readline sets up a search context before it puts the line aside. */
void *_rl_scxt_alloc(int type, int flags) {
  static void *(*own)(int, int) = NULL;
  if (!own) own = (void *(*)(int, int))readline_own("_rl_scxt_alloc");
  if (type == 2) nsearch_starting = 1;   /* RL_SEARCH_NSEARCH (rlprivate.h) */
  return own ? own(type, flags) : NULL;
}

void rl_replace_from_history(HIST_ENTRY *entry, int flags) {
  static void (*own)(HIST_ENTRY *, int) = NULL;
  if (!own) own = (void (*)(HIST_ENTRY *, int))readline_own("rl_replace_from_history");
  saved_line_settle();
  drop_undo_list();
  if (own) own(entry, flags);   /* rl_undo_list = entry->data: NULL, no entry holds a list */
  else rl_replace_line(entry->line, 0);
}

/* The history's text, entries that editing changed: what they said when the
 * line was begun, put back once it is accepted (history_restore). */
static struct { int index; char *line; } *history_was = NULL;
static int history_was_n = 0, history_was_cap = 0;
static int history_was_base = 0, history_was_length = 0;   /* the history when the line began */

static void history_begin(void) {
  history_was_n = 0;
  history_was_base = history_base;
  history_was_length = history_length;
}

static void history_remember(int index, const char *line) {
  for (int i = 0; i < history_was_n; i++)
    if (history_was[i].index == index) return;
  if (history_was_n == history_was_cap) {
    int cap = history_was_cap ? 2 * history_was_cap : 8;
    void *p = realloc(history_was, (size_t)cap * sizeof *history_was);
    if (!p) return;   /* out of memory: the entry keeps the edit */
    history_was = p;
    history_was_cap = cap;
  }
  char *copy = strdup(line);
  if (!copy) return;
  history_was[history_was_n].index = index;
  history_was[history_was_n++].line = copy;
}

/* Indices hold only if the history did not move under the line (C-x C-r
 * re-reading an inputrc with a smaller history-size stifles it): then the
 * edits stay, rather than an entry being written over another. */
static void history_restore(void) {
  int same = history_base == history_was_base && history_length == history_was_length;
  HIST_ENTRY **list = history_list();   /* replacing an entry keeps the array */
  for (int i = 0; i < history_was_n; i++) {
    int k = history_was[i].index;
    if (same && list && k < history_length && strcmp(list[k]->line, history_was[i].line) != 0) {
      HIST_ENTRY *old = replace_history_entry(k, history_was[i].line, NULL);
      if (old) free_history_entry(old);
    }
    free(history_was[i].line);
  }
  history_was_n = 0;
}

/* The edited line goes back into its history entry if its text changed;
 * readline's own compared undo lists, which no entry holds here. The list
 * stays with the line: every caller that then replaces the line does so
 * through rl_replace_from_history or rl_maybe_unsave_line, which drop it, and
 * one that does not (Down or M-> on the line being typed) keeps its undo. */
int rl_maybe_replace_line(void) {
  saved_line_settle();
  HIST_ENTRY *cur = current_history();
  if (cur && strcmp(cur->line, rl_line_buffer) != 0) {
    history_remember(where_history(), cur->line);
    HIST_ENTRY *old = replace_history_entry(where_history(), rl_line_buffer, NULL);
    if (old) free_history_entry(old);
  }
  return 0;
}

/* revert-line (M-r) while editing is readline's. When a line is accepted,
 * readline reverts it through its undo list to write its history entry back
 * (readline_internal_teardown): here the entry's text is remembered instead
 * (the list may describe another text: a history search replaces the line
 * without moving in the history), and history_restore puts it back. */
int rl_revert_line(int count, int key) {
  static int (*own)(int, int) = NULL;
  if (!rl_done) {
    if (!own) own = (int (*)(int, int))readline_own("rl_revert_line");
    return own ? own(count, key) : 0;
  }
  saved_line_settle();
  HIST_ENTRY *cur = current_history();
  if (cur) history_remember(where_history(), cur->line);
  drop_undo_list();
  return 0;
}

/* GNU readline 8.2's incremental search (C-r, C-s) can keep a position in
 * the line it searches past that line's end: when a search runs off the
 * history, the line last looked at may be shorter than the one the position
 * was in (isearch.c, the failure path of _rl_isearch_dispatch), and the next
 * C-r or C-s reads past the line: heap-buffer-overflow in strncmp, found by
 * review with vi keys (tests/repl/test_repl_safety.py). The search shows its
 * prompt through rl_message after every key, so camdyn's rl_message (reached
 * through libreadline's PLT) brings the position back into the line first.
 * The search context is readline's own; its layout below is 8.2's
 * (rlprivate.h), and only a readline that says it is 8.2 is touched. */
struct rl82_search_cxt {
  int type, sflags;
  char *search_string;
  int search_string_index, search_string_size;
  char **lines;
  char *allocated_line;
  int hlen, hindex, save_point, save_mark, save_line, last_found_line;
  char *prev_line_found;
  UNDO_LIST *save_undo_list;
  Keymap keymap, okeymap;
  int history_pos, direction, prevc, lastc;
  char mb[MB_LEN_MAX], pmb[MB_LEN_MAX];
  char *sline;
  int sline_len, sline_index;
  char *search_terminators;
};
extern void *_rl_iscxt;

static void isearch_keep_in_line(void) {
  struct rl82_search_cxt *c = _rl_iscxt;
  if (rl_readline_version != 0x0802 || !c || !RL_ISSTATE(RL_STATE_ISEARCH) || c->type != 1 || !c->sline) return;
  c->sline_len = (int)strlen(c->sline);
  if (c->sline_index > c->sline_len) c->sline_index = c->sline_len;
  if (c->sline_index < 0) c->sline_index = 0;
}

int rl_message(const char *format, ...) {
  static int (*own)(const char *, ...) = NULL;
  if (!own) own = (int (*)(const char *, ...))readline_own("rl_message");
  isearch_keep_in_line();
  va_list ap;
  va_start(ap, format);
  char small[512];
  int n = vsnprintf(small, sizeof small, format, ap);
  va_end(ap);
  if (n < 0 || !own) return 0;
  if ((size_t)n < sizeof small) return own("%s", small);
  char *big = malloc((size_t)n + 1);
  if (!big) return own("%s", small);   /* out of memory: the message cut */
  va_start(ap, format);
  vsnprintf(big, (size_t)n + 1, format, ap);
  va_end(ap);
  int r = own("%s", big);
  free(big);
  return r;
}

/* GNU readline 8.2 moves a vi command-mode cursor forward through
 * _rl_forward_char_internal, which steps back to the last character's start
 * when it reaches the end of the line. Over a line that ends in a cut
 * multibyte sequence (pasted "++\xf0\xb3", then ESC 0 e) that start lies
 * behind the cursor, and vi's word motions (e, E, w, also under d, c, y) go
 * back and forth between the two for ever, with SIGINT blocked: the REPL
 * hangs for good (found by `make fuzz-repl`, seed 8088). A forward move never
 * goes back here; one that cannot advance stays, which ends those loops at
 * the end of the line. libreadline calls it through its PLT. */
int _rl_forward_char_internal(int count) {
  static int (*own)(int) = NULL;
  if (!own) own = (int (*)(int))readline_own("_rl_forward_char_internal");
  int point = own ? own(count) : (rl_point + count > rl_end ? rl_end : rl_point + count);
  if (count > 0 && point < rl_point) point = rl_point;
  return point;
}

/* rl_startup_hook: after readline has read ~/.inputrc, before each line. */
static int bind_cancel(void) {
  Keymap maps[] = {emacs_standard_keymap, vi_insertion_keymap, vi_movement_keymap};
  for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) rl_bind_key_in_map(CANCEL_KEY, cancel_command, maps[i]);
  return 0;
}

/* A Ctrl-C typed before keys that are already readable: pselect() returns
 * "readable" and leaves the signal pending (blocked again), so it would be
 * taken after those keys. Taken here instead, before reading them. */
static void take_pending_sigint(void) {
  sigset_t pending, only;
  if (sigpending(&pending) != 0 || !sigismember(&pending, SIGINT)) return;
  sigemptyset(&only);
  sigaddset(&only, SIGINT);
  struct timespec zero = {0, 0};
  if (sigtimedwait(&only, NULL, &zero) == SIGINT) prompt_interrupted = 1;
}

static int repl_getc(FILE *stream) {
  (void)stream;
  int fd = input_fileno();
  for (;;) {
    if (prompt_interrupted) return interrupt_key();
    if (winch) {
      winch = 0;
      rl_resize_terminal();
    }
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    int r = pselect(fd + 1, &fds, NULL, NULL, NULL, &wait_mask);
    if (r < 0) {
      if (errno == EINTR) continue;
      return end_of_input();
    }
    take_pending_sigint();
    if (prompt_interrupted) continue;
    unsigned char c;
    ssize_t n = read(fd, &c, 1);
    if (n == 1) return c;
    if (n == 0) return end_of_input();
    if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) return end_of_input();
  }
}

static char *readline_line(const char *prompt) {
  paste_end_sent = cancel_sent = 0;
  history_begin();
  saved_line_drop();          /* a line put aside while the last line was typed: it is over */
  nsearch_starting = 0;
  char *line = readline(prompt);
  saved_line_settle();
  history_restore();
  if (bell_style[0]) {
    rl_variable_bind("bell-style", bell_style);
    bell_style[0] = '\0';
  }
  if (prompt_interrupted) {
    free(line);
    return NULL;
  }
  return line;
}
#endif

/* Reads one line; NULL at end of input. Sets *cancelled on Ctrl-C. */
static char *read_line(const char *prompt, int *cancelled) {
  *cancelled = 0;
  prompt_interrupted = 0;
  at_prompt = 1;
  cd_app_interrupt_done(replL);   /* a Ctrl-C that came after the last call is spent */
  char *line;
#ifdef CAMDYN_USE_READLINE
  sigset_t block, saved;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigprocmask(SIG_BLOCK, &block, &saved);
  wait_mask = saved;
  sigdelset(&wait_mask, SIGINT);
  line = readline_line(prompt);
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
  }
#endif
  at_prompt = 0;
  if (prompt_interrupted) {
    *cancelled = 1;
    free(line);
    line = strdup("");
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
  struct sigaction sa, old_int, old_winch;
  memset(&sa, 0, sizeof sa);
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = repl_sigint;   /* no SA_RESTART: a read waiting for input must return */
  sigaction(SIGINT, &sa, &old_int);
  sa.sa_handler = repl_sigwinch;
  sa.sa_flags = SA_RESTART;
  sigaction(SIGWINCH, &sa, &old_winch);
  history_setup();
#ifdef CAMDYN_USE_READLINE
  rl_readline_name = "camdyn";
  rl_catch_signals = 0;
  rl_catch_sigwinch = 0;
  rl_getc_function = repl_getc;
  rl_startup_hook = bind_cancel;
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
  /* SIGINT keeps the REPL's handler: a Ctrl-C while the program closes its
     state after Ctrl-D must not kill it either */
  (void)old_int;
  sigaction(SIGWINCH, &old_winch, NULL);
}
