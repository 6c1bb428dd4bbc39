/*
 * integrator.c - the light transport of dcrender.
 *
 * A ray finds its first surface, then dc_estimate() gives the volumes'
 * single-scattered and emitted radiance over [0, t_hit] and their
 * transmittance, which multiplies what lies behind (the surface's radiance
 * or the background). Volume points are lit by one light per light sample,
 * chosen in proportion to its unshadowed radiance (volume_light); surface points by every light, each with
 * a shadow ray through dc_transmittance.
 *
 * Multiple scattering: while bounces remain, one scatter distance is drawn
 * from the ray's record (left by dc_estimate for the decoupled estimator,
 * made with dc_march_as for the others), a direction from the phase
 * function recorded there (dc_segments_phase, dc_phase_sample), and the
 * radiance along that new ray, an indirect ray - computed the same way,
 * at the coarser indirect step rate - is added with the sample's weight
 * sigma_s T / pdf. That radiance holds the light scattered once more, so
 * nothing is counted twice.
 */
#include <math.h>   /* INFINITY */
#include <stdio.h>  /* snprintf */
#include <string.h> /* memset */

#include "geometry.h"
#include "integrator.h"
#include "lights.h"
#include "rng.h"

#define INV_PI_F 0.318309886183791f

/* A sample of every light at P with the uniforms (u1, u2), and the weight
 * of each in the choice among them: the radiance it would bring unshadowed,
 * so that a faint fill light does not take half the samples of a bright key.
 * The weights do not depend on (u1, u2) (a sphere light's radiance / pdf is
 * the same over its cone), so the choice probability is a function of P
 * alone, as MIS needs. Returns the total weight. */
static float light_weights(const scene *sc, vec3 p, float u1, float u2, light_ray samples[], float weight[])
{
    float total = 0.0f;
    for (int i = 0; i < sc->light_count; ++i) {
        weight[i] = light_sample(&sc->lights[i], p, u1, u2, &samples[i]) ? v3_avg(samples[i].radiance) : 0.0f;
        total += weight[i];
    }
    return total;
}

/* dc_light_sample_fn: one light chosen in proportion to its weight with
 * u[0] (the library stratifies u[0] with the distances), a point on it with
 * u[1], u[2]. Radiance and pdf apart, so the library can weight the sample
 * against phase sampling (MIS). */
static int volume_light(void *user, const float P[3], const float u[3], dc_light_query *out)
{
    const scene *sc = (const scene *)user;
    vec3 p = v3_load(P);
    light_ray samples[SCENE_MAX_LIGHTS];
    float weight[SCENE_MAX_LIGHTS];
    const float total = light_weights(sc, p, u[1], u[2], samples, weight);
    if (!(total > 0.0f)) return 0;
    /* Invert the discrete CDF at u[0]; fall back to the last light with weight. */
    float target = u[0] * total, acc = 0.0f;
    int chosen = -1;
    for (int i = 0; i < sc->light_count; ++i) {
        if (weight[i] <= 0.0f) continue;
        chosen = i;
        acc += weight[i];
        if (target < acc) break;
    }
    const light_ray *lr = &samples[chosen];
    if (geometry_occluded(sc, p, lr->dir, geometry_offset(p), lr->distance)) return 0;
    const float choice = weight[chosen] / total;
    v3_store(lr->dir, out->dir);
    out->distance = lr->distance;
    out->group = (uint32_t)sc->lights[chosen].group;
    if (lr->pdf > 0.0f) { /* a sphere light: its radiance, the direction's density */
        v3_store(v3_scale(lr->radiance, lr->pdf), out->radiance);
        out->pdf = choice * lr->pdf;
    } else {
        v3_store(lr->radiance, out->radiance);
        out->pdf = choice;
        out->flags = DC_LIGHT_DELTA;
    }
    return 1;
}

/* dc_light_pdf_fn: the sphere light that dir from P reaches first (unless a
 * surface is in front of it), with the density volume_light() draws dir. */
