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

double cd_find_root(cd_fn1 f, void *ctx, double a, double b) {
  double fa = f(a, ctx), fb = f(b, ctx);
  if (fa == 0.0) return a;
  if (fb == 0.0) return b;
  double x = a - fa * (b - a) / (fb - fa);
  gsl_function F = {f, ctx};
  cd_init();
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (s && gsl_root_fsolver_set(s, &F, a, b) == GSL_SUCCESS) {
    for (int it = 0; it < 200; it++) {
      if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
      double lo = gsl_root_fsolver_x_lower(s), hi = gsl_root_fsolver_x_upper(s);
      x = gsl_root_fsolver_root(s);
      if (gsl_root_test_interval(lo, hi, 1e-15, 1e-14) == GSL_SUCCESS) break;
    }
  }
  if (s) gsl_root_fsolver_free(s);
  return x;
}
