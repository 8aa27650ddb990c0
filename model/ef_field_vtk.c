/* ef_field_vtk — the legacy VTK STRUCTURED_POINTS reader of ef_field.h.
 * Every section a writer may add (FIELD, CELL_DATA, NORMALS, LOOKUP_TABLE,
 * METADATA, ...) is read to its end, checked and passed over, so a file
 * ParaView or OpenFOAM's foamToVTK writes is taken as it is. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "ef_field.h"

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
        if (ef_scan_is(name, vtk_types[k].name)) return &vtk_types[k];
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
static int vtk_values(ef_scan *r, int binary, const vtk_type *t, size_t count, double *out,
                      const char *what, size_t per)
{
    char node[64];
    if (binary) {
        size_t start = r->pos, left = r->n - r->pos;
        if (count > left / t->size) {
            return ef_scan_fail(r, 0, start,
                           "%s: expected %zu %s values (%zu bytes) of binary data, the file has "
                           "only %zu bytes left (truncated?)",
                           what, count, t->name, count * t->size, left);
        }
        for (size_t k = 0; k < count; k++) {
            double v = vtk_decode(t, r->b + start + k * t->size);
            if (!isfinite(v))
                return ef_scan_fail(r, 0, start + k * t->size,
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
        int got = ef_scan_word(r, w, sizeof w, 1);
        if (!got) r->tok_line = prev_line; /* name the last line, not the one after it */
        if (!got || !ef_scan_double(w, &v)) {
            char hint[160] = "";
            if (per > 1 && k % (per - 1) == 0 && k / (per - 1) == count / per)
                snprintf(hint, sizeof hint, " (%zu components a node? expected %zu)", per - 1, per);
            return EF_SCAN_FAIL_TOK(r, "%s: expected %zu values, found only %zu before %s%s%s%s", what,
                            count, k, got ? "'" : "the end of the file", got ? w : "",
                            got ? "'" : "", hint);
        }
        if (!isfinite(v))
            return EF_SCAN_FAIL_TOK(r, "%s: value %zu%s is '%s' (expected a finite number)", what, k + 1,
                            value_node(k, per, node, sizeof node), w);
        if (out) out[k] = v;
    }
    return 0;
}

/* "name type" of an attribute line: the name into name, the type checked. */
static int vtk_name_type(ef_scan *r, const char *attr, char *name, size_t nsize, const vtk_type **t)
{
    char w[64];
    if (!ef_scan_word(r, name, nsize, 0))
        return EF_SCAN_FAIL_TOK(r, "%s: expected a name and a data type", attr);
    if (!ef_scan_word(r, w, sizeof w, 0))
        return EF_SCAN_FAIL_TOK(r, "%s %s: expected a data type (float, double, int, ...)", attr, name);
    if (!(*t = vtk_type_find(w)))
        return EF_SCAN_FAIL_TOK(r, "%s %s: unknown or unsupported data type '%s' (expected float, "
                        "double, int, unsigned_char, ...)", attr, name, w);
    return 0;
}

typedef struct vtk_state {
    ef_field *f;
    int binary;
    size_t n;          /* values a component in this section */
    int points;        /* in POINT_DATA (else CELL_DATA, all skipped) */
    int have_points, have_velocity, have_solid;
} vtk_state;

/* An error at the keyword that began this line (line, or byte offset past
 * binary data). */
#define FAIL_KW(r, kwline, kwpos, ...) \
    ef_scan_fail((r), (r)->past_binary ? 0 : (kwline), (kwpos), __VA_ARGS__)

