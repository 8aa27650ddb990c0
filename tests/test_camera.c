/* The camera layer against exact answers: pixel coverage against the
 * ellipse's area and a fine quadrature; the assignment solver against
 * brute force; the moments of a rendered ellipse against its centre,
 * angle and axes; Otsu's threshold between two modes; the tracker on
 * crossing particles, a hidden particle and theta mod pi; frames written
 * and read back (PNG 8 and 16 bit, TIFF grey and RGB); camera files. */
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
#include <tiffio.h>

#include "ef_assign.h"
#include "ef_camera.h"
#include "ef_detect.h"
#include "ef_image.h"
#include "ef_render.h"
#include "ef_track.h"

#define DEG (M_PI / 180.0)

static void pixel_coverage_sums_to_the_ellipse_area_and_matches_a_fine_quadrature(void **state)
{
    (void)state;
    enum { W = 48, H = 40 };
    static float cov[W * H];
    const double shapes[][5] = { /* cu, cv, a, b, theta */
        { 20.3, 19.7, 10, 5, 0.3 }, { 24, 20, 10, 5, 0 }, { 17.25, 21.5, 12.5, 1.2, 2.2 },
        { 23.9, 18.1, 0.4, 0.3, 1.0 }, { 30.5, 15.5, 6, 6, 0 }, { 20.01, 20.99, 9.7, 0.6, M_PI / 4 },
    };
    for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; s++) {
        const double *e = shapes[s];
        memset(cov, 0, sizeof cov);
        ef_render_ellipse(cov, W, H, e[0], e[1], e[2], e[3], e[4], 1.0);
        double sum = 0;
        for (int k = 0; k < W * H; k++) {
            assert_true(cov[k] >= 0 && cov[k] <= 1 + 1e-6);
            sum += cov[k];
        }
        /* float storage: 1e-7 relative a pixel */
        if (fabs(sum - M_PI * e[2] * e[3]) > 1e-5 * M_PI * e[2] * e[3]) {
            print_error("shape %zu: coverage sums to %.9g, the area is %.9g\n", s, sum, M_PI * e[2] * e[3]);
            fail();
        }
    }
    /* every 4th partly covered pixel of a tilted ellipse against a 1000 x 1000 midpoint rule
     * (its own error: about 1e-4 of a pixel on a crossing boundary) */
    const double cu = 20.3, cv = 19.7, a = 10, b = 5, th = 0.3, c = cos(th), sn = sin(th);
    int partial = 0;
    double worst = 0;
    for (int j = 10; j < 30; j++)
        for (int i = 8; i < 33; i++) {
            double f = ef_render_pixel_coverage(cu, cv, a, b, th, i, j);
            if (!(f > 0 && f < 1) || partial++ % 4) continue;
            long in = 0;
            const int N = 1000;
            for (int y = 0; y < N; y++)
                for (int x = 0; x < N; x++) {
                    double du = i + (x + 0.5) / N - cu, dv = j + (y + 0.5) / N - cv;
                    double s1 = (du * c + dv * sn) / a, s2 = (-du * sn + dv * c) / b;
                    in += s1 * s1 + s2 * s2 <= 1;
                }
            worst = fmax(worst, fabs(f - (double)in / ((double)N * N)));
        }
    if (partial < 40 || worst > 1e-4) {
        print_error("%d partly covered pixels; worst difference from the quadrature %.2e\n", partial, worst);
        fail();
    }
}

static double brute(const double *c, int n, int m, int row, unsigned used)
{
    if (row == n) return 0;
    double best = INFINITY;
    for (int j = 0; j < m; j++) {
        if (used & (1u << j)) continue;
        double v = c[row * m + j] + brute(c, n, m, row + 1, used | (1u << j));
        if (v < best) best = v;
    }
    return best;
}

