/*
 * cd_cam.h — cam profiles and translating-follower geometry.
 *
 * Conventions: SI units; cam angle phi in rad, phi = 0 on the base circle at
 * the lowest lift, increasing with the cam's rotation (counter-clockwise when
 * the follower stands above the cam). Lift y(phi) is the follower's
 * displacement from its lowest position, m; derivatives y', y'', y''' are per
 * radian. The follower moves along the +Y axis of the ground frame, along the
 * line x = offset. A built cam is immutable and safe to share between threads.
 */
#ifndef CD_CAM_H
#define CD_CAM_H

#include "cd_base.h"
#include "cd_law.h"
#include "cd_pspline.h"

typedef enum cd_follower_kind {
  CD_FOLLOWER_KNIFE,   /* a point on the line x = offset */
  CD_FOLLOWER_ROLLER,  /* a roller of radius `radius` centred on x = offset */
  CD_FOLLOWER_FLAT,    /* a flat face perpendicular to the motion (offset irrelevant) */
  CD_FOLLOWER_OSCILLATING  /* an arm of length `arm` swinging about (pivot_x, pivot_y),
                              with a roller of `radius` (0: a knife tip) at its end;
                              the program's "lift" is the arm's swing, rad */
} cd_follower_kind;

typedef struct cd_follower {
  cd_follower_kind kind;
  double radius;   /* roller radius, m (roller, oscillating) */
  double offset;   /* offset of the line of motion from the cam centre, m */
  double pivot_x, pivot_y;  /* oscillating: the arm's pivot in the ground frame, m */
  double arm;               /* oscillating: pivot to roller centre, m */
  double width;             /* the contact's face width (roller, flat), m; 0: no contact stress */
  double youngs, poisson;   /* E (Pa) and nu of the follower and the cam (steel: 210e9, 0.3) */
} cd_follower;

typedef enum cd_segment_kind { CD_SEG_RISE, CD_SEG_DWELL, CD_SEG_RETURN, CD_SEG_RAMP } cd_segment_kind;

/* How a ramp's lift grows from the base circle to the flank (valve cams take
 * the lash up on it at a low, known velocity). Each starts on the base circle
 * with zero velocity and acceleration where it can, and meets its flank at its
 * velocity with zero acceleration. */
typedef enum cd_ramp_law {
  CD_RAMP_CONSTANT_VELOCITY,  /* the velocity builds up along a cycloid, then stays constant:
                                 jerk finite everywhere (the common valve-cam ramp) */
  CD_RAMP_COSINE,             /* y = h (1 - cos(pi u / 2)): its velocity is pi h / (2 beta); the
                                 acceleration starts at once on the base circle (jerk infinite there) */
  CD_RAMP_POLY                /* the degree-7 polynomial with zero velocity, acceleration and jerk on
                                 the base circle and the ramp's velocity, zero acceleration and jerk
                                 at the flank */
} cd_ramp_law;

/* One segment of a rise-dwell-return program. A ramp right before a rise is
 * an opening ramp (from the base circle up to its height); a ramp right after
 * a return is a closing ramp, its mirror image (from its height down to the
 * base circle). The flank next to a ramp starts (or ends) at the ramp's
 * velocity: its law is added a blend v beta g(u), g = u (1 - u)^4 (1 + 4 u +
 * 10 u^2), whose value and first three derivatives vanish at the far end, so
 * velocity, acceleration and jerk are continuous where the law's own are zero
 * at its ends (for poly4567 the result is Norton's polynomial with that end
 * velocity). A flank of degree 9 (poly456789) gets g = u (1 - u)^5 (1 + 5 u +
 * 15 u^2 + 35 u^3), whose fourth derivative vanishes at both ends as well, so
 * it too stays Norton's polynomial of its degree. */
typedef struct cd_segment {
  cd_segment_kind kind;
  double beta;     /* duration, rad (> 0) */
  double lift;     /* rise: lift gained, m (> 0); return: lift lost, m
                      (< 0 means "all the lift there is", down to a closing ramp's height) */
  cd_law law;      /* rise and return only */
  cd_ramp_law ramp_law;   /* ramp only */
  double height;   /* ramp: lift where it meets its flank, from the base circle, m (> 0) */
  double velocity; /* ramp: lift per cam angle where it meets its flank, m/rad (> 0);
                      <= 0: the law's own (cosine: pi h / (2 beta); constant velocity:
                      4 h / (3 beta), built up over half the ramp; poly: 2 h / beta) */
  double start;    /* filled by cd_cam_segments_create: start angle, rad */
  double y0;       /* filled: lift at the start, m */
  double dy;       /* filled: signed lift change, m */
  int dir;         /* filled, ramps: +1 opening, -1 closing */
  double accel;    /* filled, constant-velocity ramps: the fraction of the ramp over which
                      the velocity builds up, (0, 1] */
  cd_law ramp_poly;       /* filled, poly ramps: the normalized polynomial */
  double v0, v1;   /* filled, flanks: velocity at the start and at the end that the blend
                      adds, m/rad (a ramp's, signed; 0 without a ramp) */
} cd_segment;

typedef enum cd_cam_kind { CD_CAM_ECCENTRIC, CD_CAM_SEGMENTS, CD_CAM_SPLINE } cd_cam_kind;

typedef struct cd_cam cd_cam;

/* The paper's circular cam: a disc of radius R whose centre sits e from the
 * shaft (0 < e < R). With a flat follower, y = e (1 - cos phi) exactly.
 * Translating followers only. */
