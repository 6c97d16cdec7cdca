/* cd_compliant.c — the compliant valve train: unilateral contacts, lash,
 * seat impact and a discretized spring, on the run engine. */
#include "cd_compliant.h"

#include "cd_alloc.h"
#include "cd_engine.h"
#include "cd_util.h"

#include <float.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multiroots.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAXEL = 100, NX = 7 };   /* spring elements; extra states, at most */

/* The Hunt-Crossley damping of a contact at rest, or after an impact slower
 * than this, is that of an impact at this speed (lambda = alpha / v_i would
 * grow without bound), m/s. */
#define V_FLOOR 1e-3

typedef struct law {
  double k, e, c;       /* stiffness, exponent, dashpot coefficient */
  double alpha;         /* Hunt-Crossley lambda v_i (0: the dashpot) */
} law;

struct cd_compliant {
  cd_model base;        /* first: a compliant train is a model */
  cd_compliant_def def;
  cd_compliant_terms terms;
  const cd_train_def *td;
  cd_train_terms tt;
  law cam, link, seat;
  int n;
  double inv_m1, inv_m2, inv_me;   /* 1/kg, for the right-hand side */
  double ramp;          /* m of cam lift: the top of the cam's ramps (ramp_height) */
};

static const cd_model_type compliant_type;

const cd_model *cd_compliant_model(const cd_compliant *ct) { return &ct->base; }
const cd_model_type *cd_compliant_type(void) { return &compliant_type; }
const cd_compliant_def *cd_compliant_get_def(const cd_compliant *ct) { return &ct->def; }
cd_compliant_terms cd_compliant_get_terms(const cd_compliant *ct) { return ct->terms; }

cd_compliant_def cd_compliant_def_default(void) {
  cd_compliant_def d;
  memset(&d, 0, sizeof d);
  d.cam.stiffness = 1e8;
  d.cam.exponent = 1.0;
  d.cam.damping = -1.0;          /* from a damping ratio (see docs) */
  d.cam.damping_ratio = 0.05;
  d.link.stiffness = 2e7;
  d.link.exponent = 1.0;
  d.link.damping = -1.0;
  d.link.damping_ratio = 0.05;
  d.seat.damping = -1.0;
  d.seat.damping_ratio = 0.05;
  d.seat.stiffness = 5e7;
  d.seat.exponent = 1.0;
  d.seat.restitution = 0.3;
  d.spring_damping_ratio = 0.02;
  return d;
}

/* ------------------------------------------------------------ laws */

/* Hunt-Crossley's alpha = lambda v_i for restitution r solves
 *   phi(alpha) = phi(-alpha r),  phi(x) = x - ln(1 + x)
 * (theory.md, "Contacts"): one root in (0, 1/r). Two regimes need care. Near
 * r = 1 both sides are alpha^2/2 to first order and the root, about
 * 1.5 (1 - r), is a cancellation: the residual is divided by alpha^2 and
 * summed as its series. For small r the root lies within about e^(-1/r) of
 * 1/r, closer than a double can tell apart from it (from r = 0.027 down), and
 * a bracket in alpha misses it: there the unknown is u = -ln(1 - alpha r),
 * which spreads that sliver over (0, 1/r). */

/* phi(x) = x - ln(1 + x), accurate for small |x| too. */
static double hc_phi(double x) {
  if (fabs(x) > 0.1) return x - log1p(x);
  double s = 0.0, p = x * x;
  for (int k = 2; k < 40; k++, p *= -x) {
    double t = p / k;
    s += t;
    if (fabs(t) < 1e-18 * fabs(s)) break;
  }
  return s;
}

/* (phi(a) - phi(-a r)) / a^2 = sum over k >= 2 of a^(k-2) ((-1)^k - r^k) / k,
 * for r >= 0.5 (the root a <= 1.44, a r < 0.72); its limit at a = 0 is
 * (1 - r^2) / 2. */
static double hc_scaled(double a, void *p) {
  double r = *(const double *)p;
  if (a > 0.1) return (hc_phi(a) - hc_phi(-a * r)) / (a * a);
  double s = (1.0 - r) * (1.0 + r) / 2.0, ak = a, rk = r * r;
  for (int k = 3; k < 60; k++, ak *= a) {
    rk *= r;
    double t = ak * ((k % 2 ? -1.0 : 1.0) - rk) / k;
    s += t;
    if (fabs(t) < 1e-18 * fabs(s)) break;
  }
  return s;
}

/* phi(a(u)) - phi(-(1 - e^(-u))), a(u) = (1 - e^(-u)) / r, for r < 0.5 and
 * u >= 0.1 (the root is beyond 1.26): phi(-(1 - e^(-u))) = u - (1 - e^(-u)),
 * without the logarithm of a number that rounds to 0. */
static double hc_gap(double u, void *p) {
  double r = *(const double *)p;
  double s = -expm1(-u), a = s / r;
  return hc_phi(a) - (u - s);
}

double cd_hunt_crossley_alpha(double r) {
  if (!(r > 0.0)) return NAN;
  if (r >= 1.0) return 0.0;
  double x = NAN;
  if (r >= 0.5) {
    /* h(0) = (1 - r^2)/2 > 0; at a = 0.999/r, phi(-a r) = 5.9 beats phi(a) <= 1 */
    if (cd_find_root(hc_scaled, &r, 0.0, 0.999 / r, &x)) return NAN;
    return x;
  }
  /* g(0.1) > 0 for every r < 0.5 (phi grows with a); at u = 1/r - ln(1 + 1/r) + 2,
     g <= phi(1/r) - (u - 1) = -1. Beyond r < 1/DBL_MAX alpha = 1/r overflows:
     +inf. */
  double inv = 1.0 / r;
  if (!isfinite(inv)) return HUGE_VAL;
  if (cd_find_root(hc_gap, &r, 0.1, inv - log1p(inv) + 2.0, &x)) return NAN;
  return -expm1(-x) * inv;
}

/* d^e for d > 0: the linear law and Hertz's point contact without pow (the
 * right-hand side's costliest call). */
static inline double law_pow(const law *L, double d) {
  if (L->e == 1.0) return d;
  if (L->e == 1.5) return d * sqrt(d);
  return pow(d, L->e);
}

/* The force of a contact of penetration d and rate dd (> 0 closing), never
 * pulling; *P the power it dissipates (the work the bodies lose beyond what
 * the contact stores). */
static double contact_force(const law *L, double d, double dd, double vi, double *P) {
  if (!(d > 0.0)) {
    *P = 0.0;
    return 0.0;
  }
  double ke = L->k * law_pow(L, d);
  double F = L->alpha > 0.0 ? ke * (1.0 + L->alpha / vi * dd) : ke + L->c * dd;
  if (F < 0.0) F = 0.0;
  *P = (F - ke) * dd;
  return F;
}

/* The same law as a run integrates it: each contact held closed or open
 * from one of its events to the next (the sign of its impact-speed state vi).
 * Open, no force; closed, the law's smooth continuation (k sign(d) |d|^e,
 * the damping unclamped), which may pull beyond the instant the contact lets
 * go. That instant is an event of the run (the indicator below changes
 * sign), where the engine cuts the step and restarts with the contact open,
 * so on the motion kept the force is contact_force's; but no step ever
 * straddles a kink of the force, which error control would meet with a
 * cascade of rejected, ever shorter steps at every switch. The elastic
 * energy a contact still holds when its damping lets go (d > 0) is counted
 * as dissipated at that event (c_on_event), so an open contact stores none. */
static inline double contact_force_held(const law *L, double d, double dd, double vi, double *P) {
  if (!(vi > 0.0)) {
    *P = 0.0;
    return 0.0;
  }
  /* a trial step far too long for a closed contact (the first after an
     impact is as long as the flight's steps) may take the continuation
     anywhere: bounded by forces and powers no contact reaches, its rates
     stay finite and error control rejects the step, instead of an overflow
     ending the run */
  const double big = 1e30;    /* N, W */
  if (!(fabs(d) <= 1e3)) d = d > 0.0 ? 1e3 : -1e3;   /* m */
  double ke = L->k * (d > 0.0 ? law_pow(L, d) : -law_pow(L, -d));
  double damp = L->alpha > 0.0 ? ke * L->alpha / vi : L->c;   /* N s/m */
  double F = ke + damp * dd, Pw = damp * dd * dd;
  if (!(fabs(F) <= big)) F = F > 0.0 ? big : -big;
  *P = fabs(Pw) <= big ? Pw : big;
  return F;
}

/* Positive while the contact presses (the force over k), negative while open
 * (the gap): an event function whose zeros are contact and separation. */
static double contact_indicator(const law *L, double d, double dd, double vi) {
  if (!(d > 0.0)) return d;
  double de = law_pow(L, d);
  return L->alpha > 0.0 ? de * (1.0 + L->alpha / vi * dd) : de + L->c / L->k * dd;
}

static double contact_energy(const law *L, double d) {
  if (!(d > 0.0)) return 0.0;
  return L->k * pow(d, L->e + 1.0) / (L->e + 1.0);
}

/* ------------------------------------------------------------ building */

static int check_law(const cd_contact_def *c, const char *name, int hc_ok, cd_error *err) {
  if (!(c->stiffness > 0.0 && isfinite(c->stiffness)))
    return cd_fail(err, CD_EINVAL, "%s.stiffness must be > 0 (got %g)", name, c->stiffness);
  if (!(c->exponent >= 1.0 && c->exponent <= 3.0))
    return cd_fail(err, CD_EINVAL, "%s.exponent must be from 1 (linear) to 3; 1.5 is Hertz's point contact (got %g)",
                   name, c->exponent);
  if (!((c->damping >= 0.0 || c->damping == -1.0) && isfinite(c->damping)))
    return cd_fail(err, CD_EINVAL, "%s.damping must be >= 0 N s/m (got %g)", name, c->damping);
  if (c->damping < 0.0 && c->restitution == 0.0 && !(c->damping_ratio >= 0.0 && c->damping_ratio < 10.0))
    return cd_fail(err, CD_EINVAL, "%s.damping_ratio must be from 0 to 10 (got %g)", name, c->damping_ratio);
  if (!(c->restitution >= 0.0 && c->restitution <= 1.0))
    return cd_fail(err, CD_EINVAL, "%s.restitution must be in (0, 1] (got %g)", name, c->restitution);
  /* Hunt-Crossley's damping grows as 1/r: below a billionth the contact
     stops an impact within atoms' widths, faster than any step follows, and
     the impact is plastic for every purpose */
  if (c->restitution > 0.0 && c->restitution < CD_MIN_RESTITUTION)
    return cd_fail(err, CD_EINVAL, "%s.restitution = %g is too small to compute: below %g the impact keeps less than a "
                   "billionth of its speed (plastic for every purpose) and its damping outgrows any step; give %g",
                   name, c->restitution, CD_MIN_RESTITUTION, CD_MIN_RESTITUTION);
  if (c->restitution > 0.0 && !hc_ok)
    return cd_fail(err, CD_EINVAL, "%s takes damping, not restitution", name);
  if (c->restitution > 0.0 && c->damping > 0.0)
    return cd_fail(err, CD_EINVAL, "%s: give damping (a dashpot) or restitution (Hunt-Crossley), not both", name);
  return CD_OK;
}

