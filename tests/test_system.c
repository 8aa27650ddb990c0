/* The system's sums against independent ones: the acceleration of a pair
 * is F/(m N) and falls to 2/3 of it when a distant third particle joins
 * (the 1/N of MODEL.md counts mobile particles); forces, torques and energy
 * of a dense random box and of particles against the channel's walls equal
 * a brute-force sum over every pair and every ghost, ghosts at
 * eps0 x wall_factor (so the cell list misses no pair); the channel has the
 * ghosts that spacing l/2 gives each wall; the pair potential vanishes
 * beyond its cut-off for any angles and is below 1e-40 at q = 0.99; random
 * placement overlaps nothing; the fluid domain's walls are strict.  The
 * periodic kinds: the same sums with every separation at its nearest image
 * (positions unwrapped, spread over several cells), placement overlapping
 * nothing across a seam, wrapping with image counts, and a period below
 * three cutoffs refused.  The orientations' cos and sin, many at once,
 * within 4 ulp of libm's and the same bits wherever a range starts.  Links
 * the model library alone. */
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
#include "ef_init.h"
#include "ef_potential.h"
#include "ef_system.h"
#include "ef_trig.h"

typedef struct fixture {
    ef_flow *flow;
    ef_domain *dom;
    ef_system *sys;
} fixture;

static void open_system(fixture *f, const ef_model *m, const ef_domain_def *dd)
{
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "uniform" };
    f->flow = ef_flow_create(&fd, &err);
    f->dom = ef_domain_create(dd, &err);
    assert_non_null(f->flow);
    assert_non_null(f->dom);
    f->sys = ef_system_create(m, f->flow, f->dom, &err);
    if (!f->sys) print_error("%s\n", err.msg);
    assert_non_null(f->sys);
}

static void close_system(fixture *f)
{
    ef_system_free(f->sys);
    ef_domain_free(f->dom);
    ef_flow_free(f->flow);
}

static ef_model particles(size_t n)
{
    return (ef_model){ .n = n, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .eps0 = 37.0, .wall_factor = 10 };
}

static void close_to(double got, double want, double tol, const char *what)
{
    if (!(fabs(got - want) <= tol * fmax(1.0, fabs(want)))) {
        print_error("%s: %.17g, expected %.17g\n", what, got, want);
        fail();
    }
}

static void pair_acceleration_is_the_force_over_m_n_and_two_thirds_of_it_beside_a_distant_third(void **state)
{
    (void)state;
    /* a pair inside each other's support, angles not aligned */
    const double xi = 0.31, yi = 0.17, ti = 0.4, xj = 0.62, yj = 0.29, tj = 1.3;
    ef_bp_shape sh = ef_bp_shape_make(0.49, 0.25);
    ef_pair p;
    double th[2] = { ti, tj }, cs[4]; /* the orientations as the system takes them */
    ef_trig_cs(th, 1, 2, cs);
    assert_true(ef_bp_pair(&sh, 37.0, xj - xi, yj - yi, cs[0], cs[1], cs[2], cs[3], &p));
    assert_true(p.U > 1e-3);
    for (size_t n = 2; n <= 3; n++) {
        ef_model m = particles(n);
        fixture f;
        open_system(&f, &m, &(ef_domain_def){ .kind = "none" });
        double y[18] = { xi, yi, 0, 0, ti, 0, xj, yj, 0, 0, tj, 0, 40.0, -30.0, 0, 0, 2.0, 0 };
        double acc[9];
        double U = ef_system_forces(f.sys, y, acc);
        const double N = (double)n; /* the mobile particles; the third is far out of reach */
        close_to(acc[0], p.fx / (m.m * N), 1e-14, "F_x / (m N) on i");
        close_to(acc[1], p.fy / (m.m * N), 1e-14, "F_y / (m N) on i");
        close_to(acc[2], p.ti / (m.I * N), 1e-14, "torque / (I N) on i");
        close_to(acc[3], -p.fx / (m.m * N), 1e-14, "F_x / (m N) on j");
        close_to(acc[4], -p.fy / (m.m * N), 1e-14, "F_y / (m N) on j");
        close_to(acc[5], p.tj / (m.I * N), 1e-14, "torque / (I N) on j");
        close_to(U, p.U / N, 1e-14, "potential energy U / N");
        if (n == 3) assert_true(acc[6] == 0 && acc[7] == 0 && acc[8] == 0);
        close_system(&f);
    }
}

/* Pairwise coupling gives each pair its full eps0: the pair's acceleration
 * is F/m and its energy U whatever N is (2, 3, 50: the others far out of
 * reach), a ghost's push does not fall with N either, and the stiffest
 * contact's frequency is N's own only under mean-field coupling (it falls as
 * 1/sqrt(N)). */
