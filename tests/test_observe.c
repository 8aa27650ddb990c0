/* Observables on hand-made samples: bins at their edges, negative angles,
 * angles above 2 pi; the relative L1 error and e_sigma; the profile across
 * a periodic channel (bands of wall distance, their areas, the order
 * against the nearest wall's direction, unwrapped positions); the
 * reference readers, each format and bad files. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_observe.h"
#include "ef_reference.h"
#include "ef_system.h"

#define DEG (M_PI / 180.0)

static void angles_fall_in_their_10_degree_bins_mod_180(void **state)
{
    (void)state;
    assert_int_equal(ef_observe_angle_bin(0.0), 0);
    assert_int_equal(ef_observe_angle_bin(5 * DEG), 0);
    assert_int_equal(ef_observe_angle_bin(15 * DEG), 1);
    assert_int_equal(ef_observe_angle_bin(175 * DEG), 17);
    assert_int_equal(ef_observe_angle_bin(185 * DEG), 0);        /* head and tail alike */
    assert_int_equal(ef_observe_angle_bin(-5 * DEG), 17);        /* negative: -5 = 175 */
    assert_int_equal(ef_observe_angle_bin(-175 * DEG), 0);
    assert_int_equal(ef_observe_angle_bin(2 * M_PI + 25 * DEG), 2); /* above 2 pi */
    assert_int_equal(ef_observe_angle_bin(-7 * M_PI + 95 * DEG), 9);
    /* at an edge, a bin holds its lower edge: 10.000001 degrees is bin 1;
     * within rounding of an edge (1e-8 degrees) counts as on it */
    assert_int_equal(ef_observe_angle_bin(10.000001 * DEG), 1);
    assert_int_equal(ef_observe_angle_bin(9.999999 * DEG), 0);
    assert_int_equal(ef_observe_angle_bin(M_PI), 0);
    assert_int_equal(ef_observe_angle_bin(nextafter(M_PI, 0)), 0);
    assert_int_equal(ef_observe_angle_bin(M_PI - 1e-9), 17);
    assert_int_equal(ef_observe_angle_bin(nextafter(150 * DEG, 0)), 15);
    assert_int_equal(ef_observe_angle_bin(150 * DEG - 1e-9), 14);
}

static void relative_l1_error_and_sigma_error_follow_their_definitions(void **state)
{
    (void)state;
    double h[EF_NBINS] = { 0 }, r[EF_NBINS] = { 0 };
    h[0] = 3, h[1] = 1;        /* frequencies 0.75, 0.25 */
    r[0] = 10, r[2] = 10;      /* frequencies 0.5, 0, 0.5 */
    assert_true(fabs(ef_reference_hist_error(h, r) - (0.25 + 0.25 + 0.5)) < 1e-15);
    assert_true(fabs(ef_reference_hist_error(r, r)) == 0.0);
    assert_true(fabs(ef_reference_sigma_error(0.987, 0.997) - 0.01 / 0.997) < 1e-15);
}

/* A channel observer fed hand-made frames: counts only inside Omega_H. */
static void histogram_counts_every_frame_inside_the_detection_region(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "uniform" };
    ef_flow *f = ef_flow_create(&fd, &err);
    ef_domain *d = ef_domain_create(&(ef_domain_def){ .kind = "channel" }, &err);
    ef_model m = { .n = 3, .l = 0.49, .d = 0.25, .m = 1, .I = 1, .eps0 = 0, .wall_factor = 0 };
    ef_system *s = ef_system_create(&m, f, d, &err);
    ef_observe *o = ef_observe_create(s, &err);
    /* inside Omega_H at -5 deg and 365 deg; the third at x = 1 is outside it */
    double y[18] = { 10, 1, 0, 0, -5 * DEG, 0, 12, 4, 3, 4, 2 * M_PI + 5 * DEG, 0,
                     1, 1, 0, 0, 45 * DEG, 0 };
    ef_observe_frame(o, y);
    ef_observe_frame(o, y);
    double c[EF_NBINS];
    assert_int_equal(ef_observe_histogram(o, c), 4);
    assert_true(c[17] == 2 && c[0] == 2 && c[4] == 0);
    /* sigma of {175, 5, 175, 5} degrees in radians */
    double sd = sqrt(4.0 / 3.0) * 85 * DEG;
    assert_true(fabs(ef_observe_sigma(o) - sd) < 1e-12);
    ef_observe_free(o), ef_system_free(s), ef_domain_free(d), ef_flow_free(f);
}

/* One sample at the centre and one at the lower edge of each of the 18
 * bins, and the same angles plus pi and minus 3 pi: every count 4.  A bin
 * dropped, merged or shifted shows at once; so does an edge rounded into
 * the bin below (the double nearest 150 degrees lies under it). */
