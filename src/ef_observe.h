/* ef_observe — the observables of a run (MODEL.md, "Observables"),
 * accumulated frame by frame, so `run` (as it goes) and `analyze` (from
 * any frames.csv) share one code path:
 *   - the orientation histogram: theta mod pi in 18 bins of 10 degrees,
 *     every frame, particles inside the detection region (Omega_H for the
 *     channel, the whole domain otherwise); GSL histogram;
 *   - sigma, the standard deviation of theta mod pi (rad), same samples;
 *   - the residence density: how often each cell (0.25 cm) holds a particle
 *     centre, over the domain's bounding box; GSL 2D histogram;
 *   - per region (all, upper, lower channel, near walls): samples, speed
 *     mean and s.d., sigma, and the order <cos 2 theta> (1: along x);
 *   - contacts (q < 1) between particles, and with the wall ghosts. */
#ifndef EF_OBSERVE_H
#define EF_OBSERVE_H

#include <stddef.h>
#include <stdio.h>

#include "ef_err.h"
#include "ef_pack.h"
#include "ef_system.h"

enum { EF_NBINS = 18 };

/* The residence density's cell, cm: cells from the domain's lower-left corner. */
#define EF_RESIDENCE_CELL 0.25

typedef struct ef_observe ef_observe;

/* sys (borrowed) gives the domain, the ghosts and the contact counts. */
ef_observe *ef_observe_create(ef_system *sys, ef_err *err);
void ef_observe_free(ef_observe *o);

/* Add one frame: y holds 6 N numbers (x, y, vx, vy, theta, omega). */
void ef_observe_frame(ef_observe *o, const double *y);
/* The same with the frame's contacts counted by the caller (a run over
 * ranks counts them slab by slab: ef_sim_contacts). */
void ef_observe_frame_contacts(ef_observe *o, const double *y, size_t pairs, size_t walls);

/* Histogram counts of theta mod pi (18 bins from 0 degrees); returns the
 * number of samples. */
size_t ef_observe_histogram(const ef_observe *o, double count[EF_NBINS]);
double ef_observe_sigma(const ef_observe *o);
/* The mean of theta mod pi over the same samples, so that sigma can be
 * pooled over runs (ef_fit). */
double ef_observe_theta_mean(const ef_observe *o);
long ef_observe_frames(const ef_observe *o);

/* Checkpoints: every accumulator (histograms, running moments and
 * medians, counts) appended to a pack, and read back into an observer made
 * for the same case; 0, or an error for a pack that is not its. */
void ef_observe_save(ef_observe *o, ef_pack *b);
int ef_observe_load(ef_observe *o, ef_pack *b, ef_err *err);

/* The bin of an angle: theta (rad) mod pi, 10-degree bins, [0, 18); an
 * angle within 1e-8 degrees of an edge counts in the bin above it. */
int ef_observe_angle_bin(double theta);

/* Write histogram.csv, residence.csv, regions.csv and observables.ini
 * through `open` (which gives a FILE for a name, e.g. ef_output_file). */
int ef_observe_write(const ef_observe *o, FILE *(*open)(void *ctx, const char *name, ef_err *err),
                     void *ctx, ef_err *err);

#endif
