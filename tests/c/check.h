/* check.h — the kernel test runner's assertions: tolerance checks that say
 * what was expected, what came out and where. */
#ifndef CD_CHECK_H
#define CD_CHECK_H
#include <math.h>
#include <stdio.h>

extern int check_failures;
extern const char *check_current;

#define CHECK(cond) do { if (!(cond)) { check_failures++; \
  fprintf(stderr, "  FAIL %s:%d in %s: %s\n", __FILE__, __LINE__, check_current, #cond); } } while (0)

/* |got - want| <= tol (absolute) */
#define CHECK_NEAR(got, want, tol) do { double g_ = (got), w_ = (want), t_ = (tol); \
  if (!(fabs(g_ - w_) <= t_)) { check_failures++; \
    fprintf(stderr, "  FAIL %s:%d in %s: %s = %.15g, want %.15g (tol %.3g, off by %.3g)\n", \
            __FILE__, __LINE__, check_current, #got, g_, w_, t_, fabs(g_ - w_)); } } while (0)

/* relative tolerance */
#define CHECK_REL(got, want, rel) CHECK_NEAR(got, want, (rel) * fabs(want))

typedef void (*test_fn)(void);
typedef struct { const char *name; test_fn fn; } test_case;

#endif
