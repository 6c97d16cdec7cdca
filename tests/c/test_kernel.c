/*
 * test_kernel.c — the kernel's unit tests against independent truth: closed
 * forms, textbook peak factors, hand-computed values, conservation laws.
 * Usage: test_kernel [name-filter]   (runs the tests whose name contains it)
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cd_cam.h"
#include "cd_engine.h"
#include "cd_law.h"
#include "cd_rigid.h"
#include "cd_util.h"
#include "check.h"

int check_failures = 0;
const char *check_current = "";

#define PI CD_PI
#define MM 1e-3

/* ------------------------------------------------------------ laws */

static void law_closed_form(const char *name, void (*ref)(double, double *)) {
  cd_law law;
  cd_error err;
  CHECK(cd_law_named(&law, name, &err) == CD_OK);
  for (int i = 0; i <= 200; i++) {
    double u = i / 200.0, s[4], r[4];
    cd_law_eval(&law, u, s);
    ref(u, r);
    for (int k = 0; k < 4; k++) CHECK_NEAR(s[k], r[k], 1e-10 * fmax(1.0, fabs(r[k])));
  }
}

static void ref_harmonic(double u, double *r) {
  r[0] = 0.5 * (1 - cos(PI * u)); r[1] = 0.5 * PI * sin(PI * u);
  r[2] = 0.5 * PI * PI * cos(PI * u); r[3] = -0.5 * PI * PI * PI * sin(PI * u);
}
static void ref_cycloidal(double u, double *r) {
  r[0] = u - sin(2 * PI * u) / (2 * PI); r[1] = 1 - cos(2 * PI * u);
  r[2] = 2 * PI * sin(2 * PI * u); r[3] = 4 * PI * PI * cos(2 * PI * u);
}
static void ref_poly345(double u, double *r) {
  r[0] = 10 * pow(u, 3) - 15 * pow(u, 4) + 6 * pow(u, 5);
  r[1] = 30 * u * u - 60 * pow(u, 3) + 30 * pow(u, 4);
  r[2] = 60 * u - 180 * u * u + 120 * pow(u, 3);
  r[3] = 60 - 360 * u + 360 * u * u;
}
static void ref_poly4567(double u, double *r) {
  r[0] = 35 * pow(u, 4) - 84 * pow(u, 5) + 70 * pow(u, 6) - 20 * pow(u, 7);
  r[1] = 140 * pow(u, 3) - 420 * pow(u, 4) + 420 * pow(u, 5) - 140 * pow(u, 6);
  r[2] = 420 * u * u - 1680 * pow(u, 3) + 2100 * pow(u, 4) - 840 * pow(u, 5);
  r[3] = 840 * u - 5040 * u * u + 8400 * pow(u, 3) - 4200 * pow(u, 4);
}

/* The 4-5-6-7-8-9 polynomial (s', s'', s''', s'''' zero at both ends):
 * s = 126 u^5 - 420 u^6 + 540 u^7 - 315 u^8 + 70 u^9, s' = 630 u^4 (1 - u)^4. */
static void ref_poly456789(double u, double *r) {
  r[0] = 126 * pow(u, 5) - 420 * pow(u, 6) + 540 * pow(u, 7) - 315 * pow(u, 8) + 70 * pow(u, 9);
  r[1] = 630 * pow(u, 4) * pow(1 - u, 4);
  r[2] = 2520 * pow(u, 3) * pow(1 - u, 3) * (1 - 2 * u);
  r[3] = 2520 * u * u * (1 - u) * (1 - u) * (3 * (1 - 2 * u) * (1 - 2 * u) - 2 * u * (1 - u));
}

static void laws_match_closed_forms(void) {
  law_closed_form("harmonic", ref_harmonic);
  law_closed_form("cycloidal", ref_cycloidal);
  law_closed_form("poly345", ref_poly345);
  law_closed_form("poly4567", ref_poly4567);
  law_closed_form("poly456789", ref_poly456789);
}

/* The degree-9 law's coefficients are the closed form's, its fourth
 * derivative sum a_j j!/(j-4)! u^(j-4) vanishes at both ends (poly4567's is
 * 840 and -840 there), and its peaks are the closed form's: with t = u - 1/2,
 * s' = 630 (1/4 - t^2)^4 peaks at t = 0 (630/256); s'' = -5040 t (1/4 - t^2)^3
 * at t^2 = 1/28; s''' = -5040 (1/4 - t^2)^2 (1/4 - 7 t^2) at t = 0 (5040/64,
 * against 5040/98 at t^2 = 3/28). */
static void poly456789_has_closed_form_coefficients_and_peaks(void) {
  check_current = "poly456789";
  cd_law law;
  CHECK(cd_law_named(&law, "poly456789", NULL) == CD_OK);
  const double want[10] = {0, 0, 0, 0, 0, 126, -420, 540, -315, 70};
  CHECK(law.ncoef == 10);
  for (int k = 0; k < 10; k++) CHECK_NEAR(law.coef[k], want[k], 1e-9);
  const cd_law *laws[2] = {&law, NULL};
  cd_law l4567;
  CHECK(cd_law_named(&l4567, "poly4567", NULL) == CD_OK);
  laws[1] = &l4567;
  for (int n = 0; n < 2; n++) {
    double q0 = 24 * laws[n]->coef[4], q1 = 0;
    for (int j = 4; j < laws[n]->ncoef; j++) q1 += laws[n]->coef[j] * j * (j - 1) * (j - 2) * (j - 3);
    CHECK_NEAR(q0, n == 0 ? 0 : 840, 1e-9);
    CHECK_NEAR(q1, n == 0 ? 0 : -840, 1e-8);
  }
  double cv, ca, cj, t = 1 / sqrt(28.0);
  cd_law_peaks(&law, &cv, &ca, &cj);
  CHECK_NEAR(cv, 630.0 / 256.0, 1e-9);
  CHECK_NEAR(ca, 5040 * t * pow(0.25 - t * t, 3), 1e-6);
  CHECK_NEAR(cj, 5040.0 / 64.0, 1e-9);
  CHECK(cd_law_named(&law, "poly45678", NULL) == CD_EINVAL);
}

