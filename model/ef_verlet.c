/* ef_verlet — see ef_verlet.h.
 *
 * A build scans each particle on its own (so any thread may do it): what
 * is within reach in the 3 x 3 cells around it, sorted, appended to its
 * thread range's buffer; after a prefix sum of the counts each range
 * copies its buffer into place.  The reverse list is a counting sort of
 * the pairs by their second index, filled in pair order, hence ascending
 * in the first. */
#include "ef_verlet.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_domain.h"
#include "ef_par.h"

enum { PAR_MIN = 2048 }; /* fewer particles: one thread (the set-up would cost more) */

static const double SKIN = 0.2; /* in cutoffs */

/* the cells and lists freed: as before the first update */
static void release(ef_verlet *v)
{
    ef_cells_free(v->cells);
    free(v->ref), free(v->start), free(v->pj), free(v->rstart), free(v->rk), free(v->gstart), free(v->gk);
    free(v->count);
    for (int k = 0; k < EF_PAR_MAX; k++) free(v->rbuf[k]), v->rbuf[k] = NULL, v->rcap[k] = 0;
    v->cells = NULL, v->ref = NULL, v->start = v->rstart = v->gstart = NULL, v->pj = v->gk = NULL, v->rk = NULL;
    v->count = NULL, v->cap_n = v->cap_pairs = v->cap_ghosts = 0;
}

/* The cells and lists: at creation for n > 0, else at ef_verlet_prepare or
 * the first update, so that a part created empty whose forces are never
 * asked for (ef_decomp's stepper system) never pays for them.  0 or
 * EF_ENOMEM. */
static int allocate(ef_verlet *v)
{
    const size_t n = v->n;
    v->cells = ef_cells_create(n, v->ghost, v->nghost, v->skin > 0 ? v->reach : v->cutoff,
                               v->bounded ? v->box : NULL, v->period, NULL);
    v->cap_n = n;
    v->ref = malloc((2 * n + 1) * sizeof *v->ref);
    v->start = calloc(n + 1, sizeof *v->start);
    v->rstart = calloc(n + 1, sizeof *v->rstart);
    v->gstart = calloc(n + 1, sizeof *v->gstart);
    v->count = malloc((n + 1) * sizeof *v->count);
    /* a first guess: 4 pairs and 1 ghost a particle; grown on demand */
    v->cap_pairs = 4 * n + 16, v->cap_ghosts = n + 16;
    v->pj = malloc(v->cap_pairs * sizeof *v->pj);
    v->rk = malloc(v->cap_pairs * sizeof *v->rk);
    v->gk = malloc(v->cap_ghosts * sizeof *v->gk);
    if (v->cells && v->ref && v->start && v->rstart && v->gstart && v->count && v->pj && v->rk && v->gk) return 0;
    release(v);
    return EF_ENOMEM;
}

ef_verlet *ef_verlet_create(size_t n, const double *ghosts, size_t nghost, double cutoff, const double *box,
                            const double *period, ef_err *err)
{
    if (n >= UINT32_MAX || nghost >= UINT32_MAX) {
        ef_err_set(err, EF_EINPUT, "%zu particles and %zu ghosts: at most 4294967294 of each", n, nghost);
        return NULL;
    }
    ef_verlet *v = calloc(1, sizeof *v);
    if (!v) {
        ef_err_set(err, EF_ENOMEM, "out of memory for the neighbour lists (%zu particles)", n);
        return NULL;
    }
    v->n = n, v->nghost = nghost, v->ghost = ghosts, v->cutoff = cutoff;
    v->skin = SKIN * cutoff;
    v->bounded = box != NULL;
    if (box) memcpy(v->box, box, sizeof v->box);
    for (int k = 0; k < 2; k++) {
        v->period[k] = period && box ? period[k] : 0;
        /* a period must hold three cells of width reach */
        /* (just under a third, so that floor(period / reach) cannot round to 2) */
        if (v->period[k] > 0 && v->period[k] / 3 * (1 - 1e-12) - cutoff < v->skin)
            v->skin = fmax(0.0, v->period[k] / 3 * (1 - 1e-12) - cutoff);
    }
    v->reach = cutoff + v->skin;
    if (n && allocate(v)) { /* a system that starts with particles learns now that they do not fit */
        ef_verlet_free(v);
        ef_err_set(err, EF_ENOMEM, "out of memory for the neighbour lists (%zu particles)", n);
        return NULL;
    }
    return v;
}

