/* ef_sweep — `ellipflow sweep`: a case run at every combination of the
 * values given for some of its keys (--set-grid section.key=v1,v2,...),
 * the points shared over threads and MPI ranks (ef_mpi), each point a
 * whole run in DIR/point_NNNN (run.ini, frames, observables: what `run`
 * writes), and a summary:
 *   sweep.csv  point,<each grid key>,status,<observables.ini's keys>,reason
 *              one row a point, in the grid's order (the last key varies
 *              fastest); status complete or failed;
 *   sweep.ini  the case, the grid, the counts.
 * A failed point is recorded (its run.failed.ini's reason) and the others
 * go on.  Run again with the same arguments, a sweep skips every point
 * whose folder holds a finished run (run.ini or run.failed.ini), so a
 * killed sweep resumes; the files are the same bytes whatever the threads
 * and ranks. */
#ifndef EF_SWEEP_H
#define EF_SWEEP_H

#include "ef_err.h"

enum { EF_SWEEP_MAXAXES = 8, EF_SWEEP_MAXVALUES = 256 };

typedef struct ef_sweep_opts {
    const char *case_path;
    int nset;
    char **sets;   /* --set assignments, in order */
    int naxes;
    char **grids;  /* --set-grid section.key=v1,v2,... */
    const char *outdir; /* NULL: out/<case name>_sweep */
    int threads;   /* points at a time on each rank; 0: one per core */
    int quiet;
} ef_sweep_opts;

int ef_sweep(const ef_sweep_opts *o, ef_err *err);

#endif
