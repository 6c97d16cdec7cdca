/*
 * cd_compliant.h — the valve train that floats: the paper's mechanism with
 * its members kept apart by compliant, unilateral contacts, a model of the
 * run engine (cd_model.h).
 *
 * From a rigid train (cam, masses, lever arms, spring, gas force, gravity):
 *   tappet side x1, mass m1 = m3 + I40/l1^2, on the cam through a contact
 *     of penetration dc = y(phi) - x1;
 *   valve side x2, mass m2 = m5 (+ m_s/3 with a massless spring), joined to
 *     the tappet side through the rocker (ratio k = l2/l1) by a link of
 *     compression dl = k x1 - x2 - lash;
 *   a valve seat at x2 = 0 (penetration ds = -x2);
 *   the valve spring: massless, force c (x2 + b), or n interior masses m_s/n
 *     joined by n + 1 springs of (n + 1) c, one end on the retainer (x2), the
 *     other fixed, damped in proportion to their stiffness; optionally
 *     solid (coil bind, a stop with the seat's law) at x2 = travel to solid;
 *   gravity and the gas force as in the rigid model; the cam at a prescribed
 *     speed, or driven by a torque with the cam's inertia, the contact force's
 *     reaction loading it.
 * Every contact force is k d^e plus damping, never pulling: a dashpot c d'
 * clamped so the force stays >= 0, or Hunt-Crossley k d^e (1 + lambda d'),
 * lambda chosen at each impact from its velocity so that a free impact has
 * the restitution asked for.
 *
 * A built model is immutable and may be shared by threads; it borrows its
 * train, which must outlive it.
 */
#ifndef CD_COMPLIANT_H
#define CD_COMPLIANT_H

#include "cd_base.h"
#include "cd_history.h"
#include "cd_model.h"
#include "cd_rigid.h"

/* A unilateral contact's law. */
typedef struct cd_contact_def {
  double stiffness;    /* k, N/m^exponent (N/m when linear) */
  double exponent;     /* e: 1 linear, 1.5 Hertz point contact, about 10/9 a line contact */
  double damping;      /* dashpot coefficient, N s/m (restitution == 0); < 0: from damping_ratio */
  double damping_ratio; /* the dashpot as a fraction of critical on the mass it acts on */
  double restitution;  /* in (0, 1]: Hunt-Crossley from this restitution; 0: the dashpot */
} cd_contact_def;

typedef struct cd_compliant_def {
  const cd_train *train;        /* borrowed */
  cd_contact_def cam;           /* cam and tappet */
  cd_contact_def link;          /* the rocker's link from the tappet side to the valve */
  double lash;                  /* m, >= 0 */
  cd_contact_def seat;          /* valve and seat; also the coil-bind stop */
  double spring_mass;           /* m_s, kg */
  int elements;                 /* n interior spring masses, 0..100 (0: massless) */
  double spring_damping_ratio;  /* of the chain's first mode (stiffness-proportional damping) */
  double coil_bind;             /* travel to solid: the valve's lift at which the coils bind, m (0: never) */
} cd_compliant_def;

/* Defaults, with their reasons in docs/reference.md. */
cd_compliant_def cd_compliant_def_default(void);

typedef struct cd_compliant cd_compliant;

cd_compliant *cd_compliant_create(const cd_compliant_def *def, cd_error *err);
void cd_compliant_destroy(cd_compliant *ct);
const cd_compliant_def *cd_compliant_get_def(const cd_compliant *ct);
const cd_model *cd_compliant_model(const cd_compliant *ct);
const cd_model_type *cd_compliant_type(void);

/* The constant parts: masses, stiffnesses, the chain's element values. */
typedef struct cd_compliant_terms {
  double m1, m2, me;        /* tappet side, valve side, one spring element, kg */
  double ratio;             /* l2 / l1 */
  double kseg, cseg;        /* a chain segment's stiffness N/m and damping N s/m */
  double alpha_cam, alpha_link, alpha_seat;   /* Hunt-Crossley's lambda v_impact (0: dashpot) */
  double ramp;              /* the top of the cam's ramps, m of cam lift: a separation above it is float */
} cd_compliant_terms;
cd_compliant_terms cd_compliant_get_terms(const cd_compliant *ct);

