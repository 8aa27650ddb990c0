/* ef_fit — see ef_fit.h.
 *
 * Ranking: by e_pooled, the error of the histogram pooled over a point's
 * replicas, with a bootstrap standard error over replicas; fit.csv also
 * gives the replica mean e_mean and its s.e. (the paper's one-run error).
 * A point's distance from the best, z_best, is its excess error over the
 * standard error of that excess, from a paired bootstrap: replica r of both
 * points ran on the same seed, so each resample takes the same replicas at
 * both and the noise they share cancels.  Points with z_best < 2 are
 * consistent with the best; their span on each axis is what the data leave
 * open.
 *
 * Refinement: a quadratic response surface e(u, w) = c0 + c1 u + c2 w +
 * c3 u^2 + c4 u w + c5 w^2 in grid units (u, w) is fitted by weighted least
 * squares (weights 1/se^2, gsl_multifit_wlinear) to e_pooled over
 * the 3 x 3 block around the best point (5 x 5 if the block holds fewer
 * than 6 points); its minimum is the refined estimate.  Its uncertainty is
 * a parametric bootstrap: the errors are redrawn from N(e, se^2), the
 * surface refitted, and the spread of the minima reported. */
#include "ef_fit.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_multifit.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "ef_flow.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_reference.h"
#include "ef_rng.h"
#include "ef_sim.h"

typedef struct task_out {
    int ok;
    double e, sigma;
    double hist[EF_NBINS]; /* counts, for the pooled histogram */
    char msg[200];
} task_out;

typedef struct job {
    const ef_case *base;
    const ef_flow *flow;
    const ef_reference *ref;
    const double *gb, *B;
    int nb, R, ntasks;
    atomic_int next;
    task_out *out;
    pthread_mutex_t lock;
    int done, tty;
} job;

/* One replica of one grid point: observe the run, compare. */
static void run_task(job *j, int t)
{
    int point = t / j->R, r = t % j->R;
    task_out *o = &j->out[t];
    ef_case c = *j->base; /* a private copy; `line` is only read */
    c.gammabar = j->gb[point / j->nb];
    c.B = j->B[point % j->nb];
    c.seed = ef_rng_derive(j->base->seed, (unsigned long long)r);
    ef_err err = { 0 };
    ef_sim *sim = ef_sim_create_shared(&c, j->flow, &err);
    ef_observe *obs = sim ? ef_observe_create(ef_sim_system(sim), &err) : NULL;
    int rc = obs ? 0 : -1;
    double t_, hist[EF_NBINS];
    const double *y, *om;
    while (!rc && (rc = ef_sim_next(sim, &t_, &y, &om, &err)) == 0) ef_observe_frame(obs, y);
    if (rc == 1 && ef_observe_histogram(obs, hist) > 0) {
        o->ok = 1;
        memcpy(o->hist, hist, sizeof hist);
        o->e = ef_hist_error(hist, j->ref->freq);
        o->sigma = ef_observe_sigma(obs);
    } else {
        snprintf(o->msg, sizeof o->msg, "%.190s", rc == 1 ? "no samples in the detection region" : err.msg);
    }
    ef_observe_free(obs);
    ef_sim_free(sim);
}

static void *worker(void *arg)
{
    job *j = arg;
    for (int t; (t = atomic_fetch_add(&j->next, 1)) < j->ntasks;) {
        run_task(j, t);
        pthread_mutex_lock(&j->lock);
        j->done++;
        if (j->tty) fprintf(stderr, "\rfit: %d of %d runs", j->done, j->ntasks);
        pthread_mutex_unlock(&j->lock);
    }
    return NULL;
}

/* Fit the quadratic to points (u, w, e, sem); fills the minimum.  Returns 1
 * if the Hessian is positive definite. */
