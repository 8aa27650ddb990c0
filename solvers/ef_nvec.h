/* ef_nvec — the state vector the SUNDIALS integrators work on: SUNDIALS's
 * serial vector, with the operations an ERK or BDF step spends its time in
 * (linear sums and combinations, scalings, the error weights' element-wise
 * steps, norms and dot products) run on the system's threads.
 *
 * Element-wise operations split the vector in any way: each entry is
 * computed alone.  Reductions add in fixed blocks of EF_NVEC_BLOCK entries,
 * each block in index order, and then the blocks' sums in order: the same
 * bits on any thread count, which a `reduction(+)` (SUNDIALS's OpenMP
 * vector) does not give, and with it the same adaptive steps.  A vector of
 * one block adds as the serial vector does.  Below EF_NVEC_PAR_MIN entries
 * everything runs on the calling thread (ef_par.h).  Internal to
 * solvers/. */
#ifndef EF_NVEC_H
#define EF_NVEC_H

#include <nvector/nvector_serial.h>

enum {
    EF_NVEC_BLOCK = 4096,    /* entries a reduction block holds */
    EF_NVEC_PAR_MIN = 12288, /* shorter vectors (2048 particles) stay on one thread */
};

/* A vector of n entries whose operations use up to nt threads. */
N_Vector ef_nvec_new(sunindextype n, int nt, SUNContext ctx);

#endif
