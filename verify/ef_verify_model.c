/* ef_verify_model — see ef_verify_model.h. */
#include "ef_verify_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "ef_exact.h"
#include "ef_potential.h"
#include "ef_shape.h"
#include "ef_study.h"

/* ---- 1. potential ----------------------------------------------------- */

static double pair_U(const ef_bp_shape *s, double dx, double dy, double ti, double tj)
{
    ef_pair p;
    return ef_bp_pair(s, 1.0, dx, dy, cos(ti), sin(ti), cos(tj), sin(tj), &p) ? p.U : 0.0;
}

int ef_verify_potential(ef_conv *force, ef_conv *torque, double *sym, double *outside)
{
    ef_bp_shape s = ef_bp_shape_make(EF_STUDY_L, EF_STUDY_D);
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
        if (!in) continue;
        if (p.U < 1e-6) continue; /* keep q away from 1, where U is flat */
        ef_bp_pair(&s, 1.0, -dx, -dy, cos(tj), sin(tj), cos(ti), sin(ti), &q);
        double scale = fmax(1e-300, fabs(p.U) + hypot(p.fx, p.fy) + fabs(p.ti) + fabs(p.tj));
        *sym = fmax(*sym, (fabs(p.U - q.U) + fabs(p.fx + q.fx) + fabs(p.fy + q.fy)
                           + fabs(p.ti - q.tj) + fabs(p.tj - q.ti)) / scale);
        conf[nc][0] = dx, conf[nc][1] = dy, conf[nc][2] = ti, conf[nc][3] = tj;
        nc++;
    }
    /* beyond the cut-off, whatever the angles and the direction, U must be
     * exactly 0: the cell list relies on it */
    for (int k = 0; k < 10000; k++) {
        double phi = 2 * M_PI * gsl_rng_uniform(r), ti = 2 * M_PI * gsl_rng_uniform(r);
        double tj = 2 * M_PI * gsl_rng_uniform(r), D = (1 + 1e-9) * ef_bp_cutoff(EF_STUDY_L);
        *outside = fmax(*outside, fabs(pair_U(&s, D * cos(phi), D * sin(phi), ti, tj)));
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

int ef_verify_jeffery(double G, double r, double periods, double rtol, double *max_err,
                      double *period, double *period_exact, ef_err *err)
{
    ef_flow_def fd = { .kind = "shear", .rate = G };
    ef_model m = ef_study_particle(0.7, 0.0, EF_ROT_JEFFERY);
    m.l = r * EF_STUDY_D;
    ef_solver_def sd = ef_study_erk(rtol);
    const double th0 = 0.3;
    double y0[6] = { 0, 0, 0, 0, th0, 0 };
    ef_study s;
    int rc = ef_study_open(&s, &fd, NULL, &m, &sd, y0, err);
    if (rc) return rc;
    *period_exact = M_PI * (r * r + 1) / (G * r);
    const int per_period = 100;
    int nsteps = (int)(periods * per_period), crossings = 0;
    double dt = *period_exact / per_period, prev = th0, t_cross = NAN;
    *max_err = 0.0;
    for (int k = 1; k <= nsteps; k++) {
        double t = k * dt;
        if ((rc = ef_study_advance(&s, t, err))) break;
        *max_err = fmax(*max_err, fabs(s.y[4] - ef_exact_jeffery_theta(G, r, th0, t)));
        /* theta falls by pi per period: the j-th crossing of th0 - j pi */
        double target = th0 - (crossings + 1) * M_PI;
        if (prev > target && s.y[4] <= target) {
            crossings++;
            t_cross = ef_exact_hermite_cross(t - dt, prev, ef_exact_jeffery_rate(G, r, prev), t, s.y[4],
                                    ef_exact_jeffery_rate(G, r, s.y[4]), target);
        }
        prev = s.y[4];
    }
    *period = crossings ? t_cross / crossings : NAN;
    ef_study_close(&s);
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
        ef_model m = ef_study_particle(0.7, gammabar[k], EF_ROT_INERTIAL);
        m.l = r * EF_STUDY_D;
        ef_solver_def sd = ef_study_erk(1e-11);
        sd.atol = 1e-13;
        double th0 = 0.0;
        double y0[6] = { 0, 0, 0, 0, th0, ef_exact_jeffery_rate(G, r, th0) };
        ef_study s;
        int rc = ef_study_open(&s, &fd, NULL, &m, &sd, y0, err);
        if (rc) return rc;
        /* let the fast transient (rate gammabar) die, then time 4 periods */
        double dt = *T_J / 200, t = 0, prev_t = 0, prev = th0, prev_om = y0[5];
        double t_skip = 30.0 / gammabar[k] + *T_J, first = NAN, last = NAN;
        int crossings = 0, j0 = -1;
        while (crossings < 5 && !rc) {
            t += dt;
            if ((rc = ef_study_advance(&s, t, err))) break;
            double jnow = floor(-s.y[4] / M_PI), jprev = floor(-prev / M_PI);
            if (t > t_skip && jnow > jprev) {
                double target = -jnow * M_PI;
                double tc = ef_exact_hermite_cross(prev_t, prev, prev_om, t, s.y[4], s.y[5], target);
                if (j0 < 0) j0 = (int)jnow, first = tc;
                last = tc;
                crossings++;
            }
            prev_t = t, prev = s.y[4], prev_om = s.y[5];
        }
        ef_study_close(&s);
        if (rc) return rc;
        T[k] = (last - first) / (crossings - 1);
        T_pred[k] = *T_J - 2 * M_PI * kappa * (r - 1) * (r - 1) / (gammabar[k] * gammabar[k]);
    }
    return 0;
}

