/* ef_mpi — see ef_mpi.h.  The task counter is an int in an MPI window on
 * rank 0, taken with MPI_Fetch_and_op (passive target: rank 0 need not
 * take part while it runs tasks itself); the results meet in one
 * MPI_Allreduce. */
#include "ef_mpi.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ef_pool.h"

#ifdef EF_MPI
#include <mpi.h>

int ef_mpi_init(int *argc, char ***argv)
{
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) return -1;
    return provided >= MPI_THREAD_SERIALIZED ? 0 : -1;
}

void ef_mpi_finalize(void) { MPI_Finalize(); }

int ef_mpi_rank(void)
{
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int ef_mpi_size(void)
{
    int n = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
}

/* a task run here, and marked as this rank's */
typedef struct marked {
    const ef_mpi_job *j;
    unsigned char *mine;
} marked;

static void run_marked(void *ctx, int t)
{
    marked *m = ctx;
    m->mine[t] = 1;
    m->j->run(m->j->ctx, t);
}

static int from_counter(void *win)
{
    const int one = 1;
    int t = -1;
    MPI_Fetch_and_op(&one, &t, MPI_INT, 0, 0, MPI_SUM, *(MPI_Win *)win);
    MPI_Win_flush(0, *(MPI_Win *)win);
    return t;
}

int ef_mpi_tasks(const ef_mpi_job *j, char *why, size_t why_size)
{
    if (ef_mpi_size() == 1) {
        ef_pool_run(j->ntasks, j->threads, j->run, j->ctx, j->progress);
        return 0;
    }
    const size_t total = (size_t)j->ntasks * j->size;
    unsigned char *all = calloc(total ? total : 1, 1), *mine = calloc(j->ntasks ? (size_t)j->ntasks : 1, 1);
    if (!all || !mine) {
        free(all), free(mine);
        snprintf(why, why_size, "out of memory for %d results", j->ntasks);
        return -1;
    }
    int *counter = NULL;
    MPI_Win win;
    int rc = MPI_Win_allocate(sizeof *counter, sizeof *counter, MPI_INFO_NULL, MPI_COMM_WORLD, &counter, &win);
    if (rc == MPI_SUCCESS) {
        *counter = 0;
        MPI_Barrier(MPI_COMM_WORLD); /* every counter set before anyone takes from rank 0's */
        MPI_Win_lock_all(0, win);
        marked m = { j, mine };
        ef_pool_run_from(j->ntasks, j->threads, run_marked, &m, NULL, from_counter, &win);
        MPI_Win_unlock_all(win);
        MPI_Win_free(&win);
        for (int t = 0; t < j->ntasks; t++)
            if (mine[t]) j->put(j->ctx, t, all + (size_t)t * j->size);
        /* every task ran on exactly one rank, zeros elsewhere: OR is the owner's bytes */
        for (size_t off = 0; off < total && rc == MPI_SUCCESS; off += (size_t)1 << 30) {
            const size_t n = total - off < (size_t)1 << 30 ? total - off : (size_t)1 << 30;
            rc = MPI_Allreduce(MPI_IN_PLACE, all + off, (int)n, MPI_BYTE, MPI_BOR, MPI_COMM_WORLD);
        }
        for (int t = 0; t < j->ntasks && rc == MPI_SUCCESS; t++)
            if (!mine[t]) j->get(j->ctx, t, all + (size_t)t * j->size);
    }
    free(all), free(mine);
    if (rc != MPI_SUCCESS) snprintf(why, why_size, "MPI refused the task counter (error %d)", rc);
    return rc == MPI_SUCCESS ? 0 : -1;
}

#else /* the one-process build */

int ef_mpi_init(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    return 0;
}

void ef_mpi_finalize(void) {}

int ef_mpi_rank(void) { return 0; }

int ef_mpi_size(void) { return 1; }

int ef_mpi_tasks(const ef_mpi_job *j, char *why, size_t why_size)
{
    (void)why, (void)why_size;
    ef_pool_run(j->ntasks, j->threads, j->run, j->ctx, j->progress);
    return 0;
}

#endif
