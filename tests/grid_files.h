/* grid_files.h — what the gridded-flow tests share: analytic fields, grid
 * files written from them (ASCII VTK, big-endian binary VTK, text) in a
 * temporary directory, and reading them back.  Included by
 * test_flow_grid.c and test_field_readers.c; static inline, so a test that
 * uses part of it compiles cleanly. */
#ifndef GRID_FILES_H
#define GRID_FILES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_flow.h"

static char tmpdir[256]; /* made by the group setup, removed by its teardown */

/* ---- analytic fields ------------------------------------------------- */

typedef enum kind { SHEAR, ROTATION, VORTEX } kind;

static const double G = 1.3; /* 1/s, not round on purpose */

static inline void exact(kind k, double x, double y, ef_flow_sample *s)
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
    double hy;                        /* y spacing; 0: h */
} spec;

static inline double spacing_y(const spec *s) { return s->hy > 0 ? s->hy : s->h; }
static inline double node_x(const spec *s, size_t i) { return s->x0 + (double)i * s->h; }
static inline double node_y(const spec *s, size_t j) { return s->y0 + (double)j * spacing_y(s); }

/* The file's velocity at node (i, j): the exact field, 0 on solid nodes. */
static inline void node_u(const spec *s, size_t i, size_t j, double u[2], int *solid)
{
    ef_flow_sample e;
    double x = node_x(s, i), y = node_y(s, j);
    *solid = s->solid && s->solid(x, y);
    exact(s->k, x, y, &e);
    u[0] = *solid ? 0.0 : e.u[0];
    u[1] = *solid ? 0.0 : e.u[1];
}

static inline void path_of(char *path, size_t size, const char *name)
{
    snprintf(path, size, "%s/%s", tmpdir, name);
}

static inline void put_be(FILE *fp, const void *v, size_t size)
{
    const unsigned char *p = v;
    int one = 1;
    int little = *(const unsigned char *)&one == 1;
    for (size_t k = 0; k < size; k++) fputc(p[little ? size - 1 - k : k], fp);
}

static inline void write_vtk(const char *path, const spec *s, int binary)
{
    FILE *fp = fopen(path, "wb");
    assert_non_null(fp);
    size_t n = s->nx * s->ny;
    fprintf(fp, "# vtk DataFile Version 3.0\nellipflow test grid\n%s\n"
                "DATASET STRUCTURED_POINTS\nDIMENSIONS %zu %zu 1\nORIGIN %.17g %.17g 0\n"
                "SPACING %.17g %.17g 1\nPOINT_DATA %zu\nVECTORS velocity %s\n",
            binary ? "BINARY" : "ASCII", s->nx, s->ny, s->x0, s->y0, s->h, spacing_y(s), n,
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
static inline void write_text(const char *path, const spec *s)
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

static inline void write_grid(const char *path, const spec *s, format f)
{
    if (f == TEXT) write_text(path, s);
    else write_vtk(path, s, f == VTK_BINARY);
}

static inline ef_flow *open_grid(const char *path, double ls, double vs)
{
    ef_flow_def d = { .kind = "grid", .file = path, .length_scale = ls, .velocity_scale = vs };
    ef_err err = { 0 };
    ef_flow *f = ef_flow_create(&d, &err);
    if (!f) print_message("%s\n", err.msg);
    assert_non_null(f);
    return f;
}

/* Write s in format f, read it back (cm, cm/s units), delete the file. */
static inline ef_flow *grid_of(const spec *s, format f)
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
static inline void max_errors(const ef_flow *flow, kind k, double xa, double xb, double ya, double yb,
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

static inline int is_zero(const ef_flow_sample *s)
{
    return s->u[0] == 0 && s->u[1] == 0 && s->J[0][0] == 0 && s->J[0][1] == 0 && s->J[1][0] == 0
           && s->J[1][1] == 0;
}

/* ---- the group's temporary directory --------------------------------- */

static inline int make_tmpdir(void **state)
{
    (void)state;
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/ef_flow_grid_XXXXXX", base && *base ? base : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static inline int remove_tmpdir(void **state)
{
    (void)state;
    return rmdir(tmpdir);
}

#endif
