/* cd_cam.c — lift evaluation and follower geometry of disc cams. */
#include "cd_cam.h"

#include "cd_alloc.h"
#include "cd_util.h"

#include <math.h>
#include <stdio.h>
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
  if (!(f->width >= 0.0 && isfinite(f->width)))
    return cd_fail(err, CD_EINVAL, "follower.width must be >= 0 m (got %g)", f->width);
  if (!(f->youngs >= 0.0 && isfinite(f->youngs)) || (f->youngs == 0.0 && f->poisson != 0.0))
    return cd_fail(err, CD_EINVAL, "follower.E must be > 0 Pa (got %g)", f->youngs);
  if (!(f->poisson >= 0.0 && f->poisson < 0.5))
    return cd_fail(err, CD_EINVAL, "follower.nu must be in [0, 0.5) (got %g)", f->poisson);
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
  cd_cam *cam = cd_calloc(1, sizeof *cam);
  if (!cam) return NULL;
  cam->kind = kind;
  cam->follower = *f;
  if (!(f->youngs > 0.0)) {   /* not given: steel */
    cam->follower.youngs = 210e9;
    cam->follower.poisson = 0.3;
  }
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

/* The largest lift, and whether the profile is finite everywhere (huge but
 * finite inputs can overflow the geometry: a 1e300 m disc). */
static int find_max_lift(cd_cam *cam) {
  double y[4], best = -HUGE_VAL;
  int finite = 1;
  for (int i = 0; i < 3600; i++) {
    cd_cam_eval(cam, CD_TWO_PI * i / 3600, y);
    if (y[0] > best) best = y[0];
    for (int k = 0; k < 4; k++) finite &= isfinite(y[k]) != 0;
  }
  cam->max_lift = best;
  return finite && isfinite(best);
}

static cd_cam *checked(cd_cam *cam, cd_error *err) {
  if (find_max_lift(cam)) return cam;
  cd_cam_destroy(cam);
  cd_fail(err, CD_EINVAL, "the cam's lift is not a finite number everywhere: its dimensions are too large or "
                          "too far apart for double precision (camdyn works in m: 20*mm)");
  return NULL;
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
  return checked(cam, err);
}

static const char *const seg_kind_name[] = {"rise", "dwell", "return", "ramp"};

static void segment_eval(const cd_segment *s, double phi, double y[4]);

/* ------------------------------------------------------------ ramps */

static const char *const ramp_law_names[] = {"constant_velocity", "cosine", "poly", NULL};

const char *cd_ramp_law_name(cd_ramp_law law) {
  return law >= CD_RAMP_CONSTANT_VELOCITY && law <= CD_RAMP_POLY ? ramp_law_names[law] : "?";
}

int cd_ramp_law_named(const char *name, cd_ramp_law *law, cd_error *err) {
  for (int i = 0; ramp_law_names[i]; i++)
    if (strcmp(name, ramp_law_names[i]) == 0) {
      *law = (cd_ramp_law)i;
      return CD_OK;
    }
  return cd_fail(err, CD_EINVAL, "unknown ramp law '%s' (known: constant_velocity, cosine, poly)", name);
}

/* The blend a flank is given to start at a ramp's velocity: g(0) = 0,
 * g'(0) = 1, the second and third derivatives zero there, and g with its first
 * three derivatives zero at u = 1:
 * g = u (1 - u)^4 (1 + 4 u + 10 u^2) = u - 20 u^4 + 45 u^5 - 36 u^6 + 10 u^7. */
static const cd_law blend_law = {.kind = CD_LAW_POLY, .name = "blend", .ncoef = 8,
                                 .coef = {0, 1, 0, 0, -20, 45, -36, 10}};
/* The same with the fourth derivative zero at both ends too, for flanks of
 * degree 9 (poly456789), which keep theirs zero at the ends: the sum stays a
 * polynomial of degree 9 whose fourth derivative meets the ramp's (zero):
 * g = u (1 - u)^5 (1 + 5 u + 15 u^2 + 35 u^3)
 *   = u - 70 u^5 + 224 u^6 - 280 u^7 + 160 u^8 - 35 u^9. */
static const cd_law blend9_law = {.kind = CD_LAW_POLY, .name = "blend9", .ncoef = 10,
                                  .coef = {0, 1, 0, 0, 0, -70, 224, -280, 160, -35}};

/* A flank's blend: of its law's degree, so a poly4567 flank stays degree 7. */
static const cd_law *blend_of(const cd_segment *s) {
  return s->law.kind == CD_LAW_POLY && s->law.ncoef > 8 ? &blend9_law : &blend_law;
}

/* The opening ramp's lift r and its derivatives per unit u, in lift units,
 * at u in [0, 1] (0 on the base circle, 1 at the flank). */
