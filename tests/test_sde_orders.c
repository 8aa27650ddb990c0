/* Strong and weak orders of the stochastic kinds, measured on Brownian
 * paths shared across step sizes (src/ef_verify_sde.c). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "ef_verify.h"

static const char *const kinds[4] = { "lie", "strang", "baoab", "em" };

static void strong_order_is_one_for_additive_noise(void **state)
{
    (void)state;
    for (int k = 0; k < 4; k++) {
        ef_conv c;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_strong(kinds[k], &c, &err), 0);
        print_message("%s: strong order %.3f +- %.3f\n", kinds[k], c.slope, c.slope_se);
        assert_true(fabs(c.slope - 1.0) < 0.2);
        /* and the errors really fall: 16 times smaller over 16 times finer */
        assert_true(c.err[c.n - 1] < c.err[0] / 8);
    }
}

/* Orders within tolerances that 8000 coupled paths support: the slopes'
 * statistical errors are 0.01-0.12 (docs/stochastic.md). */
static void weak_orders_lie_1_strang_2_baoab_2_em_1(void **state)
{
    (void)state;
    const double want[4] = { 1, 2, 2, 1 }, tol[4] = { 0.25, 0.3, 0.5, 0.25 };
    for (int k = 0; k < 4; k++) {
        ef_weak w;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_weak(kinds[k], 8000, &w, &err), 0);
        print_message("%s: weak order %.3f +- %.3f\n", kinds[k], w.c.slope, w.c.slope_se);
        assert_true(fabs(w.c.slope - want[k]) < tol[k]);
        /* the fine reference itself agrees with the exact moments */
        assert_true(fabs(w.ref - w.exact) < 4 * w.ref_se);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(strong_order_is_one_for_additive_noise),
        cmocka_unit_test(weak_orders_lie_1_strang_2_baoab_2_em_1),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
