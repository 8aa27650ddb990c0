/* ef_track — see ef_track.h.
 *
 * Per frame: candidate links (track a, detection b) within the gate,
 * found by a binary search in the frame's detections sorted by x; groups
 * of tracks and detections joined by candidates (union-find); each group
 * of more than one candidate solved as the square assignment problem
 *     [ link costs       | track a unlinked: u_a on the diagonal ]
 *     [ new track: u_b   | 0                                       ]
 * whose least-cost choice links, ends and opens tracks at once. */
#include "ef_track.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_assign.h"

typedef struct open_track {
    long id;
    size_t last;         /* its last detection */
    double theta;        /* continuous angle there */
    double vx, vy, omega;
} open_track;

typedef struct edge {
    int a, b;            /* open track, detection in the frame */
    double cost;
} edge;

/* Growable arrays, kept across frames. */
typedef struct buf {
    void *p;
    size_t cap;
} buf;

static void *need(buf *b, size_t n, size_t size)
{
    if (n <= b->cap) return b->p;
    size_t c = b->cap ? b->cap : 64;
    while (c < n) c *= 2;
    void *q = realloc(b->p, c * size);
    if (!q) return NULL;
    b->p = q, b->cap = c;
    return q;
}

typedef struct linker {
    const ef_detection *det;
    const ef_track_opts *o;
    buf tr, edges, parent, order, gate, cost, work, rowcol, group;
    size_t ntr;
} linker;

static int find(int *parent, int a)
{
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
}

typedef struct by_x_key {
    double x;
    int b;
} by_x_key;

static int by_x(const void *p, const void *q)
{
    double a = ((const by_x_key *)p)->x, b = ((const by_x_key *)q)->x;
    return (a > b) - (a < b);
}

/* One group: its tracks T[0..nt), detections D[0..nd), edges E[0..ne). */
static int solve_group(linker *L, const int *T, int nt, const int *D, int nd, const int *E, int ne, int *match)
{
    int n = nt + nd;
    double *C = need(&L->cost, (size_t)n * n, sizeof *C), *W = need(&L->work, ef_assign_work(n, n), sizeof *W);
    int *rc = need(&L->rowcol, (size_t)n, sizeof *rc);
    if (!C || !W || !rc) return -1;
    const edge *e = L->edges.p;
    const double *gate = L->gate.p;
    double widest = 0;
    for (int a = 0; a < nt; a++) widest = fmax(widest, gate[T[a]]);
    for (int r = 0; r < n; r++)
        for (int c = 0; c < n; c++) C[(size_t)r * n + c] = (r < nt) == (c < nd) ? (r < nt ? INFINITY : 0) : INFINITY;
    /* one price for leaving anything unlinked: a track's own gate^2 made a track that had
     * missed a frame (twice the gate, four times the price) take a neighbour's detection
     * from the track it belonged to, and the two swapped particles */
    for (int a = 0; a < nt; a++) C[(size_t)a * n + nd + a] = widest * widest;
    for (int b = 0; b < nd; b++) C[(size_t)(nt + b) * n + b] = widest * widest;
    for (int k = 0; k < ne; k++) {
        int a = 0, b = 0;
        while (T[a] != e[E[k]].a) a++;
        while (D[b] != e[E[k]].b) b++;
        C[(size_t)a * n + b] = e[E[k]].cost;
    }
    ef_assign(C, n, n, rc, W);
    for (int a = 0; a < nt; a++)
        if (rc[a] < nd) match[D[rc[a]]] = T[a];
    return 0;
}

