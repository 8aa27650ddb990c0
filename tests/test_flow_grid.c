/* Gridded flow (kind = grid) against analytic fields written to temporary
 * grid files: ASCII VTK, big-endian binary VTK and text.  Linear fields
 * come back to rounding, the smooth vortex
 *   u = (-sin(pi x) cos(pi y), cos(pi x) sin(pi y))
 * converges at bicubic order (4 for u, 3 for grad u, measured over five
 * spacings), solids and the outside carry no flow, every malformed file is
 * refused with a message naming file, line (or byte) and expectation, and
 * a Jeffery orbit in a sampled shear grid follows the analytic shear run. */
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

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_names.h"
#include "ef_shape.h"
#include "ef_sim.h"
#include "ef_solver.h"
#include "ef_system.h"
#include "ef_verify.h"

static char tmpdir[256]; /* made by the group setup, removed by its teardown */

/* ---- analytic fields ------------------------------------------------- */

typedef enum kind { SHEAR, ROTATION, VORTEX } kind;

static const double G = 1.3; /* 1/s, not round on purpose */

static void exact(kind k, double x, double y, ef_flow_sample *s)
{
    memset(s, 0, sizeof *s);
    if (k == SHEAR) {
        s->u[0] = G * y, s->J[0][1] = G;
    } else if (k == ROTATION) {
        s->u[0] = -G * y, s->u[1] = G * x;
        s->J[0][1] = -G, s->J[1][0] = G;
    } else {
        double sx = sin(M_PI * x), cx = cos(M_PI * x), sy = sin(M_PI * y), cy = cos(M_PI * y);
        s->u[0] = -sx * cy, s->u[1] = cx * sy;
        s->J[0][0] = -M_PI * cx * cy, s->J[0][1] = M_PI * sx * sy;
        s->J[1][0] = -M_PI * sx * sy, s->J[1][1] = M_PI * cx * cy;
    }
}

/* ---- grid files ------------------------------------------------------ */

typedef enum format { VTK_ASCII, VTK_BINARY, TEXT } format;
static const char *const format_name[3] = { "vtk-ascii", "vtk-binary", "text" };

typedef struct spec {
    kind k;
    size_t nx, ny;
    double x0, y0, h;
    int (*solid)(double x, double y); /* NULL: no mask */
    int single;                       /* VECTORS as float */
} spec;

static double node_x(const spec *s, size_t i) { return s->x0 + (double)i * s->h; }
static double node_y(const spec *s, size_t j) { return s->y0 + (double)j * s->h; }

/* The file's velocity at node (i, j): the exact field, 0 on solid nodes. */
static void node_u(const spec *s, size_t i, size_t j, double u[2], int *solid)
{
    ef_flow_sample e;
    double x = node_x(s, i), y = node_y(s, j);
    *solid = s->solid && s->solid(x, y);
    exact(s->k, x, y, &e);
    u[0] = *solid ? 0.0 : e.u[0];
    u[1] = *solid ? 0.0 : e.u[1];
}

static void path_of(char *path, size_t size, const char *name)
{
    snprintf(path, size, "%s/%s", tmpdir, name);
}

static void put_be(FILE *fp, const void *v, size_t size)
{
    const unsigned char *p = v;
    int one = 1;
    int little = *(const unsigned char *)&one == 1;
    for (size_t k = 0; k < size; k++) fputc(p[little ? size - 1 - k : k], fp);
}