static void pairwise_coupling_gives_a_pair_the_same_force_at_any_n(void **state)
{
    (void)state;
    const double xi = 0.31, yi = 0.17, ti = 0.4, xj = 0.62, yj = 0.29, tj = 1.3;
    ef_bp_shape sh = ef_bp_shape_make(0.49, 0.25);
    ef_pair p;
    double th[2] = { ti, tj }, cs[4]; /* the orientations as the system takes them */
    ef_trig_cs(th, 1, 2, cs);
    assert_true(ef_bp_pair(&sh, 37.0, xj - xi, yj - yi, cs[0], cs[1], cs[2], cs[3], &p));
    const size_t ns[3] = { 2, 3, 50 };
    double first[7] = { 0 };
    for (int k = 0; k < 3; k++) {
        size_t n = ns[k];
        ef_model m = particles(n);
        m.coupling = ef_system_coupling("pairwise");
        fixture f;
        open_system(&f, &m, &(ef_domain_def){ .kind = "none" });
        double *y = calloc(6 * n, sizeof *y), *acc = malloc(3 * n * sizeof *acc);
        y[0] = xi, y[1] = yi, y[4] = ti, y[6] = xj, y[7] = yj, y[10] = tj;
        for (size_t q = 2; q < n; q++) y[6 * q] = 40.0 + 3.0 * (double)q, y[6 * q + 1] = -30.0;
        double U = ef_system_forces(f.sys, y, acc);
        close_to(acc[0], p.fx / m.m, 1e-14, "F_x / m on i");
        close_to(acc[1], p.fy / m.m, 1e-14, "F_y / m on i");
        close_to(acc[2], p.ti / m.I, 1e-14, "torque / I on i");
        close_to(acc[3], -p.fx / m.m, 1e-14, "F_x / m on j");
        close_to(acc[5], p.tj / m.I, 1e-14, "torque / I on j");
        close_to(U, p.U, 1e-14, "potential energy U");
        double now[7] = { acc[0], acc[1], acc[2], acc[3], acc[4], acc[5], U };
        for (int c = 0; c < 7; c++) {
            if (k == 0) first[c] = now[c];
            assert_true(now[c] == first[c]); /* the same bits at every N */
        }
        free(y), free(acc);
        close_system(&f);
    }
    const char *which;
    ef_err err = { 0 };
    ef_model a = particles(2), b = particles(1000);
    double mf2 = ef_system_stiffest_contact(&a, &which, &err), mf1000 = ef_system_stiffest_contact(&b, &which, &err);
    a.coupling = b.coupling = EF_COUPLING_PAIRWISE;
    double pw2 = ef_system_stiffest_contact(&a, &which, &err), pw1000 = ef_system_stiffest_contact(&b, &which, &err);
    print_message("stiffest contact (rad/s): mean-field %.6g (N = 2), %.6g (N = 1000); pairwise %.6g, %.6g\n",
                  mf2, mf1000, pw2, pw1000);
    close_to(pw1000, pw2, 1e-12, "pairwise: the stiffest contact at N = 1000 and 2");
    close_to(mf1000, mf2 * sqrt(2.0 / 1000.0), 1e-9, "mean-field: it falls as 1/sqrt(N)");
    close_to(pw2, mf2 * sqrt(2.0), 1e-9, "pairwise at N = 2 is mean-field's times sqrt(2)");
}

/* acc and U by brute force over every pair and every ghost, each
 * separation at its nearest image along a periodic direction. */
static double brute_force(const ef_system *sys, const ef_model *m, const double *y, double *acc)
{
    const double *g;
    size_t ng = ef_system_ghosts(sys, &g);
    double L[2];
    ef_domain_periods(ef_system_domain(sys), L);
    ef_bp_shape sh = ef_bp_shape_make(m->l, m->d);
    double U = 0;
    memset(acc, 0, 3 * m->n * sizeof *acc);
    for (size_t i = 0; i < m->n; i++) {
        const double *a = y + 6 * i;
        ef_pair p;
        for (size_t j = i + 1; j < m->n; j++) {
            const double *b = y + 6 * j;
            if (!ef_bp_pair(&sh, m->eps0, ef_domain_min_image(b[0] - a[0], L[0]),
                            ef_domain_min_image(b[1] - a[1], L[1]), cos(a[4]), sin(a[4]), cos(b[4]), sin(b[4]), &p))
                continue;
            U += p.U;
            acc[3 * i] += p.fx, acc[3 * i + 1] += p.fy, acc[3 * i + 2] += p.ti;
            acc[3 * j] -= p.fx, acc[3 * j + 1] -= p.fy, acc[3 * j + 2] += p.tj;
        }
        for (size_t k = 0; k < ng; k++) {
            const double *q = g + 3 * k;
            if (!ef_bp_pair(&sh, m->eps0 * m->wall_factor, ef_domain_min_image(q[0] - a[0], L[0]),
                            ef_domain_min_image(q[1] - a[1], L[1]), cos(a[4]), sin(a[4]), cos(q[2]), sin(q[2]), &p))
                continue;
            U += p.U;
            acc[3 * i] += p.fx, acc[3 * i + 1] += p.fy, acc[3 * i + 2] += p.ti;
        }
    }
    const double N = (double)m->n;
    for (size_t i = 0; i < m->n; i++)
        acc[3 * i] /= m->m * N, acc[3 * i + 1] /= m->m * N, acc[3 * i + 2] /= m->I * N;
    return U / N;
}

/* n particles uniform in the box [x0, x1] x [y0, y1], angles uniform: a
 * dense set overlaps (which the forces do not mind), so pairs at every
 * distance up to the cut-off occur, across cells. */
