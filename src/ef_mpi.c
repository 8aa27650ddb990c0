/* ef_mpi — see ef_mpi.h.  The task counter is an int in an MPI window on
 * rank 0, taken with MPI_Fetch_and_op (passive target: rank 0 runs tasks
 * too, and a thread of it keeps MPI progressing where Open MPI emulates
 * the window over messages); the results meet in one
 * MPI_Allreduce, with a check that each task ran exactly once. */
#include "ef_mpi.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ef_pool.h"

#ifdef EF_MPI
#include <mpi.h>
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>
#include <unistd.h>

#if defined(OPEN_MPI) && OMPI_MAJOR_VERSION < 5 /* Open MPI 5's singletons need no daemon */
#define EF_NEEDS_ORTED 1
#else
#define EF_NEEDS_ORTED 0
#endif

#if EF_NEEDS_ORTED
/* 1 if an executable `prog` is in a directory of PATH */
static int on_path(const char *prog)
{
    const char *path = getenv("PATH");
    char dir[4096];
    for (const char *p = path ? path : ""; *p;) {
        size_t len = strcspn(p, ":");
        if (len && len < sizeof dir - strlen(prog) - 2) {
            snprintf(dir, sizeof dir, "%.*s/%s", (int)len, p, prog);
            if (access(dir, X_OK) == 0) return 1;
        }
        p += len + (p[len] == ':');
    }
    return 0;
}
#endif

int ef_mpi_init(int *argc, char ***argv)
{
#if EF_NEEDS_ORTED
    /* Started without mpirun (or srun's PMI), Open MPI 4's MPI_Init starts
     * its daemon (orted) and, without it, aborts with pages of its own; say
     * what is missing */
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_RANK") && !on_path("orted")) {
        fprintf(stderr, "ellipflow: this is the MPI build (ellipflow-mpi), and Open MPI's runtime is missing: no "
                        "'orted' on PATH (Debian package openmpi-bin). Start it with mpirun -np K, or run the "
                        "one-process build, bin/ellipflow\n");
        return -2;
    }
#endif
    int provided = 0;
    if (MPI_Init_thread(argc, argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) return -1;
    return provided >= MPI_THREAD_SERIALIZED ? 0 : -1;
}

void ef_mpi_finalize(void) { MPI_Finalize(); }

void ef_mpi_barrier(void) { MPI_Barrier(MPI_COMM_WORLD); }

int ef_mpi_all_well(int rc, int *report)
{
    int root_ok = 0, all = ef_mpi_agree(rc == 0, &root_ok);
    if (report) *report = rc != 0 && (ef_mpi_rank() == 0 || root_ok);
    if (!all) ef_mpi_failed_together();
    return all;
}

