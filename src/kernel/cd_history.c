/* cd_history.c — storage, interpolation and queries of any model's history. */
#include "cd_history.h"

#include "cd_alloc.h"
#include "cd_util.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { MAXDIM = 512, MAXCH = 256 };

struct cd_history {
  const cd_model *model;
  const cd_model_type *type;
  cd_run_def run;
  int dim, nq, naux;
  int disc0, ndisc;      /* the model's discrete part y[disc0 .. disc0 + ndisc - 1] */
  int exact;             /* the model gives the state at any t: only t is stored */
  int rec;               /* doubles a point: t, y, rates of nq..dim-1, aux */
  size_t n, cap;
  double *data;
  double widest;         /* the widest gap between neighbouring points, s (search_grid) */
  size_t nevent, evcap;
  cd_event_record *ev;
  /* the engine's interpolant of each step, when the run gave it: what the
     history reads between points (cd_history_append_piece) */
  size_t npiece, pcap;
  double *piece;         /* a piece: ta, h, tb, then 6 coefficients a component */
  cd_history_stats stats;
};

/* ------------------------------------------------------------ building */

/* A size for a message: "16.7 GB", "1.31 MB", "850 kB". */
static const char *bytes_text(double b, char buf[32]) {
  if (b >= 1e9) snprintf(buf, 32, "%.3g GB", b / 1e9);
  else if (b >= 1e6) snprintf(buf, 32, "%.3g MB", b / 1e6);
  else snprintf(buf, 32, "%.3g kB", b / 1e3);
  return buf;
}

cd_history *cd_history_new(const cd_model *m, const cd_run_def *r, size_t hint, cd_error *err) {
  cd_history *h = cd_calloc(1, sizeof *h);
  if (!h) {
    cd_fail(err, CD_ENOMEM, "out of memory for a history");
    return NULL;
  }
  h->model = m;
  h->type = m->type;
  h->run = *r;
  h->exact = m->type->layout(m, r, &h->dim, &h->nq, &h->naux) == 1;
  if (h->dim < 0 || h->dim > MAXDIM || h->nq < 0 || 2 * h->nq > h->dim || h->naux < 0 || h->naux > 16 ||
      h->type->nchannel > MAXCH) {
    cd_free(h);
    cd_fail(err, CD_EINVAL, "a model with an impossible state layout");
    return NULL;
  }
  if (!h->exact && m->type->discrete) m->type->discrete(m, r, &h->disc0, &h->ndisc);
  if (h->ndisc < 0 || (h->ndisc > 0 && (h->disc0 < 2 * h->nq || h->disc0 + h->ndisc > h->dim))) {
    cd_free(h);
    cd_fail(err, CD_EINVAL, "a model whose discrete states overlap its motion or leave its state");
    return NULL;
  }
  h->rec = h->exact ? 1 : 1 + h->dim + h->naux;
  if (hint > 0) {
    double bytes = (double)hint * (double)h->rec * (double)sizeof(double);
    if (r->max_bytes > 0 && bytes > (double)r->max_bytes) {
      size_t per = (size_t)h->rec * sizeof(double), step_bytes = (3 + 6 * (size_t)h->dim) * sizeof(double);
      char a[32], b[32];
      cd_free(h);
      cd_fail(err, CD_ELIMIT,
              "the run's samples would take %s (%zu samples of %zu bytes), more than max_bytes = %s: use a larger "
              "step (step_angle), a shorter run, or raise max_bytes above %.0f (each integrator step keeps %zu "
              "bytes more)", bytes_text(bytes, a), hint, per, bytes_text((double)r->max_bytes, b), bytes,
              step_bytes);
      return NULL;
    }
    if (hint > SIZE_MAX / sizeof(double) / (size_t)h->rec) {
      cd_free(h);
      cd_fail(err, CD_ELIMIT, "a history of %zu samples does not fit in memory", hint);
      return NULL;
    }
    h->data = cd_malloc(sizeof(double) * (size_t)h->rec * hint);
    if (!h->data) {
      cd_free(h);
      cd_fail(err, CD_ENOMEM, "out of memory for %zu samples", hint);
      return NULL;
    }
    h->cap = hint;
  }
  return h;
}

void cd_history_destroy(cd_history *h) {
  if (!h) return;
  cd_free(h->piece);
  cd_free(h->data);
  cd_free(h->ev);
  cd_free(h);
}

/* Would `more` bytes take the history past its run's max_bytes? */
static int over_bytes(const cd_history *h, size_t more) {
  size_t lim = h->run.max_bytes;
  if (lim == 0) return 0;
  double now = (double)sizeof(double) * ((double)h->rec * (double)h->cap + (double)(3 + 6 * (size_t)h->dim) * (double)h->pcap);
  return now + (double)more > (double)lim;
}

/* The point's values into the next slot (there is room). A few values a
 * point (the rigid model: 2): copies of a constant size compile to plain
 * moves, not a call to memcpy. */
