/*
 * options.c - the host option structs: their defaults, the sizes of every
 * release's layout, and reading any of them into the library's own.
 *
 * Every option struct starts with struct_size and only ever grows at its
 * end (decoupled.h, "Versions and struct sizes"): the size tells the
 * release, and fields past it take their defaults. The _init_size
 * functions write the defaults of the caller's size; the functions named
 * like the 0.1 / 0.2 inits are what hosts built against those headers
 * call, and write exactly those layouts, so that a library whose structs
 * have grown never writes past an old host's struct. The library runs
 * estimates from a dc_estimate_config: the options adopted, both marches as
 * full dc_march_options, and the rules of the host's release. And what
 * every per-ray entry point starts from: the call's preconditions and the
 * ray, checked and normalised to a unit direction.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dc_abi.h"
#include "dc_context.h"
#include "dc_errors.h"
#include "dc_light_guide.h"
#include "dc_light_set.h"
#include "dc_options.h"
#include "dc_segments.h"

/* The ends of each release's layout. */
#define V0_1_MARCH_OPTIONS sizeof(dc_march_settings)
#define V0_1_ESTIMATE_OPTIONS DC_END_OF(dc_estimate_options, guide_step_rate)
#define V0_2_ESTIMATE_OPTIONS DC_END_OF(dc_estimate_options, sampler_user)

/* Copy the first `size` bytes of the defaults in `full` (of `ours` bytes)
 * to a host struct, which then says it is `size` bytes. */
static void write_prefix(void *out, size_t size, const void *full, size_t ours)
{
    if (!out || size < sizeof(uint32_t)) return;
    memcpy(out, full, size < ours ? size : ours);
    const uint32_t s = (uint32_t)size;
    memcpy(out, &s, sizeof s); /* struct_size is first in every option struct */
}

/*==== Defaults =============================================================*/

static void march_defaults(dc_march_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->struct_size = (uint32_t)sizeof *opt;
    opt->step_rate = 1.0f;
    opt->jitter = DC_JITTER_PER_STEP;
    opt->rr_threshold = 1e-3f;
    opt->max_steps = 1u << 20;
    opt->ray_type = DC_RAY_CAMERA;
    opt->transmittance = DC_TRANSMITTANCE_MARCH;
}

static void settings_defaults(dc_march_settings *s)
{
    dc_march_options full;
    march_defaults(&full);
    memcpy(s, &full, sizeof *s);
    s->struct_size = (uint32_t)sizeof *s;
}

static void estimate_defaults(dc_estimate_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->struct_size = (uint32_t)sizeof *opt;
    opt->estimator = DC_ESTIMATOR_DECOUPLED;
    settings_defaults(&opt->march);
    settings_defaults(&opt->shadow);
    opt->light_samples = 1;
    opt->guide_points = 0;
    opt->guide_step_rate = 0.25f;
    opt->ray_type = DC_RAY_CAMERA;
    opt->distance_sampling = DC_DISTANCE_SCATTER;
    opt->max_points = (uint64_t)1 << 24;
    opt->shadow_transmittance = DC_TRANSMITTANCE_MARCH;
}

void dc_march_options_init_size(dc_march_options *opt, size_t size)
{
    dc_march_options full;
    march_defaults(&full);
    write_prefix(opt, size, &full, sizeof full);
}

void dc_estimate_options_init_size(dc_estimate_options *opt, size_t size)
{
    dc_estimate_options full;
    estimate_defaults(&full);
    write_prefix(opt, size, &full, sizeof full);
}

void dc_context_desc_init_size(dc_context_desc *desc, size_t size)
{
    dc_context_desc full;
    memset(&full, 0, sizeof full);
    full.struct_size = (uint32_t)sizeof full;
    write_prefix(desc, size, &full, sizeof full);
}

/* The names the 0.1 and 0.2 headers declared: those hosts' layouts. */
void(dc_context_desc_init)(dc_context_desc *desc) { dc_context_desc_init_size(desc, sizeof *desc); }
void(dc_march_options_init)(dc_march_options *opt) { dc_march_options_init_size(opt, V0_1_MARCH_OPTIONS); }
void(dc_estimate_options_init)(dc_estimate_options *opt) { dc_estimate_options_init_size(opt, V0_2_ESTIMATE_OPTIONS); }

