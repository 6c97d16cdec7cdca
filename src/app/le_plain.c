/*
 * le_plain.c — the line editor without a line-editing library
 * (CAMDYN_LINE_EDITOR=none): the prompt, then a line from stdin as the
 * terminal's own line discipline edits it, as lua.c's fgets fallback. A line
 * of any length is one line (the buffer grows, as psql's fallback does); no
 * history browsing and no completion, but the history file is still kept.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "app.h"
#include "lineedit.h"

void cd_le_open(cd_le_completer complete) { (void)complete; }

void cd_le_close(void) {}

void cd_le_history_add(const char *entry) { (void)entry; }

const char *cd_le_name(void) { return "plain line input"; }

/* A SIGINT (no SA_RESTART) makes the read fail with EINTR: the line is
 * cancelled, and the terminal has dropped what was typed. */
char *cd_le_read(const char *prompt, int *cancelled) {
  *cancelled = 0;
  fputs(prompt, stdout);
  fflush(stdout);
  char *line = NULL;
  size_t cap = 0;
  ssize_t n;
  do {
    errno = 0;
    n = cd_prompt_interrupted() ? -1 : getline(&line, &cap, stdin);
    if (n < 0 && errno == EINTR) clearerr(stdin);
  } while (n < 0 && errno == EINTR && !cd_prompt_interrupted());
  if (n < 0 || cd_prompt_interrupted()) {
    free(line);
    if (!cd_prompt_interrupted()) return NULL;   /* the end of input */
    fputs("\n", stdout);
    fflush(stdout);
    *cancelled = 1;
    return NULL;
  }
  if (n > 0 && line[n - 1] == '\n') line[n - 1] = '\0';
  return line;
}
