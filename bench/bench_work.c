/*
 * bench_work.c — work-precision of the run engine on the paper's model
 * against its fair C peer (issue 21, goal 1). The paper's train driven by
 * its motor (stall 10 N m, no-load 3200 rpm) from rest for 2 s:
 *   camdyn: cd_train_run, the history at its default sampling (t_end / 2000,
 *           as train:run gives a dynamic run from rest), the contact force
 *           as an event;
 *   peer:   GSL's rk8pd driver straight to T (gsl_odeiv2_driver_apply once),
 *           the same right-hand side (cd_train_alpha on the same cam), no
 *           samples, no events.
 * Over a dense grid of tolerances (rtol = atol = 10^(-k/6)) each side's error
 * |phi(T) - reference| (the peer at 1e-14), its time (the median of rounds of
 * repeated runs, the two sides alternating), steps, rejected steps and
 * right-hand-side evaluations; then at equal accuracy (1e-6 and 1e-8 rad) the
 * ratio of times, from the log-log curve of each side (interpolated between
 * its grid points) and from the cheapest grid setting that reaches it.
 *
 * Usage: bench_work [rounds]   (default 7)
 *        bench_work camdyn|peer TOL N   N runs of one side (for callgrind)
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cd_cam.h"
#include "cd_rigid.h"

#define MM 1e-3
#define RPM (CD_TWO_PI / 60.0)

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* ------------------------------------------------------------ the peer */

typedef struct peer {
  const cd_train *tr;
  double stall, no_load;
  size_t evals;
} peer;

static int peer_rhs(double t, const double y[], double f[], void *p) {
  (void)t;
  peer *q = p;
  q->evals++;
  f[0] = y[1];
  f[1] = cd_train_alpha(q->tr, y[0], y[1], q->stall * (1.0 - y[1] / q->no_load));
  return GSL_SUCCESS;
}

typedef struct result {
  double phi;
  size_t steps, rejected, evals;
} result;

static int peer_run(const cd_train *tr, const cd_run_def *r, double tol, result *out) {
  peer q = {tr, r->stall, r->no_load_speed, 0};
  gsl_odeiv2_system sys = {peer_rhs, NULL, 2, &q};
  gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, tol, tol);
  if (!d) return -1;
  double y[2] = {r->phi0, r->omega0}, t = 0.0;
  int st = gsl_odeiv2_driver_apply(d, &t, r->t_end, y);
  out->phi = y[0];
  out->steps = d->e->count;
  out->rejected = d->e->failed_steps;
  out->evals = q.evals;
  gsl_odeiv2_driver_free(d);
  return st == GSL_SUCCESS ? 0 : -1;
}

/* ------------------------------------------------------------ camdyn */

static int camdyn_run(const cd_train *tr, cd_run_def r, double tol, result *out) {
  r.rtol = r.atol = tol;
  cd_error err;
  cd_history *h = cd_train_run(tr, &r, &err);
  if (!h) return -1;
  double v[CD_NCHANNEL];
  cd_history_sample(h, cd_history_size(h) - 1, v);
  out->phi = v[CD_CH_PHI];
  const cd_history_stats *s = cd_history_stats_of(h);
  out->steps = s->steps;
  out->rejected = s->rejected;
  out->evals = s->rhs_evals;
  cd_history_destroy(h);
  return 0;
}

/* ------------------------------------------------------------ the bench */

enum { NTOL = 61, MAXR = 25 };

typedef struct point {
  double tol, err, time;
  result res;
} point;

/* Time a side at each grid point: the median of `rounds` rounds of enough
 * runs to last about 20 ms, the two sides alternating within each round. */
