/* ef_stoch — stochastic integrators at a fixed step h (docs/stochastic.md).
 *
 * The SDE of MODEL.md splits into the deterministic drift D (every term but
 * the noise and its damping) and the Ornstein-Uhlenbeck part
 *   O:  dv = -(A^2/2) v dt + A dW,   domega = -(B^2/2) omega dt + B dW,
 * which is solved exactly:  v(h) = v e^{-kh} + A sqrt((1 - e^{-2kh})/(2k)) xi,
 * k = A^2/2, and the k -> 0 limit A sqrt(h) xi.
 *   lie     D(h) then O(h)                    (weak order 1)
 *   strang  O(h/2) D(h) O(h/2)                (weak order 2 for smooth drift)
 *   baoab   B A O A B with one force evaluation a step: B = potential kick
 *           (h/2), A = drift of r and theta (h/2), O = the exact OU step of
 *           each velocity with r and theta frozen, drag included:
 *           dv = -kappa (v - gamma u(r)/kappa) dt + A dW, kappa = gamma + A^2/2
 *   em      Euler-Maruyama on the full drift: the reference scheme.
 * D is integrated by ARKODE ERKStep with the case's table at one step h;
 * after each O the ERKStep state is reset (ERKStepReset), since O changed y
 * behind its back: the invariant is that ERKStep's y equals ours at the
 * start of every D.
 *
 * Randomness: particle i draws from its own stream (ef_rng, from the seed
 * and i), in a fixed order per step (A: 2 normals if A > 0, B: 1 if B > 0),
 * so results do not depend on loop order or thread count.  The loops over
 * the particles run on the system's threads (ef_system_set_threads); a
 * caller's own noise (ef_solver_noise) may keep shared state, so loops
 * that draw from it run on one. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>
#include <gsl/gsl_randist.h>

#include "ef_par.h"
#include "ef_rng.h"
#include "ef_solver.h"
#include "ef_stoch.h"
#include "ef_sun.h"

typedef ef_stoch stoch;
typedef ef_stoch_scheme scheme;

enum { PAR_MIN = 2048 }; /* fewer particles: one thread (bench/scale.md: at 1000, two were slower) */

/* The default noise: particle i's own stream. */
static double stream_dW(void *ctx, size_t i, int c, double t, double tau)
{
    stoch *s = ctx;
    (void)c, (void)t;
    return sqrt(tau) * gsl_ran_gaussian_ziggurat(s->rng[i], 1.0);
}

/* threads for a loop over the particles; noisy: it draws noise */
static int team(const stoch *s, int noisy)
{
    if (s->n < PAR_MIN || (noisy && s->noise.dW != stream_dW)) return 1;
    return ef_system_threads(s->sys);
}

/* A standard normal for particle i, component c, over [t, t + tau]: the
 * default stream's as drawn (not multiplied by sqrt(tau) and divided back),
 * a caller's noise as dW / sqrt(tau). */
static double xi(stoch *s, size_t i, int c, double t, double tau)
{
    if (s->noise.dW == stream_dW) return gsl_ran_gaussian_ziggurat(s->rng[i], 1.0);
    return s->noise.dW(s->noise.ctx, i, c, t, tau) / sqrt(tau);
}

/* sqrt((1 - e^{-2kh})/(2k)), the OU noise scale; -> sqrt(h) as k -> 0 */
static double ou_scale(double k, double h)
{
    return k > 0 ? sqrt(-expm1(-2.0 * k * h) / (2.0 * k)) : sqrt(h);
}

/* O(tau) from time t over particles [i0, i1): v e^{-k tau} + scale xi */
static void ou_range(stoch *s, double t, double tau, double eA, double eB, double sA, double sB, int part,
                     size_t i0, size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) {
        double *p = s->y + EF_NSTATE * i;
        if (s->m->A > 0) {
            p[2] = p[2] * eA + sA * xi(s, i, 0, t, tau);
            p[3] = p[3] * eA + sA * xi(s, i, 1, t, tau);
        }
        if (s->m->B > 0) p[5] = p[5] * eB + sB * xi(s, i, 2, t, tau);
    }
}

