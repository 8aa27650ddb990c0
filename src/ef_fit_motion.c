/* ef_fit_motion — see ef_fit_motion.h. */
#include "ef_fit_motion.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

/* the names of the set bits of `bits` (of n), comma-separated */
static void join_names(unsigned bits, int n, const char *(*name)(int), char *buf, size_t size)
{
    buf[0] = 0;
    for (int k = 0; k < n; k++)
        if (bits >> k & 1) {
            if (buf[0]) strncat(buf, ", ", size - strlen(buf) - 1);
            strncat(buf, name(k), size - strlen(buf) - 1);
        }
}

static void families_used(const ef_fit_result *res, char *buf, size_t size)
{
    unsigned used = 0;
    for (int i = 0; i < res->sl.nstats; i++) used |= 1u << ef_motion_stat_family(res->sl.stat[i]);
    join_names(used, EF_MOTION_NFAMILIES, ef_motion_family_name, buf, size);
}

void ef_fit_motion_ini(FILE *fp, const ef_fit_result *res, const ef_case *c)
{
    fputs("\n[motion_fit]\n; the motion fit: a Gaussian synthetic likelihood of the film's motion statistics, sampled\n"
          "; the same way from the film and from the replicas (docs/fit.md); fit_motion.csv holds every point\n", fp);
    if (!res->motion) {
        fprintf(fp, "motion_fit = no\nmotion_fit_why = %s\n", res->motion_note);
        return;
    }
    const ef_synlik_result *sl = &res->sl;
    const ef_synlik_grid *g = &res->grid;
    char fam[256];
    families_used(res, fam, sizeof fam);
    fprintf(fp, "motion_fit = yes\nobservables = %s\nstatistics = %d\nframe_interval = %.6g\nstride = %d\n"
                "reference_runs = %.4g\ncovariance_shrinkage = %.4g\nconsistent_threshold = %.4g\n",
            fam, sl->nstats, res->film_dt, c->fit_stride, sl->ref_runs, sl->shrinkage, sl->threshold);
    char regs[64];
    join_names(res->regions, EF_MOTION_NREGIONS, ef_motion_region_name, regs, sizeof regs);
    fprintf(fp, "regions = %s\n", regs);
    fprintf(fp, "refine_replicas = %d\nsecond_stage_runs = %d\n", c->fit_refine_replicas, res->extra_runs);
    fprintf(fp, "; the replicas' simulated camera error ([fit] angle_error, position_error): degrees, cm\n"
                "camera_angle_error = %.6g\ncamera_position_error = %.6g\n", c->fit_angle_error, c->fit_position_error);
    for (int a = 0; a < g->naxes; a++) fprintf(fp, "best_%s = %.6g\n", g->name[a], g->v[a][ef_synlik_index(g, sl->best, a)]);
    fprintf(fp, "best_D = %.6g\nconsistent_points = %d\n", sl->D[sl->best], sl->nconsistent);
    for (int a = 0; a < g->naxes; a++)
        fprintf(fp, "consistent_%s = [%.6g, %.6g]\n", g->name[a], sl->axis[a].lo, sl->axis[a].hi);
    fprintf(fp, "refined = %s\n", sl->refined ? "yes" : "no");
    int all = sl->refined;
    for (int a = 0; a < g->naxes; a++) {
        const ef_synlik_axis *ax = &sl->axis[a];
        fprintf(fp, "refined_%s = %.6g\n", g->name[a], ax->hat);
        if (isfinite(ax->se)) fprintf(fp, "refined_%s_se = %.3g\n", g->name[a], ax->se);
        else fprintf(fp, "; refined_%s_se: none (%s)\n", g->name[a], ax->why);
        if (isfinite(ax->se_curvature)) fprintf(fp, "refined_%s_se_curvature = %.3g\n", g->name[a], ax->se_curvature);
        fprintf(fp, "refined_%s_determined = %s\n", g->name[a], ax->determined ? "yes" : "no");
        if (ax->why[0]) fprintf(fp, "refined_%s_why = %s\n", g->name[a], ax->why);
        fprintf(fp, "refined_%s_block = [%.6g, %.6g]\n", g->name[a], ax->block[0], ax->block[1]);
        if (sl->refined) fprintf(fp, "refined_%s_bootstrap_in_block = %.3f\n", g->name[a], ax->boot_in_block);
        all &= ax->determined;
    }
    fprintf(fp, "refined_determined = %s\n", all ? "yes" : "no");
    if (sl->refined) {
        fprintf(fp, "refined_D = %.6g\nbootstrap_resamples = %d\nbootstrap_best_in_block = %.3f\n", sl->D_hat,
                sl->boot_ok, sl->boot_in_block);
        for (int a = 0; a < g->naxes; a++)
            for (int b = a + 1; b < g->naxes; b++)
                if (isfinite(sl->corr[a][b])) fprintf(fp, "correlation_%s_%s = %.3f\n", g->name[a], g->name[b], sl->corr[a][b]);
        if (isfinite(sl->D_check)) fprintf(fp, "check_D = %.6g\ncheck_z = %.3g\n", sl->D_check, sl->check_z);
        else fputs("; check_D: none (too few check runs succeeded)\n", fp);
        fprintf(fp, "check_failed_runs = %d\n", res->check_failed);
    }
    for (int a = 0; a < g->naxes; a++) {
        double t = res->truth[a];
        if (!isfinite(t)) continue;
        fprintf(fp, "truth_%s = %.6g\n", g->name[a], t);
        if (sl->refined && sl->axis[a].se > 0) fprintf(fp, "truth_z_%s = %.3g\n", g->name[a], (sl->axis[a].hat - t) / sl->axis[a].se);
    }
}

