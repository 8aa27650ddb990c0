/* The motion fit's parts against exact answers: the camera-like
 * statistics of an exactly sampled Ornstein-Uhlenbeck angular velocity
 * (variance and autocorrelation of a finite difference), the relaxation
 * and translation regressions on deterministic orbits, their independence
 * of theta's offset by multiples of pi; a camera's error's exact share of
 * the measured rates; the N-dimensional surrogate's
 * minimum of exactly quadratic families in 2, 3 and 4 dimensions; the
 * synthetic likelihood's estimate and standard error on Gaussian
 * statistics with a known mean, its coverage, and D at the true point
 * chi-square with as many degrees as statistics; bad tracks refused with
 * file and line. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_motion.h"
#include "ef_synlik.h"
#include "ef_tracks.h"

static int stat_index(const char *name)
{
    for (int i = 0; i < EF_MOTION_NSTATS; i++)
        if (!strcmp(ef_motion_stat_name(i), name)) return i;
    fail_msg("no statistic %s", name);
    return -1;
}

/* theta of an exactly sampled OU angular velocity domega = -G omega dt +
 * B dW, frame interval dt: (omega, theta increment) are jointly Gaussian
 * over a step. */
static void ou_track(double G, double B, double dt, long n, unsigned long seed, double *theta)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    const double e = exp(-G * dt), s2 = B * B / (2 * G);
    const double v1 = s2 * (1 - e * e);
    const double v2 = B * B / (G * G) * (dt - 2 * (1 - e) / G + (1 - e * e) / (2 * G));
    const double c12 = B * B / (2 * G * G) * (1 - e) * (1 - e);
    const double l11 = sqrt(v1), l21 = c12 / l11, l22 = sqrt(v2 - l21 * l21);
    double w = gsl_ran_gaussian(r, sqrt(s2));
    theta[0] = 0.3;
    for (long k = 1; k < n; k++) {
        double z1 = gsl_ran_gaussian(r, 1), z2 = gsl_ran_gaussian(r, 1);
        theta[k] = theta[k - 1] + w * (1 - e) / G + l21 * z1 + l22 * z2;
        w = w * e + l11 * z1;
    }
    gsl_rng_free(r);
}

static void summary_of(const ef_motion_def *md, long n, const double *x, const double *y, const double *th, double *s)
{
    ef_err err = { 0 };
    ef_motion *m = ef_motion_create(md, &err);
    assert_non_null(m);
    assert_int_equal(ef_motion_add(m, n, x, y, th, 1), 0);
    ef_motion_summary(m, s);
    ef_motion_free(m);
}

/* The measured omega_k = (theta_{k+s} - theta_k) / h is the OU process
 * averaged over h: variance s2 2 (Gh - 1 + e^-Gh) / (Gh)^2, and at lags
 * tau >= h autocorrelation e^-G tau (cosh Gh - 1) / (Gh - 1 + e^-Gh). */
static void an_ou_angular_velocity_has_the_exact_variance_and_autocorrelation_of_its_finite_difference(void **state)
{
    (void)state;
    const double gammabar = 1, B = 1, G = gammabar + B * B / 2, dt = 0.04;
    const int stride = 2;
    const long n = 1000000;
    double *th = malloc((size_t)n * sizeof *th), *x = calloc((size_t)n, sizeof *x), s[EF_MOTION_NSTATS];
    assert_non_null(th), assert_non_null(x);
    ou_track(G, B, dt, n, 7, th);
    ef_motion_def md = { NULL, NULL, 0.5, dt, stride, 0, 0 };
    summary_of(&md, n, x, x, th, s);
    const double h = stride * dt, gh = G * h, s2 = B * B / (2 * G);
    const double var = s2 * 2 * (gh - 1 + exp(-gh)) / (gh * gh);
    /* sampling error of the s.d. ~ sd / sqrt(2 T G): 0.3 % here */
    assert_true(fabs(s[stat_index("omega_sd")] / sqrt(var) - 1) < 0.015);
    assert_true(fabs(s[stat_index("omega_mean")]) < 0.01);
    const char *names[4] = { "omega_acf_0.2", "omega_acf_0.5", "omega_acf_1", "omega_acf_2" };
    const double lags[4] = { 0.2, 0.5, 1, 2 };
    for (int q = 0; q < 4; q++) {
        const double tau = (double)lround(lags[q] / dt) * dt; /* lags are whole frames: 0.5 s is 13 of 0.04 s */
        double want = exp(-G * tau) * (cosh(gh) - 1) / (gh - 1 + exp(-gh));
        assert_true(fabs(s[stat_index(names[q])] - want) < 0.01);
    }
    /* the orientation: theta(t + tau) - theta(t) is Gaussian with variance
     * 2 s2 (G tau - 1 + e^-G tau) / G^2, so <cos 2 dtheta> = e^(-2 var) */
    const char *onames[2] = { "orientation_acf_0.2", "orientation_acf_0.5" };
    for (int q = 0; q < 2; q++) {
        double t = (double)lround(lags[q] / dt) * dt, v = 2 * s2 * (G * t - 1 + exp(-G * t)) / (G * G);
        assert_true(fabs(s[stat_index(onames[q])] - exp(-2 * v)) < 0.01);
    }
    /* in a fluid at rest g = 0: the regression's omega coefficient is
     * -(gammabar + B^2/2) biased by the finite h; its g column is zero, so
     * the pair is singular and both are undefined, never made up */
    assert_true(isnan(s[stat_index("relaxation_g")]));
    free(th), free(x);
}

