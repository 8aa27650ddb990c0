/* ef_system — see ef_system.h.
 *
 * The force loop: Verlet lists (ef_verlet) give each pair once, under its
 * smaller index.  Pass 1, particle by particle: i evaluates its own pairs
 * and ghosts, sums its side of each and stores the partner's side in the
 * pair's slot.  Pass 2, particle by particle: i adds the stored sides of
 * the pairs it is the partner of.  Every particle's sum runs in list
 * order (ascending indices), so each pair is evaluated once, forces are
 * equal and opposite to rounding, no two threads write one number, and the
 * result is the same bits for any thread count.  Along a periodic
 * direction separations take the minimum image; positions stay unwrapped,
 * and the flow is evaluated at the wrapped point. */
#include "ef_system.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_clock.h"
#include "ef_par.h"
#include "ef_potential.h"
#include "ef_shape.h"
#include "ef_trig.h"
#include "ef_verlet.h"

/* Loops over the particles run as ranges (ef_par.h) on team(s) threads:
 * s->threads, or one below PAR_MIN particles, where a parallel region
 * costs more than it saves. */
enum { PAR_MIN = 2048 };

/* Loops that need the angles' cos and sin take them CHUNK particles at a
 * time from ef_trig_cs, into a buffer on the stack (chunk_cs). */
enum { CHUNK = 64 };

/* The energy and the contacts are summed in fixed blocks of SUM_BLOCK
 * particles, on threads, and the blocks' sums added in block order: the
 * same bits whatever the threads. */
enum { SUM_BLOCK = 4096 };

struct ef_system {
    ef_model model;  /* model.n: the model's N (the coupling's) */
    size_t n, cap;   /* particles held (all N, or a sub-domain's part), room for cap */
    const ef_flow *flow;
    const ef_domain *dom;
    double period[2]; /* x, y periods, 0 where not periodic */
    double lambda;
    ef_bp_shape shape;
    size_t nghost;
    double *ghost;   /* (x, y, theta) */
    double *gcs;     /* ghost (cos, sin) */
    ef_verlet *verlet;
    double *side;    /* 3 per listed pair: the partner's side (fx, fy, torque), 0 outside the support */
    size_t cap_side; /* pairs side can hold */
    double *energy;  /* scratch: each particle's U over its own pairs and ghosts */
    double *usum;    /* scratch: U of each block of SUM_BLOCK particles */
    size_t *csum;    /* scratch: contacts of each block (pairs, ghosts) */
    size_t *nhit;    /* scratch: each particle's contacts (2 per particle: pairs, ghosts) */
    int threads;     /* OpenMP threads of the per-particle loops */
    double *cs;      /* scratch: particle (cos, sin) */
    double *acc;     /* scratch: potential accelerations, 3 N */
    size_t contacts, wall_contacts; /* of the last force evaluation */
    long force_evals;
    double force_seconds;
    ef_system_drift_fn drift_fn; /* a drift computed elsewhere, or NULL */
    void *drift_ctx;
};

static const char *const rotation_names[] = { [EF_ROT_INERTIAL] = "inertial", [EF_ROT_JEFFERY] = "jeffery" };

const char *ef_system_rotation_name(int i)
{
    return i >= 0 && i < (int)(sizeof rotation_names / sizeof *rotation_names) ? rotation_names[i] : NULL;
}

ef_rotation ef_system_rotation(const char *name)
{
    return name && !strcmp(name, rotation_names[EF_ROT_JEFFERY]) ? EF_ROT_JEFFERY : EF_ROT_INERTIAL;
}

static const char *const coupling_names[] = { [EF_COUPLING_MEAN_FIELD] = "mean-field",
                                              [EF_COUPLING_PAIRWISE] = "pairwise" };

const char *ef_system_coupling_name(int i)
{
    return i >= 0 && i < (int)(sizeof coupling_names / sizeof *coupling_names) ? coupling_names[i] : NULL;
}

