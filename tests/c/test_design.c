/*
 * test_design.c — the design side of the kernel against independent truth:
 * ramps (closed forms, Norton's polynomial with an end velocity, continuity
 * at the flank, the errors), lift crossings and valve timing (an eccentric
 * cam's arccos), measured tables.
 * Usage: test_design [name-filter]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cd_cam.h"
#include "cd_law.h"
#include "cd_optimize.h"
#include "cd_table.h"
#include "cd_timing.h"
#include "check.h"

int check_failures = 0;
const char *check_current = "";

#define PI CD_PI
#define MM 1e-3
#define DEG (PI / 180.0)

/* ------------------------------------------------------------ helpers */

static cd_segment rise(double beta, double lift, const char *law) {
  cd_segment s;
  memset(&s, 0, sizeof s);
  s.kind = CD_SEG_RISE;
  s.beta = beta;
  s.lift = lift;
  cd_law_named(&s.law, law, NULL);
  return s;
}

static cd_segment ret(double beta, const char *law) {
  cd_segment s = rise(beta, -1, law);
  s.kind = CD_SEG_RETURN;
  return s;
}

static cd_segment dwell(double beta) {
  cd_segment s;
  memset(&s, 0, sizeof s);
  s.kind = CD_SEG_DWELL;
  s.beta = beta;
  return s;
}

static cd_segment ramp(double beta, double h, double v, cd_ramp_law law) {
  cd_segment s;
  memset(&s, 0, sizeof s);
  s.kind = CD_SEG_RAMP;
  s.beta = beta;
  s.height = h;
  s.velocity = v;
  s.ramp_law = law;
  return s;
}

static const cd_follower flat = {.kind = CD_FOLLOWER_FLAT};

/* The valve cam of the tests: ramp 30, poly4567 rise 120 (10 mm), return 120,
 * ramp 30, dwell 60; 0.3 mm ramps at 0.012 mm/deg. */
static cd_cam *valve_cam(cd_ramp_law law, double v, cd_error *err) {
  cd_segment s[5] = {ramp(30 * DEG, 0.3 * MM, v, law), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, law), dwell(60 * DEG)};
  return cd_cam_segments_create(15 * MM, &flat, s, 5, err);
}

/* ------------------------------------------------------------ ramps */

/* The constant-velocity ramp in closed form: its velocity builds up along a
 * cycloid over a fraction a = 2 (1 - h / (v beta)) of the ramp, then the lift
 * grows linearly at v and reaches h where the flank begins. */
static void constant_velocity_ramp_matches_closed_form(void) {
  double v = 0.012 * MM / DEG, b = 30 * DEG, h = 0.3 * MM;
  cd_error err;
  cd_cam *cam = valve_cam(CD_RAMP_CONSTANT_VELOCITY, v, &err);
  CHECK(cam != NULL);
  if (!cam) { fprintf(stderr, "  %s\n", err.msg); return; }
  double a = 2 * (1 - h / (v * b)), y[4];
  CHECK_NEAR(a, 2 * (1 - 0.3 / 0.36), 1e-12);
  /* in the constant part: y = v b (a/2 + u - a), y' = v, y'' = 0 */
  double u = 0.8;
  cd_cam_eval(cam, u * b, y);
  CHECK_NEAR(y[0], v * b * (a / 2 + u - a), 1e-15);
  CHECK_NEAR(y[1], v, 1e-15);
  CHECK_NEAR(y[2], 0, 1e-15);
  /* in the build-up, at t = u / a = 1/2: y' = v (1/2 - 0), y'' = v (1 - cos pi) / (a b) = 2 v / (a b) */
  cd_cam_eval(cam, 0.5 * a * b, y);
  CHECK_NEAR(y[1], 0.5 * v, 1e-15);
  CHECK_NEAR(y[2], 2 * v / (a * b), 1e-12);
  CHECK_NEAR(y[0], v * b * a * (0.125 - 2 / (4 * PI * PI)), 1e-15);
  /* at the flank: the ramp's height, on the base circle at its foot */
  cd_cam_eval(cam, b, y);
  CHECK_NEAR(y[0], h, 1e-15);
  cd_cam_eval(cam, 0, y);
  CHECK_NEAR(y[0], 0, 0);
  CHECK_NEAR(y[1], 0, 0);
  CHECK_NEAR(y[2], 0, 0);
  /* the closing ramp is its mirror image: y(300 deg - x) = y(x) */
  for (double x = 0; x <= 30; x += 2.5) {
    double z[4];
    cd_cam_eval(cam, x * DEG, y);
    cd_cam_eval(cam, (300 - x) * DEG, z);
    CHECK_NEAR(z[0], y[0], 1e-15);
    CHECK_NEAR(z[1], -y[1], 1e-15);
    CHECK_NEAR(z[2], y[2], 1e-12);
  }
  /* the whole lobe is symmetric about 150 deg, its peak 10.3 mm */
  cd_cam_eval(cam, 150 * DEG, y);
  CHECK_NEAR(y[0], 10.3 * MM, 1e-15);
  cd_cam_destroy(cam);
}

