/* ef_synlik — the motion fit: a Gaussian synthetic likelihood (Wood,
 * Nature 2010) of the reference's motion statistics on a grid of 1 to 4
 * parameters, its refinement between grid points, standard errors and
 * "determined" flags.  Pure computation on the replicas' statistics; the
 * runs are ef_fit's.  docs/fit.md derives each step.
 *
 * At grid point k the statistics of R replicas give a mean mu_k; their
 * covariance C (one run's worth) is pooled over points, within each point
 * (a point's R = 8 replicas cannot give 20-odd statistics a covariance of
 * full rank), first over the whole grid, then over the 3^n block around the
 * best point, and shrunk towards its diagonal (Schafer and Strimmer 2005,
 * the intensity estimated from the data).  The reference pools K runs'
 * worth of film, so s_ref - mu_k has covariance C (1/K + 1/R) and
 *     D_k = (s_ref - mu_k)^T C^-1 (s_ref - mu_k) / (1/K + 1/R)
 * is -2 log of the synthetic likelihood up to a constant (C is common to
 * all points).  A point is consistent with the best when its excess D_k -
 * D_best exceeds the chi-square 95 % quantile (n degrees of freedom: the
 * likelihood-ratio region the reference's noise allows) by less than twice
 * the replica noise of that excess (a paired bootstrap over replicas: a
 * point's mean from R runs is itself noisy, and D with it).
 *
 * Refinement: every statistic's mean is fitted with a quadratic in the
 * parameters over the block (offsets in units of the block's half width),
 * D of that surrogate minimised inside the block (GSL nmsimplex2).  Its
 * standard errors and correlations come from a bootstrap of the whole
 * estimator (replicas resampled, the reference perturbed by the spread of
 * K runs, the best point and block chosen again); the curvature's
 * (G^T W G)^-1, G the surrogate's gradient, W = C^-1 / (1/K + 1/R), is
 * kept as a diagnostic: on the channel it was 3 to 4 times too small. */
#ifndef EF_SYNLIK_H
#define EF_SYNLIK_H

#include "ef_motion.h"

enum { EF_SYNLIK_MAXAXES = 4 };

typedef struct ef_synlik_grid {
    int naxes;                         /* 1 .. 4 */
    int n[EF_SYNLIK_MAXAXES];          /* values per axis; point k is row-major (axis 0 slowest) */
    const double *v[EF_SYNLIK_MAXAXES];
    const char *name[EF_SYNLIK_MAXAXES];
} ef_synlik_grid;

typedef struct ef_synlik_axis {
    double hat, se;                    /* refined value and its (bootstrap) standard error */
    double se_curvature;               /* the s.e. from the surrogate's curvature alone (a diagnostic) */
    double lo, hi;                     /* span of the points consistent with the best */
    double block[2];                   /* the refinement's block on this axis */
    double boot_in_block;              /* the share of the bootstrap's estimates inside it */
    int determined;
    char why[160];                     /* why not ("" if determined) */
} ef_synlik_axis;

typedef struct ef_synlik_result {
    int nstats, stat[EF_MOTION_NSTATS]; /* the statistics in use */
    double *D;                          /* per point; NaN at a point with < 2 replicas */
    double *z;                          /* per point: (D - D_best - threshold) over the replica noise of
                                           D - D_best (paired bootstrap); z < 2: consistent with the best */
    int best, nconsistent;
    double threshold;                   /* chi-square 95 % quantile, n d.o.f. */
    double shrinkage;                   /* the covariance's shrinkage intensity, 0 .. 1 */
    double ref_runs;                    /* K */
    int R1;                             /* the first stage's replicas */
    int refined, edge;                  /* edge: the minimum on the block's edge */
    int centre;                         /* the refinement's block is around this point: the best, or where
                                           the block followed the surrogate's minimum */
    double D_hat;                       /* the surrogate's D at the minimum */
    int boot_ok;                        /* bootstrap resamples that refined */
    double boot_in_block;               /* the share of them whose block centre lies in the data's block */
    ef_synlik_axis axis[EF_SYNLIK_MAXAXES];
    double corr[EF_SYNLIK_MAXAXES][EF_SYNLIK_MAXAXES];
    double D_check;                     /* the check run's D (NaN before ef_synlik_check) */
    double check_z;                     /* the check's z, as a point's */
    double *cov_;                       /* C (nstats^2), kept for the check */
} ef_synlik_result;

/* Fit the reference's statistics sref (EF_MOTION_NSTATS) worth K runs, from
 * the replicas' statistics S (point k, replica r at S + (k R + r)
 * EF_MOTION_NSTATS; ok[k R + r] 0 for a failed run, or a replica not run
 * there), using the families with families[f] != 0.  The replicas r < R1
 * are the first stage's, run at every point: they alone choose the best
 * point, in the data and in every bootstrap resample, as the two-stage
 * design does (R1 = R: one stage).  0, or -1 with msg set (no usable
 * statistic, every point failed). */
int ef_synlik_fit(const ef_synlik_grid *g, int R, int R1, const double *S, const int *ok, const double *sref,
                  double K, const int *families, ef_synlik_result *res, char *msg, size_t msgsize);

/* The check: R replicas at the refined point (S, ok as above, one point;
 * Sb, okb: the best grid point's replicas, on the same seeds); sets D_check
 * and check_z and clears a "determined" that the check contradicts (z >= 2,
 * as for a point outside the consistent set). */
void ef_synlik_check(ef_synlik_result *res, const ef_synlik_grid *g, int R, const double *S, const int *ok,
                     const double *Sb, const int *okb, const double *sref);

void ef_synlik_free(ef_synlik_result *res);

/* Point k's index on axis a (point k is row-major, axis 0 slowest), and
 * the number of points. */
int ef_synlik_index(const ef_synlik_grid *g, int k, int a);
int ef_synlik_points(const ef_synlik_grid *g);

/* The grid points of the block around point best (3 values an axis,
 * shifted inwards at the grid's edge) into pts; returns their number. */
int ef_synlik_block(const ef_synlik_grid *g, int best, int *pts);

/* The refinement's core, for its test: m statistics' means mu (npts x m)
 * at npts points u (npts x n offsets), fitted by quadratics; the minimum
 * of (s - mu(u))^T Winv^-1 (s - mu(u)) (Winv m x m, s.p.d.) inside the
 * points' bounding box, from 0.  Returns 1 if the minimiser converged; uhat
 * (n) and the n x n covariance (G^T Winv^-1 G)^-1 in cov (may be NULL). */
int ef_synlik_surrogate_min(int n, int npts, const double *u, int m, const double *mu, const double *s,
                            const double *Winv, double *uhat, double *cov);

#endif