/* A camera's independent errors e_k on theta add 2 sd^2 / h^2 to the
 * measured omega's variance and nothing to its covariance at lags beyond
 * the stride (the differences share no frame): each autocorrelation falls
 * by var / (var + 2 sd^2 / h^2).  Likewise a centre error on a particle at
 * rest: slip s.d. sqrt(2) sd / h along and across.  NaN frames stay NaN. */
static void a_cameras_error_adds_its_exact_variance_to_the_measured_rates(void **state)
{
    (void)state;
    const double gammabar = 1, B = 1, G = gammabar + B * B / 2, dt = 0.04, sa = 0.02, sx = 0.001;
    const int stride = 2;
    const long n = 1000000;
    double *th = malloc((size_t)n * sizeof *th), *x = calloc((size_t)n, sizeof *x), *y = calloc((size_t)n, sizeof *y);
    double s0[EF_MOTION_NSTATS], s[EF_MOTION_NSTATS];
    assert_non_null(th), assert_non_null(x), assert_non_null(y);
    ou_track(G, B, dt, n, 7, th);
    ef_motion_def md = { NULL, NULL, 0.5, dt, stride, 0, 0 };
    summary_of(&md, n, x, y, th, s0);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 11);
    ef_motion_camera_error(n, x, y, th, 1, sx, sa, r);
    summary_of(&md, n, x, y, th, s);
    const double h = stride * dt, gh = G * h, s2 = B * B / (2 * G);
    const double var = s2 * 2 * (gh - 1 + exp(-gh)) / (gh * gh), add = 2 * sa * sa / (h * h);
    assert_true(fabs(s[stat_index("omega_sd")] / sqrt(var + add) - 1) < 0.015);
    assert_true(fabs(s[stat_index("omega_sd")] / s0[stat_index("omega_sd")] - sqrt(1 + add / var)) < 0.005);
    const char *names[4] = { "omega_acf_0.2", "omega_acf_0.5", "omega_acf_1", "omega_acf_2" };
    for (int q = 0; q < 4; q++)
        assert_true(fabs(s[stat_index(names[q])] - s0[stat_index(names[q])] * var / (var + add)) < 0.005);
    const double slip = sqrt(2) * sx / h;
    assert_true(fabs(s[stat_index("slip_along_sd")] / slip - 1) < 0.01);
    assert_true(fabs(s[stat_index("slip_across_sd")] / slip - 1) < 0.01);
    assert_true(fabs(s[stat_index("slip_along_mean")]) < 0.01 * slip);
    /* a missed frame stays missed */
    double tx[3] = { 0, 0, 0 }, ty[3] = { 0, 0, 0 }, tt[3] = { 0, NAN, 0 };
    ef_motion_camera_error(3, tx, ty, tt, 1, sx, sa, r);
    assert_true(isnan(tt[1]) && tx[1] == 0 && ty[1] == 0 && tt[0] != 0 && tt[2] != 0);
    gsl_rng_free(r);
    free(th), free(x), free(y);
}

/* RK4 of the deterministic model in simple shear u = (G y, 0): v' = gamma
 * (u - v), omega' = gammabar (g(theta) - omega); frames every dt. */
