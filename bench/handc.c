/*
 * handc.c — the hand-written C references for bench_dynamic.lua: the paper's
 * equation of motion with the eccentric cam in closed form, integrated
 *   gsl  TOL  T : by GSL's rk8pd driver directly (no camdyn layers), or
 *   rk4  H    T : by a plain fixed-step RK4 loop,
 *   free TOL  T : by GSL's rk8pd driver in one call to T (no samples: what
 *                 the integration alone costs),
 * storing phi and omega at every output sample (DT_OUT) like a camdyn
 * history does. The drive is free (no torque), or with STALL and NO_LOAD the
 * paper's motor, M = STALL (1 - omega / NO_LOAD). Prints: best time of 5
 * repeats (s), phi(T), omega(T).
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct { double A, B, k, G3, G5, c, b, F, e, M, stall, no_load; } params;

static void deriv(const params *q, double phi, double w, double *dphi, double *dw) {
  double s = sin(phi), co = cos(phi);
  double y = q->e * (1 - co), y1 = q->e * s, y2 = q->e * co;
  double M = q->no_load > 0 ? q->stall * (1.0 - w / q->no_load) : q->M;
  double Q = M + y1 * (-q->G3 + q->k * (q->G5 - q->c * (q->k * y + q->b) - q->F));
  *dphi = w;
  *dw = (Q - q->B * y1 * y2 * w * w) / (q->A + q->B * y1 * y1);
}

static int rhs(double t, const double y[], double f[], void *p) {
  (void)t;
  deriv(p, y[0], y[1], &f[0], &f[1]);
  return GSL_SUCCESS;
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc != 6 && argc != 8) {
    fprintf(stderr, "usage: bench_handc gsl|rk4|free TOL|STEP T_END OMEGA0 DT_OUT [STALL NO_LOAD]\n");
    return 2;
  }
  gsl_set_error_handler_off();
  const char *mode = argv[1];
  double arg = atof(argv[2]), T = atof(argv[3]), w0 = atof(argv[4]), dt = atof(argv[5]);
  params q = {1e-3, 0.08 + 4e-5 / 9e-4 + 0.1 * 2.25, 1.5, 0.08 * 9.81, 0.1 * 9.81, 30e3, 8e-3, 0, 5e-3, 0, 0, 0};
  if (argc == 8) {
    q.stall = atof(argv[6]);
    q.no_load = atof(argv[7]);
  }
  /* samples at 0, dt, 2 dt, ... and T itself, as camdyn's histories */
  size_t m = (size_t)floor(T / dt * (1 + 1e-12));
  size_t n = (T - m * dt > 1e-9 * dt) ? m + 2 : m + 1;
#define TIME_OF(i) ((i) + 1 == n ? T : (double)(i) * dt)
  double *sp = malloc(n * sizeof *sp), *sw = malloc(n * sizeof *sw);
  double best = HUGE_VAL, phi = 0, w = 0;
  for (int rep = 0; rep < 5; rep++) {
    double t0 = now();
    double y[2] = {0, w0}, t = 0;
    sp[0] = 0; sw[0] = w0;
    if (strcmp(mode, "free") == 0) {
      gsl_odeiv2_system sys = {rhs, NULL, 2, &q};
      gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, dt * 0.1, arg, arg);
      if (gsl_odeiv2_driver_apply(d, &t, T, y) != GSL_SUCCESS) {
        printf("failed at t = %g\n", t);
        return 1;
      }
      sp[n - 1] = y[0]; sw[n - 1] = y[1];
      gsl_odeiv2_driver_free(d);
    } else if (strcmp(mode, "gsl") == 0) {
      gsl_odeiv2_system sys = {rhs, NULL, 2, &q};
      gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, dt * 0.1, arg, arg);
      for (size_t i = 1; i < n; i++) {
        if (gsl_odeiv2_driver_apply(d, &t, TIME_OF(i), y) != GSL_SUCCESS) {
          printf("failed at t = %g\n", t);
          return 1;
        }
        sp[i] = y[0]; sw[i] = y[1];
      }
      gsl_odeiv2_driver_free(d);
    } else {
      for (size_t i = 1; i < n; i++) {
        double span = TIME_OF(i) - TIME_OF(i - 1);
        int sub = (int)ceil(span / arg * (1 - 1e-12));
        double h = span / sub;
        for (int k = 0; k < sub; k++) {
          double k1p, k1w, k2p, k2w, k3p, k3w, k4p, k4w;
          deriv(&q, y[0], y[1], &k1p, &k1w);
          deriv(&q, y[0] + 0.5 * h * k1p, y[1] + 0.5 * h * k1w, &k2p, &k2w);
          deriv(&q, y[0] + 0.5 * h * k2p, y[1] + 0.5 * h * k2w, &k3p, &k3w);
          deriv(&q, y[0] + h * k3p, y[1] + h * k3w, &k4p, &k4w);
          y[0] += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
          y[1] += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
        }
        sp[i] = y[0]; sw[i] = y[1];
      }
    }
    double el = now() - t0;
    if (el < best) best = el;
    phi = sp[n - 1];
    w = sw[n - 1];
  }
  printf("%.9g %.17g %.17g\n", best, phi, w);
  free(sp);
  free(sw);
  return 0;
}