/* O(tau) from time t: the exact OU step of every v and omega. */
static void ou_step(stoch *s, double t, double tau)
{
    double kA, kB;
    ef_system_damping(s->sys, &kA, &kB);
    const double eA = exp(-kA * tau), eB = exp(-kB * tau);
    const double sA = s->m->A * ou_scale(kA, tau), sB = s->m->B * ou_scale(kB, tau);
    EF_PAR_RANGES(team(s, 1), s->n, ou_range, s, t, tau, eA, eB, sA, sB);
}

/* D(h) with ERKStep from s->t; leaves the result in s->y. */
static int drift_step(stoch *s, double tout, ef_err *err)
{
    sunrealtype tret;
    memcpy(N_VGetArrayPointer(s->sun.y), s->y, EF_NSTATE * s->n * sizeof *s->y);
    ERKStepReset(s->erk, s->t, s->sun.y);
    ERKStepSetStopTime(s->erk, tout);
    int flag = ERKStepEvolve(s->erk, tout, s->sun.y, &tret, ARK_NORMAL);
    if (flag < 0)
        return ef_err_set(err, EF_ESOLVER, "ERKStep (drift of the splitting) failed at t = %g: %s",
                          s->t, s->sun.last_msg);
    ef_sun_get(&s->sun, s->y);
    return 0;
}

/* Euler-Maruyama's noise over particles [i0, i1) */
static void em_noise_range(stoch *s, int part, size_t i0, size_t i1)
{
    (void)part;
    const ef_model *m = s->m;
    for (size_t i = i0; i < i1; i++) {
        double *p = s->y + EF_NSTATE * i;
        if (m->A > 0) {
            p[2] += m->A * s->noise.dW(s->noise.ctx, i, 0, s->t, s->h);
            p[3] += m->A * s->noise.dW(s->noise.ctx, i, 1, s->t, s->h);
        }
        if (m->B > 0) p[5] += m->B * s->noise.dW(s->noise.ctx, i, 2, s->t, s->h);
    }
}

static void em_step(stoch *s)
{
    ef_system_drift(s->sys, s->y, s->f, EF_DRIFT_OU_DAMPING);
    s->rhs_evals++;
    for (size_t k = 0; k < EF_NSTATE * s->n; k++) s->y[k] += s->h * s->f[k];
    EF_PAR_RANGES(team(s, 1), s->n, em_noise_range, s);
}

/* One particle's pieces of baoab.  Each pass over the particles does as
 * many of them as it can (a pass costs about as much as its arithmetic),
 * in the scheme's order, so the bits are those of one piece a pass. */

/* A(tau): r += tau v; theta += tau omega (jeffery: tau g, in s->f) */
static inline void drift_one(stoch *s, size_t i, double tau, int jeffery)
{
    double *p = s->y + EF_NSTATE * i;
    p[0] += tau * p[2];
    p[1] += tau * p[3];
    p[4] += tau * (jeffery ? s->f[i] : p[5]);
}

/* B(tau): the potential kick */
static inline void kick_one(stoch *s, size_t i, double tau, int jeffery)
{
    double *p = s->y + EF_NSTATE * i;
    p[2] += tau * s->acc[3 * i];
    p[3] += tau * s->acc[3 * i + 1];
    if (!jeffery) p[5] += tau * s->acc[3 * i + 2];
}

/* O(h): toward the targets in s->f, e = e^{-kappa h}, er = e^{-kappa_r h},
 * sA, sB the noise scales */
