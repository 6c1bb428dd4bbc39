/*
 * sampler.h - dcrender's own sampler for the library's decisions
 * (dc_sampler_fn): the light samples of all camera samples of a pixel are
 * consecutive points of one Owen-scrambled Sobol sequence (dc_random_sobol),
 * so they are stratified across the pixel's samples, not only within one
 * camera ray.
 */
#ifndef DCRENDER_SAMPLER_H
#define DCRENDER_SAMPLER_H

#include <stdint.h>

/* Which camera sample the library's next questions are about. */
typedef struct pixel_sampler {
    uint32_t scramble;      /* of the pixel's sequence */
    uint32_t sample;        /* camera sample of the pixel, 0 .. samples - 1 */
    uint32_t light_samples; /* L: points per camera sample */
} pixel_sampler;

/*! pixel_sampler_begin() : the sequence of pixel (x, y) of a film seeded by
 *  scene_seed, at camera sample `sample`. */
void pixel_sampler_begin(pixel_sampler *ps, uint64_t scene_seed, uint32_t x, uint32_t y, uint32_t sample,
                         uint32_t light_samples);

/*! pixel_sampler_uniform() : a dc_sampler_fn over a pixel_sampler (user):
 *  decision dim of light sample index is coordinate dim of point
 *  sample * L + index of the pixel's sequence. [thread-safe] per
 *  pixel_sampler */
float pixel_sampler_uniform(void *user, uint64_t seed, uint32_t index, uint32_t dim);

#endif /* DCRENDER_SAMPLER_H */
