/* ef_system — N ellipses in a flow with walls: the model's deterministic
 * right-hand side (MODEL.md, "State and equations"), its potential part,
 * and the invariants used as self-checks.
 *
 * State layout: y[6 i + k], k = x, y, vx, vy, theta, omega (cm, cm/s, rad,
 * rad/s); particle i's six numbers are contiguous.  With rotation = jeffery
 * (the inertia-free limit gammabar -> infinity) theta' = g(theta, r), the
 * omega slot is not integrated (its derivative is 0) and
 * ef_system_omega_jeffery gives the rate for output.  In that limit the
 * torque term, (1/(gammabar I N)) dU/dtheta, vanishes with 1/gammabar.
 *
 * The object owns scratch space sized at creation; evaluation allocates
 * only when the neighbour lists outgrow it (rarely, and never in a steady
 * state).  One object serves one caller at a time, which may give it
 * threads (ef_system_set_threads). */
#ifndef EF_SYSTEM_H
#define EF_SYSTEM_H

#include <stddef.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_flow.h"

enum { EF_NSTATE = 6 }; /* numbers per particle */

typedef enum ef_rotation { EF_ROT_INERTIAL = 0, EF_ROT_JEFFERY = 1 } ef_rotation;

/* How the interaction scales with N (docs/model.md, "Coupling"):
 * mean-field is the paper's (1/N) sum U, so that the N -> infinity limit
 * exists and every contact weakens as N grows; pairwise gives each pair
 * (and each particle-ghost pair) its full eps0 whatever N is. */
typedef enum ef_coupling { EF_COUPLING_MEAN_FIELD = 0, EF_COUPLING_PAIRWISE = 1 } ef_coupling;

/* The rotation laws by name: the i-th ("inertial", "jeffery"; NULL past
 * the end, ef_names.h), and the law of a name (inertial if unknown).  The
 * same for the couplings ("mean-field", "pairwise"; mean-field if
 * unknown). */
const char *ef_system_rotation_name(int i);
ef_rotation ef_system_rotation(const char *name);
const char *ef_system_coupling_name(int i);
ef_coupling ef_system_coupling(const char *name);

/* Model parameters, one value per field (MODEL.md's symbols). */
typedef struct ef_model {
    size_t n;           /* mobile particles, N */
    double l, d;        /* length and width, cm (l > d) */
    double m, I;        /* mass g, moment of inertia g cm^2 */
    double gamma;       /* translational friction, 1/s */
    double gammabar;    /* rotational friction, 1/s */
    double A, B;        /* noise amplitudes, cm/s^(3/2) and 1/s^(3/2) */
    double eps0;        /* particle-particle strength, g cm^2/s^2 */
    double wall_factor; /* ghost strength = eps0 * wall_factor */
    ef_rotation rotation;
    ef_coupling coupling;
} ef_model;

/* The N the interaction is divided by: N for mean-field coupling, 1 for
 * pairwise. */
static inline double ef_model_coupling_n(const ef_model *m)
{
    return m->coupling == EF_COUPLING_PAIRWISE ? 1.0 : (double)m->n;
}

/* Flags of ef_system_drift. */
enum {
    EF_DRIFT_OU_DAMPING = 1, /* include -(A^2/2) v and -(B^2/2) omega */
    EF_DRIFT_NO_FORCES = 2   /* leave out the potential (for splitting) */
};

typedef struct ef_system ef_system;

/* flow and domain are borrowed and must outlive the system; ghosts are made
 * along the domain's walls at spacing l/2. */
ef_system *ef_system_create(const ef_model *model, const ef_flow *flow,
                            const ef_domain *dom, ef_err *err);
void ef_system_free(ef_system *sys);

/* A system for a part of the model's particles (a sub-domain's, ef_decomp):
 * n of them to start with, any count later (ef_system_set_count); the
 * coupling's N stays model->n.  Its functions take the n particles held,
 * in the caller's order: a sum over a particle's pairs runs in that order,
 * so a part listed in the whole's order sums as the whole does. */
ef_system *ef_system_create_part(const ef_model *model, size_t n, const ef_flow *flow, const ef_domain *dom,
                                 ef_err *err);
/* Hold n particles from now on (the neighbour lists are rebuilt at the next
 * force evaluation); 0, or EF_ENOMEM with the old count kept. */
int ef_system_set_count(ef_system *sys, size_t n);
/* A part created empty allocates its per-particle scratch and neighbour
 * lists at its first force, drift or contact count (so a part that only
 * steers its particles, ef_decomp's stepper system, holds none).  This
 * allocates them now; from then on ef_system_set_count keeps them sized,
 * so a part that will compute forces, prepared once, learns of a count
 * that does not fit from EF_ENOMEM there, not from NaN forces.  0 or
 * EF_ENOMEM. */
int ef_system_prepare(ef_system *sys);
size_t ef_system_count(const ef_system *sys);
/* The neighbour lists' reach (cutoff + skin) and skin, cm: no pair closer
 * than the cutoff is missed until some particle moves skin/2. */
void ef_system_reach(const ef_system *sys, double *reach, double *skin);

/* Threads (OpenMP) of the loops over the particles: the pair sums, the
 * flow and the drift (default 1).  Any count gives the same bits: each
 * particle's numbers are computed by one thread in a fixed order. */
void ef_system_set_threads(ef_system *sys, int threads);
int ef_system_threads(const ef_system *sys);

const ef_model *ef_system_model(const ef_system *sys);
const ef_flow *ef_system_flow(const ef_system *sys);
const ef_domain *ef_system_domain(const ef_system *sys);
size_t ef_system_size(const ef_system *sys); /* 6 x the particles held */

