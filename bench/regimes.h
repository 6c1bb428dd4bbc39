/*
 * regimes.h - the five equal-error regimes: a medium, its staging, an image
 * size, how camera rays are placed, the scattering order, and the minimum
 * camera rays per pixel.
 */
#ifndef BENCH_REGIMES_H
#define BENCH_REGIMES_H

#include <stdint.h>

#include "scene.h"

typedef struct regime {
    char id;            /* 'a' .. 'e' */
    const char *name;   /* for files and the CSV */
    const char *title;  /* one line for the table */
    scene_options medium;
    void (*stage)(scene *sc, float aspect);
    int width, height;
    int pixel_center;   /* camera rays through pixel centres only */
    uint32_t min_rpp;   /* camera rays per pixel: the first checkpoint */
    int fixed_rpp;      /* rays per pixel may not grow (regime a) */
    int max_bounces;    /* scattering events after the first: a hard cap when roulette_depth > 0 */
    int roulette_depth; /* paths end by Russian roulette from this many bounces on (0: never) */
    float indirect_factor; /* step rate of secondary segments / camera step rate */
    /* The reference: decoupled marching at a fine step with many light
     * samples, run until its noise is below ref_noise; its bias is checked
     * against the unbiased estimator run to check_noise. With ref_unbiased
     * the reference is the unbiased estimator itself, run to ref_noise
     * (ref_rate and ref_L unused, no check: nothing to check it for). */
    float ref_rate;
    uint32_t ref_L;
    double ref_noise, check_noise;
    /* The configurations the sweeps try (with every jitter mode): step
     * rates for decoupled and for brute force, and the L of decoupled
     * (regime a grows L along each chain instead). Rates that lose by far
     * in a regime (too biased, or too slow for the budget) are left out. */
    float dec_rates[6];
    int dec_rate_count;
    uint32_t Ls[4];
    int L_count;
    float brute_rates[6];
    int brute_rate_count;
    /* The reference's distance technique (regime e: equiangular MIS, which
     * is unbiased like sigma_s T and far less noisy next to its lamps). */
    dc_distance_sampling ref_distance;
    int ref_unbiased;
} regime;

/*! regime_find() : the regime with this id, or NULL. */
const regime *regime_find(char id);

#endif
