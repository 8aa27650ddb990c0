/* ef_flow_grid — [flow] kind = grid: a stationary 2D velocity field sampled
 * on a regular grid of nx x ny nodes, read from a file and interpolated
 * bicubically (GSL interp2d), so u and grad u are continuous.
 *
 * Files: legacy VTK STRUCTURED_POINTS (ASCII or big-endian BINARY;
 * DIMENSIONS nx ny 1, the first VECTORS array of POINT_DATA is the
 * velocity, an optional SCALARS array named "solid" marks solid nodes,
 * nonzero = solid), or a text grid of lines "x y ux uy [solid]" in any
 * order ('#' starts a comment line) that must fill a regular grid.  A file
 * whose name ends in .vtk or that starts with "# vtk" is read as VTK.
 *
 * Invariant: after create, the node coordinates are strictly increasing
 * and every stored value is finite, so no GSL call in eval can fail (GSL's
 * default error handler aborts); solid nodes carry u = 0 (no-slip) even if
 * the file says otherwise.  Eval is pure: it passes NULL accelerators
 * (GSL then bisects the node arrays instead of caching the last cell in a
 * mutable gsl_interp_accel), so threads may share one grid.
 *
 * Solids: a point is solid when its nearest node is solid.  That puts the
 * wall half-way between a fluid and a solid node, where a staircase wall
 * of cell-centred CFD data lies; the stricter "any of the cell's four
 * nodes" rule would erase the last fluid cell next to every wall, the
 * looser "all four" would let particles into the wall's first cell.
 * Inside solids and outside the grid (edges included in the grid) u = 0
 * and grad u = 0.
 *
 * Accuracy: GSL's bicubic takes the node derivatives from natural cubic
 * splines along each grid line, so away from the outer edges u is 4th and
 * grad u 3rd order in the spacing; within a few nodes of an outer edge the
 * natural end condition (u'' = 0) makes them 2nd order.  Linear fields are
 * exact everywhere.
 *
 * Units: file coordinates times length_scale are cm, file velocities times
 * velocity_scale are cm/s; the gradient is then 1/s. */
#include "ef_flow.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_interp2d.h>
#include <gsl/gsl_spline2d.h>

enum { MIN_NODES = 4 }; /* bicubic needs 4 nodes a direction */

/* ---- the interpolated field ------------------------------------------ */

typedef struct grid {
    size_t nx, ny;
    double x0, y0, hx, hy;     /* first node and spacing, cm */
    double xmax, ymax;         /* last node, cm */
    unsigned char *solid;      /* nx*ny, x fastest, 1 = solid; NULL = no mask */
    gsl_spline2d *ux, *uy;     /* cm/s on the nodes */
} grid;

static void grid_free(void *state)
{
    grid *g = state;
    if (!g) return;
    gsl_spline2d_free(g->ux);
    gsl_spline2d_free(g->uy);
    free(g->solid);
    free(g);
}

/* Index of the node nearest (x, y), which lies inside the grid. */
static size_t nearest_node(const grid *g, double x, double y)
{
    size_t i = (size_t)floor((x - g->x0) / g->hx + 0.5);
    size_t j = (size_t)floor((y - g->y0) / g->hy + 0.5);
    if (i >= g->nx) i = g->nx - 1;
    if (j >= g->ny) j = g->ny - 1;
    return j * g->nx + i;
}

static void grid_eval(const void *state, double x, double y, ef_flow_sample *s)
{
    const grid *g = state;
    memset(s, 0, sizeof *s);
    /* written so that NaN counts as outside */
    if (!(x >= g->x0 && x <= g->xmax && y >= g->y0 && y <= g->ymax)) return;
    if (g->solid && g->solid[nearest_node(g, x, y)]) return;
    s->u[0] = gsl_spline2d_eval(g->ux, x, y, NULL, NULL);
    s->u[1] = gsl_spline2d_eval(g->uy, x, y, NULL, NULL);
    s->J[0][0] = gsl_spline2d_eval_deriv_x(g->ux, x, y, NULL, NULL);
    s->J[0][1] = gsl_spline2d_eval_deriv_y(g->ux, x, y, NULL, NULL);
    s->J[1][0] = gsl_spline2d_eval_deriv_x(g->uy, x, y, NULL, NULL);
    s->J[1][1] = gsl_spline2d_eval_deriv_y(g->uy, x, y, NULL, NULL);
}

/* ---- what a reader returns: the field in file units ------------------ */

typedef struct field {
    size_t nx, ny;
    double x0, y0, hx, hy;
    double *ux, *uy;      /* nx*ny, x fastest */
    unsigned char *solid; /* nx*ny or NULL */
} field;

static void field_clear(field *f)
{
    free(f->ux);
    free(f->uy);
    free(f->solid);
    memset(f, 0, sizeof *f);
}

/* nx*ny, or 0 if the product overflows what we could allocate. */
static size_t node_count(size_t nx, size_t ny)
{
    if (nx && ny > SIZE_MAX / (3 * sizeof(double)) / nx) return 0;
    return nx * ny;
}

static int field_alloc(field *f, int with_solid, ef_err *err)
{
    size_t n = node_count(f->nx, f->ny);
    f->ux = n ? malloc(n * sizeof *f->ux) : NULL;
    f->uy = n ? malloc(n * sizeof *f->uy) : NULL;
    f->solid = with_solid && n ? calloc(n, 1) : NULL;
    if (!f->ux || !f->uy || (with_solid && !f->solid)) {
        field_clear(f);
        return ef_err_set(err, EF_ENOMEM, "out of memory for a %zu x %zu flow grid", f->nx, f->ny);
    }
    return 0;
}

