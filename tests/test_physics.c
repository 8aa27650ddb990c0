/* Physics against exact answers: the potential's derivatives, Jeffery
 * orbits, inertial rotation, translation, conservation, periodic domains, Perrin limits.
 * Each test calls the same study that `ellipflow verify` prints. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ef_verify.h"
#include "ef_verify_model.h"
#include "ef_verify_order.h"
#include "ef_verify_periodic.h"

static void potential_derivatives_match_central_differences_at_order_2_and_the_pair_is_symmetric(void **state)
{
    (void)state;
    ef_conv f, t;
    double sym, outside;
    assert_int_equal(ef_verify_potential(&f, &t, &sym, &outside), 0);
    print_message("force order %.3f, torque order %.3f\n", f.slope, t.slope);
    assert_true(ef_verify_potential_ok(&f, &t, sym, outside));
}

static void jeffery_orbit_matches_exact_angle_and_period(void **state)
{
    (void)state;
    double e, T, TJ;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_jeffery(1.3, 1.96, 3.0, 1e-10, &e, &T, &TJ, &err), 0);
    assert_true(ef_verify_jeffery_ok(e, T, TJ));
}

static void inertial_period_approaches_jeffery_as_gammabar_squared(void **state)
{
    (void)state;
    const double gb[4] = { 8, 16, 32, 64 };
    double T[4], Tp[4], TJ;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_inertial(1.3, 1.96, gb, 4, T, Tp, &TJ, &err), 0);
    double slope = NAN;
    int ok = ef_verify_inertial_ok(1.3, 1.96, gb, 4, T, Tp, TJ, &slope);
    print_message("remainder order %.3f\n", slope);
    assert_true(ok);
}

static void translation_matches_exact_solutions_in_uniform_and_shear_flow(void **state)
{
    (void)state;
    const char *kinds[3] = { "erk", "cvode-bdf", "cvode-adams" };
    for (int k = 0; k < 3; k++) {
        double eu, es;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_translation(kinds[k], 1e-9, &eu, &es, &err), 0);
        assert_true(ef_verify_translation_ok(eu, es));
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
        assert_true(ef_verify_order_ok(&c, q));
    }
}

static void momentum_exact_and_angular_momentum_conserved_without_walls(void **state)
{
    (void)state;
    double dp, dL, dE;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_momentum(&dp, &dL, &dE, &err), 0);
    assert_true(ef_verify_momentum_ok(dp, dL, dE));
}

static void periodic_pairs_meet_across_the_seam_as_inside_momentum_holds_and_jeffery_orbits_cross_unchanged(void **state)
{
    (void)state;
    double rel, dp, dE, te, xe;
    int cb, nc, ns, cc;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_periodic_pair(&rel, &err), 0);
    assert_int_equal(ef_verify_periodic_momentum(&dp, &dE, &cb, &nc, &ns, &err), 0);
    assert_int_equal(ef_verify_periodic_jeffery(&te, &xe, &cc, &err), 0);
    print_message("pair %.2e; momentum %.2e, energy %.2e, %d crossings, %d seam contacts; jeffery %.2e, x %.2e, "
                  "%d crossings\n", rel, dp, dE, cb, ns, te, xe, cc);
    assert_true(ef_verify_periodic_ok(rel, dp, dE, cb, ns, te, xe, cc));
}

static void perrin_coefficients_reach_the_sphere_limits(void **state)
{
    (void)state;
    const double delta[4] = { 1e-1, 1e-2, 1e-3, 1e-4 };
    double rel[4][4];
    ef_verify_perrin(delta, 4, rel);
    assert_true(ef_verify_perrin_ok(4, (const double (*)[4])rel));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(potential_derivatives_match_central_differences_at_order_2_and_the_pair_is_symmetric),
        cmocka_unit_test(jeffery_orbit_matches_exact_angle_and_period),
        cmocka_unit_test(inertial_period_approaches_jeffery_as_gammabar_squared),
        cmocka_unit_test(translation_matches_exact_solutions_in_uniform_and_shear_flow),
        cmocka_unit_test(energy_drift_falls_at_the_integrator_order),
        cmocka_unit_test(momentum_exact_and_angular_momentum_conserved_without_walls),
        cmocka_unit_test(periodic_pairs_meet_across_the_seam_as_inside_momentum_holds_and_jeffery_orbits_cross_unchanged),
        cmocka_unit_test(perrin_coefficients_reach_the_sphere_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