/* A poly4567 flank starting at the ramp's velocity is Norton's polynomial
 * with conditions {0, w, 0, 0} at u = 0 and {1, 0, 0, 0} at u = 1, w = v beta / h
 * (the blend keeps the degree at 7 and meets all eight). */
static void flank_with_ramp_is_nortons_polynomial(void) {
  double v = 0.012 * MM / DEG, b = 120 * DEG, hf = 10 * MM;
  cd_cam *cam = valve_cam(CD_RAMP_CONSTANT_VELOCITY, v, NULL);
  CHECK(cam != NULL);
  if (!cam) return;
  double w = v * b / hf;
  const double a0[4] = {0, w, 0, 0}, a1[4] = {1, 0, 0, 0};
  cd_law ref;
  CHECK(cd_law_poly(&ref, a0, 4, a1, 4, NULL) == CD_OK);
  for (int k = 0; k <= 20; k++) {
    double u = k / 20.0, y[4], s[4];
    cd_cam_eval(cam, 30 * DEG + u * b, y);
    cd_law_eval(&ref, u, s);
    CHECK_NEAR(y[0], 0.3 * MM + hf * s[0], 1e-15);
    CHECK_NEAR(y[1], hf * s[1] / b, 1e-14);
    CHECK_NEAR(y[2], hf * s[2] / (b * b), 1e-13);
    CHECK_NEAR(y[3], hf * s[3] / (b * b * b), 1e-12);
  }
  cd_cam_destroy(cam);
}

/* A poly456789 flank starting at the ramp's velocity is Norton's polynomial of
 * degree 9 with conditions {0, w, 0, 0, 0} and {1, 0, 0, 0, 0}: its blend (of
 * degree 9) keeps the flank's fourth derivative zero at both ends, so the
 * constant-velocity ramp (y'''' = 0 where it meets the flank) joins it to the
 * fourth derivative. The check finds no jump. */
static void degree_9_flank_with_ramp_is_nortons_polynomial(void) {
  double v = 0.012 * MM / DEG, b = 120 * DEG, hf = 10 * MM;
  cd_segment s[5] = {ramp(30 * DEG, 0.3 * MM, v, CD_RAMP_CONSTANT_VELOCITY), rise(120 * DEG, 10 * MM, "poly456789"),
                     ret(120 * DEG, "poly456789"), ramp(30 * DEG, 0.3 * MM, v, CD_RAMP_CONSTANT_VELOCITY),
                     dwell(60 * DEG)};
  cd_error err;
  cd_cam *cam = cd_cam_segments_create(15 * MM, &flat, s, 5, &err);
  CHECK(cam != NULL);
  if (!cam) { fprintf(stderr, "  %s\n", err.msg); return; }
  double w = v * b / hf;
  const double a0[5] = {0, w, 0, 0, 0}, a1[5] = {1, 0, 0, 0, 0};
  cd_law ref;
  CHECK(cd_law_poly(&ref, a0, 5, a1, 5, NULL) == CD_OK);
  for (int k = 0; k <= 20; k++) {
    double u = k / 20.0, y[4], z[4], sr[4];
    cd_cam_eval(cam, 30 * DEG + u * b, y);
    cd_cam_eval(cam, 270 * DEG - u * b, z);   /* the closing flank, mirrored */
    cd_law_eval(&ref, u, sr);
    /* the reference's own round-off (an LU solve of degree 9): 1e-12 of the lift */
    CHECK_NEAR(y[0], 0.3 * MM + hf * sr[0], 1e-14);
    CHECK_NEAR(y[1], hf * sr[1] / b, 1e-13);
    CHECK_NEAR(y[2], hf * sr[2] / (b * b), 1e-12);
    CHECK_NEAR(y[3], hf * sr[3] / (b * b * b), 1e-11);
    CHECK_NEAR(z[0], y[0], 1e-14);
    CHECK_NEAR(z[1], -y[1], 1e-14);
  }
  cd_cam_report r;
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 0);
  cd_cam_destroy(cam);
}