static inline void ou_one(stoch *s, size_t i, double e, double er, double sA, double sB, int jeffery)
{
    const ef_model *m = s->m;
    double *p = s->y + EF_NSTATE * i;
    const double *q = s->f + 3 * i;
    p[2] = q[0] + (p[2] - q[0]) * e;
    p[3] = q[1] + (p[3] - q[1]) * e;
    if (m->A > 0) {
        p[2] += sA * xi(s, i, 0, s->t, s->h);
        p[3] += sA * xi(s, i, 1, s->t, s->h);
    }
    if (jeffery) return;
    p[5] = q[2] + (p[5] - q[2]) * er;
    if (m->B > 0) p[5] += sB * xi(s, i, 2, s->t, s->h);
}

static void drift_range(stoch *s, double tau, int jeffery, int part, size_t i0, size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) drift_one(s, i, tau, jeffery);
}

static void kick_range(stoch *s, double tau, int jeffery, int part, size_t i0, size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) kick_one(s, i, tau, jeffery);
}

/* B(tau) A(tau) */
static void kick_drift_range(stoch *s, double tau, int jeffery, int part, size_t i0, size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) kick_one(s, i, tau, jeffery), drift_one(s, i, tau, jeffery);
}

static void baoab_ou_range(stoch *s, double e, double er, double sA, double sB, int jeffery, int part, size_t i0,
                           size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) ou_one(s, i, e, er, sA, sB, jeffery);
}

/* O(h) A(tau), inertial rotation only (under jeffery s->f holds the
 * targets, not the drift's g) */
static void ou_drift_range(stoch *s, double e, double er, double sA, double sB, double tau, int part, size_t i0,
                           size_t i1)
{
    (void)part;
    for (size_t i = i0; i < i1; i++) ou_one(s, i, e, er, sA, sB, 0), drift_one(s, i, tau, 0);
}

/* B(tau) A(tau) over all particles (jeffery: g(theta, r) first, into s->f) */
static void baoab_kick_drift(stoch *s, double tau)
{
    const int jeffery = s->m->rotation == EF_ROT_JEFFERY;
    if (jeffery) ef_system_omega_jeffery(s->sys, s->y, s->f);
    EF_PAR_RANGES(team(s, 0), s->n, kick_drift_range, s, tau, jeffery);
}

/* O(h) A(tau): O is the exact OU step of each velocity towards its target
 * (ef_system_targets: drag, Jeffery's relaxation and the noise's damping),
 * with r and theta frozen; only the OU algebra is here. */
static void baoab_ou_drift(stoch *s, double tau)
{
    const ef_model *m = s->m;
    const int jeffery = m->rotation == EF_ROT_JEFFERY;
    double kap, kr;
    ef_system_relaxation(s->sys, &kap, &kr);
    const double e = exp(-kap * s->h), er = exp(-kr * s->h);
    const double sA = m->A * ou_scale(kap, s->h), sB = m->B * ou_scale(kr, s->h);
    ef_system_targets(s->sys, s->y, s->f);
    if (!jeffery) {
        EF_PAR_RANGES(team(s, 1), s->n, ou_drift_range, s, e, er, sA, sB, tau);
        return;
    }
    EF_PAR_RANGES(team(s, 1), s->n, baoab_ou_range, s, e, er, sA, sB, 1);
    ef_system_omega_jeffery(s->sys, s->y, s->f);
    EF_PAR_RANGES(team(s, 0), s->n, drift_range, s, tau, 1);
}

/* the potential accelerations at s->y into s->acc: the whole model's, or a part's through its hook */
static int forces(stoch *s, ef_err *err)
{
    s->force_evals++;
    if (s->part) return s->part->forces(s->part->ctx, s, err);
    ef_system_forces(s->sys, s->y, s->acc);
    return 0;
}

static int baoab_step(stoch *s, ef_err *err)
{
    const double hh = 0.5 * s->h;
    if (!s->acc_ok) {
        int rc = forces(s, err);
        if (rc) return rc;
    }
    baoab_kick_drift(s, hh);
    baoab_ou_drift(s, hh);
    s->acc_ok = 0;
    int rc = forces(s, err); /* reused by the next step's first kick */
    if (rc) return rc;
    s->acc_ok = 1;
    EF_PAR_RANGES(team(s, 0), s->n, kick_range, s, hh, s->m->rotation == EF_ROT_JEFFERY);
    return 0;
}

