/* Stochastic kinds: Ornstein-Uhlenbeck moments against the exact formulas
 * (10,000 free particles, within 4 standard errors) in a uniform flow and,
 * for omega, in a rigid rotation, where Jeffery's rate is g = G everywhere
 * and omega relaxes to gammabar G / (gammabar + B^2/2); zero noise
 * reproduces the deterministic counterparts and converges to ERK at each
 * kind's order in shear and extension; the same seed gives the same path.
 *
 * False-failure rates: each moment check is a 4-standard-error band, which
 * a correct scheme leaves with probability 6.3e-5 (normal tails; the
 * schemes' own time-step bias is below 0.05 standard errors at h = 0.005);
 * the uniform-flow test makes 21 checks a kind and the rotation test 8, so
 * a correct implementation fails one of the 4 + 4 kinds' runs with
 * probability below 0.8 % for a random seed (the seeds here are fixed, so a
 * run either passes or fails every time). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_statistics_double.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_sim.h"
#include "ef_solver.h"
#include "ef_system.h"
#include "ef_verify.h"
#include "ef_verify_order.h"
#include "ef_verify_sde.h"

typedef struct run {
    ef_sim *sim;
    const double *y; /* the state */
} run;

static void run_open(run *r, const ef_flow_def *fd, const ef_domain_def *dom, const ef_model *m,
                     const ef_solver_def *sd, const double *y0)
{
    ef_err err = { 0 };
    ef_sim_def d = ef_sim_def_default();
    d.model = *m, d.flow = *fd, d.solver = *sd, d.y0 = y0, d.seed = sd->seed;
    if (dom) d.domain = *dom;
    r->sim = ef_sim_create(&d, &err);
    if (!r->sim) print_error("%s\n", err.msg);
    assert_non_null(r->sim);
    r->y = ef_sim_state(r->sim);
}

static void run_close(run *r) { ef_sim_free(r->sim); }

/* |got - want| <= 4 standard errors */
static void near(const char *what, double t, double got, double want, double se)
{
    if (fabs(got - want) > 4 * se) {
        print_error("%s at t = %g: %.6g, exact %.6g, 4 se = %.3g\n", what, t, got, want, 4 * se);
        fail();
    }
}

/* omega and theta of 10,000 free particles in a rigid rotation u = G (-y, x):
 * curl u / 2 = G and E = 0, so g = G and omega is the OU process towards
 * omega* = gammabar G / kr at rate kr = gammabar + B^2/2, theta its integral
 * (MODEL.md's exact limit "omega in a flow with constant g"). */
static void omega_moments_in_rotation_for(const char *kind)
{
    enum { N = 10000 };
    const double G = 1.3, gbar = 1.1, B = 0.7, h = 0.005;
    ef_flow_def fd = { .kind = "rotation", .rate = G };
    ef_model m = { .n = N, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.83,
                   .gammabar = gbar, .A = 0, .B = B, .eps0 = 0, .wall_factor = 10 };
    ef_solver_def sd = { .kind = kind, .table = "ARKODE_DORMAND_PRINCE_7_4_5", .step = h, .seed = 20261215 };
    double *y0 = malloc(EF_NSTATE * N * sizeof *y0);
    const double om0 = -0.4, th0 = 0.3;
    for (int i = 0; i < N; i++) {
        double *p = y0 + EF_NSTATE * i;
        p[0] = 0.05 * (i % 100), p[1] = 0.05 * (i / 100), p[2] = p[3] = 0, p[4] = th0, p[5] = om0;
    }
    run r;
    run_open(&r, &fd, NULL, &m, &sd, y0);
    double *th = malloc(N * sizeof *th), *om = malloc(N * sizeof *om);
    const double kr = gbar + 0.5 * B * B, ostar = gbar * G / kr;
    const double times[2] = { 0.5, 1.5 };
    for (int k = 0; k < 2; k++) {
        double t = times[k];
        ef_err err = { 0 };
        assert_int_equal(ef_sim_advance(r.sim, t, &err), 0);
        for (int i = 0; i < N; i++) th[i] = r.y[EF_NSTATE * i + 4], om[i] = r.y[EF_NSTATE * i + 5];
        double er = exp(-kr * t), mo = ostar + (om0 - ostar) * er, vo = B * B * (1 - er * er) / (2 * kr);
        double mt = th0 + ostar * t + (om0 - ostar) * (1 - er) / kr;
        double vt = B * B / (kr * kr) * (t - 2 * (1 - er) / kr + (1 - er * er) / (2 * kr));
        near("mean omega", t, gsl_stats_mean(om, 1, N), mo, sqrt(vo / N));
        near("var omega", t, gsl_stats_variance(om, 1, N), vo, vo * sqrt(2.0 / N));
        near("mean theta", t, gsl_stats_mean(th, 1, N), mt, sqrt(vt / N));
        near("var theta", t, gsl_stats_variance(th, 1, N), vt, vt * sqrt(2.0 / N));
    }
    free(th), free(om), free(y0);
    run_close(&r);
}

