/* The kinetic model in space (model/ef_kingrid, solvers/ef_kinsolve_grid):
 * the finite-volume operator conserves the mass to rounding and a wall
 * leaks nothing even with the flow driving the density into it; the
 * density stays positive; the preconditioner is the exact inverse of its
 * product of line factors (open lines, lines broken by the divider, cyclic
 * lines) and with its banded x, y factor; the homogeneous steady density in shear and in extension
 * converges to the exact one at the scheme's measured order in theta; the
 * Taylor-Aris dispersion of plane Poiseuille flow comes out of the x, y
 * solver at its known coefficient; a NaN stops CVODE with its flag.  The
 * interactions: the walls' potential is the particle model's ghost
 * energy; with it alone the steady state is the Boltzmann density; the
 * FFT convolution is the direct pair sum; with the mean field the steady
 * state solves the self-consistent Boltzmann equation. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_rng.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_kin.h"
#include "ef_kinconv.h"
#include "ef_kingrid.h"
#include "ef_kinsolve.h"
#include "ef_potential.h"
#include "ef_system.h"

static const double LAMBDA = (1.96 * 1.96 - 1) / (1.96 * 1.96 + 1);

typedef struct fixture {
    ef_domain *dom;
    ef_flow *flow;
    ef_kingrid *g;
} fixture;

static void fixture_free(fixture *x)
{
    ef_kingrid_free(x->g), ef_flow_free(x->flow), ef_domain_free(x->dom);
}

static fixture make_lim(const char *domain, const double box[4], const ef_flow_def *flow, int nx, int ny, int nth,
                        double a_t, double D_t, double a_r, double D_r, int threads, double mu_t, double mu_r,
                        int limited, double lag_t)
{
    fixture x = { 0 };
    ef_err err = { 0 };
    ef_domain_def dd = { domain, box[0], box[1], box[2], box[3] };
    x.dom = ef_domain_create(&dd, &err);
    assert_non_null(x.dom);
    x.flow = ef_flow_create(flow, &err);
    assert_non_null(x.flow);
    double b[4];
    if (!ef_domain_bounds(x.dom, b)) memcpy(b, box, sizeof b);
    ef_kingrid_def def = { x.dom, x.flow, { b[0], b[1], b[2], b[3] }, nx, ny, nth, a_t, D_t, a_r, D_r, LAMBDA, threads,
                           mu_t, mu_r, limited, lag_t, 0 };
    x.g = ef_kingrid_create(&def, &err);
    if (!x.g) print_message("%s\n", err.msg);
    assert_non_null(x.g);
    return x;
}

static fixture make_mu(const char *domain, const double box[4], const ef_flow_def *flow, int nx, int ny, int nth,
                       double a_t, double D_t, double a_r, double D_r, int threads, double mu_t, double mu_r)
{
    return make_lim(domain, box, flow, nx, ny, nth, a_t, D_t, a_r, D_r, threads, mu_t, mu_r, 0, 0);
}

static fixture make(const char *domain, const double box[4], const ef_flow_def *flow, int nx, int ny, int nth,
                    double a_t, double D_t, double a_r, double D_r, int threads)
{
    return make_mu(domain, box, flow, nx, ny, nth, a_t, D_t, a_r, D_r, threads, 0, 0);
}

/* the paper's particles (l = 0.49, d = 0.25 cm) and their ghosts */
static const double L_P = 0.49, D_P = 0.25;

/* the ghosts' potential of strength eps on x's grid, set as its potential;
 * returns it (the caller frees it) */
static double *add_walls(fixture *x, double eps)
{
    const size_t n = ef_kingrid_size(x->g), ng = ef_domain_ghosts(x->dom, ef_domain_ghost_spacing(L_P), NULL);
    double *gh = malloc(3 * ng * sizeof *gh), *phi = calloc(n, sizeof *phi);
    ef_domain_ghosts(x->dom, ef_domain_ghost_spacing(L_P), gh);
    ef_kingrid_add_ghosts(x->g, L_P, D_P, eps, gh, ng, 0, 1, phi);
    ef_err err = { 0 };
    assert_int_equal(ef_kingrid_set_potential(x->g, phi, &err), 0);
    free(gh);
    return phi;
}

static void fill_random(double *f, size_t n, unsigned long seed)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, seed);
    for (size_t i = 0; i < n; i++) f[i] = gsl_rng_uniform_pos(r);
    gsl_rng_free(r);
}

static const double CHANNEL[4] = { 0, 29, 0, 5 };

/* a uniform flow into the channel's lower-left corner, against the
 * divider and the outer walls */