static void scatter(gsl_rng *r, size_t n, const double *box, double *y)
{
    for (size_t i = 0; i < n; i++) {
        double *p = y + 6 * i;
        p[0] = box[0] + (box[1] - box[0]) * gsl_rng_uniform(r);
        p[1] = box[2] + (box[3] - box[2]) * gsl_rng_uniform(r);
        p[2] = p[3] = p[5] = 0;
        p[4] = 2 * M_PI * gsl_rng_uniform(r);
    }
}

static void compare_with_brute_force(const ef_domain_def *dd, const double *box, size_t n, unsigned long seed,
                                     int *pairs_seen)
{
    ef_model m = particles(n);
    fixture f;
    open_system(&f, &m, dd);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, seed);
    double *y = malloc(6 * n * sizeof *y), *a = malloc(3 * n * sizeof *a), *b = malloc(3 * n * sizeof *b);
    for (int trial = 0; trial < 5; trial++) {
        scatter(r, n, box, y);
        double U = ef_system_forces(f.sys, y, a), Ub = brute_force(f.sys, &m, y, b);
        close_to(U, Ub, 1e-12, "potential energy");
        double scale = 0;
        for (size_t k = 0; k < 3 * n; k++) scale = fmax(scale, fabs(b[k]));
        for (size_t k = 0; k < 3 * n; k++)
            if (fabs(a[k] - b[k]) > 1e-12 * scale) {
                print_error("particle %zu component %zu: %.17g, brute force %.17g\n", k / 3, k % 3, a[k], b[k]);
                fail();
            }
        size_t walls, contacts = ef_system_contacts(f.sys, y, &walls);
        pairs_seen[0] += (int)contacts, pairs_seen[1] += (int)walls;
    }
    free(y), free(a), free(b);
    gsl_rng_free(r);
    close_system(&f);
}

static void forces_torques_and_energy_equal_a_brute_force_sum_over_every_pair_and_ghost(void **state)
{
    (void)state;
    int seen[2] = { 0, 0 };
    /* a box (cells 0.69 cm) and the channel near its divider and outer walls */
    const double box[4] = { 0.0, 5.1, 0.0, 3.7 };
    compare_with_brute_force(&(ef_domain_def){ "box", 0.0, 5.1, 0.0, 3.7 }, box, 200, 11, seen);
    const double strip[4] = { 2.0, 8.0, 1.6, 3.4 };
    compare_with_brute_force(&(ef_domain_def){ .kind = "channel" }, strip, 120, 12, seen);
    const double corner[4] = { 26.0, 29.0, 0.0, 5.0 };
    compare_with_brute_force(&(ef_domain_def){ .kind = "channel" }, corner, 80, 13, seen);
    /* and without walls, where the grid follows the particles */
    compare_with_brute_force(&(ef_domain_def){ .kind = "none" }, box, 150, 14, seen);
    print_message("%d pair and %d wall contacts compared\n", seen[0], seen[1]);
    assert_true(seen[0] > 1000 && seen[1] > 100);
}

static void periodic_forces_equal_the_brute_force_sum_at_the_nearest_image_of_unwrapped_positions(void **state)
{
    (void)state;
    int seen[2] = { 0, 0 };
    /* a periodic cell of 7 x 5 cells 0.73 x 0.74 cm (cutoff 0.69), positions
     * unwrapped over 3 x 3 periods, so that binning takes them modulo the
     * period; and a periodic channel, its walls' ghosts across the seam */
    const double spread[4] = { -5.1, 10.2, -3.7, 7.4 };
    compare_with_brute_force(&(ef_domain_def){ "periodic", 0.0, 5.1, 0.0, 3.7 }, spread, 200, 15, seen);
    const double strip[4] = { -5.1, 10.2, 0.05, 3.65 };
    compare_with_brute_force(&(ef_domain_def){ "periodic-channel", 0.0, 5.1, 0.0, 3.7 }, strip, 150, 16, seen);
    /* the smallest period allowed, three cells across */
    const double small[4] = { -2.1, 4.2, -2.1, 4.2 };
    compare_with_brute_force(&(ef_domain_def){ "periodic", 0.0, 2.08, 0.0, 2.1 }, small, 40, 17, seen);
    print_message("%d pair and %d wall contacts compared\n", seen[0], seen[1]);
    assert_true(seen[0] > 1000 && seen[1] > 50);
}

/* The neighbour lists kept between calls: 40 small random moves (each
 * particle up to 0.02 cm and 0.1 rad a move, so the lists hold for a few
 * moves and are rebuilt when someone has gone skin/2), in a box with walls
 * and in a periodic cell.  After every move the forces equal the brute-force
 * sum, and they are the same bits as a fresh system's built at that very
 * state: the sums do not depend on when the lists were built (what makes a
 * resumed run repeat the uninterrupted one). */
