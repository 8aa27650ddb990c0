/* ef_kinsolve — the kinetic model's time integration (ef_kin) on SUNDIALS:
 * CVODE's BDF with the GMRES Krylov solver (SPGMR), the Jacobian applied
 * exactly (the operator is affine), and a preconditioner that inverts each
 * mode's own part (diffusion -4 D k^2 and the mean drift -2 i k a0: the
 * stiff part) exactly, leaving GMRES only the coupling of neighbouring
 * modes.  From the uniform density to t_end, or, with t_end = 0, until
 * it is within steady_tol of the steady state or t_max is reached.  The
 * distance is estimated mode by mode as |dc_k/dt| over the mode's own
 * rate |-4 D k^2 - 2 i k a0|: what the mode has still to change.  CVODE
 * takes it to within 1e-6; the last stretch, where BDF's steps would be
 * limited by its own tolerance, is Newton's step on the steady equations
 * (exact in one: they are affine) with SPGMR and the same preconditioner. */
#ifndef EF_KINSOLVE_H
#define EF_KINSOLVE_H

#include "ef_err.h"
#include "ef_kin.h"

typedef struct ef_kinsolve_def {
    ef_kin_fourier op;
    double t_end;      /* s; 0: to the steady state */
    double t_max;      /* s: the steady search gives up here */
    double steady_tol; /* the distance to the steady state (a density) */
    double rtol, atol;
} ef_kinsolve_def;

typedef struct ef_kinsolve_stats {
    double t;        /* where it stopped, s */
    double residual; /* the distance to the steady state there */
    int steady;      /* the steady test was met */
    long steps, rhs_evals, lin_iters, prec_evals, prec_solves, err_fails, conv_fails;
    long newton_steps, gmres_iters; /* the steady solve's */
} ef_kinsolve_stats;

/* Integrate: c (2 M reals) gets the final state; 0, or an error naming
 * CVODE's flag. */
int ef_kinsolve(const ef_kinsolve_def *def, double *c, ef_kinsolve_stats *st, ef_err *err);

#endif
