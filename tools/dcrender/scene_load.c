/*
 * scene_load.c - JSON scene file -> scene (see docs/SCENE.md for the format).
 *
 * Parsing is strict: syntax errors carry line and column, unknown keys and
 * wrong types are errors, numbers must be finite, in range and neither
 * overflow nor underflow, and so must what is derived from them at load
 * (light radiance, a sphere light's R^2 and area, the camera's frame).
 * Volumes are created in a dc_context with the parameter values converted
 * to the types the shader declares, and the context is committed before
 * returning.
 */
#include <errno.h>  /* errno */
#include <float.h>  /* FLT_MIN */
#include <math.h>   /* cosf, isfinite, fabsf */
#include <stdio.h>  /* fopen, snprintf */
#include <stdlib.h> /* calloc, free */
#include <string.h> /* strcmp, strrchr, strerror */
#include <sys/stat.h> /* stat */

#include <jansson.h>

#include "frames.h"
#include "geometry.h"
#include "json_fields.h"
#include "scene.h"
#include "transform.h"

#define PI_F 3.14159265358979f
#define DEG_TO_RAD (PI_F / 180.0f)

/* What the loader carries around. */
typedef struct loader {
    json_reader r;
    char dir[1024]; /* folder of the scene file, "" for the current one */
    scene *sc;
    const scene_load_options *opt; /* may be NULL */
} loader;