/* Norton, Design of Machinery, table of cam-law peak factors. */
static void laws_have_textbook_peak_factors(void) {
  struct { const char *name; double cv, ca, cj; } t[] = {
    {"harmonic", 1.5708, 4.9348, 15.5031}, {"cycloidal", 2.0000, 6.2832, 39.4784},
    {"modtrap", 2.0000, 4.8881, 61.4227}, {"modsine", 1.7596, 5.5280, 69.4685},
    {"poly345", 1.8750, 5.7735, 60.0000}, {"poly4567", 2.1875, 7.5132, 52.5000},
  };
  for (size_t i = 0; i < sizeof t / sizeof t[0]; i++) {
    cd_law law;
    double cv, ca, cj;
    CHECK(cd_law_named(&law, t[i].name, NULL) == CD_OK);
    cd_law_peaks(&law, &cv, &ca, &cj);
    check_current = t[i].name;
    CHECK_NEAR(cv, t[i].cv, 6e-4);
    CHECK_NEAR(ca, t[i].ca, 6e-4);
    CHECK_NEAR(cj, t[i].cj, 3e-3 * t[i].cj);
  }
}

/* The piecewise laws: s(0) = 0, s(1) = 1, s' = 0 at both ends, and s, s', s''
 * continuous across their internal breakpoints. */
static void piecewise_laws_are_smooth_and_normalized(void) {
  const char *names[] = {"modtrap", "modsine"};
  for (int n = 0; n < 2; n++) {
    cd_law law;
    cd_law_named(&law, names[n], NULL);
    double s[4], a[4], b[4];
    cd_law_eval(&law, 0, s);
    CHECK_NEAR(s[0], 0, 1e-14); CHECK_NEAR(s[1], 0, 1e-12); CHECK_NEAR(s[2], 0, 1e-12);
    cd_law_eval(&law, 1, s);
    CHECK_NEAR(s[0], 1, 1e-12); CHECK_NEAR(s[1], 0, 1e-12); CHECK_NEAR(s[2], 0, 1e-10);
    for (int i = 0; i < law.npiece - 1; i++) {
      double u = law.piece[i].u1;
      cd_law_eval(&law, u - 1e-9, a);
      cd_law_eval(&law, u + 1e-9, b);
      for (int k = 0; k < 3; k++) CHECK_NEAR(a[k], b[k], 1e-6);
    }
    /* s' is the integral of s'' (trapezoid check), s the integral of s' */
    double v = 0, p = 0, prev[4];
    cd_law_eval(&law, 0, prev);
    for (int i = 1; i <= 20000; i++) {
      double u = i / 20000.0;
      cd_law_eval(&law, u, s);
      v += 0.5 * (s[2] + prev[2]) / 20000.0;
      p += 0.5 * (s[1] + prev[1]) / 20000.0;
      memcpy(prev, s, sizeof s);
    }
    CHECK_NEAR(v, 0.0, 1e-6);
    CHECK_NEAR(p, 1.0, 1e-6);
  }
}

/* Norton's polynomial design with s, v, a at both ends is the 3-4-5 law. */
static void poly_from_boundary_conditions_is_345(void) {
  cd_law law;
  double a0[] = {0, 0, 0}, a1[] = {1, 0, 0}, s[4], r[4];
  CHECK(cd_law_poly(&law, a0, 3, a1, 3, NULL) == CD_OK);
  CHECK(law.ncoef == 6);
  for (int i = 0; i <= 50; i++) {
    cd_law_eval(&law, i / 50.0, s);
    ref_poly345(i / 50.0, r);
    for (int k = 0; k < 4; k++) CHECK_NEAR(s[k], r[k], 1e-9);
  }
  /* a conditions set with a nonzero end velocity: s'(1) = 0.5 */
  double b0[] = {0, 0}, b1[] = {1, 0.5};
  CHECK(cd_law_poly(&law, b0, 2, b1, 2, NULL) == CD_OK);
  cd_law_eval(&law, 1.0, s);
  CHECK_NEAR(s[0], 1.0, 1e-12);
  CHECK_NEAR(s[1], 0.5, 1e-12);
  cd_error err;
  double bad0[] = {0.1};
  CHECK(cd_law_poly(&law, bad0, 1, a1, 3, &err) == CD_EINVAL);
  CHECK(cd_law_named(&law, "sinusoid", &err) == CD_EINVAL && strstr(err.msg, "cycloidal"));
  CHECK(strstr(err.msg, "poly456789") != NULL);
  /* five conditions at an end: {0, 0, 0, 0, 0} and {1, 0, 0} is the degree-7
     polynomial s = u^5 (21 - 35 u + 15 u^2) (Norton's with a fourth derivative
     at u = 0), its conditions met at both ends */
  double q0[] = {0, 0, 0, 0, 0}, q1[] = {1, 0, 0};
  CHECK(cd_law_poly(&law, q0, 5, q1, 3, NULL) == CD_OK);
  CHECK(law.ncoef == 8);
  for (int i = 0; i <= 20; i++) {
    double u = i / 20.0;
    cd_law_eval(&law, u, s);
    CHECK_NEAR(s[0], pow(u, 5) * (21 - 35 * u + 15 * u * u), 1e-12);
    CHECK_NEAR(s[1], 105 * pow(u, 4) * (1 - u) * (1 - u), 1e-10);
  }
  CHECK_NEAR(law.coef[4], 0, 1e-12);
  double six[] = {0, 0, 0, 0, 0, 0};
  CHECK(cd_law_poly(&law, six, 6, q1, 3, &err) == CD_EINVAL && strstr(err.msg, "1 to 5 conditions"));
}

/* ------------------------------------------------------------ cams */

static void eccentric_flat_follower_is_simple_harmonic(void) {
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  double R = 20 * MM, e = 5 * MM;
  cd_cam *cam = cd_cam_eccentric_create(R, e, &f, NULL);
  CHECK(cam != NULL);
  for (int i = 0; i < 72; i++) {
    double phi = 2 * PI * i / 72 + 0.01, y[4];
    cd_cam_eval(cam, phi, y);
    CHECK_NEAR(y[0], e * (1 - cos(phi)), 1e-15);
    CHECK_NEAR(y[1], e * sin(phi), 1e-15);
    CHECK_NEAR(y[2], e * cos(phi), 1e-15);
    CHECK_NEAR(y[3], -e * sin(phi), 1e-15);
    CHECK_NEAR(cd_cam_curvature_radius(cam, phi), R, 1e-15);
    CHECK_NEAR(cd_cam_pressure_angle(cam, phi), 0.0, 0);
    /* the contact point lies on the disc, whose centre is at (0, -e) in the cam frame */
    double xy[2];
    cd_cam_surface_point(cam, phi, xy);
    CHECK_NEAR(hypot(xy[0], xy[1] + e), R, 1e-12);
  }
  cd_cam_report r;
  cd_cam_check(cam, 3600, &r);
  CHECK_NEAR(r.face_width, 2 * e, 1e-9);
  CHECK(!r.undercut && r.njump == 0);
  CHECK_NEAR(r.max_lift, 2 * e, 1e-12);
  CHECK_NEAR(r.max_lift_at, PI, 1e-6);
  cd_cam_destroy(cam);
}

