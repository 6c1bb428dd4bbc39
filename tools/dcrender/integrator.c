/*
 * integrator.c - the light transport of dcrender.
 *
 * A ray finds its first surface, then dc_volume_path() gives the volumes'
 * radiance over [0, t_hit] - emission, single scattering of the lights
 * (the library's, built from the scene: dc_lights) and, with bounces,
 * multiple scattering - and their transmittance, which multiplies what
 * lies behind (the surface's radiance or the background). Surface points
 * are lit by every light, each with a shadow ray through the volumes
 * (dc_transmittance), and reflect mirror rays, which are traced the same
 * way. The library continues paths after volume scatters itself; the rays
 * it continues find their surfaces through this file's intersect callback
 * and see them shaded by its shade callback, so a path that scatters in a
 * cloud and lands on the ground sees the ground lit (and its mirror) as a
 * camera ray would.
 */
#include <math.h>   /* INFINITY */
#include <stdio.h>  /* snprintf */
#include <string.h> /* memset */

#include "geometry.h"
#include "integrator.h"
#include "rng.h"

#define INV_PI_F 0.318309886183791f

static dc_status radiance(tracer *tr, vec3 org, vec3 dir, float tmin, uint64_t seed, int bounce, int mirror_depth,
                          camera_sample *out);

/* Radiance leaving a surface point toward -dir: emission, direct light on
 * the diffuse part from every light, the reflection on the mirror part.
 * Rays leave from the hit point itself and start a small distance along
 * (tmin = eps) to escape the surface; moving the point instead would bias
 * the lighting. bounce: the volume bounces of the path so far. */
static dc_status shade_surface(tracer *tr, const surface_hit *h, vec3 dir, uint64_t seed, int bounce,
                               int mirror_depth, vec3 *out)
{
    const scene *sc = tr->sc;
    const surface *s = &sc->surfaces[h->surface];
    vec3 L = s->emission;
    const vec3 p = h->point;
    const float eps = geometry_offset(p);
    if (v3_max(s->diffuse) > 0.0f) {
        vec3 irradiance = v3(0, 0, 0);
        float P[3];
        v3_store(p, P);
        for (int i = 0; i < sc->light_count; ++i) {
            const float u[2] = {dc_random_uniform(seed, RNG_STREAM_SURFACE_LIGHT, 2u * (uint32_t)i),
                                dc_random_uniform(seed, RNG_STREAM_SURFACE_LIGHT, 2u * (uint32_t)i + 1u)};
            dc_light_query q;
            q.struct_size = (uint32_t)sizeof q;
            if (!dc_lights_sample_light(sc->light_set, (uint32_t)i, P, tr->time, u, &q)) continue;
            const vec3 ldir = v3_load(q.dir);
            const float cos_i = v3_dot(h->normal, ldir);
            if (cos_i <= 0.0f || !(q.distance > eps)) continue;
            vec3 T = v3(1, 1, 1);
            if (sc->volume_count > 0) {
                dc_ray ray = {{P[0], P[1], P[2]}, {q.dir[0], q.dir[1], q.dir[2]}, eps, q.distance, tr->time,
                              rng_child_seed(seed, RNG_CHILD_SHADOW, (uint32_t)i)};
                float t[3];
                dc_status st = dc_transmittance(sc->ctx, &ray, &tr->shadow, tr->seg, t);
                if (st != DC_OK) return st;
                T = v3_load(t);
            }
            /* radiance / pdf: the sample's estimate of the irradiance along dir */
            irradiance = v3_add(irradiance, v3_scale(v3_mul(v3_load(q.radiance), T), cos_i / q.pdf));
        }
        L = v3_add(L, v3_scale(v3_mul(s->diffuse, irradiance), INV_PI_F));
    }
    if (v3_max(s->mirror) > 0.0f && mirror_depth < sc->integrator.max_mirror_depth) {
        const vec3 r = v3_madd(dir, h->normal, -2.0f * v3_dot(dir, h->normal));
        camera_sample reflected;
        dc_status st = radiance(tr, p, r, eps, rng_child_seed(seed, RNG_CHILD_MIRROR, 0), bounce, mirror_depth + 1,
                                &reflected);
        if (st != DC_OK) return st;
        L = v3_add(L, v3_mul(s->mirror, reflected.radiance));
    }
    *out = L;
    return DC_OK;
}

