/* cd_engine.c — free adaptive steps, dense output and events (see cd_engine.h). */
#include "cd_engine.h"

#include "cd_alloc.h"

#include <float.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

cd_engine_def cd_engine_def_default(void) {
  cd_engine_def d;
  memset(&d, 0, sizeof d);
  d.method = CD_METHOD_RK8PD;
  d.rtol = 1e-9;
  d.atol = 1e-9;
  d.max_steps = 10000000;
  d.max_events = 100000;
  /* on by default: without it a chattering contact could end a run "ok" at a
     wrong state once the root finder can no longer tell its events apart */
  d.burst_count = 200;
  return d;
}

cd_engine_def cd_engine_def_of_run(const cd_run_def *r) {
  cd_engine_def d = cd_engine_def_default();
  d.method = r->method;
  d.rtol = r->rtol;
  d.atol = r->atol;
  d.t0 = 0.0;
  d.t_end = r->t_end;
  d.dt = r->step;
  d.fixed_h = r->h;
  d.max_steps = r->max_steps;
  return d;
}

/* ------------------------------------------------------------- workspace */

enum { NBUF = 64 };   /* samples handed to ode->points at a time */
enum { NSTAGE = 13 }; /* rk8pd's evaluations a step after its first */

typedef struct engine {
  const cd_ode *ode;
  const cd_engine_def *def;
  int n;
  int ne;
  size_t evals;
  int rhs_status;        /* the model's failure, kept for the message */
  /* the step being interpolated */
  double ta, tb, hstep;
  double hnow;           /* the step GSL proposes after it */
  double *ya, *fa, *pa;  /* start: y, f, f' */
  double *yb, *fb, *pb;  /* end */
  double *yt, *ft, *ft2; /* scratch */
  double *ga, *gb, *gt;  /* event values */
  double *ys;            /* sample scratch */
  double *fs;
  /* event bookkeeping */
  double *burst;         /* times of the last events (ring) */
  int burst_n, burst_i;
  size_t nevents;
  int skip_event;        /* the event that just restarted the run, or -1 */
  int skip_sign;         /* its sign right after the restart */
  double *jf0, *jf1, *jy; /* finite-difference Jacobian scratch */
  double *cf;            /* the step's interpolant: 6 coefficients a component */
  double *tbuf, *ybuf;   /* grid samples gathered for ode->points */
  double *yl, *fl;       /* an event's left limit */
  double *gp, *gs;       /* events at the start and end of the piece being scanned */
  double *kring;         /* rk8pd: the rates of GSL's last NSTAGE calls (ring), or NULL */
  double *kg;            /* the events at those calls (ode->rhs_events), or NULL */
  double ktime[NSTAGE];  /* their times */
  int kpos;              /* the oldest */
  int stages_ok;         /* the last step's calls were its rk8pd stages (stage_rates) */
  int pa_known;          /* pa holds f' at ta */
  double *mem;           /* all of the above */
  /* the integrator */
  gsl_odeiv2_system sys;
  gsl_odeiv2_driver *drv;
  int fixed, multistep;
  double order;          /* the method's */
  double h;              /* the next step to try, s */
  double hcap;           /* the longest step dense output allows, s */
  double prev_ratio, prev_h; /* the last accepted step's interpolation error (/ tolerance) and length (0: none) */
  double hfloor;         /* steps may not shrink below this, s */
  /* the output grid */
  size_t nsamp, next;    /* samples, and the next to emit */
  /* the work limit's last look */
  double t_window, pace_total;
  int pace_over;
  size_t paced;
} engine;

/* A restarting or stopping event found in a step. */
typedef struct event_hit {
  int k;                 /* the event, or -1 */
  int dir;               /* +1 rising, -1 falling */
  double t;              /* s (HUGE_VAL when none) */
  int action;            /* the model's cd_event_action */
} event_hit;

static int eval_rhs(engine *E, double t, const double *y, double *f) {
  E->evals++;
  int st = E->ode->rhs(t, y, f, E->ode->ctx);
  if (st) E->rhs_status = st;
  return st;
}

/* The right-hand side as GSL calls it. For rk8pd its calls are the stages
 * of the step it takes: the last 13 are kept (times and rates), so the
 * step's f' at both ends comes from them (stage_rates); with
 * ode->rhs_events also the events there, from the same call, which screen
 * the step for a change of sign (events_possible). This runs some fourteen
 * times a step: one call of the model, a plain loop and a compare, no
 * division. */
static int gsl_rhs(double t, const double y[], double f[], void *p) {
  engine *E = p;
  const cd_ode *ode = E->ode;
  if (!E->kring) return eval_rhs(E, t, y, f) ? GSL_EBADFUNC : GSL_SUCCESS;
  int pos = E->kpos, n = E->n;
  E->evals++;
  int st = E->kg ? ode->rhs_events(t, y, f, E->kg + (size_t)pos * (size_t)E->ne, ode->ctx)
                 : ode->rhs(t, y, f, ode->ctx);
  if (st) {
    E->rhs_status = st;
    return GSL_EBADFUNC;
  }
  double *dst = E->kring + (size_t)pos * (size_t)n;
  if (n == 2) {   /* the rigid model: two moves */
    dst[0] = f[0];
    dst[1] = f[1];
  } else {
    memcpy(dst, f, sizeof(double) * (size_t)n);
  }
  E->ktime[pos] = t;
  E->kpos = pos + 1 == NSTAGE ? 0 : pos + 1;
  return GSL_SUCCESS;
}

/* Forward differences for the implicit methods when the model gives no
 * Jacobian: one column a right-hand side. */
static int gsl_jac(double t, const double y[], double *dfdy, double dfdt[], void *p) {
  engine *E = p;
  int n = E->n;
  if (E->ode->jac) {
    E->evals++;
    return E->ode->jac(t, y, dfdy, dfdt, E->ode->ctx) ? GSL_EBADFUNC : GSL_SUCCESS;
  }
  if (eval_rhs(E, t, y, E->jf0)) return GSL_EBADFUNC;
  memcpy(E->jy, y, sizeof(double) * n);
  for (int j = 0; j < n; j++) {
    double h = 1.5e-8 * fmax(1.0, fabs(y[j]));
    E->jy[j] = y[j] + h;
    if (eval_rhs(E, t, E->jy, E->jf1)) return GSL_EBADFUNC;
    for (int i = 0; i < n; i++) dfdy[i * n + j] = (E->jf1[i] - E->jf0[i]) / h;
    E->jy[j] = y[j];
  }
  double ht = 1.5e-8 * fmax(1e-3, fabs(t));
  if (eval_rhs(E, t + ht, y, E->jf1)) return GSL_EBADFUNC;
  for (int i = 0; i < n; i++) dfdt[i] = (E->jf1[i] - E->jf0[i]) / ht;
  return GSL_SUCCESS;
}