static void orbit(double gamma, double gammabar, double G, double lambda, double dt, long n, double *x, double *y,
                  double *th)
{
    double z[6] = { 1, 0.5, 0.3, 2, 0.2, 3 }; /* x, y, vx, vy, theta, omega */
    const int sub = 100;
    const double h = dt / sub;
    for (long k = 0; k < n; k++) {
        x[k] = z[0], y[k] = z[1], th[k] = z[4];
        for (int q = 0; q < sub; q++) {
            double kk[4][6], t[6];
            for (int st = 0; st < 4; st++) {
                const double c = st == 0 ? 0 : st == 3 ? 1 : 0.5;
                for (int i = 0; i < 6; i++) t[i] = z[i] + (st ? c * h * kk[st - 1][i] : 0);
                double g = -G / 2 + lambda * (G / 2) * (cos(t[4]) * cos(t[4]) - sin(t[4]) * sin(t[4]));
                double d[6] = { t[2], t[3], gamma * (G * t[1] - t[2]), -gamma * t[3], t[5], gammabar * (g - t[5]) };
                memcpy(kk[st], d, sizeof d);
            }
            for (int i = 0; i < 6; i++) z[i] += h / 6 * (kk[0][i] + 2 * kk[1][i] + 2 * kk[2][i] + kk[3][i]);
        }
    }
}

/* The second differences are centred (h^2 errors): the regressions
 * alpha = a g + b omegabar and a = c u + e vbar recover gammabar,
 * -gammabar, gamma, -gamma on a noiseless orbit. */
static void relaxation_and_translation_regressions_recover_the_frictions_on_a_deterministic_orbit(void **state)
{
    (void)state;
    const double gamma = 0.7, gammabar = 2, G = 1.3, lambda = 0.5, dt = 0.01;
    const long n = 600;
    double x[600], y[600], th[600], s[EF_MOTION_NSTATS];
    orbit(gamma, gammabar, G, lambda, dt, n, x, y, th);
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "shear", .rate = G };
    ef_flow *f = ef_flow_create(&fd, &err);
    assert_non_null(f);
    ef_motion_def md = { f, NULL, lambda, dt, 1, 0, 0 };
    summary_of(&md, n, x, y, th, s);
    assert_true(fabs(s[stat_index("relaxation_g")] / gammabar - 1) < 1e-3);
    assert_true(fabs(s[stat_index("relaxation_omega")] / -gammabar - 1) < 1e-3);
    assert_true(fabs(s[stat_index("translation_u")] / gamma - 1) < 1e-3);
    assert_true(fabs(s[stat_index("translation_v")] / -gamma - 1) < 1e-3);
    ef_flow_free(f);
}

/* A tracker gives theta up to a multiple of pi per track: no statistic
 * depends on it. */
static void no_statistic_depends_on_thetas_offset_by_multiples_of_pi(void **state)
{
    (void)state;
    const long n = 5000;
    double *th = malloc(2 * n * sizeof *th), *th2 = th + n, *x = calloc((size_t)n, sizeof *x);
    double *y = calloc((size_t)n, sizeof *y), a[EF_MOTION_NSTATS], b[EF_MOTION_NSTATS];
    ou_track(1.5, 1, 0.04, n, 11, th);
    for (long k = 0; k < n; k++) x[k] = 0.01 * (double)k, y[k] = 0.1 * sin(th[k]), th2[k] = th[k] - 7 * M_PI;
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "shear", .rate = 0.8 };
    ef_flow *f = ef_flow_create(&fd, &err);
    /* every region but the walls (no domain): the upper and lower halves y > 0 and y < 0 */
    const unsigned regions = 1u << EF_REGION_DETECTION | 1u << EF_REGION_UPPER | 1u << EF_REGION_LOWER;
    ef_motion_def md = { f, NULL, 0.5, 0.04, 2, regions, 0 };
    summary_of(&md, n, x, y, th, a);
    summary_of(&md, n, x, y, th2, b);
    for (int i = 0; i < EF_MOTION_NREGIONS * EF_MOTION_NSTATS1; i++) {
        if (ef_motion_stat_region(i) == EF_REGION_WALLS) {
            assert_true(isnan(a[i]));
            continue;
        }
        assert_true(isfinite(a[i]));
        assert_true(fabs(a[i] - b[i]) <= 1e-9 * fmax(1, fabs(a[i])));
    }
    ef_flow_free(f);
    free(th), free(x), free(y);
}

/* Three particles turning at fixed rates in a 10 x 4 cm box at rest:
 * 0.3 rad/s at y = 0.2 (within the walls' reach of 0.5 cm), 0.5 at
 * y = 3 (upper half), -0.7 at y = 1.2 (lower).  Each region's mean omega
 * is the mean over its own particles' samples alone; the walls region
 * also drops a sample the moment it leaves the reach. */
