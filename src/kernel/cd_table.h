/*
 * cd_table.h — a measured cam's lift table read from text: CSV, semicolon-,
 * tab- or space-separated columns, an optional header line, comments from '#'
 * to the end of a line, blank lines. Every error names the line and says why.
 *
 * The kernel reads no files: the caller hands it the file's text.
 */
#ifndef CD_TABLE_H
#define CD_TABLE_H

#include <stddef.h>

#include "cd_base.h"

typedef struct cd_table_spec {
  int col_angle, col_lift;            /* 1-based columns; 0: use the names below */
  const char *name_angle, *name_lift; /* header names (with col_* = 0), or NULL */
  double period;                      /* one revolution in the file's angle unit (360 for deg) */
} cd_table_spec;

typedef struct cd_table {
  int n;              /* points kept (a closing point at first + period dropped) */
  double *angle;      /* in the file's unit, increasing, within one period of the first */
  double *lift;       /* in the file's unit */
  int has_header;
  int closed_by_point;   /* the file repeated its first angle one period on */
} cd_table;

/* Parses the text into t (free with cd_table_free). Refuses: a line whose
 * selected field is not a number, missing columns, angles that do not
 * increase, a table that spans more than a period or does not cover one (a
 * gap at its end larger than three of its steps), fewer than 4 points, a
 * closing point whose lift differs from the first's (by more than 1% of the
 * lift's range), or a table whose last lift jumps to its first by more than
 * twice its largest step between neighbours. */
int cd_table_parse(const char *text, size_t len, const cd_table_spec *spec, cd_table *t, cd_error *err);
void cd_table_free(cd_table *t);

#endif
