/* ef_synlik — see ef_synlik.h. */
#include "ef_synlik.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

enum { EF_MAX_BOOT_R = 4096 };
enum { MAXA = EF_SYNLIK_MAXAXES, MAXTERMS = 1 + MAXA + MAXA * (MAXA + 1) / 2 };

/* --- the covariance ------------------------------------------------------ */

/* C (m x m) pooled within the points pts[0..np-1] from the deviations of
 * each point's replicas from its mean, shrunk towards its diagonal; the
 * intensity into *lambda.  Returns the number of deviations (0: none). */
static size_t pooled_cov(const double *S, const int *ok, int R, const int *pts, int np, int m, const int *stat,
                         double *C, double *lambda)
{
    size_t cap = (size_t)np * (size_t)R, N = 0, dof = 0;
    double *x = malloc(cap * (size_t)m * sizeof *x), mu[EF_MOTION_NSTATS];
    if (!x) return 0;
    for (int p = 0; p < np; p++) {
        int k = pts[p], nr = 0;
        memset(mu, 0, sizeof mu);
        for (int r = 0; r < R; r++)
            if (ok[k * R + r]) {
                nr++;
                for (int i = 0; i < m; i++) mu[i] += S[((size_t)k * R + r) * EF_MOTION_NSTATS + stat[i]];
            }
        if (nr < 2) continue;
        for (int i = 0; i < m; i++) mu[i] /= nr;
        for (int r = 0; r < R; r++)
            if (ok[k * R + r]) {
                for (int i = 0; i < m; i++) x[N * m + i] = S[((size_t)k * R + r) * EF_MOTION_NSTATS + stat[i]] - mu[i];
                N++;
            }
        dof += (size_t)nr - 1;
    }
    if (dof < 2) {
        free(x);
        return 0;
    }
    double sd[EF_MOTION_NSTATS];
    for (int i = 0; i < m; i++) {
        double v = 0;
        for (size_t a = 0; a < N; a++) v += x[a * m + i] * x[a * m + i];
        sd[i] = sqrt(v / dof);
        for (size_t a = 0; a < N; a++) x[a * m + i] = sd[i] > 0 ? x[a * m + i] / sd[i] : 0;
    }
    /* Schafer-Strimmer: lambda = sum Var(r_ij) / sum r_ij^2 over i != j */
    double num = 0, den = 0;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double rij = 0, w2 = 0;
            for (size_t a = 0; a < N; a++) {
                double w = x[a * m + i] * x[a * m + j];
                rij += w, w2 += w * w;
            }
            rij /= dof;
            if (i != j) {
                double wbar = rij * dof / N, var = (w2 - N * wbar * wbar) * N / ((double)dof * dof * dof);
                num += var, den += rij * rij;
            }
            C[i * m + j] = rij;
        }
    double lam = den > 0 ? fmin(fmax(num / den, 0), 1) : 1;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double r = i == j ? (sd[i] > 0 ? 1 : 0) : (1 - lam) * C[i * m + j];
            C[i * m + j] = r * sd[i] * sd[j];
        }
    *lambda = lam;
    free(x);
    return dof;
}

/* Cholesky factor of a in place (m x m): 0, or -1 if not positive definite */
static int cholesky(double *a, int m)
{
    gsl_matrix_view A = gsl_matrix_view_array(a, (size_t)m, (size_t)m);
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int rc = gsl_linalg_cholesky_decomp1(&A.matrix);
    gsl_set_error_handler(old);
    return rc ? -1 : 0;
}

/* z = L^-1 x (m numbers), L a lower Cholesky factor: the statistics
 * whitened, so that x^T (L L^T)^-1 x = |z|^2 */
static void whiten(const double *L, int m, const double *x, double *z)
{
    memcpy(z, x, (size_t)m * sizeof *z);
    gsl_matrix_const_view A = gsl_matrix_const_view_array(L, (size_t)m, (size_t)m);
    gsl_vector_view v = gsl_vector_view_array(z, (size_t)m);
    gsl_blas_dtrsv(CblasLower, CblasNoTrans, CblasNonUnit, &A.matrix, &v.vector);
}

/* d^T (L L^T)^-1 d; L NULL: d^T d */
static double quad(const double *L, int m, const double *d)
{
    double z[EF_MOTION_NSTATS], q = 0;
    if (L) whiten(L, m, d, z);
    else memcpy(z, d, (size_t)m * sizeof *z);
    for (int i = 0; i < m; i++) q += z[i] * z[i];
    return q;
}

/* --- the quadratic surrogate --------------------------------------------- */

/* In whitened statistics (identity metric): mu(u) = sum_j c_j t_j(u), and
 * D(u) = |s - mu(u)|^2 = s.s - 2 sum_j b_j t_j + sum_jk M_jk t_j t_k with
 * b_j = s.c_j, M_jk = c_j.c_k, so an evaluation costs nterms^2, not m
 * nterms. */
