/* ef_verify — the verification studies: each runs the model or an
 * integrator against an exact answer and measures an error, an order or a
 * drift.  `ellipflow verify` prints their tables; the tests call the same
 * functions and assert on what they return. */
#ifndef EF_VERIFY_H
#define EF_VERIFY_H

#include <stddef.h>
#include <stdio.h>

#include "ef_err.h"

enum { EF_CONV_MAX = 24 };

/* A convergence table: error against a parameter h, and the fitted slope
 * of log(err) against log(h) with its standard error (gsl_fit_linear). */
typedef struct ef_conv {
    int n;
    double h[EF_CONV_MAX], err[EF_CONV_MAX];
    double slope, slope_se;
} ef_conv;

/* Fit the log-log slope of c (fills slope, slope_se). */
void ef_conv_fit(ef_conv *c);
/* The same with a first correction term, log e = a + q log h + b h. */
void ef_conv_fit_corrected(ef_conv *c);

/* 1. Potential: force and torques against central differences of U.
 * force/torque: max error over sampled configurations against the FD step;
 * *sym: max |U_ij - U_ji| + |F_i + F_j| relative; *outside: max |U| found
 * at sampled q >= 1 (must be exactly 0). */
int ef_verify_potential(ef_conv *force, ef_conv *torque, double *sym, double *outside);

/* 2. Jeffery orbit in shear (rotation = jeffery): max |theta - exact| over
 * `periods` periods with ERK adaptive at rtol; measured period vs exact. */
int ef_verify_jeffery(double G, double r, double periods, double rtol, double *max_err,
                      double *period, double *period_exact, ef_err *err);

/* 3. Inertial rotation in shear: period T(gammabar) for each gammabar[k];
 * the prediction T_J - 2 pi kappa (r-1)^2/gammabar^2. */
int ef_verify_inertial(double G, double r, const double *gammabar, int n, double *T,
                       double *T_pred, double *T_J, ef_err *err);

/* 4. Translation in uniform and in shear flow against the exact solutions:
 * max state error over [0, T] with `kind` at rtol (adaptive). */
int ef_verify_translation(const char *kind, double rtol, double *err_uniform,
                          double *err_shear, ef_err *err);

/* 5. Fixed-step global error of an ERK table on the exact shear + Jeffery
 * problem, over 4+ steps; *order gets the table's order. */
int ef_verify_erk_order(const char *table, ef_conv *c, int *order, ef_err *err);
/* CVODE: error against rtol (h = rtol in the table). */
int ef_verify_cvode_tol(const char *kind, ef_conv *c, ef_err *err);

/* 6. Conservation with walls, no friction, noise or flow: energy drift
 * against the fixed step (table's order); momentum and angular momentum
 * drift without walls (ERK adaptive, tight tolerance). */
int ef_verify_energy(const char *table, ef_conv *c, int *order, ef_err *err);
int ef_verify_energy_baoab(ef_conv *c, ef_err *err); /* baoab at A = B = 0: velocity Verlet */
int ef_verify_momentum(double *dp_rel, double *dL_rel, double *dE_rel, ef_err *err);

/* 7. Perrin sphere limits: relative distance of the four coefficients
 * from 6 pi eta L, 8 pi eta L^3 at D = L (1 - delta[k]). */
void ef_verify_perrin(const double *delta, int n, double (*rel)[4]);

/* 8. Stochastic kinds on one Brownian path per particle shared by all
 * step sizes.  Strong: root-mean-square state error at T = 2 s against the
 * kind's own run at step T/2048, for steps T/16 .. T/256 (free particles in
 * shear, A = 0.4, B = 0.7). */
int ef_verify_strong(const char *kind, ef_conv *c, ef_err *err);

/* Weak: error of E[vx^2] + E[x^2]/T^2 at T = 2 s in a uniform flow (exact
 * OU moments), estimated on M paths coupled to the kind's own fine run to
 * cut the sampling error: steps T/8 .. T/64 against T/2048 for lie and em,
 * T/2 .. T/16 against T/512 for strang and baoab. */
typedef struct ef_weak {
    ef_conv c;                 /* |E f_h - E f| against h, fitted slope */
    double bias[EF_CONV_MAX];  /* coupled E f_h - E f_ref */
    double bias_se[EF_CONV_MAX];
    double ref, ref_se, exact; /* E f_ref (plain mean, its s.e.) and the exact E f */
    double seconds[EF_CONV_MAX]; /* wall time of a run at each step (M particles, own streams) */
} ef_weak;
int ef_verify_weak(const char *kind, size_t M, ef_weak *w, ef_err *err);

/* The study table, and running one (name) or all (NULL). *failed counts
 * studies whose check failed. */
void ef_verify_list(FILE *fp);
int ef_verify_run(const char *name, FILE *fp, int *failed, ef_err *err);

#endif