static void each_region_takes_its_own_samples_alone(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_domain *dom = ef_domain_create(&(ef_domain_def){ "box", 0, 10, 0, 4 }, &err);
    assert_non_null(dom);
    const unsigned all = (1u << EF_MOTION_NREGIONS) - 1;
    ef_motion_def md = { NULL, dom, 0.5, 0.1, 1, all, 0.5 };
    ef_motion *m = ef_motion_create(&md, &err);
    assert_non_null(m);
    enum { N = 50 };
    const double rate[3] = { 0.3, 0.5, -0.7 }, y0[3] = { 0.2, 3, 1.2 };
    double x[N], y[N], th[N];
    for (int p = 0; p < 3; p++) {
        for (int k = 0; k < N; k++) x[k] = 5, y[k] = y0[p], th[k] = rate[p] * 0.1 * k;
        assert_int_equal(ef_motion_add(m, N, x, y, th, 1), 0);
    }
    /* a fourth leaves the walls' reach half-way: only its differences inside count there */
    for (int k = 0; k < N; k++) x[k] = 2, y[k] = k < N / 2 ? 0.3 : 0.7, th[k] = 0.9 * 0.1 * k;
    assert_int_equal(ef_motion_add(m, N, x, y, th, 1), 0);
    double s[EF_MOTION_NSTATS];
    ef_motion_summary(m, s);
    const int w = stat_index("omega_mean");
    const double n = N - 1, half = N / 2 - 1; /* differences of one frame */
    assert_true(fabs(s[EF_REGION_DETECTION * EF_MOTION_NSTATS1 + w] - (0.3 + 0.5 - 0.7 + 0.9) / 4) < 1e-12);
    assert_true(fabs(s[EF_REGION_UPPER * EF_MOTION_NSTATS1 + w] - 0.5) < 1e-12);
    assert_true(fabs(s[EF_REGION_LOWER * EF_MOTION_NSTATS1 + w] - (0.3 - 0.7 + 0.9) / 3) < 1e-12);
    assert_true(fabs(s[EF_REGION_WALLS * EF_MOTION_NSTATS1 + w] - (0.3 * n + 0.9 * half) / (n + half)) < 1e-12);
    char label[64];
    ef_motion_stat_label(EF_REGION_WALLS * EF_MOTION_NSTATS1 + w, label, sizeof label);
    assert_string_equal(label, "walls.omega_mean");
    ef_motion_stat_label(w, label, sizeof label);
    assert_string_equal(label, "omega_mean");
    ef_motion_free(m);
    /* the walls region of a domain without walls is refused */
    ef_domain *open = ef_domain_create(&(ef_domain_def){ "periodic", 0, 10, 0, 4 }, &err);
    assert_non_null(open);
    md.dom = open;
    assert_null(ef_motion_create(&md, &err));
    assert_non_null(strstr(err.msg, "[fit] regions: walls needs a domain with walls"));
    ef_domain_free(open), ef_domain_free(dom);
}

/* mu_i(u) = a_i + b_i . u + u^T Q_i u on the 3^n lattice: the surrogate is
 * exact, so its minimum is u* where s = mu(u*), off the lattice. */
static void surrogate_min_in(int n, unsigned long seed)
{
    enum { M = 10 };
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    double a[M], b[M][4], Q[M][4][4], ustar[4], uhat[4], cov[16], W[M * M] = { 0 };
    for (int i = 0; i < M; i++) {
        a[i] = gsl_ran_gaussian(r, 1);
        for (int p = 0; p < n; p++) {
            b[i][p] = gsl_ran_gaussian(r, 1);
            for (int q = 0; q < n; q++) Q[i][p][q] = 0.2 * gsl_ran_gaussian(r, 1);
        }
        W[i * M + i] = 0.5 + gsl_rng_uniform(r);
    }
    W[1] = W[M] = 0.1; /* a correlation */
    for (int p = 0; p < n; p++) ustar[p] = gsl_rng_uniform(r) * 1.2 - 0.6;
    int npts = 1;
    for (int p = 0; p < n; p++) npts *= 3;
    double *u = malloc((size_t)npts * n * sizeof *u), *mu = malloc((size_t)npts * M * sizeof *mu), s[M];
    for (int k = 0; k < npts; k++) {
        for (int p = 0, q = k; p < n; p++, q /= 3) u[k * n + p] = q % 3 - 1;
        for (int i = 0; i < M; i++) {
            double v = a[i];
            for (int p = 0; p < n; p++) {
                v += b[i][p] * u[k * n + p];
                for (int q = 0; q < n; q++) v += Q[i][p][q] * u[k * n + p] * u[k * n + q];
            }
            mu[k * M + i] = v;
        }
    }
    for (int i = 0; i < M; i++) {
        s[i] = a[i];
        for (int p = 0; p < n; p++) {
            s[i] += b[i][p] * ustar[p];
            for (int q = 0; q < n; q++) s[i] += Q[i][p][q] * ustar[p] * ustar[q];
        }
    }
    assert_int_equal(ef_synlik_surrogate_min(n, npts, u, M, mu, s, W, uhat, cov), 1);
    for (int p = 0; p < n; p++) {
        assert_true(fabs(uhat[p] - ustar[p]) < 1e-5);
        assert_true(cov[p * n + p] > 0);
    }
    free(u), free(mu);
    gsl_rng_free(r);
}

