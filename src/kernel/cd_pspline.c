/* cd_pspline.c — periodic cubic spline on GSL. */
#include "cd_pspline.h"

#include "cd_alloc.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <stdlib.h>

struct cd_pspline {
  gsl_spline *spline;
  int n;          /* knots including the closing one at 2 pi */
  double *x;      /* knots, rad */
  double *d2;     /* second derivative at each knot: gives the piecewise-constant third */
};

cd_pspline *cd_pspline_create(const double *angle, const double *value, int n, cd_error *err) {
  if (n < 4) {
    cd_fail(err, CD_EINVAL, "needs at least 4 points (got %d)", n);
    return NULL;
  }
  for (int i = 0; i < n; i++) {
    if (!isfinite(angle[i]) || !isfinite(value[i])) {
      cd_fail(err, CD_EINVAL, "point %d is not finite (angle %g, value %g)", i + 1, angle[i], value[i]);
      return NULL;
    }
    if (angle[i] < 0.0 || angle[i] >= CD_TWO_PI) {
      cd_fail(err, CD_EINVAL, "angle %d must be in [0, 2*pi) (got %g)", i + 1, angle[i]);
      return NULL;
    }
    if (i > 0 && !(angle[i] > angle[i - 1])) {
      cd_fail(err, CD_EINVAL, "angles must be strictly increasing (angle %d = %g follows %g)",
              i + 1, angle[i], angle[i - 1]);
      return NULL;
    }
  }
  cd_init();   /* gsl_spline_alloc reports a failed allocation through GSL's handler */
  cd_pspline *sp = cd_calloc(1, sizeof *sp);
  int m = n + 1;
  double *y = cd_malloc(sizeof(double) * m);
  if (sp) {
    sp->n = m;
    sp->x = cd_malloc(sizeof(double) * m);
    sp->d2 = cd_malloc(sizeof(double) * m);
    sp->spline = gsl_spline_alloc(gsl_interp_cspline_periodic, m);
  }
  if (!sp || !y || !sp->x || !sp->d2 || !sp->spline) {
    cd_free(y);
    cd_pspline_destroy(sp);
    cd_fail(err, CD_ENOMEM, "out of memory for a %d-point spline", n);
    return NULL;
  }
  for (int i = 0; i < n; i++) {
    sp->x[i] = angle[i];
    y[i] = value[i];
  }
  sp->x[n] = angle[0] + CD_TWO_PI;
  y[n] = value[0];
  int st = gsl_spline_init(sp->spline, sp->x, y, m);
  cd_free(y);
  if (st) {
    cd_pspline_destroy(sp);
    cd_fail(err, CD_EINVAL, "the spline could not be built (%s)", gsl_strerror(st));
    return NULL;
  }
  for (int i = 0; i < m; i++) sp->d2[i] = gsl_spline_eval_deriv2(sp->spline, sp->x[i], NULL);
  return sp;
}

void cd_pspline_destroy(cd_pspline *sp) {
  if (!sp) return;
  if (sp->spline) gsl_spline_free(sp->spline);
  cd_free(sp->x);
  cd_free(sp->d2);
  cd_free(sp);
}

void cd_pspline_eval(const cd_pspline *sp, double phi, double f[4]) {
  /* the knots span [x0, x0 + 2 pi): shift phi into that window */
  double x = sp->x[0] + cd_wrap_angle(phi - sp->x[0]);
  if (x > sp->x[sp->n - 1]) x = sp->x[sp->n - 1];
  size_t i = gsl_interp_bsearch(sp->x, x, 0, sp->n - 1);
  f[0] = gsl_spline_eval(sp->spline, x, NULL);
  f[1] = gsl_spline_eval_deriv(sp->spline, x, NULL);
  f[2] = gsl_spline_eval_deriv2(sp->spline, x, NULL);
  f[3] = (sp->d2[i + 1] - sp->d2[i]) / (sp->x[i + 1] - sp->x[i]);
}

int cd_pspline_size(const cd_pspline *sp) { return sp->n - 1; }