/* ---- the file, in memory, with a cursor ------------------------------ */

typedef struct rd {
    const char *path;
    const unsigned char *b;
    size_t n, pos;
    long line;        /* line of b[pos], from 1 */
    long tok_line;    /* line and offset of the last word read */
    size_t tok_pos;
    int past_binary;  /* binary data were passed: lines no longer count */
    ef_err *err;
} rd;

static int load_file(const char *path, unsigned char **buf, size_t *len, ef_err *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open flow grid: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    unsigned char *b = malloc(cap + 1);
    while (b) {
        n += fread(b + n, 1, cap - n, fp);
        if (n < cap) break;
        unsigned char *t = realloc(b, 2 * cap + 1);
        if (!t) free(b);
        b = t, cap *= 2;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (!b) return ef_err_set(err, EF_ENOMEM, "%s: out of memory reading the flow grid", path);
    if (bad) {
        free(b);
        return ef_err_set(err, EF_EIO, "%s: read error", path);
    }
    b[n] = 0;
    *buf = b, *len = n;
    return 0;
}

/* An input error at a line (line > 0), at a byte offset (line = 0), or in
 * the file as a whole (line < 0). */
static int fail_at(const rd *r, long line, size_t off, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail_at(const rd *r, long line, size_t off, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0) return ef_err_set(r->err, EF_EINPUT, "%s:%ld: %s", r->path, line, msg);
    if (line == 0) return ef_err_set(r->err, EF_EINPUT, "%s: byte %zu: %s", r->path, off, msg);
    return ef_err_set(r->err, EF_EINPUT, "%s: %s", r->path, msg);
}

/* ... at the last word read: its line, or its byte offset past binary data. */
#define FAIL_TOK(r, ...) \
    fail_at((r), (r)->past_binary ? 0 : (r)->tok_line, (r)->tok_pos, __VA_ARGS__)

static int at_end(const rd *r) { return r->pos >= r->n; }

static void skip_blank(rd *r, int cross_lines)
{
    while (!at_end(r)) {
        int c = r->b[r->pos];
        if (c == '\n') {
            if (!cross_lines) return;
            r->line++;
        } else if (!isspace(c)) {
            return;
        }
        r->pos++;
    }
}

/* The next word (up to white space) into w, NUL-terminated, at most
 * size - 1 characters (a longer word is cut, and so cannot parse as a
 * number or keyword).  0 if none is left in the file, or on this line
 * when !cross_lines. */
static int next_word(rd *r, char *w, size_t size, int cross_lines)
{
    skip_blank(r, cross_lines);
    r->tok_line = r->line, r->tok_pos = r->pos;
    if (at_end(r) || r->b[r->pos] == '\n') {
        w[0] = 0;
        return 0;
    }
    size_t k = 0;
    while (!at_end(r) && !isspace(r->b[r->pos])) {
        if (k + 1 < size) w[k++] = (char)r->b[r->pos];
        r->pos++;
    }
    w[k] = 0;
    return 1;
}

/* The rest of the current line (without '\r\n') into w; moves past it. */
static void rest_of_line(rd *r, char *w, size_t size)
{
    r->tok_line = r->line, r->tok_pos = r->pos;
    size_t k = 0;
    while (!at_end(r) && r->b[r->pos] != '\n') {
        if (k + 1 < size) w[k++] = (char)r->b[r->pos];
        r->pos++;
    }
    while (k && (w[k - 1] == '\r' || w[k - 1] == ' ' || w[k - 1] == '\t')) k--;
    w[k] = 0;
    if (!at_end(r)) r->pos++, r->line++;
}

/* Nothing but blanks may follow on this line; moves to the next line,
 * where binary data start. */
static int end_line(rd *r, const char *what)
{
    char w[64];
    if (next_word(r, w, sizeof w, 0))
        return FAIL_TOK(r, "unexpected '%s' after %s (expected the end of the line)", w, what);
    if (!at_end(r)) r->pos++, r->line++;
    return 0;
}

static int word_is(const char *w, const char *keyword) { return strcasecmp(w, keyword) == 0; }

static int parse_double(const char *w, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(w, &end);
    return end != w && *end == 0;
}

static int parse_size(const char *w, long *v)
{
    char *end;
    errno = 0;
    *v = strtol(w, &end, 10);
    return end != w && *end == 0 && errno == 0;
}

/* The next word on this line as a finite number (what names it). */
static int header_double(rd *r, const char *what, double *v)
{
    char w[128];
    if (!next_word(r, w, sizeof w, 0))
        return FAIL_TOK(r, "%s: expected a number, found the end of the line", what);
    if (!parse_double(w, v) || !isfinite(*v))
        return FAIL_TOK(r, "%s: expected a finite number, found '%s'", what, w);
    return 0;
}

static int header_long(rd *r, const char *what, long *v)
{
    char w[128];
    if (!next_word(r, w, sizeof w, 0))
        return FAIL_TOK(r, "%s: expected an integer, found the end of the line", what);
    if (!parse_size(w, v)) return FAIL_TOK(r, "%s: expected an integer, found '%s'", what, w);
    return 0;
}

/* ---- legacy VTK -------------------------------------------------------- */

typedef enum vtk_kind { VTK_INT, VTK_UINT, VTK_REAL } vtk_kind;

typedef struct vtk_type {
    const char *name;
    size_t size;
    vtk_kind kind;
} vtk_type;

/* The data types with a fixed size in a legacy binary file ("long" is
 * whatever the writer's C compiler made it, so it is left out). */
static const vtk_type vtk_types[] = {
    { "unsigned_char", 1, VTK_UINT },  { "char", 1, VTK_INT },
    { "unsigned_short", 2, VTK_UINT }, { "short", 2, VTK_INT },
    { "unsigned_int", 4, VTK_UINT },   { "int", 4, VTK_INT },
    { "vtktypeuint64", 8, VTK_UINT },  { "vtktypeint64", 8, VTK_INT },
    { "float", 4, VTK_REAL },          { "double", 8, VTK_REAL },
};

static const vtk_type *vtk_type_find(const char *name)
{
    for (size_t k = 0; k < sizeof vtk_types / sizeof vtk_types[0]; k++)
        if (word_is(name, vtk_types[k].name)) return &vtk_types[k];
    return NULL;
}

/* A big-endian value of type t at p, as a double. */
static double vtk_decode(const vtk_type *t, const unsigned char *p)
{
    uint64_t u = 0;
    for (size_t k = 0; k < t->size; k++) u = (u << 8) | p[k];
    if (t->kind == VTK_REAL) {
        if (t->size == 4) {
            uint32_t u32 = (uint32_t)u;
            float f;
            memcpy(&f, &u32, sizeof f);
            return f;
        }
        double d;
        memcpy(&d, &u, sizeof d);
        return d;
    }
    if (t->kind == VTK_UINT) return (double)u;
    if (t->size == 8) {
        int64_t i64;
        memcpy(&i64, &u, sizeof i64);
        return (double)i64;
    }
    /* two's complement of t->size bytes */
    int bits = (int)(8 * t->size);
    return (u >> (bits - 1)) & 1 ? (double)u - ldexp(1.0, bits) : (double)u;
}

/* " (node i, component c)" for value k of an array of per components. */
static const char *value_node(size_t k, size_t per, char *buf, size_t size)
{
    if (per < 2) return "";
    snprintf(buf, size, " (node %zu, component %zu)", k / per, k % per);
    return buf;
}

/* Read count values of type t (out may be NULL to skip them); what names
 * the array in messages, per is the values a node for the hint. */
static int vtk_values(rd *r, int binary, const vtk_type *t, size_t count, double *out,
                      const char *what, size_t per)
{
    char node[64];
    if (binary) {
        size_t start = r->pos, left = r->n - r->pos;
        if (count > left / t->size) {
            return fail_at(r, 0, start,
                           "%s: expected %zu %s values (%zu bytes) of binary data, the file has "
                           "only %zu bytes left (truncated?)",
                           what, count, t->name, count * t->size, left);
        }
        for (size_t k = 0; k < count; k++) {
            double v = vtk_decode(t, r->b + start + k * t->size);
            if (!isfinite(v))
                return fail_at(r, 0, start + k * t->size,
                               "%s: value %zu%s is %g (expected a finite number)", what, k + 1,
                               value_node(k, per, node, sizeof node), v);
            if (out) out[k] = v;
        }
        r->pos = start + count * t->size;
        r->past_binary = 1;
        return 0;
    }
    char w[128];
    for (size_t k = 0; k < count; k++) {
        double v;
        long prev_line = r->tok_line;
        int got = next_word(r, w, sizeof w, 1);
        if (!got) r->tok_line = prev_line; /* name the last line, not the one after it */
        if (!got || !parse_double(w, &v)) {
            char hint[160] = "";
            if (per > 1 && k % (per - 1) == 0 && k / (per - 1) == count / per)
                snprintf(hint, sizeof hint, " (%zu components a node? expected %zu)", per - 1, per);
            return FAIL_TOK(r, "%s: expected %zu values, found only %zu before %s%s%s%s", what,
                            count, k, got ? "'" : "the end of the file", got ? w : "",
                            got ? "'" : "", hint);
        }
        if (!isfinite(v))
            return FAIL_TOK(r, "%s: value %zu%s is '%s' (expected a finite number)", what, k + 1,
                            value_node(k, per, node, sizeof node), w);
        if (out) out[k] = v;
    }
    return 0;
}

/* "name type" of an attribute line: the name into name, the type checked. */
static int vtk_name_type(rd *r, const char *attr, char *name, size_t nsize, const vtk_type **t)
{
    char w[64];
    if (!next_word(r, name, nsize, 0))
        return FAIL_TOK(r, "%s: expected a name and a data type", attr);
    if (!next_word(r, w, sizeof w, 0))
        return FAIL_TOK(r, "%s %s: expected a data type (float, double, int, ...)", attr, name);
    if (!(*t = vtk_type_find(w)))
        return FAIL_TOK(r, "%s %s: unknown or unsupported data type '%s' (expected float, "
                        "double, int, unsigned_char, ...)", attr, name, w);
    return 0;
}

typedef struct vtk_state {
    field *f;
    int binary;
    size_t n;          /* values a component in this section */
    int points;        /* in POINT_DATA (else CELL_DATA, all skipped) */
    int have_points, have_velocity, have_solid;
} vtk_state;

/* An error at the keyword that began this line (line, or byte offset past
 * binary data). */
#define FAIL_KW(r, kwline, kwpos, ...) \
    fail_at((r), (r)->past_binary ? 0 : (kwline), (kwpos), __VA_ARGS__)

static int vtk_vectors(rd *r, vtk_state *s)
{
    char name[128], what[200];
    const vtk_type *t;
    long kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    if ((rc = vtk_name_type(r, "VECTORS", name, sizeof name, &t))) return rc;
    if ((rc = end_line(r, "VECTORS name type"))) return rc;
    snprintf(what, sizeof what, "VECTORS %s (3 components for each of %zu %s)", name, s->n,
             s->points ? "nodes" : "cells");
    if (!s->points || s->have_velocity) return vtk_values(r, s->binary, t, 3 * s->n, NULL, what, 3);
    if (t->kind != VTK_REAL)
        return FAIL_KW(r, kwline, kwpos,
                       "VECTORS %s: type '%s' (expected float or double for the velocity)", name,
                       t->name);
    double *v = malloc(3 * s->n * sizeof *v);
    if (!v) return ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
    rc = vtk_values(r, s->binary, t, 3 * s->n, v, what, 3);
    if (!rc) {
        for (size_t k = 0; k < s->n; k++) s->f->ux[k] = v[3 * k], s->f->uy[k] = v[3 * k + 1];
        s->have_velocity = 1;
    }
    free(v);
    return rc;
}

/* SCALARS name type [ncomp], then an optional LOOKUP_TABLE name line. */
static int vtk_scalars(rd *r, vtk_state *s)
{
    char name[128], w[64], what[200];
    const vtk_type *t;
    long ncomp = 1, kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    if ((rc = vtk_name_type(r, "SCALARS", name, sizeof name, &t))) return rc;
    if (next_word(r, w, sizeof w, 0) && (!parse_size(w, &ncomp) || ncomp < 1 || ncomp > 4))
        return FAIL_TOK(r, "SCALARS %s: expected a component count 1..4, found '%s'", name, w);
    if ((rc = end_line(r, "SCALARS name type [components]"))) return rc;
    size_t save = r->pos;
    long save_line = r->line;
    if (next_word(r, w, sizeof w, 1) && word_is(w, "LOOKUP_TABLE")) {
        if (!next_word(r, w, sizeof w, 0))
            return FAIL_TOK(r, "SCALARS %s: LOOKUP_TABLE needs a table name (default)", name);
        if ((rc = end_line(r, "LOOKUP_TABLE name"))) return rc;
    } else {
        r->pos = save, r->line = save_line;
    }
    int is_mask = s->points && !s->have_solid && strcmp(name, "solid") == 0;
    if (is_mask && ncomp != 1)
        return FAIL_KW(r, kwline, kwpos,
                       "SCALARS solid has %ld components (expected 1: nonzero = solid node)", ncomp);
    snprintf(what, sizeof what, "SCALARS %s (%ld component%s for each of %zu %s)", name, ncomp,
             ncomp > 1 ? "s" : "", s->n, s->points ? "nodes" : "cells");
    if (!is_mask) return vtk_values(r, s->binary, t, (size_t)ncomp * s->n, NULL, what, 0);
    double *v = malloc(s->n * sizeof *v);
    if (!v) return ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
    rc = vtk_values(r, s->binary, t, s->n, v, what, 0);
    if (!rc) {
        for (size_t k = 0; k < s->n; k++) s->f->solid[k] = v[k] != 0.0;
        s->have_solid = 1;
    }
    free(v);
    return rc;
}

/* POINT_DATA n or CELL_DATA n: the count must fit the grid. */
static int vtk_section(rd *r, vtk_state *s, int points)
{
    long n, kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    const char *kw = points ? "POINT_DATA" : "CELL_DATA";
    if ((rc = header_long(r, kw, &n))) return rc;
    size_t nx = s->f->nx, ny = s->f->ny;
    size_t want = points ? node_count(nx, ny) : node_count(nx - 1, ny - 1);
    if (n < 0 || (size_t)n != want)
        return FAIL_KW(r, kwline, kwpos, "%s %ld does not match DIMENSIONS %zu %zu 1: expected "
                       "%zu %s", kw, n, nx, ny, want, points ? "nodes" : "cells");
    if (points && s->have_points) return FAIL_KW(r, kwline, kwpos, "a second POINT_DATA section");
    s->n = want, s->points = points;
    s->have_points |= points;
    return end_line(r, points ? "POINT_DATA n" : "CELL_DATA n");
}

/* Attributes that are read only to be passed over. */
static int vtk_skip_attribute(rd *r, vtk_state *s, const char *kw)
{
    char name[128], w[64];
    const vtk_type *t;
    int rc;
    size_t per = 0;
    if (word_is(kw, "NORMALS") || word_is(kw, "TENSORS") || word_is(kw, "TENSORS6")) {
        if ((rc = vtk_name_type(r, kw, name, sizeof name, &t))) return rc;
        per = word_is(kw, "NORMALS") ? 3 : word_is(kw, "TENSORS") ? 9 : 6;
    } else if (word_is(kw, "TEXTURE_COORDINATES")) {
        long dim;
        if (!next_word(r, name, sizeof name, 0)) return FAIL_TOK(r, "%s: expected a name", kw);
        if ((rc = header_long(r, "TEXTURE_COORDINATES dimension", &dim))) return rc;
        if (dim < 1 || dim > 3) return FAIL_TOK(r, "TEXTURE_COORDINATES: dimension %ld (expected 1..3)", dim);
        if (!next_word(r, w, sizeof w, 0) || !(t = vtk_type_find(w)))
            return FAIL_TOK(r, "TEXTURE_COORDINATES %s: expected a data type, found '%s'", name, w);
        per = (size_t)dim;
    } else { /* COLOR_SCALARS name n: floats in ASCII, unsigned char in binary */
        long nv;
        if (!next_word(r, name, sizeof name, 0)) return FAIL_TOK(r, "%s: expected a name", kw);
        if ((rc = header_long(r, "COLOR_SCALARS values a node", &nv))) return rc;
        if (nv < 1 || nv > 4) return FAIL_TOK(r, "COLOR_SCALARS: %ld values a node (expected 1..4)", nv);
        t = vtk_type_find(s->binary ? "unsigned_char" : "float");
        per = (size_t)nv;
    }
    if ((rc = end_line(r, kw))) return rc;
    char what[256];
    snprintf(what, sizeof what, "%.24s %.64s (%zu values for each of %zu %s)", kw, name, per,
             s->n, s->points ? "nodes" : "cells");
    return vtk_values(r, s->binary, t, per * s->n, NULL, what, 0);
}

/* LOOKUP_TABLE name size: size RGBA entries, floats in ASCII, bytes in binary. */
static int vtk_skip_lookup_table(rd *r, vtk_state *s)
{
    char name[128];
    long size;
    int rc;
    if (!next_word(r, name, sizeof name, 0)) return FAIL_TOK(r, "LOOKUP_TABLE: expected a name and a size");
    if ((rc = header_long(r, "LOOKUP_TABLE size", &size))) return rc;
    if (size < 0 || size > (1L << 24))
        return FAIL_TOK(r, "LOOKUP_TABLE %s: size %ld (expected 0 .. 2^24)", name, size);
    if ((rc = end_line(r, "LOOKUP_TABLE name size"))) return rc;
    return vtk_values(r, s->binary, vtk_type_find(s->binary ? "unsigned_char" : "float"),
                      4 * (size_t)size, NULL, "LOOKUP_TABLE entries", 0);
}

/* FIELD name n, then n arrays "name components tuples type" + data. */
static int vtk_skip_field(rd *r, vtk_state *s)
{
    char name[128], w[64];
    long narrays;
    int rc;
    if (!next_word(r, name, sizeof name, 0)) return FAIL_TOK(r, "FIELD: expected a name and an array count");
    if ((rc = header_long(r, "FIELD array count", &narrays))) return rc;
    if (narrays < 0) return FAIL_TOK(r, "FIELD %s: negative array count", name);
    if ((rc = end_line(r, "FIELD name count"))) return rc;
    for (long a = 0; a < narrays; a++) {
        long nc, nt;
        const vtk_type *t;
        if (!next_word(r, name, sizeof name, 1))
            return FAIL_TOK(r, "FIELD: expected %ld arrays, found %ld", narrays, a);
        if ((rc = header_long(r, "FIELD array components", &nc))) return rc;
        if ((rc = header_long(r, "FIELD array tuples", &nt))) return rc;
        if (!next_word(r, w, sizeof w, 0) || !(t = vtk_type_find(w)))
            return FAIL_TOK(r, "FIELD array %s: expected a data type, found '%s'", name, w);
        if (nc < 1 || nt < 0 || (size_t)nt > SIZE_MAX / 16 / (size_t)nc)
            return FAIL_TOK(r, "FIELD array %s: bad size %ld x %ld", name, nc, nt);
        if ((rc = end_line(r, "FIELD array header"))) return rc;
        if ((rc = vtk_values(r, s->binary, t, (size_t)nc * (size_t)nt, NULL, name, 0))) return rc;
    }
    return 0;
}

/* METADATA blocks (VTK 5.x) end at an empty line. */
static void vtk_skip_metadata(rd *r)
{
    char w[256];
    rest_of_line(r, w, sizeof w);
    while (!at_end(r)) {
        rest_of_line(r, w, sizeof w);
        if (!w[0]) break;
    }
}

static int read_vtk(rd *r, field *f)
{
    char w[256];
    int rc;
    /* three fixed lines: version, title, format */
    rest_of_line(r, w, sizeof w);
    if (strncasecmp(w, "# vtk DataFile Version", 22) != 0)
        return fail_at(r, 1, 0, "expected the legacy VTK header '# vtk DataFile Version n.n', "
                       "found '%.80s'", w);
    if (at_end(r)) return fail_at(r, 2, 0, "expected a title line, found the end of the file");
    rest_of_line(r, w, sizeof w);
    rest_of_line(r, w, sizeof w);
    int binary;
    char *fmt = w + strspn(w, " \t");
    if (word_is(fmt, "ASCII")) binary = 0;
    else if (word_is(fmt, "BINARY")) binary = 1;
    else return fail_at(r, 3, 0, "expected ASCII or BINARY, found '%.80s'", fmt);

    if (!next_word(r, w, sizeof w, 1) || !word_is(w, "DATASET"))
        return FAIL_TOK(r, "expected 'DATASET STRUCTURED_POINTS', found '%.80s'", w);
    if (!next_word(r, w, sizeof w, 0) || !word_is(w, "STRUCTURED_POINTS"))
        return FAIL_TOK(r, "DATASET is '%.80s' (expected STRUCTURED_POINTS: a regular grid)", w);
    if ((rc = end_line(r, "DATASET STRUCTURED_POINTS"))) return rc;

    vtk_state s = { f, binary, 0, 0, 0, 0, 0 };
    int have_dims = 0, have_origin = 0, have_spacing = 0;
    double sp[3] = { 0 }, org[3] = { 0 };
    long dims[3] = { 0 };
    /* geometry, up to the first POINT_DATA or CELL_DATA */
    for (;;) {
        if (!next_word(r, w, sizeof w, 1))
            return FAIL_TOK(r, "expected POINT_DATA (the velocity), found the end of the file");
        long kwline = r->tok_line;
        if (word_is(w, "DIMENSIONS")) {
            for (int k = 0; k < 3; k++)
                if ((rc = header_long(r, "DIMENSIONS", &dims[k]))) return rc;
            if (dims[2] != 1 || dims[0] < MIN_NODES || dims[1] < MIN_NODES)
                return fail_at(r, kwline, 0,
                               "DIMENSIONS %ld %ld %ld: expected nx ny 1 with nx, ny >= %d (a 2D "
                               "grid; bicubic interpolation needs %d nodes a direction)",
                               dims[0], dims[1], dims[2], MIN_NODES, MIN_NODES);
            have_dims = 1;
        } else if (word_is(w, "ORIGIN")) {
            for (int k = 0; k < 3; k++)
                if ((rc = header_double(r, "ORIGIN", &org[k]))) return rc;
            have_origin = 1;
        } else if (word_is(w, "SPACING") || word_is(w, "ASPECT_RATIO")) {
            for (int k = 0; k < 3; k++)
                if ((rc = header_double(r, "SPACING", &sp[k]))) return rc;
            if (!(sp[0] > 0 && sp[1] > 0))
                return fail_at(r, kwline, 0, "SPACING %g %g %g: expected positive x and y spacing",
                               sp[0], sp[1], sp[2]);
            have_spacing = 1;
        } else if (word_is(w, "FIELD")) {
            if ((rc = vtk_skip_field(r, &s))) return rc;
            continue;
        } else if (word_is(w, "POINT_DATA") || word_is(w, "CELL_DATA")) {
            /* ORIGIN could default to 0 as in VTK, but a file without
             * SPACING has no length unit: demand all three */
            if (!have_dims || !have_origin || !have_spacing)
                return fail_at(r, kwline, 0, "%s before %s (expected DIMENSIONS, ORIGIN and "
                               "SPACING first)", w,
                               !have_dims ? "DIMENSIONS" : !have_origin ? "ORIGIN" : "SPACING");
            break;
        } else {
            return FAIL_TOK(r, "unexpected '%.80s' (expected DIMENSIONS, ORIGIN, SPACING or "
                            "POINT_DATA)", w);
        }
        if ((rc = end_line(r, w))) return rc;
    }
    f->nx = (size_t)dims[0], f->ny = (size_t)dims[1];
    f->x0 = org[0], f->y0 = org[1], f->hx = sp[0], f->hy = sp[1];
    if (!node_count(f->nx, f->ny))
        return fail_at(r, -1, 0, "DIMENSIONS %zu %zu 1: too many nodes", f->nx, f->ny);
    if ((rc = field_alloc(f, 1, r->err))) return rc;

    /* the attribute sections; w holds POINT_DATA or CELL_DATA */
    do {
        if (word_is(w, "POINT_DATA")) rc = vtk_section(r, &s, 1);
        else if (word_is(w, "CELL_DATA")) rc = vtk_section(r, &s, 0);
        else if (word_is(w, "VECTORS")) rc = vtk_vectors(r, &s);
        else if (word_is(w, "SCALARS")) rc = vtk_scalars(r, &s);
        else if (word_is(w, "LOOKUP_TABLE")) rc = vtk_skip_lookup_table(r, &s);
        else if (word_is(w, "FIELD")) rc = vtk_skip_field(r, &s);
        else if (word_is(w, "NORMALS") || word_is(w, "TENSORS") || word_is(w, "TENSORS6")
                 || word_is(w, "TEXTURE_COORDINATES") || word_is(w, "COLOR_SCALARS"))
            rc = vtk_skip_attribute(r, &s, w);
        else if (word_is(w, "METADATA")) vtk_skip_metadata(r);
        else
            rc = FAIL_TOK(r, "unexpected '%.80s' (expected a data attribute: VECTORS, SCALARS, "
                          "FIELD, ..., or POINT_DATA/CELL_DATA)", w);
    } while (!rc && next_word(r, w, sizeof w, 1));
    if (!rc && !s.have_velocity)
        rc = fail_at(r, -1, 0, "no VECTORS array in POINT_DATA (expected the velocity as "
                     "'VECTORS name float|double' after 'POINT_DATA %zu')", f->nx * f->ny);
    if (!rc && !s.have_solid) free(f->solid), f->solid = NULL;
    if (rc) field_clear(f);
    return rc;
}

/* ---- text grid: "x y ux uy [solid]" ----------------------------------- */

typedef struct node {
    double x, y, ux, uy;
    int solid;
    long line;
} node;

typedef struct coord {
    double v;
    long line;
} coord;

static int coord_cmp(const void *a, const void *b)
{
    const coord *p = a, *q = b;
    /* ties by line, so that a node column is named by its first line */
    if (p->v != q->v) return (p->v > q->v) - (p->v < q->v);
    return (p->line > q->line) - (p->line < q->line);
}

/* The distinct values of c (sorted in place), which must be evenly spaced:
 * count into *n, first and spacing into *v0, *h. */
static int text_axis(const rd *r, coord *c, size_t m, char axis, size_t *n, double *v0, double *h)
{
    qsort(c, m, sizeof *c, coord_cmp);
    /* values closer than 1e-7 of the extent are one node column: a grid
     * never has 10^7 nodes a direction, but a writer may round */
    double tol = 1e-7 * (c[m - 1].v - c[0].v);
    size_t k = 1;
    for (size_t i = 1; i < m; i++)
        if (c[i].v - c[k - 1].v > tol) c[k++] = c[i];
    *n = k;
    if (k < MIN_NODES)
        return fail_at(r, -1, 0, "text grid has %zu distinct %c value%s (expected >= %d: bicubic "
                       "interpolation needs %d nodes a direction)", k, axis, k == 1 ? "" : "s",
                       MIN_NODES, MIN_NODES);
    *v0 = c[0].v, *h = (c[k - 1].v - c[0].v) / (double)(k - 1);
    for (size_t i = 1; i < k - 1; i++) {
        double want = *v0 + (double)i * *h;
        /* 1e-3 h: six printed digits are enough, an irregular grid is not */
        if (fabs(c[i].v - want) > 1e-3 * *h)
            return fail_at(r, c[i].line, 0, "text grid is not regular: %c = %.9g is %.3g away "
                           "from the even spacing %.9g (expected %c = %.9g)", axis, c[i].v,
                           c[i].v - want, *h, axis, want);
    }
    return 0;
}

/* Parse one data line into n (4 or 5 numbers; *cols gets the count). */
static int text_line(const rd *r, char *s, long line, node *nd, int *cols)
{
    double v[6];
    int k = 0;
    char *p = s;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',') p++;
        if (!*p) break;
        char *end;
        if (k == 6) break;
        v[k] = strtod(p, &end);
        if (end == p || (*end && !isspace((unsigned char)*end) && *end != ',')) {
            char *e = p + strcspn(p, " \t\r,");
            *e = 0;
            return fail_at(r, line, 0, "column %d: expected a number (x y ux uy [solid]), found "
                           "'%.40s'", k + 1, p);
        }
        if (!isfinite(v[k]))
            return fail_at(r, line, 0, "column %d is %g (expected a finite number)", k + 1, v[k]);
        k++, p = end;
    }
    if (k < 4 || k > 5)
        return fail_at(r, line, 0, "expected 4 or 5 numbers 'x y ux uy [solid]', found %s%d",
                       k > 5 ? "more than " : "", k > 5 ? 5 : k);
    nd->x = v[0], nd->y = v[1], nd->ux = v[2], nd->uy = v[3];
    nd->solid = k == 5 && v[4] != 0.0;
    nd->line = line;
    *cols = k;
    return 0;
}

