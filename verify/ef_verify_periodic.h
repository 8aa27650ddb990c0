/* ef_verify_periodic — periodic domains against what must hold in them
 * (issue 13): a pair (or a particle and a wall) meeting across the seam
 * feels what the same pair feels inside the cell; momentum and energy are
 * conserved in a periodic box without walls and friction while particles
 * cross its seams; a Jeffery orbit is unaffected by crossings, and the
 * recorded position is the unwrapped distance travelled.  ef_verify.h
 * judges the numbers. */
#ifndef EF_VERIFY_PERIODIC_H
#define EF_VERIFY_PERIODIC_H

#include "ef_err.h"

/* Largest relative difference of (F, torque, U) between configurations
 * across a seam (x, y, the corner of a periodic box; x of a periodic
 * channel, with a particle on a wall at the seam) and the same ones
 * translated into the cell's middle (by whole ghost spacings along a
 * wall). */
int ef_verify_periodic_pair(double *rel, ef_err *err);

/* Twelve particles in a periodic box with gamma = gammabar = 0 and no flow
 * over 4 s (ERK, rtol 1e-10): the largest relative change of the momentum
 * (*dp) and of the energy (*dE), how many times a particle crossed a
 * seam (*crossings), and the pair contacts (q < 1) seen at the 40 samples,
 * those across a seam counted apart (*contacts, *seam_contacts). */
int ef_verify_periodic_momentum(double *dp, double *dE, int *crossings, int *contacts, int *seam_contacts,
                                ef_err *err);

/* One particle carried by shear G = 1.3 along a periodic channel (rotation
 * = jeffery, r = 1.96, three Jeffery periods): the largest |theta - exact|
 * (*theta_err) and |x - (x0 + G y0 t)| (*x_err, cm: x is unwrapped), and
 * the seam crossings. */
int ef_verify_periodic_jeffery(double *theta_err, double *x_err, int *crossings, ef_err *err);

#endif