static void omega_relaxes_to_gammabar_g_over_kappa_in_a_rotation_for_every_kind(void **state)
{
    (void)state;
    const char *kinds[4] = { "lie", "strang", "baoab", "em" };
    for (int k = 0; k < 4; k++) omega_moments_in_rotation_for(kinds[k]);
}

static void every_kind_at_zero_noise_converges_to_erk_in_shear_and_extension_at_its_order(void **state)
{
    (void)state;
    const char *kinds[4] = { "lie", "strang", "baoab", "em" }, *flows[2] = { "shear", "extension" };
    for (int k = 0; k < 4; k++)
        for (int f = 0; f < 2; f++) {
            ef_conv c;
            int q;
            ef_err err = { 0 };
            assert_int_equal(ef_verify_zero_noise(kinds[k], flows[f], &c, &q, &err), 0);
            print_message("%s in %s: order %.3f (expected %d)\n", kinds[k], flows[f], c.slope, q);
            assert_true(ef_verify_order_ok(&c, q));
        }
}

static void ou_moments_for(const char *kind)
{
    enum { N = 10000 };
    const double gamma = 0.83, A = 0.9, gbar = 1.1, B = 0.7, ux = 1.7, h = 0.005;
    ef_flow_def fd = { .kind = "uniform", .ux = ux, .uy = -0.45 };
    ef_model m = { .n = N, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = gamma,
                   .gammabar = gbar, .A = A, .B = B, .eps0 = 0, .wall_factor = 10 };
    ef_solver_def sd = { .kind = kind, .table = "ARKODE_DORMAND_PRINCE_7_4_5", .step = h,
                          .seed = 20261214 };
    double *y0 = malloc(EF_NSTATE * N * sizeof *y0);
    const double v0 = 0.3, om0 = 0.5, th0 = 0.3;
    for (int i = 0; i < N; i++) {
        double *p = y0 + EF_NSTATE * i;
        p[0] = 5.0 * (i % 100), p[1] = 5.0 * (i / 100), p[2] = v0, p[3] = -0.2, p[4] = th0, p[5] = om0;
    }
    run r;
    run_open(&r, &fd, NULL, &m, &sd, y0);
    double *x = malloc(N * sizeof *x), *v = malloc(N * sizeof *v);
    double *th = malloc(N * sizeof *th), *om = malloc(N * sizeof *om);
    const double kap = gamma + 0.5 * A * A, kr = gbar + 0.5 * B * B, vinf = gamma * ux / kap;
    const double times[2] = { 0.5, 1.5 };
    for (int k = 0; k < 2; k++) {
        double t = times[k];
        ef_err err = { 0 };
        assert_int_equal(ef_sim_advance(r.sim, t, &err), 0);
        for (int i = 0; i < N; i++) {
            x[i] = r.y[EF_NSTATE * i] - y0[EF_NSTATE * i];
            v[i] = r.y[EF_NSTATE * i + 2];
            th[i] = r.y[EF_NSTATE * i + 4];
            om[i] = r.y[EF_NSTATE * i + 5];
        }
        /* translation: OU towards vinf at rate kap (MODEL.md) */
        double e = exp(-kap * t), mv = vinf + (v0 - vinf) * e;
        double vv = A * A * (1 - e * e) / (2 * kap);
        double mx = vinf * t + (v0 - vinf) * (1 - e) / kap;
        double vx = A * A / (kap * kap) * (t - 2 * (1 - e) / kap + (1 - e * e) / (2 * kap));
        double cxv = A * A / (2 * kap * kap) * (1 - e) * (1 - e);
        /* rotation: g = 0 in a uniform flow, OU towards 0 at rate kr */
        double er = exp(-kr * t), mo = om0 * er, vo = B * B * (1 - er * er) / (2 * kr);
        double mt = th0 + om0 * (1 - er) / kr;
        double vt = B * B / (kr * kr) * (t - 2 * (1 - er) / kr + (1 - er * er) / (2 * kr));
        double cto = B * B / (2 * kr * kr) * (1 - er) * (1 - er);
        double sv = gsl_stats_mean(v, 1, N), sx = gsl_stats_mean(x, 1, N);
        near("mean v", t, sv, mv, sqrt(vv / N));
        near("var v", t, gsl_stats_variance(v, 1, N), vv, vv * sqrt(2.0 / N));
        near("mean x", t, sx, mx, sqrt(vx / N));
        near("var x", t, gsl_stats_variance(x, 1, N), vx, vx * sqrt(2.0 / N));
        near("cov x v", t, gsl_stats_covariance(x, 1, v, 1, N), cxv, sqrt((vx * vv + cxv * cxv) / N));
        near("mean omega", t, gsl_stats_mean(om, 1, N), mo, sqrt(vo / N));
        near("var omega", t, gsl_stats_variance(om, 1, N), vo, vo * sqrt(2.0 / N));
        near("mean theta", t, gsl_stats_mean(th, 1, N), mt, sqrt(vt / N));
        near("var theta", t, gsl_stats_variance(th, 1, N), vt, vt * sqrt(2.0 / N));
        near("cov theta omega", t, gsl_stats_covariance(th, 1, om, 1, N), cto,
             sqrt((vt * vo + cto * cto) / N));
    }
    /* stationary variance A^2 / (2 gamma + A^2), reached after many 1/kap */
    ef_err err = { 0 };
    assert_int_equal(ef_sim_advance(r.sim, 6.0, &err), 0);
    for (int i = 0; i < N; i++) v[i] = r.y[EF_NSTATE * i + 2];
    double vs = A * A / (2 * gamma + A * A);
    near("stationary var v", 6.0, gsl_stats_variance(v, 1, N), vs, vs * sqrt(2.0 / N));
    free(x), free(v), free(th), free(om), free(y0);
    run_close(&r);
}