static void write_vtk(const char *path, const spec *s, int binary)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    size_t n = s->nx * s->ny;
    fprintf(fp, "# vtk DataFile Version 3.0\nellipflow test grid\n%s\n"
                "DATASET STRUCTURED_POINTS\nDIMENSIONS %zu %zu 1\nORIGIN %.17g %.17g 0\n"
                "SPACING %.17g %.17g 1\nPOINT_DATA %zu\nVECTORS velocity %s\n",
            binary ? "BINARY" : "ASCII", s->nx, s->ny, s->x0, s->y0, s->h, s->h, n,
            s->single ? "float" : "double");
    for (size_t j = 0; j < s->ny; j++)
        for (size_t i = 0; i < s->nx; i++) {
            double u[3] = { 0, 0, 0 };
            int solid;
            node_u(s, i, j, u, &solid);
            for (int c = 0; c < 3; c++) {
                if (!binary)
                    fprintf(fp, "%.17g%s", s->single ? (double)(float)u[c] : u[c], c < 2 ? " " : "\n");
                else if (s->single) {
                    float f = (float)u[c];
                    put_be(fp, &f, sizeof f);
                } else {
                    put_be(fp, &u[c], sizeof u[c]);
                }
            }
        }
    if (s->solid) {
        fprintf(fp, "%sSCALARS solid %s 1\nLOOKUP_TABLE default\n", binary ? "\n" : "",
                binary ? "unsigned_char" : "int");
        for (size_t j = 0; j < s->ny; j++)
            for (size_t i = 0; i < s->nx; i++) {
                int solid = s->solid(node_x(s, i), node_y(s, j));
                if (binary) fputc(solid, fp);
                else fprintf(fp, "%d\n", solid);
            }
    }
    assert_int_equal(fclose(fp), 0);
}

/* Nodes in a scrambled order (a stride coprime with n), with comments. */
static void write_text(const char *path, const spec *s)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    size_t n = s->nx * s->ny, stride = 7919;
    while (n % stride == 0) stride += 2;
    fprintf(fp, "# ellipflow test grid\n# x y ux uy%s\n\n", s->solid ? " solid" : "");
    for (size_t k = 0; k < n; k++) {
        size_t idx = (k * stride) % n, i = idx % s->nx, j = idx / s->nx;
        double u[2];
        int solid;
        node_u(s, i, j, u, &solid);
        fprintf(fp, "%.17g %.17g %.17g %.17g", node_x(s, i), node_y(s, j), u[0], u[1]);
        if (s->solid) fprintf(fp, " %d", solid);
        fputc('\n', fp);
        if (k == n / 2) fprintf(fp, "  # a comment in the middle\n");
    }
    assert_int_equal(fclose(fp), 0);
}

static void write_grid(const char *path, const spec *s, format f)
{
    if (f == TEXT) write_text(path, s);
    else write_vtk(path, s, f == VTK_BINARY);
}

static ef_flow *open_grid(const char *path, double ls, double vs)
{
    ef_flow_def d = { .kind = "grid", .file = path, .length_scale = ls, .velocity_scale = vs };
    ef_err err = { 0 };
    ef_flow *f = ef_flow_create(&d, &err);
    if (!f) print_message("%s\n", err.msg);
    assert_non_null(f);
    return f;
}

/* Write s in format f, read it back (cm, cm/s units), delete the file. */
static ef_flow *grid_of(const spec *s, format f)
{
    char path[512];
    path_of(path, sizeof path, f == TEXT ? "grid.txt" : "grid.vtk");
    write_grid(path, s, f);
    ef_flow *flow = open_grid(path, 1.0, 1.0);
    unlink(path);
    return flow;
}

/* Max |u - u_exact| and max |J - J_exact| over a 37 x 37 lattice of
 * off-node points filling [xa, xb] x [ya, yb]. */
static void max_errors(const ef_flow *flow, kind k, double xa, double xb, double ya, double yb,
                       double *eu, double *eJ)
{
    *eu = *eJ = 0.0;
    for (int a = 0; a < 37; a++)
        for (int b = 0; b < 37; b++) {
            double x = xa + (xb - xa) * (a + 0.377) / 37.0, y = ya + (yb - ya) * (b + 0.619) / 37.0;
            ef_flow_sample s, e;
            ef_flow_eval(flow, x, y, &s);
            exact(k, x, y, &e);
            for (int c = 0; c < 2; c++) {
                *eu = fmax(*eu, fabs(s.u[c] - e.u[c]));
                for (int d = 0; d < 2; d++) *eJ = fmax(*eJ, fabs(s.J[c][d] - e.J[c][d]));
            }
        }
}

static int is_zero(const ef_flow_sample *s)
{
    return s->u[0] == 0 && s->u[1] == 0 && s->J[0][0] == 0 && s->J[0][1] == 0 && s->J[1][0] == 0
           && s->J[1][1] == 0;
}

