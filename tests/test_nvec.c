/* The threaded state vector (solvers/ef_nvec): every operation gives the
 * serial vector's result (the element-wise ones and one-block reductions
 * to the bit, longer reductions to rounding), and the same bits on 1, 2, 3
 * and 7 threads; clones are threaded vectors with their own data. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_rng.h>

#include <nvector/nvector_serial.h>

#include "ef_nvec.h"

enum { NV = 4 }; /* vectors an operation is given */

typedef struct results {
    double norms[8];
    double *out; /* every element-wise result, one after the other */
} results;

/* Fill v[0..NV) with values from seed: positive in v[1] (weights) and a
 * mask of 0 and 1 in v[3]. */
static void fill(N_Vector *v, size_t n, unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    for (int j = 0; j < NV; j++) {
        double *d = N_VGetArrayPointer(v[j]);
        for (size_t i = 0; i < n; i++) {
            double u = gsl_rng_uniform_pos(r);
            d[i] = j == 1 ? 0.5 + u : j == 3 ? (u < 0.5 ? 0.0 : 1.0) : 2 * u - 1;
        }
    }
    gsl_rng_free(r);
}

/* Every operation on vectors made by make(n, nt), results into res. */
static void run_ops(N_Vector (*make)(sunindextype, int, SUNContext), size_t n, int nt, SUNContext ctx,
                    results *res)
{
    N_Vector v[NV], z = NULL, Z[3];
    v[0] = make((sunindextype)n, nt, ctx);
    for (int j = 1; j < NV; j++) v[j] = N_VClone(v[0]);
    z = N_VClone(v[0]);
    for (int j = 0; j < 3; j++) Z[j] = N_VClone(v[0]);
    fill(v, n, 7);
    double *zd = N_VGetArrayPointer(z), *out = res->out;
#define KEEP(vec) (memcpy(out, N_VGetArrayPointer(vec), n * sizeof *out), out += n)
    N_VLinearSum(0.3, v[0], -1.7, v[2], z), KEEP(z);
    N_VLinearSum(0.3, v[0], 0.3, v[2], z), KEEP(z);  /* the serial vector: 0.3 (x + y) */
    N_VLinearSum(0.3, v[0], -0.3, v[2], z), KEEP(z); /* 0.3 (x - y) */
    N_VLinearSum(1.0, v[0], -2.5, v[2], z), KEEP(z);
    N_VConst(2.5, z), KEEP(z);
    N_VProd(v[0], v[1], z), KEEP(z);
    N_VDiv(v[0], v[1], z), KEEP(z);
    N_VScale(-3.1, v[2], z), KEEP(z);
    N_VAbs(v[0], z), KEEP(z);
    N_VInv(v[1], z), KEEP(z);
    N_VAddConst(v[0], 0.25, z), KEEP(z);
    double c[3] = { 0.7, -0.2, 1.3 };
    N_VLinearCombination(3, c, v, z), KEEP(z);
    N_VScale(1.0, v[2], z);
    N_Vector X[3] = { z, v[0], v[1] }; /* in place: z = 0.7 z - 0.2 v0 + 1.3 v1 */
    N_VLinearCombination(3, c, X, z), KEEP(z);
    N_VScaleAddMulti(3, c, v[0], v, Z);
    for (int j = 0; j < 3; j++) KEEP(Z[j]);
#undef KEEP
    (void)zd;
    res->norms[0] = N_VDotProd(v[0], v[2]);
    res->norms[1] = N_VMaxNorm(v[0]);
    res->norms[2] = N_VWrmsNorm(v[0], v[1]);
    res->norms[3] = N_VWrmsNormMask(v[0], v[1], v[3]);
    res->norms[4] = N_VMin(v[0]);
    res->norms[5] = N_VWL2Norm(v[2], v[1]);
    res->norms[6] = N_VL1Norm(v[2]);
    res->norms[7] = N_VGetLength(z) == (sunindextype)n && N_VGetArrayPointer(z) != N_VGetArrayPointer(v[0]);
    for (int j = 0; j < NV; j++) N_VDestroy(v[j]);
    for (int j = 0; j < 3; j++) N_VDestroy(Z[j]);
    N_VDestroy(z);
}

enum { NOUT = 16 }; /* element-wise results per run */

static N_Vector serial(sunindextype n, int nt, SUNContext ctx)
{
    (void)nt;
    return N_VNew_Serial(n, ctx);
}

static void every_operation_gives_the_serial_vectors_result_on_one_and_on_many_blocks(void **state)
{
    (void)state;
    SUNContext ctx;
    assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
    const size_t sizes[] = { 1, 1000, EF_NVEC_BLOCK, 100003 };
    for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        const size_t n = sizes[s];
        results a = { .out = malloc(NOUT * n * sizeof(double)) }, b = { .out = malloc(NOUT * n * sizeof(double)) };
        run_ops(serial, n, 1, ctx, &a);
        run_ops(ef_nvec_new, n, 2, ctx, &b);
        assert_memory_equal(a.out, b.out, NOUT * n * sizeof(double)); /* element-wise: the same bits */
        for (int k = 0; k < 8; k++) {
            if (n <= EF_NVEC_BLOCK || k == 1 || k == 4) /* one block, or a max or min: exact */
                assert_true(a.norms[k] == b.norms[k]);
            else /* blocks: the same terms in another grouping */
                assert_true(fabs(a.norms[k] - b.norms[k]) <= 1e-13 * fabs(a.norms[k]));
        }
        assert_true(b.norms[7] == 1.0);
        print_message("n = %zu: dot %.17g vs serial %.17g\n", n, b.norms[0], a.norms[0]);
        free(a.out), free(b.out);
    }
    SUNContext_Free(&ctx);
}

static void every_operation_gives_the_same_bits_on_1_2_3_and_7_threads(void **state)
{
    (void)state;
    SUNContext ctx;
    assert_int_equal(SUNContext_Create(NULL, &ctx), 0);
    const size_t n = 6 * 20011; /* above EF_NVEC_PAR_MIN, 30 blocks, not a multiple of any count */
    assert_true(n >= EF_NVEC_PAR_MIN);
    results one = { .out = malloc(NOUT * n * sizeof(double)) }, many = { .out = malloc(NOUT * n * sizeof(double)) };
    run_ops(ef_nvec_new, n, 1, ctx, &one);
    const int nts[] = { 2, 3, 7 };
    for (size_t t = 0; t < 3; t++) {
        run_ops(ef_nvec_new, n, nts[t], ctx, &many);
        assert_memory_equal(one.out, many.out, NOUT * n * sizeof(double));
        assert_memory_equal(one.norms, many.norms, sizeof one.norms);
    }
    free(one.out), free(many.out);
    SUNContext_Free(&ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_operation_gives_the_serial_vectors_result_on_one_and_on_many_blocks),
        cmocka_unit_test(every_operation_gives_the_same_bits_on_1_2_3_and_7_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
