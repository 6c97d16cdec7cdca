/*
 * history.c — the REPL's history file: $XDG_STATE_HOME/camdyn/history
 * (default ~/.local/state/camdyn/history), the last HISTORY_KEEP entries,
 * each written as soon as it is entered (one append), so a crash or a kill
 * loses nothing; rewritten atomically when it has grown well past that.
 *
 * camdyn keeps its own list of what was run and writes the file from it,
 * never from the line editor's memory: the editor may hold edits typed over
 * recalled lines (readline does, in its entries), and whatever it does the
 * file says what was run. The editor gets each entry to browse and search.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "app.h"
#include "cdlua.h"
#include "lineedit.h"

/* The file holds one entry a line: "\\" "\n" and "\r" escaped, and a
 * leading "#" too, so a line of the file that starts with "#" is never an
 * entry (the first one names the format). readline's own format marks
 * multi-line entries with "#<digits>" timestamp lines, which an entry's own
 * line "#123" was taken for (issue 14.9); a file in that format (camdyn
 * before 0.1) is read once and rewritten in this one. */
#define HISTORY_HEADER "#camdyn history 2"
#define HISTORY_KEEP CD_HISTORY_KEEP   /* entries kept (app.h) */
#define HISTORY_ENTRY_MAX 65536      /* longer entries (a pasted megabyte) are not kept */

static char history_path[4096] = "";
static char **entries = NULL;        /* oldest first */
static int n_entries = 0, cap_entries = 0;
static int file_entries = 0;         /* entries in the file; -1: rewrite it */

/* ------------------------------------------------------------ the list */

/* Takes the string (malloc'ed); the oldest goes past HISTORY_KEEP. */
static void keep(char *entry) {
  if (n_entries == HISTORY_KEEP) {
    free(entries[0]);
    memmove(entries, entries + 1, (size_t)(n_entries - 1) * sizeof *entries);
    n_entries--;
  }
  if (n_entries == cap_entries) {
    int cap = cap_entries ? 2 * cap_entries : 64;
    if (cap > HISTORY_KEEP) cap = HISTORY_KEEP;
    char **p = realloc(entries, (size_t)cap * sizeof *p);
    if (!p) {   /* out of memory: the entry is not kept */
      free(entry);
      return;
    }
    entries = p;
    cap_entries = cap;
  }
  entries[n_entries++] = entry;
  cd_le_history_add(entry);
}

/* ------------------------------------------------------------ the format */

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

static int write_file(FILE *fp, void *ud) {
  (void)ud;
  if (fputs(HISTORY_HEADER "\n", fp) == EOF) return -1;
  for (int i = 0; i < n_entries; i++) {
    size_t len;
    char *e = escape(entries[i], &len);
    if (!e || fwrite(e, 1, len, fp) != len) {
      free(e);
      return -1;
    }
    free(e);
  }
  file_entries = n_entries;
  return 0;
}

static int is_timestamp(const char *line) {
  if (line[0] != '#' || !line[1]) return 0;
  for (const char *p = line + 1; *p; p++)
    if (*p < '0' || *p > '9') return 0;
  return 1;
}

/* readline's format with timestamps: an entry is the lines after a
 * "#<digits>" line (several for a multi-line entry); without them, a line. */
static void load_readline_format(FILE *f, char *first) {
  char *line = first, *entry = NULL;
  size_t cap = 0;
  int stamped = 0;
  for (;;) {
    size_t n = strlen(line);
    if (n > 0 && line[n - 1] == '\n') line[--n] = '\0';
    if (is_timestamp(line)) {
      if (entry) keep(entry);
      entry = NULL;
      stamped = 1;
    } else if (entry && stamped) {
      size_t m = strlen(entry);
      char *p = realloc(entry, m + n + 2);
      if (p) {
        p[m] = '\n';
        memcpy(p + m + 1, line, n + 1);
        entry = p;
      }
    } else {
      if (entry) keep(entry);
      entry = strdup(line);
    }
    if (line != first) free(line);
    line = NULL;
    if (getline(&line, &cap, f) < 0) break;
  }
  free(line);
  if (entry) keep(entry);
  file_entries = -1;
}

static void load(void) {
  FILE *f = fopen(history_path, "r");
  if (!f) return;
  char *line = NULL;
  size_t cap = 0;
  ssize_t n = getline(&line, &cap, f);
  if (n >= 0 && strncmp(line, HISTORY_HEADER, strlen(HISTORY_HEADER)) != 0) {
    load_readline_format(f, line);
    free(line);
    fclose(f);
    return;
  }
  while ((n = getline(&line, &cap, f)) >= 0) {
    if (n > 0 && line[n - 1] == '\n') line[--n] = '\0';
    if (line[0] == '#' || line[0] == '\0') continue;
    unescape(line);
    char *e = strdup(line);
    if (e) keep(e);
    file_entries++;
  }
  free(line);
  fclose(f);
}

/* ------------------------------------------------------------ the interface */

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

void cd_history_open(void) {
  const char *state = getenv("XDG_STATE_HOME");
  const char *home = getenv("HOME");
  if (state && state[0] == '/')
    snprintf(history_path, sizeof history_path, "%s/camdyn/history", state);
  else if (home && home[0])
    snprintf(history_path, sizeof history_path, "%s/.local/state/camdyn/history", home);
  else
    return;
  if (mkdirs(history_path) != 0) history_path[0] = '\0';
  if (history_path[0]) load();
}

void cd_history_add(const char *entry) {
  if (n_entries > 0 && strcmp(entries[n_entries - 1], entry) == 0) return;   /* a repeat adds nothing */
  if (strlen(entry) > HISTORY_ENTRY_MAX) return;
  char *copy = strdup(entry);
  if (!copy) return;
  keep(copy);
  if (!history_path[0]) return;
  if (file_entries < 0 || file_entries >= HISTORY_KEEP + HISTORY_KEEP / 4) {
    cdL_write_atomic(history_path, write_file, NULL, NULL, 0);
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
    if (write(fd, e, len) == (ssize_t)len) file_entries++;
  }
  if (fd >= 0) close(fd);
  free(e);
}
