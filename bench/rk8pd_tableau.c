/*
 * rk8pd_tableau.c — reads the Butcher tableau of GSL's rk8pd out of GSL
 * itself, for bench/rk8pd_weights.py (which derives the engine's stage
 * weights for f' from it): one step of h = 1 from y = 0 of a system of 13
 * components whose m-th rate is 1 at the m-th call and 0 otherwise. At call j
 * the state GSL hands over is y0 + h sum_m a_jm k_m, so y[m] = a_jm; the
 * step's result is b, its error estimate b - b_hat; the calls' times are the
 * nodes c_j. Prints lines "c j value", "a j m value", "b m value error".
 *
 *   cc bench/rk8pd_tableau.c $(pkg-config --cflags --libs gsl) -o rk8pd_tableau
 *   ./rk8pd_tableau > tab.txt && python3 bench/rk8pd_weights.py tab.txt
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <stdio.h>
enum { S = 13 };
static int ncall;
static double T[32], Y[32][S];
static int f(double t, const double y[], double dy[], void *p) {
  (void)p;
  T[ncall] = t;
  for (int m = 0; m < S; m++) { Y[ncall][m] = y[m]; dy[m] = (m == ncall) ? 1.0 : 0.0; }
  ncall++;
  return GSL_SUCCESS;
}
int main(void) {
  gsl_odeiv2_system sys = {f, NULL, S, NULL};
  gsl_odeiv2_step *s = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, S);
  double y[S] = {0}, yerr[S], dout[S];
  int st = gsl_odeiv2_step_apply(s, 0.0, 1.0, y, yerr, NULL, dout, &sys);
  printf("status %d calls %d\n", st, ncall);
  for (int j = 0; j < ncall; j++) {
    printf("c %d %.17g\n", j, T[j]);
    for (int m = 0; m < S; m++) if (Y[j][m] != 0.0) printf("a %d %d %.17g\n", j, m, Y[j][m]);
  }
  for (int m = 0; m < S; m++) printf("b %d %.17g %.17g\n", m, y[m], yerr[m]);
  return 0;
}
