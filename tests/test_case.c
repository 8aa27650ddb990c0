/* The case and the definition made from it: a case with no keys defines
 * exactly ef_sim_def_default's simulation (the table's defaults and the
 * definition's are one set of values); a key counts as set only when the
 * file or a --set gives it; resolving reads the initial CSV, whose row
 * count sets [particles] count and must agree with a count that was set. */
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

#include "ef_case.h"
#include "ef_sim.h"

static char dir[256]; /* made by the group setup */

static void write_file(const char *name, const char *text, char *path, size_t size)
{
    snprintf(path, size, "%s/%s", dir, name);
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    assert_int_equal(fclose(fp), 0);
}

/* Doubles compared bit for bit, NaN equal to NaN (the unset box walls). */
static void same(double a, double b)
{
    if (isnan(a) && isnan(b)) return;
    assert_memory_equal(&a, &b, sizeof a);
}

static void a_case_without_keys_defines_the_default_simulation(void **state)
{
    (void)state;
    ef_case c;
    ef_err err = { 0 };
    assert_int_equal(ef_case_init(&c, &err), 0);
    ef_sim_def got, want = ef_sim_def_default();
    ef_case_sim_def(&c, NULL, &got);
    const ef_model *m = &got.model, *w = &want.model;
    assert_int_equal(m->n, w->n);
    same(m->l, w->l), same(m->d, w->d), same(m->m, w->m), same(m->I, w->I);
    same(m->gamma, w->gamma), same(m->gammabar, w->gammabar), same(m->A, w->A), same(m->B, w->B);
    same(m->eps0, w->eps0), same(m->wall_factor, w->wall_factor);
    assert_int_equal(m->rotation, w->rotation);
    assert_string_equal(got.flow.kind, want.flow.kind);
    same(got.flow.ux, want.flow.ux), same(got.flow.uy, want.flow.uy), same(got.flow.rate, want.flow.rate);
    same(got.flow.umax, want.flow.umax), same(got.flow.y0, want.flow.y0);
    same(got.flow.height, want.flow.height);
    same(got.flow.length_scale, want.flow.length_scale);
    same(got.flow.velocity_scale, want.flow.velocity_scale);
    assert_null(got.flow.file);
    assert_string_equal(got.domain.kind, want.domain.kind);
    same(got.domain.xmin, want.domain.xmin), same(got.domain.xmax, want.domain.xmax);
    same(got.domain.ymin, want.domain.ymin), same(got.domain.ymax, want.domain.ymax);
    assert_string_equal(got.solver.kind, want.solver.kind);
    assert_string_equal(got.solver.table, want.solver.table);
    same(got.solver.rtol, want.solver.rtol), same(got.solver.atol, want.solver.atol);
    same(got.solver.step, want.solver.step), same(got.solver.max_step, want.solver.max_step);
    assert_int_equal(got.solver.max_steps, want.solver.max_steps);
    assert_true(got.seed == want.seed);
    same(got.warmup, want.warmup), same(got.duration, want.duration), same(got.fps, want.fps);
    assert_int_equal(got.bound_step, want.bound_step);
    assert_null(got.y0); /* random placement */
    ef_case_fini(&c);
}

static void a_key_is_set_only_when_the_file_or_a_set_gives_it(void **state)
{
    (void)state;
    char path[512];
    write_file("set.ini", "[model]\ngamma = 0.2\n", path, sizeof path);
    ef_case c;
    ef_err err = { 0 };
    assert_int_equal(ef_case_init(&c, &err), 0);
    assert_int_equal(ef_case_read(&c, path, &err), 0);
    assert_int_equal(ef_case_set(&c, "time.fps=10", 1, &err), 0);
    assert_true(ef_case_is_set(&c, "model", "gamma"));
    assert_true(ef_case_is_set(&c, "time", "fps"));
    assert_false(ef_case_is_set(&c, "model", "gammabar"));
    assert_false(ef_case_is_set(&c, "particles", "count"));
    assert_false(ef_case_is_set(&c, "model", "no_such_key"));
    ef_case_fini(&c);
    unlink(path);
}

static void resolving_reads_the_initial_csv_and_its_rows_set_the_count(void **state)
{
    (void)state;
    char csv[512], ini[512], bad[512];
    write_file("three.csv", "x,y,vx,vy,theta,omega\n1,1,0,0,0.1,0\n2,1,0,0,0.2,0\n3,1,0,0,0.3,0\n", csv,
               sizeof csv);
    write_file("three.ini", "[particles]\ninitial = three.csv\n[domain]\nkind = box\nxmin = 0\nxmax = 4\n"
               "ymin = 0\nymax = 2\n", ini, sizeof ini);
    ef_case c;
    ef_err err = { 0 };
    assert_int_equal(ef_case_init(&c, &err), 0);
    assert_int_equal(ef_case_read(&c, ini, &err), 0);
    assert_int_equal(ef_case_resolve(&c, &err), 0);
    assert_int_equal(c.count, 3);
    assert_true(c.initial[0] == '/'); /* absolute: the run record reruns from anywhere */
    ef_sim_def d;
    ef_case_sim_def(&c, NULL, &d);
    assert_int_equal(d.model.n, 3);
    assert_non_null(d.y0);
    assert_true(d.y0[6 * 2 + 0] == 3.0 && d.y0[6 * 2 + 4] == 0.3);
    ef_case_fini(&c);
    /* a count that was set must agree with the rows */
    write_file("four.ini", "[particles]\ncount = 4\ninitial = three.csv\n[domain]\nkind = box\nxmin = 0\n"
               "xmax = 4\nymin = 0\nymax = 2\n", bad, sizeof bad);
    assert_int_equal(ef_case_init(&c, &err), 0);
    assert_int_equal(ef_case_read(&c, bad, &err), 0);
    assert_int_equal(ef_case_resolve(&c, &err), EF_EINPUT);
    assert_non_null(strstr(err.msg, "four.ini:2: [particles] count = 4, but"));
    assert_non_null(strstr(err.msg, "has 3 particle rows"));
    ef_case_fini(&c);
    unlink(csv), unlink(ini), unlink(bad);
}

static int make_dir(void **state)
{
    (void)state;
    const char *base = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/ef_case_XXXXXX", base && *base ? base : "/tmp");
    return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state)
{
    (void)state;
    return rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_case_without_keys_defines_the_default_simulation),
        cmocka_unit_test(a_key_is_set_only_when_the_file_or_a_set_gives_it),
        cmocka_unit_test(resolving_reads_the_initial_csv_and_its_rows_set_the_count),
    };
    return cmocka_run_group_tests(tests, make_dir, remove_dir);
}
