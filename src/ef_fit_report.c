/* ef_fit_report — see ef_fit_report.h.  Both files are written as
 * NAME.part and renamed once complete. */
#include "ef_fit_report.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ef_fit_motion.h"
#include "ef_fit_refine.h"
#include "ef_mpi.h"

/* key = value, or a comment saying why there is none (never "nan") */
static void put(FILE *fp, const char *key, double v, const char *why_none)
{
    if (isfinite(v)) fprintf(fp, "%s = %.6g\n", key, v);
    else fprintf(fp, "; %s: none (%s)\n", key, why_none);
}

int ef_fit_write(const char *dir, const ef_case *c, const ef_fit_result *res, const char *refpath,
                 ef_err *err)
{
    char a[EF_PATH_MAX + 64], b[EF_PATH_MAX + 64];
    if (!res->histogram) { /* the motion fit alone: axes beyond gammabar and B */
        snprintf(b, sizeof b, "%s/fit.ini.part", dir);
        FILE *fp = fopen(b, "w");
        if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", b, strerror(errno));
        fprintf(fp, "; ellipflow fit summary\n[fit_result]\ncase = %s\nreference = %s\nreplicas = %d\nseed = %llu\n"
                    "mpi_ranks = %d\n"
                    "histogram_fit = no (it fits gammabar and B only; this grid varies other parameters)\n"
                    "failed_runs = %d\n", c->path, refpath, c->replicas, c->seed, ef_mpi_size(), res->failed);
        ef_fit_motion_ini(fp, res, c);
        int bad = ferror(fp);
        if (fclose(fp) || bad) return ef_err_set(err, EF_EIO, "%s: write error", b);
        int rc = ef_fit_motion_write(dir, res, c->replicas, err);
        snprintf(a, sizeof a, "%s/fit.ini", dir);
        if (!rc && rename(b, a)) rc = ef_err_set(err, EF_EIO, "%s: cannot rename", b);
        return rc;
    }
    snprintf(a, sizeof a, "%s/fit.csv.part", dir);
    FILE *fp = fopen(a, "w");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", a, strerror(errno));
    fputs("gammabar,B,replicas,e_mean,e_sem,sigma,e_sigma,e_pooled,e_pooled_se,z_best\n", fp);
    for (int k = 0; k < res->ng * res->nb; k++) {
        const ef_fit_point *p = &res->p[k];
        fprintf(fp, "%.6g,%.6g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g\n", p->gammabar, p->B, p->replicas,
                p->e_mean, p->e_sem, p->sigma, p->e_sigma, p->e_pooled, p->e_pooled_se, p->z_best);
    }
    int bad = ferror(fp);
    if (fclose(fp) || bad) return ef_err_set(err, EF_EIO, "%s: write error", a);
    snprintf(b, sizeof b, "%s/fit.ini.part", dir);
    if (!(fp = fopen(b, "w"))) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", b, strerror(errno));
    const ef_fit_point *bp = &res->p[res->best];
    fprintf(fp, "; ellipflow fit summary (fit.csv holds every grid point)\n[fit_result]\n"
                "case = %s\nreference = %s\nreplicas = %d\nseed = %llu\n"
                "; the runs were shared by this many MPI ranks (1: one process); the results do not depend on it\n"
                "mpi_ranks = %d\n"
                "; replica r runs on ef_rng_derive(seed, r); the bootstraps draw from GSL taus2 streams with\n"
                "; fixed seeds (1000 + point, 5000 + point, 7000, 12345), so the same runs give the same errors\n",
            c->path, refpath, c->replicas, c->seed, ef_mpi_size());
    fprintf(fp, "; points are ranked by e_pooled, the error of the replicas' pooled histogram\n"
                "best_gammabar = %.6g\nbest_B = %.6g\n", bp->gammabar, bp->B);
    put(fp, "best_e_pooled", bp->e_pooled, "no successful replica");
    put(fp, "best_e_pooled_se", bp->e_pooled_se, "fewer than 2 successful replicas");
    put(fp, "best_e_mean", bp->e_mean, "no successful replica");
    put(fp, "best_e_sem", bp->e_sem, "fewer than 2 successful replicas");
    put(fp, "best_sigma", bp->sigma, "fewer than 2 samples");
    put(fp, "reference_sigma", res->ref_sigma, "the reference gives none: '# sigma = VALUE' or a list of angles does");
    put(fp, "best_e_sigma", bp->e_sigma, "no reference sigma");
    for (int q = 0; q < 3; q++)
        if (res->runner[q] >= 0)
            fprintf(fp, "runner_up_%d = %.6g, %.6g, e_pooled = %.6g, %.2f standard errors above the best\n",
                    q + 1, res->p[res->runner[q]].gammabar, res->p[res->runner[q]].B,
                    res->p[res->runner[q]].e_pooled, res->z[q]);
    fprintf(fp, "; consistent with the best: the points less than 2 standard errors above it, and their span\n"
                "consistent_points = %d\nconsistent_gammabar = [%.6g, %.6g]\nconsistent_B = [%.6g, %.6g]\n",
            res->nconsistent, res->gb_lo, res->gb_hi, res->B_lo, res->B_hi);
    if (res->refined) {
        fprintf(fp, "; refined: the minimum of e over a quadratic surrogate of the histogram, bootstrap s.e.\n"
                    "refined_gammabar = %.6g\nrefined_gammabar_se = %.3g\nrefined_B = %.6g\n"
                    "refined_B_se = %.3g\nrefined_e = %.6g\nrefined_where = %s\nrefined_determined = %s\n"
                    "refined_gammabar_determined = %s\nrefined_B_determined = %s\n",
                res->gb_hat, res->gb_se, res->B_hat, res->B_se, res->e_hat, ef_fit_edge_name[res->edge],
                res->determined ? "yes" : "no", res->det_gb ? "yes" : "no", res->det_B ? "yes" : "no");
        if (res->why_gb[0]) fprintf(fp, "refined_gammabar_why = %s\n", res->why_gb);
        if (res->why_B[0]) fprintf(fp, "refined_B_why = %s\n", res->why_B);
        fprintf(fp, "; the check: the same replicas run at the refined point\n"
                    "check_replicas = %d\ncheck_e_pooled = %.6g\ncheck_e_pooled_se = %.6g\ncheck_sigma = %.6g\n"
                    "check_z = %.3g\nreference_runs = %.4g (%s)\n",
                res->check.replicas, res->check.e_pooled, res->check.e_pooled_se, res->check.sigma, res->check_z,
                res->ref_runs, res->ref_runs_how);
    } else
        fputs("refined = no (the surrogate's minimiser did not converge, or too few points)\n", fp);
    if (c->fit_truth.n >= 2) {
        const double tg = c->fit_truth.v[0], tb = c->fit_truth.v[1];
        fprintf(fp, "; [fit] truth: the point the reference was made at, and the refined estimate's distance\n"
                    "; from it in its standard errors (|z| < 2 holds it in the 2 s.e. interval)\n"
                    "truth_gammabar = %.6g\ntruth_B = %.6g\n", tg, tb);
        if (res->refined) {
            put(fp, "truth_z_gammabar", res->gb_se > 0 ? (res->gb_hat - tg) / res->gb_se : NAN,
                "one grid value, or no standard error");
            put(fp, "truth_z_B", res->B_se > 0 ? (res->B_hat - tb) / res->B_se : NAN, "one grid value, or no standard error");
        }
    }
    fprintf(fp, "failed_runs = %d\n", res->failed);
    for (int k = 0; k <= res->ng * res->nb; k++) {
        const ef_fit_point *p = k < res->ng * res->nb ? &res->p[k] : &res->check;
        if (p->failed)
            fprintf(fp, "failure = %sgammabar %.6g, B %.6g: %d runs: %s\n", p == &res->check ? "check, " : "",
                    p->gammabar, p->B, p->failed, p->failure);
    }
    ef_fit_motion_ini(fp, res, c);
    bad = ferror(fp);
    if (fclose(fp) || bad) return ef_err_set(err, EF_EIO, "%s: write error", b);
    int rc = ef_fit_motion_write(dir, res, c->replicas, err);
    if (rc) return rc;
    char fa[EF_PATH_MAX + 64], fb[EF_PATH_MAX + 64];
    snprintf(fa, sizeof fa, "%s/fit.csv", dir);
    snprintf(fb, sizeof fb, "%s/fit.ini", dir);
    if (rename(a, fa) || rename(b, fb)) return ef_err_set(err, EF_EIO, "%s: cannot rename", dir);
    return 0;
}

