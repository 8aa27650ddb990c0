/* ef_kinetic — see ef_kinetic.h.  The reduced model (docs/kinetic.md):
 * Gamma = gammabar + B^2 / 2, the drift (gammabar / Gamma) g(theta, grad u),
 * the diffusion B^2 / (2 Gamma^2). */
#include "ef_kinetic.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_clock.h"
#include "ef_flow.h"
#include "ef_kin.h"
#include "ef_kinsolve.h"
#include "ef_output.h"
#include "ef_shape.h"

enum { NBINS = 18, NORIENT = 360, NEXACT = 4096 };

static const char *const files[] = { "kinetic_histogram.csv", "kinetic_orientation.csv", "kinetic.ini" };
enum { NFILES = sizeof files / sizeof files[0] };

/* the flow's gradient, which space = none needs the same everywhere */
static int linear_gradient(const ef_case *c, double J[2][2], ef_err *err)
{
    ef_flow *flow = ef_case_flow(c, err);
    if (!flow) return err->code;
    const double at[3][2] = { { 0, 0 }, { 1.3, 0.1 }, { -0.4, 2.7 } };
    ef_flow_sample s[3];
    for (int p = 0; p < 3; p++) ef_flow_eval(flow, at[p][0], at[p][1], &s[p]);
    ef_flow_free(flow);
    double scale = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) scale = fmax(scale, fabs(s[0].J[i][j])), J[i][j] = s[0].J[i][j];
    for (int p = 1; p < 3; p++)
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                if (fabs(s[p].J[i][j] - J[i][j]) > 1e-12 * fmax(scale, 1e-300))
                    return ef_err_set(err, EF_EINPUT, "[kinetic] space = none needs a linear flow (the same gradient "
                                      "everywhere): [flow] kind = %s has du_%d/dx_%d = %g at (0, 0) and %g at "
                                      "(%g, %g)", c->flow_kind, i + 1, j + 1, J[i][j], s[p].J[i][j], at[p][0], at[p][1]);
    return 0;
}

static void unlink_parts(const char *dir)
{
    char p[EF_PATH_MAX + 64];
    for (int k = 0; k < NFILES; k++) {
        snprintf(p, sizeof p, "%s/%s.part", dir, files[k]);
        unlink(p);
        snprintf(p, sizeof p, "%s/%s", dir, files[k]);
        unlink(p); /* an earlier result must not pass for this one */
    }
}