/* *p of `size` bytes an entry resized to n + 1 entries; 0 or EF_ENOMEM (*p kept) */
static int resize(void **p, size_t size, size_t n)
{
    void *a = realloc(*p, (n + 1) * size);
    if (!a) return EF_ENOMEM;
    *p = a;
    return 0;
}

int ef_verlet_set_count(ef_verlet *v, size_t n)
{
    if (n >= UINT32_MAX) return EF_ENOMEM;
    v->built = 0;
    if (!v->cells) { /* not allocated yet: the first update allocates for n */
        v->n = n;
        return 0;
    }
    if (n > v->cap_n) {
        if (resize((void **)&v->ref, 2 * sizeof *v->ref, n) || resize((void **)&v->start, sizeof *v->start, n)
            || resize((void **)&v->rstart, sizeof *v->rstart, n) || resize((void **)&v->gstart, sizeof *v->gstart, n)
            || resize((void **)&v->count, sizeof *v->count, n))
            return EF_ENOMEM;
        v->cap_n = n;
    }
    if (ef_cells_set_count(v->cells, n)) return EF_ENOMEM;
    v->n = n;
    memset(v->start, 0, (n + 1) * sizeof *v->start); /* empty until built */
    memset(v->rstart, 0, (n + 1) * sizeof *v->rstart);
    memset(v->gstart, 0, (n + 1) * sizeof *v->gstart);
    return 0;
}

int ef_verlet_prepare(ef_verlet *v) { return v->cells ? 0 : allocate(v); }

void ef_verlet_free(ef_verlet *v)
{
    if (!v) return;
    release(v);
    free(v);
}

double ef_verlet_moved2(const double *ref, const double *y, size_t stride, size_t i0, size_t i1)
{
    double w = 0;
    for (size_t i = i0; i < i1; i++) {
        double dx = y[stride * i] - ref[2 * i], dy = y[stride * i + 1] - ref[2 * i + 1];
        double d2 = dx * dx + dy * dy;
        if (!(d2 <= w)) w = isnan(d2) ? INFINITY : d2;
    }
    return w;
}

/* the largest squared displacement since the last build over [i0, i1)
 * (INFINITY for a NaN) into worst[part] */
static void moved_range(const ef_verlet *v, const double *y, size_t stride, double *worst, int part, size_t i0,
                        size_t i1)
{
    worst[part] = ef_verlet_moved2(v->ref, y, stride, i0, i1);
}

/* 1 if some particle moved more than skin/2 since the last build.  The
 * maximum is exact in any order, so the answer does not depend on threads. */
static int moved(const ef_verlet *v, const double *y, size_t stride, int threads)
{
    double worst[EF_PAR_MAX] = { 0 }, w = 0;
    EF_PAR_RANGES(threads, v->n, moved_range, v, y, stride, worst);
    for (int k = 0; k < EF_PAR_MAX; k++) w = fmax(w, worst[k]);
    return ef_verlet_past_half_skin(w, v->skin);
}

/* neighbour cell coordinate o of n cells: wrapped if periodic, else -1 off the grid */
static long neighbour(long o, long n, int periodic)
{
    if (o >= 0 && o < n) return o;
    return periodic ? (o + n) % n : -1;
}

static void sort_u32(uint32_t *a, size_t n)
{
    for (size_t k = 1; k < n; k++) {
        uint32_t x = a[k];
        size_t m = k;
        for (; m > 0 && a[m - 1] > x; m--) a[m] = a[m - 1];
        a[m] = x;
    }
}