/* Where ramp meets flank, lift, velocity, acceleration and (for the
 * constant-velocity and poly ramps with poly4567) jerk are continuous: the
 * check finds no jump. A cosine ramp's acceleration starts at once on the
 * base circle: a jump there and nowhere else. */
static void ramps_join_their_flanks_smoothly(void) {
  cd_cam_report r;
  cd_cam *cam = valve_cam(CD_RAMP_CONSTANT_VELOCITY, 0.012 * MM / DEG, NULL);
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 0);
  double l[4], rr[4], e = 1e-9;
  cd_cam_eval(cam, 30 * DEG - e, l);
  cd_cam_eval(cam, 30 * DEG + e, rr);
  for (int k = 0; k < 4; k++) CHECK_NEAR(l[k], rr[k], 1e-6 * 0.3 * MM / pow(30 * DEG, k));
  cd_cam_destroy(cam);
  cam = valve_cam(CD_RAMP_POLY, 0.015 * MM / DEG, NULL);
  CHECK(cam != NULL);
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 0);
  cd_cam_destroy(cam);
  cam = valve_cam(CD_RAMP_COSINE, 0, NULL);
  CHECK(cam != NULL);
  cd_cam_check(cam, 3600, &r);
  CHECK(r.njump == 2);   /* the feet of both ramps, on the base circle */
  for (int i = 0; i < r.njump; i++) CHECK(r.jump[i].order == 2);
  /* y = h (1 - cos(pi u / 2)), velocity pi h / (2 beta) at the flank */
  double y[4], h = 0.3 * MM, b = 30 * DEG;
  cd_cam_eval(cam, b / 3, y);
  CHECK_NEAR(y[0], h * (1 - cos(PI / 6)), 1e-15);
  cd_ramp_info info[4];
  CHECK(cd_cam_ramps(cam, info, 4) == 2);
  CHECK_NEAR(info[0].velocity, PI * h / (2 * b), 1e-15);
  CHECK(info[0].dir == 1 && info[1].dir == -1 && info[1].segment == 3);
  cd_cam_destroy(cam);
}

/* Without ramps nothing changes: the same program as before, to the bit. */
static void a_program_without_ramps_is_unchanged(void) {
  cd_segment s[3] = {rise(120 * DEG, 10 * MM, "poly4567"), ret(120 * DEG, "poly4567"), dwell(120 * DEG)};
  cd_cam *cam = cd_cam_segments_create(15 * MM, &flat, s, 3, NULL);
  cd_law law;
  cd_law_named(&law, "poly4567", NULL);
  for (int k = 0; k < 24; k++) {   /* 24: the return's start */
    double b = 120 * DEG, phi = k / 24.0 * b, y[4], f[4];
    cd_cam_eval(cam, phi, y);
    cd_law_eval(&law, phi / b, f);
    CHECK(y[0] == 10 * MM * f[0]);
    CHECK(y[1] == 10 * MM * f[1] / b);
  }
  CHECK(cd_cam_ramps(cam, NULL, 0) == 0);
  cd_cam_destroy(cam);
}

static int fails_with(cd_segment *s, int n, const char *want) {
  cd_error err;
  cd_cam *cam = cd_cam_segments_create(15 * MM, &flat, s, n, &err);
  if (cam) {
    cd_cam_destroy(cam);
    fprintf(stderr, "  built, wanted an error with '%s'\n", want);
    return 0;
  }
  if (!strstr(err.msg, want)) {
    fprintf(stderr, "  message '%s' lacks '%s'\n", err.msg, want);
    return 0;
  }
  return 1;
}

