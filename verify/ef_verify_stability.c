/* ef_verify_stability — see ef_verify_stability.h. */
#include "ef_verify_stability.h"

#include <math.h>
#include <string.h>

#include "ef_clock.h"
#include "ef_exact.h"
#include "ef_solver.h"
#include "ef_study.h"


/* ---- measurement ----------------------------------------------------------- */

enum { NSTEPS = 400 };

typedef struct probe {
    ef_solver_def sd;
    /* relaxation */
    double gammabar;
    /* oscillation between the walls of the box [0, 20] x [0, 0.6] */
    ef_domain_def box;
    double x0, yc, omega_c;
} probe;

/* the particle of the oscillation: no friction, no interaction but the
 * walls, and rotation = jeffery (theta' = g = 0 at rest), so that no
 * rotational mode stiffer than the walls' hold joins the oscillation */
static ef_model still_particle(void) { return ef_study_particle(0.0, 0.0, EF_ROT_JEFFERY); }

/* 1 if a run of NSTEPS steps of h = x / rate keeps the mode from growing */
static int relax_stable(const probe *p, double x, ef_err *err, int *rc)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = ef_study_particle(0.83, p->gammabar, EF_ROT_INERTIAL);
    const double y0[6] = { 0, 0, 0, 0, 0, 1.0 };
    ef_solver_def sd = p->sd;
    sd.step = x / p->gammabar;
    ef_study s;
    if ((*rc = ef_study_open(&s, &fd, NULL, &m, &sd, y0, err))) return 0;
    *rc = ef_study_advance(&s, NSTEPS * sd.step, err);
    /* a wild step sends omega to inf or nan: unstable, not an error */
    if (*rc == EF_EDOMAIN) *rc = 0, err->code = 0, err->msg[0] = 0;
    int stable = !*rc && fabs(s.y[5]) <= pow(1 + EF_STABILITY_GROWTH, NSTEPS);
    ef_study_close(&s);
    return stable;
}

static int osc_stable(const probe *p, double x, ef_err *err, int *rc)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = still_particle();
    const double dy = 1e-5, y0[6] = { p->x0, p->yc + dy, 0, 0, 0, 0 };
    ef_solver_def sd = p->sd;
    sd.step = x / p->omega_c;
    ef_study s;
    if ((*rc = ef_study_open(&s, &fd, &p->box, &m, &sd, y0, err))) return 0;
    *rc = ef_study_advance(&s, NSTEPS * sd.step, err);
    if (*rc == EF_EDOMAIN) *rc = 0, err->code = 0, err->msg[0] = 0;
    /* z = omega_c (y - yc) + i vy rotates by R(-i h omega_c) each step */
    double a = hypot(p->omega_c * (s.y[1] - p->yc), s.y[3]);
    int stable = !*rc && a <= p->omega_c * dy * pow(1 + EF_STABILITY_GROWTH, NSTEPS);
    ef_study_close(&s);
    return stable;
}

typedef int (*stable_fn)(const probe *p, double x, ef_err *err, int *rc);

/* The first x = h rate at which the run is unstable (its mode grew by more
 * than EF_STABILITY_GROWTH a step over NSTEPS steps), scanned from EF_STABILITY_FIRST in steps of
 * 0.01 (0 if already unstable there) up to 20, then bisected to 1e-7
 * relative; INFINITY if still stable at 20 and at 1000. */
static double measure(const probe *p, stable_fn f, ef_err *err, int *rc)
{
    double good = 0;
    for (double x = EF_STABILITY_FIRST; x <= 20 + 1e-9; x += 0.01) {
        int st = f(p, x, err, rc);
        if (*rc) return NAN;
        if (st) {
            good = x;
            continue;
        }
        if (good == 0) return 0;
        double lo = good, hi = x;
        while (hi - lo > 1e-7 * hi) {
            double mid = 0.5 * (lo + hi);
            if (f(p, mid, err, rc)) lo = mid;
            else hi = mid;
            if (*rc) return NAN;
        }
        return lo;
    }
    int st = f(p, 1000, err, rc);
    return *rc ? NAN : st ? INFINITY : 20;
}

/* omega_c^2 = -d acc_y / dy at rest between the walls, acc from the
 * analytic force (central difference, step 1e-6 cm: relative error 1e-10) */
static int wall_frequency(probe *p, ef_err *err)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = still_particle();
    ef_solver_def sd = ef_study_erk(1e-6);
    double y[6] = { p->x0, p->yc, 0, 0, 0, 0 }, acc[2][3];
    ef_study s;
    int rc = ef_study_open(&s, &fd, &p->box, &m, &sd, y, err);
    if (rc) return rc;
    for (int k = 0; k < 2; k++) {
        y[1] = p->yc + (k ? -1e-6 : 1e-6);
        ef_system_forces(s.sys, y, acc[k]);
    }
    ef_study_close(&s);
    double c2 = -(acc[0][1] - acc[1][1]) / 2e-6;
    if (!(c2 > 0))
        return ef_err_set(err, EF_ESOLVER, "stability: the wall force does not hold the particle (curvature %g)", c2);
    p->omega_c = sqrt(c2);
    return 0;
}