static void forces_through_small_moves_equal_brute_force_and_a_fresh_build_bit_for_bit(void **state)
{
    (void)state;
    const ef_domain_def doms[2] = { { "box", 0.0, 9.0, 0.0, 6.0 }, { "periodic", 0.0, 5.1, 0.0, 3.7 } };
    const double boxes[2][4] = { { 0.1, 8.9, 0.1, 5.9 }, { -5.1, 10.2, -3.7, 7.4 } };
    const size_t n = 300;
    for (int d = 0; d < 2; d++) {
        ef_model m = particles(n);
        fixture f, g;
        open_system(&f, &m, &doms[d]);
        gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
        gsl_rng_set(r, 31 + (unsigned long)d);
        double *y = malloc(6 * n * sizeof *y), *a = malloc(3 * n * sizeof *a), *b = malloc(3 * n * sizeof *b),
               *c = malloc(3 * n * sizeof *c);
        scatter(r, n, boxes[d], y);
        long builds = 0;
        for (int move = 0; move < 40; move++) {
            for (size_t i = 0; i < n; i++) {
                y[6 * i] += 0.02 * (2 * gsl_rng_uniform(r) - 1);
                y[6 * i + 1] += 0.02 * (2 * gsl_rng_uniform(r) - 1);
                y[6 * i + 4] += 0.1 * (2 * gsl_rng_uniform(r) - 1);
            }
            double U = ef_system_forces(f.sys, y, a), Ub = brute_force(f.sys, &m, y, b);
            close_to(U, Ub, 1e-12, "potential energy after a move");
            double scale = 0;
            for (size_t k = 0; k < 3 * n; k++) scale = fmax(scale, fabs(b[k]));
            for (size_t k = 0; k < 3 * n; k++)
                if (fabs(a[k] - b[k]) > 1e-12 * scale) {
                    print_error("move %d, particle %zu component %zu: %.17g, brute force %.17g\n", move, k / 3,
                                k % 3, a[k], b[k]);
                    fail();
                }
            open_system(&g, &m, &doms[d]);
            double Uf = ef_system_forces(g.sys, y, c);
            assert_true(Uf == U);
            assert_memory_equal(a, c, 3 * n * sizeof *a);
            close_system(&g);
        }
        long evals;
        double secs;
        ef_system_work(f.sys, &evals, &secs, &builds);
        print_message("%s: 40 moves, %ld list builds\n", doms[d].kind, builds);
        assert_true(builds > 3 && builds < 30); /* the lists were kept, and renewed */
        free(y), free(a), free(b), free(c);
        gsl_rng_free(r);
        close_system(&f);
    }
}

/* Threads do not change a bit: forces, energy, contacts and the drift of
 * 6000 particles (above every loop's threshold for threads) in a walled box
 * at 1, 2 and 3 threads, and again after a move that keeps the lists. */
static void forces_and_drift_are_the_same_bits_on_one_two_and_three_threads(void **state)
{
    (void)state;
    const size_t n = 6000;
    const ef_domain_def dom = { "box", 0.0, 60.0, 0.0, 30.0 };
    const double box[4] = { 0.1, 59.9, 0.1, 29.9 };
    ef_model m = particles(n);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 77);
    double *y = malloc(6 * n * sizeof *y), *acc[3], *dy[3];
    scatter(r, n, box, y);
    for (size_t i = 0; i < n; i++) y[6 * i + 2] = gsl_rng_uniform(r), y[6 * i + 5] = gsl_rng_uniform(r);
    double U[3];
    size_t contacts[3];
    for (int t = 0; t < 3; t++) {
        fixture f;
        open_system(&f, &m, &dom);
        ef_system_set_threads(f.sys, t + 1);
        assert_int_equal(ef_system_threads(f.sys), t + 1);
        acc[t] = malloc(3 * n * sizeof *acc[t]);
        dy[t] = malloc(6 * n * sizeof *dy[t]);
        ef_system_forces(f.sys, y, acc[t]);
        for (size_t i = 0; i < n; i++) y[6 * i] += 1e-3; /* within the skin: the lists stay */
        U[t] = ef_system_forces(f.sys, y, acc[t]);
        contacts[t] = ef_system_contacts(f.sys, y, NULL);
        ef_system_drift(f.sys, y, dy[t], EF_DRIFT_OU_DAMPING);
        for (size_t i = 0; i < n; i++) y[6 * i] -= 1e-3;
        close_system(&f);
    }
    print_message("%zu contacts, U = %.17g\n", contacts[0], U[0]);
    assert_true(contacts[0] > 1000);
    for (int t = 1; t < 3; t++) {
        assert_true(U[t] == U[0]);
        assert_int_equal(contacts[t], contacts[0]);
        assert_memory_equal(acc[t], acc[0], 3 * n * sizeof *acc[0]);
        assert_memory_equal(dy[t], dy[0], 6 * n * sizeof *dy[0]);
    }
    for (int t = 0; t < 3; t++) free(acc[t]), free(dy[t]);
    free(y);
    gsl_rng_free(r);
}

/* The part of a sub-domain (ef_decomp's invariant): the particles of a
 * slab and every other within a halo width of it, listed in model order in
 * a part system, get the whole system's forces bit for bit in the slab,
 * for a walled and an x-periodic box (the halo across the seam), after the
 * part shrinks and grows again; a halo narrower than the cutoff does not
 * (so the comparison can fail).  The coupling's N stays the model's. */
