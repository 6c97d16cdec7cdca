/*
 * test_engine.c — the run engine (cd_engine.h) on toy equations whose
 * solutions are known in closed form: dense output, events, rk4's fixed
 * steps, the chattering guard, the step floor, the work limit; and the
 * sweep's worker threads stopping on an interrupt.
 * Usage: test_engine [name-filter]
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cd_cam.h"
#include "cd_engine.h"
#include "cd_rigid.h"
#include "cd_sweep.h"
#include "check.h"

int check_failures = 0;
const char *check_current = "";

#define PI CD_PI

/* ------------------------------------------------------------ toys */

/* What a toy records: every output point and every event. */
typedef struct toy {
  int npt;
  double t[20000], y[20000][2];
  int nev;
  double tev[1000];
  int direv[1000];
  double g;           /* gravity of the bouncing ball, m/s^2 */
  double e;           /* its restitution */
  double w;           /* the oscillator's angular frequency, rad/s */
} toy;

static int toy_point(double t, const double *y, const double *f, void *p) {
  (void)f;
  toy *c = p;
  if (c->npt < 20000) {
    c->t[c->npt] = t;
    c->y[c->npt][0] = y[0];
    c->y[c->npt][1] = y[1];
  }
  c->npt++;
  return CD_OK;
}

/* x'' = -w^2 x: x = cos(w t), v = -w sin(w t) from x = 1, v = 0. */
static int osc_rhs(double t, const double *y, double *f, void *p) {
  (void)t;
  const toy *c = p;
  f[0] = y[1];
  f[1] = -c->w * c->w * y[0];
  return CD_OK;
}

static void osc_events(double t, const double *y, const double *f, double *g, void *p) {
  (void)t;
  (void)f;
  (void)p;
  g[0] = y[0];
}

static int record_event(int k, int dir, double t, double *y, const double *f, void *p) {
  (void)k;
  (void)y;
  (void)f;
  toy *c = p;
  if (c->nev < 1000) {
    c->tev[c->nev] = t;
    c->direv[c->nev] = dir;
  }
  c->nev++;
  return CD_EVENT_CONTINUE;
}

static cd_ode osc_ode(toy *c, const int *direction) {
  cd_ode o = {.dim = 2, .rhs = osc_rhs, .nevent = direction ? 1 : 0, .direction = direction,
              .events = osc_events, .on_event = record_event, .point = toy_point, .ctx = c};
  return o;
}

/* A ball dropped from 1 m onto a floor: h'' = -g; at h = 0 falling, v -> -e v
 * and the integration restarts. The bounces come ever faster (Zeno): they
 * pile up at T = t1 (1 + e) / (1 - e), t1 = sqrt(2 / g). */
static int ball_rhs(double t, const double *y, double *f, void *p) {
  (void)t;
  const toy *c = p;
  f[0] = y[1];
  f[1] = -c->g;
  return CD_OK;
}

static int ball_bounce(int k, int dir, double t, double *y, const double *f, void *p) {
  (void)k;
  (void)f;
  toy *c = p;
  record_event(k, dir, t, y, f, p);
  y[0] = 0.0;
  y[1] = -c->e * y[1];
  return CD_EVENT_RESTART;
}

static const char *ball_name(int k, void *p) {
  (void)k;
  (void)p;
  return "the ball's floor contact";
}

static cd_ode ball_ode(toy *c) {
  static const int falling[1] = {-1};
  cd_ode o = {.dim = 2, .rhs = ball_rhs, .nevent = 1, .direction = falling, .events = osc_events,
              .on_event = ball_bounce, .point = toy_point, .event_name = ball_name, .ctx = c};
  return o;
}

static toy *new_toy(void) {
  toy *c = calloc(1, sizeof *c);
  c->w = 1.0;
  c->g = 9.81;
  c->e = 0.5;
  return c;
}

/* ------------------------------------------------------------ tests */