static int read_text(rd *r, field *f)
{
    node *nodes = NULL;
    coord *cx = NULL, *cy = NULL;
    long *owner = NULL;
    size_t m = 0, cap = 0;
    int rc = 0, cols = 0;
    long cols_line = 0;
    char *line = NULL;
    size_t line_cap = 0;
    while (!at_end(r) && !rc) {
        long ln = r->line;
        size_t start = r->pos, len = 0;
        while (r->pos < r->n && r->b[r->pos] != '\n') r->pos++;
        len = r->pos - start;
        if (!at_end(r)) r->pos++;
        r->line++;
        if (len + 1 > line_cap) {
            char *t = realloc(line, len + 1);
            if (!t) {
                rc = ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
                break;
            }
            line = t, line_cap = len + 1;
        }
        memcpy(line, r->b + start, len);
        line[len] = 0;
        char *s = line + strspn(line, " \t\r");
        if (!*s || *s == '#') continue;
        if (memchr(line, 0, len)) {
            rc = fail_at(r, ln, 0, "a NUL byte in a text grid (expected lines 'x y ux uy [solid]'; "
                         "a binary VTK file must start with '# vtk DataFile Version')");
            break;
        }
        if (m == cap) {
            size_t nc = cap ? 2 * cap : 1024;
            node *t = realloc(nodes, nc * sizeof *t);
            if (!t) {
                rc = ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
                break;
            }
            nodes = t, cap = nc;
        }
        int k = 0;
        if ((rc = text_line(r, s, ln, &nodes[m], &k))) break;
        if (cols && k != cols) {
            rc = fail_at(r, ln, 0, "%d numbers, but line %ld has %d (every line needs the same "
                         "columns: x y ux uy [solid])", k, cols_line, cols);
            break;
        }
        if (!cols) cols = k, cols_line = ln;
        m++;
    }
    free(line);
    if (!rc && m == 0)
        rc = fail_at(r, -1, 0, "no grid nodes (expected lines 'x y ux uy [solid]')");
    if (rc) goto done;

    cx = malloc(m * sizeof *cx), cy = malloc(m * sizeof *cy);
    if (!cx || !cy) {
        rc = ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
        goto done;
    }
    for (size_t k = 0; k < m; k++) {
        cx[k].v = nodes[k].x, cx[k].line = nodes[k].line;
        cy[k].v = nodes[k].y, cy[k].line = nodes[k].line;
    }
    if ((rc = text_axis(r, cx, m, 'x', &f->nx, &f->x0, &f->hx))) goto done;
    if ((rc = text_axis(r, cy, m, 'y', &f->ny, &f->y0, &f->hy))) goto done;
    if ((rc = field_alloc(f, cols == 5, r->err))) goto done;
    size_t total = f->nx * f->ny;
    owner = calloc(total, sizeof *owner);
    if (!owner) {
        rc = ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
        goto done;
    }
    for (size_t k = 0; k < m; k++) {
        const node *nd = &nodes[k];
        size_t i = (size_t)lround((nd->x - f->x0) / f->hx);
        size_t j = (size_t)lround((nd->y - f->y0) / f->hy);
        size_t idx = j * f->nx + i;
        if (owner[idx]) {
            rc = fail_at(r, nd->line, 0, "duplicate node (x, y) = (%.9g, %.9g), first on line %ld",
                         nd->x, nd->y, owner[idx]);
            goto done;
        }
        owner[idx] = nd->line;
        f->ux[idx] = nd->ux, f->uy[idx] = nd->uy;
        if (f->solid) f->solid[idx] = (unsigned char)nd->solid;
    }
    for (size_t idx = 0; idx < total; idx++)
        if (!owner[idx]) {
            size_t i = idx % f->nx, j = idx / f->nx;
            rc = fail_at(r, -1, 0, "text grid is incomplete: node (x, y) = (%.9g, %.9g) (column "
                         "%zu, row %zu of %zu x %zu) is missing; %zu of %zu nodes given",
                         f->x0 + (double)i * f->hx, f->y0 + (double)j * f->hy, i, j, f->nx,
                         f->ny, m, total);
            break;
        }
done:
    if (rc) field_clear(f);
    free(owner);
    free(cx);
    free(cy);
    free(nodes);
    return rc;
}