static void lie_ou_moments_match_exact_within_4_standard_errors(void **state)
{
    (void)state;
    ou_moments_for("lie");
}
static void strang_ou_moments_match_exact_within_4_standard_errors(void **state)
{
    (void)state;
    ou_moments_for("strang");
}
static void baoab_ou_moments_match_exact_within_4_standard_errors(void **state)
{
    (void)state;
    ou_moments_for("baoab");
}
static void em_ou_moments_match_exact_within_4_standard_errors(void **state)
{
    (void)state;
    ou_moments_for("em");
}

/* Six interacting particles in a walled box under shear, for 1 s (by 1.5 s
 * forward Euler has pumped enough energy into one to push it through the
 * weak walls, which the solvers now stop at). */
static const ef_domain_def BOX = { "box", 0.0, 3.1, 0.0, 2.3 };
static const double Y6[6][6] = {
    { 0.6, 0.8, 0.4, 0.1, 0.2, 0.4 },  { 1.1, 0.85, -0.3, 0.0, 1.7, -0.2 },
    { 1.5, 0.35, 0.0, 0.3, 2.6, 0.1 }, { 2.2, 1.35, -0.1, -0.3, -0.9, 0.0 },
    { 0.35, 1.6, 0.2, -0.1, 0.5, 0.8 }, { 2.6, 0.5, -0.2, 0.2, 1.0, -0.3 },
};