/* Knife and roller on a disc: the pitch point runs on a circle of R + r
 * about the disc centre; pressure angle from the line of centres. */
static void eccentric_knife_and_roller_match_circle_geometry(void) {
  double R = 20 * MM, e = 5 * MM;
  for (int kind = 0; kind < 2; kind++) {
    double r = kind ? 8 * MM : 0, eps = 3 * MM;
    cd_follower f = {.kind = kind ? CD_FOLLOWER_ROLLER : CD_FOLLOWER_KNIFE, .radius = r, .offset = eps};
    cd_cam *cam = cd_cam_eccentric_create(R, e, &f, NULL);
    CHECK(cam != NULL);
    double rb = R - e, rp = rb + r, d = sqrt(rp * rp - eps * eps);
    double c0x = -e * eps / rp, c0y = -e * d / rp;
    for (int i = 0; i < 90; i++) {
      double phi = 2 * PI * i / 90 + 0.003, y[4];
      double cx = c0x * cos(phi) - c0y * sin(phi), cy = c0x * sin(phi) + c0y * cos(phi);
      double Y = cy + sqrt((R + r) * (R + r) - (eps - cx) * (eps - cx));
      cd_cam_eval(cam, phi, y);
      CHECK_NEAR(y[0], Y - d, 1e-14);
      CHECK(y[0] >= -1e-15);
      /* y' by a central difference of the closed form */
      double h = 1e-5, yp, ym;
      {
        double p = phi + h, cxp = c0x * cos(p) - c0y * sin(p), cyp = c0x * sin(p) + c0y * cos(p);
        yp = cyp + sqrt((R + r) * (R + r) - (eps - cxp) * (eps - cxp));
        p = phi - h;
        double cxm = c0x * cos(p) - c0y * sin(p), cym = c0x * sin(p) + c0y * cos(p);
        ym = cym + sqrt((R + r) * (R + r) - (eps - cxm) * (eps - cxm));
      }
      CHECK_NEAR(y[1], (yp - ym) / (2 * h), 1e-9);
      /* the contact normal passes through the disc centre */
      double alpha = atan2(eps - cx, Y - cy);
      CHECK_NEAR(cd_cam_pressure_angle(cam, phi), -alpha, 1e-10);
      CHECK_NEAR(cd_cam_curvature_radius(cam, phi), R, 1e-9);
      double xy[2];
      cd_cam_surface_point(cam, phi, xy);
      CHECK_NEAR(hypot(xy[0] - c0x, xy[1] - c0y), R, 1e-12);
    }
    cd_cam_destroy(cam);
  }
}

static void eccentric_rejects_bad_geometry(void) {
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  cd_error err;
  CHECK(cd_cam_eccentric_create(20 * MM, 25 * MM, &f, &err) == NULL);
  CHECK(strstr(err.msg, "eccentricity must be smaller than radius") != NULL);
  CHECK(cd_cam_eccentric_create(-1, 1 * MM, &f, &err) == NULL);
  CHECK(cd_cam_eccentric_create(NAN, 1 * MM, &f, &err) == NULL);
  cd_follower k = {.kind = CD_FOLLOWER_KNIFE, .radius = 0, .offset = 30 * MM};
  CHECK(cd_cam_eccentric_create(20 * MM, 5 * MM, &k, &err) == NULL);
  CHECK(strstr(err.msg, "offset") != NULL);
}

static double rise_angle = PI / 2;

static cd_cam *rdrd_cam(const char *rise_law, const char *ret_law, cd_follower f, double rb, double h) {
  cd_segment s[4];
  double b = rise_angle;
  memset(s, 0, sizeof s);
  s[0].kind = CD_SEG_RISE; s[0].beta = b; s[0].lift = h;
  cd_law_named(&s[0].law, rise_law, NULL);
  s[1].kind = CD_SEG_DWELL; s[1].beta = PI / 3;
  s[2].kind = CD_SEG_RETURN; s[2].beta = b; s[2].lift = -1;
  cd_law_named(&s[2].law, ret_law, NULL);
  s[3].kind = CD_SEG_DWELL; s[3].beta = 2 * PI - b - PI / 3 - b;
  return cd_cam_segments_create(rb, &f, s, 4, NULL);
}

/* Rise 10 mm over 90 deg (cycloidal), dwell 60, return over 90, dwell 120. */
static void segment_program_matches_hand_values(void) {
  cd_follower f = {.kind = CD_FOLLOWER_KNIFE, .radius = 0, .offset = 0};
  double h = 10 * MM, b = PI / 2;
  cd_cam *cam = rdrd_cam("cycloidal", "cycloidal", f, 30 * MM, h);
  CHECK(cam != NULL);
  double y[4];
  /* mid-rise: s = 1/2, s' = 2, s'' = 0, s''' = -4 pi^2 */
  cd_cam_eval(cam, PI / 4, y);
  CHECK_NEAR(y[0], h / 2, 1e-15);
  CHECK_NEAR(y[1], 2 * h / b, 1e-14);
  CHECK_NEAR(y[2], 0, 1e-12);
  CHECK_NEAR(y[3], -4 * PI * PI * h / (b * b * b), 1e-10);
  /* a quarter into the rise: s = 1/4 - 1/(2 pi), s'' = 2 pi */
  cd_cam_eval(cam, PI / 8, y);
  CHECK_NEAR(y[0], h * (0.25 - 1 / (2 * PI)), 1e-15);
  CHECK_NEAR(y[2], 2 * PI * h / (b * b), 1e-12);
  /* in the dwell, at full lift; the return's middle is half way down */
  cd_cam_eval(cam, PI / 2 + PI / 6, y);
  CHECK_NEAR(y[0], h, 1e-15);
  CHECK_NEAR(y[1], 0, 0);
  cd_cam_eval(cam, PI / 2 + PI / 3 + PI / 4, y);
  CHECK_NEAR(y[0], h / 2, 1e-15);
  CHECK_NEAR(y[1], -2 * h / b, 1e-14);
  /* periodic: phi and phi + 2 pi agree, the last dwell is at zero */
  double z[4];
  cd_cam_eval(cam, 1.0, y);
  cd_cam_eval(cam, 1.0 + 2 * PI, z);
  CHECK_NEAR(y[0], z[0], 1e-15);
  cd_cam_eval(cam, 2 * PI - 0.1, y);
  CHECK_NEAR(y[0], 0, 1e-15);
  /* a cycloidal program has no jumps at all */
  cd_cam_report r;
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 0);
  cd_cam_destroy(cam);
}

