/* ef_field_text — the text grid reader of ef_field.h: lines
 * "x y ux uy [solid]" (spaces, tabs or commas between numbers), in any
 * order, that must fill a regular grid: evenly spaced x and y values, every
 * node once; '#' starts a comment line. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ef_field.h"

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
static int text_axis(const ef_scan *r, coord *c, size_t m, char axis, size_t *n, double *v0, double *h)
{
    qsort(c, m, sizeof *c, coord_cmp);
    /* values closer than 1e-7 of the extent are one node column: a grid
     * never has 10^7 nodes a direction, but a writer may round */
    double tol = 1e-7 * (c[m - 1].v - c[0].v);
    size_t k = 1, *count = calloc(m, sizeof *count), most = 0;
    if (!count) return ef_err_set(r->err, EF_ENOMEM, "out of memory reading %s", r->path);
    count[0] = 1;
    for (size_t i = 1; i < m; i++) {
        if (c[i].v - c[k - 1].v > tol) c[k++] = c[i];
        count[k - 1]++;
    }
    *n = k;
    /* a node moved off its column makes a value of its own with (nearly) no
     * other node: name it, not the first column the even spacing then
     * misses (a column missing a node or two is the "incomplete" error) */
    for (size_t i = 0; i < k; i++) most = count[i] > most ? count[i] : most;
    for (size_t i = 0; i < k; i++)
        if (2 * count[i] < most) {
            int rc = ef_scan_fail(r, c[i].line, 0, "text grid is not regular: %c = %.9g holds %zu node%s where "
                                  "the other %c values hold up to %zu (a node off the grid's columns?)", axis,
                                  c[i].v, count[i], count[i] == 1 ? "" : "s", axis, most);
            free(count);
            return rc;
        }
    free(count);
    if (k < EF_FIELD_MIN_NODES)
        return ef_scan_fail(r, -1, 0, "text grid has %zu distinct %c value%s (expected >= %d: bicubic "
                       "interpolation needs %d nodes a direction)", k, axis, k == 1 ? "" : "s",
                       EF_FIELD_MIN_NODES, EF_FIELD_MIN_NODES);
    *v0 = c[0].v, *h = (c[k - 1].v - c[0].v) / (double)(k - 1);
    for (size_t i = 1; i < k - 1; i++) {
        double want = *v0 + (double)i * *h;
        /* 1e-3 h: six printed digits are enough, an irregular grid is not */
        if (fabs(c[i].v - want) > 1e-3 * *h)
            return ef_scan_fail(r, c[i].line, 0, "text grid is not regular: %c = %.9g is %.3g away "
                           "from the even spacing %.9g (expected %c = %.9g)", axis, c[i].v,
                           c[i].v - want, *h, axis, want);
    }
    return 0;
}

/* Parse one data line into n (4 or 5 numbers; *cols gets the count). */
static int text_line(const ef_scan *r, char *s, long line, node *nd, int *cols)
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
            return ef_scan_fail(r, line, 0, "column %d: expected a number (x y ux uy [solid]), found "
                           "'%.40s'", k + 1, p);
        }
        if (!isfinite(v[k]))
            return ef_scan_fail(r, line, 0, "column %d is %g (expected a finite number)", k + 1, v[k]);
        k++, p = end;
    }
    if (k < 4 || k > 5)
        return ef_scan_fail(r, line, 0, "expected 4 or 5 numbers 'x y ux uy [solid]', found %s%d",
                       k > 5 ? "more than " : "", k > 5 ? 5 : k);
    nd->x = v[0], nd->y = v[1], nd->ux = v[2], nd->uy = v[3];
    nd->solid = k == 5 && v[4] != 0.0;
    nd->line = line;
    *cols = k;
    return 0;
}

int ef_field_read_text(ef_scan *r, ef_field *f)
{
    node *nodes = NULL;
    coord *cx = NULL, *cy = NULL;
    long *owner = NULL;
    size_t m = 0, cap = 0;
    int rc = 0, cols = 0;
    long cols_line = 0;
    char *line = NULL;
    size_t line_cap = 0;
    while (!ef_scan_at_end(r) && !rc) {
        long ln = r->line;
        size_t start = r->pos, len = 0;
        while (r->pos < r->n && r->b[r->pos] != '\n') r->pos++;
        len = r->pos - start;
        if (!ef_scan_at_end(r)) r->pos++;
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
            rc = ef_scan_fail(r, ln, 0, "a NUL byte in a text grid (expected lines 'x y ux uy [solid]'; "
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
            rc = ef_scan_fail(r, ln, 0, "%d numbers, but line %ld has %d (every line needs the same "
                         "columns: x y ux uy [solid])", k, cols_line, cols);
            break;
        }
        if (!cols) cols = k, cols_line = ln;
        m++;
    }
    free(line);
    if (!rc && m == 0)
        rc = ef_scan_fail(r, -1, 0, "no grid nodes (expected lines 'x y ux uy [solid]')");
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
    if ((rc = ef_field_alloc(f, cols == 5, r->err))) goto done;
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
            rc = ef_scan_fail(r, nd->line, 0, "duplicate node (x, y) = (%.9g, %.9g), first on line %ld",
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
            rc = ef_scan_fail(r, -1, 0, "text grid is incomplete: node (x, y) = (%.9g, %.9g) (column "
                         "%zu, row %zu of %zu x %zu) is missing; %zu of %zu nodes given",
                         f->x0 + (double)i * f->hx, f->y0 + (double)j * f->hy, i, j, f->nx,
                         f->ny, m, total);
            break;
        }
done:
    if (rc) ef_field_clear(f);
    free(owner);
    free(cx);
    free(cy);
    free(nodes);
    return rc;
}