/* Each ramp that cannot be built says which segment and what would fit. */
static void impossible_ramps_are_refused_naming_the_segment(void) {
  double v = 0.012 * MM / DEG;
  /* a ramp before a dwell meets no flank */
  cd_segment a[5] = {ramp(30 * DEG, 0.3 * MM, v, 0), dwell(10 * DEG), rise(110 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), dwell(90 * DEG)};
  CHECK(fails_with(a, 5, "segment 1 (ramp) cannot meet a flank with finite acceleration"));
  /* a velocity its height cannot use: 0.3 mm over 30 deg needs 0.01 < v <= 0.02 mm/deg */
  cd_segment b[5] = {ramp(30 * DEG, 0.3 * MM, 0.009 * MM / DEG, 0), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, 0), dwell(60 * DEG)};
  CHECK(fails_with(b, 5, "segment 1 (ramp): at velocity"));
  b[0].velocity = 0.021 * MM / DEG;
  CHECK(fails_with(b, 5, "overshoots its height"));
  /* a velocity the flank cannot carry: near its top a 0.1 mm, 40 deg poly4567 flank is slower than
     the blend takes off it (at most 7/3 lift/beta = 0.0058 mm/deg) */
  cd_segment c[5] = {ramp(30 * DEG, 0.3 * MM, v, 0), rise(40 * DEG, 0.1 * MM, "poly4567"),
                     ret(40 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, 0), dwell(220 * DEG)};
  CHECK(fails_with(c, 5, "more than this flank can carry"));
  CHECK(fails_with(c, 5, "segment 2 (rise"));
  /* a flank whose own law starts moving cannot meet the ramp */
  cd_segment d[5] = {ramp(30 * DEG, 0.3 * MM, v, 0), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, 0), dwell(60 * DEG)};
  const double a0[2] = {0, 1}, a1[2] = {1, 0};
  cd_law_poly(&d[1].law, a0, 2, a1, 2, NULL);
  CHECK(fails_with(d, 5, "segment 2 (rise, law 'poly(2,2)') cannot meet the ramp (segment 1) with finite"));
  /* a cosine ramp's velocity is its own */
  cd_segment e[5] = {ramp(30 * DEG, 0.3 * MM, v, CD_RAMP_COSINE), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, 0, CD_RAMP_COSINE), dwell(60 * DEG)};
  CHECK(fails_with(e, 5, "a cosine ramp's velocity is pi height / (2 beta)"));
  /* a poly ramp too fast turns back */
  cd_segment f[5] = {ramp(30 * DEG, 0.3 * MM, 0.025 * MM / DEG, CD_RAMP_POLY), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, 0, CD_RAMP_POLY), dwell(60 * DEG)};
  CHECK(fails_with(f, 5, "would fall back"));
  /* an opening ramp at the end cannot lead across 2 pi */
  cd_segment g[5] = {rise(120 * DEG, 10 * MM, "poly4567"), ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, 0),
                     dwell(60 * DEG), ramp(30 * DEG, 0.3 * MM, v, 0)};
  CHECK(fails_with(g, 5, "start the program with the ramp instead"));
  /* a return given a lift that misses the closing ramp's height */
  cd_segment h[5] = {ramp(30 * DEG, 0.3 * MM, v, 0), rise(120 * DEG, 10 * MM, "poly4567"),
                     ret(120 * DEG, "poly4567"), ramp(30 * DEG, 0.3 * MM, v, 0), dwell(60 * DEG)};
  h[2].lift = 9 * MM;
  CHECK(fails_with(h, 5, "give lift = 0.01 m, or leave lift out"));
}

/* ------------------------------------------------------------ timing */

/* y = e (1 - cos phi) crosses c at acos(1 - c/e): opening there, closing at
 * 2 pi minus it, the lobe centred on pi. */
static void eccentric_timing_matches_arccos(void) {
  double e = 5 * MM;
  cd_cam *cam = cd_cam_eccentric_create(20 * MM, e, &flat, NULL);
  cd_timing t;
  for (double c = 0.1 * MM; c < 9.5 * MM; c += 1.3 * MM) {
    CHECK(cd_cam_timing(cam, c, &t, NULL) == CD_OK);
    double a = acos(1 - c / e);
    CHECK_NEAR(t.open, a, 1e-9);
    CHECK_NEAR(t.close, 2 * PI - a, 1e-9);
    CHECK_NEAR(t.duration, 2 * PI - 2 * a, 2e-9);
    CHECK_NEAR(t.centre, PI, 1e-9);
    CHECK_NEAR(t.open_slope, e * sin(a), 1e-12);
    CHECK_NEAR(t.max_lift, 2 * e, 1e-12);
    CHECK_NEAR(t.max_lift_at, PI, 1e-6);
  }
  cd_error err;
  CHECK(cd_cam_timing(cam, 10 * MM, &t, &err) == CD_EINVAL);
  CHECK(strstr(err.msg, "not below the cam's largest lift") != NULL);
  CHECK(cd_cam_timing(cam, -1, &t, &err) == CD_EINVAL);
  cd_cam_destroy(cam);
}

