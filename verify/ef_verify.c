/* ef_verify — see ef_verify.h: the pass criteria, and each study's table
 * as `ellipflow verify` prints it. */
#include "ef_verify.h"

#include <math.h>
#include <string.h>

#include "ef_shape.h"
#include "ef_solver.h"
#include "ef_verify_model.h"
#include "ef_verify_order.h"
#include "ef_verify_periodic.h"
#include "ef_verify_sde.h"
#include "ef_verify_stability.h"

/* ---- pass criteria (ef_verify.h) ---------------------------------------- */

int ef_verify_potential_ok(const ef_conv *f, const ef_conv *t, double sym, double outside)
{
    return fabs(f->slope - 2) < 0.1 && fabs(t->slope - 2) < 0.1 && f->err[f->n - 1] < 1e-3
           && t->err[t->n - 1] < 1e-3 && sym < 1e-13 && outside == 0.0;
}

int ef_verify_jeffery_ok(double e, double T, double TJ) { return e < 1e-7 && fabs(T - TJ) / TJ < 1e-7; }

int ef_verify_inertial_ok(double G, double r, const double *gb, int n, const double *T,
                          const double *Tp, double TJ, double *slope)
{
    const double c2 = 2 * M_PI * (G / (r * r + 1)) * (r - 1) * (r - 1);
    ef_conv c = { .n = n };
    int ok = n >= 3 && n <= EF_CONV_MAX;
    for (int k = 0; ok && k < n; k++) {
        /* the correction term is right to O(gammabar^-2) relative */
        ok &= fabs((TJ - T[k]) * gb[k] * gb[k] - c2) / c2 < 20.0 / (gb[k] * gb[k]);
        c.h[k] = 1 / gb[k], c.err[k] = fabs(T[k] - Tp[k]);
    }
    if (!ok) return 0;
    ef_conv_fit(&c);
    *slope = c.slope;
    return fabs(c.slope - 4) < 0.4;
}

int ef_verify_translation_ok(double eu, double es) { return eu < 1e-6 && es < 1e-6; }

int ef_verify_order_ok(const ef_conv *c, int order) { return fabs(c->slope - order) < 0.3; }

int ef_verify_order_at_least_ok(const ef_conv *c, int order) { return c->slope > order - 0.3; }

int ef_verify_order_separation_ok(double kw, double bs) { return fabs(kw / bs - 1) > 0.05; }

int ef_verify_cvode_ok(const ef_conv *c) { return c->slope > 0.7 && c->err[c->n - 1] < c->err[0] * 1e-4; }

int ef_verify_momentum_ok(double dp, double dL, double dE) { return dp < 1e-12 && dL < 1e-7 && dE < 1e-7; }

int ef_verify_periodic_ok(double pair_rel, double dp, double dE, int cross_box, int seam_contacts,
                          double theta_err, double x_err, int cross_channel)
{
    return pair_rel < 1e-12 && dp < 1e-12 && dE < 1e-7 && cross_box >= 5 && seam_contacts >= 5 && theta_err < 1e-7
           && x_err < 1e-7 && cross_channel >= 10;
}

int ef_verify_perrin_ok(int n, const double (*rel)[4])
{
    int ok = n >= 2;
    for (int c = 0; ok && c < 4; c++) {
        for (int k = 1; k < n; k++) {
            double ratio = rel[k - 1][c] / rel[k][c]; /* first order in 1 - D/L */
            ok &= ratio > 8 && ratio < 12;
        }
        ok &= rel[n - 1][c] < 1e-3;
    }
    return ok;
}

int ef_verify_strong_ok(const ef_conv *c)
{
    return fabs(c->slope - 1.0) < 0.2 && c->err[c->n - 1] < c->err[0] / 8;
}

