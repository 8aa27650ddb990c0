/* ef_verify_order — see ef_verify_order.h. */
#include "ef_verify_order.h"

#include <math.h>
#include <string.h>

#include "ef_exact.h"
#include "ef_study.h"

/* ---- convergence orders ---------------------------------------------- */

/* The shear problem: one particle, rotation = jeffery, shear G = 1.3,
 * l/d = 1.96, friction 0.83, over T = 4 s.  The error is the max norm of
 * (x, y, vx, vy, theta) against the exact solution, largest over the
 * checkpoints t = 1, 2, 3, 4 s (one final time alone can sit near a sign
 * change of the error and spoil a slope).  Its translation is linear and
 * dominates the error, so it measures a table's stability polynomial: the
 * order exactly, but not the nonlinear order conditions (every 3-stage
 * third-order table has one polynomial, hence one error here). */
static const double ORDER_G = 1.3, ORDER_GAMMA = 0.83;
enum { ORDER_T = 4 };

static int exact_problem_error(void *ctx, const ef_solver_def *sd, double *e, ef_err *err)
{
    (void)ctx;
    ef_flow_def fd = { .kind = "shear", .rate = ORDER_G };
    ef_model m = ef_study_particle(ORDER_GAMMA, 0.0, EF_ROT_JEFFERY);
    double y0[6] = { 0.31, -0.17, 1.1, -0.6, 1.1, 0 }, ex[4];
    ef_study s;
    int rc = ef_study_open(&s, &fd, NULL, &m, sd, y0, err);
    if (rc) return rc;
    const double r = EF_STUDY_L / EF_STUDY_D;
    *e = 0.0;
    for (int k = 1; k <= ORDER_T && !rc; k++) {
        if ((rc = ef_study_advance(&s, k, err))) break;
        ef_exact_translation(ORDER_GAMMA, ORDER_G, 0, 0, y0, k, ex);
        *e = fmax(*e, fabs(s.y[4] - ef_exact_jeffery_theta(ORDER_G, r, y0[4], k)));
        for (int c = 0; c < 4; c++) *e = fmax(*e, fabs(s.y[c] - ex[c]));
    }
    ef_study_close(&s);
    return rc;
}

/* The nonlinear problem: the same particle in plane Poiseuille flow (U = 2.3,
 * gap [0, 3.1] cm), launched across the streamlines (vy0 = 0.5) so that it
 * samples the curved profile: vx' = gamma (u(y) - vx) is quadratic in y and
 * theta' = u'(y)(lambda cos 2 theta - 1)/2 couples theta to y, a nonlinear
 * system whose elementary differentials of every order are nonzero (the
 * order conditions that linear problems leave out are tested), with the
 * closed form of ef_exact_poiseuille.  s = (y - Y0)/H runs from 0.19 to
 * 0.39: below the centre line, where the shear rate keeps its sign. */
static const double POIS_U = 2.3, POIS_H = 3.1;

static int poiseuille_error(void *ctx, const ef_solver_def *sd, double *e, ef_err *err)
{
    (void)ctx;
    ef_flow_def fd = { .kind = "poiseuille", .umax = POIS_U, .y0 = 0.0, .height = POIS_H };
    ef_model m = ef_study_particle(ORDER_GAMMA, 0.0, EF_ROT_JEFFERY);
    double y0[6] = { 0.31, 0.6, 1.1, 0.5, 1.1, 0 }, ex[5];
    ef_study s;
    int rc = ef_study_open(&s, &fd, NULL, &m, sd, y0, err);
    if (rc) return rc;
    const double r = EF_STUDY_L / EF_STUDY_D;
    *e = 0.0;
    for (int k = 1; k <= ORDER_T && !rc; k++) {
        if ((rc = ef_study_advance(&s, k, err))) break;
        ef_exact_poiseuille(ORDER_GAMMA, POIS_U, 0.0, POIS_H, r, y0, k, ex);
        for (int c = 0; c < 5; c++) *e = fmax(*e, fabs(s.y[c] - ex[c]));
    }
    ef_study_close(&s);
    return rc;
}