static const gsl_odeiv2_step_type *step_type(cd_method m) {
  switch (m) {
    case CD_METHOD_RKF45: return gsl_odeiv2_step_rkf45;
    case CD_METHOD_RKCK: return gsl_odeiv2_step_rkck;
    case CD_METHOD_RK4: return gsl_odeiv2_step_rk4;
    case CD_METHOD_MSADAMS: return gsl_odeiv2_step_msadams;
    case CD_METHOD_MSBDF: return gsl_odeiv2_step_msbdf;
    default: return gsl_odeiv2_step_rk8pd;
  }
}

/* ------------------------------------------------------------- dense output */

/* f' = df/dt along the solution, by a central difference in the direction
 * (1, f): two more right-hand sides. The spacing is a thousandth of the
 * step: its truncation error is far below what the quintic needs, and its
 * rounding error, which grows as the spacing shrinks, enters the interpolant
 * times h^2, so it vanishes with the step. At the start of the run and at a
 * restart (ahead) the difference is one-sided, second order, from f, f(t + e)
 * and f(t + 2e): behind an event the right-hand side may be another (a
 * contact's force jumps where it closes), and a central difference across
 * that jump would spoil every interpolant of the next step, which then
 * shrinks without end at a tight tolerance. */
static int rate_of_rates(engine *E, double t, const double *y, const double *f, double h, double *fp, int ahead) {
  double e = 1e-3 * fabs(h);
  if (ahead) {
    double t1 = t + e, t2 = t + 2.0 * e;
    double e1 = t1 - t, e2 = t2 - t;   /* the increments t really took */
    if (!(e1 > 0.0 && e2 > e1)) {
      memset(fp, 0, sizeof(double) * E->n);
      return CD_OK;
    }
    for (int k = 0; k < E->n; k++) E->yt[k] = y[k] + e1 * f[k];
    if (eval_rhs(E, t1, E->yt, E->ft2)) return CD_ECALLBACK;
    for (int k = 0; k < E->n; k++) E->yt[k] = y[k] + e2 * f[k];
    if (eval_rhs(E, t2, E->yt, E->ft)) return CD_ECALLBACK;
    /* g(s) = f(t + s, y + s f): g'(0) from g(0), g(e1), g(e2) (the parabola's slope) */
    double w1 = e2 / (e1 * (e2 - e1)), w2 = -e1 / (e2 * (e2 - e1)), w0 = -(w1 + w2);
    for (int k = 0; k < E->n; k++) fp[k] = w0 * f[k] + w1 * E->ft2[k] + w2 * E->ft[k];
    return CD_OK;
  }
  double tp = t + e, tm = t - e;
  double dt = tp - tm;    /* the increment t really took */
  if (!(dt > 0.0)) {
    memset(fp, 0, sizeof(double) * E->n);
    return CD_OK;
  }
  double ep = tp - t, em = t - tm;
  for (int k = 0; k < E->n; k++) E->yt[k] = y[k] + ep * f[k];
  if (eval_rhs(E, tp, E->yt, E->ft2)) return CD_ECALLBACK;
  for (int k = 0; k < E->n; k++) E->yt[k] = y[k] - em * f[k];
  if (eval_rhs(E, tm, E->yt, E->ft)) return CD_ECALLBACK;
  for (int k = 0; k < E->n; k++) fp[k] = (E->ft2[k] - E->ft[k]) / dt;
  return CD_OK;
}

/* f' at both ends of an rk8pd step from its own stages, with no evaluation
 * of its own. GSL's rk8pd (Prince and Dormand's RK8(7)13M) evaluates f at
 * t0 + c_i h, i = 2 .. 13, then at the step's end for dydt_out: with k1 =
 * f(t0, y0), those 14 rates carry the step's derivatives. The weights give
 * h f'(t0) = sum w0_i k_i and h f'(t0 + h) = sum w1_i k_i, each exact to
 * fifth order (the order conditions of every rooted tree up to order 5,
 * the highest 14 stages admit, with the terms of orders 6 and 7
 * least-squares small; stages 2 to 5, which rk8pd weights 0, get 0, their
 * derived weights being 1e-14): bench/rk8pd_weights.py derives them from the
 * tableau GSL itself integrates with (bench/rk8pd_tableau.c reads it out of
 * GSL). On a harmonic oscillator at h w = 0.5 the quintic Hermite through
 * them is off by 2.2e-7 of the amplitude, against 3.3e-7 with exact f'.
 * The stages are recognised by their times; where those are not what
 * rk8pd's nodes say (another GSL), the step falls back to differences. */
static const double rk8pd_c[NSTAGE] = {1.0 / 18, 1.0 / 12, 1.0 / 8, 5.0 / 16, 3.0 / 8, 59.0 / 400, 93.0 / 200,
                                       5490023248.0 / 9719169821.0, 13.0 / 20, 1201146811.0 / 1299019798.0,
                                       1.0, 1.0, 1.0};
static const double rk8pd_w0[NSTAGE + 1] = {
  -1.20718347097544392e+01, 0.0, 0.0, 0.0, 0.0, -7.90508003480265931e+00, 1.73040837431415966e+01,
  1.27481818693237692e+00, 5.82381755831844372e-01, 8.76309243353268097e-01, 2.47239614198443092e-01,
  -4.00879720182646282e-01, 3.98175404978617531e-01, -3.05213483696282595e-01};
static const double rk8pd_w1[NSTAGE + 1] = {
  5.28345061049586384e+00, 0.0, 0.0, 0.0, 0.0, 3.59567306379010247e+01, -1.64876806563437128e+01,
  -2.99917182751962059e+01, 1.91130839530164423e+01, -1.93048520869355187e+01, -2.85564800682258735e+00,
  4.74160248903197523e+00, -4.74258290327708476e+00, 8.28761423812967379e+00};

/* f' at ta (into pa) and tb (into pb) from the step's stages; 0 when the
 * last calls were not that step's stages. */
