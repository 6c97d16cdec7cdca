/* l_cam.c — camdyn.cam.*: cam profiles and follower geometry. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cd_cam.h"
#include "cd_table.h"
#include "cd_timing.h"
#include "cdlua.h"
#include "l_design.h"

/* A cam is a cdL_handle (cdlua.h) on a cd_cam. User values: 1 = the table
 * the cam was built from. */

static void cam_free(void *cam) { cd_cam_destroy(cam); }

static cdL_handle *newcam(lua_State *L) { return cdL_handle_new(L, CD_CAM_MT, 1, cam_free); }

const struct cd_cam *cdL_checkcam(lua_State *L, int idx) {
  return cdL_handle_check(L, idx, CD_CAM_MT, "cam");
}

/* ud may be relative (-1 is the cam): make it absolute before pushing. */
static void keep_params(lua_State *L, int ud, int params) {
  ud = lua_absindex(L, ud);
  cdL_push_copy(L, params, "the cam's options");   /* kept apart from the caller's table */
  lua_setiuservalue(L, ud, 1);
}

/* The kind named by the string at index i: parsed at once, while the string
 * is on the stack (reading further fields may run __index and the collector). */
static cd_follower_kind follower_kind(lua_State *L, int i, const char *fname) {
  static const char *const names[] = {"flat", "knife", "roller", "oscillating", NULL};
  static const cd_follower_kind kinds[] = {CD_FOLLOWER_FLAT, CD_FOLLOWER_KNIFE, CD_FOLLOWER_ROLLER,
                                           CD_FOLLOWER_OSCILLATING};
  const char *k = lua_tostring(L, i);
  for (int j = 0; names[j]; j++)
    if (strcmp(k, names[j]) == 0) return kinds[j];
  cdL_error(L, fname, "unknown follower kind '%s' (allowed: flat, knife, roller, oscillating)", k);
  return CD_FOLLOWER_FLAT;
}

/* "flat", "knife", "roller" (needs a radius, so only as a table) or
 * {kind = ..., radius = ..., offset = ...}; absent -> flat. */
static void read_follower(lua_State *L, int idx, const char *fname, cd_follower *f) {
  static const char *const keys[] = {"kind", "radius", "offset", "pivot", "arm", "width", "E", "nu", NULL};
  memset(f, 0, sizeof *f);
  f->kind = CD_FOLLOWER_FLAT;
  f->youngs = 210e9;
  f->poisson = 0.3;
  lua_getfield(L, idx, "follower");
  int fi = lua_gettop(L);
  if (lua_isnil(L, fi)) {
    lua_pop(L, 1);
    return;
  }
  if (lua_type(L, fi) == LUA_TSTRING) {
    f->kind = follower_kind(L, fi, fname);
    if (f->kind == CD_FOLLOWER_ROLLER)
      cdL_error(L, fname, "a roller follower needs its radius: follower = {kind = \"roller\", radius = r}");
    if (f->kind == CD_FOLLOWER_OSCILLATING)
      cdL_error(L, fname, "an oscillating follower needs its geometry: "
                          "follower = {kind = \"oscillating\", pivot = {x, y}, arm = L, radius = r}");
  } else if (lua_istable(L, fi)) {
    cdL_check_keys(L, fi, fname, "follower.", keys);
    lua_getfield(L, fi, "kind");
    if (lua_type(L, -1) != LUA_TSTRING)
      cdL_error(L, fname, "follower.kind must be \"flat\", \"knife\" or \"roller\" (got %s)",
                luaL_typename(L, -1));
    f->kind = follower_kind(L, -1, fname);
    lua_pop(L, 1);
    f->radius = cdL_opt_number(L, fi, fname, "radius", 0.0, 0);
    f->offset = cdL_opt_number(L, fi, fname, "offset", 0.0, 0);
    f->width = cdL_opt_number(L, fi, fname, "width", 0.0, 0);
    f->youngs = cdL_opt_number(L, fi, fname, "E", f->youngs, 0);
    f->poisson = cdL_opt_number(L, fi, fname, "nu", f->poisson, 0);
    if (f->kind == CD_FOLLOWER_OSCILLATING) {
      f->arm = cdL_opt_number(L, fi, fname, "arm", 0.0, 1);
      lua_getfield(L, fi, "pivot");
      if (!lua_istable(L, -1) || lua_rawlen(L, -1) != 2)
        cdL_error(L, fname, "follower.pivot must be {x, y}, the arm's pivot in m (got %s)", luaL_typename(L, -1));
      lua_rawgeti(L, -1, 1);
      lua_rawgeti(L, -2, 2);
      if (lua_type(L, -2) != LUA_TNUMBER || lua_type(L, -1) != LUA_TNUMBER)
        cdL_error(L, fname, "follower.pivot must hold two numbers {x, y}");
      f->pivot_x = lua_tonumber(L, -2);
      f->pivot_y = lua_tonumber(L, -1);
      lua_pop(L, 3);
      if (f->offset != 0.0) cdL_error(L, fname, "an oscillating follower takes pivot and arm, not offset");
    } else {
      lua_getfield(L, fi, "pivot");
      lua_getfield(L, fi, "arm");
      if (!lua_isnil(L, -1) || !lua_isnil(L, -2))
        cdL_error(L, fname, "pivot and arm belong to an oscillating follower (kind = \"oscillating\")");
      lua_pop(L, 2);
    }
  } else {
    cdL_error(L, fname, "follower must be a kind name or a table (got %s)", luaL_typename(L, fi));
  }
  if (f->kind == CD_FOLLOWER_FLAT && f->offset != 0.0)
    cdL_error(L, fname, "a flat follower takes no offset (its contact point moves along the face)");
  lua_pop(L, 1);
}

static int finish(lua_State *L, cdL_handle *c, cd_cam *cam, cd_error *err, const char *fname) {
  if (!cam) return cdL_error(L, fname, "%s", err->msg);
  cdL_handle_set(c, cam, NULL);
  return 1;
}