ef_coupling ef_system_coupling(const char *name)
{
    return name && !strcmp(name, coupling_names[EF_COUPLING_PAIRWISE]) ? EF_COUPLING_PAIRWISE
                                                                       : EF_COUPLING_MEAN_FIELD;
}

void ef_system_work(const ef_system *s, long *force_evals, double *force_seconds, long *list_builds)
{
    *force_evals = s->force_evals;
    *force_seconds = s->force_seconds;
    *list_builds = s->verlet->builds;
}

size_t ef_system_listed_pairs(const ef_system *s)
{
    return ef_verlet_pairs(s->verlet) + ef_verlet_ghost_pairs(s->verlet);
}

void ef_system_set_work(ef_system *s, long force_evals, double force_seconds, long list_builds)
{
    s->force_evals = force_evals;
    s->force_seconds = force_seconds;
    s->verlet->builds = list_builds;
}

/* the per-particle scratch for n particles; 0 or EF_ENOMEM (what was there
 * stays valid).  A part created empty (ef_system_create_part with n = 0)
 * gets it at its first force, drift or contact count: ef_decomp's stepper
 * system, which only steers its particles, never does. */
static int reserve(ef_system *s, size_t n)
{
    if (n <= s->cap && s->cs) return 0;
    double *cs = realloc(s->cs, (2 * n + 1) * sizeof *cs);
    if (cs) s->cs = cs;
    double *acc = realloc(s->acc, (3 * n + 1) * sizeof *acc);
    if (acc) s->acc = acc;
    double *energy = realloc(s->energy, (n + 1) * sizeof *energy);
    if (energy) s->energy = energy;
    size_t *nhit = realloc(s->nhit, (2 * n + 1) * sizeof *nhit);
    if (nhit) s->nhit = nhit;
    const size_t nb = n / SUM_BLOCK + 1;
    double *usum = realloc(s->usum, nb * sizeof *usum);
    if (usum) s->usum = usum;
    size_t *csum = realloc(s->csum, 2 * nb * sizeof *csum);
    if (csum) s->csum = csum;
    if (!cs || !acc || !energy || !nhit || !usum || !csum) return EF_ENOMEM;
    s->cap = n;
    return 0;
}

ef_system *ef_system_create(const ef_model *model, const ef_flow *flow,
                            const ef_domain *dom, ef_err *err)
{
    return ef_system_create_part(model, model->n, flow, dom, err);
}

ef_system *ef_system_create_part(const ef_model *model, size_t n, const ef_flow *flow, const ef_domain *dom,
                                 ef_err *err)
{
    ef_system *s = calloc(1, sizeof *s);
    if (!s) goto nomem;
    s->model = *model;
    s->flow = flow;
    s->dom = dom;
    s->lambda = ef_shape_lambda(model->l, model->d);
    s->shape = ef_bp_shape_make(model->l, model->d);
    s->n = n;

    double box[4];
    int bounded = ef_domain_bounds(dom, box);
    ef_domain_periods(dom, s->period);
    if (ef_domain_check_periods(dom, ef_bp_cutoff(model->l), model->l, err)) {
        ef_system_free(s);
        return NULL;
    }
    s->nghost = ef_domain_ghosts(dom, ef_domain_ghost_spacing(model->l), NULL);
    s->ghost = malloc((3 * s->nghost + 1) * sizeof *s->ghost);
    s->gcs = malloc((2 * s->nghost + 1) * sizeof *s->gcs);
    s->threads = 1;
    if (!s->ghost || !s->gcs || (n && reserve(s, n))) goto nomem;
    ef_domain_ghosts(dom, ef_domain_ghost_spacing(model->l), s->ghost);
    for (size_t g = 0; g < s->nghost; g++) {
        s->gcs[2 * g] = cos(s->ghost[3 * g + 2]);
        s->gcs[2 * g + 1] = sin(s->ghost[3 * g + 2]);
    }
    s->verlet = ef_verlet_create(n, s->ghost, s->nghost, ef_bp_cutoff(model->l), bounded ? box : NULL,
                                 s->period, err);
    if (!s->verlet) {
        ef_system_free(s);
        return NULL;
    }
    return s;
nomem:
    ef_system_free(s);
    ef_err_set(err, EF_ENOMEM, "out of memory for %zu particles", n);
    return NULL;
}

