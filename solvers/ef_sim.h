/* ef_sim — one simulation, frame by frame, without any file output: the
 * set-up (flow, domain, initial state, system, integrator) and the time
 * loop.  It takes one definition, never a case file: `ellipflow run` and
 * the fit make it from a case (ef_case_sim_def), the verification studies
 * and the tests fill it themselves.  Box2D's def-struct habit: start from
 * ef_sim_def_default(), set what differs, so a new field never breaks a
 * caller. */
#ifndef EF_SIM_H
#define EF_SIM_H

#include <stddef.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_flow.h"
#include "ef_solver.h"
#include "ef_system.h"

typedef struct ef_sim_def {
    ef_model model;             /* model.n mobile particles */
    ef_flow_def flow;           /* the flow ef_sim builds, unless shared_flow is set */
    const ef_flow *shared_flow; /* borrowed; flow evaluation is pure, so concurrent
                                   simulations may share one (the fit's runs do) */
    ef_domain_def domain;
    ef_solver_def solver;       /* its seed is replaced by `seed` */
    const double *y0;           /* 6 n numbers (copied), or NULL: random placement */
    unsigned long long seed;    /* every random stream of the run: placement, noise */
    double warmup;              /* s before the first frame */
    double duration, fps;       /* frames at warmup + k/fps, k = 0 .. duration * fps */
    int bound_step;             /* 1: adaptive steps no longer than d/4 over the fastest
                                   speed, renewed every frame interval (when
                                   solver.max_step = 0): the potential has compact
                                   support, so a free flight has a zero error estimate
                                   and the step would otherwise grow past a collision */
    const char *label;          /* set-up errors (flow, domain, placement) start with it */
    int threads;                /* OpenMP threads inside the run (default 1); the
                                   results are the same bits for any count */
    int decompose;              /* 1: one run over the MPI ranks, the domain cut into
                                   slabs (ef_decomp): baoab steps each slab on its
                                   rank, the frames' states whole on rank 0 only;
                                   the other kinds integrate the whole state on every
                                   rank and share the drift (ef_share).  The same
                                   bits for any count; every ef_sim call is then
                                   collective */
} ef_sim_def;

/* The defaults: the paper's particle and model (MODEL.md), a uniform flow
 * at rest, no domain, ERK Dormand-Prince at rtol 1e-6, one frame interval
 * of 1/25 s for 1 s, seed 1, step bound on.  The case table's defaults are
 * the same values (tests/test_case.c holds them to it). */
ef_sim_def ef_sim_def_default(void);

typedef struct ef_sim ef_sim;

/* Set everything up; NULL with *err. */
ef_sim *ef_sim_create(const ef_sim_def *def, ef_err *err);
void ef_sim_free(ef_sim *s);

/* Advance to the next frame (the first call integrates the warm-up) and
 * give its time, state (6 N numbers) and angular velocities (N; for
 * rotation = jeffery the Jeffery rates).  Returns 0, 1 when every frame has
 * been given, or an error (a particle left the domain: EF_EDOMAIN). */
int ef_sim_next(ef_sim *s, double *t, const double **y, const double **omega, ef_err *err);

/* Integrate to tout (> the time reached), whatever the frames, and check
 * that every particle is still in the fluid domain (for studies that
 * sample their own times). */
int ef_sim_advance(ef_sim *s, double tout, ef_err *err);

ef_system *ef_sim_system(const ef_sim *s);
/* The contacts at the current state (ef_system_contacts: pairs, and
 * particle-ghost pairs into *walls); over ranks each rank counts its own
 * slab's and the counts are summed.  0 or an error. */
int ef_sim_contacts(ef_sim *s, size_t *pairs, size_t *walls, ef_err *err);

/* The work counters of the force evaluations (ef_system_work; over MPI
 * ranks rank 0's, its neighbour-list builds the exchanges). */
void ef_sim_work(const ef_sim *s, long *force_evals, double *force_seconds, long *list_builds);
/* The pairs in the neighbour lists now (ef_system_listed_pairs), or 0
 * where the forces are evaluated on other systems (over MPI ranks). */
size_t ef_sim_listed_pairs(const ef_sim *s);
/* The decomposition of a run over the MPI ranks, or NULL (ef_sim_def.decompose = 0). */
const struct ef_decomp *ef_sim_decomp(const ef_sim *s);
/* The shared drift of another kind over the MPI ranks, or NULL. */
const struct ef_share *ef_sim_share(const ef_sim *s);
const double *ef_sim_state(const ef_sim *s); /* the current state, 6 N numbers */
long ef_sim_frames(const ef_sim *s);     /* frames in all */
long ef_sim_frame_index(const ef_sim *s); /* frames given so far */
double ef_sim_time(const ef_sim *s);     /* model time reached */
void ef_sim_stats(const ef_sim *s, ef_solver_stats *st);

/* Checkpoints (ef_solver.h): ef_sim_restart replaces a solver that cannot
 * save its state by a new one at the current (t, y), keeping its work in
 * the statistics (a run calls it at every checkpoint, before ef_sim_save);
 * ef_sim_save appends the frame reached, the state, the work counters and
 * the solver's own state; ef_sim_load restores them into a simulation
 * freshly made from the same definition.  0, or an error (a pack that is
 * not this simulation's). */
int ef_sim_restart(ef_sim *s, ef_err *err);
void ef_sim_save(ef_sim *s, ef_pack *b);
int ef_sim_load(ef_sim *s, ef_pack *b, ef_err *err);

#endif
