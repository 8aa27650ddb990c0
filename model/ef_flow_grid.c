/* ef_flow_grid — [flow] kind = grid: a stationary 2D velocity field sampled
 * on a regular grid of nx x ny nodes, read from a file and interpolated
 * bicubically, so u and grad u are continuous.
 *
 * Files: legacy VTK STRUCTURED_POINTS or a text grid "x y ux uy [solid]",
 * read by ef_field (ef_field.h).
 *
 * The interpolant is GSL's bicubic (gsl_interp2d_bicubic): on each cell the
 * Hermite bicubic of the corner values f and of the node derivatives
 * f_x, f_y, f_xy, which GSL takes from natural cubic splines (gsl_spline,
 * cspline) along the grid lines: f_x along x, f_y along y, f_xy = (f_y)_x.
 * We build those node derivatives with the same GSL calls, and evaluate u
 * and grad u together: the cell index is arithmetic (the grid is uniform),
 * the four Hermite weights in t and u are shared by both components and all
 * six values, and each node keeps its eight numbers in one 64-byte record.
 * gsl_spline2d would search the node arrays twice and set up the cell's
 * coefficients again for each of the six values (tests/test_flow_grid.c
 * checks the two agree to 1e-12).
 *
 * Invariant: after create, the node coordinates are strictly increasing
 * and every stored value is finite; solid nodes carry u = 0 (no-slip) even
 * if the file says otherwise.  Eval is pure, so threads may share a grid.
 *
 * Solids: a point is solid when its nearest node is solid.  That puts the
 * wall half-way between a fluid and a solid node, where a staircase wall
 * of cell-centred CFD data lies; the stricter "any of the cell's four
 * nodes" rule would erase the last fluid cell next to every wall, the
 * looser "all four" would let particles into the wall's first cell.
 * Inside solids and outside the grid (edges included in the grid) u = 0
 * and grad u = 0.
 *
 * Accuracy: with node derivatives from natural cubic splines along each
 * grid line, away from the outer edges u is 4th and grad u 3rd order in
 * the spacing; within a few nodes of an outer edge the natural end
 * condition (u'' = 0) makes them 2nd order.  Linear fields are exact
 * everywhere.
 *
 * Periodic domains: a grid that spans one period of the domain exactly,
 * with equal values at its two ends, is extended by PAD nodes of the
 * other end on each side, so that at the seam the splines see periodic
 * data and no end condition (a natural spline's end error decays by about
 * 0.27 a node into the grid: 0.27^8 = 3e-5 at the seam).
 *
 * Units: file coordinates times length_scale are cm, file velocities times
 * velocity_scale are cm/s; the gradient is then 1/s. */
#include "ef_flow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <gsl/gsl_spline.h>

#include "ef_field.h"

enum { PAD = 8 };

/* ---- periodic extension ------------------------------------------------- */

/* f extended periodically along dir (0: x, 1: y) if it spans `period`
 * (file units) exactly and its two end lines agree to 1e-9 of the largest
 * speed on them; else left as it is (the case's periodicity check then
 * names the mismatch).  0, or EF_ENOMEM. */
static int pad_periodic(ef_field *f, int dir, double period, ef_err *err)
{
    const size_t n = dir ? f->ny : f->nx, other = dir ? f->nx : f->ny;
    const double h = dir ? f->hy : f->hx;
    if (!(period > 0) || n < 3 || fabs((double)(n - 1) * h - period) > 1e-6 * period) return 0;
    double umax = 0, diff = 0;
    for (size_t k = 0; k < other; k++) {
        size_t a = dir ? k : k * f->nx, b = dir ? (n - 1) * f->nx + k : k * f->nx + n - 1;
        umax = fmax(umax, fmax(hypot(f->ux[a], f->uy[a]), hypot(f->ux[b], f->uy[b])));
        diff = fmax(diff, hypot(f->ux[a] - f->ux[b], f->uy[a] - f->uy[b]));
        if (f->solid && f->solid[a] != f->solid[b]) return 0;
    }
    if (diff > 1e-9 * umax) return 0;
    const size_t m = n - 1, pad = PAD < m ? PAD : m, ne = m + 2 * pad + 1;
    ef_field e = *f;
    if (dir) e.ny = ne, e.y0 = f->y0 - (double)pad * h;
    else e.nx = ne, e.x0 = f->x0 - (double)pad * h;
    e.ux = e.uy = NULL, e.solid = NULL;
    if (ef_field_alloc(&e, f->solid != NULL, err)) return err ? err->code : EF_ENOMEM;
    for (size_t j = 0; j < e.ny; j++)
        for (size_t i = 0; i < e.nx; i++) {
            /* the source node: the extended index less pad, modulo m */
            size_t si = i, sj = j;
            if (dir) sj = (j + m - pad % m) % m;
            else si = (i + m - pad % m) % m;
            size_t src = sj * f->nx + si, dst = j * e.nx + i;
            e.ux[dst] = f->ux[src], e.uy[dst] = f->uy[src];
            if (e.solid) e.solid[dst] = f->solid[src];
        }
    ef_field_clear(f);
    *f = e;
    return 0;
}