static void assignment_matches_brute_force_on_random_matrices_with_forbidden_entries(void **state)
{
    (void)state;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, 7);
    double cost[64], work[128];
    int rc[8];
    int trials = 0, infeasible = 0;
    for (int n = 1; n <= 7; n++)
        for (int extra = 0; extra <= 1; extra++)
            for (int t = 0; t < 60; t++, trials++) {
                int m = n + extra;
                for (int k = 0; k < n * m; k++) {
                    double u = gsl_rng_uniform(r);
                    cost[k] = u < 0.25 ? INFINITY : t % 3 == 0 ? floor(10 * u) : 100 * u; /* ties, too */
                }
                assert_true(ef_assign_work(n, m) <= sizeof work / sizeof work[0]);
                double got = ef_assign(cost, n, m, rc, work), want = brute(cost, n, m, 0, 0);
                if (!isfinite(want)) {
                    infeasible++;
                    assert_false(isfinite(got));
                    continue;
                }
                double sum = 0;
                unsigned used = 0;
                for (int i = 0; i < n; i++) {
                    assert_true(rc[i] >= 0 && rc[i] < m && !(used & (1u << rc[i])));
                    used |= 1u << rc[i];
                    sum += cost[i * m + rc[i]];
                }
                if (fabs(got - want) > 1e-9 * (1 + want) || fabs(sum - want) > 1e-9 * (1 + want)) {
                    print_error("n %d m %d trial %d: solver %.12g (choice sums to %.12g), brute force %.12g\n", n, m,
                                t, got, sum, want);
                    fail();
                }
            }
    assert_true(infeasible > 5 && infeasible < trials / 2); /* both kinds were tried */
    gsl_rng_free(r);
}

/* A frame of one ellipse as render makes it, and its one blob. */
static void detect_one(double cu, double cv, double a, double b, double th, double blur, double noise,
                       unsigned long seed, ef_blob *out, size_t *nblobs)
{
    enum { W = 64, H = 48 };
    static float cov[W * H], img[W * H], bg[W * H], s[W * H];
    memset(cov, 0, sizeof cov);
    ef_render_ellipse(cov, W, H, cu, cv, a, b, th, 1.0);
    ef_render_look look = { 200, 0.7, 0, blur, noise, 0 };
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    gsl_rng_set(r, seed);
    assert_int_equal(ef_render_compose(img, cov, NULL, W, H, &look, r), 0);
    for (int k = 0; k < W * H; k++) bg[k] = 200;
    ef_detect_inverse(bg, NULL, W * H, bg); /* in place: 1 / B */
    ef_detect_signal(img, bg, W * H, 0, s);
    ef_detector *d = ef_detector_create(W, H, NULL, (int)fmax(1, ceil(3 * blur))); /* detect's margin */
    const ef_blob *blobs;
    assert_int_equal(ef_detector_frame(d, s, 0.35, noise / 200, &blobs, nblobs), 0);
    if (*nblobs) *out = blobs[0];
    ef_detector_free(d);
    gsl_rng_free(r);
}