static int volume_light_pdf(void *user, const float P[3], const float dir[3], dc_light_query *out)
{
    const scene *sc = (const scene *)user;
    vec3 p = v3_load(P), d = v3_load(dir);
    int hit = -1;
    float nearest = INFINITY, hit_pdf = 0.0f;
    for (int i = 0; i < sc->light_count; ++i) {
        float distance, pdf;
        if (light_hit(&sc->lights[i], p, d, &distance, &pdf) && distance < nearest) {
            hit = i;
            nearest = distance;
            hit_pdf = pdf;
        }
    }
    if (hit < 0 || geometry_occluded(sc, p, d, geometry_offset(p), nearest)) return 0;
    light_ray samples[SCENE_MAX_LIGHTS];
    float weight[SCENE_MAX_LIGHTS];
    const float total = light_weights(sc, p, 0.5f, 0.5f, samples, weight);
    if (!(total > 0.0f) || !(weight[hit] > 0.0f)) return 0;
    v3_store(d, out->dir);
    out->distance = nearest;
    v3_store(sc->lights[hit].value, out->radiance);
    out->pdf = weight[hit] / total * hit_pdf;
    out->group = (uint32_t)sc->lights[hit].group;
    return 1;
}

/* Whether any light can be reached by a direction (MIS has something to do). */
static int has_area_light(const scene *sc)
{
    for (int i = 0; i < sc->light_count; ++i)
        if (sc->lights[i].kind == LIGHT_SPHERE) return 1;
    return 0;
}

static void march_options(dc_march_options *m, float step_rate, dc_jitter jitter)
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
    march_options(&tr->camera.march, in->step_rate, in->jitter);
    march_options(&tr->camera.shadow, in->shadow_step_rate, in->jitter);
    tr->camera.light_samples = in->light_samples;
    tr->camera.light_sample = volume_light;
    tr->camera.light_pdf = in->light_mis && has_area_light(sc) ? volume_light_pdf : NULL;
    tr->camera.light_user = (void *)sc;
    tr->camera.distance_sampling = in->distance_sampling;
    if (in->sampler == SAMPLER_SOBOL) { /* camera rays only: indirect ones keep the library's */
        tr->camera.sampler = pixel_sampler_uniform;
        tr->camera.sampler_user = &tr->pixel;
    }

    tr->indirect = tr->camera;
    march_options(&tr->indirect.march, in->indirect_step_rate, in->jitter);
    march_options(&tr->indirect.shadow, in->indirect_step_rate, in->jitter);
    tr->indirect.light_samples = 1;
    tr->indirect.sampler = NULL;
    tr->indirect.sampler_user = NULL;
    tr->indirect.ray_type = DC_RAY_INDIRECT;

    march_options(&tr->shadow, in->shadow_step_rate, in->jitter);
    return 0;
}

void tracer_destroy(tracer *tr)
{
    dc_segments_destroy(tr->seg);
    tr->seg = NULL;
}

void tracer_stats(const tracer *tr, dc_stats *out) { dc_segments_stats(tr->seg, out); }

static dc_status radiance(tracer *tr, vec3 org, vec3 dir, float tmin, uint64_t seed, int bounce,
                          int mirror_depth, vec3 throughput, camera_sample *out);

/* Transmittance of the volumes from p along dir over [tmin, distance]. */
static dc_status shadow_transmittance(tracer *tr, vec3 p, vec3 dir, float tmin, float distance,
                                      uint64_t seed, vec3 *T)
{
    *T = v3(1, 1, 1);
    if (tr->sc->volume_count == 0) return DC_OK;
    dc_ray ray;
    v3_store(p, ray.org);
    v3_store(dir, ray.dir);
    ray.tmin = tmin;
    ray.tmax = distance;
    ray.time = tr->time;
    ray.seed = seed;
    float t[3];
    dc_status st = dc_transmittance(tr->sc->ctx, &ray, &tr->shadow, tr->seg, t);
    *T = v3_load(t);
    return st;
}

/* Radiance leaving a surface point toward -dir: emission, direct light on
 * the diffuse part, the reflection on the mirror part. Rays leave from the
 * hit point itself and start a small distance along (tmin = eps) to escape
 * the surface; moving the point instead would bias the lighting. */