/* The detections first..first+nd of one frame: match[b] = open track or -1. */
static int link_frame(linker *L, size_t first, int nd, int *match)
{
    const ef_detection *det = L->det + first;
    int nt = (int)L->ntr, n = nt + nd;
    open_track *tr = L->tr.p;
    int *parent = need(&L->parent, (size_t)n, sizeof *parent);
    by_x_key *order = need(&L->order, (size_t)nd, sizeof *order);
    double *gate = need(&L->gate, (size_t)nt + 1, sizeof *gate);
    if (!parent || !order || !gate) return -1;
    for (int k = 0; k < n; k++) parent[k] = k;
    for (int b = 0; b < nd; b++) order[b] = (by_x_key){ det[b].x, b }, match[b] = -1;
    qsort(order, (size_t)nd, sizeof *order, by_x);
    size_t ne = 0;
    for (int a = 0; a < nt; a++) {
        const ef_detection *p = &L->det[tr[a].last];
        double dt = det[0].t - p->t, g = gate[a] = L->o->max_speed * dt;
        int lo = 0, hi = nd; /* first detection with x >= p->x - g */
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (order[mid].x < p->x - g) lo = mid + 1;
            else hi = mid;
        }
        for (int q = lo; q < nd && order[q].x <= p->x + g; q++) {
            int b = order[q].b;
            double dx = det[b].x - p->x, dy = det[b].y - p->y;
            if (dx * dx + dy * dy > g * g) continue;
            /* two hypotheses, the cheaper counts: the particle kept its velocity, or a contact
             * stopped it (a collision reverses velocities; the first alone then swaps the pair) */
            double ex = dx - tr[a].vx * dt, ey = dy - tr[a].vy * dt;
            double moved = fmin(ex * ex + ey * ey, dx * dx + dy * dy);
            double dth = remainder(det[b].theta - tr[a].theta - tr[a].omega * dt, M_PI);
            double dth0 = remainder(det[b].theta - tr[a].theta, M_PI);
            double turned = L->o->theta_weight * fmin(fabs(dth), fabs(dth0));
            edge *e = need(&L->edges, ne + 1, sizeof *e);
            if (!e) return -1;
            e[ne++] = (edge){ a, b, moved + turned * turned };
            int ra = find(parent, a), rb = find(parent, nt + b);
            if (ra != rb) parent[ra] = rb;
        }
    }
    const edge *e = L->edges.p;
    /* start (n + 1), E (ne), fill (n), then a group's tracks and detections (2 ne) */
    int *group = need(&L->group, 2 * (size_t)n + 1 + 3 * ne, sizeof *group);
    if (!group) return -1;
    /* group by root: counting sort of the edges by their root */
    int *start = group, *E = group + n + 1;
    memset(start, 0, ((size_t)n + 1) * sizeof *start);
    for (size_t k = 0; k < ne; k++) start[find(parent, e[k].a) + 1]++;
    for (int r = 0; r < n; r++) start[r + 1] += start[r];
    int *fill = E + ne; /* n more ints: the running positions */
    for (int r = 0; r < n; r++) fill[r] = start[r];
    for (size_t k = 0; k < ne; k++) E[fill[find(parent, e[k].a)]++] = (int)k;
    for (int r = 0; r < n; r++) {
        int ne_g = start[r + 1] - start[r];
        if (ne_g == 0) continue;
        const int *Eg = E + start[r];
        if (ne_g == 1) { match[e[Eg[0]].b] = e[Eg[0]].a; continue; } /* one candidate: it is the best */
        int *T = fill + n, *D = T + ne_g, nt_g = 0, nd_g = 0;
        for (int k = 0; k < ne_g; k++) {
            int a = e[Eg[k]].a, b = e[Eg[k]].b, seen_a = 0, seen_b = 0;
            for (int q = 0; q < nt_g; q++) seen_a |= T[q] == a;
            for (int q = 0; q < nd_g; q++) seen_b |= D[q] == b;
            if (!seen_a) T[nt_g++] = a;
            if (!seen_b) D[nd_g++] = b;
        }
        if (solve_group(L, T, nt_g, D, nd_g, Eg, ne_g, match)) return -1;
    }
    return 0;
}

long ef_track_link(const ef_detection *det, size_t n, const ef_track_opts *o, long *track, double *theta)
{
    linker L = { .det = det, .o = o };
    buf mbuf = { 0 };
    long ntracks = 0;
    int rc = 0;
    for (size_t first = 0; first < n && !rc;) {
        size_t last = first;
        while (last < n && det[last].frame == det[first].frame) last++;
        int nd = (int)(last - first);
        /* end the tracks that have missed more than `memory` frames */
        open_track *tr = L.tr.p;
        size_t keep = 0;
        for (size_t a = 0; a < L.ntr; a++)
            if (det[first].frame - det[tr[a].last].frame <= o->memory + 1) tr[keep++] = tr[a];
        L.ntr = keep;
        int *match = need(&mbuf, (size_t)nd, sizeof *match);
        if (!match || (rc = link_frame(&L, first, nd, match))) { rc = -1; break; }
        if (!(tr = need(&L.tr, L.ntr + (size_t)nd, sizeof *tr))) { rc = -1; break; }
        size_t nopen = L.ntr;
        for (int b = 0; b < nd; b++) {
            size_t k = first + (size_t)b;
            if (match[b] >= 0) {
                open_track *t = &tr[match[b]];
                const ef_detection *p = &det[t->last];
                double dt = det[k].t - p->t, pred = t->theta + t->omega * dt;
                double th = det[k].theta + M_PI * nearbyint((pred - det[k].theta) / M_PI);
                t->vx = (det[k].x - p->x) / dt, t->vy = (det[k].y - p->y) / dt;
                t->omega = (th - t->theta) / dt;
                t->theta = th, t->last = k;
                track[k] = t->id, theta[k] = th;
            } else { /* a new track, in [0, pi) */
                double th = det[k].theta - M_PI * floor(det[k].theta / M_PI);
                tr[nopen++] = (open_track){ ntracks, k, th, 0, 0, 0 };
                track[k] = ntracks++, theta[k] = th;
            }
        }
        L.ntr = nopen;
        first = last;
    }
    buf *all[] = { &L.tr, &L.edges, &L.parent, &L.order, &L.gate, &L.cost, &L.work, &L.rowcol,
                   &L.group, &mbuf };
    for (size_t k = 0; k < sizeof all / sizeof all[0]; k++) free(all[k]->p);
    return rc ? -1 : ntracks;
}