static int stage_rates(engine *E) {
  E->stages_ok = 0;
  if (!E->kring) return 0;
  double h = E->hstep, tol = 8.0 * DBL_EPSILON * fmax(fabs(E->ta), fabs(E->tb)) + 4.0 * DBL_EPSILON * h;
  /* the oldest call (the stage at c_2), one between and the last two: GSL
     calls the stages in order, so a ring that holds another step's calls, or
     another stepper's, misses one of these four */
  static const int check[4] = {0, 6, NSTAGE - 2, NSTAGE - 1};
  int slot;
  for (int j = 0; j < 4; j++) {
    int m = check[j];
    slot = E->kpos + m >= NSTAGE ? E->kpos + m - NSTAGE : E->kpos + m;
    double want = m + 1 < NSTAGE ? E->ta + rk8pd_c[m] * h : E->tb;
    if (!(fabs(E->ktime[slot] - want) <= tol)) return 0;
  }
  int n = E->n;
  double ih = 1.0 / h;
  double *restrict pa = E->pa, *restrict pb = E->pb;
  const double *restrict fa = E->fa;
  /* stages 2 to 5 have weight 0: the nine others, each component's two sums
     kept in registers */
  const double *kp[NSTAGE - 4];
  slot = E->kpos + 4 >= NSTAGE ? E->kpos + 4 - NSTAGE : E->kpos + 4;
  for (int m = 4; m < NSTAGE; m++, slot = slot + 1 == NSTAGE ? 0 : slot + 1)
    kp[m - 4] = E->kring + (size_t)slot * (size_t)n;
  for (int k = 0; k < n; k++) {
    double s0 = rk8pd_w0[0] * fa[k], s1 = rk8pd_w1[0] * fa[k];
    for (int m = 0; m < NSTAGE - 4; m++) {
      double km = kp[m][k];
      s0 += rk8pd_w0[m + 5] * km;
      s1 += rk8pd_w1[m + 5] * km;
    }
    pa[k] = s0 * ih;
    pb[k] = s1 * ih;
  }
  E->stages_ok = 1;
  return 1;
}

/* The quintic Hermite interpolant of the current step, through y, h f and
 * h^2 f' at both ends, in powers of u = (t - ta) / h: worked out once a step
 * (interp_setup), it costs five multiply-adds a component wherever it is
 * read (samples, event probes, the root finder).
 *   p(u) = ya + v0 u + a0/2 u^2 + c3 u^3 + c4 u^4 + c5 u^5,  d = yb - ya,
 *   c3 = 10 d - 6 v0 - 4 v1 - 3/2 a0 + 1/2 a1
 *   c4 = -15 d + 8 v0 + 7 v1 + 3/2 a0 - a1
 *   c5 = 6 d - 3 v0 - 3 v1 - 1/2 a0 + 1/2 a1
 * with v = h f and a = h^2 f' (the Hermite basis functions multiplied out). */
static void interp_setup(engine *E) {
  double h = E->hstep, h2 = h * h;
  const double *restrict ya = E->ya, *restrict yb = E->yb, *restrict fa = E->fa, *restrict fb = E->fb;
  const double *restrict pa = E->pa, *restrict pb = E->pb;
  double *restrict cf = E->cf;
  int n = E->n;
  for (int k = 0; k < n; k++) {
    double d = yb[k] - ya[k], v0 = h * fa[k], v1 = h * fb[k];
    double a0 = h2 * pa[k], a1 = h2 * pb[k];
    double *c = cf + 6 * k;
    c[0] = ya[k];
    c[1] = v0;
    c[2] = 0.5 * a0;
    c[3] = 10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
    c[4] = -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
    c[5] = 6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1;
  }
}

/* The interpolant at t: y (and y' if yd). */
static void interp(const engine *E, double t, double *restrict y, double *restrict yd) {
  double h = E->hstep, u = (t - E->ta) / h;
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  const double *restrict c = E->cf;
  int n = E->n;
  for (int k = 0; k < n; k++, c += 6)
    y[k] = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  if (!yd) return;
  c = E->cf;
  double ih = 1.0 / h;
  for (int k = 0; k < n; k++, c += 6)
    yd[k] = (c[1] + u * (2.0 * c[2] + u * (3.0 * c[3] + u * (4.0 * c[4] + u * 5.0 * c[5])))) * ih;
}

/* The interpolant's error, relative to the tolerance, estimated from the
 * defect at u = 0.8: for the leading error term K u^3 (1-u)^3 the largest
 * error is 0.34 h times the defect there (as at u = 0.2, by symmetry). The
 * end of the step it favours is the one whose f' is the less certain: the
 * stage estimate of f'(t0 + h) is off by 1e-4 where f'(t0)'s is by 1.5e-5
 * (h w = 0.5), and f' at the far end barely moves the defect at u = 0.2
 * (the paper's run interpolated omega to 1e-5 at rtol 1e-9 so). */
static int interp_error(engine *E, double *ratio) {
  double t = E->ta + 0.8 * E->hstep;
  interp(E, t, E->yt, E->ft2);
  if (eval_rhs(E, t, E->yt, E->ft)) return CD_ECALLBACK;
  double worst = 0.0, atol = E->def->atol, rtol = E->def->rtol;
  const double *restrict ya = E->ya, *restrict yb = E->yb, *restrict pd = E->ft2, *restrict fd = E->ft;
  for (int k = 0; k < E->n; k++) {
    double a = fabs(ya[k]), b = fabs(yb[k]);
    double scale = atol + rtol * (a > b ? a : b);
    double e = fabs(pd[k] - fd[k]) / scale;
    if (e > worst || e != e) worst = e;
  }
  *ratio = 0.34 * fabs(E->hstep) * worst;
  return CD_OK;
}

/* ------------------------------------------------------------- events */

/* The state events() reads at a probe, for models whose events need no
 * rates: only the components it names (ode->probe_state), when it names
 * them; the others in y are stale, and no one else reads them. */
static void interp_for_events(const engine *E, double t, double *restrict y) {
  const cd_ode *ode = E->ode;
  if (!ode->probe_state) {
    interp(E, t, y, NULL);
    return;
  }
  double u = (t - E->ta) / E->hstep;
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  for (int j = 0; j < ode->nprobe_state; j++) {
    int k = ode->probe_state[j];
    const double *c = E->cf + 6 * k;
    y[k] = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  }
}

typedef struct { engine *E; int k; } event_probe;

/* Event k along the interpolant; f from the model at the interpolated state. */
static double event_at(double t, void *p) {
  event_probe *q = p;
  engine *E = q->E;
  if (E->ode->events_without_rates) {
    interp_for_events(E, t, E->yt);
    E->ode->events(t, E->yt, NULL, E->gt, E->ode->ctx);
    return E->gt[q->k];
  }
  interp(E, t, E->yt, NULL);
  if (eval_rhs(E, t, E->yt, E->ft)) return NAN;
  E->ode->events(t, E->yt, E->ft, E->gt, E->ode->ctx);
  return E->gt[q->k];
}

/* Does event k change sign from ga to gb, in its direction? Returns +1 for a
 * rise, -1 for a fall, 0 for none. */
