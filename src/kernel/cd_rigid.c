/* cd_rigid.c — the one-degree-of-freedom valve train: model, runs on the
 * engine, contact checks, jump speed. */
#include "cd_rigid.h"

#include "cd_alloc.h"
#include "cd_engine.h"
#include "cd_util.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct cd_train {
  cd_model base;        /* first: a train is a model */
  cd_train_def def;
  cd_train_terms terms;
  cd_pspline *gas;      /* F(phi) when tabulated */
};

static const cd_model_type rigid_type;

const cd_model *cd_train_model(const cd_train *tr) { return &tr->base; }
const cd_model_type *cd_rigid_type(void) { return &rigid_type; }
const cd_train *cd_model_train(const cd_model *m) {
  return m && m->type == &rigid_type ? (const cd_train *)m : NULL;
}

/* ------------------------------------------------------------- channels */

static const char *const channel_names[CD_NCHANNEL] = {
  "t", "phi", "omega", "alpha",
  "tappet.y", "tappet.v", "tappet.a", "tappet.j",
  "rocker.psi",
  "valve.z", "valve.v", "valve.a",
  "spring.force", "spring.deformation", "spring.velocity",
  "contact.force", "cam.torque",
  "contact.normal_force", "contact.side_force", "contact.stress",
  "energy.kinetic", "energy.potential", "energy.total"
};
static const char *const channel_units[CD_NCHANNEL] = {
  "s", "rad", "rad/s", "rad/s^2",
  "m", "m/s", "m/s^2", "m/s^3",
  "rad",
  "m", "m/s", "m/s^2",
  "N", "m", "m/s",
  "N", "N m",
  "N", "N", "Pa",
  "J", "J", "J"
};

