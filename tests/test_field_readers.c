/* The flow-field readers (model/ef_field_*.c): a VTK file with arrays and
 * sections around the ones read gives the plain file's field; every
 * malformed VTK (ASCII and binary) and text grid is refused with a message
 * naming the file, the line (or byte) and what was expected; a missing file
 * and bad scales are refused.  Links the model library alone: the readers
 * need no integrator. */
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

#include "grid_files.h"

#include "ef_flow.h"
#include "ef_names.h"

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
        spec plain = { SHEAR, nx, ny, 0.1, 0.2, 0.07, corner_solid, 0, 0 };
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
        /* found by make fuzz: a header claiming more nodes than the file can
         * hold was allocated first (ASan: allocation-size-too-big) */
        { ":", "DIMENSIONS 5000000000 5 1 claims 25000000000 nodes, but the",
          { [4] = "DIMENSIONS 5000000000 5 1" }, 0, 0, 0, NULL, NULL },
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
typedef enum text_change { DROP, DUP, SHIFT, MOVED, COLS3, MIXED, WORD, NAN_VALUE, FEW_X } text_change;

static size_t text_bad(text_change c, char *buf, size_t size)
{
    size_t len = (size_t)snprintf(buf, size, "# x y ux uy solid\n");
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 5; i++) {
            int node = j * 5 + i; /* on line node + 2 */
            double x = 0.1 + 0.07 * i, y = 0.2 + 0.07 * j;
            if (c == DROP && node == 13) continue;
            if (c == SHIFT && i == 2) x += 0.01;
            if (c == MOVED && node == 17) x += 0.03; /* one node off its column, on line 19 */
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
        { MOVED, ":19:", "text grid is not regular: x = 0.27 holds 1 node where the other x values hold up to 4" },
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(vtk_reader_finds_the_first_vectors_and_the_solid_mask_among_other_arrays),
        cmocka_unit_test(every_malformed_vtk_file_is_refused_with_file_line_and_expectation),
        cmocka_unit_test(malformed_binary_vtk_reports_the_byte_offset),
        cmocka_unit_test(every_malformed_text_grid_is_refused_with_file_line_and_expectation),
        cmocka_unit_test(missing_file_and_bad_scales_are_refused),
    };
    return cmocka_run_group_tests(tests, make_tmpdir, remove_tmpdir);
}