/* The top of a valve cam's ramps, m of cam lift: where the flank begins.
 * A ramp is the lift's gentle start and end (0.2 to 0.4 mm at the valve, at
 * a low, nearly constant velocity) that takes the lash up and sets the
 * seating speed; the flank's acceleration pulse follows. Walking from the
 * lowest lift forwards (the opening) and backwards (the closing), the ramp
 * ends where the acceleration first reaches half its largest value: 0 for an
 * eccentric cam (its largest acceleration is at its lowest point), a few
 * hundredths of a millimetre for a cam without ramps, the ramp's height for
 * one with them. The higher of the two sides. */
static double ramp_height(const cd_cam *cam) {
  enum { N = 7200 };
  double c[4], ymin = HUGE_VAL, amax = -HUGE_VAL;
  int imin = 0;
  for (int i = 0; i < N; i++) {
    cd_cam_eval(cam, CD_TWO_PI * i / N, c);
    if (c[0] < ymin) { ymin = c[0]; imin = i; }
    if (c[2] > amax) amax = c[2];
  }
  if (!(amax > 0.0)) return ymin;
  double top = ymin;
  for (int dir = -1; dir <= 1; dir += 2) {
    for (int j = 0; j < N; j++) {
      cd_cam_eval(cam, CD_TWO_PI * (imin + dir * j) / N, c);
      if (c[2] >= 0.5 * amax) {
        if (c[0] > top) top = c[0];
        break;
      }
    }
  }
  return top;
}

static law make_law(const cd_contact_def *c) {
  law L = {c->stiffness, c->exponent, c->damping, 0.0};
  if (c->restitution > 0.0) {
    L.alpha = cd_hunt_crossley_alpha(c->restitution);
    L.c = 0.0;
  }
  return L;
}

cd_compliant *cd_compliant_create(const cd_compliant_def *def, cd_error *err) {
  if (!def->train) {
    cd_fail(err, CD_EINVAL, "a train is required");
    return NULL;
  }
  if (check_law(&def->cam, "contact", 1, err) || check_law(&def->link, "link", 1, err) ||
      check_law(&def->seat, "seat", 1, err))
    return NULL;
  if (!(def->lash >= 0.0 && isfinite(def->lash))) {
    cd_fail(err, CD_EINVAL, "link.lash must be >= 0 m (got %g)", def->lash);
    return NULL;
  }
  if (!(def->spring_mass >= 0.0 && isfinite(def->spring_mass))) {
    cd_fail(err, CD_EINVAL, "spring.mass must be >= 0 kg (got %g)", def->spring_mass);
    return NULL;
  }
  if (def->elements < 0 || def->elements > MAXEL) {
    cd_fail(err, CD_EINVAL, "spring.elements must be a whole number from 0 to %d (got %d)", MAXEL, def->elements);
    return NULL;
  }
  if (def->elements > 0 && !(def->spring_mass > 0.0)) {
    cd_fail(err, CD_EINVAL, "spring.elements = %d needs spring.mass > 0 (the coils' mass)", def->elements);
    return NULL;
  }
  if (!(def->spring_damping_ratio >= 0.0 && def->spring_damping_ratio < 1.0)) {
    cd_fail(err, CD_EINVAL, "spring.damping_ratio must be in [0, 1) (got %g)", def->spring_damping_ratio);
    return NULL;
  }
  const cd_train_def *td = cd_train_get_def(def->train);
  double zmax = cd_train_get_terms(def->train).ratio * cd_cam_max_lift(td->cam);
  if (!(def->lash < zmax)) {
    cd_fail(err, CD_EINVAL, "link.lash (%g m) is not smaller than the valve's whole lift (%g m): the cam could never "
            "open it (lash is in m: 0.2*mm)", def->lash, zmax);
    return NULL;
  }
  if (!(def->coil_bind >= 0.0 && isfinite(def->coil_bind))) {
    cd_fail(err, CD_EINVAL, "spring.travel_to_solid must be > 0 m: the valve's lift from its seat at which the coils "
            "bind (installed height minus solid height) (got %g)", def->coil_bind);
    return NULL;
  }
  cd_compliant *ct = cd_calloc(1, sizeof *ct);
  if (!ct) {
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  ct->base.type = &compliant_type;
  ct->def = *def;
  ct->td = td;
  ct->tt = cd_train_get_terms(def->train);
  ct->n = def->elements;
  cd_compliant_terms *T = &ct->terms;
  T->ratio = ct->tt.ratio;
  T->m1 = ct->tt.B_tappet + ct->tt.B_rocker;
  T->m2 = td->valve_mass + (ct->n == 0 ? def->spring_mass / 3.0 : 0.0);
  if (!(T->m1 > 0.0) || !(T->m2 > 0.0)) {
    cd_fail(err, CD_EINVAL, "the compliant model needs mass on both sides of the link: tappet_mass or rocker.inertia "
                            "(got %g kg), and valve_mass (got %g kg)", T->m1, T->m2);
    cd_free(ct);   /* after the message: T points into ct */
    return NULL;
  }
  if (ct->n > 0) {
    int n = ct->n;
    T->me = def->spring_mass / n;
    T->kseg = (n + 1) * td->stiffness;
    /* stiffness-proportional damping: modal ratio zeta_r = beta w_r / 2, the
       first mode's (fixed-fixed chain) set to spring.damping_ratio */
    double w1 = 2.0 * sqrt(T->kseg / T->me) * sin(CD_PI / (2.0 * (n + 1)));
    T->cseg = 2.0 * def->spring_damping_ratio / w1 * T->kseg;
  }
  /* dashpots given as a fraction of critical damping on the mass each acts
     on: the tappet side for the cam, the valve side for the link and seat */
  cd_contact_def cam = def->cam, link = def->link, seat = def->seat;
  /* a Hertzian contact's stiffness at its working load (the spring's
     preload, through the rocker for the cam): d(k d^e)/dd = e k^(1/e) F^(1-1/e) */
  double Fp = td->stiffness * td->preload + 1.0;
  double Fcam = Fp * T->ratio;
#define KLIN(c, F) ((c).exponent == 1.0 ? (c).stiffness \
                    : (c).exponent * pow((c).stiffness, 1.0 / (c).exponent) * pow((F), 1.0 - 1.0 / (c).exponent))
  if (cam.damping < 0)
    cam.damping = cam.restitution > 0 ? 0.0 : 2.0 * cam.damping_ratio * sqrt(KLIN(cam, Fcam) * T->m1);
  if (link.damping < 0)
    link.damping = link.restitution > 0 ? 0.0 : 2.0 * link.damping_ratio * sqrt(KLIN(link, Fp) * T->m2);
  if (seat.damping < 0)
    seat.damping = seat.restitution > 0 ? 0.0 : 2.0 * seat.damping_ratio * sqrt(KLIN(seat, Fp) * T->m2);
#undef KLIN
  ct->def.cam = cam;
  ct->def.link = link;
  ct->def.seat = seat;
  ct->inv_m1 = 1.0 / T->m1;
  ct->inv_m2 = 1.0 / T->m2;
  ct->inv_me = ct->n > 0 ? 1.0 / T->me : 0.0;
  ct->cam = make_law(&cam);
  ct->link = make_law(&link);
  ct->seat = make_law(&seat);
  T->alpha_cam = ct->cam.alpha;
  T->alpha_link = ct->link.alpha;
  T->alpha_seat = ct->seat.alpha;
  ct->ramp = ramp_height(td->cam);
  T->ramp = ct->ramp;
  return ct;
}

void cd_compliant_destroy(cd_compliant *ct) { cd_free(ct); }

/* ------------------------------------------------------------ the state */

/* Positions x1, x2, s_1..s_n (and phi when driven), their velocities, then
 * from X: how the run holds the four contacts (cam, link, seat, coil bind:
 * bit k set while contact k is held closed, see contact_force_held), the
 * impact speeds of those with Hunt-Crossley damping (the others need none),
 * the dissipated energy and the work put in. None of the first changes
 * between events, so each costs the integrator the work of a component for
 * nothing: the bits share one. */
typedef struct layout {
  int n, dyn, nq, dim, X;
  int vi[4];         /* contact k's impact speed at Y[vi[k]], or -1 */
  int diss, input;   /* the energies' places */
} layout;

static layout layout_of(const cd_compliant *ct, const cd_run_def *r) {
  layout L;
  L.n = ct->n;
  L.dyn = r->drive != CD_DRIVE_SPEED;
  L.nq = 2 + L.n + L.dyn;
  L.X = 2 * L.nq;
  int next = L.X + 1;
  const law *laws[4] = {&ct->cam, &ct->link, &ct->seat, &ct->seat};
  for (int k = 0; k < 4; k++)
    L.vi[k] = laws[k]->alpha > 0.0 && (k < 3 || ct->def.coil_bind > 0.0) ? next++ : -1;
  L.diss = next++;
  L.input = next++;
  L.dim = next;
  return L;
}

/* Contact k as the run holds it: its impact speed (V_FLOOR where the law
 * needs none), > 0 closed, < 0 open. */
static inline int held_bits(const layout *L, const double *Y) {
  double b = Y[L->X];
  return b >= 0.0 && b < 16.0 ? (int)b : 0;
}
static inline double held_vi(const layout *L, const double *Y, int k) {
  double v = L->vi[k] >= 0 ? Y[L->vi[k]] : V_FLOOR;
  return (held_bits(L, Y) >> k) & 1 ? v : -v;
}