static void store(cd_history *h, double t, const double *y, const double *aux) {
  double *p = h->data + h->n * (size_t)h->rec;
  if (h->n > 0 && t - p[-h->rec] > h->widest) h->widest = t - p[-h->rec];
  p[0] = t;
  if (!h->exact) {
    int dim = h->dim, naux = h->naux;
    switch (dim) {
      case 2: memcpy(p + 1, y, 2 * sizeof(double)); break;
      case 4: memcpy(p + 1, y, 4 * sizeof(double)); break;
      default: memcpy(p + 1, y, sizeof(double) * (size_t)dim);
    }
    /* (a loop: a caller's one aux value, inlined, made GCC warn of a
       memcpy of several from it on a path that never runs) */
    for (int k = 0; k < naux; k++) p[1 + dim + k] = aux[k];
  }
  h->n++;
}

/* Room for more points, then the point: apart from the common case, so that
 * appending (once a sample) stays a short leaf function. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static int grow_and_store(cd_history *h, double t, const double *y, const double *aux) {
  size_t cap = h->cap ? 2 * h->cap : 64;
  if (cap < h->cap || cap > SIZE_MAX / sizeof(double) / (size_t)h->rec) return CD_ELIMIT;
  if (over_bytes(h, sizeof(double) * (size_t)h->rec * (cap - h->cap))) {
    /* the room left, if any point fits */
    cap = h->cap + 1;
    if (over_bytes(h, sizeof(double) * (size_t)h->rec)) return CD_ELIMIT;
  }
  double *d = cd_realloc(h->data, sizeof(double) * (size_t)h->rec * cap);
  if (!d) return CD_ENOMEM;
  h->data = d;
  h->cap = cap;
  store(h, t, y, aux);
  return CD_OK;
}

int cd_history_append(cd_history *h, double t, const double *y, const double *aux) {
  if (h->n == h->cap) return grow_and_store(h, t, y, aux);
  store(h, t, y, aux);
  return CD_OK;
}

int cd_history_append_points(cd_history *h, size_t n, const double *t, const double *y, const double *aux) {
  int dim = h->dim, naux = h->naux;
  if (h->exact || naux > 0 || h->cap - h->n < n) {
    for (size_t j = 0; j < n; j++) {
      const double *yj = y + j * (size_t)dim, *aj = aux ? aux + j * (size_t)naux : NULL;
      int st = h->n == h->cap ? grow_and_store(h, t[j], yj, aj) : (store(h, t[j], yj, aj), CD_OK);
      if (st) return st;
    }
    return CD_OK;
  }
  /* the common case, room for all and the state alone: one pass of stores */
  double *p = h->data + h->n * (size_t)h->rec;
  size_t rec = (size_t)h->rec;
  double prev = h->n > 0 ? p[-h->rec] : t[0], widest = h->widest;
  for (size_t j = 0; j < n; j++, p += rec, y += dim) {
    p[0] = t[j];
    for (int k = 0; k < dim; k++) p[1 + k] = y[k];
    if (t[j] - prev > widest) widest = t[j] - prev;
    prev = t[j];
  }
  h->widest = widest;
  h->n += n;
  return CD_OK;
}

/* Doubles a piece takes. */
static size_t piece_rec(const cd_history *h) { return 3 + 6 * (size_t)h->dim; }

int cd_history_append_piece(cd_history *h, double ta, double hstep, double tb, const double *coef) {
  if (h->exact) return CD_OK;
  if (!(tb > ta)) return CD_OK;   /* an event at the step's start: nothing of it is kept */
  size_t rec = piece_rec(h);
  if (h->npiece == h->pcap) {
    size_t cap = h->pcap ? 2 * h->pcap : 64;
    if (cap > SIZE_MAX / sizeof(double) / rec) return CD_ELIMIT;
    if (over_bytes(h, sizeof(double) * rec * (cap - h->pcap))) {
      cap = h->pcap + 1;
      if (over_bytes(h, sizeof(double) * rec)) return CD_ELIMIT;
    }
    double *d = cd_realloc(h->piece, sizeof(double) * rec * cap);
    if (!d) return CD_ENOMEM;
    h->piece = d;
    h->pcap = cap;
  }
  double *p = h->piece + h->npiece * rec;
  p[0] = ta;
  p[1] = hstep;
  p[2] = tb;
  memcpy(p + 3, coef, sizeof(double) * 6 * (size_t)h->dim);
  h->npiece++;
  return CD_OK;
}

int cd_history_piece_sink(double ta, double hstep, double tb, const double *coef, void *history) {
  return cd_history_append_piece(history, ta, hstep, tb, coef);
}

int cd_history_add_event(cd_history *h, const cd_event_record *e) {
  if (h->nevent == h->evcap) {
    size_t cap = h->evcap ? 2 * h->evcap : 16;
    cd_event_record *v = cd_realloc(h->ev, sizeof *v * cap);
    if (!v) return CD_ENOMEM;
    h->ev = v;
    h->evcap = cap;
  }
  h->ev[h->nevent++] = *e;
  return CD_OK;
}

void cd_history_set_stats(cd_history *h, const cd_history_stats *s) { h->stats = *s; }

/* ------------------------------------------------------------ access */

