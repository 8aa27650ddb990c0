/* ef_trig — cos and sin of many angles at once: the particles' orientations,
 * computed twice a step by every stochastic scheme (at the O step's targets
 * and at the forces), were a sixth of a BAOAB step as glibc's scalar sincos.
 *
 * On x86-64 with gcc the loop calls glibc's vector math library (libmvec,
 * part of libc6: at most 4 ulp) through its AVX2 entry points where the CPU
 * has AVX2; elsewhere glibc's scalar cos and sin.  Every angle goes through
 * the same code whatever its position in the array (the loop runs in
 * padded vectors, never a scalar remainder), so a particle's cos and sin do
 * not depend on how the particles are split over threads or MPI ranks.
 * Pure: no state, no allocation, safe in any thread. */
#ifndef EF_TRIG_H
#define EF_TRIG_H

#include <stddef.h>

/* cs[2 i] = cos theta_i, cs[2 i + 1] = sin theta_i for the n angles
 * theta_i = theta[stride * i] */
void ef_trig_cs(const double *theta, size_t stride, size_t n, double *cs);

/* which code ef_trig_cs runs on this CPU, for run.ini: the bytes of a run
 * are reproducible on CPUs that take the same path */
const char *ef_trig_path(void);

#endif