static int v3_finite(vec3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* Unit vector along a finite v, without overflow or underflow on the way
 * (scaled by its largest component first). @return 0 when v is zero. */
static int unit_vector(vec3 v, vec3 *out)
{
    float m = fmaxf(fabsf(v.x), fmaxf(fabsf(v.y), fabsf(v.z)));
    if (!(m > 0.0f) || !isfinite(m)) return 0;
    vec3 w = v3_scale(v, 1.0f / m);
    if (!v3_finite(w)) return 0; /* 1/m overflowed: m is subnormal */
    *out = v3_normalize(w);
    return 1;
}

/* dir/path unless path is absolute or dir is empty. */
static int join_path(const loader *ld, const char *path, char *out, size_t size)
{
    int n = (path[0] == '/' || ld->dir[0] == '\0')
                ? snprintf(out, size, "%s", path)
                : snprintf(out, size, "%s/%s", ld->dir, path);
    return (n < 0 || (size_t)n >= size) ? -1 : 0;
}

/*==== Camera ==============================================================*/

static int load_camera(loader *ld, const json_t *j)
{
    static const char *const keys[] = {"type", "position", "look_at", "up", "fov", "width",
                                       "height", "handedness", "shutter", NULL};
    static const char *const types[] = {"perspective", "orthographic", NULL};
    static const char *const hands[] = {"right", "left", NULL};
    const json_reader *r = &ld->r;
    camera *c = &ld->sc->camera;
    if (jr_object(r, j, "camera", keys)) return -1;
    int kind = CAMERA_PERSPECTIVE, hand = 0;
    c->up = v3(0, 1, 0);
    if (jr_enum(r, j, "type", "camera", JR_OPTIONAL, types, &kind) ||
        jr_vec3(r, j, "position", "camera", JR_REQUIRED, JR_ANY, &c->position) ||
        jr_vec3(r, j, "look_at", "camera", JR_REQUIRED, JR_ANY, &c->look_at) ||
        jr_vec3(r, j, "up", "camera", JR_OPTIONAL, JR_ANY, &c->up) ||
        jr_enum(r, j, "handedness", "camera", JR_OPTIONAL, hands, &hand))
        return -1;
    c->kind = (camera_kind)kind;
    c->left_handed = hand == 1;
    c->shutter[0] = c->shutter[1] = 0.0f;
    const json_t *shutter = json_object_get(j, "shutter");
    if (shutter) {
        if (!json_is_array(shutter) || json_array_size(shutter) != 2)
            return jr_fail(r, "camera.shutter", "expected an array of 2 numbers [open, close], got %s",
                           jr_type_name(shutter));
        for (size_t i = 0; i < 2; ++i)
            if (jr_number_value(r, json_array_get(shutter, i), "camera.shutter", JR_ANY, &c->shutter[i]))
                return -1;
        if (!(c->shutter[0] <= c->shutter[1]))
            return jr_fail(r, "camera.shutter", "opens at %g, after it closes at %g", (double)c->shutter[0],
                           (double)c->shutter[1]);
    }
    if (c->kind == CAMERA_PERSPECTIVE) {
        if (json_object_get(j, "width") || json_object_get(j, "height"))
            return jr_fail(r, "camera", "'width' and 'height' belong to an orthographic camera "
                                        "(a perspective camera takes 'fov')");
        jr_range fov = {0.0, 179.0, 1};
        if (jr_float(r, j, "fov", "camera", JR_REQUIRED, fov, &c->fov_degrees)) return -1;
    } else {
        if (json_object_get(j, "fov"))
            return jr_fail(r, "camera", "'fov' belongs to a perspective camera "
                                        "(an orthographic camera takes 'width' and 'height')");
        if (jr_float(r, j, "width", "camera", JR_REQUIRED, JR_POSITIVE, &c->view_width) ||
            jr_float(r, j, "height", "camera", JR_REQUIRED, JR_POSITIVE, &c->view_height))
            return -1;
    }
    vec3 f = v3_sub(c->look_at, c->position);
    if (!v3_finite(f))
        return jr_fail(r, "camera",
                       "'look_at' - 'position' = [%g, %g, %g] overflows single precision: the "
                       "camera's coordinates are too large",
                       (double)f.x, (double)f.y, (double)f.z);
    if (!unit_vector(f, &c->forward))
        return jr_fail(r, "camera", "'look_at' must differ from 'position'");
    vec3 up;
    if (!unit_vector(c->up, &up)) return jr_fail(r, "camera", "'up' has zero length");
    vec3 side = c->left_handed ? v3_cross(up, c->forward) : v3_cross(c->forward, up);
    if (!(v3_length(side) > 1e-6f))
        return jr_fail(r, "camera", "'up' must not be parallel to the viewing direction");
    c->right = v3_normalize(side);
    c->true_up = c->left_handed ? v3_cross(c->forward, c->right) : v3_cross(c->right, c->forward);
    return 0;
}

/*==== Film ================================================================*/

static int load_film(loader *ld, const json_t *j)
{
    static const char *const keys[] = {"width", "height", "samples", "pixel_center", "seed",
                                       "crop", "aovs", NULL};
    const json_reader *r = &ld->r;
    film *f = &ld->sc->film;
    if (jr_object(r, j, "film", keys)) return -1;
    f->samples = 1;
    f->seed = 0;
    f->pixel_center = 0;
    f->aovs = 0;
    if (jr_int(r, j, "width", "film", JR_REQUIRED, 1, 1 << 16, &f->width) ||
        jr_int(r, j, "height", "film", JR_REQUIRED, 1, 1 << 16, &f->height) ||
        jr_int(r, j, "samples", "film", JR_OPTIONAL, 1, 1 << 20, &f->samples) ||
        jr_bool(r, j, "pixel_center", "film", JR_OPTIONAL, &f->pixel_center) ||
        jr_bool(r, j, "aovs", "film", JR_OPTIONAL, &f->aovs) ||
        jr_uint64(r, j, "seed", "film", JR_OPTIONAL, &f->seed))
        return -1;
    f->crop[0] = 0;
    f->crop[1] = 0;
    f->crop[2] = f->width;
    f->crop[3] = f->height;
    const json_t *crop = json_object_get(j, "crop");
    if (crop) {
        if (!json_is_array(crop) || json_array_size(crop) != 4)
            return jr_fail(r, "film.crop", "expected an array of 4 integers [x0, y0, x1, y1], got %s",
                           jr_type_name(crop));
        int c[4];
        for (size_t i = 0; i < 4; ++i) {
            const json_t *v = json_array_get(crop, i);
            if (!json_is_integer(v))
                return jr_fail(r, "film.crop", "element %zu: expected an integer, got %s", i,
                               json_is_real(v) ? "a fractional number" : jr_type_name(v));
            long long x = (long long)json_integer_value(v);
            if (x < 0 || x > (1 << 16))
                return jr_fail(r, "film.crop", "element %zu: %lld is out of range", i, x);
            c[i] = (int)x;
        }
        char err[512];
        if (scene_set_crop(ld->sc, c, err, sizeof err))
            return jr_fail(r, "film.crop", "%s", err);
    }
    return 0;
}

int scene_set_crop(scene *sc, const int crop[4], char *err, size_t err_size)
{
    const film *f = &sc->film;
    if (!(crop[0] >= 0 && crop[1] >= 0 && crop[0] < crop[2] && crop[1] < crop[3] &&
          crop[2] <= f->width && crop[3] <= f->height)) {
        snprintf(err, err_size,
                 "crop window [%d, %d, %d, %d] must satisfy 0 <= x0 < x1 <= %d and "
                 "0 <= y0 < y1 <= %d",
                 crop[0], crop[1], crop[2], crop[3], f->width, f->height);
        return -1;
    }
    memcpy(sc->film.crop, crop, sizeof sc->film.crop);
    return 0;
}

/*==== Integrator ==========================================================*/

/* integrator.lod_bounce: 1 to DC_PATH_LOD_BOUNCES levels of detail in
 * [0, DC_LOD_MAX] for bounces 1, 2, ...; the last one holds for the
 * bounces past the list. Absent: all 0. */
static int load_lod_bounce(const json_reader *r, const json_t *j, uint32_t out[DC_PATH_LOD_BOUNCES])
{
    const json_t *a = json_object_get(j, "lod_bounce");
    if (!a) return 0;
    const size_t n = json_is_array(a) ? json_array_size(a) : 0;
    if (n < 1 || n > DC_PATH_LOD_BOUNCES)
        return jr_fail(r, "integrator.lod_bounce", "expected an array of 1 to %d integers, got %s of %zu",
                       DC_PATH_LOD_BOUNCES, jr_type_name(a), n);
    for (size_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k) {
        const json_t *v = json_array_get(a, k < n ? k : n - 1);
        if (!json_is_integer(v) || json_integer_value(v) < 0 || json_integer_value(v) > DC_LOD_MAX)
            return jr_fail(r, "integrator.lod_bounce", "element %zu: expected an integer in [0, %d], got %s",
                           k < n ? k : n - 1, DC_LOD_MAX, jr_type_name(v));
        out[k] = (uint32_t)json_integer_value(v);
    }
    return 0;
}

static int load_integrator(loader *ld, const json_t *j)
{
    static const char *const keys[] = {"estimator", "step_rate", "shadow_step_rate",
                                       "indirect_step_rate", "light_samples", "jitter",
                                       "max_bounces", "max_mirror_depth", "distance_sampling",
                                       "light_mis", "roulette_depth", "free_flight_depth", "indirect_samples",
                                       "sampler", "lod_bounce", NULL};
    /* Index = dc_estimator / dc_jitter value. */
    static const char *const estimators[] = {"decoupled", "brute_force", "reference", NULL};
    static const char *const jitters[] = {"per_step", "per_ray", "midpoint", NULL};
    static const char *const distances[] = {"scatter", "equiangular", NULL}; /* dc_distance_sampling */
    static const char *const samplers[] = {"library", "sobol", NULL};
    const json_reader *r = &ld->r;
    integrator *in = &ld->sc->integrator;
    int estimator = DC_ESTIMATOR_DECOUPLED, jitter = DC_JITTER_PER_STEP;
    int light_samples = 1, distance = DC_DISTANCE_SCATTER, sampler = SAMPLER_LIBRARY;
    in->light_mis = 1;
    in->step_rate = 1.0f;
    in->max_bounces = 0;
    in->roulette_depth = 8;
    in->free_flight_depth = 0;
    in->indirect_samples = 1;
    in->max_mirror_depth = 4;
    if (j) {
        jr_range rate = {0.0, 1e4, 1};
        if (jr_object(r, j, "integrator", keys) ||
            jr_enum(r, j, "estimator", "integrator", JR_OPTIONAL, estimators, &estimator) ||
            jr_float(r, j, "step_rate", "integrator", JR_OPTIONAL, rate, &in->step_rate))
            return -1;
        in->shadow_step_rate = in->step_rate;
        in->indirect_step_rate = 0.25f * in->step_rate;
        if (jr_float(r, j, "shadow_step_rate", "integrator", JR_OPTIONAL, rate,
                     &in->shadow_step_rate) ||
            jr_float(r, j, "indirect_step_rate", "integrator", JR_OPTIONAL, rate,
                     &in->indirect_step_rate) ||
            jr_int(r, j, "light_samples", "integrator", JR_OPTIONAL, 1, 4096, &light_samples) ||
            jr_enum(r, j, "jitter", "integrator", JR_OPTIONAL, jitters, &jitter) ||
            jr_int(r, j, "max_bounces", "integrator", JR_OPTIONAL, 0, 1024, &in->max_bounces) ||
            jr_int(r, j, "roulette_depth", "integrator", JR_OPTIONAL, 1, 1024, &in->roulette_depth) ||
            jr_int(r, j, "free_flight_depth", "integrator", JR_OPTIONAL, 0, 1024, &in->free_flight_depth) ||
            jr_int(r, j, "indirect_samples", "integrator", JR_OPTIONAL, 1, INDIRECT_SAMPLES_MAX,
                   &in->indirect_samples) ||
            jr_int(r, j, "max_mirror_depth", "integrator", JR_OPTIONAL, 0, 64,
                   &in->max_mirror_depth) ||
            jr_enum(r, j, "distance_sampling", "integrator", JR_OPTIONAL, distances, &distance) ||
            jr_bool(r, j, "light_mis", "integrator", JR_OPTIONAL, &in->light_mis) ||
            jr_enum(r, j, "sampler", "integrator", JR_OPTIONAL, samplers, &sampler) ||
            load_lod_bounce(r, j, in->lod_bounce))
            return -1;
    } else {
        in->shadow_step_rate = in->step_rate;
        in->indirect_step_rate = 0.25f * in->step_rate;
    }
    in->estimator = (dc_estimator)estimator;
    in->jitter = (dc_jitter)jitter;
    in->light_samples = (uint32_t)light_samples;
    in->distance_sampling = (dc_distance_sampling)distance;
    in->sampler = sampler == SAMPLER_SOBOL ? SAMPLER_SOBOL : SAMPLER_LIBRARY;
    return 0;
}

/*==== Lights ==============================================================*/

/* A light's strength (its colour times the key that scales it) as the
 * library's dc_light.color; refused where it overflows single precision. */
static int light_color(const json_reader *r, const json_t *j, const char *where, const char *key, float scale,
                       float peak_factor, dc_light *l)
{
    vec3 color = v3(1, 1, 1);
    if (jr_color(r, j, "color", where, JR_OPTIONAL, JR_NON_NEGATIVE, &color)) return -1;
    const vec3 value = v3_scale(color, scale);
    if (!v3_finite(value) || !v3_finite(v3_scale(value, peak_factor)))
        return jr_fail(r, where,
                       "'color' [%g, %g, %g] times '%s' %g overflows single precision (the "
                       "light would be infinite)",
                       (double)color.x, (double)color.y, (double)color.z, key, (double)scale);
    v3_store(value, l->color);
    return 0;
}

/* An area light's radiance: 'radiance', or 'power' over its emitting area
 * (a Lambertian emitter of area A and radiance L emits pi L A). */
static int area_radiance(const json_reader *r, const json_t *j, const char *where, float area, float *scale,
                         const char **key)
{
    int has_radiance = json_object_get(j, "radiance") != NULL;
    int has_power = json_object_get(j, "power") != NULL;
    if (has_radiance == has_power)
        return jr_fail(r, where, "an area light takes exactly one of 'radiance' and 'power'");
    *key = has_radiance ? "radiance" : "power";
    if (has_radiance) return jr_float(r, j, "radiance", where, JR_REQUIRED, JR_NON_NEGATIVE, scale);
    float power;
    if (jr_float(r, j, "power", where, JR_REQUIRED, JR_NON_NEGATIVE, &power)) return -1;
    *scale = power / (PI_F * area);
    if (!isfinite(*scale))
        return jr_fail(r, where, "'power' %g over an area of %g gives a radiance that overflows single precision",
                       (double)power, (double)area);
    return 0;
}

static int load_light(loader *ld, const json_t *j, const char *where, dc_light *l)
{
    static const char *const types[] = {"point", "spot", "distant", "sphere", "quad", "environment", NULL};
    static const dc_light_type library_type[] = {DC_LIGHT_POINT, DC_LIGHT_SPOT, DC_LIGHT_DISTANT,
                                                 DC_LIGHT_SPHERE, DC_LIGHT_QUAD, DC_LIGHT_ENVIRONMENT};
    static const char *const point_keys[] = {"type", "position", "color", "intensity", "group", NULL};
    static const char *const spot_keys[] = {"type", "position", "look_at", "direction",
                                            "color", "intensity", "inner_angle",
                                            "outer_angle", "group", NULL};
    static const char *const distant_keys[] = {"type", "direction", "color", "irradiance", "angle", "group", NULL};
    static const char *const sphere_keys[] = {"type", "position", "radius", "color",
                                              "radiance", "power", "group", NULL};
    static const char *const quad_keys[] = {"type", "position", "edge0", "edge1", "two_sided", "color",
                                            "radiance", "power", "group", NULL};
    static const char *const environment_keys[] = {"type", "color", "radiance", "group", NULL};
    const json_reader *r = &ld->r;
    if (!json_is_object(j)) return jr_fail(r, where, "expected an object, got %s", jr_type_name(j));
    int kind;
    if (jr_enum(r, j, "type", where, JR_REQUIRED, types, &kind)) return -1;
    dc_light_init(l, library_type[kind]);
    int group = 0;
    if (jr_int(r, j, "group", where, JR_OPTIONAL, 0, DC_MAX_LIGHT_GROUPS - 1, &group)) return -1;
    l->group = (uint32_t)group;
    float scale = 1.0f, peak = 1.0f;
    const char *key = "intensity";
    vec3 p, d;
    switch (l->type) {
    case DC_LIGHT_POINT:
        if (jr_object(r, j, where, point_keys) ||
            jr_vec3(r, j, "position", where, JR_REQUIRED, JR_ANY, &p) ||
            jr_float(r, j, "intensity", where, JR_REQUIRED, JR_NON_NEGATIVE, &scale))
            return -1;
        v3_store(p, l->position);
        break;
    case DC_LIGHT_SPOT: {
        if (jr_object(r, j, where, spot_keys) ||
            jr_vec3(r, j, "position", where, JR_REQUIRED, JR_ANY, &p) ||
            jr_float(r, j, "intensity", where, JR_REQUIRED, JR_NON_NEGATIVE, &scale))
            return -1;
        v3_store(p, l->position);
        int has_look = json_object_get(j, "look_at") != NULL;
        int has_dir = json_object_get(j, "direction") != NULL;
        if (has_look == has_dir)
            return jr_fail(r, where, "a spot light takes exactly one of 'look_at' and 'direction'");
        if (has_look) {
            vec3 at;
            if (jr_vec3(r, j, "look_at", where, JR_REQUIRED, JR_ANY, &at)) return -1;
            d = v3_sub(at, p);
        } else if (jr_vec3(r, j, "direction", where, JR_REQUIRED, JR_ANY, &d)) {
            return -1;
        }
        if (!v3_finite(d))
            return jr_fail(r, where, "the spot light's axis 'look_at' - 'position' overflows "
                                     "single precision");
        vec3 axis;
        if (!unit_vector(d, &axis)) return jr_fail(r, where, "the spot light's axis has zero length");
        v3_store(axis, l->direction);
        jr_range angle = {0.0, 90.0, 1};
        float outer, inner;
        if (jr_float(r, j, "outer_angle", where, JR_REQUIRED, angle, &outer)) return -1;
        inner = outer;
        jr_range inner_range = {0.0, outer, 0};
        if (jr_float(r, j, "inner_angle", where, JR_OPTIONAL, inner_range, &inner)) return -1;
        l->angle = outer * DEG_TO_RAD;
        l->inner_angle = inner * DEG_TO_RAD;
        if (l->inner_angle > l->angle) l->inner_angle = l->angle; /* rounding of equal angles */
        break;
    }
    case DC_LIGHT_DISTANT: {
        key = "irradiance";
        float angle = 0.0f;
        jr_range angle_range = {0.0, 90.0, 0};
        if (jr_object(r, j, where, distant_keys) ||
            jr_vec3(r, j, "direction", where, JR_REQUIRED, JR_ANY, &d) ||
            jr_float(r, j, "irradiance", where, JR_REQUIRED, JR_NON_NEGATIVE, &scale) ||
            jr_float(r, j, "angle", where, JR_OPTIONAL, angle_range, &angle))
            return -1;
        if (!(angle < 90.0f)) return jr_fail(r, where, "'angle' %g is not below 90 degrees", (double)angle);
        vec3 axis;
        if (!unit_vector(d, &axis)) return jr_fail(r, where, "'direction' has zero length");
        v3_store(axis, l->direction);
        l->angle = angle * DEG_TO_RAD;
        if (l->angle > 0.0f) peak = 1.0f / (PI_F * sinf(l->angle) * sinf(l->angle)); /* its radiance */
        break;
    }
    case DC_LIGHT_SPHERE: {
        if (jr_object(r, j, where, sphere_keys) ||
            jr_vec3(r, j, "position", where, JR_REQUIRED, JR_ANY, &p) ||
            jr_float(r, j, "radius", where, JR_REQUIRED, JR_POSITIVE, &l->radius))
            return -1;
        v3_store(p, l->position);
        /* R^2 must be a normal float (not 0, not Inf), and so must the area. */
        float r2 = l->radius * l->radius, area = 4.0f * PI_F * r2;
        if (!(r2 >= FLT_MIN) || !isfinite(area))
            return jr_fail(r, where, "'radius' %g is too %s: its square %g %s single precision",
                           (double)l->radius, r2 >= FLT_MIN ? "large" : "small", (double)r2,
                           r2 >= FLT_MIN ? "overflows" : "underflows");
        if (area_radiance(r, j, where, area, &scale, &key)) return -1;
        peak = 2.0f * PI_F; /* a sample carries up to 2 pi times the radiance */
        break;
    }
    case DC_LIGHT_QUAD: {
        vec3 e0, e1;
        int two_sided = 0;
        if (jr_object(r, j, where, quad_keys) ||
            jr_vec3(r, j, "position", where, JR_REQUIRED, JR_ANY, &p) ||
            jr_vec3(r, j, "edge0", where, JR_REQUIRED, JR_ANY, &e0) ||
            jr_vec3(r, j, "edge1", where, JR_REQUIRED, JR_ANY, &e1) ||
            jr_bool(r, j, "two_sided", where, JR_OPTIONAL, &two_sided))
            return -1;
        const vec3 n = v3_cross(e0, e1);
        const float area = sqrtf(v3_dot(n, n));
        if (!(area >= FLT_MIN) || !isfinite(area))
            return jr_fail(r, where, "'edge0' and 'edge1' span an area of %g: they must not be parallel or "
                                     "overflow single precision",
                           (double)area);
        v3_store(p, l->position);
        v3_store(e0, l->edge0);
        v3_store(e1, l->edge1);
        l->flags = two_sided ? DC_LIGHT_TWO_SIDED : 0u;
        if (area_radiance(r, j, where, two_sided ? 2.0f * area : area, &scale, &key)) return -1;
        break;
    }
    case DC_LIGHT_ENVIRONMENT:
        key = "radiance";
        if (jr_object(r, j, where, environment_keys) ||
            jr_float(r, j, "radiance", where, JR_REQUIRED, JR_NON_NEGATIVE, &scale))
            return -1;
        peak = 4.0f * PI_F;
        break;
    }
    return light_color(r, j, where, key, scale, peak, l);
}

/*==== Surfaces ============================================================*/

static int load_surface(loader *ld, const json_t *j, const char *where, surface *s)
{
    static const char *const types[] = {"plane", "sphere", "box", NULL};
    static const char *const plane_keys[] = {"type", "point", "normal", "diffuse", "emission",
                                             "mirror", NULL};
    static const char *const sphere_keys[] = {"type", "center", "radius", "diffuse",
                                              "emission", "mirror", NULL};
    static const char *const box_keys[] = {"type", "lower", "upper", "diffuse", "emission",
                                           "mirror", NULL};
    const json_reader *r = &ld->r;
    if (!json_is_object(j)) return jr_fail(r, where, "expected an object, got %s", jr_type_name(j));
    int kind;
    if (jr_enum(r, j, "type", where, JR_REQUIRED, types, &kind)) return -1;
    s->kind = (surface_kind)kind;
    switch (s->kind) {
    case SURFACE_PLANE: {
        vec3 n;
        if (jr_object(r, j, where, plane_keys) ||
            jr_vec3(r, j, "point", where, JR_REQUIRED, JR_ANY, &s->point) ||
            jr_vec3(r, j, "normal", where, JR_REQUIRED, JR_ANY, &n))
            return -1;
        if (!unit_vector(n, &s->normal)) return jr_fail(r, where, "'normal' has zero length");
        break;
    }
    case SURFACE_SPHERE:
        if (jr_object(r, j, where, sphere_keys) ||
            jr_vec3(r, j, "center", where, JR_REQUIRED, JR_ANY, &s->center) ||
            jr_float(r, j, "radius", where, JR_REQUIRED, JR_POSITIVE, &s->radius))
            return -1;
        if (!(s->radius * s->radius >= FLT_MIN) || !isfinite(s->radius * s->radius))
            return jr_fail(r, where, "'radius' %g is too %s: its square %s single precision",
                           (double)s->radius, s->radius > 1.0f ? "large" : "small",
                           s->radius > 1.0f ? "overflows" : "underflows");
        break;
    case SURFACE_BOX:
        if (jr_object(r, j, where, box_keys) ||
            jr_vec3(r, j, "lower", where, JR_REQUIRED, JR_ANY, &s->lower) ||
            jr_vec3(r, j, "upper", where, JR_REQUIRED, JR_ANY, &s->upper))
            return -1;
        if (!(s->lower.x < s->upper.x && s->lower.y < s->upper.y && s->lower.z < s->upper.z))
            return jr_fail(r, where, "'lower' must be below 'upper' on every axis");
        break;
    }
    s->diffuse = v3(0.5f, 0.5f, 0.5f);
    s->emission = v3(0, 0, 0);
    s->mirror = v3(0, 0, 0);
    if (jr_color(r, j, "diffuse", where, JR_OPTIONAL, JR_UNIT, &s->diffuse) ||
        jr_color(r, j, "emission", where, JR_OPTIONAL, JR_NON_NEGATIVE, &s->emission) ||
        jr_color(r, j, "mirror", where, JR_OPTIONAL, JR_UNIT, &s->mirror))
        return -1;
    vec3 total = v3_add(s->diffuse, s->mirror);
    if (v3_max(total) > 1.0f)
        return jr_fail(r, where, "'diffuse' + 'mirror' exceeds 1 in a channel (the surface "
                                 "would reflect more light than it receives)");
    return 0;
}

/*==== Volumes =============================================================*/

/* A file name with a frame pattern: its name at the frame rendered. */
static int frame_file(const loader *ld, const char *what, const char *pattern, char *out,
                      size_t size)
{
    if (!ld->opt || !ld->opt->has_frame)
        return jr_fail(&ld->r, what, "'%s' names one file per frame: render it with --frame N "
                                     "or --frames A-B", pattern);
    if (frame_pattern_expand(pattern, ld->opt->frame, out, size))
        return jr_fail(&ld->r, what, "file name '%s' is too long", pattern);
    return 0;
}

/* One element of a parameter value from JSON, as the declared type wants. */
static int param_element(loader *ld, const json_t *v, const dc_param_desc *p, const char *what,
                         void *dst, char *path_buf, size_t path_size)
{
    const json_reader *r = &ld->r;
    switch (p->type) {
    case DC_PARAM_FLOAT:
        return jr_number_value(r, v, what, JR_ANY, (float *)dst);
    case DC_PARAM_INT:
        if (!json_is_integer(v))
            return jr_fail(r, what, "parameter '%s' is an int: expected an integer, got %s",
                           p->name, json_is_real(v) ? "a fractional number" : jr_type_name(v));
        if (json_integer_value(v) < INT32_MIN || json_integer_value(v) > INT32_MAX)
            return jr_fail(r, what, "%lld does not fit a 32-bit int",
                           (long long)json_integer_value(v));
        *(int32_t *)dst = (int32_t)json_integer_value(v);
        return 0;
    case DC_PARAM_COLOR:
    case DC_PARAM_VECTOR:
    case DC_PARAM_POINT: {
        vec3 x;
        /* A colour may be one number (grey); vectors and points need three. */
        if (jr_vec3_value(r, v, what, JR_ANY, p->type == DC_PARAM_COLOR, &x)) return -1;
        v3_store(x, (float *)dst);
        return 0;
    }
    case DC_PARAM_STRING: {
        if (!json_is_string(v))
            return jr_fail(r, what, "parameter '%s' is a string: got %s", p->name, jr_type_name(v));
        const char *s = json_string_value(v);
        /* File names are relative to the scene file, like plugins. */
        if (p->widget && strcmp(p->widget, "filename") == 0 && s[0] != '\0') {
            char framed[1024];
            const char *pattern = frame_pattern_count(s) ? s : NULL;
            if (pattern && frame_file(ld, what, pattern, framed, sizeof framed)) return -1;
            if (join_path(ld, pattern ? framed : s, path_buf, path_size))
                return jr_fail(r, what, "file name '%s' is too long", s);
            s = path_buf;
            struct stat st;
            if (pattern && stat(s, &st) != 0)
                return jr_fail(r, what, "frame %d: cannot open '%s' (from '%s'): %s",
                               ld->opt->frame, s, pattern, strerror(errno));
        }
        *(const char **)dst = s;
        return 0;
    }
    }
    return jr_fail(r, what, "parameter '%s' has an unknown type %d", p->name, (int)p->type);
}

static size_t param_element_size(dc_param_type type)
{
    switch (type) {
    case DC_PARAM_FLOAT: return sizeof(float);
    case DC_PARAM_INT: return sizeof(int32_t);
    case DC_PARAM_STRING: return sizeof(const char *);
    default: return 3 * sizeof(float);
    }
}

/* Set one parameter from its JSON value; arrays take a JSON array of
 * array_length elements. */
static int load_param(loader *ld, dc_volume *vol, const dc_shader_desc *shader, const char *key,
                      const json_t *v, const char *where)
{
    const json_reader *r = &ld->r;
    char what[300];
    snprintf(what, sizeof what, "%s.params.%s", where, key);
    const dc_param_desc *p = NULL;
    for (uint32_t i = 0; i < shader->param_count; ++i)
        if (strcmp(shader->params[i].name, key) == 0) p = &shader->params[i];
    if (!p) {
        char list[512] = "";
        size_t used = 0;
        for (uint32_t i = 0; i < shader->param_count && used < sizeof list; ++i)
            used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "",
                                     shader->params[i].name);
        return jr_fail(r, what, "shader '%s' has no parameter '%s' (it has: %s)", shader->name,
                       key, list);
    }
    uint32_t n = p->array_length ? p->array_length : 1;
    size_t elem = param_element_size(p->type);
    unsigned char *data = calloc(n, elem);
    char(*paths)[1024] = p->type == DC_PARAM_STRING ? calloc(n, sizeof *paths) : NULL;
    int rc = 0;
    if (!data || (p->type == DC_PARAM_STRING && !paths)) {
        rc = jr_fail(r, what, "out of memory");
    } else if (p->array_length == 0) {
        rc = param_element(ld, v, p, what, data, paths ? paths[0] : NULL, sizeof paths[0]);
    } else if (!json_is_array(v) || json_array_size(v) != n) {
        rc = jr_fail(r, what, "parameter '%s' is an array of %u %s: expected a JSON array of %u "
                              "elements, got %s",
                     p->name, n, dc_param_type_string(p->type), n, jr_type_name(v));
    } else {
        for (uint32_t i = 0; i < n && rc == 0; ++i) {
            char element[320];
            snprintf(element, sizeof element, "%s[%u]", what, i);
            rc = param_element(ld, json_array_get(v, i), p, element, data + i * elem,
                               paths ? paths[i] : NULL, sizeof paths[0]);
        }
    }
    if (rc == 0 && dc_volume_set_param(vol, p->name, p->type, data, n) != DC_OK)
        rc = jr_fail(r, what, "%s", dc_context_last_error_message(ld->sc->ctx));
    free(paths);
    free(data);
    return rc;
}

