/*
 * lights.c - point and spherical lights.
 */
#include <math.h>
#include <string.h>

#include "lights.h"

#define TWO_PI 6.28318530717958647692f

int light_set_add_point(light_set *set, const float position[3], const float intensity[3])
{
    if (set->count >= LIGHTS_MAX) return 0;
    light *l = &set->lights[set->count++];
    memset(l, 0, sizeof *l);
    l->kind = LIGHT_POINT;
    memcpy(l->position, position, sizeof l->position);
    memcpy(l->value, intensity, sizeof l->value);
    return 1;
}

int light_set_add_sphere(light_set *set, const float position[3], float radius, const float radiance[3])
{
    if (set->count >= LIGHTS_MAX) return 0;
    light *l = &set->lights[set->count++];
    memset(l, 0, sizeof *l);
    l->kind = LIGHT_SPHERE;
    memcpy(l->position, position, sizeof l->position);
    l->radius = radius;
    memcpy(l->value, radiance, sizeof l->value);
    return 1;
}

/* Two unit vectors completing n (unit) to an orthonormal frame. */
static void frame(const float n[3], float t[3], float b[3])
{
    const float s = n[2] >= 0.0f ? 1.0f : -1.0f;
    const float a = -1.0f / (s + n[2]);
    const float c = n[0] * n[1] * a;
    t[0] = 1.0f + s * n[0] * n[0] * a;
    t[1] = s * c;
    t[2] = -s * n[0];
    b[0] = c;
    b[1] = s + n[1] * n[1] * a;
    b[2] = -n[1];
}

/* Luminance-weighted unoccluded irradiance of light l at P (what light
 * selection is proportional to). */
static float light_weight(const light *l, const float P[3])
{
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const float lum = 0.2126f * l->value[0] + 0.7152f * l->value[1] + 0.0722f * l->value[2];
    if (l->kind == LIGHT_POINT) return lum / (d2 > 0.0f ? d2 : 1e-30f);
    const float r2 = l->radius * l->radius;
    return d2 > r2 ? lum * r2 / d2 : 0.0f;
}

int lights_sample(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    const light_set *set = (const light_set *)user;
    if (set->count == 0) return 0;
    /* Choose a light with probability proportional to light_weight(). */
    float w[LIGHTS_MAX], total = 0.0f;
    for (int i = 0; i < set->count; ++i) total += (w[i] = light_weight(&set->lights[i], P));
    if (!(total > 0.0f)) return 0;
    int k = 0;
    float x = u[0] * total;
    while (k + 1 < set->count && (w[k] <= 0.0f || x >= w[k])) x -= w[k++];
    if (!(w[k] > 0.0f)) return 0;
    const light *l = &set->lights[k];
    const float choice = total / w[k]; /* 1 / pdf of the choice */
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float dc2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(dc2 > 0.0f)) return 0;
    const float dc = sqrtf(dc2);
    const float axis[3] = {d[0] / dc, d[1] / dc, d[2] / dc};
    if (l->kind == LIGHT_POINT) {
        memcpy(out->dir, axis, sizeof out->dir);
        out->distance = dc;
        for (int c = 0; c < 3; ++c) out->radiance[c] = choice * l->value[c] / dc2;
        return 1;
    }
    const float r2 = l->radius * l->radius;
    if (!(dc2 > r2)) return 0; /* inside the emitter */
    const float sin2_max = r2 / dc2;
    const float cos_max = sqrtf(1.0f - sin2_max);
    const float one_minus_cos_max = sin2_max / (1.0f + cos_max);
    const float cos_t = 1.0f - u[1] * one_minus_cos_max;
    const float sin_t = sqrtf(fmaxf(0.0f, 1.0f - cos_t * cos_t));
    const float phi = TWO_PI * u[2];
    float t[3], b[3];
    frame(axis, t, b);
    float len2 = 0.0f;
    for (int c = 0; c < 3; ++c) {
        out->dir[c] = cos_t * axis[c] + sin_t * (cosf(phi) * t[c] + sinf(phi) * b[c]);
        len2 += out->dir[c] * out->dir[c];
    }
    const float inv = 1.0f / sqrtf(len2);
    for (int c = 0; c < 3; ++c) out->dir[c] *= inv;
    const float proj = dc * cos_t;
    out->distance = proj - sqrtf(fmaxf(0.0f, r2 - (dc2 - proj * proj)));
    const float solid_angle = TWO_PI * one_minus_cos_max;
    for (int c = 0; c < 3; ++c) out->radiance[c] = choice * l->value[c] * solid_angle;
    return 1;
}