/* Ghosts as (x, y, theta) triples; returns their count. */
size_t ef_system_ghosts(const ef_system *sys, const double **ghosts);

/* ydot = deterministic drift at y (t does not enter: the flow is steady).
 * Returns 0. */
int ef_system_drift(ef_system *sys, const double *y, double *ydot, unsigned flags);

/* A drift computed elsewhere: from now on ef_system_drift calls fn (NULL:
 * its own again).  ef_decomp shares it among MPI ranks by slabs; fn must
 * give ef_system_drift's bits. */
typedef int (*ef_system_drift_fn)(void *ctx, const double *y, double *ydot, unsigned flags);
void ef_system_set_drift(ef_system *sys, ef_system_drift_fn fn, void *ctx);

/* The friction terms of MODEL.md as relaxations, with r and theta frozen:
 *   dv     = -kappa   (v - v*) dt + ...,  kappa   = gamma + A^2/2,    v* = gamma u(r) / kappa
 *   domega = -kappa_r (omega - omega*) dt + ..., kappa_r = gammabar + B^2/2,
 *            omega* = gammabar g(theta, r) / kappa_r
 * (the drag, Jeffery's relaxation and the noise's own damping together;
 * a target is 0 where its rate is).  ef_system_damping gives the noise's
 * own damping rates A^2/2 and B^2/2 alone (the O part of a splitting that
 * leaves drag and Jeffery's term to the drift); ef_system_relaxation the
 * full rates;
 * ef_system_targets fills target[3 i + k] = (v*_x, v*_y, omega*) of each
 * particle, one flow evaluation a particle.  The Ornstein-Uhlenbeck steps
 * of the stochastic integrators take these, so the terms live here only. */
void ef_system_damping(const ef_system *sys, double *kA, double *kB);
void ef_system_relaxation(const ef_system *sys, double *kappa, double *kappa_r);
void ef_system_targets(const ef_system *sys, const double *y, double *target);

/* Potential accelerations: acc[3 i] = F_x / (m Nc), acc[3 i + 1] = F_y / (m Nc),
 * acc[3 i + 2] = torque / (I Nc); returns the potential energy
 * (1/Nc)(sum_{i<j} U_ij + sum_{i,g} U_ig), Nc = ef_model_coupling_n. */
double ef_system_forces(ef_system *sys, const double *y, double *acc);

/* Kinetic + potential energy (inertial rotation). */
double ef_system_energy(ef_system *sys, const double *y);

/* Linear momentum m sum v and angular momentum m sum r x v + I sum omega. */
void ef_system_momentum(const ef_system *sys, const double *y, double p[2],
                        double *L);

/* Jeffery rates g(theta_i, r_i) for each particle (omega in the jeffery limit). */
void ef_system_omega_jeffery(const ef_system *sys, const double *y, double *omega);

/* A speed bound for step-size control: max over particles of
 * |v| + |u(r)| + |omega| l / 2 (cm/s). */
double ef_system_speed_scale(const ef_system *sys, const double *y);

/* Index of the first particle outside the domain, or -1. */
long ef_system_first_outside(const ef_system *sys, const double *y);
/* 0 if every particle of y is inside the domain at time t; else EF_EDOMAIN
 * with a message naming the first one outside, t (followed by `when`,
 * e.g. " (step 26 of h = 0.01 s)", or ""), its position and velocity. */
int ef_system_check_inside(const ef_system *sys, const double *y, double t, const char *when, ef_err *err);
/* That message for particle i, state p (EF_EDOMAIN). */
int ef_system_outside_error(long i, const double *p, double t, const char *when, ef_err *err);

/* Work counters: force evaluations, the time spent in them (s, a
 * monotonic clock) and the neighbour-list builds among them, for the run
 * record and the benchmarks. */
void ef_system_work(const ef_system *sys, long *force_evals, double *force_seconds, long *list_builds);
/* Set them (a resumed run continues its predecessor's counts). */
void ef_system_set_work(ef_system *sys, long force_evals, double force_seconds, long list_builds);
/* Pairs and particle-ghost pairs in the neighbour lists now (0 before the
 * first force evaluation), for the benchmarks' cost per pair. */
size_t ef_system_listed_pairs(const ef_system *sys);

/* Count pairs (mobile-mobile, mobile-ghost) with q < 1 at y. */
size_t ef_system_contacts(ef_system *sys, const double *y, size_t *wall_contacts);
/* Of the last ef_system_contacts, the contacts of particles idx[0 .. m):
 * each one's pairs with larger indices and its ghosts (so the sums over
 * disjoint sets that cover every particle add up to the whole count). */
void ef_system_contacts_of(const ef_system *sys, const size_t *idx, size_t m, size_t *pairs, size_t *walls);

/* The stiffest contact the model can make: the largest angular frequency
 * (rad/s) of a small oscillation in one, over every depth into the
 * potential's support, of a particle parallel to a wall of ghosts (across
 * the wall, and turning), and of two parallel particles side by side and
 * end to end (their relative motion: reduced mass m/2).  The frequencies
 * carry the coupling's 1/Nc, and the walls their eps0 x wall_factor, so a step
 * that keeps h omega inside an integrator's imaginary stability interval
 * keeps every contact stable in the linear sense (with pairwise coupling
 * the frequencies do not depend on N).  *which names the contact
 * ("a particle against a wall", ...). */
double ef_system_stiffest_contact(const ef_model *m, const char **which, ef_err *err);

#endif
