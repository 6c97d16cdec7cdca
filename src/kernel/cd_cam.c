/* cd_cam.c — lift evaluation and follower geometry of disc cams. */
#include "cd_cam.h"
#include "cd_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct cd_cam {
  cd_cam_kind kind;
  cd_follower follower;
  double base_radius;   /* Rb, m */
  double pitch_d;       /* knife/roller: sqrt((Rb + r)^2 - offset^2), the pitch point's
                           height at zero lift, m */
  double theta0;        /* oscillating: the arm's angle at zero swing, rad */
  double radius, ecc;   /* eccentric disc, m */
  double c0x, c0y;      /* eccentric: disc centre at phi = 0, m */
  int nseg;
  cd_segment *seg;
  cd_pspline *sp;
  double max_lift;      /* m */
};

/* ------------------------------------------------------------ construction */

static int check_follower(const cd_follower *f, double rb, cd_error *err) {
  if (f->kind == CD_FOLLOWER_ROLLER && !(f->radius > 0.0 && isfinite(f->radius)))
    return cd_fail(err, CD_EINVAL, "follower.radius must be > 0 (got %g)", f->radius);
  if (f->kind == CD_FOLLOWER_OSCILLATING) {
    if (!(f->radius >= 0.0 && isfinite(f->radius)))
      return cd_fail(err, CD_EINVAL, "follower.radius must be >= 0 (got %g)", f->radius);
    if (!(f->arm > 0.0 && isfinite(f->arm)))
      return cd_fail(err, CD_EINVAL, "follower.arm must be > 0 (got %g)", f->arm);
    if (!isfinite(f->pivot_x) || !isfinite(f->pivot_y))
      return cd_fail(err, CD_EINVAL, "follower.pivot must be finite (got %g, %g)", f->pivot_x, f->pivot_y);
    /* the arm's end must reach the pitch base circle, |P + arm u| = Rb + r */
    double D = hypot(f->pivot_x, f->pivot_y), rp = rb + f->radius;
    if (!(D > 0.0) || fabs(D - f->arm) > rp || D + f->arm < rp)
      return cd_fail(err, CD_EINVAL,
                     "follower.arm (%g m) from the pivot %g m away cannot put the roller on the base circle "
                     "(radius %g m plus roller %g m)", f->arm, D, rb, f->radius);
    return CD_OK;
  }
  if (!isfinite(f->offset))
    return cd_fail(err, CD_EINVAL, "follower.offset must be finite (got %g)", f->offset);
  double rr = f->kind == CD_FOLLOWER_ROLLER ? f->radius : 0.0;
  if (f->kind != CD_FOLLOWER_FLAT && !(fabs(f->offset) < rb + rr))
    return cd_fail(err, CD_EINVAL,
                   "follower.offset must be smaller than the base radius%s (got |%g| >= %g)",
                   rr > 0 ? " plus the roller radius" : "", f->offset, rb + rr);
  return CD_OK;
}

static cd_cam *cam_new(cd_cam_kind kind, double rb, const cd_follower *f) {
  cd_cam *cam = calloc(1, sizeof *cam);
  if (!cam) return NULL;
  cam->kind = kind;
  cam->follower = *f;
  if (f->kind != CD_FOLLOWER_ROLLER && f->kind != CD_FOLLOWER_OSCILLATING) cam->follower.radius = 0.0;
  if (f->kind == CD_FOLLOWER_FLAT) cam->follower.offset = 0.0;
  cam->base_radius = rb;
  double rp = rb + cam->follower.radius;
  if (f->kind == CD_FOLLOWER_OSCILLATING) {
    /* P.u = (rp^2 - D^2 - arm^2) / (2 arm) = D cos(theta - beta); the root
       with sin(theta - beta) <= 0 moves the roller outwards as the swing grows */
    double px = f->pivot_x, py = f->pivot_y, D = hypot(px, py), La = f->arm;
    double q = (rp * rp - D * D - La * La) / (2.0 * La * D);
    if (q > 1.0) q = 1.0;
    if (q < -1.0) q = -1.0;
    cam->theta0 = atan2(py, px) - acos(q);
    cam->follower.offset = 0.0;
  } else {
    cam->pitch_d = sqrt(rp * rp - cam->follower.offset * cam->follower.offset);
  }
  return cam;
}

