/* ef_par — loops over the particles on OpenMP threads, and on one thread
 * without the OpenMP runtime at all: a parallel region sets up a team even
 * under if (0), about a microsecond, which a one-particle study that
 * evaluates its forces millions of times pays millions of times.
 *
 * EF_PAR_RANGES(nt, n, f, args...) calls f(args..., k, i0, i1) for the nt
 * contiguous ranges k = 0 .. nt-1 of [0, n), one a thread, or once as
 * f(args..., 0, 0, n) when nt <= 1.  A range writes only its own
 * particles' numbers, or slot k of a reduction (at most EF_PAR_MAX slots),
 * which the caller then combines in the order of k: what a particle gets
 * never depends on nt. */
#ifndef EF_PAR_H
#define EF_PAR_H

#include <stddef.h>

enum { EF_PAR_MAX = 64 };

#define EF_PAR_RANGES(nt, n, f, ...)                                                              \
    do {                                                                                          \
        const int ef_nt_ = (nt) < EF_PAR_MAX ? (nt) : EF_PAR_MAX;                                 \
        const size_t ef_n_ = (n);                                                                 \
        if (ef_nt_ > 1) {                                                                         \
            _Pragma("omp parallel for schedule(static, 1) num_threads(ef_nt_)")                  \
            for (int ef_k_ = 0; ef_k_ < ef_nt_; ef_k_++)                                          \
                f(__VA_ARGS__, ef_k_, ef_n_ * (size_t)ef_k_ / (size_t)ef_nt_,                     \
                  ef_n_ * (size_t)(ef_k_ + 1) / (size_t)ef_nt_);                                  \
        } else {                                                                                  \
            f(__VA_ARGS__, 0, 0, ef_n_);                                                          \
        }                                                                                         \
    } while (0)

#endif
