/*
 * free_flight.h - delta tracking through one shader instance: an unbiased
 * free-flight distance for the reference path tracer (the library's
 * reference estimator covers single scattering; continuing a path
 * without the piecewise-constant model needs a collision drawn with
 * density sigma_t T). Assumes a grey extinction and an identity transform
 * (object space = world space), which holds for every benchmark medium.
 */
#ifndef BENCH_FREE_FLIGHT_H
#define BENCH_FREE_FLIGHT_H

#include "decoupled.h"
#include "shader_params.h"

/* Per-thread scratch for batched tentative collisions. */
typedef struct free_flight_scratch free_flight_scratch;

free_flight_scratch *free_flight_scratch_create(void);
void free_flight_scratch_destroy(free_flight_scratch *s);

/* A real collision. */
typedef struct free_flight_hit {
    float t;          /* distance along the unit ray direction */
    float weight[3];  /* sigma_s / sigma_t: the path throughput factor */
    float g;
} free_flight_hit;

/*! free_flight_sample() : delta tracking along ray (unit direction) at the
 *  instance's majorant, random numbers from the ray seed.
 *  @return 1 with *hit on a real collision before tmax, 0 when the ray
 *  leaves the medium. */
int free_flight_sample(const shader_instance *si, const dc_ray *ray, free_flight_scratch *s,
                       free_flight_hit *hit);

#endif
