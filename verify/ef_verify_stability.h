/* ef_verify_stability — where each integrator stops being stable, from
 * theory and measured on the model.
 *
 * Theory (ef_solver_stability): an explicit Runge-Kutta table (A, b)
 * advances y' = lambda y by R(z) = 1 + z b^T (I - z A)^-1 1, z = h lambda;
 * the step is stable while |R(z)| <= 1.  Two intervals matter here: the negative real axis
 * (relaxation: omega relaxing at rate gammabar towards Jeffery's rate,
 * lambda = -gammabar) and the imaginary axis (undamped oscillation: a
 * particle held between wall ghosts, lambda = +-i omega_c).  The limits are
 * computed from the coefficients ARKODE holds (never typed in).
 *
 * Measured: the same limits found by bisection on the running model, with
 * fixed steps: one particle's omega relaxing at gammabar = 100 (no flow,
 * no noise), and one particle resting between the two walls of a narrow box
 * (friction and noise off), displaced by 1e-5 cm across it, with omega_c
 * from the curvature of the wall force at rest (a central difference of
 * the analytic force), rotation = jeffery.  A step is stable when the
 * mode's amplitude grows by less than 1e-8 a step over 400 steps, and the
 * theory takes |R| <= 1 + 1e-8 alike (1 % over 10^6 steps; below that no
 * run can tell growth from decay); an interval shorter than 0.05 (125 steps
 * an oscillation) counts as none.
 *
 * Stochastic kinds, at A = B = 0: baoab's O step solves the relaxation
 * exactly (no real limit) and its velocity-Verlet core oscillates stably
 * for h omega_c < 2; em is forward Euler (real 2, no imaginary interval);
 * lie and strang integrate the drift with their ERK table (theirs are the
 * table's limits; Dormand-Prince here). */
#ifndef EF_VERIFY_STABILITY_H
#define EF_VERIFY_STABILITY_H

#include "ef_err.h"

typedef struct ef_stability {
    double real_theory, real_measured; /* largest h gammabar; INFINITY: no limit */
    double imag_theory, imag_measured; /* largest h omega_c; 0: no interval at all */
    double omega_c;                    /* the oscillation's frequency, rad/s */
} ef_stability;

/* An ERK table by name (erk at fixed steps), or a stochastic kind (lie,
 * strang, baoab, em): theory and measurement. */
int ef_verify_stability(const char *name, ef_stability *st, ef_err *err);

/* Stiffness: the inertial rotation in shear (G = 1.3, l/d = 1.96) over one
 * Jeffery period, started on the slow manifold (omega = g), at a large
 * gammabar, with an adaptive kind at rtol 1e-6: *steps and *rhs taken, and
 * *dtheta = |theta(T) - theta_J(T)| against Jeffery's exact orbit, the
 * gammabar -> infinity limit (rotation = jeffery). */
int ef_verify_stiffness(const char *kind, double gammabar, long *steps, long *rhs, double *dtheta, ef_err *err);

/* Work and precision: the Jeffery orbit with inertial rotation (shear
 * G = 1.3, l/d = 1.96, gamma = 0.83, gammabar = 10, started on the slow
 * manifold at v = (1.1, -0.6)) over one Jeffery period, against ERK
 * Dormand-Prince at rtol 1e-13: one integrator at one setting (a fixed step
 * for the ERK tables and the stochastic kinds at A = B = 0, a tolerance for
 * CVODE and adaptive ERK).  *err is the largest state error at the end,
 * *rhs the right-hand-side (or force) evaluations, *seconds the wall time of
 * one run (the mean over enough repeats to last 20 ms). */
typedef struct ef_work_point {
    const char *kind, *table; /* table: NULL for CVODE and the stochastic kinds */
    double param;             /* the step (s) or the rtol */
    int adaptive;             /* 1: param is an rtol */
    double err, seconds;
    long rhs;
} ef_work_point;
int ef_verify_work_point(ef_work_point *w, ef_err *err);

#endif