typedef struct surrogate {
    int n, m, nterms;
    int ta[MAXTERMS], tb[MAXTERMS];  /* term = u[ta] u[tb]; -1 for 1 */
    double lo[MAXA], hi[MAXA];       /* the box */
    double coef[EF_MOTION_NSTATS][MAXTERMS];
    const double *s;                 /* the target (whitened) */
    double ss, b[MAXTERMS], M[MAXTERMS][MAXTERMS];
} surrogate;

static double term(const surrogate *q, int t, const double *u)
{
    return (q->ta[t] < 0 ? 1 : u[q->ta[t]]) * (q->tb[t] < 0 ? 1 : u[q->tb[t]]);
}

/* Terms: 1, u_a on axes with 2+ distinct values, u_a u_b on two such axes,
 * u_a^2 on an axis with 3+.  0 if the points cannot determine them. */
static int surrogate_fit(surrogate *q, int npts, const double *u, const double *mu)
{
    int distinct[MAXA];
    for (int a = 0; a < q->n; a++) {
        double seen[64];
        int nd = 0;
        q->lo[a] = INFINITY, q->hi[a] = -INFINITY;
        for (int p = 0; p < npts; p++) {
            double v = u[p * q->n + a];
            q->lo[a] = fmin(q->lo[a], v), q->hi[a] = fmax(q->hi[a], v);
            int fresh = 1;
            for (int j = 0; j < nd; j++) fresh &= seen[j] != v;
            if (fresh && nd < 64) seen[nd++] = v;
        }
        distinct[a] = nd;
    }
    int t = 0;
    q->ta[t] = q->tb[t] = -1, t++;
    for (int a = 0; a < q->n; a++)
        if (distinct[a] >= 2) q->ta[t] = a, q->tb[t] = -1, t++;
    for (int a = 0; a < q->n; a++)
        for (int b = a; b < q->n; b++)
            if (distinct[a] >= 2 && distinct[b] >= 2 && (a != b || distinct[a] >= 3)) q->ta[t] = a, q->tb[t] = b, t++;
    q->nterms = t;
    if (npts < t || t < 2) return 0;
    gsl_matrix *X = gsl_matrix_alloc((size_t)npts, (size_t)t);
    gsl_vector *y = gsl_vector_alloc((size_t)npts), *c = gsl_vector_alloc((size_t)t);
    gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)npts, (size_t)t);
    for (int p = 0; p < npts; p++)
        for (int j = 0; j < t; j++) gsl_matrix_set(X, (size_t)p, (size_t)j, term(q, j, u + p * q->n));
    /* one design for every statistic: its SVD once, then a solve each */
    gsl_multifit_linear_svd(X, ws);
    for (int i = 0; i < q->m; i++) {
        double rnorm, snorm;
        for (int p = 0; p < npts; p++) gsl_vector_set(y, (size_t)p, mu[p * q->m + i]);
        gsl_multifit_linear_solve(0, X, y, c, &rnorm, &snorm, ws);
        for (int j = 0; j < t; j++) q->coef[i][j] = gsl_vector_get(c, (size_t)j);
    }
    gsl_multifit_linear_free(ws);
    gsl_matrix_free(X);
    gsl_vector_free(y), gsl_vector_free(c);
    q->ss = 0;
    for (int i = 0; i < q->m; i++) q->ss += q->s[i] * q->s[i];
    for (int j = 0; j < t; j++) {
        q->b[j] = 0;
        for (int i = 0; i < q->m; i++) q->b[j] += q->s[i] * q->coef[i][j];
        for (int k = 0; k < t; k++) {
            q->M[j][k] = 0;
            for (int i = 0; i < q->m; i++) q->M[j][k] += q->coef[i][j] * q->coef[i][k];
        }
    }
    return 1;
}

/* d mu_i / d u_a at u into G (m x n) */
static void surrogate_grad(const surrogate *q, const double *u, double *G)
{
    memset(G, 0, (size_t)q->m * (size_t)q->n * sizeof *G);
    for (int i = 0; i < q->m; i++)
        for (int j = 0; j < q->nterms; j++) {
            int a = q->ta[j], b = q->tb[j];
            if (a < 0) continue;
            if (b < 0) G[i * q->n + a] += q->coef[i][j];
            else {
                G[i * q->n + a] += q->coef[i][j] * u[b];
                G[i * q->n + b] += q->coef[i][j] * u[a];
            }
        }
}

/* the distance at u clamped into the box, plus the distance outside it so
 * that the simplex walks back in */
static double surrogate_D(const gsl_vector *x, void *p)
{
    const surrogate *q = p;
    double u[MAXA], t[MAXTERMS], out = 0;
    for (int a = 0; a < q->n; a++) {
        double v = gsl_vector_get(x, (size_t)a);
        u[a] = fmin(fmax(v, q->lo[a]), q->hi[a]);
        out += fabs(v - u[a]);
    }
    for (int j = 0; j < q->nterms; j++) t[j] = term(q, j, u);
    double D = q->ss;
    for (int j = 0; j < q->nterms; j++) {
        double mj = 0;
        for (int k = 0; k < q->nterms; k++) mj += q->M[j][k] * t[k];
        D += t[j] * (mj - 2 * q->b[j]);
    }
    return fmax(D, 0) * (1 + out) + out;
}

