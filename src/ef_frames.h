/* ef_frames — a run's frames.csv, read frame by frame: rows
 * t,id,x,y,vx,vy,theta,omega[,image_x,image_y] (x, y unwrapped), a frame
 * complete when t changes, each holding every id 0..n-1 once.  Used by
 * analyze (the observables), render (the synthetic camera) and film-check
 * (the truth a film is measured against).  Errors name the file and line. */
#ifndef EF_FRAMES_H
#define EF_FRAMES_H

#include <stddef.h>

#include "ef_err.h"

/* Called once a frame: y holds 6 n numbers (x, y, vx, vy, theta, omega). */
typedef int (*ef_frames_fn)(void *ctx, double t, const double *y, size_t n, ef_err *err);

/* Read path for n particles; *frames (if not NULL) gets the frame count.
 * An HDF5 file (format = hdf5, by its signature) is read as frames.h5. */
int ef_frames_read(const char *path, size_t n, ef_frames_fn fn, void *ctx, long *frames, ef_err *err);

#endif
