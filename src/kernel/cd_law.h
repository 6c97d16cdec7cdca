/*
 * cd_law.h — normalized motion laws.
 *
 * A law maps u in [0, 1] to s in [0, 1] with s(0) = 0 and s(1) = 1; its
 * derivatives s', s'', s''' are with respect to u. A cam segment of duration
 * beta (rad) and lift h (m) uses y = h s(u), u = (phi - phi0) / beta, so
 * y' = h s' / beta, y'' = h s'' / beta^2, y''' = h s''' / beta^3.
 * Laws are small values: copy them freely.
 */
#ifndef CD_LAW_H
#define CD_LAW_H

#include "cd_base.h"

#define CD_LAW_MAX_COEF 10  /* up to degree 9: s, v, a, j and s'''' given at both ends */
#define CD_LAW_MAX_PIECE 8

typedef enum cd_law_kind {
  CD_LAW_POLY,        /* a polynomial in u (harmonic-free laws, Norton's polynomials) */
  CD_LAW_HARMONIC,    /* s = (1 - cos pi u) / 2 */
  CD_LAW_CYCLOIDAL,   /* s = u - sin(2 pi u) / (2 pi) */
  CD_LAW_PIECEWISE    /* acceleration pieces c0 + c1 sin(w (u - p)): modtrap, modsine */
} cd_law_kind;

/* One piece of a piecewise-acceleration law, valid for u in [u0, u1]. */
typedef struct cd_law_piece {
  double u0, u1;      /* piece bounds, normalized */
  double c0, c1;      /* acceleration a(u) = c0 + c1 sin(w (u - p)) */
  double w, p;
  double s0, v0;      /* s and s' at u0 (filled by integration) */
} cd_law_piece;

typedef struct cd_law {
  cd_law_kind kind;
  char name[24];
  int ncoef;                        /* CD_LAW_POLY: s = sum coef[k] u^k */
  double coef[CD_LAW_MAX_COEF];
  int npiece;                       /* CD_LAW_PIECEWISE */
  cd_law_piece piece[CD_LAW_MAX_PIECE];
} cd_law;

/* The named laws: "harmonic", "cycloidal", "modtrap", "modsine", "poly345",
 * "poly4567", "poly456789" (degree 9: s', s'', s''' and s'''' zero at both
 * ends, the polydyne's valve law). Returns CD_EINVAL for an unknown name (the
 * message lists them). */
int cd_law_named(cd_law *law, const char *name, cd_error *err);

/* The polynomial meeting boundary conditions at u = 0 (at0[k] = k-th
 * derivative, k < n0) and u = 1 (at1[k], k < n1), 1 <= n0, n1 <= 5, of degree
 * n0 + n1 - 1 (Norton's polynomial cam design). at0[0] must be 0 and at1[0]
 * must be 1 so the law is normalized. */
int cd_law_poly(cd_law *law, const double *at0, int n0, const double *at1, int n1,
                cd_error *err);

/* s[0..3] = s, s', s'', s''' at u (clamped to [0, 1]). */
void cd_law_eval(const cd_law *law, double u, double s[4]);

/* Peak factors: Cv = max|s'|, Ca = max|s''|, Cj = max|s'''| over [0, 1]. */
void cd_law_peaks(const cd_law *law, double *cv, double *ca, double *cj);

/* NULL-terminated list of the named laws. */
const char *const *cd_law_names(void);

#endif