/* ---- create ------------------------------------------------------------ */

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

/* Scale to cm and cm/s, zero the velocity on solid nodes and build the
 * splines. */
static grid *grid_build(const field *f, const ef_flow_def *def, ef_err *err)
{
    const char *path = def->file;
    double ls = def->length_scale, vs = def->velocity_scale;
    size_t nx = f->nx, ny = f->ny, n = nx * ny;
    grid *g = calloc(1, sizeof *g);
    double *xa = malloc(nx * sizeof *xa), *ya = malloc(ny * sizeof *ya);
    double *ux = malloc(n * sizeof *ux), *uy = malloc(n * sizeof *uy);
    if (!g || !xa || !ya || !ux || !uy) {
        ef_err_set(err, EF_ENOMEM, "out of memory for the flow grid %s", path);
        goto fail;
    }
    for (size_t i = 0; i < nx; i++) xa[i] = (f->x0 + (double)i * f->hx) * ls;
    for (size_t j = 0; j < ny; j++) ya[j] = (f->y0 + (double)j * f->hy) * ls;
    /* GSL needs strictly increasing nodes, and would abort otherwise */
    for (size_t i = 1; i < nx; i++)
        if (!(xa[i] > xa[i - 1]) || !isfinite(xa[i])) {
            ef_err_set(err, EF_EINPUT, "%s: x nodes %.17g and %.17g cm are not distinct finite "
                       "numbers (spacing too small for the origin, or length_scale too large)",
                       path, xa[i - 1], xa[i]);
            goto fail;
        }
    for (size_t j = 1; j < ny; j++)
        if (!(ya[j] > ya[j - 1]) || !isfinite(ya[j])) {
            ef_err_set(err, EF_EINPUT, "%s: y nodes %.17g and %.17g cm are not distinct finite "
                       "numbers (spacing too small for the origin, or length_scale too large)",
                       path, ya[j - 1], ya[j]);
            goto fail;
        }
    for (size_t k = 0; k < n; k++) {
        int solid = f->solid && f->solid[k];
        ux[k] = solid ? 0.0 : f->ux[k] * vs;
        uy[k] = solid ? 0.0 : f->uy[k] * vs;
        if (!isfinite(ux[k]) || !isfinite(uy[k])) {
            ef_err_set(err, EF_EINPUT, "%s: velocity %g, %g at node %zu times velocity_scale %g "
                       "overflows", path, f->ux[k], f->uy[k], k, vs);
            goto fail;
        }
    }
    g->nx = nx, g->ny = ny;
    g->x0 = xa[0], g->y0 = ya[0], g->xmax = xa[nx - 1], g->ymax = ya[ny - 1];
    g->hx = f->hx * ls, g->hy = f->hy * ls;
    g->ux = gsl_spline2d_alloc(gsl_interp2d_bicubic, nx, ny);
    g->uy = gsl_spline2d_alloc(gsl_interp2d_bicubic, nx, ny);
    if (!g->ux || !g->uy) {
        ef_err_set(err, EF_ENOMEM, "out of memory for the flow grid %s", path);
        goto fail;
    }
    gsl_spline2d_init(g->ux, xa, ya, ux, nx, ny);
    gsl_spline2d_init(g->uy, xa, ya, uy, nx, ny);
    if (f->solid) {
        if (!(g->solid = malloc(n))) {
            ef_err_set(err, EF_ENOMEM, "out of memory for the flow grid %s", path);
            goto fail;
        }
        memcpy(g->solid, f->solid, n);
    }
    free(xa), free(ya), free(ux), free(uy);
    return g;
fail:
    free(xa), free(ya), free(ux), free(uy);
    grid_free(g);
    return NULL;
}

