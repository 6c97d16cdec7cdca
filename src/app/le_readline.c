/*
 * le_readline.c — the line editor on GNU readline (the default) or on
 * libedit's readline compatibility (CAMDYN_LINE_EDITOR=libedit, built with
 * CAMDYN_LIBEDIT): editing, the editor's history, completion, and a Ctrl-C
 * that cancels the line being typed.
 *
 * Only the libraries' public interfaces are used, and camdyn defines none of
 * their functions or variables: where readline has a bug, camdyn's own input
 * function (rl_getc_function) keeps it off the path, or docs/manual.md
 * ("Known line-editor bugs") names it with its reproducer.
 *
 * Keys come through camdyn's input function, which waits in pselect() with
 * SIGINT let in only there, so that a Ctrl-C can never slip between the look
 * at the flag and a blocking wait. On a Ctrl-C it hands the library keys that
 * end the line through the library's own commands: readline's state is never
 * changed from outside a command (replacing the line from a callback once
 * left an undo list pointing into the old line: issue 14.7).
 */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <locale.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/select.h>
#include <time.h>
#include <unistd.h>
#include <wchar.h>

#ifdef CAMDYN_LIBEDIT
#include <editline/readline.h>
#else
#include <readline/history.h>
#include <readline/readline.h>
#endif

#include "app.h"
#include "lineedit.h"

enum { KEY_END = -1, KEY_INTERRUPT = -2, NO_BYTE = -3 };

/* ------------------------------------------------------------ the terminal */

/* The terminal opened a second time, non-blocking: a Ctrl-C flushes the
 * input queue between pselect() saying "readable" and read(), and a blocking
 * read would then wait with SIGINT blocked. Its own file description keeps
 * O_NONBLOCK away from the shell's. */
static int input_fd = -1;
static sigset_t wait_mask;                 /* the mask to wait with: SIGINT let in */
static volatile sig_atomic_t winch = 0;    /* the terminal was resized */
static struct sigaction old_winch;

static void on_sigwinch(int sig) {
  (void)sig;
  winch = 1;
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
  if (sigtimedwait(&only, NULL, &zero) == SIGINT) cd_prompt_interrupt();
}

/* One byte from the terminal; KEY_END when it is gone, KEY_INTERRUPT on Ctrl-C. */
static int read_byte(void) {
  int fd = input_fd >= 0 ? input_fd : fileno(rl_instream ? rl_instream : stdin);
  for (;;) {
    if (cd_prompt_interrupted()) return KEY_INTERRUPT;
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
      return KEY_END;
    }
    take_pending_sigint();
    if (cd_prompt_interrupted()) continue;
    unsigned char c;
    ssize_t n = read(fd, &c, 1);
    if (n == 1) return c;
    if (n == 0) return KEY_END;
    if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) return KEY_END;
  }
}

/* ------------------------------------------------------------ whole characters */

/* In a multibyte locale the editor gets whole characters only: each byte of
 * a sequence that is not one (cut, or invalid) becomes '?'. GNU readline 8.2
 * and 8.3 loop for ever in vi's word motions over a line that ends in a cut
 * sequence (vi mode, paste "++\xf0\xb3", ESC 0 e: 100 % CPU with SIGINT
 * blocked), and libedit wants wide characters from this function. The byte
 * that showed a sequence cut is read again as the start of the next. */
static unsigned char out[MB_LEN_MAX];   /* the bytes of the character being handed out */
static int out_n = 0, out_i = 0;
static int ahead = NO_BYTE;             /* a byte read too far, or none */
static wchar_t out_wc = 0;              /* the character they make */

static int next_byte(void) {
  if (ahead >= 0) {
    int c = ahead;
    ahead = NO_BYTE;
    return c;
  }
  return read_byte();
}

