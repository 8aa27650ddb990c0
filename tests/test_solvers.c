/* Integrators: every ERK table at its order on an exact nonlinear problem
 * that tells the third-order tables apart; CVODE's
 * error falls with its tolerance; named tables and kinds are checked. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "ef_solver.h"
#include "ef_verify.h"
#include "ef_verify_order.h"
#include "ef_verify_stability.h"

static void every_erk_table_converges_at_its_order_on_a_linear_and_a_nonlinear_exact_problem(void **state)
{
    (void)state;
    for (int i = 0; ef_solver_erk_table_name(i); i++) {
        ef_conv c;
        int q;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_erk_order(ef_solver_erk_table_name(i), &c, &q, &err), 0);
        ef_conv cn;
        assert_int_equal(ef_verify_erk_order_nonlinear(ef_solver_erk_table_name(i), &cn, &q, &err), 0);
        print_message("%s: shear %.3f, nonlinear %.3f, table %d\n", ef_solver_erk_table_name(i), c.slope, cn.slope, q);
        assert_true(ef_verify_order_ok(&c, q));
        assert_true(ef_verify_order_at_least_ok(&cn, q));
    }
}

static void the_order_problem_tells_knoth_wolke_from_bogacki_shampine_where_a_linear_one_cannot(void **state)
{
    (void)state;
    double kw, bs, kwl, bsl;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_order_separation(1.0 / 1024, &kw, &bs, &kwl, &bsl, &err), 0);
    print_message("nonlinear: KW %.4e, BS %.4e (ratio %.3f); linear: ratio %.6f\n", kw, bs, kw / bs, kwl / bsl);
    assert_true(ef_verify_order_separation_ok(kw, bs));
    assert_true(fabs(kwl / bsl - 1) < 1e-3); /* why the linear problem was the wrong one */
}

static void cvode_error_falls_with_tolerance(void **state)
{
    (void)state;
    const char *kinds[2] = { "cvode-bdf", "cvode-adams" };
    for (int k = 0; k < 2; k++) {
        ef_conv c;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_cvode_tol(kinds[k], &c, &err), 0);
        print_message("%s: error against rtol, slope %.3f\n", kinds[k], c.slope);
        assert_true(ef_verify_cvode_ok(&c));
    }
}

static void unknown_tables_and_kinds_are_refused(void **state)
{
    (void)state;
    int q, p, s;
    assert_int_equal(ef_solver_erk_table_info("ARKODE_NO_SUCH_TABLE", &q, &p, &s), 0);
    assert_int_equal(ef_solver_erk_table_info("ARKODE_DORMAND_PRINCE_7_4_5", &q, &p, &s), 1);
    assert_int_equal(q, 5);
    assert_int_equal(ef_solver_kind_info("rk4", NULL, NULL), 0);
    assert_int_equal(ef_solver_kind_info("cvode-bdf", NULL, NULL), 1);
}

/* Every ERK table and stochastic kind: the stability limits measured on the
 * model (omega's relaxation at gammabar = 100; a particle held between the
 * walls of a narrow box) within 1 % of the stability polynomial's, and none
 * where the theory has none (Heun-Euler and Euler-Maruyama on the imaginary
 * axis; baoab's exact O step has no real limit).  Deterministic: no
 * statistics. */
static void every_integrator_is_stable_exactly_up_to_its_theoretical_limits(void **state)
{
    (void)state;
    const char *names[EF_ERK_MAX_STAGES + 8] = { "lie", "strang", "baoab", "em" };
    int n = 4;
    for (int i = 0; ef_solver_erk_table_name(i); i++) names[n++] = ef_solver_erk_table_name(i);
    for (int k = 0; k < n; k++) {
        const char *name = names[k];
        ef_stability st;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_stability(name, &st, &err), 0);
        print_message("%-30s real %.6f / %.6f, imaginary %.6f / %.6f\n", name, st.real_theory, st.real_measured,
                      st.imag_theory, st.imag_measured);
        assert_true(ef_verify_stability_ok(&st));
        if (!strcmp(name, "ARKODE_HEUN_EULER_2_1_2") || !strcmp(name, "em"))
            assert_true(st.imag_theory == 0 && st.imag_measured == 0);
        if (!strcmp(name, "baoab")) assert_true(isinf(st.real_theory) && isinf(st.real_measured));
    }
}

/* Toward the overdamped limit (gammabar 1e2 .. 1e5): BDF's steps do not
 * grow, Dormand-Prince's do (its stability limit), and theta tends to
 * Jeffery's orbit, the limit rotation = jeffery integrates. */
static void bdf_steps_stay_flat_towards_the_overdamped_limit_and_erk_steps_grow(void **state)
{
    (void)state;
    long bdf[4], erk[4], rhs;
    double d[4], de;
    for (int k = 0; k < 4; k++) {
        ef_err err = { 0 };
        double gb = pow(10.0, 2 + k);
        assert_int_equal(ef_verify_stiffness("cvode-bdf", gb, &bdf[k], &rhs, &d[k], &err), 0);
        assert_int_equal(ef_verify_stiffness("erk", gb, &erk[k], &rhs, &de, &err), 0);
        print_message("gammabar %g: bdf %ld steps, erk %ld steps, |dtheta| %.3e\n", gb, bdf[k], erk[k], d[k]);
    }
    assert_true(ef_verify_stiffness_ok(bdf, erk, d, 4));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_erk_table_converges_at_its_order_on_a_linear_and_a_nonlinear_exact_problem),
        cmocka_unit_test(the_order_problem_tells_knoth_wolke_from_bogacki_shampine_where_a_linear_one_cannot),
        cmocka_unit_test(cvode_error_falls_with_tolerance),
        cmocka_unit_test(unknown_tables_and_kinds_are_refused),
        cmocka_unit_test(every_integrator_is_stable_exactly_up_to_its_theoretical_limits),
        cmocka_unit_test(bdf_steps_stay_flat_towards_the_overdamped_limit_and_erk_steps_grow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