/* The opening every profile constructor shares: an option table with known
 * keys, a base radius and a follower. */
static void read_profile(lua_State *L, const char *fn, const char *const keys[], double *rb, cd_follower *f) {
  luaL_checktype(L, 1, LUA_TTABLE);
  cdL_check_keys(L, 1, fn, "", keys);
  *rb = cdL_opt_number(L, 1, fn, "base_radius", 0, 1);
  read_follower(L, 1, fn, f);
}

/* camdyn.cam.eccentric{radius = R, eccentricity = e, follower = ...} */
static int l_eccentric(lua_State *L) {
  static const char *const keys[] = {"radius", "eccentricity", "follower", NULL};
  const char *fn = "camdyn.cam.eccentric";
  luaL_checktype(L, 1, LUA_TTABLE);
  cdL_check_keys(L, 1, fn, "", keys);
  double R = cdL_opt_number(L, 1, fn, "radius", 0, 1);
  double e = cdL_opt_number(L, 1, fn, "eccentricity", 0, 1);
  cd_follower f;
  read_follower(L, 1, fn, &f);
  cdL_handle *c = newcam(L);
  keep_params(L, -1, 1);
  cd_error err;
  return finish(L, c, cd_cam_eccentric_create(R, e, &f, &err), &err, fn);
}

/* A ramp's own fields: height (required), velocity, and a ramp law by name. */
static void read_ramp(lua_State *L, int si, int i, const char *fn, cd_segment *seg) {
  lua_getfield(L, si, "lift");
  if (!lua_isnil(L, -1))
    cdL_error(L, fn, "segment %d: a ramp takes height = h (its lift from the base circle, m), not lift", i + 1);
  lua_pop(L, 1);
  lua_getfield(L, si, "height");
  if (lua_isnil(L, -1))
    cdL_error(L, fn, "segment %d: a ramp needs height = h (m, > 0: its lift from the base circle where it meets "
                     "its flank, e.g. 0.3*mm)", i + 1);
  lua_pop(L, 1);
  seg->height = cdL_opt_number(L, si, fn, "height", 0, 1);
  if (!(seg->height > 0.0)) cdL_error(L, fn, "segment %d: a ramp's height must be > 0 m (got %f)", i + 1, seg->height);
  lua_getfield(L, si, "velocity");
  int has_v = !lua_isnil(L, -1);
  lua_pop(L, 1);
  seg->velocity = has_v ? cdL_opt_number(L, si, fn, "velocity", 0, 1) : 0.0;
  if (has_v && !(seg->velocity > 0.0))
    cdL_error(L, fn, "segment %d: a ramp's velocity must be > 0 m/rad (lift per cam angle, e.g. 0.01*mm/deg; got %f)",
              i + 1, seg->velocity);
  lua_getfield(L, si, "law");
  seg->ramp_law = CD_RAMP_CONSTANT_VELOCITY;
  if (!lua_isnil(L, -1)) {
    cd_error err;
    if (lua_type(L, -1) != LUA_TSTRING)
      cdL_error(L, fn, "segment %d: a ramp's law must be \"constant_velocity\", \"cosine\" or \"poly\" (got %s)", i + 1,
                luaL_typename(L, -1));
    if (cd_ramp_law_named(lua_tostring(L, -1), &seg->ramp_law, &err))
      cdL_error(L, fn, "segment %d: %s", i + 1, err.msg);
  }
  lua_pop(L, 1);
}

/* One segment {"rise", beta, lift = h, law = ...}: its kind, angle and fields. */
static void read_segment(lua_State *L, int si, int i, const char *fn, cd_segment *seg) {
  static const char *const seg_keys[] = {"lift", "law", "height", "velocity", NULL};
  if (!lua_istable(L, si))
    cdL_error(L, fn, "segment %d must be a table like {\"rise\", beta, lift = h} (got %s)", i + 1, luaL_typename(L, si));
  cdL_check_keys(L, si, fn, "segment.", seg_keys);
  lua_rawgeti(L, si, 1);
  const char *kind = lua_tostring(L, -1);
  if (lua_type(L, -1) != LUA_TSTRING)
    cdL_error(L, fn, "segment %d: first entry must be \"rise\", \"dwell\", \"return\" or \"ramp\" (got %s)", i + 1,
              luaL_typename(L, -1));
  if (strcmp(kind, "rise") == 0) seg->kind = CD_SEG_RISE;
  else if (strcmp(kind, "dwell") == 0) seg->kind = CD_SEG_DWELL;
  else if (strcmp(kind, "return") == 0) seg->kind = CD_SEG_RETURN;
  else if (strcmp(kind, "ramp") == 0) seg->kind = CD_SEG_RAMP;
  else cdL_error(L, fn, "segment %d: unknown kind '%s' (allowed: rise, dwell, return, ramp)", i + 1, kind);
  lua_pop(L, 1);
  lua_rawgeti(L, si, 2);
  if (lua_type(L, -1) != LUA_TNUMBER)
    cdL_error(L, fn, "segment %d: second entry must be its angle in rad (got %s)", i + 1, luaL_typename(L, -1));
  seg->beta = lua_tonumber(L, -1);
  lua_pop(L, 1);
  if (seg->kind == CD_SEG_RAMP) {
    read_ramp(L, si, i, fn, seg);
    return;
  }
  lua_getfield(L, si, "height");
  lua_getfield(L, si, "velocity");
  if (!lua_isnil(L, -1) || !lua_isnil(L, -2))
    cdL_error(L, fn, "segment %d: height and velocity belong to a ramp ({\"ramp\", beta, height = h, velocity = v})",
              i + 1);
  lua_pop(L, 2);
  lua_getfield(L, si, "lift");
  int has_lift = !lua_isnil(L, -1);
  lua_pop(L, 1);
  if (seg->kind == CD_SEG_RISE && !has_lift) cdL_error(L, fn, "segment %d: a rise needs lift = h (m, > 0)", i + 1);
  if (seg->kind == CD_SEG_DWELL && has_lift) cdL_error(L, fn, "segment %d: a dwell takes no lift", i + 1);
  seg->lift = has_lift ? cdL_opt_number(L, si, fn, "lift", 0, 1) : -1.0;
  if (seg->kind == CD_SEG_RETURN && has_lift && !(seg->lift > 0.0))
    cdL_error(L, fn, "segment %d: a return's lift must be > 0 (got %f)", i + 1, seg->lift);
  lua_getfield(L, si, "law");
  if (seg->kind == CD_SEG_DWELL) {
    if (!lua_isnil(L, -1)) cdL_error(L, fn, "segment %d: a dwell takes no law", i + 1);
  } else {
    cd_error err;
    if (lua_isnil(L, -1)) {
      cd_law_named(&seg->law, "cycloidal", &err);
    } else if (lua_type(L, -1) == LUA_TSTRING) {
      if (cd_law_named(&seg->law, lua_tostring(L, -1), &err)) cdL_error(L, fn, "segment %d: %s", i + 1, err.msg);
    } else if (cdL_tolaw(L, -1)) {
      seg->law = *cdL_tolaw(L, -1);
    } else {
      cdL_error(L, fn, "segment %d: law must be a name or a camdyn.law (got %s)", i + 1, luaL_typename(L, -1));
    }
  }
  lua_pop(L, 1);
}