static void the_surrogate_finds_an_off_grid_minimum_of_a_quadratic_family_in_2_3_and_4_dimensions(void **state)
{
    (void)state;
    for (unsigned long seed = 1; seed <= 5; seed++) {
        surrogate_min_in(2, seed);
        surrogate_min_in(3, seed);
        surrogate_min_in(4, seed);
    }
}

/* A linear design for the synthetic-likelihood tests: each statistic's
 * mean slopes A_i and noise s.d. sd_i drawn from r, and the efficient
 * s.e. of the two parameters, sqrt(diag((A^T C^-1 A)^-1) sc), C diagonal,
 * sc = 1/K + 1/R */
static void linear_design(gsl_rng *r, double A[][2], double *sd, double sc, double se[2])
{
    const int m = EF_MOTION_NSTATS;
    for (int i = 0; i < m; i++) {
        A[i][0] = gsl_ran_gaussian(r, 1), A[i][1] = gsl_ran_gaussian(r, 1);
        sd[i] = 2 + gsl_rng_uniform(r) * 3;
    }
    double F[2][2] = { { 0 } };
    for (int i = 0; i < m; i++)
        for (int p = 0; p < 2; p++)
            for (int q = 0; q < 2; q++) F[p][q] += A[i][p] * A[i][q] / (sd[i] * sd[i]);
    const double det = F[0][0] * F[1][1] - F[0][1] * F[0][1];
    se[0] = sqrt(F[1][1] / det * sc), se[1] = sqrt(F[0][0] / det * sc);
}

/* one draw of the design's statistics at (t0, t1): the linear mean, a
 * curvature curv A_i0 t0 t1, and noise sd_i / sqrt(worth) (a reference
 * worth that many replicas; 1 for a replica) */
static void linear_draw(gsl_rng *r, double A[][2], const double *sd, double curv, double t0, double t1,
                        double worth, double *out)
{
    for (int i = 0; i < EF_MOTION_NSTATS; i++)
        out[i] = A[i][0] * t0 + A[i][1] * t1 + curv * A[i][0] * t0 * t1 + gsl_ran_gaussian(r, sd[i] / sqrt(worth));
}

/* Gaussian statistics with mean mu(theta) = A theta + small curvature on
 * a 5 x 5 grid, R replicas a point and a reference worth K of them: the
 * fit's error over 80 references is near the efficient one,
 * sqrt(diag((A^T C^-1 A)^-1) (1/K + 1/R)), its bootstrap s.e. matches the
 * actual error, and the 2-s.e. interval holds theta0 about 95 % of the
 * time. */