/* ---- 4. translation ------------------------------------------------- */

static int translation_case(const char *kind, double rtol, double G, double ux, double uy,
                            double *maxerr, ef_err *err)
{
    ef_flow_def fd = { .kind = G != 0 ? "shear" : "uniform", .rate = G, .ux = ux, .uy = uy };
    const double gamma = 0.83;
    ef_model m = ef_study_particle(gamma, 0.0, EF_ROT_JEFFERY);
    ef_solver_def sd = ef_study_erk(rtol);
    sd.kind = kind;
    double y0[6] = { 0.31, -0.17, 1.1, -0.6, 0.2, 0 }, ex[4];
    ef_study s;
    int rc = ef_study_open(&s, &fd, NULL, &m, &sd, y0, err);
    if (rc) return rc;
    *maxerr = 0;
    for (int k = 1; k <= 40 && !rc; k++) {
        double t = 0.2 * k;
        if ((rc = ef_study_advance(&s, t, err))) break;
        ef_exact_translation(gamma, G, ux, uy, y0, t, ex);
        for (int c = 0; c < 4; c++) {
            double scale = fmax(1.0, fabs(ex[c]));
            *maxerr = fmax(*maxerr, fabs(s.y[c] - ex[c]) / scale);
        }
    }
    ef_study_close(&s);
    return rc;
}

int ef_verify_translation(const char *kind, double rtol, double *err_uniform, double *err_shear,
                          ef_err *err)
{
    int rc = translation_case(kind, rtol, 0.0, 1.7, -0.45, err_uniform, err);
    if (!rc) rc = translation_case(kind, rtol, 1.3, 0, 0, err_shear, err);
    return rc;
}

/* ---- 7. Perrin --------------------------------------------------------- */

void ef_verify_perrin(const double *delta, int n, double (*rel)[4])
{
    const double L = 0.731, eta = 0.0113;
    for (int k = 0; k < n; k++) {
        ef_shape_perrin p = ef_shape_perrin_eval(L, L * (1 - delta[k]), eta);
        double t = 6 * M_PI * eta * L, r = 8 * M_PI * eta * L * L * L;
        rel[k][0] = fabs(p.Tt_L / t - 1), rel[k][1] = fabs(p.Tt_D / t - 1);
        rel[k][2] = fabs(p.Tr_L / r - 1), rel[k][3] = fabs(p.Tr_D / r - 1);
    }
}
