/* ef_decomp — see ef_decomp.h.
 *
 * Why the bytes do not depend on the ranks.  The whole model's system sums
 * particle i's force as: its pairs (i, j > i) in ascending j, its ghosts,
 * then the stored other sides of the pairs (i' < i, i) in ascending i'
 * (ef_system.c); a pair is evaluated from its smaller index, and a pair
 * beyond the cutoff adds nothing.  Here each rank lists its own particles
 * and its halo together in model order in a part system: an owned
 * particle finds there every particle within the cutoff (below), in the
 * same order, with the same bits (halo copies are exact), so its sum is
 * the whole's.  Its noise is its own stream's, which travels with it.
 *
 * Why the halo suffices.  At an exchange every owned particle is inside
 * its slab, and the halo takes every particle within w = reach = cutoff +
 * skin of the slab.  The next exchange comes as soon as any particle has
 * moved skin/2 since (the test is global, the one the whole's neighbour
 * lists rebuild on), so until then an owned particle is within skin/2 of
 * its slab and a partner within the cutoff of it was within cutoff + skin
 * of the slab at the exchange.  The part system's own lists follow the
 * same rule, so they rebuild exactly at the exchanges.
 *
 * Communication: at an exchange, the particles that left their slab (an
 * all-to-all: id, state, stream) and the new halos (id, x, y, theta); at
 * every other step, the halo copies' x, y, theta, and two reductions (the
 * displacement test, the domain check).  Rank 0 gathers the state at the
 * frames. */
#include "ef_decomp.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef EF_MPI
#include <mpi.h>
#endif

#include "ef_rng.h"
#include "ef_stoch.h"
#include "ef_verlet.h"

/* The cut: K slabs along x, each at least one reach wide. */
typedef struct slabs {
    int rank, size;
    double x0, lx;         /* the domain's x from, and its x extent (the period where periodic) */
    int periodic;
    double *edge;          /* size + 1 slab edges */
    double reach, skin;    /* the neighbour lists' (ef_system_reach) */
} slabs;

struct ef_decomp {
    ef_solver_def def;
    ef_system *whole;      /* borrowed */
    slabs sl;
    ef_system *own;        /* the owned particles: flow, targets, domain check */
    ef_system *loc;        /* owned + halo in model order: the forces */
    ef_stoch *st;          /* the owned particles' baoab */
    ef_stoch_part part;
    size_t nloc, cap_ly, cap_lacc;
    double *ly, *lacc;     /* the local particles' states (6) and accelerations (3) */
    size_t *own_slot, cap_oslot; /* local slot of owned particle i */
    size_t nhalo, cap_hid, cap_hslot;
    size_t *halo_slot;     /* local slot of halo particle k, in receive order */
    uint32_t *halo_id;
    size_t nsend, cap_send;
    size_t *send;          /* owned particles sent as halo copies, by destination */
    int *scount, *sdispl, *rcount, *rdispl; /* per rank: the exchange's and the halo updates' */
    int *gcount;           /* per rank: the gathers' rows */
    long *lcount;          /* per rank: byte counts before they are checked to fit an int */
    long exchanges;        /* exchanges so far (each rebuilds the lists, as the whole's rebuild) */
#ifdef EF_MPI
    MPI_Request *req;      /* 2 per rank: alltoallv's messages */
#endif
    char *sbuf, *rbuf;
    size_t cap_sbuf, cap_rbuf;
    char *gbuf;            /* a gather's message (GATHER_ROWS rows) */
    size_t cap_gbuf;
    double *ref;           /* owned positions at the last exchange */
    size_t cap_ref;
    uint64_t *perm;        /* scratch: an order by id */
    double *scratch;       /* scratch: 3 doubles a particle */
    size_t cap_scratch;
    size_t cap_perm;
    int exchanged;         /* 0: the next force evaluation exchanges first */
    long migrations;       /* particles handed from one rank to another, over every rank */
    long halo_copies;      /* halo copies over every rank at the last exchange */
    long outside;          /* the smallest id outside the domain at the last force evaluation, or LONG_MAX */
};

/* ---- the ranks -------------------------------------------------------------- */

static long displs(const int *count, int *displ, int k);

#ifdef EF_MPI
static int world_rank(void)
{
    int r;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}
static int world_size(void)
{
    int k;
    MPI_Comm_size(MPI_COMM_WORLD, &k);
    return k;
}
/* scount[q] bytes of sbuf (from sdispl[q]) to each rank q, rcount[q] into
 * rbuf (at rdispl[q]) from each: messages to and from the ranks with
 * something to send alone (the halo's few neighbours), not an all-to-all
 * over every rank */
