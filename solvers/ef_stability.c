/* ef_stability — the stability limits of the fixed-step kinds, from
 * theory: see ef_solver.h (ef_solver_stability). */
#include <math.h>
#include <string.h>

#include "ef_solver.h"

/* last, and without its I: ef_model's moment of inertia is I */
#include <complex.h>
#undef I

/* R(z) of an explicit table: stage values k_i = 1 + z sum_{j<i} A_ij k_j,
 * R = 1 + z sum_i b_i k_i (the solution of (I - z A) k = 1 by forward
 * substitution, A being strictly lower triangular). */
static double complex stability_R(const double *A, const double *b, int s, double complex z)
{
    double complex k[EF_ERK_MAX_STAGES], R = 1;
    for (int i = 0; i < s; i++) {
        double complex sum = 0;
        for (int j = 0; j < i; j++) sum += A[i * s + j] * k[j];
        k[i] = 1 + z * sum;
        R += z * b[i] * k[i];
    }
    return R;
}

/* Why |R| <= 1 + EF_STABILITY_GROWTH and not |R| <= 1 (ef_solver.h): below
 * 1e-8 a step, where |R| - 1 is of the order of rounding or of an
 * oscillator's anharmonic wobble, neither theory nor a run can tell growth
 * from decay, and a limit where |R| - 1 rises slowly (as y^6 for tables
 * whose strict imaginary interval is 0.01 or less) moved by per cents with
 * the tolerance (at 2.5e-10 the runs read 2.7 % above the theory for four
 * tables).  Heun-Euler: |R(iy)| - 1 = y^4/8 reaches 1e-8 at y = 0.017,
 * below EF_STABILITY_FIRST: no interval. */

/* The first t in (0, tmax] where |R(t dir)| exceeds 1 + EF_STABILITY_GROWTH
 * (dir = -1 or i), scanned at dt from EF_STABILITY_FIRST and bisected to
 * 1e-13; 0 if the scan's first point is already unstable, INFINITY if none
 * up to tmax. */
static double first_crossing(const double *A, const double *b, int s, double complex dir, double dt, double tmax)
{
    double good = 0;
    for (double t = EF_STABILITY_FIRST; t <= tmax; t += dt) {
        double complex R = stability_R(A, b, s, t * dir);
        if (creal(R * conj(R)) <= (1 + EF_STABILITY_GROWTH) * (1 + EF_STABILITY_GROWTH)) {
            good = t;
            continue;
        }
        if (good == 0) return 0;
        double lo = good, hi = t;
        while (hi - lo > 1e-13) {
            double mid = 0.5 * (lo + hi);
            R = stability_R(A, b, s, mid * dir);
            if (creal(R * conj(R)) <= (1 + EF_STABILITY_GROWTH) * (1 + EF_STABILITY_GROWTH)) lo = mid;
            else hi = mid;
        }
        return lo;
    }
    return INFINITY;
}

static void table_limits(const char *table, double *real, double *imag)
{
    double A[EF_ERK_MAX_STAGES * EF_ERK_MAX_STAGES], b[EF_ERK_MAX_STAGES], c[EF_ERK_MAX_STAGES];
    int s = ef_solver_erk_table_coeffs(table, A, b, c);
    *real = s ? first_crossing(A, b, s, -1, 1e-3, 100) : NAN;
    *imag = s ? first_crossing(A, b, s, _Complex_I, 1e-3, 100) : NAN;
}

int ef_solver_stability(const char *kind, const char *table, double *real, double *imag)
{
    *real = *imag = NAN;
    if (!kind) return 0;
    if (!strcmp(kind, "erk") || !strcmp(kind, "lie") || !strcmp(kind, "strang")) table_limits(table, real, imag);
    else if (!strcmp(kind, "baoab")) *real = INFINITY, *imag = 2; /* exact O step; velocity Verlet */
    else if (!strcmp(kind, "em")) *real = 2, *imag = 0;           /* forward Euler */
    return !isnan(*real);
}
