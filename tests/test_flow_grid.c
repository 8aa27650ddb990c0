/* Gridded flow (kind = grid) against analytic fields written to temporary
 * grid files: ASCII VTK, big-endian binary VTK and text.  Linear fields
 * come back to rounding, the smooth vortex
 *   u = (-sin(pi x) cos(pi y), cos(pi x) sin(pi y))
 * converges at bicubic order (4 for u, 3 for grad u, measured over five
 * spacings), solids and the outside carry no flow, and a Jeffery orbit in
 * a sampled shear grid follows the analytic shear run.  The readers' own
 * tests (every malformed file refused) are in test_field_readers.c. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include <gsl/gsl_rng.h>
#include <gsl/gsl_spline2d.h>

#include "grid_files.h"

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_conv.h"
#include "ef_shape.h"
#include "ef_sim.h"
#include "ef_system.h"


/* ---- tests ----------------------------------------------------------- */

static void linear_shear_and_rotation_are_reproduced_to_rounding_by_every_reader(void **state)
{
    (void)state;
    for (int f = 0; f < 3; f++)
        for (kind k = SHEAR; k <= ROTATION; k++) {
            spec s = { k, 23, 17, -0.83, -0.61, 0.07, NULL, 0, 0 };
            ef_flow *flow = grid_of(&s, (format)f);
            assert_string_equal(ef_flow_kind(flow), "grid");
            double eu, eJ;
            /* the whole grid, edges included: a natural cubic spline is
             * exact for a linear function, so no boundary layer either */
            max_errors(flow, k, s.x0, node_x(&s, s.nx - 1), s.y0, node_y(&s, s.ny - 1), &eu, &eJ);
            print_message("%s %s: max |du| %.2e, max |dJ| %.2e\n", format_name[f],
                          k == SHEAR ? "shear" : "rotation", eu, eJ);
            assert_true(eu < 1e-13);
            assert_true(eJ < 1e-12);
            ef_flow_free(flow);
        }
}

/* The fused evaluation (one cell lookup, all six values from shared
 * Hermite weights) against GSL's own gsl_spline2d bicubic built on the same
 * samples: value and both derivatives of both components at 20,000 random
 * points of a vortex grid of 31 x 19 nodes and unequal spacings (0.083 and
 * 0.061), every cell, its edges and its last nodes included, agree to
 * 1e-12 of the field's scale. */
static void fused_evaluation_equals_gsl_spline2d_value_and_derivatives_to_1e12(void **state)
{
    (void)state;
    spec s = { VORTEX, 31, 19, -0.61, -0.47, 0.083, NULL, 0, 0.061 };
    ef_flow *flow = grid_of(&s, VTK_BINARY);
    double xa[31], ya[19], za[2][31 * 19];
    for (size_t i = 0; i < s.nx; i++) xa[i] = node_x(&s, i);
    for (size_t j = 0; j < s.ny; j++) ya[j] = node_y(&s, j);
    gsl_spline2d *sp[2];
    for (int k = 0; k < 2; k++) sp[k] = gsl_spline2d_alloc(gsl_interp2d_bicubic, s.nx, s.ny);
    for (size_t j = 0; j < s.ny; j++)
        for (size_t i = 0; i < s.nx; i++) {
            double u[2];
            int solid;
            node_u(&s, i, j, u, &solid);
            za[0][j * s.nx + i] = u[0], za[1][j * s.nx + i] = u[1];
        }
    for (int k = 0; k < 2; k++) gsl_spline2d_init(sp[k], xa, ya, za[k], s.nx, s.ny);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 20261215);
    double du = 0, dJ = 0;
    const double X = xa[s.nx - 1], Y = ya[s.ny - 1];
    for (int n = 0; n < 20000; n++) {
        double x = xa[0] + (X - xa[0]) * gsl_rng_uniform(r), y = ya[0] + (Y - ya[0]) * gsl_rng_uniform(r);
        if (n % 10 == 1) x = xa[gsl_rng_uniform_int(r, s.nx)]; /* on a node line */
        if (n % 10 == 2) y = ya[gsl_rng_uniform_int(r, s.ny)];
        if (n == 3) x = X, y = Y; /* the last node */
        ef_flow_sample f;
        ef_flow_eval(flow, x, y, &f);
        for (int k = 0; k < 2; k++) {
            du = fmax(du, fabs(f.u[k] - gsl_spline2d_eval(sp[k], x, y, NULL, NULL)));
            dJ = fmax(dJ, fabs(f.J[k][0] - gsl_spline2d_eval_deriv_x(sp[k], x, y, NULL, NULL)));
            dJ = fmax(dJ, fabs(f.J[k][1] - gsl_spline2d_eval_deriv_y(sp[k], x, y, NULL, NULL)));
        }
    }
    /* the vortex: |u| <= 1, |grad u| <= pi */
    print_message("fused vs gsl_spline2d: max |du| %.2e, max |dJ| %.2e\n", du, dJ);
    assert_true(du < 1e-12);
    assert_true(dJ < 1e-12 * M_PI);
    gsl_rng_free(r);
    for (int k = 0; k < 2; k++) gsl_spline2d_free(sp[k]);
    ef_flow_free(flow);
}