static void final_state(const char *kind, double A, double B, unsigned long long seed, double *out)
{
    ef_flow_def fd = { .kind = "shear", .rate = 1.3 };
    ef_model m = { .n = 6, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.115,
                   .gammabar = 0.36, .A = A, .B = B, .eps0 = 10, .wall_factor = 10 };
    ef_solver_def sd = { .kind = kind, .table = "ARKODE_DORMAND_PRINCE_7_4_5", .step = 0.004,
                          .seed = seed };
    run r;
    run_open(&r, &fd, &BOX, &m, &sd, &Y6[0][0]);
    ef_err err = { 0 };
    int rc = ef_sim_advance(r.sim, 1.0, &err);
    if (rc) print_error("%s: %s\n", kind, err.msg);
    assert_int_equal(rc, 0);
    memcpy(out, r.y, 36 * sizeof *out);
    run_close(&r);
}

static double maxdiff(const double *a, const double *b)
{
    double d = 0;
    for (int k = 0; k < 36; k++) d = fmax(d, fabs(a[k] - b[k]));
    return d;
}

static void zero_noise_splittings_reproduce_erk_at_the_same_step(void **state)
{
    (void)state;
    double e[36], l[36], s[36];
    final_state("erk", 0, 0, 1, e);
    final_state("lie", 0, 0, 1, l);
    final_state("strang", 0, 0, 1, s);
    assert_true(maxdiff(e, l) < 1e-10);
    assert_true(maxdiff(e, s) < 1e-10);
}

static void zero_noise_em_is_forward_euler(void **state)
{
    (void)state;
    double em[36], y[36], f[36];
    final_state("em", 0, 0, 1, em);
    ef_flow_def fd = { .kind = "shear", .rate = 1.3 };
    ef_model m = { .n = 6, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.115,
                   .gammabar = 0.36, .eps0 = 10, .wall_factor = 10 };
    ef_err err = { 0 };
    ef_flow *fl = ef_flow_create(&fd, &err);
    ef_domain *dom = ef_domain_create(&BOX, &err);
    ef_system *sys = ef_system_create(&m, fl, dom, &err);
    memcpy(y, Y6, sizeof y);
    for (int k = 0; k < 250; k++) {
        ef_system_drift(sys, y, f, EF_DRIFT_OU_DAMPING);
        for (int c = 0; c < 36; c++) y[c] += 0.004 * f[c];
    }
    assert_true(maxdiff(em, y) < 1e-12);
    ef_system_free(sys), ef_domain_free(dom), ef_flow_free(fl);
}

/* baoab's deterministic counterpart is velocity Verlet: with A = B = 0 and
 * no friction its energy error on colliding particles is of order 2 */
static void zero_noise_baoab_is_velocity_verlet_with_energy_error_of_order_2(void **state)
{
    (void)state;
    ef_conv c;
    ef_err err = { 0 };
    assert_int_equal(ef_verify_energy_baoab(&c, &err), 0);
    print_message("baoab energy error order %.3f\n", c.slope);
    assert_true(ef_verify_order_ok(&c, 2));
}

