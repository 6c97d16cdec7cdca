/*
 * bench_compliant.c — the hand-written C reference for bench_compliant.lua:
 * the compliant valve train of cd_compliant.c (tappet side x1 on the cam,
 * valve side x2 on the link and the seat, a spring of n interior masses)
 * written out directly against GSL, the way a careful engineer would write it
 * without camdyn:
 *
 *   driver  TOL : gsl_odeiv2_driver_apply (rk8pd) to each output sample; the
 *                 contacts are kinks of the right-hand side, which the error
 *                 control steps through by shrinking the step;
 *   free    TOL : the fair peer of ct:run (issue 21): rk8pd's own steps to
 *                 t_end, never stopped at a sample, each contact held closed
 *                 or open between its switches as camdyn holds it (the law's
 *                 smooth continuation while closed), each switch located by
 *                 Brent's method on re-integrated partial steps and the
 *                 integration restarted there; only the end state is kept
 *                 (the error printed is then the end's, |x1|, |x2| against
 *                 REF's last line);
 *   events  TOL : gsl_odeiv2_evolve_apply (rk8pd) free steps clipped at the
 *                 samples; after each step the contacts' indicators (the same
 *                 as cd_compliant.c's: force over stiffness while pressing,
 *                 the gap while open) are checked, a sign change is located
 *                 by Brent's method on re-integrated partial steps, and the
 *                 integration restarts there.
 *
 * The same equations as cd_compliant.c for a run at prescribed cam speed on
 * the paper's eccentric disc with a flat follower (y = e (1 - cos phi)), no
 * gas force, no coil bind, every contact a dashpot clamped so it never pulls
 * (Hunt-Crossley needs the impact speed, which only the event mode knows).
 * The rest state at phi0 = 0: the chain's sag in closed form and Newton on
 * the tappet's and the valve's balance.
 *
 * usage: bench_compliant PARAMS MODE TOL REPEATS [REF [OUT]]
 *   PARAMS  "name value" lines (bench_compliant.lua writes them from
 *           ct:terms(), so both sides use the same numbers)
 *   REF     "t x1 x2" lines at the samples: the error printed is the largest
 *           |x1 - x1ref|, |x2 - x2ref| over the samples, m ("-": none)
 *   OUT     where to write this run's samples in that format
 * Prints: best CPU time of REPEATS (s), steps, rejected steps, rhs evaluations,
 * events, error.
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { MAXN = 100 };

typedef struct model {
  int n;                       /* interior spring masses */
  double m1, m2, me, kr;       /* kg, kg, kg, l2/l1 */
  double ks, cs;               /* a chain segment: N/m, N s/m */
  double kc, ec, cc;           /* cam contact: N/m^e, exponent, N s/m */
  double kl, el, cl, lash;     /* link */
  double kz, ez, cz;           /* seat */
  double g, G3, G5, b;         /* gravity, weights, preload */
  double ecc, w, phi0;         /* cam eccentricity m, speed rad/s, start rad */
  double t_end, dt;            /* s */
  size_t evals;
  int held;                    /* free mode: the contacts held closed (bit k) between their switches */
  int use_held;                /* 1: forces from the held contacts (free mode) */
} model;

/* d^e, d > 0: linear and Hertz's point contact without pow, as camdyn. */
static double power(double d, double e) { return e == 1.0 ? d : e == 1.5 ? d * sqrt(d) : pow(d, e); }

/* A contact of penetration d closing at rate dd: k d^e + c dd, never pulling. */
static double force(double k, double e, double c, double d, double dd) {
  if (!(d > 0.0)) return 0.0;
  double F = k * power(d, e) + c * dd;
  return F > 0.0 ? F : 0.0;
}

/* Contact k as the free mode holds it: closed, the law's smooth continuation
 * k sign(d) |d|^e + c dd (it may pull past the instant it lets go, which is
 * a located switch); open, nothing: no step straddles a kink, as camdyn's. */
static double held_force(const model *M, int k, double kk, double e, double c, double d, double dd) {
  if (!((M->held >> k) & 1)) return 0.0;
  return kk * (d > 0.0 ? power(d, e) : -power(-d, e)) + c * dd;
}

/* Positive while the contact presses (force / k), the gap (< 0) while open. */
static double indicator(double k, double e, double c, double d, double dd) {
  if (!(d > 0.0)) return d;
  return power(d, e) + c / k * dd;
}

