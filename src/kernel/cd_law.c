/* cd_law.c — closed forms of the classic cam motion laws. */
#include "cd_law.h"

#include <gsl/gsl_linalg.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *const law_names[] = {
  "harmonic", "cycloidal", "modtrap", "modsine", "poly345", "poly4567", "poly456789", NULL
};

const char *const *cd_law_names(void) { return law_names; }

/* ---------------------------------------------------------------- polynomials */

static double factorial_ratio(int j, int k) { /* j! / (j - k)! */
  double r = 1.0;
  for (int i = 0; i < k; i++) r *= (double)(j - i);
  return r;
}

int cd_law_poly(cd_law *law, const double *at0, int n0, const double *at1, int n1,
                cd_error *err) {
  cd_init();
  if (n0 < 1 || n0 > 5 || n1 < 1 || n1 > 5)
    return cd_fail(err, CD_EINVAL,
                   "each end takes 1 to 5 conditions (s, s', s'', s''', s'''') (got %d and %d)", n0, n1);
  for (int k = 0; k < n0; k++)
    if (!isfinite(at0[k])) return cd_fail(err, CD_EINVAL, "condition %d at u = 0 is not finite", k + 1);
  for (int k = 0; k < n1; k++)
    if (!isfinite(at1[k])) return cd_fail(err, CD_EINVAL, "condition %d at u = 1 is not finite", k + 1);
  if (at0[0] != 0.0 || at1[0] != 1.0)
    return cd_fail(err, CD_EINVAL,
                   "a normalized law needs s(0) = 0 and s(1) = 1 (got %g and %g)", at0[0], at1[0]);
  int n = n0 + n1;
  memset(law, 0, sizeof *law);
  law->kind = CD_LAW_POLY;
  law->ncoef = n;
  snprintf(law->name, sizeof law->name, "poly(%d,%d)", n0, n1);
  /* Conditions at u = 0 fix the low coefficients directly: a_k = s^(k)(0) / k!. */
  double fact = 1.0;
  for (int k = 0; k < n0; k++) {
    if (k > 0) fact *= k;
    law->coef[k] = at0[k] / fact;
  }
  /* The rest solve sum_j a_j j!/(j-k)! = s^(k)(1) - known part, k < n1. */
  int m = n1;
  double A[25], b[5], x[5];
  for (int k = 0; k < m; k++) {
    double rhs = at1[k];
    for (int j = k; j < n0; j++) rhs -= law->coef[j] * factorial_ratio(j, k);
    b[k] = rhs;
    for (int c = 0; c < m; c++) {
      int j = n0 + c;
      A[k * m + c] = j >= k ? factorial_ratio(j, k) : 0.0;
    }
  }
  gsl_matrix_view Av = gsl_matrix_view_array(A, m, m);
  gsl_vector_view bv = gsl_vector_view_array(b, m);
  gsl_vector_view xv = gsl_vector_view_array(x, m);
  gsl_permutation *perm = gsl_permutation_alloc(m);
  if (!perm) return cd_fail(err, CD_ENOMEM, "out of memory");
  int sgn;
  gsl_linalg_LU_decomp(&Av.matrix, perm, &sgn);
  gsl_linalg_LU_solve(&Av.matrix, perm, &bv.vector, &xv.vector);
  gsl_permutation_free(perm);
  for (int c = 0; c < m; c++) law->coef[n0 + c] = x[c];
  /* finite conditions can still overflow the polynomial (1e308 at one end) */
  double s4[4];
  int bad = 0;
  for (int k = 0; k < n; k++) bad |= !isfinite(law->coef[k]);
  for (int i = 0; i <= 16 && !bad; i++) {
    cd_law_eval(law, i / 16.0, s4);
    for (int k = 0; k < 4; k++) bad |= !isfinite(s4[k]);
  }
  if (bad)
    return cd_fail(err, CD_EINVAL, "these conditions give a polynomial that is not finite on [0, 1] (a condition "
                                   "too large: normalized conditions are of order 1 to 100)");
  return CD_OK;
}

static void poly_eval(const cd_law *law, double u, double s[4]) {
  s[0] = s[1] = s[2] = s[3] = 0.0;
  for (int k = law->ncoef - 1; k >= 0; k--) {
    s[3] = s[3] * u + s[2];
    s[2] = s[2] * u + s[1];
    s[1] = s[1] * u + s[0];
    s[0] = s[0] * u + law->coef[k];
  }
  /* Horner's scheme above yields derivatives divided by k!: undo that. */
  s[2] *= 2.0;
  s[3] *= 6.0;
}

/* ------------------------------------------------- piecewise-acceleration laws */

static void piece_eval(const cd_law_piece *pc, double u, double s[4]) {
  double tau = u - pc->u0;
  double th = pc->w * (u - pc->p), th0 = pc->w * (pc->u0 - pc->p);
  double k = pc->c1 / pc->w;
  s[3] = pc->c1 * pc->w * cos(th);
  s[2] = pc->c0 + pc->c1 * sin(th);
  s[1] = pc->v0 + pc->c0 * tau - k * (cos(th) - cos(th0));
  s[0] = pc->s0 + pc->v0 * tau + 0.5 * pc->c0 * tau * tau -
         k * ((sin(th) - sin(th0)) / pc->w - tau * cos(th0));
}

/* Integrates the pieces from s = s' = 0 and scales the whole law so s(1) = 1:
 * the peak acceleration then comes out as the textbook Ca. */