int ef_verify_weak_ok(const char *kind, const ef_verify_weak_result *w)
{
    static const char *const kinds[4] = { "lie", "strang", "baoab", "em" };
    static const double want[4] = { 1, 2, 2, 1 };
    for (int k = 0; k < 4; k++)
        if (!strcmp(kind, kinds[k]))
            return fabs(w->c.slope - want[k]) < 4 * w->c.slope_se + 0.1 && fabs(w->ref - w->exact) < 4 * w->ref_se;
    return 0;
}

static int limit_ok(double theory, double measured)
{
    if (isinf(theory) || theory == 0) return measured == theory;
    return fabs(measured / theory - 1) < 0.01;
}

int ef_verify_stiffness_ok(const long *bdf, const long *erk, const double *dtheta, int n)
{
    int ok = n >= 2;
    for (int k = 1; ok && k < n; k++) {
        /* gammabar ten times larger: BDF within 2 times its steps at the
         * smallest, the explicit table at least 5 times its own; the
         * distance from Jeffery's orbit at least 5 times smaller until it
         * reaches the integration's own error at rtol 1e-6 (1e-6 to 1e-5
         * rad) */
        ok &= bdf[k] <= 2 * bdf[0] && erk[k] >= 5 * erk[k - 1] && dtheta[k] <= fmax(dtheta[k - 1] / 5, 1e-5);
    }
    return ok;
}

int ef_verify_stability_ok(const ef_stability *st)
{
    return limit_ok(st->real_theory, st->real_measured) && limit_ok(st->imag_theory, st->imag_measured);
}

/* ---- the study table ------------------------------------------------------ */

/* the table of c; its third column is the local slope between neighbours,
 * an order for steps and an error-against-tolerance slope for rtols */
static void print_conv_as(FILE *fp, const char *hname, const char *slope_name, const ef_conv *c)
{
    fprintf(fp, "    %12s  %12s  %8s\n", hname, "error", slope_name);
    for (int k = 0; k < c->n; k++) {
        if (k == 0) fprintf(fp, "    %12.5g  %12.4e  %8s\n", c->h[k], c->err[k], "");
        else
            fprintf(fp, "    %12.5g  %12.4e  %8.3f\n", c->h[k], c->err[k],
                    log(c->err[k - 1] / c->err[k]) / log(c->h[k - 1] / c->h[k]));
    }
    fprintf(fp, "    fitted slope %.3f +- %.3f\n", c->slope, c->slope_se);
}

static void print_conv(FILE *fp, const char *hname, const ef_conv *c) { print_conv_as(fp, hname, "order", c); }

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
                "  largest |U| at (1 + 1e-9) x the cut-off sqrt(2) l, 10000 random pairs: %g\n", sym, outside);
    return verdict(fp, ef_verify_potential_ok(&f, &t, sym, outside), failed);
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
    return verdict(fp, ef_verify_jeffery_ok(e, T, TJ), failed);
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
    double slope;
    return verdict(fp, ef_verify_inertial_ok(1.3, 1.96, gb, 5, T, Tp, TJ, &slope), failed);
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
        ok &= ef_verify_translation_ok(eu, es);
    }
    return verdict(fp, ok, failed);
}