static int surrogate_minimise(surrogate *q, double *uhat, double *Dhat)
{
    gsl_multimin_function fn = { surrogate_D, (size_t)q->n, q };
    gsl_vector *x = gsl_vector_calloc((size_t)q->n), *step = gsl_vector_alloc((size_t)q->n);
    gsl_vector_set_all(step, 0.3);
    gsl_multimin_fminimizer *mz = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, (size_t)q->n);
    int status = GSL_CONTINUE;
    for (int pass = 0; pass < 2; pass++) { /* a restart from the first minimum: the simplex can stall */
        gsl_multimin_fminimizer_set(mz, &fn, x, step);
        status = GSL_CONTINUE;
        for (int it = 0; it < 4000 && status == GSL_CONTINUE; it++) {
            if (gsl_multimin_fminimizer_iterate(mz)) break;
            status = gsl_multimin_test_size(gsl_multimin_fminimizer_size(mz), 1e-7);
        }
        gsl_vector_memcpy(x, mz->x);
        gsl_vector_set_all(step, 0.05);
    }
    for (int a = 0; a < q->n; a++) uhat[a] = fmin(fmax(gsl_vector_get(mz->x, (size_t)a), q->lo[a]), q->hi[a]);
    *Dhat = mz->fval;
    gsl_multimin_fminimizer_free(mz);
    gsl_vector_free(x), gsl_vector_free(step);
    return status == GSL_SUCCESS;
}

/* (G^T G)^-1 (n x n) at u (whitened: the metric is the identity): 0, or -1 if singular */
static int surrogate_cov(const surrogate *q, const double *u, double *cov)
{
    double G[EF_MOTION_NSTATS * MAXA], col[EF_MOTION_NSTATS], z[EF_MOTION_NSTATS * MAXA], F[MAXA * MAXA];
    surrogate_grad(q, u, G);
    for (int a = 0; a < q->n; a++) {
        for (int i = 0; i < q->m; i++) col[i] = G[i * q->n + a];
        for (int i = 0; i < q->m; i++) z[i * q->n + a] = col[i];
    }
    for (int a = 0; a < q->n; a++)
        for (int b = 0; b < q->n; b++) {
            F[a * q->n + b] = 0;
            for (int i = 0; i < q->m; i++) F[a * q->n + b] += G[i * q->n + a] * z[i * q->n + b];
        }
    gsl_matrix_view Fm = gsl_matrix_view_array(F, (size_t)q->n, (size_t)q->n);
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int rc = gsl_linalg_cholesky_decomp1(&Fm.matrix);
    if (!rc) rc = gsl_linalg_cholesky_invert(&Fm.matrix);
    gsl_set_error_handler(old);
    if (rc) return -1;
    memcpy(cov, F, (size_t)q->n * (size_t)q->n * sizeof *cov);
    return 0;
}

int ef_synlik_surrogate_min(int n, int npts, const double *u, int m, const double *mu, const double *s,
                            const double *Winv, double *uhat, double *cov)
{
    if (n < 1 || n > MAXA || m < 1 || m > EF_MOTION_NSTATS || npts < 1) return 0;
    surrogate *q = calloc(1, sizeof *q);
    double *L = malloc((size_t)m * m * sizeof *L), *zmu = malloc((size_t)npts * m * sizeof *zmu), z[EF_MOTION_NSTATS], Dhat;
    int ok = q && L && zmu;
    if (ok) {
        memcpy(L, Winv, (size_t)m * m * sizeof *L);
        ok = !cholesky(L, m);
    }
    if (ok) { /* whitened, the metric is the identity */
        for (int p = 0; p < npts; p++) whiten(L, m, mu + (size_t)p * m, zmu + (size_t)p * m);
        whiten(L, m, s, z);
        q->n = n, q->m = m, q->s = z;
        ok = surrogate_fit(q, npts, u, zmu) && surrogate_minimise(q, uhat, &Dhat);
        if (ok && cov && surrogate_cov(q, uhat, cov)) ok = 0;
    }
    free(q), free(L), free(zmu);
    return ok;
}

/* --- the fit ------------------------------------------------------------- */

int ef_synlik_index(const ef_synlik_grid *g, int k, int a)
{
    for (int b = g->naxes - 1; b > a; b--) k /= g->n[b];
    return k % g->n[a];
}

int ef_synlik_points(const ef_synlik_grid *g)
{
    int p = 1;
    for (int a = 0; a < g->naxes; a++) p *= g->n[a];
    return p;
}

/* the mean of point k's ok replicas, replica r counted cnt[r] times (NULL:
 * once), over the stats in use; how many counted */
static int weighted_mean(const double *S, const int *ok, int R, int k, int m, const int *stat, const int *cnt,
                         double *mu)
{
    int nr = 0;
    for (int i = 0; i < m; i++) mu[i] = 0;
    for (int r = 0; r < R; r++) {
        int c = cnt ? cnt[r] : 1;
        if (!ok[k * R + r] || !c) continue;
        nr += c;
        for (int i = 0; i < m; i++) mu[i] += c * S[((size_t)k * R + r) * EF_MOTION_NSTATS + stat[i]];
    }
    for (int i = 0; i < m; i++) mu[i] = nr ? mu[i] / nr : NAN;
    return nr;
}