/* camdyn.cam.segments{base_radius = Rb, follower = ..., {"rise", beta, lift = h, law = ...},
 * {"ramp", beta, height = h, velocity = v, law = ...}, ...} */
static int l_segments(lua_State *L) {
  static const char *const keys[] = {"base_radius", "follower", NULL};
  const char *fn = "camdyn.cam.segments";
  double rb;
  cd_follower f;
  read_profile(L, fn, keys, &rb, &f);
  int n = (int)lua_rawlen(L, 1);
  if (n < 1) return cdL_error(L, fn, "needs at least one segment, e.g. {\"rise\", 120*deg, lift = 8*mm, law = \"cycloidal\"}");
  cd_segment *seg = lua_newuserdatauv(L, sizeof(cd_segment) * n, 0);   /* freed by the GC */
  memset(seg, 0, sizeof(cd_segment) * n);
  for (int i = 0; i < n; i++) {
    lua_rawgeti(L, 1, i + 1);
    read_segment(L, lua_gettop(L), i, fn, &seg[i]);
    lua_pop(L, 1);
  }
  cdL_handle *c = newcam(L);
  keep_params(L, -1, 1);
  cd_error err;
  return finish(L, c, cd_cam_segments_create(rb, &f, seg, n, &err), &err, fn);
}

/* Reads a list of numbers into a userdata buffer left on the stack. */
static double *read_list(lua_State *L, int tbl, const char *fname, const char *field, int *n) {
  lua_getfield(L, tbl, field);
  if (!lua_istable(L, -1))
    cdL_error(L, fname, "%s must be a list of numbers (got %s)", field, luaL_typename(L, -1));
  int m = (int)lua_rawlen(L, -1);
  double *v = lua_newuserdatauv(L, sizeof(double) * (m > 0 ? m : 1), 0);
  for (int i = 0; i < m; i++) {
    lua_rawgeti(L, -2, i + 1);
    if (lua_type(L, -1) != LUA_TNUMBER)
      cdL_error(L, fname, "%s[%d] must be a number (got %s)", field, i + 1, luaL_typename(L, -1));
    v[i] = lua_tonumber(L, -1);
    if (!isfinite(v[i])) cdL_error(L, fname, "%s[%d] must be finite (got %f)", field, i + 1, v[i]);
    lua_pop(L, 1);
  }
  lua_remove(L, -2);
  *n = m;
  return v;
}

/* ------------------------------------------------------- measured tables */

/* A parsed table held by a userdata, so a Lua error (or a failed
 * allocation) before it is copied out frees it. */
static int table_tmp_gc(lua_State *L) {
  cd_table_free(lua_touserdata(L, 1));
  return 0;
}

static cd_table *new_table_tmp(lua_State *L) {
  cd_table *t = lua_newuserdatauv(L, sizeof *t, 0);
  memset(t, 0, sizeof *t);
  if (luaL_newmetatable(L, "camdyn.TableParse")) {
    lua_pushcfunction(L, table_tmp_gc);
    lua_setfield(L, -2, "__gc");
  }
  lua_setmetatable(L, -2);
  return t;
}

/* A unit for the file's columns: a name, or a factor to SI. */
static double column_unit(lua_State *L, const char *fn, const char *field, int angle, int osc) {
  static const char *const lengths[] = {"m", "cm", "mm", "um", "in", NULL};
  static const double lfac[] = {1.0, 1e-2, 1e-3, 1e-6, 25.4e-3};
  static const char *const angles[] = {"deg", "rad", NULL};
  static const double afac[] = {CD_PI / 180.0, 1.0};
  lua_getfield(L, 1, field);
  double f = 0.0;
  if (lua_type(L, -1) == LUA_TNUMBER) {
    f = lua_tonumber(L, -1);
    if (!(f > 0.0 && isfinite(f)))
      cdL_error(L, fn, "%s must be a unit name or a factor > 0 to SI (got %f)", field, f);
  } else if (lua_type(L, -1) == LUA_TSTRING) {
    const char *u = lua_tostring(L, -1);
    int use_angle = angle || osc;
    const char *const *names = use_angle ? angles : lengths;
    const double *fac = use_angle ? afac : lfac;
    for (int i = 0; names[i]; i++)
      if (strcmp(u, names[i]) == 0) f = fac[i];
    if (f == 0.0)
      cdL_error(L, fn, "%s = '%s' is not a unit of its column (allowed: %s)", field, u,
                use_angle ? "\"deg\", \"rad\"" : "\"mm\", \"m\", \"cm\", \"um\", \"in\"");
  } else if (lua_isnil(L, -1)) {
    cdL_error(L, fn, "with file = ..., give %s = the unit of its column (%s)", field,
              angle ? "\"deg\" or \"rad\"" : (osc ? "\"deg\" or \"rad\": a swing" : "\"mm\", \"m\", \"um\" or \"in\""));
  } else {
    cdL_error(L, fn, "%s must be a unit name such as \"%s\" (got %s)", field, angle || osc ? "deg" : "mm",
              luaL_typename(L, -1));
  }
  lua_pop(L, 1);
  return f;
}

