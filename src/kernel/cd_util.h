/*
 * cd_util.h — private helpers of the kernel: one-dimensional minimisation and
 * root polishing on GSL, used wherever a value "between samples" is wanted
 * (extremes of a history, cam check extremes, contact-loss instants).
 * Not part of the public contract.
 */
#ifndef CD_UTIL_H
#define CD_UTIL_H

typedef double (*cd_fn1)(double x, void *ctx);

/* Minimises f on [a, b] starting from the interior sample m (f(m) <= f(a),
 * f(b)). Falls back to m when GSL cannot bracket. Returns the abscissa and
 * stores the value in *fmin. */
double cd_refine_min(cd_fn1 f, void *ctx, double a, double m, double b, double *fmin);

/* A root of f in [a, b] where f(a) and f(b) differ in sign (Brent), in *x.
 * CD_OK; CD_EINVAL when [a, b] brackets no root (f of one sign at both ends,
 * or not a number at one), and CD_EINTEGRATION when f turns non-finite inside:
 * then *x is left as it was. A root is never guessed. */
int cd_find_root(cd_fn1 f, void *ctx, double a, double b, double *x);

#endif