static void a_wall_leaks_nothing_and_the_mass_is_kept_to_1e12_with_the_flow_driving_into_it(void **state)
{
    (void)state;
    ef_flow_def fd = { .kind = "uniform", .ux = -3.0, .uy = -2.0 };
    fixture x = make("channel", CHANNEL, &fd, 58, 10, 6, 0.8, 0.01, 0.5, 0.02, 2);
    const size_t n = ef_kingrid_size(x.g);
    double *f = malloc(n * sizeof *f), *df = malloc(n * sizeof *df);
    fill_random(f, n, 7);
    /* the operator's columns add to zero: A f adds to rounding */
    ef_kingrid_apply(x.g, EF_KG_ALL, f, df);
    double s = 0, a = 0;
    for (size_t i = 0; i < n; i++) s += df[i], a += fabs(df[i]);
    print_message("sum A f = %.3e of sum |A f| = %.3e\n", s, a);
    assert_true(fabs(s) < 1e-13 * a);
    /* 20 s of the flow: everything ends against the walls, nothing leaves */
    ef_kingrid_uniform(x.g, f);
    const double m0 = ef_kingrid_mass(x.g, f);
    ef_kinsolve_grid_def def = { x.g, 20.0, 0, 0, 1e-9, 1e-6, 1e-14, 2, 0, NULL, NULL, NULL, NULL, NULL, 0 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    assert_int_equal(ef_kinsolve_grid(&def, f, &st, &err), 0);
    const double m1 = ef_kingrid_mass(x.g, f);
    double least = INFINITY, most = 0;
    for (size_t i = 0; i < n; i++) least = fmin(least, f[i]), most = fmax(most, f[i]);
    print_message("mass %.17g -> %.17g (relative change %.2e), f in [%.3g, %.3g], %ld steps\n", m0, m1,
                  fabs(m1 - m0) / m0, least, most, st.steps);
    assert_true(fabs(m1 - m0) < 1e-12 * m0);
    assert_true(least > -1e-9 * most);
    /* the density has piled up against the walls: the lower-left cells hold most of it */
    double rho_corner = 0;
    double *rho = malloc(ef_kingrid_cells(x.g) * sizeof *rho);
    ef_kingrid_moments(x.g, f, rho, NULL, NULL);
    for (size_t c = 0; c < ef_kingrid_cells(x.g); c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        if (cx < 3 && cy < 1) rho_corner += rho[c] * 0.5 * 0.5;
    }
    print_message("mass within 3 x 1 cm of the corner: %.3f\n", rho_corner);
    assert_true(rho_corner > 0.5);
    free(rho), free(f), free(df);
    fixture_free(&x);
}

/* Each factor M_d = I - s A_d solved to rounding: |M_d z - r| within
 * 1e-14 |z| (1 + s |A_d|), |A_d| the largest rate (a backward-stable
 * solve; the product's residual would multiply one factor's rounding by
 * the others' norms, up to (s |A|)^2); and the product keeps r's sum. */
static void inverts(fixture *x, double s)
{
    const size_t n = ef_kingrid_size(x->g);
    double *r = malloc(n * sizeof *r), *z = malloc(n * sizeof *z), *w = malloc(n * sizeof *w);
    fill_random(r, n, 11);
    const int parts[3] = { EF_KG_THETA, EF_KG_X, EF_KG_Y };
    for (int p = 0; p < 3; p++) {
        memcpy(z, r, n * sizeof *z);
        ef_kingrid_solve(x->g, parts[p], s, z);
        ef_kingrid_apply(x->g, parts[p], z, w);
        double e = 0, big = 0;
        for (size_t i = 0; i < n; i++) big = fmax(big, fabs(z[i])), e = fmax(e, fabs(z[i] - s * w[i] - r[i]));
        const double bound = 1e-14 * big * (1 + s * ef_kingrid_rate(x->g, parts[p]));
        print_message("s = %g, part %d: max |M z - r| = %.2e, %.2f of the bound\n", s, parts[p], e, e / bound);
        assert_true(e < bound);
    }
    double sr = 0, sz = 0;
    ef_kingrid_precond(x->g, s, r, z);
    for (size_t i = 0; i < n; i++) sz += z[i], sr += r[i];
    double R = 0;
    for (int p = 0; p < 3; p++) R = fmax(R, ef_kingrid_rate(x->g, parts[p]));
    /* the banded x, y factor, where every face lies in the band (no
     * domain here is periodic in both directions): r = M_theta M_xy z */
    ef_err err = { 0 };
    assert_int_equal(ef_kingrid_factor(x->g, s, &err), 0);
    assert_true(ef_kingrid_banded(x->g));
    ef_kingrid_precond(x->g, s, r, z);
    double *v = malloc(n * sizeof *v), big = 0, e = 0;
    ef_kingrid_apply(x->g, EF_KG_X, z, w);
    ef_kingrid_apply(x->g, EF_KG_Y, z, v);
    for (size_t i = 0; i < n; i++) big = fmax(big, fabs(z[i])), z[i] -= s * (w[i] + v[i]);
    ef_kingrid_apply(x->g, EF_KG_THETA, z, w);
    for (size_t i = 0; i < n; i++) e = fmax(e, fabs(z[i] - s * w[i] - r[i]));
    const double Rxy = ef_kingrid_rate(x->g, EF_KG_X) + ef_kingrid_rate(x->g, EF_KG_Y);
    const double bound = 1e-14 * big * (1 + s * ef_kingrid_rate(x->g, EF_KG_THETA)) * (1 + s * Rxy);
    print_message("s = %g, banded: max |M_theta M_xy z - r| = %.2e, %.2f of the bound\n", s, e, e / bound);
    assert_true(e < bound);
    free(v);
    print_message("s = %g: sum z - sum r = %.2e of %.2e\n", s, sz - sr, sr);
    assert_true(fabs(sz - sr) < 1e-14 * sr * (1 + s * R)); /* the sums themselves: ~ sqrt(n) ulps */
    free(r), free(z), free(w);
}

static void the_preconditioner_is_the_exact_inverse_of_its_line_factors_on_open_broken_and_cyclic_lines(void **state)
{
    (void)state;
    ef_flow_def pois = { .kind = "poiseuille", .umax = 2.0, .y0 = 0, .height = 2 };
    ef_flow_def shear = { .kind = "shear", .rate = 1.3 };
    const double box[4] = { 0, 4, 0, 2 };
    fixture a = make("periodic-channel", box, &pois, 20, 8, 12, 0.9, 0.05, 0.5, 0.01, 1);
    fixture b = make("box", box, &shear, 7, 5, 9, 0.9, 0.0, 0.5, 0.01, 2); /* D_t = 0: upwind */
    ef_flow_def jet = { .kind = "uniform", .ux = 4.0, .uy = 1.0 };
    fixture c = make("channel", CHANNEL, &jet, 29, 10, 8, 0.7, 0.02, 0.5, 0.01, 2);
    for (double s = 0.01; s < 2e4; s *= 10) inverts(&a, s), inverts(&b, s), inverts(&c, s);
    fixture_free(&a), fixture_free(&b), fixture_free(&c);
}

/* The operator's triplets (for the steady solve's sparse LU) are the
 * operator: summed into A f they give ef_kingrid_apply's A f to rounding,
 * on walled and periodic grids (the seams' faces), with and without the
 * walls' potential (a set of faces per angle). */
static void triplets_apply(const fixture *x, const char *what)
{
    const size_t n = ef_kingrid_size(x->g), m = ef_kingrid_triplets_max(x->g);
    int64_t *row = malloc(m * sizeof *row), *col = malloc(m * sizeof *col);
    double *val = malloc(m * sizeof *val), *f = malloc(n * sizeof *f), *a = malloc(n * sizeof *a),
           *b = calloc(n, sizeof *b);
    const size_t e = ef_kingrid_triplets(x->g, row, col, val);
    assert_true(e <= m);
    fill_random(f, n, 5);
    ef_kingrid_apply(x->g, EF_KG_ALL, f, a);
    for (size_t i = 0; i < e; i++) {
        assert_true(row[i] >= 0 && (size_t)row[i] < n && col[i] >= 0 && (size_t)col[i] < n);
        b[row[i]] += val[i] * f[col[i]];
    }
    double d = 0, big = 0;
    for (size_t i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i])), big = fmax(big, fabs(a[i]));
    print_message("%s: %zu triplets of at most %zu, max |A f - T f| = %.2e of %.2e\n", what, e, m, d, big);
    assert_true(d < 1e-13 * big);
    free(row), free(col), free(val), free(f), free(a), free(b);
}

static void the_operators_triplets_are_the_operator_walled_periodic_and_in_a_potential(void **state)
{
    (void)state;
    ef_flow_def pois = { .kind = "poiseuille", .umax = 2.0, .y0 = 0, .height = 2 };
    ef_flow_def jet = { .kind = "uniform", .ux = 4.0, .uy = 1.0 };
    const double box[4] = { 0, 4, 0, 2 };
    fixture a = make("periodic-channel", box, &pois, 20, 8, 12, 0.9, 0.05, 0.5, 0.01, 1);
    fixture c = make("channel", CHANNEL, &jet, 29, 10, 8, 0.7, 0.02, 0.5, 0.01, 2);
    triplets_apply(&a, "periodic channel");
    triplets_apply(&c, "channel");
    free(add_walls(&a, 50.0));
    free(add_walls(&c, 50.0));
    triplets_apply(&a, "periodic channel, walls' potential");
    triplets_apply(&c, "channel, walls' potential");
    fixture_free(&a), fixture_free(&c);
}

/* The fluid's pieces (the direct steady solve needs one): the channel is
 * one piece, the loop around its divider, and so is the periodic channel;
 * two cells across (14.5 cm wide, both centres beside the divider) leave
 * no way round its ends: two pieces, above and below it. */