static int one_step(stoch *s, ef_err *err)
{
    double tnext = s->t0 + (double)(s->nstep + 1) * s->h;
    int rc = 0;
    switch (s->kind) {
    case S_LIE:
        rc = drift_step(s, tnext, err);
        ou_step(s, s->t, s->h);
        break;
    case S_STRANG:
        ou_step(s, s->t, 0.5 * s->h);
        rc = drift_step(s, tnext, err);
        ou_step(s, s->t + 0.5 * s->h, 0.5 * s->h);
        break;
    case S_BAOAB: rc = baoab_step(s, err); break;
    case S_EM: em_step(s); break;
    }
    s->nstep++;
    s->t = tnext;
    return rc;
}

/* The first particle outside the domain (its model index, its state into
 * p), or -1: in this part, or (a part) in any. */
static long first_outside(stoch *s, double *p)
{
    if (s->part) return s->part->outside(s->part->ctx, s, p);
    long i = ef_system_first_outside(s->sys, s->y);
    if (i >= 0) memcpy(p, s->y + EF_NSTATE * i, EF_NSTATE * sizeof *p);
    return i;
}

int ef_stoch_advance(stoch *s, double tout, double *y, ef_err *err)
{
    double nsteps = (tout - s->t) / s->h;
    long n = (long)nearbyint(nsteps);
    if (n < 0 || fabs(nsteps - (double)n) > 1e-6)
        return ef_err_set(err, EF_EINPUT,
                          "time %g is not a whole number of steps h = %g from t = %g", tout,
                          s->h, s->t);
    for (long k = 0; k < n; k++) {
        int rc = one_step(s, err);
        if (rc) return rc;
        /* every step, not only at frames: a particle shot through the thin
         * divider would be back in the fluid, on the wrong side, by the next
         * frame (MODEL.md: leaving the domain is a failure, never ignored) */
        double p[EF_NSTATE];
        long i = first_outside(s, p);
        if (i >= 0) { /* the message only on the way out */
            char when[64];
            snprintf(when, sizeof when, " (step %ld of h = %g s)", s->nstep, s->h);
            if (y) memcpy(y, s->y, EF_NSTATE * s->n * sizeof *y);
            return ef_system_outside_error(i, p, s->t0 + (double)s->nstep * s->h, when, err);
        }
    }
    s->t = tout; /* exactly, whatever the rounding of t0 + n h */
    if (y) memcpy(y, s->y, EF_NSTATE * s->n * sizeof *y);
    return 0;
}

static int st_advance(void *p, double tout, double *y, ef_err *err) { return ef_stoch_advance(p, tout, y, err); }

void ef_stoch_free(stoch *s)
{
    if (!s) return;
    if (s->erk) ERKStepFree(&s->erk);
    ef_sun_fini(&s->sun);
    if (s->rng)
        for (size_t i = 0; i < s->cap; i++) gsl_rng_free(s->rng[i]);
    free(s->rng);
    free(s->id);
    free(s->y);
    free(s->f);
    free(s->acc);
    free(s);
}

static void st_free(void *p) { ef_stoch_free(p); }

/* *p of `size`-byte entries resized to n (at least 1); 0 or EF_ENOMEM (*p kept) */
static int resize(void **p, size_t size, size_t n)
{
    void *a = realloc(*p, (n ? n : 1) * size);
    if (!a) return EF_ENOMEM;
    *p = a;
    return 0;
}