static void ramp_shape(const cd_segment *s, double u, double r[4]) {
  double h = s->height, vb = s->velocity * s->beta;
  switch (s->ramp_law) {
    case CD_RAMP_CONSTANT_VELOCITY: {
      double a = s->accel;
      if (u < a) {   /* the velocity grows along a cycloid S(t) = t - sin(2 pi t) / (2 pi) */
        double t = u / a, c = cos(CD_TWO_PI * t), sn = sin(CD_TWO_PI * t);
        r[0] = vb * a * (0.5 * t * t + (c - 1.0) / (CD_TWO_PI * CD_TWO_PI));
        r[1] = vb * (t - sn / CD_TWO_PI);
        r[2] = vb * (1.0 - c) / a;
        r[3] = vb * CD_TWO_PI * sn / (a * a);
      } else {
        r[0] = vb * (0.5 * a + u - a);
        r[1] = vb;
        r[2] = r[3] = 0.0;
      }
      break;
    }
    case CD_RAMP_COSINE: {
      double k = 0.5 * CD_PI, c = cos(k * u), sn = sin(k * u);
      r[0] = h * (1.0 - c);
      r[1] = h * k * sn;
      r[2] = h * k * k * c;
      r[3] = -h * k * k * k * sn;
      break;
    }
    case CD_RAMP_POLY: {
      double f[4];
      cd_law_eval(&s->ramp_poly, u, f);
      for (int k = 0; k < 4; k++) r[k] = h * f[k];
      break;
    }
  }
}

/* Works out a ramp's own shape from its height, length and velocity (a
 * velocity <= 0 takes the law's own), refusing a ramp that cannot be built:
 * each message names the segment and says what would fit. */
static int ramp_setup(cd_segment *s, int i, const char *u, cd_error *err) {
  double h = s->height, b = s->beta, v = s->velocity;
  double deg = CD_PI / 180.0;
  if (!(h > 0.0 && isfinite(h)))
    return cd_fail(err, CD_EINVAL, "segment %d (ramp): height must be > 0 %s (got %g)", i + 1, u, h);
  if (!isfinite(v))
    return cd_fail(err, CD_EINVAL, "segment %d (ramp): velocity must be finite (got %g)", i + 1, v);
  switch (s->ramp_law) {
    case CD_RAMP_CONSTANT_VELOCITY:
      if (!(v > 0.0)) v = 4.0 * h / (3.0 * b);
      /* the velocity builds up over a fraction a of the ramp: h = v b (1 - a / 2) */
      if (!(v * b > h * (1.0 + 1e-9)))
        return cd_fail(err, CD_EINVAL,
                       "segment %d (ramp): at velocity %g %s/rad (%.4g %s/deg) a %.4g deg ramp rises at most %g %s, "
                       "less than its height %g %s: give velocity > height/beta = %g %s/rad (%.4g %s/deg), a longer "
                       "ramp or a lower height", i + 1, v, u, v * deg, u, b / deg, v * b, u, h, u, h / b, u,
                       h / b * deg, u);
      if (v * b > 2.0 * h * (1.0 + 1e-12))
        return cd_fail(err, CD_EINVAL,
                       "segment %d (ramp): at velocity %g %s/rad (%.4g %s/deg) a %.4g deg ramp overshoots its height "
                       "%g %s even if it spends all of it speeding up: give velocity <= 2 height/beta = %g %s/rad "
                       "(%.4g %s/deg), a shorter ramp or a larger height", i + 1, v, u, v * deg, u, b / deg, h, u,
                       2 * h / b, u, 2 * h / b * deg, u);
      s->accel = fmin(1.0, 2.0 * (1.0 - h / (v * b)));
      break;
    case CD_RAMP_COSINE: {
      double own = 0.5 * CD_PI * h / b;
      if (v > 0.0 && fabs(v - own) > 1e-6 * own)
        return cd_fail(err, CD_EINVAL,
                       "segment %d (ramp): a cosine ramp's velocity is pi height / (2 beta) = %g %s/rad (%.4g %s/deg), "
                       "not %g: leave velocity out, or use law = \"constant_velocity\" for a velocity of your own",
                       i + 1, own, u, own * deg, u, v);
      v = own;
      break;
    }
    case CD_RAMP_POLY: {
      if (!(v > 0.0)) v = 2.0 * h / b;
      double w = v * b / h;
      const double a0[4] = {0, 0, 0, 0}, a1[4] = {1, w, 0, 0};
      if (cd_law_poly(&s->ramp_poly, a0, 4, a1, 4, err)) return CD_EINVAL;
      snprintf(s->ramp_poly.name, sizeof s->ramp_poly.name, "ramp poly");
      /* s' = p' + w q' is linear in w and turns negative near u = 0 once
         w > 7/3 (p' ~ 140 u^3, q' ~ -60 u^3): sampled, to say where */
      for (int k = 1; k < 1024; k++) {
        double f[4];
        cd_law_eval(&s->ramp_poly, k / 1024.0, f);
        if (f[1] < 0.0)
          return cd_fail(err, CD_EINVAL,
                         "segment %d (ramp): a poly ramp of %.4g deg and height %g %s at velocity %g %s/rad (%.4g "
                         "%s/deg) would fall back on its way up (%.4g deg into it): keep velocity <= 7/3 height/beta "
                         "= %g %s/rad (%.4g %s/deg)", i + 1, b / deg, h, u, v, u, v * deg, u, b * k / 1024.0 / deg,
                         7.0 / 3.0 * h / b, u, 7.0 / 3.0 * h / b * deg, u);
      }
      break;
    }
    default:
      return cd_fail(err, CD_EINVAL, "segment %d (ramp): unknown ramp law %d", i + 1, (int)s->ramp_law);
  }
  s->velocity = v;
  return CD_OK;
}

