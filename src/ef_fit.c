/* ef_fit — see ef_fit.h.
 *
 * Ranking: by e_pooled, the error of the histogram pooled over a point's
 * replicas, with a bootstrap standard error over replicas; fit.csv also
 * gives the replica mean e_mean and its s.e. (the paper's one-run error).
 * A point's distance from the best, z_best, is its excess error over the
 * standard error of that excess, from a paired bootstrap: replica r of both
 * points ran on the same seed, so each resample takes the same replicas at
 * both, and whatever noise they share cancels.  Points with z_best < 2 are
 * consistent with the best; their span on each axis is what the data leave
 * open.
 *
 * Refinement (below, "refinement"): a quadratic surrogate of the
 * histogram over the 3 x 3 block of grid points around the best, its e
 * minimised by GSL's simplex, a bootstrap for the uncertainty (model and
 * reference noise), and a check run at the refined point. */
#include "ef_fit.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multimin.h>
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
    double e, sigma, mean;  /* sigma and mean of theta mod pi over the run's samples */
    size_t n;
    double hist[EF_NBINS]; /* counts, for the pooled histogram */
    char msg[200];
} task_out;

typedef struct job {
    const ef_sim_def *base;  /* the case's simulation; gammabar, B and the seed vary */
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
    ef_sim_def def = *j->base;
    def.model.gammabar = j->gb[point / j->nb];
    def.model.B = j->B[point % j->nb];
    def.seed = ef_rng_derive(j->base->seed, (unsigned long long)r);
    ef_err err = { 0 };
    ef_sim *sim = ef_sim_create(&def, &err);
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
        o->mean = ef_observe_theta_mean(obs);
        o->n = ef_observe_histogram(obs, hist);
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

/* Runs every task of j on `threads` threads (0: one per online core). */
static void run_job(job *j, int threads, int tty)
{
    atomic_init(&j->next, 0);
    pthread_mutex_init(&j->lock, NULL);
    j->done = 0, j->tty = tty;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int nt = threads > 0 ? threads : (int)(cores > 0 ? cores : 1);
    if (nt > j->ntasks) nt = j->ntasks;
    if (nt > 64) nt = 64;
    pthread_t th[64];
    for (int k = 1; k < nt; k++)
        if (pthread_create(&th[k], NULL, worker, j)) {
            nt = k; /* fewer threads; the tasks still all run */
            break;
        }
    worker(j);
    for (int k = 1; k < nt; k++) pthread_join(th[k], NULL);
    if (tty) fputc('\n', stderr);
    pthread_mutex_destroy(&j->lock);
}

/* ---- refinement: a surrogate of the histogram, then a minimiser ----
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

static const char *const edge_name[] = { "interior", "block edge", "grid edge" };
static const char *const edge_note[] = { "", " (on the edge of the block around the best point)",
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

static int make_block(block *b, const ef_fit_result *res)
{
    const int ng = res->ng, nb = res->nb, ib = res->best / nb, jb = res->best % nb;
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

/* The replicas that succeeded at a point (at both, if ob is given). */
static int succeeded(const task_out *oa, const task_out *ob, int R, int *ok)
{
    int n = 0;
    for (int r = 0; r < R; r++)
        if (oa[r].ok && (!ob || ob[r].ok)) ok[n++] = r;
    return n;
}

/* Pooled frequencies of one point over the replicas pick[0..n-1]. */
static void pooled_freq(const task_out *o, const int *pick, int n, double *f)
{
    double s = 0;
    memset(f, 0, EF_NBINS * sizeof *f);
    for (int a = 0; a < n; a++)
        if (o[pick[a]].ok)
            for (int q = 0; q < EF_NBINS; q++) f[q] += o[pick[a]].hist[q];
    for (int q = 0; q < EF_NBINS; q++) s += f[q];
    for (int q = 0; q < EF_NBINS; q++) f[q] = s > 0 ? f[q] / s : 0;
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
    return ef_hist_error(h, sg->ref) + fabs(u - uc) + fabs(w - wc);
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

/* How many runs of the model the reference's own noise is worth, judged
 * from its distance to the best point.  With E1 the L1 distance of one run
 * from the truth, e(pooled of n runs, ref) ~ E1 sqrt(1/n + 1/K) (independent
 * noise: variances add bin by bin), and E1 follows from the leave-one-out
 * distances e(run r, pooled of the others) ~ E1 sqrt(1 + 1/(n - 1)).  A
 * misfit of the model makes K smaller, the uncertainty larger: the safe
 * side.  INFINITY: the reference looks noiseless at this resolution. */
static double reference_runs(const task_out *o, int R, double e_pooled)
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
            loo += ef_hist_error(o[r].hist, rest);
        }
    double e1 = loo / n / sqrt(1 + 1.0 / (n - 1));
    double inv_k = (e_pooled / e1) * (e_pooled / e1) - 1.0 / n;
    return inv_k > 0 ? 1 / inv_k : INFINITY;
}