static int quad_min(int n, const double *u, const double *w, const double *e, const double *sem,
                    double *um, double *wm, double *em)
{
    gsl_matrix *X = gsl_matrix_alloc((size_t)n, 6), *cov = gsl_matrix_alloc(6, 6);
    gsl_vector *y = gsl_vector_alloc((size_t)n), *wt = gsl_vector_alloc((size_t)n);
    gsl_vector *c = gsl_vector_alloc(6);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)n, 6);
    double chisq;
    for (int k = 0; k < n; k++) {
        double row[6] = { 1, u[k], w[k], u[k] * u[k], u[k] * w[k], w[k] * w[k] };
        for (int q = 0; q < 6; q++) gsl_matrix_set(X, (size_t)k, (size_t)q, row[q]);
        gsl_vector_set(y, (size_t)k, e[k]);
        double s = fmax(sem[k], 1e-6);
        gsl_vector_set(wt, (size_t)k, 1.0 / (s * s));
    }
    gsl_multifit_wlinear(X, wt, y, c, cov, &chisq, ws);
    double c1 = gsl_vector_get(c, 1), c2 = gsl_vector_get(c, 2), c3 = gsl_vector_get(c, 3);
    double c4 = gsl_vector_get(c, 4), c5 = gsl_vector_get(c, 5);
    double a = 2 * c3, b = c4, d = 2 * c5, det = a * d - b * b;
    int ok = a > 0 && det > 0;
    if (ok) {
        *um = (-c1 * d + c2 * b) / det;
        *wm = (-c2 * a + c1 * b) / det;
        *em = gsl_vector_get(c, 0) + c1 * *um + c2 * *wm + c3 * *um * *um + c4 * *um * *wm
              + c5 * *wm * *wm;
    }
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X), gsl_matrix_free(cov);
    gsl_vector_free(y), gsl_vector_free(wt), gsl_vector_free(c);
    return ok;
}

/* Grid value at a fractional index (linear between nodes, beyond the ends
 * by the end spacing). */
static double grid_at(const double *v, int n, double idx)
{
    if (n == 1) return v[0];
    int k = (int)floor(idx);
    k = k < 0 ? 0 : (k > n - 2 ? n - 2 : k);
    return v[k] + (idx - k) * (v[k + 1] - v[k]);
}

static void refine(ef_fit_result *res, const double *gb, const double *B)
{
    const int ng = res->ng, nb = res->nb, ib = res->best / nb, jb = res->best % nb;
    double u[25], w[25], e[25], s[25];
    int n = 0;
    for (int half = 1; half <= 2 && n < 6; half++) {
        n = 0;
        for (int i = ib - half; i <= ib + half; i++)
            for (int j = jb - half; j <= jb + half; j++) {
                if (i < 0 || j < 0 || i >= ng || j >= nb) continue;
                const ef_fit_point *p = &res->p[i * nb + j];
                if (p->replicas < 2) continue;
                u[n] = i - ib, w[n] = j - jb, e[n] = p->e_pooled, s[n] = p->e_pooled_se, n++;
            }
    }
    double um, wm, em;
    if (n < 6 || !quad_min(n, u, w, e, s, &um, &wm, &em)) return;
    double umin = u[0], umax = u[0], wmin = w[0], wmax = w[0];
    for (int k = 1; k < n; k++) {
        umin = fmin(umin, u[k]), umax = fmax(umax, u[k]);
        wmin = fmin(wmin, w[k]), wmax = fmax(wmax, w[k]);
    }
    res->refined = 1;
    res->extrapolated = um < umin || um > umax || wm < wmin || wm > wmax;
    res->gb_hat = grid_at(gb, ng, ib + um);
    res->B_hat = grid_at(B, nb, jb + wm);
    res->e_hat = em;
    /* parametric bootstrap of the minimum */
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 12345);
    double bg[1000], bB[1000], eb[25];
    int nb_ok = 0;
    for (int it = 0; it < 1000; it++) {
        for (int k = 0; k < n; k++) eb[k] = e[k] + s[k] * gsl_ran_gaussian(r, 1.0);
        double uu, ww, ee;
        if (!quad_min(n, u, w, eb, s, &uu, &ww, &ee)) continue;
        bg[nb_ok] = grid_at(gb, ng, ib + uu);
        bB[nb_ok++] = grid_at(B, nb, jb + ww);
    }
    gsl_rng_free(r);
    res->gb_se = nb_ok > 1 ? gsl_stats_sd(bg, 1, (size_t)nb_ok) : NAN;
    res->B_se = nb_ok > 1 ? gsl_stats_sd(bB, 1, (size_t)nb_ok) : NAN;
    /* determined: inside the block, and known to better than the grid's span */
    res->determined = !res->extrapolated && res->gb_se < gb[ng - 1] - gb[0] && res->B_se < B[nb - 1] - B[0];
}

/* e of the replicas' pooled histogram, and its standard error by a
 * bootstrap over replicas (gsl_rng seeded per point: reproducible). */