/* A lobe across phi = 0: a program that starts mid-lobe. The ramps' lash
 * crossings: a 0.133 mm lash on the 0.3 mm ramp is taken up where the
 * constant part reaches it, v beta (a/2 + u - a) = lash. */
static void timing_and_lash_crossings_on_a_valve_cam(void) {
  double v = 0.012 * MM / DEG, b = 30 * DEG, h = 0.3 * MM;
  cd_cam *cam = valve_cam(CD_RAMP_CONSTANT_VELOCITY, v, NULL);
  double lash = 0.2 * MM / 1.5, a = 2 * (1 - h / (v * b)), phi, slope;
  CHECK(cd_cam_lift_crossing(cam, lash, 0.0, 1, &phi, &slope) == CD_OK);
  double u = lash / (v * b) + a / 2;   /* in the constant part (u > a) */
  CHECK(u > a);
  CHECK_NEAR(phi, u * b, 1e-9);
  CHECK_NEAR(slope, v, 1e-12);
  CHECK(cd_cam_lift_crossing(cam, lash, 300 * DEG, -1, &phi, &slope) == CD_OK);
  CHECK_NEAR(phi, 300 * DEG - u * b, 1e-9);
  CHECK_NEAR(slope, -v, 1e-12);
  cd_timing t;
  CHECK(cd_cam_timing(cam, 0.0, &t, NULL) == CD_OK);   /* 0: off the base circle */
  CHECK_NEAR(t.open, 0.0, 0.2 * DEG);
  CHECK(t.open < 0.2 * DEG || t.open > 359.9 * DEG);
  CHECK_NEAR(t.close, 300 * DEG, 0.2 * DEG);
  CHECK_NEAR(t.centre, 150 * DEG, 1e-6);
  CHECK(cd_cam_lift_crossing(cam, 11 * MM, 0.0, 1, &phi, &slope) == CD_ENOTFOUND);
  cd_cam_destroy(cam);
}


/* ------------------------------------------------------------ tables */

static int parse(const char *text, cd_table_spec spec, cd_table *t, cd_error *err) {
  return cd_table_parse(text, strlen(text), &spec, t, err);
}

static const cd_table_spec deg_spec = {.period = 360};

/* CSV with a header and comments, whitespace without, a repeated closing
 * point dropped; the values as written. */
static void tables_read_csv_and_whitespace(void) {
  cd_table t;
  cd_error err;
  const char *csv = "# measured on the rig\nangle [deg], lift [mm]\n0, 0\n90, 1.5  # flank\n\n180,3\n270,1.5\n360,0\n";
  CHECK(parse(csv, deg_spec, &t, &err) == CD_OK);
  CHECK(t.n == 4 && t.has_header && t.closed_by_point);
  CHECK_NEAR(t.angle[1], 90, 0);
  CHECK_NEAR(t.lift[1], 1.5, 0);
  cd_table_free(&t);
  const char *ws = "-180 3\n -90\t1.5\n0 0\r\n90 1.5\n";
  CHECK(parse(ws, deg_spec, &t, &err) == CD_OK);
  CHECK(t.n == 4 && !t.has_header && !t.closed_by_point);
  CHECK_NEAR(t.angle[0], -180, 0);
  cd_table_free(&t);
  /* columns by header name, semicolons */
  cd_table_spec named = {.name_angle = "cam", .name_lift = "valve", .period = 360};
  const char *semi = "crank;cam;valve\n0;0;0\n180;90;1\n360;180;2\n540;270;1\n";
  CHECK(parse(semi, named, &t, &err) == CD_OK);
  CHECK(t.n == 4);
  CHECK_NEAR(t.lift[2], 2, 0);
  cd_table_free(&t);
}

