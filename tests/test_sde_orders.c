/* Strong and weak orders of the stochastic kinds, measured on Brownian
 * paths shared across step sizes (verify/ef_verify_sde.c). */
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
        assert_true(ef_verify_strong_ok(&c));
    }
}

/* Orders within tolerances that 8000 coupled paths support (ef_verify.h). */
static void weak_orders_lie_1_strang_2_baoab_2_em_1(void **state)
{
    (void)state;
    for (int k = 0; k < 4; k++) {
        ef_verify_weak_result w;
        ef_err err = { 0 };
        assert_int_equal(ef_verify_weak(kinds[k], 8000, &w, &err), 0);
        print_message("%s: weak order %.3f +- %.3f\n", kinds[k], w.c.slope, w.c.slope_se);
        assert_true(ef_verify_weak_ok(kinds[k], &w));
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
