/*
 * random.c - counter-based random numbers: a hash of (seed, stream, index),
 * no state anywhere, so the same seed always gives the same answer.
 */
#include "dc_internal.h"

/* The splitmix64 finaliser (Steele, Lea & Flood 2014): a bijective mix
 * whose outputs pass BigCrush for consecutive inputs. */
uint64_t dc_hash64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

float dc_random_uniform(uint64_t seed, uint32_t stream, uint32_t index)
{
    return dc_uniform_from_hash(dc_hash64(dc_hash64(seed ^ ((uint64_t)stream << 32)) + index));
}