static int crossing(const engine *E, int k, double ga, double gb) {
  int dir = 0;
  if (ga < 0.0 && gb >= 0.0) dir = +1;
  else if (ga > 0.0 && gb <= 0.0) dir = -1;
  if (!dir) return 0;
  int want = E->ode->direction ? E->ode->direction[k] : 0;
  return (want == 0 || want == dir) ? dir : 0;
}

/* Event k is exactly 0 at tprev, the instant of the event that restarted the
 * run (or was just recorded), and has the sign of gj at tj: which side does
 * it leave for? Not always the side it crossed into: a bounce turns the
 * motion round, so a ball's height is positive just after the impact it fell
 * through, and a short hop lands again before tj. Probes ever closer to
 * tprev on the interpolant (a millionth of the piece, then 1e-9, 1e-12) look
 * for the other sign; where one has it, it becomes the start of the bracket
 * (*lo), so the root finder cannot return the event just handled. When none
 * has it, the piece holds no crossing; when they are all exactly 0, the
 * crossing's own direction decides. */
static double side_after_event(engine *E, int k, double tprev, double tj, double gj, double *lo) {
  event_probe q = {E, k};
  int nonzero = 0;
  *lo = tprev;
  for (double r = 1e-6; r > 1e-13; r *= 1e-3) {
    double tl = tprev + r * (tj - tprev);
    if (!(tl > tprev)) break;
    double gl = event_at(tl, &q);
    if (gl != gl) break;
    if (gl != 0.0) nonzero = 1;
    if ((gl > 0.0 && gj <= 0.0) || (gl < 0.0 && gj >= 0.0)) {
      *lo = tl;
      return gl;
    }
  }
  return nonzero ? gj : E->skip_sign;
}

/* The instant event k crosses zero in [a, b] (g(a), g(b) of opposite signs):
 * the bracket's far end, so the state there is already across. */
static double locate_event(engine *E, int k, double a, double b) {
  event_probe q = {E, k};
  gsl_function F = {event_at, &q};
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  double x = b;
  if (s && gsl_root_fsolver_set(s, &F, a, b) == GSL_SUCCESS) {
    double lo = a, hi = b;
    for (int it = 0; it < 200; it++) {
      if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
      lo = gsl_root_fsolver_x_lower(s);
      hi = gsl_root_fsolver_x_upper(s);
      if (gsl_root_test_interval(lo, hi, 1e-15, 4.0 * DBL_EPSILON) == GSL_SUCCESS) break;
    }
    x = hi;
  }
  if (s) gsl_root_fsolver_free(s);
  return x;
}

/* ------------------------------------------------------------- the loop */

/* The run is a loop of a few parts, each a function below: the work limit,
 * the step (GSL's), the dense output (the step's interpolant and whether it
 * is good enough), the event search on the interpolant, the samples the step
 * holds, and the restart at an event that switched the model. */

static int emit(engine *E, double t, const double *y, const double *f, cd_engine_stats *st) {
  st->points++;
  return E->ode->point(t, y, f, E->ode->ctx);
}

static int model_failure(engine *E, cd_error *err, double t) {
  if (E->ode->fail && E->ode->fail(E->ode->ctx, err) && err) return err->status;
  return cd_fail(err, CD_EINTEGRATION, "integration failed at t = %.9g s: the model could not be evaluated", t);
}

/* A bounded number of events, and no pile-up in a short time of those that
 * restart the integration (a chattering contact, Zeno's ever shorter
 * bounces): events a model only records cost nothing but memory. */
static int event_count_check(engine *E, double t, int k, cd_error *err) {
  const cd_engine_def *d = E->def;
  E->nevents++;
  if (E->nevents > d->max_events) {
    const char *name = E->ode->event_name ? E->ode->event_name(k, E->ode->ctx) : "an event";
    return cd_fail(err, CD_ELIMIT, "more than %zu events by t = %.9g s (the last: %s): the run chatters; shorten t_end",
                   d->max_events, t, name);
  }
  return CD_OK;
}

static int burst_check(engine *E, double t, int k, int restarts, cd_error *err) {
  const cd_engine_def *d = E->def;
  const char *name = E->ode->event_name ? E->ode->event_name(k, E->ode->ctx) : "an event";
  if (d->burst_count <= 0 || !restarts) return CD_OK;
  double oldest = E->burst[E->burst_i];
  int full = E->burst_n >= d->burst_count;
  E->burst[E->burst_i] = t;
  E->burst_i = (E->burst_i + 1) % d->burst_count;
  if (E->burst_n < d->burst_count) E->burst_n++;
  /* a window of 0 is a thousandth of the run */
  double window = d->burst_window > 0.0 ? d->burst_window : 1e-3 * (d->t_end - d->t0);
  if (full && t - oldest < window) {
    return cd_fail(err, CD_ELIMIT,
                   "events pile up: %d events within %.3g s up to t = %.9g s (%s chatters: a Zeno sequence "
                   "of ever shorter bounces)",
                   d->burst_count, t - oldest, t, name);
  }
  return CD_OK;
}

/* Grid sample i of nsamp: t0 + i dt, the last one t_end. */
static double sample_t(const cd_engine_def *d, size_t i, size_t nsamp) {
  return i + 1 == nsamp ? d->t_end : d->t0 + (double)i * d->dt;
}

/* The workspace: every array in one allocation, the GSL driver, the first
 * step, the output grid. */