static void the_synthetic_likelihood_recovers_a_known_parameter_with_its_standard_error(void **state)
{
    (void)state;
    enum { NG = 5, R = 8, NREF = 80 };
    const int m = EF_MOTION_NSTATS;
    const double K = 8, theta0[2] = { 1.3, 2.6 };
    double gv[NG], A[EF_MOTION_NSTATS][2], sd[EF_MOTION_NSTATS];
    for (int k = 0; k < NG; k++) gv[k] = k;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 99);
    double ideal_se[2];
    linear_design(r, A, sd, 1 / K + 1.0 / R, ideal_se);
    const double se0 = ideal_se[0], se1 = ideal_se[1];
    ef_synlik_grid g = { 2, { NG, NG }, { gv, gv }, { "a", "b" } };
    double *S = malloc((size_t)NG * NG * R * m * sizeof *S), sref[EF_MOTION_NSTATS];
    int *ok = malloc((size_t)NG * NG * R * sizeof *ok), fam[EF_MOTION_NFAMILIES], hold[2] = { 0 }, runs = 0;
    for (int f = 0; f < EF_MOTION_NFAMILIES; f++) fam[f] = 1;
    double se_mean[2] = { 0 }, rms[2] = { 0 }, sec[2] = { 0 }, D33 = 0;
    for (int it = 0; it < NREF; it++) {
        for (int k = 0; k < NG * NG; k++)
            for (int rr = 0; rr < R; rr++) {
                ok[k * R + rr] = 1;
                linear_draw(r, A, sd, 0.02, gv[k / NG], gv[k % NG], 1, S + ((size_t)k * R + rr) * m);
            }
        linear_draw(r, A, sd, 0.02, theta0[0], theta0[1], K, sref);
        ef_synlik_result res;
        char msg[200];
        /* a reference at the grid point (2, 2): there s_ref - mu has
         * covariance C (1/K + 1/R), so D is chi-square with m degrees */
        double s33[EF_MOTION_NSTATS];
        linear_draw(r, A, sd, 0.02, 2, 2, K, s33);
        assert_int_equal(ef_synlik_fit(&g, R, R, S, ok, s33, K, fam, &res, msg, sizeof msg), 0);
        D33 += res.D[2 * NG + 2];
        ef_synlik_free(&res);
        assert_int_equal(ef_synlik_fit(&g, R, R, S, ok, sref, K, fam, &res, msg, sizeof msg), 0);
        if (res.refined) {
            runs++;
            for (int a = 0; a < 2; a++) {
                hold[a] += fabs(res.axis[a].hat - theta0[a]) < 2 * res.axis[a].se;
                rms[a] += (res.axis[a].hat - theta0[a]) * (res.axis[a].hat - theta0[a]);
                sec[a] += res.axis[a].se_curvature;
                se_mean[a] += res.axis[a].se;
            }
        }
        ef_synlik_free(&res);
    }
    assert_true(runs >= NREF - 2);
    /* chi-square with m degrees: mean m, and the mean of 80 within 3 s.d. (sqrt(2 m / 80)) */
    assert_true(fabs(D33 / NREF - m) < 3 * sqrt(2.0 * m / NREF));
    for (int a = 0; a < 2; a++) {
        const double se = se_mean[a] / runs, err = sqrt(rms[a] / runs), ideal = a ? se1 : se0;
        /* the estimator is nearly efficient (the rms over 80 draws is good
         * to 8 %); its bootstrap s.e. holds the reference's and the
         * replicas' noise, so on average it is no smaller than the ideal
         * s.e. that has both (a bootstrap without the reference's noise
         * gives 0.7 of it) and at most 60 % above; the surrogate's
         * curvature alone would claim less */
        assert_true(err / ideal > 0.7 && err / ideal < 1.45);
        assert_true(se / ideal > 0.9 && se / ideal < 1.6);
        assert_true(sec[a] / runs < se);
        /* 95 % nominal; 80 draws: 66 of 80 is 3 s.d. below */
        assert_true(hold[a] >= 0.82 * runs);
    }
    free(S), free(ok);
    gsl_rng_free(r);
}

/* "determined" needs 95 % of the bootstrap's estimates inside the data's
 * block (docs/fit.md).  Noise set so that the bootstrap's s.e. is about
 * 0.3 of a grid step: the s.e. alone would pass (below half a step), and
 * a minimum near its block's edge sends 5-20 % of the resamples
 * outside.  Every axis below 95 % must be refused, some for that reason
 * alone (the rule is exercised), some must pass (also between 95 and
 * 99 %: the threshold is not stricter), and those claimed determined must
 * hold the truth within 2 s.e. */
