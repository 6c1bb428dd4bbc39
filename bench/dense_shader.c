/*
 * dense_shader.c - the "bench_dense" procedural medium.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dense_shader.h"

typedef struct dense {
    uint32_t samples;
    float density;
    float albedo[3];
} dense;

enum { P_SAMPLES, P_DENSITY, P_ALBEDO, P_COUNT };

static const dc_param_desc params[P_COUNT] = {
    {DC_ABI_HEADER(dc_param_desc), "samples", DC_PARAM_INT, 0, {{0, 0, 0}, 25, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 1.0, 1e6,
     "Steps over any interval at step rate 1, whatever its length.", "Samples", "number", "Sampling"},
    {DC_ABI_HEADER(dc_param_desc), "density", DC_PARAM_FLOAT, 0, {{1.0f, 0, 0}, 0, NULL}, DC_PARAM_HAS_MIN,
     0.0, 0.0, "Mean extinction per world unit.", "Density", "number", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "albedo", DC_PARAM_COLOR, 0, {{0.8f, 0.8f, 0.8f}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 0.0, 1.0, "Single-scattering albedo.", "Albedo", "color",
     "Medium"},
};

float dense_shader_sigma_t(float density, float x, float y, float z)
{
    return density * (1.0f + 0.5f * sinf(3.0f * x) * sinf(3.0f * y) * sinf(3.0f * z));
}

static dc_status dense_init(const dc_init_args *args)
{
    dense *d = (dense *)malloc(sizeof *d);
    if (!d) return DC_ERROR_OUT_OF_MEMORY;
    d->samples = (uint32_t) * (const int32_t *)args->values[P_SAMPLES];
    d->density = *(const float *)args->values[P_DENSITY];
    memcpy(d->albedo, args->values[P_ALBEDO], sizeof d->albedo);
    *args->instance = d;
    return DC_OK;
}

static void dense_release(void *instance) { free(instance); }

static dc_status dense_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = -DENSE_BOX_HALF;
        args->upper[k] = DENSE_BOX_HALF;
    }
    return DC_OK;
}

/* The same count for every interval, long or short: N is exact. */
static uint32_t dense_samples(const dc_interval_args *args)
{
    return ((const dense *)args->instance)->samples;
}

static void dense_eval(const dc_eval_args *args)
{
    const dense *d = (const dense *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        const float st = dense_shader_sigma_t(d->density, args->px[i], args->py[i], args->pz[i]);
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = d->albedo[c] * st;
            args->out.sigma_a[c][i] = (1.0f - d->albedo[c]) * st;
        }
    }
}

static dc_status dense_majorant(const dc_interval_args *args, float *out)
{
    *out = 1.5f * ((const dense *)args->instance)->density;
    return DC_OK;
}

static const dc_shader_desc dense_desc = {
    DC_ABI_HEADER(dc_shader_desc),
    "bench_dense",
    "Benchmark medium: the box [-1,1]^3 filled with extinction density * (1 + 0.5 sin 3x sin 3y "
    "sin 3z), sampled with a fixed count per interval.",
    0,
    params,
    P_COUNT,
    dense_init,
    dense_release,
    dense_bounds,
    dense_samples,
    dense_eval,
    dense_majorant,
    NULL, /* phase: HG with eval()'s g */
    NULL, /* spans: the whole box */
};

static const dc_shader_desc *const dense_shaders[] = {&dense_desc};

const dc_plugin_desc dense_shader_plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "bench_dense", "1.0.0", dense_shaders, 1,
};