/*==== Adoption =============================================================*/

static void march_from_settings(const dc_march_settings *in, dc_march_options *out)
{
    march_defaults(out);
    out->struct_size = in->struct_size; /* checked with the rest */
    out->step_rate = in->step_rate;
    out->jitter = in->jitter;
    out->rr_threshold = in->rr_threshold;
    out->max_steps = in->max_steps;
}

dc_status dc_estimate_options_adopt(dc_segments *seg, const dc_estimate_options *in, dc_estimate_config *out,
                                    const char *what)
{
    dc_estimate_options o;
    estimate_defaults(&o);
    const uint32_t size = in->struct_size;
    if (size < V0_1_ESTIMATE_OPTIONS || size > sizeof o)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: options struct_size %u is %s the %u bytes of %s (call dc_estimate_options_init)",
                                what, (unsigned)size, size > sizeof o ? "larger than" : "smaller than",
                                (unsigned)(size > sizeof o ? sizeof o : V0_1_ESTIMATE_OPTIONS),
                                size > sizeof o ? "this library's (" DC_VERSION_STRING "): the host was built "
                                                  "against a newer decoupled.h"
                                                : "their first release");
    memcpy(&o, in, size); /* the rest keeps the defaults */
    memset(out, 0, sizeof *out);
    out->release = size <= V0_1_ESTIMATE_OPTIONS ? 1u : size <= V0_2_ESTIMATE_OPTIONS ? 2u : 3u;
    out->estimator = o.estimator;
    march_from_settings(&o.march, &out->march);
    march_from_settings(&o.shadow, &out->shadow);
    out->march.ray_type = o.ray_type;
    out->shadow.transmittance = o.shadow_transmittance;
    out->march.lod = out->shadow.lod = o.lod;
    out->light_samples = o.light_samples;
    out->light = o.light;
    out->light_user = o.light_user;
    out->guide_points = o.guide_points;
    out->guide_step_rate = o.guide_step_rate;
    out->light_sample = o.light_sample;
    out->light_pdf = o.light_pdf;
    out->distance_sampling = o.distance_sampling;
    out->max_points = o.max_points;
    out->sampler = o.sampler;
    out->sampler_user = o.sampler_user;
    out->lights = o.lights;
    return DC_OK;
}

dc_status dc_march_options_adopt(dc_segments *seg, const dc_march_options *in, dc_march_options *out,
                                 const char *what)
{
    march_defaults(out);
    const uint32_t size = in->struct_size;
    if (size < V0_1_MARCH_OPTIONS || size > sizeof *out)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: march options struct_size %u is %s the %u bytes of %s (call "
                                "dc_march_options_init)",
                                what, (unsigned)size, size > sizeof *out ? "larger than" : "smaller than",
                                (unsigned)(size > sizeof *out ? sizeof *out : V0_1_MARCH_OPTIONS),
                                size > sizeof *out ? "this library's (" DC_VERSION_STRING ")" : "their first release");
    memcpy(out, in, size);
    out->struct_size = (uint32_t)sizeof *out;
    return DC_OK;
}

/*==== Validation ===========================================================*/

/* Refuse options of a 0.3 host that exclude each other; give those of an
 * older host the 0.2 precedence (what its header promised). */
