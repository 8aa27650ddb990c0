/* ef_kinetic — `ellipflow kinetic CASE.ini`: the case's many-particle
 * limit (ef_kin, solved by ef_kinsolve) with its [kinetic] settings.
 * Built so far: space = none, the orientation density of free particles
 * in the case's linear flow.  Writes, into the output directory (each
 * file as NAME.part, renamed when all are complete):
 *   kinetic_histogram.csv    bin_lo_deg,bin_hi_deg,frequency: 18 bins of
 *                            theta mod 180 degrees (the particle runs'
 *                            histogram.csv bins);
 *   kinetic_orientation.csv  theta_deg,density (1/rad) at 360 angles;
 *   kinetic.ini              the case, the reduced model's drift factor and
 *                            diffusion, the solver's statistics, and the
 *                            L1 distance from the exact steady density. */
#ifndef EF_KINETIC_H
#define EF_KINETIC_H

#include "ef_case.h"
#include "ef_err.h"

int ef_kinetic(ef_case *c, const char *outdir, int quiet, ef_err *err);

#endif
