/*
 * volume_path.c - the path loop of a host with surfaces: for a ray that
 * ends at the host's surface, the volumes' radiance along it with every
 * order of scattering, and the transmittance to the surface.
 *
 * The primary ray is estimated with its own options (its record, direct
 * light and emission, L light samples). While bounces remain, `split`
 * continuations are drawn from its record (dc_bounce_run: distances
 * stratified over sigma_s T, directions from the phase function there),
 * each weighted 1 / split, so the record and its direct light are paid once
 * for all of them. A continuing ray asks the host for its first surface,
 * is estimated the same way at the indirect options (one light sample),
 * continues from its own record, and sees the host's shaded surface behind
 * it; past free_flight_depth (and always for the reference estimator) it
 * finds its next scattering by free flight instead and lights it with one
 * light sample, emission gathered at its tentative collisions (so that an
 * emitter without extinction is seen too). Past roulette_depth a
 * path ends by Russian roulette on its throughput. Each vertex adds light
 * scattered once more than the one before, and lights are reached only by
 * next-event estimation (with MIS where they can be hit), so nothing is
 * counted twice. A continuation's chain is followed in a loop, so a deep
 * path costs no stack.
 *
 * The record is used up (continuations drawn) before the host shades a
 * surface or a continuation is followed, so both may use the buffer.
 */
#include <math.h>
#include <string.h>

#include "decoupled.h"
#include "dc_abi.h"
#include "dc_defer.h"
#include "dc_errors.h"
#include "dc_free_flight.h"
#include "dc_march.h"
#include "dc_options.h"
#include "dc_paths.h"
#include "dc_random.h"
#include "dc_segments.h"

#define PATH_MAX_SPLIT 64
#define PATH_MAX_BOUNCES 1024

/* One dc_volume_path call: its options, adopted and checked, and where it
 * runs. */
typedef struct path {
    const dc_context *ctx;
    dc_segments *seg;
    dc_path_options opt;
    dc_estimate_config primary;
    dc_estimate_config indirect;
    float time;
} path;

/* The indirect options of a vertex at bounce b: their level of detail
 * raised by the path's lod_bounce for b (buf holds the copy; the options
 * themselves when the table is all 0). */
static const dc_estimate_config *at_bounce(const path *p, uint32_t bounce, dc_estimate_config *buf)
{
    const uint32_t k = (bounce < DC_PATH_LOD_BOUNCES ? bounce : DC_PATH_LOD_BOUNCES) - 1u;
    const uint32_t more = bounce > 0 ? p->opt.lod_bounce[k] : 0u;
    if (more == 0) return &p->indirect;
    *buf = p->indirect;
    buf->march.lod = buf->march.lod + more < DC_LOD_MAX ? buf->march.lod + more : DC_LOD_MAX;
    buf->shadow.lod = buf->shadow.lod + more < DC_LOD_MAX ? buf->shadow.lod + more : DC_LOD_MAX;
    return buf;
}

/* A continuation of the path: the next ray and its weights. */
typedef struct next_ray {
    float org[3], dir[3];
    float weight[3]; /* of this bounce: scatter times phase over pdf */
    uint64_t seed;
} next_ray;

static float path_uniform(uint64_t seed, uint32_t stream, uint32_t index)
{
    return dc_random_uniform(seed, stream, index);
}

static uint64_t child_seed(uint64_t seed, uint32_t stream, uint32_t index)
{
    return dc_hash64(seed ^ ((uint64_t)stream << 32) ^ index);
}

/* Russian roulette past roulette_depth bounces: the path goes on with
 * probability q = min(1, max channel of throughput x weight) and carries
 * 1 / q in weight. 0 when it ends here. */
static int roulette(const path *p, uint32_t bounce, uint64_t seed, uint32_t index, const float throughput[3],
                    float weight[3])
{
    const uint32_t depth = p->opt.roulette_depth;
    if (depth == 0 || bounce + 1 < depth) return 1;
    float q = 0.0f;
    for (int c = 0; c < 3; ++c) q = fmaxf(q, throughput[c] * weight[c]);
    if (!(q < 1.0f)) return 1;
    if (!(q > 0.0f) || path_uniform(seed, DC_STREAM_PATH_ROULETTE, index) >= q) return 0;
    for (int c = 0; c < 3; ++c) weight[c] /= q;
    return 1;
}

