/* ef_verify — see ef_verify.h.  Inputs are deliberately not round
 * (l/d = 1.96, G = 1.3) so that no mistake hides behind a symmetry. */
#include "ef_verify.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_rng.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_potential.h"
#include "ef_shape.h"
#include "ef_sim.h"
#include "ef_solver.h"
#include "ef_system.h"

#define L_LEN 0.49 /* particle length, cm */
#define D_WID 0.25 /* width: l/d = 1.96 */

void ef_conv_fit(ef_conv *c)
{
    double lx[EF_CONV_MAX], ly[EF_CONV_MAX], c0, c1, cov00, cov01, cov11, sumsq;
    for (int k = 0; k < c->n; k++) lx[k] = log(c->h[k]), ly[k] = log(c->err[k]);
    gsl_fit_linear(lx, 1, ly, 1, (size_t)c->n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    c->slope = c1;
    c->slope_se = sqrt(cov11);
}

/* High orders reach their slope only at errors near rounding, so the order
 * is fitted with the first correction term of the error expansion,
 * e = C h^q (1 + D h + ...):  log e = log C + q log h + D h  (least squares,
 * gsl_multifit_linear; needs 4 or more points). */
void ef_conv_fit_corrected(ef_conv *c)
{
    gsl_matrix *X = gsl_matrix_alloc((size_t)c->n, 3), *cov = gsl_matrix_alloc(3, 3);
    gsl_vector *y = gsl_vector_alloc((size_t)c->n), *b = gsl_vector_alloc(3);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)c->n, 3);
    double chisq;
    for (int k = 0; k < c->n; k++) {
        gsl_matrix_set(X, (size_t)k, 0, 1.0);
        gsl_matrix_set(X, (size_t)k, 1, log(c->h[k]));
        gsl_matrix_set(X, (size_t)k, 2, c->h[k]);
        gsl_vector_set(y, (size_t)k, log(c->err[k]));
    }
    gsl_multifit_linear(X, y, b, cov, &chisq, w);
    c->slope = gsl_vector_get(b, 1);
    c->slope_se = sqrt(gsl_matrix_get(cov, 1, 1));
    gsl_multifit_linear_free(w);
    gsl_matrix_free(X), gsl_matrix_free(cov), gsl_vector_free(y), gsl_vector_free(b);
}

/* ---- a small simulation, defined without a case file ---------------- */

typedef struct sim {
    ef_sim *sim;
    ef_system *sys;
    const double *y; /* the state, current after each advance */
} sim;

static void sim_close(sim *s)
{
    ef_sim_free(s->sim);
    memset(s, 0, sizeof *s);
}

/* dom: NULL for no domain.  The studies measure the integrator's own step
 * control, so the run's automatic step bound is off. */
