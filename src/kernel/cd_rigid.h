/*
 * cd_rigid.h — the paper's cam–tappet–rocker–valve mechanism, one degree of
 * freedom (the cam angle phi), rigid members, permanent contact assumed and
 * checked: a model of the run engine (cd_model.h).
 *
 *   J(phi) phi'' + 1/2 J'(phi) phi'^2 = Q
 *   J = A + B y'^2,  A = I20,  B = m3 + I40/l1^2 + m5 (l2/l1)^2
 *   (with rocker_exact, B(y) = m3 + I40/(l1^2 cos^2 psi) + m5 (l2/l1)^2 and
 *   N gains 1/2 dB/dy (y' phi')^2: a lever ratio that varies with phi)
 *   Q = M2 + y' [ -G3 + (l2/l1)(G5 - c (z + b) - F) ],  z = (l2/l1) y
 *   N = B (y'' phi'^2 + y' phi'') + G3 - (l2/l1)(G5 - c (z + b) - F)
 *
 * A built train is immutable and may be shared by threads; it borrows its cam,
 * which must outlive it.
 */
#ifndef CD_RIGID_H
#define CD_RIGID_H

#include "cd_base.h"
#include "cd_cam.h"
#include "cd_history.h"
#include "cd_model.h"

typedef struct cd_train_def {
  const cd_cam *cam;        /* the cam profile (borrowed) */
  double cam_inertia;       /* I20, cam and shaft about O2, kg m^2 */
  double tappet_mass;       /* m3, kg */
  double rocker_inertia;    /* I40, rocker about its pivot O4, kg m^2 */
  double l1;                /* rocker arm at the tappet, m */
  double l2;                /* rocker arm at the valve, m */
  int rocker_exact;         /* 0: the paper's small rocker angles, psi' = y' phi' / l1;
                               1: exact, psi' = y' phi' / (l1 cos psi), so the rocker's
                               share of the reduced mass grows with the lift */
  double valve_mass;        /* m5, kg */
  double stiffness;         /* c, spring rate, N/m */
  double preload;           /* b, spring compression at zero lift, m */
  double gas_force;         /* F on the valve, N (constant part) */
  const double *gas_angle;  /* optional table of F(phi): angles, rad ... */
  const double *gas_value;  /* ... and forces, N; replaces gas_force when given */
  int gas_n;
  double gravity;           /* g, m/s^2 */
  double lash;              /* valve lash at the valve, m (0: none): the valve's lift is
                               max(0, (l2/l1) y - lash); until the rocker takes it up the seat
                               holds the valve and the spring, and the take-up's impact is not
                               modelled (the compliant model has it) */
} cd_train_def;

cd_train_def cd_train_def_default(void);

typedef struct cd_train cd_train;

cd_train *cd_train_create(const cd_train_def *def, cd_error *err);
void cd_train_destroy(cd_train *tr);
const cd_train_def *cd_train_get_def(const cd_train *tr);  /* gas table pointers not kept */
/* The train as a model of the engine (histories, sweeps). */
const cd_model *cd_train_model(const cd_train *tr);
/* The rigid model's type (its channels and measures). */
const cd_model_type *cd_rigid_type(void);
/* The train a rigid model is, or NULL for another model. */
const cd_train *cd_model_train(const cd_model *m);

/* The constant parts of the equation of motion. */
typedef struct cd_train_terms {
  double A;      /* I20, kg m^2 */
  double B;      /* reduced follower mass at the tappet, kg */
  double B_tappet, B_rocker, B_valve;   /* its three parts, kg */
  double ratio;  /* l2 / l1 */
  double G3, G5; /* weights, N */
} cd_train_terms;
cd_train_terms cd_train_get_terms(const cd_train *tr);

/* Gas force at phi, N. */
double cd_train_gas_force(const cd_train *tr, double phi);

/* The follower chain's mass reduced to the tappet at lift y, kg, and its
 * derivative dB/dy, kg/m (0 under the small-angle assumption). */
void cd_train_reduced_mass(const cd_train *tr, double y, double *B, double *dB);

/* Inverse and forward dynamics at one state. */
double cd_train_torque(const cd_train *tr, double phi, double omega, double alpha);  /* N m */
double cd_train_alpha(const cd_train *tr, double phi, double omega, double torque); /* rad/s^2 */
double cd_train_contact_force(const cd_train *tr, double phi, double omega, double alpha); /* N */

/* Contact mechanics from the force along the follower's axis: the force
 * along the contact's normal (axial / cos of the pressure angle), across the
 * follower's guide (axial tan alpha), and Hertz's contact pressure (Pa; NaN
 * without a follower width). */
void cd_contact_forces(const cd_cam *cam, double phi, double axial, double *normal, double *side, double *stress);

/* The smallest cam angle that resolves the cam's features (its shortest
 * segment, its knot spacing), rad: extremes are searched finer. */
double cd_cam_feature_angle(const cd_cam *cam);

/* rk4's fixed step (r->h, or the output spacing) resolves the cam at the
 * run's speed; any other method's runs pass (their output spacing does not
 * limit their accuracy). */
int cd_run_check_fixed_step(const cd_cam *cam, const cd_run_def *r, cd_error *err);

/* ------------------------------------------------------------- channels */

typedef enum cd_channel {
  CD_CH_T, CD_CH_PHI, CD_CH_OMEGA, CD_CH_ALPHA,
  CD_CH_TAPPET_Y, CD_CH_TAPPET_V, CD_CH_TAPPET_A, CD_CH_TAPPET_J,
  CD_CH_ROCKER_PSI,
  CD_CH_VALVE_Z, CD_CH_VALVE_V, CD_CH_VALVE_A,
  CD_CH_SPRING_FORCE, CD_CH_SPRING_DEF, CD_CH_SPRING_VEL,
  CD_CH_CONTACT, CD_CH_TORQUE,
  CD_CH_NORMAL, CD_CH_SIDE, CD_CH_STRESS,   /* the contact along its normal, across the guide, Hertz */
  CD_CH_EKIN, CD_CH_EPOT, CD_CH_ETOT,
  CD_NCHANNEL
} cd_channel;

const char *cd_channel_name(int ch);
const char *cd_channel_unit(int ch);   /* SI unit */
int cd_channel_find(const char *name); /* -1 when unknown */

/* Every channel at one state; alpha_dot (rad/s^3) feeds the tappet jerk. */
void cd_train_eval(const cd_train *tr, double t, double phi, double omega, double alpha,
                   double alpha_dot, double torque, double out[CD_NCHANNEL]);

/* The rigid model's event kinds (h:events()). */
enum { CD_RIGID_EV_LOST, CD_RIGID_EV_REGAINED };

/* ---------------------------------------------------------------- runs */

/* Runs the train; the history borrows the train (keep it alive). */
cd_history *cd_train_run(const cd_train *tr, const cd_run_def *def, cd_error *err);

/* Lowest constant speed at which the contact force becomes negative somewhere
 * on the cam, rad/s; 0 if contact is lost even at rest, HUGE_VAL if never.
 * *at receives the cam angle where it happens. */
double cd_train_jump_speed(const cd_train *tr, double *at);

/* The first loss of contact (N < 0) of a rigid history: 1 and its instant and
 * cam angle, or 0. */
int cd_history_contact_lost(const cd_history *h, double *t, double *phi);

#endif