/* The host's first surface along ray: its distance (INFINITY: none). */
static dc_status intersect(const path *p, const dc_ray *ray, uint32_t bounce, float *t)
{
    *t = p->opt.intersect ? p->opt.intersect(p->opt.surface_user, ray, bounce) : INFINITY;
    if (!(*t >= ray->tmin)) /* NaN too */
        return dc_segments_fail(p->seg, DC_ERROR_INVALID_ARGUMENT,
                                "dc_volume_path: the intersect callback returned %g for a ray from tmin %g",
                                (double)*t, (double)ray->tmin);
    return DC_OK;
}

/* What the host's surface at t (or the background) sends back along ray. */
static dc_status shade(const path *p, const dc_ray *ray, float t, uint32_t bounce, float out[3])
{
    out[0] = out[1] = out[2] = 0.0f;
    if (!p->opt.shade) return DC_OK;
    dc_status st = p->opt.shade(p->opt.surface_user, ray, t, bounce, p->seg, out);
    if (st != DC_OK) return st;
    for (int c = 0; c < 3; ++c)
        if (!(out[c] >= 0.0f && out[c] < INFINITY)) {
            out[c] = 0.0f; /* a host's NaN or Inf never reaches an image */
            p->seg->stats.sanitized++;
        }
    return DC_OK;
}

/* In a batch that defers occlusion, the light samples of the coming
 * estimate belong to a vertex of path weight w (primary: the primary ray's
 * own direct light). */
static void defer_at(const path *p, const float w[3], uint32_t primary)
{
    dc_defer *d = p->primary.defer;
    if (!d) return;
    memcpy(d->scale, w, sizeof d->scale);
    d->primary = primary;
}

/* Add w * v to L, where a zero factor wins over an infinite one. */
static void add_weighted(float L[3], const float w[3], const float v[3])
{
    for (int c = 0; c < 3; ++c)
        if (w[c] != 0.0f && v[c] != 0.0f) L[c] += w[c] * v[c];
}

/* Draw continuation `index` of `count` leaving the ray r, whose record seg
 * holds (marching estimators), or by free flight (tracking): 1 and *out
 * when the path goes on. */
static dc_status draw_continuation(const path *p, const dc_ray_unit *r, const dc_estimate_config *eo, uint32_t index,
                                   uint32_t count, const float throughput[3], uint32_t bounce, next_ray *out, int *goes_on)
{
    *goes_on = 0;
    const uint64_t seed = r->seed;
    const float ud = ((float)index + path_uniform(seed, DC_STREAM_PATH_DISTANCE, index)) / (float)count;
    const float u[4] = {ud < 1.0f ? ud : 0x1.fffffep-1f, path_uniform(seed, DC_STREAM_PATH_PHASE, 3u * index),
                        path_uniform(seed, DC_STREAM_PATH_PHASE, 3u * index + 1u),
                        path_uniform(seed, DC_STREAM_PATH_PHASE, 3u * index + 2u)};
    dc_bounce b;
    dc_status st;
    if (eo->estimator == DC_ESTIMATOR_REFERENCE) {
        dc_ray_unit flight = *r;
        flight.seed = child_seed(seed, DC_STREAM_PATH_FLIGHT, index);
        st = dc_bounce_run(p->ctx, &flight, eo->march.ray_type, DC_CONTINUE_FREE_FLIGHT, &eo->march, throughput, p->seg,
                           u, &b);
    } else {
        st = dc_bounce_run(p->ctx, r, eo->march.ray_type, DC_CONTINUE_FROM_RECORD, &eo->march, throughput, p->seg, u,
                           &b);
    }
    if (st != DC_OK || !b.scattered) return st;
    memcpy(out->weight, b.weight, sizeof out->weight);
    if (!roulette(p, bounce, seed, index, throughput, out->weight)) return DC_OK;
    memcpy(out->org, b.org, sizeof out->org);
    memcpy(out->dir, b.dir, sizeof out->dir);
    out->seed = child_seed(seed, DC_STREAM_PATH_CHILD, index);
    *goes_on = 1;
    return DC_OK;
}

/* A ray leaving a scattering point along a unit direction. */
static void vertex_ray(const path *p, const float org[3], const float dir[3], uint64_t seed, dc_ray *ray,
                       dc_ray_unit *r)
{
    memcpy(ray->org, org, sizeof ray->org);
    memcpy(ray->dir, dir, sizeof ray->dir);
    ray->tmin = 0.0f;
    ray->tmax = INFINITY;
    ray->time = p->time;
    ray->seed = seed;
    memcpy(r->org, org, sizeof r->org);
    memcpy(r->dir, dir, sizeof r->dir);
    r->tmin = 0.0f;
    r->tmax = INFINITY;
    r->time = p->time;
    r->seed = seed;
}