/* dc_intersect_fn: the first surface of a ray the library continues. */
static float intersect_surface(void *user, const dc_ray *ray, uint32_t bounce)
{
    (void)bounce;
    const tracer *tr = (const tracer *)user;
    surface_hit h;
    return geometry_intersect(tr->sc, v3_load(ray->org), v3_load(ray->dir), ray->tmin, INFINITY, &h) ? h.t
                                                                                                      : INFINITY;
}

/* dc_shade_fn: that surface shaded, or the background. */
static dc_status shade_hit(void *user, const dc_ray *ray, float t, uint32_t bounce, dc_segments *seg, float out[3])
{
    (void)seg; /* the tracer's own buffer */
    tracer *tr = (tracer *)user;
    const vec3 org = v3_load(ray->org), dir = v3_load(ray->dir);
    vec3 L = tr->sc->background;
    surface_hit h;
    if (isfinite(t) && geometry_intersect(tr->sc, org, dir, ray->tmin, INFINITY, &h)) {
        dc_status st = shade_surface(tr, &h, dir, ray->seed, tr->base_bounce + (int)bounce, tr->mirror_depth, &L);
        if (st != DC_OK) return st;
    }
    v3_store(L, out);
    return DC_OK;
}

static void march_settings(dc_march_settings *m, float step_rate, dc_jitter jitter)
{
    dc_march_options_init(m);
    m->step_rate = step_rate;
    m->jitter = jitter;
}

int tracer_init(tracer *tr, const scene *sc, char *err, size_t err_size)
{
    memset(tr, 0, sizeof *tr);
    tr->sc = sc;
    const integrator *in = &sc->integrator;
    dc_status st = dc_segments_create(sc->ctx, &tr->seg);
    if (st != DC_OK) {
        snprintf(err, err_size, "cannot create a segment buffer: %s", dc_status_string(st));
        return -1;
    }
    dc_estimate_options_init(&tr->camera);
    tr->camera.estimator = in->estimator;
    march_settings(&tr->camera.march, in->step_rate, in->jitter);
    march_settings(&tr->camera.shadow, in->shadow_step_rate, in->jitter);
    tr->camera.light_samples = in->light_samples;
    tr->camera.lights = sc->light_count > 0 ? sc->light_set : NULL;
    tr->camera.distance_sampling = in->distance_sampling;
    if (in->sampler == SAMPLER_SOBOL) { /* camera rays only: indirect ones keep the library's */
        tr->camera.sampler = pixel_sampler_uniform;
        tr->camera.sampler_user = &tr->pixel;
    }

    tr->indirect = tr->camera;
    march_settings(&tr->indirect.march, in->indirect_step_rate, in->jitter);
    march_settings(&tr->indirect.shadow, in->indirect_step_rate, in->jitter);
    tr->indirect.light_samples = 1;
    tr->indirect.sampler = NULL;
    tr->indirect.sampler_user = NULL;
    tr->indirect.ray_type = DC_RAY_INDIRECT;

    dc_path_options_init(&tr->path);
    tr->path.primary = &tr->camera;
    tr->path.indirect = &tr->indirect;
    tr->path.max_bounces = (uint32_t)in->max_bounces;
    tr->path.split = (uint32_t)in->indirect_samples;
    tr->path.roulette_depth = (uint32_t)in->roulette_depth;
    tr->path.free_flight_depth = (uint32_t)in->free_flight_depth;
    memcpy(tr->path.lod_bounce, in->lod_bounce, sizeof tr->path.lod_bounce);
    tr->path.intersect = intersect_surface;
    tr->path.shade = shade_hit;
    tr->path.surface_user = tr;

    dc_march_options_init(&tr->shadow);
    tr->shadow.step_rate = in->shadow_step_rate;
    tr->shadow.jitter = in->jitter;
    return 0;
}

void tracer_destroy(tracer *tr)
{
    dc_segments_destroy(tr->seg);
    tr->seg = NULL;
}

void tracer_stats(const tracer *tr, dc_counters *out)
{
    memset(out, 0, sizeof *out);
    out->struct_size = (uint32_t)sizeof *out;
    (void)dc_segments_counters(tr->seg, out); /* cannot fail: a valid buffer and size */
}

/* The radiance toward org along dir of a ray that begins a path of its own
 * (a camera or mirror ray) after `bounce` volume bounces of the path it
 * belongs to: the volumes' part by dc_volume_path, with the bounces left,
 * then what lies behind. */