/* State: x1, x2, s_1..s_n, then the velocities v1, v2, u_1..u_n. */
static int rhs(double t, const double Y[], double F[], void *p) {
  model *M = p;
  M->evals++;
  int n = M->n, nq = n + 2;
  double phi = M->phi0 + M->w * t;
  double sn = sin(phi), cs = cos(phi);
  double y = M->ecc * (1.0 - cs), y1 = M->ecc * sn;
  double x1 = Y[0], x2 = Y[1], v1 = Y[nq], v2 = Y[nq + 1];
  const double *s = Y + 2, *u = Y + nq + 2;
  double Fc, Fl, Fs;
  if (M->use_held) {
    Fc = held_force(M, 0, M->kc, M->ec, M->cc, y - x1, y1 * M->w - v1);
    Fl = held_force(M, 1, M->kl, M->el, M->cl, M->kr * x1 - x2 - M->lash, M->kr * v1 - v2);
    Fs = held_force(M, 2, M->kz, M->ez, M->cz, -x2, -v2);
  } else {
    Fc = force(M->kc, M->ec, M->cc, y - x1, y1 * M->w - v1);
    Fl = force(M->kl, M->el, M->cl, M->kr * x1 - x2 - M->lash, M->kr * v1 - v2);
    Fs = force(M->kz, M->ez, M->cz, -x2, -v2);
  }
  double b1 = M->b / (n + 1);
  double Fsp = M->ks * (b1 + x2 - s[0]) + M->cs * (v2 - u[0]);
  for (int k = 0; k < nq; k++) F[k] = Y[nq + k];
  F[nq] = (Fc - M->kr * Fl - M->G3) / M->m1;
  F[nq + 1] = (Fl + Fs - Fsp + M->G5) / M->m2;
  for (int i = 0; i < n; i++) {
    double sp = i == 0 ? x2 : s[i - 1], up = i == 0 ? v2 : u[i - 1];
    double sx = i + 1 < n ? s[i + 1] : 0.0, ux = i + 1 < n ? u[i + 1] : 0.0;
    F[nq + 2 + i] = (M->ks * (sp - 2.0 * s[i] + sx) + M->cs * (up - 2.0 * u[i] + ux)) / M->me + M->g;
  }
  return GSL_SUCCESS;
}

static void indicators(const model *M, double t, const double *Y, double g[3]) {
  int nq = M->n + 2;
  double phi = M->phi0 + M->w * t;
  double y = M->ecc * (1.0 - cos(phi)), y1 = M->ecc * sin(phi);
  g[0] = indicator(M->kc, M->ec, M->cc, y - Y[0], y1 * M->w - Y[nq]);
  g[1] = indicator(M->kl, M->el, M->cl, M->kr * Y[0] - Y[1] - M->lash, M->kr * Y[nq] - Y[nq + 1]);
  g[2] = indicator(M->kz, M->ez, M->cz, -Y[1], -Y[nq + 1]);
}

/* At rest at phi0 = 0 (no lift, no cam velocity): the chain hangs between
 * the retainer and its base, s_i = x2 (1 - i/(n+1)) + me g i (n+1-i) / (2 ks);
 * x1 and x2 by Newton on the tappet's and the valve's balance. */
static void rest(model *M, double *Y) {
  int n = M->n, nq = n + 2, dim = 2 * nq;
  memset(Y, 0, sizeof(double) * dim);
  double x[2] = {-pow(M->G3 / M->kc, 1.0 / M->ec), -pow((M->ks / (n + 1) * M->b - M->G5) / M->kz, 1.0 / M->ez)};
  double F[2 * (MAXN + 2)];
  for (int it = 0; it < 100; it++) {
    double r[2] = {0.0, 0.0}, J[2][2];
    for (int j = -1; j < 2; j++) {
      double xx[2] = {x[0], x[1]}, hj = 0.0;
      if (j >= 0) {
        hj = 1e-7 * fmax(fabs(x[j]), 1e-9);
        xx[j] += hj;
      }
      Y[0] = xx[0];
      Y[1] = xx[1];
      for (int i = 1; i <= n; i++)
        Y[1 + i] = xx[1] * (1.0 - (double)i / (n + 1)) + M->me * M->g * i * (n + 1 - i) / (2.0 * M->ks);
      rhs(0.0, Y, F, M);
      double q0 = F[nq] * M->m1, q1 = F[nq + 1] * M->m2;
      if (j < 0) {
        r[0] = q0;
        r[1] = q1;
      } else {
        J[0][j] = (q0 - r[0]) / hj;
        J[1][j] = (q1 - r[1]) / hj;
      }
    }
    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    double d0 = (r[0] * J[1][1] - r[1] * J[0][1]) / det, d1 = (J[0][0] * r[1] - J[1][0] * r[0]) / det;
    x[0] -= d0;
    x[1] -= d1;
    if (fabs(d0) + fabs(d1) < 1e-17) break;
  }
  Y[0] = x[0];
  Y[1] = x[1];
  for (int i = 1; i <= n; i++)
    Y[1 + i] = x[1] * (1.0 - (double)i / (n + 1)) + M->me * M->g * i * (n + 1 - i) / (2.0 * M->ks);
}

