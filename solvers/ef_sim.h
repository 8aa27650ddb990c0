/* ef_sim — one simulation of a case, frame by frame, without any file
 * output: the set-up (flow, domain, initial state, system, integrator) and
 * the time loop.  `ellipflow run` writes what it yields; the fit only
 * observes it. */
#ifndef EF_SIM_H
#define EF_SIM_H

#include <stddef.h>

#include "ef_case.h"
#include "ef_err.h"
#include "ef_flow.h"
#include "ef_solver.h"
#include "ef_system.h"

typedef struct ef_sim ef_sim;

/* Validate the case and set everything up (may set c->count from an
 * initial CSV and make its file paths absolute).  NULL with *err. */
ef_sim *ef_sim_create(ef_case *c, ef_err *err);

/* The same with a flow built once and shared (borrowed; flow evaluation is
 * pure, so concurrent simulations may share it), e.g. by the fit. */
ef_sim *ef_sim_create_shared(ef_case *c, const ef_flow *flow, ef_err *err);
void ef_sim_free(ef_sim *s);

/* Advance to the next frame (the first call integrates the warm-up) and
 * give its time, state (6 N numbers) and angular velocities (N; for
 * rotation = jeffery the Jeffery rates).  Returns 0, 1 when every frame has
 * been given, or an error (a particle left the domain: EF_EDOMAIN). */
int ef_sim_next(ef_sim *s, double *t, const double **y, const double **omega, ef_err *err);

ef_system *ef_sim_system(const ef_sim *s);
const double *ef_sim_state(const ef_sim *s); /* the current state, 6 N numbers */
long ef_sim_frames(const ef_sim *s);     /* frames in all */
long ef_sim_frame_index(const ef_sim *s); /* frames given so far */
double ef_sim_time(const ef_sim *s);     /* model time reached */
void ef_sim_stats(const ef_sim *s, ef_solver_stats *st);

#endif
