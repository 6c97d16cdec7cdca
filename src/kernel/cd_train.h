/*
 * cd_train.h — the paper's cam–tappet–rocker–valve mechanism, one degree of
 * freedom (the cam angle phi), rigid members, permanent contact assumed and
 * checked.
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
#ifndef CD_TRAIN_H
#define CD_TRAIN_H

#include "cd_base.h"
#include "cd_cam.h"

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
} cd_train_def;

cd_train_def cd_train_def_default(void);

typedef struct cd_train cd_train;

cd_train *cd_train_create(const cd_train_def *def, cd_error *err);
void cd_train_destroy(cd_train *tr);
const cd_train_def *cd_train_get_def(const cd_train *tr);  /* gas table pointers not kept */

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

/* ------------------------------------------------------------- channels */

typedef enum cd_channel {
  CD_CH_T, CD_CH_PHI, CD_CH_OMEGA, CD_CH_ALPHA,
  CD_CH_TAPPET_Y, CD_CH_TAPPET_V, CD_CH_TAPPET_A, CD_CH_TAPPET_J,
  CD_CH_ROCKER_PSI,
  CD_CH_VALVE_Z, CD_CH_VALVE_V, CD_CH_VALVE_A,
  CD_CH_SPRING_FORCE, CD_CH_SPRING_DEF, CD_CH_SPRING_VEL,
  CD_CH_CONTACT, CD_CH_TORQUE,
  CD_CH_EKIN, CD_CH_EPOT, CD_CH_ETOT,
  CD_NCHANNEL
} cd_channel;

const char *cd_channel_name(int ch);
const char *cd_channel_unit(int ch);   /* SI unit */
int cd_channel_find(const char *name); /* -1 when unknown */

/* Every channel at one state; alpha_dot (rad/s^3) feeds the tappet jerk. */
void cd_train_eval(const cd_train *tr, double t, double phi, double omega, double alpha,
                   double alpha_dot, double torque, double out[CD_NCHANNEL]);

/* ---------------------------------------------------------------- runs */

typedef enum cd_drive {
  CD_DRIVE_SPEED,     /* kinematic: phi = phi0 + speed t */
  CD_DRIVE_TORQUE,    /* dynamic: constant torque */
  CD_DRIVE_MOTOR,     /* dynamic: M = stall (1 - omega / no_load_speed) */
  CD_DRIVE_FUNCTION   /* dynamic: a user callback */
} cd_drive;

/* A user torque, N m; sets *failed (and returns anything) to stop the run. */
typedef double (*cd_torque_fn)(void *ud, double t, double phi, double omega, int *failed);

typedef enum cd_method {
  CD_METHOD_RK8PD, CD_METHOD_RKF45, CD_METHOD_RKCK, CD_METHOD_RK4,
  CD_METHOD_MSADAMS, CD_METHOD_MSBDF, CD_NMETHOD
} cd_method;
const char *cd_method_name(int m);
int cd_method_find(const char *name);  /* -1 when unknown */

typedef struct cd_run_def {
  cd_drive drive;
  double speed;          /* kinematic speed, rad/s */
  double torque;         /* constant torque, N m */
  double stall;          /* motor stall torque, N m */
  double no_load_speed;  /* motor no-load speed, rad/s */
  cd_torque_fn torque_fn;
  void *torque_ud;
  double t_end;          /* duration, s */
  double step;           /* output sample spacing, s */
  double phi0;           /* initial cam angle, rad */
  double omega0;         /* initial speed (dynamic), rad/s */
  double rtol, atol;     /* integrator tolerances */
  cd_method method;
  size_t max_samples;    /* refuse runs that need more samples than this */
} cd_run_def;

cd_run_def cd_run_def_default(void);

typedef struct cd_history cd_history;

/* Runs the train; the history borrows the train (keep it alive). */
cd_history *cd_train_run(const cd_train *tr, const cd_run_def *def, cd_error *err);

/* Lowest constant speed at which the contact force becomes negative somewhere
 * on the cam, rad/s; 0 if contact is lost even at rest, HUGE_VAL if never.
 * *at receives the cam angle where it happens. */
double cd_train_jump_speed(const cd_train *tr, double *at);

/* ----------------------------------------------------------- histories */

void cd_history_destroy(cd_history *h);
size_t cd_history_size(const cd_history *h);
size_t cd_history_bytes(const cd_history *h);
const cd_train *cd_history_train(const cd_history *h);
const cd_run_def *cd_history_run_def(const cd_history *h);
double cd_history_t0(const cd_history *h);
double cd_history_t1(const cd_history *h);

/* Every channel at sample i. */
void cd_history_sample(const cd_history *h, size_t i, double out[CD_NCHANNEL]);
/* Every channel at time t (t0 <= t <= t1), interpolated to the integration's
 * accuracy (exact under kinematic drive). */
int cd_history_at(const cd_history *h, double t, double out[CD_NCHANNEL], cd_error *err);
/* The first instant the (unwrapped) cam angle equals phi. */
int cd_history_at_angle(const cd_history *h, double phi, double out[CD_NCHANNEL], cd_error *err);
/* The true extreme of a channel (sign = +1 max, -1 min), between samples. */
void cd_history_extreme(const cd_history *h, int ch, int sign, double *value, double *t);
/* The part between t0 and t1 as a new history (endpoints interpolated). */
cd_history *cd_history_slice(const cd_history *h, double t0, double t1, cd_error *err);

/* The first loss of contact (N < 0), located by root finding. */
int cd_history_contact_lost(const cd_history *h, double *t, double *phi);

/* Integrator statistics of a dynamic run. */
size_t cd_history_steps(const cd_history *h);

#endif