static void measure(const cd_train *tr, const cd_run_def *r, const double *tols, int ntol, int rounds, point *cd,
                    point *pe, double ref) {
  for (int k = 0; k < ntol; k++) {
    double tc[MAXR], tp[MAXR];
    result rc, rp;
    if (camdyn_run(tr, *r, tols[k], &rc) || peer_run(tr, r, tols[k], &rp)) {
      cd[k].time = pe[k].time = NAN;
      continue;
    }
    double t0 = now();
    int reps = 0;
    do {
      camdyn_run(tr, *r, tols[k], &rc);
      reps++;
    } while (now() - t0 < 0.02);
    for (int q = 0; q < rounds; q++) {
      double a = now();
      for (int i = 0; i < reps; i++) camdyn_run(tr, *r, tols[k], &rc);
      double b = now();
      for (int i = 0; i < reps; i++) peer_run(tr, r, tols[k], &rp);
      double c = now();
      tc[q] = (b - a) / reps;
      tp[q] = (c - b) / reps;
    }
    qsort(tc, (size_t)rounds, sizeof(double), cmp);
    qsort(tp, (size_t)rounds, sizeof(double), cmp);
    cd[k] = (point){tols[k], fabs(rc.phi - ref), tc[rounds / 2], rc};
    pe[k] = (point){tols[k], fabs(rp.phi - ref), tp[rounds / 2], rp};
  }
}

/* The time a side needs for error e: along its curve, the first pair of
 * neighbouring grid points (from loose to tight) that brackets e,
 * interpolated in log-log. NaN when no point reaches it. */
static double time_at(const point *p, int n, double e) {
  for (int k = 1; k < n; k++) {
    double e0 = p[k - 1].err, e1 = p[k].err;
    if (!(e0 > e && e1 <= e)) continue;
    if (!(e1 > 0)) return p[k].time;
    double s = (log(e) - log(e0)) / (log(e1) - log(e0));
    return exp(log(p[k - 1].time) + s * (log(p[k].time) - log(p[k - 1].time)));
  }
  return NAN;
}

/* The same for the right-hand-side evaluations (free of the machine's noise). */
static double evals_at(const point *p, int n, double e) {
  for (int k = 1; k < n; k++) {
    double e0 = p[k - 1].err, e1 = p[k].err;
    if (!(e0 > e && e1 <= e)) continue;
    double v0 = (double)p[k - 1].res.evals, v1 = (double)p[k].res.evals;
    if (!(e1 > 0)) return v1;
    double s = (log(e) - log(e0)) / (log(e1) - log(e0));
    return exp(log(v0) + s * (log(v1) - log(v0)));
  }
  return NAN;
}