/* A free-flight vertex: the emission up to the first real collision before
 * the surface at ray->tmax; an escape sees the surface, a scattering
 * collision adds one light sample and draws the next direction. */
static dc_status free_flight_vertex(const path *p, const dc_ray *ray, const dc_ray_unit *r, uint32_t bounce,
                                    const float w[3], const float throughput[3], float L[3], next_ray *next,
                                    int *goes_on)
{
    *goes_on = 0;
    dc_estimate_config buf;
    const dc_estimate_config *eo = at_bounce(p, bounce, &buf);
    dc_collision col;
    float emitted[3];
    dc_status st = dc_free_flight_emitting(p->ctx, r, DC_RAY_INDIRECT, &eo->march, throughput, p->seg, &col, emitted);
    if (st != DC_OK) return st;
    add_weighted(L, w, emitted); /* the flight's emission, up to its collision */
    float cw[3];
    for (int c = 0; c < 3; ++c) cw[c] = w[c] * col.weight[c];
    if (col.event == DC_EVENT_ESCAPED) {
        float behind[3];
        if ((st = shade(p, ray, r->tmax, bounce, behind)) != DC_OK) return st;
        add_weighted(L, cw, behind);
        return DC_OK;
    }
    if (col.event != DC_EVENT_SCATTERED) return DC_OK;
    float P[3], direct[3];
    for (int k = 0; k < 3; ++k) P[k] = r->org[k] + col.t * r->dir[k];
    const float ul[3] = {path_uniform(r->seed, DC_STREAM_PATH_LIGHT, 0), path_uniform(r->seed, DC_STREAM_PATH_LIGHT, 1),
                         path_uniform(r->seed, DC_STREAM_PATH_LIGHT, 2)};
    defer_at(p, cw, 0);
    st = dc_direct_light_run(p->ctx, eo, p->seg, P, r->dir, p->time, &col.phase, ul,
                             child_seed(r->seed, DC_STREAM_PATH_SHADOW, 0), direct);
    if (st != DC_OK) return st;
    add_weighted(L, cw, direct);
    if (bounce >= p->opt.max_bounces) return DC_OK;
    const float up[3] = {path_uniform(r->seed, DC_STREAM_PATH_PHASE, 0), path_uniform(r->seed, DC_STREAM_PATH_PHASE, 1),
                         path_uniform(r->seed, DC_STREAM_PATH_PHASE, 2)};
    float f[3];
    const float pdf = dc_phase_sample(&col.phase, r->dir, up, next->dir, f);
    if (!(pdf > 0.0f)) return DC_OK;
    for (int c = 0; c < 3; ++c) next->weight[c] = col.weight[c] * f[c] / pdf;
    if (!roulette(p, bounce, r->seed, 0, throughput, next->weight)) return DC_OK;
    memcpy(next->org, P, sizeof next->org);
    next->seed = child_seed(r->seed, DC_STREAM_PATH_CHILD, 0);
    *goes_on = 1;
    return DC_OK;
}

/* A marching vertex: the ray's estimate to the surface, its continuation
 * drawn from the record, then the surface behind it. */
static dc_status marching_vertex(const path *p, const dc_ray *ray, const dc_ray_unit *r, uint32_t bounce,
                                 const float w[3], const float throughput[3], float L[3], next_ray *next, int *goes_on)
{
    *goes_on = 0;
    dc_estimate_config buf;
    const dc_estimate_config *eo = at_bounce(p, bounce, &buf);
    dc_estimate_result er;
    defer_at(p, w, 0);
    dc_status st = dc_estimate_run(p->ctx, r, eo, p->seg, &er, NULL);
    if (st != DC_OK) return st;
    add_weighted(L, w, er.radiance);
    if (bounce < p->opt.max_bounces) {
        if (eo->estimator == DC_ESTIMATOR_BRUTE_FORCE &&
            (st = dc_march_unit(p->ctx, r, &eo->march, dc_visibility_of(eo->march.ray_type), 0, p->seg)) != DC_OK)
            return st;
        if ((st = draw_continuation(p, r, eo, 0, 1, throughput, bounce, next, goes_on)) != DC_OK) return st;
    }
    dc_record_clear(p->seg);
    if (er.transmittance[0] + er.transmittance[1] + er.transmittance[2] > 0.0f) {
        float behind[3], tw[3];
        if ((st = shade(p, ray, r->tmax, bounce, behind)) != DC_OK) return st;
        for (int c = 0; c < 3; ++c) tw[c] = w[c] * er.transmittance[c];
        add_weighted(L, tw, behind);
    }
    return DC_OK;
}

