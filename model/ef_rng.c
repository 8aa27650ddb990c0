/* ef_rng — see ef_rng.h.  splitmix64 (Steele, Lea, Flood 2014) spreads the
 * user's seed; murmur3's fmix32 is a bijection of 32-bit words, so
 * base + id -> fmix32 never maps two ids to one seed. */
#include "ef_rng.h"

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

static uint32_t fmix32(uint32_t h)
{
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return h;
}

unsigned long ef_rng_stream_seed(unsigned long long seed, uint32_t id)
{
    uint32_t base = (uint32_t)splitmix64(seed);
    return fmix32(base + id);
}

gsl_rng *ef_rng_stream(unsigned long long seed, uint32_t id)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_taus2);
    if (r) gsl_rng_set(r, ef_rng_stream_seed(seed, id));
    return r;
}

unsigned long long ef_rng_derive(unsigned long long seed, unsigned long long r)
{
    return splitmix64(splitmix64(seed) ^ (r * 0xD1B54A32D192ED03ull + 1));
}
