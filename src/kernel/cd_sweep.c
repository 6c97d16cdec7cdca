/* cd_sweep.c — a thread pool for parameter studies. */
#include "cd_sweep.h"

#include "cd_alloc.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ------------------------------------------------------------- measures */

static const struct { const char *prefix; cd_measure_kind kind; } forms[] = {
  {"max:", CD_MEASURE_MAX}, {"min:", CD_MEASURE_MIN}, {"absmax:", CD_MEASURE_ABSMAX},
  {"mean:", CD_MEASURE_MEAN}, {"rms:", CD_MEASURE_RMS}, {"range:", CD_MEASURE_RANGE},
  {"final:", CD_MEASURE_FINAL},
};

const char *const *cd_measure_forms(void) {
  static const char *const names[] = {"max:", "min:", "absmax:", "mean:", "rms:", "range:", "final:", NULL};
  return names;
}

int cd_measure_parse(const char *name, const cd_model_type *type, cd_measure *m, cd_error *err) {
  m->channel = -1;
  m->type = type;
  for (int i = 0; i < type->nmeasure; i++)
    if (strcmp(name, type->measure[i].name) == 0) {
      m->kind = CD_MEASURE_NAMED;
      m->channel = i;
      return CD_OK;
    }
  for (size_t i = 0; i < sizeof forms / sizeof forms[0]; i++) {
    size_t n = strlen(forms[i].prefix);
    if (strncmp(name, forms[i].prefix, n) == 0) {
      int ch = cd_model_channel(type, name + n);
      if (ch < 0)
        return cd_fail(err, CD_EINVAL, "measure '%s' names an unknown channel '%s' (see h:channels())", name,
                       name + n);
      m->kind = forms[i].kind;
      m->channel = ch;
      return CD_OK;
    }
  }
  char own[200] = "";
  size_t len = 0;
  for (int i = 0; i < type->nmeasure && len + 2 < sizeof own; i++)
    len += (size_t)snprintf(own + len, sizeof own - len, ", %s", type->measure[i].name);
  return cd_fail(err, CD_EINVAL,
                 "unknown measure '%s' (known forms: max:<channel>, min:<channel>, absmax:<channel>, "
                 "mean:<channel>, rms:<channel>, range:<channel>, final:<channel>%s, or a Lua function of "
                 "the history)", name, own);
}

const char *cd_measure_unit(const cd_measure *m) {
  if (m->kind == CD_MEASURE_NAMED) return m->type->measure[m->channel].unit;
  return m->type->channel_unit[m->channel];
}

double cd_measure_eval(const cd_measure *m, const cd_history *h) {
  double t, v, v2;
  size_t n = cd_history_size(h);
  double out[256];
  switch (m->kind) {
    case CD_MEASURE_MAX: cd_history_extreme(h, m->channel, +1, &v, &t); return v;
    case CD_MEASURE_MIN: cd_history_extreme(h, m->channel, -1, &v, &t); return v;
    case CD_MEASURE_ABSMAX:
      cd_history_extreme(h, m->channel, +1, &v, &t);
      cd_history_extreme(h, m->channel, -1, &v2, &t);
      return fmax(fabs(v), fabs(v2));
    case CD_MEASURE_RANGE:
      cd_history_extreme(h, m->channel, +1, &v, &t);
      cd_history_extreme(h, m->channel, -1, &v2, &t);
      return v - v2;
    case CD_MEASURE_FINAL:
      cd_history_sample(h, n - 1, out);
      return out[m->channel];
    case CD_MEASURE_MEAN:
    case CD_MEASURE_RMS: {
      double sum = 0, prev = 0, tprev = 0;
      for (size_t i = 0; i < n; i++) {
        cd_history_sample(h, i, out);
        double x = m->kind == CD_MEASURE_RMS ? out[m->channel] * out[m->channel] : out[m->channel];
        if (i > 0) sum += 0.5 * (x + prev) * (out[0] - tprev);
        prev = x;
        tprev = out[0];
      }
      double span = cd_history_t1(h) - cd_history_t0(h);
      double mean = span > 0 ? sum / span : prev;
      return m->kind == CD_MEASURE_RMS ? sqrt(mean) : mean;
    }
    case CD_MEASURE_NAMED: return m->type->measure[m->channel].eval(h);
  }
  return NAN;
}

