/*
 * cd_pspline.h — a periodic cubic spline over one revolution (GSL's
 * cspline_periodic), with analytic derivatives up to the third. Used for
 * tabulated and sampled cams and for gas-force tables. Thread-safe to
 * evaluate (no shared accelerator), so sweeps may share one.
 */
#ifndef CD_PSPLINE_H
#define CD_PSPLINE_H

#include "cd_base.h"

typedef struct cd_pspline cd_pspline;

/* n >= 4 knots, angle strictly increasing in [0, 2 pi), rad; values finite.
 * The curve closes on itself at 2 pi. */
cd_pspline *cd_pspline_create(const double *angle, const double *value, int n, cd_error *err);
void cd_pspline_destroy(cd_pspline *sp);

/* f[0..3] = value and its first three derivatives per radian at phi (any
 * angle; wrapped into one revolution). */
void cd_pspline_eval(const cd_pspline *sp, double phi, double f[4]);

int cd_pspline_size(const cd_pspline *sp);

#endif
