/* The fit's statistics on exact answers.  The refinement: histograms that
 * are exactly quadratic (or linear) in the grid offsets (u, w), and a
 * reference taken from the same family at a known off-grid point, so that
 * e has its minimum, 0, there; the surrogate must find it from the grid
 * points.  The bootstraps: replicas with known multinomial noise, whose
 * standard errors must match the Monte-Carlo spread of what they estimate
 * over many independent sets of replicas. */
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
#include <gsl/gsl_statistics_double.h>

#include "ef_fit.h"
#include "ef_fit_refine.h"
#include "ef_fit_stats.h"
#include "ef_observe.h"
#include "ef_reference.h"

/* h(u, w) = p0 + u d1 + w d2 + u^2 d3 + u w d4 + w^2 d5: each d sums to 0,
 * so every h sums to 1; the amplitudes keep it positive on [-1, 1]^2.
 * curved = 0 drops the u^2, uw and w^2 terms. */
static void family(double u, double w, int curved, double *h)
{
    for (int b = 0; b < EF_NBINS; b++) {
        double x = 2 * M_PI * (b + 0.5) / EF_NBINS;
        double p0 = (1 + 0.5 * cos(2 * x)) / EF_NBINS;
        double d1 = 0.010 * sin(x), d2 = 0.012 * cos(3 * x), d3 = 0.004 * cos(x);
        double d4 = 0.003 * sin(2 * x), d5 = 0.005 * sin(3 * x);
        h[b] = p0 + u * d1 + w * d2 + (curved ? u * u * d3 + u * w * d4 + w * w * d5 : 0);
    }
}

static void recover(int n, const double *u, const double *w, int curved, double u0, double w0)
{
    double freq[9][EF_NBINS], ref[EF_NBINS], uh, wh, eh;
    for (int k = 0; k < n; k++) family(u[k], w[k], curved, freq[k]);
    family(u0, w0, curved, ref);
    assert_int_equal(ef_fit_surrogate_min(n, u, w, (const double (*)[EF_NBINS])freq, ref, &uh, &wh, &eh), 1);
    print_message("true (%g, %g): found (%.6f, %.6f), e = %.2e\n", u0, w0, uh, wh, eh);
    assert_true(fabs(uh - u0) < 1e-3 && fabs(wh - w0) < 1e-3 && eh < 1e-4);
}

static void surrogate_finds_the_off_grid_minimum_of_a_quadratic_family_on_a_3x3_block(void **state)
{
    (void)state;
    const double u[9] = { -1, -1, -1, 0, 0, 0, 1, 1, 1 }, w[9] = { -1, 0, 1, -1, 0, 1, -1, 0, 1 };
    recover(9, u, w, 1, 0.3, -0.4);
    recover(9, u, w, 1, -0.7, 0.55);
}

/* at the grid's edge in w the block has two w values: linear in w */
static void surrogate_finds_the_minimum_of_a_linear_in_w_family_on_a_3x2_edge_block(void **state)
{
    (void)state;
    const double u[6] = { -1, -1, 0, 0, 1, 1 }, w[6] = { 0, 1, 0, 1, 0, 1 };
    recover(6, u, w, 0, 0.2, 0.35);
}

/* one grid value of gammabar: a one-dimensional fit in w */
static void surrogate_finds_the_minimum_along_a_single_axis(void **state)
{
    (void)state;
    const double u[3] = { 0, 0, 0 }, w[3] = { -1, 0, 1 };
    recover(3, u, w, 1, 0, 0.45);
}

/* the minimum lies outside the block: the minimiser stops on its edge */
static void surrogate_minimum_beyond_the_block_stays_on_its_edge(void **state)
{
    (void)state;
    const double u[9] = { -1, -1, -1, 0, 0, 0, 1, 1, 1 }, w[9] = { -1, 0, 1, -1, 0, 1, -1, 0, 1 };
    double freq[9][EF_NBINS], ref[EF_NBINS], uh, wh, eh;
    for (int k = 0; k < 9; k++) family(u[k], w[k], 0, freq[k]);
    family(0.2, 1.8, 0, ref);
    assert_int_equal(ef_fit_surrogate_min(9, u, w, (const double (*)[EF_NBINS])freq, ref, &uh, &wh, &eh), 1);
    assert_true(fabs(wh - 1) < 1e-6 && eh > 0);
}

/* ---- the bootstraps -------------------------------------------------- */

enum { R = 8, SETS = 400 };

/* A replica's counts: `own` samples of p_own, plus the counts `common`
 * (NULL: none) that it shares with a replica of another point run on the
 * same seed. */