static void one_slab(const ef_domain_def *dd, size_t n, double x0, double x1, double halo, double period,
                     int *same, size_t *owned_out, size_t *halo_out)
{
    ef_model m = particles(n);
    m.coupling = EF_COUPLING_MEAN_FIELD;
    fixture f;
    open_system(&f, &m, dd);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 4242);
    const double box[4] = { dd->xmin + 0.1, dd->xmax - 0.1, dd->ymin + 0.1, dd->ymax - 0.1 };
    double *y = malloc(6 * n * sizeof *y), *acc = malloc(3 * n * sizeof *acc);
    double *ly = malloc(6 * n * sizeof *ly), *lacc = malloc(3 * n * sizeof *lacc);
    size_t *from = malloc(n * sizeof *from);
    scatter(r, n, box, y);
    ef_system_forces(f.sys, y, acc);
    ef_err err = { 0 };
    ef_system *part = ef_system_create_part(&m, 0, ef_system_flow(f.sys), ef_system_domain(f.sys), &err);
    assert_non_null(part);
    size_t nloc = 0, owned = 0;
    for (int round = 0; round < 2; round++) { /* all, then the slab: a count that shrinks, then the slab again */
        if (round == 0) {
            assert_int_equal(ef_system_set_count(part, n), 0);
            ef_system_forces(part, y, lacc);
        }
        nloc = owned = 0;
        for (size_t i = 0; i < n; i++) {
            double x = y[6 * i];
            if (period > 0) x -= period * floor((x - dd->xmin) / period);
            int in = x >= x0 && x < x1;
            double gap = in ? 0 : fmin(fabs(x - x0), fabs(x - x1));
            if (period > 0) gap = fmin(gap, fmin(fabs(x - period - x0), fabs(x + period - x1)));
            if (!in && !(gap < halo)) continue;
            memcpy(ly + 6 * nloc, y + 6 * i, 6 * sizeof *y);
            from[nloc++] = in ? i : SIZE_MAX;
            owned += in;
        }
        assert_int_equal(ef_system_set_count(part, nloc), 0);
        assert_int_equal(ef_system_count(part), nloc);
        ef_system_forces(part, ly, lacc);
    }
    *same = 1;
    for (size_t l = 0; l < nloc; l++)
        if (from[l] != SIZE_MAX && memcmp(lacc + 3 * l, acc + 3 * from[l], 3 * sizeof *acc)) *same = 0;
    *owned_out = owned, *halo_out = nloc - owned;
    ef_system_free(part);
    close_system(&f);
    free(y), free(acc), free(ly), free(lacc), free(from);
    gsl_rng_free(r);
}

static void a_slab_with_its_halo_in_model_order_gets_the_whole_systems_forces_bit_for_bit(void **state)
{
    (void)state;
    const size_t n = 3000;
    const double cutoff = ef_bp_cutoff(0.49);
    const ef_domain_def walled = { "box", 0.0, 40.0, 0.0, 30.0 };
    const ef_domain_def periodic = { "periodic", 0.0, 40.0, 0.0, 30.0 };
    int same;
    size_t owned, halo;
    one_slab(&walled, n, 12.0, 25.0, 1.2 * cutoff, 0.0, &same, &owned, &halo);
    print_message("walled: %zu owned, %zu in the halo\n", owned, halo);
    assert_true(owned > 500 && halo > 50);
    assert_true(same);
    one_slab(&periodic, n, 0.0, 9.0, 1.2 * cutoff, 40.0, &same, &owned, &halo); /* its halo wraps */
    print_message("periodic: %zu owned, %zu in the halo\n", owned, halo);
    assert_true(owned > 300 && halo > 50);
    assert_true(same);
    one_slab(&walled, n, 12.0, 25.0, 0.5 * cutoff, 0.0, &same, &owned, &halo);
    assert_false(same); /* partners beyond half a cutoff are missing */
}

static void the_channel_has_the_ghosts_of_spacing_l_over_2_on_every_wall(void **state)
{
    (void)state;
    /* MODEL.md: Omega = [0,29] x [0,5] minus the divider [2.5,26.5] x [2.25,2.75];
     * ceil(length / (l/2)) ghosts a segment, l = 0.49 */
    const double len[8] = { 29, 5, 29, 5, 24, 0.5, 24, 0.5 };
    size_t want = 0;
    for (int k = 0; k < 8; k++) want += (size_t)ceil(len[k] / (0.49 / 2));
    ef_model m = particles(1);
    fixture f;
    open_system(&f, &m, &(ef_domain_def){ .kind = "channel" });
    const double *g;
    size_t ng = ef_system_ghosts(f.sys, &g);
    print_message("%zu ghosts, expected %zu\n", ng, want);
    assert_int_equal(ng, want);
    assert_int_equal(want, 482);
    /* every ghost on a wall, parallel to it, and no gap wider than l/2 */
    const ef_domain_segment *w;
    size_t nw = ef_domain_walls(f.dom, &w);
    for (size_t k = 0; k < ng; k++) {
        const double *q = g + 3 * k;
        int on = 0;
        for (size_t s = 0; s < nw && !on; s++) {
            double dx = w[s].x1 - w[s].x0, dy = w[s].y1 - w[s].y0;
            double cross = (q[0] - w[s].x0) * dy - (q[1] - w[s].y0) * dx;
            double along = ((q[0] - w[s].x0) * dx + (q[1] - w[s].y0) * dy) / (dx * dx + dy * dy);
            on = fabs(cross) < 1e-12 && along > -1e-12 && along < 1 && fabs(sin(q[2] - atan2(dy, dx))) < 1e-12;
        }
        assert_true(on);
        const double *n2 = g + 3 * ((k + 1) % ng);
        double gap = hypot(n2[0] - q[0], n2[1] - q[1]);
        if (fabs(n2[2] - q[2]) < 1e-12) assert_true(gap <= 0.49 / 2 + 1e-12);
    }
    close_system(&f);
}

