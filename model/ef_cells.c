/* ef_cells — see ef_cells.h. */
#include "ef_cells.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static size_t clampi(double v, size_t n)
{
    if (!(v > 0.0)) return 0; /* also NaN */
    if (v >= (double)(n - 1)) return n - 1;
    return (size_t)v;
}

/* the cell coordinate along one direction: modulo n cells if periodic */
static size_t coord(double u, size_t n, int periodic)
{
    if (periodic) u -= (double)n * floor(u / (double)n); /* NaN stays NaN: clamped to 0 */
    return clampi(u, n);
}

size_t ef_cells_index(const ef_cells *c, double x, double y)
{
    size_t ix = coord((x - c->x0) / c->hx, c->nx, c->period[0] > 0);
    size_t iy = coord((y - c->y0) / c->hy, c->ny, c->period[1] > 0);
    return iy * c->nx + ix;
}

/* Grid over [x0, x1] x [y0, y1] with cells >= cutoff and at most
 * c->capacity cells. */
static void layout(ef_cells *c, double x0, double x1, double y0, double y1)
{
    double w = x1 - x0, hgt = y1 - y0;
    double h = c->cutoff;
    if (!c->fixed) {
        double cap = (double)(c->capacity - 1) / 3.0;
        double hmin = fmax(sqrt(w * hgt / cap), fmax(w, hgt) / cap);
        if (h < hmin) h = hmin;
    }
    c->x0 = x0, c->y0 = y0, c->hx = c->hy = h;
    c->nx = (size_t)floor(w / h) + 1;
    c->ny = (size_t)floor(hgt / h) + 1;
}

/* a periodic direction: the period [lo, lo + L) in floor(L / cutoff) cells */
static void layout_periodic(double lo, double L, double cutoff, double *origin, double *h, size_t *n)
{
    *n = (size_t)floor(L / cutoff);
    if (*n < 1) *n = 1;
    *origin = lo;
    *h = L / (double)*n;
}

static void counting_sort(const size_t *cell_of, size_t n, size_t ncell,
                          size_t *start, size_t *item)
{
    memset(start, 0, (ncell + 1) * sizeof *start);
    for (size_t i = 0; i < n; i++) start[cell_of[i] + 1]++;
    for (size_t k = 0; k < ncell; k++) start[k + 1] += start[k];
    /* fill in order of i, so each cell lists its particles by increasing id */
    for (size_t i = 0; i < n; i++) item[start[cell_of[i]]++] = i;
    for (size_t k = ncell; k > 0; k--) start[k] = start[k - 1];
    start[0] = 0;
}

ef_cells *ef_cells_create(size_t n, const double *ghosts, size_t nghost,
                          double cutoff, const double *box, const double *period, ef_err *err)
{
    ef_cells *c = calloc(1, sizeof *c);
    if (!c) goto nomem;
    c->n = n, c->cap_n = n, c->nghost = nghost, c->cutoff = cutoff, c->fixed = box != NULL;
    if (box) {
        layout(c, box[0] - cutoff, box[1] + cutoff, box[2] - cutoff, box[3] + cutoff);
        if (period && period[0] > 0) {
            c->period[0] = period[0];
            layout_periodic(box[0], period[0], cutoff, &c->x0, &c->hx, &c->nx);
        }
        if (period && period[1] > 0) {
            c->period[1] = period[1];
            layout_periodic(box[2], period[1], cutoff, &c->y0, &c->hy, &c->ny);
        }
        c->capacity = c->nx * c->ny;
    } else {
        c->capacity = 3 * (n > 16 ? n : 16) + 1;
    }
    c->start = malloc((c->capacity + 1) * sizeof *c->start);
    c->item = malloc((n ? n : 1) * sizeof *c->item);
    c->cell_of = malloc(((n > nghost ? n : nghost) + 1) * sizeof *c->cell_of);
    c->gstart = calloc(c->capacity + 1, sizeof *c->gstart);
    c->gitem = malloc((nghost ? nghost : 1) * sizeof *c->gitem);
    if (!c->start || !c->item || !c->cell_of || !c->gstart || !c->gitem) goto nomem;
    if (nghost) {
        for (size_t g = 0; g < nghost; g++)
            c->cell_of[g] = ef_cells_index(c, ghosts[3 * g], ghosts[3 * g + 1]);
        counting_sort(c->cell_of, nghost, c->nx * c->ny, c->gstart, c->gitem);
    }
    return c;
nomem:
    ef_cells_free(c);
    ef_err_set(err, EF_ENOMEM, "out of memory for the cell list (%zu particles)", n);
    return NULL;
}

void ef_cells_free(ef_cells *c)
{
    if (!c) return;
    free(c->start);
    free(c->item);
    free(c->cell_of);
    free(c->gstart);
    free(c->gitem);
    free(c);
}

int ef_cells_set_count(ef_cells *c, size_t n)
{
    if (n > c->cap_n) {
        size_t *item = realloc(c->item, n * sizeof *item);
        if (!item) return EF_ENOMEM;
        c->item = item;
        size_t *cell_of = realloc(c->cell_of, ((n > c->nghost ? n : c->nghost) + 1) * sizeof *cell_of);
        if (!cell_of) return EF_ENOMEM;
        c->cell_of = cell_of;
        c->cap_n = n;
    }
    c->n = n;
    return 0;
}

void ef_cells_bin(ef_cells *c, const double *y, size_t stride)
{
    if (!c->fixed) {
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (size_t i = 0; i < c->n; i++) {
            double px = y[stride * i], py = y[stride * i + 1];
            if (!isfinite(px) || !isfinite(py)) continue;
            x0 = fmin(x0, px), x1 = fmax(x1, px);
            y0 = fmin(y0, py), y1 = fmax(y1, py);
        }
        if (!(x0 <= x1)) x0 = x1 = y0 = y1 = 0.0;
        layout(c, x0, x1, y0, y1);
    }
    for (size_t i = 0; i < c->n; i++)
        c->cell_of[i] = ef_cells_index(c, y[stride * i], y[stride * i + 1]);
    counting_sort(c->cell_of, c->n, c->nx * c->ny, c->start, c->item);
}
