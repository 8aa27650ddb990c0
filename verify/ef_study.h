/* ef_study — what the verification studies share: a small simulation
 * defined without a case file (an ef_sim from ef_sim_def_default with the
 * automatic step bound off: the studies measure the integrator's own step
 * control), the test particle, and ERK at a tolerance.  Inputs are
 * deliberately not round (l/d = 1.96, G = 1.3) so that no mistake hides
 * behind a symmetry. */
#ifndef EF_STUDY_H
#define EF_STUDY_H

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_flow.h"
#include "ef_sim.h"
#include "ef_solver.h"
#include "ef_system.h"

#define EF_STUDY_L 0.49 /* particle length, cm */
#define EF_STUDY_D 0.25 /* width: l/d = 1.96 */

typedef struct ef_study {
    ef_sim *sim;
    ef_system *sys;
    const double *y; /* the state, current after each advance */
} ef_study;

/* dom: NULL for no domain; y0: 6 m->n numbers. */
int ef_study_open(ef_study *s, const ef_flow_def *fd, const ef_domain_def *dom, const ef_model *m,
                  const ef_solver_def *sd, const double *y0, ef_err *err);
/* Integrate to t; a particle outside the domain is an error (EF_EDOMAIN). */
int ef_study_advance(ef_study *s, double t, ef_err *err);
void ef_study_close(ef_study *s);

/* One particle l = 0.49, d = 0.25 cm, m = 0.97 g, I = 0.25 g cm^2, eps0 1,
 * walls 10, with the frictions and rotation law given. */
ef_model ef_study_particle(double gamma, double gammabar, ef_rotation rot);
/* ERK Dormand-Prince 7(4)5, adaptive at rtol (atol = rtol / 1000). */
ef_solver_def ef_study_erk(double rtol);

#endif