/* The vortex on grids covering [-0.61, 1.67]^2, errors measured on
 * [0.13, 0.91]^2: at least 0.7 from the edges, where the natural end
 * condition of GSL's cubic splines (f'' = 0, which the field does not
 * satisfy) leaves an O(h^2) error that decays by 2 - sqrt(3) a node. */
static void bicubic_error_falls_at_order_4_for_u_and_3_for_grad_u(void **state)
{
    (void)state;
    const double h[5] = { 0.13, 0.09, 0.07, 0.05, 0.035 };
    for (int f = 0; f < 3; f++) {
        ef_conv cu = { .n = 5 }, cJ = { .n = 5 };
        for (int k = 0; k < 5; k++) {
            size_t n = (size_t)ceil((1.67 + 0.61) / h[k]) + 1;
            spec s = { VORTEX, n, n, -0.61, -0.61, h[k], NULL, 0, 0 };
            ef_flow *flow = grid_of(&s, (format)f);
            cu.h[k] = cJ.h[k] = h[k];
            max_errors(flow, VORTEX, 0.13, 0.91, 0.13, 0.91, &cu.err[k], &cJ.err[k]);
            ef_flow_free(flow);
        }
        ef_conv_fit(&cu);
        ef_conv_fit(&cJ);
        print_message("%s: u error %.2e .. %.2e, slope %.3f +- %.3f; grad u error %.2e .. %.2e, "
                      "slope %.3f +- %.3f\n", format_name[f], cu.err[0], cu.err[4], cu.slope,
                      cu.slope_se, cJ.err[0], cJ.err[4], cJ.slope, cJ.slope_se);
        assert_true(fabs(cu.slope - 4.0) < 0.3);
        assert_true(fabs(cJ.slope - 3.0) < 0.3);
        assert_true(cu.err[4] < 1e-5 && cJ.err[4] < 1e-3);
    }
}

static int block_solid(double x, double y) { return x > 0.45 && x < 0.8 && y > 0.3 && y < 0.62; }

static void ascii_binary_and_text_readers_give_the_same_field(void **state)
{
    (void)state;
    spec s = { VORTEX, 19, 15, -0.17, -0.23, 0.07, block_solid, 0, 0 };
    ef_flow *flow[3];
    for (int f = 0; f < 3; f++) flow[f] = grid_of(&s, (format)f);
    double diff = 0.0;
    for (int a = 0; a < 61; a++)
        for (int b = 0; b < 47; b++) {
            double x = -0.2 + 1.4 * a / 60.0, y = -0.25 + 1.05 * b / 46.0;
            ef_flow_sample r, o;
            ef_flow_eval(flow[0], x, y, &r);
            for (int f = 1; f < 3; f++) {
                ef_flow_eval(flow[f], x, y, &o);
                for (int c = 0; c < 2; c++) {
                    diff = fmax(diff, fabs(o.u[c] - r.u[c]));
                    for (int d = 0; d < 2; d++) diff = fmax(diff, fabs(o.J[c][d] - r.J[c][d]));
                }
            }
        }
    print_message("max difference between readers %.2e\n", diff);
    /* the text reader rebuilds the spacing from the extent: rounding only */
    assert_true(diff < 1e-12);
    for (int f = 0; f < 3; f++) ef_flow_free(flow[f]);
}

static void float_vectors_match_the_double_field_to_single_precision(void **state)
{
    (void)state;
    spec sd = { VORTEX, 19, 15, -0.17, -0.23, 0.07, NULL, 0, 0 }, sf = sd;
    sf.single = 1;
    ef_flow *d = grid_of(&sd, VTK_ASCII);
    for (int f = 0; f < 2; f++) {
        ef_flow *flt = grid_of(&sf, (format)f);
        double diff = 0.0;
        for (int a = 0; a < 30; a++) {
            double x = -0.1 + 1.1 * a / 29.0, y = -0.2 + 0.95 * a / 29.0;
            ef_flow_sample p, q;
            ef_flow_eval(d, x, y, &p);
            ef_flow_eval(flt, x, y, &q);
            diff = fmax(diff, fmax(fabs(p.u[0] - q.u[0]), fabs(p.u[1] - q.u[1])));
        }
        assert_true(diff < 1e-6 && diff > 0.0); /* float rounding, seen but small */
        ef_flow_free(flt);
    }
    ef_flow_free(d);
}