static void the_fluid_is_counted_in_its_connected_pieces(void **state)
{
    (void)state;
    ef_flow_def still = { .kind = "uniform" };
    const double box[4] = { 0, 4, 0, 2 };
    fixture a = make("periodic-channel", box, &still, 20, 8, 3, 0, 0.05, 0, 0.01, 1);
    fixture c = make("channel", CHANNEL, &still, 58, 10, 3, 0, 0.05, 0, 0.01, 1);
    fixture m = make("channel", CHANNEL, &still, 2, 10, 3, 0, 0.05, 0, 0.01, 1);
    print_message("pieces: periodic channel %d, channel %d, the channel two cells across %d\n", ef_kingrid_pieces(a.g),
                  ef_kingrid_pieces(c.g), ef_kingrid_pieces(m.g));
    assert_int_equal(ef_kingrid_pieces(a.g), 1);
    assert_int_equal(ef_kingrid_pieces(c.g), 1);
    assert_int_equal(ef_kingrid_pieces(m.g), 2);
    fixture_free(&a), fixture_free(&c), fixture_free(&m);
}

/* With the walls' potential x, y transport depends on the angle: a factor
 * per angle, each still the exact inverse; the same on the periodic
 * channel's cyclic lines (the potential wraps with the seam). */
static void with_a_potential_every_angle_s_factor_is_the_exact_inverse(void **state)
{
    (void)state;
    ef_flow_def pois = { .kind = "poiseuille", .umax = 2.0, .y0 = 0, .height = 2 };
    const double box[4] = { 0, 4, 0, 2 };
    fixture a = make_mu("periodic-channel", box, &pois, 20, 8, 12, 0.9, 0.05, 0.5, 0.01, 1, 0.01, 0.04);
    ef_flow_def jet = { .kind = "uniform", .ux = 4.0, .uy = 1.0 };
    fixture c = make_mu("channel", CHANNEL, &jet, 29, 10, 8, 0.7, 0.02, 0.5, 0.01, 2, 0.01, 0.04);
    double *pa = add_walls(&a, 400), *pc = add_walls(&c, 400);
    for (double s = 0.01; s < 2e4; s *= 10) inverts(&a, s), inverts(&c, s);
    free(pa), free(pc);
    fixture_free(&a), fixture_free(&c);
}

/* The potential is the particle model's: at every cell centre and angle,
 * the ghosts' energy ef_system gives one particle there (its own ghosts,
 * pair loops and lists), to rounding. */
static void ghost_energy(const char *domain, const double box[4], int nx, int ny)
{
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    fixture x = make_mu(domain, box, &still, nx, ny, 6, 0.5, 0.01, 0.5, 0.01, 1, 0.01, 0.04);
    const double eps0 = 1000, wf = 10;
    double *phi = add_walls(&x, eps0 * wf);
    ef_model m = { .n = 1, .l = L_P, .d = D_P, .m = 0.97, .I = 0.25, .gamma = 1, .gammabar = 1, .eps0 = eps0,
                   .wall_factor = wf, .rotation = EF_ROT_INERTIAL, .coupling = EF_COUPLING_MEAN_FIELD };
    ef_err err = { 0 };
    ef_system *sys = ef_system_create(&m, x.flow, x.dom, &err);
    assert_non_null(sys);
    const int nt = ef_kingrid_angles(x.g);
    double e = 0, most = 0;
    size_t touched = 0;
    for (size_t c = 0; c < ef_kingrid_cells(x.g); c++)
        for (int k = 0; k < nt; k++) {
            double y[EF_NSTATE] = { 0 }, acc[3];
            ef_kingrid_centre(x.g, c, &y[0], &y[1]);
            y[4] = (k + 0.5) * M_PI / nt;
            const double U = ef_system_forces(sys, y, acc);
            e = fmax(e, fabs(U - phi[c * nt + k])), most = fmax(most, U);
            touched += U > 0;
        }
    print_message("%s: %zu of %zu (cell, angle) pairs feel a ghost; max |phi - U| = %.2e of %.4g\n", domain, touched,
                  ef_kingrid_size(x.g), e, most);
    assert_true(touched > ef_kingrid_size(x.g) / 10);
    assert_true(e <= 1e-12 * most);
    ef_system_free(sys);
    free(phi);
    fixture_free(&x);
}

/* The walls' free energy per cell (sub > 1): exp(-phi / kT) is the mean
 * Boltzmann weight over the cell's sub^3 points (centres of the sub-cells
 * in x, y and theta), recomputed here by brute force over every ghost; to
 * rounding wherever the weight is representable. */
static void the_walls_free_energy_is_the_cells_mean_boltzmann_weight(void **state)
{
    (void)state;
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    fixture x = make_mu("channel", CHANNEL, &still, 58, 10, 6, 0.5, 0.01, 0.5, 0.01, 1, 0.01, 0.04);
    const double eps = 400, kT = 40;
    const int sub = 4, nt = ef_kingrid_angles(x.g);
    const size_t n = ef_kingrid_size(x.g), ng = ef_domain_ghosts(x.dom, ef_domain_ghost_spacing(L_P), NULL);
    double *gh = malloc(3 * ng * sizeof *gh), *phi = calloc(n, sizeof *phi);
    ef_domain_ghosts(x.dom, ef_domain_ghost_spacing(L_P), gh);
    ef_kingrid_add_ghosts(x.g, L_P, D_P, eps, gh, ng, kT, sub, phi);
    const ef_bp_shape sh = ef_bp_shape_make(L_P, D_P);
    const double dx = 0.5, dy = 0.5, dth = M_PI / nt;
    double e = 0;
    size_t partial = 0;
    for (size_t c = 0; c < ef_kingrid_cells(x.g); c++)
        for (int k = 0; k < nt; k++) {
            double cx, cy, w = 0;
            ef_kingrid_centre(x.g, c, &cx, &cy);
            for (int a = 0; a < sub; a++)
                for (int b = 0; b < sub; b++)
                    for (int t = 0; t < sub; t++) {
                        const double px = cx + ((a + 0.5) / sub - 0.5) * dx, py = cy + ((b + 0.5) / sub - 0.5) * dy;
                        const double th = (k + (t + 0.5) / sub) * dth;
                        double u = 0;
                        for (size_t j = 0; j < ng; j++) {
                            ef_pair p;
                            if (ef_bp_pair(&sh, eps, gh[3 * j] - px, gh[3 * j + 1] - py, cos(th), sin(th),
                                           cos(gh[3 * j + 2]), sin(gh[3 * j + 2]), &p))
                                u += p.U;
                        }
                        w += exp(-u / kT) / (sub * sub * sub);
                    }
            const double got = exp(-phi[c * nt + k] / kT);
            if (w > 1e-280) e = fmax(e, fabs(got / w - 1));
            partial += w > 1e-3 && w < 0.999;
        }
    print_message("%zu (cell, angle) pairs partly excluded; max relative |exp(-phi/kT) - <exp(-U/kT)>| = %.2e\n",
                  partial, e);
    assert_true(partial > 100);
    assert_true(e < 1e-12);
    free(gh), free(phi);
    fixture_free(&x);
}

/* (the periodic channel's ghosts are felt across its seam, as ef_system
 * feels them: the nearest image) */
static void the_walls_potential_is_the_particle_models_ghost_energy(void **state)
{
    (void)state;
    const double box[4] = { 0, 3, 0, 2 };
    ghost_energy("channel", CHANNEL, 58, 10);
    ghost_energy("periodic-channel", box, 15, 10);
}

/* The FFT convolution is the direct sum over every pair of cells and
 * angles (min image across a periodic seam), to rounding, on a walled
 * channel with its divider and on a periodic one; thread counts agree to
 * the bit. */
