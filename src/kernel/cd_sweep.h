/*
 * cd_sweep.h — parameter studies: many runs of any model executed by a pool of
 * threads, each reduced to a few numbers (measures) computed in C right after
 * its run. Models are built by the caller and only read here (they are
 * immutable).
 */
#ifndef CD_SWEEP_H
#define CD_SWEEP_H

#include "cd_history.h"
#include "cd_model.h"

typedef enum cd_measure_kind {
  CD_MEASURE_MAX,      /* "max:<channel>"    true maximum between samples */
  CD_MEASURE_MIN,      /* "min:<channel>"    true minimum */
  CD_MEASURE_ABSMAX,   /* "absmax:<channel>" largest |value| */
  CD_MEASURE_MEAN,     /* "mean:<channel>"   time average (trapezoid) */
  CD_MEASURE_RMS,      /* "rms:<channel>"    root mean square over time */
  CD_MEASURE_RANGE,    /* "range:<channel>"  max - min */
  CD_MEASURE_FINAL,    /* "final:<channel>"  value at the end */
  CD_MEASURE_NAMED     /* one of the model's own: "contact_lost", "seating_velocity", ... */
} cd_measure_kind;

typedef struct cd_measure {
  cd_measure_kind kind;
  int channel;         /* the channel, or the index of the model's named measure */
  const cd_model_type *type;
} cd_measure;

/* The generic measure forms, NULL-terminated: "max:", ..., "final:". */
const char *const *cd_measure_forms(void);

/* Parses a measure name for histories of a model type; the error lists the
 * known forms and the model's own measures. */
int cd_measure_parse(const char *name, const cd_model_type *type, cd_measure *m, cd_error *err);
/* The SI unit of a measure's value ("" for a count or a flag). */
const char *cd_measure_unit(const cd_measure *m);
double cd_measure_eval(const cd_measure *m, const cd_history *h);
/* Every measure of a list on one history, in one pass over its points where
 * the measures allow (values[k] for m[k]). */
void cd_measure_eval_all(const cd_measure *m, int nm, const cd_history *h, double *values);

/* One run of a study. */
typedef struct cd_job {
  const cd_model *model;
  cd_run_def run;
  int status;          /* filled: CD_OK, an error, or CD_EINTERRUPTED (not run) */
  cd_error err;        /* filled on error */
  double *values;      /* caller's array of nmeasure values, filled */
  cd_history *history; /* filled when keep is set (the caller frees it) */
} cd_job;

/* Called on the calling thread about ten times a second while workers run. */
typedef void (*cd_progress_fn)(void *ud, size_t done, size_t total);

/* Runs the jobs on `threads` worker threads (>= 1) and waits for them. The
 * measures were parsed for the jobs' model type. Returns CD_EINTERRUPTED if
 * the interrupt flag stopped the study (the jobs not started keep status
 * CD_EINTERRUPTED), else CD_OK; per-job failures are in the jobs. Runs with a
 * Lua torque callback must not be given here. */
int cd_sweep_run(cd_job *jobs, size_t njob, const cd_measure *m, int nmeasure, int threads, int keep,
                 cd_progress_fn progress, void *ud);

/* As cd_sweep_run; idle (if not NULL) is called once on the calling thread
 * while the workers run, so the caller's own work (camdyn.sweep building its
 * next batch in Lua) overlaps theirs. */
int cd_sweep_run_idle(cd_job *jobs, size_t njob, const cd_measure *m, int nmeasure, int threads, int keep,
                      cd_progress_fn progress, void *ud, void (*idle)(void *), void *idle_ud);

/* The number of processors online (at least 1). */
int cd_cpu_count(void);

#endif