static void velocity_and_gradient_vanish_inside_solids_and_outside_the_grid(void **state)
{
    (void)state;
    spec s = { VORTEX, 19, 15, -0.17, -0.23, 0.07, block_solid, 0, 0 };
    for (int f = 0; f < 3; f++) {
        ef_flow *flow = grid_of(&s, (format)f);
        ef_flow_sample e;
        double xmax = node_x(&s, s.nx - 1), ymax = node_y(&s, s.ny - 1);
        /* inside the solid block, off nodes */
        for (int a = 0; a < 9; a++)
            for (int b = 0; b < 9; b++) {
                ef_flow_eval(flow, 0.5 + 0.25 * a / 8.0, 0.34 + 0.25 * b / 8.0, &e);
                assert_true(is_zero(&e));
            }
        /* outside every edge, far away, and NaN */
        const double out[8][2] = { { s.x0 - 1e-9, 0.3 },  { xmax + 1e-9, 0.3 },
                                   { 0.3, s.y0 - 1e-9 },  { 0.3, ymax + 1e-9 },
                                   { -40.0, 25.0 },       { 1e30, -1e30 },
                                   { NAN, 0.3 },          { 0.3, NAN } };
        for (int k = 0; k < 8; k++) {
            ef_flow_eval(flow, out[k][0], out[k][1], &e);
            assert_true(is_zero(&e));
        }
        /* the grid's own edges are inside, and carry the field */
        ef_flow_eval(flow, xmax, 0.31, &e);
        assert_true(fabs(e.u[1]) > 0.1);
        ef_flow_eval(flow, 0.31, s.y0, &e);
        assert_true(fabs(e.u[0]) > 0.1);
        ef_flow_free(flow);
    }
}

/* One solid node at (i, j) = (9, 7): the solid region is the square of
 * half-width h/2 around it (nearest node), and the fluid just outside
 * keeps its interpolated velocity: the wall does not grow by a cell. */
static int one_solid(double x, double y) { return fabs(x - 0.46) < 0.01 && fabs(y - 0.26) < 0.01; }

static void a_point_is_solid_exactly_when_its_nearest_node_is(void **state)
{
    (void)state;
    spec s = { SHEAR, 19, 15, -0.17, -0.23, 0.07, one_solid, 0, 0 };
    ef_flow *flow = grid_of(&s, VTK_ASCII);
    const double xs = node_x(&s, 9), ys = node_y(&s, 7), h = s.h;
    assert_true(one_solid(xs, ys));
    for (int dx = -1; dx <= 1; dx += 2)
        for (int dy = -1; dy <= 1; dy += 2) {
            ef_flow_sample e;
            ef_flow_eval(flow, xs + 0.49 * h * dx, ys + 0.49 * h * dy, &e);
            assert_true(is_zero(&e));
            ef_flow_eval(flow, xs + 0.51 * h * dx, ys + 0.2 * h * dy, &e);
            assert_false(is_zero(&e));
            ef_flow_eval(flow, xs + 0.2 * h * dx, ys + 0.51 * h * dy, &e);
            assert_false(is_zero(&e));
        }
    ef_flow_free(flow);
}

static void length_and_velocity_scales_give_cm_and_cm_per_s(void **state)
{
    (void)state;
    /* the file in mm and m/s: u_file = G y_file, so u = 100 G (10 y) cm/s */
    spec s = { SHEAR, 23, 17, -0.83, -0.61, 0.07, NULL, 0, 0 };
    char path[512];
    path_of(path, sizeof path, "scaled.vtk");
    write_grid(path, &s, VTK_BINARY);
    ef_flow *flow = open_grid(path, 0.1, 100.0);
    unlink(path);
    ef_flow_sample e;
    const double y = 0.0371; /* cm */
    ef_flow_eval(flow, 0.0523, y, &e);
    assert_true(fabs(e.u[0] - 1000.0 * G * y) < 1e-11);
    assert_true(fabs(e.J[0][1] - 1000.0 * G) < 1e-9);
    assert_true(fabs(e.u[1]) < 1e-13 && fabs(e.J[0][0]) < 1e-9);
    /* the grid ends at 0.1 * (x0 + 22 h) = 0.071 cm */
    ef_flow_eval(flow, 0.0709, y, &e);
    assert_false(is_zero(&e));
    ef_flow_eval(flow, 0.0711, y, &e);
    assert_true(is_zero(&e));
    ef_flow_free(flow);
}

/* ---- Jeffery orbits -------------------------------------------------- */

/* Shear G sampled on x in [-1.03, 4.223], y in [-0.83, 0.99] at 0.07. */
static ef_flow *shear_grid(void)
{
    spec s = { SHEAR, 76, 27, -1.03, -0.83, 0.07, NULL, 0, 0 };
    return grid_of(&s, VTK_BINARY);
}

