/* cd_table.c — measured lift tables from text. */
#include "cd_table.h"

#include "cd_alloc.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_FIELDS 64
#define FIELD_LEN 64

/* One line split into fields: separators are commas, semicolons, tabs and
 * runs of spaces; a comma or semicolon with nothing before it is an empty
 * field (so "1,,2" is caught). Returns the count, or -1 for too many. */
typedef struct fields { int n; char f[MAX_FIELDS][FIELD_LEN]; int cut; } fields;

static int split(const char *p, const char *end, fields *fs) {
  fs->n = 0;
  fs->cut = 0;
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) p++;
    if (p >= end) break;
    const char *q = p;
    while (q < end && *q != ',' && *q != ';' && *q != ' ' && *q != '\t' && *q != '\r') q++;
    if (fs->n >= MAX_FIELDS) return -1;
    size_t len = (size_t)(q - p);
    if (len >= FIELD_LEN) { len = FIELD_LEN - 1; fs->cut = 1; }
    memcpy(fs->f[fs->n], p, len);
    fs->f[fs->n][len] = '\0';
    fs->n++;
    p = q;
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) p++;
    if (p < end && (*p == ',' || *p == ';')) {
      p++;
      /* a separator followed by another (or by nothing) leaves an empty field */
      const char *r = p;
      while (r < end && (*r == ' ' || *r == '\t' || *r == '\r')) r++;
      if (r >= end || *r == ',' || *r == ';') {
        if (fs->n >= MAX_FIELDS) return -1;
        fs->f[fs->n++][0] = '\0';
      }
    }
  }
  return fs->n;
}

static int number(const char *s, double *v) {
  if (!*s) return 0;
  char *e;
  errno = 0;
  *v = strtod(s, &e);
  return *e == '\0' && errno == 0 && isfinite(*v);
}

static int all_numbers(const fields *fs) {
  double v;
  for (int i = 0; i < fs->n; i++)
    if (!number(fs->f[i], &v)) return 0;
  return 1;
}

static int column_named(const fields *fs, const char *name) {
  for (int i = 0; i < fs->n; i++)
    if (strcmp(fs->f[i], name) == 0) return i + 1;
  return 0;
}

void cd_table_free(cd_table *t) {
  if (!t) return;
  cd_free(t->angle);
  cd_free(t->lift);
  t->angle = t->lift = NULL;
  t->n = 0;
}

/* Grows the arrays by half again when full. */
static int push(cd_table *t, int *cap, int **lines, double a, double y, int line) {
  if (t->n == *cap) {
    int nc = *cap ? *cap + *cap / 2 : 256;
    double *na = cd_realloc(t->angle, sizeof(double) * nc);
    if (na) t->angle = na;
    double *ny = na ? cd_realloc(t->lift, sizeof(double) * nc) : NULL;
    if (ny) t->lift = ny;
    int *nl = ny ? cd_realloc(*lines, sizeof(int) * nc) : NULL;
    if (nl) *lines = nl;
    if (!nl) return CD_ENOMEM;
    *cap = nc;
  }
  t->angle[t->n] = a;
  t->lift[t->n] = y;
  (*lines)[t->n] = line;
  t->n++;
  return CD_OK;
}

static int fail_free(cd_table *t, int *lines, cd_error *err, int st) {
  cd_free(lines);
  cd_table_free(t);
  (void)err;
  return st;
}

/* The table must close: a repeated first point one period on agrees with the
 * first; otherwise the step across the end is no longer than three of the
 * table's own steps and its lift jumps no more than twice its largest step. */
static int check_closure(cd_table *t, const int *lines, double period, cd_error *err) {
  int n = t->n;
  double span = t->angle[n - 1] - t->angle[0], tolp = 1e-9 * period;
  double lo = HUGE_VAL, hi = -HUGE_VAL, dmax = 0.0, smax = 0.0;
  for (int i = 0; i < n; i++) {
    lo = fmin(lo, t->lift[i]);
    hi = fmax(hi, t->lift[i]);
    if (i > 0) {
      dmax = fmax(dmax, fabs(t->lift[i] - t->lift[i - 1]));
      smax = fmax(smax, t->angle[i] - t->angle[i - 1]);
    }
  }
  if (span > period + tolp)
    return cd_fail(err, CD_EINVAL,
                   "line %d: angle %g is more than one revolution (%g) past the first, %g on line %d: a table gives "
                   "one revolution", lines[n - 1], t->angle[n - 1], period, t->angle[0], lines[0]);
  if (fabs(span - period) <= tolp) {
    double jump = fabs(t->lift[n - 1] - t->lift[0]);
    if (jump > 0.01 * (hi - lo) + 1e-300)
      return cd_fail(err, CD_EINVAL,
                     "the table does not close: line %d gives lift %g at angle %g, one revolution after line %d's "
                     "%g at %g (they differ by %.3g%% of the lift)", lines[n - 1], t->lift[n - 1], t->angle[n - 1],
                     lines[0], t->lift[0], t->angle[0], 100.0 * jump / (hi - lo));
    t->n--;   /* the spline closes by itself */
    t->closed_by_point = 1;
    return CD_OK;
  }
  double gap = period - span;
  if (gap > 3.0 * smax)
    return cd_fail(err, CD_EINVAL,
                   "the table does not cover a revolution: its angles run from %g (line %d) to %g (line %d), a gap of "
                   "%g to close where its steps are at most %g; give the whole revolution", t->angle[0], lines[0],
                   t->angle[n - 1], lines[n - 1], gap, smax);
  double jump = fabs(t->lift[0] - t->lift[n - 1]);
  if (jump > 2.0 * dmax + 1e-12 * (hi - lo))
    return cd_fail(err, CD_EINVAL,
                   "the table does not close: from its last lift %g (line %d) back to its first %g (line %d) it jumps "
                   "%g, more than twice its largest step between neighbours (%g)", t->lift[n - 1], lines[n - 1],
                   t->lift[0], lines[0], jump, dmax);
  return CD_OK;
}

