/* cd_optimize.c — COBYLA through NLopt, on variables scaled to [0, 1]. */
#include "cd_optimize.h"

#include "cd_alloc.h"

#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <string.h>

cd_opt_def cd_opt_def_default(void) {
  cd_opt_def d;
  memset(&d, 0, sizeof d);
  d.xtol = 1e-4;
  d.step = 0.1;
  d.max_evals = 200;
  return d;
}

/* One search: the definition, the scaled point last evaluated (COBYLA asks
 * for the objective and then the constraints at the same point), and the
 * best so far. */
typedef struct search {
  const cd_opt_def *d;
  nlopt_opt opt;
  double *x;           /* scratch: the point in the user's units */
  double *last_u;      /* the scaled point of the cached evaluation */
  double last_f, *last_c;
  int have_last, evals, stopped;
  double *best_x, best_f, best_viol;
  int have_best;
  double worst_f;      /* the largest finite objective seen: stands in for a failed point */
} search;

static double violation_of(const search *s, const double *c) {
  double v = -HUGE_VAL;
  for (int k = 0; k < s->d->m; k++) v = fmax(v, isnan(c[k]) ? HUGE_VAL : c[k]);
  return s->d->m ? v : -1.0;
}

/* Evaluates at the scaled point u unless it is the cached one. */
static void evaluate(search *s, const double *u) {
  const cd_opt_def *d = s->d;
  if (s->have_last && memcmp(u, s->last_u, sizeof(double) * d->n) == 0) return;
  for (int i = 0; i < d->n; i++) {
    double ui = fmin(1.0, fmax(0.0, u[i]));
    s->x[i] = d->lo[i] + ui * (d->hi[i] - d->lo[i]);
  }
  double f = NAN;
  for (int k = 0; k < d->m; k++) s->last_c[k] = NAN;
  if (s->stopped || d->eval(s->x, &f, s->last_c, d->user)) {
    s->stopped = 1;
    nlopt_force_stop(s->opt);
  }
  s->evals++;
  memcpy(s->last_u, u, sizeof(double) * d->n);
  s->have_last = 1;
  int failed = !isfinite(f);
  for (int k = 0; k < d->m; k++) failed |= isnan(s->last_c[k]);
  if (!failed) {
    s->worst_f = fmax(s->worst_f, f);
    double v = violation_of(s, s->last_c);
    /* the best: feasible and lowest, else least infeasible */
    int better = !s->have_best || (v <= 0.0 && (s->best_viol > 0.0 || f < s->best_f)) ||
                 (v > 0.0 && s->best_viol > 0.0 && v < s->best_viol);
    if (better) {
      memcpy(s->best_x, s->x, sizeof(double) * d->n);
      s->best_f = f;
      s->best_viol = v;
      s->have_best = 1;
    }
    s->last_f = f;
  } else {
    /* steer away: as bad as the worst seen, and every constraint broken */
    s->last_f = isfinite(s->worst_f) ? s->worst_f : 1.0;
    for (int k = 0; k < d->m; k++) s->last_c[k] = 1.0;
  }
}

static double objective(unsigned n, const double *u, double *grad, void *ud) {
  (void)n;
  (void)grad;   /* COBYLA asks for none */
  search *s = ud;
  evaluate(s, u);
  return s->last_f;
}

static void constraints(unsigned m, double *c, unsigned n, const double *u, double *grad, void *ud) {
  (void)n;
  (void)grad;
  search *s = ud;
  evaluate(s, u);
  memcpy(c, s->last_c, sizeof(double) * m);
}