/* Reads one character into out[] (and out_wc); KEY_END or KEY_INTERRUPT. */
static int read_char(void) {
  int c = next_byte();
  if (c < 0) return c;
  out[0] = (unsigned char)c;
  out_n = 1;
  out_i = 0;
  out_wc = (wchar_t)c;
  if (c < 0x80 || MB_CUR_MAX == 1) return 0;
  for (;;) {
    mbstate_t st;
    memset(&st, 0, sizeof st);
    wchar_t wc;
    size_t r = mbrtowc(&wc, (const char *)out, (size_t)out_n, &st);
    if (r == (size_t)-2 && out_n < (int)sizeof out) {
      int d = next_byte();
      if (d < 0) return d;   /* cut by a Ctrl-C or the end: the line is over */
      out[out_n++] = (unsigned char)d;
      continue;
    }
    if (r != (size_t)-1 && r != (size_t)-2) {
      out_wc = wc;
      return 0;
    }
    if (out_n > 1) ahead = out[--out_n];   /* it broke the sequence: it may begin the next */
    memset(out, '?', (size_t)out_n);
    out_wc = L'?';
    return 0;
  }
}

/* The editor's copy of a history entry: each byte of a sequence that is not
 * a character (an entry of an old history file) as '?', as read_char does. */
static char *whole_chars(const char *s) {
  char *out = strdup(s);
  if (!out || MB_CUR_MAX == 1) return out;
  size_t n = strlen(out);
  mbstate_t st;
  memset(&st, 0, sizeof st);
  for (size_t i = 0; i < n;) {
    size_t r = mbrtowc(NULL, out + i, n - i, &st);
    if (r == (size_t)-1 || r == (size_t)-2) {
      out[i++] = '?';
      memset(&st, 0, sizeof st);
    } else {
      i += r ? r : 1;
    }
  }
  return out;
}

/* ------------------------------------------------------------ Ctrl-C */

#ifdef CAMDYN_LIBEDIT
/* libedit's el_gets returns at once when its input function reports the
 * end of input, whatever it was reading (a search, an argument): the line
 * is over and the next one starts clean. */
static wint_t keys_out[2];   /* the last two characters handed out: the Tab and the one before (line_before) */

static int getc_fn(FILE *stream) {
  (void)stream;
  keys_out[0] = keys_out[1];
  keys_out[1] = 0;
  if (read_char() < 0) return EOF;
  keys_out[1] = (wint_t)out_wc;
  return (int)out_wc;
}

static void line_begin(void) {
  out_n = out_i = 0;
  ahead = NO_BYTE;
}
static void line_end(void) {
  if (cd_prompt_interrupted()) {   /* libedit leaves the cursor on the cancelled line */
    fputs("\n", rl_outstream ? rl_outstream : stdout);
    fflush(rl_outstream ? rl_outstream : stdout);
  }
}

#else
/* GNU readline ends a line only through its commands, so a Ctrl-C becomes
 * keys: inside a read that wants more (readline's bracketed paste above
 * all) the rest of the paste's end marker, counted here in the bytes handed
 * out (readline 8.2 leaves a paste that ends in EOF without its NUL and
 * rl_insert_text reads past it); then C-g twice (aborts a search, a key
 * sequence, a numeric argument, a pager) and CANCEL_KEY in camdyn's own
 * keymap, set for that one key, where it accepts the line as it stands
 * (cd_le_read drops it). The user's keymaps, and the user's C-^, are never
 * touched. In the end EOF, which makes readline return. */
#define CANCEL_KEY 0x1e
static const char paste_end[] = "\033[201~";
static int paste_matched = 0;    /* bytes of paste_end at the end of what was handed out */
static int cancel_sent = 0, markers_sent = 0;   /* since the Ctrl-C */
static Keymap cancel_map = NULL, cancel_saved = NULL;
static char bell_style[16] = "";  /* the user's, while the C-g's ring no bell */

static int cancel_command(int count, int key) {
  (void)count;
  if (!cd_prompt_interrupted()) return rl_ding();
  rl_point = rl_end;
  return rl_newline(1, key);
}

/* Follows the end marker through the bytes handed out. */
static int hand_out(int c) {
  if (c == (unsigned char)paste_end[paste_matched]) {
    if (++paste_matched == (int)sizeof paste_end - 1) {
      paste_matched = 0;
      markers_sent++;
    }
  } else {
    paste_matched = c == (unsigned char)paste_end[0];
  }
  return c;
}