/* A plugin reference that is a file (as the library tells them apart). */
static int names_file(const char *name)
{
    size_t len = strlen(name);
    return strchr(name, '/') != NULL || (len >= 3 && strcmp(name + len - 3, ".so") == 0);
}

/* "'a', 'b' (--plugin-path), 'c' ($DC_PLUGIN_PATH)": the folders the library
 * searches for NAME.so, for messages. */
static void searched_folders(const loader *ld, char *out, size_t size)
{
    const char *lists[2] = {ld->opt ? ld->opt->plugin_path : NULL, getenv("DC_PLUGIN_PATH")};
    const char *labels[2] = {"plugin path", "$DC_PLUGIN_PATH"};
    size_t used = 0;
    out[0] = '\0';
    for (int k = 0; k < 2; ++k) {
        const char *dirs = lists[k];
        int any = 0;
        for (const char *d = dirs; d && *d;) {
            const char *end = strchr(d, ':');
            int len = end ? (int)(end - d) : (int)strlen(d);
            if (len > 0 && used < size) {
                int w = snprintf(out + used, size - used, "%s'%.*s'", used ? ", " : "", len, d);
                if (w > 0) used += (size_t)w;
                any = 1;
            }
            d = end ? end + 1 : d + len;
        }
        if (any && used < size) {
            int w = snprintf(out + used, size - used, " (%s)", labels[k]);
            if (w > 0) used += (size_t)w;
        }
    }
    if (!out[0]) snprintf(out, size, "none (no --plugin-path and no $DC_PLUGIN_PATH)");
}