/* ---- the interpolated ef_field ------------------------------------------ */

/* One node: the two components' values and derivatives per unit of the
 * cell coordinates t = (x - x_i)/hx, u = (y - y_j)/hy, i.e. f_x hx, f_y hy
 * and f_xy hx hy (cm/s). */
typedef struct node {
    double f[2], ft[2], fu[2], ftu[2];
} node;

typedef struct grid {
    size_t nx, ny;
    double x0, y0, hx, hy;     /* first node and spacing, cm */
    double xmax, ymax;         /* last node, cm */
    unsigned char *solid;      /* nx*ny, x fastest, 1 = solid; NULL = no mask */
    node *node;                /* nx*ny, x fastest */
} grid;

static void grid_free(void *state)
{
    grid *g = state;
    if (!g) return;
    free(g->node);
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

/* The cubic Hermite weights on [0, 1] at t: w[0], w[1] of the values at 0
 * and 1, w[2], w[3] of the slopes there; dw their t-derivatives. */
static void hermite(double t, double w[4], double dw[4])
{
    const double t2 = t * t, t3 = t2 * t;
    w[0] = 2 * t3 - 3 * t2 + 1, w[1] = 3 * t2 - 2 * t3;
    w[2] = t3 - 2 * t2 + t, w[3] = t3 - t2;
    dw[0] = 6 * (t2 - t), dw[1] = -dw[0];
    dw[2] = 3 * t2 - 4 * t + 1, dw[3] = 3 * t2 - 2 * t;
}

static void grid_eval(const void *state, double x, double y, ef_flow_sample *s)
{
    const grid *g = state;
    memset(s, 0, sizeof *s);
    /* written so that NaN counts as outside */
    if (!(x >= g->x0 && x <= g->xmax && y >= g->y0 && y <= g->ymax)) return;
    if (g->solid && g->solid[nearest_node(g, x, y)]) return;
    /* the cell (i, j): arithmetic, the last node belongs to the last cell */
    const double fx = (x - g->x0) / g->hx, fy = (y - g->y0) / g->hy;
    size_t i = (size_t)fx, j = (size_t)fy;
    if (i > g->nx - 2) i = g->nx - 2;
    if (j > g->ny - 2) j = g->ny - 2;
    double wt[4], dwt[4], wu[4], dwu[4];
    hermite(fx - (double)i, wt, dwt);
    hermite(fy - (double)j, wu, dwu);
    const node *c[2][2] = { { &g->node[j * g->nx + i], &g->node[(j + 1) * g->nx + i] },
                            { &g->node[j * g->nx + i + 1], &g->node[(j + 1) * g->nx + i + 1] } };
    for (int k = 0; k < 2; k++) {
        double v = 0, vt = 0, vu = 0;
        for (int a = 0; a < 2; a++)
            for (int b = 0; b < 2; b++) {
                const node *p = c[a][b];
                /* f, f_t, f_u, f_tu at corner (a, b) against their weights */
                v += (p->f[k] * wt[a] + p->ft[k] * wt[2 + a]) * wu[b]
                     + (p->fu[k] * wt[a] + p->ftu[k] * wt[2 + a]) * wu[2 + b];
                vt += (p->f[k] * dwt[a] + p->ft[k] * dwt[2 + a]) * wu[b]
                      + (p->fu[k] * dwt[a] + p->ftu[k] * dwt[2 + a]) * wu[2 + b];
                vu += (p->f[k] * wt[a] + p->ft[k] * wt[2 + a]) * dwu[b]
                      + (p->fu[k] * wt[a] + p->ftu[k] * wt[2 + a]) * dwu[2 + b];
            }
        s->u[k] = v;
        s->J[k][0] = vt / g->hx;
        s->J[k][1] = vu / g->hy;
    }
}

/* d[k] = the natural cubic spline's slope at node k of the n values
 * z[k * stride] at nodes a[k] (GSL's cspline, as gsl_interp2d_bicubic
 * takes it); 0, or EF_ENOMEM. */
static int spline_slopes(const double *a, const double *z, size_t stride, size_t n, double *d,
                         double *buf, gsl_spline *sp, gsl_interp_accel *acc)
{
    for (size_t k = 0; k < n; k++) buf[k] = z[k * stride];
    if (gsl_spline_init(sp, a, buf, n)) return EF_ENOMEM;
    gsl_interp_accel_reset(acc);
    for (size_t k = 0; k < n; k++) d[k * stride] = gsl_spline_eval_deriv(sp, a[k], acc);
    return 0;
}

/* The node derivatives of one component z (nx*ny, x fastest) into the
 * records' component k, per unit t and u. */
static int node_slopes(grid *g, const double *xa, const double *ya, const double *z, int k,
                       double *zx, double *zy, double *zxy)
{
    const size_t nx = g->nx, ny = g->ny, nmax = nx > ny ? nx : ny;
    double *buf = malloc(nmax * sizeof *buf);
    gsl_spline *sx = gsl_spline_alloc(gsl_interp_cspline, nx), *sy = gsl_spline_alloc(gsl_interp_cspline, ny);
    gsl_interp_accel *acc = gsl_interp_accel_alloc();
    int rc = buf && sx && sy && acc ? 0 : EF_ENOMEM;
    for (size_t j = 0; j < ny && !rc; j++) rc = spline_slopes(xa, z + j * nx, 1, nx, zx + j * nx, buf, sx, acc);
    for (size_t i = 0; i < nx && !rc; i++) rc = spline_slopes(ya, z + i, nx, ny, zy + i, buf, sy, acc);
    for (size_t j = 0; j < ny && !rc; j++) rc = spline_slopes(xa, zy + j * nx, 1, nx, zxy + j * nx, buf, sx, acc);
    for (size_t m = 0; m < nx * ny && !rc; m++) {
        node *p = &g->node[m];
        p->f[k] = z[m];
        p->ft[k] = zx[m] * g->hx;
        p->fu[k] = zy[m] * g->hy;
        p->ftu[k] = zxy[m] * g->hx * g->hy;
    }
    free(buf);
    gsl_spline_free(sx);
    gsl_spline_free(sy);
    gsl_interp_accel_free(acc);
    return rc;
}

/* Scale to cm and cm/s, zero the velocity on solid nodes and build the
 * node records. */
static grid *grid_build(const ef_field *f, const ef_flow_def *def, ef_err *err)
{
    const char *path = def->file;
    double ls = def->length_scale, vs = def->velocity_scale;
    size_t nx = f->nx, ny = f->ny, n = nx * ny;
    grid *g = calloc(1, sizeof *g);
    double *xa = malloc(nx * sizeof *xa), *ya = malloc(ny * sizeof *ya);
    double *ux = malloc(n * sizeof *ux), *uy = malloc(n * sizeof *uy);
    double *d = malloc(3 * n * sizeof *d); /* scratch: zx, zy, zxy of one component */
    if (!g || !xa || !ya || !ux || !uy || !d) {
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
    if (!(g->node = aligned_alloc(64, n * sizeof *g->node)) || node_slopes(g, xa, ya, ux, 0, d, d + n, d + 2 * n)
        || node_slopes(g, xa, ya, uy, 1, d, d + n, d + 2 * n)) {
        ef_err_set(err, EF_ENOMEM, "out of memory for the flow grid %s", path);
        goto fail;
    }
    if (f->solid) {
        if (!(g->solid = malloc(n))) {
            ef_err_set(err, EF_ENOMEM, "out of memory for the flow grid %s", path);
            goto fail;
        }
        memcpy(g->solid, f->solid, n);
    }
    free(xa), free(ya), free(ux), free(uy), free(d);
    return g;
fail:
    free(xa), free(ya), free(ux), free(uy), free(d);
    grid_free(g);
    return NULL;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

/* The file into f, by the reader its name or first line asks for. */
static int read_field(const char *path, ef_field *f, ef_err *err)
{
    ef_scan r;
    memset(f, 0, sizeof *f);
    if (ef_scan_open(&r, path, err)) return err ? err->code : EF_EIO;
    int vtk = ends_with(path, ".vtk") || strncasecmp((const char *)r.b, "# vtk", 5) == 0;
    int rc = vtk ? ef_field_read_vtk(&r, f) : ef_field_read_text(&r, f);
    ef_scan_close(&r);
    return rc;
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
    ef_field f;
    if (read_field(def->file, &f, err)) return NULL;
    for (int dir = 0; dir < 2; dir++)
        if (pad_periodic(&f, dir, def->period[dir] / def->length_scale, err)) {
            ef_field_clear(&f);
            return NULL;
        }
    grid *g = grid_build(&f, def, err);
    ef_field_clear(&f);
    return g;
}

static int grid_extent(const void *state, double box[4])
{
    const grid *g = state;
    box[0] = g->x0, box[1] = g->xmax, box[2] = g->y0, box[3] = g->ymax;
    return 1;
}

const ef_flow_kind_ops ef_flow_grid_ops = { "grid", "file length_scale velocity_scale outside", grid_create,
                                             grid_eval, grid_free, grid_extent };
