/*
 * sampler.c - see sampler.h.
 */
#include "sampler.h"

#include "decoupled.h"
#include "rng.h"

void pixel_sampler_begin(pixel_sampler *ps, uint64_t scene_seed, uint32_t x, uint32_t y, uint32_t sample,
                         uint32_t light_samples)
{
    ps->scramble = (uint32_t)(rng_hash64(scene_seed ^ ((uint64_t)y << 32 | x) ^ 0x5a3e1ull) >> 32);
    ps->sample = sample;
    ps->light_samples = light_samples ? light_samples : 1;
}

float pixel_sampler_uniform(void *user, uint64_t seed, uint32_t index, uint32_t dim)
{
    const pixel_sampler *ps = (const pixel_sampler *)user;
    (void)seed; /* the point is named by the pixel, its sample and the light sample */
    return dc_random_sobol(ps->scramble, ps->sample * ps->light_samples + index, dim % DC_SOBOL_MAX_DIMS);
}