/* Harmonic rise next to dwells: the acceleration jumps (infinite jerk) at
 * all four boundaries, the velocity nowhere. */
static void harmonic_rise_dwell_has_acceleration_jumps(void) {
  cd_follower f = {.kind = CD_FOLLOWER_ROLLER, .radius = 10 * MM, .offset = 0};
  cd_cam *cam = rdrd_cam("harmonic", "harmonic", f, 30 * MM, 10 * MM);
  cd_cam_report r;
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 4);
  for (int i = 0; i < r.njump; i++) CHECK(r.jump[i].order == 2);
  CHECK_NEAR(r.jump[0].angle, 0.0, 1e-12);
  CHECK_NEAR(fabs(r.jump[0].right - r.jump[0].left), 0.5 * PI * PI * 10 * MM / (PI * PI / 4), 1e-12);
  cd_cam_destroy(cam);
}

static void segments_must_add_up_to_a_revolution(void) {
  cd_follower f = {.kind = CD_FOLLOWER_KNIFE, .radius = 0, .offset = 0};
  cd_segment s[2];
  memset(s, 0, sizeof s);
  s[0].kind = CD_SEG_RISE; s[0].beta = PI; s[0].lift = 1 * MM;
  cd_law_named(&s[0].law, "cycloidal", NULL);
  s[1].kind = CD_SEG_RETURN; s[1].beta = PI / 2; s[1].lift = -1;
  cd_law_named(&s[1].law, "cycloidal", NULL);
  cd_error err;
  CHECK(cd_cam_segments_create(20 * MM, &f, s, 2, &err) == NULL);
  CHECK(strstr(err.msg, "270") != NULL);
}

/* The root of rho(u) = Rb + y + y'' of a cycloidal rise of h over beta (a flat
 * follower's radius) between u0 and u1, where it changes sign: bisection. */
static double flat_rho_root(double rb, double h, double beta, double u0, double u1) {
  double f0 = 0;
  for (int i = 0; i < 200; i++) {
    double u = 0.5 * (u0 + u1);
    double f = rb + h * (u - sin(2 * PI * u) / (2 * PI)) + 2 * PI * h / (beta * beta) * sin(2 * PI * u);
    if (i == 0) f0 = rb + h * (u0 - sin(2 * PI * u0) / (2 * PI)) + 2 * PI * h / (beta * beta) * sin(2 * PI * u0);
    if ((f < 0) == (f0 < 0)) u0 = u; else u1 = u;
  }
  return 0.5 * (u0 + u1);
}

/* A small base circle under a big fast rise: the roller's pitch curve bends
 * tighter than the roller, so the cam is undercut; a big base circle is not. */
static void undercut_is_found_on_a_cam_built_to_be_undercut(void) {
  /* 25 mm in 60 degrees on a 5 mm base circle: where the rise decelerates,
     the pitch curve bends tighter than the 25 mm roller (a hand estimate
     (Rp + y)^2 / (Rp + y - y'') gives about 14 mm at 40 degrees) */
  cd_follower f = {.kind = CD_FOLLOWER_ROLLER, .radius = 25 * MM, .offset = 0};
  rise_angle = PI / 3;
  cd_cam *bad = rdrd_cam("cycloidal", "cycloidal", f, 5 * MM, 25 * MM);
  cd_cam *good = rdrd_cam("cycloidal", "cycloidal", f, 80 * MM, 25 * MM);
  rise_angle = PI / 2;
  cd_cam_report r;
  cd_cam_check(bad, 3600, &r);
  CHECK(r.undercut);
  CHECK(r.undercut_from > 30 * PI / 180 && r.undercut_to < PI / 3);   /* inside the rise's deceleration */
  cd_cam_check(good, 3600, &r);
  CHECK(!r.undercut);
  /* a flat follower is undercut where Rb + y + y'' < 0 */
  cd_follower ff = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  cd_cam *flat = rdrd_cam("cycloidal", "cycloidal", ff, 5 * MM, 25 * MM);
  cd_cam_check(flat, 3600, &r);
  CHECK(r.undercut);
  /* the undercut stretches end where rho = Rb + y + y'' of the cycloid is 0,
     y = h (u - sin(2 pi u) / (2 pi)), y'' = 2 pi h / beta^2 sin(2 pi u): its
     roots in the rise's deceleration, by bisection, and their mirror images
     in the return (it starts at 150 deg), the one pair of stretches */
  double lo = flat_rho_root(5 * MM, 25 * MM, PI / 2, 0.5, 0.75), hi = flat_rho_root(5 * MM, 25 * MM, PI / 2, 0.75, 1.0);
  CHECK_NEAR(r.undercut_from, lo * PI / 2, 1e-9);
  CHECK_NEAR(r.undercut_to, hi * PI / 2, 1e-9);
  CHECK(r.nundercut == 2);
  CHECK_NEAR(r.undercut_span[1].from, 5 * PI / 6 + (1 - hi) * PI / 2, 1e-9);
  CHECK_NEAR(r.undercut_span[1].to, 5 * PI / 6 + (1 - lo) * PI / 2, 1e-9);
  /* outside them the radius is convex and goes to 0 at their ends: the
     smallest convex radius is next to one (within about a sample, 2 pi / 3600) */
  CHECK(r.min_curvature_radius >= 0 && r.min_curvature_radius < 0.1 * MM);
  CHECK(fmin(fabs(r.min_curvature_radius_at - r.undercut_from), fabs(r.min_curvature_radius_at - r.undercut_to)) < 2e-3);
  cd_cam_destroy(bad);
  cd_cam_destroy(good);
  cd_cam_destroy(flat);
}

/* The pitch point of an oscillating follower, built here from the arm's
 * angle theta0 + s(phi), in the cam's frame. */
static void osc_pitch_cam_frame(const cd_cam *cam, const cd_follower *f, double phi, double out[2]) {
  double y[4];
  cd_cam_eval(cam, phi, y);
  double th = cd_cam_arm_angle0(cam) + y[0];
  double cx = f->pivot_x + f->arm * cos(th), cy = f->pivot_y + f->arm * sin(th);
  out[0] = cx * cos(phi) + cy * sin(phi);
  out[1] = -cx * sin(phi) + cy * cos(phi);
}