/* ---- tests ----------------------------------------------------------- */

static void linear_shear_and_rotation_are_reproduced_to_rounding_by_every_reader(void **state)
{
    (void)state;
    for (int f = 0; f < 3; f++)
        for (kind k = SHEAR; k <= ROTATION; k++) {
            spec s = { k, 23, 17, -0.83, -0.61, 0.07, NULL, 0 };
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
            spec s = { VORTEX, n, n, -0.61, -0.61, h[k], NULL, 0 };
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
    spec s = { VORTEX, 19, 15, -0.17, -0.23, 0.07, block_solid, 0 };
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
    spec sd = { VORTEX, 19, 15, -0.17, -0.23, 0.07, NULL, 0 }, sf = sd;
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
    spec s = { VORTEX, 19, 15, -0.17, -0.23, 0.07, block_solid, 0 };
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
    spec s = { SHEAR, 19, 15, -0.17, -0.23, 0.07, one_solid, 0 };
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
    spec s = { SHEAR, 23, 17, -0.83, -0.61, 0.07, NULL, 0 };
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

static int corner_solid(double x, double y) { return x > 0.37 && y > 0.4; }

/* FIELD data, CELL_DATA, other SCALARS and NORMALS around the arrays we
 * want; the first VECTORS is the velocity, the second is ignored. */
static void vtk_reader_finds_the_first_vectors_and_the_solid_mask_among_other_arrays(void **state)
{
    (void)state;
    for (int binary = 0; binary < 2; binary++) {
        char path[512];
        path_of(path, sizeof path, "mixed.vtk");
        FILE *fp = fopen(path, "wb");
        assert_non_null(fp);
        const size_t nx = 5, ny = 4, n = nx * ny, nc = (nx - 1) * (ny - 1);
        fprintf(fp, "# vtk DataFile Version 3.0\nmixed arrays\n%s\nDATASET STRUCTURED_POINTS\n"
                    "FIELD FieldData 1\nTIME 1 1 double\n",
                binary ? "BINARY" : "ASCII");
        double t = 2.5;
        if (binary) put_be(fp, &t, 8);
        else fprintf(fp, "2.5");
        fputc('\n', fp);
        fprintf(fp, "DIMENSIONS 5 4 1\nSPACING 0.07 0.07 1\nORIGIN 0.1 0.2 0\n"
                    "CELL_DATA %zu\nSCALARS p float\nLOOKUP_TABLE default\n", nc);
        for (size_t k = 0; k < nc; k++) {
            float p = 1.0f;
            if (binary) put_be(fp, &p, 4);
            else fprintf(fp, "1\n");
        }
        fprintf(fp, "%sPOINT_DATA %zu\nSCALARS pressure double 1\nLOOKUP_TABLE default\n",
                binary ? "\n" : "", n);
        for (size_t k = 0; k < n; k++) {
            double p = 7.0;
            if (binary) put_be(fp, &p, 8);
            else fprintf(fp, "7\n");
        }
        for (int pass = 0; pass < 2; pass++) {
            fprintf(fp, "\nVECTORS %s double\n", pass ? "other" : "velocity");
            for (size_t j = 0; j < ny; j++)
                for (size_t i = 0; i < nx; i++) {
                    /* u = (G y, 0) for the first, garbage for the second */
                    int solid = i == 4 && j == 3;
                    double u[3] = { solid || pass ? 5.0 * pass : G * (0.2 + 0.07 * (double)j), 0, 0 };
                    for (int c = 0; c < 3; c++) {
                        if (binary) put_be(fp, &u[c], 8);
                        else fprintf(fp, "%.17g ", u[c]);
                    }
                }
        }
        fprintf(fp, "\nNORMALS n float\n");
        for (size_t k = 0; k < 3 * n; k++) {
            float v = 0.5f;
            if (binary) put_be(fp, &v, 4);
            else fprintf(fp, "0.5\n");
        }
        fprintf(fp, "%sSCALARS solid int 1\nLOOKUP_TABLE default\n", binary ? "\n" : "");
        for (size_t k = 0; k < n; k++) {
            int32_t v = k == n - 1 ? 1 : 0;
            if (binary) put_be(fp, &v, 4);
            else fprintf(fp, "%d\n", v);
        }
        fprintf(fp, "\nMETADATA\nINFORMATION 0\n\n");
        assert_int_equal(fclose(fp), 0);
        ef_flow *flow = open_grid(path, 1.0, 1.0);
        unlink(path);
        /* the same grid written plainly: the extra arrays change nothing */
        spec plain = { SHEAR, nx, ny, 0.1, 0.2, 0.07, corner_solid, 0 };
        ef_flow *ref = grid_of(&plain, VTK_ASCII);
        for (int a = 0; a < 25; a++) {
            double x = 0.1 + 0.28 * a / 24.0, y = 0.2 + 0.21 * (a % 7) / 6.0;
            ef_flow_sample e, o;
            ef_flow_eval(flow, x, y, &e);
            ef_flow_eval(ref, x, y, &o);
            assert_true(fabs(e.u[0] - o.u[0]) < 1e-15 && fabs(e.J[0][1] - o.J[0][1]) < 1e-14);
            assert_true(e.u[1] == 0.0 && e.J[1][1] == 0.0);
        }
        /* the top-right node (0.38, 0.41) is solid; far from it, the shear */
        ef_flow_sample e;
        ef_flow_eval(flow, 0.38 - 0.03, 0.41 - 0.03, &e);
        assert_true(is_zero(&e));
        ef_flow_eval(flow, 0.1234, 0.2345, &e);
        assert_true(fabs(e.u[0] - G * 0.2345) < 1e-2);
        ef_flow_free(ref);
        ef_flow_free(flow);
    }
}

/* ---- malformed files ------------------------------------------------- */

/* Create the flow from a file holding `content` (len bytes) and check the
 * message holds "<name>:<where>" and `expect`. */
static void expect_refused(const char *name, const void *content, size_t len, const char *where,
                           const char *expect)
{
    char path[512], head[600];
    path_of(path, sizeof path, name);
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    assert_int_equal(fwrite(content, 1, len, fp), len);
    assert_int_equal(fclose(fp), 0);
    ef_flow_def d = { .kind = "grid", .file = path, .length_scale = 1, .velocity_scale = 1 };
    ef_err err = { 0 };
    ef_flow *flow = ef_flow_create(&d, &err);
    unlink(path);
    snprintf(head, sizeof head, "%s%s", path, where);
    /* SHOWMSG=1 in the environment prints every message, to read them */
    if (getenv("SHOWMSG") || flow || !strstr(err.msg, head) || !strstr(err.msg, expect))
        print_message("%s: got '%s'\n  want '%s' and '%s'\n", name, err.msg, head, expect);
    assert_null(flow);
    assert_int_equal(err.code, EF_EINPUT);
    assert_non_null(strstr(err.msg, head));
    assert_non_null(strstr(err.msg, expect));
}

/* A 5 x 5 ASCII VTK file, line by line (line 10 on: one node a line),
 * with some lines replaced; NULL keeps the default. */
typedef struct vtk_bad {
    const char *where, *expect;
    const char *line[9];      /* lines 1..9 */
    int nvalues;              /* values after VECTORS (default 75) */
    int per_line;             /* values a line (default 3) */
    int bad_at;               /* this value (from 1) is written as `bad` */
    const char *bad, *tail;
} vtk_bad;

static void vtk_bad_write(const vtk_bad *c, char *buf, size_t size)
{
    static const char *const def[9] = {
        "# vtk DataFile Version 3.0", "bad file", "ASCII", "DATASET STRUCTURED_POINTS",
        "DIMENSIONS 5 5 1", "ORIGIN 0.1 0.2 0", "SPACING 0.07 0.07 1", "POINT_DATA 25",
        "VECTORS velocity double",
    };
    size_t len = 0;
    for (int k = 0; k < 9; k++)
        len += (size_t)snprintf(buf + len, size - len, "%s\n", c->line[k] ? c->line[k] : def[k]);
    int nv = c->nvalues ? c->nvalues : 75, per = c->per_line ? c->per_line : 3;
    for (int v = 1; v <= nv; v++) {
        if (v == c->bad_at) len += (size_t)snprintf(buf + len, size - len, "%s", c->bad);
        else len += (size_t)snprintf(buf + len, size - len, "%.3f", 0.013 * v);
        len += (size_t)snprintf(buf + len, size - len, "%s", v % per ? " " : "\n");
    }
    if (c->tail) snprintf(buf + len, size - len, "%s", c->tail);
}

static void every_malformed_vtk_file_is_refused_with_file_line_and_expectation(void **state)
{
    (void)state;
    const vtk_bad cases[] = {
        { ":1:", "expected the legacy VTK header", { "# vtk Data File 3.0" }, 0, 0, 0, NULL, NULL },
        { ":3:", "expected ASCII or BINARY, found 'ASCI'", { [2] = "ASCI" }, 0, 0, 0, NULL, NULL },
        { ":4:", "DATASET is 'RECTILINEAR_GRID' (expected STRUCTURED_POINTS",
          { [3] = "DATASET RECTILINEAR_GRID" }, 0, 0, 0, NULL, NULL },
        { ":4:", "expected 'DATASET STRUCTURED_POINTS', found 'DIMENSIONS'",
          { [3] = "DIMENSIONS 5 5 1" }, 0, 0, 0, NULL, NULL },
        { ":5:", "DIMENSIONS 5 5 2: expected nx ny 1", { [4] = "DIMENSIONS 5 5 2" }, 0, 0, 0, NULL, NULL },
        { ":5:", "nx, ny >= 4", { [4] = "DIMENSIONS 3 5 1" }, 0, 0, 0, NULL, NULL },
        { ":5:", "DIMENSIONS: expected an integer, found the end of the line",
          { [4] = "DIMENSIONS 5 5" }, 0, 0, 0, NULL, NULL },
        { ":7:", "SPACING 0.07 0 1: expected positive x and y spacing",
          { [6] = "SPACING 0.07 0 1" }, 0, 0, 0, NULL, NULL },
        { ":7:", "SPACING -0.07 0.07 1: expected positive", { [6] = "SPACING -0.07 0.07 1" }, 0, 0, 0, NULL, NULL },
        { ":6:", "ORIGIN: expected a finite number, found 'nan'", { [5] = "ORIGIN nan 0 0" }, 0, 0, 0, NULL, NULL },
        { ":6:", "unexpected 'SPACINGS'", { [5] = "SPACINGS 0.07 0.07 1" }, 0, 0, 0, NULL, NULL },
        { ":8:", "POINT_DATA before ORIGIN", { [5] = "" }, 0, 0, 0, NULL, NULL },
        { ":8:", "POINT_DATA 24 does not match DIMENSIONS 5 5 1: expected 25 nodes",
          { [7] = "POINT_DATA 24" }, 0, 0, 0, NULL, NULL },
        { ":9:", "type 'int' (expected float or double", { [8] = "VECTORS velocity int" }, 0, 0, 0, NULL, NULL },
        { ":9:", "unknown or unsupported data type 'long'", { [8] = "VECTORS velocity long" }, 0, 0, 0, NULL, NULL },
        { ":33:", "expected 75 values, found only 72 before the end of the file", { 0 }, 72, 0, 0, NULL, NULL },
        { ":34:", "expected 75 values, found only 50 before the end of the file (2 components a node? expected 3)",
          { 0 }, 50, 2, 0, NULL, NULL },
        { ":12:", "value 7 (node 2, component 0) is 'nan' (expected a finite number)", { 0 }, 0, 0, 7, "nan", NULL },
        { ":14:", "value 14 (node 4, component 1) is '-inf' (expected a finite number)", { 0 }, 0, 0, 14, "-inf", NULL },
        { ":12:", "expected 75 values, found only 6 before 'x1'", { 0 }, 0, 0, 7, "x1", NULL },
        { ":35:", "SCALARS solid has 2 components (expected 1", { 0 }, 0, 0, 0, NULL,
          "SCALARS solid int 2\nLOOKUP_TABLE default\n" },
        { ":37:", "SCALARS solid (1 component for each of 25 nodes): expected 25 values, found only 3",
          { 0 }, 0, 0, 0, NULL, "SCALARS solid int\nLOOKUP_TABLE default\n0 0 1\n" },
        { ":35:", "unexpected 'VELOCITY'", { 0 }, 0, 0, 0, NULL, "VELOCITY 1 2 3\n" },
        { ":", "no VECTORS array in POINT_DATA", { [8] = "SCALARS p double" }, 25, 0, 0, NULL, NULL },
    };
    char buf[8192];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vtk_bad_write(&cases[k], buf, sizeof buf);
        expect_refused("bad.vtk", buf, strlen(buf), cases[k].where, cases[k].expect);
    }
}

static void malformed_binary_vtk_reports_the_byte_offset(void **state)
{
    (void)state;
    const char *head = "# vtk DataFile Version 3.0\nb\nBINARY\nDATASET STRUCTURED_POINTS\n"
                       "DIMENSIONS 4 4 1\nORIGIN 0 0 0\nSPACING 0.07 0.07 1\nPOINT_DATA 16\n"
                       "VECTORS velocity double\n";
    size_t hl = strlen(head);
    unsigned char buf[1024];
    memcpy(buf, head, hl);
    char where[64];
    /* truncated: 47 of the 48 doubles */
    memset(buf + hl, 0, 47 * 8);
    snprintf(where, sizeof where, ": byte %zu:", hl);
    expect_refused("trunc.vtk", buf, hl + 47 * 8, where,
                   "expected 48 double values (384 bytes) of binary data, the file has only 376 bytes left");
    /* a NaN as the 5th value: big-endian 0x7ff8... */
    memset(buf + hl, 0, 48 * 8);
    buf[hl + 4 * 8] = 0x7f, buf[hl + 4 * 8 + 1] = 0xf8;
    snprintf(where, sizeof where, ": byte %zu:", hl + 32);
    expect_refused("nan.vtk", buf, hl + 48 * 8, where, "value 5 (node 1, component 1) is nan (expected a finite number)");
    /* a solid mask cut short, after the velocity */
    const char *tail = "\nSCALARS solid unsigned_char\nLOOKUP_TABLE default\n";
    memset(buf + hl, 0, 48 * 8);
    memcpy(buf + hl + 384, tail, strlen(tail));
    size_t at = hl + 384 + strlen(tail);
    memset(buf + at, 0, 10);
    snprintf(where, sizeof where, ": byte %zu:", at);
    expect_refused("mask.vtk", buf, at + 10, where, "SCALARS solid (1 component for each of 16 nodes)");
}

/* A 5 x 4 text grid at spacing 0.07 with one change. */
typedef enum text_change { DROP, DUP, SHIFT, COLS3, MIXED, WORD, NAN_VALUE, FEW_X } text_change;

static size_t text_bad(text_change c, char *buf, size_t size)
{
    size_t len = (size_t)snprintf(buf, size, "# x y ux uy solid\n");
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 5; i++) {
            int node = j * 5 + i; /* on line node + 2 */
            double x = 0.1 + 0.07 * i, y = 0.2 + 0.07 * j;
            if (c == DROP && node == 13) continue;
            if (c == SHIFT && i == 2) x += 0.01;
            if (c == FEW_X) x = 0.1 + 0.07 * (i % 3);
            const char *rest = "0.5 0.25 0";
            if (c == COLS3 && node == 7) rest = "0.5";
            if (c == MIXED && node == 7) rest = "0.5 0.25";
            if (c == WORD && node == 7) rest = "0.5 fast 0";
            if (c == NAN_VALUE && node == 7) rest = "0.5 nan 0";
            for (int copy = 0; copy < (c == DUP && node == 16 ? 2 : 1); copy++)
                len += (size_t)snprintf(buf + len, size - len, "%.9g %.9g %s\n", x, y, rest);
        }
    return len;
}

