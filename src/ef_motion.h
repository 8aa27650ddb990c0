/* ef_motion — what a camera sees of the particles' motion, as summary
 * statistics for the fit (docs/fit.md, "The motion fit").
 *
 * Input: tracks of positions and continuous angles at the frame interval
 * dt, whether from a film (ef_tracks) or a run's frames (never the model's
 * omega or v): both sides are read by this one code, so the camera's
 * sampling (frame rate, finite differences, region) cancels.  Differences
 * span `stride` frames, h = stride dt:
 *   omega_k = (theta_{k+s} - theta_k) / h,  v_k = (r_{k+s} - r_k) / h,
 *   alpha_k = (theta_{k+2s} - 2 theta_{k+s} + theta_k) / h^2 (likewise a_k).
 * A sample counts when every frame it uses lies in the region (below).
 *
 * The statistics, by family (the names of [fit] observables):
 *   histogram    <cos 2 theta>, <sin 2 theta>, <cos 4 theta>, <sin 4 theta>:
 *                the orientation histogram's first harmonics (smooth in the
 *                parameters, unlike its 18 bins; theta mod pi is all they see)
 *   omega        mean and s.d. of the measured angular velocity
 *   omega_acf    its autocorrelation at lags 0.2, 0.5, 1, 2 s
 *   orientation  <cos 2 (theta(t + tau) - theta(t))> at 0.2, 0.5, 1, 2, 4 s
 *   relaxation   least squares alpha = a g + b omegabar, g = Jeffery's rate
 *                g(theta_{k+s}, grad u(r_{k+s})), omegabar the centred
 *                difference: the model says domega/dt = gammabar g -
 *                (gammabar + B^2/2) omega + torques + noise, so a estimates
 *                gammabar and -b gammabar + B^2/2 (biased by the finite h;
 *                the replicas share the bias)
 *   slip         mean and s.d. of v - u(midpoint) along and across the
 *                local flow direction
 *   slip_acf     the slip's (vector) autocorrelation at 0.2, 0.5, 1, 2 s
 *   translation  least squares a = c u + e vbar over both components: c
 *                estimates gamma, -e gamma + A^2/2
 * Lags are rounded to whole frames (at least one).  Every statistic is a
 * ratio of sums, so a pooled set of films gives the pooled value, and an
 * offset of theta by a multiple of pi changes none of them. */
#ifndef EF_MOTION_H
#define EF_MOTION_H

#include <stddef.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_flow.h"
#include "ef_tracks.h"

#include <gsl/gsl_rng.h>

enum {
    EF_MOTION_HISTOGRAM, EF_MOTION_OMEGA, EF_MOTION_OMEGA_ACF, EF_MOTION_ORIENTATION, EF_MOTION_RELAXATION,
    EF_MOTION_SLIP, EF_MOTION_SLIP_ACF, EF_MOTION_TRANSLATION, EF_MOTION_NFAMILIES
};
/* The regions a statistic is taken over (the names of [fit] regions), each
 * a part of the detection region:
 *   detection  all of it (Omega_H in the channel; elsewhere the domain)
 *   upper      above the divider's middle (2.5 cm) in the channel, above
 *              the domain's mid-height elsewhere (y > 0 unbounded)
 *   lower      below it
 *   walls      within wall_reach of a wall
 * The channel's upper and lower halves shear in opposite senses, so
 * statistics odd in the shear (<sin 2 theta>, the mean omega) cancel in
 * the pooled region and survive in the halves. */
enum { EF_REGION_DETECTION, EF_REGION_UPPER, EF_REGION_LOWER, EF_REGION_WALLS, EF_MOTION_NREGIONS };
/* Statistic i is statistic i % EF_MOTION_NSTATS1 of the list above over
 * region i / EF_MOTION_NSTATS1. */
enum { EF_MOTION_NSTATS1 = 27, EF_MOTION_NSTATS = EF_MOTION_NSTATS1 * EF_MOTION_NREGIONS };

typedef struct ef_motion_def {
    const ef_flow *flow;     /* borrowed */
    const ef_domain *dom;    /* borrowed: the detection region, periodic wrapping */
    double lambda;           /* shape factor (l^2 - d^2) / (l^2 + d^2) */
    double dt;               /* frame interval, s */
    int stride;              /* frames a difference spans, >= 1 */
    unsigned regions;        /* bit r: region r's statistics (0: the detection region's alone) */
    double wall_reach;       /* the walls region's depth, cm */
} ef_motion_def;

typedef struct ef_motion ef_motion;

ef_motion *ef_motion_create(const ef_motion_def *def, ef_err *err);
void ef_motion_free(ef_motion *m);
/* Forget every sample (the definition stays). */
void ef_motion_clear(ef_motion *m);

/* Add one track of n frames: frame k at x[k * step], y[k * step],
 * theta[k * step]; NaN theta marks a frame the track missed.  Returns 0,
 * or -1 if out of memory. */
int ef_motion_add(ef_motion *m, long n, const double *x, const double *y, const double *theta, size_t step);
/* Every track of tr (tr->dt must be the definition's). */
int ef_motion_add_tracks(ef_motion *m, const ef_tracks *tr);

/* A camera's measurement error laid on exact tracks, so that a model's
 * replicas are read as a real film is: every one of the n frames' x and y
 * (at x[k * step], y[k * step]) gets independent Gaussian noise of s.d.
 * position_sd, every theta of s.d. angle_sd (rad), drawn from r in frame
 * order.  NaN frames stay NaN.  At stride s the measured omega's variance
 * grows by 2 angle_sd^2 / h^2 (h = s dt), the slip's per axis by
 * 2 position_sd^2 / h^2. */
void ef_motion_camera_error(long n, double *x, double *y, double *theta, size_t step, double position_sd,
                            double angle_sd, gsl_rng *r);

/* The statistics (EF_MOTION_NSTATS; NaN in the regions not asked for,
 * and where a family has too few samples: fewer than 2, or a singular
 * regression). */
void ef_motion_summary(const ef_motion *m, double *s);

/* Statistic i's name ("omega_acf_0.5", over region i / EF_MOTION_NSTATS1
 * alike), family and region; its label, the name with the region before
 * a dot except in the detection region ("upper.omega_acf_0.5"); family
 * f's name ("omega_acf"), region r's ("upper"); -1 for an unknown family
 * or region name. */
const char *ef_motion_stat_name(int i);
int ef_motion_stat_family(int i);
int ef_motion_stat_region(int i);
void ef_motion_stat_label(int i, char *buf, size_t size);
const char *ef_motion_family_name(int f);
int ef_motion_family(const char *name);
const char *ef_motion_region_name(int r);
int ef_motion_region(const char *name);
/* A comma- or space-separated list of region names as bits (unknown names
 * are skipped: the case checks them). */
unsigned ef_motion_region_bits(const char *list);

#endif
