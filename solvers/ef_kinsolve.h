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
#include "ef_kingrid.h"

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
    long ptc_steps;  /* grid, direct, with a mean field: the continuation's implicit Euler steps */
    /* with a mean field, the steady state's stability: the growth per step
     * of the linearised implicit Euler at stability_tau (s), > 1 unstable;
     * ptc_mu the continuation's state's (> 1: the path was taken) */
    double stability_mu, stability_tau, ptc_mu;
    int unstable; /* the steady state returned is unstable (stability_mu > 1) */
    int lu_factors, lu_failed; /* grid, direct: the sparse LU's factorisations; 1 if its memory was not there */
    double lu_seconds, lu_bytes; /* their time, the factor's memory */
    const char *lu_ordering;     /* the fill-reducing ordering UMFPACK used */
    double moving;   /* grid: the share of the mass moving per second at the end, ||df/dt||_1 / mass (1/s) */
} ef_kinsolve_stats;

/* Integrate: c (2 M reals) gets the final state; 0, or an error naming
 * CVODE's flag. */
int ef_kinsolve(const ef_kinsolve_def *def, double *c, ef_kinsolve_stats *st, ef_err *err);

/* The density in space (ef_kingrid): from f (its initial state) through
 * the frame times frame_t[0 .. nframes-1] (increasing, >= 0), handing each
 * state to frame(); or, without frames, to t_end; or, with t_end = 0, to
 * the steady state: CVODE's steps to times growing by 1.5 from t_first
 * until the density moves by less than 1 % of its mass over the time run
 * so far, then Newton steps on A f = 0 (SPGMR, the same preconditioner at
 * a pseudo-time of 3 of CVODE's last steps) until a step changes less than
 * steady_tol of the mass (L1), the potential phi (below) refreshed
 * before each.  st->residual: the last Newton step's
 * change (steady), else st->moving.  f gets the final state. */
typedef struct ef_kinsolve_grid_def {
    ef_kingrid *op;   /* its preconditioner factor is set up along the way */
    double t_end, t_max, t_first; /* s */
    double steady_tol, rtol, atol;
    int threads; /* the state vector's (the operator has its own) */
    int nframes;
    const double *frame_t;
    void (*frame)(void *ctx, int j, const double *f);
    void *frame_ctx;
    /* a potential that depends on the density (the mean-field
     * interaction): phi(ctx, f, out) writes the whole potential at f, and
     * the rate is A(phi(f)) f, no longer linear: CVODE's Jacobian times a
     * vector and the steady Newton's are then difference quotients, and
     * each preconditioner set-up freezes the potential at its state.
     * NULL: the grid's own potential, fixed (linear). */
    void (*phi)(void *ctx, const double *f, double *out);
    void *phi_ctx;
    /* to the steady state: Newton preconditioned by the whole operator's
     * sparse LU (ef_sparse), from the start (with phi: after a
     * pseudo-transient continuation on the same LU; CVODE's path if that
     * fails); the operator must have one steady state (ef_kingrid_pieces) */
    int direct;
} ef_kinsolve_grid_def;

int ef_kinsolve_grid(const ef_kinsolve_grid_def *def, double *f, ef_kinsolve_stats *st, ef_err *err);

/* (solvers/ only) CVODE's counters into st. */
void ef_kinsolve_cvode_stats(void *cvode_mem, ef_kinsolve_stats *st);

#endif