static FILE *part(const char *dir, const char *name, char *path, size_t size, ef_err *err)
{
    snprintf(path, size, "%s/%s.part", dir, name);
    FILE *fp = fopen(path, "w");
    if (!fp) ef_err_set(err, EF_EIO, "%s: cannot write: %s", path, strerror(errno));
    return fp;
}

static int done(FILE *fp, const char *path, ef_err *err)
{
    int bad = ferror(fp);
    if (fclose(fp) || bad) {
        remove(path);
        return ef_err_set(err, EF_EIO, "%s: write error", path);
    }
    char final[1200];
    snprintf(final, sizeof final, "%.*s", (int)(strlen(path) - 5), path);
    if (rename(path, final)) return ef_err_set(err, EF_EIO, "%s: cannot rename: %s", path, strerror(errno));
    return 0;
}

int ef_fit_motion_write(const char *dir, const ef_fit_result *res, int R, ef_err *err)
{
    if (!res->motion) return 0;
    const ef_synlik_result *sl = &res->sl;
    const ef_synlik_grid *g = &res->grid;
    char path[1200];
    FILE *fp = part(dir, "fit_motion.csv", path, sizeof path, err);
    if (!fp) return err->code;
    const int P = ef_synlik_points(g);
    for (int a = 0; a < g->naxes; a++) fprintf(fp, "%s,", g->name[a]);
    fputs("D,z,consistent\n", fp);
    for (int k = 0; k < P; k++) {
        for (int a = 0; a < g->naxes; a++) fprintf(fp, "%.6g,", g->v[a][ef_synlik_index(g, k, a)]);
        fprintf(fp, "%.6g,%.4g,%d\n", sl->D[k], sl->z[k], sl->z[k] < 2);
    }
    int rc = done(fp, path, err);
    if (rc || !(fp = part(dir, "motion_stats.csv", path, sizeof path, err))) return rc ? rc : err->code;
    fputs("statistic,family,used,reference,best_mean,best_sd\n", fp);
    char label[64];
    for (int i = 0; i < EF_MOTION_NSTATS; i++) {
        if (!(res->regions >> ef_motion_stat_region(i) & 1)) continue;
        double v[EF_MAX_REPLICAS];
        int n = 0, used = 0;
        for (int r = 0; r < R && res->mot_best; r++)
            if (res->mok_best[r]) v[n++] = res->mot_best[(size_t)r * EF_MOTION_NSTATS + i];
        for (int q = 0; q < sl->nstats; q++) used |= sl->stat[q] == i;
        ef_motion_stat_label(i, label, sizeof label);
        fprintf(fp, "%s,%s,%d,%.9g,%.9g,%.9g\n", label, ef_motion_family_name(ef_motion_stat_family(i)),
                used, res->mot_ref[i], n ? gsl_stats_mean(v, 1, (size_t)n) : NAN,
                n > 1 ? gsl_stats_sd(v, 1, (size_t)n) : NAN);
    }
    return done(fp, path, err);
}