void ef_system_free(ef_system *s)
{
    if (!s) return;
    ef_verlet_free(s->verlet);
    free(s->side);
    free(s->energy);
    free(s->usum);
    free(s->csum);
    free(s->nhit);
    free(s->ghost);
    free(s->gcs);
    free(s->cs);
    free(s->acc);
    free(s);
}

static int team(const ef_system *s) { return s->n >= PAR_MIN ? s->threads : 1; }

int ef_system_set_count(ef_system *s, size_t n)
{
    if ((s->cs && reserve(s, n)) || ef_verlet_set_count(s->verlet, n)) return EF_ENOMEM;
    s->n = n;
    return 0;
}

int ef_system_prepare(ef_system *s)
{
    return reserve(s, s->n) || ef_verlet_prepare(s->verlet) ? EF_ENOMEM : 0;
}

size_t ef_system_count(const ef_system *s) { return s->n; }

void ef_system_reach(const ef_system *s, double *reach, double *skin)
{
    *reach = s->verlet->reach;
    *skin = s->verlet->skin;
}

void ef_system_set_threads(ef_system *s, int threads) { s->threads = threads > 0 ? threads : 1; }
int ef_system_threads(const ef_system *s) { return s->threads; }

const ef_model *ef_system_model(const ef_system *s) { return &s->model; }
const ef_flow *ef_system_flow(const ef_system *s) { return s->flow; }
const ef_domain *ef_system_domain(const ef_system *s) { return s->dom; }
size_t ef_system_size(const ef_system *s) { return EF_NSTATE * s->n; }

size_t ef_system_ghosts(const ef_system *s, const double **ghosts)
{
    *ghosts = s->ghost;
    return s->nghost;
}

/* s->cs = (cos theta_i, sin theta_i), used by the pair loop and the drift */
static void orientations_range(ef_system *s, const double *y, int k, size_t i0, size_t i1)
{
    (void)k;
    if (i1 > i0) ef_trig_cs(y + EF_NSTATE * i0 + 4, EF_NSTATE, i1 - i0, s->cs + 2 * i0);
}

/* 0, or EF_ENOMEM if the scratch could not be allocated */
static int orientations(ef_system *s, const double *y)
{
    if (reserve(s, s->n)) return EF_ENOMEM;
    EF_PAR_RANGES(team(s), s->n, orientations_range, s, y);
    return 0;
}

/* cs[2 (i - c0)], cs[2 (i - c0) + 1] = cos, sin of theta_i for the chunk
 * [c0, c1) of [c0, i1) that CHUNK allows; returns c1 */
static size_t chunk_cs(const double *y, size_t c0, size_t i1, double cs[2 * CHUNK])
{
    const size_t c1 = i1 - c0 < CHUNK ? i1 : c0 + CHUNK;
    ef_trig_cs(y + EF_NSTATE * c0 + 4, EF_NSTATE, c1 - c0, cs);
    return c1;
}

/* the flow at particle p's position, wrapped into the periodic cell */
static void flow_at(const ef_system *s, const double *p, ef_flow_sample *f)
{
    double x = p[0], y = p[1];
    if (s->period[0] > 0 || s->period[1] > 0) ef_domain_wrap(s->dom, &x, &y, NULL);
    ef_flow_eval(s->flow, x, y, f);
}

/* Pass 1 of the force loop over particles [i0, i1): each one's own pairs
 * (j > i) and ghosts, its side summed, the partner's side stored (zeros
 * outside the support, so that pass 2 adds without a test). */
