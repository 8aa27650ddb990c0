/* ef_run — one run of a case, as a story: read the case, set up, run to
 * each frame time, observe, write the run record, free in reverse order. */
#ifndef EF_RUN_H
#define EF_RUN_H

#include "ef_case.h"
#include "ef_err.h"

typedef struct ef_run_opts {
    const char *outdir; /* NULL: out/<case name> */
    int quiet;          /* no progress on stderr */
    int threads;        /* OpenMP threads inside the run; 0: one per online core */
} ef_run_opts;

/* Run the (validated) case; returns 0, or an error with frames so far kept
 * under partial names. */
int ef_run(ef_case *c, const ef_run_opts *opts, ef_err *err);

/* Continue the run in dir from its checkpoint ([output] checkpoint_every),
 * to the same outputs an uninterrupted run writes (opts->outdir is
 * ignored: dir is the run's own).  Refused with a message if dir holds a
 * completed or a failed run, no checkpoint, or one this program cannot
 * take (ef_checkpoint.h). */
int ef_run_resume(const char *dir, const ef_run_opts *opts, ef_err *err);

#endif