/* Keys to end a read that wants more: the end marker's rest, at most three. */
static int more_input_key(void) {
  if (RL_ISSTATE(RL_STATE_MOREINPUT) && (paste_matched > 0 || markers_sent < 3))
    return hand_out((unsigned char)paste_end[paste_matched]);
  return EOF;
}

static int interrupt_key(void) {
  static const int keys[] = {7, 7, CANCEL_KEY};
  if (!bell_style[0]) {
    const char *v = rl_variable_value("bell-style");
    snprintf(bell_style, sizeof bell_style, "%s", v ? v : "audible");
    rl_variable_bind("bell-style", "none");
  }
  int k = more_input_key();
  if (k != EOF) return k;
  if (cancel_sent >= 9) return EOF;
  k = keys[cancel_sent++ % 3];
  if (k == CANCEL_KEY) {   /* readline dispatches it in the keymap current when this returns */
    cancel_saved = rl_get_keymap();
    rl_set_keymap(cancel_map);
  }
  return hand_out(k);
}

static void restore_keymap(void) {
  if (cancel_saved && rl_get_keymap() == cancel_map) rl_set_keymap(cancel_saved);
  cancel_saved = NULL;
}

static int getc_fn(FILE *stream) {
  (void)stream;
  restore_keymap();   /* the cancel key was read by something that did not end the line */
  if (out_i < out_n) return hand_out(out[out_i++]);
  int c = read_char();
  if (c == KEY_INTERRUPT) return interrupt_key();
  if (c == KEY_END) return more_input_key();   /* the terminal is gone: a paste's end, then EOF */
  return hand_out(out[out_i++]);
}

static void line_begin(void) {
  out_n = out_i = 0;
  ahead = NO_BYTE;
  paste_matched = cancel_sent = markers_sent = 0;
}

static void line_end(void) {
  restore_keymap();
  if (bell_style[0]) {
    rl_variable_bind("bell-style", bell_style);
    bell_style[0] = '\0';
  }
}
#endif

/* ------------------------------------------------------------ completion */

static cd_le_completer completer = NULL;
static char **candidates = NULL;
static int next_candidate = 0;

static void free_candidates(void) {
  for (int i = 0; candidates && candidates[i]; i++) free(candidates[i]);
  free(candidates);
  candidates = NULL;
}

static char *generator(const char *text, int state) {
  (void)text;
  if (state == 0) next_candidate = 0;
  if (!candidates || !candidates[next_candidate]) return NULL;
  return strdup(candidates[next_candidate++]);
}

/* The line up to the word being completed, malloc'ed. libedit 3.1's
 * rl_line_buffer can point into a buffer libedit has reallocated (ASan:
 * heap-use-after-free, make fuzz-repl EDITOR=libedit), and its
 * rl_copy_text(from, to) gives one byte less than asked (strlcpy with the
 * length; nothing at all, unterminated, for an empty copy): the whole line
 * is asked for and cut at the word, right with or without that bug except
 * for an empty word at the end of the line (a Tab right after a quote),
 * whose last byte it misses: a word-break character, so the key typed just
 * before the Tab if that is one. */
#define WORD_BREAKS " \t\n\"\\'><=;+-*/%^~#{}()[],&|"
static char *line_before(int start) {
  if (start < 0) start = 0;
#ifdef CAMDYN_LIBEDIT
  if (rl_end <= 0) return strdup("");
  char *line = rl_copy_text(0, rl_end);
  size_t n = line ? strlen(line) : 0;
  if (line && (size_t)start < n) line[start] = '\0';
  wint_t k = keys_out[0];
  if (line && start == rl_end && n + 1 == (size_t)rl_end && k > 0 && k < 128 && strchr(WORD_BREAKS, (int)k)) {
    char *p = realloc(line, n + 2);
    if (p) {
      p[n] = (char)k;
      p[n + 1] = '\0';
      line = p;
    }
  }
  return line;
#else
  return rl_copy_text(0, start);
#endif
}

