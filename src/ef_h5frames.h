/* ef_h5frames — a run's frames in HDF5 ([output] format = hdf5): the
 * binary twin of frames.csv for large runs, read back by ef_frames_read.
 *
 * Layout (every array float64 unless said; F frames, N particles):
 *   /t                          [F]      frame times, s
 *   /x /y /vx /vy /theta /omega [F][N]   x, y unwrapped, as in frames.csv
 *   /image_x /image_y (int64)   [F][N]   periodic domains only
 *   root attributes: format = "ellipflow frames 1", particles = N, and
 *   every parameter of the case as "section.key" (a whole-number key as
 *   uint64, another number as float64, else a string), with the case's
 *   whole text as "case".  (The run's
 *   outcome and timings stay in run.ini: they would change the bytes.)
 * Values are the doubles themselves: every one round-trips.  The arrays
 * are chunked a frame by up to 65536 particles (equal chunks; a chunk is
 * written once, when its frame is), and shuffled and deflated at [output] compression.
 * No object carries a modification time, so the same run writes the same
 * bytes. */
#ifndef EF_H5FRAMES_H
#define EF_H5FRAMES_H

#include <stddef.h>

#include "ef_err.h"
#include "ef_frames.h"

typedef struct ef_h5frames ef_h5frames;

/* A new file at path for n particles; periodic adds the image arrays;
 * level 0..9 is the deflate level (0: no compression). */
ef_h5frames *ef_h5frames_create(const char *path, size_t n, int periodic, int level, ef_err *err);

/* Append a frame: y holds EF_NSTATE n numbers (x, y, vx, vy, theta,
 * omega); omega (n numbers, or NULL) replaces the state's; image (2 n:
 * image_x, image_y of each particle) is read when periodic. */
int ef_h5frames_append(ef_h5frames *h, double t, const double *y, const double *omega, const long *image,
                       ef_err *err);

/* Frames appended so far. */
long ef_h5frames_count(const ef_h5frames *h);

/* Everything written so far on the disk (a checkpoint's flush). */
int ef_h5frames_flush(ef_h5frames *h, ef_err *err);

/* Copy the first nframes frames of the file at from into h, flushing
 * after each frame listed in flushed[0 .. nflushed) as the original run
 * did: a resumed run then writes the same bytes as an uninterrupted one.
 * Refused with a message naming from if it holds fewer frames, another
 * shape, or frame times that are not times[0 .. nframes) to the bit. */
int ef_h5frames_copy(ef_h5frames *h, const char *from, long nframes, const double *times, const long *flushed,
                     size_t nflushed, ef_err *err);

/* Root attributes from an ini text ("key = value" lines under
 * "[section]" headers; ';' starts a comment; a [run] section ends it),
 * and the text itself as "case": a key whole(section, key) says holds a
 * whole number as a 64-bit integer (a seed keeps every digit), another
 * number as a double, the rest as text. */
int ef_h5frames_attrs(ef_h5frames *h, const char *ini, int (*whole)(const char *section, const char *key),
                      ef_err *err);

/* Close; 0 or an error (the file is then incomplete). */
int ef_h5frames_close(ef_h5frames *h, ef_err *err);

/* Was the HDF5 library built thread-safe (Debian's is)?  If not, no two
 * threads may write frames at once. */
int ef_h5frames_threadsafe(void);

/* Is the file at path HDF5 (by its signature)? */
int ef_h5frames_is_hdf5(const char *path);

/* Read the frames of path as ef_frames_read does; n = 0 takes the file's
 * particle count (*np, if not NULL, gets it). */
int ef_h5frames_read(const char *path, size_t n, ef_frames_fn fn, void *ctx, long *frames, size_t *np,
                     ef_err *err);

#endif