static void same_seed_same_path_other_seed_differs(void **state)
{
    (void)state;
    const char *kinds[4] = { "lie", "strang", "baoab", "em" };
    for (int k = 0; k < 4; k++) {
        double a[36], b[36], c[36];
        final_state(kinds[k], 0.2, 0.5, 99, a);
        final_state(kinds[k], 0.2, 0.5, 99, b);
        final_state(kinds[k], 0.2, 0.5, 100, c);
        assert_memory_equal(a, b, sizeof a);
        assert_true(maxdiff(a, c) > 1e-6);
    }
}

/* One run over sub-domains (ef_sim_def.decompose, ef_decomp), here on the
 * one rank of this build: a walled box of 1500 interacting particles in
 * shear gives the whole run's frames, statistics, work counters and
 * checkpoint bytes, and continues the whole run's checkpoint as the whole
 * run does; erk and lie, whose drift is shared (ef_share), give the whole
 * run's frames; a domain without x bounds is refused.  Over 2 and 3 ranks:
 * tests/cli_mpi.sh. */
static ef_sim *decomp_sim(int decompose, const char *kind, const char *domain, const double *y0, ef_err *err)
{
    ef_sim_def d = ef_sim_def_default();
    d.model = (ef_model){ .n = 1500, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.115, .gammabar = 0.36,
                          .A = 0.3, .B = 0.5, .eps0 = 1, .wall_factor = 10, .coupling = EF_COUPLING_PAIRWISE };
    d.flow = (ef_flow_def){ .kind = "shear", .rate = 0.05, .height = 1, .length_scale = 1, .velocity_scale = 1 };
    d.domain = (ef_domain_def){ .kind = domain, .xmin = 0, .xmax = 40, .ymin = 0, .ymax = 25 };
    d.solver = (ef_solver_def){ .kind = kind, .table = "ARKODE_DORMAND_PRINCE_7_4_5", .step = 0.002, .max_steps = 100000 };
    d.seed = 5, d.duration = 1.2, d.fps = 10, d.decompose = decompose, d.y0 = y0;
    return ef_sim_create(&d, err);
}