static void moments_of_a_rendered_ellipse_give_its_centre_angle_and_axes(void **state)
{
    (void)state;
    /* a 20 x 10 px particle (the 40 px/cm), sub-pixel centres, angles all round */
    double worst_th = 0, worst_c = 0, worst_ax = 0;
    for (int k = 0; k < 12; k++) {
        double cu = 30.2 + fmod(0.37 * k, 1.0), cv = 23.6 + fmod(0.61 * k, 1.0), th = (7 + 15.3 * k) * DEG;
        ef_blob b;
        size_t n;
        detect_one(cu, cv, 10, 5, th, 1.0, 0, 1, &b, &n);
        assert_int_equal(n, 1);
        double t, L, D;
        ef_blob_ellipse(&b, 1.0, &t, &L, &D);
        double dth = fabs(remainder(t - th, M_PI));
        worst_th = fmax(worst_th, dth);
        worst_c = fmax(worst_c, hypot(b.u - cu, b.v - cv));
        worst_ax = fmax(worst_ax, fmax(fabs(L / 20 - 1), fabs(D / 10 - 1)));
        assert_false(b.edge);
    }
    if (worst_th > 0.05 * DEG || worst_c > 0.01 || worst_ax > 0.03) {
        print_error("noise-free, blur 1 px: worst angle error %.4f deg, centre %.4f px, axes %.2f %%\n",
                    worst_th / DEG, worst_c, 100 * worst_ax);
        fail();
    }
    /* without blur the signal is the coverage alone and the ring holds all of it: the axes are
     * exact but for the pixel grid once the box's 1/12 px^2 is taken out (without it the minor
     * axis is 0.66 % long) */
    double w0L = 0, w0D = 0, m0D = 0;
    for (int k = 0; k < 12; k++) {
        double cu = 30.2 + fmod(0.37 * k, 1.0), cv = 23.6 + fmod(0.61 * k, 1.0), th = (7 + 15.3 * k) * DEG;
        ef_blob b;
        size_t n;
        detect_one(cu, cv, 10, 5, th, 0.0, 0, 1, &b, &n);
        double t, L, D;
        ef_blob_ellipse(&b, 0.0, &t, &L, &D);
        w0L = fmax(w0L, fabs(L / 20 - 1)), w0D = fmax(w0D, fabs(D / 10 - 1)), m0D += (D / 10 - 1) / 12;
    }
    if (w0L > 0.0015 || w0D > 0.004 || fabs(m0D) > 0.002) {
        print_error("blur 0: worst axis errors %.3f %% (major), %.3f %% (minor), mean minor %.3f %%\n", 100 * w0L,
                    100 * w0D, 100 * m0D);
        fail();
    }
    /* noise 6 on 200, 400 frames of fixed seeds: the clamped ramp's angle error (0.248 degrees RMS)
     * against the linear weighting's 0.284 */
    double se = 0;
    for (int k = 0; k < 400; k++) {
        double cu = 30.2 + fmod(0.37 * k, 1.0), cv = 23.6 + fmod(0.61 * k, 1.0), th = (7 + 15.3 * k) * DEG;
        ef_blob b;
        size_t n;
        detect_one(cu, cv, 10, 5, th, 1.0, 6, (unsigned long)k + 1, &b, &n);
        assert_int_equal(n, 1);
        double t, L, D;
        ef_blob_ellipse(&b, 1.0, &t, &L, &D);
        se += pow(remainder(t - th, M_PI), 2);
    }
    double rms = sqrt(se / 400) / DEG;
    if (rms > 0.265) {
        print_error("noise 6: angle error %.4f degrees RMS (the clamped ramp gives 0.248)\n", rms);
        fail();
    }
    /* the unweighted alternative (threshold then pixel count) is what the weighting beats: the
     * blurred edge's signal is what carries the sub-pixel position */
    ef_blob b;
    size_t n;
    detect_one(31.4, 20.1, 10, 5, 0.4, 1.0, 6, 3, &b, &n);
    assert_int_equal(n, 1);
    double t, L, D;
    ef_blob_ellipse(&b, 1.0, &t, &L, &D);
    assert_true(fabs(remainder(t - 0.4, M_PI)) < 1.5 * DEG);
    assert_true(hypot(b.u - 31.4, b.v - 20.1) < 0.2);
}

static void touching_ellipses_are_one_blob_and_apart_they_are_two(void **state)
{
    (void)state;
    ef_blob b;
    size_t n;
    enum { W = 64, H = 48 };
    static float cov[W * H], s[W * H];
    for (int apart = 0; apart < 2; apart++) {
        memset(cov, 0, sizeof cov);
        ef_render_ellipse(cov, W, H, 20, 24, 10, 5, 0, 1.0);
        ef_render_ellipse(cov, W, H, apart ? 46 : 39.5, 24, 10, 5, 0, 1.0);
        for (int k = 0; k < W * H; k++) s[k] = 0.7f * (cov[k] > 1 ? 1 : cov[k]);
        ef_detector *d = ef_detector_create(W, H, NULL, 3);
        const ef_blob *blobs;
        assert_int_equal(ef_detector_frame(d, s, 0.35, 0, &blobs, &n), 0);
        assert_int_equal(n, apart ? 2 : 1);
        b = blobs[0];
        if (!apart) assert_true(b.area > 1.8 * M_PI * 50);
        else assert_true(fabs(blobs[1].u - 46) < 0.05 && fabs(blobs[0].u - 20) < 0.05); /* rings do not mix */
        ef_detector_free(d);
    }
}