/* Samples 0.01 s apart over 10 s are filled from steps far longer than that
 * (the step count does not follow the samples), and every sample is as close
 * to cos t as the integration's own accuracy: a small multiple of the
 * tolerance, and no worse than the step ends. */
static void dense_output_matches_the_closed_form(void) {
  toy *c = new_toy();
  cd_ode o = osc_ode(c, NULL);
  cd_engine_def d = cd_engine_def_default();
  d.rtol = d.atol = 1e-10;
  d.t_end = 10.0;
  d.dt = 0.01;
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  CHECK(cd_engine_run(&o, &d, y0, &st, &err) == CD_OK);
  CHECK(c->npt == 1001);
  CHECK(st.steps < 200);   /* 1000 sample intervals, far fewer steps */
  double worst = 0.0;
  for (int i = 0; i < c->npt; i++) {
    CHECK_NEAR(c->t[i], i == 1000 ? 10.0 : i * 0.01, 1e-15);
    double ex = fabs(c->y[i][0] - cos(c->t[i])), ev = fabs(c->y[i][1] + sin(c->t[i]));
    worst = fmax(worst, fmax(ex, ev));
  }
  if (getenv("CD_DEBUG")) printf("dense: %zu steps, worst %.3g, end %.3g\n", st.steps, worst,
                                 fabs(c->y[1000][0] - cos(10.0)));
  CHECK(worst < 20 * 1e-10);
  /* and at a coarser tolerance the samples stay within it too */
  c->npt = 0;
  d.rtol = d.atol = 1e-6;
  CHECK(cd_engine_run(&o, &d, y0, &st, &err) == CD_OK);
  worst = 0.0;
  for (int i = 0; i < c->npt; i++)
    worst = fmax(worst, fmax(fabs(c->y[i][0] - cos(c->t[i])), fabs(c->y[i][1] + sin(c->t[i]))));
  CHECK(worst < 20 * 1e-6);
  CHECK(st.steps < 60);
  free(c);
}

/* x = cos t falls through zero at pi/2 + 2 k pi and rises at 3 pi/2 + 2 k pi:
 * each located on the interpolant to far below the tolerance's effect on t. */
static void events_are_located_where_the_closed_form_has_them(void) {
  toy *c = new_toy();
  static const int either[1] = {0}, falling[1] = {-1};
  cd_engine_def d = cd_engine_def_default();
  d.rtol = d.atol = 1e-11;
  d.t_end = 20.0;
  d.dt = 0.5;
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  cd_ode o = osc_ode(c, either);
  CHECK(cd_engine_run(&o, &d, y0, &st, &err) == CD_OK);
  CHECK(c->nev == 6);   /* pi/2 + k pi < 20 for k = 0..5 */
  for (int k = 0; k < c->nev && k < 6; k++) {
    CHECK_NEAR(c->tev[k], PI / 2 + k * PI, 1e-9);
    CHECK(c->direv[k] == (k % 2 == 0 ? -1 : +1));
  }
  /* only the falling ones when the direction says so */
  c->nev = 0;
  o = osc_ode(c, falling);
  CHECK(cd_engine_run(&o, &d, y0, &st, &err) == CD_OK);
  CHECK(c->nev == 3);
  for (int k = 0; k < c->nev && k < 3; k++) CHECK_NEAR(c->tev[k], PI / 2 + 2 * k * PI, 1e-9);
  free(c);
}

/* The bouncing ball restarts at each impact: the first impacts where the
 * closed form has them; then the bounces pile up at T and the guard stops the
 * run there with an error naming the event and the time, after a bounded
 * number of events. */