int ef_mpi_agree(int mine, int *rank0)
{
    int all = 0, r0 = mine;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    MPI_Bcast(&r0, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (rank0) *rank0 = r0;
    return all;
}

/* 1 once every rank knows of the failure (ef_mpi_failed_together): then no
 * rank waits in a collective, and the job ends by MPI_Finalize, quietly */
static int together;

void ef_mpi_failed_together(void) { together = 1; }

void ef_mpi_abort(int code)
{
    if (ef_mpi_size() > 1 && !together) {
        fprintf(stderr, "ellipflow: rank %d of %d stopped with an error: stopping every rank\n", ef_mpi_rank(),
                ef_mpi_size());
        MPI_Abort(MPI_COMM_WORLD, code ? code : 1);
    }
}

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

/* The counter's window, and the lock that keeps this rank's MPI calls one
 * at a time (MPI_THREAD_SERIALIZED): the pool's threads and, on rank 0,
 * the progress thread. */
typedef struct share {
    MPI_Win win;
    pthread_mutex_t lock;
    atomic_int done;
} share;

static int from_counter(void *ctx)
{
    share *sh = ctx;
    const int one = 1;
    int t = -1;
    pthread_mutex_lock(&sh->lock);
    MPI_Fetch_and_op(&one, &t, MPI_INT, 0, 0, MPI_SUM, sh->win);
    MPI_Win_flush(0, sh->win);
    pthread_mutex_unlock(&sh->lock);
    return t;
}

/* Rank 0 holds the counter.  Where the window is one-sided in hardware or
 * shared memory (osc sm, rdma) nothing is needed; where Open MPI emulates
 * it over messages (osc pt2pt: between nodes over TCP) another rank's
 * fetch completes only when rank 0 enters MPI, which its runs do not do:
 * this thread enters it every millisecond. */
static void *progress(void *ctx)
{
    share *sh = ctx;
    const struct timespec ms = { 0, 1000000 };
    while (!atomic_load(&sh->done)) {
        int flag;
        pthread_mutex_lock(&sh->lock);
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
        pthread_mutex_unlock(&sh->lock);
        nanosleep(&ms, NULL);
    }
    return NULL;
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
    share sh;
    pthread_mutex_init(&sh.lock, NULL);
    atomic_init(&sh.done, 0);
    int rc = MPI_Win_allocate(sizeof *counter, sizeof *counter, MPI_INFO_NULL, MPI_COMM_WORLD, &counter, &sh.win);
    int dup = 0;
    if (rc == MPI_SUCCESS) {
        MPI_Win_lock_all(0, sh.win);
        *counter = 0;
        MPI_Win_sync(sh.win);        /* the store visible to the window (separate memory models too) */
        MPI_Barrier(MPI_COMM_WORLD); /* every counter set before anyone takes from rank 0's */
        pthread_t pt;
        const int helper = ef_mpi_rank() == 0 && pthread_create(&pt, NULL, progress, &sh) == 0;
        marked m = { j, mine };
        ef_pool_run_from(j->ntasks, j->threads, run_marked, &m, NULL, from_counter, &sh);
        atomic_store(&sh.done, 1);
        if (helper) pthread_join(pt, NULL);
        MPI_Win_unlock_all(sh.win);
        MPI_Win_free(&sh.win);
        for (int t = 0; t < j->ntasks; t++)
            if (mine[t]) j->put(j->ctx, t, all + (size_t)t * j->size);
        /* every task ran on exactly one rank, zeros elsewhere: OR is the owner's bytes */
        for (size_t off = 0; off < total && rc == MPI_SUCCESS; off += (size_t)1 << 30) {
            const size_t n = total - off < (size_t)1 << 30 ? total - off : (size_t)1 << 30;
            rc = MPI_Allreduce(MPI_IN_PLACE, all + off, (int)n, MPI_BYTE, MPI_BOR, MPI_COMM_WORLD);
        }
        /* ... which holds only if each ran exactly once: the ranks' marks add to 1 */
        if (rc == MPI_SUCCESS) rc = MPI_Allreduce(MPI_IN_PLACE, mine, j->ntasks, MPI_UNSIGNED_CHAR, MPI_SUM, MPI_COMM_WORLD);
        for (int t = 0; t < j->ntasks && rc == MPI_SUCCESS && !dup; t++) dup = mine[t] != 1;
        for (int t = 0; t < j->ntasks && rc == MPI_SUCCESS && !dup; t++) /* (its own put back: the same bytes) */
            j->get(j->ctx, t, all + (size_t)t * j->size);
    }
    pthread_mutex_destroy(&sh.lock);
    free(all), free(mine);
    if (rc != MPI_SUCCESS) snprintf(why, why_size, "MPI refused the task counter (error %d)", rc);
    else if (dup) snprintf(why, why_size, "the ranks did not run each task exactly once (a broken task counter)");
    return rc == MPI_SUCCESS && !dup ? 0 : -1;
}

#else /* the one-process build */

int ef_mpi_init(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    /* started by mpirun with more than one process: every copy would write
     * the same folder */
    const char *size = getenv("OMPI_COMM_WORLD_SIZE");
    if (!size) size = getenv("PMI_SIZE");
    if (size && atoi(size) > 1) {
        fprintf(stderr, "ellipflow: this is the one-process build, started as one of %s MPI processes: every "
                        "copy would write the same files; run bin/ellipflow-mpi under mpirun (make mpi)\n", size);
        return -2;
    }
    return 0;
}

void ef_mpi_failed_together(void) {}

void ef_mpi_finalize(void) {}

void ef_mpi_barrier(void) {}

int ef_mpi_agree(int mine, int *rank0)
{
    if (rank0) *rank0 = mine;
    return mine;
}

int ef_mpi_all_well(int rc, int *report)
{
    if (report) *report = rc != 0;
    return rc == 0;
}

void ef_mpi_abort(int code) { (void)code; }

int ef_mpi_rank(void) { return 0; }

int ef_mpi_size(void) { return 1; }

int ef_mpi_tasks(const ef_mpi_job *j, char *why, size_t why_size)
{
    (void)why, (void)why_size;
    ef_pool_run(j->ntasks, j->threads, j->run, j->ctx, j->progress);
    return 0;
}

#endif