static void *grid_create(const ef_flow_def *def, ef_err *err)
{
    if (!def->file || !def->file[0]) {
        ef_err_set(err, EF_EINPUT, "[flow] kind = grid needs a file (VTK STRUCTURED_POINTS or "
                   "text 'x y ux uy [solid]')");
        return NULL;
    }
    if (!(def->length_scale > 0 && isfinite(def->length_scale))
        || !(def->velocity_scale > 0 && isfinite(def->velocity_scale))) {
        ef_err_set(err, EF_EINPUT, "%s: length_scale = %g and velocity_scale = %g must be "
                   "positive (cm and cm/s per file unit)", def->file, def->length_scale,
                   def->velocity_scale);
        return NULL;
    }
    unsigned char *buf = NULL;
    size_t len = 0;
    if (load_file(def->file, &buf, &len, err)) return NULL;
    rd r = { def->file, buf, len, 0, 1, 1, 0, 0, err };
    field f = { 0 };
    int vtk = ends_with(def->file, ".vtk") || strncasecmp((const char *)buf, "# vtk", 5) == 0;
    int rc = vtk ? read_vtk(&r, &f) : read_text(&r, &f);
    free(buf);
    if (rc) return NULL;
    grid *g = grid_build(&f, def, err);
    field_clear(&f);
    return g;
}

const ef_flow_kind_ops ef_flow_grid_ops = { "grid", "file length_scale velocity_scale", grid_create,
                                             grid_eval, grid_free };