/* Hunt-Crossley: the product lambda v_i that gives restitution r in a free
 * impact (a root of a - ln(1 + a) = -a r - ln(1 - a r), independent of k, e
 * and the mass), for every r in (0, 1]: 0 for r = 1, about 1.5 (1 - r) near
 * it, 1/r to the last bit below r = 0.027, +inf where 1/r overflows; NAN
 * for r <= 0 or not a number. */
double cd_hunt_crossley_alpha(double r);

/* The smallest restitution a contact takes (an impact keeping a billionth
 * of its speed: plastic; its damping, 1/r, would outgrow any step). */
#define CD_MIN_RESTITUTION 1e-9

/* The fastest cam a compliant run takes, rad/s (about 10 million rpm, a
 * thousand times a racing engine's camshaft): beyond it the cam's inertia
 * forces (e w^2 times the masses) outgrow what the contacts' laws and the
 * energy balance can be computed with. */
#define CD_MAX_SPEED 1e6

/* The state at rest at t = 0 (every force in balance, velocities zero) for a
 * run: dim values as the history stores them. */
int cd_compliant_rest(const cd_compliant *ct, const cd_run_def *r, double *y, cd_error *err);

/* Natural frequencies of the model linearized about a state and the cam
 * held still: up to `max` modes, Hz, ascending, and their shapes
 * (shape[k * ndof + j], each scaled to a largest |component| of 1, over the
 * dofs tappet, valve, spring elements). seat_open = 0: at rest on the base
 * circle, every contact closed, the valve on its seat; 1: the valve off its
 * seat, the cam contact and the link closed and carrying the spring's
 * preload (the modes that ring during a lift). Returns the number of dofs
 * (2 + elements), or a negative status. */
int cd_compliant_modes(const cd_compliant *ct, int seat_open, double *freq, double *shape, int max, cd_error *err);

/* Event kinds (h:events()). */
enum {
  CD_CEV_CAM_SEPARATION, CD_CEV_CAM_CONTACT, CD_CEV_LASH_OPEN, CD_CEV_LASH_CLOSE,
  CD_CEV_SEAT_LIFT, CD_CEV_SEAT_IMPACT, CD_CEV_COIL_BIND, CD_CEV_COIL_RELEASE, CD_CEV_VALVE_OPEN, CD_NCEV
};

cd_history *cd_compliant_run(const cd_compliant *ct, const cd_run_def *r, cd_error *err);

/* The valve let go at rest `height` above its seat (the cam standing still on
 * its base circle) and followed for t_end: its fall and bounces. opt gives
 * the tolerances and method. */
cd_history *cd_compliant_drop(const cd_compliant *ct, double height, double t_end, double step, const cd_run_def *opt,
                              cd_error *err);

/* The search for float speeds (ct:float_speed): kinematic runs of the
 * compliant train from rest at phi0 = 0. */
typedef struct cd_float_def {
  double from, to;          /* the speeds searched, rad/s */
  int scan;                 /* evenly spaced speeds run first (>= 2) */
  double tolerance;         /* each change of state narrowed to this, rad/s */
  double revolutions;       /* each run's length */
  double step_angle;        /* each run's output spacing, rad */
  cd_run_def run;           /* the runs' rtol, atol, method, max_steps */
} cd_float_def;

/* A change of state between two speeds: at `speed` (within the tolerance)
 * the valve floats (floats = 1) or holds again (0); phi: where a run at that
 * speed first floats, unwrapped (rad from phi0 = 0: 535 deg is in the second
 * revolution), NAN when it holds. */
typedef struct cd_float_switch {
  double speed;
  int floats;
  double phi;
} cd_float_switch;

/* The lowest cam speed at which the valve floats (no-follow above the cam's
 * ramps, as the measure "float"), rad/s: `scan` runs at evenly spaced speeds
 * find every change between floating and holding, each narrowed by bisection
 * (GSL) to the tolerance; every change in sw (up to max, the count in *nsw).
 * *phi: where a run at the returned speed first floats (unwrapped). HUGE_VAL
 * if it does not float up to `to`; when it floats at `from` already the search
 * halves `from` (six times at most) first; NAN on failure. */
double cd_compliant_float_speed(const cd_compliant *ct, const cd_float_def *d, double *phi, cd_float_switch *sw,
                                int max, int *nsw, cd_error *err);

#endif