/* columns = {angle, lift}: two numbers (1-based) or two header names. */
static void read_columns(lua_State *L, const char *fn, cd_table_spec *spec) {
  lua_getfield(L, 1, "columns");
  spec->col_angle = 0;
  spec->col_lift = 0;
  spec->name_angle = spec->name_lift = NULL;
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    return;
  }
  if (!lua_istable(L, -1) || lua_rawlen(L, -1) != 2)
    cdL_error(L, fn, "columns must be {angle, lift}: two column numbers or header names (got %s)", luaL_typename(L, -1));
  for (int k = 1; k <= 2; k++) {
    lua_rawgeti(L, -1, k);
    if (lua_type(L, -1) == LUA_TNUMBER) {
      lua_Number c = lua_tonumber(L, -1);
      if (!(c >= 1 && c <= 64 && c == floor(c)))
        cdL_error(L, fn, "columns[%d] must be a column number from 1 to 64 (got %f)", k, c);
      if (k == 1) spec->col_angle = (int)c; else spec->col_lift = (int)c;
    } else if (lua_type(L, -1) == LUA_TSTRING) {
      if (k == 1) spec->name_angle = lua_tostring(L, -1); else spec->name_lift = lua_tostring(L, -1);
    } else {
      cdL_error(L, fn, "columns[%d] must be a column number or a header name (got %s)", k, luaL_typename(L, -1));
    }
    lua_pop(L, 1);   /* the names stay alive in the options table */
  }
  lua_pop(L, 1);
}

/* The file's text, as a Lua string on the stack (bounded: a table of a
 * million lines is some 30 MB). */
static const char *read_text(lua_State *L, const char *fn, const char *path, size_t *len) {
  FILE *fp = fopen(path, "rb");
  if (!fp) cdL_error(L, fn, "cannot read '%s': %s", path, strerror(errno));
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  size_t total = 0, n;
  do {
    char *p = luaL_prepbuffsize(&b, 65536);
    n = fread(p, 1, 65536, fp);
    luaL_addsize(&b, n);
    total += n;
  } while (n == 65536 && total <= (size_t)256 << 20);
  int bad = ferror(fp);
  fclose(fp);
  if (bad) cdL_error(L, fn, "cannot read '%s': a read error", path);
  if (total > (size_t)256 << 20) cdL_error(L, fn, "'%s' is larger than 256 MB: not a lift table", path);
  luaL_pushresult(&b);
  return lua_tolstring(L, -1, len);
}

/* camdyn.cam.table{file = "lift.csv", angle = "deg", lift = "mm", columns = {1, 2}, ...}:
 * the points converted to SI and turned into [0, 2 pi) in increasing order
 * (a table may start anywhere, e.g. at -180 deg). */
static int table_from_file(lua_State *L, const char *fn, double rb, const cd_follower *f) {
  lua_getfield(L, 1, "file");
  const char *path = cdL_checkpath(L, -1, fn);
  int osc = f->kind == CD_FOLLOWER_OSCILLATING;
  double fa = column_unit(L, fn, "angle", 1, 0), fl = column_unit(L, fn, "lift", 0, osc);
  cd_table_spec spec;
  read_columns(L, fn, &spec);
  spec.period = CD_TWO_PI / fa;
  size_t len;
  const char *text = read_text(L, fn, path, &len);
  cd_table *t = new_table_tmp(L);
  cd_error err;
  if (cd_table_parse(text, len, &spec, t, &err)) return cdL_error(L, fn, "%s: %s", path, err.msg);
  int n = t->n;
  double *a = lua_newuserdatauv(L, sizeof(double) * n, 0);
  double *y = lua_newuserdatauv(L, sizeof(double) * n, 0);
  int k0 = 0;
  for (int i = 0; i < n; i++) {
    a[i] = cd_wrap_angle(t->angle[i] * fa);
    y[i] = t->lift[i] * fl;
    if (i > 0 && a[i] < a[i - 1]) k0 = i;   /* where the wrap starts the revolution again */
  }
  double *ra = lua_newuserdatauv(L, sizeof(double) * n, 0);
  double *ry = lua_newuserdatauv(L, sizeof(double) * n, 0);
  for (int i = 0; i < n; i++) {
    ra[i] = a[(k0 + i) % n];
    ry[i] = y[(k0 + i) % n];
  }
  cdL_handle *c = newcam(L);
  keep_params(L, -1, 1);
  cd_cam *cam = cd_cam_spline_create(rb, f, ra, ry, n, &err);
  if (!cam) return cdL_error(L, fn, "%s: %s", path, err.msg);
  return finish(L, c, cam, &err, fn);
}

/* internal.read_table(fname, path, period [, col_a, col_v]) -> angles, values:
 * a table file's two columns as written (the caller converts units), checked
 * as cam tables are (one period, increasing, closing); for lua/design.lua's
 * cylinder-pressure tables. Columns are numbers or header names. */
