/* Physics against exact answers: the potential's derivatives, Jeffery
 * orbits, inertial rotation, translation, conservation, Perrin limits.
 * Each test calls the same study that `ellipflow verify` prints. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ef_potential.h"
#include "ef_verify.h"

static void potential_derivatives_match_central_differences_at_order_2(void **state)
{
    (void)state;
    ef_conv f, t;
    double sym, outside;
    assert_int_equal(ef_verify_potential(&f, &t, &sym, &outside), 0);
    assert_true(fabs(f.slope - 2.0) < 0.1);
    assert_true(fabs(t.slope - 2.0) < 0.1);
    assert_true(f.err[f.n - 1] < 1e-3 && t.err[t.n - 1] < 1e-3);
}

static void pair_is_symmetric_and_forces_equal_and_opposite(void **state)
{
    (void)state;
    ef_conv f, t;
    double sym, outside;
    ef_verify_potential(&f, &t, &sym, &outside);
    assert_true(sym < 1e-13);
}

static void potential_is_exactly_zero_outside_the_support(void **state)
{
    (void)state;
    ef_conv f, t;
    double sym, outside;
    ef_verify_potential(&f, &t, &sym, &outside);
    assert_true(outside == 0.0);
    /* and just beyond q = 1 along the long axis: |D| = sqrt(2) l */
    ef_bp_shape s = ef_bp_shape_make(0.49, 0.25);
    ef_pair p;
    assert_int_equal(ef_bp_pair(&s, 1.0, sqrt(2.0) * 0.49 * (1 + 1e-12), 0, 1, 0, 1, 0, &p), 0);
    assert_int_equal(ef_bp_pair(&s, 1.0, sqrt(2.0) * 0.49 * (1 - 1e-3), 0, 1, 0, 1, 0, &p), 1);
}

static void jeffery_orbit_matches_exact_angle_and_period(void **state)
{
    (void)state;
    double e, T, TJ;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_jeffery(1.3, 1.96, 3.0, 1e-10, &e, &T, &TJ, &err), 0);
    assert_true(e < 1e-7);
    assert_true(fabs(T - TJ) / TJ < 1e-7);
}

static void inertial_period_approaches_jeffery_as_gammabar_squared(void **state)
{
    (void)state;
    const double gb[4] = { 8, 16, 32, 64 };
    double T[4], Tp[4], TJ;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_inertial(1.3, 1.96, gb, 4, T, Tp, &TJ, &err), 0);
    const double c2 = 2 * M_PI * (1.3 / (1.96 * 1.96 + 1)) * 0.96 * 0.96;
    for (int k = 0; k < 4; k++) {
        /* the correction term is right to O(gammabar^-2) relative */
        double rel = fabs((TJ - T[k]) * gb[k] * gb[k] - c2) / c2;
        assert_true(rel < 2.0 / (gb[k] * gb[k]) * 10);
    }
    ef_conv c = { .n = 4 };
    for (int k = 0; k < 4; k++) c.h[k] = 1 / gb[k], c.err[k] = fabs(T[k] - Tp[k]);
    ef_conv_fit(&c);
    assert_true(fabs(c.slope - 4.0) < 0.4);
}

static void translation_matches_exact_solutions_in_uniform_and_shear_flow(void **state)
{
    (void)state;
    const char *kinds[3] = { "erk", "cvode-bdf", "cvode-adams" };
    for (int k = 0; k < 3; k++) {
        double eu, es;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_translation(kinds[k], 1e-9, &eu, &es, &err), 0);
        assert_true(eu < 1e-6);
        assert_true(es < 1e-6);
    }
}

static void energy_drift_falls_at_the_integrator_order(void **state)
{
    (void)state;
    const char *tables[4] = { "ARKODE_HEUN_EULER_2_1_2", "ARKODE_BOGACKI_SHAMPINE_4_2_3",
                              "ARKODE_ZONNEVELD_5_3_4", "ARKODE_DORMAND_PRINCE_7_4_5" };
    for (int k = 0; k < 4; k++) {
        ef_conv c;
        int q;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_energy(tables[k], &c, &q, &err), 0);
        print_message("%s: energy drift order %.3f (table %d)\n", tables[k], c.slope, q);
        assert_true(fabs(c.slope - q) < 0.3);
    }
}

static void momentum_exact_and_angular_momentum_conserved_without_walls(void **state)
{
    (void)state;
    double dp, dL, dE;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_momentum(&dp, &dL, &dE, &err), 0);
    assert_true(dp < 1e-12); /* a linear invariant: exact for any RK */
    assert_true(dL < 1e-7);
    assert_true(dE < 1e-7);
}

static void perrin_coefficients_reach_the_sphere_limits(void **state)
{
    (void)state;
    const double delta[4] = { 1e-1, 1e-2, 1e-3, 1e-4 };
    double rel[4][4];
    ef_verify_perrin(delta, 4, rel);
    for (int c = 0; c < 4; c++) {
        for (int k = 1; k < 4; k++) {
            /* first order in 1 - D/L: ten times closer per decade */
            double ratio = rel[k - 1][c] / rel[k][c];
            assert_true(ratio > 8 && ratio < 12);
        }
        assert_true(rel[3][c] < 1e-3);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(potential_derivatives_match_central_differences_at_order_2),
        cmocka_unit_test(pair_is_symmetric_and_forces_equal_and_opposite),
        cmocka_unit_test(potential_is_exactly_zero_outside_the_support),
        cmocka_unit_test(jeffery_orbit_matches_exact_angle_and_period),
        cmocka_unit_test(inertial_period_approaches_jeffery_as_gammabar_squared),
        cmocka_unit_test(translation_matches_exact_solutions_in_uniform_and_shear_flow),
        cmocka_unit_test(energy_drift_falls_at_the_integrator_order),
        cmocka_unit_test(momentum_exact_and_angular_momentum_conserved_without_walls),
        cmocka_unit_test(perrin_coefficients_reach_the_sphere_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