static void direct(const fixture *x, double eps, const double *f, double *phi)
{
    const ef_kingrid *g = x->g;
    int nx, ny;
    double dx, dy, per[2];
    ef_kingrid_layout(g, &nx, &ny, &dx, &dy, per);
    const ef_bp_shape sh = ef_bp_shape_make(L_P, D_P);
    const int nt = ef_kingrid_angles(g);
    const size_t nc = ef_kingrid_cells(g);
    for (size_t c = 0; c < nc; c++)
        for (int k = 0; k < nt; k++) {
            double xc, yc, sum = 0;
            ef_kingrid_centre(g, c, &xc, &yc);
            const double tk = (k + 0.5) * M_PI / nt;
            for (size_t c2 = 0; c2 < nc; c2++) {
                double x2, y2;
                ef_kingrid_centre(g, c2, &x2, &y2);
                for (int k2 = 0; k2 < nt; k2++) {
                    const double t2 = (k2 + 0.5) * M_PI / nt;
                    ef_pair p;
                    if (ef_bp_pair(&sh, eps, ef_domain_min_image(x2 - xc, per[0]), ef_domain_min_image(y2 - yc, per[1]),
                                   cos(tk), sin(tk), cos(t2), sin(t2), &p))
                        sum += p.U * f[c2 * nt + k2];
                }
            }
            phi[c * nt + k] = sum * ef_kingrid_volume(g);
        }
}

static void check_convolution(const fixture *x, double eps)
{
    const size_t n = ef_kingrid_size(x->g);
    double *f = malloc(n * sizeof *f), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    fill_random(f, n, 5);
    ef_err err = { 0 };
    ef_kinconv_def d1 = { x->g, L_P, D_P, eps, 1, 1 }, d3 = { x->g, L_P, D_P, eps, 3, 1 };
    ef_kinconv *k1 = ef_kinconv_create(&d1, &err), *k3 = ef_kinconv_create(&d3, &err);
    assert_non_null(k1);
    assert_non_null(k3);
    ef_kinconv_apply(k1, f, a);
    ef_kinconv_apply(k3, f, c);
    direct(x, eps, f, b);
    double e = 0, most = 0;
    for (size_t i = 0; i < n; i++) e = fmax(e, fabs(a[i] - b[i])), most = fmax(most, fabs(b[i]));
    int px, py, rx, ry;
    ef_kinconv_shape(k1, &px, &py, &rx, &ry);
    print_message("%d x %d transforms, reach %d x %d cells: max |fft - direct| = %.2e of %.4g\n", px, py, rx, ry, e, most);
    assert_true(most > 0);
    assert_true(e < 1e-12 * most);
    assert_memory_equal(a, c, n * sizeof *a);
    ef_kinconv_free(k1), ef_kinconv_free(k3);
    free(f), free(a), free(b), free(c);
}

static void the_fft_convolution_is_the_direct_pair_sum_walled_and_periodic(void **state)
{
    (void)state;
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    const double box[4] = { 0, 3, 0, 2 };
    fixture a = make("channel", CHANNEL, &still, 58, 10, 6, 0.5, 0.01, 0.5, 0.01, 1);
    fixture b = make("periodic-channel", box, &still, 15, 10, 5, 0.5, 0.01, 0.5, 0.01, 1);
    check_convolution(&a, 40), check_convolution(&b, 40);
    fixture_free(&a), fixture_free(&b);
}

/* The kernel's quadrature: on a uniform density the potential is
 * rho sum_k' dtheta int U(x; theta_k, theta_k') dx, the integral over
 * the plane.  With 4 x 4 sub-points of each cell it is the integral on a
 * lattice of dx / 4, within 1e-3 of a fine quadrature (dx / 40) at dx = 0.4
 * cm, where U's support is 0.35 cm across; the cell centres alone (sub =
 * 1) are off by 15 %. */
static void the_mean_field_kernel_integrates_u_over_the_cells(void **state)
{
    (void)state;
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    const double box[4] = { 0, 4, 0, 4 }, h = 0.4, eps = 1.0;
    fixture x = make("periodic", box, &still, 10, 10, 6, 0.5, 0.01, 0.5, 0.01, 1);
    const size_t n = ef_kingrid_size(x.g);
    const int nt = ef_kingrid_angles(x.g);
    double *f = malloc(n * sizeof *f), *phi = malloc(n * sizeof *phi);
    ef_kingrid_uniform(x.g, f);
    /* the exact answer for angle k, by a fine midpoint rule over |D| < sqrt(2) l */
    const ef_bp_shape sh = ef_bp_shape_make(L_P, D_P);
    const double dth = M_PI / nt, rho = f[0], fine = h / 40, cut = ef_bp_cutoff(L_P);
    double exact[6] = { 0 };
    for (int k = 0; k < nt; k++)
        for (int kp = 0; kp < nt; kp++)
            for (double a = -cut + fine / 2; a < cut; a += fine)
                for (double b = -cut + fine / 2; b < cut; b += fine) {
                    ef_pair p;
                    if (ef_bp_pair(&sh, eps, a, b, cos((k + 0.5) * dth), sin((k + 0.5) * dth), cos((kp + 0.5) * dth),
                                   sin((kp + 0.5) * dth), &p))
                        exact[k] += rho * dth * p.U * fine * fine;
                }
    double err[2];
    const int subs[2] = { 4, 1 };
    for (int t = 0; t < 2; t++) {
        ef_err e = { 0 };
        ef_kinconv_def cd = { x.g, L_P, D_P, eps, 1, subs[t] };
        ef_kinconv *cv = ef_kinconv_create(&cd, &e);
        assert_non_null(cv);
        ef_kinconv_apply(cv, f, phi);
        err[t] = 0;
        for (size_t c = 0; c < ef_kingrid_cells(x.g); c++)
            for (int k = 0; k < nt; k++) err[t] = fmax(err[t], fabs(phi[c * nt + k] / exact[k] - 1));
        ef_kinconv_free(cv);
        print_message("sub = %d: potential of the uniform density %.6f (exact %.6f), largest relative error %.2e\n",
                      subs[t], phi[0], exact[0], err[t]);
    }
    assert_true(err[0] < 2e-3);
    assert_true(err[1] > 0.1);
    free(f), free(phi);
    fixture_free(&x);
}

/* The Boltzmann tests' box: no flow in 2 x 1 cm, D / mu = kT in x, y and
 * theta, the walls' potential (3 g cm^2/s^2 a ghost) set and in *phiw. */
static const double BOX_KT = 1.0;

static fixture boltzmann_box(double **phiw)
{
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    const double box[4] = { 0, 2, 0, 1 }, D_t = 0.02, D_r = 0.05;
    fixture x = make_mu("box", box, &still, 20, 10, 12, 0.5, D_t, 0.5, D_r, 2, D_t / BOX_KT, D_r / BOX_KT);
    *phiw = add_walls(&x, 3.0);
    return x;
}

/* A(phi) f computed on the way (ef_kingrid_apply_in) is the operator
 * ef_kingrid_set_potential(phi) makes, to the bit, and leaves the grid's
 * own coefficients alone. */
