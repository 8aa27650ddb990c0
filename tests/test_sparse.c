/* The sparse LU (solvers/ef_sparse, UMFPACK): a nonsymmetric tridiagonal
 * system with a known solution solved to rounding, duplicates in the
 * triplets added, a refactorisation with new values solving the new
 * system, and a singular matrix refused with UMFPACK's status named. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "ef_sparse.h"

enum { N = 2000 };

/* M = tridiag(-1 - a, 3, -1 + a), the diagonal given as two halves (a
 * duplicate entry per row); b = M x for x_i = sin(i) + 2 */
static size_t build(double a, double diag, int64_t *row, int64_t *col, double *val)
{
    size_t e = 0;
    for (int i = 0; i < N; i++) {
        for (int h = 0; h < 2; h++) row[e] = i, col[e] = i, val[e++] = 0.5 * diag;
        if (i > 0) row[e] = i, col[e] = i - 1, val[e++] = -1 - a;
        if (i + 1 < N) row[e] = i, col[e] = i + 1, val[e++] = -1 + a;
    }
    return e;
}

static double solve_error(const ef_sparse_lu *lu, double a, double diag)
{
    double x[N], b[N], y[N];
    for (int i = 0; i < N; i++) x[i] = sin(i) + 2;
    for (int i = 0; i < N; i++)
        b[i] = diag * x[i] + (i > 0 ? (-1 - a) * x[i - 1] : 0) + (i + 1 < N ? (-1 + a) * x[i + 1] : 0);
    ef_err err = { 0 };
    assert_int_equal(ef_sparse_lu_solve(lu, b, y, &err), 0);
    double e = 0;
    for (int i = 0; i < N; i++) e = fmax(e, fabs(y[i] - x[i]));
    return e;
}

static void a_nonsymmetric_system_is_solved_to_rounding_and_refactored_with_new_values(void **state)
{
    (void)state;
    static int64_t row[4 * N], col[4 * N];
    static double val[4 * N];
    const size_t nz = build(0.3, 3.0, row, col, val);
    ef_err err = { 0 };
    ef_sparse_lu *lu = ef_sparse_lu_create(N, nz, row, col, val, &err);
    assert_non_null(lu);
    const double e1 = solve_error(lu, 0.3, 3.0);
    build(-0.7, 2.5, row, col, val);
    assert_int_equal(ef_sparse_lu_refactor(lu, val, &err), 0);
    const double e2 = solve_error(lu, -0.7, 2.5);
    const ef_sparse_info in = ef_sparse_lu_info(lu);
    print_message("max error %.2e, refactored %.2e; factor %.0f bytes, rcond %.3f\n", e1, e2, in.factor_bytes, in.rcond);
    assert_true(e1 < 1e-13 && e2 < 1e-13);
    assert_true(in.factor_bytes > 0 && in.rcond > 0.01);
    ef_sparse_lu_free(lu);
}

/* the matrix of a conservative rate operator, columns adding to zero, is
 * singular: refused, the status named */
static void a_singular_matrix_is_refused_with_the_status_named(void **state)
{
    (void)state;
    static int64_t row[4 * N], col[4 * N];
    static double val[4 * N];
    size_t e = 0;
    for (int i = 0; i + 1 < N; i++) {
        row[e] = i, col[e] = i, val[e++] = -1.0;
        row[e] = i + 1, col[e] = i, val[e++] = 1.0;
    }
    row[e] = N - 1, col[e] = N - 1, val[e++] = 0.0;
    ef_err err = { 0 };
    ef_sparse_lu *lu = ef_sparse_lu_create(N, e, row, col, val, &err);
    print_message("%s\n", err.msg);
    assert_null(lu);
    assert_non_null(strstr(err.msg, "singular"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_nonsymmetric_system_is_solved_to_rounding_and_refactored_with_new_values),
        cmocka_unit_test(a_singular_matrix_is_refused_with_the_status_named),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