/* A flank next to a ramp must start (rise) or end (return) at rest in its own
 * law, or the blend cannot make its velocity meet the ramp's; and the blended
 * flank must keep moving one way, or the ramp's velocity is more than the
 * flank carries. The largest velocity it carries is the smallest of
 * (|dy| s' / beta) / (-g') over the stretch where the blend slows it. */
static int check_flank(const cd_segment *s, int i, int ramp, const char *u, cd_error *err) {
  double deg = CD_PI / 180.0, f[4], g[4];
  int rise = s->kind == CD_SEG_RISE;
  cd_law_eval(&s->law, rise ? 0.0 : 1.0, f);
  double vend = s->dy * f[1] / s->beta;   /* the law's own velocity where the ramp joins, m/rad */
  double scale = fabs(s->dy) / s->beta;
  if (fabs(vend) > 1e-9 * scale + 1e-15)
    return cd_fail(err, CD_EINVAL,
                   "segment %d (%s, law '%s') cannot meet the ramp (segment %d) with finite acceleration: its law %s "
                   "at %g %s/rad of its own, on top of the ramp's; use a law that %s at rest (cycloidal, poly345, "
                   "poly4567, poly456789, modtrap, modsine, harmonic)", i + 1, seg_kind_name[s->kind], s->law.name, ramp + 1,
                   rise ? "starts" : "ends", vend, u, rise ? "starts" : "ends");
  double v = rise ? s->v0 : -s->v1, vmax = HUGE_VAL;   /* the ramp's speed, > 0 */
  int bad = 0;
  double bad_at = 0.0;
  for (int k = 1; k < 2048; k++) {
    double x = k / 2048.0;
    cd_law_eval(&s->law, x, f);
    cd_law_eval(blend_of(s), rise ? x : 1.0 - x, g);
    double own = fabs(s->dy) * f[1] / s->beta;   /* >= 0: the flank's own speed */
    if (g[1] < 0.0) vmax = fmin(vmax, own / -g[1]);
    if (!bad && own + v * g[1] < 0.0) {
      bad = 1;
      bad_at = s->start + x * s->beta;
    }
  }
  if (bad)
    return cd_fail(err, CD_EINVAL,
                   "segment %d (%s, law '%s', %.4g deg): the ramp's velocity %g %s/rad (%.4g %s/deg, segment %d) is "
                   "more than this flank can carry: its lift would turn back at %.4g deg; keep the ramp's velocity "
                   "below %g %s/rad (%.4g %s/deg), or make the flank longer or its lift larger", i + 1,
                   seg_kind_name[s->kind], s->law.name, s->beta / deg, v, u, v * deg, u, ramp + 1, bad_at / deg, vmax,
                   u, vmax * deg, u);
  return CD_OK;
}

/* Fills each segment's start, lift and change, and refuses a program that is
 * impossible: a return of more than the lift reached (the cam would dip below
 * its base circle), a law that takes the lift below zero, a ramp that meets no
 * flank, or a program that is not back on the base circle at 2 pi. Rounding in
 * given lifts (5 - 3 - 2 mm) is absorbed into the last change so the program
 * closes exactly. */