static void the_histogram_counts_a_sample_at_the_centre_and_at_the_lower_edge_of_every_bin(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "uniform" };
    ef_flow *f = ef_flow_create(&fd, &err);
    ef_domain *d = ef_domain_create(&(ef_domain_def){ "box", 0, 40, 0, 2 }, &err);
    ef_model m = { .n = 36, .l = 0.49, .d = 0.25, .m = 1, .I = 1, .eps0 = 0, .wall_factor = 0 };
    ef_system *s = ef_system_create(&m, f, d, &err);
    ef_observe *o = ef_observe_create(s, &err);
    assert_non_null(o);
    double y[36 * 6] = { 0 };
    const double shift[3] = { 0, M_PI, -3 * M_PI };
    for (int k = 0; k < 3; k++) {
        for (int b = 0; b < 18; b++) {
            double *lo = y + 6 * (2 * b), *mid = y + 6 * (2 * b + 1);
            lo[0] = 0.5 + 1.1 * (2 * b), mid[0] = 0.5 + 1.1 * (2 * b + 1);
            lo[1] = mid[1] = 1;
            lo[4] = 10.0 * b * DEG + shift[k];
            mid[4] = (10.0 * b + 5.0) * DEG + shift[k];
        }
        ef_observe_frame(o, y);
    }
    double c[EF_NBINS];
    assert_int_equal(ef_observe_histogram(o, c), 108);
    for (int b = 0; b < EF_NBINS; b++)
        if (c[b] != 6) {
            print_error("bin %d (%d-%d degrees) holds %g samples, expected 6\n", b, 10 * b, 10 * b + 10, c[b]);
            fail();
        }
    ef_observe_free(o), ef_system_free(s), ef_domain_free(d), ef_flow_free(f);
}

/* ef_observe_write's files: profile.csv into memory, the rest to /dev/null */
typedef struct sink {
    char *text;
    size_t size;
    FILE *fp[8];
    int n;
} sink;

static FILE *open_sink(void *ctx, const char *name, ef_err *err)
{
    (void)err;
    sink *k = ctx;
    FILE *fp = strcmp(name, "profile.csv") ? fopen("/dev/null", "w") : open_memstream(&k->text, &k->size);
    k->fp[k->n++] = fp;
    return fp;
}

/* A periodic channel 8 cm long, walls at y = 0 and 3; l = 0.8: bands of
 * l/4 = 0.2 cm out to 1.5 cm, 3.2 cm^2 each (two walls), the last 0.1 cm
 * wide, 1.6 cm^2.  Four particles, two of them unwrapped (x = -5, 9):
 * two in band 0 (one along the bottom wall at 0.3 rad: order cos 0.6; one
 * across the top wall: -1), one in band 2 along x (1), one on the centre
 * line at 45 degrees (0). */
