/*
 * lights.c - point, spot and spherical lights, sampled with radiance and
 * pdf apart.
 */
#include <math.h>
#include <string.h>

#include "lights.h"

#define TWO_PI 6.28318530717958647692f
#define DEG_TO_RAD 0.01745329251994329577f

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

int light_set_add_spot(light_set *set, const float position[3], const float axis[3], const float intensity[3],
                       float inner_degrees, float outer_degrees)
{
    const float len = sqrtf(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (set->count >= LIGHTS_MAX || !(len > 0.0f) || !(inner_degrees >= 0.0f) || !(inner_degrees <= outer_degrees) ||
        !(outer_degrees < 90.0f))
        return 0;
    light *l = &set->lights[set->count++];
    memset(l, 0, sizeof *l);
    l->kind = LIGHT_SPOT;
    memcpy(l->position, position, sizeof l->position);
    memcpy(l->value, intensity, sizeof l->value);
    for (int k = 0; k < 3; ++k) l->axis[k] = axis[k] / len;
    l->cos_outer = cosf(outer_degrees * DEG_TO_RAD);
    l->cos_inner = cosf(inner_degrees * DEG_TO_RAD);
    return 1;
}

int light_set_has_area(const light_set *set)
{
    for (int i = 0; i < set->count; ++i)
        if (set->lights[i].kind == LIGHT_SPHERE) return 1;
    return 0;
}

float spot_falloff(const light *l, const float dir_from_light[3])
{
    if (l->kind != LIGHT_SPOT) return 1.0f;
    const float c = dir_from_light[0] * l->axis[0] + dir_from_light[1] * l->axis[1] + dir_from_light[2] * l->axis[2];
    if (!(c > l->cos_outer)) return 0.0f;
    if (!(l->cos_inner > l->cos_outer) || c >= l->cos_inner) return 1.0f;
    const float x = (c - l->cos_outer) / (l->cos_inner - l->cos_outer);
    return x * x * (3.0f - 2.0f * x);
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

static float luminance(const float v[3]) { return 0.2126f * v[0] + 0.7152f * v[1] + 0.0722f * v[2]; }

/* Luminance-weighted unoccluded irradiance of light l at P (what light
 * selection is proportional to). */
static float light_weight(const light *l, const float P[3])
{
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const float lum = luminance(l->value);
    if (l->kind == LIGHT_SPHERE) {
        const float r2 = l->radius * l->radius;
        return d2 > r2 ? lum * r2 / d2 : 0.0f;
    }
    if (!(d2 > 0.0f)) return 0.0f;
    float falloff = 1.0f;
    if (l->kind == LIGHT_SPOT) {
        const float inv = -1.0f / sqrtf(d2);
        const float from[3] = {d[0] * inv, d[1] * inv, d[2] * inv};
        falloff = spot_falloff(l, from);
    }
    return lum * falloff / d2;
}

/* Solid angle of sphere light l seen from P at squared centre distance
 * dc2 (> r^2): 2 pi (1 - cos theta_max), without cancellation. */
static float sphere_solid_angle(const light *l, float dc2)
{
    const float sin2_max = l->radius * l->radius / dc2;
    return TWO_PI * sin2_max / (1.0f + sqrtf(1.0f - sin2_max));
}

/* Distance along the unit dir from P to the nearer intersection with the
 * sphere light l, or -1 when dir misses it (or P is inside). */
static float sphere_hit(const light *l, const float P[3], const float dir[3])
{
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float dc2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], r2 = l->radius * l->radius;
    if (!(dc2 > r2)) return -1.0f;
    const float proj = d[0] * dir[0] + d[1] * dir[1] + d[2] * dir[2];
    const float disc = r2 - (dc2 - proj * proj);
    if (!(proj > 0.0f) || !(disc >= 0.0f)) return -1.0f;
    return proj - sqrtf(disc);
}

/* Whether a sphere light other than skip lies on the segment from P along
 * dir of length distance. */
static int hidden_by_sphere(const light_set *set, int skip, const float P[3], const float dir[3], float distance)
{
    for (int i = 0; i < set->count; ++i) {
        if (i == skip || set->lights[i].kind != LIGHT_SPHERE) continue;
        const float t = sphere_hit(&set->lights[i], P, dir);
        if (t >= 0.0f && t < distance) return 1;
    }
    return 0;
}

int lights_sample(void *user, const float P[3], const float u[3], dc_light_query *out)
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
    const float choice = w[k] / total; /* pdf of the choice */
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float dc2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (!(dc2 > 0.0f)) return 0;
    const float dc = sqrtf(dc2);
    const float axis[3] = {d[0] / dc, d[1] / dc, d[2] / dc};
    if (l->kind != LIGHT_SPHERE) {
        if (hidden_by_sphere(set, -1, P, axis, dc)) return 0;
        const float from[3] = {-axis[0], -axis[1], -axis[2]};
        const float falloff = spot_falloff(l, from);
        memcpy(out->dir, axis, sizeof out->dir);
        out->distance = dc;
        for (int c = 0; c < 3; ++c) out->radiance[c] = l->value[c] * falloff / dc2;
        out->pdf = choice;
        out->flags = DC_LIGHT_DELTA;
        return 1;
    }
    const float r2 = l->radius * l->radius;
    if (!(dc2 > r2)) return 0; /* inside the emitter */
    const float solid_angle = sphere_solid_angle(l, dc2);
    const float cos_t = 1.0f - u[1] * (solid_angle / TWO_PI);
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
    if (hidden_by_sphere(set, k, P, out->dir, out->distance)) return 0;
    memcpy(out->radiance, l->value, sizeof out->radiance);
    out->pdf = choice / solid_angle;
    out->flags = 0;
    return 1;
}

int lights_pdf(void *user, const float P[3], const float dir[3], dc_light_query *out)
{
    const light_set *set = (const light_set *)user;
    int k = -1;
    float nearest = INFINITY;
    for (int i = 0; i < set->count; ++i) {
        if (set->lights[i].kind != LIGHT_SPHERE) continue;
        const float t = sphere_hit(&set->lights[i], P, dir);
        if (t >= 0.0f && t < nearest) {
            nearest = t;
            k = i;
        }
    }
    if (k < 0) return 0;
    float total = 0.0f;
    for (int i = 0; i < set->count; ++i) total += light_weight(&set->lights[i], P);
    const light *l = &set->lights[k];
    const float wk = light_weight(l, P);
    if (!(total > 0.0f) || !(wk > 0.0f)) return 0;
    const float d[3] = {l->position[0] - P[0], l->position[1] - P[1], l->position[2] - P[2]};
    const float dc2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    memcpy(out->dir, dir, sizeof out->dir);
    out->distance = nearest;
    memcpy(out->radiance, l->value, sizeof out->radiance);
    out->pdf = wk / total / sphere_solid_angle(l, dc2);
    out->flags = 0;
    return 1;
}
