/* ef_sparse — see ef_sparse.h.  UMFPACK's long-index interface
 * (umfpack_dl_*): the channel's factors pass 2^31 entries' worth of
 * memory units on fine grids. */
#include "ef_sparse.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <omp.h>
#include <suitesparse/umfpack.h>

_Static_assert(sizeof(SuiteSparse_long) == sizeof(int64_t), "SuiteSparse_long is 64 bits");

struct ef_sparse_lu {
    SuiteSparse_long n, nz;
    SuiteSparse_long *Ap, *Ai, *map; /* compressed columns; triplet e -> entry map[e] */
    double *Ax;
    void *symbolic, *numeric;
    int numeric_checked; /* the peak memory's estimate set against the free memory */
    double control[UMFPACK_CONTROL];
    ef_sparse_info info;
};

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static const char *status_name(SuiteSparse_long st)
{
    switch (st) {
    case UMFPACK_WARNING_singular_matrix: return "the matrix is singular";
    case UMFPACK_ERROR_out_of_memory: return "out of memory";
    case UMFPACK_ERROR_invalid_matrix: return "an invalid matrix";
    default: return "UMFPACK failed";
    }
}

/* UMFPACK's dense kernels are BLAS's, and OpenBLAS (Debian's OpenMP
 * build, which takes OpenMP's thread count at every call) splits their
 * sums by thread: the bits would follow the thread count.  One thread,
 * then: on the channel's 0.125 cm grid two gave 16.6 s against 17.3. */
static int blas_one_thread(void)
{
    const int was = omp_get_max_threads();
    omp_set_num_threads(1);
    return was;
}

/* the memory the system can give, bytes: /proc/meminfo's MemAvailable
 * (free memory and the caches it can drop), else the free pages; 0 unknown */