static int sim_open(sim *s, const ef_flow_def *fd, const ef_domain_def *dom, const ef_model *m,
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

static int sim_advance(sim *s, double t, ef_err *err) { return ef_sim_advance(s->sim, t, err); }

static ef_model one_particle(double gamma, double gammabar, ef_rotation rot)
{
    ef_model m = { 0 };
    m.n = 1, m.l = L_LEN, m.d = D_WID, m.m = 0.97, m.I = 0.25;
    m.gamma = gamma, m.gammabar = gammabar, m.eps0 = 1.0, m.wall_factor = 10.0;
    m.rotation = rot;
    return m;
}

static ef_solver_def erk_adaptive(double rtol)
{
    ef_solver_def d = { .kind = "erk", .table = "ARKODE_DORMAND_PRINCE_7_4_5", .rtol = rtol,
                         .atol = rtol * 1e-3 };
    return d;
}

/* ---- 1. potential ----------------------------------------------------- */

static double pair_U(const ef_bp_shape *s, double dx, double dy, double ti, double tj)
{
    ef_pair p;
    return ef_bp_pair(s, 1.0, dx, dy, cos(ti), sin(ti), cos(tj), sin(tj), &p) ? p.U : 0.0;
}

int ef_verify_potential(ef_conv *force, ef_conv *torque, double *sym, double *outside)
{
    ef_bp_shape s = ef_bp_shape_make(L_LEN, D_WID);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    if (!r) return EF_ENOMEM;
    gsl_rng_set(r, 1234);
    enum { NCONF = 40 };
    double conf[NCONF][4];
    int nc = 0;
    *sym = 0.0, *outside = 0.0;
    while (nc < NCONF) {
        double dx = (2 * gsl_rng_uniform(r) - 1) * 0.7, dy = (2 * gsl_rng_uniform(r) - 1) * 0.7;
        double ti = 2 * M_PI * gsl_rng_uniform(r), tj = 2 * M_PI * gsl_rng_uniform(r);
        ef_pair p, q;
        int in = ef_bp_pair(&s, 1.0, dx, dy, cos(ti), sin(ti), cos(tj), sin(tj), &p);
        if (!in) {
            /* outside the support: U must be exactly 0 (no force either) */
            *outside = fmax(*outside, fabs(pair_U(&s, dx, dy, ti, tj)));
            continue;
        }
        if (p.U < 1e-6) continue; /* keep q away from 1, where U is flat */
        ef_bp_pair(&s, 1.0, -dx, -dy, cos(tj), sin(tj), cos(ti), sin(ti), &q);
        double scale = fmax(1e-300, fabs(p.U) + hypot(p.fx, p.fy) + fabs(p.ti) + fabs(p.tj));
        *sym = fmax(*sym, (fabs(p.U - q.U) + fabs(p.fx + q.fx) + fabs(p.fy + q.fy)
                           + fabs(p.ti - q.tj) + fabs(p.tj - q.ti)) / scale);
        conf[nc][0] = dx, conf[nc][1] = dy, conf[nc][2] = ti, conf[nc][3] = tj;
        nc++;
    }
    gsl_rng_free(r);
    force->n = torque->n = 5;
    for (int k = 0; k < 5; k++) {
        double h = 1e-2 / pow(2.0, k);
        double ef = 0.0, et = 0.0;
        for (int c = 0; c < NCONF; c++) {
            double dx = conf[c][0], dy = conf[c][1], ti = conf[c][2], tj = conf[c][3];
            ef_pair p;
            ef_bp_pair(&s, 1.0, dx, dy, cos(ti), sin(ti), cos(tj), sin(tj), &p);
            /* D = r_j - r_i: moving r_i by +h moves D by -h, so
             * F_i = -dU/dx_i = +dU/dD_x */
            double fx = (pair_U(&s, dx + h, dy, ti, tj) - pair_U(&s, dx - h, dy, ti, tj)) / (2 * h);
            double fy = (pair_U(&s, dx, dy + h, ti, tj) - pair_U(&s, dx, dy - h, ti, tj)) / (2 * h);
            double Ti = -(pair_U(&s, dx, dy, ti + h, tj) - pair_U(&s, dx, dy, ti - h, tj)) / (2 * h);
            double Tj = -(pair_U(&s, dx, dy, ti, tj + h) - pair_U(&s, dx, dy, ti, tj - h)) / (2 * h);
            ef = fmax(ef, hypot(fx - p.fx, fy - p.fy));
            et = fmax(et, fmax(fabs(Ti - p.ti), fabs(Tj - p.tj)));
        }
        force->h[k] = torque->h[k] = h;
        force->err[k] = ef, torque->err[k] = et;
    }
    ef_conv_fit(force);
    ef_conv_fit(torque);
    return 0;
}

/* ---- 2. Jeffery orbit ------------------------------------------------- */

/* Time in [ta, tb] where the cubic Hermite interpolant of (y, y') crosses
 * `target` (bisection; the interpolant is accurate to O(dt^4)). */
static double hermite_cross(double ta, double ya, double da, double tb, double yb, double db,
                            double target)
{
    double h = tb - ta, lo = 0.0, hi = 1.0;
    for (int it = 0; it < 80; it++) {
        double s = 0.5 * (lo + hi), s2 = s * s, s3 = s2 * s;
        double v = (2 * s3 - 3 * s2 + 1) * ya + (s3 - 2 * s2 + s) * h * da
                   + (-2 * s3 + 3 * s2) * yb + (s3 - s2) * h * db;
        if ((v - target) * (ya - target) > 0) lo = s;
        else hi = s;
    }
    return ta + 0.5 * (lo + hi) * h;
}

/* Continuous psi(phi) = atan(tan(phi)/r) on the branch through 0. */
static double jeffery_psi(double phi, double r)
{
    double k = nearbyint(phi / M_PI);
    return atan(tan(phi - k * M_PI) / r) + k * M_PI;
}

/* Exact theta(t) in shear G for aspect ratio r, theta(0) = th0:
 * tan theta = -(1/r) tan(phi), phi = G r t/(r^2 + 1) + c. */
static double jeffery_exact(double G, double r, double th0, double t)
{
    double k = nearbyint(-th0 / M_PI);
    double c = atan(r * tan(-th0 - k * M_PI)) + k * M_PI; /* psi(c) = -th0 */
    return -jeffery_psi(G * r * t / (r * r + 1) + c, r);
}

/* theta' = -(G/(r^2+1)) (cos^2 + r^2 sin^2) */
static double jeffery_rate_exact(double G, double r, double th)
{
    double c = cos(th), s = sin(th);
    return -G / (r * r + 1) * (c * c + r * r * s * s);
}

int ef_verify_jeffery(double G, double r, double periods, double rtol, double *max_err,
                      double *period, double *period_exact, ef_err *err)
{
    ef_flow_def fd = { .kind = "shear", .rate = G };
    ef_model m = one_particle(0.7, 0.0, EF_ROT_JEFFERY);
    m.l = r * D_WID;
    ef_solver_def sd = erk_adaptive(rtol);
    const double th0 = 0.3;
    double y0[6] = { 0, 0, 0, 0, th0, 0 };
    sim s;
    int rc = sim_open(&s, &fd, NULL, &m, &sd, y0, err);
    if (rc) return rc;
    *period_exact = M_PI * (r * r + 1) / (G * r);
    const int per_period = 100;
    int nsteps = (int)(periods * per_period), crossings = 0;
    double dt = *period_exact / per_period, prev = th0, t_cross = NAN;
    *max_err = 0.0;
    for (int k = 1; k <= nsteps; k++) {
        double t = k * dt;
        if ((rc = sim_advance(&s, t, err))) break;
        *max_err = fmax(*max_err, fabs(s.y[4] - jeffery_exact(G, r, th0, t)));
        /* theta falls by pi per period: the j-th crossing of th0 - j pi */
        double target = th0 - (crossings + 1) * M_PI;
        if (prev > target && s.y[4] <= target) {
            crossings++;
            t_cross = hermite_cross(t - dt, prev, jeffery_rate_exact(G, r, prev), t, s.y[4],
                                    jeffery_rate_exact(G, r, s.y[4]), target);
        }
        prev = s.y[4];
    }
    *period = crossings ? t_cross / crossings : NAN;
    sim_close(&s);
    return rc;
}

/* ---- 3. inertial rotation ------------------------------------------- */

int ef_verify_inertial(double G, double r, const double *gammabar, int n, double *T,
                       double *T_pred, double *T_J, ef_err *err)
{
    const double kappa = G / (r * r + 1);
    *T_J = M_PI * (r * r + 1) / (G * r);
    for (int k = 0; k < n; k++) {
        ef_flow_def fd = { .kind = "shear", .rate = G };
        ef_model m = one_particle(0.7, gammabar[k], EF_ROT_INERTIAL);
        m.l = r * D_WID;
        ef_solver_def sd = erk_adaptive(1e-11);
        sd.atol = 1e-13;
        double th0 = 0.0;
        double y0[6] = { 0, 0, 0, 0, th0, jeffery_rate_exact(G, r, th0) };
        sim s;
        int rc = sim_open(&s, &fd, NULL, &m, &sd, y0, err);
        if (rc) return rc;
        /* let the fast transient (rate gammabar) die, then time 4 periods */
        double dt = *T_J / 200, t = 0, prev_t = 0, prev = th0, prev_om = y0[5];
        double t_skip = 30.0 / gammabar[k] + *T_J, first = NAN, last = NAN;
        int crossings = 0, j0 = -1;
        while (crossings < 5 && !rc) {
            t += dt;
            if ((rc = sim_advance(&s, t, err))) break;
            double jnow = floor(-s.y[4] / M_PI), jprev = floor(-prev / M_PI);
            if (t > t_skip && jnow > jprev) {
                double target = -jnow * M_PI;
                double tc = hermite_cross(prev_t, prev, prev_om, t, s.y[4], s.y[5], target);
                if (j0 < 0) j0 = (int)jnow, first = tc;
                last = tc;
                crossings++;
            }
            prev_t = t, prev = s.y[4], prev_om = s.y[5];
        }
        sim_close(&s);
        if (rc) return rc;
        T[k] = (last - first) / (crossings - 1);
        T_pred[k] = *T_J - 2 * M_PI * kappa * (r - 1) * (r - 1) / (gammabar[k] * gammabar[k]);
    }
    return 0;
}

/* ---- 4. translation ------------------------------------------------- */

/* Exact translation of one particle with friction gamma in u = (G y, 0)
 * (G = 0: uniform flow (ux, uy)), from r0, v0 (MODEL.md; derivation in
 * docs/verification.md). */
static void translation_exact(double gamma, double G, double ux, double uy, const double *y0,
                              double t, double *out)
{
    double e = exp(-gamma * t), om = -expm1(-gamma * t); /* 1 - e */
    double x0 = y0[0], yy0 = y0[1], vx0 = y0[2], vy0 = y0[3];
    if (G == 0.0) {
        out[0] = x0 + ux * t + (vx0 - ux) * om / gamma;
        out[1] = yy0 + uy * t + (vy0 - uy) * om / gamma;
        out[2] = ux + (vx0 - ux) * e;
        out[3] = uy + (vy0 - uy) * e;
        return;
    }
    double Yinf = yy0 + vy0 / gamma, K = vx0 - G * Yinf;
    out[1] = yy0 + vy0 * om / gamma;
    out[3] = vy0 * e;
    out[2] = G * Yinf - G * vy0 * t * e + K * e;
    out[0] = x0 + G * Yinf * t - G * vy0 * (om - gamma * t * e) / (gamma * gamma) + K * om / gamma;
}

static int translation_case(const char *kind, double rtol, double G, double ux, double uy,
                            double *maxerr, ef_err *err)
{
    ef_flow_def fd = { .kind = G != 0 ? "shear" : "uniform", .rate = G, .ux = ux, .uy = uy };
    const double gamma = 0.83;
    ef_model m = one_particle(gamma, 0.0, EF_ROT_JEFFERY);
    ef_solver_def sd = erk_adaptive(rtol);
    sd.kind = kind;
    double y0[6] = { 0.31, -0.17, 1.1, -0.6, 0.2, 0 }, ex[4];
    sim s;
    int rc = sim_open(&s, &fd, NULL, &m, &sd, y0, err);
    if (rc) return rc;
    *maxerr = 0;
    for (int k = 1; k <= 40 && !rc; k++) {
        double t = 0.2 * k;
        if ((rc = sim_advance(&s, t, err))) break;
        translation_exact(gamma, G, ux, uy, y0, t, ex);
        for (int c = 0; c < 4; c++) {
            double scale = fmax(1.0, fabs(ex[c]));
            *maxerr = fmax(*maxerr, fabs(s.y[c] - ex[c]) / scale);
        }
    }
    sim_close(&s);
    return rc;
}

int ef_verify_translation(const char *kind, double rtol, double *err_uniform, double *err_shear,
                          ef_err *err)
{
    int rc = translation_case(kind, rtol, 0.0, 1.7, -0.45, err_uniform, err);
    if (!rc) rc = translation_case(kind, rtol, 1.3, 0, 0, err_shear, err);
    return rc;
}

/* ---- 5. convergence orders ------------------------------------------ */

/* The exact test problem: one particle, rotation = jeffery, shear G = 1.3,
 * l/d = 1.96, friction 0.83, over T = 4 s.  The error is the max norm of
 * (x, y, vx, vy, theta) against the exact solution, largest over the
 * checkpoints t = 1, 2, 3, 4 s (one final time alone can sit near a sign
 * change of the error and spoil a slope). */
static const double ORDER_G = 1.3, ORDER_GAMMA = 0.83;
enum { ORDER_T = 4 };

static int exact_problem_error(const ef_solver_def *sd, double *e, ef_err *err)
{
    ef_flow_def fd = { .kind = "shear", .rate = ORDER_G };
    ef_model m = one_particle(ORDER_GAMMA, 0.0, EF_ROT_JEFFERY);
    double y0[6] = { 0.31, -0.17, 1.1, -0.6, 1.1, 0 }, ex[4];
    sim s;
    int rc = sim_open(&s, &fd, NULL, &m, sd, y0, err);
    if (rc) return rc;
    const double r = L_LEN / D_WID;
    *e = 0.0;
    for (int k = 1; k <= ORDER_T && !rc; k++) {
        if ((rc = sim_advance(&s, k, err))) break;
        translation_exact(ORDER_GAMMA, ORDER_G, 0, 0, y0, k, ex);
        *e = fmax(*e, fabs(s.y[4] - jeffery_exact(ORDER_G, r, y0[4], k)));
        for (int c = 0; c < 4; c++) *e = fmax(*e, fabs(s.y[c] - ex[c]));
    }
    sim_close(&s);
    return rc;
}

/* Fixed steps unit/n, n from a ladder (ratios 1.2 to 1.5); the order is
 * fitted over the finest six steps whose error lies in [lo, hi]: the
 * asymptotic range, above rounding.  At least 4 such steps are required. */
typedef int (*error_fn)(const ef_solver_def *sd, double *e, ef_err *err);

static int ladder_kind(const char *kind, const char *table, double unit, error_fn f, double lo,
                       double hi, ef_conv *c, ef_err *err)
{
    static const int ladder[] = { 1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 80,
                                  96, 128, 160, 192, 256, 320, 384, 512, 640, 768, 1024 };
    c->n = 0;
    for (size_t k = 0; k < sizeof ladder / sizeof ladder[0]; k++) {
        ef_solver_def sd = { .kind = kind, .table = table, .step = unit / ladder[k] };
        double e;
        int rc = f(&sd, &e, err);
        /* a step so coarse that a particle is shot through a wall is far
         * outside the asymptotic range: go on to the finer ones */
        if (rc == EF_EDOMAIN && c->n == 0) {
            err->code = 0, err->msg[0] = 0;
            continue;
        }
        if (rc) return rc;
        if (e > hi) continue;
        if (e < lo) break;
        if (c->n == EF_CONV_MAX) { /* keep the finest */
            memmove(c->h, c->h + 1, (EF_CONV_MAX - 1) * sizeof *c->h);
            memmove(c->err, c->err + 1, (EF_CONV_MAX - 1) * sizeof *c->err);
            c->n--;
        }
        c->h[c->n] = sd.step, c->err[c->n] = e, c->n++;
    }
    if (c->n < 4)
        return ef_err_set(err, EF_ESOLVER, "%s: only %d steps in the asymptotic range", table, c->n);
    /* fit the finest six: the coarse end of a high order is far from
     * asymptotic, and the error can change sign there */
    if (c->n > 6) {
        memmove(c->h, c->h + c->n - 6, 6 * sizeof *c->h);
        memmove(c->err, c->err + c->n - 6, 6 * sizeof *c->err);
        c->n = 6;
    }
    ef_conv_fit_corrected(c);
    return 0;
}

static int ladder_order(const char *table, double unit, error_fn f, double lo, double hi,
                        ef_conv *c, ef_err *err)
{
    return ladder_kind("erk", table, unit, f, lo, hi, c, err);
}

int ef_verify_erk_order(const char *table, ef_conv *c, int *order, ef_err *err)
{
    int q, p;
    if (!ef_erk_table_info(table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", table);
    *order = q;
    return ladder_order(table, 1.0, exact_problem_error, 5e-13, 1e-4, c, err);
}

int ef_verify_cvode_tol(const char *kind, ef_conv *c, ef_err *err)
{
    c->n = 8;
    for (int k = 0; k < c->n; k++) {
        double tol = 1e-3 / pow(10.0, k);
        ef_solver_def sd = { .kind = kind, .rtol = tol, .atol = tol * 1e-2 };
        c->h[k] = tol;
        int rc = exact_problem_error(&sd, &c->err[k], err);
        if (rc) return rc;
    }
    ef_conv_fit(c);
    return 0;
}

/* ---- 6. conservation --------------------------------------------------- */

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
    ef_model m = one_particle(0.0, 0.0, EF_ROT_INERTIAL);
    m.n = 5, m.m = 0.97, m.I = 0.0473, m.eps0 = 0.37, m.wall_factor = 10.0;
    return m;
}

static int energy_drift(const ef_solver_def *sd, int walls, double T, double *dE, double *dp,
                        double *dL, ef_err *err)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = cons_model();
    sim s;
    int rc = sim_open(&s, &fd, walls ? &CONS_BOX : NULL, &m, sd,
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
        rc = sim_advance(&s, 0.2 * k, err);
        if (rc) break;
        ef_system_momentum(s.sys, s.y, p, &L);
        *dE = fmax(*dE, fabs(ef_system_energy(s.sys, s.y) - E0) / escale);
        *dp = fmax(*dp, hypot(p[0] - p0[0], p[1] - p0[1]) / pscale);
        *dL = fmax(*dL, fabs(L - L0) / pscale);
    }
    sim_close(&s);
    return rc;
}

static int energy_error(const ef_solver_def *sd, double *e, ef_err *err)
{
    double dp, dL;
    return energy_drift(sd, 1, 4.0, e, &dp, &dL, err);
}

int ef_verify_energy(const char *table, ef_conv *c, int *order, ef_err *err)
{
    int q, p;
    if (!ef_erk_table_info(table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", table);
    *order = q;
    return ladder_order(table, 0.2, energy_error, 1e-12, 1e-3, c, err);
}

/* With A = B = gamma = gammabar = 0 the O step of baoab is the identity and
 * baoab is velocity Verlet (kick, drift, drift, kick): symplectic and of
 * order 2, its deterministic counterpart. */
int ef_verify_energy_baoab(ef_conv *c, ef_err *err)
{
    return ladder_kind("baoab", "ARKODE_DORMAND_PRINCE_7_4_5", 0.2, energy_error, 1e-12, 1e-3, c, err);
}

int ef_verify_momentum(double *dp_rel, double *dL_rel, double *dE_rel, ef_err *err)
{
    ef_solver_def sd = erk_adaptive(1e-10);
    sd.atol = 1e-12;
    return energy_drift(&sd, 0, 4.0, dE_rel, dp_rel, dL_rel, err);
}

/* ---- 7. Perrin --------------------------------------------------------- */

void ef_verify_perrin(const double *delta, int n, double (*rel)[4])
{
    const double L = 0.731, eta = 0.0113;
    for (int k = 0; k < n; k++) {
        ef_perrin p = ef_perrin_eval(L, L * (1 - delta[k]), eta);
        double t = 6 * M_PI * eta * L, r = 8 * M_PI * eta * L * L * L;
        rel[k][0] = fabs(p.Tt_L / t - 1), rel[k][1] = fabs(p.Tt_D / t - 1);
        rel[k][2] = fabs(p.Tr_L / r - 1), rel[k][3] = fabs(p.Tr_D / r - 1);
    }
}

/* ---- the study table -------------------------------------------------- */

static void print_conv(FILE *fp, const char *hname, const ef_conv *c)
{
    fprintf(fp, "    %12s  %12s  %8s\n", hname, "error", "order");
    for (int k = 0; k < c->n; k++) {
        if (k == 0) fprintf(fp, "    %12.5g  %12.4e  %8s\n", c->h[k], c->err[k], "");
        else
            fprintf(fp, "    %12.5g  %12.4e  %8.3f\n", c->h[k], c->err[k],
                    log(c->err[k - 1] / c->err[k]) / log(c->h[k - 1] / c->h[k]));
    }
    fprintf(fp, "    fitted slope %.3f +- %.3f\n", c->slope, c->slope_se);
}

static int verdict(FILE *fp, int ok, int *failed)
{
    fprintf(fp, "  -> %s\n\n", ok ? "PASS" : "FAIL");
    if (!ok) (*failed)++;
    return 0;
}

static int study_potential(FILE *fp, int *failed, ef_err *err)
{
    (void)err;
    ef_conv f, t;
    double sym, outside;
    if (ef_verify_potential(&f, &t, &sym, &outside)) return EF_ENOMEM;
    fprintf(fp, "potential: analytic force and torques vs central differences of U\n"
                "  (40 random pairs inside the support, l/d = 1.96)\n  force:\n");
    print_conv(fp, "FD step", &f);
    fprintf(fp, "  torque:\n");
    print_conv(fp, "FD step", &t);
    fprintf(fp, "  symmetry |U_ij - U_ji| + |F_i + F_j| + torque swap (relative): %.2e\n"
                "  largest |U| found with q >= 1: %g\n", sym, outside);
    return verdict(fp, fabs(f.slope - 2) < 0.2 && fabs(t.slope - 2) < 0.2 && sym < 1e-13
                           && outside == 0.0, failed);
}

static int study_jeffery(FILE *fp, int *failed, ef_err *err)
{
    double e, T, TJ;
    int rc = ef_verify_jeffery(1.3, 1.96, 3.0, 1e-10, &e, &T, &TJ, err);
    if (rc) return rc;
    fprintf(fp, "jeffery: one particle, rotation = jeffery, shear G = 1.3, r = l/d = 1.96, 3 periods\n"
                "  (erk DORMAND_PRINCE_7_4_5, rtol 1e-10)\n"
                "  max |theta - exact| = %.3e rad\n  period: measured %.10f s, exact pi (r^2+1)/(G r) = %.10f s"
                " (rel. diff %.2e)\n", e, T, TJ, fabs(T - TJ) / TJ);
    return verdict(fp, e < 1e-7 && fabs(T - TJ) / TJ < 1e-7, failed);
}

static int study_inertial(FILE *fp, int *failed, ef_err *err)
{
    const double gb[5] = { 8, 16, 32, 64, 128 };
    double T[5], Tp[5], TJ;
    int rc = ef_verify_inertial(1.3, 1.96, gb, 5, T, Tp, &TJ, err);
    if (rc) return rc;
    const double c2 = 2 * M_PI * (1.3 / (1.96 * 1.96 + 1)) * 0.96 * 0.96;
    fprintf(fp, "inertial: rotation period in shear G = 1.3, r = 1.96 vs Jeffery's T_J = %.8f s\n"
                "  T(gammabar) = T_J - 2 pi kappa (r-1)^2/gammabar^2 + O(gammabar^-4), "
                "2 pi kappa (r-1)^2 = %.6f\n", TJ, c2);
    fprintf(fp, "    %9s  %14s  %14s  %16s  %12s\n", "gammabar", "T measured", "T predicted",
            "(T_J-T) gb^2", "T - T_pred");
    for (int k = 0; k < 5; k++)
        fprintf(fp, "    %9g  %14.9f  %14.9f  %16.8f  %12.3e\n", gb[k], T[k], Tp[k],
                (TJ - T[k]) * gb[k] * gb[k], T[k] - Tp[k]);
    ef_conv c = { .n = 5 };
    for (int k = 0; k < 5; k++) c.h[k] = 1 / gb[k], c.err[k] = fabs(T[k] - Tp[k]);
    ef_conv_fit(&c);
    fprintf(fp, "  remainder |T - T_pred| against 1/gammabar: slope %.3f +- %.3f (expected 4)\n",
            c.slope, c.slope_se);
    return verdict(fp, fabs(c.slope - 4) < 0.4, failed);
}

static int study_translation(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "translation: one particle, gamma = 0.83, against the exact solutions\n"
                "    %12s  %8s  %14s  %14s\n", "solver", "rtol", "uniform flow", "shear G = 1.3");
    const char *kinds[3] = { "erk", "cvode-bdf", "cvode-adams" };
    int ok = 1;
    for (int k = 0; k < 3; k++) {
        double eu, es;
        int rc = ef_verify_translation(kinds[k], 1e-9, &eu, &es, err);
        if (rc) return rc;
        fprintf(fp, "    %12s  %8.0e  %14.3e  %14.3e\n", kinds[k], 1e-9, eu, es);
        ok &= eu < 1e-6 && es < 1e-6;
    }
    return verdict(fp, ok, failed);
}

static int study_order(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "order: fixed-step global error at T = 4 s on the exact shear + Jeffery problem\n"
                "  (one particle, G = 1.3, l/d = 1.96, gamma = 0.83); measured order vs the table's\n");
    int ok = 1;
    for (int i = 0; ef_erk_table_name(i); i++) {
        ef_conv c;
        int q;
        int rc = ef_verify_erk_order(ef_erk_table_name(i), &c, &q, err);
        if (rc) return rc;
        int good = fabs(c.slope - q) < 0.3;
        fprintf(fp, "  %s (order %d): %s\n", ef_erk_table_name(i), q, good ? "ok" : "OFF");
        print_conv(fp, "step (s)", &c);
        ok &= good;
    }
    return verdict(fp, ok, failed);
}

static int study_cvode(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "cvode: error of the same exact problem against the relative tolerance\n");
    int ok = 1;
    const char *kinds[2] = { "cvode-bdf", "cvode-adams" };
    for (int k = 0; k < 2; k++) {
        ef_conv c;
        int rc = ef_verify_cvode_tol(kinds[k], &c, err);
        if (rc) return rc;
        fprintf(fp, "  %s:\n", kinds[k]);
        print_conv(fp, "rtol", &c);
        int good = c.slope > 0.7 && c.err[c.n - 1] < c.err[0] * 1e-4;
        ok &= good;
    }
    return verdict(fp, ok, failed);
}