/* the cells around point i (itself and its 8 neighbours that exist) into
 * cell[]; returns how many, and the items they hold into *items */
static int around(const ef_verlet *v, const double *y, size_t stride, size_t i, int ghosts, size_t cell[9],
                  size_t *items)
{
    const ef_cells *c = v->cells;
    const size_t at = ef_cells_index(c, y[stride * i], y[stride * i + 1]);
    const long nx = (long)c->nx, ny = (long)c->ny, cx = (long)(at % c->nx), cy = (long)(at / c->nx);
    const size_t *start = ghosts ? c->gstart : c->start;
    int m = 0;
    *items = 0;
    for (long dy = -1; dy <= 1; dy++)
        for (long dx = -1; dx <= 1; dx++) {
            long ox = neighbour(cx + dx, nx, v->period[0] > 0), oy = neighbour(cy + dy, ny, v->period[1] > 0);
            if (ox < 0 || oy < 0) continue;
            cell[m] = (size_t)(oy * nx + ox);
            *items += start[cell[m] + 1] - start[cell[m]];
            m++;
        }
    return m;
}

/* Particle i's mobile partners j > i (ghosts = 0) or ghosts (ghosts = 1)
 * within reach, from the ncell cells around it, into out (room for all
 * their items), ascending; returns the count.  Branch-free: every item is
 * written and the count advances only for the kept ones, since a test
 * that fails at random costs more than the store. */
static size_t scan(const ef_verlet *v, const double *y, size_t stride, size_t i, int ghosts, const size_t *cell,
                   int ncell, uint32_t *out)
{
    const ef_cells *c = v->cells;
    const double xi = y[stride * i], yi = y[stride * i + 1], r2 = v->reach * v->reach;
    const double Lx = v->period[0], Ly = v->period[1];
    /* the candidates' positions: the ghosts' (x, y, theta), or the particles' (j > i only) */
    const double *P = ghosts ? v->ghost : y;
    const size_t ps = ghosts ? 3 : stride, jmin = ghosts ? 0 : i + 1;
    const size_t *start = ghosts ? c->gstart : c->start, *item = ghosts ? c->gitem : c->item;
    size_t m = 0;
    for (int q = 0; q < ncell; q++)
        for (size_t b = start[cell[q]]; b < start[cell[q] + 1]; b++) {
            const size_t j = item[b];
            const double ex = ef_domain_min_image(P[ps * j] - xi, Lx), ey = ef_domain_min_image(P[ps * j + 1] - yi, Ly);
            out[m] = (uint32_t)j;
            m += (j >= jmin) & (ex * ex + ey * ey < r2);
        }
    sort_u32(out, m);
    return m;
}

/* start[0..n] from count[0..n-1]: an exclusive prefix sum; the total */
static size_t prefix(const size_t *count, size_t n, size_t *start)
{
    start[0] = 0;
    for (size_t i = 0; i < n; i++) start[i + 1] = start[i] + count[i];
    return start[n];
}

/* grow *p (of *cap entries of size `size`, a second array q alongside if
 * not NULL) to hold need entries; 0 or EF_ENOMEM */
static int grow(void **p, void **q, size_t size, size_t qsize, size_t *cap, size_t need)
{
    if (need <= *cap) return 0;
    size_t c = need + need / 4 + 16;
    void *a = realloc(*p, c * size);
    if (!a) return EF_ENOMEM;
    *p = a;
    if (q) {
        void *b = realloc(*q, c * qsize);
        if (!b) return EF_ENOMEM;
        *q = b;
    }
    *cap = c;
    return 0;
}

/* the lists of particles [i0, i1), back to back, into range part's buffer,
 * and their counts; on out of memory fail[part] = 1 */