/* A volume's "motion": {"times": [t0, t1, ...], "transforms": [T0, T1,
 * ...]}, transforms at increasing shutter times (dc_volume_set_motion). */
static int load_motion(loader *ld, dc_volume *vol, const json_t *j, int has_transform, const char *where)
{
    static const char *const keys[] = {"times", "transforms", NULL};
    const json_reader *r = &ld->r;
    char what[300];
    snprintf(what, sizeof what, "%s.motion", where);
    if (has_transform) return jr_fail(r, what, "give 'transform' or 'motion', not both");
    if (jr_object(r, j, what, keys)) return -1;
    const json_t *times = json_object_get(j, "times"), *xfs = json_object_get(j, "transforms");
    if (!times || !xfs) return jr_fail(r, what, "needs both 'times' and 'transforms'");
    if (!json_is_array(times) || !json_is_array(xfs) || json_array_size(times) != json_array_size(xfs) ||
        json_array_size(times) < 2 || json_array_size(times) > DC_MAX_MOTION_SAMPLES)
        return jr_fail(r, what, "'times' and 'transforms' must be arrays of the same length, 2 to %d",
                       DC_MAX_MOTION_SAMPLES);
    const size_t n = json_array_size(times);
    float t[DC_MAX_MOTION_SAMPLES], m[16 * DC_MAX_MOTION_SAMPLES];
    for (size_t i = 0; i < n; ++i) {
        char item[340];
        snprintf(item, sizeof item, "%s.times[%zu]", what, i);
        if (jr_number_value(r, json_array_get(times, i), item, JR_ANY, &t[i])) return -1;
        if (i > 0 && !(t[i] > t[i - 1])) return jr_fail(r, item, "%g does not follow %g", (double)t[i], (double)t[i - 1]);
        snprintf(item, sizeof item, "%s.transforms[%zu]", what, i);
        if (transform_from_json(r, json_array_get(xfs, i), item, m + 16 * i)) return -1;
    }
    if (dc_volume_set_motion(vol, (uint32_t)n, t, m) != DC_OK)
        return jr_fail(r, what, "%s", dc_context_last_error_message(ld->sc->ctx));
    return 0;
}