int cd_optimize(const cd_opt_def *d, double *xout, cd_opt_result *res, cd_error *err) {
  memset(res, 0, sizeof *res);
  if (d->n < 1 || d->n > 64) return cd_fail(err, CD_EINVAL, "needs 1 to 64 variables (got %d)", d->n);
  if (d->m < 0 || d->m > 64) return cd_fail(err, CD_EINVAL, "takes 0 to 64 constraints (got %d)", d->m);
  for (int i = 0; i < d->n; i++) {
    if (!(isfinite(d->lo[i]) && isfinite(d->hi[i]) && d->lo[i] < d->hi[i]))
      return cd_fail(err, CD_EINVAL, "variable %d: bounds must be finite with lo < hi (got %g, %g)", i + 1, d->lo[i],
                     d->hi[i]);
    if (!(d->x0[i] >= d->lo[i] && d->x0[i] <= d->hi[i]))
      return cd_fail(err, CD_EINVAL, "variable %d: the start %g is outside its bounds [%g, %g]", i + 1, d->x0[i],
                     d->lo[i], d->hi[i]);
  }
  if (!(d->xtol > 0.0 && d->xtol < 1.0)) return cd_fail(err, CD_EINVAL, "xtol must be in (0, 1) (got %g)", d->xtol);
  if (!(d->step > 0.0 && d->step <= 1.0)) return cd_fail(err, CD_EINVAL, "step must be in (0, 1] (got %g)", d->step);
  if (d->max_evals < 1) return cd_fail(err, CD_EINVAL, "max_evals must be >= 1 (got %d)", d->max_evals);
  int n = d->n, m = d->m;
  search s;
  memset(&s, 0, sizeof s);
  s.d = d;
  s.worst_f = -HUGE_VAL;
  s.x = cd_malloc(sizeof(double) * n);
  s.last_u = cd_malloc(sizeof(double) * n);
  s.best_x = cd_malloc(sizeof(double) * n);
  s.last_c = cd_malloc(sizeof(double) * (m ? m : 1));
  double *u = cd_malloc(sizeof(double) * n), *lb = cd_malloc(sizeof(double) * n), *ub = cd_malloc(sizeof(double) * n);
  double *dx = cd_malloc(sizeof(double) * n), *tol = cd_malloc(sizeof(double) * (m ? m : 1));
  s.opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)n);
  int st = CD_OK;
  if (!s.x || !s.last_u || !s.best_x || !s.last_c || !u || !lb || !ub || !dx || !tol || !s.opt) {
    st = cd_fail(err, CD_ENOMEM, "out of memory for a %d-variable search", n);
    goto done;
  }
  for (int i = 0; i < n; i++) {
    lb[i] = 0.0;
    ub[i] = 1.0;
    u[i] = (d->x0[i] - d->lo[i]) / (d->hi[i] - d->lo[i]);
    dx[i] = d->step;
  }
  for (int k = 0; k < m; k++) tol[k] = 0.0;
  nlopt_set_lower_bounds(s.opt, lb);
  nlopt_set_upper_bounds(s.opt, ub);
  nlopt_set_min_objective(s.opt, objective, &s);
  if (m) nlopt_add_inequality_mconstraint(s.opt, (unsigned)m, constraints, &s, tol);
  nlopt_set_xtol_abs1(s.opt, d->xtol);
  nlopt_set_maxeval(s.opt, d->max_evals);
  nlopt_set_initial_step(s.opt, dx);
  double fu;
  nlopt_result r = nlopt_optimize(s.opt, u, &fu);
  snprintf(res->reason, sizeof res->reason, "%s", nlopt_result_to_string(r));
  if (s.stopped || r == NLOPT_FORCED_STOP) res->stop = CD_OPT_STOPPED;
  else if (r == NLOPT_MAXEVAL_REACHED) res->stop = CD_OPT_MAX_EVALS;
  else if (r > 0) res->stop = CD_OPT_CONVERGED;
  else res->stop = CD_OPT_FAILED;
  res->evals = s.evals;
  if (!s.have_best) {
    st = cd_fail(err, CD_ENOTFOUND, "no point could be evaluated (%d tried)", s.evals);
    goto done;
  }
  memcpy(xout, s.best_x, sizeof(double) * n);
  res->f = s.best_f;
  res->violation = s.best_viol;
  res->feasible = s.best_viol <= 0.0;
done:
  if (s.opt) nlopt_destroy(s.opt);
  cd_free(s.x);
  cd_free(s.last_u);
  cd_free(s.best_x);
  cd_free(s.last_c);
  cd_free(u);
  cd_free(lb);
  cd_free(ub);
  cd_free(dx);
  cd_free(tol);
  return st;
}