static void jeffery_rate_in_a_grid_shear_flow_matches_the_analytic_rate(void **state)
{
    (void)state;
    ef_flow_def ad = { .kind = "shear", .rate = G };
    ef_err err = { 0 };
    ef_flow *analytic = ef_flow_create(&ad, &err), *grid = shear_grid();
    assert_non_null(analytic);
    const double lambda = ef_shape_lambda(0.49, 0.25);
    double diff = 0.0;
    for (int k = 0; k < 50; k++) {
        double th = 2 * M_PI * k / 50.0 + 0.1, x = -0.9 + 0.1 * k, y = -0.8 + 0.035 * k;
        ef_flow_sample a, g;
        ef_flow_eval(analytic, x, y, &a);
        ef_flow_eval(grid, x, y, &g);
        diff = fmax(diff, fabs(ef_flow_jeffery_rate(&a, lambda, cos(th), sin(th))
                               - ef_flow_jeffery_rate(&g, lambda, cos(th), sin(th))));
    }
    assert_true(diff < 1e-12);
    ef_flow_free(grid);
    ef_flow_free(analytic);
}

/* One particle (l/d = 1.96) starting at rest at (0.31, 0.17), theta 0.3,
 * dragged by the flow (gamma 0.7/s), Jeffery rotation; ERK 7(4)5 adaptive. */
static ef_sim *run_open(const ef_flow *flow)
{
    ef_err err = { 0 };
    ef_sim_def d = ef_sim_def_default();
    d.model = (ef_model){ .n = 1, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.7,
                          .eps0 = 1.0, .wall_factor = 10.0, .rotation = EF_ROT_JEFFERY };
    d.solver = (ef_solver_def){ .kind = "erk", .table = "ARKODE_DORMAND_PRINCE_7_4_5", .rtol = 1e-11,
                                .atol = 1e-14 };
    const double y0[EF_NSTATE] = { 0.31, 0.17, 0, 0, 0.3, 0 };
    d.y0 = y0, d.shared_flow = flow, d.bound_step = 0;
    ef_sim *s = ef_sim_create(&d, &err);
    if (!s) print_message("%s\n", err.msg);
    assert_non_null(s);
    return s;
}

static void jeffery_orbit_in_a_grid_shear_flow_matches_the_analytic_run(void **state)
{
    (void)state;
    ef_flow_def ad = { .kind = "shear", .rate = G };
    ef_err err = { 0 };
    ef_flow *analytic = ef_flow_create(&ad, &err), *grid = shear_grid();
    assert_non_null(analytic);
    ef_sim *sa = run_open(analytic), *sg = run_open(grid);
    const double *a = ef_sim_state(sa), *g = ef_sim_state(sg);
    const double r = 1.96, period = M_PI * (r * r + 1) / (G * r);
    double dth = 0.0, dx = 0.0;
    for (int k = 1; k <= 100; k++) {
        double t = 2.0 * period * k / 100.0;
        assert_int_equal(ef_sim_advance(sa, t, &err), 0);
        assert_int_equal(ef_sim_advance(sg, t, &err), 0);
        dth = fmax(dth, fabs(a[4] - g[4]));
        dx = fmax(dx, fmax(fabs(a[0] - g[0]), fabs(a[1] - g[1])));
    }
    print_message("two Jeffery periods: max |dtheta| %.2e rad, max |dr| %.2e cm; theta %.6f, "
                  "x %.6f\n", dth, dx, a[4], a[0]);
    assert_true(a[4] < 0.3 - 2 * M_PI + 0.1); /* it did turn twice */
    assert_true(a[0] > 2.0);                  /* and travelled with the flow */
    assert_true(dth < 1e-9);
    assert_true(dx < 1e-9);
    ef_sim_free(sg);
    ef_sim_free(sa);
    ef_flow_free(grid);
    ef_flow_free(analytic);
}

/* ---- group ----------------------------------------------------------- */

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linear_shear_and_rotation_are_reproduced_to_rounding_by_every_reader),
        cmocka_unit_test(fused_evaluation_equals_gsl_spline2d_value_and_derivatives_to_1e12),
        cmocka_unit_test(bicubic_error_falls_at_order_4_for_u_and_3_for_grad_u),
        cmocka_unit_test(ascii_binary_and_text_readers_give_the_same_field),
        cmocka_unit_test(float_vectors_match_the_double_field_to_single_precision),
        cmocka_unit_test(velocity_and_gradient_vanish_inside_solids_and_outside_the_grid),
        cmocka_unit_test(a_point_is_solid_exactly_when_its_nearest_node_is),
        cmocka_unit_test(length_and_velocity_scales_give_cm_and_cm_per_s),
        cmocka_unit_test(jeffery_rate_in_a_grid_shear_flow_matches_the_analytic_rate),
        cmocka_unit_test(jeffery_orbit_in_a_grid_shear_flow_matches_the_analytic_run),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
