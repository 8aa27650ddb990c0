/* bench/nvec.c — the vector operations of an ERK step on the state vector
 * choices: SUNDIALS's serial vector as ellipflow had it (no fused
 * operations: a 7-term combination is a scale and six linear sums), the
 * serial vector with SUNDIALS's fused operations (N_VEnableFusedOps_Serial),
 * SUNDIALS's OpenMP vector (fused, 2 threads), and ellipflow's ef_nvec on 1
 * and 2 threads.  For each: microseconds per 7-term linear combination and
 * per WRMS norm, and whether the norm has the same bits on 2 threads as on
 * 1 (what keeps an adaptive run's steps, and its bytes, independent of the
 * thread count).  Prints a markdown table; bench/scale.sh runs it.
 *
 *   build/bench/nvec [N ...]   (vector lengths; default 60000 600000) */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nvector/nvector_openmp.h>
#include <nvector/nvector_serial.h>

#include "ef_nvec.h"

enum { TERMS = 7, KINDS = 5 };

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static const char *const name[KINDS] = {
    "serial, unfused (ellipflow before)", "serial, SUNDIALS fused ops", "SUNDIALS OpenMP vector, 2 threads",
    "ef_nvec, 1 thread", "ef_nvec, 2 threads",
};

static N_Vector make(int kind, sunindextype n, SUNContext ctx)
{
    N_Vector v;
    switch (kind) {
    case 0: return N_VNew_Serial(n, ctx);
    case 1:
        v = N_VNew_Serial(n, ctx);
        N_VEnableFusedOps_Serial(v, SUNTRUE);
        return v;
    case 2:
        v = N_VNew_OpenMP(n, 2, ctx);
        N_VEnableFusedOps_OpenMP(v, SUNTRUE);
        return v;
    case 3: return ef_nvec_new(n, 1, ctx);
    default: return ef_nvec_new(n, 2, ctx);
    }
}

/* the medians' stand-in: the least time of reps repetitions of k calls */
static void measure(int kind, sunindextype n, SUNContext ctx, double *us_comb, double *us_norm, double *norm)
{
    N_Vector X[TERMS], z, w;
    X[0] = make(kind, n, ctx);
    for (int j = 1; j < TERMS; j++) X[j] = N_VClone(X[0]);
    z = N_VClone(X[0]), w = N_VClone(X[0]);
    unsigned long s = 12345;
    for (int j = 0; j < TERMS; j++) {
        double *a = N_VGetArrayPointer(X[j]);
        for (sunindextype i = 0; i < n; i++) {
            s = s * 6364136223846793005UL + 1442695040888963407UL;
            a[i] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
        }
    }
    double *wd = N_VGetArrayPointer(w);
    for (sunindextype i = 0; i < n; i++) wd[i] = 1.0 / (1e-6 * (double)(1 + i % 7) + 1e-9);
    double c[TERMS] = { 0.1, 0.2, -0.3, 0.4, 0.05, -0.6, 0.7 };
    const int k = (int)(2e7 / (double)n) + 1;
    *us_comb = *us_norm = 1e30;
    for (int rep = 0; rep < 5; rep++) {
        double t0 = now();
        for (int q = 0; q < k; q++) N_VLinearCombination(TERMS, c, X, z);
        double t1 = now();
        for (int q = 0; q < k; q++) *norm = N_VWrmsNorm(X[q % TERMS], w);
        double t2 = now();
        if ((t1 - t0) / k < *us_comb) *us_comb = (t1 - t0) / k;
        if ((t2 - t1) / k < *us_norm) *us_norm = (t2 - t1) / k;
    }
    *us_comb *= 1e6, *us_norm *= 1e6;
    *norm = N_VWrmsNorm(X[0], w);
    for (int j = 0; j < TERMS; j++) N_VDestroy(X[j]);
    N_VDestroy(z), N_VDestroy(w);
}

int main(int argc, char **argv)
{
    SUNContext ctx;
    if (SUNContext_Create(NULL, &ctx) != 0) return 1;
    const char *def[] = { "60000", "600000" };
    int nn = argc > 1 ? argc - 1 : 2;
    printf("| entries (particles) | vector | 7-term combination (us) | WRMS norm (us) | norm: the 1-thread bits on 2 threads |\n");
    printf("| ---: | --- | ---: | ---: | --- |\n");
    for (int a = 0; a < nn; a++) {
        const sunindextype n = (sunindextype)atol(argc > 1 ? argv[a + 1] : def[a]);
        double comb[KINDS], nrm[KINDS], val[KINDS];
        for (int kind = 0; kind < KINDS; kind++) measure(kind, n, ctx, &comb[kind], &nrm[kind], &val[kind]);
        for (int kind = 0; kind < KINDS; kind++) {
            const char *same = kind == 2 ? (val[2] == val[1] ? "yes" : "no") : kind == 4 ? (val[4] == val[3] ? "yes" : "no") : "";
            printf("| %ld (%ld) | %s | %.1f | %.1f | %s |\n", (long)n, (long)n / 6, name[kind], comb[kind], nrm[kind], same);
        }
    }
    SUNContext_Free(&ctx);
    return 0;
}