static dc_status shade_surface(tracer *tr, const surface_hit *h, vec3 dir, uint64_t seed,
                               int bounce, int mirror_depth, vec3 *out)
{
    const scene *sc = tr->sc;
    const surface *s = &sc->surfaces[h->surface];
    vec3 L = s->emission;
    vec3 p = h->point;
    float eps = geometry_offset(p);
    if (v3_max(s->diffuse) > 0.0f) {
        vec3 irradiance = v3(0, 0, 0);
        for (int i = 0; i < sc->light_count; ++i) {
            float u1 = dc_random_uniform(seed, RNG_STREAM_SURFACE_LIGHT, 2u * (uint32_t)i);
            float u2 = dc_random_uniform(seed, RNG_STREAM_SURFACE_LIGHT, 2u * (uint32_t)i + 1u);
            light_ray lr;
            if (!light_sample(&sc->lights[i], p, u1, u2, &lr)) continue;
            float cos_i = v3_dot(h->normal, lr.dir);
            if (cos_i <= 0.0f) continue;
            if (!(lr.distance > eps) || geometry_occluded(sc, p, lr.dir, eps, lr.distance)) continue;
            vec3 T;
            dc_status st = shadow_transmittance(tr, p, lr.dir, eps, lr.distance,
                                                rng_child_seed(seed, RNG_CHILD_SHADOW, (uint32_t)i), &T);
            if (st != DC_OK) return st;
            irradiance = v3_add(irradiance, v3_scale(v3_mul(lr.radiance, T), cos_i));
        }
        L = v3_add(L, v3_scale(v3_mul(s->diffuse, irradiance), INV_PI_F));
    }
    if (v3_max(s->mirror) > 0.0f && mirror_depth < sc->integrator.max_mirror_depth) {
        vec3 r = v3_madd(dir, h->normal, -2.0f * v3_dot(dir, h->normal));
        camera_sample reflected;
        dc_status st = radiance(tr, p, r, eps, rng_child_seed(seed, RNG_CHILD_MIRROR, 0), bounce,
                                mirror_depth + 1, v3(1, 1, 1), &reflected);
        if (st != DC_OK) return st;
        L = v3_add(L, v3_mul(s->mirror, reflected.radiance));
    }
    *out = L;
    return DC_OK;
}

/* A path's next ray after a volume scatter. */
typedef struct continuation {
    int valid;
    vec3 org, dir;
    vec3 weight;
} continuation;

/* Russian roulette on the path's throughput once it has bounced
 * roulette_depth times: survive with q = min(1, max channel), weight 1/q.
 * 0 when the path ends here. index tells apart the paths leaving one ray. */
static int roulette(const scene *sc, int bounce, uint64_t seed, uint32_t index, vec3 *throughput, vec3 *weight)
{
    if (bounce + 1 < sc->integrator.roulette_depth) return 1;
    const vec3 next = v3_mul(*throughput, *weight);
    float q = v3_max(next);
    if (!(q < 1.0f)) return 1;
    if (!(q > 0.0f) || dc_random_uniform(seed, RNG_STREAM_ROULETTE, index) >= q) return 0;
    *weight = v3_scale(*weight, 1.0f / q);
    return 1;
}

/* Draw continuation `index` of `count` of `ray` (dc_bounce_sample): from
 * its record in tr->seg (a distance from sigma_s T, stratified among the
 * count), or, for the reference estimator, by free flight (unbiased: the
 * first real collision by tracking, each continuation with a seed of its
 * own); then a direction from the phase function there. The weight is that
 * of one path; the count of them average (so roulette and the throughput
 * further down see what one path would). */
static dc_status continue_path(tracer *tr, const dc_ray *ray, const dc_estimate_options *opt, uint64_t seed,
                               uint32_t index, uint32_t count, vec3 throughput, continuation *c)
{
    c->valid = 0;
    /* The lobe choice has a stream index of its own; cos and azimuth keep
     * the ones single-lobe HG sampling always used. */
    const float u_distance = ((float)index + dc_random_uniform(seed, RNG_STREAM_CONTINUE, index)) / (float)count;
    const float u[4] = {u_distance < 1.0f ? u_distance : 0x1.fffffep-1f,
                        dc_random_uniform(seed, RNG_STREAM_PHASE, 3u * index + 2u),
                        dc_random_uniform(seed, RNG_STREAM_PHASE, 3u * index),
                        dc_random_uniform(seed, RNG_STREAM_PHASE, 3u * index + 1u)};
    dc_bounce b;
    b.struct_size = (uint32_t)sizeof b;
    dc_status st;
    if (opt->estimator == DC_ESTIMATOR_REFERENCE) {
        dc_ray flight = *ray;
        flight.seed = rng_child_seed(seed, RNG_CHILD_FLIGHT, index);
        float history[3];
        v3_store(throughput, history);
        st = dc_bounce_sample(tr->sc->ctx, &flight, opt->ray_type, DC_CONTINUE_FREE_FLIGHT, &opt->march, history,
                              tr->seg, u, &b);
    } else {
        st = dc_bounce_sample(tr->sc->ctx, ray, opt->ray_type, DC_CONTINUE_FROM_RECORD, NULL, NULL, tr->seg, u, &b);
    }
    if (st != DC_OK || !b.scattered) return st;
    c->org = v3_load(b.org);
    c->dir = v3_load(b.dir);
    c->weight = v3_load(b.weight); /* of one path: the caller averages the count */
    c->valid = 1;
    return DC_OK;
}