int ef_kinetic(ef_case *c, const char *given, int quiet, ef_err *err)
{
    const double t0 = ef_clock_s();
    int rc = ef_case_resolve_model(c, err);
    if (rc) return rc;
    if (strcmp(c->rotation, "inertial"))
        return ef_err_set(err, EF_EINPUT, "[model] rotation = %s: the kinetic model reduces the inertial rotation "
                          "(rotation = inertial)", c->rotation);
    const double Gam = c->gammabar + 0.5 * c->B * c->B;
    if (!(Gam > 0))
        return ef_err_set(err, EF_EINPUT, "[model] gammabar = B = 0: the rotation does not relax, and the reduced "
                          "model has no drift or diffusion");
    const double factor = c->gammabar / Gam, D = c->B * c->B / (2 * Gam * Gam);
    if (!(D > 0) && c->kin_t_end == 0)
        return ef_err_set(err, EF_EINPUT, "[model] B = 0 gives no rotational diffusion: there is no steady density "
                          "(set [kinetic] t_end > 0 for the transient)");
    double J[2][2];
    if ((rc = linear_gradient(c, J, err))) return rc;
    const double lambda = ef_shape_lambda(c->length, c->width);
    ef_kinsolve_def def = { { c->kin_modes, ef_kin_jeffery_drift((const double(*)[2])J, lambda, factor), D }, c->kin_t_end,
                            c->kin_t_max, c->kin_steady_tol, c->kin_rtol, c->kin_atol };
    char dir[EF_PATH_MAX + 8];
    ef_case_outdir(c, given, dir, sizeof dir);
    if (ef_output_mkdirs(dir) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", dir, strerror(errno));
    unlink_parts(dir);
    const int M = c->kin_modes;
    double *coef = malloc(2 * (size_t)M * sizeof *coef), *th = malloc(NEXACT * sizeof *th),
           *ex = malloc(NEXACT * sizeof *ex);
    if (!coef || !th || !ex) rc = ef_err_set(err, EF_ENOMEM, "out of memory for %d modes", M);
    ef_kinsolve_stats st;
    if (!rc) rc = ef_kinsolve(&def, coef, &st, err);
    if (!rc && c->kin_t_end == 0 && !st.steady)
        rc = ef_err_set(err, EF_ESOLVER, "no steady state by [kinetic] t_max = %g s (still %.3g from it; steady_tol "
                        "= %g): raise t_max", c->kin_t_max, st.residual, c->kin_steady_tol);
    /* a Fourier series is not bound to stay positive: a density that dips
     * below zero has more structure than the modes resolve */
    const double least = rc ? 0 : ef_kin_min_density(M, coef, NEXACT);
    if (!rc && !(least > -1e-6 / M_PI))
        rc = ef_err_set(err, EF_ESOLVER, "the density goes negative (%.3g at its least, 1/pi = 0.318 is uniform): "
                        "[kinetic] modes = %d do not resolve it%s", least, M,
                        D > 0 ? "; raise modes" : " ([model] B = 0: no diffusion smooths it; raise modes or B)");
    /* the exact steady density, for the record */
    double exact_l1 = NAN;
    if (!rc && st.steady && D > 0) {
        for (int j = 0; j < NEXACT; j++) th[j] = M_PI * j / NEXACT;
        ef_err qerr = { 0 };
        if (!ef_kin_steady_exact(&def.op.v, D, NEXACT, th, ex, &qerr)) {
            exact_l1 = 0;
            for (int j = 0; j < NEXACT; j++) exact_l1 += fabs(ef_kin_density(M, coef, th[j]) - ex[j]) * M_PI / NEXACT;
        }
    }
    FILE *fp[NFILES] = { 0 };
    char p[EF_PATH_MAX + 64];
    for (int k = 0; k < NFILES && !rc; k++) {
        snprintf(p, sizeof p, "%s/%s.part", dir, files[k]);
        if (!(fp[k] = fopen(p, "w"))) rc = ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    }
    if (!rc) {
        double freq[NBINS];
        ef_kin_histogram(M, coef, NBINS, freq);
        fputs("bin_lo_deg,bin_hi_deg,frequency\n", fp[0]);
        for (int b = 0; b < NBINS; b++) fprintf(fp[0], "%d,%d,%.12g\n", 10 * b, 10 * (b + 1), freq[b]);
        fputs("theta_deg,density\n", fp[1]);
        for (int j = 0; j < NORIENT; j++) fprintf(fp[1], "%g,%.12g\n", 0.5 * j, ef_kin_density(M, coef, M_PI * j / NORIENT));
        FILE *o = fp[2];
        fputs("; ellipflow kinetic record: the case (rerun with 'ellipflow kinetic kinetic.ini'), then the result\n\n", o);
        ef_case_write(c, o);
        fprintf(o, "\n[result]\n; the reduced model: theta' = (gammabar / Gamma) g + sqrt(2 D) dW\n"
                   "Gamma = %.17g\ndrift_factor = %.17g\nD_r = %.17g\nlambda = %.17g\n"
                   "; the drift (gammabar / Gamma) g = a0 + ac cos 2 theta + as sin 2 theta, rad/s\n"
                   "drift_a0 = %.17g\ndrift_ac = %.17g\ndrift_as = %.17g\n",
                Gam, factor, D, lambda, def.op.v.a0, def.op.v.ac, def.op.v.as);
        fprintf(o, "t = %.17g\nsteady = %s\ndistance_to_steady = %.3g\n", st.t, st.steady ? "yes" : "no", st.residual);
        fprintf(o, "; mode 0 (the mass) is not an unknown: conserved exactly, by construction\nmass_error = 0\n"
                   "min_density = %.6g\n", least);
        if (isfinite(exact_l1)) fprintf(o, "; the L1 distance from the exact steady density (quadrature of its flux)\nexact_l1 = %.3g\n", exact_l1);
        fprintf(o, "; CVODE BDF, SPGMR with the per-mode preconditioner\nsteps = %ld\nrhs_evals = %ld\nlin_iters = %ld\n"
                   "prec_evals = %ld\nprec_solves = %ld\nerr_test_fails = %ld\nconv_fails = %ld\n"
                   "; the steady solve: Newton steps with SPGMR from where CVODE left it\nnewton_steps = %ld\ngmres_iters = %ld\nwall_time_s = %.3f\n",
                st.steps, st.rhs_evals, st.lin_iters, st.prec_evals, st.prec_solves, st.err_fails, st.conv_fails,
                st.newton_steps, st.gmres_iters,
                ef_clock_s() - t0);
    }
    for (int k = 0; k < NFILES; k++)
        if (fp[k] && (ferror(fp[k]) | fclose(fp[k])) && !rc)
            rc = ef_err_set(err, EF_EIO, "%s/%s.part: write error", dir, files[k]);
    char q[EF_PATH_MAX + 64];
    for (int k = 0; k < NFILES && !rc; k++) { /* kinetic.ini last */
        snprintf(p, sizeof p, "%s/%s.part", dir, files[k]);
        snprintf(q, sizeof q, "%s/%s", dir, files[k]);
        if (rename(p, q) != 0) rc = ef_err_set(err, EF_EIO, "%s: cannot rename: %s", p, strerror(errno));
    }
    if (rc) unlink_parts(dir);
    else if (!quiet)
        printf("%s: kinetic, %d modes, %s at t = %.4g s (%ld steps), exact_l1 %.2g; wrote %s/\n", c->name, M,
               st.steady ? "steady" : "stopped", st.t, st.steps, exact_l1, dir);
    free(coef), free(th), free(ex);
    return rc;
}