static int vtk_vectors(ef_scan *r, vtk_state *s)
{
    char name[128], what[200];
    const vtk_type *t;
    long kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    if ((rc = vtk_name_type(r, "VECTORS", name, sizeof name, &t))) return rc;
    if ((rc = ef_scan_end_line(r, "VECTORS name type"))) return rc;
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
static int vtk_scalars(ef_scan *r, vtk_state *s)
{
    char name[128], w[64], what[200];
    const vtk_type *t;
    long ncomp = 1, kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    if ((rc = vtk_name_type(r, "SCALARS", name, sizeof name, &t))) return rc;
    if (ef_scan_word(r, w, sizeof w, 0) && (!ef_scan_long(w, &ncomp) || ncomp < 1 || ncomp > 4))
        return EF_SCAN_FAIL_TOK(r, "SCALARS %s: expected a component count 1..4, found '%s'", name, w);
    if ((rc = ef_scan_end_line(r, "SCALARS name type [components]"))) return rc;
    size_t save = r->pos;
    long save_line = r->line;
    if (ef_scan_word(r, w, sizeof w, 1) && ef_scan_is(w, "LOOKUP_TABLE")) {
        if (!ef_scan_word(r, w, sizeof w, 0))
            return EF_SCAN_FAIL_TOK(r, "SCALARS %s: LOOKUP_TABLE needs a table name (default)", name);
        if ((rc = ef_scan_end_line(r, "LOOKUP_TABLE name"))) return rc;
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
static int vtk_section(ef_scan *r, vtk_state *s, int points)
{
    long n, kwline = r->tok_line;
    size_t kwpos = r->tok_pos;
    int rc;
    const char *kw = points ? "POINT_DATA" : "CELL_DATA";
    if ((rc = ef_scan_header_long(r, kw, &n))) return rc;
    size_t nx = s->f->nx, ny = s->f->ny;
    size_t want = points ? ef_field_nodes(nx, ny) : ef_field_nodes(nx - 1, ny - 1);
    if (n < 0 || (size_t)n != want)
        return FAIL_KW(r, kwline, kwpos, "%s %ld does not match DIMENSIONS %zu %zu 1: expected "
                       "%zu %s", kw, n, nx, ny, want, points ? "nodes" : "cells");
    if (points && s->have_points) return FAIL_KW(r, kwline, kwpos, "a second POINT_DATA section");
    s->n = want, s->points = points;
    s->have_points |= points;
    return ef_scan_end_line(r, points ? "POINT_DATA n" : "CELL_DATA n");
}

/* Attributes that are read only to be passed over. */
static int vtk_skip_attribute(ef_scan *r, vtk_state *s, const char *kw)
{
    char name[128], w[64];
    const vtk_type *t;
    int rc;
    size_t per = 0;
    if (ef_scan_is(kw, "NORMALS") || ef_scan_is(kw, "TENSORS") || ef_scan_is(kw, "TENSORS6")) {
        if ((rc = vtk_name_type(r, kw, name, sizeof name, &t))) return rc;
        per = ef_scan_is(kw, "NORMALS") ? 3 : ef_scan_is(kw, "TENSORS") ? 9 : 6;
    } else if (ef_scan_is(kw, "TEXTURE_COORDINATES")) {
        long dim;
        if (!ef_scan_word(r, name, sizeof name, 0)) return EF_SCAN_FAIL_TOK(r, "%s: expected a name", kw);
        if ((rc = ef_scan_header_long(r, "TEXTURE_COORDINATES dimension", &dim))) return rc;
        if (dim < 1 || dim > 3) return EF_SCAN_FAIL_TOK(r, "TEXTURE_COORDINATES: dimension %ld (expected 1..3)", dim);
        if (!ef_scan_word(r, w, sizeof w, 0) || !(t = vtk_type_find(w)))
            return EF_SCAN_FAIL_TOK(r, "TEXTURE_COORDINATES %s: expected a data type, found '%s'", name, w);
        per = (size_t)dim;
    } else { /* COLOR_SCALARS name n: floats in ASCII, unsigned char in binary */
        long nv;
        if (!ef_scan_word(r, name, sizeof name, 0)) return EF_SCAN_FAIL_TOK(r, "%s: expected a name", kw);
        if ((rc = ef_scan_header_long(r, "COLOR_SCALARS values a node", &nv))) return rc;
        if (nv < 1 || nv > 4) return EF_SCAN_FAIL_TOK(r, "COLOR_SCALARS: %ld values a node (expected 1..4)", nv);
        t = vtk_type_find(s->binary ? "unsigned_char" : "float");
        per = (size_t)nv;
    }
    if ((rc = ef_scan_end_line(r, kw))) return rc;
    char what[256];
    snprintf(what, sizeof what, "%.24s %.64s (%zu values for each of %zu %s)", kw, name, per,
             s->n, s->points ? "nodes" : "cells");
    return vtk_values(r, s->binary, t, per * s->n, NULL, what, 0);
}

/* LOOKUP_TABLE name size: size RGBA entries, floats in ASCII, bytes in binary. */
static int vtk_skip_lookup_table(ef_scan *r, vtk_state *s)
{
    char name[128];
    long size;
    int rc;
    if (!ef_scan_word(r, name, sizeof name, 0)) return EF_SCAN_FAIL_TOK(r, "LOOKUP_TABLE: expected a name and a size");
    if ((rc = ef_scan_header_long(r, "LOOKUP_TABLE size", &size))) return rc;
    if (size < 0 || size > (1L << 24))
        return EF_SCAN_FAIL_TOK(r, "LOOKUP_TABLE %s: size %ld (expected 0 .. 2^24)", name, size);
    if ((rc = ef_scan_end_line(r, "LOOKUP_TABLE name size"))) return rc;
    return vtk_values(r, s->binary, vtk_type_find(s->binary ? "unsigned_char" : "float"),
                      4 * (size_t)size, NULL, "LOOKUP_TABLE entries", 0);
}

/* FIELD name n, then n arrays "name components tuples type" + data. */
static int vtk_skip_field(ef_scan *r, vtk_state *s)
{
    char name[128], w[64];
    long narrays;
    int rc;
    if (!ef_scan_word(r, name, sizeof name, 0)) return EF_SCAN_FAIL_TOK(r, "FIELD: expected a name and an array count");
    if ((rc = ef_scan_header_long(r, "FIELD array count", &narrays))) return rc;
    if (narrays < 0) return EF_SCAN_FAIL_TOK(r, "FIELD %s: negative array count", name);
    if ((rc = ef_scan_end_line(r, "FIELD name count"))) return rc;
    for (long a = 0; a < narrays; a++) {
        long nc, nt;
        const vtk_type *t;
        if (!ef_scan_word(r, name, sizeof name, 1))
            return EF_SCAN_FAIL_TOK(r, "FIELD: expected %ld arrays, found %ld", narrays, a);
        if ((rc = ef_scan_header_long(r, "FIELD array components", &nc))) return rc;
        if ((rc = ef_scan_header_long(r, "FIELD array tuples", &nt))) return rc;
        if (!ef_scan_word(r, w, sizeof w, 0) || !(t = vtk_type_find(w)))
            return EF_SCAN_FAIL_TOK(r, "FIELD array %s: expected a data type, found '%s'", name, w);
        if (nc < 1 || nt < 0 || (size_t)nt > SIZE_MAX / 16 / (size_t)nc)
            return EF_SCAN_FAIL_TOK(r, "FIELD array %s: bad size %ld x %ld", name, nc, nt);
        if ((rc = ef_scan_end_line(r, "FIELD array header"))) return rc;
        if ((rc = vtk_values(r, s->binary, t, (size_t)nc * (size_t)nt, NULL, name, 0))) return rc;
    }
    return 0;
}

/* METADATA blocks (VTK 5.x) end at an empty line. */
static void vtk_skip_metadata(ef_scan *r)
{
    char w[256];
    ef_scan_line(r, w, sizeof w);
    while (!ef_scan_at_end(r)) {
        ef_scan_line(r, w, sizeof w);
        if (!w[0]) break;
    }
}

int ef_field_read_vtk(ef_scan *r, ef_field *f)
{
    char w[256];
    int rc;
    /* three fixed lines: version, title, format */
    ef_scan_line(r, w, sizeof w);
    if (strncasecmp(w, "# vtk DataFile Version", 22) != 0)
        return ef_scan_fail(r, 1, 0, "expected the legacy VTK header '# vtk DataFile Version n.n', "
                       "found '%.80s'", w);
    if (ef_scan_at_end(r)) return ef_scan_fail(r, 2, 0, "expected a title line, found the end of the file");
    ef_scan_line(r, w, sizeof w);
    ef_scan_line(r, w, sizeof w);
    int binary;
    char *fmt = w + strspn(w, " \t");
    if (ef_scan_is(fmt, "ASCII")) binary = 0;
    else if (ef_scan_is(fmt, "BINARY")) binary = 1;
    else return ef_scan_fail(r, 3, 0, "expected ASCII or BINARY, found '%.80s'", fmt);

    if (!ef_scan_word(r, w, sizeof w, 1) || !ef_scan_is(w, "DATASET"))
        return EF_SCAN_FAIL_TOK(r, "expected 'DATASET STRUCTURED_POINTS', found '%.80s'", w);
    if (!ef_scan_word(r, w, sizeof w, 0) || !ef_scan_is(w, "STRUCTURED_POINTS"))
        return EF_SCAN_FAIL_TOK(r, "DATASET is '%.80s' (expected STRUCTURED_POINTS: a regular grid)", w);
    if ((rc = ef_scan_end_line(r, "DATASET STRUCTURED_POINTS"))) return rc;

    vtk_state s = { f, binary, 0, 0, 0, 0, 0 };
    int have_dims = 0, have_origin = 0, have_spacing = 0;
    double sp[3] = { 0 }, org[3] = { 0 };
    long dims[3] = { 0 };
    /* geometry, up to the first POINT_DATA or CELL_DATA */
    for (;;) {
        if (!ef_scan_word(r, w, sizeof w, 1))
            return EF_SCAN_FAIL_TOK(r, "expected POINT_DATA (the velocity), found the end of the file");
        long kwline = r->tok_line;
        if (ef_scan_is(w, "DIMENSIONS")) {
            for (int k = 0; k < 3; k++)
                if ((rc = ef_scan_header_long(r, "DIMENSIONS", &dims[k]))) return rc;
            if (dims[2] != 1 || dims[0] < EF_FIELD_MIN_NODES || dims[1] < EF_FIELD_MIN_NODES)
                return ef_scan_fail(r, kwline, 0,
                               "DIMENSIONS %ld %ld %ld: expected nx ny 1 with nx, ny >= %d (a 2D "
                               "grid; bicubic interpolation needs %d nodes a direction)",
                               dims[0], dims[1], dims[2], EF_FIELD_MIN_NODES, EF_FIELD_MIN_NODES);
            have_dims = 1;
        } else if (ef_scan_is(w, "ORIGIN")) {
            for (int k = 0; k < 3; k++)
                if ((rc = ef_scan_header_double(r, "ORIGIN", &org[k]))) return rc;
            have_origin = 1;
        } else if (ef_scan_is(w, "SPACING") || ef_scan_is(w, "ASPECT_RATIO")) {
            for (int k = 0; k < 3; k++)
                if ((rc = ef_scan_header_double(r, "SPACING", &sp[k]))) return rc;
            if (!(sp[0] > 0 && sp[1] > 0))
                return ef_scan_fail(r, kwline, 0, "SPACING %g %g %g: expected positive x and y spacing",
                               sp[0], sp[1], sp[2]);
            have_spacing = 1;
        } else if (ef_scan_is(w, "FIELD")) {
            if ((rc = vtk_skip_field(r, &s))) return rc;
            continue;
        } else if (ef_scan_is(w, "POINT_DATA") || ef_scan_is(w, "CELL_DATA")) {
            /* ORIGIN could default to 0 as in VTK, but a file without
             * SPACING has no length unit: demand all three */
            if (!have_dims || !have_origin || !have_spacing)
                return ef_scan_fail(r, kwline, 0, "%s before %s (expected DIMENSIONS, ORIGIN and "
                               "SPACING first)", w,
                               !have_dims ? "DIMENSIONS" : !have_origin ? "ORIGIN" : "SPACING");
            break;
        } else {
            return EF_SCAN_FAIL_TOK(r, "unexpected '%.80s' (expected DIMENSIONS, ORIGIN, SPACING or "
                            "POINT_DATA)", w);
        }
        if ((rc = ef_scan_end_line(r, w))) return rc;
    }
    f->nx = (size_t)dims[0], f->ny = (size_t)dims[1];
    f->x0 = org[0], f->y0 = org[1], f->hx = sp[0], f->hy = sp[1];
    if (!ef_field_nodes(f->nx, f->ny))
        return ef_scan_fail(r, -1, 0, "DIMENSIONS %zu %zu 1: too many nodes", f->nx, f->ny);
    /* the velocity takes at least 6 bytes a node ("0 0 0\n"; 12 in binary
     * floats): a header claiming more nodes than the rest of the file can
     * hold is refused before anything that size is allocated */
    const size_t left = r->n - r->pos;
    if (f->nx * f->ny > left / 6)
        return ef_scan_fail(r, -1, 0, "DIMENSIONS %zu %zu 1 claims %zu nodes, but the %zu bytes after the header "
                            "hold at most %zu velocity vectors (3 numbers a node, 6 bytes or more each)",
                            f->nx, f->ny, f->nx * f->ny, left, left / 6);
    if ((rc = ef_field_alloc(f, 1, r->err))) return rc;

    /* the attribute sections; w holds POINT_DATA or CELL_DATA */
    do {
        if (ef_scan_is(w, "POINT_DATA")) rc = vtk_section(r, &s, 1);
        else if (ef_scan_is(w, "CELL_DATA")) rc = vtk_section(r, &s, 0);
        else if (ef_scan_is(w, "VECTORS")) rc = vtk_vectors(r, &s);
        else if (ef_scan_is(w, "SCALARS")) rc = vtk_scalars(r, &s);
        else if (ef_scan_is(w, "LOOKUP_TABLE")) rc = vtk_skip_lookup_table(r, &s);
        else if (ef_scan_is(w, "FIELD")) rc = vtk_skip_field(r, &s);
        else if (ef_scan_is(w, "NORMALS") || ef_scan_is(w, "TENSORS") || ef_scan_is(w, "TENSORS6")
                 || ef_scan_is(w, "TEXTURE_COORDINATES") || ef_scan_is(w, "COLOR_SCALARS"))
            rc = vtk_skip_attribute(r, &s, w);
        else if (ef_scan_is(w, "METADATA")) vtk_skip_metadata(r);
        else
            rc = EF_SCAN_FAIL_TOK(r, "unexpected '%.80s' (expected a data attribute: VECTORS, SCALARS, "
                          "FIELD, ..., or POINT_DATA/CELL_DATA)", w);
    } while (!rc && ef_scan_word(r, w, sizeof w, 1));
    if (!rc && !s.have_velocity)
        rc = ef_scan_fail(r, -1, 0, "no VECTORS array in POINT_DATA (expected the velocity as "
                     "'VECTORS name float|double' after 'POINT_DATA %zu')", f->nx * f->ny);
    if (!rc && !s.have_solid) free(f->solid), f->solid = NULL;
    if (rc) ef_field_clear(f);
    return rc;
}