static int l_read_table(lua_State *L) {
  const char *fn = luaL_checkstring(L, 1);
  const char *path = cdL_checkpath(L, 2, fn);
  cd_table_spec spec = {0};
  spec.period = luaL_checknumber(L, 3);
  for (int k = 0; k < 2; k++) {
    int i = 4 + k;
    if (lua_type(L, i) == LUA_TNUMBER) {
      int c = (int)lua_tointeger(L, i);
      if (k == 0) spec.col_angle = c; else spec.col_lift = c;
    } else if (lua_type(L, i) == LUA_TSTRING) {
      if (k == 0) spec.name_angle = lua_tostring(L, i); else spec.name_lift = lua_tostring(L, i);
    }
  }
  size_t len;
  const char *text = read_text(L, fn, path, &len);
  cd_table *t = new_table_tmp(L);
  cd_error err;
  if (cd_table_parse(text, len, &spec, t, &err)) return cdL_error(L, fn, "%s: %s", path, err.msg);
  int n = t->n;
  lua_createtable(L, n, 0);
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_pushnumber(L, t->angle[i]);
    lua_rawseti(L, -3, i + 1);
    lua_pushnumber(L, t->lift[i]);
    lua_rawseti(L, -2, i + 1);
  }
  return 2;
}

/* camdyn.cam.table{angle = {...}, lift = {...}, base_radius = Rb, follower = ...}, or
 * {file = path, angle = unit, lift = unit, ...} */
static int l_table(lua_State *L) {
  static const char *const keys[] = {"angle", "lift", "base_radius", "follower", "file", "columns", NULL};
  const char *fn = "camdyn.cam.table";
  double rb;
  cd_follower f;
  read_profile(L, fn, keys, &rb, &f);
  lua_getfield(L, 1, "file");
  int from_file = !lua_isnil(L, -1);
  lua_pop(L, 1);
  if (from_file) return table_from_file(L, fn, rb, &f);
  lua_getfield(L, 1, "columns");
  if (!lua_isnil(L, -1)) return cdL_error(L, fn, "columns belongs to a table read from a file (file = \"lift.csv\")");
  lua_pop(L, 1);
  int na, nl;
  double *a = read_list(L, 1, fn, "angle", &na);
  double *y = read_list(L, 1, fn, "lift", &nl);
  if (na != nl) return cdL_error(L, fn, "angle and lift must have the same length (got %d and %d)", na, nl);
  if (na < 4) return cdL_error(L, fn, "needs at least 4 points (got %d)", na);
  cdL_handle *c = newcam(L);
  keep_params(L, -1, 1);
  cd_error err;
  return finish(L, c, cd_cam_spline_create(rb, &f, a, y, na, &err), &err, fn);
}

/* camdyn.cam.fn{lift = function(phi) ... end, samples = n, base_radius = Rb, follower = ...}
 * The function is sampled once; the integrator never calls Lua. */
static int l_fn(lua_State *L) {
  static const char *const keys[] = {"lift", "samples", "base_radius", "follower", NULL};
  const char *fn = "camdyn.cam.fn";
  double rb;
  cd_follower f;
  read_profile(L, fn, keys, &rb, &f);
  double ns = cdL_opt_number(L, 1, fn, "samples", 720, 0);
  if (!(ns >= 16 && ns <= 1000000 && ns == floor(ns)))
    return cdL_error(L, fn, "samples must be a whole number from 16 to 1000000 (got %f)", ns);
  int n = (int)ns;
  lua_getfield(L, 1, "lift");
  if (!lua_isfunction(L, -1)) return cdL_error(L, fn, "lift must be a function of phi (got %s)", luaL_typename(L, -1));
  int fi = lua_gettop(L);
  double *a = lua_newuserdatauv(L, sizeof(double) * n, 0);
  double *y = lua_newuserdatauv(L, sizeof(double) * n, 0);
  for (int i = 0; i < n; i++) {
    a[i] = 2.0 * CD_PI * i / n;
    lua_pushvalue(L, fi);
    lua_pushnumber(L, a[i]);
    if (lua_pcall(L, 1, 1, 0) != LUA_OK)
      return cdL_error(L, fn, "the lift function failed at phi = %f rad: %s", a[i], cdL_errtext(L, -1));
    if (lua_type(L, -1) != LUA_TNUMBER)
      return cdL_error(L, fn, "the lift function returned %s at phi = %f rad (needs a number, m)",
                       luaL_typename(L, -1), a[i]);
    y[i] = lua_tonumber(L, -1);
    if (!isfinite(y[i]))
      return cdL_error(L, fn, "the lift function returned %f at phi = %f rad (needs a finite number)", y[i], a[i]);
    lua_pop(L, 1);
  }
  cdL_handle *c = newcam(L);
  keep_params(L, -1, 1);
  cd_error err;
  return finish(L, c, cd_cam_spline_create(rb, &f, a, y, n, &err), &err, fn);
}

/* ---------------------------------------------------------------- methods */

static double check_angle(lua_State *L, int i, const char *fname) {
  if (lua_type(L, i) != LUA_TNUMBER) cdL_error(L, fname, "phi must be a number, rad (got %s)", luaL_typename(L, i));
  double phi = lua_tonumber(L, i);
  if (!isfinite(phi)) cdL_error(L, fname, "phi must be finite (got %f)", phi);
  return phi;
}

static int cam_eval(lua_State *L) {
  const cd_cam *cam = cdL_checkcam(L, 1);
  double y[4];
  cd_cam_eval(cam, check_angle(L, 2, "cam:eval"), y);
  for (int i = 0; i < 4; i++) lua_pushnumber(L, y[i]);
  return 4;
}

static int cam_pressure_angle(lua_State *L) {
  const cd_cam *cam = cdL_checkcam(L, 1);
  lua_pushnumber(L, cd_cam_pressure_angle(cam, check_angle(L, 2, "cam:pressure_angle")));
  return 1;
}

