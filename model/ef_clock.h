/* ef_clock — wall-clock seconds for work counters and progress reports
 * (never for physics: model time is the integrators' t). */
#ifndef EF_CLOCK_H
#define EF_CLOCK_H

#include <time.h>

/* monotonic seconds since an arbitrary origin; differences only */
static inline double ef_clock_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
