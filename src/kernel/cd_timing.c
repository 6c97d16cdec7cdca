/* cd_timing.c — lift crossings, valve timing. */
#include "cd_timing.h"

#include "cd_util.h"

#include <math.h>

/* The lift below which the follower counts as on its base circle: a law's
 * polynomial contact makes "exactly zero" unreachable by root finding. */
static double floor_of(const cd_cam *cam) { return 1e-12 * fmax(cd_cam_max_lift(cam), 1e-12); }

typedef struct level { const cd_cam *cam; double lift; } level;

static double above(double phi, void *ctx) {
  const level *l = ctx;
  double y[4];
  cd_cam_eval(l->cam, phi, y);
  return y[0] - l->lift;
}

int cd_cam_lift_crossing(const cd_cam *cam, double lift, double from, int dir, double *phi, double *slope) {
  enum { N = 3600 };   /* a tenth of a degree a step */
  level l = {cam, fmax(lift, floor_of(cam))};
  double h = (dir >= 0 ? 1.0 : -1.0) * CD_TWO_PI / N, a = from, fa = above(a, &l);
  for (int i = 1; i <= N; i++) {
    double b = from + h * i, fb = above(b, &l);
    if ((fa > 0.0) != (fb > 0.0)) {
      double x, y[4];
      int rc = h > 0 ? cd_find_root(above, &l, a, b, &x) : cd_find_root(above, &l, b, a, &x);
      if (rc != CD_OK) return rc;   /* a sign change brackets a root: not expected */
      cd_cam_eval(cam, x, y);
      *phi = cd_wrap_angle(x);
      *slope = y[1];
      return CD_OK;
    }
    a = b;
    fa = fb;
  }
  return CD_ENOTFOUND;
}

static double neg_lift(double phi, void *ctx) {
  double y[4];
  cd_cam_eval(ctx, phi, y);
  return -y[0];
}

int cd_cam_timing(const cd_cam *cam, double check, cd_timing *t, cd_error *err) {
  cd_init();
  enum { N = 3600 };
  double best = -HUGE_VAL, at = 0.0, y[4];
  for (int i = 0; i < N; i++) {
    cd_cam_eval(cam, CD_TWO_PI * i / N, y);
    if (y[0] > best) { best = y[0]; at = CD_TWO_PI * i / N; }
  }
  double d = CD_TWO_PI / N, v;
  at = cd_refine_min(neg_lift, (void *)cam, at - d, at, at + d, &v);
  if (-v > best) best = -v;
  if (!(check >= 0.0 && isfinite(check)))
    return cd_fail(err, CD_EINVAL, "check must be a lift >= 0 m (got %g)", check);
  if (!(check < best * (1.0 - 1e-9)))
    return cd_fail(err, CD_EINVAL, "check %g m is not below the cam's largest lift %g m", check, best);
  t->check = check;
  t->max_lift = best;
  t->max_lift_at = cd_wrap_angle(at);
  /* the lift rises through check before the peak and falls through it after */
  if (cd_cam_lift_crossing(cam, check, at, -1, &t->open, &t->open_slope) ||
      cd_cam_lift_crossing(cam, check, at, 1, &t->close, &t->close_slope))
    return cd_fail(err, CD_ENOTFOUND, "the lift never comes down to %g m (a cam without a base circle)", check);
  t->duration = cd_wrap_angle(t->close - t->open);
  if (t->duration == 0.0) t->duration = CD_TWO_PI;
  t->centre = cd_wrap_angle(t->open + 0.5 * t->duration);
  return CD_OK;
}
