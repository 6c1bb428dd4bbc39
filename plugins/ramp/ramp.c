/*
 * ramp.c - the "ramp" shader plugin: a density that varies linearly along
 * one axis of an object-space box,
 *
 *     rho(p) = offset + slope * s,   s = (p[axis] - lower[axis]) / (upper[axis] - lower[axis]),
 *
 * with sigma_s = rho * scattering, sigma_a = rho * absorption and
 * emission = rho * emission colour. Along any ray the extinction is then a
 * linear function of t inside the box, so the optical depth has the closed
 * form (t1 - t0) * (sigma_t(t0) + sigma_t(t1)) / 2: the validation suite and
 * the tests use it to measure the bias of the piecewise-constant march exactly.
 */
#include <math.h>   /* ceilf, fabsf */
#include <stdio.h>  /* snprintf */
#include <stdlib.h> /* malloc, free */
#include <string.h> /* memcpy */

#include "decoupled_shader.h" /* the plugin ABI */

/* Optical-depth error samples() aims for at a step rate of 1 (see there). */
#define RAMP_TAU_TOLERANCE 0.01f
/* Upper bound on samples() so an absurdly dense ramp cannot ask for billions. */
#define RAMP_MAX_SAMPLES 4096u

typedef struct ramp {
    float lower[3], upper[3];
    int axis;
    float offset, slope;     /* rho = offset + slope * s */
    float inv_extent;        /* 1 / (upper[axis] - lower[axis]) */
    float scattering[3], absorption[3], emission[3];
    float g;
    float max_sigma_t;       /* max over channels of scattering + absorption */
} ramp;

enum {
    P_LOWER, P_UPPER, P_AXIS, P_OFFSET, P_SLOPE,
    P_SCATTERING, P_ABSORPTION, P_EMISSION, P_G, P_COUNT
};