/* Holds contact k closed (with this impact speed) or open. */
static void set_held(const layout *L, double *Y, int k, int closed, double vi) {
  int bits = held_bits(L, Y);
  Y[L->X] = closed ? (bits | 1 << k) : (bits & ~(1 << k));
  if (closed && L->vi[k] >= 0) Y[L->vi[k]] = vi;
}

/* Everything the right-hand side works out at a state, for channels too. */
typedef struct forces {
  double phi, omega, alpha;
  double c[4];              /* the cam's lift and its derivatives at phi */
  double dc, Fc, dl, Fl, ds, Fs, dcb, Fcb;
  double Fsp, Fbase;        /* the spring on the retainer, at its base */
  double gas, M;            /* gas force, drive torque */
  double a1, a2;
  double Pd, Pin;           /* dissipated power, input power */
  double sum;               /* of the rates worked out (non-finite if any is) */
} forces;

/* The forces at a state: with each contact held closed or open as the run
 * holds it (held: a run's state, contact_force_held), or by the contacts'
 * laws alone (the state of rest, the cam contact's rate taken relative to a
 * tappet moving with the cam). */
static void evaluate(const cd_compliant *ct, const cd_run_def *r, const layout *L, double t, const double *Y,
                     double torque, forces *f, double *acc_chain, int held) {
  const cd_compliant_terms *T = &ct->terms;
  const cd_train_def *td = ct->td;
  int n = L->n, nq = L->nq;
  double kr = T->ratio;
  if (L->dyn) {
    f->phi = Y[2 + n];
    f->omega = Y[nq + 2 + n];
  } else {
    f->phi = r->phi0 + r->speed * t;
    f->omega = r->speed;
  }
  cd_cam_eval(td->cam, f->phi, f->c);
  double x1 = Y[0], x2 = Y[1], v1 = Y[nq], v2 = Y[nq + 1];
  double P, Pd = 0.0;
  f->dc = f->c[0] - x1;
  f->dl = kr * x1 - x2 - ct->def.lash;
  f->ds = -x2;
  f->dcb = ct->def.coil_bind > 0.0 ? x2 - ct->def.coil_bind : -1.0;
  if (held) {
    f->Fc = contact_force_held(&ct->cam, f->dc, f->c[1] * f->omega - v1, held_vi(L, Y, 0), &P);
    Pd += P;
    f->Fl = contact_force_held(&ct->link, f->dl, kr * v1 - v2, held_vi(L, Y, 1), &P);
    Pd += P;
    f->Fs = contact_force_held(&ct->seat, f->ds, -v2, held_vi(L, Y, 2), &P);
    Pd += P;
    f->Fcb = contact_force_held(&ct->seat, f->dcb, v2, held_vi(L, Y, 3), &P);
    Pd += P;
  } else {
    f->Fc = contact_force(&ct->cam, f->dc, -v1, V_FLOOR, &P);   /* (at rest: moving with the cam) */
    Pd += P;
    f->Fl = contact_force(&ct->link, f->dl, kr * v1 - v2, V_FLOOR, &P);
    Pd += P;
    f->Fs = contact_force(&ct->seat, f->ds, -v2, V_FLOOR, &P);
    Pd += P;
    f->Fcb = contact_force(&ct->seat, f->dcb, v2, V_FLOOR, &P);
    Pd += P;
  }
  double g = td->gravity, b = td->preload;
  f->sum = 0.0;
  if (n == 0) {
    f->Fsp = f->Fbase = td->stiffness * (x2 + b);
  } else {
    double ks = T->kseg, cs = T->cseg, ime = ct->inv_me, b1 = b / (n + 1);
    const double *s = Y + 2, *u = Y + nq + 2;
    double du = v2 - u[0], sq = du * du;
    f->Fsp = ks * (b1 + x2 - s[0]) + cs * du;
    /* element i between its neighbours (x2 before the first, the fixed
       base after the last) */
    double sp = x2, up = v2, asum = 0.0;
    for (int i = 0; i < n; i++) {
      double si = s[i], ui = u[i];
      double sn = i + 1 < n ? s[i + 1] : 0.0, un = i + 1 < n ? u[i + 1] : 0.0;
      double a = (ks * (sp - 2.0 * si + sn) + cs * (up - 2.0 * ui + un)) * ime + g;
      if (acc_chain) acc_chain[i] = a;
      asum += a;
      du = ui - un;
      sq += du * du;
      sp = si;
      up = ui;
    }
    Pd += cs * sq;
    f->sum = asum;
    f->Fbase = ks * (b1 + s[n - 1]) + cs * u[n - 1];
  }
  f->gas = cd_train_gas_force(ct->def.train, f->phi);
  f->a1 = (f->Fc - kr * f->Fl - ct->tt.G3) * ct->inv_m1;
  f->a2 = (f->Fl + f->Fs - f->Fsp - f->Fcb - f->gas + ct->tt.G5) * ct->inv_m2;
  if (L->dyn) {
    f->M = torque;
    f->alpha = (torque - f->c[1] * f->Fc) / ct->tt.A;
    f->Pin = torque * f->omega - f->gas * v2;
  } else {
    f->M = f->c[1] * f->Fc;   /* what the drive must give: M2 = y' N at constant speed */
    f->alpha = 0.0;
    f->Pin = f->Fc * f->c[1] * f->omega - f->gas * v2;
  }
  f->Pd = Pd;
  f->sum += f->a1 + f->a2 + f->alpha + Pd + f->Pin;
}

static void rates_of(const cd_compliant *ct, const cd_run_def *r, const layout *L, double t, const double *Y,
                     double torque, double *F, forces *fo, int held) {
  int nq = L->nq, n = L->n;
  memcpy(F, Y + nq, sizeof(double) * (size_t)nq);
  evaluate(ct, r, L, t, Y, torque, fo, F + nq + 2, held);
  F[nq] = fo->a1;
  F[nq + 1] = fo->a2;
  if (L->dyn) F[nq + 2 + n] = fo->alpha;
  for (int k = L->X; k < L->diss; k++) F[k] = 0.0;
  F[L->diss] = fo->Pd;
  F[L->input] = fo->Pin;
}

/* ------------------------------------------------------------ rest */

/* The balance of forces at t = 0, for positions only: the laws' springs with
 * no damping (the parts start moving with the cam, so no damper is loaded:
 * issue 20.4, where the follower held still against a cam turning at 300
 * rad/s loaded every dashpot with the cam's velocity and no balance
 * existed). With `tappet` finite the tappet side is held there and the
 * unknowns are the valve and the coils. */
typedef struct rest_ctx {
  const cd_compliant *ct;
  const cd_run_def *r;
  layout L;
  double *Y;
  double tappet;   /* m, or NAN: unknown */
} rest_ctx;

static void rest_forces(rest_ctx *c, double *res) {
  const layout *L = &c->L;
  double F[2 * (2 + MAXEL + 1) + NX];
  forces fo;
  /* velocities 0, the cam's too: evaluate() with held = 0 takes the laws
     with no closing rate; the torque is irrelevant (accelerations of
     positions only) */
  rates_of(c->ct, c->r, L, 0.0, c->Y, 0.0, F, &fo, 0);
  /* accelerations times masses: forces in N, comparable */
  const cd_compliant_terms *T = &c->ct->terms;
  res[0] = F[L->nq] * T->m1;
  res[1] = F[L->nq + 1] * T->m2;
  for (int i = 0; i < L->n; i++) res[2 + i] = F[L->nq + 2 + i] * T->me;
}

static int rest_f(const gsl_vector *x, void *p, gsl_vector *res) {
  rest_ctx *c = p;
  int m = 2 + c->L.n, off = isnan(c->tappet) ? 0 : 1;
  if (off) c->Y[0] = c->tappet;
  for (int k = off; k < m; k++) c->Y[k] = gsl_vector_get(x, (size_t)(k - off));
  double r[2 + MAXEL];
  rest_forces(c, r);
  for (int k = off; k < m; k++) gsl_vector_set(res, (size_t)(k - off), r[k]);
  return GSL_SUCCESS;
}

/* GSL's hybrid solver from the state in c->Y; the balance found stays there.
 * CD_OK, CD_ENOMEM or CD_EINTEGRATION. */
static int solve_rest(rest_ctx *c, double tol) {
  int off = isnan(c->tappet) ? 0 : 1, m = 2 + c->L.n - off;
  if (off) c->Y[0] = c->tappet;
  gsl_multiroot_function F = {rest_f, (size_t)m, c};
  gsl_vector *x = gsl_vector_alloc((size_t)m), *r0 = gsl_vector_alloc((size_t)m);
  gsl_multiroot_fsolver *s = gsl_multiroot_fsolver_alloc(gsl_multiroot_fsolver_hybrids, (size_t)m);
  if (!s || !x || !r0) {
    if (s) gsl_multiroot_fsolver_free(s);
    if (x) gsl_vector_free(x);
    if (r0) gsl_vector_free(r0);
    return CD_ENOMEM;
  }
  double guess[2 + MAXEL];
  for (int k = 0; k < m; k++) {
    guess[k] = c->Y[k + off];
    gsl_vector_set(x, (size_t)k, guess[k]);
  }
  int ok = 0;
  /* a guess already in balance (no weights, no preload) is the answer: the
     solver would find the balance degenerate there */
  if (rest_f(x, c, r0) == GSL_SUCCESS && gsl_multiroot_test_residual(r0, tol) == GSL_SUCCESS) {
    for (int k = 0; k < m; k++) c->Y[k + off] = guess[k];
    ok = 1;
  } else if (gsl_multiroot_fsolver_set(s, &F, x) == GSL_SUCCESS) {
    for (int it = 0; it < 400; it++) {
      int status = gsl_multiroot_fsolver_iterate(s);
      if (gsl_multiroot_test_residual(s->f, tol) == GSL_SUCCESS) { ok = 1; break; }
      if (status) break;
    }
    for (int k = 0; k < m; k++) c->Y[k + off] = ok ? gsl_vector_get(s->x, (size_t)k) : guess[k];
  }
  gsl_multiroot_fsolver_free(s);
  gsl_vector_free(x);
  gsl_vector_free(r0);
  /* the held tappet must be in balance too */
  if (ok && off) {
    double res[2 + MAXEL];
    rest_forces(c, res);
    ok = fabs(res[0]) <= tol;
  }
  return ok ? CD_OK : CD_EINTEGRATION;
}