static int study_order(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "order: fixed-step global error over T = 4 s on two exact problems, one particle with\n"
                "  rotation = jeffery, l/d = 1.96, gamma = 0.83:\n"
                "  shear (G = 1.3): linear translation dominates, the stability polynomial's order: the\n"
                "    measured order within 0.3 of the table's;\n"
                "  nonlinear: launched across a plane Poiseuille flow (U = 2.3 cm/s, gap 3.1 cm,\n"
                "    vy0 = 0.5 cm/s): u(y) quadratic, theta driven by u'(y), every order condition in\n"
                "    play: the measured order at least the table's less 0.3\n");
    int ok = 1;
    for (int i = 0; ef_solver_erk_table_name(i); i++) {
        ef_conv c, cn;
        int q;
        int rc = ef_verify_erk_order(ef_solver_erk_table_name(i), &c, &q, err);
        if (!rc) rc = ef_verify_erk_order_nonlinear(ef_solver_erk_table_name(i), &cn, &q, err);
        if (rc) return rc;
        int good = ef_verify_order_ok(&c, q), goodn = ef_verify_order_at_least_ok(&cn, q);
        fprintf(fp, "  %s (order %d): shear %.3f %s, nonlinear %.3f %s\n", ef_solver_erk_table_name(i), q, c.slope,
                good ? "ok" : "OFF", cn.slope, goodn ? "ok" : "OFF");
        print_conv(fp, "step (s)", &cn);
        ok &= good && goodn;
    }
    const double h = 1.0 / 1024;
    double kw, bs, kwl, bsl;
    int rc = ef_verify_order_separation(h, &kw, &bs, &kwl, &bsl, err);
    if (rc) return rc;
    int sep = ef_verify_order_separation_ok(kw, bs);
    fprintf(fp, "  (the table above: the nonlinear problem's ladder)\n"
                "  the nonlinear problem tests what the linear one cannot: at h = 1/1024 s Knoth-Wolke's error\n"
                "  is %.4e, Bogacki-Shampine's %.4e (ratio %.3f; they must differ by 5 %%: %s).  On the\n"
                "  shear problem they are %.4e and %.4e (ratio %.6f): every 3-stage third-order table has\n"
                "  one stability polynomial, so a linear problem cannot tell them apart\n",
            kw, bs, kw / bs, sep ? "ok" : "OFF", kwl, bsl, kwl / bsl);
    ok &= sep;
    return verdict(fp, ok, failed);
}

static int study_cvode(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "cvode: error of the same exact problem against the relative tolerance; pass rule\n"
                "  (ef_verify_cvode_ok): the error falls at least 1e4-fold over rtol 1e-3 .. 1e-10 and its\n"
                "  fitted slope against rtol exceeds 0.7.  CVODE controls each step's local error, not the\n"
                "  global one, so the local slopes between neighbouring tolerances scatter (0.3 to 1.7):\n"
                "  the fitted slope over all eight is the measure\n");
    int ok = 1;
    const char *kinds[2] = { "cvode-bdf", "cvode-adams" };
    for (int k = 0; k < 2; k++) {
        ef_conv c;
        int rc = ef_verify_cvode_tol(kinds[k], &c, err);
        if (rc) return rc;
        int good = ef_verify_cvode_ok(&c);
        fprintf(fp, "  %s: %s\n", kinds[k], good ? "ok" : "OFF");
        print_conv_as(fp, "rtol", "slope", &c);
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
        int good = ef_verify_order_ok(&c, q);
        fprintf(fp, "  %s (order %d): %s\n", energy_tables[i], q, good ? "ok" : "OFF");
        print_conv(fp, "step (s)", &c);
        ok &= good;
    }
    ef_conv cb;
    int rcb = ef_verify_energy_baoab(&cb, err);
    if (rcb) return rcb;
    int goodb = ef_verify_order_ok(&cb, 2);
    fprintf(fp, "  baoab with A = B = 0 (velocity Verlet, order 2): %s\n", goodb ? "ok" : "OFF");
    print_conv(fp, "step (s)", &cb);
    ok &= goodb;
    double dp, dL, dE;
    int rc = ef_verify_momentum(&dp, &dL, &dE, err);
    if (rc) return rc;
    fprintf(fp, "  without walls (erk adaptive, rtol 1e-10): relative drift of momentum %.2e,\n"
                "  angular momentum m sum r x v + I sum omega %.2e, energy %.2e\n", dp, dL, dE);
    ok &= ef_verify_momentum_ok(dp, dL, dE);
    return verdict(fp, ok, failed);
}