static void own_pairs(ef_system *s, const double *y, double *acc, int part, size_t i0, size_t i1)
{
    (void)part;
    const ef_verlet *v = s->verlet;
    const double eps = s->model.eps0, epsw = s->model.eps0 * s->model.wall_factor;
    const double Lx = s->period[0], Ly = s->period[1];
    const double *cs = s->cs;
    double *side = s->side;
    for (size_t i = i0; i < i1; i++) {
        const double xi = y[EF_NSTATE * i], yi = y[EF_NSTATE * i + 1], ci = cs[2 * i], si = cs[2 * i + 1];
        double ax = 0, ay = 0, at = 0, U = 0;
        size_t pairs = 0, walls = 0;
        ef_pair p;
        for (size_t k = v->start[i]; k < v->start[i + 1]; k++) {
            const size_t j = v->pj[k];
            if (!ef_bp_pair(&s->shape, eps, ef_domain_min_image(y[EF_NSTATE * j] - xi, Lx),
                            ef_domain_min_image(y[EF_NSTATE * j + 1] - yi, Ly), ci, si, cs[2 * j], cs[2 * j + 1],
                            &p)) {
                side[3 * k] = side[3 * k + 1] = side[3 * k + 2] = 0;
                continue;
            }
            ax += p.fx, ay += p.fy, at += p.ti, U += p.U;
            side[3 * k] = -p.fx, side[3 * k + 1] = -p.fy, side[3 * k + 2] = p.tj;
            pairs++;
        }
        for (size_t k = v->gstart[i]; k < v->gstart[i + 1]; k++) {
            const size_t g = v->gk[k];
            if (!ef_bp_pair(&s->shape, epsw, ef_domain_min_image(s->ghost[3 * g] - xi, Lx),
                            ef_domain_min_image(s->ghost[3 * g + 1] - yi, Ly), ci, si, s->gcs[2 * g],
                            s->gcs[2 * g + 1], &p))
                continue;
            ax += p.fx, ay += p.fy, at += p.ti, U += p.U;
            walls++;
        }
        acc[3 * i] = ax, acc[3 * i + 1] = ay, acc[3 * i + 2] = at;
        s->energy[i] = U;
        s->nhit[2 * i] = pairs, s->nhit[2 * i + 1] = walls;
    }
}

/* Pass 2: the partner's side of every pair (i', i), i' < i, and the sums
 * made accelerations: force times fm = 1 / (m Nc), torque times fi. */
static void partner_sides(ef_system *s, double *acc, double fm, double fi, int part, size_t i0, size_t i1)
{
    (void)part;
    const ef_verlet *v = s->verlet;
    const double *side = s->side;
    for (size_t i = i0; i < i1; i++) {
        double ax = acc[3 * i], ay = acc[3 * i + 1], at = acc[3 * i + 2];
        for (size_t r = v->rstart[i]; r < v->rstart[i + 1]; r++) {
            const double *e = side + 3 * v->rk[r];
            ax += e[0], ay += e[1], at += e[2];
        }
        acc[3 * i] = ax * fm, acc[3 * i + 1] = ay * fm, acc[3 * i + 2] = at * fi;
    }
}

/* The energy and the contacts of blocks [b0, b1) of SUM_BLOCK particles
 * into s->usum, s->csum */
static void block_sums(ef_system *s, int part, size_t b0, size_t b1)
{
    (void)part;
    for (size_t b = b0; b < b1; b++) {
        const size_t i1 = (b + 1) * SUM_BLOCK < s->n ? (b + 1) * SUM_BLOCK : s->n;
        double U = 0;
        size_t c = 0, w = 0;
        for (size_t i = b * SUM_BLOCK; i < i1; i++) U += s->energy[i], c += s->nhit[2 * i], w += s->nhit[2 * i + 1];
        s->usum[b] = U, s->csum[2 * b] = c, s->csum[2 * b + 1] = w;
    }
}

/* Out of memory for the lists: NaN forces and energy, never stale or
 * partial ones, so the next check of the state fails the run. */