static const char *const energy_tables[] = {
    "ARKODE_HEUN_EULER_2_1_2", "ARKODE_BOGACKI_SHAMPINE_4_2_3", "ARKODE_ZONNEVELD_5_3_4",
    "ARKODE_DORMAND_PRINCE_7_4_5",
};

static int study_conservation(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "conservation: 5 particles colliding with each other and with box walls,\n"
                "  gamma = gammabar = 0, no flow, no noise, over 4 s; max relative energy drift\n");
    int ok = 1;
    for (size_t i = 0; i < sizeof energy_tables / sizeof energy_tables[0]; i++) {
        ef_conv c;
        int q;
        int rc = ef_verify_energy(energy_tables[i], &c, &q, err);
        if (rc) return rc;
        int good = fabs(c.slope - q) < 0.3;
        fprintf(fp, "  %s (order %d): %s\n", energy_tables[i], q, good ? "ok" : "OFF");
        print_conv(fp, "step (s)", &c);
        ok &= good;
    }
    ef_conv cb;
    int rcb = ef_verify_energy_baoab(&cb, err);
    if (rcb) return rcb;
    int goodb = fabs(cb.slope - 2) < 0.3;
    fprintf(fp, "  baoab with A = B = 0 (velocity Verlet, order 2): %s\n", goodb ? "ok" : "OFF");
    print_conv(fp, "step (s)", &cb);
    ok &= goodb;
    double dp, dL, dE;
    int rc = ef_verify_momentum(&dp, &dL, &dE, err);
    if (rc) return rc;
    fprintf(fp, "  without walls (erk adaptive, rtol 1e-10): relative drift of momentum %.2e,\n"
                "  angular momentum m sum r x v + I sum omega %.2e, energy %.2e\n", dp, dL, dE);
    ok &= dp < 1e-12 && dL < 1e-7 && dE < 1e-7;
    return verdict(fp, ok, failed);
}