static void find_max_lift(cd_cam *cam) {
  double y[4], best = -HUGE_VAL;
  for (int i = 0; i < 3600; i++) {
    cd_cam_eval(cam, CD_TWO_PI * i / 3600, y);
    if (y[0] > best) best = y[0];
  }
  cam->max_lift = best;
}

cd_cam *cd_cam_eccentric_create(double radius, double ecc, const cd_follower *f, cd_error *err) {
  if (!(radius > 0.0 && isfinite(radius))) {
    cd_fail(err, CD_EINVAL, "radius must be > 0 (got %g)", radius);
    return NULL;
  }
  if (!(ecc > 0.0 && isfinite(ecc))) {
    cd_fail(err, CD_EINVAL, "eccentricity must be > 0 (got %g)", ecc);
    return NULL;
  }
  if (!(ecc < radius)) {
    cd_fail(err, CD_EINVAL, "eccentricity must be smaller than radius (got %g >= %g)", ecc, radius);
    return NULL;
  }
  double rb = radius - ecc;
  if (f->kind == CD_FOLLOWER_OSCILLATING) {
    cd_fail(err, CD_EINVAL, "an oscillating follower needs a cam given by its motion program "
                            "(camdyn.cam.segments, table or fn)");
    return NULL;
  }
  if (check_follower(f, rb, err)) return NULL;
  cd_cam *cam = cam_new(CD_CAM_ECCENTRIC, rb, f);
  if (!cam) {
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  cam->radius = radius;
  cam->ecc = ecc;
  if (cam->follower.kind == CD_FOLLOWER_FLAT) {
    cam->c0x = 0.0;
    cam->c0y = -ecc;
  } else {
    /* at phi = 0 the disc centre lies opposite the pitch point, so the
       follower is at its lowest */
    double rp = rb + cam->follower.radius;
    cam->c0x = -ecc * cam->follower.offset / rp;
    cam->c0y = -ecc * cam->pitch_d / rp;
  }
  find_max_lift(cam);
  return cam;
}

cd_cam *cd_cam_segments_create(double rb, const cd_follower *f, const cd_segment *seg, int nseg,
                               cd_error *err) {
  if (!(rb > 0.0 && isfinite(rb))) {
    cd_fail(err, CD_EINVAL, "base_radius must be > 0 (got %g)", rb);
    return NULL;
  }
  if (check_follower(f, rb, err)) return NULL;
  if (nseg < 1) {
    cd_fail(err, CD_EINVAL, "needs at least one segment");
    return NULL;
  }
  double sum = 0.0;
  for (int i = 0; i < nseg; i++) {
    if (!(seg[i].beta > 0.0 && isfinite(seg[i].beta))) {
      cd_fail(err, CD_EINVAL, "segment %d: angle must be > 0 (got %g)", i + 1, seg[i].beta);
      return NULL;
    }
    if (seg[i].kind == CD_SEG_RISE && !(seg[i].lift > 0.0 && isfinite(seg[i].lift))) {
      cd_fail(err, CD_EINVAL, "segment %d: a rise needs lift > 0 (got %g)", i + 1, seg[i].lift);
      return NULL;
    }
    if (seg[i].kind == CD_SEG_RETURN && !isfinite(seg[i].lift)) {
      cd_fail(err, CD_EINVAL, "segment %d: lift must be finite (got %g)", i + 1, seg[i].lift);
      return NULL;
    }
    sum += seg[i].beta;
  }
  if (fabs(sum - CD_TWO_PI) > 1e-9 * CD_TWO_PI) {
    cd_fail(err, CD_EINVAL,
            "segment angles must add up to 2*pi = 360 deg (got %.10g rad = %.6g deg)", sum,
            sum * 180.0 / CD_PI);
    return NULL;
  }
  cd_cam *cam = cam_new(CD_CAM_SEGMENTS, rb, f);
  if (cam) cam->seg = malloc(sizeof(cd_segment) * nseg);
  if (!cam || !cam->seg) {
    cd_cam_destroy(cam);
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  memcpy(cam->seg, seg, sizeof(cd_segment) * nseg);
  cam->nseg = nseg;
  double start = 0.0, y = 0.0;
  for (int i = 0; i < nseg; i++) {
    cd_segment *s = &cam->seg[i];
    s->start = start;
    s->y0 = y;
    switch (s->kind) {
      case CD_SEG_RISE: s->dy = s->lift; break;
      case CD_SEG_DWELL: s->dy = 0.0; break;
      case CD_SEG_RETURN: s->dy = s->lift < 0.0 ? -y : -s->lift; break;
    }
    y += s->dy;
    start += s->beta;
  }
  /* absorb the rounding of the sum so the last segment ends at exactly 2 pi */
  cam->seg[nseg - 1].beta = CD_TWO_PI - cam->seg[nseg - 1].start;
  find_max_lift(cam);
  return cam;
}

cd_cam *cd_cam_spline_create(double rb, const cd_follower *f, const double *angle,
                             const double *lift, int n, cd_error *err) {
  if (!(rb > 0.0 && isfinite(rb))) {
    cd_fail(err, CD_EINVAL, "base_radius must be > 0 (got %g)", rb);
    return NULL;
  }
  if (check_follower(f, rb, err)) return NULL;
  cd_pspline *sp = cd_pspline_create(angle, lift, n, err);
  if (!sp) return NULL;
  cd_cam *cam = cam_new(CD_CAM_SPLINE, rb, f);
  if (!cam) {
    cd_pspline_destroy(sp);
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  cam->sp = sp;
  find_max_lift(cam);
  return cam;
}

void cd_cam_destroy(cd_cam *cam) {
  if (!cam) return;
  free(cam->seg);
  cd_pspline_destroy(cam->sp);
  free(cam);
}

cd_cam_kind cd_cam_kind_of(const cd_cam *cam) { return cam->kind; }
const cd_follower *cd_cam_follower(const cd_cam *cam) { return &cam->follower; }
double cd_cam_base_radius(const cd_cam *cam) { return cam->base_radius; }
double cd_cam_max_lift(const cd_cam *cam) { return cam->max_lift; }
int cd_cam_segment_count(const cd_cam *cam) { return cam->nseg; }
const cd_segment *cd_cam_segment(const cd_cam *cam, int i) {
  return i >= 0 && i < cam->nseg ? &cam->seg[i] : NULL;
}
int cd_cam_spline_points(const cd_cam *cam) { return cam->sp ? cd_pspline_size(cam->sp) : 0; }
void cd_cam_eccentric_params(const cd_cam *cam, double *radius, double *ecc) {
  *radius = cam->radius;
  *ecc = cam->ecc;
}

/* ---------------------------------------------------------------- lift */

/* The eccentric disc: the pitch point rides on a circle of radius R + r about
 * the disc centre C(phi) = Rot(phi) C0, so Y = Cy + sqrt(rho^2 - (eps - Cx)^2),
 * differentiated three times in closed form. */
static void eccentric_eval(const cd_cam *cam, double phi, double y[4]) {
  double c = cos(phi), s = sin(phi);
  double cx = cam->c0x * c - cam->c0y * s, cy = cam->c0x * s + cam->c0y * c;
  if (cam->follower.kind == CD_FOLLOWER_FLAT) {
    /* face touches the top of the disc: Y = Cy + R */
    y[0] = cy + cam->radius - cam->base_radius;
    y[1] = cx;
    y[2] = -cy;
    y[3] = -cx;
    return;
  }
  double cx1 = -cy, cx2 = -cx, cx3 = cy;       /* derivatives of Cx */
  double cy1 = cx, cy2 = -cy, cy3 = -cx;       /* derivatives of Cy */
  double rho = cam->radius + cam->follower.radius;
  double w = cam->follower.offset - cx;
  double q = sqrt(rho * rho - w * w);
  double u = w * cx1, u1 = -cx1 * cx1 + w * cx2, u2 = -3.0 * cx1 * cx2 + w * cx3;
  double q1 = u / q;
  double q2 = (u1 - q1 * q1) / q;
  double q3 = (u2 - 3.0 * q1 * q2) / q;
  y[0] = cy + q - cam->pitch_d;
  y[1] = cy1 + q1;
  y[2] = cy2 + q2;
  y[3] = cy3 + q3;
}

static int find_segment(const cd_cam *cam, double phi) {
  int lo = 0, hi = cam->nseg - 1;
  while (lo < hi) {
    int mid = (lo + hi + 1) / 2;
    if (cam->seg[mid].start <= phi) lo = mid; else hi = mid - 1;
  }
  return lo;
}

static void segment_eval(const cd_segment *s, double phi, double y[4]) {
  if (s->kind == CD_SEG_DWELL) {
    y[0] = s->y0;
    y[1] = y[2] = y[3] = 0.0;
    return;
  }
  double f[4], b = s->beta;
  cd_law_eval(&s->law, (phi - s->start) / b, f);
  y[0] = s->y0 + s->dy * f[0];
  y[1] = s->dy * f[1] / b;
  y[2] = s->dy * f[2] / (b * b);
  y[3] = s->dy * f[3] / (b * b * b);
}

void cd_cam_eval(const cd_cam *cam, double phi, double y[4]) {
  switch (cam->kind) {
    case CD_CAM_ECCENTRIC:
      eccentric_eval(cam, phi, y);
      break;
    case CD_CAM_SEGMENTS: {
      double w = cd_wrap_angle(phi);
      segment_eval(&cam->seg[find_segment(cam, w)], w, y);
      break;
    }
    case CD_CAM_SPLINE:
      cd_pspline_eval(cam->sp, phi, y);
      break;
  }
}

/* ------------------------------------------------------------ geometry */

/* The pitch point (the knife tip or the roller's centre) in the ground frame,
 * its first two derivatives in phi, and the unit direction the follower moves
 * it: along +Y for translating followers, across the arm for oscillating ones. */
static void pitch_point(const cd_cam *cam, const double y[4], double C[2], double C1[2], double C2[2],
                        double dir[2]) {
  const cd_follower *f = &cam->follower;
  if (f->kind == CD_FOLLOWER_OSCILLATING) {
    double th = cam->theta0 + y[0], La = f->arm;
    double ux = cos(th), uy = sin(th);
    C[0] = f->pivot_x + La * ux;
    C[1] = f->pivot_y + La * uy;
    C1[0] = -La * y[1] * uy;
    C1[1] = La * y[1] * ux;
    C2[0] = La * (-y[2] * uy - y[1] * y[1] * ux);
    C2[1] = La * (y[2] * ux - y[1] * y[1] * uy);
    dir[0] = -uy;
    dir[1] = ux;
    return;
  }
  C[0] = f->offset;
  C[1] = cam->pitch_d + y[0];
  C1[0] = 0.0;
  C1[1] = y[1];
  C2[0] = 0.0;
  C2[1] = y[2];
  dir[0] = 0.0;
  dir[1] = 1.0;
}

/* The pitch curve as the cam sees it, written in the rotating frame:
 * tangent T = C' - J C and second derivative A = C'' - 2 J C' - C
 * (J turns a vector by +90 degrees). */
static void pitch_frame(const double C[2], const double C1[2], const double C2[2], double T[2], double A[2]) {
  T[0] = C1[0] + C[1];
  T[1] = C1[1] - C[0];
  A[0] = C2[0] + 2.0 * C1[1] - C[0];
  A[1] = C2[1] - 2.0 * C1[0] - C[1];
}

double cd_cam_pressure_angle(const cd_cam *cam, double phi) {
  if (cam->follower.kind == CD_FOLLOWER_FLAT) return 0.0;
  double y[4], C[2], C1[2], C2[2], dir[2], T[2], A[2];
  cd_cam_eval(cam, phi, y);
  pitch_point(cam, y, C, C1, C2, dir);
  pitch_frame(C, C1, C2, T, A);
  /* the contact normal (-Ty, Tx) against the follower's direction of motion */
  double nx = -T[1], ny = T[0];
  return atan2(dir[0] * ny - dir[1] * nx, dir[0] * nx + dir[1] * ny);
}

/* Radius of curvature of the pitch curve: |T|^3 / (A x T), positive where
 * convex (the curve runs clockwise in the cam's frame). */
static double pitch_radius(const double T[2], const double A[2]) {
  double cross = T[0] * A[1] - T[1] * A[0];
  double t3 = pow(T[0] * T[0] + T[1] * T[1], 1.5);
  if (cross == 0.0) return HUGE_VAL;
  return -t3 / cross;
}

double cd_cam_curvature_radius(const cd_cam *cam, double phi) {
  double y[4], C[2], C1[2], C2[2], dir[2], T[2], A[2];
  cd_cam_eval(cam, phi, y);
  if (cam->follower.kind == CD_FOLLOWER_FLAT) return cam->base_radius + y[0] + y[2];
  pitch_point(cam, y, C, C1, C2, dir);
  pitch_frame(C, C1, C2, T, A);
  return pitch_radius(T, A) - cam->follower.radius;
}

double cd_cam_arm_angle0(const cd_cam *cam) { return cam->theta0; }

void cd_cam_surface_point(const cd_cam *cam, double phi, double xy[2]) {
  double y[4], gx, gy;
  cd_cam_eval(cam, phi, y);
  if (cam->follower.kind == CD_FOLLOWER_FLAT) {
    gx = y[1];
    gy = cam->base_radius + y[0];
  } else {
    double C[2], C1[2], C2[2], dir[2], T[2], A[2];
    pitch_point(cam, y, C, C1, C2, dir);
    pitch_frame(C, C1, C2, T, A);
    /* the contact lies one roller radius inside the pitch curve */
    double nx = -T[1], ny = T[0], nn = hypot(nx, ny);
    gx = C[0] - cam->follower.radius * nx / nn;
    gy = C[1] - cam->follower.radius * ny / nn;
  }
  /* the ground-frame point seen from the cam, which has turned by phi */
  double c = cos(phi), s = sin(phi);
  xy[0] = gx * c + gy * s;
  xy[1] = -gx * s + gy * c;
}

/* ------------------------------------------------------------- check */

/* What the check's polishing step minimises. */
enum { PROBE_PRESSURE, PROBE_CURVATURE, PROBE_LIFT, PROBE_FACE_LOW, PROBE_FACE_HIGH };
typedef struct { const cd_cam *cam; int what; } probe;

/* Quantities minimised by the check's polishing step. */
static double probe_fn(double phi, void *ctx) {
  const probe *p = ctx;
  double y[4];
  switch (p->what) {
    case PROBE_PRESSURE: return -fabs(cd_cam_pressure_angle(p->cam, phi));
    case PROBE_CURVATURE: return cd_cam_curvature_radius(p->cam, phi);   /* convex minimum */
    case PROBE_LIFT: cd_cam_eval(p->cam, phi, y); return -y[0];
    case PROBE_FACE_LOW: cd_cam_eval(p->cam, phi, y); return y[1];
    default: cd_cam_eval(p->cam, phi, y); return -y[1];                  /* PROBE_FACE_HIGH */
  }
}

static double polish(const cd_cam *cam, int what, int n, int i, double *val) {
  probe p = {cam, what};
  double h = CD_TWO_PI / n;
  return cd_refine_min(probe_fn, &p, (i - 1) * h, i * h, (i + 1) * h, val);
}

/* scale: the size the derivative has in these segments (lift / beta^order),
 * so round-off in a law's coefficients is not mistaken for a jump. */
static void add_jump(cd_cam_report *rep, double angle, int order, double left, double right, double scale) {
  scale = fmax(scale, fmax(fabs(left), fabs(right)));
  if (fabs(left - right) <= 1e-9 * scale + 1e-15) return;
  if (rep->njump >= CD_MAX_JUMPS) return;
  cd_jump *j = &rep->jump[rep->njump++];
  j->angle = angle;
  j->order = order;
  j->left = left;
  j->right = right;
}

static int is_undercut(const cd_cam *cam, double rho_surface) {
  if (cam->follower.kind == CD_FOLLOWER_FLAT) return rho_surface < 0.0;
  if (cam->follower.kind == CD_FOLLOWER_ROLLER ||
      (cam->follower.kind == CD_FOLLOWER_OSCILLATING && cam->follower.radius > 0.0)) {
    double rp = rho_surface + cam->follower.radius;   /* pitch radius */
    return rp > 0.0 && rp < cam->follower.radius;
  }
  return 0;
}

void cd_cam_check(const cd_cam *cam, int n, cd_cam_report *rep) {
  if (n < 360) n = 360;
  memset(rep, 0, sizeof *rep);
  rep->min_curvature_radius = HUGE_VAL;
  rep->min_concave_radius = HUGE_VAL;
  int ipa = 0, irc = -1, icc = -1, ilift = 0, iface_lo = 0, iface_hi = 0;
  double pa = -1, rc = HUGE_VAL, cc = HUGE_VAL, lift = -HUGE_VAL, flo = HUGE_VAL, fhi = -HUGE_VAL;
  int in_undercut = 0;
  for (int i = 0; i < n; i++) {
    double phi = CD_TWO_PI * i / n, y[4];
    cd_cam_eval(cam, phi, y);
    double a = fabs(cd_cam_pressure_angle(cam, phi));
    double r = cd_cam_curvature_radius(cam, phi);
    if (a > pa) { pa = a; ipa = i; }
    if (r > 0 && r < rc) { rc = r; irc = i; }
    if (r < 0 && -r < cc) { cc = -r; icc = i; }
    if (y[0] > lift) { lift = y[0]; ilift = i; }
    if (y[1] < flo) { flo = y[1]; iface_lo = i; }
    if (y[1] > fhi) { fhi = y[1]; iface_hi = i; }
    int u = is_undercut(cam, r);
    if (u && !rep->undercut) { rep->undercut = 1; rep->undercut_from = phi; in_undercut = 1; }
    if (in_undercut) {
      if (u) rep->undercut_to = phi; else in_undercut = 0;
    }
  }
  double v;
  rep->max_pressure_angle_at = cd_wrap_angle(polish(cam, PROBE_PRESSURE, n, ipa, &v));
  rep->max_pressure_angle = -v;
  if (irc >= 0) {
    rep->min_curvature_radius_at = cd_wrap_angle(polish(cam, PROBE_CURVATURE, n, irc, &v));
    rep->min_curvature_radius = v > 0 ? v : rc;
  }
  if (icc >= 0) {
    rep->concave = 1;
    rep->min_concave_radius_at = CD_TWO_PI * icc / n;
    rep->min_concave_radius = cc;
  }
  rep->max_lift_at = cd_wrap_angle(polish(cam, PROBE_LIFT, n, ilift, &v));
  rep->max_lift = -v;
  rep->face_min = flo;
  rep->face_max = fhi;
  {
    double lo, hi;
    polish(cam, PROBE_FACE_LOW, n, iface_lo, &lo);
    polish(cam, PROBE_FACE_HIGH, n, iface_hi, &hi);
    rep->face_min = fmin(lo, flo);
    rep->face_max = fmax(-hi, fhi);
  }
  rep->face_width = rep->face_max - rep->face_min;
  if (cam->kind == CD_CAM_SEGMENTS) {
    /* boundary i is the start of segment i; boundary 0 closes the revolution */
    for (int i = 0; i < cam->nseg; i++) {
      const cd_segment *pv = &cam->seg[(i + cam->nseg - 1) % cam->nseg], *s = &cam->seg[i];
      double l[4], r[4];
      segment_eval(pv, pv->start + pv->beta, l);
      segment_eval(s, s->start, r);
      for (int k = 0; k < 3; k++) {
        double scale = fmax(fabs(pv->dy) / pow(pv->beta, k), fabs(s->dy) / pow(s->beta, k));
        add_jump(rep, s->start, k, l[k], r[k], scale);
      }
    }
  }
}
