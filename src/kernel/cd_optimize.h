/*
 * cd_optimize.h — bounded, constrained minimisation of an expensive function
 * without derivatives (each evaluation is a simulation): NLopt's COBYLA
 * (Powell's Constrained Optimization BY Linear Approximations), which takes
 * bounds and inequality constraints directly. GSL's multimin has neither
 * (its simplex would need penalties and a change of variables), hence NLopt.
 *
 * The variables are scaled to [0, 1] inside, so one tolerance fits
 * variables of any size. The kernel calls back for each point and never
 * prints; a callback that returns non-zero stops the search (Ctrl-C), and
 * the best point so far is kept.
 */
#ifndef CD_OPTIMIZE_H
#define CD_OPTIMIZE_H

#include "cd_base.h"

/* Evaluates the objective *f and the m constraints c[k] (feasible where
 * c[k] <= 0) at x. Returns 0 to go on, non-zero to stop. *f may be NaN and
 * c[k] NaN for a point that could not be evaluated: it counts as infeasible
 * and the search is steered back (its objective taken as the worst seen). */
typedef int (*cd_opt_eval)(const double *x, double *f, double *c, void *user);

typedef struct cd_opt_def {
  int n, m;                /* variables (1..64), constraints (0..64) */
  const double *lo, *hi;   /* bounds, finite, lo < hi */
  const double *x0;        /* start, within the bounds */
  double xtol;             /* stop when a step moves each variable by less than xtol of its range
                              (default 1e-4) */
  double step;             /* the first step, a fraction of each range (default 0.1) */
  int max_evals;           /* at most this many evaluations (default 200) */
  cd_opt_eval eval;
  void *user;
} cd_opt_def;

cd_opt_def cd_opt_def_default(void);

typedef enum cd_opt_stop {
  CD_OPT_CONVERGED,        /* a step below xtol */
  CD_OPT_MAX_EVALS,        /* the evaluation budget ran out */
  CD_OPT_STOPPED,          /* the callback asked to stop */
  CD_OPT_FAILED            /* NLopt gave up (roundoff, bad input): the best point is still kept */
} cd_opt_stop;

typedef struct cd_opt_result {
  double f;                /* the best objective */
  int feasible;            /* the best point meets every constraint */
  double violation;        /* its largest c[k] (<= 0 when feasible) */
  int evals;               /* evaluations made */
  cd_opt_stop stop;
  char reason[80];         /* NLopt's word for why it stopped */
} cd_opt_result;

/* Minimises from x0; x (n values) receives the best point: the feasible one
 * with the lowest objective, else the one that violates the constraints
 * least. CD_EINVAL for bad bounds or start (the message says which), CD_ENOMEM. */
int cd_optimize(const cd_opt_def *def, double *x, cd_opt_result *res, cd_error *err);

#endif