/* An exact history (a kinematic run): its extremes are searched on a fine
 * grid from the model, all of them in one pass over it; the rest as alone. */
static void exact_measures(const cd_measure *m, int nm, const cd_history *h, double *values) {
  enum { MAXSET = 64 };
  int ch[MAXSET], nch = 0;
  for (int k = 0; k < nm; k++) {
    cd_measure_kind q = m[k].kind;
    if (q != CD_MEASURE_MAX && q != CD_MEASURE_MIN && q != CD_MEASURE_ABSMAX && q != CD_MEASURE_RANGE) continue;
    int seen = 0;
    for (int j = 0; j < nch; j++) seen |= ch[j] == m[k].channel;
    if (!seen && nch < MAXSET) ch[nch++] = m[k].channel;
  }
  double vmax[MAXSET], tmax[MAXSET], vmin[MAXSET], tmin[MAXSET];
  if (nch > 0) cd_history_extremes(h, ch, nch, vmax, tmax, vmin, tmin);
  for (int k = 0; k < nm; k++) {
    int j = 0;
    while (j < nch && ch[j] != m[k].channel) j++;
    if (j == nch) {
      values[k] = cd_measure_eval(&m[k], h);
      continue;
    }
    switch (m[k].kind) {
      case CD_MEASURE_MAX: values[k] = vmax[j]; break;
      case CD_MEASURE_MIN: values[k] = vmin[j]; break;
      case CD_MEASURE_ABSMAX: values[k] = fmax(fabs(vmax[j]), fabs(vmin[j])); break;
      case CD_MEASURE_RANGE: values[k] = vmax[j] - vmin[j]; break;
      default: values[k] = cd_measure_eval(&m[k], h);
    }
  }
}

/* One pass over the points serves every extreme, mean and rms of a list:
 * each point's channels are evaluated together (a model shares the work
 * they have in common), then each extreme is polished between points. */