static int cam_curvature_radius(lua_State *L) {
  const cd_cam *cam = cdL_checkcam(L, 1);
  lua_pushnumber(L, cd_cam_curvature_radius(cam, check_angle(L, 2, "cam:curvature_radius")));
  return 1;
}

static int check_count(lua_State *L, int i, const char *fname) {
  lua_Number n = luaL_optnumber(L, i, 360);
  if (!(n >= 3 && n <= 1000000 && n == floor(n)))
    cdL_error(L, fname, "n must be a whole number from 3 to 1000000 (got %f)", n);
  return (int)n;
}

static int cam_surface(lua_State *L) {
  cdL_checkcam(L, 1);
  int n = check_count(L, 2, "cam:surface");
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    double xy[2];
    cd_cam_surface_point(cdL_checkcam(L, 1), 2.0 * CD_PI * i / n, xy);   /* after each allocation */
    lua_createtable(L, 2, 0);
    lua_pushnumber(L, xy[0]);
    lua_rawseti(L, -2, 1);
    lua_pushnumber(L, xy[1]);
    lua_rawseti(L, -2, 2);
    lua_rawseti(L, -2, i + 1);
  }
  return 1;
}

typedef struct profile_out { const cd_cam *cam; int n; } profile_out;

static int write_profile(FILE *fp, void *ud) {
  const profile_out *o = ud;
  if (fprintf(fp, "phi [rad],x [m],y [m]\n") < 0) return -1;
  for (int i = 0; i < o->n; i++) {
    double phi = 2.0 * CD_PI * i / o->n, xy[2];
    cd_cam_surface_point(o->cam, phi, xy);
    if (fprintf(fp, "%.12g,%.12g,%.12g\n", phi, xy[0], xy[1]) < 0) return -1;
  }
  return 0;
}

/* cam:write_profile(path [, n]): through cdL_write_atomic, so a failure never
 * leaves half a file and the error says why. */
static int cam_write_profile(lua_State *L) {
  cdL_checkcam(L, 1);
  const char *path = cdL_checkpath(L, 2, "cam:write_profile");
  profile_out o = {NULL, check_count(L, 3, "cam:write_profile")};
  o.cam = cdL_checkcam(L, 1);   /* after the last allocation */
  char msg[512];
  if (cdL_write_atomic(path, write_profile, &o, msg, sizeof msg) != 0)
    return cdL_error(L, "cam:write_profile", "%s", msg);
  lua_pushvalue(L, 2);
  return 1;
}

static void setnum(lua_State *L, const char *k, double v) {
  lua_pushnumber(L, v);
  lua_setfield(L, -2, k);
}

/* {{from = rad, to = rad [, min_radius = m, min_radius_at = rad]}, ...} */
static void push_spans(lua_State *L, const cd_span *s, int n, int radius) {
  if (n > CD_MAX_SPANS) n = CD_MAX_SPANS;
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    lua_createtable(L, 0, 4);
    setnum(L, "from", s[i].from);
    setnum(L, "to", s[i].to);
    if (radius) {
      setnum(L, "min_radius", s[i].min_radius);
      setnum(L, "min_radius_at", cd_wrap_angle(s[i].min_radius_at));
    }
    lua_rawseti(L, -2, i + 1);
  }
}

#define MAX_RAMPS 16

/* Each ramp of a program as cam:check() lists it; with a lash (at the
 * follower, m) where the lift reaches it and how fast: on an opening ramp the
 * follower takes the lash up there and meets the valve at y' omega, on a
 * closing ramp the valve seats there at that speed. */
typedef struct ramp_report {
  cd_ramp_info info;
  int has_lash, on_ramp;
  double at, slope;   /* rad, m/rad */
} ramp_report;

static int ramp_reports(const cd_cam *cam, double lash, ramp_report *out) {
  cd_ramp_info info[MAX_RAMPS];
  int n = cd_cam_ramps(cam, info, MAX_RAMPS);
  if (n > MAX_RAMPS) n = MAX_RAMPS;
  for (int i = 0; i < n; i++) {
    ramp_report *r = &out[i];
    r->info = info[i];
    r->has_lash = 0;
    if (!(lash > 0.0)) continue;
    /* opening: from the ramp's foot up; closing: from its foot back */
    int st = info[i].dir > 0 ? cd_cam_lift_crossing(cam, lash, info[i].from, 1, &r->at, &r->slope)
                             : cd_cam_lift_crossing(cam, lash, info[i].to, -1, &r->at, &r->slope);
    if (st) continue;
    r->has_lash = 1;
    double off = cd_wrap_angle(r->at - info[i].from);
    r->on_ramp = off <= info[i].to - info[i].from + 1e-12;
  }
  return n;
}

/* cam:check{lash = l, speed = w}: both optional; lash at the follower, m. */
static void check_options(lua_State *L, double *lash, double *speed) {
  static const char *const keys[] = {"lash", "speed", NULL};
  *lash = 0.0;
  *speed = 0.0;
  if (lua_isnoneornil(L, 2)) return;
  if (!lua_istable(L, 2))
    cdL_error(L, "cam:check", "takes an option table {lash = l, speed = w} (got %s)", luaL_typename(L, 2));
  cdL_check_keys(L, 2, "cam:check", "", keys);
  *lash = cdL_opt_number(L, 2, "cam:check", "lash", 0.0, 0);
  *speed = cdL_opt_number(L, 2, "cam:check", "speed", 0.0, 0);
  if (!(*lash >= 0.0)) cdL_error(L, "cam:check", "lash must be >= 0 m, at the follower (got %f)", *lash);
  if (!(*speed >= 0.0)) cdL_error(L, "cam:check", "speed must be > 0 rad/s (got %f)", *speed);
}

