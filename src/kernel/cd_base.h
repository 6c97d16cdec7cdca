/*
 * cd_base.h — status codes, error reports and the interrupt flag shared by
 * every part of the camdyn kernel.
 *
 * The kernel never prints, never exits and never aborts on bad input: each
 * fallible function returns a status (0 ok, negative error) and, when given a
 * cd_error, a sentence saying what went wrong and how to fix it.
 */
#ifndef CD_BASE_H
#define CD_BASE_H

#include <stddef.h>

typedef enum cd_status {
  CD_OK = 0,
  CD_EINVAL = -1,        /* an argument is outside what is allowed */
  CD_ENOMEM = -2,        /* an allocation failed */
  CD_EINTERRUPTED = -3,  /* the interrupt flag was raised (Ctrl-C) */
  CD_EINTEGRATION = -4,  /* the ODE solver could not continue */
  CD_ELIMIT = -5,        /* a stated size limit would be exceeded */
  CD_ECALLBACK = -6,     /* a user callback (e.g. a Lua torque) failed */
  CD_ENOTFOUND = -7      /* a searched value does not exist */
} cd_status;

/* An error report: the status and a message meant for the user. */
typedef struct cd_error {
  int status;
  char msg[320];
} cd_error;

const char *cd_status_name(int status);

/* Fills err (if not NULL) and returns status, so callers can write
 * `return cd_fail(err, CD_EINVAL, "...", ...)`. */
int cd_fail(cd_error *err, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Turns GSL's abort-on-error handler off, once for the process (GSL's
 * handler is a global: setting and restoring it per call would race between
 * sweep threads). Every kernel entry that calls GSL calls this first. */
void cd_init(void);

/* The interrupt flag: set from a signal handler, polled by long kernel loops
 * (integration, sweeps), which then return CD_EINTERRUPTED. */
void cd_interrupt_request(void);
void cd_interrupt_clear(void);
int cd_interrupt_pending(void);

#define CD_PI 3.14159265358979323846
#define CD_TWO_PI (2.0 * CD_PI)

/* Wraps an angle into [0, 2 pi). */
double cd_wrap_angle(double phi);

#endif