static dc_status radiance(tracer *tr, vec3 org, vec3 dir, float tmin, uint64_t seed, int bounce, int mirror_depth,
                          camera_sample *out)
{
    const scene *sc = tr->sc;
    const integrator *in = &sc->integrator;
    /* The camera ray's own terms, when the scene asks for them (mirror
     * reflections are part of what lies behind). */
    camera_aovs *aov = sc->film.aovs && bounce == 0 && mirror_depth == 0 ? &out->aov : NULL;
    if (aov) {
        memset(aov, 0, sizeof *aov);
        aov->depth_first = aov->depth_mean = INFINITY;
    }
    surface_hit hit;
    const int has_hit = geometry_intersect(sc, org, dir, tmin, INFINITY, &hit);
    vec3 L = v3(0, 0, 0), T = v3(1, 1, 1);
    if (sc->volume_count > 0) {
        dc_ray ray;
        v3_store(org, ray.org);
        v3_store(dir, ray.dir);
        ray.tmin = tmin;
        ray.tmax = has_hit ? hit.t : INFINITY;
        ray.time = tr->time;
        ray.seed = seed;
        /* A mirror ray of a path that has bounced already goes on with the
         * bounces it has left, at the indirect settings. */
        dc_path_options path = tr->path;
        dc_estimate_options indirect_here;
        if (bounce > 0) {
            /* the mirror ray is at depth `bounce`: its level, and its
             * bounces' levels counted from there */
            indirect_here = tr->indirect;
            indirect_here.lod = in->lod_bounce[(bounce < DC_PATH_LOD_BOUNCES ? bounce : DC_PATH_LOD_BOUNCES) - 1];
            for (int k = 0; k < DC_PATH_LOD_BOUNCES; ++k) {
                const int b = bounce + k + 1, at = (b < DC_PATH_LOD_BOUNCES ? b : DC_PATH_LOD_BOUNCES) - 1;
                path.lod_bounce[k] = in->lod_bounce[at];
            }
            path.primary = &indirect_here;
            path.max_bounces = bounce < in->max_bounces ? (uint32_t)(in->max_bounces - bounce) : 0u;
            path.split = 1;
            path.roulette_depth = (uint32_t)(in->roulette_depth > bounce ? in->roulette_depth - bounce : 1);
            path.free_flight_depth =
                in->free_flight_depth == 0 ? 0u : (uint32_t)(in->free_flight_depth > bounce ? in->free_flight_depth - bounce : 1);
        }
        dc_path_result res;
        res.struct_size = (uint32_t)sizeof res;
        dc_aovs a;
        a.struct_size = (uint32_t)sizeof a;
        const int saved_bounce = tr->base_bounce, saved_mirror = tr->mirror_depth;
        tr->base_bounce = bounce;
        tr->mirror_depth = mirror_depth;
        dc_status st = dc_volume_path(sc->ctx, &ray, &path, tr->seg, &res, aov ? &a : NULL);
        tr->base_bounce = saved_bounce;
        tr->mirror_depth = saved_mirror;
        if (st != DC_OK) return st;
        L = v3_load(res.radiance);
        T = v3_load(res.transmittance);
        if (aov) {
            aov->emission = v3_load(a.emission);
            aov->direct = v3_load(a.direct);
            aov->indirect = v3_load(a.indirect);
            for (uint32_t g = 0; g < DC_MAX_LIGHT_GROUPS; ++g)
                aov->group[g] = g < a.light_groups ? v3_load(a.group[g]) : v3(0, 0, 0);
            aov->depth_first = a.depth_first;
            aov->depth_mean = a.depth_mean;
        }
    }
    vec3 behind = sc->background;
    if (has_hit) {
        dc_status st = shade_surface(tr, &hit, dir, seed, bounce, mirror_depth, &behind);
        if (st != DC_OK) return st;
    }
    L = v3_add(L, v3_mul(T, behind));
    if (aov) aov->behind = v3_mul(T, behind);
    out->radiance = L;
    out->transmittance = T;
    return DC_OK;
}

void tracer_begin_sample(tracer *tr, uint32_t x, uint32_t y, uint32_t sample)
{
    pixel_sampler_begin(&tr->pixel, tr->sc->film.seed, x, y, sample, tr->camera.light_samples);
}

dc_status trace_camera_ray(tracer *tr, vec3 org, vec3 dir, uint64_t seed, float time, camera_sample *out)
{
    tr->time = time;
    return radiance(tr, org, dir, 0.0f, seed, 0, 0, out);
}
