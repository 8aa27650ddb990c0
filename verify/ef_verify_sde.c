/* ef_verify_sde — strong and weak orders of the stochastic kinds.
 *
 * One Brownian path per particle and component is shared by every step
 * size: it is a sequence of fine increments dW_k over dt = T/nf drawn from
 * a stream of its own, and a coarse increment is the sum of the fine ones
 * it covers.  The solvers ask for increments in time order, so each
 * stream is simply replayed from its seed for every run; no path is
 * stored.  Particles do not interact (eps0 = 0), so the N particles of one
 * run are N independent sample paths. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_fit.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include "ef_clock.h"
#include "ef_flow.h"
#include "ef_rng.h"
#include "ef_conv.h"
#include "ef_sim.h"
#include "ef_solver.h"
#include "ef_study.h"
#include "ef_system.h"
#include "ef_verify_sde.h"

typedef struct path {
    size_t m;        /* sample paths (particles) */
    long nf;         /* fine increments over [0, T] */
    double dt;       /* fine step */
    unsigned long long seed;
    gsl_rng **r;     /* 3 m streams: particle i, component c at 3 i + c */
    long *next;      /* next fine index each stream will give */
} path;

static double path_dW(void *ctx, size_t i, int c, double t, double tau)
{
    path *p = ctx;
    size_t s = 3 * i + (size_t)c;
    long a = lround(t / p->dt), b = lround((t + tau) / p->dt);
    if (a != p->next[s] || b > p->nf) abort(); /* increments must come in order */
    double w = 0.0, sq = sqrt(p->dt);
    for (long k = a; k < b; k++) w += sq * gsl_ran_gaussian_ziggurat(p->r[s], 1.0);
    p->next[s] = b;
    return w;
}

static void path_reset(path *p)
{
    for (size_t s = 0; s < 3 * p->m; s++) {
        gsl_rng_set(p->r[s], ef_rng_stream_seed(p->seed, (uint32_t)s));
        p->next[s] = 0;
    }
}

static int path_open(path *p, size_t m, long nf, double T, unsigned long long seed)
{
    p->m = m, p->nf = nf, p->dt = T / (double)nf, p->seed = seed;
    p->r = calloc(3 * m, sizeof *p->r);
    p->next = calloc(3 * m, sizeof *p->next);
    if (!p->r || !p->next) return EF_ENOMEM;
    for (size_t s = 0; s < 3 * m; s++)
        if (!(p->r[s] = gsl_rng_alloc(gsl_rng_taus2))) return EF_ENOMEM;
    return 0;
}

static void path_close(path *p)
{
    if (p->r)
        for (size_t s = 0; s < 3 * p->m; s++) gsl_rng_free(p->r[s]);
    free(p->r);
    free(p->next);
}

/* One run of `kind` at step T/n over the shared path (p = NULL: the
 * particles' own streams); y gets the final states (6 m numbers). */
static int sde_run(const char *kind, const ef_model *m, const ef_flow_def *fd, const double *y0,
                   double T, long n, path *p, double *y, ef_err *err)
{
    ef_solver_noise noise = { path_dW, p };
    ef_sim_def d = ef_sim_def_default();
    d.model = *m, d.flow = *fd, d.y0 = y0, d.seed = 77;
    d.solver = (ef_solver_def){ .kind = kind, .table = "ARKODE_DORMAND_PRINCE_7_4_5", .step = T / (double)n,
                                .noise = p ? &noise : NULL };
    if (p) path_reset(p);
    ef_sim *s = ef_sim_create(&d, err);
    int rc = s ? ef_sim_advance(s, T, err) : (err->code ? err->code : EF_ENOMEM);
    if (!rc) memcpy(y, ef_sim_state(s), EF_NSTATE * m->n * sizeof *y);
    ef_sim_free(s);
    return rc;
}

/* m free particles on a 5 cm lattice (beyond any interaction) */
static double *lattice(size_t m, const double st[4])
{
    double *y = malloc(EF_NSTATE * m * sizeof *y);
    if (!y) return NULL;
    for (size_t i = 0; i < m; i++) {
        double *q = y + EF_NSTATE * i;
        q[0] = 5.0 * (double)(i % 64), q[1] = 5.0 * (double)(i / 64);
        q[2] = st[0], q[3] = st[1], q[4] = st[2], q[5] = st[3];
    }
    return y;
}