static void a_ring_pixel_as_near_to_two_blobs_joins_neither(void **state)
{
    (void)state;
    /* two blurred ellipses end to end with a few px between their blobs, rings of 3 px: the pixels
     * as near to both carry both tails; given to the later blob they pull its centre 0.028 px
     * toward the other (measured), joining neither 0.012 px */
    enum { W = 64, H = 48 };
    static float cov[W * H], img[W * H], bg[W * H], s[W * H];
    memset(cov, 0, sizeof cov);
    ef_render_ellipse(cov, W, H, 18.3, 24.4, 10, 5, 0, 1.0);
    ef_render_ellipse(cov, W, H, 41.0, 24.4, 10, 5, 0, 1.0);
    ef_render_look look = { 200, 0.7, 0, 1.0, 0, 0 };
    assert_int_equal(ef_render_compose(img, cov, NULL, W, H, &look, NULL), 0);
    for (int k = 0; k < W * H; k++) bg[k] = 200;
    ef_detect_inverse(bg, NULL, W * H, bg); /* in place: 1 / B */
    ef_detect_signal(img, bg, W * H, 0, s);
    ef_detector *d = ef_detector_create(W, H, NULL, 3);
    const ef_blob *b;
    size_t n;
    assert_int_equal(ef_detector_frame(d, s, 0.35, 0, &b, &n), 0);
    assert_int_equal(n, 2);
    double e0 = b[0].u - 18.3, e1 = b[1].u - 41.0;
    if (fabs(e0) > 0.035 || fabs(e1) > 0.02 || fabs(b[0].v - 24.4) > 0.01 || fabs(b[1].v - 24.4) > 0.01) {
        print_error("centres off by %.4f and %.4f px along the pair\n", e0, e1);
        fail();
    }
    ef_detector_free(d);
}

static void otsu_splits_two_modes_between_them(void **state)
{
    (void)state;
    double count[100] = { 0 };
    for (int k = 0; k < 100; k++) {
        double x = (k + 0.5) / 100;
        count[k] = 1e4 * exp(-0.5 * pow((x - 0.05) / 0.03, 2)) + 200 * exp(-0.5 * pow((x - 0.7) / 0.05, 2));
    }
    double t = ef_detect_otsu(count, 100, 0, 1);
    assert_true(t > 0.2 && t < 0.6);
}

static void tracker_links_crossing_particles_bridges_a_gap_and_unwraps_theta(void **state)
{
    (void)state;
    /* two particles on crossing straight lines at 25 fps, close at the crossing (0.05 cm apart in
     * y), turning at +3 and -2 rad/s; the camera's theta is mod pi; particle 1 is hidden in
     * frames 20 and 21 */
    enum { F = 40 };
    ef_detection det[2 * F];
    int truth[2 * F];
    size_t n = 0;
    for (int f = 0; f < F; f++) {
        double t = f / 25.0;
        for (int p = 0; p < 2; p++) {
            if (p == 1 && (f == 20 || f == 21)) continue;
            double x = p ? 4 - 2.0 * t : 2.0 * t, y = p ? 1.05 : 1.0, th = p ? 0.5 - 2 * t : 0.2 + 3 * t;
            det[n] = (ef_detection){ f, t, x, y, fmod(th + 10 * M_PI, M_PI) };
            truth[n++] = p;
        }
    }
    long track[2 * F];
    double theta[2 * F];
    ef_track_opts o = { 5.0, 2, 0 };
    assert_int_equal(ef_track_link(det, n, &o, track, theta), 2);
    for (size_t k = 0; k < n; k++) {
        assert_int_equal(track[k], truth[k]);
        double t = det[k].t, want = truth[k] ? 0.5 - 2 * t : 0.2 + 3 * t;
        assert_true(fabs(theta[k] - want) < 1e-9);
    }
    /* memory 1: the two-frame gap ends particle 1's track, a new one starts after it */
    o.memory = 1;
    assert_int_equal(ef_track_link(det, n, &o, track, theta), 3);
}

