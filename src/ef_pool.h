/* ef_pool — independent tasks (a fit's runs) spread over threads. */
#ifndef EF_POOL_H
#define EF_POOL_H

enum { EF_POOL_MAX = 64 }; /* threads at most */

/* The online cores (at least 1): the default thread count of fits and runs. */
int ef_pool_cores(void);

/* Run task(ctx, t) for t = 0 .. ntasks-1 on `threads` threads (0: one per
 * online core, the calling thread among them); tasks must write only their
 * own results.  progress != NULL: "progress: k of n runs" on stderr. */
void ef_pool_run(int ntasks, int threads, void (*task)(void *ctx, int t), void *ctx, const char *progress);

/* The same with the next task taken from from(fctx) (called by one thread
 * at a time; a result < 0 or >= ntasks ends the thread): tasks shared with
 * other processes (ef_mpi).  progress counts this process's tasks. */
void ef_pool_run_from(int ntasks, int threads, void (*task)(void *ctx, int t), void *ctx, const char *progress,
                      int (*from)(void *fctx), void *fctx);

#endif