cd_cam *cd_cam_eccentric_create(double radius, double eccentricity, const cd_follower *f,
                                cd_error *err);
/* A program of segments whose durations add up to 2 pi. seg is copied. */
cd_cam *cd_cam_segments_create(double base_radius, const cd_follower *f, const cd_segment *seg,
                               int nseg, cd_error *err);
/* Lift at n >= 4 angles, interpolated by a periodic cubic spline. */
cd_cam *cd_cam_spline_create(double base_radius, const cd_follower *f, const double *angle,
                             const double *lift, int n, cd_error *err);
void cd_cam_destroy(cd_cam *cam);

cd_cam_kind cd_cam_kind_of(const cd_cam *cam);
const cd_follower *cd_cam_follower(const cd_cam *cam);
double cd_cam_base_radius(const cd_cam *cam);   /* m */
double cd_cam_max_lift(const cd_cam *cam);       /* m */
int cd_cam_segment_count(const cd_cam *cam);
const cd_segment *cd_cam_segment(const cd_cam *cam, int i);
int cd_cam_spline_points(const cd_cam *cam);    /* spline knots, 0 for other kinds */
void cd_cam_eccentric_params(const cd_cam *cam, double *radius, double *eccentricity);

/* y[0..3] = y, y', y'', y''' at phi (any angle). */
void cd_cam_eval(const cd_cam *cam, double phi, double y[4]);

/* Pressure angle, rad: between the contact normal and the follower's line of
 * motion; signed (positive while the normal leans against the rotation). Zero
 * for a flat face. */
double cd_cam_pressure_angle(const cd_cam *cam, double phi);

/* Radius of curvature of the cam's working surface at the contact point for
 * cam angle phi, m; negative where the surface is concave, infinite where flat. */
double cd_cam_curvature_radius(const cd_cam *cam, double phi);

/* Hertz's largest contact pressure, Pa, for a contact force (along the
 * normal) N at cam angle phi: a line contact of the follower's width between
 * the cam's surface (its radius of curvature there) and the roller (or the
 * flat face), both of the follower's material. NaN without a width, for a
 * knife edge, or where the surface is a cusp. */
double cd_cam_contact_stress(const cd_cam *cam, double phi, double normal_force);

/* The arm's angle at zero swing (oscillating followers), rad from +x. */
double cd_cam_arm_angle0(const cd_cam *cam);

/* The contact point on the cam surface, in the cam's frame (x, y), m. */
void cd_cam_surface_point(const cd_cam *cam, double phi, double xy[2]);

/* A discontinuity of lift (order 0), velocity (1) or acceleration (2) at a
 * segment boundary. */
typedef struct cd_jump {
  double angle;    /* rad */
  int order;
  double left, right;   /* the limits either side, m / m per rad^order */
} cd_jump;

#define CD_MAX_JUMPS 64
#define CD_MAX_SPANS 32

/* A stretch of cam angle [from, to], rad: from in [0, 2 pi), to > from; a
 * stretch across phi = 0 has to > 2 pi. */
typedef struct cd_span {
  double from, to;
  double min_radius, min_radius_at;   /* concave stretches: smallest |radius|, m; where, rad */
} cd_span;

/* A program's ramps, in order: the segment (0-based), opening (+1) or closing
 * (-1), where it lies, its height (m) and its velocity where it meets its
 * flank (m/rad, positive for both). Returns how many (0 for other cams). */
typedef struct cd_ramp_info {
  int segment, dir;
  double from, to;      /* rad */
  double height;        /* m */
  double velocity;      /* m/rad */
  cd_ramp_law law;
} cd_ramp_info;
int cd_cam_ramps(const cd_cam *cam, cd_ramp_info *out, int max);
const char *cd_ramp_law_name(cd_ramp_law law);
/* The law named ("constant_velocity", "cosine", "poly"); CD_EINVAL otherwise. */
int cd_ramp_law_named(const char *name, cd_ramp_law *law, cd_error *err);

/* Every extreme is the true one over the closed pieces of the profile: the
 * segments of a program (one-sided limits at their ends included, where a
 * law's derivative jumps) or the whole revolution of a smooth cam. An "_at"
 * of a one-sided limit is the boundary's angle. */
typedef struct cd_cam_report {
  double max_pressure_angle, max_pressure_angle_at;      /* rad, rad (absolute value) */
  double min_curvature_radius, min_curvature_radius_at;  /* smallest convex radius outside undercut, m; rad
                                                            (HUGE_VAL if none) */
  int concave;                                           /* the surface has concave parts */
  double min_concave_radius, min_concave_radius_at;      /* smallest |radius| where concave */
  int undercut;                                          /* the follower cannot follow */
  double undercut_from, undercut_to;                     /* rad: the first undercut stretch */
  double max_lift, max_lift_at;                          /* m, rad */
  double face_min, face_max;                             /* flat: contact offsets y' range, m */
  double face_width;                                     /* flat: face_max - face_min, m */
  int njump;
  cd_jump jump[CD_MAX_JUMPS];
  int nundercut, nconcave;             /* stretches found (only the first CD_MAX_SPANS kept) */
  cd_span undercut_span[CD_MAX_SPANS]; /* where the follower cannot follow (not concave) */
  cd_span concave_span[CD_MAX_SPANS];  /* concave and followable: |radius| > the roller's */
} cd_cam_report;

/* Samples each piece of the revolution (n >= 360 points in all) and polishes
 * every extreme and every stretch's ends between samples (Brent, GSL). */
void cd_cam_check(const cd_cam *cam, int n, cd_cam_report *rep);

#endif
