/* ef_study — see ef_study.h. */
#include "ef_study.h"

#include <string.h>

void ef_study_close(ef_study *s)
{
    ef_sim_free(s->sim);
    memset(s, 0, sizeof *s);
}

int ef_study_open(ef_study *s, const ef_flow_def *fd, const ef_domain_def *dom, const ef_model *m,
                  const ef_solver_def *sd, const double *y0, ef_err *err)
{
    ef_sim_def d = ef_sim_def_default();
    d.model = *m, d.flow = *fd, d.solver = *sd, d.y0 = y0;
    if (dom) d.domain = *dom;
    d.bound_step = 0;
    memset(s, 0, sizeof *s);
    if (!(s->sim = ef_sim_create(&d, err))) return err->code ? err->code : EF_ENOMEM;
    s->sys = ef_sim_system(s->sim);
    s->y = ef_sim_state(s->sim);
    return 0;
}

int ef_study_advance(ef_study *s, double t, ef_err *err) { return ef_sim_advance(s->sim, t, err); }

ef_model ef_study_particle(double gamma, double gammabar, ef_rotation rot)
{
    ef_model m = { 0 };
    m.n = 1, m.l = EF_STUDY_L, m.d = EF_STUDY_D, m.m = 0.97, m.I = 0.25;
    m.gamma = gamma, m.gammabar = gammabar, m.eps0 = 1.0, m.wall_factor = 10.0;
    m.rotation = rot;
    return m;
}

ef_solver_def ef_study_erk(double rtol)
{
    ef_solver_def d = { .kind = "erk", .table = "ARKODE_DORMAND_PRINCE_7_4_5", .rtol = rtol,
                         .atol = rtol * 1e-3 };
    return d;
}