size_t cd_history_size(const cd_history *h) { return h->n; }
size_t cd_history_bytes(const cd_history *h) {
  return sizeof *h + sizeof(double) * ((size_t)h->rec * h->n + piece_rec(h) * h->npiece) +
         sizeof(cd_event_record) * h->nevent;
}
const cd_model *cd_history_model(const cd_history *h) { return h->model; }
const cd_model_type *cd_history_type(const cd_history *h) { return h->type; }
const cd_run_def *cd_history_run_def(const cd_history *h) { return &h->run; }
double cd_history_t0(const cd_history *h) { return h->data[0]; }
double cd_history_t1(const cd_history *h) { return h->data[(h->n - 1) * (size_t)h->rec]; }
const cd_history_stats *cd_history_stats_of(const cd_history *h) { return &h->stats; }
int cd_history_dim(const cd_history *h) { return h->dim; }
int cd_history_nchannel(const cd_history *h) { return h->type->nchannel; }
const char *cd_history_channel_name(const cd_history *h, int ch) {
  return ch >= 0 && ch < h->type->nchannel ? h->type->channel_name[ch] : NULL;
}
const char *cd_history_channel_unit(const cd_history *h, int ch) {
  return ch >= 0 && ch < h->type->nchannel ? h->type->channel_unit[ch] : NULL;
}
int cd_history_channel(const cd_history *h, const char *name) { return cd_model_channel(h->type, name); }
size_t cd_history_event_count(const cd_history *h) { return h->nevent; }
const cd_event_record *cd_history_event(const cd_history *h, size_t i) { return i < h->nevent ? &h->ev[i] : NULL; }
const cd_event_record *cd_history_find_event(const cd_history *h, int kind, double t) {
  for (size_t i = 0; i < h->nevent; i++)
    if (h->ev[i].kind == kind && h->ev[i].t >= t) return &h->ev[i];
  return NULL;
}

static double tpt(const cd_history *h, size_t i) { return h->data[i * (size_t)h->rec]; }
double cd_history_time(const cd_history *h, size_t i) { return tpt(h, i); }

/* A state component's largest magnitude, read in place: a dynamic run's
 * scan step asks for its fastest speed on every search (a tight loop, not a
 * point copied out at a time). */
double cd_history_state_max_abs(const cd_history *h, int k) {
  if (h->exact || k < 0 || k >= h->dim) return 0.0;
  const double *p = h->data + 1 + k;
  size_t rec = (size_t)h->rec;
  double w = 0.0;
  for (size_t i = 0; i < h->n; i++, p += rec)
    if (fabs(*p) > w) w = fabs(*p);
  return w;
}

void cd_history_point(const cd_history *h, size_t i, double *t, double *y, double *aux) {
  const double *p = h->data + i * (size_t)h->rec;
  *t = p[0];
  if (h->exact) {
    h->type->exact(h, p[0], y, aux);
    return;
  }
  memcpy(y, p + 1, sizeof(double) * h->dim);
  if (h->naux && aux) memcpy(aux, p + 1 + h->dim, sizeof(double) * h->naux);
}

/* The index i with t_i <= t < t_{i+1} (the later side of an event's pair of
 * points), clamped so that i + 1 is a point. */
static size_t locate(const cd_history *h, double t) {
  if (h->n < 2) return 0;
  size_t lo = 0, hi = h->n - 1;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (tpt(h, mid) <= t) lo = mid; else hi = mid;
  }
  if (lo + 1 < h->n - 1 && tpt(h, lo + 1) <= t) lo++;
  return lo;
}

/* The rates' own rates f' at a point (y, f there), for the interpolation
 * of the components whose rates are not states: the velocities (f' their
 * jerks), energies. By a central difference along the motion, g(s) = f(t + s,
 * y + s f), g'(0) = f' exactly, at a spacing of a thousandth of the interval
 * the point bounds: the difference's truncation error is a millionth of f''s
 * size and its rounding enters the interpolant times the interval's square,
 * so both stay far below the integration's own. Positions take their exact
 * f' = the acceleration, f[nq + k]. The model's discrete part, held at the
 * point's, keeps the rates on the side the point belongs to. */
static void rates_rate(const cd_history *h, double t, const double *y, const double *f, const double *x, double e,
                       double *fp) {
  double yp[MAXDIM], ym[MAXDIM], fpl[MAXDIM], fmi[MAXDIM];
  int nq = h->nq, dim = h->dim;
  for (int k = 0; k < dim; k++) {
    yp[k] = y[k] + e * f[k];
    ym[k] = y[k] - e * f[k];
  }
  double tp = t + e, tm = t - e, d = tp - tm;   /* the increments t really took */
  h->type->rates(h, tp, yp, x, fpl);
  h->type->rates(h, tm, ym, x, fmi);
  for (int k = 0; k < nq; k++) fp[k] = f[nq + k];
  for (int k = nq; k < dim; k++) fp[k] = d > 0.0 ? (fpl[k] - fmi[k]) / d : 0.0;
}

