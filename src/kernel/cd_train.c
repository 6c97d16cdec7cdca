/* cd_train.c — the one-degree-of-freedom valve train: model, runs, jump speed. */
#include "cd_train.h"
#include "cd_util.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct cd_train {
  cd_train_def def;
  cd_train_terms terms;
  cd_pspline *gas;      /* F(phi) when tabulated */
};

struct cd_history {
  const cd_train *train;
  cd_run_def run;
  size_t n;
  double *t, *phi, *omega, *alpha, *torque;
  int lost;
  double lost_t, lost_phi;
  size_t steps;
};

/* ------------------------------------------------------------- channels */

static const char *const channel_names[CD_NCHANNEL] = {
  "t", "phi", "omega", "alpha",
  "tappet.y", "tappet.v", "tappet.a", "tappet.j",
  "rocker.psi",
  "valve.z", "valve.v", "valve.a",
  "spring.force", "spring.deformation", "spring.velocity",
  "contact.force", "cam.torque",
  "energy.kinetic", "energy.potential", "energy.total"
};
static const char *const channel_units[CD_NCHANNEL] = {
  "s", "rad", "rad/s", "rad/s^2",
  "m", "m/s", "m/s^2", "m/s^3",
  "rad",
  "m", "m/s", "m/s^2",
  "N", "m", "m/s",
  "N", "N m",
  "J", "J", "J"
};

const char *cd_channel_name(int ch) { return ch >= 0 && ch < CD_NCHANNEL ? channel_names[ch] : NULL; }
const char *cd_channel_unit(int ch) { return ch >= 0 && ch < CD_NCHANNEL ? channel_units[ch] : NULL; }
int cd_channel_find(const char *name) {
  for (int i = 0; i < CD_NCHANNEL; i++)
    if (strcmp(name, channel_names[i]) == 0) return i;
  return -1;
}

static const char *const method_names[CD_NMETHOD] = {
  "rk8pd", "rkf45", "rkck", "rk4", "msadams", "msbdf"
};
const char *cd_method_name(int m) { return m >= 0 && m < CD_NMETHOD ? method_names[m] : NULL; }
int cd_method_find(const char *name) {
  for (int i = 0; i < CD_NMETHOD; i++)
    if (strcmp(name, method_names[i]) == 0) return i;
  return -1;
}

/* ---------------------------------------------------------------- model */

cd_train_def cd_train_def_default(void) {
  cd_train_def d;
  memset(&d, 0, sizeof d);
  d.gravity = 9.81;
  return d;
}

static int nonneg(cd_error *err, const char *name, double v) {
  if (!(v >= 0.0 && isfinite(v))) return cd_fail(err, CD_EINVAL, "%s must be >= 0 (got %g)", name, v);
  return CD_OK;
}
static int positive(cd_error *err, const char *name, double v) {
  if (!(v > 0.0 && isfinite(v))) return cd_fail(err, CD_EINVAL, "%s must be > 0 (got %g)", name, v);
  return CD_OK;
}