static void scan_range(ef_verlet *v, const double *y, size_t stride, int ghosts, int *fail, int part, size_t i0,
                       size_t i1)
{
    size_t used = 0;
    fail[part] = 0;
    for (size_t i = i0; i < i1; i++) {
        size_t cell[9], items;
        const int ncell = around(v, y, stride, i, ghosts, cell, &items);
        if (grow((void **)&v->rbuf[part], NULL, sizeof *v->rbuf[part], 0, &v->rcap[part], used + items)) {
            fail[part] = 1;
            return;
        }
        v->count[i] = scan(v, y, stride, i, ghosts, cell, ncell, v->rbuf[part] + used);
        used += v->count[i];
    }
}

/* range part's buffer to its place in out */
static void copy_range(const ef_verlet *v, uint32_t *out, const size_t *start, int part, size_t i0, size_t i1)
{
    const size_t m = start[i1] - start[i0];
    if (m) memcpy(out + start[i0], v->rbuf[part], m * sizeof *out); /* (an empty range's buffer may be NULL) */
}

/* one list (ghosts = 0: pairs, 1: ghosts) into start[], out[]: each range
 * scans its particles once into its own buffer, then, after the prefix
 * sum, copies them to their place */
static int build(ef_verlet *v, const double *y, size_t stride, int threads, int ghosts)
{
    const size_t n = v->n;
    const int nt = n >= PAR_MIN ? (threads < EF_PAR_MAX ? threads : EF_PAR_MAX) : 1;
    size_t *start = ghosts ? v->gstart : v->start;
    int fail[EF_PAR_MAX] = { 0 };
    EF_PAR_RANGES(nt, n, scan_range, v, y, stride, ghosts, fail);
    for (int k = 0; k < nt; k++)
        if (fail[k]) return EF_ENOMEM;
    size_t total = prefix(v->count, n, start);
    int rc = ghosts ? grow((void **)&v->gk, NULL, sizeof *v->gk, 0, &v->cap_ghosts, total)
                    : grow((void **)&v->pj, (void **)&v->rk, sizeof *v->pj, sizeof *v->rk, &v->cap_pairs, total);
    if (rc) return rc;
    EF_PAR_RANGES(nt, n, copy_range, v, ghosts ? v->gk : v->pj, start);
    return 0;
}

int ef_verlet_update(ef_verlet *v, const double *y, size_t stride, int threads)
{
    if (!v->cells && allocate(v)) return EF_ENOMEM;
    if (v->built && !moved(v, y, stride, v->n >= PAR_MIN ? threads : 1)) return 0;
    const size_t n = v->n;
    v->built = 0;
    ef_cells_bin(v->cells, y, stride);
    int rc = build(v, y, stride, threads, 0);
    if (!rc && v->nghost) rc = build(v, y, stride, threads, 1);
    if (rc) { /* empty lists, so that no one reads a partial one */
        memset(v->start, 0, (n + 1) * sizeof *v->start);
        memset(v->rstart, 0, (n + 1) * sizeof *v->rstart);
        memset(v->gstart, 0, (n + 1) * sizeof *v->gstart);
        return rc;
    }
    if (!v->nghost) memset(v->gstart, 0, (n + 1) * sizeof *v->gstart);
    /* the reverse list: pairs by their second index, in pair order */
    const size_t np = v->start[n];
    memset(v->count, 0, n * sizeof *v->count);
    for (size_t k = 0; k < np; k++) v->count[v->pj[k]]++;
    prefix(v->count, n, v->rstart);
    memcpy(v->count, v->rstart, n * sizeof *v->count); /* the next free slot of each */
    for (size_t i = 0; i < n; i++)
        for (size_t k = v->start[i]; k < v->start[i + 1]; k++) v->rk[v->count[v->pj[k]]++] = k;
    for (size_t i = 0; i < n; i++) v->ref[2 * i] = y[stride * i], v->ref[2 * i + 1] = y[stride * i + 1];
    v->built = 1;
    v->builds++;
    return 1;
}