static int engine_open(engine *E, const cd_ode *ode, const cd_engine_def *d, cd_error *err) {
  memset(E, 0, sizeof *E);
  int n = ode->dim, ne = ode->nevent;
  E->ode = ode;
  E->def = d;
  E->n = n;
  E->ne = ne;
  E->skip_event = -1;
  size_t ng = (size_t)(ne > 0 ? ne : 1);
  size_t nd = (size_t)n * (22 + NBUF + NSTAGE) + NBUF + ng * (5 + NSTAGE) +
              (size_t)(d->burst_count > 0 ? d->burst_count : 1);
  double *m = E->mem = cd_calloc(nd, sizeof(double));
  if (!m) return cd_fail(err, CD_ENOMEM, "out of memory for the integrator");
  E->ya = m; m += n; E->fa = m; m += n; E->pa = m; m += n;
  E->yb = m; m += n; E->fb = m; m += n; E->pb = m; m += n;
  E->yt = m; m += n; E->ft = m; m += n; E->ft2 = m; m += n;
  E->ys = m; m += n; E->fs = m; m += n;
  E->jf0 = m; m += n; E->jf1 = m; m += n; E->jy = m; m += n;
  E->cf = m; m += 6 * (size_t)n;
  E->tbuf = m; m += NBUF;
  E->ybuf = m; m += NBUF * (size_t)n;
  E->yl = m; m += n;
  E->fl = m; m += n;
  E->ga = m; m += ng;            /* at the step's start */
  E->gb = m; m += ng;            /* at its end */
  E->gt = m; m += ng;            /* probes of the root finder */
  E->gp = m; m += ng;            /* at the start of the piece being scanned */
  E->gs = m; m += ng;            /* at its end */
  if (d->method == CD_METHOD_RK8PD) E->kring = m;
  m += NSTAGE * (size_t)n;
  if (d->method == CD_METHOD_RK8PD && ode->rhs_events && ne > 0) E->kg = m;
  m += NSTAGE * ng;
  E->burst = m;

  E->sys = (gsl_odeiv2_system){gsl_rhs, gsl_jac, (size_t)n, E};
  E->fixed = d->method == CD_METHOD_RK4;
  E->multistep = d->method == CD_METHOD_MSADAMS || d->method == CD_METHOD_MSBDF;
  double span = d->t_end - d->t0;
  double h = E->fixed ? (d->fixed_h > 0 ? d->fixed_h : d->dt) : fmin(0.1 * d->dt, 0.01 * span);
  if (!E->fixed && d->hmax > 0 && h > d->hmax) h = d->hmax;
  /* times so short that the first step (or the floor below which steps may
     not shrink) is no normal double: GSL cannot start, nothing could be said */
  if (!(h >= DBL_MIN * 1e20 && isfinite(h) && span <= DBL_MAX / 4))
    return cd_fail(err, CD_EINVAL,
                   "the run's times are out of range for the integrator (t_end = %g s, output step = %g s: a first "
                   "step of %g s): give t_end and step between 1e-280 and 1e300 s", d->t_end, d->dt, h);
  if (E->fixed && (double)d->max_steps < span / h)
    return cd_fail(err, CD_ELIMIT, "rk4 with h = %g s needs %.0f steps, more than the limit of %zu: use a larger h",
                   h, ceil(span / h), d->max_steps);
  /* GSL's multistep methods control the local error of each step, and over a
     run their global error grows to a hundred or more times the tolerance
     (the paper's train: 120 to 300x at 1e-9): they get a tenth of it, so
     that what they deliver is within the tolerance asked for, like the
     Runge-Kutta methods' */
  double tolk = E->multistep ? 0.1 : 1.0;
  E->drv = gsl_odeiv2_driver_alloc_y_new(&E->sys, step_type(d->method), h, tolk * d->atol, tolk * d->rtol);
  if (!E->drv) return cd_fail(err, CD_ENOMEM, "out of memory for the integrator");
  E->order = (double)gsl_odeiv2_step_order(E->drv->s);
  E->h = h;
  E->hcap = HUGE_VAL;
  E->hfloor = 1e-13 * fmax(span, fabs(d->t0));
  double q = span / d->dt;
  size_t m2 = (size_t)floor(q * (1.0 + 1e-12));
  E->nsamp = (span - (double)m2 * d->dt > 1e-9 * d->dt) ? m2 + 2 : m2 + 1;
  E->t_window = d->t0;
  return CD_OK;
}

static void engine_close(engine *E) {
  if (E->drv) gsl_odeiv2_driver_free(E->drv);
  cd_free(E->mem);
}

/* The work limit. A run stops when it has taken max_steps steps, or earlier
 * when its pace foresees a hundred times that many: every 1000 steps the
 * steps still to come are estimated from the pace so far and from the pace
 * of the last 1000 (a run that speeds up needs ever more steps a second: the
 * pace so far underestimates it), and both must say so, the second twice in
 * a row. A pace alone is no promise: a run that starts with a stiff
 * transient (a lash knock at rest, a hundred thousand short steps) and then
 * steps freely is foreseen at 20 to 30 times the steps it takes; a
 * hundredfold only a hopeless one (an exploding speed, a run far beyond the
 * model's time scale). */
static int work_limit(engine *E, double t, const cd_engine_stats *st, cd_error *err) {
  const cd_engine_def *d = E->def;
  int over = st->steps >= d->max_steps, foreseen = 0;
  /* (once a thousand steps: the loop comes round again at the same count
     after a step taken again or a restart, and a second look at the same
     instant would see an infinite pace) */
  if (!over && st->steps >= 1000 && st->steps % 1000 == 0 && st->steps != E->paced && t > d->t0) {
    E->paced = st->steps;
    double left = d->t_end - t, total = (double)st->steps * (1.0 + left / (t - d->t0));
    double recent = t > E->t_window ? (double)st->steps + 1000.0 * left / (t - E->t_window) : HUGE_VAL;
    double hopeless = 100.0 * (double)d->max_steps;
    E->pace_over = recent > hopeless ? E->pace_over + 1 : 0;
    foreseen = over = total > hopeless && E->pace_over >= 2;
    E->t_window = t;
    E->pace_total = total > recent ? total : recent;
  }
  if (!over) return CD_OK;
  if (foreseen)
    return cd_fail(err, CD_ELIMIT,
                   "the run would need about %.3g integrator steps, more than a hundred times max_steps = %zu (at "
                   "t = %.9g s the step is %.3g s): loosen rtol/atol, shorten t_end, check the drive (an exploding "
                   "speed?)", E->pace_total, d->max_steps, t, E->hstep);
  /* a value that works, if the pace so far holds: the steps taken times the
     run over the part done, with a margin */
  double want = (double)st->steps * (d->t_end - d->t0) / fmax(t - d->t0, 1e-300) * 1.5;
  return cd_fail(err, CD_ELIMIT,
                 "the run needed more than %zu integrator steps (max_steps): at t = %.9g s of its t_end = %.9g s "
                 "the step is %.3g s; raise max_steps (at the pace so far max_steps = %.0f would do), loosen "
                 "rtol/atol, or shorten t_end",
                 d->max_steps, t, d->t_end, E->hstep, want > 1e12 ? 1e12 : ceil(want / 1e3) * 1e3);
}

/* One step of GSL's from (*t, ya) into (yb, fb): free under its error
 * control (shorter where dense output capped it, *capped), fixed for rk4;
 * the step's span in ta, tb, hstep. */
