/*
 * bench_engine.c — the run engine against the loop it replaced. The paper's
 * motor-driven run (stall 10 N m, no-load 3200 rpm, from 3000 rpm, two
 * revolutions = 0.04 s, a sample every 0.5 degrees: 1441 samples) is run
 *   old:    one gsl_odeiv2_driver_apply per output sample, storing t, phi,
 *           omega, alpha and the torque (5 doubles a sample), as
 *           src/kernel/cd_train.c did up to commit 0dae89c;
 *   engine: cd_train_run (free adaptive steps, dense output, the contact
 *           force as an event).
 * Prints the steps of each, the best time of repeated runs, and the ratios
 * (issue 10's goal: at least 5x fewer steps and 5x less time).
 *
 * Usage: bench_engine [repeats]   (default 2000; 1 under callgrind)
 *        bench_engine old|engine N  one side only, N runs (for callgrind)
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

/* ------------------------------------------------------------ the old loop */

typedef struct old_ctx {
  const cd_train *tr;
  const cd_run_def *run;
  size_t evals;
} old_ctx;

static double motor(const cd_run_def *r, double omega) { return r->stall * (1.0 - omega / r->no_load_speed); }

/* As the old rhs: the motor torque, then phi'' from the equation of motion
 * (one evaluation of the cam). */
static int old_rhs(double t, const double y[], double f[], void *p) {
  (void)t;
  old_ctx *c = p;
  c->evals++;
  f[0] = y[1];
  f[1] = cd_train_alpha(c->tr, y[0], y[1], motor(c->run, y[1]));
  return GSL_SUCCESS;
}

/* The old forward_state: alpha and the contact force at a sample from one
 * evaluation of the cam (the small-angle rocker, no gas table). */
static void old_forward_state(const cd_train *tr, double phi, double omega, double M, double *alpha, double *N) {
  const cd_train_def *d = cd_train_get_def(tr);
  cd_train_terms T = cd_train_get_terms(tr);
  double y[4];
  cd_cam_eval(d->cam, phi, y);
  double z = T.ratio * y[0];
  double L = T.G3 - T.ratio * (T.G5 - d->stiffness * (z + d->preload) - d->gas_force);
  double J = T.A + T.B * y[1] * y[1];
  double a = (M - y[1] * L - T.B * y[1] * y[2] * omega * omega) / J;
  *alpha = a;
  *N = T.B * (y[2] * omega * omega + y[1] * a) + L;
}

typedef struct old_history {
  size_t n;
  double *t, *phi, *omega, *alpha, *torque;
  size_t steps;
  size_t evals;
  size_t first_loss;
} old_history;

/* The loop of 0dae89c's cd_train_run for a motor drive: a driver with the
 * first step a tenth of the sample spacing, hmin = 1e-12 of it, at most a
 * million steps an apply; one apply per sample. */
static int old_run(const cd_train *tr, const cd_run_def *r, old_history *h) {
  size_t m = (size_t)floor(r->t_end / r->step * (1.0 + 1e-12));
  size_t n = (r->t_end - (double)m * r->step > 1e-9 * r->step) ? m + 2 : m + 1;
  h->n = n;
  h->t = malloc(sizeof(double) * n);
  h->phi = malloc(sizeof(double) * n);
  h->omega = malloc(sizeof(double) * n);
  h->alpha = malloc(sizeof(double) * n);
  h->torque = malloc(sizeof(double) * n);
  h->steps = 0;
  h->first_loss = n;
  if (!h->t || !h->phi || !h->omega || !h->alpha || !h->torque) return -1;
  old_ctx ctx = {tr, r, 0};
  gsl_odeiv2_system sys = {old_rhs, NULL, 2, &ctx};
  gsl_odeiv2_driver *drv =
    gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, fmin(r->step, r->t_end) * 0.1, r->atol, r->rtol);
  if (!drv) return -1;
  gsl_odeiv2_driver_set_nmax(drv, 1000000);
  gsl_odeiv2_driver_set_hmin(drv, r->step * 1e-12);
  double y[2] = {r->phi0, r->omega0}, t = 0.0;
  int status = 0;
  for (size_t i = 0; i < n; i++) {
    double ti = i + 1 == n ? r->t_end : (double)i * r->step;
    if (i > 0) {
      if (cd_interrupt_pending()) { status = -1; break; }
      int st = gsl_odeiv2_driver_apply(drv, &t, ti, y);
      h->steps += drv->n;
      if (st != GSL_SUCCESS) { status = -1; break; }
    }
    double M = motor(r, y[1]), N;
    h->t[i] = ti;
    h->phi[i] = y[0];
    h->omega[i] = y[1];
    h->torque[i] = M;
    old_forward_state(tr, y[0], y[1], M, &h->alpha[i], &N);
    if (N < 0.0 && h->first_loss == n) h->first_loss = i;
  }
  gsl_odeiv2_driver_free(drv);
  h->evals = ctx.evals;
  return status;
}