static void replica(gsl_rng *g, const unsigned *common, const double *p_own, unsigned own, ef_fit_run *o)
{
    unsigned n[EF_NBINS], total = own;
    memset(o, 0, sizeof *o);
    gsl_ran_multinomial(g, EF_NBINS, own, p_own, n);
    for (int b = 0; b < EF_NBINS; b++) {
        o->hist[b] = n[b] + (common ? common[b] : 0);
        total += common ? common[b] : 0;
    }
    o->ok = 1, o->n = total;
}

/* The ratio of the mean bootstrap s.e. over SETS independent sets of R
 * replicas to the spread (s.d.) of the estimate over those sets.  A
 * consistent bootstrap puts it near 1 (here 1.08 for the pooled error,
 * 1.02 for the paired difference); the spread itself is known to
 * 1/sqrt(2 SETS) = 3.5 % and the mean s.e. to about 1 %, so a correct
 * bootstrap leaves the band 0.7 .. 1.3 only through a bias of the method,
 * never by chance (false-failure rate below 1e-9).  A bootstrap that
 * resamples one replica gives 0; one that pools a single replica reads
 * about sqrt(R) = 2.8 times too high. */
static void bootstrap_matches_spread(int paired)
{
    double pa[EF_NBINS], pb[EF_NBINS], ref[EF_NBINS], est[SETS], se[SETS];
    family(0, 0, 1, pa);
    family(0.6, -0.5, 1, pb);
    family(0.3, 0.4, 1, ref);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(g, paired ? 2718 : 3141);
    for (int k = 0; k < SETS; k++) {
        ef_fit_run a[R], b[R];
        for (int r = 0; r < R; r++) {
            /* paired: 300 samples in common (the shared seed), 100 each of its own */
            unsigned common[EF_NBINS];
            gsl_ran_multinomial(g, EF_NBINS, 300, pa, common);
            replica(g, paired ? common : NULL, pa, paired ? 100 : 400, &a[r]);
            replica(g, paired ? common : NULL, pb, paired ? 100 : 400, &b[r]);
        }
        ef_fit_point pt = { 0 };
        ef_fit_pooled_error(&pt, a, R, ref, k);
        if (!paired) {
            est[k] = pt.e_pooled, se[k] = pt.e_pooled_se;
        } else {
            ef_fit_point pq = { 0 };
            ef_fit_pooled_error(&pq, b, R, ref, k);
            est[k] = pq.e_pooled - pt.e_pooled;
            se[k] = ef_fit_paired_se(a, b, R, ref, 5000u + (unsigned long)k);
        }
        assert_true(isfinite(se[k]) && se[k] > 0);
    }
    gsl_rng_free(g);
    double spread = gsl_stats_sd(est, 1, SETS), mean_se = gsl_stats_mean(se, 1, SETS);
    print_message("%s: mean bootstrap s.e. %.5f, Monte-Carlo spread %.5f, ratio %.3f\n",
                  paired ? "paired difference" : "pooled error", mean_se, spread, mean_se / spread);
    assert_true(mean_se / spread > 0.7 && mean_se / spread < 1.3);
}

static void pooled_error_standard_error_matches_the_spread_of_multinomial_replicas(void **state)
{
    (void)state;
    bootstrap_matches_spread(0);
}

/* Two points whose replicas share most of their samples (as runs on one
 * seed share their early trajectory): the paired s.e. of the difference
 * must follow the difference's own spread, far below what independent
 * points would give. */
static void paired_standard_error_matches_the_spread_of_the_difference(void **state)
{
    (void)state;
    bootstrap_matches_spread(1);
}

/* ---- the refinement's standard errors ------------------------------------ */

/* A 7 x 7 grid (gammabar 0.3 .. 0.9, B 0.2 .. 0.8, steps 0.1) whose
 * histograms are the quadratic family above in index offsets from the
 * centre (scaled by 1/3, so the whole grid keeps them positive), replicas
 * with multinomial noise, a reference from an off-grid truth with the noise
 * of K runs: the refined estimate's reported s.e. must match the spread of
 * the refined estimates over many independent data sets, within 0.8 to
 * 1.6 of it (tests/cli_long.sh applies 0.6 to 1.6 to the simulated fit,
 * whose spread 24 fits know only to 15 %).  The bootstrap of the whole
 * estimator reads somewhat high here (a resample adds its own noise to the grid search's: 1.36 for gammabar and 1.18 for
 * B against an 8-run reference, 1.08 and 1.12 against a 1-run one, on these
 * seeds); with SETS_R sets the spread is known to 1/sqrt(2 SETS_R) = 5 %, so
 * 1.36 stays 3.6 of the spread's standard errors inside the band and 1.08
 * stays 5 of them above 0.8 (a false failure about 2e-4 in all).  Pooling
 * one replica reads 2.3 times the spread; leaving the reference's noise
 * out, or keeping the data's block, 0.64 and 0.57 against the 1-run
 * reference. */
