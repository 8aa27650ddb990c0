/* The fit's refinement on exact answers: histograms that are exactly
 * quadratic (or linear) in the grid offsets (u, w), and a reference taken
 * from the same family at a known off-grid point, so that e has its
 * minimum, 0, there.  The surrogate must find it from the grid points. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "ef_fit.h"
#include "ef_observe.h"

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(surrogate_finds_the_off_grid_minimum_of_a_quadratic_family_on_a_3x3_block),
        cmocka_unit_test(surrogate_finds_the_minimum_of_a_linear_in_w_family_on_a_3x2_edge_block),
        cmocka_unit_test(surrogate_finds_the_minimum_along_a_single_axis),
        cmocka_unit_test(surrogate_minimum_beyond_the_block_stays_on_its_edge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