/* The n vectors of statistics S (stats stat[0..m-1] of each, rows of
 * EF_MOTION_NSTATS) whitened into Z (same layout, columns 0..m-1); rows
 * of failed runs left as they are (never read). */
static void whiten_set(const double *L, int m, const int *stat, const double *S, const int *ok, int n, double *Z)
{
    double x[EF_MOTION_NSTATS];
    for (int r = 0; r < n; r++) {
        if (!ok[r]) continue;
        for (int i = 0; i < m; i++) x[i] = S[(size_t)r * EF_MOTION_NSTATS + stat[i]];
        whiten(L, m, x, Z + (size_t)r * EF_MOTION_NSTATS);
    }
}

/* The s.d. of D_k - D_b over a paired bootstrap of the replicas (the same
 * replica indices at both points: they share seeds), the metric by its
 * Cholesky factor L: how much of a difference of D is replica noise.  Sk,
 * okk: point k's R replicas; Sb, okb: point b's. */
static double paired_sd(const double *Sk, const int *okk, const double *Sb, const int *okb, int R, int m,
                        const int *stat, const double *sref, const double *L, double K, unsigned long seed)
{
    enum { NBOOT = 200 };
    int both[EF_MAX_BOOT_R], n = 0;
    for (int r = 0; r < R && n < EF_MAX_BOOT_R; r++)
        if (okk[r] && okb[r]) both[n++] = r;
    if (n < 2) return NAN;
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, seed);
    double diff[NBOOT], mk[EF_MOTION_NSTATS], mb[EF_MOTION_NSTATS], dk[EF_MOTION_NSTATS], db[EF_MOTION_NSTATS];
    const double scale = 1 / K + 1.0 / n;
    for (int it = 0; it < NBOOT; it++) {
        memset(mk, 0, sizeof mk), memset(mb, 0, sizeof mb);
        for (int a = 0; a < n; a++) {
            int r = both[gsl_rng_uniform_int(g, (unsigned long)n)];
            for (int i = 0; i < m; i++)
                mk[i] += Sk[(size_t)r * EF_MOTION_NSTATS + stat[i]], mb[i] += Sb[(size_t)r * EF_MOTION_NSTATS + stat[i]];
        }
        for (int i = 0; i < m; i++) dk[i] = sref[stat[i]] - mk[i] / n, db[i] = sref[stat[i]] - mb[i] / n;
        diff[it] = (quad(L, m, dk) - quad(L, m, db)) / scale;
    }
    gsl_rng_free(g);
    return gsl_stats_sd(diff, 1, NBOOT);
}

/* The block around point best: on each axis the three values nearest it,
 * shifted inwards at the grid's edge (all values if fewer); its points in
 * pts, lowest and highest index per axis in i0, i1. */
static int block_of(const ef_synlik_grid *g, int best, int *pts, int *i0, int *i1)
{
    for (int a = 0; a < g->naxes; a++) {
        int ib = ef_synlik_index(g, best, a), hi = g->n[a] > 3 ? g->n[a] - 3 : 0;
        i0[a] = ib - 1 < 0 ? 0 : ib - 1 > hi ? hi : ib - 1;
        i1[a] = i0[a] + 2 < g->n[a] ? i0[a] + 2 : g->n[a] - 1;
    }
    int np = 0;
    for (int k = 0; k < ef_synlik_points(g); k++) {
        int in = 1;
        for (int a = 0; a < g->naxes && in; a++) in = ef_synlik_index(g, k, a) >= i0[a] && ef_synlik_index(g, k, a) <= i1[a];
        if (in) pts[np++] = k;
    }
    return np;
}

int ef_synlik_block(const ef_synlik_grid *g, int best, int *pts)
{
    int i0[MAXA], i1[MAXA];
    return block_of(g, best, pts, i0, i1);
}

typedef struct fitstate {
    int m;
    double *C, *L;   /* covariance and its Cholesky factor, m x m */
    const int *sel;  /* NULL, or 1 for the first stage's replicas (the best point's choice) */
} fitstate;

/* every point's D with the covariance pooled over pts; the best point */
static int distances(const ef_synlik_grid *g, int R, const double *S, const int *ok, const double *sref,
                     ef_synlik_result *res, const int *pts, int np, fitstate *fs)
{
    const int m = res->nstats;
    if (!pooled_cov(S, ok, R, pts, np, m, res->stat, fs->C, &res->shrinkage)) return -1;
    memcpy(fs->L, fs->C, (size_t)m * m * sizeof *fs->L);
    if (cholesky(fs->L, m)) return -1;
    double mu[EF_MOTION_NSTATS], d[EF_MOTION_NSTATS], Dbest = INFINITY;
    res->best = -1;
    for (int k = 0; k < ef_synlik_points(g); k++) {
        int nr = weighted_mean(S, ok, R, k, m, res->stat, NULL, mu);
        res->D[k] = NAN;
        if (nr < 2) continue;
        for (int i = 0; i < m; i++) d[i] = sref[res->stat[i]] - mu[i];
        res->D[k] = quad(fs->L, m, d) / (1 / res->ref_runs + 1.0 / nr);
        /* the best point as the design chose it: from the first stage's
         * replicas (all of them without a second stage) */
        double Dsel = res->D[k];
        if (fs->sel) {
            int n1 = weighted_mean(S, ok, R, k, m, res->stat, fs->sel, mu);
            if (n1 < 2) continue;
            for (int i = 0; i < m; i++) d[i] = sref[res->stat[i]] - mu[i];
            Dsel = quad(fs->L, m, d) / (1 / res->ref_runs + 1.0 / n1);
        }
        if (Dsel < Dbest) Dbest = Dsel, res->best = k;
    }
    return res->best >= 0 ? 0 : -1;
}