static void chattering_events_stop_with_the_event_named(void) {
  toy *c = new_toy();
  cd_ode o = ball_ode(c);
  cd_engine_def d = cd_engine_def_default();
  d.t_end = 2.0;
  d.dt = 0.01;
  d.burst_count = 20;
  d.burst_window = 1e-3;
  double t1 = sqrt(2.0 / c->g), T = t1 * (1 + c->e) / (1 - c->e);
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  int status = cd_engine_run(&o, &d, y0, &st, &err);
  CHECK(status == CD_ELIMIT);
  CHECK(strstr(err.msg, "the ball's floor contact") != NULL);
  CHECK(strstr(err.msg, "t = ") != NULL);
  if (getenv("CD_DEBUG")) printf("burst: %d events, %s\n", c->nev, err.msg);
  CHECK(c->nev > 5 && c->nev < 200);
  /* impact n at t1 (1 + 2 e (1 - e^(n-1)) / (1 - e)) */
  for (int n = 1; n <= 5 && n <= c->nev; n++)
    CHECK_NEAR(c->tev[n - 1], t1 * (1 + 2 * c->e * (1 - pow(c->e, n - 1)) / (1 - c->e)), 1e-8);
  /* where the error says it stopped: within a millisecond of T */
  const char *at = strstr(err.msg, "up to t = ");
  CHECK(at != NULL);
  if (at) CHECK_NEAR(atof(at + strlen("up to t = ")), T, 1e-3);
  /* without the burst guard the total limit stops it, naming the event too */
  c->nev = 0;
  c->npt = 0;
  d.burst_count = 0;
  d.max_events = 25;
  status = cd_engine_run(&o, &d, y0, &st, &err);
  if (getenv("CD_DEBUG")) printf("limit: %d events, status %d, %s\n", c->nev, status, err.msg);
  CHECK(status == CD_ELIMIT);
  CHECK(c->nev == 25);
  CHECK(strstr(err.msg, "more than 25 events by t = ") != NULL);
  CHECK(strstr(err.msg, "the ball's floor contact") != NULL);
  free(c);
}

/* y' = y^2 from 1 blows up at t = 1: the steps shrink to the engine's floor
 * and the run fails there at once, saying when and in what state. */
static int blowup_rhs(double t, const double *y, double *f, void *p) {
  (void)t;
  (void)p;
  f[0] = y[0] * y[0];
  f[1] = 0.0;
  return CD_OK;
}

static void a_step_below_the_floor_fails_at_once_with_time_and_state(void) {
  toy *c = new_toy();
  cd_ode o = {.dim = 2, .rhs = blowup_rhs, .point = toy_point, .ctx = c};
  cd_engine_def d = cd_engine_def_default();
  d.t_end = 2.0;
  d.dt = 0.01;
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  int status = cd_engine_run(&o, &d, y0, &st, &err);
  if (getenv("CD_DEBUG")) printf("floor: %zu steps, %s\n", st.steps, err.msg);
  CHECK(status == CD_EINTEGRATION);
  CHECK(st.steps < 5000);
  CHECK(strstr(err.msg, "at t = 0.99999") != NULL || strstr(err.msg, "at t = 1 s") != NULL);
  CHECK(strstr(err.msg, "y[0] = ") != NULL || strstr(err.msg, "diverged") != NULL);
  CHECK(st.t_stop < 1.0 + 1e-9 && st.t_stop > 0.999);
  free(c);
}

/* A fast oscillator over a long run needs some ten million steps: with a limit
 * of 20,000 it fails early (well before the end, with no more steps than the
 * limit), saying which option to change. */
static void a_run_needing_too_many_steps_fails_early(void) {
  toy *c = new_toy();
  c->w = 1e4;
  cd_ode o = osc_ode(c, NULL);
  cd_engine_def d = cd_engine_def_default();
  d.t_end = 1000.0;
  d.dt = 10.0;
  d.max_steps = 20000;
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  int status = cd_engine_run(&o, &d, y0, &st, &err);
  if (getenv("CD_DEBUG")) printf("limit: %zu steps, t %g, %s\n", st.steps, st.t_stop, err.msg);
  CHECK(status == CD_ELIMIT);
  CHECK(st.steps <= 20000);
  CHECK(st.t_stop < 0.1 * d.t_end);
  CHECK(strstr(err.msg, "max_steps") != NULL);
  CHECK(strstr(err.msg, "t_end") != NULL);
  /* rk4 with its fixed step: refused before it starts */
  d.method = CD_METHOD_RK4;
  d.fixed_h = 1e-6;
  c->npt = 0;
  status = cd_engine_run(&o, &d, y0, &st, &err);
  CHECK(status == CD_ELIMIT && st.steps == 0 && c->npt == 0);
  CHECK(strstr(err.msg, "larger h") != NULL);
  free(c);
}