static void a_track_that_missed_a_frame_does_not_take_its_neighbours_detection(void **state)
{
    (void)state;
    /* particle 0 at rest at x = 0, hidden from frame 2 on (merged with a third, say); particle 1
     * at rest 0.3 cm away, seen in every frame.  Frame 3 has particle 1's detection alone, 0.3 cm
     * from particle 0's last centre: within particle 0's doubled gate, and it is particle 1's.
     * (With each track's own gate^2 as the price of leaving it unlinked, the link 0 -> it cost
     * 0.09 + 0.16 against 0 + 0.64, and the tracks swapped.) */
    ef_detection det[] = { { 0, 0.00, 0, 0, 0.1 }, { 0, 0.00, 0.3, 0, 0.1 }, { 1, 0.04, 0, 0, 0.1 },
                           { 1, 0.04, 0.3, 0, 0.1 }, { 2, 0.08, 0.3, 0, 0.1 }, { 3, 0.12, 0.3, 0, 0.1 } };
    const size_t n = sizeof det / sizeof *det;
    long track[6];
    double theta[6];
    ef_track_opts o = { 10.0, 2, 0 }; /* gate 0.4 cm a frame */
    assert_int_equal(ef_track_link(det, n, &o, track, theta), 2);
    const long want[] = { 0, 1, 0, 1, 1, 1 };
    for (size_t k = 0; k < n; k++) assert_int_equal(track[k], want[k]);
}

static void frames_are_read_back_exactly_png_8_and_16_bit_and_tiff(void **state)
{
    (void)state;
    ef_image img = { 0 }, back = { 0 };
    ef_err err = { 0 };
    assert_int_equal(ef_image_init(&img, 7, 5, &err), 0);
    for (int k = 0; k < 35; k++) img.px[k] = (float)(k * 1000 + 3);
    const char *p16 = "test_camera_16.png", *p8 = "test_camera_8.png", *pt = "test_camera.tif";
    assert_int_equal(ef_image_write_png(p16, &img, 16, &err), 0);
    assert_int_equal(ef_image_read(p16, &back, &err), 0);
    assert_int_equal(back.w, 7);
    assert_int_equal(back.h, 5);
    assert_true(back.maxval == 65535);
    for (int k = 0; k < 35; k++) assert_true(back.px[k] == img.px[k]);
    for (int k = 0; k < 35; k++) img.px[k] = (float)(k * 7);
    img.px[3] = 300, img.px[4] = -5; /* clamped */
    assert_int_equal(ef_image_write_png(p8, &img, 8, &err), 0);
    assert_int_equal(ef_image_read(p8, &back, &err), 0);
    assert_true(back.maxval == 255 && back.px[3] == 255 && back.px[4] == 0 && back.px[34] == 238);
    /* an RGB TIFF, 16 bit: luma 0.299 R + 0.587 G + 0.114 B */
    TIFF *t = TIFFOpen(pt, "w");
    assert_non_null(t);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, 3);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, 2);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 16);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 3);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_RGB);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    for (uint32_t j = 0; j < 2; j++) {
        uint16_t row[9];
        for (int i = 0; i < 9; i++) row[i] = (uint16_t)(1000 * (j * 9 + i + 1));
        assert_true(TIFFWriteScanline(t, row, j, 0) >= 0);
    }
    TIFFClose(t);
    assert_int_equal(ef_image_read(pt, &back, &err), 0);
    assert_true(back.w == 3 && back.h == 2 && back.maxval == 65535);
    double want = 0.299 * 4000 + 0.587 * 5000 + 0.114 * 6000; /* pixel (1, 0) */
    assert_true(fabs(back.px[1] - want) < 1e-2);
    /* a truncated PNG names its file */
    FILE *fp = fopen(p16, "r+b");
    assert_non_null(fp);
    assert_int_equal(ftruncate(fileno(fp), 60), 0);
    fclose(fp);
    assert_int_not_equal(ef_image_read(p16, &back, &err), 0);
    assert_non_null(strstr(err.msg, p16));
    /* a TIFF whose tags make a row too short for its pixels (make fuzz found the overread) */
    const char *bad = "tests/fuzz/regressions/frame/row_too_short.tif";
    assert_int_equal(ef_image_read(bad, &back, &err), EF_EINPUT);
    assert_non_null(strstr(err.msg, "inconsistent TIFF: a row of 9 bytes cannot hold 5 pixels"));
    /* a 200-byte TIFF claiming 27400 x 31235 pixels is refused before anything is allocated */
    bad = "tests/fuzz/regressions/frame/claims_3gb.img";
    assert_int_equal(ef_image_read(bad, &back, &err), EF_EINPUT);
    assert_non_null(strstr(err.msg, "claims_3gb.img"));
    remove(p16), remove(p8), remove(pt);
    ef_image_fini(&img), ef_image_fini(&back);
}