static int take_step(engine *E, double *t, int *capped, cd_error *err) {
  const cd_engine_def *d = E->def;
  gsl_odeiv2_driver *drv = E->drv;
  int n = E->n;
  double t0 = *t, hnow = E->h;
  *capped = 0;
  if (!E->fixed && hnow > E->hcap) { hnow = E->hcap; *capped = 1; }
  if (!E->fixed && d->hmax > 0 && hnow > d->hmax) { hnow = d->hmax; *capped = 1; }
  memcpy(E->yb, E->ya, sizeof(double) * n);
  int gst;
  if (E->fixed) {
    double hh = hnow;
    if (t0 + hh >= d->t_end - 1e-9 * hh) hh = d->t_end - t0;
    gst = gsl_odeiv2_evolve_apply_fixed_step(drv->e, NULL, drv->s, &E->sys, t, hh, E->yb);
    if (gst == GSL_SUCCESS && hh == d->t_end - t0) *t = d->t_end;
  } else {
    gst = gsl_odeiv2_evolve_apply(drv->e, drv->c, drv->s, &E->sys, t, d->t_end, &hnow, E->yb);
  }
  if (gst != GSL_SUCCESS) {
    if (E->rhs_status) return model_failure(E, err, t0);
    return cd_fail(err, CD_EINTEGRATION,
                   "integration failed at t = %.9g s (%s; the step had shrunk to %.3g s): try a looser rtol or "
                   "atol, or method = \"msbdf\" for a stiff problem",
                   t0, gsl_strerror(gst), hnow);
  }
  E->ta = t0;
  E->tb = *t;
  E->hstep = *t - t0;
  E->hnow = hnow;
  if (!(E->hstep > 0.0))
    return cd_fail(err, CD_EINTEGRATION, "integration stalled at t = %.9g s: the step underflowed", t0);
  if (!E->fixed && E->hstep < E->hfloor && *t < d->t_end)
    return cd_fail(err, CD_EINTEGRATION,
                   "integration failed at t = %.9g s: the step shrank to %.3g s, below the engine's floor (state "
                   "y[0] = %.9g, y[1] = %.9g); the motion is too violent for rtol = %g, atol = %g: try a looser "
                   "rtol or atol, or method = \"msbdf\" for a stiff problem",
                   t0, E->hstep, E->yb[0], n > 1 ? E->yb[1] : 0.0, d->rtol, d->atol);
  if (drv->s->type->gives_exact_dydt_out) memcpy(E->fb, drv->e->dydt_out, sizeof(double) * n);
  else if (eval_rhs(E, *t, E->yb, E->fb)) return model_failure(E, err, *t);
  for (int k = 0; k < n; k++)
    if (!isfinite(E->yb[k]) || !isfinite(E->fb[k]))
      return cd_fail(err, CD_EINTEGRATION,
                     "integration failed at t = %.9g s: the motion diverged (a non-finite state); check the drive "
                     "and the masses", *t);
  /* the events at the end, while the model's last evaluation is there (the
     defect check moves it) */
  if (E->ne > 0) E->ode->events(*t, E->yb, E->fb, E->gb, E->ode->ctx);
  return CD_OK;
}

/* The step's interpolant (f' at its end, the quintic), and whether it is as
 * good as the step: *retake when it is not (the step is taken again from
 * its start, shorter). Also proposes the next step. */
static int dense_output(engine *E, int capped, int *retake, cd_engine_stats *st, cd_error *err) {
  const cd_engine_def *d = E->def;
  gsl_odeiv2_driver *drv = E->drv;
  int n = E->n;
  *retake = 0;
  if (!stage_rates(E)) {
    if (!E->pa_known && rate_of_rates(E, E->ta, E->ya, E->fa, E->hstep, E->pa, 1)) return model_failure(E, err, E->ta);
    if (rate_of_rates(E, E->tb, E->yb, E->fb, E->hstep, E->pb, 0)) return model_failure(E, err, E->tb);
  }
  interp_setup(E);
  if (E->fixed) return CD_OK;
  double ratio;
  if (interp_error(E, &ratio)) return model_failure(E, err, E->tb);
  /* the next step's cap from this step's estimate, or from the last
     accepted one's scaled to this step's length (error ~ h^6) where that
     says more: one estimate at a single point is noisy (on the paper's run
     a step 1.26 times its predecessor met 77 times its error), and the
     larger of two keeps a chance low one from letting the step grow into a
     rejection */
  double pred = ratio;
  if (E->prev_h > 0.0) {
    double q = E->hstep / E->prev_h, q6 = q * q * q;
    q6 *= q6;
    if (E->prev_ratio * q6 > pred) pred = E->prev_ratio * q6;
  }
  double grow = pred > 0 ? 0.8 * pow(pred, -1.0 / 6.0) : 5.0;
  if (!(grow <= 5.0)) grow = 5.0;
  if (grow < 0.2) grow = 0.2;
  E->hcap = E->hstep * grow;
  if (!(ratio <= 1.0)) {
    st->rejected++;
    E->h = E->hcap;
    /* GSL would take the last step's end rates as this step's start */
    st->rejected += drv->e->failed_steps;
    gsl_odeiv2_step_reset(drv->s);
    gsl_odeiv2_evolve_reset(drv->e);
    *retake = 1;
    return CD_OK;
  }
  E->prev_ratio = ratio;
  E->prev_h = E->hstep;
  if (E->multistep) {
    E->h = E->hnow;
    return CD_OK;
  }
  /* the next step GSL's error control would accept, from this step's error
     estimate, not GSL's proposal (which, after a step shortened for dense
     output, is 5x that short step: too much, or too little) */
  double r = 0.0;
  for (int k = 0; k < n; k++) {
    double D = d->atol + d->rtol * fabs(E->yb[k]);
    double q = fabs(drv->e->yerr[k]) / D;
    if (q > r) r = q;
  }
  double g = r > 0 ? 0.9 * pow(r, -1.0 / (E->order + 1.0)) : 10.0;
  if (!(g <= 10.0)) g = 10.0;
  if (g < 0.2) g = 0.2;
  double hfree = E->hstep * g;
  E->h = capped ? hfree : fmin(E->hnow, hfree);
  return CD_OK;
}

/* The event functions at a probe tj inside the step, into g: on the
 * interpolant, with the model's rates there (`exact`) or the interpolant's
 * derivative as the rates (no right-hand side). */
static int probe_events(engine *E, double tj, int exact, double *g, cd_error *err) {
  const cd_ode *ode = E->ode;
  if (ode->events_without_rates) {
    interp_for_events(E, tj, E->ys);
    ode->events(tj, E->ys, NULL, g, ode->ctx);
    return CD_OK;
  }
  interp(E, tj, E->ys, exact ? NULL : E->fs);
  if (exact && eval_rhs(E, tj, E->ys, E->fs)) return model_failure(E, err, tj);
  ode->events(tj, E->ys, E->fs, g, ode->ctx);
  return CD_OK;
}

/* The screen from rk8pd's stages (ode->rhs_events): event k at the step's
 * start, its end and the 12 stage states between (at t0 + c_i h, c_i from
 * 1/18 to 0.92, no gap wider than 0.28 h). The stage states are not on the
 * solution, but close: on the paper's run their event values stay within
 * 1.3e-3 of the event's spread over the step from its values on the
 * interpolant (rtol 1e-4 to 1e-10, 345 to 3492 steps). A step is clear when
 * every event keeps its sign at all 14 points and stays away from zero by a
 * twentieth of its spread there, forty times that error: a change of sign
 * and back between two of them would need a dip that steep, which the step
 * control (following the solution's own time scale) does not allow, as
 * between the quarter probes. */