static dc_status settle_exclusions(dc_segments *seg, dc_estimate_config *o, const char *what)
{
    if (o->release < 3) {
        if (o->light_sample) o->light = NULL;     /* "light_sample replaces light" */
        if (!o->light_sample) o->light_pdf = NULL; /* light_pdf alone did nothing */
        if (o->guide_points > 0) o->distance_sampling = DC_DISTANCE_SCATTER; /* the guide ruled */
        return DC_OK;
    }
    const int sources = (o->light != NULL) + (o->light_sample != NULL) + (o->lights != NULL);
    if (sources > 1)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: more than one light source is set (lights, light_sample, light): give one", what);
    if (o->light_pdf && !o->light_sample)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: light_pdf is set without light_sample (it weighs light_sample's samples)", what);
    if (o->guide_points > 0 && o->distance_sampling != DC_DISTANCE_SCATTER)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: guide_points %u and equiangular distance sampling exclude each other (the guide "
                                "is a sigma_s T pdf)",
                                what, (unsigned)o->guide_points);
    return DC_OK;
}

dc_status dc_estimate_options_read(dc_segments *seg, const dc_estimate_options *given, dc_estimate_config *out,
                                   const char *what)
{
    dc_status st = dc_estimate_options_adopt(seg, given, out, what);
    if (st != DC_OK) return st;
    char which[96];
    snprintf(which, sizeof which, "%s (march)", what);
    if ((st = dc_march_options_check(seg, &out->march, which)) != DC_OK) return st;
    snprintf(which, sizeof which, "%s (shadow)", what);
    if ((st = dc_march_options_check(seg, &out->shadow, which)) != DC_OK) return st;
    if (out->estimator != DC_ESTIMATOR_DECOUPLED && out->estimator != DC_ESTIMATOR_BRUTE_FORCE &&
        out->estimator != DC_ESTIMATOR_REFERENCE)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: estimator %d is not a dc_estimator value", what,
                                (int)out->estimator);
    if (out->light_samples < 1 || out->light_samples > 4096)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: light_samples %u is outside [1, 4096]", what,
                                (unsigned)out->light_samples);
    if (out->guide_points > DC_GUIDE_MAX_POINTS)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: guide_points %u is outside [0, %u]", what,
                                (unsigned)out->guide_points, (unsigned)DC_GUIDE_MAX_POINTS);
    if (!(out->guide_step_rate > 0.0f && out->guide_step_rate <= 1.0f))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: guide_step_rate %g is outside (0, 1]", what,
                                (double)out->guide_step_rate);
    if (out->distance_sampling != DC_DISTANCE_SCATTER && out->distance_sampling != DC_DISTANCE_EQUIANGULAR)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: distance_sampling %d is not a dc_distance_sampling value", what,
                                (int)out->distance_sampling);
    if (out->lights && dc_lights_context(out->lights) != seg->ctx)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: the light set belongs to another context", what);
    return settle_exclusions(seg, out, what);
}

/*==== Preconditions and rays ===============================================*/

dc_status dc_options_adopt(dc_segments *seg, const void *in, uint32_t given, size_t v0_1, void *out, size_t ours,
                           const char *what, const char *init_fn)
{
    if (given < v0_1)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: options struct_size %u is smaller than the %u bytes of their first release "
                                "(call %s)",
                                what, (unsigned)given, (unsigned)v0_1, init_fn);
    if (given > ours)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: options struct_size %u is larger than the %u bytes this library (%s) knows: "
                                "the host was built against a newer decoupled.h",
                                what, (unsigned)given, (unsigned)ours, DC_VERSION_STRING);
    memcpy(out, in, given); /* the rest keeps the defaults already in out */
    return DC_OK;
}

dc_status dc_march_options_check(dc_segments *seg, const dc_march_options *opt, const char *what)
{
    /* opt is in the library's layout (adopted, or embedded in adopted
     * estimate options); its own struct_size must still be a release's. */
    if (opt->struct_size < DC_V1_0_MARCH_OPTIONS || opt->struct_size > sizeof *opt)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: march options struct_size %u is outside [%u, %u] (call dc_march_options_init)",
                                what, (unsigned)opt->struct_size, (unsigned)DC_V1_0_MARCH_OPTIONS,
                                (unsigned)sizeof *opt);
    if (opt->ray_type != DC_RAY_CAMERA && opt->ray_type != DC_RAY_INDIRECT)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: ray_type %d is not a dc_ray_type value", what,
                                (int)opt->ray_type);
    if (opt->transmittance != DC_TRANSMITTANCE_MARCH && opt->transmittance != DC_TRANSMITTANCE_RATIO_TRACKING &&
        opt->transmittance != DC_TRANSMITTANCE_UNBIASED_MARCH)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "%s: transmittance %d is not a dc_transmittance_method value", what,
                                (int)opt->transmittance);
    if (!(opt->step_rate > 0.0f && opt->step_rate <= 1e4f))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: step_rate %g is outside (0, 1e4]", what,
                                (double)opt->step_rate);
    if (opt->jitter != DC_JITTER_PER_STEP && opt->jitter != DC_JITTER_PER_RAY && opt->jitter != DC_JITTER_MIDPOINT)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: jitter %d is not a dc_jitter value", what,
                                (int)opt->jitter);
    if (!(opt->rr_threshold >= 0.0f && opt->rr_threshold < 1.0f))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: rr_threshold %g is outside [0, 1)", what,
                                (double)opt->rr_threshold);
    if (opt->max_steps == 0)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: max_steps is 0", what);
    if (opt->lod > DC_LOD_MAX)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: lod %u is outside [0, %u]", what,
                                (unsigned)opt->lod, (unsigned)DC_LOD_MAX);
    return DC_OK;
}