/* Follow one continuation from the primary ray to its end: bounce 1 on,
 * w the weight of what it brings (its share of the primary ray included),
 * throughput the path's for roulette and tracking. */
static dc_status follow(const path *p, next_ray start, float share, float L[3])
{
    next_ray cur = start;
    float throughput[3], w[3];
    for (int c = 0; c < 3; ++c) {
        throughput[c] = cur.weight[c];
        w[c] = cur.weight[c] * share;
    }
    const int tracking = p->indirect.estimator == DC_ESTIMATOR_REFERENCE;
    for (uint32_t bounce = 1;; ++bounce) {
        dc_ray ray;
        dc_ray_unit r;
        vertex_ray(p, cur.org, cur.dir, cur.seed, &ray, &r);
        /* Normalised as any host's ray is, so that a host that follows the
         * continuations itself (dc_estimate_batch's next_*) gets these
         * bits. A unit direction cannot fail. */
        if (dc_ray_normalize(p->seg, &ray, &r) != DC_OK) return DC_ERROR_INVALID_ARGUMENT;
        float t;
        dc_status st = intersect(p, &ray, bounce, &t);
        if (st != DC_OK) return st;
        ray.tmax = r.tmax = t;
        next_ray next;
        int goes_on;
        const int flight = tracking || (p->opt.free_flight_depth > 0 && bounce >= p->opt.free_flight_depth);
        st = flight ? free_flight_vertex(p, &ray, &r, bounce, w, throughput, L, &next, &goes_on)
                    : marching_vertex(p, &ray, &r, bounce, w, throughput, L, &next, &goes_on);
        if (st != DC_OK || !goes_on) return st;
        for (int c = 0; c < 3; ++c) {
            throughput[c] *= next.weight[c];
            w[c] *= next.weight[c];
        }
        cur = next;
    }
}

dc_status dc_path_config_read(dc_segments *seg, const dc_path_options *given, dc_path_config *p, const char *what)
{
    dc_path_options_init(&p->opt);
    if (given->struct_size < DC_END_OF(dc_path_options, surface_user) || given->struct_size > sizeof p->opt)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: options struct_size %u is outside [%u, %u] (call dc_path_options_init)", what,
                                (unsigned)given->struct_size, (unsigned)DC_END_OF(dc_path_options, surface_user),
                                (unsigned)sizeof p->opt);
    memcpy(&p->opt, given, given->struct_size);
    const dc_path_options *o = &p->opt;
    if (!o->primary)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: opt->primary is NULL (the primary ray's options)",
                                what);
    if (o->max_bounces > PATH_MAX_BOUNCES)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: max_bounces %u is outside [0, %u]", what,
                                (unsigned)o->max_bounces, (unsigned)PATH_MAX_BOUNCES);
    if (o->split < 1 || o->split > PATH_MAX_SPLIT)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: split %u is outside [1, %u]", what,
                                (unsigned)o->split, (unsigned)PATH_MAX_SPLIT);
    for (uint32_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k)
        if (o->lod_bounce[k] > DC_LOD_MAX)
            return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: lod_bounce[%u] %u is outside [0, %u]", what,
                                    (unsigned)k, (unsigned)o->lod_bounce[k], (unsigned)DC_LOD_MAX);
    if (o->roulette_depth > PATH_MAX_BOUNCES || o->free_flight_depth > PATH_MAX_BOUNCES)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: %s %u is outside [0, %u]", what,
                                o->roulette_depth > PATH_MAX_BOUNCES ? "roulette_depth" : "free_flight_depth",
                                (unsigned)(o->roulette_depth > PATH_MAX_BOUNCES ? o->roulette_depth
                                                                                : o->free_flight_depth),
                                (unsigned)PATH_MAX_BOUNCES);
    dc_status st = dc_estimate_options_read(seg, o->primary, &p->primary, "dc_volume_path (primary)");
    if (st != DC_OK) return st;
    if (o->indirect) return dc_estimate_options_read(seg, o->indirect, &p->indirect, "dc_volume_path (indirect)");
    /* The primary ray's options as a continuing ray's: one light sample,
     * no guide, the library's own random numbers, the indirect volumes. */
    p->indirect = p->primary;
    p->indirect.light_samples = 1;
    p->indirect.guide_points = 0;
    p->indirect.sampler = NULL;
    p->indirect.sampler_user = NULL;
    p->indirect.march.ray_type = DC_RAY_INDIRECT;
    return DC_OK;
}