static dc_status radiance(tracer *tr, vec3 org, vec3 dir, float tmin, uint64_t seed, int bounce,
                          int mirror_depth, vec3 throughput, camera_sample *out);

/* An indirect ray past free_flight_depth: the first real collision by
 * delta tracking (unbiased, no record); at a scattering one, the direct
 * light of one light sample and the path's next direction; every real
 * collision adds its emission by the collision estimator (weight Le /
 * sigma_t); an escape sees what lies behind. */
static dc_status radiance_free_flight(tracer *tr, vec3 org, vec3 dir, uint64_t seed, int bounce, int mirror_depth,
                                      vec3 throughput, camera_sample *out)
{
    const scene *sc = tr->sc;
    surface_hit hit;
    const int has_hit = geometry_intersect(sc, org, dir, 0.0f, INFINITY, &hit);
    dc_ray ray;
    v3_store(org, ray.org);
    v3_store(dir, ray.dir);
    ray.tmin = 0.0f;
    ray.tmax = has_hit ? hit.t : INFINITY;
    ray.time = tr->time;
    ray.seed = seed;
    dc_collision col;
    col.struct_size = (uint32_t)sizeof col;
    float history[3];
    v3_store(throughput, history);
    dc_status st = dc_free_flight(sc->ctx, &ray, DC_RAY_INDIRECT, &tr->indirect.march, history, tr->seg, &col);
    if (st != DC_OK) return st;
    const vec3 w = v3_load(col.weight);
    out->transmittance = v3(1, 1, 1);
    if (col.event == DC_EVENT_ESCAPED) {
        vec3 behind = sc->background;
        if (has_hit && (st = shade_surface(tr, &hit, dir, seed, bounce, mirror_depth, &behind)) != DC_OK) return st;
        out->radiance = v3_mul(w, behind);
        return DC_OK;
    }
    float le[3] = {0.0f, 0.0f, 0.0f};
    for (int c = 0; c < 3; ++c) {
        const float st_c = col.sigma_s[c] + col.sigma_a[c];
        if (col.emission[c] > 0.0f && st_c > 0.0f) le[c] = col.weight[c] * col.emission[c] / st_c;
    }
    vec3 L = v3_load(le);
    if (col.event == DC_EVENT_SCATTERED) {
        const vec3 p = v3_madd(org, dir, col.t);
        float P[3], D[3], Ld[3];
        v3_store(p, P);
        v3_store(dir, D);
        const float ul[3] = {dc_random_uniform(seed, RNG_STREAM_FLIGHT_LIGHT, 0),
                             dc_random_uniform(seed, RNG_STREAM_FLIGHT_LIGHT, 1),
                             dc_random_uniform(seed, RNG_STREAM_FLIGHT_LIGHT, 2)};
        st = dc_direct_light(sc->ctx, P, D, tr->time, &col.phase, &tr->indirect, tr->seg, ul,
                             rng_child_seed(seed, RNG_CHILD_SHADOW, 0), Ld);
        if (st != DC_OK) return st;
        L = v3_add(L, v3_mul(w, v3_load(Ld)));
        if (bounce < sc->integrator.max_bounces) {
            const float up[3] = {dc_random_uniform(seed, RNG_STREAM_PHASE, 2), dc_random_uniform(seed, RNG_STREAM_PHASE, 0),
                                 dc_random_uniform(seed, RNG_STREAM_PHASE, 1)};
            float next[3], f[3];
            const float pdf = dc_phase_sample(&col.phase, D, up, next, f);
            vec3 weight = v3_mul(w, v3(f[0] / pdf, f[1] / pdf, f[2] / pdf));
            if (pdf > 0.0f && roulette(sc, bounce, seed, 0, &throughput, &weight)) {
                camera_sample in;
                st = radiance(tr, p, v3_load(next), 0.0f, rng_child_seed(seed, RNG_CHILD_BOUNCE, 0), bounce + 1,
                              mirror_depth, v3_mul(throughput, weight), &in);
                if (st != DC_OK) return st;
                L = v3_add(L, v3_mul(weight, in.radiance));
            }
        }
    }
    out->radiance = L;
    return DC_OK;
}

