/* ef_tracks — positions and continuous angles of particles sampled at a
 * film's frame rate, as a camera gives them: the input of the motion
 * statistics (ef_motion) on the reference side.
 *
 * Read from
 *   - tracks.csv (`ellipflow track`): columns t, track, x, y, theta, and
 *     optionally film (many films pooled); or
 *   - a run's frames.csv: t, id, x, y, ..., theta (id is the track), or
 *     its frames.h5 ([output] format = hdf5, by its signature);
 * the columns are found by name.  Times lie on a frame grid: the frame
 * interval dt is the least gap between two times of a film, and every
 * time of the film is t0 + k dt (to 1e-3 dt).  A track holds one point a
 * frame at most, at least two points, and its theta is continuous: a jump
 * above pi/2 between two of its frames is an error (a tracker offsets
 * theta by an unknown multiple of pi; the statistics do not depend on it).
 * Errors name the file and line. */
#ifndef EF_TRACKS_H
#define EF_TRACKS_H

#include <stddef.h>

#include "ef_err.h"

/* One track: frames first .. first + n - 1 of its film; x, y, theta NaN
 * at a frame the track missed. */
typedef struct ef_tracks_track {
    int film;
    long first, n;
    double *x, *y, *theta; /* cm, cm, rad */
} ef_tracks_track;

typedef struct ef_tracks {
    double dt;               /* frame interval, s (the same for every film) */
    size_t ntracks, points;
    ef_tracks_track *track;
    int films;
    double seconds;          /* film seconds: sum over films of frames x dt */
    double *data;            /* the tracks' arrays, one block */
} ef_tracks;

int ef_tracks_read(const char *path, ef_tracks *tr, ef_err *err);
void ef_tracks_free(ef_tracks *tr);

#endif