/* Never falls back to file names; appends nothing after a match. */
static char **attempt_completion(const char *text, int start, int end) {
  (void)end;
  rl_attempted_completion_over = 1;
  rl_completion_append_character = '\0';
  free_candidates();
  char *before = line_before(start);
  if (before) candidates = completer(before, text);
  free(before);
  char **m = candidates ? rl_completion_matches(text, generator) : NULL;
  free_candidates();
  return m;
}

/* ------------------------------------------------------------ the interface */


void cd_le_open(cd_le_completer complete) {
  setlocale(LC_CTYPE, "");   /* as readline sets it at its first line; libedit reads characters by it */
  rl_readline_name = "camdyn";
  rl_catch_signals = 0;      /* interrupt.c has SIGINT */
  rl_catch_sigwinch = 0;     /* on_sigwinch below */
  rl_getc_function = getc_fn;
  completer = complete;
  if (complete) rl_attempted_completion_function = attempt_completion;
  rl_basic_word_break_characters = WORD_BREAKS;
  rl_completer_word_break_characters = (char *)WORD_BREAKS;
#ifndef CAMDYN_LIBEDIT
  /* Edits typed over recalled lines are taken back when a line is entered:
   * the history keeps what was run (readline's own setting; an inputrc that
   * sets it again wins). */
  rl_variable_bind("revert-all-at-newline", "on");
  /* readline 8.2 binds Page Up/Down (the terminal's kP/kN) to
   * history-search-backward/forward, which free one line's undo list twice
   * (a double free at the next Enter: docs/manual.md, "Known line-editor
   * bugs"; fixed in 8.3, its CHANGES 1h). Before readline's first line (it
   * binds them only if unbound, before it reads the inputrc) camdyn binds
   * xterm's Page Up/Down to the first and last history entry, as Debian's
   * /etc/inputrc suggests: an inputrc that binds them still wins. */
  if (rl_readline_version < 0x0803) {
    Keymap maps[] = {emacs_standard_keymap, vi_insertion_keymap, vi_movement_keymap};
    for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) {
      rl_bind_keyseq_in_map("\033[5~", rl_beginning_of_history, maps[i]);
      rl_bind_keyseq_in_map("\033[6~", rl_end_of_history, maps[i]);
    }
  }
  cancel_map = rl_make_bare_keymap();
  if (cancel_map) rl_bind_key_in_map(CANCEL_KEY, cancel_command, cancel_map);
#endif
  const char *tty = isatty(0) ? ttyname(0) : NULL;
  if (tty) input_fd = open(tty, O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sigemptyset(&sa.sa_mask);
  sa.sa_handler = on_sigwinch;
  sa.sa_flags = SA_RESTART;
  sigaction(SIGWINCH, &sa, &old_winch);
  stifle_history(CD_HISTORY_KEEP);
}

void cd_le_close(void) {
  if (input_fd >= 0) close(input_fd);
  input_fd = -1;
  sigaction(SIGWINCH, &old_winch, NULL);
}

void cd_le_history_add(const char *entry) {
  char *e = whole_chars(entry);
  if (e) add_history(e);
  free(e);
}

const char *cd_le_name(void) {
#ifdef CAMDYN_LIBEDIT
  return "libedit (readline compatibility)";
#else
  static char name[48];
  snprintf(name, sizeof name, "GNU readline %s", rl_library_version ? rl_library_version : "?");
  return name;
#endif
}

char *cd_le_read(const char *prompt, int *cancelled) {
  *cancelled = 0;
  sigset_t block, saved;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigprocmask(SIG_BLOCK, &block, &saved);
  wait_mask = saved;
  sigdelset(&wait_mask, SIGINT);
  line_begin();
  char *line = readline(prompt);
  line_end();
  sigprocmask(SIG_SETMASK, &saved, NULL);
  if (cd_prompt_interrupted()) {
    free(line);
    *cancelled = 1;
    return NULL;
  }
  return line;
}