/* The state at t between two points a and b (ta < t < tb) from their states
 * y, rates f (the model's), rates' rates p (rates_rate) and aux values x:
 * the quintic Hermite polynomial through value, rate and rate's rate at both
 * ends for every component (positions: position, velocity, acceleration;
 * velocities: velocity, acceleration, jerk), except the discrete part
 * (cd_model_type.discrete), a's, never interpolated: it changes only at
 * events, and every event that switched the model is a pair of points. Aux
 * values: linear. */
static void between(const cd_history *h, double ta, const double *ya, const double *fa, const double *pa,
                    const double *xa, double tb, const double *yb, const double *fb, const double *pb,
                    const double *xb, double t, double *y, double *aux) {
  double dt = tb - ta, u = (t - ta) / dt;
  double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  /* the basis: H5 (H0 = 1 - H5) values, H1, H4 rates, H2, H3 rates' rates */
  double H1 = u - 6 * u3 + 8 * u4 - 3 * u5;
  double H2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5), H3 = 0.5 * (u3 - 2 * u4 + u5);
  double H4 = -4 * u3 + 7 * u4 - 3 * u5, H5 = 10 * u3 - 15 * u4 + 6 * u5;
  double dt2 = dt * dt;
  int d0 = h->disc0, d1 = h->disc0 + h->ndisc;
  for (int k = 0; k < h->dim; k++) {
    if (k >= d0 && k < d1) {
      y[k] = ya[k];
      continue;
    }
    y[k] = ya[k] + H5 * (yb[k] - ya[k]) + (H1 * fa[k] + H4 * fb[k]) * dt + (H2 * pa[k] + H3 * pb[k]) * dt2;
  }
  for (int k = 0; k < h->naux; k++) aux[k] = xa[k] + u * (xb[k] - xa[k]);
}

/* The state at t on the engine's pieces: the last piece starting at or
 * before t (at an event's instant, the one after it), as the engine read it.
 * Returns 0 when no piece covers t. */
static int piece_state(const cd_history *h, double t, double *y) {
  size_t rec = piece_rec(h), lo = 0, hi = h->npiece;
  if (hi == 0 || t < h->piece[0]) return 0;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (h->piece[mid * rec] <= t) lo = mid; else hi = mid;
  }
  const double *p = h->piece + lo * rec;
  if (t > p[2]) return 0;
  double u = (t - p[0]) / p[1];
  if (u < 0.0) u = 0.0;
  if (u > 1.0) u = 1.0;
  const double *c = p + 3;
  for (int k = 0; k < h->dim; k++, c += 6)
    y[k] = c[0] + u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * c[5]))));
  return 1;
}

/* The aux values at t: linear between the points either side. */
static void aux_between(const cd_history *h, double t, double *aux) {
  size_t i = locate(h, t);
  const double *a = h->data + i * (size_t)h->rec;
  if (i + 1 >= h->n) {
    memcpy(aux, a + 1 + h->dim, sizeof(double) * h->naux);
    return;
  }
  const double *b = a + h->rec;
  double dt = b[0] - a[0], u = dt > 0 ? (t - a[0]) / dt : 1.0;
  if (u < 0) u = 0;
  if (u > 1) u = 1;
  for (int k = 0; k < h->naux; k++) aux[k] = a[1 + h->dim + k] + u * (b[1 + h->dim + k] - a[1 + h->dim + k]);
}

/* The state at t: on the engine's pieces when the run kept them, otherwise
 * between the points either side of it (at an event's instant, the later
 * side), from their states and the model's rates. */
void cd_history_state(const cd_history *h, double t, double *y, double *aux) {
  if (h->exact) {
    h->type->exact(h, t, y, aux);
    return;
  }
  if (piece_state(h, t, y)) {
    if (h->naux) aux_between(h, t, aux);
    return;
  }
  size_t i = locate(h, t);
  double ta, tb;
  double ya[MAXDIM], fa[MAXDIM], pa[MAXDIM], yb[MAXDIM], fb[MAXDIM], pb[MAXDIM], xa[16], xb[16];
  cd_history_point(h, i, &ta, ya, xa);
  if (h->n < 2 || i + 1 >= h->n) {
    memcpy(y, ya, sizeof(double) * h->dim);
    if (h->naux) memcpy(aux, xa, sizeof(double) * h->naux);
    return;
  }
  cd_history_point(h, i + 1, &tb, yb, xb);
  double dt = tb - ta;
  double u = dt > 0 ? (t - ta) / dt : 1.0;
  if (!(u > 0.0 && u < 1.0)) {
    memcpy(y, u <= 0.0 ? ya : yb, sizeof(double) * h->dim);
    if (h->naux) memcpy(aux, u <= 0.0 ? xa : xb, sizeof(double) * h->naux);
    return;
  }
  h->type->rates(h, ta, ya, xa, fa);
  h->type->rates(h, tb, yb, xb, fb);
  rates_rate(h, ta, ya, fa, xa, 1e-3 * dt, pa);
  rates_rate(h, tb, yb, fb, xb, 1e-3 * dt, pb);
  between(h, ta, ya, fa, pa, xa, tb, yb, fb, pb, xb, t, y, aux);
}

/* ------------------------------------------------------------ channels */