static void refine(ef_fit_result *res, const task_out *out, int R, const double *ref, const double *gb,
                   const double *B, double ref_runs)
{
    block b;
    if (!make_block(&b, res)) return;
    const int ng = res->ng, nb = res->nb, ib = res->best / nb, jb = res->best % nb;
    surrogate sg = { &b, ref, { { 0 } } };
    double freq[9][EF_NBINS];
    int all[EF_MAX_REPLICAS]; /* 0 .. R-1: pooled_freq skips the failed ones */
    for (int r = 0; r < R; r++) all[r] = r;
    for (int k = 0; k < b.n; k++) pooled_freq(out + b.k[k] * R, all, R, freq[k]);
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
    /* bootstrap: the model's noise by resampling replicas (the same picks
     * at every block point), the reference's by adding to it the deviation
     * of K resampled runs at the best point from their mean, K its worth in
     * runs (reference_runs) */
    const task_out *ob = out + res->best * R;
    res->ref_runs_how = "given";
    res->ref_runs = ref_runs;
    if (!(ref_runs > 0)) {
        res->ref_runs = reference_runs(ob, R, res->p[res->best].e_pooled);
        res->ref_runs_how = "estimated";
        /* closer than the noise allows: the best point's e is the least of
         * many noisy values, biased low; do not trust the reference beyond
         * the pooled replicas */
        if (!isfinite(res->ref_runs) || res->ref_runs > R) res->ref_runs = R, res->ref_runs_how = "capped at the replicas";
    }
    const int kref = (int)fmin(fmax(round(res->ref_runs), 1), EF_MAX_REPLICAS);
    double pbest[EF_NBINS], qref[EF_NBINS], refb[EF_NBINS];
    pooled_freq(ob, all, R, pbest);
    int okb[EF_MAX_REPLICAS]; /* the reference's noise: drawn from successful runs */
    const int nokb = succeeded(ob, NULL, R, okb);
    sg.ref = refb;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 12345);
    enum { NBOOT = 200 };
    double bu[NBOOT], bw[NBOOT], bg[NBOOT], bB[NBOOT];
    int pick[EF_MAX_REPLICAS], nok = 0;
    for (int it = 0; it < NBOOT; it++) {
        for (int a = 0; a < R; a++) pick[a] = (int)gsl_rng_uniform_int(r, (unsigned long)R);
        for (int k = 0; k < b.n; k++) pooled_freq(out + b.k[k] * R, pick, R, freq[k]);
        surrogate_fit(&sg, (const double (*)[EF_NBINS])freq);
        for (int a = 0; a < kref; a++) pick[a] = okb[gsl_rng_uniform_int(r, (unsigned long)nokb)];
        pooled_freq(ob, pick, kref, qref);
        for (int q = 0; q < EF_NBINS; q++) refb[q] = fmax(ref[q] + qref[q] - pbest[q], 0);
        double uu, ww, ee;
        if (!surrogate_min(&sg, &uu, &ww, &ee)) continue;
        bu[nok] = uu, bw[nok] = ww;
        bg[nok] = grid_at(gb, ng, ib + uu), bB[nok++] = grid_at(B, nb, jb + ww);
    }
    gsl_rng_free(r);
    res->gb_se = nok > 1 ? gsl_stats_sd(bg, 1, (size_t)nok) : NAN;
    res->B_se = nok > 1 ? gsl_stats_sd(bB, 1, (size_t)nok) : NAN;
    /* determined, per axis: the surrogate has the axis's curvature, the
     * minimum is off the block's edges, the bootstrap pins it to less than
     * half a grid step (a minimum wandering at random over the three values
     * would spread by about 0.6 steps) ... */
    double su = nok > 1 ? gsl_stats_sd(bu, 1, (size_t)nok) : NAN;
    double sw = nok > 1 ? gsl_stats_sd(bw, 1, (size_t)nok) : NAN;
    res->gb_block[0] = gb[ib + (int)b.umin], res->gb_block[1] = gb[ib + (int)b.umax];
    res->B_block[0] = B[jb + (int)b.wmin], res->B_block[1] = B[jb + (int)b.wmax];
    /* ... and the grid's own test already confines it to the block: the
     * points consistent with the best lie inside it.  (The bootstrap of an
     * argmin of a noisy L1 surface under-states its spread where the
     * surface is flat: docs/paper.md measures it, hence this condition.) */
    int in_gb = res->gb_lo >= res->gb_block[0] && res->gb_hi <= res->gb_block[1];
    int in_B = res->B_lo >= res->B_block[0] && res->B_hi <= res->B_block[1];
    /* ... with replicas enough for a bootstrap: with n of them it sees
     * only (2n - 1 choose n) distinct resamples (3 at n = 2) */
    const int enough = nokb >= 5;
    res->det_gb = ng == 1 || (enough && b.curved_u && !lo_u && !hi_u && su < 0.5 && in_gb);
    res->det_B = nb == 1 || (enough && b.curved_w && !lo_w && !hi_w && sw < 0.5 && in_B);
    res->determined = res->det_gb && res->det_B;
}

