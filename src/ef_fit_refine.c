/* ef_fit_refine — see ef_fit_refine.h.
 *
 * e is an L1 distance, so near its minimum it has a kink, not a parabola,
 * and a quadratic fitted to e itself is biased.  The histogram is what
 * depends smoothly on the parameters: each bin's pooled frequency is
 * fitted by least squares with a quadratic in the grid offsets (u, w) over
 * the block around the best point, and e of that surrogate histogram is
 * minimised inside the block by GSL's Nelder-Mead simplex.  (The bins'
 * fits add up to 1, as the data do: least squares is linear and the model
 * has a constant.)  Uncertainty: a bootstrap over replicas, resampling the
 * same replica indices at every block point (they share seeds). */
#include "ef_fit_refine.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "ef_fit_stats.h"
#include "ef_reference.h"

const char *const ef_fit_edge_name[] = { "interior", "block edge", "grid edge" };
const char *const ef_fit_edge_note[] = { "", " (on the edge of the block around the best point)",
                                         " (on the edge of the grid: the minimum may lie beyond it)" };

typedef struct block {
    int n, ncol;                       /* points; quadratic terms in use */
    int k[9];                          /* grid index of each point */
    double u[9], w[9];                 /* offsets from the best, grid steps */
    double umin, umax, wmin, wmax;
    int terms[6];                      /* which of 1, u, w, u^2, uw, w^2 */
    int curved_u, curved_w;            /* the axis has the quadratic term */
} block;

typedef struct surrogate {
    const block *b;
    const double *ref;
    double coef[EF_NBINS][6];
} surrogate;

static double term(int t, double u, double w)
{
    switch (t) {
    case 0: return 1;
    case 1: return u;
    case 2: return w;
    case 3: return u * u;
    case 4: return u * w;
    default: return w * w;
    }
}

/* The block around the best point: on each axis the three grid values
 * nearest it (all of them if the axis has fewer), shifted inwards at the
 * grid's edge so that every axis with three values gets its curvature.  A
 * term enters the quadratic only if its axis has enough distinct values. */
static int clampi(int v, int lo, int hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* The quadratic's terms for du x dw distinct grid values; 0 if too few points. */
static int set_terms(block *b, int du, int dw)
{
    b->ncol = 0;
    b->terms[b->ncol++] = 0;
    if (du >= 2) b->terms[b->ncol++] = 1;
    if (dw >= 2) b->terms[b->ncol++] = 2;
    if (du >= 3) b->terms[b->ncol++] = 3;
    if (du >= 2 && dw >= 2) b->terms[b->ncol++] = 4;
    if (dw >= 3) b->terms[b->ncol++] = 5;
    b->curved_u = du >= 3, b->curved_w = dw >= 3;
    return b->n >= b->ncol && b->ncol > 1;
}

static int make_block(block *b, const ef_fit_result *res, int best)
{
    const int ng = res->ng, nb = res->nb, ib = best / nb, jb = best % nb;
    const int i0 = clampi(ib - 1, 0, ng > 3 ? ng - 3 : 0), i1 = i0 + 2 < ng ? i0 + 2 : ng - 1;
    const int j0 = clampi(jb - 1, 0, nb > 3 ? nb - 3 : 0), j1 = j0 + 2 < nb ? j0 + 2 : nb - 1;
    memset(b, 0, sizeof *b);
    b->umin = i0 - ib, b->umax = i1 - ib, b->wmin = j0 - jb, b->wmax = j1 - jb;
    for (int i = i0; i <= i1; i++)
        for (int j = j0; j <= j1; j++) {
            if (res->p[i * nb + j].replicas < 2) continue;
            b->k[b->n] = i * nb + j, b->u[b->n] = i - ib, b->w[b->n] = j - jb;
            b->n++;
        }
    return set_terms(b, i1 - i0 + 1, j1 - j0 + 1);
}

static void surrogate_fit(surrogate *sg, const double (*freq)[EF_NBINS])
{
    const block *b = sg->b;
    gsl_matrix *X = gsl_matrix_alloc((size_t)b->n, (size_t)b->ncol);
    gsl_matrix *cov = gsl_matrix_alloc((size_t)b->ncol, (size_t)b->ncol);
    gsl_vector *y = gsl_vector_alloc((size_t)b->n), *c = gsl_vector_alloc((size_t)b->ncol);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)b->n, (size_t)b->ncol);
    for (int k = 0; k < b->n; k++)
        for (int t = 0; t < b->ncol; t++) gsl_matrix_set(X, (size_t)k, (size_t)t, term(b->terms[t], b->u[k], b->w[k]));
    for (int q = 0; q < EF_NBINS; q++) {
        double chisq;
        for (int k = 0; k < b->n; k++) gsl_vector_set(y, (size_t)k, freq[k][q]);
        gsl_multifit_linear(X, y, c, cov, &chisq, ws);
        memset(sg->coef[q], 0, sizeof sg->coef[q]);
        for (int t = 0; t < b->ncol; t++) sg->coef[q][b->terms[t]] = gsl_vector_get(c, (size_t)t);
    }
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X), gsl_matrix_free(cov);
    gsl_vector_free(y), gsl_vector_free(c);
}

