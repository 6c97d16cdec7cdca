/* cd_model.c — run options shared by every model, channel lookup. */
#include "cd_model.h"

#include <math.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>

static const char *const method_names[CD_NMETHOD] = {"rk8pd", "rkf45", "rkck", "rk4", "msadams", "msbdf"};

const char *cd_method_name(int m) { return m >= 0 && m < CD_NMETHOD ? method_names[m] : NULL; }

int cd_method_find(const char *name) {
  for (int i = 0; i < CD_NMETHOD; i++)
    if (strcmp(name, method_names[i]) == 0) return i;
  return -1;
}

int cd_model_channel(const cd_model_type *type, const char *name) {
  for (int i = 0; i < type->nchannel; i++)
    if (strcmp(name, type->channel_name[i]) == 0) return i;
  return -1;
}

size_t cd_default_max_bytes(void) {
  static size_t cached;
  size_t v = cached;
  if (v) return v;
  double mem = 0.0;
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) mem = (double)pages * (double)page;
#endif
  double q = mem > 0.0 ? mem / 4.0 : 4294967296.0;
  if (q > (double)SIZE_MAX / 2) q = (double)SIZE_MAX / 2;
  v = (size_t)q;
  cached = v;   /* the same value from any thread: a benign race */
  return v;
}

cd_run_def cd_run_def_default(void) {
  cd_run_def r;
  memset(&r, 0, sizeof r);
  r.drive = CD_DRIVE_SPEED;
  r.rtol = 1e-9;
  r.atol = 1e-9;
  r.method = CD_METHOD_RK8PD;
  r.max_samples = 10000000;
  r.max_bytes = cd_default_max_bytes();
  r.max_steps = 1000000;   /* about a second of the rigid train, more for big models */
  return r;
}

double cd_run_torque(const cd_run_def *r, double t, double phi, double omega, int *failed) {
  switch (r->drive) {
    case CD_DRIVE_TORQUE: return r->torque;
    case CD_DRIVE_MOTOR: return r->stall * (1.0 - omega / r->no_load_speed);
    case CD_DRIVE_FUNCTION: return r->torque_fn(r->torque_ud, t, phi, omega, failed);
    default: return 0.0;
  }
}

double cd_run_sample_time(const cd_run_def *r, size_t i, size_t n) {
  return i + 1 == n ? r->t_end : (double)i * r->step;
}

int cd_run_check(const cd_run_def *r, size_t *n, cd_error *err) {
  if (r->drive == CD_DRIVE_SPEED && !(r->speed > 0.0 && isfinite(r->speed)))
    return cd_fail(err, CD_EINVAL, "speed must be > 0 (got %g)", r->speed);
  if (!(r->t_end > 0.0 && isfinite(r->t_end)))
    return cd_fail(err, CD_EINVAL, "t_end must be > 0 (got %g)", r->t_end);
  if (!(r->step > 0.0 && isfinite(r->step)))
    return cd_fail(err, CD_EINVAL, "step must be > 0 (got %g)", r->step);
  if (!(r->step < r->t_end))
    return cd_fail(err, CD_EINVAL,
                   "step (%g s) must be smaller than the run (t_end = %g s): step is the output spacing in "
                   "seconds; for an angle use step_angle", r->step, r->t_end);
  if (!isfinite(r->phi0)) return cd_fail(err, CD_EINVAL, "phi0 must be finite (got %g)", r->phi0);
  if (!isfinite(r->omega0)) return cd_fail(err, CD_EINVAL, "omega0 must be finite (got %g)", r->omega0);
  /* a kinematic run of a rigid train never reads them; every other run (a
     compliant train's at a prescribed speed too) integrates with them */
  {
    if (!(r->rtol > 0.0 && r->rtol < 1.0))
      return cd_fail(err, CD_EINVAL, "rtol must be in (0, 1) (got %g)", r->rtol);
    if (!(r->atol > 0.0 && isfinite(r->atol)))
      return cd_fail(err, CD_EINVAL, "atol must be > 0 (got %g)", r->atol);
    if (r->method < 0 || r->method >= CD_NMETHOD) return cd_fail(err, CD_EINVAL, "unknown method");
    if (r->method == CD_METHOD_RK4 && !(r->h >= 0.0 && isfinite(r->h)))
      return cd_fail(err, CD_EINVAL, "h must be > 0 (got %g)", r->h);
  }
  if (r->drive == CD_DRIVE_TORQUE && !isfinite(r->torque))
    return cd_fail(err, CD_EINVAL, "torque must be finite (got %g)", r->torque);
  if (r->drive == CD_DRIVE_MOTOR) {
    if (!isfinite(r->stall)) return cd_fail(err, CD_EINVAL, "torque.stall must be finite (got %g)", r->stall);
    if (!(r->no_load_speed > 0.0 && isfinite(r->no_load_speed)))
      return cd_fail(err, CD_EINVAL, "torque.no_load_speed must be > 0 (got %g)", r->no_load_speed);
  }
  if (r->drive == CD_DRIVE_FUNCTION && !r->torque_fn) return cd_fail(err, CD_EINVAL, "torque function missing");
  /* counted in double first: t_end / step may be far beyond any size_t */
  double need = floor(r->t_end / r->step * (1.0 + 1e-12)) + 2.0;
  if (!(need <= (double)r->max_samples) || need > 1e15)
    return cd_fail(err, CD_ELIMIT,
                   "t_end / step needs %.3g samples, more than the limit of %zu: use a larger step or a shorter run",
                   need, r->max_samples);
  size_t m = (size_t)floor(r->t_end / r->step * (1.0 + 1e-12));
  double last = (double)m * r->step;
  *n = (r->t_end - last > 1e-9 * r->step) ? m + 2 : m + 1;
  return CD_OK;
}