/* The cheapest grid setting whose error is within e (its index), or -1. */
static int cheapest(const point *p, int n, double e) {
  int best = -1;
  for (int k = 0; k < n; k++)
    if (p[k].err <= e && (best < 0 || p[k].time < p[best].time)) best = k;
  return best;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  cd_cam *cam = cd_cam_eccentric_create(20 * MM, 5 * MM, &f, NULL);
  cd_train_def d = cd_train_def_default();
  d.cam = cam;
  d.cam_inertia = 1e-3;
  d.tappet_mass = 0.08;
  d.rocker_inertia = 4e-5;
  d.l1 = 30 * MM;
  d.l2 = 45 * MM;
  d.valve_mass = 0.1;
  d.stiffness = 30e3;
  d.preload = 8 * MM;
  cd_error err;
  cd_train *tr = cd_train_create(&d, &err);
  if (!tr) {
    fprintf(stderr, "bench_work: %s\n", err.msg);
    return 1;
  }
  cd_run_def r = cd_run_def_default();
  r.drive = CD_DRIVE_MOTOR;
  r.stall = 10.0;
  r.no_load_speed = 3200 * RPM;
  r.omega0 = 0.0;
  r.t_end = 2.0;
  r.step = r.t_end / 2000.0;   /* train:run's default for a dynamic run from rest */

  if (argc == 4) {
    double tol = atof(argv[2]);
    int n = atoi(argv[3]);
    result res;
    for (int i = 0; i < n; i++)
      if ((strcmp(argv[1], "peer") == 0 ? peer_run(tr, &r, tol, &res) : camdyn_run(tr, r, tol, &res))) return 1;
    printf("%s tol %g: phi(T) = %.15g, %zu steps, %zu rejected, %zu evaluations\n", argv[1], tol, res.phi,
           res.steps, res.rejected, res.evals);
    return 0;
  }
  if (argc == 2 && strcmp(argv[1], "evals") == 0) {
    /* the work-precision in evaluations only (no timing): quick, and free of
       the machine's noise */
    result refq;
    if (peer_run(tr, &r, 1e-14, &refq)) return 1;
    point cq[NTOL], pq[NTOL];
    for (int k = 0; k < NTOL; k++) {
      double tol = pow(10.0, -(18 + k) / 6.0);
      result rc, rp;
      if (camdyn_run(tr, r, tol, &rc) || peer_run(tr, &r, tol, &rp)) return 1;
      cq[k] = (point){tol, fabs(rc.phi - refq.phi), 1.0, rc};
      pq[k] = (point){tol, fabs(rp.phi - refq.phi), 1.0, rp};
    }
    for (double e = 1e-4; e >= 1e-10 * 0.99; e /= 10)
      printf("  %.0e: evaluations %7.0f / %7.0f = %5.2fx\n", e, evals_at(cq, NTOL, e), evals_at(pq, NTOL, e),
             evals_at(cq, NTOL, e) / evals_at(pq, NTOL, e));
    /* the curves, for bench/work_figure.sh: "curve tol error evaluations steps rejected" */
    for (int k = 0; k < NTOL; k++) {
      printf("curve camdyn %.6e %.6e %zu %zu %zu\n", cq[k].tol, cq[k].err, cq[k].res.evals, cq[k].res.steps,
             cq[k].res.rejected);
      printf("curve gsl %.6e %.6e %zu %zu %zu\n", pq[k].tol, pq[k].err, pq[k].res.evals, pq[k].res.steps,
             pq[k].res.rejected);
    }
    return 0;
  }
  int rounds = argc > 1 ? atoi(argv[1]) : 7;
  if (rounds < 1) rounds = 1;
  if (rounds > MAXR) rounds = MAXR;
  result refr;
  if (peer_run(tr, &r, 1e-14, &refr)) return 1;
  double tols[NTOL];
  for (int k = 0; k < NTOL; k++) tols[k] = pow(10.0, -(18 + k) / 6.0);   /* 1e-3 ... 1e-13 */
  point cd[NTOL], pe[NTOL];
  measure(tr, &r, tols, NTOL, rounds, cd, pe, refr.phi);

  printf("the paper's train, motor from rest, 2 s; camdyn with its 2001 samples, the peer GSL rk8pd straight to T\n");
  printf("reference phi(2 s) = %.12f rad (the peer at 1e-14); times: medians of %d rounds\n\n", refr.phi, rounds);
  printf("%9s | %9s %9s %6s %5s %7s | %9s %9s %6s %5s %7s | %6s\n", "tol", "cd error", "cd us", "steps", "rej",
         "evals", "gsl error", "gsl us", "steps", "rej", "evals", "ratio");
  for (int k = 0; k < NTOL; k++)
    printf("%9.2e | %9.2e %9.1f %6zu %5zu %7zu | %9.2e %9.1f %6zu %5zu %7zu | %6.2f\n", tols[k], cd[k].err,
           cd[k].time * 1e6, cd[k].res.steps, cd[k].res.rejected, cd[k].res.evals, pe[k].err, pe[k].time * 1e6,
           pe[k].res.steps, pe[k].res.rejected, pe[k].res.evals, cd[k].time / pe[k].time);
  printf("\nat equal accuracy (error in rad):\n");
  for (double e = 1e-4; e >= 1e-10 * 0.99; e /= 10) {
    double tc = time_at(cd, NTOL, e), tp = time_at(pe, NTOL, e);
    int kc = cheapest(cd, NTOL, e), kp = cheapest(pe, NTOL, e);
    double vc = evals_at(cd, NTOL, e), vp = evals_at(pe, NTOL, e);
    printf("  %.0e: evaluations %7.0f / %7.0f = %5.2fx; time (curves) %8.1f us / %8.1f us = %5.2fx", e, vc, vp,
           vc / vp, tc * 1e6, tp * 1e6, tc / tp);
    if (kc >= 0 && kp >= 0)
      printf("   cheapest settings %8.1f us (tol %.2e, %zu evals) / %8.1f us (tol %.2e, %zu evals) = %5.2fx",
             cd[kc].time * 1e6, cd[kc].tol, cd[kc].res.evals, pe[kp].time * 1e6, pe[kp].tol, pe[kp].res.evals,
             cd[kc].time / pe[kp].time);
    printf("\n");
  }
  printf("(goal: camdyn <= 1.0x at 1e-6 and 1e-8)\n");
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
  return 0;
}
