/* cd_base.c — status names, error reports, the interrupt flag. */
#include "cd_base.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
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

/* sig_atomic_t is what a signal handler may write; worker threads only read
 * it, and a stale read merely delays the stop by one step. */
static volatile sig_atomic_t interrupt_flag = 0;

void cd_interrupt_request(void) { interrupt_flag = 1; }
void cd_interrupt_clear(void) { interrupt_flag = 0; }
int cd_interrupt_pending(void) { return interrupt_flag != 0; }

double cd_wrap_angle(double phi) {
  double w = fmod(phi, CD_TWO_PI);
  if (w < 0) w += CD_TWO_PI;
  if (w >= CD_TWO_PI) w = 0.0;
  return w;
}