static void report_axis(FILE *fp, const char *name, int n, double hat, double se, int det, const double *range,
                        const char *why)
{
    if (n == 1)
        fprintf(fp, "  %s = %.4g: fixed (one grid value)\n", name, hat);
    else
        fprintf(fp, "  %s = %.4g +- %.2g: %s within the block [%g, %g]%s%s%s\n", name, hat, se,
                det ? "determined" : "NOT determined", range[0], range[1], why[0] ? " (" : "", why, why[0] ? ")" : "");
}

void ef_fit_report(FILE *report, const ef_fit_result *res, int R, const char *refpath, const ef_reference *ref,
                   const double *truth, const char *outdir)
{
    const int ng = res->ng, nb = res->nb;
    const ef_fit_point *bp = &res->p[res->best];
    fprintf(report, "fit: %d x %d grid, %d replicas, reference %s (%s)\n", ng, nb, R, refpath, ref->format);
    fprintf(report, "best grid point: gammabar = %g, B = %g: pooled e = %.4f +- %.4f (replica mean %.4f +- %.4f), "
                    "sigma = %.4f", bp->gammabar, bp->B, bp->e_pooled, bp->e_pooled_se, bp->e_mean,
            bp->e_sem, bp->sigma);
    if (!isnan(ref->sigma)) fprintf(report, " (reference %.4f, e_sigma = %.4f)", ref->sigma, bp->e_sigma);
    fputc('\n', report);
    for (int q = 0; q < 3; q++)
        if (res->runner[q] >= 0)
            fprintf(report, "  runner-up %d: gammabar = %g, B = %g: pooled e = %.4f, %.1f standard errors above\n",
                    q + 1, res->p[res->runner[q]].gammabar, res->p[res->runner[q]].B,
                    res->p[res->runner[q]].e_pooled, res->z[q]);
    fprintf(report, "consistent with the best (less than 2 standard errors above it): %d of %d points, "
                    "gammabar in [%g, %g], B in [%g, %g]\n", res->nconsistent, ng * nb, res->gb_lo, res->gb_hi,
            res->B_lo, res->B_hi);
    if (!res->refined)
        fprintf(report, "no refinement: too few grid points around the best, or the minimiser did not converge\n");
    else {
        fprintf(report, "refined (surrogate histogram, GSL simplex, bootstrap s.e.), e = %.4f%s:\n", res->e_hat,
                ef_fit_edge_note[res->edge]);
        report_axis(report, "gammabar", ng, res->gb_hat, res->gb_se, res->det_gb, res->gb_block, res->why_gb);
        report_axis(report, "B       ", nb, res->B_hat, res->B_se, res->det_B, res->B_block, res->why_B);
        fprintf(report, "  check, %d replicas at the refined point: pooled e = %.4f +- %.4f, %.1f standard errors "
                        "from the best grid point's%s\n", res->check.replicas, res->check.e_pooled,
                res->check.e_pooled_se, res->check_z, res->check_z < 2 ? "" : ": the surrogate misleads here");
        fprintf(report, "  (the s.e. counts the reference's own noise as that of %.3g runs of the model: %s;\n"
                        "   [fit] reference_runs or a '# runs = N' line in the reference sets it.  A parameter\n"
                        "   counts as determined when the grid reaches beyond the block on both sides, the points\n"
                        "   consistent with the best lie in the block, the minimum is off its edges, pinned below\n"
                        "   half a grid step by the bootstrap and confirmed by the check)\n",
                res->ref_runs, res->ref_runs_how);
    }
    if (truth && res->refined)
        fprintf(report, "truth ([fit] truth): gammabar = %g, B = %g; the refined estimate is %.1f and %.1f standard "
                        "errors from it\n", truth[0], truth[1], res->gb_se > 0 ? (res->gb_hat - truth[0]) / res->gb_se : 0,
                res->B_se > 0 ? (res->B_hat - truth[1]) / res->B_se : 0);
    if (res->failed) fprintf(report, "%d runs failed (see fit.ini)\n", res->failed);
    fprintf(report, "wrote %s/fit.csv and %s/fit.ini\n", outdir, outdir);
}