void cd_history_sample(const cd_history *h, size_t i, double *out) {
  double t, y[MAXDIM], aux[16];
  cd_history_point(h, i, &t, y, aux);
  h->type->channels(h, t, y, aux, -1, out);
}

double cd_history_sample_channel(const cd_history *h, size_t i, int ch) {
  double t, y[MAXDIM], aux[16], out[MAXCH];
  cd_history_point(h, i, &t, y, aux);
  h->type->channels(h, t, y, aux, ch, out);
  return out[ch];
}

void cd_history_sample_set(const cd_history *h, size_t i, const int *ch, int n, double *values) {
  double t, y[MAXDIM], aux[16];
  cd_history_point(h, i, &t, y, aux);
  if (h->type->channel_set) {
    h->type->channel_set(h, t, y, aux, ch, n, values);
    return;
  }
  double out[MAXCH];
  h->type->channels(h, t, y, aux, -1, out);
  for (int k = 0; k < n; k++) values[k] = out[ch[k]];
}

/* States a block of at most this many values at a time (dim values each). */
enum { STATE_VALUES = 4096 };

void cd_history_sample_block(const cd_history *h, size_t i0, size_t n, const int *ch, int nch, double *values) {
  size_t chunk = CD_STATE_BLOCK;
  if ((size_t)h->dim * chunk > STATE_VALUES) chunk = STATE_VALUES / (size_t)h->dim;
  if ((size_t)h->naux * chunk > STATE_VALUES) chunk = STATE_VALUES / (size_t)h->naux;
  if (!h->type->channel_states || chunk < 1) {
    double v[MAXCH];
    for (size_t j = 0; j < n; j++) {
      cd_history_sample_set(h, i0 + j, ch, nch, v);
      for (int k = 0; k < nch; k++) values[(size_t)k * n + j] = v[k];
    }
    return;
  }
  double t[CD_STATE_BLOCK], y[STATE_VALUES], aux[STATE_VALUES];
  for (size_t a = 0; a < n; a += chunk) {
    size_t m = n - a < chunk ? n - a : chunk;
    cd_history_points(h, i0 + a, m, t, y, h->naux ? aux : NULL);
    h->type->channel_states(h, m, t, y, h->naux ? aux : NULL, ch, nch, values + a, n);
  }
}

void cd_history_points(const cd_history *h, size_t i0, size_t n, double *t, double *y, double *aux) {
  int dim = h->dim, naux = h->naux, rec = h->rec;
  const double *p = h->data + i0 * (size_t)rec;
  for (size_t j = 0; j < n; j++, p += rec) {
    t[j] = p[0];
    if (h->exact) {
      h->type->exact(h, p[0], y + j * (size_t)dim, aux ? aux + j * (size_t)naux : NULL);
      continue;
    }
    for (int k = 0; k < dim; k++) y[j * (size_t)dim + (size_t)k] = p[1 + k];
    if (aux)
      for (int k = 0; k < naux; k++) aux[j * (size_t)naux + (size_t)k] = p[1 + dim + k];
  }
}

static size_t search_grid(const cd_history *h, double *fine);

int cd_history_is_exact(const cd_history *h) {
  if (h->exact) return h->type->scan_step != NULL;
  double fine;
  search_grid(h, &fine);
  return fine > 0.0;
}

static void channels_at(const cd_history *h, double t, int want, double *out) {
  double y[MAXDIM], aux[16];
  cd_history_state(h, t, y, aux);
  h->type->channels(h, t, y, aux, want, out);
}

/* A few rounding errors of x: how far past an end a value computed from it
 * (t0 + (t1 - t0) k / n, 2 pi n / speed ...) may land. */
static double ulps(double x) { return 8.0 * DBL_EPSILON * fabs(x); }

int cd_history_at(const cd_history *h, double t, double *out, cd_error *err) {
  double t0 = cd_history_t0(h), t1 = cd_history_t1(h);
  double slack = ulps(fmax(fabs(t0), fabs(t1)));
  if (!(t >= t0 - slack && t <= t1 + slack))
    return cd_fail(err, CD_EINVAL, "t must be within the history's [%.17g, %.17g] s (got %.17g)", t0, t1, t);
  channels_at(h, fmin(fmax(t, t0), t1), -1, out);
  return CD_OK;
}

typedef struct { const cd_history *h; double phi; int ch; int sign; } hctx;

static double channel_fn(double t, void *c) {
  const hctx *x = c;
  double out[MAXCH];
  channels_at(x->h, t, x->ch, out);
  return -x->sign * out[x->ch];
}

static double phi_minus(double t, void *c) {
  const hctx *x = c;
  double out[MAXCH];
  channels_at(x->h, t, x->ch, out);
  return out[x->ch] - x->phi;
}