void cd_measure_eval_all(const cd_measure *m, int nm, const cd_history *h, double *values) {
  enum { MAXSET = 64 };
  int ch[MAXSET], nch = 0;
  int shared = !cd_history_is_exact(h);
  for (int k = 0; k < nm && shared; k++) {
    if (m[k].kind == CD_MEASURE_NAMED || m[k].kind == CD_MEASURE_FINAL) continue;
    int c = m[k].channel, seen = 0;
    for (int j = 0; j < nch; j++) if (ch[j] == c) seen = 1;
    if (!seen) {
      if (nch == MAXSET) shared = 0;
      else ch[nch++] = c;
    }
  }
  if (!shared && cd_history_is_exact(h)) {
    exact_measures(m, nm, h, values);
    return;
  }
  if (!shared || nch == 0) {
    for (int k = 0; k < nm; k++) values[k] = cd_measure_eval(&m[k], h);
    return;
  }
  double hi[MAXSET], lo[MAXSET], sum[MAXSET], sq[MAXSET], prev[MAXSET];
  size_t ihi[MAXSET], ilo[MAXSET];
  int nan[MAXSET], integral = 0;
  for (int j = 0; j < nch; j++) {
    hi[j] = -HUGE_VAL; lo[j] = HUGE_VAL; sum[j] = sq[j] = 0; ihi[j] = ilo[j] = 0; nan[j] = 0; prev[j] = 0;
  }
  for (int k = 0; k < nm; k++) integral |= m[k].kind == CD_MEASURE_MEAN || m[k].kind == CD_MEASURE_RMS;
  /* the points a block at a time (the model evaluates a block together);
     the time integrals only when a mean or rms asks for them */
  enum { BLOCK = 256 };
  double tb[BLOCK];
  double *v = cd_malloc(sizeof(double) * BLOCK * (size_t)nch);
  if (!v) {
    for (int k = 0; k < nm; k++) values[k] = cd_measure_eval(&m[k], h);
    return;
  }
  size_t n = cd_history_size(h);
  double tprev = 0;
  for (size_t i0 = 0; i0 < n; i0 += BLOCK) {
    size_t nb = n - i0 < BLOCK ? n - i0 : BLOCK;
    cd_history_sample_block(h, i0, nb, ch, nch, v);
    for (int j = 0; j < nch; j++) {
      const double *x = v + (size_t)j * nb;
      double h_ = hi[j], l_ = lo[j];
      size_t ih = ihi[j], il = ilo[j];
      int bad = 0;
      for (size_t q = 0; q < nb; q++) {
        double xq = x[q];
        bad |= xq != xq;
        if (xq > h_) { h_ = xq; ih = i0 + q; }
        if (xq < l_) { l_ = xq; il = i0 + q; }
      }
      hi[j] = h_; lo[j] = l_; ihi[j] = ih; ilo[j] = il;
      if (bad) nan[j] = 1;
    }
    if (integral) {
      for (size_t q = 0; q < nb; q++) tb[q] = cd_history_time(h, i0 + q);
      for (int j = 0; j < nch; j++) {
        const double *x = v + (size_t)j * nb;
        double tp = tprev, pv = prev[j], s1 = sum[j], s2 = sq[j];
        for (size_t q = 0; q < nb; q++) {
          if (i0 + q > 0) {
            s1 += 0.5 * (x[q] + pv) * (tb[q] - tp);
            s2 += 0.5 * (x[q] * x[q] + pv * pv) * (tb[q] - tp);
          }
          pv = x[q];
          tp = tb[q];
        }
        sum[j] = s1; sq[j] = s2; prev[j] = pv;
      }
      tprev = tb[nb - 1];
    }
  }
  cd_free(v);
  double span = cd_history_t1(h) - cd_history_t0(h);
  for (int k = 0; k < nm; k++) {
    if (m[k].kind == CD_MEASURE_NAMED || m[k].kind == CD_MEASURE_FINAL) {
      values[k] = cd_measure_eval(&m[k], h);
      continue;
    }
    int j = 0;
    while (ch[j] != m[k].channel) j++;
    if (nan[j]) { values[k] = NAN; continue; }
    double vmax = 0, vmin = 0, t;
    int need_max = m[k].kind == CD_MEASURE_MAX || m[k].kind == CD_MEASURE_ABSMAX || m[k].kind == CD_MEASURE_RANGE;
    int need_min = m[k].kind == CD_MEASURE_MIN || m[k].kind == CD_MEASURE_ABSMAX || m[k].kind == CD_MEASURE_RANGE;
    if (need_max) cd_history_polish(h, ch[j], +1, ihi[j], &vmax, &t);
    if (need_min) cd_history_polish(h, ch[j], -1, ilo[j], &vmin, &t);
    switch (m[k].kind) {
      case CD_MEASURE_MAX: values[k] = vmax; break;
      case CD_MEASURE_MIN: values[k] = vmin; break;
      case CD_MEASURE_ABSMAX: values[k] = fmax(fabs(vmax), fabs(vmin)); break;
      case CD_MEASURE_RANGE: values[k] = vmax - vmin; break;
      case CD_MEASURE_MEAN: values[k] = span > 0 ? sum[j] / span : prev[j]; break;
      case CD_MEASURE_RMS: values[k] = span > 0 ? sqrt(sq[j] / span) : fabs(prev[j]); break;
      default: values[k] = NAN;
    }
  }
}

/* ------------------------------------------------------------- the pool */

typedef struct pool {
  cd_job *jobs;
  size_t njob;
  const cd_measure *m;
  int nm;
  int keep;
  atomic_size_t next;
  atomic_size_t done;
  pthread_mutex_t mu;    /* guards running; cv is signalled as each worker ends */
  pthread_cond_t cv;
  int running;
} pool;

static void run_job(pool *p, cd_job *j) {
  cd_history *h = j->model->type->run(j->model, &j->run, &j->err);
  if (!h) {
    j->status = j->err.status;
    return;
  }
  cd_measure_eval_all(p->m, p->nm, h, j->values);
  j->status = CD_OK;
  if (p->keep) j->history = h;
  else cd_history_destroy(h);
}