/* GSL's rk4 stepper is fixed-step here: exactly t_end / h steps, none
 * rejected, whatever the tolerance. Each of its steps is two classical RK4
 * half steps (it compares them with one full step for its error estimate):
 * a classical RK4 at h / 2, written out here, gives the same numbers. */
static void rk4_takes_fixed_steps_of_two_classical_half_steps(void) {
  toy *c = new_toy();
  c->w = 3.0;
  cd_ode o = osc_ode(c, NULL);
  cd_engine_def d = cd_engine_def_default();
  d.method = CD_METHOD_RK4;
  d.rtol = d.atol = 1e-14;   /* it does not adapt, even to a tolerance it misses */
  d.t_end = 2.0;
  d.dt = 0.1;
  d.fixed_h = 0.02;
  double y0[2] = {1.0, 0.0};
  cd_engine_stats st;
  cd_error err;
  CHECK(cd_engine_run(&o, &d, y0, &st, &err) == CD_OK);
  CHECK(st.steps == 100);
  CHECK(st.rejected == 0);
  /* classical RK4, h = 0.01, 200 steps */
  double x = 1.0, v = 0.0, h = 0.01, w2 = 9.0;
  for (int i = 0; i < 200; i++) {
    double k1x = v, k1v = -w2 * x;
    double k2x = v + 0.5 * h * k1v, k2v = -w2 * (x + 0.5 * h * k1x);
    double k3x = v + 0.5 * h * k2v, k3v = -w2 * (x + 0.5 * h * k2x);
    double k4x = v + h * k3v, k4v = -w2 * (x + h * k3x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  CHECK(c->npt == 21);
  CHECK_NEAR(c->y[20][0], x, 1e-13);
  CHECK_NEAR(c->y[20][1], v, 1e-12);
  /* and it is not the exact solution: a fixed step has the error it has */
  CHECK(fabs(c->y[20][0] - cos(6.0)) > 1e-8);
  free(c);
}

/* ------------------------------------------------------------ sweeps */

/* A zero torque that raises the interrupt flag (as Ctrl-C's handler does)
 * inside one chosen run, after some of its calls: no clock involved. */
typedef struct { int job, raise_in; atomic_int *calls; } raiser;

static double torque_raising(void *ud, double t, double phi, double omega, int *failed) {
  const raiser *r = ud;
  (void)t; (void)phi; (void)omega; (void)failed;
  if (r->job == r->raise_in && atomic_fetch_add(r->calls, 1) == 100) cd_interrupt_request();
  return 0.0;
}

/* Ctrl-C raises the interrupt flag from a signal handler while the workers
 * run: here the torque of run 5 of 400 raises it inside that run, on one of
 * two worker threads. The study stops (the workers stop between runs and
 * inside them), reports the interruption, and the runs not started say so.
 * Jobs are taken in order, so when run 5 starts the runs before it are done
 * but for the one the other worker may hold, and the other worker can have
 * taken at most run 6 besides: runs 7 on are never started. */
static void sweep_threads_stop_on_an_interrupt(void) {
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  cd_cam *cam = cd_cam_eccentric_create(20e-3, 5e-3, &f, NULL);
  cd_train_def td = cd_train_def_default();
  td.cam = cam;
  td.cam_inertia = 1e-3;
  td.tappet_mass = 0.08;
  td.rocker_inertia = 4e-5;
  td.l1 = 30e-3;
  td.l2 = 45e-3;
  td.valve_mass = 0.1;
  td.stiffness = 30e3;
  td.preload = 8e-3;
  cd_train *tr = cd_train_create(&td, NULL);
  enum { NJOB = 400 };
  cd_job *jobs = calloc(NJOB, sizeof *jobs);
  double *values = calloc(NJOB, sizeof(double));
  cd_measure m;
  CHECK(cd_measure_parse("range:omega", cd_rigid_type(), &m, NULL) == CD_OK);
  raiser rz[NJOB];
  atomic_int calls;
  atomic_init(&calls, 0);
  for (int i = 0; i < NJOB; i++) {
    cd_run_def r = cd_run_def_default();
    rz[i] = (raiser){i, 5, &calls};
    r.drive = CD_DRIVE_FUNCTION;
    r.torque_fn = torque_raising;
    r.torque_ud = &rz[i];
    r.omega0 = 300.0;
    r.t_end = 0.5;   /* some 24 revolutions: milliseconds a run */
    r.step = 1e-4;
    jobs[i].model = cd_train_model(tr);
    jobs[i].run = r;
    jobs[i].values = &values[i];
  }
  cd_interrupt_clear();
  int status = cd_sweep_run(jobs, NJOB, &m, 1, 2, 0, NULL, NULL);
  CHECK(status == CD_EINTERRUPTED);
  int ok = 0, stopped = 0;
  for (int i = 0; i < NJOB; i++) {
    if (jobs[i].status == CD_OK) ok++;
    if (jobs[i].status == CD_EINTERRUPTED) stopped++;
  }
  if (getenv("CD_DEBUG")) printf("sweep: %d done, %d stopped\n", ok, stopped);
  CHECK(jobs[5].status == CD_EINTERRUPTED);               /* stopped inside the run */
  CHECK(strstr(jobs[5].err.msg, "not run") == NULL);
  CHECK(ok >= 4 && ok <= 6);                              /* the runs before it, but one */
  for (int i = 7; i < NJOB; i++)
    if (jobs[i].status != CD_EINTERRUPTED || !strstr(jobs[i].err.msg, "not run")) {
      CHECK(!"every run from 7 on says it was not run");
      break;
    }
  CHECK(ok + stopped == NJOB);
  for (int i = 0; i < NJOB; i++) rz[i].raise_in = -1;     /* the next study is not interrupted */
  cd_interrupt_clear();
  /* and the next study runs to the end */
  CHECK(cd_sweep_run(jobs, 4, &m, 1, 2, 0, NULL, NULL) == CD_OK);
  for (int i = 0; i < 4; i++) {
    if (getenv("CD_DEBUG")) printf("job %d: %d %.17g %s\n", i, jobs[i].status, values[i], jobs[i].err.msg);
    CHECK(jobs[i].status == CD_OK && values[i] > 10.0);   /* the speed breathes */
  }
  free(jobs);
  free(values);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* ------------------------------------------------------------ runner */

static const test_case tests[] = {
#define T(f) {#f, f}
  T(dense_output_matches_the_closed_form),
  T(events_are_located_where_the_closed_form_has_them),
  T(chattering_events_stop_with_the_event_named),
  T(a_step_below_the_floor_fails_at_once_with_time_and_state),
  T(a_run_needing_too_many_steps_fails_early),
  T(rk4_takes_fixed_steps_of_two_classical_half_steps),
  T(sweep_threads_stop_on_an_interrupt),
#undef T
};

int main(int argc, char **argv) {
  const char *filter = argc > 1 ? argv[1] : "";
  int ran = 0, failed = 0;
  for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++) {
    if (!strstr(tests[i].name, filter)) continue;
    int before = check_failures;
    check_current = tests[i].name;
    tests[i].fn();
    ran++;
    int bad = check_failures != before;
    failed += bad;
    printf("%s %s\n", bad ? "FAIL" : "ok  ", tests[i].name);
  }
  printf("%d passed, %d failed\n", ran - failed, failed);
  return failed || ran == 0 ? 1 : 0;
}