/* ------------------------------------------------------------ event mode */

typedef struct probe {
  model *M;
  gsl_odeiv2_step *s;
  gsl_odeiv2_system *sys;
  double t0;
  const double *y0;
  double *y, *yerr;
  int k;
} probe;

/* Contact k's indicator at t, by one step from the start of the step that
 * crossed it. */
static double probe_at(double t, void *p) {
  probe *q = p;
  int dim = 2 * (q->M->n + 2);
  memcpy(q->y, q->y0, sizeof(double) * dim);
  gsl_odeiv2_step_reset(q->s);
  if (t > q->t0) gsl_odeiv2_step_apply(q->s, q->t0, t - q->t0, q->y, q->yerr, NULL, NULL, q->sys);
  double g[3];
  indicators(q->M, t, q->y, g);
  return g[q->k];
}

/* The side an indicator is on; exactly 0 (at a located switch) stays where it was. */
static int sign_of(double g, int before) { return g > 0.0 ? 1 : g < 0.0 ? -1 : before; }

/* ------------------------------------------------------------ runs */

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef struct result {
  size_t steps, rejected, evals, events;
} result;

/* One run into S (nsamp x dim values). */
static result run_once(model *M, int events, double tol, size_t nsamp, double *S) {
  int dim = 2 * (M->n + 2);
  result R = {0, 0, 0, 0};
  M->evals = 0;
  double Y[2 * (MAXN + 2)], t = 0.0;
  rest(M, Y);
  memcpy(S, Y, sizeof(double) * dim);
  gsl_odeiv2_system sys = {rhs, NULL, (size_t)dim, M};
  double h = 0.1 * M->dt;
#define TIME_OF(i) ((i) + 1 == nsamp ? M->t_end : (double)(i) * M->dt)
  M->use_held = 0;
  if (events == 2) {
    /* free: rk8pd's own steps to t_end, never stopped at a sample; each
       contact held closed or open between its switches (camdyn's law); after
       each step a change of an indicator's sign is located by Brent's method
       on re-integrated partial steps and the integration restarts there with
       the contact switched. Only the end state is kept (its error is the
       measure): a fair peer of ct:run, which also fills 0.5 deg samples. */
    gsl_odeiv2_step *s = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    gsl_odeiv2_step *ps = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    gsl_odeiv2_control *c = gsl_odeiv2_control_y_new(tol, tol);
    gsl_odeiv2_evolve *e = gsl_odeiv2_evolve_alloc(dim);
    gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    double Y0[2 * (MAXN + 2)], Yp[2 * (MAXN + 2)], Yerr[2 * (MAXN + 2)], g[3];
    indicators(M, t, Y, g);
    M->held = 0;
    for (int k = 0; k < 3; k++) M->held |= (g[k] > 0.0) << k;
    M->use_held = 1;
    while (t < M->t_end) {
      double ta = t;
      memcpy(Y0, Y, sizeof(double) * dim);
      if (gsl_odeiv2_evolve_apply(e, c, s, &sys, &t, M->t_end, &h, Y) != GSL_SUCCESS) {
        fprintf(stderr, "bench_compliant: evolve failed at t = %g\n", t);
        exit(1);
      }
      indicators(M, t, Y, g);
      int first = -1;
      double tfirst = t;
      for (int k = 0; k < 3; k++) {
        int closed = (M->held >> k) & 1;
        if ((g[k] > 0.0) == closed) continue;
        probe q = {M, ps, &sys, ta, Y0, Yp, Yerr, k};
        gsl_function fn = {probe_at, &q};
        double lo = ta, hi = t;
        if (gsl_root_fsolver_set(rs, &fn, lo, hi) == GSL_SUCCESS) {
          for (int it = 0; it < 100; it++) {
            if (gsl_root_fsolver_iterate(rs) != GSL_SUCCESS) break;
            lo = gsl_root_fsolver_x_lower(rs);
            hi = gsl_root_fsolver_x_upper(rs);
            if (gsl_root_test_interval(lo, hi, 1e-15, 4.0 * 2.2e-16) == GSL_SUCCESS) break;
          }
        }
        if (hi < tfirst || first < 0) {
          tfirst = hi;
          first = k;
        }
      }
      if (first >= 0) {
        R.events++;
        probe q = {M, ps, &sys, ta, Y0, Yp, Yerr, first};
        probe_at(tfirst, &q);
        memcpy(Y, Yp, sizeof(double) * dim);
        t = tfirst;
        M->held ^= 1 << first;
        R.steps += e->count - e->failed_steps;
        R.rejected += e->failed_steps;
        gsl_odeiv2_evolve_reset(e);
        gsl_odeiv2_step_reset(s);
      }
    }
    memcpy(S + (nsamp - 1) * dim, Y, sizeof(double) * dim);
    R.steps += e->count - e->failed_steps;
    R.rejected += e->failed_steps;
    gsl_root_fsolver_free(rs);
    gsl_odeiv2_evolve_free(e);
    gsl_odeiv2_control_free(c);
    gsl_odeiv2_step_free(ps);
    gsl_odeiv2_step_free(s);
    M->use_held = 0;
  } else if (!events) {
    gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, h, tol, tol);
    for (size_t i = 1; i < nsamp; i++) {
      if (gsl_odeiv2_driver_apply(d, &t, TIME_OF(i), Y) != GSL_SUCCESS) {
        fprintf(stderr, "bench_compliant: driver failed at t = %g\n", t);
        exit(1);
      }
      memcpy(S + i * dim, Y, sizeof(double) * dim);
    }
    R.steps = d->e->count - d->e->failed_steps;
    R.rejected = d->e->failed_steps;
    gsl_odeiv2_driver_free(d);
  } else {
    gsl_odeiv2_step *s = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    gsl_odeiv2_step *ps = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, dim);
    gsl_odeiv2_control *c = gsl_odeiv2_control_y_new(tol, tol);
    gsl_odeiv2_evolve *e = gsl_odeiv2_evolve_alloc(dim);
    gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    double Y0[2 * (MAXN + 2)], Yp[2 * (MAXN + 2)], Yerr[2 * (MAXN + 2)], g[3];
    int side[3];
    indicators(M, t, Y, g);
    for (int k = 0; k < 3; k++) side[k] = g[k] > 0.0 ? 1 : -1;
    for (size_t i = 1; i < nsamp; i++) {
      double t1 = TIME_OF(i);
      while (t < t1) {
        double ta = t;
        memcpy(Y0, Y, sizeof(double) * dim);
        if (gsl_odeiv2_evolve_apply(e, c, s, &sys, &t, t1, &h, Y) != GSL_SUCCESS) {
          fprintf(stderr, "bench_compliant: evolve failed at t = %g\n", t);
          exit(1);
        }
        indicators(M, t, Y, g);
        int first = -1;
        double tfirst = t;
        for (int k = 0; k < 3; k++) {
          if (sign_of(g[k], side[k]) == side[k]) continue;
          /* contact k switched inside [ta, t]: where? */
          probe q = {M, ps, &sys, ta, Y0, Yp, Yerr, k};
          gsl_function fn = {probe_at, &q};
          double lo = ta, hi = t;
          if (gsl_root_fsolver_set(rs, &fn, lo, hi) == GSL_SUCCESS) {
            for (int it = 0; it < 100; it++) {
              if (gsl_root_fsolver_iterate(rs) != GSL_SUCCESS) break;
              lo = gsl_root_fsolver_x_lower(rs);
              hi = gsl_root_fsolver_x_upper(rs);
              if (gsl_root_test_interval(lo, hi, 1e-15, 4.0 * 2.2e-16) == GSL_SUCCESS) break;
            }
          }
          if (hi < tfirst || first < 0) {
            tfirst = hi;
            first = k;
          }
        }
        if (first >= 0) {
          /* restart just across the first switch */
          R.events++;
          probe q = {M, ps, &sys, ta, Y0, Yp, Yerr, first};
          probe_at(tfirst, &q);
          memcpy(Y, Yp, sizeof(double) * dim);
          t = tfirst;
          side[first] = -side[first];
          R.steps += e->count - e->failed_steps;   /* the reset clears GSL's counts */
          R.rejected += e->failed_steps;
          gsl_odeiv2_evolve_reset(e);
          gsl_odeiv2_step_reset(s);
        }
      }
      memcpy(S + i * dim, Y, sizeof(double) * dim);
    }
    R.steps += e->count - e->failed_steps;
    R.rejected += e->failed_steps;
    gsl_root_fsolver_free(rs);
    gsl_odeiv2_evolve_free(e);
    gsl_odeiv2_control_free(c);
    gsl_odeiv2_step_free(ps);
    gsl_odeiv2_step_free(s);
  }