/* One estimate from the replicas drawn cnt[r] times each (NULL: once):
 * the points' means, their D under the covariance C (its Cholesky factor
 * Lc), the best point, its block, the surrogate and its minimum. */
typedef struct estimate {
    int best, i0[MAXA], i1[MAXA], edge[MAXA], covok;
    double centre[MAXA], half[MAXA], uhat[MAXA], hat[MAXA], D, cov[MAXA * MAXA];
    double Dq;                           /* D before the scale of the centre's replica count: the same metric
                                            in every block */
    double lo[MAXA], hi[MAXA];           /* the surrogate's box, in offsets */
} estimate;

typedef struct scratch {
    int *pts;
    double *u, *mu;
    surrogate *q;
    int id[EF_MOTION_NSTATS]; /* 0, 1, ...: the whitened statistics' columns */
} scratch;


/* The surrogate of the block around grid point `best` and its minimum. */
static int fit_block(const ef_synlik_grid *g, int R, const double *Z, const int *ok, const int *cnt, const double *z,
                     const ef_synlik_result *res, int best, scratch *w, estimate *e)
{
    const int n = g->naxes, m = res->nstats;
    e->best = best;
    int np = block_of(g, best, w->pts, e->i0, e->i1), nu = 0, nrb = 0;
    for (int a = 0; a < n; a++) {
        double lo = g->v[a][e->i0[a]], hi = g->v[a][e->i1[a]];
        e->centre[a] = g->v[a][ef_synlik_index(g, best, a)];
        e->half[a] = hi > lo ? 0.5 * (hi - lo) : 1;
    }
    for (int p = 0; p < np; p++) {
        int nr = weighted_mean(Z, ok, R, w->pts[p], m, w->id, cnt, w->mu + (size_t)nu * m);
        if (nr < 2) continue;
        if (w->pts[p] == best) nrb = nr;
        for (int a = 0; a < n; a++) w->u[nu * n + a] = (g->v[a][ef_synlik_index(g, w->pts[p], a)] - e->centre[a]) / e->half[a];
        nu++;
    }
    if (!nrb) return -1;
    /* whitened: the metric is the identity over one run's covariance times
     * (1/K + 1/R) at the best point */
    const double scale = 1 / res->ref_runs + 1.0 / nrb;
    surrogate *q = w->q;
    memset(q, 0, sizeof *q);
    q->n = n, q->m = m, q->s = z;
    if (!surrogate_fit(q, nu, w->u, w->mu) || !surrogate_minimise(q, e->uhat, &e->D)) return -1;
    e->Dq = e->D;
    e->D /= scale;
    e->covok = !surrogate_cov(q, e->uhat, e->cov);
    for (int a = 0; a < n * n; a++) e->cov[a] *= scale;
    for (int a = 0; a < n; a++) {
        e->hat[a] = e->centre[a] + e->uhat[a] * e->half[a];
        e->lo[a] = q->lo[a], e->hi[a] = q->hi[a];
        e->edge[a] = q->hi[a] > q->lo[a] && (e->uhat[a] < q->lo[a] + 1e-3 || e->uhat[a] > q->hi[a] - 1e-3);
    }
    return 0;
}

/* The best grid point of these replicas (of sel's, the first stage's, if
 * given), then the block that centres the surrogate's minimum: the block
 * moves to the grid point nearest the minimum and fits again, until that
 * point is its centre.  The grid's best point is noisy (8 chaotic
 * replicas); a block around the wrong one censors the estimate at its
 * edge, or leaves it near an edge where the quadratic is least true.  A
 * cycle keeps the visited block of the lowest D (unscaled: the centres'
 * replica counts differ after a second stage).  A block that fails to fit
 * or 16 moves end the walk at the last block that fitted.  The data and
 * every bootstrap resample take the same path. */
