/* cd_base.c — status names, error reports, the interrupt flag. */
#include "cd_base.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>

const char *cd_status_name(int status) {
  switch (status) {
    case CD_OK: return "ok";
    case CD_EINVAL: return "invalid argument";
    case CD_ENOMEM: return "out of memory";
    case CD_EINTERRUPTED: return "interrupted";
    case CD_EINTEGRATION: return "integration failed";
    case CD_ELIMIT: return "size limit exceeded";
    case CD_ECALLBACK: return "callback failed";
    case CD_ENOTFOUND: return "not found";
    default: return "unknown status";
  }
}

int cd_fail(cd_error *err, int status, const char *fmt, ...) {
  if (err) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    err->status = status;
  }
  return status;
}

static pthread_once_t init_once = PTHREAD_ONCE_INIT;
static void init_gsl(void) { gsl_set_error_handler_off(); }
void cd_init(void) { pthread_once(&init_once, init_gsl); }

/* Written by a signal handler, read by sweep worker threads: a lock-free C11
 * atomic is the one type both may touch (a volatile sig_atomic_t is a data
 * race between threads). Relaxed order is enough: the flag carries no other
 * data, and a reader that sees it a step late only stops a step late. */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2, "the interrupt flag must be lock-free to be set from a signal handler");
static atomic_int interrupt_flag = 0;

void cd_interrupt_request(void) { atomic_store_explicit(&interrupt_flag, 1, memory_order_relaxed); }
void cd_interrupt_clear(void) { atomic_store_explicit(&interrupt_flag, 0, memory_order_relaxed); }
int cd_interrupt_pending(void) { return atomic_load_explicit(&interrupt_flag, memory_order_relaxed) != 0; }

double cd_wrap_angle(double phi) {
  double w = fmod(phi, CD_TWO_PI);
  if (w < 0) w += CD_TWO_PI;
  if (w >= CD_TWO_PI) w = 0.0;
  return w;
}