static double no_forces(const ef_system *s, double *acc)
{
    for (size_t k = 0; k < 3 * s->n; k++) acc[k] = NAN;
    return NAN;
}

/* Accelerations (forces and torques times fm, fi) into acc; returns
 * sum_{i<j} U_ij + sum U_ig (NaN, and NaN forces, if the lists could not
 * grow).  Needs s->cs current for y. */
static double pair_sums(ef_system *s, const double *y, double *acc, double fm, double fi)
{
    const size_t n = s->n;
    ef_verlet *v = s->verlet;
    if (ef_verlet_update(v, y, EF_NSTATE, team(s)) < 0) return no_forces(s, acc);
    const size_t np = ef_verlet_pairs(v);
    if (np > s->cap_side) {
        size_t cap = np + np / 4 + 16;
        double *side = realloc(s->side, 3 * cap * sizeof *side);
        if (side) s->side = side;
        if (!side) return no_forces(s, acc);
        s->cap_side = cap;
    }
    EF_PAR_RANGES(team(s), n, own_pairs, s, y, acc);
    EF_PAR_RANGES(team(s), n, partner_sides, s, acc, fm, fi);
    const size_t nb = (n + SUM_BLOCK - 1) / SUM_BLOCK;
    EF_PAR_RANGES(nb > 1 ? team(s) : 1, nb, block_sums, s);
    double U = 0;
    size_t contacts = 0, wall_contacts = 0;
    for (size_t b = 0; b < nb; b++) U += s->usum[b], contacts += s->csum[2 * b], wall_contacts += s->csum[2 * b + 1];
    s->contacts = contacts;
    s->wall_contacts = wall_contacts;
    return U;
}

double ef_system_forces(ef_system *s, const double *y, double *acc)
{
    const size_t n = s->n;
    double t0 = ef_clock_s();
    double U = 0.0;
    if (orientations(s, y)) return no_forces(s, acc);
    const double nc = ef_model_coupling_n(&s->model);
    const double fm = 1.0 / (s->model.m * nc), fi = 1.0 / (s->model.I * nc);
    if (s->model.eps0 > 0 && (s->n > 1 || (s->nghost && s->model.wall_factor > 0)))
        U = pair_sums(s, y, acc, fm, fi);
    else
        memset(acc, 0, 3 * n * sizeof *acc); /* no interaction at all */
    s->force_evals++;
    s->force_seconds += ef_clock_s() - t0;
    return U / nc;
}

/* the drift of particles [i0, i1); acc: the potential accelerations or NULL */
static void drift_range(const ef_system *s, const double *y, double *ydot, const double *acc, double dA,
                        double dB, int part, size_t i0, size_t i1)
{
    (void)part;
    const ef_model *m = &s->model;
    for (size_t i = i0; i < i1; i++) {
        const double *p = y + EF_NSTATE * i;
        double *dp = ydot + EF_NSTATE * i;
        ef_flow_sample f;
        flow_at(s, p, &f);
        double g = ef_flow_jeffery_rate(&f, s->lambda, s->cs[2 * i], s->cs[2 * i + 1]);
        dp[0] = p[2];
        dp[1] = p[3];
        dp[2] = m->gamma * (f.u[0] - p[2]) - dA * p[2];
        dp[3] = m->gamma * (f.u[1] - p[3]) - dA * p[3];
        if (m->rotation == EF_ROT_JEFFERY) {
            dp[4] = g;
            dp[5] = 0.0;
        } else {
            dp[4] = p[5];
            dp[5] = m->gammabar * (g - p[5]) - dB * p[5];
        }
        if (acc) {
            dp[2] += acc[3 * i];
            dp[3] += acc[3 * i + 1];
            if (m->rotation != EF_ROT_JEFFERY) dp[5] += acc[3 * i + 2];
        }
    }
}

void ef_system_set_drift(ef_system *s, ef_system_drift_fn fn, void *ctx)
{
    s->drift_fn = fn;
    s->drift_ctx = ctx;
}