static void old_free(old_history *h) {
  free(h->t);
  free(h->phi);
  free(h->omega);
  free(h->alpha);
  free(h->torque);
}

/* ------------------------------------------------------------ the bench */

static cd_run_def paper_run(void) {
  cd_run_def r = cd_run_def_default();
  r.drive = CD_DRIVE_MOTOR;
  r.stall = 10.0;
  r.no_load_speed = 3200 * RPM;
  r.omega0 = 3000 * RPM;
  r.t_end = 2 * CD_TWO_PI / r.omega0;          /* two revolutions at the start speed: 0.04 s */
  r.step = 0.5 * CD_PI / 180.0 / r.omega0;      /* train:run's default: 0.5 degrees */
  return r;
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
    fprintf(stderr, "bench_engine: %s\n", err.msg);
    return 1;
  }
  cd_run_def r = paper_run();

  /* one side only, for callgrind: bench_engine old|engine N */
  if (argc == 3) {
    int n = atoi(argv[2]);
    for (int i = 0; i < n; i++) {
      if (strcmp(argv[1], "old") == 0) {
        old_history oh;
        if (old_run(tr, &r, &oh)) return 1;
        old_free(&oh);
      } else {
        cd_history *h = cd_train_run(tr, &r, &err);
        if (!h) return 1;
        cd_history_destroy(h);
      }
    }
    cd_train_destroy(tr);
    cd_cam_destroy(cam);
    return 0;
  }

  int reps = argc > 1 ? atoi(argv[1]) : 2000;
  if (reps < 1) reps = 1;
  /* the two agree (the accuracy is the same) */
  old_history oh;
  if (old_run(tr, &r, &oh)) {
    fprintf(stderr, "bench_engine: the old loop failed\n");
    return 1;
  }
  cd_history *h = cd_train_run(tr, &r, &err);
  if (!h) {
    fprintf(stderr, "bench_engine: %s\n", err.msg);
    return 1;
  }
  double out[CD_NCHANNEL], dphi = 0.0;
  for (size_t i = 0; i < oh.n && i < cd_history_size(h); i++) {
    cd_history_sample(h, i, out);
    dphi = fmax(dphi, fabs(out[CD_CH_PHI] - oh.phi[i]));
  }
  size_t old_steps = oh.steps, old_evals = oh.evals, new_steps = cd_history_stats_of(h)->steps;
  size_t samples = cd_history_size(h), evals = cd_history_stats_of(h)->rhs_evals;
  old_free(&oh);
  cd_history_destroy(h);

  /* best of several rounds of reps runs each, the two sides alternating */
  double best_old = HUGE_VAL, best_new = HUGE_VAL;
  for (int round = 0; round < 5; round++) {
    double t0 = now();
    for (int i = 0; i < reps; i++) {
      if (old_run(tr, &r, &oh)) return 1;
      old_free(&oh);
    }
    double t1 = now();
    for (int i = 0; i < reps; i++) {
      h = cd_train_run(tr, &r, &err);
      if (!h) return 1;
      cd_history_destroy(h);
    }
    double t2 = now();
    best_old = fmin(best_old, (t1 - t0) / reps);
    best_new = fmin(best_new, (t2 - t1) / reps);
  }
  printf("the paper's motor-driven run: 2 revolutions from 3000 rpm, %zu samples, rk8pd rtol = atol = 1e-9\n",
         samples);
  printf("  %-44s %8s %10s\n", "", "steps", "ms a run");
  printf("  %-44s %8zu %10.4f   (%zu right-hand sides)\n", "old loop (one driver_apply per sample)", old_steps,
         best_old * 1e3, old_evals);
  printf("  %-44s %8zu %10.4f   (%zu right-hand sides)\n", "engine (free steps, dense output, events)",
         new_steps, best_new * 1e3, evals);
  printf("  largest |phi_engine - phi_old| over the samples: %.2e rad\n", dphi);
  printf("  steps: old / engine = %.1f   (goal >= 5)\n", (double)old_steps / (double)new_steps);
  printf("  time:  old / engine = %.1f   (goal >= 5)\n", best_old / best_new);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
  return 0;
}
