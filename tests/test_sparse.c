/* The sparse LU (solvers/ef_sparse, UMFPACK): a nonsymmetric tridiagonal
 * system with a known solution solved to rounding, duplicates in the
 * triplets added, a refactorisation with new values solving the new
 * system, a singular matrix refused with UMFPACK's status named, and the
 * memory check's estimate close above the peak on a 3D mesh. */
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

/* The memory check's estimate, on a 3D mesh like the kinetic grid's (x,
 * y, and a periodic angle; a nonsymmetric 7-point operator, as upwind
 * drift and diffusion give): no less than the factorisation's peak (an
 * estimate below it could let Linux kill the process), and no more than 3
 * times it.  UMFPACK's own bound was 13 to 16 times the peak on the
 * channel's grids and refused the 0.1 cm one (docs/kinetic.md). */
static void the_memory_estimate_covers_the_peak_within_a_factor_3_on_a_3d_mesh(void **state)
{
    (void)state;
    enum { NX = 48, NY = 24, NT = 18, M = NX * NY * NT };
    int64_t *row = malloc(7 * M * sizeof *row), *col = malloc(7 * M * sizeof *col);
    double *val = malloc(7 * M * sizeof *val);
    assert_true(row && col && val);
    size_t e = 0;
    for (int i = 0; i < NX; i++)
        for (int j = 0; j < NY; j++)
            for (int k = 0; k < NT; k++) {
                const int64_t c = ((int64_t)i * NY + j) * NT + k;
                const int64_t nb[6] = { i > 0 ? c - NY * NT : -1, i + 1 < NX ? c + NY * NT : -1, j > 0 ? c - NT : -1,
                                        j + 1 < NY ? c + NT : -1, c - k + (k + NT - 1) % NT, c - k + (k + 1) % NT };
                double diag = 1;
                for (int d = 0; d < 6; d++) {
                    if (nb[d] < 0) continue;
                    const double w = 1.0 + 0.5 * (d % 2) + 0.1 * sin((double)c); /* upwind-like: one side heavier */
                    row[e] = c, col[e] = nb[d], val[e++] = -w, diag += w;
                }
                row[e] = c, col[e] = c, val[e++] = diag;
            }
    ef_err err = { 0 };
    ef_sparse_lu *lu = ef_sparse_lu_create(M, e, row, col, val, &err);
    assert_non_null(lu);
    const ef_sparse_info in = ef_sparse_lu_info(lu);
    print_message("%d unknowns: estimated %.1f MB, peak %.1f MB, factors %.1f MB (%s)\n", M, in.need_bytes / 1048576,
                  in.peak_bytes / 1048576, in.factor_bytes / 1048576, ef_sparse_ordering_name(in.ordering));
    assert_true(in.peak_bytes > 0 && in.need_bytes >= in.peak_bytes && in.need_bytes <= 3 * in.peak_bytes);
    ef_sparse_lu_free(lu);
    free(row), free(col), free(val);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_nonsymmetric_system_is_solved_to_rounding_and_refactored_with_new_values),
        cmocka_unit_test(a_singular_matrix_is_refused_with_the_status_named),
        cmocka_unit_test(the_memory_estimate_covers_the_peak_within_a_factor_3_on_a_3d_mesh),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