int ef_stoch_reserve(stoch *s, size_t n)
{
    if (n <= s->cap && s->y) return 0;
    /* a part that grows (ef_decomp's arrivals) grows by a sixteenth: a
     * slab's count drifts by a few per cent, and these arrays (about 200
     * bytes a particle with the streams) are a rank's largest */
    if (s->y) n += n / 16 + 64;
    if (resize((void **)&s->y, EF_NSTATE * sizeof *s->y, n) || resize((void **)&s->f, EF_NSTATE * sizeof *s->f, n)
        || resize((void **)&s->acc, 3 * sizeof *s->acc, n) || resize((void **)&s->id, sizeof *s->id, n)
        || resize((void **)&s->rng, sizeof *s->rng, n))
        return EF_ENOMEM;
    for (; s->cap < n; s->cap++)
        if (!(s->rng[s->cap] = gsl_rng_alloc(gsl_rng_taus2))) return EF_ENOMEM;
    return 0;
}

ef_stoch *ef_stoch_create(scheme kind, const ef_solver_def *def, ef_system *sys, double t0, const double *y0,
                          size_t n, const uint32_t *id, const ef_stoch_part *part, ef_err *err)
{
    if (!(def->step > 0)) {
        ef_err_set(err, EF_EINPUT, "stochastic solver kinds need [solver] step > 0");
        return NULL;
    }
    stoch *s = calloc(1, sizeof *s);
    if (!s) goto nomem;
    s->kind = kind, s->sys = sys, s->m = ef_system_model(sys), s->n = n, s->part = part;
    s->h = def->step, s->t = s->t0 = t0;
    if (ef_stoch_reserve(s, n)) goto nomem;
    memcpy(s->y, y0, EF_NSTATE * n * sizeof *s->y);
    for (size_t i = 0; i < n; i++) {
        s->id[i] = id ? id[i] : (uint32_t)i;
        gsl_rng_set(s->rng[i], ef_rng_stream_seed(def->seed, s->id[i]));
    }
    s->noise = def->noise ? *def->noise : (ef_solver_noise){ stream_dW, s };
    if (kind == S_LIE || kind == S_STRANG) {
        int q, pe;
        if (!ef_solver_erk_table_info(def->table, &q, &pe, NULL)) {
            ef_err_set(err, EF_EINPUT, "unknown ERK table '%s'", def->table ? def->table : "");
            ef_stoch_free(s);
            return NULL;
        }
        if (ef_sun_init(&s->sun, sys, y0, err) != 0) {
            ef_stoch_free(s);
            return NULL;
        }
        s->sun.flags = 0; /* D leaves the OU damping to O */
        s->erk = ERKStepCreate(ef_sun_rhs, t0, s->sun.y, s->sun.ctx);
        ARKodeButcherTable B = ef_sun_erk_table(def->table);
        int flag = s->erk && B ? 0 : -1;
        if (!flag) {
            flag |= ERKStepSetErrHandlerFn(s->erk, ef_sun_errhandler, &s->sun);
            flag |= ERKStepSetUserData(s->erk, &s->sun);
            flag |= ERKStepSetTable(s->erk, B);
            flag |= ERKStepSetFixedStep(s->erk, s->h);
            flag |= ERKStepSetMaxNumSteps(s->erk, 100);
        }
        ARKodeButcherTable_Free(B);
        if (flag) {
            ef_err_set(err, EF_ESOLVER, "ERKStep set-up for the splitting failed: %s", s->sun.last_msg);
            ef_stoch_free(s);
            return NULL;
        }
    }
    return s;
nomem:
    ef_stoch_free(s);
    ef_err_set(err, EF_ENOMEM, "out of memory");
    return NULL;
}

static void *st_create(scheme kind, const ef_solver_def *def, ef_system *sys, double t0, const double *y0,
                       ef_err *err)
{
    return ef_stoch_create(kind, def, sys, t0, y0, ef_system_model(sys)->n, NULL, NULL, err);
}

static void *lie_create(const ef_solver_def *d, ef_system *sys, double t0, const double *y0, ef_err *e)
{
    return st_create(S_LIE, d, sys, t0, y0, e);
}
static void *strang_create(const ef_solver_def *d, ef_system *sys, double t0, const double *y0, ef_err *e)
{
    return st_create(S_STRANG, d, sys, t0, y0, e);
}
static void *baoab_create(const ef_solver_def *d, ef_system *sys, double t0, const double *y0, ef_err *e)
{
    return st_create(S_BAOAB, d, sys, t0, y0, e);
}
static void *em_create(const ef_solver_def *d, ef_system *sys, double t0, const double *y0, ef_err *e)
{
    return st_create(S_EM, d, sys, t0, y0, e);
}

