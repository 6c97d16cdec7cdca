/*
 * bench_sweep_peer.c — the plain C loop a sweep is measured against (issue
 * 21, goal 3): the study of bench_sweep.lua's last part, written as a C
 * programmer would with GSL and no camdyn run engine. Each run: the paper's
 * train with the point's spring stiffness (cd_train_create, as the sweep's
 * model function builds one), its motor (stall 20 N m, no-load 1.05 times the
 * point's speed) from the point's speed for 2 revolutions, GSL's rk8pd
 * driven straight to the end (one evaluation of the cam a right-hand side) (gsl_odeiv2_driver_apply once, rtol = atol =
 * 1e-9 as camdyn's default), and the two measures min contact force and max
 * valve lift taken over every evaluation of the right-hand side (the stages:
 * free, and within about 1e-3 of each channel's swing over a step of the
 * true extremes, which camdyn's measures find to the run's tolerance, so the
 * peer does less than camdyn does). The points: stiffness 15 to 40 kN/m (100
 * values) times speed 1000 to 7000 rpm, the runs shared by THREADS pthreads
 * through an atomic counter, as cd_sweep does.
 *
 * Usage: bench_sweep_peer [RUNS [THREADS]]   (default 100000 runs, 2 threads)
 * Prints the wall and processor time, runs/s, and the measures' checksum.
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "cd_cam.h"
#include "cd_rigid.h"

#define MM 1e-3
#define RPM (CD_TWO_PI / 60.0)

typedef struct study {
  const cd_cam *cam;
  size_t nrun, nstiff;
  atomic_size_t next;
  double *minN, *maxz;
  size_t evals, steps;   /* summed by the threads under mu */
  pthread_mutex_t mu;
} study;

typedef struct run_ctx {
  const cd_cam *cam;
  double A, B, ratio, G3, G5, c, b;   /* the train's terms (DESIGN.md) */
  double stall, no_load;
  double minN, maxz;
  size_t evals;
} run_ctx;

/* The paper's equation of motion with one evaluation of the cam, and the two
 * channels at the same state: (A + B y'^2) phi'' + B y' y'' phi'^2 = Q, and
 * N = B (y'' phi'^2 + y' phi'') + G3 - (l2/l1)(G5 - c (z + b)). */
static int rhs(double t, const double y[], double f[], void *p) {
  (void)t;
  run_ctx *c = p;
  c->evals++;
  double cy[4];
  cd_cam_eval(c->cam, y[0], cy);
  double w = y[1], M = c->stall * (1.0 - w / c->no_load);
  double z = c->ratio * cy[0];
  double L = c->G3 - c->ratio * (c->G5 - c->c * (z + c->b));
  double a = (M - cy[1] * L - c->B * cy[1] * cy[2] * w * w) / (c->A + c->B * cy[1] * cy[1]);
  f[0] = w;
  f[1] = a;
  double N = c->B * (cy[2] * w * w + cy[1] * a) + L;
  if (N < c->minN) c->minN = N;
  if (z > c->maxz) c->maxz = z;
  return GSL_SUCCESS;
}

static void one_run(study *S, size_t i, size_t *steps, size_t *evals) {
  size_t is = i % S->nstiff, iw = i / S->nstiff, nw = S->nrun / S->nstiff;
  double stiff = 15e3 + (40e3 - 15e3) * (double)is / (double)(S->nstiff - 1);
  double w = 1000 * RPM + (7000 * RPM - 1000 * RPM) * (double)iw / (double)(nw > 1 ? nw - 1 : 1);
  cd_train_def d = cd_train_def_default();
  d.cam = S->cam;
  d.cam_inertia = 1e-3;
  d.tappet_mass = 0.08;
  d.rocker_inertia = 4e-5;
  d.l1 = 30 * MM;
  d.l2 = 45 * MM;
  d.valve_mass = 0.1;
  d.stiffness = stiff;
  d.preload = 8 * MM;
  cd_error err;
  cd_train *tr = cd_train_create(&d, &err);
  if (!tr) {
    S->minN[i] = S->maxz[i] = NAN;
    return;
  }
  cd_train_terms T = cd_train_get_terms(tr);
  run_ctx c = {S->cam, T.A, T.B, T.ratio, T.G3, T.G5, d.stiffness, d.preload, 20.0, 1.05 * w,
               HUGE_VAL, -HUGE_VAL, 0};
  gsl_odeiv2_system sys = {rhs, NULL, 2, &c};
  gsl_odeiv2_driver *drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-9, 1e-9);
  double y[2] = {0.0, w}, t = 0.0;
  int st = drv ? gsl_odeiv2_driver_apply(drv, &t, 2.0 * CD_TWO_PI / w, y) : GSL_ENOMEM;
  S->minN[i] = st == GSL_SUCCESS ? c.minN : NAN;
  S->maxz[i] = st == GSL_SUCCESS ? c.maxz : NAN;
  *steps += drv ? drv->e->count : 0;
  *evals += c.evals;
  if (drv) gsl_odeiv2_driver_free(drv);
  cd_train_destroy(tr);
}

static void *worker(void *p) {
  study *S = p;
  size_t steps = 0, evals = 0;
  for (;;) {
    size_t i = atomic_fetch_add(&S->next, 1);
    if (i >= S->nrun) break;
    one_run(S, i, &steps, &evals);
  }
  pthread_mutex_lock(&S->mu);
  S->steps += steps;
  S->evals += evals;
  pthread_mutex_unlock(&S->mu);
  return NULL;
}

static double wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  size_t nrun = argc > 1 ? (size_t)atol(argv[1]) : 100000;
  int threads = argc > 2 ? atoi(argv[2]) : 2;
  if (nrun < 100) nrun = 100;
  if (threads < 1) threads = 1;
  if (threads > 64) threads = 64;
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  cd_cam *cam = cd_cam_eccentric_create(20 * MM, 5 * MM, &f, NULL);
  study S = {.cam = cam, .nrun = nrun / 100 * 100, .nstiff = 100};
  S.minN = malloc(sizeof(double) * S.nrun);
  S.maxz = malloc(sizeof(double) * S.nrun);
  if (!cam || !S.minN || !S.maxz) return 1;
  atomic_init(&S.next, 0);
  pthread_mutex_init(&S.mu, NULL);
  double t0 = wall(), c0 = (double)clock() / CLOCKS_PER_SEC;
  pthread_t th[64];
  for (int k = 0; k < threads; k++) pthread_create(&th[k], NULL, worker, &S);
  for (int k = 0; k < threads; k++) pthread_join(th[k], NULL);
  double el = wall() - t0, cpu = (double)clock() / CLOCKS_PER_SEC - c0;
  double sum = 0;
  size_t bad = 0;
  for (size_t i = 0; i < S.nrun; i++) {
    if (isfinite(S.minN[i]) && isfinite(S.maxz[i])) sum += S.minN[i] + 1e3 * S.maxz[i];
    else bad++;
  }
  printf("plain C loop of GSL rk8pd runs: %zu runs on %d threads: %.3f s wall, %.0f runs/s; processor %.3f s, "
         "%.1f us a run; %.0f steps and %.0f evaluations a run; %zu failed; checksum %.9g\n",
         S.nrun, threads, el, (double)S.nrun / el, cpu, cpu / (double)S.nrun * 1e6, (double)S.steps / (double)S.nrun,
         (double)S.evals / (double)S.nrun, bad, sum);
  free(S.minN);
  free(S.maxz);
  cd_cam_destroy(cam);
  return 0;
}
