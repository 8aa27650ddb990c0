/* ef_fit_refine — the fit's refinement: a quadratic surrogate of the
 * histogram over the 3 x 3 block of grid points around the best, its e
 * minimised by GSL's simplex, a bootstrap for the uncertainty (model and
 * reference noise), and the per-axis "determined" flags. */
#ifndef EF_FIT_REFINE_H
#define EF_FIT_REFINE_H

#include "ef_fit.h"
#include "ef_fit_stats.h"

/* Where the refined minimum lies (EF_FIT_INTERIOR ...): a name for fit.ini,
 * a note for the report. */
extern const char *const ef_fit_edge_name[];
extern const char *const ef_fit_edge_note[];

/* Refine around res->best from the runs out (R per point, point k at
 * out + k R), against the reference frequencies ref, on the grid axes gb
 * and B; ref_runs: the reference's worth in runs (0: estimate it).  Fills
 * res's refined fields; res->refined stays 0 if it cannot. */
void ef_fit_refine(ef_fit_result *res, const ef_fit_run *out, int R, const double *ref, const double *gb,
                   const double *B, double ref_runs);

#endif