static const dc_param_desc params[P_COUNT] = {
    {DC_ABI_HEADER(dc_param_desc), "lower", DC_PARAM_POINT, 0, {{-1.0f, -1.0f, -1.0f}, 0, NULL},
     0, 0.0, 0.0, "Lower corner of the object-space box.", "Box min", NULL, "Bounds"},
    {DC_ABI_HEADER(dc_param_desc), "upper", DC_PARAM_POINT, 0, {{1.0f, 1.0f, 1.0f}, 0, NULL},
     0, 0.0, 0.0, "Upper corner of the object-space box.", "Box max", NULL, "Bounds"},
    {DC_ABI_HEADER(dc_param_desc), "axis", DC_PARAM_INT, 0, {{0, 0, 0}, 1, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 0.0, 2.0,
     "Axis the density varies along: 0 = x, 1 = y, 2 = z.", "Axis", "number", "Density"},
    {DC_ABI_HEADER(dc_param_desc), "offset", DC_PARAM_FLOAT, 0, {{0.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Density at the box face where the axis coordinate is lowest.", "Density at lower face",
     "number", "Density"},
    {DC_ABI_HEADER(dc_param_desc), "slope", DC_PARAM_FLOAT, 0, {{1.0f, 0, 0}, 0, NULL}, 0,
     0.0, 0.0,
     "Change of density from the lower to the upper face; offset + slope must not be "
     "negative.", "Density change", "number", "Density"},
    {DC_ABI_HEADER(dc_param_desc), "scattering", DC_PARAM_COLOR, 0, {{1.0f, 1.0f, 1.0f}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Scattering coefficient per world unit at density 1, per channel.", "Scattering",
     "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "absorption", DC_PARAM_COLOR, 0, {{0.0f, 0.0f, 0.0f}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Absorption coefficient per world unit at density 1, per channel.", "Absorption",
     "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "emission", DC_PARAM_COLOR, 0, {{0.0f, 0.0f, 0.0f}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Radiance emitted per world unit of path at density 1, per channel.", "Emission",
     "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "g", DC_PARAM_FLOAT, 0, {{0.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, -0.99, 0.99,
     "Henyey-Greenstein asymmetry: > 0 forward, < 0 backward, 0 isotropic.", "Anisotropy",
     "number", "Medium"},
};

static dc_status ramp_fail(const dc_init_args *args, dc_status status, const char *what)
{
    char msg[256];
    snprintf(msg, sizeof msg, "ramp: volume '%s': %s", args->volume_name, what);
    if (args->host && args->host->log) args->host->log(args->host, DC_LOG_ERROR, msg);
    return status;
}

static dc_status ramp_init(const dc_init_args *args)
{
    const float *lower = (const float *)args->values[P_LOWER];
    const float *upper = (const float *)args->values[P_UPPER];
    for (int k = 0; k < 3; ++k)
        if (!(lower[k] < upper[k]))
            return ramp_fail(args, DC_ERROR_INVALID_ARGUMENT,
                             "box 'lower' must be below 'upper' on every axis");
    const float offset = *(const float *)args->values[P_OFFSET];
    const float slope = *(const float *)args->values[P_SLOPE];
    if (offset + slope < 0.0f) {
        char what[160];
        snprintf(what, sizeof what,
                 "offset + slope = %g: the density at the upper face would be negative",
                 (double)(offset + slope));
        return ramp_fail(args, DC_ERROR_INVALID_ARGUMENT, what);
    }

    ramp *r = (ramp *)malloc(sizeof *r);
    if (!r) return DC_ERROR_OUT_OF_MEMORY;
    memcpy(r->lower, lower, sizeof r->lower);
    memcpy(r->upper, upper, sizeof r->upper);
    r->axis = *(const int32_t *)args->values[P_AXIS];
    r->offset = offset;
    r->slope = slope;
    r->inv_extent = 1.0f / (upper[r->axis] - lower[r->axis]);
    memcpy(r->scattering, args->values[P_SCATTERING], sizeof r->scattering);
    memcpy(r->absorption, args->values[P_ABSORPTION], sizeof r->absorption);
    memcpy(r->emission, args->values[P_EMISSION], sizeof r->emission);
    r->g = *(const float *)args->values[P_G];
    r->max_sigma_t = 0.0f;
    for (int c = 0; c < 3; ++c) {
        const float st = r->scattering[c] + r->absorption[c];
        if (st > r->max_sigma_t) r->max_sigma_t = st;
    }
    *args->instance = r;
    return DC_OK;
}

static void ramp_release(void *instance) { free(instance); }

static dc_status ramp_bounds(const dc_bounds_args *args)
{
    const ramp *r = (const ramp *)args->instance;
    memcpy(args->lower, r->lower, sizeof r->lower);
    memcpy(args->upper, r->upper, sizeof r->upper);
    return DC_OK;
}

/* Normalised coordinate along the axis, clamped to the box. */
static float ramp_coordinate(const ramp *r, float x)
{
    const float s = (x - r->lower[r->axis]) * r->inv_extent;
    return s < 0.0f ? 0.0f : (s > 1.0f ? 1.0f : s);
}

static float ramp_density(const ramp *r, float x) { return r->offset + r->slope * ramp_coordinate(r, x); }

/* Density at the two ends of an interval; rho is linear, so its extremes. */
static void ramp_interval_density(const dc_interval_args *args, float *rho0, float *rho1)
{
    const ramp *r = (const ramp *)args->instance;
    const int a = r->axis;
    *rho0 = ramp_density(r, args->org[a] + args->t0 * args->dir[a]);
    *rho1 = ramp_density(r, args->org[a] + args->t1 * args->dir[a]);
}

/* Step count from an error bound. Along the interval sigma_t is linear in t,
 * changing by d over the length L. A step of length h = L / N sampled at
 * relative position u in [0, 1] misses the optical depth of its own step by
 * k h^2 (u - 1/2), with k = d / L; summed over the N steps the error is at
 * most |d| L / (2 N) whatever the jitter (it is 0 at step midpoints and
 * largest when every step samples at the same end). Choosing
 *     N = ceil(|d| L / (2 * RAMP_TAU_TOLERANCE))
 * keeps the optical depth of the interval within 0.01 (transmittance within
 * 1%) at a step rate of 1, and the error falls as 1 / step rate. A ray across
 * the axis sees a constant density and gets the single, exact sample. */
static uint32_t ramp_samples(const dc_interval_args *args)
{
    const ramp *r = (const ramp *)args->instance;
    float rho0, rho1;
    ramp_interval_density(args, &rho0, &rho1);
    const float change = fabsf(rho1 - rho0) * r->max_sigma_t;
    const float n = ceilf(change * (args->t1 - args->t0) / (2.0f * RAMP_TAU_TOLERANCE));
    if (!(n >= 1.0f)) return 1; /* also catches NaN */
    return n > (float)RAMP_MAX_SAMPLES ? RAMP_MAX_SAMPLES : (uint32_t)n;
}

static void ramp_eval(const dc_eval_args *args)
{
    const ramp *r = (const ramp *)args->instance;
    const float *coord = r->axis == 0 ? args->px : (r->axis == 1 ? args->py : args->pz);
    for (uint32_t i = 0; i < args->count; ++i) {
        const float rho = ramp_density(r, coord[i]);
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = rho * r->scattering[c];
            args->out.sigma_a[c][i] = rho * r->absorption[c];
            args->out.emission[c][i] = rho * r->emission[c];
        }
        args->out.g[i] = r->g;
    }
}

/* The larger end density times the largest channel extinction; the factor
 * covers the rounding of eval()'s own arithmetic. */
static dc_status ramp_majorant(const dc_interval_args *args, float *out)
{
    const ramp *r = (const ramp *)args->instance;
    float rho0, rho1;
    ramp_interval_density(args, &rho0, &rho1);
    *out = (rho0 > rho1 ? rho0 : rho1) * r->max_sigma_t * (1.0f + 1e-5f);
    return DC_OK;
}

static const dc_shader_desc ramp_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "ramp",
    "Density varying linearly along one axis of an object-space box, with a closed-form "
    "optical depth along any ray: a reference for measuring the bias of the march.",
    0,
    params,
    P_COUNT,
    ramp_init,
    ramp_release,
    ramp_bounds,
    ramp_samples,
    ramp_eval,
    ramp_majorant,
    NULL, /* phase: HG with eval()'s g */
    NULL, /* spans: the whole box */
};

static const dc_shader_desc *const shaders[] = {&ramp_shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "ramp", "1.0.0", shaders,
    (uint32_t)(sizeof shaders / sizeof shaders[0]),
};

/* Hand the host the one-shader table. [load-time, serialized] */
DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
