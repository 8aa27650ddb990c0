/* ef_verify — the verification studies as `ellipflow verify` prints them,
 * and the one pass criterion of each: the studies and the tests judge a
 * result by the same function (tests/test_physics.c, test_solvers.c,
 * test_sde_orders.c), so a table marked PASS and a green test mean the same.
 * The studies themselves: ef_verify_model.h (model terms), ef_verify_order.h
 * (integrator orders, conservation), ef_verify_sde.h (stochastic orders). */
#ifndef EF_VERIFY_H
#define EF_VERIFY_H

#include <stdio.h>

#include "ef_conv.h"
#include "ef_err.h"
#include "ef_verify_sde.h"

/* ---- pass criteria (1 = pass) ------------------------------------------ */

/* Both derivatives converge at order 2 +- 0.1 to below 1e-3; the pair is
 * symmetric to 1e-13; U is exactly 0 outside the support. */
int ef_verify_potential_ok(const ef_conv *force, const ef_conv *torque, double sym, double outside);
/* theta within 1e-7 rad of the exact orbit and the period within 1e-7. */
int ef_verify_jeffery_ok(double max_err, double period, double period_exact);
/* (T_J - T) gammabar^2 within 20/gammabar^2 (relative) of 2 pi kappa (r-1)^2
 * at every gammabar, and the remainder |T - T_pred| falls as gammabar^-4
 * (slope 4 +- 0.4 against 1/gammabar). */
int ef_verify_inertial_ok(double G, double r, const double *gammabar, int n, const double *T,
                          const double *T_pred, double T_J, double *slope);
/* every state component within 1e-6 of the exact solution at rtol 1e-9 */
int ef_verify_translation_ok(double err_uniform, double err_shear);
/* a fitted order within 0.3 of the nominal one (ERK tables, energy drift) */
int ef_verify_order_ok(const ef_conv *c, int order);
/* a fitted order at least the nominal one less 0.3 (the nonlinear problem) */
int ef_verify_order_at_least_ok(const ef_conv *c, int order);
/* the order problem tells Knoth-Wolke from Bogacki-Shampine: their errors
 * differ by more than 5 % */
int ef_verify_order_separation_ok(double kw, double bs);
/* CVODE: error against rtol with slope > 0.7, falling 1e4-fold over the tolerances */
int ef_verify_cvode_ok(const ef_conv *c);
/* momentum to 1e-12 (a linear invariant: exact for any RK), angular
 * momentum and energy to 1e-7 */
int ef_verify_momentum_ok(double dp, double dL, double dE);
/* Periodic domains: a pair across a seam as inside to 1e-12; momentum to
 * 1e-12 and energy to 1e-7 with at least 5 crossings and 5 contacts across
 * a seam; the Jeffery angle and the unwrapped x to 1e-7 with at least 10
 * crossings. */
int ef_verify_periodic_ok(double pair_rel, double dp, double dE, int cross_box, int seam_contacts,
                          double theta_err, double x_err, int cross_channel);
/* each coefficient ten times (8 to 12) closer to its sphere limit per decade
 * of 1 - D/L, within 1e-3 at the last; rel[k][c] for delta[k] = 10^-(k+1) */
int ef_verify_perrin_ok(int n, const double (*rel)[4]);
/* strong order 1 +- 0.2 (additive noise), the error 8 times smaller over
 * the 16-fold step range; each error is a root-mean-square over 256 paths,
 * known to 1/sqrt(512) = 4.4 %, so the slope's statistical error is about
 * 0.02 and 0.2 is 10 of them (a correct scheme never fails it by chance) */
int ef_verify_strong_ok(const ef_conv *c);
/* weak order of the kind (lie, em 1; strang, baoab 2) within 4 of the
 * slope's own statistical standard errors (the weighted fit propagates each
 * point's coupled sampling error: 0.013 to 0.12 here) plus 0.1 for the
 * pre-asymptotic next-order term (a slope fitted to C h^p (1 + c h) over a
 * factor 8 in h reads about 0.4 c h_max off p; the step ranges are chosen so
 * that neighbouring biases in the tables keep |c h_max| below 0.25); and
 * the fine run within 4 standard errors of the exact moments.  A correct scheme fails the statistical part with
 * probability 6e-5 a check (normal tails). */
int ef_verify_weak_ok(const char *kind, const ef_verify_weak_result *w);

/* stability: each measured limit within 1 % of its theory; a limit the
 * theory says is absent (no interval: 0, no limit: INFINITY) measured so */
struct ef_stability;
int ef_verify_stability_ok(const struct ef_stability *st);
/* stiffness, at gammabar 10^2 .. 10^(n+1): BDF's steps within 2 times
 * those at the smallest, an explicit table's at least 5 times more each
 * decade, theta's distance from Jeffery's orbit at least 5 times less
 * until the integration's own error (1e-5 rad) */
int ef_verify_stiffness_ok(const long *bdf, const long *erk, const double *dtheta, int n);

/* ---- the study table --------------------------------------------------- */

/* The study table, and running one (name) or all (NULL). *failed counts
 * studies whose check failed. */
void ef_verify_list(FILE *fp);
int ef_verify_run(const char *name, FILE *fp, int *failed, ef_err *err);

#endif