/* Each bad table names its line and says why. */
static void bad_tables_name_the_line(void) {
  cd_table t;
  cd_error err;
  struct { const char *text, *want; } bad[] = {
    {"0 0\n90 1\n180 x2\n270 1\n", "line 3: the lift 'x2' (column 2) is not a number"},
    {"0,0\n90,,1\n180,2\n270,1\n", "line 2: the lift (column 2) is empty"},
    {"0 0\n90 1\n80 2\n270 1\n", "line 3: angle 80 does not come after 90 (line 2)"},
    {"0 0\n90\n180 2\n270 1\n", "line 2: 1 column, but column 2 is wanted"},
    {"a b\n0 0\nc d\n180 2\n270 1\n", "line 3: the angle 'c' (column 1) is not a number"},
    {"0 0\n90 1\n180 2\n", "needs at least 4 points"},
    {"0 0\n90 1\n180 2\n270 1\n360 0.5\n", "the table does not close: line 5 gives lift 0.5"},
    {"0 0\n30 1\n60 2\n90 1\n120 0\n", "does not cover a revolution"},
    {"0 0\n90 1\n180 2\n270 1\n400 0\n", "line 5: angle 400 is more than one revolution"},
    {"0 0\n90 1\n180 2\n270 3\n", "the table does not close: from its last lift 3 (line 4)"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    CHECK(parse(bad[i].text, deg_spec, &t, &err) == CD_EINVAL);
    if (!strstr(err.msg, bad[i].want)) {
      check_failures++;
      fprintf(stderr, "  FAIL table %zu: '%s' lacks '%s'\n", i, err.msg, bad[i].want);
    }
  }
  cd_table_spec named = {.name_angle = "deg", .name_lift = "lift", .period = 360};
  CHECK(parse("deg mm\n0 0\n90 1\n180 2\n270 1\n", named, &t, &err) == CD_EINVAL);
  CHECK(strstr(err.msg, "line 1: the header has no column 'lift' (it has: deg, mm)") != NULL);
  CHECK(parse("0 0\n90 1\n180 2\n270 1\n", named, &t, &err) == CD_EINVAL);
  CHECK(strstr(err.msg, "no header line") != NULL);
}

/* ------------------------------------------------------------ optimize */

static int calls;
static int quad(const double *x, double *f, double *c, void *user) {
  (void)user;
  calls++;
  *f = (x[0] - 3) * (x[0] - 3) + (x[1] + 1) * (x[1] + 1);
  c[0] = x[0] - 2;   /* x <= 2 */
  return 0;
}

static int quad_stops(const double *x, double *f, double *c, void *user) {
  quad(x, f, c, user);
  return calls >= 10;
}

/* (x - 3)^2 + (y + 1)^2 with x <= 2: the optimum (2, -1), f = 1; a callback
 * that stops keeps the best of what it saw. */
static void cobyla_finds_the_constrained_minimum(void) {
  double lo[2] = {-5, -5}, hi[2] = {5, 5}, x0[2] = {0, 0}, x[2];
  cd_opt_def d = cd_opt_def_default();
  d.n = 2; d.m = 1; d.lo = lo; d.hi = hi; d.x0 = x0; d.eval = quad; d.xtol = 1e-6; d.max_evals = 500;
  cd_opt_result r;
  calls = 0;
  CHECK(cd_optimize(&d, x, &r, NULL) == CD_OK);
  CHECK_NEAR(x[0], 2, 1e-4);
  CHECK_NEAR(x[1], -1, 1e-4);
  CHECK_NEAR(r.f, 1, 1e-6);
  CHECK(r.feasible && r.stop == CD_OPT_CONVERGED && r.evals == calls);
  calls = 0;
  d.eval = quad_stops;
  CHECK(cd_optimize(&d, x, &r, NULL) == CD_OK);
  CHECK(r.stop == CD_OPT_STOPPED && r.evals == 10);
  cd_error err;
  hi[0] = -6;
  CHECK(cd_optimize(&d, x, &r, &err) == CD_EINVAL);
  CHECK(strstr(err.msg, "variable 1: bounds must be finite with lo < hi") != NULL);
}

#define T(f) {#f, f}
static const test_case tests[] = {
  T(constant_velocity_ramp_matches_closed_form),
  T(flank_with_ramp_is_nortons_polynomial),
  T(degree_9_flank_with_ramp_is_nortons_polynomial),
  T(ramps_join_their_flanks_smoothly),
  T(a_program_without_ramps_is_unchanged),
  T(impossible_ramps_are_refused_naming_the_segment),
  T(eccentric_timing_matches_arccos),
  T(timing_and_lash_crossings_on_a_valve_cam),
  T(tables_read_csv_and_whitespace),
  T(bad_tables_name_the_line),
  T(cobyla_finds_the_constrained_minimum),
};
#undef T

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
