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
    int over_ranks;     /* 1: the job's one run, cut into slabs over every MPI rank
                           (mpirun -np K, K > 1; every rank calls with the same case);
                           0: this process's own run (a sweep's point) */
} ef_run_opts;

/* Run the (validated) case; returns 0, or an error with frames so far kept
 * under partial names.  Over ranks a failure of the run itself (a refused
 * set-up, a particle out of the domain) is every rank's and rank 0 alone
 * returns it, the others 0 once rank 0 has written the failure's files; a
 * failure of one rank alone is that rank's (main then stops the job). */
int ef_run(ef_case *c, const ef_run_opts *opts, ef_err *err);

/* Continue the run in dir from its checkpoint ([output] checkpoint_every),
 * to the same outputs an uninterrupted run writes (opts->outdir is
 * ignored: dir is the run's own).  Refused with a message if dir holds a
 * completed or a failed run, no checkpoint, or one this program cannot
 * take (ef_checkpoint.h). */
int ef_run_resume(const char *dir, const ef_run_opts *opts, ef_err *err);

#endif