/* e of the surrogate at (u, w), clamped into the block; the distance
 * outside is added so that the simplex walks back in. */
static double surrogate_e(const gsl_vector *x, void *p)
{
    const surrogate *sg = p;
    double u = gsl_vector_get(x, 0), w = gsl_vector_get(x, 1);
    double uc = fmin(fmax(u, sg->b->umin), sg->b->umax), wc = fmin(fmax(w, sg->b->wmin), sg->b->wmax);
    double h[EF_NBINS];
    for (int q = 0; q < EF_NBINS; q++) {
        double f = 0;
        for (int t = 0; t < 6; t++) f += sg->coef[q][t] * term(t, uc, wc);
        h[q] = fmax(f, 0); /* a frequency */
    }
    return ef_reference_hist_error(h, sg->ref) + fabs(u - uc) + fabs(w - wc);
}

static int surrogate_min(surrogate *sg, double *u, double *w, double *e)
{
    gsl_multimin_function fn = { surrogate_e, 2, sg };
    gsl_vector *x = gsl_vector_calloc(2), *step = gsl_vector_alloc(2);
    gsl_vector_set_all(step, 0.5);
    gsl_multimin_fminimizer *m = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 2);
    gsl_multimin_fminimizer_set(m, &fn, x, step);
    int status = GSL_CONTINUE;
    for (int it = 0; it < 1000 && status == GSL_CONTINUE; it++) {
        if (gsl_multimin_fminimizer_iterate(m)) break;
        status = gsl_multimin_test_size(gsl_multimin_fminimizer_size(m), 1e-5);
    }
    const block *b = sg->b;
    *u = fmin(fmax(gsl_vector_get(m->x, 0), b->umin), b->umax);
    *w = fmin(fmax(gsl_vector_get(m->x, 1), b->wmin), b->wmax);
    *e = m->fval;
    gsl_multimin_fminimizer_free(m);
    gsl_vector_free(x), gsl_vector_free(step);
    return status == GSL_SUCCESS;
}

int ef_fit_surrogate_min(int n, const double *u, const double *w, const double (*freq)[EF_NBINS],
                         const double *ref, double *uhat, double *what, double *ehat)
{
    block b;
    memset(&b, 0, sizeof b);
    if (n < 1 || n > 9) return 0;
    double us[9], ws[9];
    int du = 0, dw = 0;
    for (int k = 0; k < n; k++) {
        int newu = 1, neww = 1;
        for (int q = 0; q < du; q++) newu &= us[q] != u[k];
        for (int q = 0; q < dw; q++) neww &= ws[q] != w[k];
        if (newu) us[du++] = u[k];
        if (neww) ws[dw++] = w[k];
        b.u[k] = u[k], b.w[k] = w[k];
        b.umin = k ? fmin(b.umin, u[k]) : u[k], b.umax = k ? fmax(b.umax, u[k]) : u[k];
        b.wmin = k ? fmin(b.wmin, w[k]) : w[k], b.wmax = k ? fmax(b.wmax, w[k]) : w[k];
    }
    b.n = n;
    if (!set_terms(&b, du, dw)) return 0;
    surrogate sg = { &b, ref, { { 0 } } };
    surrogate_fit(&sg, freq);
    return surrogate_min(&sg, uhat, what, ehat);
}

/* Grid value at a fractional index (linear between nodes). */
static double grid_at(const double *v, int n, double idx)
{
    if (n == 1) return v[0];
    int k = (int)floor(idx);
    k = k < 0 ? 0 : (k > n - 2 ? n - 2 : k);
    return v[k] + (idx - k) * (v[k + 1] - v[k]);
}

/* The best point of pooled frequencies f (np points, f[k * EF_NBINS ...])
 * against ref, among the points with 2 or more replicas; -1 if none. */