int ef_system_drift(ef_system *s, const double *y, double *ydot, unsigned flags)
{
    if (s->drift_fn) return s->drift_fn(s->drift_ctx, y, ydot, flags);
    double dA = 0.0, dB = 0.0;
    if (flags & EF_DRIFT_OU_DAMPING) ef_system_damping(s, &dA, &dB);
    const double *acc = NULL;
    if (reserve(s, s->n)) return EF_ENOMEM;
    if (!(flags & EF_DRIFT_NO_FORCES)) {
        ef_system_forces(s, y, s->acc); /* also fills s->cs */
        acc = s->acc;
    } else {
        orientations(s, y);
    }
    EF_PAR_RANGES(team(s), s->n, drift_range, s, y, ydot, acc, dA, dB);
    return 0;
}

void ef_system_damping(const ef_system *s, double *kA, double *kB)
{
    *kA = 0.5 * s->model.A * s->model.A;
    *kB = 0.5 * s->model.B * s->model.B;
}

void ef_system_relaxation(const ef_system *s, double *kappa, double *kappa_r)
{
    double kA, kB;
    ef_system_damping(s, &kA, &kB);
    *kappa = s->model.gamma + kA;
    *kappa_r = s->model.gammabar + kB;
}

static void targets_range(const ef_system *s, const double *y, double *target, double kap, double kr, int part,
                          size_t i0, size_t i1)
{
    (void)part;
    const ef_model *m = &s->model;
    double cs[2 * CHUNK];
    for (size_t c0 = i0; c0 < i1; c0 += CHUNK) {
        const size_t c1 = chunk_cs(y, c0, i1, cs);
        for (size_t i = c0; i < c1; i++) {
            const double *p = y + EF_NSTATE * i, *e = cs + 2 * (i - c0);
            double *q = target + 3 * i;
            ef_flow_sample f;
            flow_at(s, p, &f);
            q[0] = kap > 0 ? m->gamma * f.u[0] / kap : 0;
            q[1] = kap > 0 ? m->gamma * f.u[1] / kap : 0;
            q[2] = kr > 0 ? m->gammabar * ef_flow_jeffery_rate(&f, s->lambda, e[0], e[1]) / kr : 0;
        }
    }
}

void ef_system_targets(const ef_system *s, const double *y, double *target)
{
    double kap, kr;
    ef_system_relaxation(s, &kap, &kr);
    EF_PAR_RANGES(team(s), s->n, targets_range, s, y, target, kap, kr);
}

double ef_system_energy(ef_system *s, const double *y)
{
    const ef_model *m = &s->model;
    double K = 0.0;
    for (size_t i = 0; i < s->n; i++) {
        const double *p = y + EF_NSTATE * i;
        K += 0.5 * m->m * (p[2] * p[2] + p[3] * p[3]) + 0.5 * m->I * p[5] * p[5];
    }
    if (reserve(s, s->n)) return NAN;
    return K + ef_system_forces(s, y, s->acc);
}

void ef_system_momentum(const ef_system *s, const double *y, double p[2], double *L)
{
    const ef_model *m = &s->model;
    double px = 0.0, py = 0.0, l = 0.0;
    for (size_t i = 0; i < s->n; i++) {
        const double *q = y + EF_NSTATE * i;
        px += m->m * q[2];
        py += m->m * q[3];
        l += m->m * (q[0] * q[3] - q[1] * q[2]) + m->I * q[5];
    }
    p[0] = px, p[1] = py;
    *L = l;
}

static void jeffery_range(const ef_system *s, const double *y, double *omega, int part, size_t i0, size_t i1)
{
    (void)part;
    double cs[2 * CHUNK];
    for (size_t c0 = i0; c0 < i1; c0 += CHUNK) {
        const size_t c1 = chunk_cs(y, c0, i1, cs);
        for (size_t i = c0; i < c1; i++) {
            ef_flow_sample f;
            flow_at(s, y + EF_NSTATE * i, &f);
            omega[i] = ef_flow_jeffery_rate(&f, s->lambda, cs[2 * (i - c0)], cs[2 * (i - c0) + 1]);
        }
    }
}

