/* ef_mpi — the program over MPI ranks.  Built with EF_MPI (make mpi:
 * bin/ellipflow-mpi, compiled by mpicc) it uses MPI; without it (the
 * default build) every function is the one-process case, so callers need
 * no #ifdef.
 *
 * What runs over ranks: a fit's and a sweep's runs, and one run cut into
 * slabs (solvers/ef_decomp).  Every rank reads the case and computes the
 * fit's plan the same way; each batch of runs is shared by ef_mpi_tasks;
 * after it every rank holds every run's result, so each goes on
 * identically, and rank 0 alone writes the outputs. */
#ifndef EF_MPI_H
#define EF_MPI_H

#include <stddef.h>

/* MPI_Init_thread (threads of a rank call MPI one at a time); 0, or -1 (MPI
 * did not start), or -2 (refused with a message: the one-process build
 * started by mpirun as one of several processes, or the MPI build started
 * without mpirun where Open MPI's runtime is missing). */
int ef_mpi_init(int *argc, char ***argv);
void ef_mpi_finalize(void);

/* A rank that failed stops the whole job (MPI_Abort), after a message
 * naming it, so that no other rank waits for it forever; nothing on one
 * rank or without MPI, or once every rank knows of the failure
 * (ef_mpi_failed_together): then each ends by MPI_Finalize, and rank 0's
 * exit status is the job's. */
void ef_mpi_abort(int code);
void ef_mpi_failed_together(void);

/* Every rank waits here for every other. */
void ef_mpi_barrier(void);
/* 1 if every rank's `mine` is non-zero; rank 0's into *rank0 (if not NULL). */
int ef_mpi_agree(int mine, int *rank0);
/* A point every rank passes, rc its outcome there: 1 if every rank's rc
 * was 0.  Else 0, and *report says whether this rank is the one to report
 * a failure: rank 0 for a failure it met too (every rank's, printed once),
 * else the ranks that failed alone; the rest stop quietly. */
int ef_mpi_all_well(int rc, int *report);

int ef_mpi_rank(void); /* 0 without MPI */
int ef_mpi_size(void); /* 1 without MPI */

/* Independent tasks 0 .. ntasks-1 (run), each rank running them on
 * `threads` threads (ef_pool), the next task handed out by a counter on
 * rank 0 to whichever thread of whichever rank is free: runs of different
 * cost balance themselves.  Then task t's result, size bytes that put(ctx,
 * t, bytes) writes and get(ctx, t, bytes) reads back, reaches every rank:
 * each rank's results are a disjoint set of tasks, combined bitwise
 * (MPI_BOR over zeros), so every rank ends with the bytes of the rank that
 * ran the task.  Without MPI (or on one rank) it is ef_pool_run. */
typedef struct ef_mpi_job {
    int ntasks, threads;
    void (*run)(void *ctx, int t);
    size_t size;
    void (*put)(void *ctx, int t, void *bytes);
    void (*get)(void *ctx, int t, const void *bytes);
    void *ctx;
    const char *progress; /* rank 0's "progress: k of n runs" (NULL: none) */
} ef_mpi_job;

/* 0, or -1 (out of memory, or MPI refused: the message in why). */
int ef_mpi_tasks(const ef_mpi_job *job, char *why, size_t why_size);

#endif
