/* ef_sparse — a sparse matrix's LU factorisation and solves: UMFPACK
 * (SuiteSparse), with METIS's nested-dissection ordering.  For the
 * kinetic model's steady state, where the operator couples x, y and the
 * angle too strongly for a product of line solves: the whole operator's
 * LU makes Newton's GMRES converge in a few iterations.  The pattern's
 * analysis (the ordering and the symbolic factorisation) is kept, so a
 * matrix of the same pattern with new values refactors at the numeric
 * factorisation's cost alone. */
#ifndef EF_SPARSE_H
#define EF_SPARSE_H

#include <stddef.h>
#include <stdint.h>

#include "ef_err.h"

typedef struct ef_sparse_lu ef_sparse_lu;

typedef struct ef_sparse_info {
    double factor_bytes; /* the factors' memory */
    double need_bytes;   /* the first factorisation's peak as estimated before it (set against the memory free) */
    double peak_bytes;   /* and as it was */
    double flops;        /* the numeric factorisation's */
    double rcond;        /* UMFPACK's estimate of the reciprocal condition number */
    double seconds;      /* wall time of the last factorisation (analysis included on the first) */
    int ordering;        /* the fill-reducing ordering UMFPACK used (ef_sparse_ordering_name) */
} ef_sparse_info;

const char *ef_sparse_ordering_name(int ordering);

/* The n x n matrix M(row[e], col[e]) += val[e], e < nz (duplicates add),
 * analysed and factored.  NULL and an error naming UMFPACK's status (a
 * singular matrix), or EF_ENOMEM where the memory is not there (also when
 * the analysis's estimate of the peak exceeds the free memory). */
ef_sparse_lu *ef_sparse_lu_create(size_t n, size_t nz, const int64_t *row, const int64_t *col, const double *val,
                                  ef_err *err);
void ef_sparse_lu_free(ef_sparse_lu *lu);

/* A new factorisation for new values of the same triplets (same row and
 * col as the create's, in the same order).  0, or an error. */
int ef_sparse_lu_refactor(ef_sparse_lu *lu, const double *val, ef_err *err);

/* x = M^-1 b (x may not be b), without iterative refinement.  0, or an
 * error. */
int ef_sparse_lu_solve(const ef_sparse_lu *lu, const double *b, double *x, ef_err *err);

ef_sparse_info ef_sparse_lu_info(const ef_sparse_lu *lu);

#endif