/* e of the replicas' pooled histogram, and its standard error by a
 * bootstrap over replicas (gsl_rng seeded per point: reproducible). */
static void pooled_error(ef_fit_point *p, const task_out *out, int R, const double *ref, int k)
{
    int ok[EF_MAX_REPLICAS], pick[EF_MAX_REPLICAS];
    const int n = succeeded(out, NULL, R, ok);
    double f[EF_NBINS], eb[400];
    p->e_pooled = p->e_pooled_se = NAN;
    if (!n) return;
    pooled_freq(out, ok, n, f);
    p->e_pooled = ef_hist_error(f, ref);
    if (n < 2) return;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, 1000u + (unsigned long)k);
    for (int it = 0; it < 400; it++) {
        for (int a = 0; a < n; a++) pick[a] = ok[gsl_rng_uniform_int(g, (unsigned long)n)];
        pooled_freq(out, pick, n, f);
        eb[it] = ef_hist_error(f, ref);
    }
    p->e_pooled_se = gsl_stats_sd(eb, 1, 400);
    gsl_rng_free(g);
}

/* s.e. of e_pooled(b) - e_pooled(a) by a paired bootstrap over the
 * replicas that succeeded at both points. */
static double paired_se(const task_out *oa, const task_out *ob, int R, const double *ref, unsigned long seed)
{
    int ok[EF_MAX_REPLICAS], pick[EF_MAX_REPLICAS];
    const int n = succeeded(oa, ob, R, ok);
    if (n < 2) return NAN;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, seed);
    double d[400], fa[EF_NBINS], fb[EF_NBINS];
    for (int it = 0; it < 400; it++) {
        for (int a = 0; a < n; a++) pick[a] = ok[gsl_rng_uniform_int(g, (unsigned long)n)];
        pooled_freq(oa, pick, n, fa);
        pooled_freq(ob, pick, n, fb);
        d[it] = ef_hist_error(fb, ref) - ef_hist_error(fa, ref);
    }
    gsl_rng_free(g);
    return gsl_stats_sd(d, 1, 400);
}

/* A point's statistics from its R replicas o[0..R-1]; k seeds its bootstrap. */
static void point_stats(ef_fit_point *p, const task_out *o, int R, const ef_reference *refh, int k)
{
    pooled_error(p, o, R, refh->freq, k);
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
    p->e_sigma = n && !isnan(refh->sigma) ? ef_sigma_error(p->sigma, refh->sigma) : NAN;
}