static int load_volume(loader *ld, const json_t *j, const char *where, int index)
{
    static const char *const keys[] = {"name", "shader", "plugin", "params", "transform", "motion", "visibility", NULL};
    const json_reader *r = &ld->r;
    dc_context *ctx = ld->sc->ctx;
    if (jr_object(r, j, where, keys)) return -1;
    const char *name = NULL, *shader_name = NULL, *plugin_name = NULL;
    if (jr_string(r, j, "name", where, JR_OPTIONAL, &name) ||
        jr_string(r, j, "shader", where, JR_OPTIONAL, &shader_name) ||
        jr_string(r, j, "plugin", where, JR_OPTIONAL, &plugin_name))
        return -1;
    const int trusted = !(ld->opt && ld->opt->no_scene_plugins);
    if (plugin_name) {
        /* A path (it has a '/' or ends in .so) is relative to the scene
         * file; a bare name is searched on the plugin path. */
        char path[1024];
        int is_path = names_file(plugin_name);
        if (is_path && !trusted)
            return jr_fail(r, where,
                           "'plugin' names the file '%s', and --no-scene-plugins allows only "
                           "plugins found by name on the plugin path (and the built-in shaders)",
                           plugin_name);
        if (is_path) {
            if (join_path(ld, plugin_name, path, sizeof path))
                return jr_fail(r, where, "plugin path '%s' is too long", plugin_name);
        } else {
            snprintf(path, sizeof path, "%s", plugin_name);
        }
        dc_plugin *plugin = NULL;
        if (dc_context_load_plugin(ctx, path, &plugin) != DC_OK)
            return jr_fail(r, where, "%s", dc_context_last_error_message(ctx));
        const dc_plugin_desc *pd = dc_plugin_desc_get(plugin);
        if (!shader_name) {
            if (pd->shader_count != 1)
                return jr_fail(r, where, "plugin '%s' has %u shaders: say which with 'shader'",
                               path, pd->shader_count);
            shader_name = pd->shaders[0]->name;
        }
    }
    if (!shader_name) return jr_fail(r, where, "missing required key 'shader'");
    if (!trusted && !plugin_name && names_file(shader_name))
        return jr_fail(r, where,
                       "'shader' '%s' names a file, and --no-scene-plugins allows only plugins "
                       "found by name on the plugin path (and the built-in shaders)",
                       shader_name);
    dc_volume *vol = NULL;
    if (dc_volume_create(ctx, shader_name, &vol) != DC_OK) {
        if (plugin_name || dc_context_find_shader(ctx, shader_name))
            return jr_fail(r, where, "%s", dc_context_last_error_message(ctx));
        char folders[512];
        searched_folders(ld, folders, sizeof folders);
        return jr_fail(r, where, "%s; folders searched for %s.so: %s",
                       dc_context_last_error_message(ctx), shader_name, folders);
    }
    char label[128];
    snprintf(label, sizeof label, "volumes[%d]", index);
    if (dc_volume_set_name(vol, name ? name : label) != DC_OK)
        return jr_fail(r, where, "%s", dc_context_last_error_message(ctx));
    const dc_shader_desc *shader = dc_context_find_shader(ctx, shader_name);
    if (!shader) return jr_fail(r, where, "shader '%s' is not registered", shader_name);

    const json_t *params = json_object_get(j, "params");
    if (params) {
        char what[300];
        snprintf(what, sizeof what, "%s.params", where);
        if (!json_is_object(params))
            return jr_fail(r, what, "expected an object, got %s", jr_type_name(params));
        const char *key;
        json_t *value;
        json_object_foreach((json_t *)params, key, value) {
            if (load_param(ld, vol, shader, key, value, where)) return -1;
        }
    }
    const json_t *xf = json_object_get(j, "transform");
    if (xf) {
        char what[300];
        snprintf(what, sizeof what, "%s.transform", where);
        float m[16];
        if (transform_from_json(r, xf, what, m)) return -1;
        if (dc_volume_set_transform(vol, m) != DC_OK)
            return jr_fail(r, what, "%s", dc_context_last_error_message(ctx));
    }
    const json_t *motion = json_object_get(j, "motion");
    if (motion && load_motion(ld, vol, motion, xf != NULL, where)) return -1;
    const json_t *vis = json_object_get(j, "visibility");
    if (vis) {
        static const char *const vis_keys[] = {"camera", "shadow", "indirect", NULL};
        char what[300];
        snprintf(what, sizeof what, "%s.visibility", where);
        int seen = 1, shadow = 1, indirect = 1;
        if (jr_object(r, vis, what, vis_keys) || jr_bool(r, vis, "camera", what, JR_OPTIONAL, &seen) ||
            jr_bool(r, vis, "shadow", what, JR_OPTIONAL, &shadow) ||
            jr_bool(r, vis, "indirect", what, JR_OPTIONAL, &indirect))
            return -1;
        const uint32_t flags = (seen ? DC_VISIBLE_CAMERA : 0u) | (shadow ? DC_VISIBLE_SHADOW : 0u) |
                               (indirect ? DC_VISIBLE_INDIRECT : 0u);
        if (dc_volume_set_visibility(vol, flags) != DC_OK)
            return jr_fail(r, what, "%s", dc_context_last_error_message(ctx));
    }
    return 0;
}