static void pooled_error(ef_fit_point *p, const task_out *out, int R, const double *ref, int k)
{
    int ok[4096], n = 0;
    for (int r = 0; r < R && n < 4096; r++)
        if (out[r].ok) ok[n++] = r;
    p->e_pooled = p->e_pooled_se = NAN;
    if (!n) return;
    double h[EF_NBINS] = { 0 };
    for (int a = 0; a < n; a++)
        for (int b = 0; b < EF_NBINS; b++) h[b] += out[ok[a]].hist[b];
    p->e_pooled = ef_hist_error(h, ref);
    if (n < 2) return;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, 1000u + (unsigned long)k);
    double eb[400];
    for (int it = 0; it < 400; it++) {
        memset(h, 0, sizeof h);
        for (int a = 0; a < n; a++) {
            const task_out *o = &out[ok[gsl_rng_uniform_int(g, (unsigned long)n)]];
            for (int b = 0; b < EF_NBINS; b++) h[b] += o->hist[b];
        }
        eb[it] = ef_hist_error(h, ref);
    }
    p->e_pooled_se = gsl_stats_sd(eb, 1, 400);
    gsl_rng_free(g);
}

/* s.e. of e_pooled(b) - e_pooled(a) by a paired bootstrap over the
 * replicas that succeeded at both points. */
static double paired_se(const task_out *oa, const task_out *ob, int R, const double *ref, unsigned long seed)
{
    int ok[4096], n = 0;
    for (int r = 0; r < R && n < 4096; r++)
        if (oa[r].ok && ob[r].ok) ok[n++] = r;
    if (n < 2) return NAN;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, seed);
    double d[400];
    for (int it = 0; it < 400; it++) {
        double ha[EF_NBINS] = { 0 }, hb[EF_NBINS] = { 0 };
        for (int a = 0; a < n; a++) {
            int r = ok[gsl_rng_uniform_int(g, (unsigned long)n)];
            for (int b = 0; b < EF_NBINS; b++) ha[b] += oa[r].hist[b], hb[b] += ob[r].hist[b];
        }
        d[it] = ef_hist_error(hb, ref) - ef_hist_error(ha, ref);
    }
    gsl_rng_free(g);
    return gsl_stats_sd(d, 1, 400);
}

static void summarise(ef_fit_result *res, const task_out *out, int R, const ef_reference *refh)
{
    const double ref_sigma = refh->sigma;
    const int np = res->ng * res->nb;
    for (int k = 0; k < np; k++) {
        ef_fit_point *p = &res->p[k];
        pooled_error(p, out + k * R, R, refh->freq, k);
        double e[4096], sg[4096];
        int n = 0;
        for (int r = 0; r < R; r++) {
            const task_out *o = &out[k * R + r];
            if (o->ok && n < 4096) e[n] = o->e, sg[n++] = o->sigma;
            else if (!o->ok) {
                if (!p->failed) snprintf(p->failure, sizeof p->failure, "%s", o->msg);
                p->failed++;
            }
        }
        p->replicas = n;
        p->e_mean = n ? gsl_stats_mean(e, 1, (size_t)n) : NAN;
        p->e_sem = n > 1 ? gsl_stats_sd(e, 1, (size_t)n) / sqrt((double)n) : NAN;
        p->sigma = n ? gsl_stats_mean(sg, 1, (size_t)n) : NAN;
        p->e_sigma = n && !isnan(ref_sigma) ? ef_sigma_error(p->sigma, ref_sigma) : NAN;
    }
    /* rank by the pooled histogram's error: it converges to the distance
     * between the model's distribution and the reference as replicas grow,
     * where the replica mean keeps a noise floor of its own */
    res->best = -1;
    for (int k = 0; k < np; k++)
        if (res->p[k].replicas && (res->best < 0 || res->p[k].e_pooled < res->p[res->best].e_pooled))
            res->best = k;
    if (res->best < 0) return;
    const ef_fit_point *bp = &res->p[res->best];
    res->gb_lo = res->gb_hi = bp->gammabar, res->B_lo = res->B_hi = bp->B;
    for (int k = 0; k < np; k++) {
        ef_fit_point *p = &res->p[k];
        p->z_best = NAN;
        if (k == res->best) p->z_best = 0;
        else if (p->replicas) {
            double se = paired_se(out + res->best * R, out + k * R, R, refh->freq, 5000u + (unsigned long)k);
            double d = p->e_pooled - bp->e_pooled;
            p->z_best = se > 0 ? d / se : (d > 0 ? INFINITY : 0);
        }
        if (p->z_best < 2) {
            res->nconsistent++;
            res->gb_lo = fmin(res->gb_lo, p->gammabar), res->gb_hi = fmax(res->gb_hi, p->gammabar);
            res->B_lo = fmin(res->B_lo, p->B), res->B_hi = fmax(res->B_hi, p->B);
        }
    }
    for (int q = 0; q < 3; q++) {
        res->runner[q] = -1;
        for (int k = 0; k < np; k++) {
            if (k == res->best || !res->p[k].replicas) continue;
            int used = 0;
            for (int s = 0; s < q; s++) used |= res->runner[s] == k;
            if (used) continue;
            if (res->runner[q] < 0 || res->p[k].e_pooled < res->p[res->runner[q]].e_pooled)
                res->runner[q] = k;
        }
        if (res->runner[q] >= 0) res->z[q] = res->p[res->runner[q]].z_best;
    }
}