/* An oscillating roller follower: on the base circle the roller sits Rb + r
 * from the shaft; elsewhere curvature and pressure angle agree with finite
 * differences of the pitch curve, and the surface lies one roller radius in. */
static void oscillating_follower_matches_finite_differences(void) {
  cd_follower f = {.kind = CD_FOLLOWER_OSCILLATING, .radius = 8 * MM, .pivot_x = 60 * MM, .pivot_y = 40 * MM,
                   .arm = 50 * MM};
  double rb = 30 * MM;
  cd_cam *cam = rdrd_cam("cycloidal", "poly345", f, rb, 15 * PI / 180);
  CHECK(cam != NULL);
  double p[2], q[2], m[2], y[4];
  osc_pitch_cam_frame(cam, &f, 6.0, p);    /* in the last dwell: on the base circle */
  CHECK_NEAR(hypot(p[0], p[1]), rb + f.radius, 1e-12);
  double sp[2];
  cd_cam_surface_point(cam, 6.0, sp);
  CHECK_NEAR(hypot(sp[0], sp[1]), rb, 1e-12);
  osc_pitch_cam_frame(cam, &f, PI / 2 + 0.5, p);   /* in the top dwell: lifted */
  CHECK(hypot(p[0], p[1]) > rb + f.radius + 1 * MM);
  double phis[] = {0.3, 0.7, 1.2, 2.3, 2.8, 3.4};
  for (int i = 0; i < 6; i++) {
    double phi = phis[i], h = 1e-4;
    osc_pitch_cam_frame(cam, &f, phi, p);
    osc_pitch_cam_frame(cam, &f, phi + h, q);
    osc_pitch_cam_frame(cam, &f, phi - h, m);
    double d1x = (q[0] - m[0]) / (2 * h), d1y = (q[1] - m[1]) / (2 * h);
    double d2x = (q[0] - 2 * p[0] + m[0]) / (h * h), d2y = (q[1] - 2 * p[1] + m[1]) / (h * h);
    double rho = -pow(d1x * d1x + d1y * d1y, 1.5) / (d1x * d2y - d1y * d2x);
    CHECK_NEAR(cd_cam_curvature_radius(cam, phi) + f.radius, rho, 1e-6 * fabs(rho));
    /* the normal in the ground frame against the direction the arm moves the roller */
    double tx = d1x * cos(phi) - d1y * sin(phi), ty = d1x * sin(phi) + d1y * cos(phi);
    double nx = -ty, ny = tx;
    cd_cam_eval(cam, phi, y);
    double th = cd_cam_arm_angle0(cam) + y[0], dx = -sin(th), dy = cos(th);
    CHECK_NEAR(cd_cam_pressure_angle(cam, phi), atan2(dx * ny - dy * nx, dx * nx + dy * ny), 1e-7);
    cd_cam_surface_point(cam, phi, sp);
    CHECK_NEAR(hypot(sp[0] - p[0], sp[1] - p[1]), f.radius, 1e-12);
  }
  cd_cam_report r;
  cd_cam_check(cam, 3600, &r);
  CHECK(!r.undercut);
  CHECK_NEAR(r.max_lift, 15 * PI / 180, 1e-12);
  cd_cam_destroy(cam);
  /* the same swing with a roller bigger than the pitch curve's sharpest bend */
  cd_follower big = f;
  big.radius = 40 * MM;
  big.arm = 70 * MM;
  rise_angle = PI / 4;
  cam = rdrd_cam("cycloidal", "cycloidal", big, 5 * MM, 40 * PI / 180);
  rise_angle = PI / 2;
  CHECK(cam != NULL);
  cd_cam_check(cam, 3600, &r);
  CHECK(r.undercut);
  cd_cam_destroy(cam);
  /* the arm must reach the base circle, and a disc cam is refused */
  cd_error err;
  cd_follower far = f;
  far.pivot_x = 500 * MM;
  CHECK(rdrd_cam("cycloidal", "cycloidal", far, rb, 0.1) == NULL);
  CHECK(cd_cam_eccentric_create(20 * MM, 5 * MM, &f, &err) == NULL && strstr(err.msg, "oscillating"));
}

/* A spline through samples of e (1 - cos phi) converges to it at the
 * cubic spline's fourth order as the sampling is refined. */
static void spline_cam_converges_to_the_sampled_function(void) {
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  double e = 5 * MM, errs[3];
  int ns[3] = {24, 48, 96};
  for (int k = 0; k < 3; k++) {
    int n = ns[k];
    double *a = malloc(sizeof(double) * n), *y = malloc(sizeof(double) * n);
    for (int i = 0; i < n; i++) { a[i] = 2 * PI * i / n; y[i] = e * (1 - cos(a[i])); }
    cd_cam *cam = cd_cam_spline_create(15 * MM, &f, a, y, n, NULL);
    CHECK(cam != NULL);
    double worst = 0, v[4];
    for (int i = 0; i < n; i++) {   /* exact at the knots */
      cd_cam_eval(cam, a[i], v);
      CHECK_NEAR(v[0], y[i], 1e-15);
    }
    for (int i = 0; i < 1000; i++) {
      double phi = 2 * PI * (i + 0.37) / 1000;
      cd_cam_eval(cam, phi, v);
      worst = fmax(worst, fabs(v[0] - e * (1 - cos(phi))));
    }
    errs[k] = worst;
    cd_cam_destroy(cam);
    free(a);
    free(y);
  }
  CHECK(errs[0] / errs[1] > 12 && errs[1] / errs[2] > 12);   /* ~16 for O(h^4) */
  CHECK(errs[2] < 1e-8);
}

/* ------------------------------------------------------------ train */

static cd_cam *paper_cam(void) {
  cd_follower f = {.kind = CD_FOLLOWER_FLAT, .radius = 0, .offset = 0};
  return cd_cam_eccentric_create(20 * MM, 5 * MM, &f, NULL);
}

static cd_train_def paper_def(const cd_cam *cam) {
  cd_train_def d = cd_train_def_default();
  d.cam = cam;
  d.cam_inertia = 1e-3;
  d.tappet_mass = 0.08;
  d.rocker_inertia = 4e-5;
  d.l1 = 30 * MM;
  d.l2 = 45 * MM;
  d.valve_mass = 0.1;
  d.stiffness = 30e3;
  d.preload = 8 * MM;
  d.gas_force = 50;
  return d;
}

/* Every channel under constant speed against the formulas of DESIGN.md,
 * written out here independently. */