static int study_perrin(FILE *fp, int *failed, ef_err *err)
{
    (void)err;
    const double delta[4] = { 1e-1, 1e-2, 1e-3, 1e-4 };
    double rel[4][4];
    ef_verify_perrin(delta, 4, rel);
    fprintf(fp, "perrin: sphere limits T_t -> 6 pi eta L, T_r -> 8 pi eta L^3 as D -> L\n"
                "    %10s  %10s  %10s  %10s  %10s\n", "1 - D/L", "T_t^L", "T_t^D", "T_r^L", "T_r^D");
    for (int k = 0; k < 4; k++)
        fprintf(fp, "    %10.0e  %10.2e  %10.2e  %10.2e  %10.2e\n", delta[k], rel[k][0], rel[k][1],
                rel[k][2], rel[k][3]);
    ef_perrin p = ef_perrin_eval(0.98, 0.50, 0.01);
    fprintf(fp, "  the paper's table (semi-axes 0.98, 0.50 cm, eta = 0.01, m = 0.97, I = 0.25):\n"
                "    gamma_t^L %.3f  gamma_t^D %.3f  gamma_r^L %.3f  gamma_r^D %.3f\n"
                "    (paper: 0.11, 0.12, 0.2, 1.36 read as 0.36)\n",
                p.Tt_L / 0.97, p.Tt_D / 0.97, p.Tr_L / 0.25, p.Tr_D / 0.25);
    int ok = 1;
    for (int c = 0; c < 4; c++) ok &= rel[3][c] < 1e-3 && rel[3][c] < rel[2][c];
    ok &= fabs(p.Tt_L / 0.97 - 0.116) < 5e-4 && fabs(p.Tt_D / 0.97 - 0.133) < 5e-4
          && fabs(p.Tr_L / 0.25 - 0.200) < 5e-4 && fabs(p.Tr_D / 0.25 - 0.364) < 5e-4;
    return verdict(fp, ok, failed);
}

