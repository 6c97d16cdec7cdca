/*
 * cd_model.h — what a mechanism model gives the run engine, the history and
 * the sweeps, and the run options every model shares.
 *
 * A model is a C struct whose first member is a `cd_model` (a pointer to its
 * type). The type names the model's channels and their units, its events and
 * named measures, runs it, and evaluates every channel at a state stored in a
 * history. The engine (cd_engine.h) integrates any state vector; the history
 * (cd_history.h) stores states and asks the type for channels by name; the
 * sweep (cd_sweep.h) runs any model. A new model needs none of them changed.
 */
#ifndef CD_MODEL_H
#define CD_MODEL_H

#include <stddef.h>

#include "cd_base.h"

/* ---------------------------------------------------------------- runs */

typedef enum cd_drive {
  CD_DRIVE_SPEED,     /* kinematic: phi = phi0 + speed t */
  CD_DRIVE_TORQUE,    /* dynamic: constant torque */
  CD_DRIVE_MOTOR,     /* dynamic: M = stall (1 - omega / no_load_speed) */
  CD_DRIVE_FUNCTION   /* dynamic: a user callback */
} cd_drive;

/* A user torque, N m; sets *failed (and returns anything) to stop the run. */
typedef double (*cd_torque_fn)(void *ud, double t, double phi, double omega, int *failed);

typedef enum cd_method {
  CD_METHOD_RK8PD, CD_METHOD_RKF45, CD_METHOD_RKCK, CD_METHOD_RK4,
  CD_METHOD_MSADAMS, CD_METHOD_MSBDF, CD_NMETHOD
} cd_method;
const char *cd_method_name(int m);
int cd_method_find(const char *name);  /* -1 when unknown */

typedef struct cd_run_def {
  cd_drive drive;
  double speed;          /* kinematic speed, rad/s */
  double torque;         /* constant torque, N m */
  double stall;          /* motor stall torque, N m */
  double no_load_speed;  /* motor no-load speed, rad/s */
  cd_torque_fn torque_fn;
  void *torque_ud;
  double t_end;          /* duration, s */
  double step;           /* output sample spacing, s */
  double phi0;           /* initial cam angle, rad */
  double omega0;         /* initial speed (dynamic), rad/s */
  double rtol, atol;     /* integrator tolerances */
  cd_method method;
  double h;              /* rk4's fixed step, s (0: the output spacing) */
  size_t max_samples;    /* refuse runs that need more samples than this */
  size_t max_bytes;      /* the most a run's history may take, bytes (default: cd_default_max_bytes) */
  size_t max_steps;      /* refuse runs that need more integrator steps than this */
} cd_run_def;

cd_run_def cd_run_def_default(void);

/* A quarter of the machine's memory (4 GiB where it cannot be asked),
 * bytes: the default bound on one history. */
size_t cd_default_max_bytes(void);

/* Checks what every model's run needs (finite, positive, within limits) and
 * returns the number of output samples in *n: 0, step, 2 step, ..., t_end. */
int cd_run_check(const cd_run_def *r, size_t *n, cd_error *err);

/* Sample i of n: i * step, the last one t_end. */
double cd_run_sample_time(const cd_run_def *r, size_t i, size_t n);

/* The applied torque of a dynamic run (0 under kinematic drive). */
double cd_run_torque(const cd_run_def *r, double t, double phi, double omega, int *failed);

/* ---------------------------------------------------------------- models */

typedef struct cd_history cd_history;
typedef struct cd_model cd_model;

/* A scalar a model computes from one of its histories: "contact_lost",
 * "seating_velocity", ... */
typedef struct cd_named_measure {
  const char *name;
  const char *unit;
  double (*eval)(const cd_history *h);
} cd_named_measure;

/* The most states a model's channel_states is given at once. */
enum { CD_STATE_BLOCK = 256 };

typedef struct cd_model_type {
  const char *name;                     /* "valvetrain", "compliant" */
  int nchannel;
  const char *const *channel_name;      /* channel 0 is always "t" */
  const char *const *channel_unit;      /* SI */
  int nevent_kind;
  const char *const *event_kind_name;   /* what h:events() calls them */
  int nmeasure;
  const cd_named_measure *measure;
  /* The stored state of a history: dim values, of which the first nq are
   * positions whose rates are the next nq values (they are interpolated by
   * quintic Hermite polynomials from position, velocity and acceleration, the
   * others by cubic ones from value and rate), plus naux values the model
   * keeps with each sample (e.g. a tabulated torque). Returns 1 when the
   * run's state is known exactly at any t (exact() below): then nothing but
   * t is stored. */
  int (*layout)(const cd_model *m, const cd_run_def *r, int *dim, int *nq, int *naux);
  /* Optional: the stored state's discrete part, y[*first .. *first + *count
   * - 1]: a mode (which contacts are held closed, an impact speed) that
   * changes only at events, its rates 0. A history never interpolates it:
   * between two points it is the earlier one's, the mode in force since the
   * last event (a history keeps both sides of every event that switched the
   * model). NULL: no discrete part. */
  void (*discrete)(const cd_model *m, const cd_run_def *r, int *first, int *count);
  cd_history *(*run)(const cd_model *m, const cd_run_def *r, cd_error *err);
  /* The rates f = dy/dt at a stored state (for interpolation). */
  void (*rates)(const cd_history *h, double t, const double *y, const double *aux, double *f);
  /* The channels at a state: all of them (want < 0), or at least channel
   * `want` (a model may then skip work the others need). */
  void (*channels)(const cd_history *h, double t, const double *y, const double *aux, int want, double *out);
  /* Optional: the channels ch[0..n-1] at a state into values[0..n-1],
   * sharing the work they have in common (measures of a sweep). */
  void (*channel_set)(const cd_history *h, double t, const double *y, const double *aux, const int *ch, int n,
                      double *values);
  /* Optional: the state at t exactly (kinematic runs of a rigid model), so
   * the history needs no stored state and its extremes are exact. */
  int (*exact)(const cd_history *h, double t, double *y, double *aux);
  /* Optional, for exact histories: a time spacing fine enough to resolve
   * every feature of the motion (extremes are searched on it, whatever the
   * output spacing). */
  double (*scan_step)(const cd_history *h);
  /* Optional, for exact histories: the period in t of channel ch (0: none),
   * so its extremes are searched over one period of a longer run (a
   * kinematic run's channels of the cam angle mod 2 pi). */
  double (*scan_period)(const cd_history *h, int ch);
  /* Optional: channels ch[0..nch-1] at n states (t[j], y[j * dim ...],
   * aux[j * naux ...]; aux NULL when naux is 0) into values[k * stride + j].
   * A sweep's measures read every point of every run (or, for an exact
   * history, every point of a fine grid): a block lets the model share its
   * work and skip the per-state dispatch. n is at most CD_STATE_BLOCK. */
  void (*channel_states)(const cd_history *h, size_t n, const double *t, const double *y, const double *aux,
                         const int *ch, int nch, double *values, size_t stride);
} cd_model_type;

struct cd_model {
  const cd_model_type *type;
};

/* Channel lookup by name; -1 when the model has no such channel. */
int cd_model_channel(const cd_model_type *type, const char *name);

#endif