static void every_malformed_text_grid_is_refused_with_file_line_and_expectation(void **state)
{
    (void)state;
    struct {
        text_change c;
        const char *where, *expect;
    } cases[] = {
        { DROP, ":", "text grid is incomplete: node (x, y) = (0.31, 0.34) (column 3, row 2 of 5 x 4) is missing" },
        { DUP, ":19:", "duplicate node (x, y) = (0.17, 0.41), first on line 18" },
        { SHIFT, ":4:", "text grid is not regular: x = 0.25 is" },
        { COLS3, ":9:", "expected 4 or 5 numbers 'x y ux uy [solid]', found 3" },
        { MIXED, ":9:", "4 numbers, but line 2 has 5" },
        { WORD, ":9:", "column 4: expected a number (x y ux uy [solid]), found 'fast'" },
        { NAN_VALUE, ":9:", "column 4 is nan (expected a finite number)" },
        { FEW_X, ":", "text grid has 3 distinct x values (expected >= 4" },
    };
    char buf[4096];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        size_t len = text_bad(cases[k].c, buf, sizeof buf);
        expect_refused("bad.txt", buf, len, cases[k].where, cases[k].expect);
    }
    expect_refused("empty.txt", "# only a comment\n\n", 18, ":", "no grid nodes");
}