static void work(pool *p) {
  for (;;) {
    if (cd_interrupt_pending()) break;
    size_t i = atomic_fetch_add(&p->next, 1);
    if (i >= p->njob) break;
    run_job(p, &p->jobs[i]);
    if (p->jobs[i].status == CD_EINTERRUPTED) break;   /* stopped mid-run */
    atomic_fetch_add(&p->done, 1);
  }
}

static void *worker(void *arg) {
  pool *p = arg;
  work(p);
  pthread_mutex_lock(&p->mu);
  p->running--;
  pthread_cond_signal(&p->cv);
  pthread_mutex_unlock(&p->mu);
  return NULL;
}

int cd_cpu_count(void) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? (int)n : 1;
}

int cd_sweep_run(cd_job *jobs, size_t njob, const cd_measure *m, int nmeasure, int threads, int keep,
                 cd_progress_fn progress, void *ud) {
  return cd_sweep_run_idle(jobs, njob, m, nmeasure, threads, keep, progress, ud, NULL, NULL);
}

int cd_sweep_run_idle(cd_job *jobs, size_t njob, const cd_measure *m, int nmeasure, int threads, int keep,
                      cd_progress_fn progress, void *ud, void (*idle)(void *), void *idle_ud) {
  cd_init();
  pool p;
  memset(&p, 0, sizeof p);
  p.jobs = jobs;
  p.njob = njob;
  p.m = m;
  p.nm = nmeasure;
  p.keep = keep;
  atomic_init(&p.next, 0);
  atomic_init(&p.done, 0);
  pthread_condattr_t ca;
  pthread_condattr_init(&ca);
  pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
  pthread_mutex_init(&p.mu, NULL);
  pthread_cond_init(&p.cv, &ca);
  pthread_condattr_destroy(&ca);
  for (size_t i = 0; i < njob; i++) {
    jobs[i].status = CD_EINTERRUPTED;
    jobs[i].history = NULL;
    cd_fail(&jobs[i].err, CD_EINTERRUPTED, "not run: the study was interrupted");
  }
  if (threads < 1) threads = 1;
  if ((size_t)threads > njob) threads = njob > 0 ? (int)njob : 1;
  pthread_t *tid = cd_malloc(sizeof(pthread_t) * threads);
  int started = 0;
  if (tid)
    for (; started < threads; started++) {
      pthread_mutex_lock(&p.mu);
      p.running++;
      pthread_mutex_unlock(&p.mu);
      if (pthread_create(&tid[started], NULL, worker, &p) != 0) {
        pthread_mutex_lock(&p.mu);
        p.running--;
        pthread_mutex_unlock(&p.mu);
        break;
      }
    }
  if (started == 0) {
    work(&p);   /* no threads to be had: run here */
    if (idle) idle(idle_ud);
  } else {
    /* the caller's own work goes on beside the workers' */
    if (idle) idle(idle_ud);
    /* woken as each worker ends; ten times a second for the progress report */
    pthread_mutex_lock(&p.mu);
    while (p.running > 0) {
      struct timespec dl;
      clock_gettime(CLOCK_MONOTONIC, &dl);
      dl.tv_nsec += 100000000L;
      if (dl.tv_nsec >= 1000000000L) {
        dl.tv_sec++;
        dl.tv_nsec -= 1000000000L;
      }
      pthread_cond_timedwait(&p.cv, &p.mu, &dl);
      if (p.running > 0 && progress) {
        pthread_mutex_unlock(&p.mu);
        progress(ud, atomic_load(&p.done), njob);
        pthread_mutex_lock(&p.mu);
      }
    }
    pthread_mutex_unlock(&p.mu);
    for (int k = 0; k < started; k++) pthread_join(tid[k], NULL);
  }
  cd_free(tid);
  pthread_cond_destroy(&p.cv);
  pthread_mutex_destroy(&p.mu);
  if (progress) progress(ud, atomic_load(&p.done), njob);
  return cd_interrupt_pending() ? CD_EINTERRUPTED : CD_OK;
}
