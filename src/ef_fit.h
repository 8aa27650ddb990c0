/* ef_fit — `ellipflow fit`: the paper's grid search for the rotational
 * parameters (gammabar, B) against a measured orientation histogram, with
 * R replicas per grid point, then a refinement around the best point.
 *
 * Replica r of every grid point runs with the seed ef_rng_derive(seed, r):
 * common random numbers across the grid.  Differences between points get
 * their standard errors from a paired bootstrap over replicas, which keeps
 * that pairing; the runs are chaotic (collisions), so the pairing removes
 * little of the noise after a few seconds of model time, but it never adds
 * any.  Runs are spread over threads; the result does not depend on their
 * number. */
#ifndef EF_FIT_H
#define EF_FIT_H

#include <stdio.h>

#include "ef_case.h"
#include "ef_err.h"
#include "ef_observe.h"
#include "ef_synlik.h"

typedef struct ef_fit_point {
    double gammabar, B;
    int replicas, failed;    /* successful and failed runs */
    double e_mean, e_sem;    /* relative L1 error of each replica's histogram: mean, s.e. */
    double e_pooled, e_pooled_se; /* error of the replicas' pooled histogram; bootstrap s.e. */
    double sigma, e_sigma;   /* sigma over the replicas' pooled samples; its error vs the reference */
    double z_best;           /* (e_pooled - best's) over the s.e. of that difference */
    char failure[200];       /* first failure message */
} ef_fit_point;

/* where the refined minimum lies in the block of grid points around the best */
enum { EF_FIT_INTERIOR, EF_FIT_BLOCK_EDGE, EF_FIT_GRID_EDGE };

typedef struct ef_fit_result {
    int ng, nb;              /* grid: point k = i * nb + j is (gammabar[i], B[j]) */
    ef_fit_point *p;         /* ng * nb points */
    int best;
    int runner[3];           /* the next best points (-1 if none) */
    double z[3];             /* their distance from the best in standard errors */
    int nconsistent;         /* points with z_best < 2, the best included */
    double gb_lo, gb_hi, B_lo, B_hi; /* the range those points span on each axis */
    int refined;             /* 1 if the surrogate's minimiser converged */
    int edge;                /* where its minimum is: EF_FIT_INTERIOR, ... */
    int determined;          /* det_gb && det_B */
    int det_gb, det_B;       /* per axis: off the block's edge, pinned below half a
                                grid step by the bootstrap, and the check agrees */
    char why_gb[160], why_B[160]; /* why an axis is not determined ("" if it is) */
    double gb_hat, B_hat, gb_se, B_se, e_hat;
    double gb_block[2], B_block[2]; /* the block the refinement searched */
    double ref_runs;         /* the reference's noise, in runs of the model */
    const char *ref_runs_how; /* "given", "estimated", ... */
    ef_fit_point check;      /* the replicas rerun at (gb_hat, B_hat) */
    double check_z;          /* its e over the best point's, in paired s.e. */
    int failed;              /* failed runs, the check's included */
    double ref_sigma;
    int histogram;           /* 1 if the histogram fit ran (its grid: gammabar x B only) */
    /* the motion fit (ef_synlik), with a tracks reference */
    int motion;              /* 1 if it ran */
    char motion_note[240];   /* why not, or what it left out */
    ef_synlik_grid grid;     /* the fit's free axes */
    double truth[EF_SYNLIK_MAXAXES]; /* [fit] truth on each free axis (NaN: unset) */
    ef_synlik_result sl;
    int families[EF_MOTION_NFAMILIES];
    unsigned regions;        /* [fit] regions as bits */
    double *mot_best;        /* the best point's replicas' statistics (R x EF_MOTION_NSTATS), */
    int *mok_best;           /* and which succeeded */
    double mot_ref[EF_MOTION_NSTATS];
    double film_dt;          /* the reference's frame interval */
    int check_failed;
    int extra_runs;          /* the second stage's runs (0: none) */
    int first_best;          /* the first stage's best point */
} ef_fit_result;

typedef struct ef_fit_opts {
    const char *reference;   /* overrides [fit] reference */
    const char *outdir;      /* NULL: out/<case name> */
    int threads;             /* 0: the number of online cores */
    int quiet;
} ef_fit_opts;

int ef_fit(ef_case *c, const ef_fit_opts *o, ef_fit_result *res, FILE *report, ef_err *err);

/* The refinement's core, exposed for its test: each bin's frequency at the
 * n (<= 9) points (u, w) (grid offsets from the best, which is (0, 0)) is
 * fitted with a quadratic, and e of the fitted histogram against ref is
 * minimised inside the points' bounding box from (0, 0).  Returns 1 if the
 * minimiser converged. */
int ef_fit_surrogate_min(int n, const double *u, const double *w, const double (*freq)[EF_NBINS],
                         const double *ref, double *uhat, double *what, double *ehat);
void ef_fit_result_free(ef_fit_result *res);

#endif