static void summarise(ef_fit_result *res, const task_out *out, int R, const ef_reference *refh)
{
    const int np = res->ng * res->nb;
    for (int k = 0; k < np; k++) point_stats(&res->p[k], out + k * R, R, refh, k);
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
                "case = %s\nreference = %s\nreplicas = %d\nseed = %llu\n"
                "; replica r runs on ef_rng_derive(seed, r); the bootstraps draw from GSL taus2 streams with\n"
                "; fixed seeds (1000 + point, 5000 + point, 7000, 12345), so the same runs give the same errors\n",
            c->path, refpath, c->replicas, c->seed);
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
    if (res->refined) {
        fprintf(fp, "; refined: the minimum of e over a quadratic surrogate of the histogram, bootstrap s.e.\n"
                    "refined_gammabar = %.6g\nrefined_gammabar_se = %.3g\nrefined_B = %.6g\n"
                    "refined_B_se = %.3g\nrefined_e = %.6g\nrefined_where = %s\nrefined_determined = %s\n"
                    "refined_gammabar_determined = %s\nrefined_B_determined = %s\n",
                res->gb_hat, res->gb_se, res->B_hat, res->B_se, res->e_hat, edge_name[res->edge],
                res->determined ? "yes" : "no", res->det_gb ? "yes" : "no", res->det_B ? "yes" : "no");
        fprintf(fp, "; the check: the same replicas run at the refined point\n"
                    "check_replicas = %d\ncheck_e_pooled = %.6g\ncheck_e_pooled_se = %.6g\ncheck_sigma = %.6g\n"
                    "check_z = %.3g\nreference_runs = %.4g (%s)\n",
                res->check.replicas, res->check.e_pooled, res->check.e_pooled_se, res->check.sigma, res->check_z,
                res->ref_runs, res->ref_runs_how);
    } else
        fputs("refined = no (the surrogate's minimiser did not converge, or too few points)\n", fp);
    fprintf(fp, "failed_runs = %d\n", res->failed);
    for (int k = 0; k <= res->ng * res->nb; k++) {
        const ef_fit_point *p = k < res->ng * res->nb ? &res->p[k] : &res->check;
        if (p->failed)
            fprintf(fp, "failure = %sgammabar %.6g, B %.6g: %d runs: %s\n", p == &res->check ? "check, " : "",
                    p->gammabar, p->B, p->failed, p->failure);
    }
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

static void report_axis(FILE *fp, const char *name, int n, double hat, double se, int det, const double *range)
{
    if (n == 1)
        fprintf(fp, "  %s = %.4g: fixed (one grid value)\n", name, hat);
    else
        fprintf(fp, "  %s = %.4g +- %.2g: %s within the block [%g, %g]\n", name, hat, se,
                det ? "determined" : "NOT determined", range[0], range[1]);
}