static const char *const sde_kinds[] = { "lie", "strang", "baoab", "em" };

static int study_strong(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "strong: 256 free particles in shear G = 1.3 (A = 0.4, B = 0.7), T = 2 s, one Brownian\n"
                "  path per particle shared by all steps; rms state error against each kind's own\n"
                "  run at h = T/2048 (additive noise: order 1 expected)\n");
    int ok = 1;
    for (int k = 0; k < 4; k++) {
        ef_conv c;
        int rc = ef_verify_strong(sde_kinds[k], &c, err);
        if (rc) return rc;
        fprintf(fp, "  %s:\n", sde_kinds[k]);
        print_conv(fp, "step (s)", &c);
        ok &= fabs(c.slope - 1.0) < 0.2;
    }
    return verdict(fp, ok, failed);
}

static int study_weak(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "weak: E[vx^2] + E[x^2]/T^2 at T = 2 s, uniform flow (exact OU moments), 8000 paths;\n"
                "  bias = coupled mean of f(X_h) - f(X_ref) on shared paths, +- its standard error;\n"
                "  order = slope of log |bias| weighted by precision, +- its statistical error\n");
    const double want[4] = { 1, 2, 2, 1 }, tol[4] = { 0.25, 0.3, 0.5, 0.25 };
    int ok = 1;
    for (int k = 0; k < 4; k++) {
        ef_weak w;
        int rc = ef_verify_weak(sde_kinds[k], 8000, &w, err);
        if (rc) return rc;
        fprintf(fp, "  %s: fine run E f = %.5f +- %.5f, exact %.5f\n", sde_kinds[k], w.ref, w.ref_se,
                w.exact);
        fprintf(fp, "    %12s  %12s  %10s  %12s\n", "step (s)", "bias", "s.e.", "run time (s)");
        for (int j = 0; j < w.c.n; j++)
            fprintf(fp, "    %12.5g  %12.4e  %10.2e  %12.3f\n", w.c.h[j], w.bias[j], w.bias_se[j],
                    w.seconds[j]);
        fprintf(fp, "    weak order %.3f +- %.3f\n", w.c.slope, w.c.slope_se);
        ok &= fabs(w.c.slope - want[k]) < tol[k] && fabs(w.ref - w.exact) < 4 * w.ref_se;
    }
    return verdict(fp, ok, failed);
}