static void camera_files_are_read_and_errors_name_file_line_and_key(void **state)
{
    (void)state;
    const char *p = "test_camera.ini";
    FILE *fp = fopen(p, "w");
    fputs("[camera]\nscale = 20\ny0 = -0.5\nparticles = bright\nmask = m.png\n[detect]\nthreshold = 0.2\n", fp);
    fclose(fp);
    ef_camera c;
    ef_err err = { 0 };
    assert_int_equal(ef_camera_read(&c, p, &err), 0);
    assert_true(c.scale == 20 && c.y0 == -0.5 && c.bright == 1 && c.threshold == 0.2 && c.fps == 25);
    assert_string_equal(c.mask, "m.png"); /* relative to the file's folder: "." here */
    assert_true(isnan(c.margin));
    const char *bad[][2] = {
        { "[camera]\nscale = 0\n", "test_camera.ini:2: [camera] scale = '0': expected a number > 0" },
        { "[camera]\nparticles = grey\n", ":2: [camera] particles = 'grey': expected dark or bright" },
        { "[camera]\nzoom = 2\n", ":2: unknown key 'zoom' in [camera] (expected one of: scale," },
        { "[lens]\nf = 2\n", ":2: unknown section [lens]" },
        { "[render]\nbits = 12\n", ":2: [render] bits = '12': expected 8 or 16" },
        { "[camera]\nfps = 25\nfps = 30\n", ":3: [camera] fps is set twice (first on line 2)" },
        { "scale = 2\n", ":1: key 'scale' is outside any section" },
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        fp = fopen(p, "w");
        fputs(bad[k][0], fp);
        fclose(fp);
        assert_int_equal(ef_camera_read(&c, p, &err), EF_EINPUT);
        if (!strstr(err.msg, bad[k][1])) {
            print_error("case %zu: got '%s'\n", k, err.msg);
            fail();
        }
    }
    remove(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pixel_coverage_sums_to_the_ellipse_area_and_matches_a_fine_quadrature),
        cmocka_unit_test(assignment_matches_brute_force_on_random_matrices_with_forbidden_entries),
        cmocka_unit_test(moments_of_a_rendered_ellipse_give_its_centre_angle_and_axes),
        cmocka_unit_test(touching_ellipses_are_one_blob_and_apart_they_are_two),
        cmocka_unit_test(a_ring_pixel_as_near_to_two_blobs_joins_neither),
        cmocka_unit_test(otsu_splits_two_modes_between_them),
        cmocka_unit_test(tracker_links_crossing_particles_bridges_a_gap_and_unwraps_theta),
        cmocka_unit_test(a_track_that_missed_a_frame_does_not_take_its_neighbours_detection),
        cmocka_unit_test(frames_are_read_back_exactly_png_8_and_16_bit_and_tiff),
        cmocka_unit_test(camera_files_are_read_and_errors_name_file_line_and_key),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