int cd_compliant_rest(const cd_compliant *ct, const cd_run_def *r, double *Y, cd_error *err) {
  cd_init();
  layout L = layout_of(ct, r);
  const cd_train_def *td = ct->td;
  const cd_compliant_terms *T = &ct->terms;
  memset(Y, 0, sizeof(double) * L.dim);
  for (int k = 0; k < 4; k++) set_held(&L, Y, k, 1, V_FLOOR);
  double phi = r->phi0, c[4];
  cd_cam_eval(td->cam, phi, c);
  if (L.dyn) Y[2 + L.n] = phi;
  /* first guesses: the tappet on the cam under its weight, the valve on its
     seat under the spring's preload, or riding the cam when it is open */
  double kr = T->ratio, G3 = ct->tt.G3;
  double load_seat = td->stiffness * td->preload + cd_train_gas_force(ct->def.train, phi) - ct->tt.G5;
  double open = kr * c[0] - ct->def.lash;
  double x2_closed = -pow(fmax(load_seat, 0.0) / ct->seat.k, 1.0 / ct->seat.e);
  double x1 = c[0] - pow(fmax(G3, 0.0) / ct->cam.k, 1.0 / ct->cam.e);
  rest_ctx rc = {ct, r, L, Y, NAN};
  /* forces balanced to 1e-10 of the loads, or to what the positions'
     rounding leaves of them: a few ulps of a lift of millimetres on a
     contact of 1e11 N/m is 1e-7 N */
  double scale = fabs(load_seat) + fabs(G3) + td->stiffness * 1e-3 + 1.0;
  double kmax = td->stiffness + T->kseg, Fw = td->stiffness * td->preload + fabs(G3) + 1.0;
  const law *lw[3] = {&ct->cam, &ct->link, &ct->seat};
  for (int j = 0; j < 3; j++) {
    double kl = lw[j]->e == 1.0 ? lw[j]->k : lw[j]->e * pow(lw[j]->k, 1.0 / lw[j]->e) * pow(Fw, 1.0 - 1.0 / lw[j]->e);
    kmax = fmax(kmax, kl * (j == 1 ? kr * kr : 1.0));
  }
  double tol = 1e-10 * scale + 16.0 * DBL_EPSILON * (fabs(c[0]) * kr + cd_cam_max_lift(td->cam) * kr) * kmax;
  /* the balance has kinks where contacts open, and a guess right at one can
     stall the solver: the likelier guess first, then the other; a tappet
     pulled off the cam (gravity < 0) rests against the rocker, its weight
     pressing the link: a guess there too */
  double x2g[2] = {open > 1e-7 ? open : x2_closed, open > 1e-7 ? x2_closed : fmax(open, 0.0)};
  /* riding the cam, the link and the cam contact carry the spring: pressed
     by it (a soft link by millimetres), off the kinks */
  double x1_open = x1;
  if (open > 1e-7) {
    double z = open, Fl = 0.0;
    for (int it = 0; it < 3; it++) {
      Fl = fmax(td->stiffness * (z + td->preload) + cd_train_gas_force(ct->def.train, phi) - ct->tt.G5, 0.0);
      z = open - pow(Fl / ct->link.k, 1.0 / ct->link.e);
    }
    if (z > 1e-7) {
      x2g[0] = z;
      x1_open = c[0] - pow(fmax(G3 + kr * Fl, 0.0) / ct->cam.k, 1.0 / ct->cam.e);
    }
  }
  int ok = 0;
  for (int g = 0; g < 3 && !ok; g++) {
    if (g == 2 && !(G3 < 0.0)) break;
    Y[1] = x2g[g == 2 ? 1 : g];
    Y[0] = g == 2 ? (Y[1] + ct->def.lash + pow(-G3 / kr / ct->link.k, 1.0 / ct->link.e)) / kr
                  : g == 0 && open > 1e-7 ? x1_open : x1;
    for (int i = 0; i < L.n; i++) Y[2 + i] = Y[1] * (1.0 - (double)(i + 1) / (L.n + 1));
    int st = solve_rest(&rc, tol);
    if (st == CD_ENOMEM) return cd_fail(err, CD_ENOMEM, "out of memory");
    ok = st == CD_OK;
  }
  /* weightless (gravity = 0), a tappet inside the lash is held by neither
     contact, anywhere between them: it is put on the cam, touching it (as
     the least weight would), and the valve side balanced alone */
  if (!ok && G3 == 0.0 && ct->def.lash > 0.0) {
    rc.tappet = c[0];
    for (int g = 0; g < 2 && !ok; g++) {
      Y[1] = x2g[g];
      for (int i = 0; i < L.n; i++) Y[2 + i] = Y[1] * (1.0 - (double)(i + 1) / (L.n + 1));
      int st = solve_rest(&rc, tol);
      if (st == CD_ENOMEM) return cd_fail(err, CD_ENOMEM, "out of memory");
      ok = st == CD_OK && kr * Y[0] - Y[1] - ct->def.lash <= 0.0;
    }
  }
  if (!ok)
    return cd_fail(err, CD_EINTEGRATION, "the compliant train has no state of rest at phi0 = %g rad "
                   "(the forces could not be balanced); check the spring's preload and the masses", phi);
  /* a valve whose weight beats the spring hangs open, held only by the
     spring stretched past anything the cam does (2^31 kg: 3.6 km) */
  double lift = cd_cam_max_lift(td->cam);
  if (Y[1] > kr * lift + 0.05 * lift)
    return cd_fail(err, CD_EINVAL, "at rest the valve hangs %g m open, beyond the %g m the cam lifts it: its weight "
                   "and the gas force overcome the spring (preload %g N); check valve_mass, gravity and gas_force",
                   Y[1], kr * lift, td->stiffness * td->preload);
  /* moving with the cam where it is on a flank, at rest on the base circle:
     the tappet at the cam's speed, the valve with it where the link holds it
     open, the coils in the straight line a massless spring keeps */
  double w = L.dyn ? r->omega0 : r->speed;
  if (L.dyn) Y[L.nq + 2 + L.n] = w;
  Y[L.nq] = c[1] * w;
  if (Y[1] > 0.0 && kr * Y[0] - Y[1] - ct->def.lash > 0.0) Y[L.nq + 1] = kr * c[1] * w;
  for (int i = 0; i < L.n; i++) Y[L.nq + 2 + i] = Y[L.nq + 1] * (1.0 - (double)(i + 1) / (L.n + 1));
  return CD_OK;
}

/* ------------------------------------------------------------ the model */

static const cd_compliant *model_of(const cd_history *h) { return (const cd_compliant *)cd_history_model(h); }

static int c_layout(const cd_model *m, const cd_run_def *r, int *dim, int *nq, int *naux) {
  layout L = layout_of((const cd_compliant *)m, r);
  *dim = L.dim;
  *nq = L.nq;
  *naux = r->drive == CD_DRIVE_FUNCTION ? 1 : 0;
  return 0;
}

/* The mode (held bits, impact speeds) is discrete: never interpolated. */
static void c_discrete(const cd_model *m, const cd_run_def *r, int *first, int *count) {
  layout L = layout_of((const cd_compliant *)m, r);
  *first = L.X;
  *count = L.diss - L.X;
}

static double stored_torque(const cd_history *h, double t, const double *Y, const double *aux, const layout *L) {
  const cd_run_def *r = cd_history_run_def(h);
  if (!L->dyn) return 0.0;
  if (r->drive == CD_DRIVE_FUNCTION) return aux[0];
  int failed = 0;
  return cd_run_torque(r, t, Y[2 + L->n], Y[L->nq + 2 + L->n], &failed);
}

static void c_rates(const cd_history *h, double t, const double *Y, const double *aux, double *F) {
  const cd_compliant *ct = model_of(h);
  const cd_run_def *r = cd_history_run_def(h);
  layout L = layout_of(ct, r);
  forces fo;
  rates_of(ct, r, &L, t, Y, stored_torque(h, t, Y, aux, &L), F, &fo, 1);
}

enum {
  C_T, C_PHI, C_OMEGA, C_ALPHA, C_TAPPET_Y, C_TAPPET_V, C_TAPPET_A, C_VALVE_Z, C_VALVE_V, C_VALVE_A,
  C_VALVE_ZR, C_VALVE_DEV, C_CAM_LIFT, C_CAM_FORCE, C_CAM_GAP, C_LINK_FORCE, C_LASH_GAP, C_SEAT_FORCE,
  C_SPRING_FORCE, C_SPRING_BASE, C_SPRING_DEF, C_SPRING_SURGE, C_COIL_FORCE, C_TORQUE, C_CONTACT,
  C_NORMAL, C_SIDE, C_STRESS, C_EKIN, C_EPOT, C_EDISS, C_EINPUT, C_ETOT, C_N
};
static const char *const c_names[C_N] = {
  "t", "phi", "omega", "alpha", "tappet.y", "tappet.v", "tappet.a", "valve.z", "valve.v", "valve.a",
  "valve.z_rigid", "valve.deviation", "cam.lift", "cam.force", "cam.gap", "link.force", "lash.gap", "seat.force",
  "spring.force", "spring.base_force", "spring.deformation", "spring.surge", "coil_bind.force", "cam.torque",
  "contact.force", "contact.normal_force", "contact.side_force", "contact.stress",
  "energy.kinetic", "energy.potential", "energy.dissipated", "energy.input", "energy.total"
};
static const char *const c_units[C_N] = {
  "s", "rad", "rad/s", "rad/s^2", "m", "m/s", "m/s^2", "m", "m/s", "m/s^2",
  "m", "m", "m", "N", "m", "N", "m", "N",
  "N", "N", "m", "m", "N", "N m", "N", "N", "N", "Pa",
  "J", "J", "J", "J", "J"
};