static void st_stats(const void *p, ef_solver_stats *st) { ef_stoch_stats(p, st); }

void ef_stoch_stats(const stoch *s, ef_solver_stats *st)
{
    st->steps = st->attempts = s->nstep;
    st->rhs_evals = s->rhs_evals + s->force_evals;
    if (s->erk) {
        long nfe;
        ERKStepGetNumRhsEvals(s->erk, &nfe);
        st->rhs_evals += nfe;
    }
    st->rhs_evals += s->erk_evals;
}

/* The checkpoint: everything the next step reads, in one order for both
 * ways (load = 0: save). */
static void st_fields(stoch *s, ef_pack *b, int load)
{
    double h = s->h;
    if (!load) ef_pack_put_size(b, s->n);
    else if (!ef_pack_expect_size(b, s->n)) return;
    ef_pack_io(b, load, &h, sizeof h);
    if (h != s->h) b->bad = 1;
    ef_pack_io(b, load, &s->t, sizeof s->t);
    ef_pack_io(b, load, &s->t0, sizeof s->t0);
    ef_pack_io(b, load, &s->nstep, sizeof s->nstep);
    ef_pack_io(b, load, &s->acc_ok, sizeof s->acc_ok);
    ef_pack_io(b, load, &s->rhs_evals, sizeof s->rhs_evals);
    ef_pack_io(b, load, &s->force_evals, sizeof s->force_evals);
    ef_pack_io(b, load, &s->erk_evals, sizeof s->erk_evals);
    ef_pack_io(b, load, s->y, EF_NSTATE * s->n * sizeof *s->y);
    ef_pack_io(b, load, s->acc, 3 * s->n * sizeof *s->acc);
    for (size_t i = 0; i < s->n && !b->bad; i++) {
        const size_t size = gsl_rng_size(s->rng[i]);
        if (!load) ef_pack_put_size(b, size);
        else if (!ef_pack_expect_size(b, size)) return;
        ef_pack_io(b, load, gsl_rng_state(s->rng[i]), size);
    }
}

void ef_stoch_save(stoch *s, ef_pack *b)
{
    /* lie, strang: what ERKStep counted goes with what earlier ones did */
    const long before = s->erk_evals;
    if (s->erk) {
        long nfe;
        ERKStepGetNumRhsEvals(s->erk, &nfe);
        s->erk_evals += nfe;
    }
    st_fields(s, b, 0);
    s->erk_evals = before;
}

/* A fresh ERKStep (lie, strang) counts from 0: what it counted before is in
 * erk_evals; drift_step resets it to s->t before every drift. */
void ef_stoch_load(stoch *s, ef_pack *b) { st_fields(s, b, 1); }

static void st_save(void *p, ef_pack *b) { ef_stoch_save(p, b); }
static void st_load(void *p, ef_pack *b) { ef_stoch_load(p, b); }

/* lie and strang integrate D with ERKStep's table at one step h */
const ef_solver_ops ef_solver_lie = { "lie", "table step", 1, 1, lie_create, st_advance, NULL, st_stats,
                                      st_free, st_save, st_load };
const ef_solver_ops ef_solver_strang = { "strang", "table step", 1, 1, strang_create, st_advance, NULL,
                                         st_stats, st_free, st_save, st_load };
const ef_solver_ops ef_solver_baoab = { "baoab", "step", 1, 1, baoab_create, st_advance, NULL, st_stats,
                                        st_free, st_save, st_load };
const ef_solver_ops ef_solver_em = { "em", "step", 1, 1, em_create, st_advance, NULL, st_stats, st_free,
                                     st_save, st_load };