static void missing_file_and_bad_scales_are_refused(void **state)
{
    (void)state;
    char path[512];
    path_of(path, sizeof path, "no-such-grid.vtk");
    ef_flow_def d = { .kind = "grid", .file = path, .length_scale = 1, .velocity_scale = 1 };
    ef_err err = { 0 };
    assert_null(ef_flow_create(&d, &err));
    assert_int_equal(err.code, EF_EIO);
    assert_non_null(strstr(err.msg, path));
    assert_non_null(strstr(err.msg, "cannot open flow grid"));
    d.file = NULL;
    assert_null(ef_flow_create(&d, &err));
    assert_non_null(strstr(err.msg, "kind = grid needs a file"));
    d.file = path, d.length_scale = 0;
    assert_null(ef_flow_create(&d, &err));
    assert_int_equal(err.code, EF_EINPUT);
    assert_non_null(strstr(err.msg, "must be positive"));
    assert_true(ef_names_has(ef_flow_kind_name, "grid"));
}

/* ---- Jeffery orbits -------------------------------------------------- */

/* Shear G sampled on x in [-1.03, 4.223], y in [-0.83, 0.99] at 0.07. */
static ef_flow *shear_grid(void)
{
    spec s = { SHEAR, 76, 27, -1.03, -0.83, 0.07, NULL, 0 };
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

static int make_tmpdir(void **state)
{
    (void)state;
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/ef_flow_grid_XXXXXX", base && *base ? base : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_tmpdir(void **state)
{
    (void)state;
    return rmdir(tmpdir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(linear_shear_and_rotation_are_reproduced_to_rounding_by_every_reader),
        cmocka_unit_test(bicubic_error_falls_at_order_4_for_u_and_3_for_grad_u),
        cmocka_unit_test(ascii_binary_and_text_readers_give_the_same_field),
        cmocka_unit_test(float_vectors_match_the_double_field_to_single_precision),
        cmocka_unit_test(velocity_and_gradient_vanish_inside_solids_and_outside_the_grid),
        cmocka_unit_test(a_point_is_solid_exactly_when_its_nearest_node_is),
        cmocka_unit_test(length_and_velocity_scales_give_cm_and_cm_per_s),
        cmocka_unit_test(vtk_reader_finds_the_first_vectors_and_the_solid_mask_among_other_arrays),
        cmocka_unit_test(every_malformed_vtk_file_is_refused_with_file_line_and_expectation),
        cmocka_unit_test(malformed_binary_vtk_reports_the_byte_offset),
        cmocka_unit_test(every_malformed_text_grid_is_refused_with_file_line_and_expectation),
        cmocka_unit_test(missing_file_and_bad_scales_are_refused),
        cmocka_unit_test(jeffery_rate_in_a_grid_shear_flow_matches_the_analytic_rate),
        cmocka_unit_test(jeffery_orbit_in_a_grid_shear_flow_matches_the_analytic_run),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
