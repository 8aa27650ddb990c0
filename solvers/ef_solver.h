/* ef_solver — time integration of an ef_system, one interface for every
 * integrator, chosen by name ([solver] kind):
 *   cvode-bdf    CVODE, BDF with Newton + SPGMR (matrix-free), adaptive
 *   cvode-adams  CVODE, Adams-Moulton with the fixed-point solver, adaptive
 *   erk          ARKODE ERKStep with any named Butcher table, fixed step
 *                (step > 0) or adaptive (step = 0)
 *   lie, strang  splitting: drift by ERKStep, exact Ornstein-Uhlenbeck noise
 *   baoab        geometric Langevin scheme, one force evaluation a step
 *   em           Euler-Maruyama, the reference
 * (the last four are stochastic and need a fixed step)
 * Only this folder includes SUNDIALS.
 *
 * ef_solver_advance integrates from the current time to exactly tout (a
 * stop time, never an interpolated overshoot) and leaves the state in y. */
#ifndef EF_SOLVER_H
#define EF_SOLVER_H

#include "ef_pack.h"
#include "ef_err.h"
#include "ef_system.h"

/* A source of Brownian increments for the stochastic kinds: the increment
 * of particle i, component c (0, 1: translation x, y; 2: rotation) over
 * [t, t + tau].  NULL in ef_solver_def: each particle's own seeded stream,
 * sqrt(tau) xi.  A study passes one path at several step sizes through it,
 * so that the coarse increments are sums of the fine ones. */
typedef struct ef_solver_noise {
    double (*dW)(void *ctx, size_t i, int c, double t, double tau);
    void *ctx;
} ef_solver_noise;

typedef struct ef_solver_def {
    const char *kind;
    const char *table; /* ERK: ARKODE table name */
    double rtol, atol;
    double step;       /* fixed step (s); 0 = adaptive */
    double max_step;   /* adaptive step bound (s); 0 = none */
    long max_steps;    /* per advance; 0 = default */
    unsigned long long seed; /* stochastic kinds */
    const ef_solver_noise *noise;   /* stochastic kinds: NULL = seeded streams */
} ef_solver_def;

typedef struct ef_solver_stats {
    long steps;        /* accepted steps */
    long attempts;     /* step attempts */
    long rhs_evals;    /* drift evaluations */
    long failed_steps; /* error-test failures */
    long nonlin_fails; /* nonlinear-solver convergence failures (CVODE) */
} ef_solver_stats;

typedef struct ef_solver ef_solver;

/* Start at (t0, y0); the system is borrowed. NULL with *err on failure. */
ef_solver *ef_solver_create(const ef_solver_def *def, ef_system *sys,
                            double t0, const double *y0, ef_err *err);
void ef_solver_free(ef_solver *s);

/* Integrate to tout (> current time); y receives the state at tout. */
int ef_solver_advance(ef_solver *s, double tout, double *y, ef_err *err);

/* Change the adaptive step bound (0 = none); no effect at a fixed step. */
void ef_solver_set_max_step(ef_solver *s, double hmax);

void ef_solver_get_stats(const ef_solver *s, ef_solver_stats *st);

/* Checkpoints.  A stochastic kind's whole state (time, step count, state,
 * the forces it reuses, every particle's random stream, its counters) goes
 * into a pack and comes back bit for bit: ef_solver_saves is 1.  The
 * SUNDIALS kinds (cvode-*, erk) keep a history SUNDIALS does not hand out
 * (step size, error estimates, BDF history): 0, and a run restarts them at
 * every checkpoint (ef_sim_restart), so that an uninterrupted run and a
 * resumed one integrate alike.  ef_solver_load: 0, or 1 with b->bad set if
 * the pack is not this solver's. */
int ef_solver_saves(const ef_solver *s);
void ef_solver_save(const ef_solver *s, ef_pack *b);
int ef_solver_load(ef_solver *s, ef_pack *b);
/* The kind's name that heads a solver's checkpoint: put, and read back
 * (0, or 1 with b->bad set if it is not kind). */
void ef_solver_put_kind(ef_pack *b, const char *kind);
int ef_solver_expect_kind(ef_pack *b, const char *kind);

/* The i-th kind's name (i = 0, 1, ...; NULL past the end, ef_names.h);
 * 1 if kind is known, with *stochastic and *needs_step telling what it
 * requires; 1 if kind `kind` reads [solver] key. */
const char *ef_solver_kind_name(int i);
int ef_solver_kind_info(const char *kind, int *stochastic, int *needs_step);
int ef_solver_kind_reads(const char *kind, const char *key);

/* ARKODE ERK table by name: 1 and its orders if known, else 0. */
int ef_solver_erk_table_info(const char *name, int *order, int *embedded_order, int *stages);
/* The i-th ERK table name (i = 0, 1, ...), or NULL past the end. */
const char *ef_solver_erk_table_name(int i);
/* The table's Butcher coefficients as ARKODE holds them (before the FSAL
 * workaround, which moves c alone and changes no result): A row-major,
 * s x s, into A[EF_ERK_MAX_STAGES^2], b and c into [EF_ERK_MAX_STAGES];
 * returns the stage count s, or 0 if the name is unknown. */
enum { EF_ERK_MAX_STAGES = 16 };
int ef_solver_erk_table_coeffs(const char *name, double *A, double *b, double *c);

/* Stability limits of a fixed-step kind, from theory: the largest stable
 * h |lambda| on the negative real axis (*real: a relaxation at rate |lambda|;
 * INFINITY: none) and on the imaginary axis (*imag: an oscillation at
 * frequency |lambda|; 0: no interval).  erk, lie and strang: the stability
 * polynomial R(z) = 1 + z b^T (I - z A)^-1 1 of the table's ARKODE
 * coefficients (lie and strang integrate their drift with it; their exact
 * OU step, at the noise's damping, is stable for any step); baoab: no real
 * limit (its O step is exact) and 2 (velocity Verlet); em: 2 and none
 * (forward Euler).  Stable means |R| <= 1 + EF_STABILITY_GROWTH: a growth of
 * 1e-8 a step is 1 % over 10^6 steps, and below it neither theory nor a
 * run tells growth from decay where |R| - 1 rises slowly; an interval
 * shorter than EF_STABILITY_FIRST (0.05: 125 steps an oscillation) counts
 * as none.  Returns 1, or 0 for a kind or table without limits here (the
 * CVODE kinds adapt their steps). */
#define EF_STABILITY_GROWTH 1e-8
#define EF_STABILITY_FIRST 0.05
int ef_solver_stability(const char *kind, const char *table, double *real, double *imag);

/* --- for integrator kinds ------------------------------------------- */

typedef struct ef_solver_ops {
    const char *name;
    const char *keys; /* the [solver] keys it reads, space-separated */
    int stochastic;
    int needs_step;
    void *(*create)(const ef_solver_def *def, ef_system *sys, double t0,
                    const double *y0, ef_err *err);
    int (*advance)(void *impl, double tout, double *y, ef_err *err);
    void (*set_max_step)(void *impl, double hmax);
    void (*stats)(const void *impl, ef_solver_stats *st);
    void (*free)(void *impl);
    void (*save)(void *impl, ef_pack *b); /* NULL: restarted at checkpoints */
    void (*load)(void *impl, ef_pack *b);
} ef_solver_ops;

extern const ef_solver_ops ef_solver_cvode_bdf, ef_solver_cvode_adams, ef_solver_erk;
extern const ef_solver_ops ef_solver_lie, ef_solver_strang, ef_solver_baoab, ef_solver_em;

#endif