static void c_channels(const cd_history *h, double t, const double *Y, const double *aux, int want, double *out) {
  const cd_compliant *ct = model_of(h);
  const cd_run_def *r = cd_history_run_def(h);
  const cd_compliant_terms *T = &ct->terms;
  const cd_train_def *td = ct->td;
  layout L = layout_of(ct, r);
  int n = L.n, nq = L.nq;
  double F[2 * (2 + MAXEL + 1) + NX];
  forces fo;
  rates_of(ct, r, &L, t, Y, stored_torque(h, t, Y, aux, &L), F, &fo, 1);
  double kr = T->ratio;
  double x1 = Y[0], x2 = Y[1], v1 = Y[nq], v2 = Y[nq + 1];
  out[C_T] = t;
  out[C_PHI] = fo.phi;
  out[C_OMEGA] = fo.omega;
  out[C_ALPHA] = fo.alpha;
  out[C_TAPPET_Y] = x1;
  out[C_TAPPET_V] = v1;
  out[C_TAPPET_A] = fo.a1;
  out[C_VALVE_Z] = x2;
  out[C_VALVE_V] = v2;
  out[C_VALVE_A] = fo.a2;
  out[C_VALVE_ZR] = kr * fo.c[0];
  out[C_VALVE_DEV] = x2 - kr * fo.c[0];
  out[C_CAM_LIFT] = fo.c[0];
  /* a contact held closed up to its opening, located within the root
     finder's tolerance, may pull by a rounding error (1e-10 N) at the
     opening's left limit: what the channels report never pulls */
  fo.Fc = fo.Fc < 0.0 ? 0.0 : fo.Fc;
  fo.Fl = fo.Fl < 0.0 ? 0.0 : fo.Fl;
  fo.Fs = fo.Fs < 0.0 ? 0.0 : fo.Fs;
  fo.Fcb = fo.Fcb < 0.0 ? 0.0 : fo.Fcb;
  out[C_CAM_FORCE] = fo.Fc;
  out[C_CAM_GAP] = fo.dc < 0.0 ? -fo.dc : 0.0;
  out[C_LINK_FORCE] = fo.Fl;
  out[C_LASH_GAP] = fo.dl < 0.0 ? -fo.dl : 0.0;
  out[C_SEAT_FORCE] = fo.Fs;
  out[C_SPRING_FORCE] = fo.Fsp;
  out[C_SPRING_BASE] = fo.Fbase;
  out[C_SPRING_DEF] = x2 + td->preload;
  /* surge: the middle coil's departure from the straight line a massless
     spring would give */
  double surge = 0.0;
  if (n > 0) {
    int i = (n - 1) / 2;
    surge = Y[2 + i] - x2 * (1.0 - (double)(i + 1) / (n + 1));
  }
  out[C_SPRING_SURGE] = surge;
  out[C_COIL_FORCE] = fo.Fcb;
  out[C_TORQUE] = fo.M;
  out[C_CONTACT] = fo.Fc;
  if (want < 0 || want == C_NORMAL || want == C_SIDE || want == C_STRESS)
    cd_contact_forces(td->cam, fo.phi, fo.Fc, &out[C_NORMAL], &out[C_SIDE], &out[C_STRESS]);
  else
    out[C_NORMAL] = out[C_SIDE] = out[C_STRESS] = NAN;
  /* energies */
  double ek = 0.5 * T->m1 * v1 * v1 + 0.5 * T->m2 * v2 * v2;
  double ep = ct->tt.G3 * x1 - ct->tt.G5 * x2;
  if (n == 0) {
    ep += 0.5 * td->stiffness * (x2 + td->preload) * (x2 + td->preload);
  } else {
    double b1 = td->preload / (n + 1);
    for (int i = 0; i < n; i++) {
      double u = Y[nq + 2 + i];
      ek += 0.5 * T->me * u * u;
      ep -= T->me * td->gravity * Y[2 + i];
    }
    for (int j = 0; j <= n; j++) {
      double sp = j == 0 ? x2 : Y[2 + j - 1], sn = j < n ? Y[2 + j] : 0.0;
      double d = b1 + sp - sn;
      ep += 0.5 * T->kseg * d * d;
    }
  }
  if (L.dyn) ek += 0.5 * ct->tt.A * fo.omega * fo.omega;
  /* every pressed contact stores k d^(e+1)/(e+1), held closed or let go by
     its damper while still pressed; the state's dissipated energy took the
     latter's in at the release (c_on_event), so while it is still pressed it
     is told as stored, and as dissipated only as the penetration ends: both
     channels run on continuously, the dissipated one never falls */
  double ediss = Y[L.diss];
  {
    const law *laws[4] = {&ct->cam, &ct->link, &ct->seat, &ct->seat};
    double pen[4] = {fo.dc, fo.dl, fo.ds, fo.dcb};
    int dropping = r->drive == CD_DRIVE_SPEED && r->speed == 0.0;   /* (the link lifted clear) */
    for (int k = 0; k < 4; k++) {
      double E = dropping && k == 1 ? 0.0 : contact_energy(laws[k], pen[k]);
      ep += E;
      if (!(held_vi(&L, Y, k) > 0.0)) ediss -= E;
    }
  }
  out[C_EKIN] = ek;
  out[C_EPOT] = ep;
  out[C_EDISS] = ediss;
  out[C_EINPUT] = Y[L.input];
  out[C_ETOT] = ek + ep + ediss;
}

/* ------------------------------------------------------------ measures */

static const char *const c_events[CD_NCEV] = {"cam.separation", "cam.contact", "lash.open", "lash.close",
                                              "seat.lift", "seat.impact", "coil_bind", "coil_release",
                                              "valve.open"};

/* A channel just after an event. */
static double after(const cd_history *h, const cd_event_record *e, int ch) {
  double out[C_N];
  if (cd_history_at(h, e->t, out, NULL)) return NAN;
  return out[ch];
}

/* A lift-off of the valve the link did not push: a bounce. */
static int bounce_lift(const cd_history *h, const cd_event_record *e) {
  return e->kind == CD_CEV_SEAT_LIFT && !(after(h, e, C_LINK_FORCE) > 0.0);
}

/* A seat impact that is one: the valve came down onto it. A seat's damper
 * that let go with the valve still pressed in can take hold again before the
 * valve left (the event keeps the penetration in its value): no impact. */
static int landing(const cd_event_record *e) { return e->kind == CD_CEV_SEAT_IMPACT && !(e->value > 0.0); }

static double m_seating_velocity(const cd_history *h) {
  double best = NAN;
  for (size_t i = 0; i < cd_history_event_count(h); i++) {
    const cd_event_record *e = cd_history_event(h, i);
    if (landing(e) && !(e->speed <= best)) best = e->speed;
  }
  return best;
}

/* Bounces: landings that follow a lift-off the link did not push. */
static double m_bounces(const cd_history *h) {
  int count = 0, flying = 0;
  for (size_t i = 0; i < cd_history_event_count(h); i++) {
    const cd_event_record *e = cd_history_event(h, i);
    if (e->kind == CD_CEV_SEAT_LIFT) flying = bounce_lift(h, e);
    else if (e->kind == CD_CEV_SEAT_IMPACT) {
      if (flying && landing(e)) count++;
      flying = 0;
    }
  }
  return count;
}

static double m_bounce_height(const cd_history *h) {
  double best = 0.0;
  double t_lift = -1.0;
  int ch = cd_model_channel(&compliant_type, "valve.z");
  for (size_t i = 0; i < cd_history_event_count(h); i++) {
    const cd_event_record *e = cd_history_event(h, i);
    if (e->kind == CD_CEV_SEAT_LIFT) t_lift = bounce_lift(h, e) ? e->t : -1.0;
    else if (e->kind == CD_CEV_SEAT_IMPACT && !landing(e)) t_lift = -1.0;
    else if (e->kind == CD_CEV_SEAT_IMPACT && t_lift >= 0.0) {
      double v, t;
      cd_history_extreme_in(h, ch, +1, t_lift, e->t, &v, &t);
      if (v > best) best = v;
      t_lift = -1.0;
    }
  }
  return best;
}

/* Separations with the valve off its seat, as valve-train engineers tell
 * them apart. Float (no-follow): the follower leaves the cam on a flank or
 * the nose, above the ramps, while the cam is lifting the valve (between the
 * link lifting it off its seat and its landing). On a ramp it is a ramp hop:
 * the lash's knock throwing the follower off as the valve starts to open,
 * harmless at a tenth of a millimetre. The jolt of a landing can throw the
 * follower off the cam too: neither. want: 1 float, 0 a ramp hop. */
static const cd_event_record *first_separation(const cd_history *h, int want) {
  const cd_compliant *ct = model_of(h);
  double out[C_N];
  int lifted = cd_history_at(h, cd_history_t0(h), out, NULL) == CD_OK && out[C_VALVE_Z] > 0.0;
  for (size_t i = 0; i < cd_history_event_count(h); i++) {
    const cd_event_record *e = cd_history_event(h, i);
    if (e->kind == CD_CEV_SEAT_LIFT) lifted = lifted || !bounce_lift(h, e);
    else if (landing(e)) lifted = 0;
    else if (e->kind == CD_CEV_CAM_SEPARATION && lifted && after(h, e, C_VALVE_Z) > 0.0) {
      double c[4];
      cd_cam_eval(ct->td->cam, e->phi, c);
      if ((c[0] > ct->ramp) == want) return e;
    }
  }
  return NULL;
}
static const cd_event_record *first_float(const cd_history *h) { return first_separation(h, 1); }

static double m_float(const cd_history *h) { return first_float(h) ? 1.0 : 0.0; }
static double m_sep_phi(const cd_history *h) {
  const cd_event_record *e = first_float(h);
  return e ? e->phi : NAN;
}
static double m_sep_t(const cd_history *h) {
  const cd_event_record *e = first_float(h);
  return e ? e->t : NAN;
}
static double m_hop(const cd_history *h) { return first_separation(h, 0) ? 1.0 : 0.0; }
static double m_hop_phi(const cd_history *h) {
  const cd_event_record *e = first_separation(h, 0);
  return e ? e->phi : NAN;
}
/* contact_lost as the rigid train's: any separation of the follower from
 * the cam, and where the first was */
static double m_lost(const cd_history *h) { return cd_history_find_event(h, CD_CEV_CAM_SEPARATION, -HUGE_VAL) ? 1 : 0; }
static double m_lost_t(const cd_history *h) {
  const cd_event_record *e = cd_history_find_event(h, CD_CEV_CAM_SEPARATION, -HUGE_VAL);
  return e ? e->t : NAN;
}
static double m_lost_phi(const cd_history *h) {
  const cd_event_record *e = cd_history_find_event(h, CD_CEV_CAM_SEPARATION, -HUGE_VAL);
  return e ? e->phi : NAN;
}
static const cd_named_measure c_measures[] = {
  {"seating_velocity", "m/s", m_seating_velocity}, {"bounces", "", m_bounces},
  {"bounce_height", "m", m_bounce_height}, {"float", "", m_float}, {"separation.phi", "rad", m_sep_phi},
  {"separation.t", "s", m_sep_t}, {"ramp_hop", "", m_hop}, {"ramp_hop.phi", "rad", m_hop_phi},
  {"contact_lost", "", m_lost}, {"contact_lost.t", "s", m_lost_t}, {"contact_lost.phi", "rad", m_lost_phi},
};