void ef_system_omega_jeffery(const ef_system *s, const double *y, double *omega)
{
    EF_PAR_RANGES(team(s), s->n, jeffery_range, s, y, omega);
}

/* the largest speed of particles [i0, i1) into vmax[part] */
static void speed_range(const ef_system *s, const double *y, double *vmax, int part, size_t i0, size_t i1)
{
    const int jeffery = s->model.rotation == EF_ROT_JEFFERY;
    double best = 0.0, cs[2 * CHUNK];
    for (size_t c0 = i0; c0 < i1; c0 += CHUNK) {
        const size_t c1 = chunk_cs(y, c0, i1, cs); /* (used under jeffery only; once an output interval) */
        for (size_t i = c0; i < c1; i++) {
            const double *p = y + EF_NSTATE * i;
            ef_flow_sample f;
            flow_at(s, p, &f);
            double om = jeffery ? ef_flow_jeffery_rate(&f, s->lambda, cs[2 * (i - c0)], cs[2 * (i - c0) + 1]) : p[5];
            double v = hypot(p[2], p[3]) + hypot(f.u[0], f.u[1]) + fabs(om) * 0.5 * s->model.l;
            if (v > best) best = v;
        }
    }
    vmax[part] = best;
}

double ef_system_speed_scale(const ef_system *s, const double *y)
{
    double part[EF_PAR_MAX] = { 0 }, vmax = 0.0;
    EF_PAR_RANGES(team(s), s->n, speed_range, s, y, part);
    for (int k = 0; k < EF_PAR_MAX; k++) vmax = fmax(vmax, part[k]); /* a maximum: exact in any order */
    return vmax;
}

/* the first particle of [i0, i1) outside the domain, or -1, into first[part] */
static void outside_range(const ef_system *s, const double *y, long *first, int part, size_t i0, size_t i1)
{
    const long k = i1 > i0 ? ef_domain_first_outside(s->dom, y + EF_NSTATE * i0, EF_NSTATE, i1 - i0) : -1;
    first[part] = k < 0 ? -1 : (long)i0 + k;
}

long ef_system_first_outside(const ef_system *s, const double *y)
{
    long first[EF_PAR_MAX];
    const int nt = team(s);
    EF_PAR_RANGES(nt, s->n, outside_range, s, y, first);
    for (int k = 0; k < (nt > 1 ? nt : 1) && k < EF_PAR_MAX; k++) /* ranges in order: the smallest index */
        if (first[k] >= 0) return first[k];
    return -1;
}

int ef_system_check_inside(const ef_system *s, const double *y, double t, const char *when, ef_err *err)
{
    long i = ef_system_first_outside(s, y);
    return i < 0 ? 0 : ef_system_outside_error(i, y + EF_NSTATE * i, t, when, err);
}

int ef_system_outside_error(long i, const double *p, double t, const char *when, ef_err *err)
{
    return ef_err_set(err, EF_EDOMAIN,
                      "particle %ld left the fluid domain at t = %.6g s%s: position (%.6g, %.6g) cm, "
                      "velocity (%.4g, %.4g) cm/s", i, t, when, p[0], p[1], p[2], p[3]);
}

size_t ef_system_contacts(ef_system *s, const double *y, size_t *wall_contacts)
{
    if (orientations(s, y)) s->contacts = s->wall_contacts = 0; /* no scratch: none counted */
    else pair_sums(s, y, s->acc, 1.0, 1.0);
    if (wall_contacts) *wall_contacts = s->wall_contacts;
    return s->contacts;
}

void ef_system_contacts_of(const ef_system *s, const size_t *idx, size_t m, size_t *pairs, size_t *walls)
{
    size_t p = 0, w = 0;
    for (size_t k = 0; k < m; k++) p += s->nhit[2 * idx[k]], w += s->nhit[2 * idx[k] + 1];
    *pairs = p, *walls = w;
}