static void the_profile_bands_wall_distance_and_measures_order_against_the_nearest_wall(void **state)
{
    (void)state;
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "uniform" };
    ef_flow *f = ef_flow_create(&fd, &err);
    ef_domain *d = ef_domain_create(&(ef_domain_def){ "periodic-channel", 0, 8, 0, 3 }, &err);
    ef_model m = { .n = 4, .l = 0.8, .d = 0.1, .m = 1, .I = 1, .eps0 = 0, .wall_factor = 0 };
    ef_system *s = ef_system_create(&m, f, d, &err);
    ef_observe *o = ef_observe_create(s, &err);
    assert_non_null(o);
    double y[24] = { -5.0, 0.1, 1.0, 0, 0.3, 0,  9.0, 2.95, 3.0, 0, M_PI / 2, 0,
                     2.0, 0.5, 0, 2.0, 0, 0,     4.0, 1.5, 0.5, 0, M_PI / 4, 0 };
    ef_observe_frame(o, y);
    sink k = { 0 };
    assert_int_equal(ef_observe_write(o, open_sink, &k, &err), 0);
    for (int i = 0; i < k.n; i++) fclose(k.fp[i]);
    assert_non_null(k.text);
    print_message("%s", k.text);
    const char *line = strchr(k.text, '\n') + 1;
    const char *head = "dist_lo,dist_hi,area,samples,density,speed_mean,speed_sd,order_wall,sigma\n";
    assert_int_equal(strncmp(k.text, head, strlen(head)), 0);
    const double lo[8] = { 0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4 };
    const double hi[8] = { 0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6 };
    const int ns[8] = { 2, 0, 1, 0, 0, 0, 0, 1 };
    const double order[8] = { 0.5 * (cos(0.6) - 1), NAN, 1, NAN, NAN, NAN, NAN, 0 };
    const double speed[8] = { 2.0, NAN, 2.0, NAN, NAN, NAN, NAN, 0.5 };
    for (int b = 0; b < 8; b++) {
        double v[9];
        int got = sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", v, v + 1, v + 2, v + 3, v + 4, v + 5, v + 6,
                         v + 7, v + 8);
        assert_int_equal(got, 9);
        double area = b < 7 ? 3.2 : 1.6;
        assert_true(fabs(v[0] - lo[b]) < 1e-12 && fabs(v[1] - hi[b]) < 1e-12);
        assert_true(fabs(v[2] - area) < 1e-9 * area);
        assert_int_equal((int)v[3], ns[b]);
        assert_true(fabs(v[4] - (ns[b] / 4.0) / (area / 24.0)) < 1e-5);
        if (ns[b]) {
            assert_true(fabs(v[5] - speed[b]) < 1e-5);
            assert_true(fabs(v[7] - order[b]) < 1e-5);
        } else {
            assert_true(isnan(v[5]) && isnan(v[7]));
        }
        line = strchr(line, '\n') + 1;
    }
    assert_int_equal(*line, 0);
    free(k.text);
    ef_observe_free(o), ef_system_free(s), ef_domain_free(d), ef_flow_free(f);

    /* a box: a particle upright beside the left wall is along that wall
     * (order 1, where cos 2 theta would say -1); one flat beside the
     * bottom wall, also 1 */
    f = ef_flow_create(&fd, &err);
    d = ef_domain_create(&(ef_domain_def){ "box", 0, 4, 0, 4 }, &err);
    m.n = 2;
    s = ef_system_create(&m, f, d, &err);
    o = ef_observe_create(s, &err);
    assert_non_null(o);
    double z[12] = { 0.1, 2.0, 0, 0, M_PI / 2, 0, 2.0, 0.1, 0, 0, 0, 0 };
    ef_observe_frame(o, z);
    sink k2 = { 0 };
    assert_int_equal(ef_observe_write(o, open_sink, &k2, &err), 0);
    for (int i = 0; i < k2.n; i++) fclose(k2.fp[i]);
    double v[9];
    assert_int_equal(sscanf(strchr(k2.text, '\n') + 1, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", v, v + 1, v + 2, v + 3,
                            v + 4, v + 5, v + 6, v + 7, v + 8), 9);
    print_message("box band 0: %d samples, order %g\n", (int)v[3], v[7]);
    assert_int_equal((int)v[3], 2);
    assert_true(fabs(v[7] - 1) < 1e-12);
    free(k2.text);
    ef_observe_free(o), ef_system_free(s), ef_domain_free(d), ef_flow_free(f);
}

static char tmpl[64];

static const char *write_file(const char *text)
{
    strcpy(tmpl, "/tmp/ef_ref_XXXXXX");
    int fd = mkstemp(tmpl);
    FILE *fp = fdopen(fd, "w");
    fputs(text, fp);
    fclose(fp);
    return tmpl;
}