static int study_periodic(FILE *fp, int *failed, ef_err *err)
{
    double rel, dp, dE, te, xe;
    int cb, cc, nc, ns, rc;
    if ((rc = ef_verify_periodic_pair(&rel, err)) || (rc = ef_verify_periodic_momentum(&dp, &dE, &cb, &nc, &ns, err))
        || (rc = ef_verify_periodic_jeffery(&te, &xe, &cc, err)))
        return rc;
    fprintf(fp, "periodic: the minimum image and the unwrapped state (periodic, periodic-channel)\n"
                "  a pair across the x, y seams and the corner, a particle on a wall at the seam, against\n"
                "  the same configurations inside the cell: largest relative difference %.2e (below 1e-12)\n"
                "  12 particles in a 2.3 x 2.2 cm periodic box, gamma = 0, no walls, 4 s: momentum drift %.2e\n"
                "  (below 1e-12), energy %.2e (below 1e-7), %d seam crossings (at least 5), %d contacts at\n"
                "  the 40 samples, %d of them across a seam (at least 5)\n"
                "  Jeffery orbit carried along a 2.2 cm periodic channel, 3 periods: |theta - exact| %.2e,\n"
                "  |x - (x0 + G y0 t)| %.2e cm (unwrapped; both below 1e-7), %d crossings (at least 10)\n",
            rel, dp, dE, cb, nc, ns, te, xe, cc);
    return verdict(fp, ef_verify_periodic_ok(rel, dp, dE, cb, ns, te, xe, cc), failed);
}

static int study_perrin(FILE *fp, int *failed, ef_err *err)
{
    (void)err;
    const double delta[4] = { 1e-1, 1e-2, 1e-3, 1e-4 };
    double rel[4][4];
    ef_verify_perrin(delta, 4, rel);
    fprintf(fp, "perrin: sphere limits T_t -> t = 6 pi eta L, T_r -> r = 8 pi eta L^3 as D -> L;\n"
                "  the relative distance of each coefficient from its sphere limit:\n"
                "    %10s  %10s  %10s  %10s  %10s\n", "1 - D/L", "|T_t^L/t-1|", "|T_t^D/t-1|", "|T_r^L/r-1|",
            "|T_r^D/r-1|");
    for (int k = 0; k < 4; k++)
        fprintf(fp, "    %10.0e  %10.2e  %10.2e  %10.2e  %10.2e\n", delta[k], rel[k][0], rel[k][1],
                rel[k][2], rel[k][3]);
    ef_shape_perrin p = ef_shape_perrin_eval(0.98, 0.50, 0.01);
    fprintf(fp, "  the paper's table (semi-axes 0.98, 0.50 cm, eta = 0.01, m = 0.97, I = 0.25):\n"
                "    gamma_t^L %.3f  gamma_t^D %.3f  gamma_r^L %.3f  gamma_r^D %.3f\n"
                "    (paper: 0.11, 0.12, 0.2, 1.36 read as 0.36)\n",
                p.Tt_L / 0.97, p.Tt_D / 0.97, p.Tr_L / 0.25, p.Tr_D / 0.25);
    int ok = ef_verify_perrin_ok(4, (const double (*)[4])rel);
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
        ok &= ef_verify_strong_ok(&c);
    }
    return verdict(fp, ok, failed);
}

static int study_weak(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "weak: E[vx^2] + E[x^2]/T^2 at T = 2 s, uniform flow (exact OU moments), 8000 paths;\n"
                "  bias = coupled mean of f(X_h) - f(X_ref) on shared paths, +- its standard error;\n"
                "  order = slope of log |bias| weighted by precision, +- its statistical error\n");
    int ok = 1;
    for (int k = 0; k < 4; k++) {
        ef_verify_weak_result w;
        int rc = ef_verify_weak(sde_kinds[k], 8000, &w, err);
        if (rc) return rc;
        fprintf(fp, "  %s: fine run E f = %.5f +- %.5f, exact %.5f\n", sde_kinds[k], w.ref, w.ref_se,
                w.exact);
        fprintf(fp, "    %12s  %12s  %10s  %12s\n", "step (s)", "bias", "s.e.", "run time (s)");
        for (int j = 0; j < w.c.n; j++)
            fprintf(fp, "    %12.5g  %12.4e  %10.2e  %12.3f\n", w.c.h[j], w.bias[j], w.bias_se[j],
                    w.seconds[j]);
        fprintf(fp, "    weak order %.3f +- %.3f\n", w.c.slope, w.c.slope_se);
        ok &= ef_verify_weak_ok(sde_kinds[k], &w);
    }
    return verdict(fp, ok, failed);
}