#undef TIME_OF
  R.evals = M->evals;
  return R;
}

static int read_params(const char *path, model *M) {
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  char name[64];
  double v;
  int count = 0;
  struct { const char *name; double *p; } fields[] = {
    {"m1", &M->m1}, {"m2", &M->m2}, {"me", &M->me}, {"ratio", &M->kr}, {"kseg", &M->ks}, {"cseg", &M->cs},
    {"kc", &M->kc}, {"ec", &M->ec}, {"cc", &M->cc}, {"kl", &M->kl}, {"el", &M->el}, {"cl", &M->cl},
    {"lash", &M->lash}, {"kz", &M->kz}, {"ez", &M->ez}, {"cz", &M->cz}, {"g", &M->g}, {"G3", &M->G3},
    {"G5", &M->G5}, {"b", &M->b}, {"ecc", &M->ecc}, {"w", &M->w}, {"phi0", &M->phi0}, {"t_end", &M->t_end},
    {"dt", &M->dt},
  };
  while (fscanf(f, "%63s %lf", name, &v) == 2) {
    if (strcmp(name, "n") == 0) {
      M->n = (int)v;
      count++;
      continue;
    }
    for (size_t k = 0; k < sizeof fields / sizeof fields[0]; k++)
      if (strcmp(name, fields[k].name) == 0) {
        *fields[k].p = v;
        count++;
      }
  }
  fclose(f);
  return count == (int)(sizeof fields / sizeof fields[0]) + 1 && M->n >= 1 && M->n <= MAXN;
}