static int estimate_once(const ef_synlik_grid *g, int R, const double *Z, const int *ok, const int *cnt,
                         const int *sel, const double *z, const ef_synlik_result *res, int best, scratch *w,
                         estimate *e)
{
    enum { MAXMOVES = 16 };
    const int n = g->naxes, m = res->nstats, P = ef_synlik_points(g);
    double d[EF_MOTION_NSTATS];
    if (best < 0) {
        double Db = INFINITY;
        for (int k = 0; k < P; k++) {
            int nr = weighted_mean(Z, ok, R, k, m, w->id, sel ? sel : cnt, w->mu);
            if (nr < 2) continue;
            for (int i = 0; i < m; i++) d[i] = z[i] - w->mu[i];
            double D = quad(NULL, m, d) / (1 / res->ref_runs + 1.0 / nr);
            if (D < Db) Db = D, best = k;
        }
        if (best < 0) return -1;
    }
    estimate tried[MAXMOVES]; /* the blocks fitted so far, tried[k].best their centres */
    int nt = 0;
    while (nt < MAXMOVES && !fit_block(g, R, Z, ok, cnt, z, res, best, w, &tried[nt])) {
        const estimate *t = &tried[nt++];
        *e = *t; /* the newest block stands, unless it closes a cycle (below) */
        int next = 0;
        for (int a = 0; a < n; a++) { /* the grid point nearest the estimate */
            int ia = 0;
            for (int i = 1; i < g->n[a]; i++)
                if (fabs(g->v[a][i] - t->hat[a]) < fabs(g->v[a][ia] - t->hat[a])) ia = i;
            next = next * g->n[a] + ia;
        }
        if (next == best) return 0;
        for (int v = 0; v < nt; v++)
            if (tried[v].best == next) { /* a cycle: the lowest D of the blocks on it */
                for (int u = v; u < nt; u++)
                    if (tried[u].Dq < e->Dq) *e = tried[u];
                return 0;
            }
        best = next;
    }
    return nt ? 0 : -1;
}

/* The refined estimate, then its bootstrap: the model's noise by
 * resampling replicas (the same picks at every point: they share seeds),
 * the reference's by adding to it the deviation of K resampled runs at the
 * best point from their mean; each resample picks its own best point and
 * block, as the data did, so the spread holds the grid search's and the
 * surrogate's own noise (a standard error from the surrogate's curvature
 * alone, for the reference's noise alone, was 3 to 4 times too small on
 * the channel: docs/fit.md). */
static void refine(const ef_synlik_grid *g, int R, const double *Z, const int *ok, const double *z,
                   ef_synlik_result *res)
{
    enum { NBOOT = 200 };
    const int n = g->naxes, m = res->nstats, P = ef_synlik_points(g);
    scratch w = { malloc((size_t)P * sizeof(int)), malloc((size_t)P * n * sizeof(double)),
                  malloc((size_t)P * m * sizeof(double)), calloc(1, sizeof(surrogate)), { 0 } };
    for (int i = 0; i < m; i++) w.id[i] = i;
    double *boot = malloc((size_t)NBOOT * n * sizeof *boot);
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_taus2);
    if (!w.pts || !w.u || !w.mu || !w.q || !boot || !rng) goto done;
    double sb[EF_MOTION_NSTATS], mub[EF_MOTION_NSTATS], muk[EF_MOTION_NSTATS];
    estimate e;
    if (estimate_once(g, R, Z, ok, NULL, NULL, z, res, res->best, &w, &e)) goto done;
    res->refined = 1;
    res->D_hat = e.D;
    res->centre = e.best;
    /* the bootstrap */
    const int kref = (int)fmin(fmax(round(res->ref_runs), 1), EF_MAX_BOOT_R);
    int okb[EF_MAX_BOOT_R], nokb = 0, *cnt = calloc((size_t)R, sizeof *cnt), *kcnt = calloc((size_t)R, sizeof *kcnt);
    int *sel = calloc((size_t)R, sizeof *sel);
    const int R1 = res->R1;
    /* the reference's noise: runs at the block's centre (the second stage's
     * replicas are there; C is common to all points) */
    for (int r = 0; r < R && nokb < EF_MAX_BOOT_R; r++)
        if (ok[e.best * R + r]) okb[nokb++] = r;
    weighted_mean(Z, ok, R, e.best, m, w.id, NULL, mub);
    gsl_rng_set(rng, 12345);
    int nb = 0, nin = 0;
    for (int it = 0; it < NBOOT && cnt && kcnt && sel && nokb >= 2; it++) {
        memset(cnt, 0, (size_t)R * sizeof *cnt), memset(kcnt, 0, (size_t)R * sizeof *kcnt);
        /* stratified by stage: R1 draws among the first stage's replicas,
         * which alone choose the best point, R - R1 among the second's */
        for (int a = 0; a < R1; a++) cnt[gsl_rng_uniform_int(rng, (unsigned long)R1)]++;
        for (int a = R1; a < R; a++) cnt[R1 + gsl_rng_uniform_int(rng, (unsigned long)(R - R1))]++;
        for (int r = 0; r < R; r++) sel[r] = r < R1 ? cnt[r] : 0;
        for (int a = 0; a < kref; a++) kcnt[okb[gsl_rng_uniform_int(rng, (unsigned long)nokb)]]++;
        weighted_mean(Z, ok, R, e.best, m, w.id, kcnt, muk);
        for (int i = 0; i < m; i++) sb[i] = z[i] + muk[i] - mub[i];
        estimate eb;
        if (estimate_once(g, R, Z, ok, cnt, R1 < R ? sel : NULL, sb, res, -1, &w, &eb)) continue;
        for (int a = 0; a < n; a++) boot[nb * n + a] = eb.hat[a];
        int in = 1; /* its best point inside the data's block */
        for (int a = 0; a < n; a++) in &= ef_synlik_index(g, eb.best, a) >= e.i0[a] && ef_synlik_index(g, eb.best, a) <= e.i1[a];
        nin += in;
        nb++;
    }
    free(cnt), free(kcnt), free(sel);
    res->boot_ok = nb;
    res->boot_in_block = nb ? (double)nin / nb : NAN;
    for (int a = 0; a < n; a++) {
        ef_synlik_axis *ax = &res->axis[a];
        ax->hat = e.hat[a];
        ax->se_curvature = e.covok ? sqrt(e.cov[a * n + a]) * e.half[a] : NAN;
        ax->se = nb > 1 ? gsl_stats_sd(boot + a, (size_t)n, (size_t)nb) : NAN;
        ax->block[0] = g->v[a][e.i0[a]], ax->block[1] = g->v[a][e.i1[a]];
        for (int b = 0; b < n; b++)
            res->corr[a][b] = nb > 2 ? gsl_stats_correlation(boot + a, (size_t)n, boot + b, (size_t)n, (size_t)nb) : NAN;
        int nin_a = 0;
        for (int b = 0; b < nb; b++) nin_a += boot[b * n + a] >= ax->block[0] && boot[b * n + a] <= ax->block[1];
        ax->boot_in_block = nb ? (double)nin_a / nb : NAN;
        /* determined: curvature on the axis, the grid reaching beyond the
         * block on both sides, the minimum off the block's edge, 95 % of
         * the resamples' estimates inside the block (the data's quadratic
         * covers where the estimate may be; a pointwise test of D against
         * the best's is swamped by the replica noise of D at R = 8, and
         * which grid point a resample finds best is not the question once
         * its block follows its minimum: docs/fit.md), and the s.e. below
         * half a grid step */
        const int curved = e.i1[a] - e.i0[a] >= 2, beyond = e.i0[a] > 0 && e.i1[a] < g->n[a] - 1;
        const int inside = ax->boot_in_block >= 0.95;
        const double step = (ax->block[1] - ax->block[0]) / (e.i1[a] - e.i0[a] > 0 ? e.i1[a] - e.i0[a] : 1);
        const int pinned = ax->se < 0.5 * step;
        res->edge |= e.edge[a];
        ax->determined = curved && beyond && !e.edge[a] && inside && pinned;
        snprintf(ax->why, sizeof ax->why, "%s",
                 ax->determined ? ""
                 : !curved ? "the block has fewer than 3 values on this axis: no curvature"
                 : !beyond ? "the grid has no value beyond the block on one side, so the consistent set cannot be tested"
                 : e.edge[a] ? "the minimum lies on the block's edge"
                 : !inside ? "over 5 % of the bootstrap's estimates fall outside the block"
                 : !(nb > 1) ? "the bootstrap failed: no standard error"
                 : "the bootstrap spreads it over half a grid step or more");
    }
