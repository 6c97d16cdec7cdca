/* cd_util.c — Brent minimisation and root finding through GSL. */
#include "cd_util.h"
#include "cd_base.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_math.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>
#include <math.h>

double cd_refine_min(cd_fn1 f, void *ctx, double a, double m, double b, double *fmin) {
  double fm = f(m, ctx);
  *fmin = fm;
  if (!(a < m && m < b)) return m;
  gsl_function F = {f, ctx};
  cd_init();
  gsl_min_fminimizer *s = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  double x = m;
  if (s && gsl_min_fminimizer_set_with_values(s, &F, m, fm, a, f(a, ctx), b, f(b, ctx)) == GSL_SUCCESS) {
    for (int it = 0; it < 100; it++) {
      if (gsl_min_fminimizer_iterate(s) != GSL_SUCCESS) break;
      double lo = gsl_min_fminimizer_x_lower(s), hi = gsl_min_fminimizer_x_upper(s);
      /* the value near a minimum errs by the square of the abscissa's error: a
         ten-millionth of the bracket is ample. GSL's Brent takes no step
         shorter than sqrt(eps) |x|, so its bracket shrinks to about twice
         that and no further: asking for less would spend every one of the
         iterations (it did: 100 evaluations an extreme) */
      double tol = 1e-7 * (b - a) + 4.0 * GSL_SQRT_DBL_EPSILON * fmax(fabs(lo), fabs(hi));
      if (gsl_min_test_interval(lo, hi, tol, 0.0) == GSL_SUCCESS) break;
    }
    x = gsl_min_fminimizer_x_minimum(s);
    *fmin = gsl_min_fminimizer_f_minimum(s);
    if (!(*fmin <= fm)) { x = m; *fmin = fm; }
  }
  if (s) gsl_min_fminimizer_free(s);
  return x;
}

/* Brent's method on a bracket the caller vouches for; a bracket that holds
 * no change of sign is reported, not answered with a secant guess (a guess
 * once passed for the Hunt-Crossley root where the bracket missed it). */
int cd_find_root(cd_fn1 f, void *ctx, double a, double b, double *x) {
  double fa = f(a, ctx), fb = f(b, ctx);
  if (fa == 0.0) { *x = a; return CD_OK; }
  if (fb == 0.0) { *x = b; return CD_OK; }
  if (!((fa < 0.0 && fb > 0.0) || (fa > 0.0 && fb < 0.0))) return CD_EINVAL;
  gsl_function F = {f, ctx};
  cd_init();
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!s) return CD_ENOMEM;
  int status = CD_EINTEGRATION;
  double r = NAN;
  if (gsl_root_fsolver_set(s, &F, a, b) == GSL_SUCCESS) {
    for (int it = 0; it < 200; it++) {
      if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) { status = CD_EINTEGRATION; break; }
      double lo = gsl_root_fsolver_x_lower(s), hi = gsl_root_fsolver_x_upper(s);
      r = gsl_root_fsolver_root(s);
      /* Brent keeps a bracket: its best point is a root to the bracket's width
         even when the test is not met in 200 iterations */
      status = CD_OK;
      if (gsl_root_test_interval(lo, hi, 1e-15, 1e-14) == GSL_SUCCESS) break;
    }
  }
  gsl_root_fsolver_free(s);
  if (status == CD_OK) *x = r;
  return status;
}
