/*
 * cd_engine.h — the one run engine: integrates a state vector of any size with
 * GSL's odeiv2 steppers taking free adaptive steps, fills output samples by
 * dense interpolation of each step, and locates events (sign changes of event
 * functions) inside steps by root finding on the interpolant. It knows no
 * model: a model gives its right-hand side, its event functions and what to do
 * at an event, and receives the output points.
 *
 * Dense output. Each accepted step [t0, t1] is interpolated by the quintic
 * Hermite polynomial through y, y' = f and y'' = df/dt at both ends (for
 * rk8pd df/dt from the step's own stages, otherwise by a directional
 * difference of f along the step). Its accuracy is checked at u = 0.8 of
 * the step, where its error's slope is 86% of its largest and far from the
 * middle, where it vanishes: the defect p' - f(t, p) there estimates the
 * interpolation error, and a step whose interpolant misses the tolerance is
 * taken again, shorter; the next step is capped from the larger of this
 * step's estimate and the last one's. So samples are as accurate as the
 * integration, wherever they fall, and their number does not set the number
 * of steps.
 *
 * Events. After each step the event functions are evaluated at its quarters
 * (on the interpolant) and at its end, unless the model gives them with its
 * rates and their values at the step's stages keep clear of zero; the first
 * sign change (in the event's direction) is located by Brent's method on the
 * interpolant. The model then continues
 * (it only records the event), restarts (its mode or state changed: the
 * engine stops the step there, records the left and right limits as output
 * points, and starts the integration afresh) or stops the run.
 */
#ifndef CD_ENGINE_H
#define CD_ENGINE_H

#include <stddef.h>

#include "cd_base.h"
#include "cd_model.h"

typedef enum cd_event_action {
  CD_EVENT_CONTINUE = 0,   /* recorded; nothing changed */
  CD_EVENT_RESTART = 1,    /* the model switched (y may have changed): restart at the event */
  CD_EVENT_STOP = 2        /* end the run at the event */
} cd_event_action;

typedef struct cd_ode {
  int dim;
  /* f = dy/dt; a non-zero return stops the run (the model says why in fail()) */
  int (*rhs)(double t, const double *y, double *f, void *ctx);
  /* optional Jacobian (row-major dfdy[i*dim + j] = dfi/dyj), for msbdf; NULL:
     finite differences */
  int (*jac)(double t, const double *y, double *dfdy, double *dfdt, void *ctx);
  int nevent;
  const int *direction;    /* per event: +1 rising through 0, -1 falling, 0 either */
  void (*events)(double t, const double *y, const double *f, double *g, void *ctx);
  /* 1: events() never reads f, so the engine probes a step's interpolant for
     them without a right-hand side (f is NULL there) */
  int events_without_rates;
  /* optional, with events_without_rates: the components events() reads
     (nprobe_state indices); the engine interpolates only those at its probes
     (the model's other components are not meaningful there) */
  const int *probe_state;
  int nprobe_state;
  /* optional: the right-hand side and the events at the same state from one
     call, for a model whose events come free with its rates (the rigid
     model's contact force): the engine then reads the events at each of
     rk8pd's stages, and a step whose stage values all keep clear of zero is
     not scanned further (see events_possible in cd_engine.c) */
  int (*rhs_events)(double t, const double *y, double *f, double *g, void *ctx);
  /* at event k (dir = +1 rising, -1 falling) located at t: may change y and
     the model's mode; returns a cd_event_action or a negative cd_status */
  int (*on_event)(int k, int dir, double t, double *y, const double *f, void *ctx);
  /* an output point (a sample of the grid, or an event's left/right limit);
     f is exact at events; at samples it is what point_rates asks for: 0
     nothing (f is not to be read), 1 the interpolant's derivative, 2 the
     model's right-hand side there (one more evaluation a sample) */
  int (*point)(double t, const double *y, const double *f, void *ctx);
  int point_rates;
  /* optional, when point_rates is 0: the grid samples of a step handed over
     together (n of them: times t[j], states y[j * dim + i]), rather than one
     point() call each; event limits still come through point() */
  int (*points)(size_t n, const double *t, const double *y, void *ctx);
  /* optional: each accepted step's interpolant, as far as the run kept it
     (to an event that stopped or restarted it): on [ta, tb] component k is
     sum_j coef[6 k + j] u^j, u = (t - ta) / h; a non-zero return stops the
     run (cd_history_piece_sink keeps them in a history) */
  int (*piece)(double ta, double h, double tb, const double *coef, void *piece_ctx);
  void *piece_ctx;
  /* why rhs or on_event failed, as a sentence in err (optional; returns
     non-zero when it filled err) */
  int (*fail)(void *ctx, cd_error *err);
  /* what event k is called, for messages (optional) */
  const char *(*event_name)(int k, void *ctx);
  void *ctx;
} cd_ode;

typedef struct cd_engine_def {
  cd_method method;
  double rtol, atol;
  double t0, t_end;       /* s */
  double dt;              /* output spacing: points at t0 + i dt and at t_end, s */
  double fixed_h;         /* rk4: the fixed step (0: dt), s */
  double hmax;            /* the largest step (0: no limit), s */
  size_t max_steps;       /* work limit: a run needing more steps fails early */
  size_t max_events;      /* at most this many events in a run */
  double burst_window;    /* chattering guard: more than burst_count events ... */
  int burst_count;        /* ... within burst_window s is an error (count 0: off;
                             default 200 within a thousandth of the run, window 0) */
} cd_engine_def;

cd_engine_def cd_engine_def_default(void);
/* The engine's settings for a model's run r over [0, t_end]. */
cd_engine_def cd_engine_def_of_run(const cd_run_def *r);

typedef struct cd_engine_stats {
  size_t steps;           /* accepted steps */
  size_t rejected;        /* steps taken again: error control or dense output */
  size_t rhs_evals;
  size_t events;
  size_t points;
  double t_stop;          /* where the run ended (t_end, or a stopping event) */
} cd_engine_stats;

/* Integrates from y0 (dim values, not changed) over [t0, t_end]. Returns
 * CD_OK, CD_EINTERRUPTED, CD_EINTEGRATION, CD_ELIMIT or the model's error. */
int cd_engine_run(const cd_ode *ode, const cd_engine_def *def, const double *y0, cd_engine_stats *st,
                  cd_error *err);

#endif