static void alltoallv(ef_decomp *d, const int *scount, const int *sdispl, char *rbuf, const int *rcount,
                      const int *rdispl)
{
    int m = 0;
    for (int q = 0; q < d->sl.size; q++)
        if (rcount[q] > 0) MPI_Irecv(rbuf + rdispl[q], rcount[q], MPI_BYTE, q, 0, MPI_COMM_WORLD, &d->req[m++]);
    for (int q = 0; q < d->sl.size; q++)
        if (scount[q] > 0) MPI_Isend(d->sbuf + sdispl[q], scount[q], MPI_BYTE, q, 0, MPI_COMM_WORLD, &d->req[m++]);
    MPI_Waitall(m, d->req, MPI_STATUSES_IGNORE);
}
static void alltoall_counts(const int *scount, int *rcount)
{
    MPI_Alltoall(scount, 1, MPI_INT, rcount, 1, MPI_INT, MPI_COMM_WORLD);
}
static int any_rank(int flag)
{
    int all;
    MPI_Allreduce(&flag, &all, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
    return all;
}
static long min_rank_long(long v)
{
    long m;
    MPI_Allreduce(&v, &m, 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
    return m;
}
static void min_rank_longs(long *v, int n)
{
    MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
}
static long sum_rank_long(long v)
{
    long m;
    MPI_Allreduce(&v, &m, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    return m;
}
/* A rank out of memory in an exchange stops the job: the others wait for
 * it inside a collective, so it cannot just return. */
static int stop_job(int rank, int size, ef_err *err)
{
    fprintf(stderr, "ellipflow: rank %d of %d: out of memory for its sub-domain's particles: stopping every rank\n",
            rank, size);
    MPI_Abort(MPI_COMM_WORLD, EF_ENOMEM);
    return ef_err_set(err, EF_ENOMEM, "out of memory for the sub-domain's particles");
}
static void bcast(void *p, int bytes, int root) { MPI_Bcast(p, bytes, MPI_BYTE, root, MPI_COMM_WORLD); }
static void allgatherv(const void *sbuf, int bytes, void *rbuf, int *counts, int *displ)
{
    MPI_Allgather(&bytes, 1, MPI_INT, counts, 1, MPI_INT, MPI_COMM_WORLD);
    long total = displs(counts, displ, world_size());
    (void)total;
    MPI_Allgatherv(sbuf, bytes, MPI_BYTE, rbuf, counts, displ, MPI_BYTE, MPI_COMM_WORLD);
}
static void gather_counts(int count, int *counts)
{
    MPI_Gather(&count, 1, MPI_INT, counts, 1, MPI_INT, 0, MPI_COMM_WORLD);
}
static void send_root(const void *buf, int bytes) { MPI_Send(buf, bytes, MPI_BYTE, 0, 1, MPI_COMM_WORLD); }
static void recv_from(int rank, void *buf, int bytes)
{
    MPI_Recv(buf, bytes, MPI_BYTE, rank, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
}
#else
static int world_rank(void) { return 0; }
static int world_size(void) { return 1; }
static void alltoallv(ef_decomp *d, const int *scount, const int *sdispl, char *rbuf, const int *rcount,
                      const int *rdispl)
{
    (void)rcount;
    memcpy(rbuf + rdispl[0], d->sbuf + sdispl[0], (size_t)scount[0]);
}
static void alltoall_counts(const int *scount, int *rcount) { rcount[0] = scount[0]; }
static int any_rank(int flag) { return flag; }
static long min_rank_long(long v) { return v; }
static long sum_rank_long(long v) { return v; }
static void min_rank_longs(long *v, int n) { (void)v, (void)n; }
static int stop_job(int rank, int size, ef_err *err)
{
    (void)rank, (void)size;
    return ef_err_set(err, EF_ENOMEM, "out of memory for the sub-domain's particles");
}
static void bcast(void *p, int bytes, int root) { (void)p, (void)bytes, (void)root; }
static void gather_counts(int count, int *counts) { counts[0] = count; }
static void allgatherv(const void *sbuf, int bytes, void *rbuf, int *counts, int *displ)
{
    counts[0] = bytes, displ[0] = 0;
    memcpy(rbuf, sbuf, (size_t)bytes);
}
/* one rank: rank 0 has no one to receive from, and no one sends */
static void send_root(const void *buf, int bytes) { (void)buf, (void)bytes; }
static void recv_from(int rank, void *buf, int bytes) { (void)rank, (void)buf, (void)bytes; }
#endif

/* ---- room ------------------------------------------------------------------- */

/* *p of `size`-byte entries, room for n (*cap of them now); 0 or EF_ENOMEM */
static int room(void **p, size_t size, size_t *cap, size_t n)
{
    if (n <= *cap && *p) return 0;
    size_t c = n + n / 4 + 16;
    void *a = realloc(*p, c * size);
    if (!a) return EF_ENOMEM;
    *p = a;
    *cap = c;
    return 0;
}

/* byte offsets from counts; the total, or -1 past INT_MAX */
static long displs(const int *count, int *displ, int k)
{
    long total = 0;
    for (int q = 0; q < k; q++) {
        displ[q] = (int)total;
        total += count[q];
        if (total > 2147483647L) return -1;
    }
    return total;
}

/* ---- slabs ------------------------------------------------------------------ */

/* x wrapped into [x0, x0 + lx) where periodic */
static double wrap_x(const slabs *sl, double x)
{
    return sl->periodic ? x - sl->lx * floor((x - sl->x0) / sl->lx) : x;
}

static int slab_of(const slabs *sl, double x)
{
    const double w = wrap_x(sl, x);
    int lo = 0, hi = sl->size - 1; /* the last slab whose left edge is <= w (a NaN: the last) */
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (w < sl->edge[mid]) hi = mid - 1;
        else lo = mid;
    }
    return lo;
}

/* 1 if a particle at x lies within the reach of slab q (periodic images too) */
static int near_slab(const slabs *sl, double x, int q)
{
    const double w = wrap_x(sl, x), lo = sl->edge[q] - sl->reach, hi = sl->edge[q + 1] + sl->reach;
    if (w >= lo && w < hi) return 1;
    return sl->periodic && ((w - sl->lx >= lo && w - sl->lx < hi) || (w + sl->lx >= lo && w + sl->lx < hi));
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Edges at the quantiles of x of the n particles in y (each slab about n /
 * size of them), each slab at least one reach wide. */
static int cut_slabs(slabs *sl, const double *y, size_t n, ef_err *err)
{
    const int k = sl->size;
    if ((double)k * sl->reach > sl->lx)
        return ef_err_set(err, EF_EINPUT,
                          "%d MPI ranks: the domain's x extent, %g cm, holds at most %d slabs one interaction "
                          "reach (%g cm) wide: run on at most %d ranks",
                          k, sl->lx, (int)floor(sl->lx / sl->reach), sl->reach, (int)floor(sl->lx / sl->reach));
    sl->edge[0] = sl->x0, sl->edge[k] = sl->x0 + sl->lx;
    if (k > 1) {
        double *xs = malloc((n + 1) * sizeof *xs);
        if (!xs) return ef_err_set(err, EF_ENOMEM, "out of memory for the slabs");
        for (size_t i = 0; i < n; i++) xs[i] = wrap_x(sl, y[EF_NSTATE * i]);
        qsort(xs, n, sizeof *xs, cmp_double);
        for (int r = 1; r < k; r++) sl->edge[r] = n ? xs[n * (size_t)r / (size_t)k] : sl->x0 + sl->lx * r / k;
        free(xs);
        for (int r = 1; r < k; r++) sl->edge[r] = fmax(sl->edge[r], sl->edge[r - 1] + sl->reach);
        for (int r = k - 1; r >= 1; r--) sl->edge[r] = fmin(sl->edge[r], sl->edge[r + 1] - sl->reach);
    }
    return 0;
}

/* The cut of sys's domain for this job's ranks at y's quantiles (n
 * particles); 0, or an error (no x bounds, too many ranks). */
static int slabs_init(slabs *sl, const ef_system *sys, const double *y, size_t n, ef_err *err)
{
    double box[4], period[2];
    if (!ef_domain_bounds(ef_system_domain(sys), box))
        return ef_err_set(err, EF_EINPUT, "a run over MPI ranks cuts the domain into slabs along x: [domain] kind "
                          "needs x bounds");
    ef_domain_periods(ef_system_domain(sys), period);
    sl->rank = world_rank(), sl->size = world_size();
    sl->periodic = period[0] > 0;
    sl->x0 = box[0], sl->lx = sl->periodic ? period[0] : box[1] - box[0];
    ef_system_reach(sys, &sl->reach, &sl->skin);
    if (!(sl->edge = calloc((size_t)sl->size + 1, sizeof *sl->edge)))
        return ef_err_set(err, EF_ENOMEM, "out of memory for the slabs");
    return cut_slabs(sl, y, n, err);
}

/* ---- the exchange ----------------------------------------------------------- */

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

/* perm[0..n) = 0..n-1 ordered by id (ids distinct): keys id << 32 | index, sorted */
static int order_by_id(ef_decomp *d, const uint32_t *id, size_t n)
{
    if (room((void **)&d->perm, sizeof *d->perm, &d->cap_perm, n)) return EF_ENOMEM;
    for (size_t i = 0; i < n; i++) d->perm[i] = (uint64_t)id[i] << 32 | (uint64_t)i;
    qsort(d->perm, n, sizeof *d->perm, cmp_u64);
    for (size_t i = 0; i < n; i++) d->perm[i] &= 0xFFFFFFFFu;
    return 0;
}

/* the owned particles put in model order (state, forces, id and stream
 * move together) */
static int sort_owned(ef_decomp *d)
{
    ef_stoch *s = d->st;
    const size_t n = s->n;
    if (order_by_id(d, s->id, n) || room((void **)&d->scratch, 3 * sizeof(double), &d->cap_scratch, n))
        return EF_ENOMEM;
    /* through the stepper's scratch f (6 doubles a particle) and this one (3) */
    for (size_t i = 0; i < n; i++) memcpy(s->f + EF_NSTATE * i, s->y + EF_NSTATE * d->perm[i], EF_NSTATE * sizeof *s->y);
    memcpy(s->y, s->f, EF_NSTATE * n * sizeof *s->y);
    for (size_t i = 0; i < n; i++) memcpy(d->scratch + 3 * i, s->acc + 3 * d->perm[i], 3 * sizeof *s->acc);
    memcpy(s->acc, d->scratch, 3 * n * sizeof *s->acc);
    uint32_t *id = (uint32_t *)d->scratch;
    gsl_rng **rng = (gsl_rng **)s->f;
    for (size_t i = 0; i < n; i++) id[i] = s->id[d->perm[i]], rng[i] = s->rng[d->perm[i]];
    memcpy(s->id, id, n * sizeof *id);
    memcpy(s->rng, rng, n * sizeof *rng);
    return 0;
}

/* Particles that left this slab go to their slab's rank with everything
 * they carry: a record is the id, the state, the forces (valid when the
 * exchange comes before a kick, as after a resume) and the stream's state. */
static int migrate(ef_decomp *d)
{
    ef_stoch *s = d->st;
    const int k = d->sl.size;
    const size_t rsize = gsl_rng_taus2->size; /* every stream is taus2 (ef_rng) */
    const size_t ofs_y = sizeof(uint32_t), ofs_acc = ofs_y + EF_NSTATE * sizeof(double);
    const size_t ofs_rng = ofs_acc + 3 * sizeof(double), rec = ofs_rng + rsize;
    long *bytes = d->lcount;
    for (int q = 0; q < k; q++) bytes[q] = 0;
    size_t keep = 0;
    for (size_t i = 0; i < s->n; i++) {
        int q = slab_of(&d->sl, s->y[EF_NSTATE * i]);
        if (q != d->sl.rank) bytes[q] += (long)rec;
    }
    for (int q = 0; q < k; q++) {
        if (bytes[q] > INT_MAX) return EF_ENOMEM;
        d->scount[q] = (int)bytes[q];
    }
    long total = displs(d->scount, d->sdispl, k);
    if (total < 0 || room((void **)&d->sbuf, 1, &d->cap_sbuf, (size_t)total)) return EF_ENOMEM;
    int *fill = d->rdispl; /* scratch: the next free byte of each destination */
    memcpy(fill, d->sdispl, (size_t)k * sizeof *fill);
    for (size_t i = 0; i < s->n; i++) {
        const double *p = s->y + EF_NSTATE * i;
        int q = slab_of(&d->sl, p[0]);
        if (q == d->sl.rank) { /* kept: moved down over the departed (streams swapped, none lost) */
            if (keep != i) {
                memcpy(s->y + EF_NSTATE * keep, p, EF_NSTATE * sizeof *p);
                memcpy(s->acc + 3 * keep, s->acc + 3 * i, 3 * sizeof *s->acc);
                s->id[keep] = s->id[i];
                gsl_rng *t = s->rng[keep];
                s->rng[keep] = s->rng[i], s->rng[i] = t;
            }
            keep++;
            continue;
        }
        char *b = d->sbuf + fill[q];
        memcpy(b, &s->id[i], sizeof(uint32_t));
        memcpy(b + ofs_y, p, EF_NSTATE * sizeof *p);
        memcpy(b + ofs_acc, s->acc + 3 * i, 3 * sizeof *s->acc);
        memcpy(b + ofs_rng, gsl_rng_state(s->rng[i]), rsize);
        fill[q] += (int)rec;
    }
    alltoall_counts(d->scount, d->rcount);
    long rtotal = displs(d->rcount, d->rdispl, k);
    if (rtotal < 0 || room((void **)&d->rbuf, 1, &d->cap_rbuf, (size_t)rtotal)) return EF_ENOMEM;
    alltoallv(d, d->scount, d->sdispl, d->rbuf, d->rcount, d->rdispl);
    const size_t nin = (size_t)rtotal / rec;
    d->migrations += sum_rank_long((long)nin);
    if (ef_stoch_reserve(s, keep + nin)) return EF_ENOMEM;
    for (size_t r = 0; r < nin; r++) {
        const char *b = d->rbuf + r * rec;
        const size_t i = keep + r;
        memcpy(&s->id[i], b, sizeof(uint32_t));
        memcpy(s->y + EF_NSTATE * i, b + ofs_y, EF_NSTATE * sizeof(double));
        memcpy(s->acc + 3 * i, b + ofs_acc, 3 * sizeof(double));
        memcpy(gsl_rng_state(s->rng[i]), b + ofs_rng, rsize);
    }
    s->n = keep + nin;
    return sort_owned(d);
}

/* A halo record: the id, x, y, theta. */
enum { HALO_REC = sizeof(uint32_t) + 3 * sizeof(double), MOVE_REC = 3 * sizeof(double) };

/* The halos chosen anew, and the local list: owned and halo in model order. */
static int choose_halos(ef_decomp *d)
{
    ef_stoch *s = d->st;
    const int k = d->sl.size;
    /* the sends, grouped by destination, each group in model order: a
     * counting sort over the few slabs within reach of each particle */
    long *count = d->lcount;
    for (int q = 0; q < k; q++) count[q] = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) { /* each destination's first slot */
            long at = 0;
            for (int q = 0; q < k; q++) {
                long c = count[q];
                count[q] = at, at += c;
            }
            if (room((void **)&d->send, sizeof *d->send, &d->cap_send, (size_t)at)) return EF_ENOMEM;
            d->nsend = (size_t)at;
        }
        for (size_t i = 0; i < s->n; i++) {
            const double x = s->y[EF_NSTATE * i];
            int q = slab_of(&d->sl, x - d->sl.reach), last = slab_of(&d->sl, x + d->sl.reach);
            if (2 * d->sl.reach >= d->sl.lx) q = 0, last = k - 1; /* the window wraps the whole period */
            for (int m = 0; m < k; m++, q = (q + 1) % k) {
                if (q != d->sl.rank && near_slab(&d->sl, x, q)) {
                    if (pass == 0) count[q]++;
                    else d->send[count[q]++] = i;
                }
                if (q == last) break;
            }
        }
    }
    long from = 0;
    for (int q = 0; q < k; q++) { /* count[q] is now where group q ends */
        long c = count[q] - from;
        if (c * (long)HALO_REC > INT_MAX) return EF_ENOMEM;
        d->scount[q] = (int)(c * (long)HALO_REC);
        from = count[q];
    }
    long total = displs(d->scount, d->sdispl, k);
    if (total < 0 || room((void **)&d->sbuf, 1, &d->cap_sbuf, (size_t)total)) return EF_ENOMEM;
    for (size_t m = 0; m < d->nsend; m++) {
        const size_t i = d->send[m];
        const double *p = s->y + EF_NSTATE * i, x[3] = { p[0], p[1], p[4] };
        char *b = d->sbuf + m * HALO_REC;
        memcpy(b, &s->id[i], sizeof(uint32_t));
        memcpy(b + sizeof(uint32_t), x, sizeof x);
    }
    alltoall_counts(d->scount, d->rcount);
    long rtotal = displs(d->rcount, d->rdispl, k);
    if (rtotal < 0 || room((void **)&d->rbuf, 1, &d->cap_rbuf, (size_t)rtotal)) return EF_ENOMEM;
    alltoallv(d, d->scount, d->sdispl, d->rbuf, d->rcount, d->rdispl);
    d->nhalo = (size_t)rtotal / HALO_REC;
    const size_t nloc = s->n + d->nhalo;
    if (room((void **)&d->halo_id, sizeof *d->halo_id, &d->cap_hid, d->nhalo)
        || room((void **)&d->halo_slot, sizeof *d->halo_slot, &d->cap_hslot, d->nhalo)
        || room((void **)&d->ly, EF_NSTATE * sizeof *d->ly, &d->cap_ly, nloc)
        || room((void **)&d->lacc, 3 * sizeof *d->lacc, &d->cap_lacc, nloc)
        || room((void **)&d->own_slot, sizeof *d->own_slot, &d->cap_oslot, s->n))
        return EF_ENOMEM;
    for (size_t h = 0; h < d->nhalo; h++) memcpy(&d->halo_id[h], d->rbuf + h * HALO_REC, sizeof(uint32_t));
    if (order_by_id(d, d->halo_id, d->nhalo)) return EF_ENOMEM;
    /* merge the two ascending lists */
    size_t a = 0, b = 0;
    for (size_t l = 0; l < nloc; l++) {
        double *q = d->ly + EF_NSTATE * l;
        if (b >= d->nhalo || (a < s->n && s->id[a] < d->halo_id[d->perm[b]])) {
            d->own_slot[a] = l;
            memcpy(q, s->y + EF_NSTATE * a, EF_NSTATE * sizeof *q);
            a++;
        } else {
            const size_t h = (size_t)d->perm[b++];
            double x[3];
            memcpy(x, d->rbuf + h * HALO_REC + sizeof(uint32_t), sizeof x);
            d->halo_slot[h] = l;
            q[0] = x[0], q[1] = x[1], q[2] = q[3] = 0, q[4] = x[2], q[5] = 0;
        }
    }
    d->nloc = nloc;
    d->halo_copies = sum_rank_long((long)d->nsend);
    if (ef_system_set_count(d->loc, nloc)) return EF_ENOMEM;
    /* the halo updates carry x, y, theta: the counts once, for every step until the next exchange */
    for (int q = 0; q < k; q++) d->scount[q] = d->scount[q] / HALO_REC * MOVE_REC;
    for (int q = 0; q < k; q++) d->rcount[q] = d->rcount[q] / HALO_REC * MOVE_REC;
    displs(d->scount, d->sdispl, k);
    displs(d->rcount, d->rdispl, k);
    return 0;
}

/* The exchange: migration, then the halos; the positions it starts from. */
static int exchange(ef_decomp *d)
{
    ef_stoch *s = d->st;
    int rc = migrate(d);
    if (!rc && ef_system_set_count(d->own, s->n)) rc = EF_ENOMEM;
    if (!rc) rc = choose_halos(d);
    if (!rc && room((void **)&d->ref, 2 * sizeof *d->ref, &d->cap_ref, s->n)) rc = EF_ENOMEM;
    if (rc) return rc;
    for (size_t i = 0; i < s->n; i++) d->ref[2 * i] = s->y[EF_NSTATE * i], d->ref[2 * i + 1] = s->y[EF_NSTATE * i + 1];
    d->exchanged = 1;
    d->exchanges++;
    return 0;
}

/* One reduction a step for two questions, both about the positions the
 * step's last force evaluation takes (the kick after it moves nothing):
 * did some particle on some rank move more than skin/2 since the exchange
 * (a NaN counts as moved; as ef_verlet decides a rebuild), and which is
 * the smallest model index outside the domain (LONG_MAX: none), kept for
 * part_outside.  Returns the first answer. */
static int moved_and_outside(ef_decomp *d)
{
    const ef_stoch *s = d->st;
    /* before the first exchange there is no reference: moved */
    const int stays = d->exchanged && !ef_verlet_past_half_skin(ef_verlet_moved2(d->ref, s->y, EF_NSTATE, 0, s->n),
                                                                 d->sl.skin);
    long i = ef_system_first_outside(d->own, s->y); /* ascending ids: the rank's smallest */
    long v[2] = { stays, i >= 0 ? (long)s->id[i] : LONG_MAX };
    min_rank_longs(v, 2);
    d->outside = v[1];
    return v[0] == 0;
}

/* the halo copies' x, y, theta from their owners */
static void update_halos(ef_decomp *d)
{
    ef_stoch *s = d->st;
    for (size_t m = 0; m < d->nsend; m++) {
        const double *p = s->y + EF_NSTATE * d->send[m], x[3] = { p[0], p[1], p[4] };
        memcpy(d->sbuf + m * MOVE_REC, x, sizeof x);
    }
    alltoallv(d, d->scount, d->sdispl, d->rbuf, d->rcount, d->rdispl);
    for (size_t h = 0; h < d->nhalo; h++) {
        double x[3];
        memcpy(x, d->rbuf + h * MOVE_REC, sizeof x);
        double *q = d->ly + EF_NSTATE * d->halo_slot[h];
        q[0] = x[0], q[1] = x[1], q[4] = x[2];
    }
}

/* the owned particles' current states in the local list */
static void own_to_local(ef_decomp *d)
{
    const ef_stoch *s = d->st;
    for (size_t i = 0; i < s->n; i++)
        memcpy(d->ly + EF_NSTATE * d->own_slot[i], s->y + EF_NSTATE * i, EF_NSTATE * sizeof *s->y);
}

/* ef_stoch_part.forces */
static int part_forces(void *ctx, ef_stoch *s, ef_err *err)
{
    ef_decomp *d = ctx;
    int rc = 0;
    if (moved_and_outside(d)) rc = exchange(d); /* (before the first exchange too) */
    else update_halos(d);
    if (rc) return stop_job(d->sl.rank, d->sl.size, err);
    own_to_local(d);
    ef_system_forces(d->loc, d->ly, d->lacc);
    for (size_t i = 0; i < s->n; i++) memcpy(s->acc + 3 * i, d->lacc + 3 * d->own_slot[i], 3 * sizeof *s->acc);
    return 0;
}

/* ef_stoch_part.outside: the smallest id outside over the ranks, its
 * state from its owner */
static long part_outside(void *ctx, ef_stoch *s, double *p)
{
    ef_decomp *d = ctx;
    const long id = d->outside; /* found with the step's last force evaluation, every rank alike */
    if (id == LONG_MAX) return -1;
    long i = -1; /* its owner now (an exchange may have moved it) */
    for (size_t k = 0; k < s->n && i < 0; k++)
        if ((long)s->id[k] == id) i = (long)k;
    long owner = min_rank_long(i >= 0 ? d->sl.rank : LONG_MAX);
    if (d->sl.rank == owner) memcpy(p, s->y + EF_NSTATE * i, EF_NSTATE * sizeof *p);
    bcast(p, EF_NSTATE * (int)sizeof *p, (int)owner);
    return id;
}

/* ---- set-up ------------------------------------------------------------------ */

int ef_decomp_rank(void) { return world_rank(); }

int ef_decomp_kind(const char *kind) { return kind && !strcmp(kind, "baoab"); }

void ef_decomp_free(ef_decomp *d)
{
    if (!d) return;
    ef_stoch_free(d->st);
    ef_system_free(d->own);
    ef_system_free(d->loc);
    free(d->sl.edge);
    free(d->ly), free(d->lacc), free(d->own_slot), free(d->halo_slot), free(d->halo_id), free(d->send);
    free(d->scount), free(d->sdispl), free(d->rcount), free(d->rdispl), free(d->gcount), free(d->lcount);
#ifdef EF_MPI
    free(d->req);
#endif
    free(d->sbuf), free(d->rbuf), free(d->gbuf), free(d->ref), free(d->perm), free(d->scratch);
    free(d);
}

/* This rank's particles of the whole state y (n of them) into the stepper:
 * ids ascending. */
static int deal(ef_decomp *d, const double *y, size_t n, ef_err *err)
{
    ef_stoch *s = d->st;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) m += slab_of(&d->sl, y[EF_NSTATE * i]) == d->sl.rank;
    if (ef_stoch_reserve(s, m) || ef_system_set_count(d->own, m))
        return ef_err_set(err, EF_ENOMEM, "out of memory for %zu particles", m);
    s->n = 0;
    for (size_t i = 0; i < n; i++) {
        if (slab_of(&d->sl, y[EF_NSTATE * i]) != d->sl.rank) continue;
        memcpy(s->y + EF_NSTATE * s->n, y + EF_NSTATE * i, EF_NSTATE * sizeof *y);
        s->id[s->n++] = (uint32_t)i;
    }
    d->exchanged = 0;
    d->outside = LONG_MAX;
    return 0;
}

ef_decomp *ef_decomp_create(const ef_solver_def *def, ef_system *whole, const double *y0, int threads,
                            ef_err *err)
{
    if (!ef_decomp_kind(def->kind)) {
        ef_err_set(err, EF_EINPUT, "[solver] kind = %s: the slabs step baoab alone (ef_share serves the other kinds)",
                   def->kind ? def->kind : "");
        return NULL;
    }
    if (def->noise) {
        ef_err_set(err, EF_EINPUT, "a run over MPI ranks draws from its particles' own streams only");
        return NULL;
    }
    const ef_model *m = ef_system_model(whole);
    const ef_domain *dom = ef_system_domain(whole);
    if (m->n >= UINT32_MAX) { /* the migrants and gathers carry 32-bit ids */
        ef_err_set(err, EF_EINPUT, "%zu particles: a run over MPI ranks holds at most 4294967294", m->n);
        return NULL;
    }
    ef_decomp *d = calloc(1, sizeof *d);
    if (!d) goto nomem;
    d->def = *def;
    d->whole = whole;
    if (!(d->own = ef_system_create_part(m, 0, ef_system_flow(whole), dom, err))
        || !(d->loc = ef_system_create_part(m, 0, ef_system_flow(whole), dom, err))) {
        ef_decomp_free(d);
        return NULL;
    }
    ef_system_set_threads(d->own, threads);
    ef_system_set_threads(d->loc, threads);
    if (ef_system_prepare(d->loc)) goto nomem; /* it computes the forces: its counts are checked from now on */
    if (slabs_init(&d->sl, d->loc, y0, m->n, err)) {
        ef_decomp_free(d);
        return NULL;
    }
    const size_t k = (size_t)d->sl.size;
    d->scount = calloc(k, sizeof(int)), d->sdispl = calloc(k, sizeof(int));
    d->rcount = calloc(k, sizeof(int)), d->rdispl = calloc(k, sizeof(int));
    d->gcount = calloc(k, sizeof(int)), d->lcount = calloc(k, sizeof(long));
    if (!d->scount || !d->sdispl || !d->rcount || !d->rdispl || !d->gcount || !d->lcount) goto nomem;
#ifdef EF_MPI
    if (!(d->req = calloc(2 * k, sizeof *d->req))) goto nomem;
#endif
    d->part = (ef_stoch_part){ part_forces, part_outside, d };
    if (!(d->st = ef_stoch_create(S_BAOAB, def, d->own, 0.0, y0, 0, NULL, &d->part, err))) {
        ef_decomp_free(d);
        return NULL;
    }
    if (deal(d, y0, m->n, err)) {
        ef_decomp_free(d);
        return NULL;
    }
    /* the streams seeded by model index, as the whole's are */
    for (size_t i = 0; i < d->st->n; i++) gsl_rng_set(d->st->rng[i], ef_rng_stream_seed(def->seed, d->st->id[i]));
    return d;
nomem:
    ef_decomp_free(d);
    ef_err_set(err, EF_ENOMEM, "out of memory for the sub-domains");
    return NULL;
}

/* ---- the run ------------------------------------------------------------------ */

int ef_decomp_advance(ef_decomp *d, double tout, ef_err *err)
{
    return ef_stoch_advance(d->st, tout, NULL, err);
}

enum { GATHER_ROWS = 8192 }; /* rows a gather's message carries */

/* Every rank's owned (id, `per` doubles of src, and one of src1 unless
 * NULL) to rank 0, into dst[per id ..] and dst1[id] (NULL off rank 0).
 * Rank 0 copies its own rows and receives the others' rank by rank, in
 * messages of at most GATHER_ROWS rows: beyond dst, a gather costs it and
 * every sender one message's buffer, not a copy of the whole state (which
 * was rank 0's largest allocation).  0 or EF_ENOMEM (on any rank). */
static int gather_rows(ef_decomp *d, const double *src, size_t per, const double *src1, double *dst, double *dst1)
{
    const ef_stoch *s = d->st;
    const size_t row = per * sizeof(double), rec = sizeof(uint32_t) + row + (src1 ? sizeof(double) : 0);
    if (any_rank(room((void **)&d->gbuf, 1, &d->cap_gbuf, GATHER_ROWS * rec) != 0)) return EF_ENOMEM;
    gather_counts((int)s->n, d->gcount); /* rows, not bytes (a rank's exchanges keep it far below 2^31) */
    if (d->sl.rank != 0) {
        for (size_t i0 = 0; i0 < s->n; i0 += GATHER_ROWS) {
            const size_t m = s->n - i0 < GATHER_ROWS ? s->n - i0 : GATHER_ROWS;
            for (size_t i = i0; i < i0 + m; i++) {
                char *r = d->gbuf + (i - i0) * rec;
                memcpy(r, &s->id[i], sizeof(uint32_t));
                memcpy(r + sizeof(uint32_t), src + per * i, row);
                if (src1) memcpy(r + sizeof(uint32_t) + row, src1 + i, sizeof *src1);
            }
            send_root(d->gbuf, (int)(m * rec));
        }
        return 0;
    }
    for (size_t i = 0; i < s->n; i++) {
        memcpy(dst + per * s->id[i], src + per * i, row);
        if (src1) dst1[s->id[i]] = src1[i];
    }
    for (int q = 1; q < d->sl.size; q++)
        for (size_t left = (size_t)d->gcount[q], m; left > 0; left -= m) {
            m = left < GATHER_ROWS ? left : GATHER_ROWS;
            recv_from(q, d->gbuf, (int)(m * rec));
            for (size_t k = 0; k < m; k++) {
                const char *r = d->gbuf + k * rec;
                uint32_t id;
                memcpy(&id, r, sizeof id);
                memcpy(dst + per * id, r + sizeof id, row);
                if (src1) memcpy(dst1 + id, r + sizeof id + row, sizeof *dst1);
            }
        }
    return 0;
}

int ef_decomp_gather(ef_decomp *d, double *y, double *omega)
{
    if (!omega) return gather_rows(d, d->st->y, EF_NSTATE, NULL, y, NULL);
    /* each rank its own particles' omega: the same function of the same
     * numbers as on one process, so the same bits */
    ef_stoch *s = d->st;
    int rc = room((void **)&d->scratch, 3 * sizeof(double), &d->cap_scratch, s->n) != 0;
    if (!rc) {
        if (ef_system_model(d->own)->rotation == EF_ROT_JEFFERY) ef_system_omega_jeffery(d->own, s->y, d->scratch);
        else
            for (size_t i = 0; i < s->n; i++) d->scratch[i] = s->y[EF_NSTATE * i + 5];
    }
    if (any_rank(rc)) return EF_ENOMEM;
    return gather_rows(d, s->y, EF_NSTATE, d->scratch, y, omega);
}

void ef_decomp_stats(const ef_decomp *d, ef_solver_stats *st) { ef_stoch_stats(d->st, st); }

void ef_decomp_work(const ef_decomp *d, long *force_evals, double *force_seconds, long *exchanges)
{
    long builds;
    ef_system_work(d->loc, force_evals, force_seconds, &builds);
    *exchanges = d->exchanges;
}

void ef_decomp_set_work(ef_decomp *d, long force_evals, double force_seconds, long exchanges)
{
    long evals, builds;
    double secs;
    ef_system_work(d->loc, &evals, &secs, &builds);
    ef_system_set_work(d->loc, force_evals, force_seconds, builds);
    d->exchanges = exchanges;
}

long ef_decomp_migrations(const ef_decomp *d) { return d->migrations; }
long ef_decomp_halo_copies(const ef_decomp *d) { return d->halo_copies; }

int ef_decomp_ranks(const ef_decomp *d, const double **edges, size_t *owned, size_t *halo)
{
    if (edges) *edges = d->sl.edge;
    if (owned) *owned = d->st->n;
    if (halo) *halo = d->nhalo;
    return d->sl.size;
}

int ef_decomp_contacts(ef_decomp *d, size_t *pairs, size_t *walls, ef_err *err)
{
    /* the local list holds the current positions once a step has ended
     * (its last force evaluation came after its last drift); before the
     * first step, an exchange fills it */
    if (!d->exchanged) {
        if (exchange(d)) return stop_job(d->sl.rank, d->sl.size, err);
        own_to_local(d);
    }
    ef_system_contacts(d->loc, d->ly, NULL);
    size_t p, w;
    ef_system_contacts_of(d->loc, d->own_slot, d->st->n, &p, &w);
    *pairs = (size_t)sum_rank_long((long)p), *walls = (size_t)sum_rank_long((long)w);
    return 0;
}

/* ---- checkpoints ------------------------------------------------------------- */

/* A one-process stepper of the whole model, at this run's step count and
 * counters (its state and streams are the caller's to fill). */
static ef_stoch *whole_stepper(ef_decomp *d, const double *y)
{
    ef_err err = { 0 };
    ef_stoch *w = ef_stoch_create(S_BAOAB, &d->def, d->whole, 0.0, y, ef_system_model(d->whole)->n, NULL, NULL, &err);
    if (!w) return NULL;
    const ef_stoch *s = d->st;
    w->t = s->t, w->t0 = s->t0, w->nstep = s->nstep, w->acc_ok = s->acc_ok;
    w->rhs_evals = s->rhs_evals, w->force_evals = s->force_evals, w->erk_evals = s->erk_evals;
    return w;
}

void ef_decomp_save(ef_decomp *d, ef_pack *b)
{
    const size_t n = ef_system_model(d->whole)->n;
    ef_stoch *s = d->st;
    const size_t rsize = gsl_rng_taus2->size, per = (rsize + sizeof(double) - 1) / sizeof(double);
    double *y = NULL, *acc = NULL, *rs = NULL, *mine = malloc((s->n * per + 1) * sizeof *mine);
    if (d->sl.rank == 0) {
        y = malloc((EF_NSTATE * n + 1) * sizeof *y);
        acc = malloc((3 * n + 1) * sizeof *acc);
        rs = malloc((per * n + 1) * sizeof *rs);
    }
    int rc = !mine || (d->sl.rank == 0 && (!y || !acc || !rs));
    for (size_t i = 0; !rc && i < s->n; i++) memcpy(mine + per * i, gsl_rng_state(s->rng[i]), rsize);
    if (any_rank(rc) || gather_rows(d, s->y, EF_NSTATE, NULL, y, NULL)
        || gather_rows(d, s->acc, 3, NULL, acc, NULL) || gather_rows(d, mine, per, NULL, rs, NULL)) {
        b->bad = 1;
    } else if (d->sl.rank == 0) {
        ef_stoch *w = whole_stepper(d, y);
        if (!w) b->bad = 1;
        else {
            memcpy(w->acc, acc, 3 * n * sizeof *acc);
            for (size_t i = 0; i < n; i++) memcpy(gsl_rng_state(w->rng[i]), rs + per * i, rsize);
            ef_solver_put_kind(b, d->def.kind);
            ef_stoch_save(w, b);
            ef_stoch_free(w);
        }
    }
    free(mine), free(y), free(acc), free(rs);
}

int ef_decomp_load(ef_decomp *d, ef_pack *b)
{
    const size_t n = ef_system_model(d->whole)->n;
    double *y = calloc(EF_NSTATE * n + 1, sizeof *y);
    ef_stoch *w = y ? whole_stepper(d, y) : NULL;
    ef_err err = { 0 };
    if (!w) b->bad = 1;
    else if (!ef_solver_expect_kind(b, d->def.kind)) ef_stoch_load(w, b);
    int rc = b->bad || cut_slabs(&d->sl, w->y, n, &err) || deal(d, w->y, n, &err);
    if (!rc) {
        ef_stoch *s = d->st;
        s->t = w->t, s->t0 = w->t0, s->nstep = w->nstep, s->acc_ok = w->acc_ok;
        s->rhs_evals = w->rhs_evals, s->force_evals = w->force_evals, s->erk_evals = w->erk_evals;
        for (size_t i = 0; i < s->n; i++) {
            memcpy(s->acc + 3 * i, w->acc + 3 * (size_t)s->id[i], 3 * sizeof *s->acc);
            memcpy(gsl_rng_state(s->rng[i]), gsl_rng_state(w->rng[s->id[i]]), gsl_rng_taus2->size);
        }
    }
    ef_stoch_free(w);
    free(y);
    if (rc) b->bad = 1;
    return rc ? 1 : 0;
}

/* ---- the other kinds: the whole state everywhere, the drift shared ---------- */

struct ef_share {
    slabs sl;
    ef_system *whole;      /* borrowed: its drift is this */
    ef_system *loc;        /* this slab's particles and their halo, in model order */
    size_t n;              /* the model's N */
    size_t nloc, nown;
    uint32_t *lid;         /* model index of local particle l, ascending */
    size_t *own;           /* local slots of the slab's own particles, ascending */
    double *ly, *ldot;     /* local states and drifts */
    double *ref;           /* 2 N: positions at the last partition */
    int parted;
    long partitions;
    char *sbuf, *rbuf;     /* own drifts out (id + 6 numbers), every rank's in */
    int *count, *displ;
};

/* Which particles are this slab's and which are its halo, from the whole
 * state y, which every rank holds alike: no message needed. */
static void partition(ef_share *h, const double *y)
{
    h->nloc = h->nown = 0;
    for (size_t i = 0; i < h->n; i++) {
        const double x = y[EF_NSTATE * i];
        const int mine = slab_of(&h->sl, x) == h->sl.rank;
        if (!mine && !near_slab(&h->sl, x, h->sl.rank)) continue;
        if (mine) h->own[h->nown++] = h->nloc;
        h->lid[h->nloc++] = (uint32_t)i;
    }
    for (size_t i = 0; i < h->n; i++) h->ref[2 * i] = y[EF_NSTATE * i], h->ref[2 * i + 1] = y[EF_NSTATE * i + 1];
    h->parted = 1;
    h->partitions++;
}

/* 1 if some particle moved more than skin/2 since the partition (a NaN
 * counts as moved): the same answer on every rank */
static int share_moved(const ef_share *h, const double *y)
{
    return ef_verlet_past_half_skin(ef_verlet_moved2(h->ref, y, EF_NSTATE, 0, h->n), h->sl.skin);
}

/* ef_system_drift_fn: this slab's drifts, then every rank's */
static int share_drift(void *ctx, const double *y, double *ydot, unsigned flags)
{
    ef_share *h = ctx;
    if (!h->parted || share_moved(h, y)) {
        partition(h, y);
        if (ef_system_set_count(h->loc, h->nloc)) { /* the others wait in the gather below */
            ef_err err = { 0 };
            return stop_job(h->sl.rank, h->sl.size, &err);
        }
    }
    for (size_t l = 0; l < h->nloc; l++)
        memcpy(h->ly + EF_NSTATE * l, y + EF_NSTATE * (size_t)h->lid[l], EF_NSTATE * sizeof *y);
    if (ef_system_drift(h->loc, h->ly, h->ldot, flags)) { /* out of memory: as above */
        ef_err err = { 0 };
        return stop_job(h->sl.rank, h->sl.size, &err);
    }
    const size_t rec = sizeof(uint32_t) + EF_NSTATE * sizeof(double);
    for (size_t k = 0; k < h->nown; k++) {
        const size_t l = h->own[k];
        memcpy(h->sbuf + k * rec, &h->lid[l], sizeof(uint32_t));
        memcpy(h->sbuf + k * rec + sizeof(uint32_t), h->ldot + EF_NSTATE * l, EF_NSTATE * sizeof(double));
    }
    allgatherv(h->sbuf, (int)(h->nown * rec), h->rbuf, h->count, h->displ);
    for (size_t r = 0; r < h->n; r++) { /* every particle is some slab's exactly once */
        uint32_t id;
        memcpy(&id, h->rbuf + r * rec, sizeof id);
        memcpy(ydot + EF_NSTATE * (size_t)id, h->rbuf + r * rec + sizeof id, EF_NSTATE * sizeof(double));
    }
    return 0;
}

void ef_share_free(ef_share *h)
{
    if (!h) return;
    if (h->whole) ef_system_set_drift(h->whole, NULL, NULL);
    ef_system_free(h->loc);
    free(h->sl.edge), free(h->lid), free(h->own), free(h->ly), free(h->ldot), free(h->ref);
    free(h->sbuf), free(h->rbuf), free(h->count), free(h->displ);
    free(h);
}

ef_share *ef_share_create(ef_system *whole, const double *y0, int threads, ef_err *err)
{
    const ef_model *m = ef_system_model(whole);
    const size_t n = m->n, rec = sizeof(uint32_t) + EF_NSTATE * sizeof(double);
    if (n * rec > 2147483647u) {
        ef_err_set(err, EF_EINPUT, "%zu particles: a drift shared over MPI ranks gathers at most 2 GB a step", n);
        return NULL;
    }
    ef_share *h = calloc(1, sizeof *h);
    if (!h) goto nomem;
    h->n = n;
    if (!(h->loc = ef_system_create_part(m, 0, ef_system_flow(whole), ef_system_domain(whole), err))) {
        ef_share_free(h);
        return NULL;
    }
    ef_system_set_threads(h->loc, threads);
    if (ef_system_prepare(h->loc)) goto nomem; /* as ef_decomp's local part */
    if (slabs_init(&h->sl, h->loc, y0, n, err)) {
        ef_share_free(h);
        return NULL;
    }
    const size_t k = (size_t)h->sl.size;
    h->lid = malloc((n + 1) * sizeof *h->lid), h->own = malloc((n + 1) * sizeof *h->own);
    h->ly = malloc((EF_NSTATE * n + 1) * sizeof *h->ly), h->ldot = malloc((EF_NSTATE * n + 1) * sizeof *h->ldot);
    h->ref = malloc((2 * n + 1) * sizeof *h->ref);
    h->sbuf = malloc(n * rec + 1), h->rbuf = malloc(n * rec + 1);
    h->count = calloc(k, sizeof *h->count), h->displ = calloc(k, sizeof *h->displ);
    if (!h->lid || !h->own || !h->ly || !h->ldot || !h->ref || !h->sbuf || !h->rbuf || !h->count || !h->displ)
        goto nomem;
    h->whole = whole;
    ef_system_set_drift(whole, share_drift, h);
    return h;
nomem:
    ef_share_free(h);
    ef_err_set(err, EF_ENOMEM, "out of memory for the shared drift (%zu particles)", n);
    return NULL;
}

void ef_share_work(const ef_share *h, long *force_evals, double *force_seconds, long *list_builds)
{
    ef_system_work(h->loc, force_evals, force_seconds, list_builds);
}

void ef_share_set_work(ef_share *h, long force_evals, double force_seconds, long list_builds)
{
    ef_system_set_work(h->loc, force_evals, force_seconds, list_builds);
}

int ef_share_ranks(const ef_share *h, const double **edges) { if (edges) *edges = h->sl.edge; return h->sl.size; }