static dc_status radiance(tracer *tr, vec3 org, vec3 dir, float tmin, uint64_t seed, int bounce,
                          int mirror_depth, vec3 throughput, camera_sample *out)
{
    const scene *sc = tr->sc;
    /* The reference estimator's paths are unbiased throughout: every
     * indirect ray by free flight. */
    const int free_flight_depth =
        sc->integrator.estimator == DC_ESTIMATOR_REFERENCE ? 1 : sc->integrator.free_flight_depth;
    if (bounce > 0 && sc->volume_count > 0 && free_flight_depth > 0 && bounce >= free_flight_depth)
        return radiance_free_flight(tr, org, dir, seed, bounce, mirror_depth, throughput, out);
    /* The camera ray's own terms, when the scene asks for them (mirror
     * reflections are part of what lies behind). */
    camera_aovs *aov = sc->film.aovs && bounce == 0 && mirror_depth == 0 ? &out->aov : NULL;
    if (aov) {
        memset(aov, 0, sizeof *aov);
        aov->depth_first = aov->depth_mean = INFINITY;
    }
    surface_hit hit;
    int has_hit = geometry_intersect(sc, org, dir, tmin, INFINITY, &hit);
    vec3 L = v3(0, 0, 0), T = v3(1, 1, 1);
    /* Camera rays may continue several paths from their record (splitting:
     * the record and its direct light are paid once). */
    continuation next[INDIRECT_SAMPLES_MAX];
    uint32_t next_count = 0;
    if (sc->volume_count > 0) {
        const dc_estimate_options *opt = bounce == 0 ? &tr->camera : &tr->indirect;
        dc_ray ray;
        v3_store(org, ray.org);
        v3_store(dir, ray.dir);
        ray.tmin = tmin;
        ray.tmax = has_hit ? hit.t : INFINITY;
        ray.time = tr->time;
        ray.seed = seed;
        dc_estimate_result er;
        dc_status st;
        if (aov) {
            dc_aovs a;
            a.struct_size = (uint32_t)sizeof a;
            st = dc_estimate_aovs(sc->ctx, &ray, opt, tr->seg, &er, &a);
            if (st != DC_OK) return st;
            aov->emission = v3_load(a.emission);
            aov->direct = v3_load(a.direct);
            for (uint32_t g = 0; g < DC_MAX_LIGHT_GROUPS; ++g)
                aov->group[g] = g < a.light_groups ? v3_load(a.group[g]) : v3(0, 0, 0);
            aov->depth_first = a.depth_first;
            aov->depth_mean = a.depth_mean;
        } else {
            st = dc_estimate(sc->ctx, &ray, opt, tr->seg, &er);
            if (st != DC_OK) return st;
        }
        L = v3_load(er.radiance);
        T = v3_load(er.transmittance);
        /* Use the record now: shading below may march other rays into it. */
        if (bounce < sc->integrator.max_bounces) {
            if (opt->estimator == DC_ESTIMATOR_BRUTE_FORCE) {
                /* The decoupled estimator leaves the ray's record behind;
                 * the reference one continues by free flight. */
                st = dc_march_as(sc->ctx, &ray, opt->ray_type, &opt->march, tr->seg);
                if (st != DC_OK) return st;
            }
            const uint32_t count = bounce == 0 ? (uint32_t)sc->integrator.indirect_samples : 1u;
            for (uint32_t i = 0; i < count; ++i) {
                continuation *c = &next[next_count];
                st = continue_path(tr, &ray, opt, seed, i, count, throughput, c);
                if (st != DC_OK) return st;
                if (c->valid && roulette(sc, bounce, seed, i, &throughput, &c->weight)) ++next_count;
            }
        }
    }
    vec3 behind = sc->background;
    if (has_hit) {
        dc_status st = shade_surface(tr, &hit, dir, seed, bounce, mirror_depth, &behind);
        if (st != DC_OK) return st;
    }
    L = v3_add(L, v3_mul(T, behind));
    const float share = bounce == 0 ? 1.0f / (float)sc->integrator.indirect_samples : 1.0f;
    vec3 indirect = v3(0, 0, 0);
    for (uint32_t i = 0; i < next_count; ++i) {
        camera_sample in;
        dc_status st = radiance(tr, next[i].org, next[i].dir, 0.0f, rng_child_seed(seed, RNG_CHILD_BOUNCE, i),
                                bounce + 1, mirror_depth, v3_mul(throughput, next[i].weight), &in);
        if (st != DC_OK) return st;
        indirect = v3_add(indirect, v3_scale(v3_mul(next[i].weight, in.radiance), share));
    }
    L = v3_add(L, indirect);
    if (aov) {
        aov->indirect = indirect;
        aov->behind = v3_mul(T, behind);
    }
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
    return radiance(tr, org, dir, 0.0f, seed, 0, 0, v3(1, 1, 1), out);
}