enum { NG = 7, NB = 7, SETS_R = 200, NRUN = 600 };

/* kref: the reference's data volume in runs (its noise: kref runs' worth) */
static void synthetic_fit(gsl_rng *g, const double *truth, int kref, double *gb_hat, double *gb_se, double *B_hat,
                          double *B_se)
{
    static ef_fit_run out[NG * NB * R];
    double gb[NG], B[NB], p[EF_NBINS];
    for (int i = 0; i < NG; i++) gb[i] = 0.3 + 0.1 * i;
    for (int j = 0; j < NB; j++) B[j] = 0.2 + 0.1 * j;
    for (int i = 0; i < NG; i++)
        for (int j = 0; j < NB; j++) {
            family((i - 3) / 3.0, (j - 3) / 3.0, 1, p);
            for (int r = 0; r < R; r++) replica(g, NULL, p, NRUN, &out[(i * NB + j) * R + r]);
        }
    ef_reference ref = { .sigma = NAN, .runs = kref };
    unsigned n[EF_NBINS];
    family(truth[0] / 3.0, truth[1] / 3.0, 1, p);
    gsl_ran_multinomial(g, EF_NBINS, (unsigned)(kref * NRUN), p, n);
    double tot = kref * NRUN;
    for (int b = 0; b < EF_NBINS; b++) ref.freq[b] = n[b] / tot;
    ef_fit_result res = { .ng = NG, .nb = NB };
    ef_fit_point pts[NG * NB];
    memset(pts, 0, sizeof pts);
    res.p = pts;
    for (int k = 0; k < NG * NB; k++) pts[k].gammabar = gb[k / NB], pts[k].B = B[k % NB];
    ef_fit_summarise(&res, out, R, &ref);
    assert_true(res.best >= 0);
    ef_fit_refine(&res, out, R, ref.freq, gb, B, kref);
    assert_true(res.refined);
    *gb_hat = res.gb_hat, *gb_se = res.gb_se, *B_hat = res.B_hat, *B_se = res.B_se;
}

static void refined_se_against_spread(int kref, unsigned long seed)
{
    const double truth[2] = { 0.4, -0.3 }; /* grid offsets: gammabar 0.64, B 0.47 */
    double g[SETS_R], gs[SETS_R], b[SETS_R], bs[SETS_R];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, seed);
    for (int k = 0; k < SETS_R; k++) synthetic_fit(r, truth, kref, &g[k], &gs[k], &b[k], &bs[k]);
    gsl_rng_free(r);
    double rg = gsl_stats_mean(gs, 1, SETS_R) / gsl_stats_sd(g, 1, SETS_R);
    double rb = gsl_stats_mean(bs, 1, SETS_R) / gsl_stats_sd(b, 1, SETS_R);
    print_message("reference of %d runs: gammabar mean %.4f (truth 0.64), s.e. %.4f, spread %.4f, ratio %.3f\n",
                  kref, gsl_stats_mean(g, 1, SETS_R), gsl_stats_mean(gs, 1, SETS_R), gsl_stats_sd(g, 1, SETS_R), rg);
    print_message("reference of %d runs: B        mean %.4f (truth 0.47), s.e. %.4f, spread %.4f, ratio %.3f\n",
                  kref, gsl_stats_mean(b, 1, SETS_R), gsl_stats_mean(bs, 1, SETS_R), gsl_stats_sd(b, 1, SETS_R), rb);
    assert_true(rg > 0.8 && rg < 1.6);
    assert_true(rb > 0.8 && rb < 1.6);
}

/* A reference as noisy as the replicas pooled (8 runs), and one whose noise
 * dominates (1 run): leaving the reference's noise out of the bootstrap
 * shows in the second, where it is most of the spread. */
static void refined_standard_errors_match_the_spread_of_refined_estimates(void **state)
{
    (void)state;
    refined_se_against_spread(8, 1618);
    refined_se_against_spread(1, 2719);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(surrogate_finds_the_off_grid_minimum_of_a_quadratic_family_on_a_3x3_block),
        cmocka_unit_test(surrogate_finds_the_minimum_of_a_linear_in_w_family_on_a_3x2_edge_block),
        cmocka_unit_test(surrogate_finds_the_minimum_along_a_single_axis),
        cmocka_unit_test(surrogate_minimum_beyond_the_block_stays_on_its_edge),
        cmocka_unit_test(pooled_error_standard_error_matches_the_spread_of_multinomial_replicas),
        cmocka_unit_test(paired_standard_error_matches_the_spread_of_the_difference),
        cmocka_unit_test(refined_standard_errors_match_the_spread_of_refined_estimates),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
