/* ef_decomp — one run over the MPI ranks, its domain cut into slabs along
 * x (docs/scaling.md): baoab stepped slab by slab, and (ef_share) the
 * other kinds' drift shared slab by slab.
 *
 * Each rank owns the particles whose x (wrapped into a periodic cell) lies
 * in its slab: their states, forces and random streams.  It steps them
 * with ef_stoch's baoab, and holds a halo: copies of the other slabs'
 * particles within one reach (cutoff + skin) of its own.  The frames, and
 * a checkpoint's bytes, are the one-process run's for any number of ranks
 * and threads, so a checkpoint made on K ranks resumes on any other count.
 *
 * ef_decomp_create, _advance, _gather, _contacts, _save and _load are
 * collective: every rank calls them, in the same order.  Built without
 * EF_MPI there is one rank, the whole domain one slab, and no halo.  The
 * other kinds go over ranks by ef_share (below). */
#ifndef EF_DECOMP_H
#define EF_DECOMP_H

#include "ef_err.h"
#include "ef_pack.h"
#include "ef_solver.h"
#include "ef_system.h"

typedef struct ef_decomp ef_decomp;

/* The run of def (a stochastic kind that decomposes: baoab) from (0, y0),
 * y0 the whole state (6 N numbers, the same on every rank); whole is the
 * model's system (borrowed: its model, flow, domain and ghosts; it may
 * hold no particles, ef_system_create_part), on
 * `threads` threads a rank.  NULL with *err: a kind that does not
 * decompose, a domain without x bounds, more ranks than slabs one reach
 * wide fit in it, 2^32 - 1 particles or more (32-bit ids), out of memory. */
ef_decomp *ef_decomp_create(const ef_solver_def *def, ef_system *whole, const double *y0, int threads,
                            ef_err *err);
void ef_decomp_free(ef_decomp *d);

/* This process's rank (0 without MPI). */
int ef_decomp_rank(void);

/* 1 if kind runs decomposed. */
int ef_decomp_kind(const char *kind);

/* Integrate to tout (a whole number of steps on); 0 or an error, the
 * same on every rank (a particle that left the domain: EF_EDOMAIN with
 * the one-process message). */
int ef_decomp_advance(ef_decomp *d, double tout, ef_err *err);

/* The whole state, 6 N numbers in model order, into y on rank 0, and
 * unless omega is NULL the N angular velocities a frame reports (Jeffery's
 * rate under rotation = jeffery, else the state's omega), each computed by
 * the rank that owns the particle (other ranks' y, omega are not touched).
 * 0, or EF_ENOMEM on every rank. */
int ef_decomp_gather(ef_decomp *d, double *y, double *omega);

/* As ef_solver_get_stats and ef_system_work (the force evaluations'
 * seconds are this rank's); ef_decomp_set_work sets the counters. */
void ef_decomp_stats(const ef_decomp *d, ef_solver_stats *st);
void ef_decomp_work(const ef_decomp *d, long *force_evals, double *force_seconds, long *exchanges);
void ef_decomp_set_work(ef_decomp *d, long force_evals, double force_seconds, long exchanges);

/* The ranks, the slab edges (ranks + 1 of them, cm) and this rank's
 * particles: owned and in its halo now (for the run record and tests). */
int ef_decomp_ranks(const ef_decomp *d, const double **edges, size_t *owned, size_t *halo);

/* The contacts (q < 1) at the current state, as ef_system_contacts counts
 * them over the whole model: pairs, and particle-ghost pairs into *walls. */
int ef_decomp_contacts(ef_decomp *d, size_t *pairs, size_t *walls, ef_err *err);

/* Particles handed from one rank to another so far (the same on every
 * rank; not kept by checkpoints: a resumed run counts from there). */
long ef_decomp_migrations(const ef_decomp *d);
/* Halo copies over every rank at the last exchange: each step sends their
 * x, y, theta (24 bytes a copy). */
long ef_decomp_halo_copies(const ef_decomp *d);

/* Checkpoints: ef_decomp_save appends to b, on rank 0, the bytes the
 * one-process baoab saves (ef_solver_save); ef_decomp_load reads them
 * (every rank its copy of b) and deals the particles out anew, whatever
 * the rank count that saved them.  Load: 0, or 1 with b->bad set. */
void ef_decomp_save(ef_decomp *d, ef_pack *b);
int ef_decomp_load(ef_decomp *d, ef_pack *b);

/* The other kinds over ranks (every kind but baoab): every rank
 * integrates the whole state, the same bits everywhere, and the drift,
 * where the time goes, is shared.  Each rank evaluates its own slab's
 * particles, with their halo taken from the whole state it holds, in a
 * part system that sums as the whole does; MPI_Allgatherv then gives every
 * rank the whole drift.  The outputs are the one-process bytes for any
 * rank count; the memory is the whole run's on every rank.
 * ef_share_create installs the shared drift on whole
 * (ef_system_set_drift), ef_share_free takes it away. */
typedef struct ef_share ef_share;
ef_share *ef_share_create(ef_system *whole, const double *y0, int threads, ef_err *err);
void ef_share_free(ef_share *h);
/* As ef_decomp_work, ef_decomp_set_work and ef_decomp_ranks. */
void ef_share_work(const ef_share *h, long *force_evals, double *force_seconds, long *list_builds);
void ef_share_set_work(ef_share *h, long force_evals, double force_seconds, long list_builds);
int ef_share_ranks(const ef_share *h, const double **edges);

#endif