static void push_ramps(lua_State *L, const ramp_report *rr, int n, double lash, double speed) {
  lua_createtable(L, n, 0);
  for (int i = 0; i < n; i++) {
    const ramp_report *r = &rr[i];
    lua_createtable(L, 0, 10);
    lua_pushinteger(L, r->info.segment + 1);
    lua_setfield(L, -2, "segment");
    lua_pushstring(L, r->info.dir > 0 ? "opening" : "closing");
    lua_setfield(L, -2, "kind");
    lua_pushstring(L, cd_ramp_law_name(r->info.law));
    lua_setfield(L, -2, "law");
    setnum(L, "from", r->info.from);
    setnum(L, "to", r->info.to);
    setnum(L, "height", r->info.height);
    setnum(L, "velocity", r->info.velocity);
    if (r->has_lash) {
      setnum(L, "lash", lash);
      setnum(L, "lash_at", r->at);
      setnum(L, "lash_velocity", fabs(r->slope));
      lua_pushboolean(L, r->on_ramp);
      lua_setfield(L, -2, "lash_on_ramp");
      if (speed > 0.0) setnum(L, "meet_speed", fabs(r->slope) * speed);
    }
    lua_rawseti(L, -2, i + 1);
  }
}

static int cam_check(lua_State *L) {
  double lash, speed;
  check_options(L, &lash, &speed);
  const cd_cam *cam = cdL_checkcam(L, 1);
  cd_cam_report r;
  cd_cam_check(cam, 7200, &r);
  ramp_report rr[MAX_RAMPS];
  int nramp = ramp_reports(cam, lash, rr);
  int flat = cd_cam_follower(cam)->kind == CD_FOLLOWER_FLAT;   /* read before allocating */
  lua_newtable(L);
  setnum(L, "max_pressure_angle", r.max_pressure_angle);
  setnum(L, "max_pressure_angle_at", r.max_pressure_angle_at);
  if (isfinite(r.min_curvature_radius)) {
    setnum(L, "min_curvature_radius", r.min_curvature_radius);
    setnum(L, "min_curvature_radius_at", r.min_curvature_radius_at);
  }
  lua_pushboolean(L, r.concave);
  lua_setfield(L, -2, "concave");
  if (r.concave) {
    setnum(L, "min_concave_radius", r.min_concave_radius);
    setnum(L, "min_concave_radius_at", r.min_concave_radius_at);
  }
  lua_pushboolean(L, r.undercut);
  lua_setfield(L, -2, "undercut");
  if (r.undercut) {
    setnum(L, "undercut_from", r.undercut_from);
    setnum(L, "undercut_to", r.undercut_to);
  }
  push_spans(L, r.undercut_span, r.nundercut, 0);
  lua_setfield(L, -2, "undercut_intervals");
  push_spans(L, r.concave_span, r.nconcave, 1);
  lua_setfield(L, -2, "concave_intervals");
  if (r.nundercut > CD_MAX_SPANS || r.nconcave > CD_MAX_SPANS) {
    lua_pushfstring(L, "only the first %d intervals of each kind are listed (%d undercut, %d concave)",
                    CD_MAX_SPANS, r.nundercut, r.nconcave);
    lua_setfield(L, -2, "note");
  }
  setnum(L, "max_lift", r.max_lift);
  setnum(L, "max_lift_at", r.max_lift_at);
  if (flat) {
    setnum(L, "face_width", r.face_width);
    setnum(L, "face_min", r.face_min);
    setnum(L, "face_max", r.face_max);
  }
  static const char *const what[] = {"lift", "velocity", "acceleration"};
  lua_createtable(L, r.njump, 0);
  int infinite_jerk = 0;
  for (int i = 0; i < r.njump; i++) {
    lua_createtable(L, 0, 4);
    setnum(L, "angle", r.jump[i].angle);
    lua_pushstring(L, what[r.jump[i].order]);
    lua_setfield(L, -2, "what");
    setnum(L, "left", r.jump[i].left);
    setnum(L, "right", r.jump[i].right);
    lua_rawseti(L, -2, i + 1);
    if (r.jump[i].order <= 2) infinite_jerk = 1;
  }
  lua_setfield(L, -2, "jumps");
  lua_pushboolean(L, infinite_jerk);
  lua_setfield(L, -2, "infinite_jerk");
  if (nramp > 0) {
    push_ramps(L, rr, nramp, lash, speed);
    lua_setfield(L, -2, "ramps");
  }
  if (lash > 0.0) setnum(L, "lash", lash);
  if (speed > 0.0) setnum(L, "speed", speed);
  return 1;
}

/* cam:timing{check = c}: where the lift rises through and falls back through
 * the check lift (m), in cam angles (rad); the Lua side adds crank angles. */
static int cam_timing(lua_State *L) {
  static const char *const keys[] = {"check", "crank", "tdc", NULL};
  double check = 0.0;
  if (!lua_isnoneornil(L, 2)) {
    if (!lua_istable(L, 2))
      return cdL_error(L, "cam:timing", "takes an option table {check = 1*mm} (got %s)", luaL_typename(L, 2));
    cdL_check_keys(L, 2, "cam:timing", "", keys);
    check = cdL_opt_number(L, 2, "cam:timing", "check", 0.0, 0);
  }
  const cd_cam *cam = cdL_checkcam(L, 1);
  cd_timing t;
  cd_error err;
  if (cd_cam_timing(cam, check, &t, &err)) return cdL_error(L, "cam:timing", "%s", err.msg);
  lua_createtable(L, 0, 10);
  setnum(L, "check", t.check);
  setnum(L, "open", t.open);
  setnum(L, "close", t.close);
  setnum(L, "duration", t.duration);
  setnum(L, "centre", t.centre);
  setnum(L, "max_lift", t.max_lift);
  setnum(L, "max_lift_at", t.max_lift_at);
  setnum(L, "open_velocity", t.open_slope);
  setnum(L, "close_velocity", t.close_slope);
  return 1;
}

/* Everything is read from the kernel before the first allocation, or after
 * the last one (an allocation may run a finalizer that closes the cam). */