/* ------------------------------------------------------------ runs */

typedef struct run_ctx {
  const cd_compliant *ct;
  const cd_run_def *run;
  layout L;
  cd_history *h;
  int failed;   /* 1 torque callback failed, 2 non-finite torque, 3 non-finite motion, 4 memory */
  double fail_t;
  double last_t, last_M, last_y0;
  double cam_phi, cam_c[4];   /* the cam at the last right-hand side's angle (indicators reuse it) */
  double pen_tiny;   /* m: a penetration no event leaves but by rounding */
  int seat_early;    /* the seat let go with the valve still pressed in, and it has not left the seat's plane */
  int drop;          /* ct:drop: the valve alone, the link held open */
} run_ctx;

static double run_torque(run_ctx *c, double t, const double *Y, int *failed) {
  if (!c->L.dyn) return 0.0;
  return cd_run_torque(c->run, t, Y[2 + c->L.n], Y[c->L.nq + 2 + c->L.n], failed);
}

static int c_rhs(double t, const double *Y, double *F, void *p) {
  run_ctx *c = p;
  int failed = 0;
  double M = run_torque(c, t, Y, &failed);
  if (failed || !isfinite(M)) {
    c->failed = failed ? 1 : 2;
    c->fail_t = t;
    return CD_ECALLBACK;
  }
  c->last_t = t;
  c->last_M = M;
  c->last_y0 = Y[0];
  forces fo;
  rates_of(c->ct, c->run, &c->L, t, Y, M, F, &fo, 1);
  c->cam_phi = fo.phi;
  memcpy(c->cam_c, fo.c, sizeof fo.c);
  /* a non-finite rate makes their sum non-finite (the velocities, the
     position's rates, are the state's: the engine checks it at each step) */
  if (!isfinite(fo.sum)) {
    c->failed = 3;
    c->fail_t = t;
    return CD_EINTEGRATION;
  }
  return CD_OK;
}

static int c_fail(void *p, cd_error *err) {
  run_ctx *c = p;
  switch (c->failed) {
    case 1: cd_fail(err, CD_ECALLBACK, "the torque function failed at t = %.9g s", c->fail_t); return 1;
    case 2: cd_fail(err, CD_ECALLBACK, "the torque function returned a non-finite value at t = %.9g s", c->fail_t); return 1;
    case 3:
      cd_fail(err, CD_EINTEGRATION, "integration failed at t = %.9g s: the motion diverged (a non-finite state); "
                                    "check the stiffnesses, masses and the drive", c->fail_t);
      return 1;
    case 4: cd_fail(err, CD_ENOMEM, "out of memory for the history"); return 1;
    default: return 0;
  }
}

/* The four contacts' indicators (cam, link, seat, coil bind), and in rate[]
 * (if given) their closing speeds. */
static void indicators(const run_ctx *c, double t, const double *Y, double *g, double *rate) {
  const cd_compliant *ct = c->ct;
  const layout *L = &c->L;
  int nq = L->nq;
  double phi, w, cc[4];
  if (L->dyn) {
    phi = Y[2 + L->n];
    w = Y[nq + 2 + L->n];
  } else {
    phi = c->run->phi0 + c->run->speed * t;
    w = c->run->speed;
  }
  /* the engine reads the events at the end of each step, where its last
     right-hand side was: the cam is known there */
  if (phi == c->cam_phi) memcpy(cc, c->cam_c, sizeof cc);
  else cd_cam_eval(ct->td->cam, phi, cc);
  double kr = ct->terms.ratio;
  g[0] = contact_indicator(&ct->cam, cc[0] - Y[0], cc[1] * w - Y[nq], fabs(held_vi(L, Y, 0)));
  g[1] = contact_indicator(&ct->link, kr * Y[0] - Y[1] - ct->def.lash, kr * Y[nq] - Y[nq + 1], fabs(held_vi(L, Y, 1)));
  g[2] = contact_indicator(&ct->seat, -Y[1], -Y[nq + 1], fabs(held_vi(L, Y, 2)));
  g[3] = ct->def.coil_bind > 0.0
           ? contact_indicator(&ct->seat, Y[1] - ct->def.coil_bind, Y[nq + 1], fabs(held_vi(L, Y, 3)))
           : -1.0;
  if (rate) {
    rate[0] = cc[1] * w - Y[nq];
    rate[1] = kr * Y[nq] - Y[nq + 1];
    rate[2] = -Y[nq + 1];
    rate[3] = Y[nq + 1];
  }
}

/* The four contacts' penetrations. */
static void penetrations(const run_ctx *c, double t, const double *Y, double *d) {
  const cd_compliant *ct = c->ct;
  const layout *L = &c->L;
  double phi = L->dyn ? Y[2 + L->n] : c->run->phi0 + c->run->speed * t, cc[4];
  cd_cam_eval(ct->td->cam, phi, cc);
  d[0] = cc[0] - Y[0];
  d[1] = ct->terms.ratio * Y[0] - Y[1] - ct->def.lash;
  d[2] = -Y[1];
  d[3] = ct->def.coil_bind > 0.0 ? Y[1] - ct->def.coil_bind : -1.0;
}

/* The event functions: the indicators, except that an indicator of exactly 0
 * (a contact just touching, or just let go) reads as the side its contact is
 * held on, so that leaving it either way is a change of sign. */
static void c_events_fn(double t, const double *Y, const double *F, double *g, void *p) {
  run_ctx *c = p;
  (void)F;
  indicators(c, t, Y, g, NULL);
  if (c->drop) g[1] = -1.0;   /* the rocker lifted clear of the dropped valve */
  for (int k = 0; k < 4; k++)
    if (g[k] == 0.0) g[k] = held_vi(&c->L, Y, k) > 0.0 ? DBL_MIN : -DBL_MIN;
  /* the valve's own crossing of its seat's plane, rising (direction -1):
     only recorded, where the seat's damper let go before it (seat.lift is
     force-based) */
  g[4] = -Y[1];
}

static const char *c_event_name(int k, void *p) {
  (void)p;
  static const char *const names[] = {"the cam contact", "the link (lash)", "the valve seat", "coil bind",
                                      "the valve's lift off its seat"};
  return k >= 0 && k < 5 ? names[k] : "an event";
}

/* Contact k opens (dir < 0) or closes: record it, hold it so, and at a
 * closing set the impact speed Hunt-Crossley's damping is taken from; at an
 * opening the elastic energy it still holds is dissipated. Another contact
 * that switched at the same instant (within the root finder's tolerance)
 * switches here too. The engine restarts there. */
static int c_on_event(int k, int dir, double t, double *Y, const double *F, void *p) {
  run_ctx *c = p;
  const layout *L = &c->L;
  (void)F;
  double phi = L->dyn ? Y[2 + L->n] : c->run->phi0 + c->run->speed * t;
  if (k == 4) {
    /* the valve rises through z = 0 after its seat let go with it still
       pressed in: where it leaves the seat's plane (at any other lift-off
       that is the seat.lift's own instant) */
    if (!c->seat_early || held_vi(L, Y, 2) > 0.0) return CD_EVENT_CONTINUE;
    c->seat_early = 0;
    cd_event_record e = {CD_CEV_VALVE_OPEN, t, phi, fabs(Y[L->nq + 1]), 0.0};
    if (cd_history_add_event(c->h, &e)) {
      c->failed = 4;
      return CD_ENOMEM;
    }
    return CD_EVENT_CONTINUE;
  }
  static const int kinds[4][2] = {{CD_CEV_CAM_SEPARATION, CD_CEV_CAM_CONTACT}, {CD_CEV_LASH_OPEN, CD_CEV_LASH_CLOSE},
                                  {CD_CEV_SEAT_LIFT, CD_CEV_SEAT_IMPACT}, {CD_CEV_COIL_RELEASE, CD_CEV_COIL_BIND}};
  double g[4], rate[4];
  indicators(c, t, Y, g, rate);
  const cd_compliant *ct = c->ct;
  const law *laws[4] = {&ct->cam, &ct->link, &ct->seat, &ct->seat};
  double pen[4];
  penetrations(c, t, Y, pen);
  for (int j = 0; j < 4; j++) {
    if (c->drop && j == 1) continue;   /* (the rocker lifted clear of a dropped valve) */
    int closed = held_vi(L, Y, j) > 0.0;
    int closes = j == k ? dir > 0 : g[j] > 0.0;
    if (j != k && (g[j] == 0.0 || closes == closed)) continue;
    /* a damper that let go of a contact still pressed (pen > 0) and takes
       hold again before the penetration ends: the parts are still parting
       (rate < 0), and the law goes on with the impact speed it had, so that
       its force rises from 0 where its indicator does. A new impact speed
       here (the parting speed) made the indicator negative at once: the
       force pulled, then pushed past the penetration's end */
    int reclose = closes && !(rate[j] > 0.0) && pen[j] > 0.0;
    double Eel = contact_energy(laws[j], pen[j]);
    /* the penetration left at a release or a renewed hold (none at a touch:
       what the root finder leaves, a femtometre or less, is not one) */
    double left = pen[j] > c->pen_tiny ? pen[j] : 0.0;
    cd_event_record e = {kinds[j][closes], t, phi, fabs(rate[j]), left};
    if (j == 2) c->seat_early = !closes && left > 0.0;
    if (cd_history_add_event(c->h, &e)) {
      c->failed = 4;
      return CD_ENOMEM;
    }
    /* the elastic energy of a contact let go while pressed is taken into the
       dissipated state at once (the channels tell it as stored until the
       penetration ends), and given back if it takes hold again first */
    if (!closes && closed) Y[L->diss] += Eel;
    if (closes && !closed) Y[L->diss] -= Eel;
    if (reclose) set_held(L, Y, j, 1, fabs(held_vi(L, Y, j)));
    else set_held(L, Y, j, closes, fmax(fabs(rate[j]), V_FLOOR));
  }
  return CD_EVENT_RESTART;
}

static int c_point(double t, const double *Y, const double *F, void *p) {
  run_ctx *c = p;
  (void)F;
  double M = c->last_M;
  if (c->run->drive == CD_DRIVE_FUNCTION && !(c->last_t == t && c->last_y0 == Y[0])) {
    int failed = 0;
    M = run_torque(c, t, Y, &failed);
  }
  if (cd_history_append(c->h, t, Y, &M)) {
    c->failed = 4;
    return CD_ENOMEM;
  }
  return CD_OK;
}

