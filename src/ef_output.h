/* ef_output — a run's files in one directory, written so that a failed or
 * killed run never leaves a complete-looking result:
 *   - every file is written as NAME.part and renamed only when the run
 *     completes; run.ini (the record) is renamed last;
 *   - a run that fails renames the frames to frames.partial.csv (.h5), keeps the
 *     series as particles.partial.pvd and writes run.failed.ini with the
 *     reason; it never leaves frames.csv, frames.h5 or run.ini;
 *   - opening a directory first removes every final and partial name this
 *     module writes, so an earlier result cannot pass for the new one. */
#ifndef EF_OUTPUT_H
#define EF_OUTPUT_H

#include <stddef.h>
#include <stdio.h>

#include "ef_err.h"
#include "ef_pack.h"
#include "ef_system.h"

typedef struct ef_output ef_output;

/* How a run writes its frames. */
typedef struct ef_output_def {
    int vtk;              /* a ParaView series of .vtp files */
    int hdf5;             /* frames.h5 (ef_h5frames) instead of frames.csv */
    int level;            /* HDF5 deflate level, 0..9 */
    size_t n;             /* particles */
    const ef_domain *dom; /* the run's domain (borrowed), or NULL */
    const char *params;   /* the case as ini text (borrowed), or NULL: HDF5 attributes */
    int (*whole)(const char *section, const char *key); /* which of them are whole numbers */
} ef_output_def;

/* The [output] format names, for the case's table: "csv", "hdf5". */
const char *ef_output_format_name(int i);

/* dir's frames file for a format name: DIR/frames.csv or DIR/frames.h5. */
void ef_output_frames_path(const char *dir, const char *format, char *buf, size_t size);

/* Create dir (and parents) if needed, clear stale results, start the
 * frames (frames.csv or frames.h5) and (if vtk) the per-frame series.  A
 * periodic domain adds the image counts image_x, image_y
 * (x = x_in_cell + image_x Lx) to the frames and wraps the VTK points.
 * With hdf5, closing also writes particles.xmf: the frames as an XDMF
 * temporal collection of points that ParaView opens. */
ef_output *ef_output_open(const char *dir, const ef_output_def *def, ef_err *err);

/* Ghosts (x, y, theta): walls.csv and, with vtk, walls.vtp. */
int ef_output_walls(ef_output *out, const double *ghosts, size_t n, double l,
                    double d, ef_err *err);

/* One frame at time t: rows t,id,x,y,vx,vy,theta,omega[,image_x,image_y]; omega (n numbers)
 * replaces the state's omega when not NULL. */
int ef_output_frame(ef_output *out, double t, const double *y, const double *omega,
                    size_t n, double l, double d, ef_err *err);

/* Checkpoints.  ef_output_save flushes the frames to the disk and appends
 * where the outputs stand: the frames given and their times, and for
 * frames.csv its length and a hash of its last bytes.  ef_output_resume
 * reopens dir's outputs at that point (a killed run may have written past
 * its last checkpoint): frames.csv.part is cut back to that length,
 * refused with a message if it is shorter or its bytes are not the ones
 * saved; frames.h5.part is copied frame by frame into a new file up to
 * the checkpoint (HDF5 cannot be cut back in place, and a copy written in
 * the original's order gives the original's bytes). */
int ef_output_save(ef_output *out, ef_pack *b, ef_err *err);
ef_output *ef_output_resume(const char *dir, const ef_output_def *def, ef_pack *b, ef_err *err);

/* A further result file NAME (written as NAME.part until commit). */
FILE *ef_output_file(ef_output *out, const char *name, ef_err *err);

/* Finish: ok != 0 commits every file, then writes the record with
 * record(fp, ctx) as run.ini; ok == 0 writes run.failed.ini with the
 * record and the reason.  Frees out. */
int ef_output_close(ef_output *out, int ok, const char *reason,
                    void (*record)(FILE *fp, void *ctx), void *ctx, ef_err *err);

/* Remove every final and partial name this module writes from dir (if it
 * exists): a run refused before it starts must not leave an earlier
 * result looking like its own. */
void ef_output_clear(const char *dir);

/* mkdir -p; 0 or -1 with errno. */
int ef_output_mkdirs(const char *dir);

/* The directory (for messages). */
const char *ef_output_dir(const ef_output *out);

#endif
