/* ef_cells — a link-cell grid for O(N) pair search (CoMD's linkCells).
 *
 * Cells are at least `cutoff` wide, so every pair closer than the cutoff
 * lies in the same or adjacent cells.  Ghosts (static) are binned once;
 * mobile particles are re-binned by a counting sort on every call of
 * ef_cells_bin, with no allocation.  With a bounded box the grid is fixed
 * (box widened by one cutoff); points outside it are clamped to the edge
 * cells, which keeps the neighbour property since clamping never increases
 * a distance.  Without a box the grid follows the particles' bounding box,
 * its cell size grown if needed so the cell count stays within 3 N + 1.
 * Along a periodic direction the grid spans one period exactly, in
 * floor(period / cutoff) >= 3 cells, and a point's cell is taken modulo
 * the period (positions need not be wrapped); neighbours wrap around. */
#ifndef EF_CELLS_H
#define EF_CELLS_H

#include <stddef.h>

#include "ef_err.h"

typedef struct ef_cells {
    size_t n;            /* mobile particles */
    size_t cap_n;        /* room in item and cell_of */
    size_t nghost;
    double cutoff;
    int fixed;           /* 1: grid fixed by a box */
    double x0, y0;       /* grid origin */
    double hx, hy;       /* cell sizes (>= cutoff) */
    double period[2];    /* x, y periods (0: not periodic) */
    size_t nx, ny;       /* cells per direction */
    size_t capacity;     /* allocated cells */
    size_t *start;       /* mobile: cell c holds item[start[c] .. start[c+1]) */
    size_t *item;
    size_t *cell_of;     /* scratch: cell of each mobile particle */
    size_t *gstart;      /* ghosts: same layout */
    size_t *gitem;
} ef_cells;

/* ghosts: (x, y, theta) triples; box {xmin, xmax, ymin, ymax} or NULL;
 * period (with a box) the x and y periods, 0 or NULL where not periodic:
 * each period at least 3 cutoffs (ef_domain_check_periods). */
ef_cells *ef_cells_create(size_t n, const double *ghosts, size_t nghost,
                          double cutoff, const double *box, const double *period, ef_err *err);
void ef_cells_free(ef_cells *c);

/* Bin n mobile particles from now on (room grows as needed; an unbounded
 * grid keeps the cell count it was made with).  0 or EF_ENOMEM. */
int ef_cells_set_count(ef_cells *c, size_t n);

/* Bin the mobile particles; positions are y[stride*i], y[stride*i + 1]. */
void ef_cells_bin(ef_cells *c, const double *y, size_t stride);

/* Cell index of a point (clamped to the grid; modulo a period). */
size_t ef_cells_index(const ef_cells *c, double x, double y);

#endif