/*==== Top level ===========================================================*/

/* Collect messages from dc_context_create(), which has no context to keep them. */
static void capture_error(void *user, dc_status status, const char *message)
{
    (void)status;
    char *buf = (char *)user;
    snprintf(buf, 512, "%s", message);
}

static int load_array(loader *ld, const json_t *root, const char *key, const json_t **out)
{
    *out = json_object_get(root, key);
    if (*out && !json_is_array(*out))
        return jr_fail(&ld->r, key, "expected an array, got %s", jr_type_name(*out));
    return 0;
}

static int load_document(loader *ld, const json_t *root, const scene_load_options *opt)
{
    static const char *const keys[] = {"camera", "film", "background", "integrator", "lights",
                                       "surfaces", "volumes", NULL};
    const json_reader *r = &ld->r;
    scene *sc = ld->sc;
    if (jr_object(r, root, "scene", keys)) return -1;
    const json_t *j = json_object_get(root, "camera");
    if (!j) return jr_fail(r, "scene", "missing required key 'camera'");
    if (load_camera(ld, j)) return -1;
    j = json_object_get(root, "film");
    if (!j) return jr_fail(r, "scene", "missing required key 'film'");
    if (load_film(ld, j)) return -1;
    sc->background = v3(0, 0, 0);
    if (jr_color(r, root, "background", "scene", JR_OPTIONAL, JR_NON_NEGATIVE, &sc->background) ||
        load_integrator(ld, json_object_get(root, "integrator")))
        return -1;

    const json_t *lights, *surfaces, *volumes;
    if (load_array(ld, root, "lights", &lights) || load_array(ld, root, "surfaces", &surfaces) ||
        load_array(ld, root, "volumes", &volumes))
        return -1;
    size_t nl = lights ? json_array_size(lights) : 0;
    size_t ns = surfaces ? json_array_size(surfaces) : 0;
    if (nl > SCENE_MAX_LIGHTS)
        return jr_fail(r, "lights", "%zu lights: at most %d are supported", nl, SCENE_MAX_LIGHTS);
    sc->lights = calloc(nl ? nl : 1, sizeof *sc->lights);
    sc->surfaces = calloc(ns ? ns : 1, sizeof *sc->surfaces);
    if (!sc->lights || !sc->surfaces) return jr_fail(r, "scene", "out of memory");
    char where[64];
    for (size_t i = 0; i < nl; ++i) {
        snprintf(where, sizeof where, "lights[%zu]", i);
        if (load_light(ld, json_array_get(lights, i), where, &sc->lights[i])) return -1;
        sc->light_count = (int)i + 1;
        if ((int)sc->lights[i].group + 1 > sc->light_groups) sc->light_groups = (int)sc->lights[i].group + 1;
    }
    for (size_t i = 0; i < ns; ++i) {
        snprintf(where, sizeof where, "surfaces[%zu]", i);
        if (load_surface(ld, json_array_get(surfaces, i), where, &sc->surfaces[i])) return -1;
        sc->surface_count = (int)i + 1;
    }

    char create_error[512] = "";
    dc_context_desc desc;
    dc_context_desc_init(&desc);
    desc.plugin_path = opt ? opt->plugin_path : NULL;
    desc.cancel = opt ? opt->cancel : NULL;
    desc.error_fn = capture_error;
    desc.error_user = create_error;
    if (dc_context_create(&desc, &sc->ctx) != DC_OK)
        return jr_fail(r, "scene", "cannot create a decoupled context: %s", create_error);
    dc_context_set_error_callback(sc->ctx, NULL, NULL);
    size_t nv = volumes ? json_array_size(volumes) : 0;
    for (size_t i = 0; i < nv; ++i) {
        snprintf(where, sizeof where, "volumes[%zu]", i);
        if (load_volume(ld, json_array_get(volumes, i), where, (int)i)) return -1;
        sc->volume_count = (int)i + 1;
    }
    if (dc_context_commit(sc->ctx) != DC_OK)
        return jr_fail(r, "volumes", "%s", dc_context_last_error_message(sc->ctx));
    dc_lights_desc ld_desc;
    dc_lights_desc_init(&ld_desc);
    ld_desc.lights = sc->lights;
    ld_desc.count = (uint32_t)sc->light_count;
    ld_desc.occluded = geometry_occluded_fn;
    ld_desc.occluded_user = sc;
    ld_desc.mis = sc->integrator.light_mis;
    if (dc_lights_create(sc->ctx, &ld_desc, &sc->light_set) != DC_OK)
        return jr_fail(r, "lights", "%s", dc_context_last_error_message(sc->ctx));
    return 0;
}