done:
    gsl_rng_free(rng);
    free(boot);
    free(w.pts), free(w.u), free(w.mu), free(w.q);
}

int ef_synlik_fit(const ef_synlik_grid *g, int R, int R1, const double *S, const int *ok, const double *sref,
                  double K, const int *families, ef_synlik_result *res, char *msg, size_t msgsize)
{
    memset(res, 0, sizeof *res);
    res->D_check = res->check_z = NAN;
    res->best = -1;
    const int P = ef_synlik_points(g);
    /* the statistics: of the chosen families, finite in the reference and in every run */
    for (int i = 0; i < EF_MOTION_NSTATS; i++) {
        int use = families[ef_motion_stat_family(i)] && isfinite(sref[i]);
        for (int k = 0; k < P * R && use; k++) use = !ok[k] || isfinite(S[(size_t)k * EF_MOTION_NSTATS + i]);
        if (use) res->stat[res->nstats++] = i;
    }
    if (!res->nstats) {
        snprintf(msg, msgsize, "no motion statistic of the chosen observables is defined in the reference and in every run");
        return -1;
    }
    res->ref_runs = K;
    res->threshold = gsl_cdf_chisq_Pinv(0.95, g->naxes);
    const int m = res->nstats;
    res->R1 = R1 > 0 && R1 < R ? R1 : R;
    int *sel = NULL;
    if (res->R1 < R && (sel = calloc((size_t)R, sizeof *sel)))
        for (int r = 0; r < res->R1; r++) sel[r] = 1;
    fitstate fs = { m, malloc((size_t)m * m * sizeof(double)), malloc((size_t)m * m * sizeof(double)), sel };
    int *pts = malloc((size_t)P * sizeof *pts), i0[MAXA], i1[MAXA];
    res->D = malloc((size_t)P * sizeof *res->D);
    res->z = malloc((size_t)P * sizeof *res->z);
    int rc = fs.C && fs.L && pts && res->D && res->z ? 0 : -1;
    for (int k = 0; k < P; k++) pts[k] = k;
    /* the covariance over the whole grid, then over the block around the
     * best, until the best stays */
    if (!rc) rc = distances(g, R, S, ok, sref, res, pts, P, &fs);
    for (int it = 0; it < 4 && !rc; it++) {
        int before = res->best, np = block_of(g, before, pts, i0, i1);
        rc = distances(g, R, S, ok, sref, res, pts, np, &fs);
        if (res->best == before) break;
    }
    if (rc) snprintf(msg, msgsize, "the motion fit has no grid point with 2 or more successful runs, or a singular covariance");
    /* every replica's statistics and the reference's whitened once: D is a
     * squared norm from here on */
    double *Z = rc ? NULL : malloc((size_t)P * R * EF_MOTION_NSTATS * sizeof *Z), zref[EF_MOTION_NSTATS];
    if (!rc && !Z) rc = -1, snprintf(msg, msgsize, "out of memory");
    int id[EF_MOTION_NSTATS];
    for (int i = 0; i < m; i++) id[i] = i;
    if (!rc) {
        whiten_set(fs.L, m, res->stat, S, ok, P * R, Z);
        double x[EF_MOTION_NSTATS];
        for (int i = 0; i < m; i++) x[i] = sref[res->stat[i]];
        whiten(fs.L, m, x, zref);
    }
    if (!rc) {
        for (int a = 0; a < g->naxes; a++) res->axis[a].lo = INFINITY, res->axis[a].hi = -INFINITY;
        const size_t st = (size_t)R * EF_MOTION_NSTATS;
        for (int k = 0; k < P; k++) {
            res->z[k] = NAN;
            if (isnan(res->D[k])) continue;
            double sd = k == res->best ? 0
                      : paired_sd(Z + k * st, ok + k * R, Z + res->best * st, ok + res->best * R, R, m, id, zref, NULL,
                                  K, 3000u + (unsigned long)k);
            res->z[k] = sd > 0 ? (res->D[k] - res->D[res->best] - res->threshold) / sd
                      : res->D[k] - res->D[res->best] < res->threshold ? -INFINITY : INFINITY;
            if (!(res->z[k] < 2)) continue;
            res->nconsistent++;
            for (int a = 0; a < g->naxes; a++) {
                double v = g->v[a][ef_synlik_index(g, k, a)];
                res->axis[a].lo = fmin(res->axis[a].lo, v), res->axis[a].hi = fmax(res->axis[a].hi, v);
            }
        }
        refine(g, R, Z, ok, zref, res);
        if (!res->refined)
            for (int a = 0; a < g->naxes; a++) {
                res->axis[a].hat = g->v[a][ef_synlik_index(g, res->best, a)], res->axis[a].se = NAN;
                snprintf(res->axis[a].why, sizeof res->axis[a].why, "no refinement: too few points around the best");
            }
        /* keep the covariance for the check */
        res->cov_ = fs.C, fs.C = NULL;
    }
    free(fs.C), free(fs.L), free(pts), free(Z), free(sel);
    return rc;
}

