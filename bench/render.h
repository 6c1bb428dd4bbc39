/*
 * render.h - rendering a scene into an image with one estimator
 * configuration, on one or more threads, with optional multiple scattering
 * (the library's volume path, as dcrender traces it).
 */
#ifndef BENCH_RENDER_H
#define BENCH_RENDER_H

#include <stdint.h>

#include "decoupled.h"
#include "image.h"
#include "scene.h"

#define RENDER_MAX_THREADS 8

/* One estimator configuration. */
typedef struct render_settings {
    dc_estimator estimator;
    float step_rate;        /* camera rays and their shadow rays */
    float indirect_rate;    /* secondary path segments and their shadow rays */
    float shadow_factor;    /* shadow rays' step rate over the rate of the ray they leave
                               (camera and secondary alike); 1 = the same */
    uint32_t light_samples; /* L (decoupled) */
    dc_jitter jitter;
    int max_bounces;        /* scattering events after the first, a hard cap; 0 = single
                               scattering */
    int roulette_depth;     /* from this many bounces on, a path continues with probability
                               min(1, its max-channel throughput) and carries 1 / that
                               (dcrender's integrator.roulette_depth); 0 = never */
    int pixel_center;       /* 1: every camera ray through its pixel centre */
    uint32_t guide_points;  /* decoupled: light-guide points K, 0 = plain sigma_s T pdf */
    float guide_step_rate;  /* decoupled: the guide's shadow step rate relative to step_rate */
    int light_mis;          /* decoupled: also light each point by a phase-sampled direction that
                               reaches a sphere light (lights_pdf), power heuristic */
    dc_distance_sampling distance_sampling; /* decoupled: sigma_s T alone, or one-sample MIS with
                                               equiangular sampling toward the light sample */
    dc_transmittance_method shadow_transmittance; /* the shadow rays of every ray of the path
                                                     (dc_estimate_options.shadow_transmittance):
                                                     marched at shadow_factor (default), ratio
                                                     tracking or unbiased ray marching (its comb
                                                     size scaled by shadow_factor) */
    uint32_t free_flight_depth; /* from this bounce on, continuing rays by free flight (0: never) */
    uint32_t lod_bounce[DC_PATH_LOD_BOUNCES]; /* levels of detail of the continuing rays by bounce
                                                 (dc_path_options.lod_bounce); all 0: none */
} render_settings;

/*! render_settings_init() : decoupled, rate 1 (shadow rays too), L 1, per-step jitter,
 *  single scattering (no roulette), random positions in the pixel, no light guide
 *  (guide step rate at the library's default), light sampling alone (no
 *  MIS with phase sampling), distances from sigma_s T alone, shadow rays
 *  marched. */
void render_settings_init(render_settings *rs);

/* Per-thread buffers for rendering one scene, kept warm across passes. */
typedef struct renderer {
    const scene *sc;
    int threads;
    dc_segments *seg[RENDER_MAX_THREADS];
    dc_lights *lights;     /* the scene's lights, light samples alone */
    dc_lights *lights_mis; /* the same, with MIS of light and phase samples */
    dc_stats stats;      /* of the last pass, summed over threads */
    double cpu_seconds;  /* of the last pass, summed over threads */
    double wall_seconds; /* of the last pass */
} renderer;

/*! renderer_create() : buffers for threads (1..RENDER_MAX_THREADS) threads. */
dc_status renderer_create(renderer *r, const scene *sc, int threads);
void renderer_destroy(renderer *r);

/*! render_pass() : add samples [first, first + count) of every pixel to
 *  img (sample s of pixel p always gets the same random numbers for a given
 *  seed; film positions from film_samples.h). With one thread the work
 *  runs on the calling thread.
 *  @return DC_OK or the first failure. */
dc_status render_pass(renderer *r, const render_settings *rs, uint64_t seed, uint32_t first, uint32_t count,
                      image *img);

/*! render_sample() : radiance of one camera ray (its whole path), on
 *  thread slot tid of r. The camera ray takes rs->light_samples; rays that
 *  continue a path take one light sample and march at rs->indirect_rate,
 *  as dcrender's indirect rays do. Exposed for the sections that count
 *  per-ray work. */
dc_status render_sample(const renderer *r, int tid, const render_settings *rs, const dc_ray *camera_ray,
                        float radiance[3]);

/*! bench_hash() : a 64-bit mix (splitmix64 finaliser) for deriving seeds. */
uint64_t bench_hash(uint64_t x);

#endif
