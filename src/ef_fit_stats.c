/* ef_fit_stats — see ef_fit_stats.h.  Every bootstrap draws from a GSL
 * taus2 stream with a fixed seed, so the same runs give the same errors. */
#include "ef_fit_stats.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

/* The replicas that succeeded at a point (at both, if ob is given). */
int ef_fit_succeeded(const ef_fit_run *oa, const ef_fit_run *ob, int R, int *ok)
{
    int n = 0;
    for (int r = 0; r < R; r++)
        if (oa[r].ok && (!ob || ob[r].ok)) ok[n++] = r;
    return n;
}

/* Pooled frequencies of one point over the replicas pick[0..n-1]. */
void ef_fit_pooled_freq(const ef_fit_run *o, const int *pick, int n, double *f)
{
    double s = 0;
    memset(f, 0, EF_NBINS * sizeof *f);
    for (int a = 0; a < n; a++)
        if (o[pick[a]].ok)
            for (int q = 0; q < EF_NBINS; q++) f[q] += o[pick[a]].hist[q];
    for (int q = 0; q < EF_NBINS; q++) s += f[q];
    for (int q = 0; q < EF_NBINS; q++) f[q] = s > 0 ? f[q] / s : 0;
}

/* e of the replicas' pooled histogram, and its standard error by a
 * bootstrap over replicas (gsl_rng seeded per point: reproducible). */
void ef_fit_pooled_error(ef_fit_point *p, const ef_fit_run *out, int R, const double *ref, int k)
{
    int ok[EF_MAX_REPLICAS], pick[EF_MAX_REPLICAS];
    const int n = ef_fit_succeeded(out, NULL, R, ok);
    double f[EF_NBINS], eb[400];
    p->e_pooled = p->e_pooled_se = NAN;
    if (!n) return;
    ef_fit_pooled_freq(out, ok, n, f);
    p->e_pooled = ef_reference_hist_error(f, ref);
    if (n < 2) return;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, 1000u + (unsigned long)k);
    for (int it = 0; it < 400; it++) {
        for (int a = 0; a < n; a++) pick[a] = ok[gsl_rng_uniform_int(g, (unsigned long)n)];
        ef_fit_pooled_freq(out, pick, n, f);
        eb[it] = ef_reference_hist_error(f, ref);
    }
    p->e_pooled_se = gsl_stats_sd(eb, 1, 400);
    gsl_rng_free(g);
}

/* s.e. of e_pooled(b) - e_pooled(a) by a paired bootstrap over the
 * replicas that succeeded at both points. */
double ef_fit_paired_se(const ef_fit_run *oa, const ef_fit_run *ob, int R, const double *ref, unsigned long seed)
{
    int ok[EF_MAX_REPLICAS], pick[EF_MAX_REPLICAS];
    const int n = ef_fit_succeeded(oa, ob, R, ok);
    if (n < 2) return NAN;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, seed);
    double d[400], fa[EF_NBINS], fb[EF_NBINS];
    for (int it = 0; it < 400; it++) {
        for (int a = 0; a < n; a++) pick[a] = ok[gsl_rng_uniform_int(g, (unsigned long)n)];
        ef_fit_pooled_freq(oa, pick, n, fa);
        ef_fit_pooled_freq(ob, pick, n, fb);
        d[it] = ef_reference_hist_error(fb, ref) - ef_reference_hist_error(fa, ref);
    }
    gsl_rng_free(g);
    return gsl_stats_sd(d, 1, 400);
}

/* A point's statistics from its R replicas o[0..R-1]; k seeds its bootstrap. */
void ef_fit_point_stats(ef_fit_point *p, const ef_fit_run *o, int R, const ef_reference *refh, int k)
{
    ef_fit_pooled_error(p, o, R, refh->freq, k);
    double e[EF_MAX_REPLICAS];
    int n = 0;
    /* sigma over the pooled samples (as the histogram, and as the reference's):
     * the runs' means and sums of squares combine exactly */
    double ns = 0, s1 = 0, ss = 0;
    for (int r = 0; r < R; r++) {
        if (o[r].ok) {
            e[n++] = o[r].e;
            ns += (double)o[r].n, s1 += (double)o[r].n * o[r].mean;
        } else {
            if (!p->failed) snprintf(p->failure, sizeof p->failure, "%s", o[r].msg);
            p->failed++;
        }
    }
    const double mall = ns > 0 ? s1 / ns : NAN;
    for (int r = 0; r < R; r++)
        if (o[r].ok && o[r].n > 1)
            ss += ((double)o[r].n - 1) * o[r].sigma * o[r].sigma
                  + (double)o[r].n * (o[r].mean - mall) * (o[r].mean - mall);
        else if (o[r].ok)
            ss += (double)o[r].n * (o[r].mean - mall) * (o[r].mean - mall);
    p->replicas = n;
    p->e_mean = n ? gsl_stats_mean(e, 1, (size_t)n) : NAN;
    p->e_sem = n > 1 ? gsl_stats_sd(e, 1, (size_t)n) / sqrt((double)n) : NAN;
    p->sigma = ns > 1 ? sqrt(ss / (ns - 1)) : NAN;
    p->e_sigma = n && !isnan(refh->sigma) ? ef_reference_sigma_error(p->sigma, refh->sigma) : NAN;
}

/* How many runs of the model the reference's own noise is worth, judged
 * from its distance to the best point.  With E1 the L1 distance of one run
 * from the truth, e(pooled of n runs, ref) ~ E1 sqrt(1/n + 1/K) (independent
 * noise: variances add bin by bin), and E1 follows from the leave-one-out
 * distances e(run r, pooled of the others) ~ E1 sqrt(1 + 1/(n - 1)).  A
 * misfit of the model makes K smaller, the uncertainty larger: the safe
 * side.  INFINITY: the reference looks noiseless at this resolution. */
double ef_fit_reference_runs(const ef_fit_run *o, int R, double e_pooled)
{
    double tot[EF_NBINS] = { 0 }, loo = 0;
    int n = 0;
    for (int r = 0; r < R; r++)
        if (o[r].ok) {
            n++;
            for (int q = 0; q < EF_NBINS; q++) tot[q] += o[r].hist[q];
        }
    if (n < 3) return INFINITY;
    for (int r = 0; r < R; r++)
        if (o[r].ok) {
            double rest[EF_NBINS];
            for (int q = 0; q < EF_NBINS; q++) rest[q] = tot[q] - o[r].hist[q];
            loo += ef_reference_hist_error(o[r].hist, rest);
        }
    double e1 = loo / n / sqrt(1 + 1.0 / (n - 1));
    double inv_k = (e_pooled / e1) * (e_pooled / e1) - 1.0 / n;
    return inv_k > 0 ? 1 / inv_k : INFINITY;
}

void ef_fit_summarise(ef_fit_result *res, const ef_fit_run *out, int R, const ef_reference *refh)
{
    const int np = res->ng * res->nb;
    for (int k = 0; k < np; k++) ef_fit_point_stats(&res->p[k], out + k * R, R, refh, k);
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
            double se = ef_fit_paired_se(out + res->best * R, out + k * R, R, refh->freq, 5000u + (unsigned long)k);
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
