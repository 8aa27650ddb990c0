/* ef_stoch — the stochastic integrators' state, opened for ef_decomp,
 * which steps baoab over one sub-domain's part of the particles.  Only
 * solvers/ includes it; everyone else goes through ef_solver.h.
 *
 * A part differs from the whole in three ways: its particle i is the
 * model's particle id[i] (whose random stream it draws from), its forces
 * come from a hook that may first trade particles with the other parts,
 * and the check that every particle is inside the domain asks every part. */
#ifndef EF_STOCH_H
#define EF_STOCH_H

#include <stdint.h>

#include <gsl/gsl_rng.h>

#include "ef_solver.h"
#include "ef_sun.h"

typedef enum { S_LIE, S_STRANG, S_BAOAB, S_EM } ef_stoch_scheme;

typedef struct ef_stoch ef_stoch;

typedef struct ef_stoch_part {
    /* The potential accelerations of the part's particles at s->y into
     * s->acc (ef_system_forces' units).  It may first hand particles to
     * other parts and take theirs: s->n, s->y, s->acc, s->rng and s->id
     * change together (ef_stoch_reserve), and s->sys follows s->n.
     * 0 or an error. */
    int (*forces)(void *ctx, ef_stoch *s, ef_err *err);
    /* The smallest model index of a particle outside the domain in any
     * part, its state into p[6]; -1 if none. */
    long (*outside)(void *ctx, ef_stoch *s, double *p);
    void *ctx;
} ef_stoch_part;

struct ef_stoch {
    ef_stoch_scheme kind;
    ef_sun sun;    /* lie, strang: ERKStep for D */
    void *erk;
    ef_system *sys;
    const ef_model *m;
    size_t n, cap; /* particles, and the room in y, f, acc, rng, id */
    double h, t;
    long nstep;    /* steps taken: t = t0 + nstep h */
    double t0;
    double *y, *f, *acc; /* state, drift scratch (6 a particle), baoab forces (3) */
    int acc_ok;    /* baoab: acc holds the forces at the current y */
    gsl_rng **rng;
    uint32_t *id;  /* model index of each particle: i for the whole */
    ef_solver_noise noise;
    long rhs_evals, force_evals;
    long erk_evals; /* lie, strang: ERKStep's evaluations before a resume */
    const ef_stoch_part *part; /* NULL: the whole model */
};

/* A part of n particles with model indices id (NULL: the whole model, n =
 * its N) at (t0, y0); part NULL for the whole.  The part takes baoab only. */
ef_stoch *ef_stoch_create(ef_stoch_scheme kind, const ef_solver_def *def, ef_system *sys, double t0,
                          const double *y0, size_t n, const uint32_t *id, const ef_stoch_part *part, ef_err *err);
void ef_stoch_free(ef_stoch *s);
/* As ef_solver_advance; y may be NULL (the state stays in s->y). */
int ef_stoch_advance(ef_stoch *s, double tout, double *y, ef_err *err);
/* Room for n particles (new generators are allocated, unseeded); 0 or EF_ENOMEM. */
int ef_stoch_reserve(ef_stoch *s, size_t n);
void ef_stoch_stats(const ef_stoch *s, ef_solver_stats *st);
/* The checkpoint of the whole model's stepper (ef_solver_save, _load). */
void ef_stoch_save(ef_stoch *s, ef_pack *b);
void ef_stoch_load(ef_stoch *s, ef_pack *b);

#endif