static int stages_clear(const engine *E) {
  int ne = E->ne;
  for (int k = 0; k < ne; k++) {
    double ga = E->ga[k], gb = E->gb[k];
    if (!(ga != 0.0) || !(gb != 0.0) || (ga > 0.0) != (gb > 0.0)) return 0;
    double lo = fmin(ga, gb), hi = fmax(ga, gb);
    for (int m = 0; m < NSTAGE; m++) {
      double g = E->kg[(size_t)m * (size_t)ne + (size_t)k];
      if (g < lo) lo = g;
      if (g > hi) hi = g;
      if (!(g == g)) return 0;
    }
    double margin = 0.05 * (hi - lo);
    if (ga > 0.0 ? !(lo > margin) : !(hi < -margin)) return 0;
  }
  return 1;
}

/* Could an event change sign in this step? Its functions at the quarters,
 * read with the interpolant's derivative as the rates, and at both ends:
 * the scan proper (with the model's rates) runs only where one might. A
 * single change of sign is always seen (the ends are exact); a dip across
 * zero and back between probes only as deep as the interpolant's error in
 * the rates could be missed, as any dip between probes is. */
static int events_possible(engine *E, int restarted, cd_error *err, int *possible) {
  int ne = E->ne;
  *possible = 1;
  if (restarted) return CD_OK;
  if (E->kg && E->stages_ok) {
    *possible = stages_clear(E) ? 0 : 1;
    return CD_OK;
  }
  if (E->ode->events_without_rates) return CD_OK;
  const double *prev = E->ga;
  for (int j = 1; j <= 4; j++) {
    double *cur = j < 4 ? (j % 2 ? E->gs : E->gt) : E->gb;
    if (j < 4) {
      int status = probe_events(E, E->ta + 0.25 * j * E->hstep, 0, cur, err);
      if (status) return status;
    }
    for (int k = 0; k < ne; k++)
      if (prev[k] == 0.0 || crossing(E, k, prev[k], cur[k])) return CD_OK;
    prev = cur;
  }
  *possible = 0;
  return CD_OK;
}

/* The first change of sign in [tprev, tj] of any event (gp at tprev, gs at
 * tj), located on the interpolant: its event, direction and instant. */
static int first_crossing(engine *E, double tprev, double tj, int from_event, int *kbest, int *dbest,
                          double *tbest) {
  *kbest = -1;
  *dbest = 0;
  *tbest = HUGE_VAL;
  for (int k = 0; k < E->ne; k++) {
    double ga = E->gp[k], lo = tprev;
    if (from_event && k == E->skip_event && ga == 0.0) ga = side_after_event(E, k, tprev, tj, E->gs[k], &lo);
    int dir = crossing(E, k, ga, E->gs[k]);
    if (!dir) continue;
    double tk = locate_event(E, k, lo, tj);
    if (tk < *tbest) { *tbest = tk; *kbest = k; *dbest = dir; }
  }
  return *kbest >= 0;
}

/* Events in the step: the event functions at a quarter, half and three
 * quarters of it (on the interpolant) and at its end; the first change of
 * sign, in an event's direction, is located on the interpolant and handed
 * to the model. One it only records lets the scan go on from there; one that
 * restarts or stops the run is returned in *hit (its left limit in yl, fl,
 * the model's new state in ys). */
static int event_search(engine *E, int restarted, event_hit *hit, cd_engine_stats *st, cd_error *err) {
  const cd_ode *ode = E->ode;
  int n = E->n, ne = E->ne;
  hit->k = -1;
  hit->dir = 0;
  hit->t = HUGE_VAL;
  hit->action = CD_EVENT_CONTINUE;
  if (ne == 0) return CD_OK;
  int possible, status;
  if ((status = events_possible(E, restarted, err, &possible)) != CD_OK || !possible) return status;
  double t0 = E->ta, t = E->tb;
  memcpy(E->gp, E->ga, sizeof(double) * ne);
  double tprev = t0;
  int from_event = restarted;  /* the piece starts at an event instant */
  for (int j = 1; j <= 4;) {
    double tj = j < 4 ? t0 + 0.25 * j * E->hstep : t;
    if (j < 4) {
      if ((status = probe_events(E, tj, 1, E->gs, err)) != CD_OK) return status;
    } else {
      memcpy(E->gs, E->gb, sizeof(double) * ne);
    }
    int kbest, dbest;
    double tbest;
    if (!first_crossing(E, tprev, tj, from_event, &kbest, &dbest, &tbest)) {
      memcpy(E->gp, E->gs, sizeof(double) * ne);
      tprev = tj;
      from_event = 0;
      j++;
      continue;
    }
    if ((status = event_count_check(E, tbest, kbest, err)) != CD_OK) return status;
    st->events++;
    if (tbest == t) memcpy(E->yl, E->yb, sizeof(double) * n);
    else interp(E, tbest, E->yl, NULL);
    if (eval_rhs(E, tbest, E->yl, E->fl)) return model_failure(E, err, tbest);
    memcpy(E->ys, E->yl, sizeof(double) * n);
    int action = ode->on_event(kbest, dbest, tbest, E->ys, E->fl, ode->ctx);
    if (action < 0) return model_failure(E, err, tbest);
    if ((status = burst_check(E, tbest, kbest, action != CD_EVENT_CONTINUE, err)) != CD_OK) return status;
    if (action != CD_EVENT_CONTINUE) {
      *hit = (event_hit){kbest, dbest, tbest, action};
      return CD_OK;
    }
    /* recorded; scan on from it (its crossing is behind us) */
    ode->events(tbest, E->yl, E->fl, E->gp, ode->ctx);
    E->skip_event = kbest;
    E->skip_sign = dbest;
    from_event = 1;
    tprev = tbest;
  }
  return CD_OK;
}

/* The grid samples the step holds, before te (an event that stops or
 * restarts the run there). */