static double memory_available(void)
{
    FILE *f = fopen("/proc/meminfo", "r");
    double kb = 0;
    if (f) {
        char line[128];
        while (fgets(line, sizeof line, f))
            if (sscanf(line, "MemAvailable: %lf kB", &kb) == 1) break;
        fclose(f);
    }
    if (kb > 0) return kb * 1024;
    const long pages = sysconf(_SC_AVPHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    return pages > 0 && size > 0 ? (double)pages * (double)size : 0;
}

/* The factorisation's peak memory, bytes, from the symbolic step's info.
 * UMFPACK's PEAK_MEMORY_ESTIMATE is an upper bound for any pivoting: on
 * the kinetic grids (a 3D mesh in x, y and the angle, where UMFPACK takes
 * its symmetric strategy and diagonal pivots) it was 13 to 16 times the
 * peak reached (0.25 cm, 36 angles: 2,600 MB for 207 MB; 0.1 cm: 43 GB,
 * refusing a factorisation that peaks at 3.7 GB).  With the symmetric
 * strategy the symmetric analysis's fill (SYMMETRIC_LUNZ, within 11 % of
 * the factors' actual entries there) at 16 bytes an entry (a value and an
 * index: the factors took 9), and the matrix three times over (its copy
 * and the workspace), is the estimate; otherwise UMFPACK's bound. */
static double need_bytes(const double *info, SuiteSparse_long nz)
{
    if (info[UMFPACK_STRATEGY_USED] == UMFPACK_STRATEGY_SYMMETRIC && info[UMFPACK_SYMMETRIC_LUNZ] > 0)
        return 16.0 * info[UMFPACK_SYMMETRIC_LUNZ] + 3.0 * 16.0 * (double)nz;
    return info[UMFPACK_PEAK_MEMORY_ESTIMATE] * info[UMFPACK_SIZE_OF_UNIT];
}

static int factor(ef_sparse_lu *lu, ef_err *err)
{
    const double t0 = now();
    double info[UMFPACK_INFO];
    if (lu->numeric) umfpack_dl_free_numeric(&lu->numeric);
    SuiteSparse_long st = UMFPACK_OK;
    const int threads = blas_one_thread();
    if (!lu->symbolic) st = umfpack_dl_symbolic(lu->n, lu->n, lu->Ap, lu->Ai, lu->Ax, &lu->symbolic, lu->control, info);
    if (st == UMFPACK_OK && !lu->numeric_checked) {
        /* Linux lends memory it does not have and kills the process when
         * the factorisation touches it: the symbolic step's estimate of
         * the peak is set against the memory available first */
        const double need = need_bytes(info, lu->nz);
        const double have = memory_available();
        lu->info.need_bytes = need;
        lu->numeric_checked = 1;
        if (have > 0 && need > have) {
            omp_set_num_threads(threads);
            return ef_err_set(err, EF_ENOMEM, "the sparse LU of %ld unknowns would need %.0f MB, and %.0f MB are free",
                              (long)lu->n, need / 1048576, have / 1048576);
        }
    }
    if (st == UMFPACK_OK) st = umfpack_dl_numeric(lu->Ap, lu->Ai, lu->Ax, lu->symbolic, &lu->numeric, lu->control, info);
    omp_set_num_threads(threads);
    if (st != UMFPACK_OK) {
        if (lu->numeric) umfpack_dl_free_numeric(&lu->numeric);
        lu->numeric = NULL;
        return ef_err_set(err, st == UMFPACK_ERROR_out_of_memory ? EF_ENOMEM : EF_ESOLVER,
                          "the sparse LU of %ld unknowns failed (UMFPACK status %ld: %s)", (long)lu->n, (long)st,
                          status_name(st));
    }
    lu->info.factor_bytes = info[UMFPACK_NUMERIC_SIZE] * info[UMFPACK_SIZE_OF_UNIT];
    lu->info.peak_bytes = info[UMFPACK_PEAK_MEMORY] * info[UMFPACK_SIZE_OF_UNIT];
    lu->info.flops = info[UMFPACK_FLOPS];
    lu->info.rcond = info[UMFPACK_RCOND];
    if (info[UMFPACK_ORDERING_USED] >= 0) lu->info.ordering = (int)info[UMFPACK_ORDERING_USED];
    lu->info.seconds = now() - t0;
   
    return 0;
}

void ef_sparse_lu_free(ef_sparse_lu *lu)
{
    if (!lu) return;
    if (lu->numeric) umfpack_dl_free_numeric(&lu->numeric);
    if (lu->symbolic) umfpack_dl_free_symbolic(&lu->symbolic);
    free(lu->Ap), free(lu->Ai), free(lu->map), free(lu->Ax), free(lu);
}

ef_sparse_lu *ef_sparse_lu_create(size_t n, size_t nz, const int64_t *row, const int64_t *col, const double *val,
                                  ef_err *err)
{
    ef_sparse_lu *lu = calloc(1, sizeof *lu);
    if (!lu || !(lu->Ap = malloc((n + 1) * sizeof *lu->Ap)) || !(lu->Ai = malloc((nz + 1) * sizeof *lu->Ai))
        || !(lu->Ax = malloc((nz + 1) * sizeof *lu->Ax)) || !(lu->map = malloc((nz + 1) * sizeof *lu->map))) {
        ef_sparse_lu_free(lu);
        ef_err_set(err, EF_ENOMEM, "out of memory for the sparse LU of %zu unknowns", n);
        return NULL;
    }
    lu->n = (SuiteSparse_long)n, lu->nz = (SuiteSparse_long)nz;
    umfpack_dl_defaults(lu->control);
    /* nested dissection: the kinetic grid is a 3D mesh (x, y, angle),
     * where AMD's fill grows faster */
    lu->control[UMFPACK_ORDERING] = UMFPACK_ORDERING_METIS;
    SuiteSparse_long st = umfpack_dl_triplet_to_col(lu->n, lu->n, lu->nz, (const SuiteSparse_long *)row,
                                                    (const SuiteSparse_long *)col, val, lu->Ap, lu->Ai, lu->Ax, lu->map);
    if (st != UMFPACK_OK) {
        ef_err_set(err, st == UMFPACK_ERROR_out_of_memory ? EF_ENOMEM : EF_ESOLVER,
                   "the sparse matrix of %zu unknowns could not be assembled (UMFPACK status %ld: %s)", n, (long)st,
                   status_name(st));
        ef_sparse_lu_free(lu);
        return NULL;
    }
    if (factor(lu, err)) {
        ef_sparse_lu_free(lu);
        return NULL;
    }
    return lu;
}

int ef_sparse_lu_refactor(ef_sparse_lu *lu, const double *val, ef_err *err)
{
    memset(lu->Ax, 0, (size_t)lu->Ap[lu->n] * sizeof *lu->Ax);
    for (SuiteSparse_long e = 0; e < lu->nz; e++) lu->Ax[lu->map[e]] += val[e];
    return factor(lu, err);
}

int ef_sparse_lu_solve(const ef_sparse_lu *lu, const double *b, double *x, ef_err *err)
{
    double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
    memcpy(control, lu->control, sizeof control);
    control[UMFPACK_IRSTEP] = 0;
    const int threads = blas_one_thread();
    const SuiteSparse_long st = umfpack_dl_solve(UMFPACK_A, lu->Ap, lu->Ai, lu->Ax, x, b, lu->numeric, control, info);
    omp_set_num_threads(threads);
    if (st != UMFPACK_OK && st != UMFPACK_WARNING_singular_matrix)
        return ef_err_set(err, EF_ESOLVER, "the sparse LU's solve failed (UMFPACK status %ld: %s)", (long)st,
                          status_name(st));
    return 0;
}

ef_sparse_info ef_sparse_lu_info(const ef_sparse_lu *lu) { return lu->info; }

const char *ef_sparse_ordering_name(int ordering)
{
    switch (ordering) {
    case UMFPACK_ORDERING_AMD: return "AMD";
    case UMFPACK_ORDERING_METIS: return "METIS";
    case UMFPACK_ORDERING_CHOLMOD: return "CHOLMOD";
    case UMFPACK_ORDERING_GIVEN: return "given";
    case UMFPACK_ORDERING_NONE: return "none";
    default: return "other";
    }
}