int cd_history_at_angle(const cd_history *h, double phi, double *out, cd_error *err) {
  if (!isfinite(phi)) return cd_fail(err, CD_EINVAL, "phi must be finite (got %g)", phi);
  int ch = cd_model_channel(h->type, "phi");
  if (ch < 0) return cd_fail(err, CD_EINVAL, "this history has no cam angle");
  double prev = 0, lo = HUGE_VAL, hi = -HUGE_VAL;
  for (size_t i = 0; i < h->n; i++) {
    double v = cd_history_sample_channel(h, i, ch);
    double a = v - phi;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
    if (a == 0.0) {
      cd_history_sample(h, i, out);
      return CD_OK;
    }
    if (i > 0 && (prev < 0) != (a < 0)) {
      hctx c = {h, phi, ch, 0};
      double t = tpt(h, i);   /* (no root in the bracket: the sample past the angle) */
      cd_find_root(phi_minus, &c, tpt(h, i - 1), tpt(h, i), &t);
      channels_at(h, t, -1, out);
      return CD_OK;
    }
    prev = a;
  }
  /* an end a few rounding errors away (2 pi n at the end of n revolutions
     lands an ulp past phi0 + speed t_end): that end */
  double slack = ulps(fmax(fabs(lo), fabs(hi)));
  if (h->n > 0 && fabs(phi - lo) <= slack) {
    for (size_t i = 0; i < h->n; i++)
      if (cd_history_sample_channel(h, i, ch) == lo) {
        cd_history_sample(h, i, out);
        return CD_OK;
      }
  }
  if (h->n > 0 && fabs(phi - hi) <= slack) {
    for (size_t i = 0; i < h->n; i++)
      if (cd_history_sample_channel(h, i, ch) == hi) {
        cd_history_sample(h, i, out);
        return CD_OK;
      }
  }
  return cd_fail(err, CD_ENOTFOUND, "the cam angle never reaches %.17g rad in this history (%.17g ... %.17g rad)",
                 phi, lo, hi);
}

/* The grid extremes are searched on: the points, or for exact histories a
 * grid fine enough for every feature of the motion (*fine > 0: t0 + i fine,
 * the last one t1). Returns its size. */
static size_t search_grid(const cd_history *h, double *fine) {
  double t0 = cd_history_t0(h), t1 = cd_history_t1(h);
  *fine = 0.0;
  if (!h->type->scan_step || !(h->exact || h->npiece)) return h->n;
  double s = h->type->scan_step(h);
  /* an exact history: the grid, or its points' spacing where that is finer
     (the grid is evaluated a block at a time, and over one period) */
  if (h->exact && h->n > 1 && s > 0 && (t1 - t0) / (double)(h->n - 1) < s) s = (t1 - t0) / (double)(h->n - 1);
  if (!(s > 0 && (t1 - t0) / s >= (double)h->n - 1 && (t1 - t0) / s < 1e8)) return h->n;
  if (!h->exact) {
    /* an integrated run's points do for any spacing up to four scan steps
       (a quarter of the cam's shortest feature); coarser ones, the grid */
    if (!(h->widest > 4.0 * s * (1.0 + 1e-9))) return h->n;
  }
  *fine = s;
  return (size_t)ceil((t1 - t0) / s) + 1;
}

static double grid_t(const cd_history *h, double fine, size_t i, size_t ngrid) {
  if (fine <= 0) return tpt(h, i);
  return i + 1 == ngrid ? cd_history_t1(h) : cd_history_t0(h) + (double)i * fine;
}

/* The best grid point (value best = sign * channel at tb, its neighbours ta
 * and tc) polished by Brent's method between the neighbours. */
static void extreme_finish(const cd_history *h, int ch, int sign, double best, double ta, double tb, double tc,
                           double *value, double *t) {
  *value = sign * best;
  *t = tb;
  if (ch == 0 || !(ta < tb && tb < tc)) return;
  hctx c = {h, 0.0, ch, sign};
  double f;
  double x = cd_refine_min(channel_fn, &c, ta, tb, tc, &f);
  if (-f >= best) {
    *value = -sign * f;
    *t = x;
  }
}

/* The extreme over the search grid, then Brent's method between the best
 * grid point's neighbours. */
static int extremes_on_blocks(const cd_history *h, const int *ch, int nch, double *vmax, double *tmax, double *vmin,
                              double *tmin);

void cd_history_extreme(const cd_history *h, int ch, int sign, double *value, double *t) {
  double vmax, tmax, vmin, tmin;
  if (extremes_on_blocks(h, &ch, 1, &vmax, &tmax, &vmin, &tmin)) {
    *value = sign > 0 ? vmax : vmin;
    *t = sign > 0 ? tmax : tmin;
    return;
  }
  double out[MAXCH], best = -HUGE_VAL, fine;
  double tb = cd_history_t0(h), ta = tb, tc = tb;
  size_t ngrid = search_grid(h, &fine);
  double prev_t = tb;
  for (size_t i = 0; i < ngrid; i++) {
    double ti = grid_t(h, fine, i, ngrid), v;
    if (fine > 0) {
      channels_at(h, ti, ch, out);
      v = sign * out[ch];
    } else {
      v = sign * cd_history_sample_channel(h, i, ch);
    }
    if (v != v) {
      *value = NAN;
      *t = ti;
      return;
    }
    if (v > best) {
      best = v;
      tb = ti;
      ta = prev_t;
      tc = i + 1 < ngrid ? grid_t(h, fine, i + 1, ngrid) : ti;
    }
    prev_t = ti;
  }
  extreme_finish(h, ch, sign, best, ta, tb, tc, value, t);
}