static void the_operator_in_a_potential_is_the_same_computed_or_stored(void **state)
{
    (void)state;
    ef_flow_def jet = { .kind = "uniform", .ux = 4.0, .uy = 1.0 };
    fixture x = make_mu("channel", CHANNEL, &jet, 29, 10, 8, 0.7, 0.02, 0.5, 0.01, 2, 0.01, 0.04);
    const size_t n = ef_kingrid_size(x.g);
    double *f = malloc(n * sizeof *f), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    fill_random(f, n, 3);
    double *phi = add_walls(&x, 400); /* stored */
    ef_kingrid_apply(x.g, EF_KG_ALL, f, a);
    for (size_t i = 0; i < n; i++) phi[i] *= 0.5;
    ef_kingrid_apply_in(x.g, phi, f, b); /* computed, another potential */
    ef_kingrid_apply(x.g, EF_KG_ALL, f, c);
    assert_memory_equal(a, c, n * sizeof *a); /* the stored one untouched */
    ef_err err = { 0 };
    assert_int_equal(ef_kingrid_set_potential(x.g, phi, &err), 0);
    ef_kingrid_apply(x.g, EF_KG_ALL, f, c);
    assert_memory_equal(b, c, n * sizeof *b);
    free(f), free(a), free(b), free(c), free(phi);
    fixture_free(&x);
}

/* the walls' potential plus scale times the density's own */
typedef struct selfpot {
    const double *walls;
    ef_kinconv *cv;
    double scale;
    size_t n;
} selfpot;

static void selfpot_phi(void *ctx, const double *f, double *phi)
{
    const selfpot *p = ctx;
    ef_kinconv_apply(p->cv, f, phi);
    for (size_t i = 0; i < p->n; i++) phi[i] = p->walls[i] + p->scale * phi[i];
}

/* The mean field's own exact answer: no flow, D / mu = kT in x, y and
 * theta, walls and a repulsive mean field: the steady state solves the
 * self-consistent Boltzmann equation f = exp(-(phi_w + c U * f) / kT) / Z
 * (every face's flux vanishes on it), here found by the nonlinear solver
 * (difference-quotient Jacobian, the potential frozen per set-up); its
 * residual to 1e-8, and the mean field changes the density by far more. */