static void reference_readers_accept_counts_frequencies_and_angle_lists(void **state)
{
    (void)state;
    ef_reference r;
    ef_err err = { 0 };
    char buf[2048] = "# sigma = 0.997\n# runs = 12\nbin_lo_deg,bin_hi_deg,count\n";
    for (int b = 0; b < 18; b++) sprintf(buf + strlen(buf), "%d,%d,%d\n", 10 * b, 10 * b + 10, b == 0 ? 30 : 10);
    const char *p = write_file(buf);
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    assert_true(fabs(r.freq[0] - 30.0 / 200.0) < 1e-15 && fabs(r.sigma - 0.997) < 1e-15);
    assert_true(r.runs == 12);
    assert_int_equal((int)r.samples, 200);
    remove(p);

    strcpy(buf, "frequency\n");
    for (int b = 0; b < 18; b++) strcat(buf, "0.0555555555555556\n");
    p = write_file(buf);
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    assert_true(isnan(r.sigma) && fabs(r.freq[3] - 1.0 / 18) < 1e-12);
    remove(p);

    p = write_file("angle_deg\n-5\n185\n365\n95\n");
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    assert_true(r.freq[17] == 0.25 && r.freq[0] == 0.5 && r.freq[9] == 0.25);
    assert_true(r.sigma > 0);
    remove(p);

    /* the bins' edges and centres in whole degrees: every bin 1/18 */
    strcpy(buf, "angle_deg\n");
    for (int b = 0; b < 18; b++) sprintf(buf + strlen(buf), "%d\n%d\n", 10 * b, 10 * b + 5);
    p = write_file(buf);
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    for (int b = 0; b < 18; b++) assert_true(fabs(r.freq[b] - 1.0 / 18) < 1e-15);
    remove(p);

    p = write_file("angle_rad\n0.1\n3.2\n");
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    assert_true(r.freq[0] == 1.0); /* 3.2 rad = 183.3 deg -> bin 0 */
    remove(p);

    /* a camera's detections: the ok rows only; inside the channel's Omega_H only when given its
     * domain; two films of 3 frames at 25 fps are 0.24 s of film */
    p = write_file("film,frame,t,x,y,theta,major,minor,area_px,flag\n"
                   "a,0,5,10,1,0.05,0.49,0.25,140,ok\n"      /* bin 0, in Omega_H */
                   "a,0,5,12,1,1.6,0.98,0.25,280,merged\n"   /* not a particle */
                   "a,1,5.04,1,1,0.3,0.49,0.25,140,ok\n"     /* bin 1, x < 2.5: outside Omega_H */
                   "a,2,5.08,10,4,0.5,0.49,0.25,140,edge\n"  /* not measured */
                   "b,0,5,20,4,3.3,0.49,0.25,140,ok\n"       /* 3.3 rad = 189 deg: bin 0 */
                   "b,2,5.08,20,4.1,0.35,0.49,0.25,140,ok\n"); /* bin 2 */
    assert_int_equal(ef_reference_read(p, &r, &err), 0);
    assert_int_equal((int)r.samples, 4);
    assert_true(r.freq[0] == 0.5 && r.freq[1] == 0.25 && r.freq[2] == 0.25);
    assert_int_equal(r.films, 2);
    assert_true(fabs(r.seconds - 6 * 0.04) < 1e-12); /* film b: frames 0 to 2 (1 without a detection) */
    ef_domain_def cd = { .kind = "channel" };
    ef_domain *ch = ef_domain_create(&cd, &err);
    assert_non_null(ch);
    assert_int_equal(ef_reference_read_in(p, ch, &r, &err), 0);
    assert_int_equal((int)r.samples, 3);
    assert_true(fabs(r.freq[0] - 2.0 / 3) < 1e-15 && fabs(r.freq[2] - 1.0 / 3) < 1e-15);
    ef_domain_free(ch);
    remove(p);
}

static void bad_truncated_or_inconsistent_references_are_refused_with_file_and_line(void **state)
{
    (void)state;
    const char *cases[][2] = {
        { "x,y\n1,2\n", ":1: expected a header with a 'count' or 'frequency' column" },
        { "count\n1\n2\n", "2 bin rows after the header on line 1; expected 18" },
        { "count\n1\n-2\n", ":3: a bin value must be >= 0" },
        { "count\n1\n1e45\n", ":3: a count must be a whole number from 0 to 2^53, got 1e+45" },
        { "count\n1\n2.5\n", ":3: a count must be a whole number" },
        { "frequency,count\n0.5,1e111\n", ":2: column 2 (count): expected a whole number from 0 to 2^53" },
        { "angle_deg\n12\nabc\n", ":3: column 1: expected a finite number" },
        { "# sigma = -1\ncount\n", ":1: sigma must be a number > 0" },
        { "# runs = many\ncount\n", ":1: expected '# runs = VALUE'" },
        { "", "empty reference" },
        { "count\n1\n2\n3", ":4: the last line has no newline" },
        { "frequency\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n0.1\n",
          "frequency column sums to 1.8, expected 1" },
        { "count,frequency\n2,0.5\n2,0.5\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n0,0\n"
          "0,0\n0,0\n1,0\n",
          "bin 1 (0-10 degrees): count 2 of 5 disagrees with frequency 0.5" },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        ef_reference r;
        ef_err err = { 0 };
        const char *p = write_file(cases[k][0]);
        assert_int_not_equal(ef_reference_read(p, &r, &err), 0);
        if (!strstr(err.msg, cases[k][1]) || !strstr(err.msg, p)) {
            print_error("case %zu: got '%s'\n", k, err.msg);
            fail();
        }
        remove(p);
    }
    ef_reference r;
    ef_err err = { 0 };
    assert_int_equal(ef_reference_read("/nonexistent/ref.csv", &r, &err), EF_EIO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(angles_fall_in_their_10_degree_bins_mod_180),
        cmocka_unit_test(relative_l1_error_and_sigma_error_follow_their_definitions),
        cmocka_unit_test(histogram_counts_every_frame_inside_the_detection_region),
        cmocka_unit_test(the_histogram_counts_a_sample_at_the_centre_and_at_the_lower_edge_of_every_bin),
        cmocka_unit_test(the_profile_bands_wall_distance_and_measures_order_against_the_nearest_wall),
        cmocka_unit_test(reference_readers_accept_counts_frequencies_and_angle_lists),
        cmocka_unit_test(bad_truncated_or_inconsistent_references_are_refused_with_file_and_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
