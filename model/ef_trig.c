/* ef_trig — see ef_trig.h.
 *
 * The vector variants are called through the x86-64 vector function ABI
 * (glibc's libmvec exports _ZGVdN4v_cos: AVX2, 4 lanes) rather than left
 * to the vectoriser, which peels some lanes into scalar calls as its cost
 * model sees fit: a lane's result would then depend on where a thread's
 * range starts. */
#include "ef_trig.h"

#include <math.h>
#include <string.h>

enum { BLOCK = 64 }; /* 16 AVX2 vectors: a call and a gather a block */

/* block(t, c, s, m): c[k] = cos t[k], s[k] = sin t[k] for k < m, m a
 * multiple of 4 up to BLOCK */
typedef void block_fn(const double *t, double *c, double *s, size_t m);

static void block_scalar(const double *t, double *c, double *s, size_t m)
{
    for (size_t k = 0; k < m; k++) c[k] = cos(t[k]), s[k] = sin(t[k]);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define TRIG_VECTOR 1
#pragma GCC push_options
#pragma GCC target("avx2")
typedef double v4d __attribute__((vector_size(32)));
v4d _ZGVdN4v_cos(v4d);
v4d _ZGVdN4v_sin(v4d);
static void block_avx2(const double *t, double *c, double *s, size_t m)
{
    for (size_t h = 0; h < m; h += 4) {
        v4d a, r;
        memcpy(&a, t + h, sizeof a);
        r = _ZGVdN4v_cos(a);
        memcpy(c + h, &r, sizeof r);
        r = _ZGVdN4v_sin(a);
        memcpy(s + h, &r, sizeof r);
    }
}
#pragma GCC pop_options
#endif

/* AVX2 where the CPU has it, with FMA: glibc takes its own AVX2 code for
 * _ZGVdN4v_cos only then (else a wrapper of the scalar functions), so this
 * is also the path run.ini names.  (libgcc fills __builtin_cpu_supports's
 * table at load.)  AVX-512's 8 lanes measured no faster here (the N = 1e4
 * box: 1.617 s either way) and are not worth a third path. */
static block_fn *block_for_cpu(void)
{
#ifdef TRIG_VECTOR
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return block_avx2;
#endif
    return block_scalar;
}

const char *ef_trig_path(void)
{
    return block_for_cpu() == block_scalar ? "libm, scalar" : "libmvec, AVX2";
}

void ef_trig_cs(const double *theta, size_t stride, size_t n, double *cs)
{
    block_fn *block = block_for_cpu();
    for (size_t i0 = 0; i0 < n; i0 += BLOCK) {
        const size_t m = n - i0 < BLOCK ? n - i0 : BLOCK, m4 = (m + 3) / 4 * 4;
        double t[BLOCK], c[BLOCK], s[BLOCK];
        for (size_t k = 0; k < m; k++) t[k] = theta[stride * (i0 + k)];
        for (size_t k = m; k < m4; k++) t[k] = 0; /* the last vector's padding */
        block(t, c, s, m4);
        for (size_t k = 0; k < m; k++) cs[2 * (i0 + k)] = c[k], cs[2 * (i0 + k) + 1] = s[k];
    }
}