static void piecewise_finish(cd_law *law) {
  double s = 0.0, v = 0.0, e[4];
  for (int i = 0; i < law->npiece; i++) {
    cd_law_piece *pc = &law->piece[i];
    pc->s0 = s;
    pc->v0 = v;
    piece_eval(pc, pc->u1, e);
    s = e[0];
    v = e[1];
  }
  for (int i = 0; i < law->npiece; i++) {
    cd_law_piece *pc = &law->piece[i];
    pc->c0 /= s;
    pc->c1 /= s;
    pc->s0 /= s;
    pc->v0 /= s;
  }
}

static void add_piece(cd_law *law, double u0, double u1, double c0, double c1, double w, double p) {
  cd_law_piece *pc = &law->piece[law->npiece++];
  pc->u0 = u0; pc->u1 = u1; pc->c0 = c0; pc->c1 = c1; pc->w = w; pc->p = p;
}

/* Modified trapezoid: quarter-sine ramps of 1/8 around constant acceleration. */
static void make_modtrap(cd_law *law) {
  double w = 4.0 * CD_PI;
  add_piece(law, 0.0, 0.125, 0.0, 1.0, w, 0.0);
  add_piece(law, 0.125, 0.375, 1.0, 0.0, w, 0.0);
  add_piece(law, 0.375, 0.625, 0.0, 1.0, w, 0.25);   /* falls through zero at 1/2 */
  add_piece(law, 0.625, 0.875, -1.0, 0.0, w, 0.0);
  add_piece(law, 0.875, 1.0, 0.0, -1.0, w, 0.75);
  piecewise_finish(law);
}

/* Modified sine: a fast quarter sine at each end, a slow half cosine between. */
static void make_modsine(cd_law *law) {
  double w = 4.0 * CD_PI, wm = 4.0 * CD_PI / 3.0;
  add_piece(law, 0.0, 0.125, 0.0, 1.0, w, 0.0);
  /* cos(wm (u - 1/8)) = sin(wm (u - 1/8) + pi/2) = sin(wm (u - (1/8 - 3/8))) */
  add_piece(law, 0.125, 0.875, 0.0, 1.0, wm, 0.125 - 0.375);
  add_piece(law, 0.875, 1.0, 0.0, -1.0, w, 0.75);
  piecewise_finish(law);
}

/* ------------------------------------------------------------------ public */

int cd_law_named(cd_law *law, const char *name, cd_error *err) {
  memset(law, 0, sizeof *law);
  if (strcmp(name, "harmonic") == 0) {
    law->kind = CD_LAW_HARMONIC;
  } else if (strcmp(name, "cycloidal") == 0) {
    law->kind = CD_LAW_CYCLOIDAL;
  } else if (strcmp(name, "modtrap") == 0) {
    law->kind = CD_LAW_PIECEWISE;
    make_modtrap(law);
  } else if (strcmp(name, "modsine") == 0) {
    law->kind = CD_LAW_PIECEWISE;
    make_modsine(law);
  } else if (strcmp(name, "poly345") == 0) {
    static const double a0[] = {0, 0, 0}, a1[] = {1, 0, 0};
    int st = cd_law_poly(law, a0, 3, a1, 3, err);
    if (st) return st;
  } else if (strcmp(name, "poly4567") == 0) {
    static const double a0[] = {0, 0, 0, 0}, a1[] = {1, 0, 0, 0};
    int st = cd_law_poly(law, a0, 4, a1, 4, err);
    if (st) return st;
  } else if (strcmp(name, "poly456789") == 0) {
    /* 126 u^5 - 420 u^6 + 540 u^7 - 315 u^8 + 70 u^9: its fourth derivative
       vanishes at the ends too, so a polydyne cam, whose acceleration holds
       the valve's fourth derivative, does not jump where the valve lifts */
    static const double a0[] = {0, 0, 0, 0, 0}, a1[] = {1, 0, 0, 0, 0};
    int st = cd_law_poly(law, a0, 5, a1, 5, err);
    if (st) return st;
  } else {
    return cd_fail(err, CD_EINVAL,
                   "unknown law '%s' (known: harmonic, cycloidal, modtrap, modsine, poly345, "
                   "poly4567, poly456789, or a polynomial from boundary conditions)", name);
  }
  snprintf(law->name, sizeof law->name, "%s", name);
  return CD_OK;
}

void cd_law_eval(const cd_law *law, double u, double s[4]) {
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  switch (law->kind) {
    case CD_LAW_HARMONIC: {
      double a = CD_PI * u;
      s[0] = 0.5 * (1.0 - cos(a));
      s[1] = 0.5 * CD_PI * sin(a);
      s[2] = 0.5 * CD_PI * CD_PI * cos(a);
      s[3] = -0.5 * CD_PI * CD_PI * CD_PI * sin(a);
      break;
    }
    case CD_LAW_CYCLOIDAL: {
      double a = CD_TWO_PI * u;
      s[0] = u - sin(a) / CD_TWO_PI;
      s[1] = 1.0 - cos(a);
      s[2] = CD_TWO_PI * sin(a);
      s[3] = CD_TWO_PI * CD_TWO_PI * cos(a);
      break;
    }
    case CD_LAW_POLY:
      poly_eval(law, u, s);
      break;
    case CD_LAW_PIECEWISE: {
      int i = 0;
      while (i < law->npiece - 1 && u > law->piece[i].u1) i++;
      piece_eval(&law->piece[i], u, s);
      break;
    }
  }
}

void cd_law_peaks(const cd_law *law, double *cv, double *ca, double *cj) {
  enum { N = 20000 };
  double v = 0, a = 0, j = 0, s[4];
  for (int i = 0; i <= N; i++) {
    cd_law_eval(law, (double)i / N, s);
    if (fabs(s[1]) > v) v = fabs(s[1]);
    if (fabs(s[2]) > a) a = fabs(s[2]);
    if (fabs(s[3]) > j) j = fabs(s[3]);
  }
  *cv = v; *ca = a; *cj = j;
}
