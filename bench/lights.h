/*
 * lights.h - the benchmark's light sources (point, spot and spherical area
 * lights) and the MIS-ready callbacks that sample them: lights_sample()
 * (a dc_light_sample_fn: radiance and pdf apart, delta lights flagged) and
 * lights_pdf() (a dc_light_pdf_fn: the sphere light a direction reaches,
 * and the pdf lights_sample() draws that direction with).
 *
 * Sphere lights are opaque: a sample of one light whose direction meets
 * another sphere light first carries no light. Then every direction has
 * one light it reaches (the first sphere along it), lights_sample() draws
 * it with the pdf lights_pdf() reports, and the library's MIS of light
 * and phase sampling stays unbiased. (The benchmark's lights never hide
 * one another from a point of its media, so this changes none of its
 * images.)
 */
#ifndef BENCH_LIGHTS_H
#define BENCH_LIGHTS_H

#include "decoupled.h"

#define LIGHTS_MAX 16

typedef enum light_kind { LIGHT_POINT, LIGHT_SPHERE, LIGHT_SPOT } light_kind;

/* A point light of intensity value (per steradian); a sphere of radius
 * radius whose surface emits radiance value; or a spot light of intensity
 * value along axis (the unit direction it shines in), falling off
 * smoothly (a smoothstep in the cosine) from cos_inner to nothing at
 * cos_outer. */
typedef struct light {
    light_kind kind;
    float position[3];
    float radius;
    float value[3];
    float axis[3];
    float cos_outer, cos_inner;
} light;

typedef struct light_set {
    int count;
    light lights[LIGHTS_MAX];
} light_set;

/*! light_set_add_point() / light_set_add_sphere() / light_set_add_spot() :
 *  append a light. The spot's axis need not be unit length; its cone is
 *  given by the half-angles in degrees, inner <= outer < 90.
 *  @return 0 when the set is full (or the spot's arguments are invalid). */
int light_set_add_point(light_set *set, const float position[3], const float intensity[3]);
int light_set_add_sphere(light_set *set, const float position[3], float radius, const float radiance[3]);
int light_set_add_spot(light_set *set, const float position[3], const float axis[3], const float intensity[3],
                       float inner_degrees, float outer_degrees);

/*! light_set_has_area() : 1 when the set holds a light that is not a delta
 *  light (a sphere), i.e. one that MIS with phase sampling can help. */
int light_set_has_area(const light_set *set);

/*! spot_falloff() : the spot's factor in [0, 1] toward the unit direction
 *  dir_from_light (from the light to the lit point); 1 for other lights. */
float spot_falloff(const light *l, const float dir_from_light[3]);

/*! lights_sample() : a dc_light_sample_fn over a light_set (user). u[0]
 *  picks one light with probability proportional to its unoccluded
 *  irradiance at P (luminance; a spot's falloff included, so a spot is
 *  never picked where it does not shine); u[1], u[2] a direction inside the
 *  cone a sphere light subtends (uniform: pdf 1 / solid angle). The pdf
 *  reported is the choice probability times the direction's (point and
 *  spot lights: DC_LIGHT_DELTA, pdf = the choice probability, radiance =
 *  the irradiance I f / r^2 they give at P). */
int lights_sample(void *user, const float P[3], const float u[3], dc_light_query *out);

/*! lights_pdf() : a dc_light_pdf_fn over a light_set (user): the first
 *  sphere light the unit direction dir from P meets, its radiance, the
 *  distance to it and the pdf lights_sample() draws dir with at P. 0 when
 *  dir meets no sphere light (delta lights are never met). */
int lights_pdf(void *user, const float P[3], const float dir[3], dc_light_query *out);

#endif