static int study_zero_noise(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "zero-noise: every stochastic kind at A = B = 0 against ERK at rtol 1e-12, one particle\n"
                "  (gamma = 0.83, gammabar = 1.1, inertial rotation) over 2 s in shear and in extension,\n"
                "  G = 1.3; lie and strang integrate the drift with Heun-Euler; max state error\n");
    static const char *const flows[2] = { "shear", "extension" };
    int ok = 1;
    for (int k = 0; k < 4; k++)
        for (int f = 0; f < 2; f++) {
            ef_conv c;
            int q;
            int rc = ef_verify_zero_noise(sde_kinds[k], flows[f], &c, &q, err);
            if (rc) return rc;
            int good = ef_verify_order_ok(&c, q);
            fprintf(fp, "  %s in %s (order %d): %s\n", sde_kinds[k], flows[f], q, good ? "ok" : "OFF");
            print_conv(fp, "step (s)", &c);
            ok &= good;
        }
    return verdict(fp, ok, failed);
}

static void print_limit(FILE *fp, double v)
{
    if (isinf(v)) fprintf(fp, "  %10s", "no limit");
    else if (v == 0) fprintf(fp, "  %10s", "none");
    else fprintf(fp, "  %10.6f", v);
}

static int study_stability(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "stability: the largest stable h |lambda| of each integrator on the negative real axis\n"
                "  (omega relaxing at gammabar = 100: lambda = -gammabar) and on the imaginary axis (a\n"
                "  particle held between the walls of a 0.6 cm box: lambda = +-i omega_c), from the\n"
                "  stability polynomial of ARKODE's coefficients and by bisection on the model (400 fixed\n"
                "  steps; stable while the mode grows by less than 1e-8 a step, |R| <= 1 + 1e-8 alike;\n"
                "  an interval shorter than 0.05 is none); stochastic kinds at A = B = 0\n"
                "    %-32s  %10s  %10s  %10s  %10s\n", "table or kind", "real", "measured", "imaginary",
            "measured");
    int ok = 1, n = 0;
    const char *names[EF_ERK_MAX_STAGES + 8];
    ef_stability st[EF_ERK_MAX_STAGES + 8];
    for (int i = 0; ef_solver_erk_table_name(i); i++) names[n++] = ef_solver_erk_table_name(i);
    for (int k = 0; k < 4; k++) names[n++] = sde_kinds[k];
    for (int k = 0; k < n; k++) {
        int rc = ef_verify_stability(names[k], &st[k], err);
        if (rc) return rc;
        int good = ef_verify_stability_ok(&st[k]);
        fprintf(fp, "    %-32s", names[k]);
        print_limit(fp, st[k].real_theory), print_limit(fp, st[k].real_measured);
        print_limit(fp, st[k].imag_theory), print_limit(fp, st[k].imag_measured);
        fprintf(fp, "%s\n", good ? "" : "  OFF");
        ok &= good;
    }
    /* stiffness: BDF's steps follow the solution, an explicit table's the
     * stability limit h < 3.31 / gammabar */
    fprintf(fp, "  stiffness: inertial rotation in shear over one Jeffery period at rtol 1e-6, steps taken\n"
                "  and |theta - theta_Jeffery| (the gammabar -> infinity limit, rotation = jeffery):\n"
                "    %10s  %10s  %10s  %10s  %14s\n", "gammabar", "cvode-bdf", "cvode-adams", "erk DP",
            "|dtheta| (bdf)");
    long bdf[4] = { 0 }, erk[4] = { 0 };
    double dth[4] = { 0 };
    for (int k = 0; k < 4; k++) {
        const double gb = pow(10.0, 2 + k);
        long steps[3], rhs;
        double d[3];
        const char *kinds[3] = { "cvode-bdf", "cvode-adams", "erk" };
        for (int q = 0; q < 3; q++) {
            int rc = ef_verify_stiffness(kinds[q], gb, &steps[q], &rhs, &d[q], err);
            if (rc) return rc;
        }
        bdf[k] = steps[0], erk[k] = steps[2], dth[k] = d[0];
        fprintf(fp, "    %10.0e  %10ld  %10ld  %10ld  %14.3e\n", gb, steps[0], steps[1], steps[2], d[0]);
    }
    int stiff_ok = ef_verify_stiffness_ok(bdf, erk, dth, 4);
    fprintf(fp, "  BDF's steps %s with gammabar, the explicit table's grow with it (h stays near its\n"
                "  limit 3.31 / gammabar); theta tends to Jeffery's orbit, to the integration's own error\n"
                "  at rtol 1e-6 (the inertial study measures the approach: T_J - T ~ 1/gammabar^2)%s\n", bdf[3] <= 2 * bdf[0] ? "do not grow" : "GROW",
            stiff_ok ? "" : "  OFF");
    ok &= stiff_ok;
    fprintf(fp, "  (omega_c = %.6g rad/s; lie and strang integrate the drift with Dormand-Prince)\n"
                "  csv:\ntable,real_theory,real_measured,imag_theory,imag_measured\n", st[0].omega_c);
    for (int k = 0; k < n; k++)
        fprintf(fp, "%s,%.9g,%.9g,%.9g,%.9g\n", names[k], st[k].real_theory, st[k].real_measured,
                st[k].imag_theory, st[k].imag_measured);
    return verdict(fp, ok, failed);
}

