/* ef_track — detections linked into trajectories.
 *
 * Frame by frame, every open track may take a detection within
 * max_speed * dt of its last centre, at the cost
 *     min(|r - r_last - v dt|^2, |r - r_last|^2) + (w dtheta)^2,
 * the better of two predictions (it kept its last velocity v, or a contact
 * stopped it: in a collision velocities reverse, and the first prediction
 * alone swaps the two particles), and dtheta the angle (mod pi) from the
 * better of theta_last + omega dt and theta_last, weighted by w (cm/rad,
 * about half a particle length: an elongated particle's orientation tells
 * two neighbours apart).  The choice is global: the
 * least total cost over the frame (ef_assign), solved separately on each
 * group of tracks and detections that compete (so a frame of many
 * particles is many small problems).  Leaving a track or a detection
 * unlinked costs the same, (max_speed dt)^2 of the group's longest gap dt,
 * so no allowed link is refused for a worse one elsewhere (a price that
 * grew with a track's own gap let a track that had missed a frame take a
 * neighbour's detection from its own track).  A track survives `memory` frames without a
 * detection (a particle hidden by a touch), then ends.  A camera gives
 * theta mod pi; a track takes the branch theta + k pi nearest its
 * prediction, so its theta is continuous.  Pure: no I/O. */
#ifndef EF_TRACK_H
#define EF_TRACK_H

#include <stddef.h>

typedef struct ef_detection {
    long frame;          /* frame number (increasing along the array) */
    double t, x, y;      /* s, cm */
    double theta;        /* rad, any branch (taken mod pi) */
} ef_detection;

typedef struct ef_track_opts {
    double max_speed;    /* cm/s */
    int memory;          /* frames a track may miss */
    double theta_weight; /* w, cm/rad (0: position only) */
} ef_track_opts;

/* Link n detections (sorted by frame).  track[k] gets detection k's track
 * (0, 1, ... in order of their first detection) and theta[k] its
 * continuous angle.  Returns the number of tracks, or -1 when out of
 * memory. */
long ef_track_link(const ef_detection *det, size_t n, const ef_track_opts *opts, long *track, double *theta);

#endif