/* distance in units in the last place between two doubles of one sign */
static uint64_t ulps(double a, double b)
{
    int64_t ia, ib;
    memcpy(&ia, &a, sizeof ia);
    memcpy(&ib, &b, sizeof ib);
    if (ia < 0) ia = INT64_MIN - ia; /* the doubles' order on the integers */
    if (ib < 0) ib = INT64_MIN - ib;
    return ia > ib ? (uint64_t)(ia - ib) : (uint64_t)(ib - ia);
}

static void cos_and_sin_of_many_angles_are_within_4_ulp_and_the_same_bits_at_any_offset_or_count(void **state)
{
    (void)state;
    enum { N = 1003, STRIDE = 6 };
    double *th = malloc(STRIDE * N * sizeof *th), *cs = malloc(2 * N * sizeof *cs), *part = malloc(2 * N * sizeof *part);
    assert_non_null(th), assert_non_null(cs), assert_non_null(part);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 11);
    for (size_t i = 0; i < N; i++) /* small angles, whole turns, and continuous angles far from 0 */
        th[STRIDE * i] = i % 3 == 0 ? 7 * (gsl_rng_uniform(r) - 0.5)
                         : i % 3 == 1 ? (double)(i % 40) * M_PI / 4
                                      : 2e4 * (gsl_rng_uniform(r) - 0.5);
    ef_trig_cs(th, STRIDE, N, cs);
    uint64_t worst = 0;
    for (size_t i = 0; i < N; i++) {
        const double c = cos(th[STRIDE * i]), s = sin(th[STRIDE * i]);
        /* 4 ulp of the value, or of 1 where the value is nearly 0 */
        uint64_t uc = fabs(c) < 1e-3 ? (uint64_t)(fabs(cs[2 * i] - c) / 0x1p-52) : ulps(cs[2 * i], c);
        uint64_t us = fabs(s) < 1e-3 ? (uint64_t)(fabs(cs[2 * i + 1] - s) / 0x1p-52) : ulps(cs[2 * i + 1], s);
        if (uc > worst) worst = uc;
        if (us > worst) worst = us;
    }
    assert_true(worst <= 4);
    /* a thread's range or a rank's part starts anywhere and holds any count */
    const size_t offs[] = { 1, 3, 7, 8, 13 }, counts[] = { 1, 5, 8, 9, 64, 500 };
    for (size_t a = 0; a < sizeof offs / sizeof *offs; a++)
        for (size_t b = 0; b < sizeof counts / sizeof *counts; b++) {
            ef_trig_cs(th + STRIDE * offs[a], STRIDE, counts[b], part);
            assert_memory_equal(part, cs + 2 * offs[a], 2 * counts[b] * sizeof *part);
        }
    gsl_rng_free(r);
    free(th), free(cs), free(part);
}

static void the_potential_vanishes_beyond_its_cutoff_for_any_angles_and_is_below_1e_40_at_q_099(void **state)
{
    (void)state;
    const double l = 0.49, d = 0.25;
    ef_bp_shape sh = ef_bp_shape_make(l, d);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 4321);
    ef_pair p;
    int inside = 0;
    for (int k = 0; k < 100000; k++) {
        double phi = 2 * M_PI * gsl_rng_uniform(r), ti = 2 * M_PI * gsl_rng_uniform(r);
        double tj = 2 * M_PI * gsl_rng_uniform(r);
        double D = (1 + 1e-9) * ef_bp_cutoff(l);
        assert_int_equal(ef_bp_pair(&sh, 1.0, D * cos(phi), D * sin(phi), cos(ti), sin(ti), cos(tj), sin(tj), &p), 0);
        /* and the bound is tight: parallel particles along their axis interact
         * just inside it (q = D^2 / (2 l^2)) */
        D = (1 - 1e-6) * ef_bp_cutoff(l);
        inside += ef_bp_pair(&sh, 1.0, D * cos(ti), D * sin(ti), cos(ti), sin(ti), cos(ti), sin(ti), &p);
    }
    assert_int_equal(inside, 100000);
    /* q = 0.99 along the common axis: D^2 = 0.99 * 2 l^2; U = a e^-99, a = eps0 / sqrt(1 - lambda^2) */
    double D = sqrt(0.99 * 2) * l;
    assert_int_equal(ef_bp_pair(&sh, 1.0, D, 0, 1, 0, 1, 0, &p), 1);
    double lam = (l * l - d * d) / (l * l + d * d);
    close_to(p.U, exp(-99.0) / sqrt(1 - lam * lam), 1e-9, "U at q = 0.99");
    assert_true(p.U < 1e-40);
    gsl_rng_free(r);
}