static int emit_samples(engine *E, double te, cd_engine_stats *st) {
  const cd_ode *ode = E->ode;
  const cd_engine_def *d = E->def;
  int n = E->n, status = CD_OK;
  double t = E->tb;
  size_t last = E->next;
  while (last < E->nsamp && sample_t(d, last, E->nsamp) <= t) last++;
  if (ode->points && ode->point_rates == 0) {
    /* gathered and handed over together: the interpolant read in place */
    size_t nb = 0;
    double h = E->hstep;
    while (E->next < last) {
      double ts = sample_t(d, E->next, E->nsamp);
      if (ts >= te) break;
      double *yy = E->ybuf + nb * (size_t)n;
      if (ts == t) {
        memcpy(yy, E->yb, sizeof(double) * n);
      } else {
        double u = (ts - E->ta) / h;
        if (u < 0.0) u = 0.0;
        if (u > 1.0) u = 1.0;
        const double *c = E->cf;
        for (int k = 0; k < n; k++, c += 6)
          yy[k] = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
      }
      E->tbuf[nb++] = ts;
      E->next++;
      if (nb == NBUF) {
        st->points += nb;
        if ((status = ode->points(nb, E->tbuf, E->ybuf, ode->ctx)) != CD_OK) return status;
        nb = 0;
      }
    }
    if (nb > 0) {
      st->points += nb;
      if ((status = ode->points(nb, E->tbuf, E->ybuf, ode->ctx)) != CD_OK) return status;
    }
  }
  while (E->next < last) {
    double ts = sample_t(d, E->next, E->nsamp);
    if (ts >= te) break;
    if (ts == t) {
      memcpy(E->yt, E->yb, sizeof(double) * n);
      memcpy(E->ft, E->fb, sizeof(double) * n);
    } else if (ode->point_rates == 2) {
      interp(E, ts, E->yt, NULL);
      if (eval_rhs(E, ts, E->yt, E->ft)) return CD_ECALLBACK;
    } else {
      interp(E, ts, E->yt, ode->point_rates ? E->ft : NULL);
    }
    if ((status = emit(E, ts, E->yt, E->ft, st)) != CD_OK) return status;
    E->next++;
  }
  return CD_OK;
}

/* The model switched at the event: its left limit, then (unless it stops)
 * the right one, where the integration starts afresh (*fresh). */
static int restart(engine *E, const event_hit *hit, double *t, int *fresh, cd_engine_stats *st, cd_error *err) {
  const cd_engine_def *d = E->def;
  int n = E->n, status;
  double te = hit->t;
  if ((status = emit(E, te, E->yl, E->fl, st)) != CD_OK) return status;
  while (E->next < E->nsamp && sample_t(d, E->next, E->nsamp) <= te) E->next++;
  *t = te;
  if (hit->action == CD_EVENT_STOP) return CD_OK;
  if (eval_rhs(E, te, E->ys, E->fs)) return model_failure(E, err, te);
  if ((status = emit(E, te, E->ys, E->fs, st)) != CD_OK) return status;
  memcpy(E->ya, E->ys, sizeof(double) * n);
  E->skip_event = hit->k;
  E->skip_sign = hit->dir;
  *fresh = 1;
  return CD_OK;
}

/* A (re)start at (t, ya): f, f' and the events there, the first sample,
 * the integrator's memory of the last step cleared. */
static int start_at(engine *E, double t, cd_engine_stats *st, cd_error *err) {
  const cd_ode *ode = E->ode;
  int status;
  if (eval_rhs(E, t, E->ya, E->fa)) return model_failure(E, err, t);
  /* rk8pd takes f' at the start from the step's stages; the others by
     differences, ahead of the restart (behind it the rates may be others) */
  E->pa_known = 0;
  E->prev_h = 0.0;   /* behind a restart the last step says nothing */
  if (!E->kring) {
    if (rate_of_rates(E, t, E->ya, E->fa, E->h, E->pa, 1)) return model_failure(E, err, t);
    E->pa_known = 1;
  }
  if (E->ne > 0) ode->events(t, E->ya, E->fa, E->ga, ode->ctx);
  if (E->next == 0) {
    if ((status = emit(E, t, E->ya, E->fa, st)) != CD_OK) return status;
    E->next = 1;
  }
  st->rejected += E->drv->e->failed_steps;
  gsl_odeiv2_driver_reset(E->drv);
  return CD_OK;
}

int cd_engine_run(const cd_ode *ode, const cd_engine_def *d, const double *y0, cd_engine_stats *st,
                  cd_error *err) {
  cd_init();
  memset(st, 0, sizeof *st);
  if (!(d->t_end > d->t0) || !(d->dt > 0.0))
    return cd_fail(err, CD_EINVAL, "the run needs t_end > t0 and a positive output spacing");
  engine E;
  int status = engine_open(&E, ode, d, err);
  if (status) {
    engine_close(&E);
    return status;
  }
  int n = E.n;
  double t = d->t0;
  memcpy(E.ya, y0, sizeof(double) * n);
  int restarted = 0, fresh = 1;
  while (status == CD_OK) {
    if (fresh) {
      if ((status = start_at(&E, t, st, err)) != CD_OK) break;
      fresh = 0;
    }
    if (t >= d->t_end) break;
    if (cd_interrupt_pending()) {
      status = cd_fail(err, CD_EINTERRUPTED, "interrupted at t = %g s", t);
      break;
    }
    if ((status = work_limit(&E, t, st, err)) != CD_OK) break;
    double t0 = t;
    int capped, retake;
    if ((status = take_step(&E, &t, &capped, err)) != CD_OK) break;
    if ((status = dense_output(&E, capped, &retake, st, err)) != CD_OK) break;
    if (retake) {
      t = t0;
      continue;
    }
    st->steps++;
    event_hit hit;
    if ((status = event_search(&E, restarted, &hit, st, err)) != CD_OK) break;
    if ((status = emit_samples(&E, hit.t, st)) != CD_OK) {
      if (status == CD_ECALLBACK) status = model_failure(&E, err, t);
      break;
    }
    if (ode->piece && (status = ode->piece(E.ta, E.hstep, hit.k >= 0 ? hit.t : t, E.cf, ode->piece_ctx)) != CD_OK) {
      status = status == CD_ELIMIT
                 ? cd_fail(err, status, "at t = %.9g s the run's history would take more than max_bytes: raise "
                           "max_bytes, or shorten t_end", t)
                 : cd_fail(err, status, "out of memory for the run's steps");
      break;
    }
    if (hit.k >= 0) {
      if ((status = restart(&E, &hit, &t, &fresh, st, err)) != CD_OK || hit.action == CD_EVENT_STOP) break;
      restarted = 1;
      continue;
    }
    restarted = 0;
    /* the end of this step starts the next */
    memcpy(E.ya, E.yb, sizeof(double) * n);
    memcpy(E.fa, E.fb, sizeof(double) * n);
    memcpy(E.pa, E.pb, sizeof(double) * n);
    E.pa_known = 1;
    if (E.ne > 0) memcpy(E.ga, E.gb, sizeof(double) * E.ne);
  }
  st->rhs_evals = E.evals;
  st->rejected += E.drv ? E.drv->e->failed_steps : 0;
  st->t_stop = t;
  engine_close(&E);
  return status;
}
