/* ef_conv — convergence tables: an error measured against a step (or a
 * tolerance), the fitted order, and the ladder of fixed steps the order
 * studies run. */
#ifndef EF_CONV_H
#define EF_CONV_H

#include "ef_err.h"
#include "ef_solver.h"

enum { EF_CONV_MAX = 24 };

/* Error against a parameter h, and the fitted slope of log(err) against
 * log(h) with its standard error. */
typedef struct ef_conv {
    int n;
    double h[EF_CONV_MAX], err[EF_CONV_MAX];
    double slope, slope_se;
} ef_conv;

/* Fit the log-log slope of c (fills slope, slope_se). */
void ef_conv_fit(ef_conv *c);

/* High orders reach their slope only at errors near rounding, so the order
 * is fitted with the first correction term of the error expansion,
 * e = C h^q (1 + D h + ...):  log e = log C + q log h + D h (4 or more points). */
void ef_conv_fit_corrected(ef_conv *c);

/* The error of one run with solver definition sd (its step set); ctx is
 * the study's own. */
typedef int (*ef_conv_error_fn)(void *ctx, const ef_solver_def *sd, double *e, ef_err *err);

/* How a ladder fits its order: with the first correction term (smooth
 * error expansions, where high orders reach their slope only near
 * rounding), or plain (errors with a non-smooth part, such as the energy
 * of colliding particles, where the extra term fits noise). */
typedef enum { EF_CONV_CORRECTED, EF_CONV_PLAIN } ef_conv_how;

/* Fixed steps unit/n, n from a ladder (ratios 1.2 to 1.5), solver kind
 * and table as given; the order is fitted over the finest six steps whose
 * error lies in [lo, hi]: the asymptotic range, above rounding.  At least 4
 * such steps are required; steps so coarse that a particle leaves the
 * domain before any step has counted are passed over. */
int ef_conv_ladder(const char *kind, const char *table, double unit, ef_conv_error_fn f, void *ctx,
                   double lo, double hi, ef_conv_how how, ef_conv *c, ef_err *err);

#endif