static void random_placement_overlaps_no_particle_and_no_wall(void **state)
{
    (void)state;
    const ef_domain_def doms[4] = { { "box", 0.0, 4.1, 0.0, 2.9 }, { .kind = "channel" },
                                    { "periodic", 0.0, 4.1, 0.0, 2.9 }, { "periodic-channel", 0.0, 4.1, 0.0, 2.9 } };
    /* area fractions 0.12, 0.04, 0.12, 0.12: below the jam near 0.15 */
    const size_t ns[4] = { 15, 60, 15, 15 };
    for (int k = 0; k < 4; k++) {
        ef_model m = particles(ns[k]);
        fixture f;
        open_system(&f, &m, &doms[k]);
        double *y = malloc(6 * m.n * sizeof *y);
        ef_err err = { 0 };
        assert_int_equal(ef_init_random(&m, f.dom, 20261215u + (unsigned)k, y, &err), 0);
        size_t walls, pairs = ef_system_contacts(f.sys, y, &walls);
        assert_int_equal(pairs, 0);
        assert_int_equal(walls, 0);
        assert_int_equal(ef_system_first_outside(f.sys, y), -1);
        free(y);
        close_system(&f);
    }
}

/* every kind's first_outside, the one-call check of every step, against its contains point by point */
static void the_first_point_outside_is_the_first_that_contains_refuses_for_every_kind(void **state)
{
    (void)state;
    ef_err err = { 0 };
    const ef_domain_def defs[] = { { .kind = "none" }, { "box", -1.3, 2.1, 0.4, 1.9 }, { .kind = "channel" },
                                   { "periodic", -1.3, 2.1, 0.4, 1.9 }, { "periodic-channel", -1.3, 2.1, 0.4, 1.9 } };
    enum { N = 400 };
    double p[3 * N];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    for (size_t d = 0; d < sizeof defs / sizeof *defs; d++) {
        ef_domain *dom = ef_domain_create(&defs[d], &err);
        assert_non_null(dom);
        int seen = 0; /* trials whose first refused point is not the first point */
        for (int trial = 0; trial < 200; trial++) {
            gsl_rng_set(r, 100 * d + (unsigned long)trial);
            /* inside the domain's rectangle but for a few on its walls (x = xmin, y = ymax) or NaN,
             * so that the first refused falls anywhere; the channel's divider refuses some too */
            const int ch = d == 2;
            const double x0 = ch ? 0 : -1.3, x1 = ch ? 29 : 2.1, y0 = ch ? 0 : 0.4, y1 = ch ? 5 : 1.9;
            for (size_t i = 0; i < N; i++) {
                const double u = gsl_rng_uniform(r);
                p[3 * i] = u < 0.002 ? NAN : u < 0.004 ? x0 : x0 + 0.01 + (x1 - x0 - 0.02) * gsl_rng_uniform(r);
                p[3 * i + 1] = u > 0.998 ? y1 : y0 + 0.01 + (y1 - y0 - 0.02) * gsl_rng_uniform(r);
            }
            long want = -1;
            for (size_t i = 0; i < N && want < 0; i++)
                if (!ef_domain_contains(dom, p[3 * i], p[3 * i + 1])) want = (long)i;
            assert_int_equal(ef_domain_first_outside(dom, p, 3, N), want);
            seen += want > 0;
        }
        assert_true(d == 0 || d == 3 || seen > 100); /* (none and periodic refuse NaN only) */
        ef_domain_free(dom);
    }
    gsl_rng_free(r);
}

static void the_fluid_domain_ends_strictly_at_every_wall_and_at_the_divider(void **state)
{
    (void)state;
    ef_err err = { 0 };
    const double e = 1e-9;
    ef_domain *b = ef_domain_create(&(ef_domain_def){ "box", -1.3, 2.1, 0.4, 1.9 }, &err);
    assert_non_null(b);
    const double in[4][2] = { { -1.3 + e, 1 }, { 2.1 - e, 1 }, { 0, 0.4 + e }, { 0, 1.9 - e } };
    const double on[4][2] = { { -1.3, 1 }, { 2.1, 1 }, { 0, 0.4 }, { 0, 1.9 } };
    for (int k = 0; k < 4; k++) {
        assert_true(ef_domain_contains(b, in[k][0], in[k][1]));
        assert_false(ef_domain_contains(b, on[k][0], on[k][1]));
    }
    assert_false(ef_domain_contains(b, NAN, 1));
    ef_domain_free(b);
    ef_domain *c = ef_domain_create(&(ef_domain_def){ .kind = "channel" }, &err);
    assert_non_null(c);
    /* the divider [2.5, 26.5] x [2.25, 2.75] is solid, edges included */
    assert_false(ef_domain_contains(c, 14, 2.5));
    assert_false(ef_domain_contains(c, 2.5, 2.5));
    assert_false(ef_domain_contains(c, 14, 2.25));
    assert_true(ef_domain_contains(c, 14, 2.25 - e));
    assert_true(ef_domain_contains(c, 14, 2.75 + e));
    assert_true(ef_domain_contains(c, 2.5 - e, 2.5));
    assert_true(ef_domain_contains(c, 26.5 + e, 2.5));
    assert_false(ef_domain_contains(c, 29, 1));
    assert_false(ef_domain_contains(c, 1, 5));
    /* Omega_H: x in [2.5, 26.5], divider excluded */
    assert_true(ef_domain_in_detection(c, 2.5, 1));
    assert_false(ef_domain_in_detection(c, 2.5 - e, 1));
    assert_true(ef_domain_in_detection(c, 26.5, 4));
    assert_false(ef_domain_in_detection(c, 26.5 + e, 4));
    assert_false(ef_domain_in_detection(c, 14, 2.5));
    ef_domain_free(c);
    /* a periodic channel: walls at y = ymin, ymax only, any x */
    ef_domain *p = ef_domain_create(&(ef_domain_def){ "periodic-channel", -1.3, 2.1, 0.4, 1.9 }, &err);
    assert_non_null(p);
    assert_true(ef_domain_contains(p, -40.0, 1));
    assert_true(ef_domain_contains(p, 2.1, 0.4 + e));
    assert_false(ef_domain_contains(p, 0, 0.4));
    assert_false(ef_domain_contains(p, 0, 1.9));
    assert_false(ef_domain_contains(p, INFINITY, 1));
    const ef_domain_segment *w;
    assert_int_equal(ef_domain_walls(p, &w), 2);
    double L[2];
    assert_int_equal(ef_domain_periods(p, L), EF_PERIODIC_X);
    close_to(L[0], 3.4, 1e-15, "period");
    assert_true(L[1] == 0);
    ef_domain_free(p);
}