int cd_table_parse(const char *text, size_t len, const cd_table_spec *spec, cd_table *t, cd_error *err) {
  memset(t, 0, sizeof *t);
  fields *fs = cd_malloc(sizeof *fs);
  if (!fs) return cd_fail(err, CD_ENOMEM, "out of memory");
  int cap = 0, *lines = NULL, line = 0, ca = spec->col_angle, cl = spec->col_lift, seen_data = 0;
  const char *p = text, *end = text + len;
  int st = CD_OK;
  while (p < end && st == CD_OK) {
    const char *e = memchr(p, '\n', (size_t)(end - p));
    if (!e) e = end;
    line++;
    const char *h = memchr(p, '#', (size_t)(e - p));
    const char *stop = h ? h : e;
    if (memchr(p, '\0', (size_t)(stop - p))) {
      st = cd_fail(err, CD_EINVAL, "line %d: a NUL byte: this is not a text file", line);
      break;
    }
    int nf = split(p, stop, fs);
    p = e < end ? e + 1 : end;
    if (nf == 0) continue;
    if (nf < 0) {
      st = cd_fail(err, CD_EINVAL, "line %d: more than %d columns", line, MAX_FIELDS);
      break;
    }
    if (!seen_data && !t->has_header && !all_numbers(fs)) {   /* the header */
      t->has_header = 1;
      if (!ca) ca = spec->name_angle ? column_named(fs, spec->name_angle) : 1;
      if (!cl) cl = spec->name_lift ? column_named(fs, spec->name_lift) : 2;
      if (!ca || !cl) {
        const char *missing = !ca ? spec->name_angle : spec->name_lift;
        char names[256] = "";
        for (int i = 0; i < fs->n && strlen(names) + FIELD_LEN + 3 < sizeof names; i++) {
          if (i) strcat(names, ", ");
          strcat(names, fs->f[i]);
        }
        st = cd_fail(err, CD_EINVAL, "line %d: the header has no column '%s' (it has: %s)", line, missing, names);
      }
      continue;
    }
    if (!ca || !cl) {
      if (spec->name_angle || spec->name_lift) {
        st = cd_fail(err, CD_EINVAL, "line %d: columns are named but the file has no header line (the first line "
                                     "that is not a comment gives numbers)", line);
        break;
      }
      if (!ca) ca = 1;
      if (!cl) cl = 2;
    }
    seen_data = 1;
    int need = ca > cl ? ca : cl;
    if (nf < need) {
      st = cd_fail(err, CD_EINVAL, "line %d: %d column%s, but column %d is wanted (%s)", line, nf, nf == 1 ? "" : "s",
                   need, need == ca ? "the angle" : "the lift");
      break;
    }
    double a, y;
    const char *which = NULL;
    int col = 0;
    if (!number(fs->f[ca - 1], &a)) { which = "angle"; col = ca; }
    else if (!number(fs->f[cl - 1], &y)) { which = "lift"; col = cl; }
    if (which) {
      const char *f = fs->f[col - 1];
      st = *f ? cd_fail(err, CD_EINVAL, "line %d: the %s '%s%s' (column %d) is not a number", line, which, f,
                        fs->cut ? "..." : "", col)
              : cd_fail(err, CD_EINVAL, "line %d: the %s (column %d) is empty", line, which, col);
      break;
    }
    if (t->n > 0 && !(a > t->angle[t->n - 1])) {
      st = cd_fail(err, CD_EINVAL, "line %d: angle %g does not come after %g (line %d): angles must increase", line, a,
                   t->angle[t->n - 1], lines[t->n - 1]);
      break;
    }
    if (push(t, &cap, &lines, a, y, line)) st = cd_fail(err, CD_ENOMEM, "out of memory at line %d", line);
  }
  cd_free(fs);
  if (st) return fail_free(t, lines, err, st);
  if (t->n < 4)
    return fail_free(t, lines, err,
                     cd_fail(err, CD_EINVAL, "needs at least 4 points of angle and lift (found %d in %d lines)", t->n,
                             line));
  st = check_closure(t, lines, spec->period, err);
  if (!st && t->n < 4) st = cd_fail(err, CD_EINVAL, "needs at least 4 points besides the closing one");
  cd_free(lines);
  if (st) cd_table_free(t);
  return st;
}