static int best_of(const ef_fit_result *res, const double *f, const double *ref)
{
    int best = -1;
    double eb = INFINITY;
    for (int k = 0; k < res->ng * res->nb; k++) {
        if (res->p[k].replicas < 2) continue;
        double e = ef_reference_hist_error(f + (size_t)k * EF_NBINS, ref);
        if (e < eb) eb = e, best = k;
    }
    return best;
}

void ef_fit_refine(ef_fit_result *res, const ef_fit_run *out, int R, const double *ref, const double *gb,
                   const double *B, double ref_runs)
{
    block b;
    if (!make_block(&b, res, res->best)) return;
    const int ng = res->ng, nb = res->nb, np = ng * nb, ib = res->best / nb, jb = res->best % nb;
    surrogate sg = { &b, ref, { { 0 } } };
    double freq[9][EF_NBINS];
    int all[EF_MAX_REPLICAS]; /* 0 .. R-1: pooled_freq skips the failed ones */
    for (int r = 0; r < R; r++) all[r] = r;
    for (int k = 0; k < b.n; k++) ef_fit_pooled_freq(out + b.k[k] * R, all, R, freq[k]);
    surrogate_fit(&sg, (const double (*)[EF_NBINS])freq);
    double um, wm, em;
    if (!surrogate_min(&sg, &um, &wm, &em)) return;
    res->refined = 1;
    /* where the minimum sits: on an edge of the block inside the grid (the
     * surface falls further out), or on an edge of the grid itself */
    const double eps = 1e-3; /* grid steps */
    int lo_u = b.umax > b.umin && um < b.umin + eps, hi_u = b.umax > b.umin && um > b.umax - eps;
    int lo_w = b.wmax > b.wmin && wm < b.wmin + eps, hi_w = b.wmax > b.wmin && wm > b.wmax - eps;
    int grid_edge = (lo_u && ib + b.umin == 0) || (hi_u && ib + b.umax == ng - 1)
                    || (lo_w && jb + b.wmin == 0) || (hi_w && jb + b.wmax == nb - 1);
    res->edge = grid_edge ? EF_FIT_GRID_EDGE : (lo_u || hi_u || lo_w || hi_w) ? EF_FIT_BLOCK_EDGE : EF_FIT_INTERIOR;
    res->gb_hat = grid_at(gb, ng, ib + um);
    res->B_hat = grid_at(B, nb, jb + wm);
    res->e_hat = em;
    res->gb_block[0] = gb[ib + (int)b.umin], res->gb_block[1] = gb[ib + (int)b.umax];
    res->B_block[0] = B[jb + (int)b.wmin], res->B_block[1] = B[jb + (int)b.wmax];
    /* bootstrap of the whole estimator: the model's noise by resampling
     * replicas (the same picks at every point: they share seeds), the
     * reference's by adding to it the deviation of K resampled runs at the
     * best point from their mean, K its worth in runs (reference_runs); each
     * resample picks its own best point and block, as the data did, so the
     * spread includes the grid search's own uncertainty (a bootstrap inside
     * the data's block alone understated it 2 to 3 times: docs/paper.md) */
    const ef_fit_run *ob = out + res->best * R;
    res->ref_runs_how = "given";
    res->ref_runs = ref_runs;
    if (!(ref_runs > 0)) {
        res->ref_runs = ef_fit_reference_runs(ob, R, res->p[res->best].e_pooled);
        res->ref_runs_how = "estimated";
        /* closer than the noise allows: the best point's e is the least of
         * many noisy values, biased low; do not trust the reference beyond
         * the pooled replicas */
        if (!isfinite(res->ref_runs) || res->ref_runs > R) res->ref_runs = R, res->ref_runs_how = "capped at the replicas";
    }
    const int kref = (int)fmin(fmax(round(res->ref_runs), 1), EF_MAX_REPLICAS);
    double pbest[EF_NBINS], qref[EF_NBINS], refb[EF_NBINS];
    ef_fit_pooled_freq(ob, all, R, pbest);
    int okb[EF_MAX_REPLICAS]; /* the reference's noise: drawn from successful runs */
    const int nokb = ef_fit_succeeded(ob, NULL, R, okb);
    double *fall = malloc((size_t)np * EF_NBINS * sizeof *fall);
    if (!fall) {
        res->gb_se = res->B_se = NAN;
        res->det_gb = res->det_B = res->determined = 0;
        return;
    }
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 12345);
    enum { NBOOT = 200 };
    double bu[NBOOT], bw[NBOOT], bg[NBOOT], bB[NBOOT];
    int pick[EF_MAX_REPLICAS], kpick[EF_MAX_REPLICAS], nok = 0;
    for (int it = 0; it < NBOOT; it++) {
        for (int a = 0; a < R; a++) pick[a] = (int)gsl_rng_uniform_int(r, (unsigned long)R);
        for (int a = 0; a < kref; a++) kpick[a] = okb[gsl_rng_uniform_int(r, (unsigned long)nokb)];
        ef_fit_pooled_freq(ob, kpick, kref, qref);
        for (int q = 0; q < EF_NBINS; q++) refb[q] = fmax(ref[q] + qref[q] - pbest[q], 0);
        for (int k = 0; k < np; k++)
            if (res->p[k].replicas >= 2) ef_fit_pooled_freq(out + k * R, pick, R, fall + (size_t)k * EF_NBINS);
        int best = best_of(res, fall, refb);
        block bb;
        if (best < 0 || !make_block(&bb, res, best)) continue;
        for (int k = 0; k < bb.n; k++) memcpy(freq[k], fall + (size_t)bb.k[k] * EF_NBINS, sizeof freq[k]);
        surrogate sb = { &bb, refb, { { 0 } } };
        surrogate_fit(&sb, (const double (*)[EF_NBINS])freq);
        double uu, ww, ee;
        if (!surrogate_min(&sb, &uu, &ww, &ee)) continue;
        /* as absolute fractional grid indices */
        bu[nok] = best / nb + uu, bw[nok] = best % nb + ww;
        bg[nok] = grid_at(gb, ng, bu[nok]), bB[nok] = grid_at(B, nb, bw[nok]);
        nok++;
    }
    gsl_rng_free(r);
    free(fall);
    res->gb_se = nok > 1 ? gsl_stats_sd(bg, 1, (size_t)nok) : NAN;
    res->B_se = nok > 1 ? gsl_stats_sd(bB, 1, (size_t)nok) : NAN;
    /* determined, per axis: the surrogate has the axis's curvature, the
     * minimum is off the block's edges, the bootstrap pins it to less than
     * half a grid step (a minimum wandering at random over the three values
     * would spread by about 0.6 steps) ... */
    double su = nok > 1 ? gsl_stats_sd(bu, 1, (size_t)nok) : NAN;
    double sw = nok > 1 ? gsl_stats_sd(bw, 1, (size_t)nok) : NAN;
    /* ... and the grid's own test already confines it to the block: the
     * points consistent with the best lie inside it ... */
    int in_gb = res->gb_lo >= res->gb_block[0] && res->gb_hi <= res->gb_block[1];
    int in_B = res->B_lo >= res->B_block[0] && res->B_hi <= res->B_block[1];
    /* ... with replicas enough for a bootstrap: with n of them it sees
     * only (2n - 1 choose n) distinct resamples (3 at n = 2) */
    const int enough = nokb >= 5;
    /* ... and the consistent set's test means something only where the
     * grid has values beyond the block on both sides: on a 3-value axis the
     * block is the whole axis, and "inside the block" holds whatever the
     * data say */
    const int beyond_u = ib + (int)b.umin > 0 && ib + (int)b.umax < ng - 1;
    const int beyond_w = jb + (int)b.wmin > 0 && jb + (int)b.wmax < nb - 1;
    res->det_gb = ng == 1 || (enough && beyond_u && b.curved_u && !lo_u && !hi_u && su < 0.5 && in_gb);
    res->det_B = nb == 1 || (enough && beyond_w && b.curved_w && !lo_w && !hi_w && sw < 0.5 && in_B);
    res->determined = res->det_gb && res->det_B;
    /* the first reason that holds, for fit.ini */
    char *why[2] = { res->why_gb, res->why_B };
    const int det[2] = { res->det_gb, res->det_B }, beyond[2] = { beyond_u, beyond_w };
    const int curved[2] = { b.curved_u, b.curved_w }, edge[2] = { lo_u || hi_u, lo_w || hi_w }, in[2] = { in_gb, in_B };
    const double spread[2] = { su, sw };
    for (int a = 0; a < 2; a++) {
        why[a][0] = 0;
        if (det[a]) continue;
        snprintf(why[a], sizeof res->why_gb, "%s",
                 !enough ? "fewer than 5 successful replicas at the best point: too few for a bootstrap"
                 : !beyond[a] ? "the grid has no value beyond the block on one side, so the consistent set cannot be tested"
                 : !curved[a] ? "the block has fewer than 3 values on this axis: no curvature"
                 : edge[a] ? "the minimum lies on the block's edge"
                 : !(spread[a] < 0.5) ? "the bootstrap spreads it over half a grid step or more"
                 : !in[a] ? "points consistent with the best lie outside the block"
                 : "");
    }
}
