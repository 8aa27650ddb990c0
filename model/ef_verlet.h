/* ef_verlet — Verlet neighbour lists with a skin, built on ef_cells.
 *
 * Every mobile pair closer than reach = cutoff + skin is listed once, under
 * its smaller index (a half list), and again by index under its larger one
 * (the reverse list); every particle lists the ghosts within reach.  A list
 * is rebuilt only when some particle has moved more than skin/2 since the
 * last build, so until then no pair closer than the cutoff can be missing.
 *
 * Every list is in ascending index order.  The lists therefore depend only
 * on which pairs are within reach, not on the cell layout, the thread count
 * or when they were built, and a sum over a particle's list (which skips
 * pairs beyond the cutoff) is the same bits whatever the history: a resumed
 * run sums exactly as the uninterrupted one.
 *
 * The skin is 0.2 cutoffs, less where a period would then hold fewer than
 * three cells (ef_cells' condition): 0 at a period of exactly 3 cutoffs,
 * which rebuilds at every call that moves anything.
 *
 * A build scans each particle's cells once: each thread range writes its
 * particles' lists into its own buffer, which is then copied into place
 * after the prefix sum of the counts.
 *
 * Memory: 4 + 8 bytes per listed pair (pj, rk) and about 5 more in the
 * build's buffers (which keep their largest size), 4 + 5 per listed
 * ghost, 48 per particle, and the cells' (ef_cells.h). */
#ifndef EF_VERLET_H
#define EF_VERLET_H

#include <stddef.h>
#include <stdint.h>

#include "ef_cells.h"
#include "ef_err.h"
#include "ef_par.h"

typedef struct ef_verlet {
    size_t n, nghost;
    size_t cap_n;               /* particles the per-particle arrays hold */
    double cutoff, skin, reach; /* cm */
    double period[2];           /* 0: not periodic */
    const double *ghost;        /* borrowed: (x, y, theta) triples */
    int bounded;                /* box given (else the cells follow the particles) */
    double box[4];              /* xmin, xmax, ymin, ymax (cm) */
    ef_cells *cells;            /* cells of width >= reach; NULL until the first update */
    double *ref;                /* 2 n: positions at the last build */
    int built;
    long builds;                /* builds so far */
    /* pairs (i, pj[k]), k in [start[i], start[i + 1]): pj ascending, > i */
    size_t *start;
    uint32_t *pj;
    /* pairs (i', i), i' < i: their k are rk[rstart[i] .. rstart[i + 1]), ascending */
    size_t *rstart;
    size_t *rk;
    /* ghosts gk[gstart[i] .. gstart[i + 1]) of i, ascending */
    size_t *gstart;
    uint32_t *gk;
    size_t cap_pairs, cap_ghosts; /* allocated entries of pj and rk, gk */
    size_t *count;                /* scratch, n */
    uint32_t *rbuf[EF_PAR_MAX];   /* scratch of a build: each thread range's lists */
    size_t rcap[EF_PAR_MAX];      /* entries rbuf[k] holds */
} ef_verlet;

/* As ef_cells_create; ghosts must outlive the lists.  At most 2^32 - 1
 * particles and ghosts. */
ef_verlet *ef_verlet_create(size_t n, const double *ghosts, size_t nghost, double cutoff, const double *box,
                            const double *period, ef_err *err);
void ef_verlet_free(ef_verlet *v);

/* Rebuild the lists if needed for positions y[stride i], y[stride i + 1],
 * on `threads` threads (OpenMP; 1: serial).  Returns 1 if rebuilt, 0 if the
 * lists still hold, EF_ENOMEM if they could not grow (the lists are then
 * empty and the next call tries again). */
int ef_verlet_update(ef_verlet *v, const double *y, size_t stride, int threads);

/* Hold n particles from now on (room grows as needed); the lists are
 * rebuilt at the next update.  0 or EF_ENOMEM (the old count kept). */
int ef_verlet_set_count(ef_verlet *v, size_t n);

/* The cells and lists allocated now for the current count, if they are
 * not yet (a part created empty gets them at its first update otherwise).
 * 0 or EF_ENOMEM. */
int ef_verlet_prepare(ef_verlet *v);

/* The rebuild rule, for callers that keep their own reference positions
 * (ef_decomp): the largest squared displacement of points [i0, i1) of y
 * (x, y at y[stride i]) from ref (x, y pairs), INFINITY if one is NaN; and
 * whether such a largest w passes half a skin. */
double ef_verlet_moved2(const double *ref, const double *y, size_t stride, size_t i0, size_t i1);
static inline int ef_verlet_past_half_skin(double w, double skin) { return !(w <= 0.25 * skin * skin); }

/* Pairs listed, v->start[v->n], and particle-ghost pairs, v->gstart[v->n]. */
static inline size_t ef_verlet_pairs(const ef_verlet *v) { return v->start ? v->start[v->n] : 0; }
static inline size_t ef_verlet_ghost_pairs(const ef_verlet *v) { return v->gstart ? v->gstart[v->n] : 0; }

#endif