int ef_verify_strong(const char *kind, ef_conv *c, ef_err *err)
{
    /* shear G = 1.3: Jeffery's term couples theta nonlinearly; additive
     * noise on v and omega */
    const double T = 2.0;
    const size_t M = 256;
    const long nref = 2048, ns[5] = { 16, 32, 64, 128, 256 };
    ef_model mo = { .n = M, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.83,
                    .gammabar = 1.1, .A = 0.4, .B = 0.7, .eps0 = 0, .wall_factor = 0 };
    ef_flow_def fd = { .kind = "shear", .rate = 1.3 };
    const double st[4] = { 0.3, -0.2, 0.3, 0.5 };
    double *y0 = lattice(M, st), *yr = malloc(EF_NSTATE * M * sizeof *yr);
    double *yh = malloc(EF_NSTATE * M * sizeof *yh);
    path p = { 0 };
    int rc = (!y0 || !yr || !yh) ? EF_ENOMEM : path_open(&p, M, 2 * nref, T, 20261214);
    if (!rc) rc = sde_run(kind, &mo, &fd, y0, T, nref, &p, yr, err);
    c->n = 0;
    for (int k = 0; k < 5 && !rc; k++) {
        if ((rc = sde_run(kind, &mo, &fd, y0, T, ns[k], &p, yh, err))) break;
        double ms = 0.0;
        for (size_t i = 0; i < EF_NSTATE * M; i++) ms += (yh[i] - yr[i]) * (yh[i] - yr[i]);
        c->h[c->n] = T / (double)ns[k];
        c->err[c->n++] = sqrt(ms / (double)M); /* root-mean-square over paths */
    }
    if (!rc) ef_conv_fit(c);
    path_close(&p);
    free(y0), free(yr), free(yh);
    return rc;
}

/* Slope of log |bias| against log h, each point weighted by its
 * statistical precision (sigma of log |bias| = se/|bias|): the slope's
 * standard error is then the statistical error of the order. */
static void weighted_slope(ef_verify_weak_result *w)
{
    double lx[EF_CONV_MAX], ly[EF_CONV_MAX], wt[EF_CONV_MAX], c0, c1, c00, c01, c11, chi;
    for (int k = 0; k < w->c.n; k++) {
        lx[k] = log(w->c.h[k]);
        ly[k] = log(w->c.err[k]);
        double sl = w->bias_se[k] / w->c.err[k];
        wt[k] = 1.0 / (sl * sl);
    }
    gsl_fit_wlinear(lx, 1, wt, 1, ly, 1, (size_t)w->c.n, &c0, &c1, &c00, &c01, &c11, &chi);
    w->c.slope = c1;
    w->c.slope_se = sqrt(c11);
}