int ef_fit(ef_case *c, const ef_fit_opts *o, ef_fit_result *res, FILE *report, ef_err *err)
{
    memset(res, 0, sizeof *res);
    char refpath[EF_PATH_MAX], outdir[EF_PATH_MAX + 8];
    if (o->reference) snprintf(refpath, sizeof refpath, "%s", o->reference);
    else if (c->reference[0]) ef_case_path(c, c->reference, refpath, sizeof refpath);
    else return ef_err_set(err, EF_EINPUT, "fit needs a reference: --reference FILE or [fit] reference");
    int rc = ef_case_resolve(c, err);
    if (rc) return rc;
    int stochastic = 0;
    ef_solver_kind_info(c->solver_kind, &stochastic, NULL);
    if (!stochastic)
        return ef_err_set(err, EF_EINPUT, "%s: fit varies B, so [solver] kind must be stochastic "
                          "(lie, strang, baoab or em), not %s", c->path, c->solver_kind);
    ef_reference ref;
    if ((rc = ef_reference_read(refpath, &ref, err))) return rc;
    ef_flow *flow = ef_case_flow(c, err);
    if (!flow) return err->code;
    ef_sim_def base;
    ef_case_sim_def(c, flow, &base);

    const int ng = c->fit_gammabar.n, nb = c->fit_B.n, R = c->replicas;
    res->ng = ng, res->nb = nb, res->ref_sigma = ref.sigma;
    res->p = calloc((size_t)(ng * nb), sizeof *res->p);
    job j = { .base = &base, .ref = &ref, .gb = c->fit_gammabar.v, .B = c->fit_B.v,
              .nb = nb, .R = R, .ntasks = ng * nb * R };
    j.out = calloc((size_t)j.ntasks, sizeof *j.out);
    task_out *check = calloc((size_t)R, sizeof *check);
    if (!res->p || !j.out || !check) {
        free(j.out), free(check);
        ef_flow_free(flow);
        return ef_err_set(err, EF_ENOMEM, "out of memory");
    }
    for (int k = 0; k < ng * nb; k++) res->p[k].gammabar = j.gb[k / nb], res->p[k].B = j.B[k % nb];
    const int tty = !o->quiet && isatty(fileno(stderr));
    run_job(&j, o->threads, tty);
    summarise(res, j.out, R, &ref);
    /* the reference's worth in runs: the case's, else the file's, else estimated */
    const double kref = c->reference_runs > 0 ? c->reference_runs : (ref.runs > 0 ? ref.runs : 0);
    if (res->best >= 0) refine(res, j.out, R, ref.freq, c->fit_gammabar.v, c->fit_B.v, kref);
    if (res->refined && !(c->reference_runs > 0) && ref.runs > 0) res->ref_runs_how = "from the reference's '# runs'";
    if (res->refined) {
        /* the check: R replicas at the refined point, on the same seeds; a
         * surrogate that misleads shows as a worse fit than the best point's */
        job jc = { .base = &base, .ref = &ref, .gb = &res->gb_hat, .B = &res->B_hat,
                   .nb = 1, .R = R, .ntasks = R, .out = check };
        run_job(&jc, o->threads, tty);
        res->check.gammabar = res->gb_hat, res->check.B = res->B_hat;
        point_stats(&res->check, check, R, &ref, ng * nb);
        double se = paired_se(j.out + res->best * R, check, R, ref.freq, 7000u);
        double d = res->check.e_pooled - res->p[res->best].e_pooled;
        res->check_z = se > 0 ? d / se : (d > 0 ? INFINITY : d <= 0 ? 0 : NAN); /* NaN: every check run failed */
        if (!(res->check_z < 2)) res->determined = res->det_gb = res->det_B = 0;
    }
    free(j.out);
    free(check);
    for (int k = 0; k < ng * nb; k++) res->failed += res->p[k].failed;
    res->failed += res->check.failed;
    ef_flow_free(flow);
    if (res->best < 0) return ef_err_set(err, EF_ESOLVER, "every run of the fit failed: %s", res->p[0].failure);

    ef_case_outdir(c, o->outdir, outdir, sizeof outdir);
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
        fprintf(report, "no refinement: too few grid points around the best, or the minimiser did not converge\n");
    else {
        fprintf(report, "refined (surrogate histogram, GSL simplex, bootstrap s.e.), e = %.4f%s:\n", res->e_hat,
                edge_note[res->edge]);
        report_axis(report, "gammabar", ng, res->gb_hat, res->gb_se, res->det_gb, res->gb_block);
        report_axis(report, "B       ", nb, res->B_hat, res->B_se, res->det_B, res->B_block);
        fprintf(report, "  check, %d replicas at the refined point: pooled e = %.4f +- %.4f, %.1f standard errors "
                        "from the best grid point's%s\n", res->check.replicas, res->check.e_pooled,
                res->check.e_pooled_se, res->check_z, res->check_z < 2 ? "" : ": the surrogate misleads here");
        fprintf(report, "  (the s.e. counts the reference's own noise as that of %.3g runs of the model: %s;\n"
                        "   [fit] reference_runs or a '# runs = N' line in the reference sets it.  A parameter\n"
                        "   counts as determined when the points consistent with the best lie in the block and\n"
                        "   the minimum is off its edges, pinned below half a grid step by the bootstrap and\n"
                        "   confirmed by the check)\n",
                res->ref_runs, res->ref_runs_how);
    }
    if (res->failed) fprintf(report, "%d runs failed (see fit.ini)\n", res->failed);
    fprintf(report, "wrote %s/fit.csv and %s/fit.ini\n", outdir, outdir);
    return 0;
}