void cd_history_extremes(const cd_history *h, const int *ch, int nch, double *vmax, double *tmax, double *vmin,
                         double *tmin) {
  if (extremes_on_blocks(h, ch, nch, vmax, tmax, vmin, tmin)) return;
  for (int k = 0; k < nch; k++) {
    cd_history_extreme(h, ch[k], +1, &vmax[k], &tmax[k]);
    cd_history_extreme(h, ch[k], -1, &vmin[k], &tmin[k]);
  }
}

/* The extremes of an exact history's channels on its fine grid, the model
 * evaluating a block of states at a time; over one period when every
 * channel asked repeats (a kinematic run of several revolutions). Returns 0
 * when this way does not apply (the caller searches channel by channel). */
static int extremes_on_blocks(const cd_history *h, const int *ch, int nch, double *vmax, double *tmax, double *vmin,
                              double *tmin) {
  double fine;
  size_t nfull = search_grid(h, &fine), ngrid = nfull;
  if (fine <= 0 || !h->exact || !h->type->channel_states || nch > 64 || (size_t)h->dim * CD_STATE_BLOCK > STATE_VALUES ||
      (size_t)h->naux * CD_STATE_BLOCK > STATE_VALUES)
    return 0;
  /* one period (and the grid points either side of its end) holds every
     extreme, when every channel asked repeats */
  double period = 0.0;
  for (int k = 0; k < nch && h->type->scan_period; k++) {
    double p = h->type->scan_period(h, ch[k]);
    if (!(p > 0.0)) {
      period = 0.0;
      break;
    }
    period = fmax(period, p);
  }
  if (period > 0.0 && cd_history_t1(h) - cd_history_t0(h) > period) {
    double per = ceil(period / fine) + 2.0;
    if (per < (double)ngrid) ngrid = (size_t)per;
  }
  /* the fine grid of an exact history, a block of states at a time */
  double hi[64], lo[64], tah[64], tbh[64], tch[64], tal[64], tbl[64], tcl[64];
  int nan[64];
  double t0 = cd_history_t0(h);
  for (int k = 0; k < nch; k++) {
    hi[k] = lo[k] = -HUGE_VAL;
    tah[k] = tbh[k] = tch[k] = tal[k] = tbl[k] = tcl[k] = t0;
    nan[k] = 0;
  }
  double tg[CD_STATE_BLOCK + 1], y[STATE_VALUES], aux[STATE_VALUES];
  double *v = cd_malloc(sizeof(double) * CD_STATE_BLOCK * (size_t)nch);
  if (!v) return 0;
  double prev_t = t0;
  for (size_t i0 = 0; i0 < ngrid; i0 += CD_STATE_BLOCK) {
    size_t m = ngrid - i0 < CD_STATE_BLOCK ? ngrid - i0 : CD_STATE_BLOCK;
    for (size_t j = 0; j < m; j++) {
      tg[j] = grid_t(h, fine, i0 + j, nfull);
      h->type->exact(h, tg[j], y + j * (size_t)h->dim, h->naux ? aux + j * (size_t)h->naux : NULL);
    }
    tg[m] = i0 + m < ngrid ? grid_t(h, fine, i0 + m, nfull) : tg[m - 1];
    h->type->channel_states(h, m, tg, y, h->naux ? aux : NULL, ch, nch, v, m);
    for (int k = 0; k < nch; k++) {
      const double *x = v + (size_t)k * m;
      double pt = prev_t;
      for (size_t j = 0; j < m; j++) {
        double xv = x[j];
        if (xv != xv) nan[k] = 1;
        if (xv > hi[k]) { hi[k] = xv; tbh[k] = tg[j]; tah[k] = pt; tch[k] = tg[j + 1]; }
        if (-xv > lo[k]) { lo[k] = -xv; tbl[k] = tg[j]; tal[k] = pt; tcl[k] = tg[j + 1]; }
        pt = tg[j];
      }
    }
    prev_t = tg[m - 1];
  }
  cd_free(v);
  /* a NaN anywhere: the caller's channel-by-channel search says where */
  for (int k = 0; k < nch; k++)
    if (nan[k]) return 0;
  for (int k = 0; k < nch; k++) {
    extreme_finish(h, ch[k], +1, hi[k], tah[k], tbh[k], tch[k], &vmax[k], &tmax[k]);
    extreme_finish(h, ch[k], -1, lo[k], tal[k], tbl[k], tcl[k], &vmin[k], &tmin[k]);
  }
  return 1;
}

/* The extreme's polish evaluates the channel between three points many
 * times: their states and rates are read once. */
typedef struct polish_ctx {
  const cd_history *h;
  int ch, sign;
  double t[3], y[3][MAXDIM], f[3][MAXDIM], aux[3][16];
  double pa[2][MAXDIM], pb[2][MAXDIM];   /* the rates' rates at each interval's ends */
} polish_ctx;