static cd_history *run_from(const cd_compliant *ct, const cd_run_def *r, double drop, cd_error *err);

/* A run an explicit method could not afford: say so when the cause is known.
 * A Hunt-Crossley contact at rest damps as after a 1 mm/s impact, lambda =
 * alpha / 1 mm/s, and a small restitution (a large alpha) makes that damper
 * stiff (its time constant m / (lambda F) far below a microsecond): an
 * implicit method follows it at the pace of the motion. */
static void stiff_hint(const cd_compliant *ct, const cd_run_def *r, int status, cd_error *err) {
  if (!err || (status != CD_ELIMIT && status != CD_EINTEGRATION) || r->method == CD_METHOD_MSBDF) return;
  const struct { const char *name; const cd_contact_def *c; } laws[3] = {
    {"contact", &ct->def.cam}, {"link", &ct->def.link}, {"seat", &ct->def.seat}};
  int worst = -1;
  for (int k = 0; k < 3; k++)
    if (laws[k].c->restitution > 0.0 && laws[k].c->restitution < 0.2 &&
        (worst < 0 || laws[k].c->restitution < laws[worst].c->restitution))
      worst = k;
  if (worst < 0) return;
  char was[sizeof err->msg];
  snprintf(was, sizeof was, "%s", err->msg);
  char *colon = strstr(was, "): ");
  if (colon) colon[1] = '\0';   /* keep what failed, with its numbers, not the generic advice */
  cd_fail(err, status, "%s: %s.restitution = %g damps stiffly at rest (as after a 1 mm/s impact); "
          "method = \"msbdf\" integrates it", was, laws[worst].name, laws[worst].c->restitution);
}

cd_history *cd_compliant_run(const cd_compliant *ct, const cd_run_def *r, cd_error *err) {
  return run_from(ct, r, 0.0, err);
}

cd_history *cd_compliant_drop(const cd_compliant *ct, double height, double t_end, double step, const cd_run_def *opt,
                              cd_error *err) {
  if (!(height > 0.0 && height < 1.0)) {
    cd_fail(err, CD_EINVAL, "height must be in (0, 1) m (got %g)", height);
    return NULL;
  }
  if (!(t_end >= 1e-6 && t_end <= 100.0)) {
    cd_fail(err, CD_EINVAL, "t_end must be from 1e-6 to 100 s (got %g)", t_end);
    return NULL;
  }
  cd_run_def r = *opt;
  r.drive = CD_DRIVE_SPEED;
  r.speed = 0.0;   /* the cam stands still: a drop (the only run at speed 0) */
  r.phi0 = 0.0;
  r.t_end = t_end;
  r.step = step;
  return run_from(ct, &r, height, err);
}

/* What a compliant run can be computed with, beyond what every model's run
 * needs (cd_run_check): absurd but finite values refused with the reason. */
static int check_compliant_run(const cd_compliant *ct, const cd_run_def *r, int drop, cd_error *err) {
  double w = r->drive == CD_DRIVE_SPEED ? r->speed : r->omega0;
  const char *name = r->drive == CD_DRIVE_SPEED ? "speed" : "omega0";
  if (!drop && !(fabs(w) <= CD_MAX_SPEED))
    return cd_fail(err, CD_EINVAL, "%s must be at most %g rad/s, about 10 million rpm (got %g): beyond it the cam's "
                   "inertia forces outgrow what the contacts' laws can be computed with", name, CD_MAX_SPEED, w);
  if (!(fabs(r->phi0) <= 1e6))
    return cd_fail(err, CD_EINVAL, "phi0 must be within +-1e6 rad (got %g): there a double's rounding of the angle "
                   "(%g rad) hides the cam's turning; give it modulo 2 pi", r->phi0, fabs(r->phi0) * DBL_EPSILON);
  double zmax = ct->terms.ratio * cd_cam_max_lift(ct->td->cam);
  if (!(r->atol <= 0.01 * zmax))
    return cd_fail(err, CD_EINVAL, "atol must be at most %g, a hundredth of the valve's lift (got %g): it bounds "
                   "each step's error in the positions (m) and speeds (m/s)", 0.01 * zmax, r->atol);
  return CD_OK;
}

static cd_history *run_from(const cd_compliant *ct, const cd_run_def *r, double drop, cd_error *err) {
  size_t n;
  /* (a drop's cam stands still, at speed 0: checked as a run at any speed) */
  cd_run_def rc = *r;
  if (drop > 0.0) rc.speed = 1.0;
  if (check_compliant_run(ct, r, drop > 0.0, err) || cd_run_check(&rc, &n, err)) return NULL;
  if (r->drive != CD_DRIVE_SPEED && !(ct->tt.A > 0.0)) {
    cd_fail(err, CD_EINVAL, "a torque-driven run of the compliant train needs the cam's inertia: cam_inertia > 0");
    return NULL;
  }
  if (drop == 0.0 && cd_run_check_fixed_step(ct->td->cam, r, err)) return NULL;
  cd_init();
  cd_history *h = cd_history_new(&ct->base, r, n + 64, err);
  if (!h) return NULL;
  run_ctx c;
  memset(&c, 0, sizeof c);
  c.ct = ct;
  c.run = cd_history_run_def(h);
  c.L = layout_of(ct, r);
  c.h = h;
  c.last_t = NAN;
  c.cam_phi = NAN;   /* no cam known yet */
  c.pen_tiny = 1e-12 * ct->terms.ratio * cd_cam_max_lift(ct->td->cam) + 1e-15;
  double Y0[2 * (2 + MAXEL + 1) + NX];
  if (cd_compliant_rest(ct, r, Y0, err)) {
    cd_history_destroy(h);
    return NULL;
  }
  c.drop = drop > 0.0;
  if (drop > 0.0) {
    /* the valve held at this height and let go, the spring's coils in line;
       the rocker lifted clear (its link held open), so that the seat alone
       stops it: with no lash the rocker met the valve as it met the seat,
       and the drop measured the two together */
    Y0[1] = drop;
    Y0[c.L.nq + 1] = 0.0;
    /* the tappet on the cam under its weight alone, the rocker no longer
       pressing it */
    double cc[4];
    cd_cam_eval(ct->td->cam, r->phi0, cc);
    Y0[0] = cc[0] - pow(fmax(ct->tt.G3, 0.0) / ct->cam.k, 1.0 / ct->cam.e);
    Y0[c.L.nq] = 0.0;
    for (int i = 0; i < c.L.n; i++) {
      Y0[2 + i] = drop * (1.0 - (double)(i + 1) / (c.L.n + 1));
      Y0[c.L.nq + 2 + i] = 0.0;
    }
  }
  /* each contact held as it is at the start: closed where it presses, or
     touching (exactly 0) and closing */
  double g0[4], rate0[4], pen0[4];
  indicators(&c, 0.0, Y0, g0, rate0);
  penetrations(&c, 0.0, Y0, pen0);
  const law *laws0[4] = {&ct->cam, &ct->link, &ct->seat, &ct->seat};
  if (c.drop) g0[1] = -1.0;
  for (int k = 0; k < 4; k++) {
    int closed = g0[k] > 0.0 || (g0[k] == 0.0 && rate0[k] > 0.0);
    set_held(&c.L, Y0, k, closed, V_FLOOR);
    /* a contact pressed but already let go by its damper (a start in motion)
       holds energy the dissipated state must carry, as after a release */
    if (!closed && !(c.drop && k == 1)) Y0[c.L.diss] += contact_energy(laws0[k], pen0[k]);
  }
  static const int dir[5] = {0, 0, 0, 0, -1};
  /* what the events read (indicators, c_events_fn): the two masses'
     positions and velocities, the cam's angle and speed when driven, the
     held bits and the impact speeds */
  int probe[12], np = 0;
  probe[np++] = 0;
  probe[np++] = 1;
  probe[np++] = c.L.nq;
  probe[np++] = c.L.nq + 1;
  if (c.L.dyn) {
    probe[np++] = 2 + c.L.n;
    probe[np++] = c.L.nq + 2 + c.L.n;
  }
  probe[np++] = c.L.X;
  for (int k = 0; k < 4; k++)
    if (c.L.vi[k] >= 0) probe[np++] = c.L.vi[k];
  cd_ode ode = {.dim = c.L.dim, .rhs = c_rhs, .nevent = 5, .direction = dir, .events = c_events_fn,
                .events_without_rates = 1, .probe_state = probe, .nprobe_state = np,
                .on_event = c_on_event, .point = c_point, .point_rates = r->drive == CD_DRIVE_FUNCTION ? 2 : 0,
                .fail = c_fail, .event_name = c_event_name, .ctx = &c,
                .piece = cd_history_piece_sink, .piece_ctx = h};
  cd_engine_def d = cd_engine_def_of_run(r);
  /* chattering: the engine's guard, 200 events within a thousandth of the run */
  cd_engine_stats st;
  int status = cd_engine_run(&ode, &d, Y0, &st, err);
  if (status) {
    stiff_hint(ct, r, status, err);
    cd_history_destroy(h);
    return NULL;
  }
  cd_history_stats hs = {st.steps, st.rejected, st.rhs_evals, st.events};
  cd_history_set_stats(h, &hs);
  return h;
}

static cd_history *c_run(const cd_model *m, const cd_run_def *r, cd_error *err) {
  return cd_compliant_run((const cd_compliant *)m, r, err);
}

static const cd_model_type compliant_type = {
  .name = "compliant", .nchannel = C_N, .channel_name = c_names, .channel_unit = c_units,
  .nevent_kind = CD_NCEV, .event_kind_name = c_events,
  .nmeasure = (int)(sizeof c_measures / sizeof c_measures[0]), .measure = c_measures,
  .layout = c_layout, .discrete = c_discrete, .run = c_run, .rates = c_rates, .channels = c_channels,
};

/* ------------------------------------------------------------ modes */

