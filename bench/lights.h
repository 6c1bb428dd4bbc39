/*
 * lights.h - the benchmark's light sources (point lights and spherical area
 * lights) and the dc_light_fn that samples them.
 */
#ifndef BENCH_LIGHTS_H
#define BENCH_LIGHTS_H

#include "decoupled.h"

#define LIGHTS_MAX 16

typedef enum light_kind { LIGHT_POINT, LIGHT_SPHERE } light_kind;

/* A point light of intensity value (per steradian), or a sphere of radius
 * radius whose surface emits radiance value. */
typedef struct light {
    light_kind kind;
    float position[3];
    float radius;
    float value[3];
} light;

typedef struct light_set {
    int count;
    light lights[LIGHTS_MAX];
} light_set;

/*! light_set_add_point() / light_set_add_sphere() : append a light.
 *  @return 0 when the set is full. */
int light_set_add_point(light_set *set, const float position[3], const float intensity[3]);
int light_set_add_sphere(light_set *set, const float position[3], float radius, const float radiance[3]);

/*! lights_sample() : a dc_light_fn over a light_set (user). u[0] picks one
 *  light with probability proportional to its unoccluded irradiance at P
 *  (luminance), u[1], u[2] a direction inside the cone a sphere light
 *  subtends (pdf 1 / solid angle); the radiance is divided by both pdfs. */
int lights_sample(void *user, const float P[3], const float u[3], dc_light_sample *out);

#endif