static double polish_fn(double t, void *c) {
  polish_ctx *p = c;
  const cd_history *h = p->h;
  double y[MAXDIM], aux[16], out[MAXCH];
  int s = t <= p->t[1] ? 0 : 1;
  if (h->exact || h->npiece) cd_history_state(h, t, y, aux);
  else
    between(h, p->t[s], p->y[s], p->f[s], p->pa[s], p->aux[s], p->t[s + 1], p->y[s + 1], p->f[s + 1], p->pb[s],
            p->aux[s + 1], t, y, aux);
  h->type->channels(h, t, y, aux, p->ch, out);
  return -p->sign * out[p->ch];
}

void cd_history_polish(const cd_history *h, int ch, int sign, size_t i, double *value, double *t) {
  *value = cd_history_sample_channel(h, i, ch);
  *t = tpt(h, i);
  if (ch == 0 || i == 0 || i + 1 >= h->n) return;
  polish_ctx *p = cd_malloc(sizeof *p);
  if (!p) return;
  p->h = h;
  p->ch = ch;
  p->sign = sign;
  for (int k = 0; k < 3; k++) {
    cd_history_point(h, i - 1 + (size_t)k, &p->t[k], p->y[k], p->aux[k]);
    if (!h->exact) h->type->rates(h, p->t[k], p->y[k], p->aux[k], p->f[k]);
  }
  if (p->t[0] < p->t[1] && p->t[1] < p->t[2]) {
    /* as cd_history_state has them: the spacing is each interval's */
    for (int s = 0; s < 2 && !h->exact && !h->npiece; s++) {
      double e = 1e-3 * (p->t[s + 1] - p->t[s]);
      rates_rate(h, p->t[s], p->y[s], p->f[s], p->aux[s], e, p->pa[s]);
      rates_rate(h, p->t[s + 1], p->y[s + 1], p->f[s + 1], p->aux[s + 1], e, p->pb[s]);
    }
    double f;
    double x = cd_refine_min(polish_fn, p, p->t[0], p->t[1], p->t[2], &f);
    if (-f >= sign * *value) {
      *value = -sign * f;
      *t = x;
    }
  }
  cd_free(p);
}

void cd_history_extreme_in(const cd_history *h, int ch, int sign, double ta, double tb, double *value, double *t) {
  double out[MAXCH];
  channels_at(h, ta, ch, out);
  double best = sign * out[ch], tbest = ta;
  size_t ibest = (size_t)-1;
  channels_at(h, tb, ch, out);
  if (sign * out[ch] > best) { best = sign * out[ch]; tbest = tb; }
  for (size_t i = locate(h, ta); i < h->n && tpt(h, i) <= tb; i++) {
    if (tpt(h, i) < ta) continue;
    double v = sign * cd_history_sample_channel(h, i, ch);
    if (v > best) { best = v; tbest = tpt(h, i); ibest = i; }
  }
  *value = sign * best;
  *t = tbest;
  if (ibest != (size_t)-1) {
    double v, tt;
    cd_history_polish(h, ch, sign, ibest, &v, &tt);
    if (sign * v >= best && tt >= ta && tt <= tb) { *value = v; *t = tt; }
  }
}

cd_history *cd_history_slice(const cd_history *h, double t0, double t1, cd_error *err) {
  double a = cd_history_t0(h), b = cd_history_t1(h);
  if (!(t0 >= a && t1 <= b && t0 < t1)) {
    cd_fail(err, CD_EINVAL, "needs %g <= t0 < t1 <= %g s (got %g, %g)", a, b, t0, t1);
    return NULL;
  }
  cd_run_def r = h->run;
  cd_history *s = cd_history_new(h->model, &r, 64, err);
  if (!s) return NULL;
  double y[MAXDIM], aux[16], t;
  /* points closer to an end than this are that end: no near-duplicates */
  double span = t1 - t0, eps = 1e-9 * span;
  int st = CD_OK;
  cd_history_state(h, t0, y, aux);
  st = cd_history_append(s, t0, y, aux);
  for (size_t i = 0; i < h->n && st == CD_OK; i++) {
    t = tpt(h, i);
    if (!(t > t0 + eps && t < t1 - eps)) continue;
    cd_history_point(h, i, &t, y, aux);
    st = cd_history_append(s, t, y, aux);
  }
  if (st == CD_OK) {
    cd_history_state(h, t1, y, aux);
    st = cd_history_append(s, t1, y, aux);
  }
  for (size_t i = 0; i < h->nevent && st == CD_OK; i++)
    if (h->ev[i].t >= t0 && h->ev[i].t <= t1) st = cd_history_add_event(s, &h->ev[i]);
  /* the pieces that cover [t0, t1], whole (at t1, as in h, the one after an
     event there) */
  for (size_t i = 0; i < h->npiece && st == CD_OK; i++) {
    const double *p = h->piece + i * piece_rec(h);
    if (p[2] > t0 && p[0] <= t1) st = cd_history_append_piece(s, p[0], p[1], p[2], p + 3);
  }
  if (st) {
    cd_history_destroy(s);
    cd_fail(err, st, "out of memory for a slice");
    return NULL;
  }
  return s;
}