const char *cd_channel_name(int ch) { return ch >= 0 && ch < CD_NCHANNEL ? channel_names[ch] : NULL; }
const char *cd_channel_unit(int ch) { return ch >= 0 && ch < CD_NCHANNEL ? channel_units[ch] : NULL; }
int cd_channel_find(const char *name) {
  for (int i = 0; i < CD_NCHANNEL; i++)
    if (strcmp(name, channel_names[i]) == 0) return i;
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
  if (!(def->lash >= 0.0 && isfinite(def->lash)) || def->lash >= def->l2 / def->l1 * ymax) {
    cd_fail(err, CD_EINVAL, "lash must be >= 0 m and below the valve's lift (l2/l1) y_max = %g m (got %g)",
            def->l2 / def->l1 * ymax, def->lash);
    return NULL;
  }
  if (!(ymax < def->l1)) {
    cd_fail(err, CD_EINVAL,
            "the cam's lift (%g m) must stay below rocker.l1 (%g m): l1 sin(psi) = y has no solution",
            ymax, def->l1);
    return NULL;
  }
  cd_train *tr = cd_calloc(1, sizeof *tr);
  if (!tr) {
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  tr->base.type = &rigid_type;
  tr->def = *def;
  if (def->gas_n > 0) {
    cd_error e2;
    tr->gas = cd_pspline_create(def->gas_angle, def->gas_value, def->gas_n, &e2);
    if (!tr->gas) {
      cd_fail(err, e2.status, "gas_force table: %s", e2.msg);
      cd_free(tr);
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
  /* huge but finite inputs can still overflow what is computed from them */
  const char *bad = !isfinite(T->B_tappet) ? "tappet_mass" : !isfinite(T->B_rocker) ? "rocker.inertia / rocker.l1^2"
                    : !isfinite(T->B_valve) ? "valve_mass (l2/l1)^2" : !isfinite(T->B) ? "the reduced mass B"
                    : !isfinite(T->G3) ? "tappet_mass * gravity" : !isfinite(T->G5) ? "valve_mass * gravity"
                    : !isfinite(def->stiffness * (T->ratio * ymax + def->preload)) ? "spring.stiffness * (lift + preload)"
                    : NULL;
  if (bad) {
    cd_train_destroy(tr);
    cd_fail(err, CD_EINVAL, "%s overflows (it is not a finite number): use realistic masses, arms and stiffness", bad);
    return NULL;
  }
  return tr;
}

void cd_train_destroy(cd_train *tr) {
  if (!tr) return;
  cd_pspline_destroy(tr->gas);
  cd_free(tr);
}

const cd_train_def *cd_train_get_def(const cd_train *tr) { return &tr->def; }
cd_train_terms cd_train_get_terms(const cd_train *tr) { return tr->terms; }

double cd_train_gas_force(const cd_train *tr, double phi) {
  if (!tr->gas) return tr->def.gas_force;
  double f[4];
  cd_pspline_eval(tr->gas, phi, f);
  return f[0];
}

/* With lash the valve moves only once the rocker has taken it up: its lift
 * is (l2/l1) y - lash from there on, and until then the seat carries it. */
static int valve_lifted(const cd_train *tr, double y) {
  return !(tr->def.lash > 0.0) || tr->terms.ratio * y > tr->def.lash;
}

static double valve_lift(const cd_train *tr, double y) {
  return valve_lifted(tr, y) ? tr->terms.ratio * y - tr->def.lash : 0.0;
}

/* The follower chain's load reduced to the tappet, apart from inertia:
 * G3 - (l2/l1)(G5 - c (z + b) - F); the tappet's weight alone while the
 * valve sits on its seat behind the lash. */
static double static_load(const cd_train *tr, double phi, double y) {
  const cd_train_terms *T = &tr->terms;
  if (!valve_lifted(tr, y)) return T->G3;
  double z = valve_lift(tr, y);
  double F = cd_train_gas_force(tr, phi);
  return T->G3 - T->ratio * (T->G5 - tr->def.stiffness * (z + tr->def.preload) - F);
}

/* B(y) = m3 + m5 (l2/l1)^2 + I40 / (l1^2 cos^2 psi), sin psi = y / l1. */
void cd_train_reduced_mass(const cd_train *tr, double y, double *B, double *dB) {
  const cd_train_terms *T = &tr->terms;
  int lifted = valve_lifted(tr, y);   /* behind the lash the valve does not move yet */
  double valve = lifted ? T->B_valve : 0.0;
  if (!tr->def.rocker_exact) {
    *B = lifted ? T->B : T->B_tappet + T->B_rocker;
    *dB = 0.0;
    return;
  }
  double l1 = tr->def.l1, u = y / l1;
  double g = 1.0 / (1.0 - u * u);                 /* 1 / cos^2 psi */
  *B = T->B_tappet + valve + T->B_rocker * g;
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

double cd_train_contact_force(const cd_train *tr, double phi, double omega, double alpha) {
  double y[4];
  cd_cam_eval(tr->def.cam, phi, y);
  return contact_force(tr, phi, y, omega, alpha);
}

/* Every channel, from the cam's lift and its derivatives c[0..3] at phi. */
static void fill_channels(const cd_train *tr, const double c[4], double t, double phi, double omega, double alpha,
                          double alpha_dot, double torque, double *out) {
  const cd_train_terms *T = &tr->terms;
  const cd_train_def *d = &tr->def;
  double k = T->ratio, w2 = omega * omega;
  double v = c[1] * omega;
  double a = c[2] * w2 + c[1] * alpha;
  double j = c[3] * w2 * omega + 3.0 * c[2] * omega * alpha + c[1] * alpha_dot;
  double z = valve_lift(tr, c[0]), kv = valve_lifted(tr, c[0]) ? k : 0.0;   /* kv: the valve's share */
  double F = cd_train_gas_force(tr, phi);
  out[CD_CH_T] = t;
  out[CD_CH_PHI] = phi;
  out[CD_CH_OMEGA] = omega;
  out[CD_CH_ALPHA] = alpha;
  out[CD_CH_TAPPET_Y] = c[0];
  out[CD_CH_TAPPET_V] = v;
  out[CD_CH_TAPPET_A] = a;
  out[CD_CH_TAPPET_J] = j;
  out[CD_CH_ROCKER_PSI] = asin(c[0] / d->l1);
  out[CD_CH_VALVE_Z] = z;
  out[CD_CH_VALVE_V] = kv * v;
  out[CD_CH_VALVE_A] = kv * a;
  out[CD_CH_SPRING_DEF] = z + d->preload;
  out[CD_CH_SPRING_FORCE] = d->stiffness * (z + d->preload);
  out[CD_CH_SPRING_VEL] = kv * v;
  double B, dB;
  cd_train_reduced_mass(tr, c[0], &B, &dB);
  out[CD_CH_CONTACT] = B * a + 0.5 * dB * v * v +
                       (kv > 0.0 ? T->G3 - k * (T->G5 - d->stiffness * (z + d->preload) - F) : T->G3);
  out[CD_CH_TORQUE] = torque;
  cd_contact_forces(d->cam, phi, out[CD_CH_CONTACT], &out[CD_CH_NORMAL], &out[CD_CH_SIDE], &out[CD_CH_STRESS]);
  double ek = 0.5 * w2 * (T->A + B * c[1] * c[1]);
  double ep = T->G3 * c[0] - T->G5 * z + 0.5 * d->stiffness * (z + d->preload) * (z + d->preload) + F * z;
  out[CD_CH_EKIN] = ek;
  out[CD_CH_EPOT] = ep;
  out[CD_CH_ETOT] = ek + ep;
}

/* One channel, as fill_channels computes it (what a measure or an extreme
 * search asks for, sample after sample). */
static double one_channel(const cd_train *tr, const double c[4], double t, double phi, double omega, double alpha,
                          double alpha_dot, double torque, int ch) {
  const cd_train_terms *T = &tr->terms;
  const cd_train_def *d = &tr->def;
  double k = T->ratio;
  if (d->lash > 0.0 && ch >= CD_CH_VALVE_Z) {   /* the valve's channels, and what depends on them */
    double out[CD_NCHANNEL];
    fill_channels(tr, c, t, phi, omega, alpha, alpha_dot, torque, out);
    return out[ch];
  }
  switch (ch) {
    case CD_CH_T: return t;
    case CD_CH_PHI: return phi;
    case CD_CH_OMEGA: return omega;
    case CD_CH_ALPHA: return alpha;
    case CD_CH_TAPPET_Y: return c[0];
    case CD_CH_TAPPET_V: return c[1] * omega;
    case CD_CH_TAPPET_A: return c[2] * omega * omega + c[1] * alpha;
    case CD_CH_VALVE_Z: return k * c[0];
    case CD_CH_VALVE_V: return k * c[1] * omega;
    case CD_CH_VALVE_A: return k * (c[2] * omega * omega + c[1] * alpha);
    case CD_CH_SPRING_DEF: return k * c[0] + d->preload;
    case CD_CH_SPRING_FORCE: return d->stiffness * (k * c[0] + d->preload);
    case CD_CH_SPRING_VEL: return k * c[1] * omega;
    case CD_CH_TORQUE: return torque;
    case CD_CH_CONTACT: {
      double B, dB, v = c[1] * omega, a = c[2] * omega * omega + c[1] * alpha;
      cd_train_reduced_mass(tr, c[0], &B, &dB);
      return B * a + 0.5 * dB * v * v + static_load(tr, phi, c[0]);
    }
    default: {
      double out[CD_NCHANNEL];
      fill_channels(tr, c, t, phi, omega, alpha, alpha_dot, torque, out);
      return out[ch];
    }
  }
}

void cd_train_eval(const cd_train *tr, double t, double phi, double omega, double alpha,
                   double alpha_dot, double torque, double out[CD_NCHANNEL]) {
  double c[4];
  cd_cam_eval(tr->def.cam, phi, c);
  fill_channels(tr, c, t, phi, omega, alpha, alpha_dot, torque, out);
}

/* ------------------------------------------------------------ the model */

static const cd_train *train_of(const cd_history *h) { return (const cd_train *)cd_history_model(h); }

/* State (phi, omega), position first; a Lua torque's values as aux (the
 * function cannot be called again when the history is read). */
static int rigid_layout(const cd_model *m, const cd_run_def *r, int *dim, int *nq, int *naux) {
  (void)m;
  *dim = 2;
  *nq = 1;
  *naux = r->drive == CD_DRIVE_FUNCTION ? 1 : 0;
  return r->drive == CD_DRIVE_SPEED ? 1 : 0;
}

static int rigid_exact(const cd_history *h, double t, double *y, double *aux) {
  const cd_run_def *r = cd_history_run_def(h);
  (void)aux;
  y[0] = r->phi0 + r->speed * t;
  y[1] = r->speed;
  return CD_OK;
}

/* The drive's torque at a stored state: its law, or a Lua function's stored
 * values (interpolated between samples). */
static double state_torque(const cd_history *h, double t, const double *y, const double *aux) {
  const cd_run_def *r = cd_history_run_def(h);
  if (r->drive == CD_DRIVE_FUNCTION) return aux[0];
  int failed = 0;
  return cd_run_torque(r, t, y[0], y[1], &failed);
}

static void rigid_rates(const cd_history *h, double t, const double *y, const double *aux, double *f) {
  const cd_run_def *r = cd_history_run_def(h);
  f[0] = y[1];
  f[1] = r->drive == CD_DRIVE_SPEED ? 0.0 : cd_train_alpha(train_of(h), y[0], y[1], state_torque(h, t, y, aux));
}

/* One evaluation of the cam gives every channel; alpha's rate (for the
 * tappet's jerk in a dynamic run) takes a second, by a difference along the
 * motion, and only when the jerk is wanted. */
static void rigid_channels(const cd_history *h, double t, const double *y, const double *aux, int want, double *out) {
  const cd_train *tr = train_of(h);
  const cd_run_def *r = cd_history_run_def(h);
  double c[4];
  cd_cam_eval(tr->def.cam, y[0], c);
  if (r->drive == CD_DRIVE_SPEED) {
    if (want >= 0 && want != CD_CH_TORQUE) {
      out[want] = one_channel(tr, c, t, y[0], y[1], 0.0, 0.0, 0.0, want);
      return;
    }
    fill_channels(tr, c, t, y[0], y[1], 0.0, 0.0, 0.0, out);
    out[CD_CH_TORQUE] = c[1] * out[CD_CH_CONTACT];   /* M2 = A alpha + y' N, alpha = 0 */
    return;
  }
  double M = state_torque(h, t, y, aux);
  double B, dB;
  cd_train_reduced_mass(tr, c[0], &B, &dB);
  double L = static_load(tr, y[0], c[0]);
  double J = tr->terms.A + B * c[1] * c[1];
  double Jp2 = c[1] * (B * c[2] + 0.5 * dB * c[1] * c[1]);
  double alpha = (M - c[1] * L - Jp2 * y[1] * y[1]) / J;
  double adot = 0.0;
  if (want < 0 || want == CD_CH_TAPPET_J) {
    double e = 1e-7 * fmax(1e-6, 1.0 / fmax(fabs(y[1]), 1e-9));
    double y2[2] = {y[0] + e * y[1], y[1] + e * alpha}, f2[2];
    rigid_rates(h, t + e, y2, aux, f2);
    adot = (f2[1] - alpha) / e;
  }
  if (want >= 0) out[want] = one_channel(tr, c, t, y[0], y[1], alpha, adot, M, want);
  else fill_channels(tr, c, t, y[0], y[1], alpha, adot, M, out);
}

/* Channels ch[0..nch-1] at n <= CD_STATE_BLOCK states (t[j], phi = y[2j],
 * omega = y[2j + 1], aux[j]) into values[k * stride + j]: what a sweep's measures
 * ask at every sample of every run. One evaluation of the cam a state; the
 * terms the channels share (the drive's torque, alpha, the reduced mass, the
 * static load) computed once and only when a channel needs them; each
 * channel then one loop over the states. The tappet's jerk (a second
 * evaluation along the motion), the energies and the contact's normal, side
 * and stress take the general path (rigid_channels), state by state. */
static void rigid_states(const cd_history *h, size_t n, const double *t, const double *y, const double *aux,
                         const int *ch, int nch, double *values, size_t stride) {
  const cd_train *tr = train_of(h);
  const cd_run_def *r = cd_history_run_def(h);
  int dynamic = r->drive != CD_DRIVE_SPEED, general = 0;
  int need_alpha = 0, need_torque = 0, need_load = 0;
  for (int k = 0; k < nch; k++) {
    switch (ch[k]) {
      case CD_CH_ALPHA: case CD_CH_TAPPET_A: case CD_CH_VALVE_A: need_alpha = 1; break;
      case CD_CH_CONTACT: need_alpha = need_load = 1; break;
      case CD_CH_TORQUE: need_torque = 1; need_load |= !dynamic; break;
      case CD_CH_T: case CD_CH_PHI: case CD_CH_OMEGA: case CD_CH_TAPPET_Y: case CD_CH_TAPPET_V:
      case CD_CH_ROCKER_PSI: case CD_CH_VALVE_Z: case CD_CH_VALVE_V:
      case CD_CH_SPRING_FORCE: case CD_CH_SPRING_DEF: case CD_CH_SPRING_VEL: break;
      default: general = 1;
    }
  }
  general |= tr->def.lash > 0.0;   /* with lash every channel by the general path */
  if (general) {
    double out[CD_NCHANNEL];
    for (size_t j = 0; j < n; j++) {
      rigid_channels(h, t[j], y + 2 * j, aux ? aux + j : NULL, -1, out);
      for (int k = 0; k < nch; k++) values[(size_t)k * stride + j] = out[ch[k]];
    }
    return;
  }
  const cd_train_terms *T = &tr->terms;
  const cd_train_def *d = &tr->def;
  double c0[CD_STATE_BLOCK], c1[CD_STATE_BLOCK], c2[CD_STATE_BLOCK];
  double M[CD_STATE_BLOCK], alpha[CD_STATE_BLOCK], B[CD_STATE_BLOCK], dB[CD_STATE_BLOCK], L[CD_STATE_BLOCK];
  for (size_t j = 0; j < n; j++) {
    double c[4];
    cd_cam_eval(d->cam, y[2 * j], c);
    c0[j] = c[0];
    c1[j] = c[1];
    c2[j] = c[2];
  }
  need_load |= dynamic && need_alpha;
  need_alpha &= dynamic;
  need_torque = dynamic && (need_alpha || need_torque);
  for (size_t j = 0; j < n; j++) {
    B[j] = T->B;
    dB[j] = 0.0;
    L[j] = 0.0;
    M[j] = 0.0;
    alpha[j] = 0.0;
  }
  if (need_load) {
    if (d->rocker_exact)
      for (size_t j = 0; j < n; j++) cd_train_reduced_mass(tr, c0[j], &B[j], &dB[j]);
    for (size_t j = 0; j < n; j++) L[j] = static_load(tr, y[2 * j], c0[j]);
  }
  if (need_torque) {
    switch (r->drive) {
      case CD_DRIVE_TORQUE: for (size_t j = 0; j < n; j++) M[j] = r->torque; break;
      case CD_DRIVE_MOTOR:
        for (size_t j = 0; j < n; j++) M[j] = r->stall * (1.0 - y[2 * j + 1] / r->no_load_speed);
        break;
      default: for (size_t j = 0; j < n; j++) M[j] = state_torque(h, t[j], y + 2 * j, aux ? aux + j : NULL);
    }
  }
  if (need_alpha)
    for (size_t j = 0; j < n; j++) {
      double w = y[2 * j + 1];
      double J = T->A + B[j] * c1[j] * c1[j];
      double Jp2 = c1[j] * (B[j] * c2[j] + 0.5 * dB[j] * c1[j] * c1[j]);
      alpha[j] = (M[j] - c1[j] * L[j] - Jp2 * w * w) / J;
    }
  double kr = T->ratio;
  for (int k = 0; k < nch; k++) {
    double *v = values + (size_t)k * stride;
    switch (ch[k]) {
      case CD_CH_T: for (size_t j = 0; j < n; j++) v[j] = t[j]; break;
      case CD_CH_PHI: for (size_t j = 0; j < n; j++) v[j] = y[2 * j]; break;
      case CD_CH_OMEGA: for (size_t j = 0; j < n; j++) v[j] = y[2 * j + 1]; break;
      case CD_CH_ALPHA: for (size_t j = 0; j < n; j++) v[j] = alpha[j]; break;
      case CD_CH_TAPPET_Y: for (size_t j = 0; j < n; j++) v[j] = c0[j]; break;
      case CD_CH_TAPPET_V: for (size_t j = 0; j < n; j++) v[j] = c1[j] * y[2 * j + 1]; break;
      case CD_CH_TAPPET_A:
        for (size_t j = 0; j < n; j++) {
          double w = y[2 * j + 1];
          v[j] = c2[j] * w * w + c1[j] * alpha[j];
        }
        break;
      case CD_CH_ROCKER_PSI: for (size_t j = 0; j < n; j++) v[j] = asin(c0[j] / d->l1); break;
      case CD_CH_VALVE_Z: for (size_t j = 0; j < n; j++) v[j] = kr * c0[j]; break;
      case CD_CH_VALVE_V: for (size_t j = 0; j < n; j++) v[j] = kr * c1[j] * y[2 * j + 1]; break;
      case CD_CH_VALVE_A:
        for (size_t j = 0; j < n; j++) {
          double w = y[2 * j + 1];
          v[j] = kr * (c2[j] * w * w + c1[j] * alpha[j]);
        }
        break;
      case CD_CH_SPRING_DEF: for (size_t j = 0; j < n; j++) v[j] = kr * c0[j] + d->preload; break;
      case CD_CH_SPRING_FORCE: for (size_t j = 0; j < n; j++) v[j] = d->stiffness * (kr * c0[j] + d->preload); break;
      case CD_CH_SPRING_VEL: for (size_t j = 0; j < n; j++) v[j] = kr * c1[j] * y[2 * j + 1]; break;
      case CD_CH_TORQUE:
        if (dynamic) {
          for (size_t j = 0; j < n; j++) v[j] = M[j];
        } else {
          /* M2 = A alpha + y' N with alpha = 0 (as rigid_channels has it) */
          for (size_t j = 0; j < n; j++) {
            double w = y[2 * j + 1], tv = c1[j] * w, a = c2[j] * w * w;
            v[j] = c1[j] * (B[j] * a + 0.5 * dB[j] * tv * tv + L[j]);
          }
        }
        break;
      case CD_CH_CONTACT:
        for (size_t j = 0; j < n; j++) {
          double w = y[2 * j + 1], tv = c1[j] * w, a = c2[j] * w * w + c1[j] * alpha[j];
          v[j] = B[j] * a + 0.5 * dB[j] * tv * tv + L[j];
        }
        break;
      default: for (size_t j = 0; j < n; j++) v[j] = NAN;
    }
  }
}

/* Several channels at one state (cd_history_sample_set). */
static void rigid_channel_set(const cd_history *h, double t, const double *y, const double *aux, const int *ch, int n,
                              double *values) {
  rigid_states(h, 1, &t, y, aux, ch, n, values, 1);
}

/* Fine enough for every feature, for extremes (each polished by Brent's
 * method between its grid neighbours): half a degree, or a sixteenth of the
 * cam's shortest feature. The contact check scans twice as fine. */
static double rigid_scan_step(const cd_history *h) {
  const cd_run_def *r = cd_history_run_def(h);
  double a = fmin(0.5 * CD_PI / 180.0, cd_cam_feature_angle(train_of(h)->def.cam) / 16.0);
  if (r->drive == CD_DRIVE_SPEED) return a / r->speed;
  /* a dynamic run: at its fastest */
  double w = cd_history_state_max_abs(h, 1);
  return w > 0.0 ? a / w : 0.0;
}

/* At constant speed every channel but t and phi is a function of phi mod
 * 2 pi (the cam and a tabulated gas force are periodic): one revolution
 * holds its extremes. */
static double rigid_scan_period(const cd_history *h, int ch) {
  const cd_run_def *r = cd_history_run_def(h);
  if (r->drive != CD_DRIVE_SPEED || ch == CD_CH_T || ch == CD_CH_PHI) return 0.0;
  return CD_TWO_PI / r->speed;
}

static double m_lost(const cd_history *h) {
  double t, p;
  return cd_history_contact_lost(h, &t, &p) ? 1.0 : 0.0;
}
static double m_lost_t(const cd_history *h) {
  double t, p;
  return cd_history_contact_lost(h, &t, &p) ? t : NAN;
}
static double m_lost_phi(const cd_history *h) {
  double t, p;
  return cd_history_contact_lost(h, &t, &p) ? p : NAN;
}

static const cd_named_measure rigid_measures[] = {
  {"contact_lost", "", m_lost}, {"contact_lost.t", "s", m_lost_t}, {"contact_lost.phi", "rad", m_lost_phi},
};
static const char *const rigid_events[] = {"contact_lost", "contact_regained"};

static cd_history *rigid_run(const cd_model *m, const cd_run_def *r, cd_error *err) {
  return cd_train_run((const cd_train *)m, r, err);
}

static const cd_model_type rigid_type = {
  .name = "valvetrain", .nchannel = CD_NCHANNEL, .channel_name = channel_names, .channel_unit = channel_units,
  .nevent_kind = 2, .event_kind_name = rigid_events,
  .nmeasure = 3, .measure = rigid_measures,
  .layout = rigid_layout, .run = rigid_run, .rates = rigid_rates, .channels = rigid_channels,
  .channel_set = rigid_channel_set, .exact = rigid_exact, .scan_step = rigid_scan_step,
  .scan_period = rigid_scan_period,
  .channel_states = rigid_states,
};

void cd_contact_forces(const cd_cam *cam, double phi, double axial, double *normal, double *side, double *stress) {
  double a = cd_cam_pressure_angle(cam, phi);
  *normal = axial / cos(a);
  *side = axial * tan(a);
  *stress = cd_cam_contact_stress(cam, phi, *normal);
}

double cd_cam_feature_angle(const cd_cam *cam) {
  switch (cd_cam_kind_of(cam)) {
    case CD_CAM_SEGMENTS: {
      double a = CD_TWO_PI;
      for (int i = 0; i < cd_cam_segment_count(cam); i++) a = fmin(a, cd_cam_segment(cam, i)->beta);
      return a;
    }
    case CD_CAM_SPLINE: return CD_TWO_PI / cd_cam_spline_points(cam);
    default: return CD_TWO_PI / 4.0;
  }
}

int cd_history_contact_lost(const cd_history *h, double *t, double *phi) {
  if (!cd_model_train(cd_history_model(h))) return 0;
  const cd_event_record *e = cd_history_find_event(h, CD_RIGID_EV_LOST, -HUGE_VAL);
  if (!e) return 0;
  *t = e->t;
  *phi = e->phi;
  return 1;
}

/* ---------------------------------------------------------------- runs */

/* What limits a run's accuracy is its integration, not its output spacing:
 * the engine steps freely and a history reads its state on the engine's own
 * interpolant, and extremes are searched on a grid fine for the cam whatever
 * the samples. Only rk4's fixed step (h, or the output spacing without it)
 * must resolve the cam: at most a quarter of its shortest feature and 30
 * degrees of cam angle at the run's speed. */
int cd_run_check_fixed_step(const cd_cam *cam, const cd_run_def *r, cd_error *err) {
  if (r->method != CD_METHOD_RK4) return CD_OK;
  double w = r->drive == CD_DRIVE_SPEED ? r->speed : fabs(r->omega0);
  if (!(w > 0)) return CD_OK;
  double lim = fmin(cd_cam_feature_angle(cam) / 4.0, 30.0 * CD_PI / 180.0);
  double hs = r->h > 0 ? r->h : r->step, a = w * hs;
  if (a > lim * (1.0 + 1e-9))
    return cd_fail(err, CD_EINVAL,
                   "rk4's fixed step (%s = %.6g s) turns the cam %.4g deg at %.6g rad/s, coarser than the cam allows "
                   "(%.4g deg: a quarter of its shortest feature, at most 30 deg): give h = %.3g s, or an "
                   "adaptive method (method = \"rk8pd\")",
                   r->h > 0 ? "h" : "the output step", hs, a * 180.0 / CD_PI, w, lim * 180.0 / CD_PI,
                   0.999 * lim / w);
  return CD_OK;
}

static int record_event(cd_history *h, int kind, double t, double phi) {
  cd_event_record e = {kind, t, phi, 0.0, 0.0};
  return cd_history_add_event(h, &e);
}

/* N(t) of a kinematic run, exact from the cam. */
static double kin_contact(double t, void *ctx) {
  const cd_history *h = ctx;
  const cd_run_def *r = cd_history_run_def(h);
  return cd_train_contact_force(train_of(h), r->phi0 + r->speed * t, r->speed, 0.0);
}

/* Every change of sign of N over a kinematic run, on a grid fine enough for
 * the cam's features (not the output samples), each polished by Brent. */
static int kinematic_contact(cd_history *h, cd_error *err) {
  const cd_run_def *r = cd_history_run_def(h);
  double s = fmin(0.25 * CD_PI / 180.0, cd_cam_feature_angle(train_of(h)->def.cam) / 16.0) / r->speed;
  double n = ceil(r->t_end / s);
  if (n > 5e7) n = 5e7;
  size_t m = (size_t)n;
  double prev = kin_contact(0.0, h), tprev = 0.0;
  if (prev < 0.0 && record_event(h, CD_RIGID_EV_LOST, 0.0, r->phi0)) goto oom;
  for (size_t i = 1; i <= m; i++) {
    if ((i & 65535) == 0 && cd_interrupt_pending()) return cd_fail(err, CD_EINTERRUPTED, "interrupted");
    double t = i == m ? r->t_end : r->t_end * (double)i / (double)m;
    double N = kin_contact(t, h);
    if ((prev >= 0.0) != (N >= 0.0)) {
      double te = t;   /* (no root in the bracket: where the scan saw the change) */
      cd_find_root(kin_contact, h, tprev, t, &te);
      if (record_event(h, N < 0.0 ? CD_RIGID_EV_LOST : CD_RIGID_EV_REGAINED, te, r->phi0 + r->speed * te)) goto oom;
    }
    prev = N;
    tprev = t;
  }
  return CD_OK;
oom:
  return cd_fail(err, CD_ENOMEM, "out of memory for the events");
}

/* The dynamic run's right-hand side and events, on the engine. */
typedef struct rigid_ctx {
  const cd_train *tr;
  const cd_run_def *run;
  cd_history *h;
  int failed;           /* 1: callback failed, 2: returned non-finite, 3: non-finite acceleration,
                           4: out of memory */
  double fail_t, fail_phi, fail_omega;
  /* the last rhs call's state and what it found: the torque for the point
     that follows, the contact force for the events at the same state */
  double last_t, last_phi, last_omega, last_M, last_N;
} rigid_ctx;

/* alpha and the contact force N from one evaluation of the cam. */
static double alpha_and_contact(const cd_train *tr, double phi, double omega, double torque, double *N) {
  double y[4], B = tr->terms.B, dB = 0.0;
  cd_cam_eval(tr->def.cam, phi, y);
  if (tr->def.rocker_exact || tr->def.lash > 0.0) cd_train_reduced_mass(tr, y[0], &B, &dB);
  double L = static_load(tr, phi, y[0]);
  double J = tr->terms.A + B * y[1] * y[1];
  double Jp2 = y[1] * (B * y[2] + 0.5 * dB * y[1] * y[1]);
  double a = (torque - y[1] * L - Jp2 * omega * omega) / J;
  double yt = y[1] * omega;
  *N = B * (y[2] * omega * omega + y[1] * a) + 0.5 * dB * yt * yt + L;
  return a;
}

/* (inlined into rigid_rhs_events, which the engine calls at every stage) */
#if defined(__GNUC__)
__attribute__((always_inline)) inline
#endif
static int rigid_rhs(double t, const double *y, double *f, void *p) {
  rigid_ctx *c = p;
  const cd_run_def *r = c->run;
  int failed = 0;
  /* the drive's torque (its law written out for the common drives: this
     runs some twenty times a step) */
  double M = r->drive == CD_DRIVE_MOTOR ? r->stall * (1.0 - y[1] / r->no_load_speed)
             : r->drive == CD_DRIVE_TORQUE ? r->torque : cd_run_torque(r, t, y[0], y[1], &failed);
  if (failed || !isfinite(M)) {
    c->failed = failed ? 1 : 2;
    c->fail_t = t;
    return CD_ECALLBACK;
  }
  f[0] = y[1];
  f[1] = alpha_and_contact(c->tr, y[0], y[1], M, &c->last_N);
  c->last_t = t;
  c->last_phi = y[0];
  c->last_omega = y[1];
  c->last_M = M;
  /* one test for all three: a non-finite phi or omega makes alpha non-finite
     (the cam at a non-finite angle, omega squared), and 0 * x is 0 only for
     a finite x */
  if (!(0.0 * (f[1] + y[0] + y[1]) == 0.0)) {
    c->failed = 3;
    c->fail_t = t;
    c->fail_phi = y[0];
    c->fail_omega = y[1];
    return CD_EINTEGRATION;
  }
  return CD_OK;
}

/* The right-hand side and the contact force (the event) from one
 * evaluation of the cam: the engine reads it at every stage. */
static int rigid_rhs_events(double t, const double *y, double *f, double *g, void *p) {
  int st = rigid_rhs(t, y, f, p);
  g[0] = ((const rigid_ctx *)p)->last_N;
  return st;
}

static int rigid_fail(void *p, cd_error *err) {
  rigid_ctx *c = p;
  switch (c->failed) {
    case 1: cd_fail(err, CD_ECALLBACK, "the torque function failed at t = %.9g s", c->fail_t); return 1;
    case 2:
      cd_fail(err, CD_ECALLBACK, "the torque function returned a non-finite value at t = %.9g s", c->fail_t);
      return 1;
    case 3:
      cd_fail(err, CD_EINTEGRATION,
              "integration failed at t = %.9g s: the motion diverged (phi = %g rad, omega = %g rad/s give a "
              "non-finite acceleration); check the torque and the masses",
              c->fail_t, c->fail_phi, c->fail_omega);
      return 1;
    case 4: cd_fail(err, CD_ENOMEM, "out of memory for the history"); return 1;
    default: return 0;
  }
}

static void rigid_events_fn(double t, const double *y, const double *f, double *g, void *p) {
  rigid_ctx *c = p;
  if (c->last_t == t && c->last_phi == y[0] && c->last_omega == y[1]) g[0] = c->last_N;
  else g[0] = cd_train_contact_force(c->tr, y[0], y[1], f[1]);
}

static int rigid_on_event(int k, int dir, double t, double *y, const double *f, void *p) {
  rigid_ctx *c = p;
  (void)k;
  (void)f;
  if (record_event(c->h, dir < 0 ? CD_RIGID_EV_LOST : CD_RIGID_EV_REGAINED, t, y[0])) {
    c->failed = 4;
    return CD_ENOMEM;
  }
  return CD_EVENT_CONTINUE;
}

/* A point of the history; a Lua torque's value comes from the right-hand
 * side just evaluated at this state (point_rates), so Lua is not called twice. */
static int rigid_point(double t, const double *y, const double *f, void *p) {
  rigid_ctx *c = p;
  (void)f;
  double M = c->last_M;
  if (c->run->drive == CD_DRIVE_FUNCTION && !(c->last_t == t && c->last_phi == y[0] && c->last_omega == y[1])) {
    int failed = 0;
    M = cd_run_torque(c->run, t, y[0], y[1], &failed);
  }
  if (cd_history_append(c->h, t, y, &M)) {
    c->failed = 4;
    return CD_ENOMEM;
  }
  return CD_OK;
}

/* The grid samples of a step at once (drives whose torque the history can
 * recompute: nothing kept beside the state). */
static int rigid_points(size_t n, const double *t, const double *y, void *p) {
  rigid_ctx *c = p;
  if (cd_history_append_points(c->h, n, t, y, NULL)) {
    c->failed = 4;
    return CD_ENOMEM;
  }
  return CD_OK;
}

static const char *rigid_event_name(int k, void *p) {
  (void)k;
  (void)p;
  return "the contact force";
}

cd_history *cd_train_run(const cd_train *tr, const cd_run_def *r, cd_error *err) {
  size_t n;
  if (cd_run_check(r, &n, err) || cd_run_check_fixed_step(tr->def.cam, r, err)) return NULL;
  cd_init();
  cd_history *h = cd_history_new(&tr->base, r, n, err);
  if (!h) return NULL;
  if (r->drive == CD_DRIVE_SPEED) {
    for (size_t i = 0; i < n; i++) {
      if ((i & 65535) == 0 && cd_interrupt_pending()) {
        cd_history_destroy(h);
        cd_fail(err, CD_EINTERRUPTED, "interrupted");
        return NULL;
      }
      if (cd_history_append(h, cd_run_sample_time(r, i, n), NULL, NULL)) {
        cd_history_destroy(h);
        cd_fail(err, CD_ENOMEM, "out of memory for %zu samples", n);
        return NULL;
      }
    }
    if (kinematic_contact(h, err)) {
      cd_history_destroy(h);
      return NULL;
    }
    return h;
  }
  rigid_ctx c;
  memset(&c, 0, sizeof c);
  c.tr = tr;
  c.run = cd_history_run_def(h);
  c.h = h;
  c.last_t = NAN;
  static const int dir[1] = {0};
  cd_ode ode = {.dim = 2, .rhs = rigid_rhs, .nevent = 1, .direction = dir, .events = rigid_events_fn,
                .rhs_events = rigid_rhs_events,
                .on_event = rigid_on_event, .point = rigid_point, .point_rates = r->drive == CD_DRIVE_FUNCTION ? 2 : 0,
                .points = r->drive == CD_DRIVE_FUNCTION ? NULL : rigid_points,
                .fail = rigid_fail, .event_name = rigid_event_name, .ctx = &c,
                .piece = cd_history_piece_sink, .piece_ctx = h};
  cd_engine_def d = cd_engine_def_of_run(r);
  double y0[2] = {r->phi0, r->omega0};
  {
    /* lost from the start: the engine only sees changes of sign */
    double f0[2];
    if (rigid_rhs(0.0, y0, f0, &c) == CD_OK && cd_train_contact_force(tr, y0[0], y0[1], f0[1]) < 0.0 &&
        record_event(h, CD_RIGID_EV_LOST, 0.0, y0[0])) {
      cd_history_destroy(h);
      cd_fail(err, CD_ENOMEM, "out of memory for the events");
      return NULL;
    }
    c.failed = 0;
  }
  cd_engine_stats st;
  int status = cd_engine_run(&ode, &d, y0, &st, err);
  if (status) {
    cd_history_destroy(h);
    return NULL;
  }
  cd_history_stats hs = {st.steps, st.rejected, st.rhs_evals, st.events};
  cd_history_set_stats(h, &hs);
  return h;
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
