/* ef_rng — reproducible random streams.
 *
 * Every particle draws from its own GSL generator (taus2: 24 bytes of
 * state, period 2^88), seeded from (seed, stream id) through a bijective
 * 32-bit mix, so within one run distinct ids always get distinct seeds and
 * a result never depends on the order in which particles are visited or
 * on the number of threads. */
#ifndef EF_RNG_H
#define EF_RNG_H

#include <stddef.h>
#include <stdint.h>

#include <gsl/gsl_rng.h>

/* Reserved stream ids beyond any particle id. */
#define EF_STREAM_PLACEMENT 0xFFFFFFFFu
#define EF_STREAM_CAMERA 0xFFFFFFFEu /* a fit replica's simulated camera error */

/* The 32-bit GSL seed of stream `id` of a run seeded with `seed`. */
unsigned long ef_rng_stream_seed(unsigned long long seed, uint32_t id);

/* A new generator for one stream (NULL when out of memory). */
gsl_rng *ef_rng_stream(unsigned long long seed, uint32_t id);

/* Derived seed, e.g. for replica r of a fit: a 64-bit mix of (seed, r). */
unsigned long long ef_rng_derive(unsigned long long seed, unsigned long long r);

#endif