static void kinematic_channels_match_closed_forms(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  CHECK(tr != NULL);
  cd_run_def r = cd_run_def_default();
  r.speed = 300.0;
  r.t_end = 2 * 2 * PI / r.speed;
  r.step = 1e-5;
  cd_history *h = cd_train_run(tr, &r, NULL);
  CHECK(h != NULL);
  double e = 5 * MM, k = 1.5, g = 9.81, c = 30e3, b = 8 * MM, F = 50, w = 300;
  double B = 0.08 + 4e-5 / (0.03 * 0.03) + 0.1 * k * k;
  double out[CD_NCHANNEL];
  for (size_t i = 0; i < cd_history_size(h); i += 37) {
    cd_history_sample(h, i, out);
    double t = out[CD_CH_T], phi = w * t;
    double y = e * (1 - cos(phi)), y1 = e * sin(phi), y2 = e * cos(phi), y3 = -e * sin(phi);
    double z = k * y;
    double N = B * y2 * w * w + 0.08 * g - k * (0.1 * g - c * (z + b) - F);
    CHECK_NEAR(out[CD_CH_PHI], phi, 1e-12);
    CHECK_NEAR(out[CD_CH_TAPPET_Y], y, 1e-15);
    CHECK_NEAR(out[CD_CH_TAPPET_V], y1 * w, 1e-12);
    CHECK_NEAR(out[CD_CH_TAPPET_A], y2 * w * w, 1e-9);
    CHECK_NEAR(out[CD_CH_TAPPET_J], y3 * w * w * w, 1e-6);
    CHECK_NEAR(out[CD_CH_ROCKER_PSI], asin(y / 0.03), 1e-14);
    CHECK_NEAR(out[CD_CH_VALVE_Z], z, 1e-15);
    CHECK_NEAR(out[CD_CH_VALVE_V], k * y1 * w, 1e-12);
    CHECK_NEAR(out[CD_CH_VALVE_A], k * y2 * w * w, 1e-9);
    CHECK_NEAR(out[CD_CH_SPRING_FORCE], c * (z + b), 1e-10);
    CHECK_NEAR(out[CD_CH_SPRING_DEF], z + b, 1e-15);
    CHECK_NEAR(out[CD_CH_SPRING_VEL], k * y1 * w, 1e-12);
    CHECK_NEAR(out[CD_CH_CONTACT], N, 1e-9);
    CHECK_NEAR(out[CD_CH_TORQUE], y1 * N, 1e-10);   /* M2 = A alpha + y' N, alpha = 0 */
  }
  cd_history_destroy(h);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* With no drive torque and constant F the total energy stays constant. */
static void free_run_conserves_energy(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  cd_run_def r = cd_run_def_default();
  r.drive = CD_DRIVE_TORQUE;
  r.torque = 0.0;
  r.omega0 = 300.0;
  r.t_end = 0.1;
  r.step = 1e-4;
  r.rtol = 1e-10;
  r.atol = 1e-10;
  cd_history *h = cd_train_run(tr, &r, NULL);
  CHECK(h != NULL);
  double out[CD_NCHANNEL], e0, lo = HUGE_VAL, hi = -HUGE_VAL;
  cd_history_sample(h, 0, out);
  e0 = out[CD_CH_ETOT];
  for (size_t i = 0; i < cd_history_size(h); i++) {
    cd_history_sample(h, i, out);
    lo = fmin(lo, out[CD_CH_ETOT]);
    hi = fmax(hi, out[CD_CH_ETOT]);
  }
  CHECK((hi - lo) / fabs(e0) < 1e-8);
  /* the speed does vary: energy moves between the cam and the spring */
  double wmin, wmax, t;
  cd_history_extreme(h, CD_CH_OMEGA, -1, &wmin, &t);
  cd_history_extreme(h, CD_CH_OMEGA, +1, &wmax, &t);
  CHECK(wmax - wmin > 10.0);
  cd_history_destroy(h);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* An independent integration of the same equation, written here with GSL's
 * rk8pd driver directly and the closed-form eccentric cam. */
typedef struct { double A, B, k, G3, G5, c, b, F, e, M; } ref_params;
static int ref_rhs(double t, const double y[], double f[], void *p) {
  const ref_params *q = p;
  double phi = y[0], w = y[1];
  double yy = q->e * (1 - cos(phi)), y1 = q->e * sin(phi), y2 = q->e * cos(phi);
  double Q = q->M + y1 * (-q->G3 + q->k * (q->G5 - q->c * (q->k * yy + q->b) - q->F));
  f[0] = w;
  f[1] = (Q - q->B * y1 * y2 * w * w) / (q->A + q->B * y1 * y1);
  (void)t;
  return GSL_SUCCESS;
}

static void dynamic_run_agrees_with_independent_integration(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  cd_run_def r = cd_run_def_default();
  r.drive = CD_DRIVE_TORQUE;
  r.torque = 0.5;
  r.omega0 = 200.0;
  r.t_end = 0.05;
  r.step = 5e-4;
  r.rtol = 1e-11;
  r.atol = 1e-11;
  cd_history *h = cd_train_run(tr, &r, NULL);
  CHECK(h != NULL);
  ref_params q = {1e-3, 0.08 + 4e-5 / 9e-4 + 0.1 * 2.25, 1.5, 0.08 * 9.81, 0.1 * 9.81, 30e3, 8 * MM, 50, 5 * MM, 0.5};
  gsl_odeiv2_system sys = {ref_rhs, NULL, 2, &q};
  gsl_odeiv2_driver *drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-13, 1e-13);
  double y[2] = {0, 200}, t = 0, out[CD_NCHANNEL];
  for (size_t i = 1; i < cd_history_size(h); i++) {
    cd_history_sample(h, i, out);
    gsl_odeiv2_driver_apply(drv, &t, out[CD_CH_T], y);
    CHECK_NEAR(out[CD_CH_PHI], y[0], 1e-8);
    CHECK_NEAR(out[CD_CH_OMEGA], y[1], 1e-6);
  }
  /* interpolation between samples is as good as the integration */
  double tm = 0.0123456;
  gsl_odeiv2_driver_reset(drv);
  t = 0; y[0] = 0; y[1] = 200;
  gsl_odeiv2_driver_apply(drv, &t, tm, y);
  CHECK(cd_history_at(h, tm, out, NULL) == CD_OK);
  CHECK_NEAR(out[CD_CH_PHI], y[0], 1e-8);
  CHECK_NEAR(out[CD_CH_OMEGA], y[1], 1e-4);
  gsl_odeiv2_driver_free(drv);
  cd_history_destroy(h);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* Fixed-step RK4 (h = the output step) takes exactly t_end / h steps and
 * converges at fourth order. */
static void rk4_converges_at_fourth_order(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  double ref_phi = 0, errs[3];
  double steps[3] = {8e-4, 4e-4, 2e-4};
  for (int k = -1; k < 3; k++) {
    cd_run_def r = cd_run_def_default();
    r.drive = CD_DRIVE_TORQUE;
    r.torque = 0.0;
    r.omega0 = 300.0;
    r.t_end = 0.04;
    if (k < 0) { r.step = 1e-3; r.rtol = 1e-14; r.atol = 1e-14; }
    else { r.method = CD_METHOD_RK4; r.step = steps[k]; }
    cd_history *h = cd_train_run(tr, &r, NULL);
    CHECK(h != NULL);
    if (k >= 0) CHECK(cd_history_stats_of(h)->steps == (size_t)lround(0.04 / steps[k]));
    double out[CD_NCHANNEL];
    cd_history_sample(h, cd_history_size(h) - 1, out);
    if (k < 0) ref_phi = out[CD_CH_PHI];
    else errs[k] = fabs(out[CD_CH_PHI] - ref_phi);
    cd_history_destroy(h);
  }
  double o1 = log2(errs[0] / errs[1]), o2 = log2(errs[1] / errs[2]);
  if (getenv("CD_DEBUG")) printf("rk4 errs %g %g %g\n", errs[0], errs[1], errs[2]);
  CHECK(o1 > 3.5 && o1 < 4.6);
  CHECK(o2 > 3.5 && o2 < 4.6);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* Eccentric + flat follower, kinematic: the contact force is least at
 * phi = pi once speed matters, giving w_j^2 = (G3 - k G5 + k c (2 k e + b) + k F) / (B e). */
static void jump_speed_matches_closed_form(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  double k = 1.5, e = 5 * MM, B = 0.08 + 4e-5 / 9e-4 + 0.1 * 2.25;
  double wj = sqrt((0.08 * 9.81 - k * 0.1 * 9.81 + k * 30e3 * (2 * k * e + 8 * MM) + k * 50) / (B * e));
  double at;
  double w = cd_train_jump_speed(tr, &at);
  CHECK_NEAR(w, wj, 1e-9 * wj);
  CHECK_NEAR(at, PI, 1e-5);
  /* just above: contact is lost near phi = pi; just below: held */
  for (int s = 0; s < 2; s++) {
    cd_run_def r = cd_run_def_default();
    r.speed = s ? wj * 1.001 : wj * 0.999;
    r.t_end = 2 * PI / r.speed;
    r.step = 0.5 * PI / 180 / r.speed;
    cd_history *h = cd_train_run(tr, &r, NULL);
    double lt, lp;
    int lost = cd_history_contact_lost(h, &lt, &lp);
    CHECK(lost == s);
    if (lost) {
      CHECK(fabs(lp - PI) < 0.1);
      /* the reported instant is a root of N (not the nearest sample) */
      double N = cd_train_contact_force(tr, lp, r.speed, 0);
      CHECK_NEAR(N, 0.0, 1e-6);
    }
    cd_history_destroy(h);
  }
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

static double cubic_minus_2(double x, void *ctx) { (void)ctx; return x * x * x - 2.0; }
static double always_positive(double x, void *ctx) { (void)ctx; return 1.0 + x * x; }
static double nan_inside(double x, void *ctx) { (void)ctx; return x < 0.4 ? -1.0 : x > 0.6 ? 1.0 : NAN; }

/* cd_find_root: Brent to the last bits on a bracket, and a bracket that holds
 * no root reported, never answered with a guess (it once returned a secant
 * guess for the Hunt-Crossley root its bracket missed). */
static void root_finder_reports_a_bracket_without_a_root(void) {
  double x = -7.0;
  CHECK(cd_find_root(cubic_minus_2, NULL, 0.0, 2.0, &x) == CD_OK);
  CHECK_REL(x, cbrt(2.0), 1e-14);
  x = -7.0;
  CHECK(cd_find_root(always_positive, NULL, -1.0, 3.0, &x) == CD_EINVAL);
  CHECK(x == -7.0);
  CHECK(cd_find_root(cubic_minus_2, NULL, 2.0, 3.0, &x) == CD_EINVAL);
  CHECK(cd_find_root(nan_inside, NULL, 0.0, 1.0, &x) == CD_EINTEGRATION);
  CHECK(x == -7.0);
}

static void history_extremes_lie_between_samples(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  cd_run_def r = cd_run_def_default();
  r.speed = 300;
  r.t_end = 2 * PI / 300;
  r.step = 1.3e-4;   /* coarse, and not aligned with phi = pi */
  cd_history *h = cd_train_run(tr, &r, NULL);
  double v, t;
  cd_history_extreme(h, CD_CH_VALVE_Z, +1, &v, &t);
  CHECK_NEAR(v, 1.5 * 10 * MM, 1e-12);
  CHECK_NEAR(t, PI / 300, 1e-8);
  double out[CD_NCHANNEL];
  CHECK(cd_history_at_angle(h, PI / 2, out, NULL) == CD_OK);
  CHECK_NEAR(out[CD_CH_T], PI / 2 / 300, 1e-12);
  CHECK(cd_history_at_angle(h, 10.0, out, NULL) == CD_ENOTFOUND);
  cd_history *s = cd_history_slice(h, 0.001, 0.002, NULL);
  CHECK(s != NULL);
  CHECK_NEAR(cd_history_t0(s), 0.001, 0);
  CHECK_NEAR(cd_history_t1(s), 0.002, 0);
  cd_history_destroy(s);
  cd_history_destroy(h);
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

static void runs_refuse_bad_input(void) {
  cd_cam *cam = paper_cam();
  cd_train_def d = paper_def(cam);
  cd_error err;
  d.stiffness = -3;
  CHECK(cd_train_create(&d, &err) == NULL && strstr(err.msg, "spring.stiffness must be > 0 (got -3)"));
  d = paper_def(cam);
  d.l1 = 5 * MM;   /* shorter than the 10 mm lift */
  CHECK(cd_train_create(&d, &err) == NULL && strstr(err.msg, "rocker.l1"));
  d = paper_def(cam);
  cd_train *tr = cd_train_create(&d, NULL);
  cd_run_def r = cd_run_def_default();
  r.speed = 100;
  r.t_end = 10;
  r.step = 1e-7;
  CHECK(cd_train_run(tr, &r, &err) == NULL && err.status == CD_ELIMIT);
  r.step = -1;
  CHECK(cd_train_run(tr, &r, &err) == NULL && err.status == CD_EINVAL);
  /* an interrupt stops a dynamic run cleanly */
  cd_run_def q = cd_run_def_default();
  q.drive = CD_DRIVE_TORQUE;
  q.omega0 = 100;
  q.t_end = 1;
  q.step = 1e-3;
  cd_interrupt_request();
  CHECK(cd_train_run(tr, &q, &err) == NULL && err.status == CD_EINTERRUPTED);
  cd_interrupt_clear();
  cd_train_destroy(tr);
  cd_cam_destroy(cam);
}

/* ------------------------------------------------------------ engine */

/* A mass flying onto a linear contact with a dashpot clamped never to pull:
 * the force jumps from 0 to c v where it closes, and the model restarts the
 * engine at each switch. The restitution of the clamped dashpot is in closed
 * form: it lets go where k d + c d' = 0, e = exp(-z th / q) |cos th - z/q sin th|,
 * q = sqrt(1 - z^2), th = pi - atan(2 z q / (1 - 2 z^2)). */
typedef struct { double m, k, c; int n; double v[4]; int with_f, without_f; } drop_mass;

static double drop_force(const drop_mass *b, double x, double v) {
  if (!(x < 0.0)) return 0.0;
  double F = -b->k * x - b->c * v;
  return F > 0.0 ? F : 0.0;
}
static int drop_rhs(double t, const double *y, double *f, void *p) {
  f[0] = y[1];
  f[1] = drop_force(p, y[0], y[1]) / ((drop_mass *)p)->m;
  return 0;
}
static void drop_events(double t, const double *y, const double *f, double *g, void *p) {
  drop_mass *b = p;
  if (f) b->with_f++;
  else b->without_f++;
  g[0] = y[0] < 0.0 ? -y[0] - b->c / b->k * y[1] : -y[0];   /* > 0 pressing, < 0 apart */
}
static int drop_on_event(int k, int dir, double t, double *y, const double *f, void *p) {
  drop_mass *b = p;
  if (b->n < 4) b->v[b->n] = y[1];
  b->n++;
  return CD_EVENT_RESTART;
}
static int drop_point(double t, const double *y, const double *f, void *p) { return 0; }

static void restarts_at_a_force_jump_and_probes_events_without_rates(void) {
  double z = 0.2;
  drop_mass b = {0.1, 1e8, 2.0 * z * sqrt(1e8 * 0.1), 0, {0}, 0, 0};
  double y0[2] = {1e-3, -0.1};
  cd_ode ode = {.dim = 2, .rhs = drop_rhs, .nevent = 1, .events = drop_events, .on_event = drop_on_event,
                .point = drop_point, .ctx = &b};
  cd_engine_def d = cd_engine_def_default();
  d.rtol = d.atol = 1e-12;   /* the rates' rate across the jump once made this step shrink to nothing */
  d.t_end = 0.03;
  d.dt = 1e-4;
  cd_engine_stats st;
  cd_error err;
  CHECK(cd_engine_run(&ode, &d, y0, &st, &err) == CD_OK);
  CHECK(b.n == 2);
  double q = sqrt(1 - z * z), th = PI - atan(2 * z * q / (1 - 2 * z * z));
  double e = exp(-z * th / q) * fabs(cos(th) - z / q * sin(th));
  CHECK_NEAR(b.v[0], -0.1, 1e-10);   /* no force in flight */
  CHECK_NEAR(-b.v[1] / b.v[0], e, 1e-9);
  CHECK(b.without_f == 0);

  /* events that read no rates: probed on the interpolant without a
     right-hand side, found at the same instants */
  drop_mass b2 = {b.m, b.k, b.c, 0, {0}, 0, 0};
  ode.ctx = &b2;
  ode.events_without_rates = 1;
  cd_engine_stats st2;
  CHECK(cd_engine_run(&ode, &d, y0, &st2, &err) == CD_OK);
  CHECK(b2.n == 2 && b2.v[0] == b.v[0] && b2.v[1] == b.v[1]);
  CHECK(st2.steps == st.steps);
  CHECK(b2.without_f > 3 * (int)st.steps);   /* three probes a step, and the root finder's */
  /* events that read rates are probed on the interpolant and its
     derivative too: the model's rates are asked only in the steps where an
     event may change sign (the two impacts': three probes and the root
     finder's), not at three probes in each of the hundred steps */
  CHECK(st.rhs_evals >= st2.rhs_evals && st.rhs_evals - st2.rhs_evals <= 60 * (size_t)b.n);
}

/* ------------------------------------------------------------ runner */

static const test_case tests[] = {
#define T(f) {#f, f}
  T(laws_match_closed_forms),
  T(laws_have_textbook_peak_factors),
  T(piecewise_laws_are_smooth_and_normalized),
  T(poly_from_boundary_conditions_is_345),
  T(poly456789_has_closed_form_coefficients_and_peaks),
  T(eccentric_flat_follower_is_simple_harmonic),
  T(eccentric_knife_and_roller_match_circle_geometry),
  T(eccentric_rejects_bad_geometry),
  T(segment_program_matches_hand_values),
  T(harmonic_rise_dwell_has_acceleration_jumps),
  T(segments_must_add_up_to_a_revolution),
  T(undercut_is_found_on_a_cam_built_to_be_undercut),
  T(spline_cam_converges_to_the_sampled_function),
  T(oscillating_follower_matches_finite_differences),
  T(kinematic_channels_match_closed_forms),
  T(free_run_conserves_energy),
  T(dynamic_run_agrees_with_independent_integration),
  T(rk4_converges_at_fourth_order),
  T(jump_speed_matches_closed_form),
  T(history_extremes_lie_between_samples),
  T(root_finder_reports_a_bracket_without_a_root),
  T(runs_refuse_bad_input),
  T(restarts_at_a_force_jump_and_probes_events_without_rates),
#undef T
};

int main(int argc, char **argv) {
  const char *filter = argc > 1 ? argv[1] : "";
  int ran = 0, failed = 0;
  for (size_t i = 0; i < sizeof tests / sizeof tests[0]; i++) {
    if (!strstr(tests[i].name, filter)) continue;
    int before = check_failures;
    check_current = tests[i].name;
    tests[i].fn();
    ran++;
    int bad = check_failures != before;
    failed += bad;
    printf("%s %s\n", bad ? "FAIL" : "ok  ", tests[i].name);
  }
  printf("%d passed, %d failed\n", ran - failed, failed);
  return failed || ran == 0 ? 1 : 0;
}