/* The rhs count at which log err(log rhs), interpolated linearly between
 * neighbouring points of one method (ordered by cost), first falls to
 * target; NAN if it never does. */
static double cost_at(const ef_work_point *w, int n, double target)
{
    for (int k = 1; k < n; k++) {
        if (!(w[k].err <= target) || !(w[k - 1].err > target)) continue;
        double a = log(w[k - 1].err), b = log(w[k].err), t = (log(target) - a) / (b - a);
        return exp(log((double)w[k - 1].rhs) + t * (log((double)w[k].rhs) - log((double)w[k - 1].rhs)));
    }
    return w[0].err <= target ? (double)w[0].rhs : NAN;
}

static int study_work(FILE *fp, int *failed, ef_err *err)
{
    fprintf(fp, "work: error against work for every integrator on the Jeffery orbit with inertial rotation\n"
                "  (shear G = 1.3, l/d = 1.96, gamma = 0.83, gammabar = 10, one period; reference ERK\n"
                "  Dormand-Prince at rtol 1e-13); ERK tables and stochastic kinds (A = B = 0) at fixed\n"
                "  steps T/n, CVODE and adaptive ERK at rtol 1e-3 .. 1e-11.  Right-hand sides to reach\n"
                "  a largest state error of 1e-4 and 1e-8 (-: not within the settings), and the rows for\n"
                "  the figures (scripts/workprecision.sh):\n"
                "    %-32s  %12s  %12s\n", "method", "rhs @ 1e-4", "rhs @ 1e-8");
    enum { NMAX = 16 };
    const char *names[EF_ERK_MAX_STAGES + 8];
    int nm = 0, ok = 1;
    for (int i = 0; ef_solver_erk_table_name(i); i++) names[nm++] = ef_solver_erk_table_name(i);
    static const char *const adaptive[3] = { "erk", "cvode-bdf", "cvode-adams" };
    const double T = M_PI * (1.96 * 1.96 + 1) / (1.3 * 1.96);
    char csv[EF_ERK_MAX_STAGES + 8][NMAX][160];
    int ncsv[EF_ERK_MAX_STAGES + 8] = { 0 }, rows = 0;
    for (int m = 0; m < nm + 3 + 4; m++) {
        ef_work_point w[NMAX];
        int n = 0;
        const char *label;
        for (int k = 0; k < 9; k++) {
            ef_work_point *p = &w[n];
            memset(p, 0, sizeof *p);
            if (m < nm) { /* an ERK table at fixed steps T / 2^(k+3) */
                p->kind = "erk", p->table = names[m], p->param = T / pow(2.0, k + 3);
            } else if (m < nm + 3) { /* adaptive, rtol 1e-3 .. 1e-11 */
                p->kind = adaptive[m - nm], p->adaptive = 1, p->param = pow(10.0, -3 - k);
                if (m == nm) p->table = "ARKODE_DORMAND_PRINCE_7_4_5";
            } else { /* stochastic kinds at zero noise, T / 2^(k+4) */
                p->kind = sde_kinds[m - nm - 3], p->param = T / pow(2.0, k + 4);
            }
            int rc = ef_verify_work_point(p, err);
            /* unstable at this setting (the state is of order 1, so an error
             * above 1 is a blow-up): no point */
            if (rc == EF_EDOMAIN || (rc == 0 && !(p->err < 1))) {
                err->code = 0, err->msg[0] = 0;
                continue;
            }
            if (rc) return rc;
            n++;
        }
        if (m < nm) label = names[m];
        else if (m == nm) label = "erk adaptive (Dormand-Prince)";
        else label = m < nm + 3 ? adaptive[m - nm] : sde_kinds[m - nm - 3];
        double c4 = cost_at(w, n, 1e-4), c8 = cost_at(w, n, 1e-8);
        fprintf(fp, "    %-32s", label);
        if (isnan(c4)) fprintf(fp, "  %12s", "-");
        else fprintf(fp, "  %12.0f", c4);
        if (isnan(c8)) fprintf(fp, "  %12s\n", "-");
        else fprintf(fp, "  %12.0f\n", c8);
        /* a measurement, not a check: it fails only where a method has fewer
         * than 3 stable settings or never reaches 1e-2 */
        ok &= n >= 3 && !isnan(cost_at(w, n, 1e-2));
        for (int k = 0; k < n; k++, rows++)
            snprintf(csv[m][ncsv[m]++], sizeof csv[m][0], "%s,%s,%.9g,%ld,%.6g,%.6g", label,
                     w[k].adaptive ? "rtol" : "step", w[k].param, w[k].rhs, w[k].seconds, w[k].err);
    }
    fprintf(fp, "  csv:\nmethod,setting,value,rhs_evals,seconds,error\n");
    for (int m = 0; m < nm + 7; m++)
        for (int k = 0; k < ncsv[m]; k++) fprintf(fp, "%s\n", csv[m][k]);
    (void)rows;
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
    { "periodic", "pairs across the seam as inside; momentum in a periodic box; Jeffery orbits crossing",
      study_periodic },
    { "perrin", "Perrin friction sphere limits and the paper's table", study_perrin },
    { "strong", "strong order of lie, strang, baoab, em on a shared Brownian path", study_strong },
    { "weak", "weak order of lie, strang, baoab, em against exact OU moments", study_weak },
    { "zero-noise", "lie, strang, baoab, em at A = B = 0 converge to ERK at their orders", study_zero_noise },
    { "stability", "every integrator's real- and imaginary-axis stability limits: theory and measured",
      study_stability },
    { "work", "error against right-hand sides and time for every integrator (work-precision)", study_work },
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