int ef_verify_weak(const char *kind, size_t M, ef_verify_weak_result *w, ef_err *err)
{
    /* uniform flow: the OU process of MODEL.md, with exact moments.
     * Observable E[vx^2] + E[x^2]/T^2 at T (a velocity and a position part). */
    const double T = 2.0, gamma = 0.83, A = 0.9, ux = 1.7;
    /* first-order kinds need finer steps to leave their h^2 term behind;
     * for second-order ones the coupled sampling error (which falls like h)
     * swamps biases below h = T/16 */
    const int first = !strcmp(kind, "lie") || !strcmp(kind, "em");
    const long nref = first ? 2048 : 512;
    const long ns[4] = { first ? 8 : 2, first ? 16 : 4, first ? 32 : 8, first ? 64 : 16 };
    ef_model mo = { .n = M, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = gamma,
                    .gammabar = 1.1, .A = A, .B = 0, .eps0 = 0, .wall_factor = 0 };
    ef_flow_def fd = { .kind = "uniform", .ux = ux };
    const double st[4] = { 0.3, 0.0, 0.3, 0.0 };
    double *y0 = lattice(M, st), *yr = malloc(EF_NSTATE * M * sizeof *yr);
    double *yh = malloc(EF_NSTATE * M * sizeof *yh), *d = malloc(M * sizeof *d);
    double *fr = malloc(M * sizeof *fr);
    path p = { 0 };
    int rc = (!y0 || !yr || !yh || !d || !fr) ? EF_ENOMEM : path_open(&p, M, 2 * nref, T, 4242);
    if (!rc) rc = sde_run(kind, &mo, &fd, y0, T, nref, &p, yr, err);
    /* exact E f: v ~ OU(kappa), x its integral (MODEL.md) */
    const double kap = gamma + 0.5 * A * A, vi = gamma * ux / kap, e = exp(-kap * T);
    const double mv = vi + (st[0] - vi) * e, vv = A * A * (1 - e * e) / (2 * kap);
    const double mx = vi * T + (st[0] - vi) * (1 - e) / kap;
    const double vx = A * A / (kap * kap) * (T - 2 * (1 - e) / kap + (1 - e * e) / (2 * kap));
    w->exact = mv * mv + vv + (mx * mx + vx) / (T * T);
    for (size_t i = 0; !rc && i < M; i++) {
        double x = yr[EF_NSTATE * i] - y0[EF_NSTATE * i], v = yr[EF_NSTATE * i + 2];
        fr[i] = v * v + x * x / (T * T);
    }
    if (!rc) {
        w->ref = gsl_stats_mean(fr, 1, M);
        w->ref_se = gsl_stats_sd(fr, 1, M) / sqrt((double)M);
    }
    w->c.n = 0;
    for (int k = 0; k < 4 && !rc; k++) {
        /* the cost of the scheme itself: a run on its own streams (the
         * shared path costs the same at every step, which would hide it) */
        double t0 = ef_clock_s();
        if ((rc = sde_run(kind, &mo, &fd, y0, T, ns[k], NULL, yh, err))) break;
        w->seconds[k] = ef_clock_s() - t0;
        if ((rc = sde_run(kind, &mo, &fd, y0, T, ns[k], &p, yh, err))) break;
        for (size_t i = 0; i < M; i++) {
            double x = yh[EF_NSTATE * i] - y0[EF_NSTATE * i], v = yh[EF_NSTATE * i + 2];
            d[i] = v * v + x * x / (T * T) - fr[i];
        }
        /* coupled estimate of E f_h - E f_ref, and its standard error */
        w->c.h[k] = T / (double)ns[k];
        w->bias[k] = gsl_stats_mean(d, 1, M);
        w->bias_se[k] = gsl_stats_sd(d, 1, M) / sqrt((double)M);
        /* the fine run's own bias is smaller by h_ref/h (lie, em) or its
         * square: against these biases it is negligible */
        w->c.err[k] = fabs(w->bias[k]);
        w->c.n++;
    }
    if (!rc) weighted_slope(w);
    path_close(&p);
    free(y0), free(yr), free(yh), free(d), free(fr);
    return rc;
}

/* ---- zero noise --------------------------------------------------------- */

typedef struct zero_noise {
    ef_flow_def fd;
    ef_model m;
    double y0[EF_NSTATE], ref[EF_NSTATE], T;
} zero_noise;

static int zero_noise_run(const zero_noise *z, const ef_solver_def *sd, double *y, ef_err *err)
{
    ef_study s;
    int rc = ef_study_open(&s, &z->fd, NULL, &z->m, sd, z->y0, err);
    if (rc) return rc;
    rc = ef_study_advance(&s, z->T, err);
    if (!rc) memcpy(y, s.y, sizeof z->ref);
    ef_study_close(&s);
    return rc;
}

static int zero_noise_error(void *ctx, const ef_solver_def *sd, double *e, ef_err *err)
{
    const zero_noise *z = ctx;
    double y[EF_NSTATE];
    int rc = zero_noise_run(z, sd, y, err);
    *e = 0;
    for (int k = 0; !rc && k < EF_NSTATE; k++) *e = fmax(*e, fabs(y[k] - z->ref[k]));
    return rc;
}

int ef_verify_zero_noise(const char *kind, const char *flow, ef_conv *c, int *order, ef_err *err)
{
    static const char *const kinds[4] = { "lie", "strang", "baoab", "em" };
    static const int orders[4] = { 2, 2, 2, 1 };
    *order = 0;
    for (int k = 0; k < 4; k++)
        if (!strcmp(kind, kinds[k])) *order = orders[k];
    if (!*order) return ef_err_set(err, EF_EINPUT, "zero noise: '%s' is not a stochastic kind", kind);
    zero_noise z = { .fd = { .kind = flow, .rate = 1.3 }, .T = 2.0,
                     .y0 = { 0.31, -0.17, 1.1, -0.6, 1.1, 0.4 } };
    z.m = ef_study_particle(0.83, 1.1, EF_ROT_INERTIAL);
    ef_solver_def ref = ef_study_erk(1e-12);
    ref.atol = 1e-14;
    int rc = zero_noise_run(&z, &ref, z.ref, err);
    if (rc) return rc;
    /* lie and strang integrate the drift with Heun-Euler (order 2), whose
     * order shows well above rounding */
    return ef_conv_ladder(kind, "ARKODE_HEUN_EULER_2_1_2", z.T, zero_noise_error, &z, 1e-10, 1e-2, EF_CONV_CORRECTED, c, err);
}
