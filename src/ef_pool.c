/* ef_pool — see ef_pool.h.  The next task is an atomic counter, so each
 * thread takes the next free one: runs of different cost balance
 * themselves, and task t's result lands in its own slot whatever thread ran
 * it. */
#include "ef_pool.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <unistd.h>

typedef struct pool {
    void (*task)(void *ctx, int t);
    void *ctx;
    int ntasks;
    atomic_int next;
    int (*from)(void *fctx); /* or the next task from here (under lock) */
    void *fctx;
    pthread_mutex_t lock;
    int done;
    const char *progress;
} pool;

static int next_task(pool *p)
{
    if (!p->from) return atomic_fetch_add(&p->next, 1);
    pthread_mutex_lock(&p->lock);
    int t = p->from(p->fctx);
    pthread_mutex_unlock(&p->lock);
    return t;
}

static void *worker(void *arg)
{
    pool *p = arg;
    for (int t; (t = next_task(p)) >= 0 && t < p->ntasks;) {
        p->task(p->ctx, t);
        pthread_mutex_lock(&p->lock);
        p->done++;
        if (p->progress) fprintf(stderr, "\r%s: %d of %d runs", p->progress, p->done, p->ntasks);
        pthread_mutex_unlock(&p->lock);
    }
    return NULL;
}

int ef_pool_cores(void)
{
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    return cores > 0 ? (int)(cores < EF_POOL_MAX ? cores : EF_POOL_MAX) : 1;
}

void ef_pool_run(int ntasks, int threads, void (*task)(void *ctx, int t), void *ctx, const char *progress)
{
    ef_pool_run_from(ntasks, threads, task, ctx, progress, NULL, NULL);
}

void ef_pool_run_from(int ntasks, int threads, void (*task)(void *ctx, int t), void *ctx, const char *progress,
                      int (*from)(void *fctx), void *fctx)
{
    pool p = { .task = task, .ctx = ctx, .ntasks = ntasks, .from = from, .fctx = fctx, .progress = progress };
    atomic_init(&p.next, 0);
    pthread_mutex_init(&p.lock, NULL);
    int nt = threads > 0 ? threads : ef_pool_cores();
    if (nt > ntasks) nt = ntasks;
    if (nt > EF_POOL_MAX) nt = EF_POOL_MAX;
    pthread_t th[EF_POOL_MAX];
    for (int k = 1; k < nt; k++)
        if (pthread_create(&th[k], NULL, worker, &p)) {
            nt = k; /* fewer threads; the tasks still all run */
            break;
        }
    worker(&p);
    for (int k = 1; k < nt; k++) pthread_join(th[k], NULL);
    if (progress) fputc('\n', stderr);
    pthread_mutex_destroy(&p.lock);
}