static int chain_segments(cd_cam *cam, cd_error *err) {
  double start = 0.0, y = 0.0, top = 0.0;
  int last_move = -1, n = cam->nseg;
  const char *u = cam->follower.kind == CD_FOLLOWER_OSCILLATING ? "rad" : "m";   /* a swing or a lift */
  for (int i = 0; i < n; i++)
    if (cam->seg[i].kind == CD_SEG_RAMP) {
      int st = ramp_setup(&cam->seg[i], i, u, err);
      if (st) return st;
    }
  for (int i = 0; i < n; i++) {
    cd_segment *s = &cam->seg[i];
    const cd_segment *prev = i > 0 ? &cam->seg[i - 1] : NULL, *next = i + 1 < n ? &cam->seg[i + 1] : NULL;
    s->start = start;
    s->y0 = y;
    s->v0 = s->v1 = 0.0;
    double tol = 1e-9 * fmax(top, fabs(s->lift)) + 1e-15;
    switch (s->kind) {
      case CD_SEG_RISE:
        s->dy = s->lift;
        if (prev && prev->kind == CD_SEG_RAMP && prev->dir > 0) s->v0 = prev->velocity;
        break;
      case CD_SEG_DWELL: s->dy = 0.0; break;
      case CD_SEG_RETURN: {
        int closing = next && next->kind == CD_SEG_RAMP;
        double to = closing ? next->height : 0.0;   /* a closing ramp takes the rest */
        if (closing && !(y > to + tol))
          return cd_fail(err, CD_EINVAL,
                         "segment %d (return) starts at lift %g %s, not above the height %g %s of the closing ramp "
                         "after it (segment %d)", i + 1, y, u, to, u, i + 2);
        if (s->lift >= 0.0 && s->lift > y - to + tol)
          return cd_fail(err, CD_EINVAL,
                         "segment %d: the return's lift %g %s is more than the %g %s reached%s, so the cam would "
                         "go below its base circle; give at most %g %s, or leave lift out to return all of it",
                         i + 1, s->lift, u, y - to, u, closing ? " above the closing ramp" : "", y - to, u);
        if (closing && s->lift >= 0.0 && fabs(y - s->lift - to) > tol)
          return cd_fail(err, CD_EINVAL,
                         "segment %d: the return comes down to %g %s, but the closing ramp after it (segment %d) "
                         "starts at its height %g %s: give lift = %g %s, or leave lift out", i + 1, y - s->lift, u,
                         i + 2, to, u, y - to, u);
        s->dy = s->lift < 0.0 || s->lift > y - to ? -(y - to) : -s->lift;
        if (closing) {
          s->dy = -(y - to);
          s->v1 = -next->velocity;
        }
        break;
      }
      case CD_SEG_RAMP:
        if (prev && prev->kind == CD_SEG_RETURN) {
          s->dir = -1;
          s->dy = -s->height;
        } else if (next && next->kind == CD_SEG_RISE) {
          s->dir = 1;
          s->dy = s->height;
          if (fabs(y) > tol)
            return cd_fail(err, CD_EINVAL,
                           "segment %d (opening ramp) starts at lift %g %s: a ramp rises from the base circle, so it "
                           "follows a dwell on it (or starts the program)", i + 1, y, u);
        } else {
          if (i == n - 1 && cam->seg[0].kind == CD_SEG_RISE)
            return cd_fail(err, CD_EINVAL,
                           "segment %d (ramp) cannot meet a flank with finite acceleration: an opening ramp at the "
                           "end of the program cannot lead across 2*pi into segment 1; start the program with the "
                           "ramp instead", i + 1);
          if (i == 0 && cam->seg[n - 1].kind == CD_SEG_RETURN)
            return cd_fail(err, CD_EINVAL,
                           "segment 1 (ramp) cannot meet a flank with finite acceleration: a closing ramp at the "
                           "start cannot follow the last segment across 2*pi; end the program with the ramp instead");
          return cd_fail(err, CD_EINVAL,
                         "segment %d (ramp) cannot meet a flank with finite acceleration: it ends at %g %s/rad, but "
                         "the %s after it starts at rest; a ramp comes right before a rise (an opening ramp) or right "
                         "after a return (a closing ramp)", i + 1, s->velocity, u,
                         next ? seg_kind_name[next->kind] : "revolution's end");
        }
        break;
    }
    if (s->kind != CD_SEG_DWELL) last_move = i;
    y += s->dy;
    top = fmax(top, y);
    start += s->beta;
  }
  double tol = 1e-9 * top + 1e-15;
  if (fabs(y) > tol) {
    const cd_segment *s = &cam->seg[n - 1];
    return cd_fail(err, CD_EINVAL,
                   "the program ends at lift %g %s, not 0: segment %d (%s, the last) leaves the follower off "
                   "the base circle at 2*pi; a program must close: add a return, or leave out a return's lift "
                   "to come all the way down", y, u, n, seg_kind_name[s->kind]);
  }
  if (last_move >= 0 && cam->seg[last_move].kind != CD_SEG_RAMP)
    cam->seg[last_move].dy -= y;   /* rounding only: closes exactly */
  /* flanks next to ramps: the velocities meet and the flank carries them */
  for (int i = 0; i < n; i++) {
    const cd_segment *s = &cam->seg[i];
    int st = CD_OK;
    if (s->kind == CD_SEG_RISE && s->v0 != 0.0) st = check_flank(s, i, i - 1, u, err);
    if (s->kind == CD_SEG_RETURN && s->v1 != 0.0) st = check_flank(s, i, i + 1, u, err);
    if (st) return st;
  }
  /* a law that dips below its start (a user's polynomial) sends the follower
     below the base circle */
  for (int i = 0; i < n; i++) {
    const cd_segment *s = &cam->seg[i];
    if (s->kind == CD_SEG_DWELL) continue;
    for (int k = 0; k <= 512; k++) {
      double f[4], phi = s->start + s->beta * k / 512.0;
      segment_eval(s, phi, f);
      if (f[0] < -1e-9 * top - 1e-15)
        return cd_fail(err, CD_EINVAL,
                       "segment %d (%s, law '%s'): the lift goes below the base circle (%g %s at %.4g deg); "
                       "a law that overshoots its ends cannot start or end on the base circle",
                       i + 1, seg_kind_name[s->kind],
                       s->kind == CD_SEG_RAMP ? cd_ramp_law_name(s->ramp_law) : s->law.name, f[0], u,
                       phi * 180.0 / CD_PI);
    }
  }
  return CD_OK;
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
    if (seg[i].kind == CD_SEG_RAMP && !(seg[i].height > 0.0 && isfinite(seg[i].height))) {
      cd_fail(err, CD_EINVAL, "segment %d: a ramp needs height > 0 (got %g)", i + 1, seg[i].height);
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
  if (cam) cam->seg = cd_malloc(sizeof(cd_segment) * nseg);
  if (!cam || !cam->seg) {
    cd_cam_destroy(cam);
    cd_fail(err, CD_ENOMEM, "out of memory");
    return NULL;
  }
  memcpy(cam->seg, seg, sizeof(cd_segment) * nseg);
  cam->nseg = nseg;
  if (chain_segments(cam, err)) {
    cd_cam_destroy(cam);
    return NULL;
  }
  /* absorb the rounding of the sum so the last segment ends at exactly 2 pi */
  cam->seg[nseg - 1].beta = CD_TWO_PI - cam->seg[nseg - 1].start;
  return checked(cam, err);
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
  return checked(cam, err);
}

void cd_cam_destroy(cd_cam *cam) {
  if (!cam) return;
  cd_free(cam->seg);
  cd_pspline_destroy(cam->sp);
  cd_free(cam);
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

/* A segment's lift: a dwell's constant, a ramp's shape (mirrored when it
 * closes), or a flank's law plus the blends that make it meet its ramps. */
static void segment_eval(const cd_segment *s, double phi, double y[4]) {
  if (s->kind == CD_SEG_DWELL) {
    y[0] = s->y0;
    y[1] = y[2] = y[3] = 0.0;
    return;
  }
  double f[4], b = s->beta, u = (phi - s->start) / b;
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  if (s->kind == CD_SEG_RAMP) {
    double r[4];
    ramp_shape(s, s->dir > 0 ? u : 1.0 - u, r);   /* closing: the mirror image r(1 - u) */
    double sg = s->dir > 0 ? 1.0 : -1.0;
    y[0] = r[0];
    y[1] = sg * r[1] / b;
    y[2] = r[2] / (b * b);
    y[3] = sg * r[3] / (b * b * b);
    return;
  }
  cd_law_eval(&s->law, u, f);
  y[0] = s->y0 + s->dy * f[0];
  y[1] = s->dy * f[1] / b;
  y[2] = s->dy * f[2] / (b * b);
  y[3] = s->dy * f[3] / (b * b * b);
  if (s->v0 != 0.0) {   /* + beta v0 g(u) */
    double g[4];
    cd_law_eval(blend_of(s), u, g);
    y[0] += b * s->v0 * g[0];
    y[1] += s->v0 * g[1];
    y[2] += s->v0 * g[2] / b;
    y[3] += s->v0 * g[3] / (b * b);
  }
  if (s->v1 != 0.0) {   /* - beta v1 g(1 - u) */
    double g[4];
    cd_law_eval(blend_of(s), 1.0 - u, g);
    y[0] -= b * s->v1 * g[0];
    y[1] += s->v1 * g[1];
    y[2] -= s->v1 * g[2] / b;
    y[3] += s->v1 * g[3] / (b * b);
  }
}

int cd_cam_ramps(const cd_cam *cam, cd_ramp_info *out, int max) {
  int k = 0;
  for (int i = 0; i < cam->nseg; i++) {
    const cd_segment *s = &cam->seg[i];
    if (s->kind != CD_SEG_RAMP) continue;
    if (k < max) {
      cd_ramp_info *r = &out[k];
      r->segment = i;
      r->dir = s->dir;
      r->from = s->start;
      r->to = s->start + s->beta;
      r->height = s->height;
      r->velocity = s->velocity;
      r->law = s->ramp_law;
    }
    k++;
  }
  return k;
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

/* What the geometry says at one angle, evaluated with one piece's formula
 * (seg >= 0: that segment, its ends as one-sided limits; seg < 0: the cam). */
enum { CLS_CONCAVE = -1, CLS_CONVEX = 0, CLS_UNDERCUT = 1 };
typedef struct gpoint {
  double y[4];
  double pa;      /* pressure angle, rad */
  double kappa;   /* pitch-curve curvature 1/rho_p, 1/m, positive convex (flat: unused) */
  double rs;      /* the working surface's radius, m: negative concave, HUGE_VAL straight */
  int cls;        /* CLS_CONCAVE (followable), CLS_CONVEX, CLS_UNDERCUT (not followable) */
} gpoint;

static void piece_eval(const cd_cam *cam, int seg, double phi, double y[4]) {
  if (seg >= 0) segment_eval(&cam->seg[seg], phi, y);
  else cd_cam_eval(cam, phi, y);
}

/* The pitch curve's curvature is -(T x A) / |T|^3 (positive where convex: the
 * curve runs clockwise in the cam's frame). A flat face is undercut (cusped)
 * where Rb + y + y'' < 0 and never follows a concave surface; a knife or a
 * roller follows a concave pitch curve, and a roller is undercut where the
 * convex pitch curve bends tighter than it (0 < rho_p < r: kappa r > 1). */
static void geometry(const cd_cam *cam, int seg, double phi, gpoint *g) {
  piece_eval(cam, seg, phi, g->y);
  const cd_follower *f = &cam->follower;
  if (f->kind == CD_FOLLOWER_FLAT) {
    g->pa = 0.0;
    g->rs = cam->base_radius + g->y[0] + g->y[2];
    g->kappa = 0.0;
    g->cls = g->rs < 0.0 ? CLS_UNDERCUT : CLS_CONVEX;
    return;
  }
  double C[2], C1[2], C2[2], dir[2], T[2], A[2];
  pitch_point(cam, g->y, C, C1, C2, dir);
  pitch_frame(C, C1, C2, T, A);
  /* the contact normal (-Ty, Tx) against the follower's direction of motion */
  double nx = -T[1], ny = T[0];
  g->pa = atan2(dir[0] * ny - dir[1] * nx, dir[0] * nx + dir[1] * ny);
  double cross = T[0] * A[1] - T[1] * A[0];
  g->kappa = -cross / pow(T[0] * T[0] + T[1] * T[1], 1.5);
  g->rs = cross == 0.0 ? HUGE_VAL : 1.0 / g->kappa - f->radius;
  if (g->kappa < 0.0) g->cls = CLS_CONCAVE;
  else if (f->radius > 0.0 && g->kappa * f->radius > 1.0) g->cls = CLS_UNDERCUT;
  else g->cls = CLS_CONVEX;
}

double cd_cam_pressure_angle(const cd_cam *cam, double phi) {
  gpoint g;
  geometry(cam, -1, phi, &g);
  return g.pa;
}

double cd_cam_curvature_radius(const cd_cam *cam, double phi) {
  gpoint g;
  geometry(cam, -1, phi, &g);
  return g.rs;
}

double cd_cam_arm_angle0(const cd_cam *cam) { return cam->theta0; }

/* p_max = sqrt(N' E* / (pi R)), N' the force a unit of width, 1/R = 1/rho_cam
 * + 1/r_roller, E* = E / (2 (1 - nu^2)) for two bodies of one material. */
double cd_cam_contact_stress(const cd_cam *cam, double phi, double N) {
  const cd_follower *f = &cam->follower;
  if (!(f->width > 0.0) || f->kind == CD_FOLLOWER_KNIFE) return NAN;
  if (f->kind == CD_FOLLOWER_OSCILLATING && !(f->radius > 0.0)) return NAN;
  double rho = cd_cam_curvature_radius(cam, phi);
  double inv = (isfinite(rho) ? 1.0 / rho : 0.0) + (f->kind == CD_FOLLOWER_FLAT ? 0.0 : 1.0 / f->radius);
  if (!(inv > 0.0)) return NAN;
  double Es = f->youngs / (2.0 * (1.0 - f->poisson * f->poisson));
  double load = N > 0.0 ? N : 0.0;
  return sqrt(load / f->width * Es * inv / CD_PI);
}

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

/* The check's quantities, each minimised: pressure angle (its magnitude), lift,
 * the flat face's contact offset y' both ways, the convex surface radius
 * outside undercut, the concave radius's magnitude. HUGE_VAL where a quantity
 * does not apply, so a minimum never strays into the wrong kind of stretch. */
enum { Q_PRESSURE, Q_LIFT, Q_FACE_LOW, Q_FACE_HIGH, Q_CONVEX, Q_CONCAVE, NQ };

static double quantity(const gpoint *g, int q) {
  switch (q) {
    case Q_PRESSURE: return -fabs(g->pa);
    case Q_LIFT: return -g->y[0];
    case Q_FACE_LOW: return g->y[1];
    case Q_FACE_HIGH: return -g->y[1];
    case Q_CONVEX: return g->cls == CLS_CONVEX ? g->rs : HUGE_VAL;
    default: return g->cls == CLS_CONCAVE ? -g->rs : HUGE_VAL;   /* Q_CONCAVE */
  }
}

/* One formula's quantity (or, with q < 0, an edge function) as GSL wants it. */
enum { EDGE_CONCAVE = -1, EDGE_UNDERCUT = -2 };
typedef struct probe { const cd_cam *cam; int seg, q; } probe;

static double probe_fn(double phi, void *ctx) {
  const probe *p = ctx;
  gpoint g;
  geometry(p->cam, p->seg, phi, &g);
  if (p->q == EDGE_CONCAVE) return g.kappa;                      /* concave where < 0 */
  if (p->q == EDGE_UNDERCUT)                                     /* undercut where > 0 */
    return p->cam->follower.kind == CD_FOLLOWER_FLAT ? -g.rs : g.kappa * p->cam->follower.radius - 1.0;
  return quantity(&g, p->q);
}

/* A sample worth polishing: the angle, its neighbours within the piece, and
 * whether it is the piece's first (-1) or last (+1) point. */
typedef struct cand { int seg, end; double xl, x, xr, v; } cand;
#define NCAND 4

/* Keeps the NCAND smallest candidates, first come first kept among equals. */
static void offer(cand *list, int *n, cand c) {
  if (!(c.v < HUGE_VAL)) return;
  if (*n < NCAND) { list[(*n)++] = c; return; }
  int worst = 0;
  for (int i = 1; i < NCAND; i++) if (list[i].v > list[worst].v) worst = i;
  if (c.v < list[worst].v) list[worst] = c;
}

/* Brent from a bracket a < m < b; a sample that ties with a neighbour (the
 * minimum halfway between them) first moves to the midpoint, since GSL needs
 * f(m) below both ends. */
static double refine(probe *p, double a, double m, double b, double *val) {
  double fm = probe_fn(m, p), fa = probe_fn(a, p), fb = probe_fn(b, p);
  if (!(fm < fb)) {
    double x = 0.5 * (m + b), fx = probe_fn(x, p);
    if (fx < fm && fx < fb) { a = m; m = x; }
  } else if (!(fm < fa)) {
    double x = 0.5 * (a + m), fx = probe_fn(x, p);
    if (fx < fm && fx < fa) { b = m; m = x; }
  }
  return cd_refine_min(probe_fn, p, a, m, b, val);
}

/* The true minimum near a candidate: Brent between its neighbours; at a
 * piece's end, the end's one-sided value unless a point inside the first
 * sample interval is smaller. */
static double polish(const cd_cam *cam, int q, const cand *c, double *val) {
  probe p = {cam, c->seg, q};
  if (c->end == 0) return refine(&p, c->xl, c->x, c->xr, val);
  double lo = c->end < 0 ? c->x : c->xl, hi = c->end < 0 ? c->xr : c->x;
  double best = c->v, bx = c->x;
  int kb = -1;
  for (int k = 1; k < 8; k++) {
    double x = lo + (hi - lo) * k / 8.0, v = probe_fn(x, &p);
    if (v < best) { best = v; bx = x; kb = k; }
  }
  *val = best;
  if (kb < 0) return bx;
  return refine(&p, lo + (hi - lo) * (kb - 1) / 8.0, bx, lo + (hi - lo) * (kb + 1) / 8.0, val);
}

/* The best of a quantity's candidates after polishing each. */
static int best_of(const cd_cam *cam, int q, const cand *list, int n, double *val, double *at) {
  int found = 0;
  for (int i = 0; i < n; i++) {
    double v, x = polish(cam, q, &list[i], &v);
    if (!found || v < *val) { *val = v; *at = x; found = 1; }
  }
  return found;
}

/* A span being walked: its class, start, and (concave) smallest sample. */
typedef struct walk {
  const cd_cam *cam;
  cd_cam_report *rep;
  int cls;                /* class at the current point */
  double from;            /* where the current non-convex stretch began */
  cand cmin;              /* its smallest concave radius so far */
  int have_cmin;
} walk;

static void close_span(walk *w, double to) {
  if (w->cls == CLS_CONVEX) return;
  cd_cam_report *r = w->rep;
  cd_span s = {w->from, to, HUGE_VAL, 0.0};
  if (w->cls == CLS_CONCAVE && w->have_cmin) s.min_radius_at = polish(w->cam, Q_CONCAVE, &w->cmin, &s.min_radius);
  if (w->cls == CLS_CONCAVE) {
    if (s.min_radius < r->min_concave_radius) {
      r->min_concave_radius = s.min_radius;
      r->min_concave_radius_at = cd_wrap_angle(s.min_radius_at);
    }
    if (r->nconcave < CD_MAX_SPANS) r->concave_span[r->nconcave] = s;
    r->nconcave++;
  } else {
    if (r->nundercut < CD_MAX_SPANS) r->undercut_span[r->nundercut] = s;
    r->nundercut++;
  }
}

static void enter(walk *w, int cls, double at) {
  if (cls == w->cls) return;
  close_span(w, at);
  w->cls = cls;
  w->from = at;
  w->have_cmin = 0;
}

/* Edge function q's root between two samples; a bracket the samples classed
 * wrongly by a rounding error holds none, and the change is then placed at
 * the sample that showed it. */
static double edge_at(const cd_cam *cam, int seg, int q, double xa, double xb) {
  probe p = {cam, seg, q};
  double x = xb;
  cd_find_root(probe_fn, &p, xa, xb, &x);
  return x;
}

/* Where the class changes between two samples of one piece: the roots of the
 * edge functions (two when a sample step jumps from concave to undercut). */
static void transition(walk *w, int seg, double xa, int ca, double xb, int cb) {
  if (ca < cb) {          /* curvature grows: concave -> convex -> undercut */
    if (ca == CLS_CONCAVE) { xa = edge_at(w->cam, seg, EDGE_CONCAVE, xa, xb); enter(w, CLS_CONVEX, xa); }
    if (cb == CLS_UNDERCUT) enter(w, CLS_UNDERCUT, edge_at(w->cam, seg, EDGE_UNDERCUT, xa, xb));
  } else {
    if (ca == CLS_UNDERCUT) { xa = edge_at(w->cam, seg, EDGE_UNDERCUT, xa, xb); enter(w, CLS_CONVEX, xa); }
    if (cb == CLS_CONCAVE) enter(w, CLS_CONCAVE, edge_at(w->cam, seg, EDGE_CONCAVE, xa, xb));
  }
}

/* A stretch still open at 2 pi, when another began where the revolution
 * began, is one stretch across phi = 0: the last, from its start to the
 * first's end + 2 pi. */
static void merge_wrap(cd_span *s, int *count) {
  int n = *count;
  if (n < 2 || n > CD_MAX_SPANS || s[0].from != 0.0 || s[n - 1].to != CD_TWO_PI) return;
  cd_span m = s[n - 1];
  m.to = s[0].to + CD_TWO_PI;
  if (s[0].min_radius < m.min_radius) { m.min_radius = s[0].min_radius; m.min_radius_at = s[0].min_radius_at; }
  for (int i = 1; i < n - 1; i++) s[i - 1] = s[i];
  s[n - 2] = m;
  *count = n - 1;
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

/* The pieces on which one formula holds: a program's segments, else the whole
 * revolution. Each is sampled in proportion to its length. */
static int pieces_of(const cd_cam *cam, int i, double *a, double *b) {
  if (cam->kind != CD_CAM_SEGMENTS) { *a = 0.0; *b = CD_TWO_PI; return -1; }
  *a = cam->seg[i].start;
  *b = i == cam->nseg - 1 ? CD_TWO_PI : cam->seg[i + 1].start;
  return i;
}

void cd_cam_check(const cd_cam *cam, int n, cd_cam_report *rep) {
  if (n < 360) n = 360;
  memset(rep, 0, sizeof *rep);
  rep->min_curvature_radius = HUGE_VAL;
  rep->min_concave_radius = HUGE_VAL;
  cand list[NQ][NCAND];
  int nlist[NQ] = {0};
  walk w = {cam, rep, CLS_CONVEX, 0.0, {0}, 0};
  int npiece = cam->kind == CD_CAM_SEGMENTS ? cam->nseg : 1;
  for (int pi = 0; pi < npiece; pi++) {
    double a, b;
    int seg = pieces_of(cam, pi, &a, &b);
    int m = (int)ceil(n * (b - a) / CD_TWO_PI);
    if (m < 16) m = 16;
    gpoint win[3];   /* samples j - 1, j, j + 1 */
    double xw[3];
    xw[1] = a;
    geometry(cam, seg, a, &win[1]);
    if (pi == 0) w.cls = win[1].cls;   /* w.from = 0 */
    else enter(&w, win[1].cls, a);   /* a class that jumps at a boundary changes right there */
    for (int j = 0; j <= m; j++) {
      if (j < m) {
        xw[2] = j + 1 == m ? b : a + (b - a) * (j + 1) / m;
        geometry(cam, seg, xw[2], &win[2]);
      }
      const gpoint *g = &win[1];
      for (int q = 0; q < NQ; q++) {
        double v = quantity(g, q);
        int left_ok = j == 0 || v < quantity(&win[0], q);
        int right_ok = j == m || v <= quantity(&win[2], q);
        if (left_ok && right_ok) {
          cand c = {seg, j == 0 ? -1 : (j == m ? 1 : 0), j > 0 ? xw[0] : a, xw[1], j < m ? xw[2] : b, v};
          offer(list[q], &nlist[q], c);
        }
      }
      if (g->cls == CLS_CONCAVE && w.cls == CLS_CONCAVE && (!w.have_cmin || -g->rs < w.cmin.v)) {
        cand c = {seg, j == 0 ? -1 : (j == m ? 1 : 0), j > 0 ? xw[0] : a, xw[1], j < m ? xw[2] : b, -g->rs};
        w.cmin = c;
        w.have_cmin = 1;
      }
      if (j < m) {
        if (win[2].cls != g->cls) transition(&w, seg, xw[1], g->cls, xw[2], win[2].cls);
        win[0] = win[1]; xw[0] = xw[1];
        win[1] = win[2]; xw[1] = xw[2];
      }
    }
  }
  close_span(&w, CD_TWO_PI);
  merge_wrap(rep->undercut_span, &rep->nundercut);
  merge_wrap(rep->concave_span, &rep->nconcave);
  rep->concave = rep->nconcave > 0;
  rep->undercut = rep->nundercut > 0;
  if (rep->undercut) {
    rep->undercut_from = rep->undercut_span[0].from;
    rep->undercut_to = rep->undercut_span[0].to;
  }
  double v, at;
  if (best_of(cam, Q_PRESSURE, list[Q_PRESSURE], nlist[Q_PRESSURE], &v, &at)) {
    rep->max_pressure_angle = -v;
    rep->max_pressure_angle_at = cd_wrap_angle(at);
  }
  if (best_of(cam, Q_LIFT, list[Q_LIFT], nlist[Q_LIFT], &v, &at)) {
    rep->max_lift = -v;
    rep->max_lift_at = cd_wrap_angle(at);
  }
  if (best_of(cam, Q_FACE_LOW, list[Q_FACE_LOW], nlist[Q_FACE_LOW], &v, &at)) rep->face_min = v;
  if (best_of(cam, Q_FACE_HIGH, list[Q_FACE_HIGH], nlist[Q_FACE_HIGH], &v, &at)) rep->face_max = -v;
  rep->face_width = rep->face_max - rep->face_min;
  if (best_of(cam, Q_CONVEX, list[Q_CONVEX], nlist[Q_CONVEX], &v, &at) && v < HUGE_VAL) {
    rep->min_curvature_radius = v;
    rep->min_curvature_radius_at = cd_wrap_angle(at);
  }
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