static void determined_needs_95_percent_of_the_bootstraps_estimates_inside_the_block(void **state)
{
    (void)state;
    enum { NG = 7, R = 8, NREF = 40 };
    const int m = EF_MOTION_NSTATS;
    const double K = 8, theta0[2] = { 3.2, 2.8 };
    double gv[NG], A[EF_MOTION_NSTATS][2], sd[EF_MOTION_NSTATS];
    for (int k = 0; k < NG; k++) gv[k] = k;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 2026);
    double ideal_se[2];
    linear_design(r, A, sd, 1 / K + 1.0 / R, ideal_se);
    const double worst = fmax(ideal_se[0], ideal_se[1]);
    for (int i = 0; i < m; i++) sd[i] *= 0.2 / worst; /* the larger ideal s.e. 0.2 steps, the bootstrap's 0.3 */
    ef_synlik_grid g = { 2, { NG, NG }, { gv, gv }, { "a", "b" } };
    double *S = malloc((size_t)NG * NG * R * m * sizeof *S), sref[EF_MOTION_NSTATS];
    int *ok = malloc((size_t)NG * NG * R * sizeof *ok), fam[EF_MOTION_NFAMILIES];
    for (int f = 0; f < EF_MOTION_NFAMILIES; f++) fam[f] = 1;
    int refused_inside = 0, claimed = 0, claimed_near = 0, claimed_hold = 0;
    for (int it = 0; it < NREF; it++) {
        for (int k = 0; k < NG * NG; k++)
            for (int rr = 0; rr < R; rr++) {
                ok[k * R + rr] = 1;
                linear_draw(r, A, sd, 0, gv[k / NG], gv[k % NG], 1, S + ((size_t)k * R + rr) * m);
            }
        linear_draw(r, A, sd, 0, theta0[0], theta0[1], K, sref);
        ef_synlik_result res;
        char msg[200];
        assert_int_equal(ef_synlik_fit(&g, R, R, S, ok, sref, K, fam, &res, msg, sizeof msg), 0);
        for (int a = 0; a < 2 && res.refined; a++) {
            const ef_synlik_axis *ax = &res.axis[a];
            if (ax->boot_in_block < 0.95) {
                assert_false(ax->determined);
                refused_inside += !strcmp(ax->why, "over 5 % of the bootstrap's estimates fall outside the block");
            }
            if (ax->determined) {
                claimed++;
                claimed_near += ax->boot_in_block < 0.99;
                claimed_hold += fabs(ax->hat - theta0[a]) < 2 * ax->se;
            }
        }
        ef_synlik_free(&res);
    }
    /* seed 2026 gives 12 refused by the rule, 68 of 80 claimed (13 of them
     * at 95-99 % inside), 66 of them holding the truth */
    assert_true(refused_inside >= 5);
    assert_true(claimed >= 50);
    assert_true(claimed_near >= 5); /* 13 claimed at 95-99 %: the threshold is not stricter */
    assert_true(claimed_hold >= 0.9 * claimed);
    free(S), free(ok);
    gsl_rng_free(r);
}

static void expect_refused(const char *text, const char *want)
{
    char path[] = "/tmp/ef_tracks_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *fp = fdopen(fd, "w");
    fputs(text, fp);
    fclose(fp);
    ef_tracks tr;
    ef_err err = { 0 };
    assert_int_not_equal(ef_tracks_read(path, &tr, &err), 0);
    if (!strstr(err.msg, want)) fail_msg("expected '%s' in: %s", want, err.msg);
    assert_non_null(strstr(err.msg, path));
    remove(path);
}

/* Means linear in two parameters whose columns are nearly parallel,
 * A_i = (a_i, -3 a_i + 0.05 b_i): D has a narrow valley along (3, 1), and
 * the grid point nearest the true minimum in D's metric can lie several
 * steps away, so that the 3 x 3 block around it does not hold the
 * minimum.  The block must follow the surrogate's minimum to it. */
static void the_refinement_block_follows_a_minimum_outside_the_best_points_block(void **state)
{
    (void)state;
    enum { NG = 7, R = 8 };
    const int m = EF_MOTION_NSTATS;
    double gv[NG], a[EF_MOTION_NSTATS], b[EF_MOTION_NSTATS];
    for (int k = 0; k < NG; k++) gv[k] = k;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 5);
    for (int i = 0; i < m; i++) a[i] = gsl_ran_gaussian(r, 1), b[i] = gsl_ran_gaussian(r, 1);
    ef_synlik_grid g = { 2, { NG, NG }, { gv, gv }, { "a", "b" } };
    double *S = malloc((size_t)NG * NG * R * m * sizeof *S), sref[EF_MOTION_NSTATS];
    int *ok = malloc((size_t)NG * NG * R * sizeof *ok), fam[EF_MOTION_NFAMILIES];
    for (int f = 0; f < EF_MOTION_NFAMILIES; f++) fam[f] = 1;
    const double truth[2][2] = { { 1.8, 2.4 }, { 2.8, 3.4 } }; /* the best grid points (4, 3) and (5, 4) */
    for (int c = 0; c < 2; c++) {
        const double *ts = truth[c];
        for (int k = 0; k < NG * NG; k++)
            for (int rr = 0; rr < R; rr++) {
                ok[k * R + rr] = 1;
                double t0 = gv[k / NG], t1 = gv[k % NG];
                for (int i = 0; i < m; i++)
                    S[((size_t)k * R + rr) * m + i] = a[i] * t0 + (-3 * a[i] + 0.05 * b[i]) * t1 + gsl_ran_gaussian(r, 1e-4);
            }
        for (int i = 0; i < m; i++) sref[i] = a[i] * ts[0] + (-3 * a[i] + 0.05 * b[i]) * ts[1];
        ef_synlik_result res;
        char msg[200];
        assert_int_equal(ef_synlik_fit(&g, R, R, S, ok, sref, 8, fam, &res, msg, sizeof msg), 0);
        /* the premise: the best grid point's block misses the truth */
        int pts[NG * NG], in = 0;
        const int np = ef_synlik_block(&g, res.best, pts);
        double lo[2] = { 1e9, 1e9 }, hi[2] = { -1e9, -1e9 };
        for (int p = 0; p < np; p++)
            for (int ax = 0; ax < 2; ax++) {
                double v = gv[ef_synlik_index(&g, pts[p], ax)];
                lo[ax] = fmin(lo[ax], v), hi[ax] = fmax(hi[ax], v);
            }
        in = ts[0] >= lo[0] && ts[0] <= hi[0] && ts[1] >= lo[1] && ts[1] <= hi[1];
        assert_false(in);
        assert_true(res.refined);
        for (int ax = 0; ax < 2; ax++) {
            assert_true(fabs(res.axis[ax].hat - ts[ax]) < 1e-2);
            assert_true(res.axis[ax].block[0] <= ts[ax] && ts[ax] <= res.axis[ax].block[1]);
        }
        ef_synlik_free(&res);
    }
    free(S), free(ok);
    gsl_rng_free(r);
}