void ef_fit_motion_report(FILE *fp, const ef_fit_result *res, const ef_case *c, int R, const char *outdir)
{
    if (!res->motion) {
        fprintf(fp, "motion fit: not run: %s\n", res->motion_note);
        return;
    }
    const ef_synlik_result *sl = &res->sl;
    const ef_synlik_grid *g = &res->grid;
    char fam[256], shape[64] = "";
    families_used(res, fam, sizeof fam);
    for (int a = 0; a < g->naxes; a++)
        snprintf(shape + strlen(shape), sizeof shape - strlen(shape), "%s%d", a ? " x " : "", g->n[a]);
    fprintf(fp, "\nmotion fit: %s grid, %d replicas, %d statistics (%s) at %.4g s frames, stride %d; the reference "
                "is worth %.3g runs\n", shape, R, sl->nstats, fam, res->film_dt, c->fit_stride, sl->ref_runs);
    if (c->fit_angle_error > 0 || c->fit_position_error > 0)
        fprintf(fp, "the replicas seen through a camera of %g degrees and %g cm RMS error ([fit] angle_error, "
                    "position_error)\n", c->fit_angle_error, c->fit_position_error);
    if (res->extra_runs)
        fprintf(fp, "second stage: %d more replicas at each point of the first stage's refinement block (%d runs)\n",
                c->fit_refine_replicas, res->extra_runs);
    fprintf(fp, "best grid point:");
    for (int a = 0; a < g->naxes; a++) fprintf(fp, "%s %s = %g", a ? "," : "", g->name[a], g->v[a][ef_synlik_index(g, sl->best, a)]);
    fprintf(fp, ": D = %.2f (-2 log synthetic likelihood; covariance shrinkage %.2f)\n", sl->D[sl->best], sl->shrinkage);
    const int P = ef_synlik_points(g);
    fprintf(fp, "consistent with the best (D within %.2f of it, give or take 2 s.d. of replica noise): %d of %d points",
            sl->threshold, sl->nconsistent, P);
    for (int a = 0; a < g->naxes; a++) fprintf(fp, ", %s in [%g, %g]", g->name[a], sl->axis[a].lo, sl->axis[a].hi);
    fputc('\n', fp);
    if (!sl->refined) fprintf(fp, "no refinement: too few grid points around the best, or the minimiser did not converge\n");
    else {
        fprintf(fp, "refined (quadratic surrogate of every statistic over the block centred on its minimum, GSL "
                    "simplex; bootstrap s.e., %d resamples), D = %.2f:\n", sl->boot_ok, sl->D_hat);
        for (int a = 0; a < g->naxes; a++) {
            const ef_synlik_axis *ax = &sl->axis[a];
            fprintf(fp, "  %-8s = %.4g +- %.2g: %s within the block [%g, %g] (%.0f %% of the resamples there)%s%s\n",
                    g->name[a], ax->hat, ax->se, ax->determined ? "determined" : "NOT determined", ax->block[0],
                    ax->block[1], 100 * ax->boot_in_block, ax->why[0] ? ": " : "", ax->why);
        }
        for (int a = 0; a < g->naxes; a++)
            for (int b = a + 1; b < g->naxes; b++)
                fprintf(fp, "  correlation(%s, %s) = %.2f\n", g->name[a], g->name[b], sl->corr[a][b]);
        fprintf(fp, "  check, %d replicas at the refined point: D = %.2f (the best grid point's %.2f; z = %.2f%s)\n", R,
                sl->D_check, sl->D[sl->best], sl->check_z, sl->check_z < 2 ? "" : ": the surrogate misleads here");
    }
    int any = 0;
    for (int a = 0; a < g->naxes; a++) {
        double t = res->truth[a];
        if (!isfinite(t) || !sl->refined) continue;
        fprintf(fp, "%s%s = %g: %.1f s.e. away", any++ ? ", " : "truth ([fit] truth): ", g->name[a], t,
                sl->axis[a].se > 0 ? (sl->axis[a].hat - t) / sl->axis[a].se : NAN);
    }
    if (any) fputc('\n', fp);
    fprintf(fp, "wrote %s/fit_motion.csv and %s/motion_stats.csv ([motion_fit] in fit.ini)\n", outdir, outdir);
}