int main(int argc, char **argv) {
  if (argc < 5) {
    fprintf(stderr, "usage: bench_compliant PARAMS driver|events|free TOL REPEATS [REF|- [OUT]]\n");
    return 2;
  }
  model M;
  memset(&M, 0, sizeof M);
  if (!read_params(argv[1], &M)) {
    fprintf(stderr, "bench_compliant: cannot read every parameter from %s\n", argv[1]);
    return 2;
  }
  int events = strcmp(argv[2], "free") == 0 ? 2 : strcmp(argv[2], "events") == 0;
  double tol = atof(argv[3]);
  int reps = atoi(argv[4]);
  gsl_set_error_handler_off();
  /* samples at 0, dt, 2 dt, ... and t_end itself, as camdyn's histories */
  size_t m = (size_t)floor(M.t_end / M.dt * (1 + 1e-12));
  size_t nsamp = (M.t_end - m * M.dt > 1e-9 * M.dt) ? m + 2 : m + 1;
  int dim = 2 * (M.n + 2);
  double best = HUGE_VAL;
  result R = {0, 0, 0, 0};
  double *S = NULL;
  for (int r = 0; r < reps; r++) {
    double t0 = cpu_now();
    /* the samples' storage is part of a run, as a history's is */
    free(S);
    S = malloc(nsamp * dim * sizeof *S);
    R = run_once(&M, events, tol, nsamp, S);
    double el = cpu_now() - t0;
    if (el < best) best = el;
  }
  double err = NAN;
  if (argc > 5 && strcmp(argv[5], "-") != 0) {
    FILE *f = fopen(argv[5], "r");
    if (!f) {
      fprintf(stderr, "bench_compliant: cannot read %s\n", argv[5]);
      return 2;
    }
    double t, a, b;
    size_t i = 0;
    err = 0.0;
    while (fscanf(f, "%lf %lf %lf", &t, &a, &b) == 3 && i < nsamp) {
      /* the free mode keeps the end state alone */
      if (events != 2 || i + 1 == nsamp) err = fmax(err, fmax(fabs(S[i * dim] - a), fabs(S[i * dim + 1] - b)));
      i++;
    }
    fclose(f);
    if (i != nsamp) {
      fprintf(stderr, "bench_compliant: %s has %zu samples, the run %zu\n", argv[5], i, nsamp);
      return 2;
    }
  }
  if (argc > 6) {
    FILE *f = fopen(argv[6], "w");
    for (size_t i = 0; f && i < nsamp; i++)
      fprintf(f, "%.17g %.17g %.17g\n", i + 1 == nsamp ? M.t_end : (double)i * M.dt, S[i * dim], S[i * dim + 1]);
    if (f) fclose(f);
  }
  printf("%.9g %zu %zu %zu %zu %.6g\n", best, R.steps, R.rejected, R.evals, R.events, err);
  free(S);
  return 0;
}