cd_train *cd_train_create(const cd_train_def *def, cd_error *err) {
  if (!def->cam) {
    cd_fail(err, CD_EINVAL, "cam is required");
    return NULL;
  }
  if (nonneg(err, "cam_inertia", def->cam_inertia) || nonneg(err, "tappet_mass", def->tappet_mass) ||
      nonneg(err, "rocker.inertia", def->rocker_inertia) || positive(err, "rocker.l1", def->l1) ||
      positive(err, "rocker.l2", def->l2) || nonneg(err, "valve_mass", def->valve_mass) ||
      positive(err, "spring.stiffness", def->stiffness) || nonneg(err, "spring.preload", def->preload))
    return NULL;
  if (!isfinite(def->gas_force)) {
    cd_fail(err, CD_EINVAL, "gas_force must be finite (got %g)", def->gas_force);
    return NULL;
  }
  if (!(isfinite(def->gravity))) {
    cd_fail(err, CD_EINVAL, "gravity must be finite (got %g)", def->gravity);
    return NULL;
  }
  double ymax = cd_cam_max_lift(def->cam);
  if (!(ymax < def->l1)) {
    cd_fail(err, CD_EINVAL,
            "the cam's lift (%g m) must stay below rocker.l1 (%g m): l1 sin(psi) = y has no solution",
            ymax, def->l1);
    return NULL;
  }
  cd_train *tr = calloc(1, sizeof *tr);
  if (!tr) {
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  tr->def = *def;
  if (def->gas_n > 0) {
    cd_error e2;
    tr->gas = cd_pspline_create(def->gas_angle, def->gas_value, def->gas_n, &e2);
    if (!tr->gas) {
      cd_fail(err, e2.status, "gas_force table: %s", e2.msg);
      free(tr);
      return NULL;
    }
  }
  tr->def.gas_angle = tr->def.gas_value = NULL;
  double k = def->l2 / def->l1;
  cd_train_terms *T = &tr->terms;
  T->A = def->cam_inertia;
  T->B_tappet = def->tappet_mass;
  T->B_rocker = def->rocker_inertia / (def->l1 * def->l1);
  T->B_valve = def->valve_mass * k * k;
  T->B = T->B_tappet + T->B_rocker + T->B_valve;
  T->ratio = k;
  T->G3 = def->tappet_mass * def->gravity;
  T->G5 = def->valve_mass * def->gravity;
  if (!(T->A + 0.0 > 0.0) && !(T->B > 0.0)) {
    cd_train_destroy(tr);
    cd_fail(err, CD_EINVAL, "the train has no inertia at all: give cam_inertia or a mass");
    return NULL;
  }
  return tr;
}

void cd_train_destroy(cd_train *tr) {
  if (!tr) return;
  cd_pspline_destroy(tr->gas);
  free(tr);
}

const cd_train_def *cd_train_get_def(const cd_train *tr) { return &tr->def; }
cd_train_terms cd_train_get_terms(const cd_train *tr) { return tr->terms; }

double cd_train_gas_force(const cd_train *tr, double phi) {
  if (!tr->gas) return tr->def.gas_force;
  double f[4];
  cd_pspline_eval(tr->gas, phi, f);
  return f[0];
}

/* The follower chain's load reduced to the tappet, apart from inertia:
 * G3 - (l2/l1)(G5 - c (z + b) - F). */
static double static_load(const cd_train *tr, double phi, double y) {
  const cd_train_terms *T = &tr->terms;
  double z = T->ratio * y;
  double F = cd_train_gas_force(tr, phi);
  return T->G3 - T->ratio * (T->G5 - tr->def.stiffness * (z + tr->def.preload) - F);
}

/* B(y) = m3 + m5 (l2/l1)^2 + I40 / (l1^2 cos^2 psi), sin psi = y / l1. */
void cd_train_reduced_mass(const cd_train *tr, double y, double *B, double *dB) {
  const cd_train_terms *T = &tr->terms;
  if (!tr->def.rocker_exact) {
    *B = T->B;
    *dB = 0.0;
    return;
  }
  double l1 = tr->def.l1, u = y / l1;
  double g = 1.0 / (1.0 - u * u);                 /* 1 / cos^2 psi */
  *B = T->B_tappet + T->B_valve + T->B_rocker * g;
  *dB = T->B_rocker * 2.0 * u / l1 * g * g;
}

/* The contact force from the follower chain's Lagrange equation:
 * N = B(y) y_tt + 1/2 B'(y) y_t^2 + L. */
static double contact_force(const cd_train *tr, double phi, const double y[4], double omega, double alpha) {
  double B, dB;
  cd_train_reduced_mass(tr, y[0], &B, &dB);
  double yt = y[1] * omega, ytt = y[2] * omega * omega + y[1] * alpha;
  return B * ytt + 0.5 * dB * yt * yt + static_load(tr, phi, y[0]);
}

/* M2 = A phi'' + y' N: the virtual work of the drive equals the cam's inertia
 * plus what the cam pushes into the follower. */
double cd_train_torque(const cd_train *tr, double phi, double omega, double alpha) {
  double y[4];
  cd_cam_eval(tr->def.cam, phi, y);
  return tr->terms.A * alpha + y[1] * contact_force(tr, phi, y, omega, alpha);
}

/* J phi'' + 1/2 J' phi'^2 = Q with J = A + B(y) y'^2, so
 * 1/2 J' = y' (B y'' + 1/2 B'(y) y'^2). */
double cd_train_alpha(const cd_train *tr, double phi, double omega, double torque) {
  double y[4], B, dB;
  cd_cam_eval(tr->def.cam, phi, y);
  cd_train_reduced_mass(tr, y[0], &B, &dB);
  double J = tr->terms.A + B * y[1] * y[1];
  double Jp2 = y[1] * (B * y[2] + 0.5 * dB * y[1] * y[1]);
  double Q = torque - y[1] * static_load(tr, phi, y[0]);
  return (Q - Jp2 * omega * omega) / J;
}

/* Forward dynamics and the contact force from one evaluation of the cam: the
 * run loop's per-sample work. */
static void forward_state(const cd_train *tr, double phi, double omega, double torque, double *alpha, double *N) {
  double y[4], B, dB;
  cd_cam_eval(tr->def.cam, phi, y);
  cd_train_reduced_mass(tr, y[0], &B, &dB);
  double L = static_load(tr, phi, y[0]);
  double J = tr->terms.A + B * y[1] * y[1];
  double Jp2 = y[1] * (B * y[2] + 0.5 * dB * y[1] * y[1]);
  double a = (torque - y[1] * L - Jp2 * omega * omega) / J;
  double yt = y[1] * omega;
  *alpha = a;
  *N = B * (y[2] * omega * omega + y[1] * a) + 0.5 * dB * yt * yt + L;
}

double cd_train_contact_force(const cd_train *tr, double phi, double omega, double alpha) {
  double y[4];
  cd_cam_eval(tr->def.cam, phi, y);
  return contact_force(tr, phi, y, omega, alpha);
}

void cd_train_eval(const cd_train *tr, double t, double phi, double omega, double alpha,
                   double alpha_dot, double torque, double out[CD_NCHANNEL]) {
  const cd_train_terms *T = &tr->terms;
  const cd_train_def *d = &tr->def;
  double y[4];
  cd_cam_eval(d->cam, phi, y);
  double k = T->ratio, w2 = omega * omega;
  double v = y[1] * omega;
  double a = y[2] * w2 + y[1] * alpha;
  double j = y[3] * w2 * omega + 3.0 * y[2] * omega * alpha + y[1] * alpha_dot;
  double z = k * y[0];
  double F = cd_train_gas_force(tr, phi);
  out[CD_CH_T] = t;
  out[CD_CH_PHI] = phi;
  out[CD_CH_OMEGA] = omega;
  out[CD_CH_ALPHA] = alpha;
  out[CD_CH_TAPPET_Y] = y[0];
  out[CD_CH_TAPPET_V] = v;
  out[CD_CH_TAPPET_A] = a;
  out[CD_CH_TAPPET_J] = j;
  out[CD_CH_ROCKER_PSI] = asin(y[0] / d->l1);
  out[CD_CH_VALVE_Z] = z;
  out[CD_CH_VALVE_V] = k * v;
  out[CD_CH_VALVE_A] = k * a;
  out[CD_CH_SPRING_DEF] = z + d->preload;
  out[CD_CH_SPRING_FORCE] = d->stiffness * (z + d->preload);
  out[CD_CH_SPRING_VEL] = k * v;
  double B, dB;
  cd_train_reduced_mass(tr, y[0], &B, &dB);
  out[CD_CH_CONTACT] = B * a + 0.5 * dB * v * v + T->G3 - k * (T->G5 - d->stiffness * (z + d->preload) - F);
  out[CD_CH_TORQUE] = torque;
  double ek = 0.5 * w2 * (T->A + B * y[1] * y[1]);
  double ep = T->G3 * y[0] - T->G5 * z + 0.5 * d->stiffness * (z + d->preload) * (z + d->preload) + F * z;
  out[CD_CH_EKIN] = ek;
  out[CD_CH_EPOT] = ep;
  out[CD_CH_ETOT] = ek + ep;
}

/* -------------------------------------------------------------- drives */

cd_run_def cd_run_def_default(void) {
  cd_run_def r;
  memset(&r, 0, sizeof r);
  r.drive = CD_DRIVE_SPEED;
  r.rtol = 1e-9;
  r.atol = 1e-9;
  r.method = CD_METHOD_RK8PD;
  r.max_samples = 10000000;
  return r;
}

/* The applied torque of a dynamic run; the callback's failure is reported. */
static double drive_torque(const cd_run_def *r, double t, double phi, double omega, int *failed) {
  switch (r->drive) {
    case CD_DRIVE_TORQUE: return r->torque;
    case CD_DRIVE_MOTOR: return r->stall * (1.0 - omega / r->no_load_speed);
    case CD_DRIVE_FUNCTION: return r->torque_fn(r->torque_ud, t, phi, omega, failed);
    default: return 0.0;
  }
}

typedef struct rhs_ctx {
  const cd_train *tr;
  const cd_run_def *run;
  int failed;           /* 1: callback failed, 2: callback returned non-finite,
                           3: the acceleration came out non-finite */
  double fail_t, fail_phi, fail_omega;
} rhs_ctx;

static int rhs(double t, const double y[], double dydt[], void *params) {
  rhs_ctx *c = params;
  int failed = 0;
  double M = drive_torque(c->run, t, y[0], y[1], &failed);
  if (failed || !isfinite(M)) {
    c->failed = failed ? 1 : 2;
    c->fail_t = t;
    return GSL_EBADFUNC;
  }
  dydt[0] = y[1];
  dydt[1] = cd_train_alpha(c->tr, y[0], y[1], M);
  if (!isfinite(dydt[1]) || !isfinite(y[0]) || !isfinite(y[1])) {
    c->failed = 3;
    c->fail_t = t;
    c->fail_phi = y[0];
    c->fail_omega = y[1];
    return GSL_EBADFUNC;
  }
  return GSL_SUCCESS;
}

/* Finite-difference Jacobian for the implicit multistep methods. */
static int jac(double t, const double y[], double *dfdy, double dfdt[], void *params) {
  double f0[2], f1[2], yy[2];
  if (rhs(t, y, f0, params)) return GSL_EBADFUNC;
  for (int j = 0; j < 2; j++) {
    double h = 1e-7 * fmax(1.0, fabs(y[j]));
    yy[0] = y[0]; yy[1] = y[1];
    yy[j] += h;
    if (rhs(t, yy, f1, params)) return GSL_EBADFUNC;
    dfdy[0 * 2 + j] = (f1[0] - f0[0]) / h;
    dfdy[1 * 2 + j] = (f1[1] - f0[1]) / h;
  }
  double ht = 1e-7 * fmax(1e-3, fabs(t));
  if (rhs(t + ht, y, f1, params)) return GSL_EBADFUNC;
  dfdt[0] = (f1[0] - f0[0]) / ht;
  dfdt[1] = (f1[1] - f0[1]) / ht;
  return GSL_SUCCESS;
}

static const gsl_odeiv2_step_type *step_type(cd_method m) {
  switch (m) {
    case CD_METHOD_RKF45: return gsl_odeiv2_step_rkf45;
    case CD_METHOD_RKCK: return gsl_odeiv2_step_rkck;
    case CD_METHOD_RK4: return gsl_odeiv2_step_rk4;
    case CD_METHOD_MSADAMS: return gsl_odeiv2_step_msadams;
    case CD_METHOD_MSBDF: return gsl_odeiv2_step_msbdf;
    default: return gsl_odeiv2_step_rk8pd;
  }
}

/* ---------------------------------------------------------------- runs */

static cd_history *history_alloc(const cd_train *tr, const cd_run_def *r, size_t n) {
  cd_history *h = calloc(1, sizeof *h);
  if (!h) return NULL;
  h->train = tr;
  h->run = *r;
  h->n = n;
  h->t = malloc(sizeof(double) * n);
  h->phi = malloc(sizeof(double) * n);
  h->omega = malloc(sizeof(double) * n);
  h->alpha = malloc(sizeof(double) * n);
  h->torque = malloc(sizeof(double) * n);
  if (!h->t || !h->phi || !h->omega || !h->alpha || !h->torque) {
    cd_history_destroy(h);
    return NULL;
  }
  return h;
}

void cd_history_destroy(cd_history *h) {
  if (!h) return;
  free(h->t);
  free(h->phi);
  free(h->omega);
  free(h->alpha);
  free(h->torque);
  free(h);
}

static double contact_at(double t, void *ctx);
static void find_contact_loss(cd_history *h);
static void locate_contact_loss(cd_history *h, size_t first);

static int check_run(const cd_run_def *r, cd_error *err) {
  if (r->drive == CD_DRIVE_SPEED && !(r->speed > 0.0 && isfinite(r->speed)))
    return cd_fail(err, CD_EINVAL, "speed must be > 0 (got %g)", r->speed);
  if (!(r->t_end > 0.0 && isfinite(r->t_end)))
    return cd_fail(err, CD_EINVAL, "t_end must be > 0 (got %g)", r->t_end);
  if (!(r->step > 0.0 && isfinite(r->step)))
    return cd_fail(err, CD_EINVAL, "step must be > 0 (got %g)", r->step);
  if (!isfinite(r->phi0)) return cd_fail(err, CD_EINVAL, "phi0 must be finite (got %g)", r->phi0);
  if (!isfinite(r->omega0)) return cd_fail(err, CD_EINVAL, "omega0 must be finite (got %g)", r->omega0);
  if (r->drive != CD_DRIVE_SPEED) {
    if (!(r->rtol > 0.0 && r->rtol < 1.0))
      return cd_fail(err, CD_EINVAL, "rtol must be in (0, 1) (got %g)", r->rtol);
    if (!(r->atol > 0.0 && isfinite(r->atol)))
      return cd_fail(err, CD_EINVAL, "atol must be > 0 (got %g)", r->atol);
  }
  if (r->drive == CD_DRIVE_TORQUE && !isfinite(r->torque))
    return cd_fail(err, CD_EINVAL, "torque must be finite (got %g)", r->torque);
  if (r->drive == CD_DRIVE_MOTOR) {
    if (!isfinite(r->stall)) return cd_fail(err, CD_EINVAL, "torque.stall must be finite (got %g)", r->stall);
    if (!(r->no_load_speed > 0.0 && isfinite(r->no_load_speed)))
      return cd_fail(err, CD_EINVAL, "torque.no_load_speed must be > 0 (got %g)", r->no_load_speed);
  }
  if (r->drive == CD_DRIVE_FUNCTION && !r->torque_fn)
    return cd_fail(err, CD_EINVAL, "torque function missing");
  double need = floor(r->t_end / r->step * (1.0 + 1e-12)) + 2.0;
  if (need > (double)r->max_samples)
    return cd_fail(err, CD_ELIMIT,
                   "t_end / step needs %.0f samples, more than the limit of %zu: "
                   "use a larger step or a shorter run", need, r->max_samples);
  return CD_OK;
}

/* Sample times: 0, step, 2 step, ..., and t_end itself. */
static size_t sample_count(const cd_run_def *r) {
  size_t m = (size_t)floor(r->t_end / r->step * (1.0 + 1e-12));
  double last = (double)m * r->step;
  return (r->t_end - last > 1e-9 * r->step) ? m + 2 : m + 1;
}
static double sample_time(const cd_run_def *r, size_t i, size_t n) {
  return i + 1 == n ? r->t_end : (double)i * r->step;
}

cd_history *cd_train_run(const cd_train *tr, const cd_run_def *r, cd_error *err) {
  if (check_run(r, err)) return NULL;
  size_t n = sample_count(r);
  cd_history *h = history_alloc(tr, r, n);
  if (!h) {
    cd_fail(err, CD_ENOMEM, "out of memory for %zu samples", n);
    return NULL;
  }
  size_t first_loss = n;   /* the first sample with N < 0 */
  if (r->drive == CD_DRIVE_SPEED) {
    for (size_t i = 0; i < n; i++) {
      if ((i & 4095) == 0 && cd_interrupt_pending()) {
        cd_history_destroy(h);
        cd_fail(err, CD_EINTERRUPTED, "interrupted");
        return NULL;
      }
      double t = sample_time(r, i, n);
      h->t[i] = t;
      h->phi[i] = r->phi0 + r->speed * t;
      h->omega[i] = r->speed;
      h->alpha[i] = 0.0;
      double y[4];
      cd_cam_eval(tr->def.cam, h->phi[i], y);
      double N = contact_force(tr, h->phi[i], y, r->speed, 0.0);
      h->torque[i] = y[1] * N;
      if (N < 0.0 && first_loss == n) first_loss = i;
    }
    locate_contact_loss(h, first_loss);
    return h;
  }

  rhs_ctx ctx = {tr, &h->run, 0, 0.0, 0.0, 0.0};
  gsl_odeiv2_system sys = {rhs, jac, 2, &ctx};
  gsl_odeiv2_driver *drv = gsl_odeiv2_driver_alloc_y_new(&sys, step_type(r->method),
                                                         fmin(r->step, r->t_end) * 0.1, r->atol, r->rtol);
  if (!drv) {
    cd_history_destroy(h);
    cd_fail(err, CD_ENOMEM, "out of memory for the integrator");
    return NULL;
  }
  if (r->method == CD_METHOD_RK4) gsl_odeiv2_driver_set_hmax(drv, r->step);
  /* a step a trillion times finer than the output spacing, or a million steps
     between two samples, means the problem cannot be solved as posed */
  gsl_odeiv2_driver_set_nmax(drv, 1000000);
  gsl_odeiv2_driver_set_hmin(drv, r->step * 1e-12);
  cd_init();
  double y[2] = {r->phi0, r->omega0}, t = 0.0;
  int status = CD_OK;
  for (size_t i = 0; i < n; i++) {
    double ti = sample_time(r, i, n);
    if (i > 0) {
      if (cd_interrupt_pending()) {
        status = cd_fail(err, CD_EINTERRUPTED, "interrupted at t = %g s", t);
        break;
      }
      int st = gsl_odeiv2_driver_apply(drv, &t, ti, y);
      h->steps += drv->n;   /* the driver counts the steps of one apply */
      if (st != GSL_SUCCESS) {
        if (ctx.failed == 1)
          status = cd_fail(err, CD_ECALLBACK, "the torque function failed at t = %.9g s", ctx.fail_t);
        else if (ctx.failed == 2)
          status = cd_fail(err, CD_ECALLBACK, "the torque function returned a non-finite value at t = %.9g s",
                           ctx.fail_t);
        else if (ctx.failed == 3)
          status = cd_fail(err, CD_EINTEGRATION,
                           "integration failed at t = %.9g s: the motion diverged (phi = %g rad, omega = %g rad/s "
                           "give a non-finite acceleration); check the torque and the masses",
                           ctx.fail_t, ctx.fail_phi, ctx.fail_omega);
        else
          status = cd_fail(err, CD_EINTEGRATION,
                           "integration failed at t = %.9g s (%s): try a looser rtol or atol, or method = \"msbdf\" for a stiff problem",
                           t, gsl_strerror(st));
        break;
      }
    }
    int failed = 0;
    double M = drive_torque(r, ti, y[0], y[1], &failed);
    if (failed || !isfinite(M)) {
      status = cd_fail(err, CD_ECALLBACK, "the torque function %s at t = %.9g s",
                       failed ? "failed" : "returned a non-finite value", ti);
      break;
    }
    h->t[i] = ti;
    h->phi[i] = y[0];
    h->omega[i] = y[1];
    h->torque[i] = M;
    double N;
    forward_state(tr, y[0], y[1], M, &h->alpha[i], &N);
    if (N < 0.0 && first_loss == n) first_loss = i;
  }
  gsl_odeiv2_driver_free(drv);
  if (status) {
    cd_history_destroy(h);
    return NULL;
  }
  locate_contact_loss(h, first_loss);
  return h;
}

/* ------------------------------------------------------------ histories */

size_t cd_history_size(const cd_history *h) { return h->n; }
size_t cd_history_bytes(const cd_history *h) { return sizeof *h + 5 * sizeof(double) * h->n; }
const cd_train *cd_history_train(const cd_history *h) { return h->train; }
const cd_run_def *cd_history_run_def(const cd_history *h) { return &h->run; }
double cd_history_t0(const cd_history *h) { return h->t[0]; }
double cd_history_t1(const cd_history *h) { return h->t[h->n - 1]; }
size_t cd_history_steps(const cd_history *h) { return h->steps; }

int cd_history_contact_lost(const cd_history *h, double *t, double *phi) {
  if (h->lost) {
    *t = h->lost_t;
    *phi = h->lost_phi;
  }
  return h->lost;
}

/* Index i with t[i] <= t <= t[i+1]. */
static size_t locate(const cd_history *h, double t) {
  size_t lo = 0, hi = h->n - 1;
  if (h->n < 2) return 0;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (h->t[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

/* The state (phi, omega, alpha, torque) at t: exact for a kinematic run,
 * Hermite interpolation (quintic in phi, cubic in omega) for a dynamic one,
 * with alpha re-derived from the equation of motion. */
static void state_at(const cd_history *h, double t, double s[4]) {
  const cd_run_def *r = &h->run;
  if (r->drive == CD_DRIVE_SPEED) {
    s[0] = r->phi0 + r->speed * t;
    s[1] = r->speed;
    s[2] = 0.0;
    s[3] = cd_train_torque(h->train, s[0], s[1], 0.0);
    return;
  }
  size_t i = locate(h, t);
  if (h->n < 2) {
    s[0] = h->phi[0]; s[1] = h->omega[0]; s[2] = h->alpha[0]; s[3] = h->torque[0];
    return;
  }
  double t0 = h->t[i], dt = h->t[i + 1] - t0, u = (t - t0) / dt;
  if (u < 0) u = 0;
  if (u > 1) u = 1;
  double p0 = h->phi[i], p1 = h->phi[i + 1];
  double v0 = h->omega[i] * dt, v1 = h->omega[i + 1] * dt;
  double a0 = h->alpha[i] * dt * dt, a1 = h->alpha[i + 1] * dt * dt;
  double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  /* quintic Hermite basis */
  double H0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, H1 = u - 6 * u3 + 8 * u4 - 3 * u5;
  double H2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5), H3 = 0.5 * (u3 - 2 * u4 + u5);
  double H4 = -4 * u3 + 7 * u4 - 3 * u5, H5 = 10 * u3 - 15 * u4 + 6 * u5;
  s[0] = H0 * p0 + H1 * v0 + H2 * a0 + H3 * a1 + H4 * v1 + H5 * p1;
  /* cubic Hermite for omega from alpha */
  double w0 = h->omega[i], w1 = h->omega[i + 1];
  double da0 = h->alpha[i] * dt, da1 = h->alpha[i + 1] * dt;
  s[1] = (2 * u3 - 3 * u2 + 1) * w0 + (u3 - 2 * u2 + u) * da0 + (-2 * u3 + 3 * u2) * w1 + (u3 - u2) * da1;
  int failed = 0;
  if (r->drive == CD_DRIVE_FUNCTION)
    s[3] = h->torque[i] + u * (h->torque[i + 1] - h->torque[i]);
  else
    s[3] = drive_torque(r, t, s[0], s[1], &failed);
  s[2] = cd_train_alpha(h->train, s[0], s[1], s[3]);
}

static void channels_at(const cd_history *h, double t, double out[CD_NCHANNEL]) {
  double s[4], sp[4], sm[4], adot = 0.0;
  state_at(h, t, s);
  if (h->run.drive != CD_DRIVE_SPEED && h->n > 1) {
    /* alpha's rate for the tappet jerk, by a central difference of the
       interpolated state */
    double t0 = h->t[0], t1 = h->t[h->n - 1];
    double d = 1e-3 * (t1 - t0) / (double)(h->n - 1);
    double ta = fmax(t0, t - d), tb = fmin(t1, t + d);
    state_at(h, ta, sm);
    state_at(h, tb, sp);
    adot = (sp[2] - sm[2]) / (tb - ta);
  }
  cd_train_eval(h->train, t, s[0], s[1], s[2], adot, s[3], out);
}

void cd_history_sample(const cd_history *h, size_t i, double out[CD_NCHANNEL]) {
  if (h->run.drive == CD_DRIVE_SPEED || h->n < 2) {
    cd_train_eval(h->train, h->t[i], h->phi[i], h->omega[i], h->alpha[i], 0.0, h->torque[i], out);
    return;
  }
  double adot;
  if (i == 0) adot = (h->alpha[1] - h->alpha[0]) / (h->t[1] - h->t[0]);
  else if (i + 1 == h->n) adot = (h->alpha[i] - h->alpha[i - 1]) / (h->t[i] - h->t[i - 1]);
  else adot = (h->alpha[i + 1] - h->alpha[i - 1]) / (h->t[i + 1] - h->t[i - 1]);
  cd_train_eval(h->train, h->t[i], h->phi[i], h->omega[i], h->alpha[i], adot, h->torque[i], out);
}

int cd_history_at(const cd_history *h, double t, double out[CD_NCHANNEL], cd_error *err) {
  double t0 = h->t[0], t1 = h->t[h->n - 1];
  if (!(t >= t0 && t <= t1))
    return cd_fail(err, CD_EINVAL, "t must be within the history's [%g, %g] s (got %g)", t0, t1, t);
  channels_at(h, t, out);
  return CD_OK;
}

typedef struct { const cd_history *h; double phi; int ch; int sign; } hctx;

static double phi_minus(double t, void *c) {
  const hctx *x = c;
  double s[4];
  state_at(x->h, t, s);
  return s[0] - x->phi;
}

int cd_history_at_angle(const cd_history *h, double phi, double out[CD_NCHANNEL], cd_error *err) {
  if (!isfinite(phi)) return cd_fail(err, CD_EINVAL, "phi must be finite (got %g)", phi);
  for (size_t i = 0; i + 1 < h->n; i++) {
    double a = h->phi[i] - phi, b = h->phi[i + 1] - phi;
    if (a == 0.0) { channels_at(h, h->t[i], out); return CD_OK; }
    if ((a < 0) != (b < 0) || b == 0.0) {
      hctx c = {h, phi, 0, 0};
      double t = cd_find_root(phi_minus, &c, h->t[i], h->t[i + 1]);
      channels_at(h, t, out);
      return CD_OK;
    }
  }
  if (h->phi[h->n - 1] == phi) { channels_at(h, h->t[h->n - 1], out); return CD_OK; }
  return cd_fail(err, CD_ENOTFOUND, "the cam angle never reaches %g rad in this history (%g ... %g rad)",
                 phi, h->phi[0], h->phi[h->n - 1]);
}

static double channel_fn(double t, void *c) {
  const hctx *x = c;
  double out[CD_NCHANNEL];
  channels_at(x->h, t, out);
  return -x->sign * out[x->ch];
}

void cd_history_extreme(const cd_history *h, int ch, int sign, double *value, double *t) {
  double best = -HUGE_VAL, out[CD_NCHANNEL];
  size_t ib = 0;
  for (size_t i = 0; i < h->n; i++) {
    cd_history_sample(h, i, out);
    double v = sign * out[ch];
    if (v > best) { best = v; ib = i; }
  }
  *value = sign * best;
  *t = h->t[ib];
  if (ch == CD_CH_T || ib == 0 || ib + 1 == h->n) return;
  hctx c = {h, 0.0, ch, sign};
  double f;
  double x = cd_refine_min(channel_fn, &c, h->t[ib - 1], h->t[ib], h->t[ib + 1], &f);
  if (-f >= best) {
    *value = -sign * f;
    *t = x;
  }
}

cd_history *cd_history_slice(const cd_history *h, double t0, double t1, cd_error *err) {
  double a = h->t[0], b = h->t[h->n - 1];
  if (!(t0 >= a && t1 <= b && t0 < t1)) {
    cd_fail(err, CD_EINVAL, "needs %g <= t0 < t1 <= %g s (got %g, %g)", a, b, t0, t1);
    return NULL;
  }
  size_t i0 = locate(h, t0), i1 = locate(h, t1);
  while (i0 < h->n && h->t[i0] <= t0) i0++;
  /* samples strictly inside (t0, t1), plus both ends */
  size_t inner = 0;
  for (size_t i = i0; i <= i1 && i < h->n; i++)
    if (h->t[i] > t0 && h->t[i] < t1) inner++;
  cd_history *s = history_alloc(h->train, &h->run, inner + 2);
  if (!s) {
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  size_t k = 0;
  double st[4];
  state_at(h, t0, st);
  s->t[k] = t0; s->phi[k] = st[0]; s->omega[k] = st[1]; s->alpha[k] = st[2]; s->torque[k] = st[3];
  k++;
  for (size_t i = i0; i <= i1 && i < h->n; i++) {
    if (!(h->t[i] > t0 && h->t[i] < t1)) continue;
    s->t[k] = h->t[i]; s->phi[k] = h->phi[i]; s->omega[k] = h->omega[i];
    s->alpha[k] = h->alpha[i]; s->torque[k] = h->torque[i];
    k++;
  }
  state_at(h, t1, st);
  s->t[k] = t1; s->phi[k] = st[0]; s->omega[k] = st[1]; s->alpha[k] = st[2]; s->torque[k] = st[3];
  s->steps = 0;
  find_contact_loss(s);
  return s;
}

static double contact_at(double t, void *ctx) {
  const cd_history *h = ctx;
  double s[4];
  state_at(h, t, s);
  return cd_train_contact_force(h->train, s[0], s[1], s[2]);
}

/* Polishes the first loss of contact, given the first sample with N < 0 (or
 * n for none): Brent's method on N(t) between it and the sample before. */
static void locate_contact_loss(cd_history *h, size_t first) {
  h->lost = 0;
  if (first >= h->n) return;
  double t = h->t[first];
  if (first > 0) t = cd_find_root(contact_at, h, h->t[first - 1], h->t[first]);
  double s[4];
  state_at(h, t, s);
  h->lost = 1;
  h->lost_t = t;
  h->lost_phi = s[0];
}

static void find_contact_loss(cd_history *h) {
  size_t i = 0;
  for (; i < h->n; i++)
    if (cd_train_contact_force(h->train, h->phi[i], h->omega[i], h->alpha[i]) < 0.0) break;
  locate_contact_loss(h, i);
}

/* --------------------------------------------------------- jump speed */

/* At constant speed N = (B y'' + 1/2 B'(y) y'^2) w^2 + L(phi); where the
 * bracket is negative contact is lost above w^2 = L / -(...). The jump speed
 * is the smallest such w. */
typedef struct { const cd_train *tr; } jctx;

static double jump_w2(double phi, void *c) {
  const cd_train *tr = ((const jctx *)c)->tr;
  double y[4];
  cd_cam_eval(tr->def.cam, phi, y);
  double L = static_load(tr, phi, y[0]);
  double B, dB;
  cd_train_reduced_mass(tr, y[0], &B, &dB);
  double den = -(B * y[2] + 0.5 * dB * y[1] * y[1]);
  if (den <= 0.0) return L <= 0.0 ? 0.0 : HUGE_VAL;
  return L <= 0.0 ? 0.0 : L / den;
}

double cd_train_jump_speed(const cd_train *tr, double *at) {
  enum { N = 7200 };
  jctx c = {tr};
  double best = HUGE_VAL;
  int ib = -1;
  for (int i = 0; i < N; i++) {
    double w2 = jump_w2(CD_TWO_PI * i / N, &c);
    if (w2 < best) { best = w2; ib = i; }
  }
  if (ib < 0 || !isfinite(best)) {
    if (at) *at = 0.0;
    return HUGE_VAL;
  }
  double h = CD_TWO_PI / N, f;
  double x = cd_refine_min(jump_w2, &c, (ib - 1) * h, ib * h, (ib + 1) * h, &f);
  if (f < best) best = f; else x = ib * h;
  if (at) *at = cd_wrap_angle(x);
  return sqrt(best);
}