static void runs_over_sub_domains_give_the_whole_runs_frames_counters_and_checkpoint_bytes(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_sim *whole = decomp_sim(0, "baoab", "box", NULL, &err), *part = decomp_sim(1, "baoab", "box", NULL, &err), *later = NULL;
    assert_non_null(whole);
    assert_non_null(part);
    const size_t n = 1500;
    ef_pack bw = { 0 }, bp = { 0 };
    int frames = 0;
    for (;;) {
        double tw, tp, tl;
        const double *yw, *ow, *yp, *op, *yl, *ol;
        int rw = ef_sim_next(whole, &tw, &yw, &ow, &err), rp = ef_sim_next(part, &tp, &yp, &op, &err);
        assert_int_equal(rw, rp);
        if (rw) break;
        frames++;
        assert_true(tw == tp);
        assert_memory_equal(yw, yp, 6 * n * sizeof *yw);
        assert_memory_equal(ow, op, n * sizeof *ow);
        if (later) {
            assert_int_equal(ef_sim_next(later, &tl, &yl, &ol, &err), 0);
            assert_memory_equal(yw, yl, 6 * n * sizeof *yw);
        }
        if (frames == 5) {
            ef_sim_save(whole, &bw);
            ef_sim_save(part, &bp);
            assert_false(bw.bad);
            assert_int_equal(bw.len, bp.len);
            /* all but the force evaluations' seconds (ef_sim.c's sim_fields: n, the frame, warmed,
             * t, the state, the earlier solvers' work, the evaluations, then the seconds) */
            const size_t secs_at = 2 * sizeof(size_t) + sizeof(int) + sizeof(double) + 6 * n * sizeof(double)
                                 + sizeof(ef_solver_stats) + sizeof(long);
            memset(bw.p + secs_at, 0, sizeof(double)), memset(bp.p + secs_at, 0, sizeof(double));
            assert_memory_equal(bw.p, bp.p, bw.len);
            later = decomp_sim(1, "baoab", "box", NULL, &err);
            assert_non_null(later);
            bw.pos = 0;
            assert_int_equal(ef_sim_load(later, &bw, &err), 0);
            /* counting contacts first makes its first exchange come before the loaded forces' kick */
            size_t pw, ww, pl, wl;
            assert_int_equal(ef_sim_contacts(whole, &pw, &ww, &err), 0);
            assert_int_equal(ef_sim_contacts(later, &pl, &wl, &err), 0);
            assert_int_equal(pw, pl);
            assert_int_equal(ww, wl);
        }
    }
    assert_int_equal(frames, 13);
    ef_solver_stats sw, sp;
    ef_sim_stats(whole, &sw), ef_sim_stats(part, &sp);
    assert_memory_equal(&sw, &sp, sizeof sw);
    long ew, ep, lw, lp;
    double secs;
    ef_sim_work(whole, &ew, &secs, &lw);
    ef_sim_work(part, &ep, &secs, &lp);
    print_message("%d frames, %ld steps, %ld force evaluations, %ld and %ld list builds\n", frames, sw.steps, ew, lw, lp);
    assert_int_equal(ew, ep);
    assert_int_equal(lw, lp);
    assert_true(lw > 2);
    ef_pack_free(&bw), ef_pack_free(&bp);
    ef_sim_free(whole), ef_sim_free(part), ef_sim_free(later);
    /* the other kinds share the drift: erk (deterministic) and lie (its
     * drift by ERKStep) give the whole run's frames */
    const char *shared[2] = { "erk", "lie" };
    for (int k = 0; k < 2; k++) {
        ef_sim *a = decomp_sim(0, shared[k], "box", NULL, &err), *b = decomp_sim(1, shared[k], "box", NULL, &err);
        assert_non_null(a);
        assert_non_null(b);
        double ta, tb;
        const double *ya, *yb, *oa, *ob;
        int frames_k = 0;
        while (ef_sim_next(a, &ta, &ya, &oa, &err) == 0) {
            assert_int_equal(ef_sim_next(b, &tb, &yb, &ob, &err), 0);
            assert_memory_equal(ya, yb, 6 * n * sizeof *ya);
            frames_k++;
        }
        assert_int_equal(frames_k, 13);
        long fa, fb, la, lb;
        ef_sim_work(a, &fa, &secs, &la), ef_sim_work(b, &fb, &secs, &lb);
        assert_int_equal(fa, fb);
        assert_int_equal(la, lb);
        ef_sim_free(a), ef_sim_free(b);
    }
    /* what it cannot cut */
    double *y0 = calloc(6 * n, sizeof *y0);
    for (size_t i = 0; i < n; i++) y0[6 * i] = (double)(i % 40), y0[6 * i + 1] = (double)(i / 40);
    assert_null(decomp_sim(1, "baoab", "none", y0, &err));
    free(y0);
    assert_non_null(strstr(err.msg, "needs x bounds"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(lie_ou_moments_match_exact_within_4_standard_errors),
        cmocka_unit_test(strang_ou_moments_match_exact_within_4_standard_errors),
        cmocka_unit_test(baoab_ou_moments_match_exact_within_4_standard_errors),
        cmocka_unit_test(em_ou_moments_match_exact_within_4_standard_errors),
        cmocka_unit_test(omega_relaxes_to_gammabar_g_over_kappa_in_a_rotation_for_every_kind),
        cmocka_unit_test(every_kind_at_zero_noise_converges_to_erk_in_shear_and_extension_at_its_order),
        cmocka_unit_test(zero_noise_splittings_reproduce_erk_at_the_same_step),
        cmocka_unit_test(zero_noise_em_is_forward_euler),
        cmocka_unit_test(zero_noise_baoab_is_velocity_verlet_with_energy_error_of_order_2),
        cmocka_unit_test(same_seed_same_path_other_seed_differs),
        cmocka_unit_test(runs_over_sub_domains_give_the_whole_runs_frames_counters_and_checkpoint_bytes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
