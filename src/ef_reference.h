/* ef_reference — a measured orientation distribution to fit against, and
 * the comparison measures of MODEL.md ("Observables").
 *
 * A reference file is a CSV, either
 *   - a histogram: a header with a `count` or a `frequency` column (and
 *     optionally bin_lo_deg, bin_hi_deg, checked to be 0, 10, ..., 170),
 *     then 18 rows, the 10-degree bins of theta mod 180 degrees; or
 *   - a list of measured angles: the header `angle_deg` or `angle_rad`,
 *     then one angle a line (any range: taken mod 180 degrees);
 *   - a camera's detections.csv (`ellipflow detect`: columns frame, t, x,
 *     y, theta, flag; the `ok` rows) or tracks.csv (`ellipflow track`:
 *     t, track, x, y, theta): the angles of the particles inside the
 *     detection region (Omega_H for the channel), one film or many (a
 *     `film` column); the film's length in seconds gives its data volume.
 * A comment line `# sigma = VALUE` (radians) gives the measured standard
 * deviation of theta mod pi; an angle list implies it.  `# runs = VALUE`
 * gives the data volume in runs (films) of the case's duration, for the
 * fit's share of the reference's own noise. */
#ifndef EF_REFERENCE_H
#define EF_REFERENCE_H

#include <stddef.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_observe.h"

typedef struct ef_reference {
    double freq[EF_NBINS]; /* relative frequencies, summing to 1 */
    double sigma;          /* NAN if unknown */
    double runs;           /* NAN if not given */
    size_t samples;        /* angles or counts; 0 if frequencies were given */
    double seconds;        /* camera files: seconds of film (frames x frame interval, summed over films); else 0 */
    int films;             /* camera files: how many films; else 0 */
    char format[32];             /* "histogram counts", "histogram frequencies", "angles" */
} ef_reference;

int ef_reference_read(const char *path, ef_reference *ref, ef_err *err);
/* The same, counting camera positions only inside dom's detection region
 * (dom NULL: everywhere). */
int ef_reference_read_in(const char *path, const ef_domain *dom, ef_reference *ref, ef_err *err);

/* Relative L1 error e = sum |h_i - r_i| / sum |r_i| of two histograms, each
 * first normalised to relative frequencies (counts may be given). */
double ef_reference_hist_error(const double *h, const double *r);

/* e_sigma = |sigma_ref - sigma| / |sigma_ref| */
double ef_reference_sigma_error(double sigma, double sigma_ref);

#endif