dc_status dc_call_begin(dc_segments *seg, const dc_context *ctx, const char *what)
{
    if (!seg) return DC_ERROR_INVALID_ARGUMENT; /* nowhere to keep a message */
    if (!ctx) return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: ctx is NULL", what);
    if (ctx != seg->ctx)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: the segments buffer belongs to another context",
                                what);
    if (!ctx->committed)
        return dc_segments_fail(seg, DC_ERROR_INVALID_OPERATION,
                                "%s: context is not committed (call dc_context_commit first)", what);
    return DC_OK;
}

dc_status dc_ray_call_begin(dc_segments *seg, const dc_context *ctx, const dc_ray *ray, const dc_march_options **opt,
                            dc_march_options *defaults, const char *what, dc_ray_unit *r)
{
    dc_status st0 = dc_call_begin(seg, ctx, what);
    if (st0 != DC_OK) return st0;
    if (!ray) return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: ray is NULL", what);
    /* The host's options of any release's size, into the library's layout. */
    dc_status st = DC_OK;
    if (*opt)
        st = dc_march_options_adopt(seg, *opt, defaults, what);
    else
        dc_march_options_init(defaults);
    if (st != DC_OK) return st;
    *opt = defaults;
    st = dc_march_options_check(seg, *opt, what);
    if (st != DC_OK) return st;
    return dc_ray_normalize(seg, ray, r);
}

dc_status dc_ray_normalize(dc_segments *seg, const dc_ray *ray, dc_ray_unit *out)
{
    for (int k = 0; k < 3; ++k)
        if (!isfinite(ray->org[k]) || !isfinite(ray->dir[k]))
            return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "ray %s (%g, %g, %g) is not finite",
                                    isfinite(ray->org[k]) ? "direction" : "origin",
                                    (double)(isfinite(ray->org[k]) ? ray->dir : ray->org)[0],
                                    (double)(isfinite(ray->org[k]) ? ray->dir : ray->org)[1],
                                    (double)(isfinite(ray->org[k]) ? ray->dir : ray->org)[2]);
    double len = sqrt((double)ray->dir[0] * ray->dir[0] + (double)ray->dir[1] * ray->dir[1] +
                      (double)ray->dir[2] * ray->dir[2]);
    if (!(len > 1e-30))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "ray direction (%g, %g, %g) has zero length",
                                (double)ray->dir[0], (double)ray->dir[1], (double)ray->dir[2]);
    if (!isfinite(ray->tmin) || isnan(ray->tmax) || !(ray->tmax >= ray->tmin))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "ray interval [tmin %g, tmax %g] is invalid (need finite tmin <= tmax)",
                                (double)ray->tmin, (double)ray->tmax);
    if (!isfinite(ray->time))
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "ray time %g is not finite", (double)ray->time);
    for (int k = 0; k < 3; ++k) {
        out->org[k] = ray->org[k];
        out->dir[k] = (float)(ray->dir[k] / len);
    }
    out->tmin = ray->tmin;
    out->tmax = ray->tmax;
    out->time = ray->time;
    out->seed = ray->seed;
    return DC_OK;
}

/* A host's uniform in [0, 1]: 1 reads as the largest float below it (a
 * stratified (k + xi) / K rounds to 1 in float). 0 when u is outside or
 * NaN. */
static int uniform_take(float u, float *out)
{
    if (!(u >= 0.0f && u <= 1.0f)) return 0;
    *out = u < 1.0f ? u : 0x1.fffffep-1f;
    return 1;
}

dc_status dc_uniforms_take(dc_segments *seg, const float *u, uint32_t n, float *out, const char *what)
{
    for (uint32_t k = 0; k < n; ++k)
        if (!uniform_take(u[k], &out[k]))
            return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "%s: u[%u] = %g is outside [0, 1]", what,
                                    (unsigned)k, (double)u[k]);
    return DC_OK;
}