void dc_path_options_init_size(dc_path_options *opt, size_t size)
{
    dc_path_options d;
    memset(&d, 0, sizeof d);
    d.struct_size = (uint32_t)sizeof d;
    d.split = 1;
    d.roulette_depth = 8;
    if (!opt || size < sizeof(uint32_t)) return;
    memcpy(opt, &d, size < sizeof d ? size : sizeof d);
    opt->struct_size = (uint32_t)size;
}

dc_status dc_volume_path_run(const dc_context *ctx, const dc_path_config *cfg, const dc_ray_unit *ray,
                             dc_segments *seg, dc_path_result *res, dc_aovs *aovs)
{
    path p;
    p.ctx = ctx;
    p.seg = seg;
    p.opt = cfg->opt;
    p.primary = cfg->primary;
    p.indirect = cfg->indirect;
    p.time = ray->time;
    memset(res, 0, sizeof *res);
    res->struct_size = (uint32_t)sizeof *res;
    res->transmittance[0] = res->transmittance[1] = res->transmittance[2] = 1.0f;

    /* The primary ray: its estimate, then its continuations from the
     * record, all drawn before any is followed. */
    dc_estimate_result er;
    const float unit[3] = {1.0f, 1.0f, 1.0f};
    defer_at(&p, unit, 1);
    dc_status st = dc_estimate_run(ctx, ray, &p.primary, seg, &er, aovs);
    next_ray next[PATH_MAX_SPLIT];
    uint32_t count = 0;
    if (st == DC_OK && p.opt.max_bounces > 0) {
        const dc_estimate_config *eo = &p.primary;
        if (eo->estimator == DC_ESTIMATOR_BRUTE_FORCE)
            st = dc_march_unit(ctx, ray, &eo->march, dc_visibility_of(eo->march.ray_type), 0, seg);
        for (uint32_t i = 0; st == DC_OK && i < p.opt.split; ++i) {
            int goes_on;
            st = draw_continuation(&p, ray, eo, i, p.opt.split, unit, 0, &next[count], &goes_on);
            count += goes_on ? 1u : 0u;
        }
    }
    dc_record_clear(seg);
    float indirect[3] = {0.0f, 0.0f, 0.0f};
    const float share = 1.0f / (float)p.opt.split;
    for (uint32_t i = 0; st == DC_OK && i < count; ++i) st = follow(&p, next[i], share, indirect);
    dc_record_clear(seg);
    if (st != DC_OK) return st;
    for (int c = 0; c < 3; ++c) {
        res->radiance[c] = er.radiance[c] + indirect[c];
        res->transmittance[c] = er.transmittance[c];
    }
    if (aovs) memcpy(aovs->indirect, indirect, sizeof aovs->indirect);
    return DC_OK;
}

dc_status dc_volume_path(const dc_context *ctx, const dc_ray *ray, const dc_path_options *given, dc_segments *seg,
                         dc_path_result *out, dc_aovs *aovs)
{
    const char *what = "dc_volume_path";
    dc_status st = dc_call_begin(seg, ctx, what);
    if (st != DC_OK) return st;
    if (!ray || !given || !out)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: %s is NULL", what,
                                !ray ? "ray" : !given ? "opt" : "out");
    if (out->struct_size < DC_END_OF(dc_path_result, transmittance) || out->struct_size > sizeof *out)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: out struct_size %u is outside [%u, %u] (set it to sizeof(dc_path_result))", what,
                                (unsigned)out->struct_size, (unsigned)DC_END_OF(dc_path_result, transmittance),
                                (unsigned)sizeof *out);
    dc_path_result res;
    memset(&res, 0, sizeof res);
    res.struct_size = out->struct_size;
    res.transmittance[0] = res.transmittance[1] = res.transmittance[2] = 1.0f;
    memcpy(out, &res, out->struct_size);
    if (aovs && (st = dc_aovs_check(seg, aovs, what)) != DC_OK) return st;
    dc_path_config cfg;
    if ((st = dc_path_config_read(seg, given, &cfg, what)) != DC_OK) return st;
    dc_ray_unit r;
    if ((st = dc_ray_normalize(seg, ray, &r)) != DC_OK) return st;
    dc_aovs full;
    dc_aovs_clear(&full);
    st = dc_volume_path_run(ctx, &cfg, &r, seg, &res, aovs ? &full : NULL);
    if (st != DC_OK) return st;
    const uint32_t size = out->struct_size;
    memcpy(out, &res, size);
    out->struct_size = size;
    if (aovs) dc_aovs_write(aovs, &full);
    return DC_OK;
}
