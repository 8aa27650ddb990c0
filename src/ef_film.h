/* ef_film — the camera commands: film a run (render), find the particles
 * in a film (detect), link them into trajectories (track), and measure a
 * film's detections and tracks against the run it was rendered from
 * (film-check).  Each writes its files as NAME.part and renames them once
 * all are complete; a record (render.ini, detect.ini, tracks.ini) says
 * what was done, with every setting. */
#ifndef EF_FILM_H
#define EF_FILM_H

#include <stdio.h>

#include "ef_err.h"

/* rundir's frames.csv filmed by the camera: outdir/frames/frame_NNNNN.png
 * (NNNNN the camera's frame number (t - t0) fps), mask.png (the walls),
 * camera.ini (the camera, with that mask, ready for detect), render.ini. */
int ef_film_render(const char *rundir, const char *camera, const char *outdir, FILE *report, ef_err *err);

/* source: a folder of frames or a video.  casefile (or NULL) gives l and d
 * for the typical particle, and a domain the frame must cover.  Writes
 * outdir/detections.csv and detect.ini. */
int ef_film_detect(const char *source, const char *camera, const char *casefile, const char *outdir,
                   FILE *report, ef_err *err);

/* files: nfiles detections.csv (each one film, or several by a `film`
 * column).  max_speed (cm/s) <= 0: the films' median major axis per frame
 * interval.  Writes outdir/tracks.csv and tracks.ini. */
int ef_film_track(int nfiles, const char *const *files, double max_speed, int memory, const char *outdir, FILE *report,
                  ef_err *err);

/* The detections (and tracks, or NULL) of a film of rundir against its
 * frames.csv: found, false, angle and centre errors, track purity.
 * Prints key = value lines to report. */
int ef_film_check(const char *rundir, const char *detections, const char *tracks, FILE *report, ef_err *err);

#endif