/* Scene files larger than this are refused (a scene is a few kilobytes). */
#define SCENE_MAX_BYTES (64u << 20)

int scene_load(const char *path, const scene_load_options *opt, scene *out, char *err,
               size_t err_size)
{
    memset(out, 0, sizeof *out);
    struct stat st;
    if (stat(path, &st) != 0) {
        snprintf(err, err_size, "cannot open scene file '%s': %s", path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) { /* a FIFO would block, a directory reads as nothing */
        snprintf(err, err_size, "scene file '%s' is not a regular file", path);
        return -1;
    }
    if ((unsigned long long)st.st_size > SCENE_MAX_BYTES) {
        snprintf(err, err_size, "scene file '%s' is %lld bytes: more than the %u a scene may have",
                 path, (long long)st.st_size, SCENE_MAX_BYTES);
        return -1;
    }
    FILE *fp = fopen(path, "rb");
    if (!fp) {
        snprintf(err, err_size, "cannot open scene file '%s': %s", path, strerror(errno));
        return -1;
    }
    size_t cap = (size_t)st.st_size + 1, len = 0;
    char *text = malloc(cap + 1);
    if (!text) {
        fclose(fp);
        snprintf(err, err_size, "out of memory reading scene file '%s'", path);
        return -1;
    }
    len = fread(text, 1, cap, fp); /* one byte more than stat said: a file that grew */
    int read_error = ferror(fp);
    fclose(fp);
    if (read_error || len == cap) {
        free(text);
        snprintf(err, err_size, "cannot read scene file '%s'%s", path,
                 read_error ? "" : ": it changed size while being read");
        return -1;
    }
    int rc = scene_load_text(path, text, len, opt, out, err, err_size);
    free(text);
    return rc;
}

int scene_load_text(const char *path, const char *text, size_t len,
                    const scene_load_options *opt, scene *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    json_error_t jerr;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    if (!root) {
        snprintf(err, err_size, "%s:%d:%d: JSON syntax error: %s", path, jerr.line, jerr.column,
                 jerr.text);
        return -1;
    }
    loader ld;
    memset(&ld, 0, sizeof ld);
    ld.r.file = path;
    ld.r.err = err;
    ld.r.err_size = err_size;
    ld.sc = out;
    ld.opt = opt;
    /* Valid JSON cannot hold a NUL byte, so the first one ends the text. */
    char *copy = malloc(len + 1);
    if (!copy) {
        json_decref(root);
        snprintf(err, err_size, "%s: out of memory", path);
        return -1;
    }
    memcpy(copy, text, len);
    copy[len] = '\0';
    int underflow = jr_check_text_underflow(&ld.r, copy);
    free(copy);
    if (underflow) {
        json_decref(root);
        return -1;
    }
    const char *slash = strrchr(path, '/');
    if (slash) snprintf(ld.dir, sizeof ld.dir, "%.*s", (int)(slash - path), path);
    if (slash == path) snprintf(ld.dir, sizeof ld.dir, "/");
    out->source_hash = scene_identity_hash(text, len);
    int rc = frames_resolve_keyframes(root, &ld.r, opt && opt->has_frame, opt ? opt->frame : 0);
    if (rc == 0) rc = load_document(&ld, root, opt);
    json_decref(root);
    if (rc) scene_free(out);
    return rc;
}

void scene_free(scene *sc)
{
    dc_lights_destroy(sc->light_set);
    dc_context_destroy(sc->ctx);
    free(sc->lights);
    free(sc->surfaces);
    memset(sc, 0, sizeof *sc);
}