int ef_verify_erk_order(const char *table, ef_conv *c, int *order, ef_err *err)
{
    int q, p;
    if (!ef_solver_erk_table_info(table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", table);
    *order = q;
    return ef_conv_ladder("erk", table, 1.0, exact_problem_error, NULL, 5e-13, 1e-4, EF_CONV_CORRECTED, c, err);
}

int ef_verify_erk_order_nonlinear(const char *table, ef_conv *c, int *order, ef_err *err)
{
    int q, p;
    if (!ef_solver_erk_table_info(table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", table);
    *order = q;
    return ef_conv_ladder("erk", table, 1.0, poiseuille_error, NULL, 5e-13, 1e-4, EF_CONV_CORRECTED, c, err);
}

int ef_verify_order_separation(double h, double *kw, double *bs, double *kw_lin, double *bs_lin, ef_err *err)
{
    ef_solver_def k = { .kind = "erk", .table = "ARKODE_KNOTH_WOLKE_3_3", .step = h };
    ef_solver_def b = { .kind = "erk", .table = "ARKODE_BOGACKI_SHAMPINE_4_2_3", .step = h };
    int rc = poiseuille_error(NULL, &k, kw, err);
    if (!rc) rc = poiseuille_error(NULL, &b, bs, err);
    if (!rc) rc = exact_problem_error(NULL, &k, kw_lin, err);
    if (!rc) rc = exact_problem_error(NULL, &b, bs_lin, err);
    return rc;
}

int ef_verify_cvode_tol(const char *kind, ef_conv *c, ef_err *err)
{
    c->n = 8;
    for (int k = 0; k < c->n; k++) {
        double tol = 1e-3 / pow(10.0, k);
        ef_solver_def sd = { .kind = kind, .rtol = tol, .atol = tol * 1e-2 };
        c->h[k] = tol;
        int rc = exact_problem_error(NULL, &sd, &c->err[k], err);
        if (rc) return rc;
    }
    ef_conv_fit(c);
    return 0;
}

/* ---- conservation ------------------------------------------------------ */

/* Five particles in a box, moving towards each other and the walls:
 * gamma = gammabar = 0, no flow, no noise; E is conserved exactly. */
static const ef_domain_def CONS_BOX = { "box", 0.0, 2.3, 0.0, 1.7 };
static const double CONS_Y0[5][6] = {
    { 0.6, 0.8, 0.36, 0.052, 0.2, 0.44 },  { 1.5, 0.85, -0.32, -0.02, 1.7, -0.24 },
    { 1.1, 0.35, 0.04, 0.28, 2.6, 0.16 },  { 1.2, 1.35, -0.08, -0.3, -0.9, 0.0 },
    { 0.35, 0.3, -0.16, -0.12, 0.5, 0.8 },
};

static ef_model cons_model(void)
{
    ef_model m = ef_study_particle(0.0, 0.0, EF_ROT_INERTIAL);
    m.n = 5, m.m = 0.97, m.I = 0.0473, m.eps0 = 0.37, m.wall_factor = 10.0;
    return m;
}

static int energy_drift(const ef_solver_def *sd, int walls, double T, double *dE, double *dp,
                        double *dL, ef_err *err)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = cons_model();
    ef_study s;
    int rc = ef_study_open(&s, &fd, walls ? &CONS_BOX : NULL, &m, sd,
                      &CONS_Y0[0][0], err);
    if (rc) return rc;
    double E0 = ef_system_energy(s.sys, s.y), p0[2], L0, p[2], L;
    ef_system_momentum(s.sys, s.y, p0, &L0);
    double pscale = 0, escale = 0;
    for (size_t i = 0; i < m.n; i++) {
        pscale += m.m * hypot(CONS_Y0[i][2], CONS_Y0[i][3]);
        escale += 0.5 * m.m * (CONS_Y0[i][2] * CONS_Y0[i][2] + CONS_Y0[i][3] * CONS_Y0[i][3]);
    }
    *dE = 0, *dp = 0, *dL = 0;
    for (int k = 1; k <= (int)nearbyint(T / 0.2) && !rc; k++) {
        rc = ef_study_advance(&s, 0.2 * k, err);
        if (rc) break;
        ef_system_momentum(s.sys, s.y, p, &L);
        *dE = fmax(*dE, fabs(ef_system_energy(s.sys, s.y) - E0) / escale);
        *dp = fmax(*dp, hypot(p[0] - p0[0], p[1] - p0[1]) / pscale);
        *dL = fmax(*dL, fabs(L - L0) / pscale);
    }
    ef_study_close(&s);
    return rc;
}

static int energy_error(void *ctx, const ef_solver_def *sd, double *e, ef_err *err)
{
    (void)ctx;
    double dp, dL;
    return energy_drift(sd, 1, 4.0, e, &dp, &dL, err);
}

int ef_verify_energy(const char *table, ef_conv *c, int *order, ef_err *err)
{
    int q, p;
    if (!ef_solver_erk_table_info(table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", table);
    *order = q;
    return ef_conv_ladder("erk", table, 0.2, energy_error, NULL, 1e-12, 1e-3, EF_CONV_PLAIN, c, err);
}

/* With A = B = gamma = gammabar = 0 the O step of baoab is the identity and
 * baoab is velocity Verlet (kick, drift, drift, kick): symplectic and of
 * order 2, its deterministic counterpart. */
int ef_verify_energy_baoab(ef_conv *c, ef_err *err)
{
    return ef_conv_ladder("baoab", "ARKODE_DORMAND_PRINCE_7_4_5", 0.2, energy_error, NULL, 1e-12, 1e-3, EF_CONV_PLAIN, c, err);
}

int ef_verify_momentum(double *dp_rel, double *dL_rel, double *dE_rel, ef_err *err)
{
    ef_solver_def sd = ef_study_erk(1e-10);
    sd.atol = 1e-12;
    return energy_drift(&sd, 0, 4.0, dE_rel, dp_rel, dL_rel, err);
}