void ef_synlik_check(ef_synlik_result *res, const ef_synlik_grid *g, int R, const double *S, const int *ok,
                     const double *Sb, const int *okb, const double *sref)
{
    const int m = res->nstats;
    double mu[EF_MOTION_NSTATS], d[EF_MOTION_NSTATS], x[EF_MOTION_NSTATS], zref[EF_MOTION_NSTATS];
    int id[EF_MOTION_NSTATS];
    for (int i = 0; i < m; i++) id[i] = i;
    double *L = malloc((size_t)m * m * sizeof *L), *Z = malloc(2 * (size_t)R * EF_MOTION_NSTATS * sizeof *Z);
    int nr = weighted_mean(S, ok, R, 0, m, res->stat, NULL, mu);
    if (L && Z && nr >= 2 && res->cov_) {
        memcpy(L, res->cov_, (size_t)m * m * sizeof *L);
        if (!cholesky(L, m)) {
            for (int i = 0; i < m; i++) d[i] = sref[res->stat[i]] - mu[i], x[i] = sref[res->stat[i]];
            res->D_check = quad(L, m, d) / (1 / res->ref_runs + 1.0 / nr);
            whiten_set(L, m, res->stat, S, ok, R, Z);
            whiten_set(L, m, res->stat, Sb, okb, R, Z + (size_t)R * EF_MOTION_NSTATS);
            whiten(L, m, x, zref);
            double sd = paired_sd(Z, ok, Z + (size_t)R * EF_MOTION_NSTATS, okb, R, m, id, zref, NULL, res->ref_runs, 7000u);
            res->check_z = sd > 0 ? (res->D_check - res->D[res->best] - res->threshold) / sd : NAN;
        }
    }
    free(L), free(Z);
    if (!(res->check_z < 2))
        for (int a = 0; a < g->naxes; a++)
            if (res->axis[a].determined) {
                res->axis[a].determined = 0;
                snprintf(res->axis[a].why, sizeof res->axis[a].why, "the check fits worse than the best grid point");
            }
}

void ef_synlik_free(ef_synlik_result *res)
{
    free(res->D), free(res->z), free(res->cov_);
    res->D = res->z = res->cov_ = NULL;
}