int cd_compliant_modes(const cd_compliant *ct, int seat_open, double *freq, double *shape, int max, cd_error *err) {
  cd_init();
  int n = ct->n, m = 2 + n;
  const cd_compliant_terms *T = &ct->terms;
  double kr = T->ratio;
  const law *laws[3] = {&ct->cam, &ct->link, &ct->seat};
  double klin[3];
  if (seat_open) {
    /* the valve off its seat, held open by the link: the cam contact and the
       link carry the spring, linearized at its preload (through the rocker
       for the cam) */
    double Fp = ct->td->stiffness * ct->td->preload + fmax(ct->tt.G3, 0.0) + 1.0;
    double load[2] = {kr * Fp, Fp};
    for (int j = 0; j < 2; j++) {
      const law *Lw = laws[j];
      klin[j] = Lw->e == 1.0 ? Lw->k : Lw->e * pow(Lw->k, 1.0 / Lw->e) * pow(load[j], 1.0 - 1.0 / Lw->e);
    }
    klin[2] = 0.0;
  } else {
    /* at rest on the base circle, every contact closed at its penetration */
    cd_run_def r = cd_run_def_default();
    r.speed = 1.0;
    r.t_end = 1.0;
    r.step = 0.1;
    double Y[2 * (2 + MAXEL + 1) + NX];
    if (cd_compliant_rest(ct, &r, Y, err)) return err ? err->status : CD_EINTEGRATION;
    double c[4];
    cd_cam_eval(ct->td->cam, r.phi0, c);
    double dpen[3] = {c[0] - Y[0], kr * Y[0] - Y[1] - ct->def.lash, -Y[1]};
    for (int j = 0; j < 3; j++) {
      const law *Lw = laws[j];
      if (Lw->e == 1.0) klin[j] = Lw->k;
      else if (dpen[j] > 0.0) klin[j] = Lw->e * Lw->k * pow(dpen[j], Lw->e - 1.0);
      else return cd_fail(err, CD_EINVAL, "modes: the %s, Hertzian (exponent > 1), is open at rest with the valve "
                                          "seated and has no stiffness to linearize (the link's lash?): "
                                          "seat = \"open\" gives the modes of the lift",
                          j == 0 ? "cam contact" : j == 1 ? "link" : "seat");
    }
  }
  gsl_matrix *K = gsl_matrix_calloc((size_t)m, (size_t)m), *M = gsl_matrix_calloc((size_t)m, (size_t)m);
  gsl_matrix *V = gsl_matrix_alloc((size_t)m, (size_t)m);
  gsl_vector *ev = gsl_vector_alloc((size_t)m);
  gsl_eigen_gensymmv_workspace *w = gsl_eigen_gensymmv_alloc((size_t)m);
  if (!K || !M || !V || !ev || !w) {
    if (K) gsl_matrix_free(K);
    if (M) gsl_matrix_free(M);
    if (V) gsl_matrix_free(V);
    if (ev) gsl_vector_free(ev);
    if (w) gsl_eigen_gensymmv_free(w);
    return cd_fail(err, CD_ENOMEM, "out of memory");
  }
#define ADD(i, j, v) gsl_matrix_set(K, (i), (j), gsl_matrix_get(K, (i), (j)) + (v))
  ADD(0, 0, klin[0] + klin[1] * kr * kr);
  ADD(0, 1, -klin[1] * kr);
  ADD(1, 0, -klin[1] * kr);
  ADD(1, 1, klin[1] + klin[2]);   /* (no seat when it is open) */
  gsl_matrix_set(M, 0, 0, T->m1);
  gsl_matrix_set(M, 1, 1, T->m2);
  if (n == 0) {
    ADD(1, 1, ct->td->stiffness);
  } else {
    double ks = T->kseg;
    /* segments: (x2, s1), (s_i, s_i+1), (s_n, ground) */
    for (int j = 0; j <= n; j++) {
      int a = j == 0 ? 1 : 2 + j - 1, b = j < n ? 2 + j : -1;
      ADD(a, a, ks);
      if (b >= 0) {
        ADD(b, b, ks);
        ADD(a, b, -ks);
        ADD(b, a, -ks);
      }
    }
    for (int i = 0; i < n; i++) gsl_matrix_set(M, 2 + i, 2 + i, T->me);
  }
#undef ADD
  int st = gsl_eigen_gensymmv(K, M, ev, V, w);
  if (st == GSL_SUCCESS) gsl_eigen_gensymmv_sort(ev, V, GSL_EIGEN_SORT_VAL_ASC);
  int count = st == GSL_SUCCESS ? (m < max ? m : max) : 0;
  for (int k = 0; k < count; k++) {
    double lam = gsl_vector_get(ev, k);
    freq[k] = lam > 0 ? sqrt(lam) / CD_TWO_PI : 0.0;
    double big = 0.0;
    for (int j = 0; j < m; j++) big = fmax(big, fabs(gsl_matrix_get(V, j, k)));
    /* the largest component positive, so shapes compare */
    double sign = 1.0;
    for (int j = 0; j < m; j++)
      if (fabs(gsl_matrix_get(V, j, k)) == big) { sign = gsl_matrix_get(V, j, k) < 0 ? -1.0 : 1.0; break; }
    for (int j = 0; j < m; j++) shape[k * m + j] = big > 0 ? sign * gsl_matrix_get(V, j, k) / big : 0.0;
  }
  gsl_matrix_free(K);
  gsl_matrix_free(M);
  gsl_matrix_free(V);
  gsl_vector_free(ev);
  gsl_eigen_gensymmv_free(w);
  if (st != GSL_SUCCESS) return cd_fail(err, CD_EINTEGRATION, "modes: the eigensolver failed (%s)", gsl_strerror(st));
  return m;
}

/* ------------------------------------------------------------ float speed */

typedef struct float_ctx {
  const cd_compliant *ct;
  const cd_float_def *d;
  int status;
  cd_error *err;
  double phi;
} float_ctx;

/* Does the valve float at speed w (above the ramps: first_float)? 1 or 0,
 * and where (unwrapped) in ctx->phi; -1 and ctx->status on failure. */
static int floats_at(float_ctx *c, double w) {
  if (c->status) return -1;
  cd_run_def r = c->d->run;
  r.drive = CD_DRIVE_SPEED;
  r.speed = w;
  r.t_end = c->d->revolutions * CD_TWO_PI / w;
  r.step = c->d->step_angle / w;
  cd_history *h = cd_compliant_run(c->ct, &r, c->err);
  if (!h) {
    c->status = c->err ? c->err->status : CD_EINTEGRATION;
    return -1;
  }
  const cd_event_record *e = first_float(h);
  int f = e != NULL;
  c->phi = e ? e->phi : NAN;
  cd_history_destroy(h);
  return f;
}

static double float_fn(double w, void *p) {
  int f = floats_at(p, w);
  return f < 0 ? 0.0 : f - 0.5;
}

/* Narrows a change of state between speeds a < b to the tolerance
 * by bisection (GSL); the end with b's state in *b, and where a run there
 * first floats in *phi. 0, or -1 with c->status. */
static int refine(float_ctx *c, double a, double *b, double *phi) {
  gsl_function F = {float_fn, c};
  gsl_root_fsolver *s = gsl_root_fsolver_alloc(gsl_root_fsolver_bisection);
  if (!s) {
    c->status = cd_fail(c->err, CD_ENOMEM, "out of memory");
    return -1;
  }
  double lo = a, hi = *b;
  if (gsl_root_fsolver_set(s, &F, lo, hi) == GSL_SUCCESS) {
    for (int it = 0; it < 60 && !c->status; it++) {
      if (gsl_root_fsolver_iterate(s) != GSL_SUCCESS) break;
      lo = gsl_root_fsolver_x_lower(s);
      hi = gsl_root_fsolver_x_upper(s);
      if (hi - lo <= c->d->tolerance) break;
      if (cd_interrupt_pending()) {
        c->status = cd_fail(c->err, CD_EINTERRUPTED, "interrupted");
        break;
      }
    }
  }
  gsl_root_fsolver_free(s);
  if (c->status) return -1;
  /* the bracket's end with the new state: bisection keeps [lo, hi] with lo
     on a's side (a < b) */
  double end = hi;
  int f = floats_at(c, end);
  if (f < 0) return -1;
  *b = end;
  *phi = f ? c->phi : NAN;
  return 0;
}

double cd_compliant_float_speed(const cd_compliant *ct, const cd_float_def *d, double *phi, cd_float_switch *sw,
                                int max, int *nsw, cd_error *err) {
  cd_init();
  if (nsw) *nsw = 0;
  if (phi) *phi = NAN;
  double lo = d->from, hi = d->to;
  if (!(lo > 0 && hi > lo && isfinite(hi))) {
    cd_fail(err, CD_EINVAL, "the speed range must have 0 < from < to (got %g, %g rad/s)", lo, hi);
    return NAN;
  }
  if (!(d->revolutions > 0 && d->step_angle > 0 && d->tolerance > 0)) {
    cd_fail(err, CD_EINVAL, "revolutions, step_angle and tolerance must be > 0");
    return NAN;
  }
  int scan = d->scan < 2 ? 2 : d->scan;
  float_ctx c = {ct, d, 0, err, NAN};
  int f = floats_at(&c, lo);
  if (f < 0) return NAN;
  /* floating already at the bottom of the range: look lower, halving, so
     the answer is never just the range's end */
  for (int k = 0; f && k < 6; k++) {
    lo *= 0.5;
    f = floats_at(&c, lo);
    if (f < 0) return NAN;
  }
  if (f) {
    cd_fail(err, CD_EINVAL, "the valve floats at every speed down to %.4g rad/s (%.4g rpm): check the preload and "
            "the lash", lo, lo * 30.0 / CD_PI);
    return NAN;
  }
  /* float need not switch on once and for all: a train can float in a band
     of speeds, hold above it and float again (a lash's knock, a surge in
     resonance). Every change the scan finds is narrowed down. */
  double prev = lo, first = HUGE_VAL;
  int fprev = 0, count = 0;
  for (int i = 1; i < scan; i++) {
    if (cd_interrupt_pending()) {
      cd_fail(err, CD_EINTERRUPTED, "interrupted");
      return NAN;
    }
    double w = lo + (hi - lo) * i / (scan - 1);
    f = floats_at(&c, w);
    if (f < 0) return NAN;
    if (f != fprev) {
      double at = w, where = NAN;
      if (refine(&c, prev, &at, &where)) return NAN;
      if (f && first == HUGE_VAL) {
        first = at;
        if (phi) *phi = where;
      }
      if (sw && count < max) sw[count] = (cd_float_switch){at, f, where};
      count++;
    }
    prev = w;
    fprev = f;
  }
  if (nsw) *nsw = count < max ? count : max;
  return first;
}
