/*
 * cd_timing.h — where a cam's lift crosses a given height: valve timing as
 * engines quote it (opening and closing angles at a check lift, duration,
 * the lobe's centre) and where a ramp takes up the lash.
 *
 * Angles are cam angles, rad, in [0, 2 pi); a duration is a cam angle, rad.
 * Crank angles (°CA, twice the cam's in a four-stroke engine) are the
 * bindings' business.
 */
#ifndef CD_TIMING_H
#define CD_TIMING_H

#include "cd_base.h"
#include "cd_cam.h"

/* Walks from `from` (rad) in the direction dir (+1 with the rotation, -1
 * against it) until the lift crosses `lift` (m), and polishes the crossing
 * (Brent, GSL). *phi is wrapped into [0, 2 pi); *slope is y' there (m/rad).
 * CD_ENOTFOUND when the lift does not cross it within one revolution. */
int cd_cam_lift_crossing(const cd_cam *cam, double lift, double from, int dir, double *phi, double *slope);

/* A cam's timing at one check lift. */
typedef struct cd_timing {
  double check;          /* the check lift, m (0: where the lift leaves the base circle) */
  double max_lift;       /* m */
  double max_lift_at;    /* the angle of the largest lift, rad */
  double open, close;    /* where the lift rises through and falls back through check, rad */
  double open_slope, close_slope;   /* y' there, m/rad */
  double duration;       /* close - open, measured with the rotation, rad (0, 2 pi) */
  double centre;         /* the lobe's centre: half way from open to close, rad */
} cd_timing;

/* The timing of the lobe around the cam's largest lift. CD_EINVAL for a check
 * lift that is negative or not below the largest lift (the message says
 * which), CD_ENOTFOUND for a cam whose lift never comes down to it. */
int cd_cam_timing(const cd_cam *cam, double check, cd_timing *out, cd_error *err);

#endif