static void bad_tracks_are_refused_with_file_and_line(void **state)
{
    (void)state;
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,1,0.1\n0,1,2,2,0\n", ":4: track 1 has one point");
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,1,0.1\n0.04,0,1,1,0.1\n", ":4: track 0 has a second point");
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,1,1.8\n", ":3: track 0: theta jumps by 1.8 rad");
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,1,0.1\n0.1,0,1,1,0.1\n", ":4: t = 0.1 is not on the frame grid");
    expect_refused("t,x,y,theta\n0,1,1,0\n", ":1: expected the columns t, track (or id), x, y and theta");
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,nan,0.1\n", ":3: column 4: expected a finite number");
    expect_refused("t,track,x,y,theta\n0,0,1,1,0\n0.04,0,1,1,0.1", ":3: the last line has no newline");
}

static void tracks_lay_out_films_and_gaps_on_the_frame_grid(void **state)
{
    (void)state;
    char path[] = "/tmp/ef_tracks_XXXXXX";
    int fd = mkstemp(path);
    FILE *fp = fdopen(fd, "w");
    /* film b starts at another time; track 3 misses a frame */
    fputs("film,t,track,x,y,theta\na,0,3,1,1,0\na,0.08,3,1.2,1,0.2\na,0.04,3,1.1,1,0.1\na,0.16,3,1.4,1,0.4\n"
          "b,5,3,7,7,3\nb,5.04,3,7,7,3.1\n", fp);
    fclose(fp);
    ef_tracks tr;
    ef_err err = { 0 };
    assert_int_equal(ef_tracks_read(path, &tr, &err), 0);
    remove(path);
    assert_int_equal(tr.films, 2);
    assert_int_equal((int)tr.ntracks, 2); /* the same id in two films: two tracks */
    assert_true(fabs(tr.dt - 0.04) < 1e-12);
    assert_true(fabs(tr.seconds - (5 + 2) * 0.04) < 1e-12);
    const ef_tracks_track *t = &tr.track[0];
    assert_int_equal(t->n, 5);
    assert_true(fabs(t->theta[2] - 0.2) < 1e-15 && isnan(t->theta[3]) && fabs(t->x[4] - 1.4) < 1e-15);
    ef_tracks_free(&tr);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(an_ou_angular_velocity_has_the_exact_variance_and_autocorrelation_of_its_finite_difference),
        cmocka_unit_test(a_cameras_error_adds_its_exact_variance_to_the_measured_rates),
        cmocka_unit_test(relaxation_and_translation_regressions_recover_the_frictions_on_a_deterministic_orbit),
        cmocka_unit_test(no_statistic_depends_on_thetas_offset_by_multiples_of_pi),
        cmocka_unit_test(each_region_takes_its_own_samples_alone),
        cmocka_unit_test(the_surrogate_finds_an_off_grid_minimum_of_a_quadratic_family_in_2_3_and_4_dimensions),
        cmocka_unit_test(the_synthetic_likelihood_recovers_a_known_parameter_with_its_standard_error),
        cmocka_unit_test(the_refinement_block_follows_a_minimum_outside_the_best_points_block),
        cmocka_unit_test(determined_needs_95_percent_of_the_bootstraps_estimates_inside_the_block),
        cmocka_unit_test(bad_tracks_are_refused_with_file_and_line),
        cmocka_unit_test(tracks_lay_out_films_and_gaps_on_the_frame_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