static void wrapping_counts_whole_periods_and_a_period_below_three_cutoffs_is_refused(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_domain *p = ef_domain_create(&(ef_domain_def){ "periodic", -1.3, 2.1, 0.4, 1.9 }, &err);
    assert_non_null(p);
    /* x = x_cell + image Lx, x_cell in [xmin, xmax): Lx = 3.4, Ly = 1.5 */
    const double in[5][2] = { { 12.3, 1.0 }, { -1.4, 0.3 }, { 2.1, 1.9 }, { -1.3, 0.4 }, { 0.5, -7.1 } };
    const long img[5][2] = { { 4, 0 }, { -1, -1 }, { 1, 1 }, { 0, 0 }, { 0, -5 } };
    for (int k = 0; k < 5; k++) {
        double x = in[k][0], y = in[k][1];
        long im[2];
        ef_domain_wrap(p, &x, &y, im);
        assert_true(im[0] == img[k][0] && im[1] == img[k][1]);
        assert_true(x >= -1.3 && x < 2.1 && y >= 0.4 && y < 1.9);
        close_to(x + im[0] * 3.4, in[k][0], 1e-14, "x unwrapped again");
        close_to(y + im[1] * 1.5, in[k][1], 1e-14, "y unwrapped again");
    }
    /* l = 0.49: cutoff sqrt(2) 0.49 = 0.693, three of them 2.08 cm > Ly = 1.5 */
    assert_int_equal(ef_domain_check_periods(p, ef_bp_cutoff(0.49), 0.49, &err), EF_EINPUT);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "the period in y, 1.5 cm, must be at least three cutoffs"));
    ef_model m = particles(2);
    ef_flow_def fd = { .kind = "uniform" };
    ef_flow *flow = ef_flow_create(&fd, &err);
    err = (ef_err){ 0 };
    assert_null(ef_system_create(&m, flow, p, &err));
    assert_int_equal(err.code, EF_EINPUT);
    ef_flow_free(flow);
    ef_domain_free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pair_acceleration_is_the_force_over_m_n_and_two_thirds_of_it_beside_a_distant_third),
        cmocka_unit_test(pairwise_coupling_gives_a_pair_the_same_force_at_any_n),
        cmocka_unit_test(forces_torques_and_energy_equal_a_brute_force_sum_over_every_pair_and_ghost),
        cmocka_unit_test(periodic_forces_equal_the_brute_force_sum_at_the_nearest_image_of_unwrapped_positions),
        cmocka_unit_test(forces_through_small_moves_equal_brute_force_and_a_fresh_build_bit_for_bit),
        cmocka_unit_test(forces_and_drift_are_the_same_bits_on_one_two_and_three_threads),
        cmocka_unit_test(a_slab_with_its_halo_in_model_order_gets_the_whole_systems_forces_bit_for_bit),
        cmocka_unit_test(the_channel_has_the_ghosts_of_spacing_l_over_2_on_every_wall),
        cmocka_unit_test(cos_and_sin_of_many_angles_are_within_4_ulp_and_the_same_bits_at_any_offset_or_count),
        cmocka_unit_test(the_potential_vanishes_beyond_its_cutoff_for_any_angles_and_is_below_1e_40_at_q_099),
        cmocka_unit_test(random_placement_overlaps_no_particle_and_no_wall),
        cmocka_unit_test(the_fluid_domain_ends_strictly_at_every_wall_and_at_the_divider),
        cmocka_unit_test(the_first_point_outside_is_the_first_that_contains_refuses_for_every_kind),
        cmocka_unit_test(wrapping_counts_whole_periods_and_a_period_below_three_cutoffs_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