int ef_verify_stability(const char *name, ef_stability *st, ef_err *err)
{
    int stochastic = 0;
    probe p = { .gammabar = 100, .box = { "box", 0, 20, 0, 0.6 }, .yc = 0.3 };
    /* above a ghost of the bottom wall and below one of the top wall
     * (ceil(20 / (l/2)) = 82 gaps on each, the same x positions): there the
     * x direction is held too (omega_x = 11 rad/s, an eighth of omega_c;
     * midway between ghosts it is a saddle, and rounding would pull the
     * particle off along x) and, by symmetry, no force turns the motion
     * out of y */
    p.x0 = 41.0 * 20.0 / 82.0;
    memset(st, 0, sizeof *st);
    if (ef_solver_kind_info(name, &stochastic, NULL) && stochastic)
        p.sd = (ef_solver_def){ .kind = name, .table = "ARKODE_DORMAND_PRINCE_7_4_5" };
    else if (ef_solver_erk_table_info(name, NULL, NULL, NULL))
        p.sd = (ef_solver_def){ .kind = "erk", .table = name };
    else
        return ef_err_set(err, EF_EINPUT, "stability: '%s' is neither an ERK table nor a stochastic kind", name);
    ef_solver_stability(p.sd.kind, p.sd.table, &st->real_theory, &st->imag_theory);
    int rc = wall_frequency(&p, err);
    if (rc) return rc;
    st->omega_c = p.omega_c;
    st->real_measured = measure(&p, relax_stable, err, &rc);
    if (!rc) st->imag_measured = measure(&p, osc_stable, err, &rc);
    return rc;
}

/* ---- stiffness ---------------------------------------------------------------- */

int ef_verify_stiffness(const char *kind, double gammabar, long *steps, long *rhs, double *dtheta, ef_err *err)
{
    const double G = 1.3, r = EF_STUDY_L / EF_STUDY_D, th0 = 0.3, T = M_PI * (r * r + 1) / (G * r);
    ef_flow_def fd = { .kind = "shear", .rate = G };
    ef_model m = ef_study_particle(0.83, gammabar, EF_ROT_INERTIAL);
    double y0[6] = { 0, 0, 0, 0, th0, ef_exact_jeffery_rate(G, r, th0) };
    ef_solver_def sd = ef_study_erk(1e-6);
    sd.kind = kind, sd.atol = 1e-9;
    ef_study s;
    int rc = ef_study_open(&s, &fd, NULL, &m, &sd, y0, err);
    if (rc) return rc;
    rc = ef_study_advance(&s, T, err);
    ef_solver_stats st;
    ef_sim_stats(s.sim, &st);
    *steps = st.steps, *rhs = st.rhs_evals;
    *dtheta = fabs(s.y[4] - ef_exact_jeffery_theta(G, r, th0, T));
    ef_study_close(&s);
    return rc;
}

/* ---- work and precision ------------------------------------------------------------ */

typedef struct work_problem {
    ef_flow_def fd;
    ef_model m;
    double y0[6], T;
} work_problem;

static work_problem work_problem_make(void)
{
    const double G = 1.3, r = EF_STUDY_L / EF_STUDY_D, th0 = 0.3;
    work_problem p = { .fd = { .kind = "shear", .rate = G }, .T = M_PI * (r * r + 1) / (G * r) };
    p.m = ef_study_particle(0.83, 10.0, EF_ROT_INERTIAL);
    const double y0[6] = { 0.31, -0.17, 1.1, -0.6, th0, ef_exact_jeffery_rate(G, r, th0) };
    memcpy(p.y0, y0, sizeof y0);
    return p;
}

static int work_run(const work_problem *p, const ef_solver_def *sd, double *y, long *rhs, ef_err *err)
{
    ef_study s;
    int rc = ef_study_open(&s, &p->fd, NULL, &p->m, sd, p->y0, err);
    if (rc) return rc;
    rc = ef_study_advance(&s, p->T, err);
    ef_solver_stats st;
    ef_sim_stats(s.sim, &st);
    *rhs = st.rhs_evals;
    if (!rc) memcpy(y, s.y, 6 * sizeof *y);
    ef_study_close(&s);
    return rc;
}

int ef_verify_work_point(ef_work_point *w, ef_err *err)
{
    const work_problem p = work_problem_make();
    ef_solver_def ref = ef_study_erk(1e-13);
    ref.atol = 1e-15;
    double yr[6], y[6];
    long rhs;
    int rc = work_run(&p, &ref, yr, &rhs, err);
    if (rc) return rc;
    ef_solver_def sd = { .kind = w->kind, .table = w->table ? w->table : "ARKODE_DORMAND_PRINCE_7_4_5" };
    if (w->adaptive) sd.rtol = w->param, sd.atol = 1e-3 * w->param;
    else sd.step = w->param;
    int runs = 0;
    const double t0 = ef_clock_s();
    do {
        if ((rc = work_run(&p, &sd, y, &w->rhs, err))) return rc;
        runs++;
    } while (ef_clock_s() - t0 < 0.02);
    w->seconds = (ef_clock_s() - t0) / runs;
    w->err = 0;
    for (int k = 0; k < 6; k++) w->err = fmax(w->err, fabs(y[k] - yr[k]));
    return 0;
}