typedef struct study {
    const char *name, *doc;
    int (*run)(FILE *fp, int *failed, ef_err *err);
} study;

static const study studies[] = {
    { "potential", "force and torque vs finite differences of U; symmetry; compact support",
      study_potential },
    { "jeffery", "Jeffery orbit in shear vs the exact theta(t) and period", study_jeffery },
    { "inertial", "inertial rotation period -> Jeffery's as gammabar grows", study_inertial },
    { "translation", "translation in uniform and shear flow vs exact solutions", study_translation },
    { "order", "fixed-step convergence order of every ERK table", study_order },
    { "cvode", "CVODE BDF and Adams error against tolerance", study_cvode },
    { "conservation", "energy drift at the integrator's order; momentum, angular momentum",
      study_conservation },
    { "perrin", "Perrin friction sphere limits and the paper's table", study_perrin },
    { "strong", "strong order of lie, strang, baoab, em on a shared Brownian path", study_strong },
    { "weak", "weak order of lie, strang, baoab, em against exact OU moments", study_weak },
};
enum { NSTUDIES = sizeof studies / sizeof studies[0] };

void ef_verify_list(FILE *fp)
{
    for (int k = 0; k < NSTUDIES; k++) fprintf(fp, "  %-13s %s\n", studies[k].name, studies[k].doc);
}

int ef_verify_run(const char *name, FILE *fp, int *failed, ef_err *err)
{
    int found = 0;
    *failed = 0;
    for (int k = 0; k < NSTUDIES; k++) {
        if (name && strcmp(name, studies[k].name)) continue;
        found = 1;
        int rc = studies[k].run(fp, failed, err);
        if (rc) return ef_err_prefix(err, "verify %s", studies[k].name);
        fflush(fp);
    }
    if (!found) {
        char names[256] = "";
        for (int k = 0; k < NSTUDIES; k++) {
            strcat(names, k ? ", " : "");
            strcat(names, studies[k].name);
        }
        return ef_err_set(err, EF_EINPUT, "unknown study '%s' (expected one of: %s)", name, names);
    }
    fprintf(fp, "%d stud%s failed\n", *failed, *failed == 1 ? "y" : "ies");
    return 0;
}