static int cam_info(lua_State *L) {
  const cd_cam *cam = cdL_checkcam(L, 1);
  static const char *const kinds[] = {"eccentric", "segments", "spline"};
  static const char *const fkinds[] = {"knife", "roller", "flat", "oscillating"};
  cd_follower fc = *cd_cam_follower(cam);
  const cd_follower *f = &fc;
  cd_cam_kind kind = cd_cam_kind_of(cam);
  double rb = cd_cam_base_radius(cam), lift = cd_cam_max_lift(cam), R = 0, e = 0;
  double angle0 = f->kind == CD_FOLLOWER_OSCILLATING ? cd_cam_arm_angle0(cam) : 0.0;
  if (kind == CD_CAM_ECCENTRIC) cd_cam_eccentric_params(cam, &R, &e);
  int nseg = kind == CD_CAM_SEGMENTS ? cd_cam_segment_count(cam) : 0;
  int points = kind == CD_CAM_SPLINE ? cd_cam_spline_points(cam) : 0;
  lua_newtable(L);
  lua_pushstring(L, kinds[kind]);
  lua_setfield(L, -2, "kind");
  setnum(L, "base_radius", rb);
  setnum(L, "max_lift", lift);
  lua_newtable(L);
  lua_pushstring(L, fkinds[f->kind]);
  lua_setfield(L, -2, "kind");
  if (f->kind == CD_FOLLOWER_ROLLER || f->kind == CD_FOLLOWER_OSCILLATING) setnum(L, "radius", f->radius);
  if (f->kind == CD_FOLLOWER_KNIFE || f->kind == CD_FOLLOWER_ROLLER) setnum(L, "offset", f->offset);
  if (f->kind == CD_FOLLOWER_OSCILLATING) {
    setnum(L, "arm", f->arm);
    setnum(L, "angle0", angle0);
    lua_createtable(L, 2, 0);
    lua_pushnumber(L, f->pivot_x);
    lua_rawseti(L, -2, 1);
    lua_pushnumber(L, f->pivot_y);
    lua_rawseti(L, -2, 2);
    lua_setfield(L, -2, "pivot");
  }
  lua_setfield(L, -2, "follower");
  if (kind == CD_CAM_ECCENTRIC) {
    setnum(L, "radius", R);
    setnum(L, "eccentricity", e);
  } else if (kind == CD_CAM_SEGMENTS) {
    static const char *const sk[] = {"rise", "dwell", "return", "ramp"};
    lua_createtable(L, nseg, 0);
    for (int i = 0; i < nseg; i++) {
      cd_segment sc = *cd_cam_segment(cdL_checkcam(L, 1), i);   /* after each allocation */
      const cd_segment *s = &sc;
      lua_newtable(L);
      lua_pushstring(L, sk[s->kind]);
      lua_setfield(L, -2, "kind");
      setnum(L, "start", s->start);
      setnum(L, "beta", s->beta);
      setnum(L, "lift0", s->y0);
      setnum(L, "dlift", s->dy);
      if (s->kind == CD_SEG_RAMP) {
        lua_pushstring(L, cd_ramp_law_name(s->ramp_law));
        lua_setfield(L, -2, "law");
        lua_pushstring(L, s->dir > 0 ? "opening" : "closing");
        lua_setfield(L, -2, "ramp");
        setnum(L, "height", s->height);
        setnum(L, "velocity", s->velocity);
      } else if (s->kind != CD_SEG_DWELL) {
        lua_pushstring(L, s->law.name);
        lua_setfield(L, -2, "law");
      }
      lua_rawseti(L, -2, i + 1);
    }
    lua_setfield(L, -2, "segments");
  } else {
    lua_pushinteger(L, points);
    lua_setfield(L, -2, "points");
  }
  return 1;
}

static int cam_params(lua_State *L) {
  cdL_checkcam(L, 1);
  lua_getiuservalue(L, 1, 1);
  cdL_push_copy(L, -1, "the cam's options");   /* a fresh copy: a cam is immutable */
  return 1;
}

/* __gc and __close: trains built on the cam borrow it, so it is freed when
 * the last of them is (cdL_handle_close). */
static int cam_gc(lua_State *L) {
  cdL_handle_close(luaL_checkudata(L, 1, CD_CAM_MT));
  return 0;
}

static int cam_tostring(lua_State *L) {
  cdL_handle *c = luaL_checkudata(L, 1, CD_CAM_MT);
  if (c->closed || !c->obj) lua_pushliteral(L, "cam (closed)");
  else lua_pushfstring(L, "cam %p", c->obj);
  return 1;
}

void cdL_open_cam(lua_State *L, int camdyn) {
  static const luaL_Reg methods[] = {
    {"eval", cam_eval}, {"pressure_angle", cam_pressure_angle},
    {"curvature_radius", cam_curvature_radius}, {"surface", cam_surface},
    {"write_profile", cam_write_profile}, {"check", cam_check}, {"info", cam_info},
    {"params", cam_params}, {"timing", cam_timing}, {NULL, NULL}
  };
  static const luaL_Reg meta[] = {
    {"__gc", cam_gc}, {"__close", cam_gc}, {"__tostring", cam_tostring}, {NULL, NULL}
  };
  static const luaL_Reg ctors[] = {
    {"eccentric", l_eccentric}, {"segments", l_segments}, {"table", l_table}, {"fn", l_fn}, {NULL, NULL}
  };
  cdL_new_type(L, CD_CAM_MT, methods, meta);
  cdL_handle_type(L, CD_CAM_MT);
  lua_newtable(L);
  luaL_setfuncs(L, ctors, 0);
  lua_setfield(L, camdyn, "cam");
  cdL_open_optimize(L);   /* the design side's internals (l_design.h) */
  lua_pushcfunction(L, l_read_table);
  cdL_set_internal(L, "read_table");
}