static void mean_field(int direct)
{
    const double kT = BOX_KT;
    double *phiw;
    fixture x = boltzmann_box(&phiw);
    const size_t n = ef_kingrid_size(x.g);
    ef_err err = { 0 };
    ef_kinconv_def cd = { x.g, L_P, D_P, 1.0, 2, 4 };
    selfpot sp = { phiw, ef_kinconv_create(&cd, &err), 8.0, n };
    assert_non_null(sp.cv);
    double *f = malloc(n * sizeof *f), *phi = malloc(n * sizeof *phi), *w = malloc(n * sizeof *w);
    ef_kingrid_uniform(x.g, f);
    ef_kinsolve_grid_def def = { x.g, 0, 1e6, 1.0, 1e-12, 1e-8, 1e-14, 2, 0, NULL, NULL, NULL, selfpot_phi, &sp, direct };
    ef_kinsolve_stats st;
    const int rc = ef_kinsolve_grid(&def, f, &st, &err);
    if (rc) print_message("%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_true(st.steady);
    assert_int_equal(st.lu_factors > 0, direct);
    print_message("%s: ", direct ? "steady_solver = lu" : "steady_solver = path");
    /* the residual of the fixed point, and the walls-alone density's distance */
    selfpot_phi(&sp, f, phi);
    for (size_t i = 0; i < n; i++) w[i] = exp(-phi[i] / kT);
    double Z = ef_kingrid_mass(x.g, w), l1 = 0, far = 0, mf = 0;
    for (size_t i = 0; i < n; i++) l1 += fabs(f[i] - w[i] / Z), mf = fmax(mf, phi[i] - phiw[i]);
    for (size_t i = 0; i < n; i++) w[i] = exp(-phiw[i] / kT);
    Z = ef_kingrid_mass(x.g, w);
    for (size_t i = 0; i < n; i++) far += fabs(f[i] - w[i] / Z);
    l1 *= ef_kingrid_volume(x.g), far *= ef_kingrid_volume(x.g);
    print_message("mean field up to %.2f kT; L1 from exp(-phi[f]/kT)/Z = %.2e, from the walls-alone density %.3f "
                  "(%ld steps, %ld Newton, %ld GMRES)\n", mf / kT, l1, far, st.steps, st.newton_steps, st.gmres_iters);
    assert_true(mf > 0.3 * kT);
    assert_true(far > 1e-3);
    assert_true(l1 < 1e-8);
    assert_true(fabs(ef_kingrid_mass(x.g, f) - 1) < 1e-12);
    ef_kinconv_free(sp.cv);
    free(phiw), free(f), free(phi), free(w);
    fixture_free(&x);
}

static void with_a_mean_field_the_steady_state_is_the_self_consistent_boltzmann_density(void **state)
{
    (void)state;
    mean_field(0);
    mean_field(1);
}

/* No flow, the walls' potential only, D_t / mu_t = D_r / mu_r = kT: the
 * steady state is the Boltzmann density exp(-phi / kT) / Z, exactly for
 * the discrete scheme (every face's Scharfetter-Gummel flux vanishes on
 * it), to the solver's tolerance; the mass kept, f >= 0. */
static void walls_alone(int direct)
{
    const double kT = BOX_KT;
    double *phi;
    fixture x = boltzmann_box(&phi);
    const size_t n = ef_kingrid_size(x.g);
    double *f = malloc(n * sizeof *f), *w = malloc(n * sizeof *w), most = 0;
    for (size_t i = 0; i < n; i++) w[i] = exp(-phi[i] / kT), most = fmax(most, phi[i]);
    const double Z = ef_kingrid_mass(x.g, w);
    for (size_t i = 0; i < n; i++) w[i] /= Z;
    ef_kingrid_uniform(x.g, f);
    ef_kinsolve_grid_def def = { x.g, 0, 1e6, 1.0, 1e-12, 1e-8, 1e-14, 2, 0, NULL, NULL, NULL, NULL, NULL, direct };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    const int rc = ef_kinsolve_grid(&def, f, &st, &err);
    if (rc) print_message("%s\n", err.msg);
    assert_int_equal(rc, 0);
    assert_true(st.steady);
    assert_int_equal(st.lu_factors > 0, direct);
    if (direct) assert_int_equal(st.steps, 0); /* linear: no CVODE step */
    print_message("%s: ", direct ? "steady_solver = lu" : "steady_solver = path");
    double l1 = 0, least = 0;
    for (size_t i = 0; i < n; i++) l1 += fabs(f[i] - w[i]), least = fmin(least, f[i]);
    l1 *= ef_kingrid_volume(x.g);
    const double dm = fabs(ef_kingrid_mass(x.g, f) - 1);
    print_message("phi up to %.1f kT; L1 from exp(-phi/kT)/Z = %.2e (%ld steps, %ld Newton), mass change %.1e, "
                  "least f %.1e\n", most / kT, l1, st.steps, st.newton_steps, dm, least);
    assert_true(most > 5 * kT);
    assert_true(l1 < 1e-8);
    assert_true(dm < 1e-12);
    assert_true(least >= -1e-14);
    free(phi), free(f), free(w);
    fixture_free(&x);
}

static void with_walls_alone_the_steady_state_is_the_boltzmann_density(void **state)
{
    (void)state;
    walls_alone(0);
    walls_alone(1);
}

/* The steady density of a spatially uniform suspension in a linear flow,
 * without translation (a_t = D_t = 0): every cell holds the homogeneous
 * problem, whose exact density is ef_kin_steady_exact's.  The L1 error of the angle
 * cells' averages at nth = 18 .. 144, and its order. */
static void homogeneous_order(const ef_flow_def *fd, const char *what, double *order)
{
    const double box[4] = { 0, 3, 0, 3 };
    const double factor = 0.5, D = 0.005;
    enum { NR = 5 };
    double e[NR];
    int nths[NR] = { 18, 36, 72, 144, 288 };
    for (int i = 0; i < NR; i++) {
        const int nth = nths[i];
        fixture x = make("periodic-channel", box, fd, 3, 3, nth, 0.0, 0.0, factor, D, 1);
        const size_t n = ef_kingrid_size(x.g);
        double *f = malloc(n * sizeof *f);
        ef_kingrid_uniform(x.g, f);
        ef_kinsolve_grid_def def = { x.g, 0, 1e5, 0.1, 1e-12, 1e-8, 1e-14, 1, 0, NULL, NULL, NULL, NULL, NULL, 0 }; /* D_t = 0: cells apart, the path */
        ef_kinsolve_stats st;
        ef_err err = { 0 };
        if (ef_kinsolve_grid(&def, f, &st, &err)) print_message("%s\n", err.msg);
        assert_true(st.steady);
        /* the exact density's average over each angle cell (Simpson on 32 points a cell) */
        ef_flow_sample s;
        ef_flow_eval(x.flow, 1.5, 1.5, &s);
        ef_kin_drift v = ef_kin_jeffery_drift((const double(*)[2])s.J, LAMBDA, factor);
        enum { Q = 32 };
        double *th = malloc((size_t)(nth * Q + 1) * sizeof *th), *fe = malloc((size_t)(nth * Q + 1) * sizeof *fe);
        for (int j = 0; j <= nth * Q; j++) th[j] = M_PI * j / (nth * Q);
        assert_int_equal(ef_kin_steady_exact(&v, D, (size_t)nth * Q + 1, th, fe, &err), 0);
        const double area = 9.0; /* the density per cm^2 of the unit mass */
        e[i] = 0;
        for (size_t c = 0; c < ef_kingrid_cells(x.g); c++)
            for (int k = 0; k < nth; k++) {
                double avg = 0;
                for (int j = 0; j <= Q; j++) avg += (j == 0 || j == Q ? 1 : j % 2 ? 4 : 2) * fe[k * Q + j];
                avg /= 3.0 * Q;
                e[i] += fabs(f[c * nth + k] * area - avg) * (M_PI / nth) / 9.0;
            }
        print_message("%s: nth = %3d  L1 = %.3e  (%ld steps, %ld Newton, %ld GMRES)\n", what, nth, e[i], st.steps,
                      st.newton_steps, st.gmres_iters);
        free(th), free(fe), free(f);
        fixture_free(&x);
    }
    *order = log2(e[NR - 2] / e[NR - 1]);
    for (int i = 1; i < NR; i++) print_message("%s: order %d -> %d: %.3f\n", what, nths[i - 1], nths[i], log2(e[i - 1] / e[i]));
}

static void homogeneous_steady_density_converges_at_second_order_in_theta_in_shear_and_extension(void **state)
{
    (void)state;
    double p;
    ef_flow_def shear = { .kind = "shear", .rate = 1.3 };
    homogeneous_order(&shear, "shear", &p);
    assert_true(p > 1.9 && p < 2.1);
    ef_flow_def ext = { .kind = "extension", .rate = 1.0 };
    homogeneous_order(&ext, "extension", &p);
    assert_true(p > 1.9 && p < 2.1);
}

/* Taylor-Aris: in plane Poiseuille flow of mean speed U between walls H
 * apart, a solute of diffusivity D spreads along the channel, after the
 * transverse transient (time H^2 / D), at D_eff = D + U^2 H^2 / (210 D).
 * The x, y solver with a_t = 1: a band uniform across the channel,
 * Gaussian along it, its variance's growth between t1 = 25 s and t2 = 45 s
 * (the transient's slowest mode is down by exp(-pi^2 D t1 / H^2) = 5e-6)
 * on three grids, h halved each time.  The scheme adds numerical
 * diffusion O(h^2) along x (Scharfetter-Gummel: D (Pe/2) coth(Pe/2)) and
 * errs by O(h^2) in the transverse profile. */
static double taylor_aris_deff(int nx, int ny)
{
    const double box[4] = { 0, 45, 0, 1 }, U = 0.5, D = 0.05, x0 = 5, t1 = 25, t2 = 45;
    ef_flow_def fd = { .kind = "poiseuille", .umax = 1.5 * U, .y0 = 0, .height = 1 };
    fixture x = make("box", box, &fd, nx, ny, 3, 1.0, D, 0.0, 0.0, 2);
    const size_t n = ef_kingrid_size(x.g), nc = ef_kingrid_cells(x.g);
    double *f = malloc(n * sizeof *f), *rho = malloc(nc * sizeof *rho), var[2];
    for (size_t c = 0; c < nc; c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        for (int k = 0; k < 3; k++) f[c * 3 + k] = exp(-0.5 * (cx - x0) * (cx - x0));
    }
    ef_kinsolve_grid_def def = { x.g, t1, 0, 0, 1e-9, 1e-7, 1e-14, 2, 0, NULL, NULL, NULL, NULL, NULL, 0 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    for (int i = 0; i < 2; i++) {
        if (i) def.t_end = t2 - t1;
        if (ef_kinsolve_grid(&def, f, &st, &err)) print_message("%s\n", err.msg);
        assert_int_equal(err.code, 0);
        ef_kingrid_moments(x.g, f, rho, NULL, NULL);
        double m = 0, mx = 0, mxx = 0;
        for (size_t c = 0; c < nc; c++) {
            double cx, cy;
            ef_kingrid_centre(x.g, c, &cx, &cy);
            m += rho[c], mx += rho[c] * cx, mxx += rho[c] * cx * cx;
        }
        var[i] = mxx / m - (mx / m) * (mx / m);
        print_message("  %d x %d: t = %g s: mean x %.6f, variance %.6f (%ld steps)\n", nx, ny, i ? t2 : t1, mx / m,
                      var[i], st.steps);
    }
    free(f), free(rho);
    fixture_free(&x);
    return (var[1] - var[0]) / (2 * (t2 - t1));
}

static void taylor_aris_dispersion_in_plane_poiseuille_flow_at_second_order(void **state)
{
    (void)state;
    const double U = 0.5, D = 0.05, exact = D + U * U / (210 * D);
    double e[3];
    for (int i = 0; i < 3; i++) {
        e[i] = taylor_aris_deff(225 << i, 8 << i);
        print_message("h = %.4f: D_eff = %.7f (exact %.7f, error %.2e)\n", 0.2 / (1 << i), e[i], exact, e[i] - exact);
    }
    const double p = log2((e[1] - e[0]) / (e[2] - e[1])), rich = e[2] + (e[2] - e[1]) / 3;
    print_message("order %.3f; Richardson D_eff = %.7f, %.2e from exact\n", p, rich, fabs(rich / exact - 1));
    assert_true(p > 1.8 && p < 2.2);
    assert_true(fabs(rich / exact - 1) < 1e-3);
    assert_true(fabs(e[2] / exact - 1) < 0.02);
}

/* Limited faces: the operator's columns still add to zero (the mass), a
 * cell at f = 0 gains or keeps (semi-discrete positivity: every face's
 * flux out of a minimum is limited to its upwind one), in the channel's
 * walls with a flow into them and the walls' potential; and 20 s of that
 * flow keep the mass to 1e-12 and f >= 0 to CVODE's tolerance. */
static void limited_faces_keep_the_mass_and_positivity_and_a_wall_leaks_nothing(void **state)
{
    (void)state;
    ef_flow_def fd = { .kind = "uniform", .ux = -3.0, .uy = -2.0 };
    for (int pot = 0; pot < 2; pot++) {
        fixture x = make_lim("channel", CHANNEL, &fd, 58, 10, 6, 0.8, 0.01, 0.5, 0.02, 2, 0.01, 0.04, 1, 0);
        assert_true(ef_kingrid_limited(x.g));
        double *phi = pot ? add_walls(&x, 400) : NULL;
        const size_t n = ef_kingrid_size(x.g);
        double *f = malloc(n * sizeof *f), *df = malloc(n * sizeof *df), *lin = malloc(n * sizeof *lin);
        fill_random(f, n, 11);
        for (size_t i = 0; i < n; i += 7) f[i] = 0; /* minima, some beside each other */
        ef_kingrid_apply(x.g, EF_KG_ALL, f, df);
        double s = 0, a = 0, worst = 0, moved = 0;
        for (size_t i = 0; i < n; i++) {
            s += df[i], a += fabs(df[i]);
            if (f[i] == 0) worst = fmin(worst, df[i]);
        }
        /* the correction is there: A f is not the unlimited (sg) operator's */
        fixture y = make_mu("channel", CHANNEL, &fd, 58, 10, 6, 0.8, 0.01, 0.5, 0.02, 2, 0.01, 0.04);
        double *phy = pot ? add_walls(&y, 400) : NULL;
        ef_kingrid_apply(y.g, EF_KG_ALL, f, lin);
        for (size_t i = 0; i < n; i++) moved += fabs(df[i] - lin[i]);
        print_message("potential %d: sum A f = %.3e of sum |A f| = %.3e; least rate at f = 0: %.3e; "
                      "the limiter moves %.3f of |A f|\n", pot, s, a, worst, moved / a);
        assert_true(fabs(s) < 1e-13 * a);
        assert_true(worst >= 0);
        assert_true(moved > 0.01 * a);
        ef_kingrid_uniform(x.g, f);
        const double m0 = ef_kingrid_mass(x.g, f);
        ef_kinsolve_grid_def def = { x.g, 20.0, 0, 0, 1e-9, 1e-6, 1e-14, 2, 0, NULL, NULL, NULL, NULL, NULL, 0 };
        ef_kinsolve_stats st;
        ef_err err = { 0 };
        if (ef_kinsolve_grid(&def, f, &st, &err)) print_message("%s\n", err.msg);
        assert_int_equal(err.code, 0);
        const double m1 = ef_kingrid_mass(x.g, f);
        double least = INFINITY, most = 0;
        for (size_t i = 0; i < n; i++) least = fmin(least, f[i]), most = fmax(most, f[i]);
        print_message("  20 s: mass change %.2e, f in [%.3g, %.3g], %ld steps\n", fabs(m1 - m0) / m0, least, most,
                      st.steps);
        assert_true(fabs(m1 - m0) < 1e-12 * m0);
        assert_true(least > -1e-6 * most);
        free(f), free(df), free(lin), free(phi), free(phy);
        fixture_free(&x), fixture_free(&y);
    }
    /* in a still fluid there is no numerical diffusion to take back: the
     * limited operator is sg's, its D_t and D_r whole (with the walls'
     * potential, whose drift keeps its exponential fitting) */
    ef_flow_def still = { .kind = "uniform", .ux = 0, .uy = 0 };
    fixture x = make_lim("channel", CHANNEL, &still, 58, 10, 6, 0.8, 0.01, 0.5, 0.02, 2, 0.01, 0.04, 1, 0);
    fixture y = make_mu("channel", CHANNEL, &still, 58, 10, 6, 0.8, 0.01, 0.5, 0.02, 2, 0.01, 0.04);
    double *phx = add_walls(&x, 400), *phy = add_walls(&y, 400);
    const size_t n = ef_kingrid_size(x.g);
    double *f = malloc(n * sizeof *f), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), big = 0, e = 0;
    fill_random(f, n, 13);
    ef_kingrid_apply(x.g, EF_KG_ALL, f, a);
    ef_kingrid_apply(y.g, EF_KG_ALL, f, b);
    for (size_t i = 0; i < n; i++) big = fmax(big, fabs(b[i])), e = fmax(e, fabs(a[i] - b[i]));
    print_message("still fluid, walls: max |A_limited f - A_sg f| = %.2e of %.2e\n", e, big);
    assert_true(e <= 1e-14 * big);
    free(f), free(a), free(b), free(phx), free(phy);
    fixture_free(&x), fixture_free(&y);
}

/* One period of f = 1 + 1/2 sin(2 pi s / L) carried along s (x: a
 * periodic box in a uniform flow; theta: one cell in a solid rotation,
 * g = rate) at a Peclet number of 1e5 per period: the cell averages' L1
 * error against the exact ones (shifted by a period, damped by e^{-D k^2
 * t}) with n cells along s. */
static double advected_error(int theta, int limited, int n)
{
    const double D = 1e-5;
    ef_flow_def uni = { .kind = "uniform", .ux = 1.0, .uy = 0 }, rot = { .kind = "rotation", .rate = 1.0 };
    const double pbox[4] = { 0, 1, 0, 1 }, cell[4] = { -0.5, 0.5, -0.5, 0.5 };
    fixture x = theta ? make_lim("box", cell, &rot, 1, 1, n, 0, 0, 1.0, D, 1, 0, 0, limited, 0)
                      : make_lim("periodic", pbox, &uni, n, 3, 3, 1.0, D, 0, 0, 1, 0, 0, limited, 0);
    const double L = theta ? M_PI : 1.0, k = 2 * M_PI / L, h = L / n, t = L; /* drift 1: one period */
    const size_t nc = ef_kingrid_cells(x.g), nth = (size_t)ef_kingrid_angles(x.g);
    double *f = malloc(nc * nth * sizeof *f);
    /* the cell average of sin(k s) over [s0, s0 + h] */
#define AVG(s0) ((cos(k * (s0)) - cos(k * ((s0) + h))) / (k * h))
    for (size_t c = 0; c < nc; c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        for (size_t j = 0; j < nth; j++) f[c * nth + j] = 1 + 0.5 * AVG(theta ? j * h : cx - 0.5 * h);
    }
    ef_kinsolve_grid_def def = { x.g, t, 0, 0, 1e-9, 1e-10, 1e-13, 1, 0, NULL, NULL, NULL, NULL, NULL, 0 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    if (ef_kinsolve_grid(&def, f, &st, &err)) print_message("%s\n", err.msg);
    assert_int_equal(err.code, 0);
    double e = 0;
    const double damp = exp(-D * k * k * t);
    for (size_t c = 0; c < nc; c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        for (size_t j = 0; j < nth; j++)
            e += fabs(f[c * nth + j] - 1 - 0.5 * damp * AVG(theta ? j * h : cx - 0.5 * h));
    }
#undef AVG
    free(f);
    fixture_free(&x);
    return e / (double)(nc * nth); /* the mean error per cell */
}

static void limited_faces_advect_a_smooth_density_at_second_order_where_sg_is_first_in_x_and_theta(void **state)
{
    (void)state;
    enum { NR = 4 };
    const int ns[NR] = { 16, 32, 64, 128 };
    for (int theta = 0; theta < 2; theta++) {
        double e[2][NR];
        for (int lim = 0; lim < 2; lim++)
            for (int i = 0; i < NR; i++) e[lim][i] = advected_error(theta, lim, ns[i]);
        for (int i = 0; i < NR; i++)
            print_message("%s, %3d cells: L1 error sg %.3e, limited %.3e\n", theta ? "theta" : "x", ns[i], e[0][i],
                          e[1][i]);
        const double p_sg = log2(e[0][NR - 2] / e[0][NR - 1]), p_lim = log2(e[1][NR - 2] / e[1][NR - 1]);
        print_message("%s: order sg %.3f, limited %.3f\n", theta ? "theta" : "x", p_sg, p_lim);
        assert_true(p_sg > 0.8 && p_sg < 1.2);
        assert_true(p_lim > 1.7);
        assert_true(e[1][NR - 1] < 0.05 * e[0][NR - 1]);
    }
}

/* The lag in a solid rotation u = w (-y, x): the particle model is linear
 * there, and its mean position follows the slow root of lambda^2 +
 * Gamma_t lambda = gamma (+-i w): it spirals out at Re lambda = 0.0623 /s
 * (gamma = 50, Gamma_t = 100, w = 5 /s).  The lag's drift a_t u +
 * (a_t^2 / Gamma_t) w^2 r gives a_t^2 w^2 / Gamma_t = 0.0625 /s, the
 * small-inertia limit none.  A blob at r = 1 cm, a quarter turn (0.63 s):
 * over a whole one the sg faces' numerical diffusion spreads it into the
 * walls. */
static double spiral_rate(int lag)
{
    const double gam = 50, Gt = 100, w = 5, a = gam / Gt, D = 0.005, r0 = 1, t = 0.5 * M_PI / (a * w);
    ef_flow_def rot = { .kind = "rotation", .rate = w };
    const double box[4] = { -2.5, 2.5, -2.5, 2.5 };
    /* sg faces: the normal velocity is the same across a face of a
     * rotation, so the upwind flux moves the mean exactly (only the
     * spread is diffused) */
    fixture x = make_lim("box", box, &rot, 50, 50, 3, a, D, 0, 0.01, 2, 0, 0, 0, lag ? a * a / Gt : 0);
    const size_t nc = ef_kingrid_cells(x.g);
    double *f = malloc(nc * 3 * sizeof *f), *rho = malloc(nc * sizeof *rho);
    for (size_t c = 0; c < nc; c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        for (int k = 0; k < 3; k++) f[c * 3 + k] = exp(-((cx - r0) * (cx - r0) + cy * cy) / (2 * 0.2 * 0.2));
    }
    ef_kinsolve_grid_def def = { x.g, t, 0, 0, 1e-9, 1e-7, 1e-12, 2, 0, NULL, NULL, NULL, NULL, NULL, 0 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    if (ef_kinsolve_grid(&def, f, &st, &err)) print_message("%s\n", err.msg);
    assert_int_equal(err.code, 0);
    ef_kingrid_moments(x.g, f, rho, NULL, NULL);
    double m = 0, mx = 0, my = 0;
    for (size_t c = 0; c < nc; c++) {
        double cx, cy;
        ef_kingrid_centre(x.g, c, &cx, &cy);
        m += rho[c], mx += rho[c] * cx, my += rho[c] * cy;
    }
    free(f), free(rho);
    fixture_free(&x);
    return log(hypot(mx / m, my / m) / r0) / t;
}

static void with_the_lag_a_solid_rotation_spirals_out_at_the_particle_models_exact_rate(void **state)
{
    (void)state;
    const double gam = 50, Gt = 100, w = 5;
    /* Re of the slow root, (-Gamma_t + sqrt(Gamma_t^2 + 4 i gamma w)) / 2 */
    const double q = Gt * Gt, p = 4 * gam * w, mod = sqrt(sqrt(q * q + p * p));
    const double exact = 0.5 * (-Gt + mod * cos(0.5 * atan2(p, q)));
    const double lag = spiral_rate(1), none = spiral_rate(0);
    print_message("spiral rate: exact %.6f /s, lag %.6f (%.2e relative), small-inertia limit %.2e\n", exact, lag,
                  fabs(lag / exact - 1), none);
    assert_true(fabs(lag / exact - 1) < 0.01);
    assert_true(fabs(none) < 0.01 * exact);
}

static void a_nan_in_the_operator_stops_cvode_with_its_flag(void **state)
{
    (void)state;
    ef_flow_def fd = { .kind = "uniform", .ux = NAN, .uy = 0 };
    const double box[4] = { 0, 3, 0, 3 };
    fixture x = make("box", box, &fd, 3, 3, 6, 1.0, 0.1, 0.5, 0.01, 1);
    double f[54];
    ef_kingrid_uniform(x.g, f);
    ef_kinsolve_grid_def def = { x.g, 1.0, 0, 0, 1e-9, 1e-6, 1e-14, 1, 0, NULL, NULL, NULL, NULL, NULL, 0 };
    ef_kinsolve_stats st;
    ef_err err = { 0 };
    assert_int_not_equal(ef_kinsolve_grid(&def, f, &st, &err), 0);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "CVODE flag"));
    fixture_free(&x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_wall_leaks_nothing_and_the_mass_is_kept_to_1e12_with_the_flow_driving_into_it),
        cmocka_unit_test(the_preconditioner_is_the_exact_inverse_of_its_line_factors_on_open_broken_and_cyclic_lines),
        cmocka_unit_test(with_a_potential_every_angle_s_factor_is_the_exact_inverse),
        cmocka_unit_test(the_operators_triplets_are_the_operator_walled_periodic_and_in_a_potential),
        cmocka_unit_test(the_fluid_is_counted_in_its_connected_pieces),
        cmocka_unit_test(the_walls_potential_is_the_particle_models_ghost_energy),
        cmocka_unit_test(the_walls_free_energy_is_the_cells_mean_boltzmann_weight),
        cmocka_unit_test(with_walls_alone_the_steady_state_is_the_boltzmann_density),
        cmocka_unit_test(the_fft_convolution_is_the_direct_pair_sum_walled_and_periodic),
        cmocka_unit_test(the_mean_field_kernel_integrates_u_over_the_cells),
        cmocka_unit_test(the_operator_in_a_potential_is_the_same_computed_or_stored),
        cmocka_unit_test(with_a_mean_field_the_steady_state_is_the_self_consistent_boltzmann_density),
        cmocka_unit_test(homogeneous_steady_density_converges_at_second_order_in_theta_in_shear_and_extension),
        cmocka_unit_test(taylor_aris_dispersion_in_plane_poiseuille_flow_at_second_order),
        cmocka_unit_test(limited_faces_keep_the_mass_and_positivity_and_a_wall_leaks_nothing),
        cmocka_unit_test(limited_faces_advect_a_smooth_density_at_second_order_where_sg_is_first_in_x_and_theta),
        cmocka_unit_test(with_the_lag_a_solid_rotation_spirals_out_at_the_particle_models_exact_rate),
        cmocka_unit_test(a_nan_in_the_operator_stops_cvode_with_its_flag),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
