/* ef_fit_stats — what the fit computes from its runs: pooled histograms,
 * their error against the reference with bootstrap standard errors, the
 * paired bootstrap between two points that share seeds, sigma over pooled
 * samples, and the reference's own noise estimated in runs. */
#ifndef EF_FIT_STATS_H
#define EF_FIT_STATS_H

#include <stddef.h>

#include "ef_fit.h"
#include "ef_observe.h"
#include "ef_reference.h"

/* One replica's run, as the fit keeps it. */
typedef struct ef_fit_run {
    int ok;
    double e, sigma, mean;  /* e vs the reference; sigma and mean of theta mod pi */
    size_t n;               /* samples */
    double hist[EF_NBINS];  /* counts, for the pooled histogram */
    char msg[200];          /* why it failed */
} ef_fit_run;

/* The replicas r in 0..R-1 that succeeded at a point (at both, if ob is
 * given) into ok; returns their number. */
int ef_fit_succeeded(const ef_fit_run *oa, const ef_fit_run *ob, int R, int *ok);

/* Pooled relative frequencies f of one point over the replicas pick[0..n-1]
 * (failed ones skipped). */
void ef_fit_pooled_freq(const ef_fit_run *o, const int *pick, int n, double *f);

/* e of the replicas' pooled histogram, and its standard error by a
 * bootstrap over replicas (400 resamples, seed 1000 + k). */
void ef_fit_pooled_error(ef_fit_point *p, const ef_fit_run *out, int R, const double *ref, int k);

/* s.e. of e_pooled(b) - e_pooled(a) by a paired bootstrap over the
 * replicas that succeeded at both points (400 resamples from seed). */
double ef_fit_paired_se(const ef_fit_run *oa, const ef_fit_run *ob, int R, const double *ref, unsigned long seed);

/* A point's statistics from its R replicas o[0..R-1]; k seeds its bootstrap. */
void ef_fit_point_stats(ef_fit_point *p, const ef_fit_run *o, int R, const ef_reference *refh, int k);

/* How many runs of the model the reference's own noise is worth, judged
 * from its distance e_pooled to the best point (INFINITY: it looks
 * noiseless at this resolution). */
double ef_fit_reference_runs(const ef_fit_run *o, int R, double e_pooled);

/* Every point's statistics from the runs out (R per point, point k at
 * out + k R; res->ng, nb and p[].gammabar, B set), then the best point, the
 * runners-up, each point's paired distance z_best from the best and the set
 * consistent with it (z_best < 2) and its span. */
void ef_fit_summarise(ef_fit_result *res, const ef_fit_run *out, int R, const ef_reference *refh);

#endif