/* ---- the stiffest contact ------------------------------------------------------ */

/* -d acc[k] / d y[c] of particle 0 at y (central difference of the analytic
 * force, step 1e-7 of the length: relative error about 1e-9) */
static double curvature(ef_system *s, double *y, double *acc, int c, int k)
{
    const double h = 1e-7 * s->model.l, y0 = y[c];
    y[c] = y0 + h;
    ef_system_forces(s, y, acc);
    double ap = acc[k];
    y[c] = y0 - h;
    ef_system_forces(s, y, acc);
    double am = acc[k];
    y[c] = y0;
    return -(ap - am) / (2 * h);
}

double ef_system_stiffest_contact(const ef_model *m, const char **which, ef_err *err)
{
    enum { DEPTHS = 400 };
    /* the contacts are measured in mean-field systems of one and two
     * particles and then divided by the case's own Nc */
    const double l = m->l, d = m->d, N = ef_model_coupling_n(m);
    const ef_flow_def fd = { .kind = "uniform" };
    ef_flow *flow = ef_flow_create(&fd, err);
    /* a wall along y = 0 long enough that its ends are far: 40 particle lengths */
    const ef_domain_def wall = { "box", 0, 40 * l, 0, 20 * l }, none = { .kind = "none" };
    ef_domain *dw = flow ? ef_domain_create(&wall, err) : NULL, *dn = dw ? ef_domain_create(&none, err) : NULL;
    ef_model one = *m, two = *m;
    one.n = 1, two.n = 2;
    one.coupling = two.coupling = EF_COUPLING_MEAN_FIELD;
    ef_system *s1 = dn ? ef_system_create(&one, flow, dw, err) : NULL;
    ef_system *s2 = s1 ? ef_system_create(&two, flow, dn, err) : NULL;
    double best = 0;
    *which = "none (no interaction)";
    if (s2 && m->eps0 > 0) {
        double y[12] = { 0 }, acc[6];
        const double *g;
        size_t ng = ef_system_ghosts(s1, &g);
        /* above a ghost in the middle of the bottom wall: x is held there */
        size_t mid = 0;
        for (size_t k = 0; k < ng; k++)
            if (g[3 * k + 1] == 0 && fabs(g[3 * k] - 20 * l) < fabs(g[3 * mid] - 20 * l)) mid = k;
        /* parallel contacts reach q = 1 at sqrt(2) d across, sqrt(2) l along */
        for (int k = 1; k < DEPTHS && m->wall_factor > 0; k++) {
            y[0] = g[3 * mid], y[1] = sqrt(2.0) * d * k / DEPTHS, y[4] = 0;
            const double across = curvature(s1, y, acc, 1, 1) / N, turn = curvature(s1, y, acc, 4, 2) / N;
            if (across > best) best = across, *which = "a particle against a wall";
            if (turn > best) best = turn, *which = "a particle turning against a wall";
        }
        for (int k = 1; k < DEPTHS; k++) {
            const double t = (double)k / DEPTHS;
            /* two particles of n = 2 feel F / (2 m); the case's, F / (m Nc) */
            y[0] = 0, y[1] = 0, y[4] = 0, y[6] = 0, y[7] = sqrt(2.0) * d * t, y[10] = 0;
            const double side = 2 * curvature(s2, y, acc, 1, 1) * 2 / N;
            y[7] = 0, y[6] = sqrt(2.0) * l * t;
            const double end = 2 * curvature(s2, y, acc, 0, 0) * 2 / N;
            if (side > best) best = side, *which = "two particles side by side";
            if (end > best) best = end, *which = "two particles end to end";
        }
    }
    int failed = !s2;
    ef_system_free(s2);
    ef_system_free(s1);
    ef_domain_free(dn);
    ef_domain_free(dw);
    ef_flow_free(flow);
    return failed ? NAN : sqrt(best);
}
