/*
 * cd_history.h — the time history of a run of any model: the model's state at
 * output points (the grid samples and the two sides of every event that
 * switched the model), the events, and the integrator's statistics. Channels
 * are derived from the stored state by the model's type, by name, at samples
 * or at any instant between them (Hermite interpolation: quintic for
 * positions from position, velocity and acceleration, cubic for the rest).
 * A history borrows its model, which must outlive it.
 */
#ifndef CD_HISTORY_H
#define CD_HISTORY_H

#include <stddef.h>

#include "cd_base.h"
#include "cd_model.h"

/* An event the model recorded: contact lost, a valve seating, ... */
typedef struct cd_event_record {
  int kind;        /* index into the model type's event_kind_name */
  double t;        /* s */
  double phi;      /* cam angle, rad */
  double speed;    /* the relative speed of the parts at the event, m/s (0 if none) */
  double value;    /* a second model-defined value (SI), e.g. the height of a bounce */
} cd_event_record;

typedef struct cd_history_stats {
  size_t steps, rejected, rhs_evals, events;
} cd_history_stats;

/* ------------------------------------------------------- for models */

/* An empty history of model m for run r, with room for `hint` points. */
cd_history *cd_history_new(const cd_model *m, const cd_run_def *r, size_t hint, cd_error *err);
/* Appends a point: t, the state y and aux (nothing but t for an exact
 * history). Points come in time order. CD_ENOMEM or CD_ELIMIT on failure. */
int cd_history_append(cd_history *h, double t, const double *y, const double *aux);
/* Appends n points at once: times t[j], states y[j * dim + i], aux values
 * aux[j * naux + i] (NULL when the model keeps none). */
int cd_history_append_points(cd_history *h, size_t n, const double *t, const double *y, const double *aux);
/* Appends the engine's interpolant of a step (cd_ode.piece): on [ta, tb]
 * component k is sum_j coef[6 k + j] u^j, u = (t - ta) / hstep. Pieces come
 * in time order, one after another; a history that has them reads its state
 * between points on them (exactly what the engine's dense output gave),
 * never by interpolating its points. */
int cd_history_append_piece(cd_history *h, double ta, double hstep, double tb, const double *coef);
/* cd_history_append_piece as a cd_ode.piece callback (ctx: the history). */
int cd_history_piece_sink(double ta, double hstep, double tb, const double *coef, void *history);
int cd_history_add_event(cd_history *h, const cd_event_record *e);
void cd_history_set_stats(cd_history *h, const cd_history_stats *s);
/* The state at t (interpolated; exact histories ask the model). */
void cd_history_state(const cd_history *h, double t, double *y, double *aux);
/* The state at point i, as appended. */
void cd_history_point(const cd_history *h, size_t i, double *t, double *y, double *aux);
int cd_history_dim(const cd_history *h);

/* ------------------------------------------------------- for users */

void cd_history_destroy(cd_history *h);
size_t cd_history_size(const cd_history *h);      /* points */
/* The largest |y[k]| over the points (0 for an exact history or none). */
double cd_history_state_max_abs(const cd_history *h, int k);
size_t cd_history_bytes(const cd_history *h);
const cd_model *cd_history_model(const cd_history *h);
const cd_model_type *cd_history_type(const cd_history *h);
const cd_run_def *cd_history_run_def(const cd_history *h);
double cd_history_t0(const cd_history *h);
double cd_history_t1(const cd_history *h);
const cd_history_stats *cd_history_stats_of(const cd_history *h);

int cd_history_nchannel(const cd_history *h);
const char *cd_history_channel_name(const cd_history *h, int ch);
const char *cd_history_channel_unit(const cd_history *h, int ch);
int cd_history_channel(const cd_history *h, const char *name);   /* -1 if unknown */

/* The time of point i, s. */
double cd_history_time(const cd_history *h, size_t i);
/* Every channel at point i (out has nchannel values). */
void cd_history_sample(const cd_history *h, size_t i, double *out);
/* Channel ch at point i (cheaper than all of them). */
double cd_history_sample_channel(const cd_history *h, size_t i, int ch);
/* Channels ch[0..n-1] at point i. */
void cd_history_sample_set(const cd_history *h, size_t i, const int *ch, int n, double *values);
/* Channels ch[0..nch-1] at points i0 .. i0 + n - 1: values[k * n + j] is
 * channel ch[k] at point i0 + j (the model's channel_states, or point by
 * point). */
void cd_history_sample_block(const cd_history *h, size_t i0, size_t n, const int *ch, int nch, double *values);
/* The true maximum and minimum of channels ch[0..nch-1] together: what
 * cd_history_extreme gives each (the same grid, the same polish), with the
 * grid's channels evaluated once for all of them. */
void cd_history_extremes(const cd_history *h, const int *ch, int nch, double *vmax, double *tmax, double *vmin,
                         double *tmin);
/* Points i0 .. i0 + n - 1 as appended: times t[j], states y[j * dim + ...],
 * aux values aux[j * naux + ...] (aux may be NULL). */
void cd_history_points(const cd_history *h, size_t i0, size_t n, double *t, double *y, double *aux);
/* Polishes an extreme found at point i (the best of the points) by Brent's
 * method between its neighbours. */
void cd_history_polish(const cd_history *h, int ch, int sign, size_t i, double *value, double *t);
/* 1 when the history's state is exact at any t (its extremes are searched
 * on a grid finer than its points). */
int cd_history_is_exact(const cd_history *h);
/* Every channel at time t, t0 <= t <= t1 (at an event's instant: just after it). */
int cd_history_at(const cd_history *h, double t, double *out, cd_error *err);
/* Every channel at the first instant the (unwrapped) cam angle, channel
 * "phi", equals phi. */
int cd_history_at_angle(const cd_history *h, double phi, double *out, cd_error *err);
/* The true extreme of a channel (sign = +1 max, -1 min), between samples; NaN
 * if the channel is NaN anywhere. */
void cd_history_extreme(const cd_history *h, int ch, int sign, double *value, double *t);
/* The extreme of a channel over [ta, tb] only (within the history). */
void cd_history_extreme_in(const cd_history *h, int ch, int sign, double ta, double tb, double *value, double *t);
/* The part between t0 and t1 as a new history (endpoints interpolated). */
cd_history *cd_history_slice(const cd_history *h, double t0, double t1, cd_error *err);

size_t cd_history_event_count(const cd_history *h);
const cd_event_record *cd_history_event(const cd_history *h, size_t i);
/* The first event of a kind at or after t (NULL if none). */
const cd_event_record *cd_history_find_event(const cd_history *h, int kind, double t);

#endif
