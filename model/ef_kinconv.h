/* ef_kinconv — the mean-field potential of a kinetic density (docs/kinetic.md):
 *
 *   phi(x_c, theta_k) = sum_{c', k'} U(x_c' - x_c; theta_k, theta_k') f[c' nth + k'] dV,
 *
 * U the Berne-Pechukas pair potential (ef_potential.h) of strength eps
 * averaged over the two cells (sub-points), at the angle-cell centres: what one particle at
 * (x_c, theta_k) feels from a unit mass spread as f, the particle model's
 * (1/N) sum_j U_ij in the limit of many particles.  U has compact support
 * (|x' - x| < sqrt(2) l), so each pair of angle cells has a small kernel;
 * the sum over x' is a convolution, done by FFTW's real transforms over
 * the grid, zero-padded by the kernel's reach in a walled direction and
 * cyclic (every image of the kernel summed) in a periodic one.  Plans are
 * FFTW_ESTIMATE and single-threaded, the threads split the angles, and
 * every sum over k' runs in order: the same bits on any thread count. */
#ifndef EF_KINCONV_H
#define EF_KINCONV_H

#include <stddef.h>

#include "ef_err.h"
#include "ef_kingrid.h"

typedef struct ef_kinconv_def {
    const ef_kingrid *grid; /* borrowed: must outlive the object */
    double l, d;            /* the particles' length and width, cm */
    double eps;             /* U's strength, g cm^2/s^2 */
    int threads;
    int sub;                /* the kernel's quadrature: U averaged over sub x sub points of each of the two
                             * cells (1: U at the centres' offset) */
} ef_kinconv_def;

typedef struct ef_kinconv ef_kinconv;

ef_kinconv *ef_kinconv_create(const ef_kinconv_def *def, ef_err *err);
void ef_kinconv_free(ef_kinconv *cv);

/* phi = the potential of f (written, ef_kingrid_size(grid) values). */
void ef_kinconv_apply(ef_kinconv *cv, const double *f, double *phi);

/* The transform's grid (padded) and the kernel's reach, in cells. */
void ef_kinconv_shape(const ef_kinconv *cv, int *px, int *py, int *rx, int *ry);

#endif
