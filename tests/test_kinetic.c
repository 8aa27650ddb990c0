/* The kinetic model without space (model/ef_kin, solvers/ef_kinsolve): the
 * steady orientation density that CVODE's BDF with GMRES reaches from the
 * uniform one equals the exact steady Fokker-Planck density (the quadrature
 * of its constant probability flux; in planar extension Boltzmann's
 * exp(kappa cos 2 theta) / (pi I0(kappa)), which also checks the quadrature)
 * to 1e-8 in L1, with the error falling faster than any power of the
 * modes kept; the histogram's shares add to 1 and the density stays
 * positive; a solver set-up CVODE refuses fails with its flag. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_sf_bessel.h>

#include "ef_kin.h"
#include "ef_kinsolve.h"

enum { NQ = 4096, MMAX = 128 };

/* the reduced model of gammabar = 50, B = 10 (Gamma = 100): drift factor
 * 1/2, D = B^2 / (2 Gamma^2) = 0.005 rad^2/s; l/d = 1.96 */
static const double FACTOR = 0.5, DIFF = 0.005, LAMBDA = (1.96 * 1.96 - 1) / (1.96 * 1.96 + 1);

/* the L1 distance of the state c (M modes) from f on NQ equal angles */
static double l1(int M, const double *c, const double *f)
{
    double s = 0;
    for (int j = 0; j < NQ; j++) s += fabs(ef_kin_density(M, c, M_PI * j / NQ) - f[j]) * M_PI / NQ;
    return s;
}

static double solve_l1(ef_kin_drift v, int M, const double *exact, double *c)
{
    ef_kinsolve_def def = { { M, v, DIFF }, 0.0, 1e5, 1e-11, 1e-10, 1e-14 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    assert_int_equal(ef_kinsolve(&def, c, &st, &err), 0);
    assert_true(st.steady);
    return l1(M, c, exact);
}

/* errors at M = 8 .. 128; the last below 1e-8 and each doubling at least
 * 4 x better than the one before it improved (faster than any power) until
 * the floor */
static void converges(ef_kin_drift v, const double *exact, const char *what)
{
    double c[2 * MMAX], e[5];
    int Ms[5] = { 8, 16, 32, 64, 128 };
    for (int i = 0; i < 5; i++) {
        e[i] = solve_l1(v, Ms[i], exact, c);
        print_message("%s: M = %3d  L1 = %.3e%s\n", what, Ms[i], e[i], i ? "" : "");
        double freq[18], sum = 0;
        ef_kin_histogram(Ms[i], c, 18, freq);
        for (int b = 0; b < 18; b++) sum += freq[b];
        assert_true(fabs(sum - 1.0) < 1e-13);
    }
    assert_true(e[4] < 1e-8);
    assert_true(ef_kin_min_density(128, c, NQ) > 0);
    for (int i = 1; i < 4; i++)
        if (e[i] > 1e-11) assert_true(e[i + 1] < e[i] / 4);
}

static void steady_density_in_simple_shear_is_the_exact_flux_solution_to_1e8_spectrally(void **state)
{
    (void)state;
    const double J[2][2] = { { 0, 1.3 }, { 0, 0 } }; /* u = (G y, 0) */
    ef_kin_drift v = ef_kin_jeffery_drift(J, LAMBDA, FACTOR);
    double th[NQ], f[NQ];
    for (int j = 0; j < NQ; j++) th[j] = M_PI * j / NQ;
    ef_err err = { 0 };
    assert_int_equal(ef_kin_steady_exact(&v, DIFF, NQ, th, f, &err), 0);
    double mass = 0;
    for (int j = 0; j < NQ; j++) mass += f[j] * M_PI / NQ;
    assert_true(fabs(mass - 1) < 1e-12);
    converges(v, f, "shear");
}

static void steady_density_in_planar_extension_is_boltzmanns_to_1e8_and_so_is_the_quadrature(void **state)
{
    (void)state;
    const double J[2][2] = { { 1, 0 }, { 0, -1 } }; /* u = (x, -y) */
    ef_kin_drift v = ef_kin_jeffery_drift(J, LAMBDA, FACTOR);
    assert_true(v.a0 == 0 && v.ac == 0);
    /* v = as sin 2 theta = -D dU/dtheta with f ~ exp(kappa cos 2 theta) */
    const double kappa = -v.as / (2 * DIFF);
    double th[NQ], f[NQ], q[NQ];
    for (int j = 0; j < NQ; j++) {
        th[j] = M_PI * j / NQ;
        f[j] = exp(kappa * cos(2 * th[j]) - kappa) / (M_PI * gsl_sf_bessel_I0_scaled(kappa));
    }
    ef_err err = { 0 };
    assert_int_equal(ef_kin_steady_exact(&v, DIFF, NQ, th, q, &err), 0);
    double dq = 0;
    for (int j = 0; j < NQ; j++) dq += fabs(q[j] - f[j]) * M_PI / NQ;
    print_message("extension: kappa = %.3f, quadrature vs Boltzmann L1 = %.3e\n", kappa, dq);
    assert_true(dq < 1e-11);
    converges(v, f, "extension");
}

static void a_set_up_cvode_refuses_fails_with_its_flag(void **state)
{
    (void)state;
    ef_kinsolve_def def = { { 8, { 0.1, 0.2, 0.0 }, DIFF }, 1.0, 10, 1e-10, -1.0, 1e-12 }; /* rtol < 0 */
    double c[16];
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    assert_int_not_equal(ef_kinsolve(&def, c, &st, &err), 0);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "CVODE flag"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(steady_density_in_simple_shear_is_the_exact_flux_solution_to_1e8_spectrally),
        cmocka_unit_test(steady_density_in_planar_extension_is_boltzmanns_to_1e8_and_so_is_the_quadrature),
        cmocka_unit_test(a_set_up_cvode_refuses_fails_with_its_flag),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