static int write_outputs(const char *dir, const ef_case *c, const ef_fit_result *res,
                         const char *refpath, ef_err *err)
{
    char a[EF_PATH_MAX + 64], b[EF_PATH_MAX + 64];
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
                "case = %s\nreference = %s\nreplicas = %d\nseed = %llu\n", c->path, refpath, c->replicas, c->seed);
    fprintf(fp, "; points are ranked by e_pooled, the error of the replicas' pooled histogram\n"
                "best_gammabar = %.6g\nbest_B = %.6g\nbest_e_pooled = %.6g\nbest_e_pooled_se = %.6g\n"
                "best_e_mean = %.6g\nbest_e_sem = %.6g\n"
                "best_sigma = %.6g\nreference_sigma = %.6g\nbest_e_sigma = %.6g\n",
            bp->gammabar, bp->B, bp->e_pooled, bp->e_pooled_se, bp->e_mean, bp->e_sem, bp->sigma,
            res->ref_sigma, bp->e_sigma);
    for (int q = 0; q < 3; q++)
        if (res->runner[q] >= 0)
            fprintf(fp, "runner_up_%d = %.6g, %.6g, e_pooled = %.6g, %.2f standard errors above the best\n",
                    q + 1, res->p[res->runner[q]].gammabar, res->p[res->runner[q]].B,
                    res->p[res->runner[q]].e_pooled, res->z[q]);
    fprintf(fp, "; consistent with the best: the points less than 2 standard errors above it\n"
                "consistent_points = %d\nconsistent_gammabar = %.6g, %.6g\nconsistent_B = %.6g, %.6g\n",
            res->nconsistent, res->gb_lo, res->gb_hi, res->B_lo, res->B_hi);
    if (res->refined)
        fprintf(fp, "refined_gammabar = %.6g\nrefined_gammabar_se = %.3g\nrefined_B = %.6g\n"
                    "refined_B_se = %.3g\nrefined_e = %.6g\nrefined_extrapolated = %s\n",
                res->gb_hat, res->gb_se, res->B_hat, res->B_se, res->e_hat,
                res->extrapolated ? "yes" : "no");
    if (res->refined)
        fprintf(fp, "refined_determined = %s\n", res->determined ? "yes" : "no (flat within noise or extrapolated)");
    else
        fputs("refined = no (the response surface around the best point has no minimum)\n", fp);
    int failed = 0;
    for (int k = 0; k < res->ng * res->nb; k++) failed += res->p[k].failed;
    fprintf(fp, "failed_runs = %d\n", failed);
    for (int k = 0; k < res->ng * res->nb; k++)
        if (res->p[k].failed)
            fprintf(fp, "failure = gammabar %.6g, B %.6g: %d runs: %s\n", res->p[k].gammabar,
                    res->p[k].B, res->p[k].failed, res->p[k].failure);
    bad = ferror(fp);
    if (fclose(fp) || bad) return ef_err_set(err, EF_EIO, "%s: write error", b);
    char fa[EF_PATH_MAX + 64], fb[EF_PATH_MAX + 64];
    snprintf(fa, sizeof fa, "%s/fit.csv", dir);
    snprintf(fb, sizeof fb, "%s/fit.ini", dir);
    if (rename(a, fa) || rename(b, fb)) return ef_err_set(err, EF_EIO, "%s: cannot rename", dir);
    return 0;
}

void ef_fit_result_free(ef_fit_result *res)
{
    free(res->p);
    res->p = NULL;
}

int ef_fit(ef_case *c, const ef_fit_opts *o, ef_fit_result *res, FILE *report, ef_err *err)
{
    memset(res, 0, sizeof *res);
    char refpath[EF_PATH_MAX], outdir[EF_PATH_MAX + 8], fpath[EF_PATH_MAX];
    if (o->reference) snprintf(refpath, sizeof refpath, "%s", o->reference);
    else if (c->reference[0]) ef_case_path(c, c->reference, refpath, sizeof refpath);
    else return ef_err_set(err, EF_EINPUT, "fit needs a reference: --reference FILE or [fit] reference");
    int rc = ef_case_validate(c, err);
    if (rc) return rc;
    int stochastic = 0;
    ef_solver_kind_info(c->solver_kind, &stochastic, NULL);
    if (!stochastic)
        return ef_err_set(err, EF_EINPUT, "%s: fit varies B, so [solver] kind must be stochastic "
                          "(lie, strang, baoab or em), not %s", c->path, c->solver_kind);
    ef_reference ref;
    if ((rc = ef_reference_read(refpath, &ref, err))) return rc;
    ef_flow_def fdef = ef_case_flow_def(c, fpath, sizeof fpath);
    ef_flow *flow = ef_flow_create(&fdef, err);
    if (!flow) return ef_err_prefix(err, "%s", c->path);

    const int ng = c->fit_gammabar.n, nb = c->fit_B.n, R = c->replicas;
    res->ng = ng, res->nb = nb, res->ref_sigma = ref.sigma;
    res->p = calloc((size_t)(ng * nb), sizeof *res->p);
    job j = { .base = c, .flow = flow, .ref = &ref, .gb = c->fit_gammabar.v, .B = c->fit_B.v,
              .nb = nb, .R = R, .ntasks = ng * nb * R };
    j.out = calloc((size_t)j.ntasks, sizeof *j.out);
    if (!res->p || !j.out) {
        free(j.out);
        ef_flow_free(flow);
        return ef_err_set(err, EF_ENOMEM, "out of memory");
    }
    for (int k = 0; k < ng * nb; k++) res->p[k].gammabar = j.gb[k / nb], res->p[k].B = j.B[k % nb];
    atomic_init(&j.next, 0);
    pthread_mutex_init(&j.lock, NULL);
    j.tty = !o->quiet && isatty(fileno(stderr));
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int nt = o->threads > 0 ? o->threads : (int)(cores > 0 ? cores : 1);
    if (nt > j.ntasks) nt = j.ntasks;
    pthread_t th[64];
    if (nt > 64) nt = 64;
    for (int k = 1; k < nt; k++) pthread_create(&th[k], NULL, worker, &j);
    worker(&j);
    for (int k = 1; k < nt; k++) pthread_join(th[k], NULL);
    if (j.tty) fputc('\n', stderr);
    pthread_mutex_destroy(&j.lock);

    summarise(res, j.out, R, &ref);
    free(j.out);
    ef_flow_free(flow);
    if (res->best < 0) return ef_err_set(err, EF_ESOLVER, "every run of the fit failed: %s", res->p[0].failure);
    refine(res, c->fit_gammabar.v, c->fit_B.v);

    if (o->outdir) snprintf(outdir, sizeof outdir, "%s", o->outdir);
    else snprintf(outdir, sizeof outdir, "out/%s", c->name);
    if (ef_mkdirs(outdir) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", outdir, strerror(errno));
    if ((rc = write_outputs(outdir, c, res, refpath, err))) return rc;

    const ef_fit_point *bp = &res->p[res->best];
    fprintf(report, "fit: %d x %d grid, %d replicas, reference %s (%s)\n", ng, nb, R, refpath, ref.format);
    fprintf(report, "best grid point: gammabar = %g, B = %g: pooled e = %.4f +- %.4f (replica mean %.4f +- %.4f), "
                    "sigma = %.4f", bp->gammabar, bp->B, bp->e_pooled, bp->e_pooled_se, bp->e_mean,
            bp->e_sem, bp->sigma);
    if (!isnan(ref.sigma)) fprintf(report, " (reference %.4f, e_sigma = %.4f)", ref.sigma, bp->e_sigma);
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
        fprintf(report, "no refinement: the surface around the best point has no minimum\n");
    else {
        fprintf(report, "refined (quadratic response surface, bootstrap s.e.): gammabar = %.4g +- %.2g, "
                        "B = %.4g +- %.2g%s\n", res->gb_hat, res->gb_se, res->B_hat, res->B_se,
                res->extrapolated ? " (extrapolated beyond the grid block)" : "");
        if (!res->determined)
            fprintf(report, "  -> not determined by the data: the error surface is flat within its noise\n"
                            "     (more replicas, or a longer reference, would be needed)\n");
    }
    int failed = 0;
    for (int k = 0; k < ng * nb; k++) failed += res->p[k].failed;
    if (failed) fprintf(report, "%d runs failed (see fit.ini)\n", failed);
    fprintf(report, "wrote %s/fit.csv and %s/fit.ini\n", outdir, outdir);
    return 0;
}
