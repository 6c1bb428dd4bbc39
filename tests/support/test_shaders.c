/*
 * test_shaders.c - the tests' own volume shaders (see test_shaders.h),
 * written against decoupled_shader.h only.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_shaders.h"

/*==== Shared pieces ========================================================*/

#define PARAM_FLOAT(nm, def, flags_, lo, hi, hlp)                                          \
    {                                                                                      \
        DC_ABI_HEADER(dc_param_desc), nm, DC_PARAM_FLOAT, 0, {{def, 0.0f, 0.0f}, 0, NULL}, \
            flags_, lo, hi, hlp, NULL, "number", NULL                                      \
    }
#define PARAM_COLOR(nm, r, g, b, flags_, lo, hi, hlp)                                     \
    {                                                                                     \
        DC_ABI_HEADER(dc_param_desc), nm, DC_PARAM_COLOR, 0, {{r, g, b}, 0, NULL}, flags_, \
            lo, hi, hlp, NULL, "color", NULL                                              \
    }
#define PARAM_INT(nm, def, lo, hi, hlp)                                                      \
    {                                                                                        \
        DC_ABI_HEADER(dc_param_desc), nm, DC_PARAM_INT, 0, {{0.0f, 0.0f, 0.0f}, def, NULL}, \
            DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, lo, hi, hlp, NULL, "number", NULL           \
    }

static void log_error(const dc_init_args *args, const char *message)
{
    if (args->host && args->host->log) args->host->log(args->host, DC_LOG_ERROR, message);
}

static void release_instance(void *instance) { free(instance); }

/* Every test shader fills the box [-1, 1]^3. */
static dc_status unit_box_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = -1.0f;
        args->upper[k] = 1.0f;
    }
    return DC_OK;
}

/* One sample per `cell` of object-space length, at least one. */
static uint32_t samples_per_cell(const dc_interval_args *args, float cell)
{
    const float *d = args->dir;
    float len = (args->t1 - args->t0) * sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    float n = ceilf(len / cell);
    return n < 1.0f ? 1u : (uint32_t)n;
}

/*==== test_ramp ============================================================*/

typedef struct ramp {
    float sigma0, slope, curvature;
    float albedo[3];
    float cell;
} ramp;

enum { RAMP_SIGMA0, RAMP_SLOPE, RAMP_CURVATURE, RAMP_ALBEDO, RAMP_CELL, RAMP_COUNT };

static const dc_param_desc ramp_params[RAMP_COUNT] = {
    PARAM_FLOAT("sigma0", 1.0f, 0u, 0.0, 0.0, "Extinction at x = 0."),
    PARAM_FLOAT("slope", 0.0f, 0u, 0.0, 0.0, "Linear term of the extinction along x."),
    PARAM_FLOAT("curvature", 0.0f, 0u, 0.0, 0.0, "Quadratic term of the extinction along x."),
    PARAM_COLOR("albedo", 0.7f, 0.7f, 0.7f, DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 0.0, 1.0,
                "Single-scattering albedo per channel."),
    PARAM_FLOAT("cell", 0.25f, DC_PARAM_HAS_MIN, 1e-4, 0.0, "Object length per sample."),
};

static dc_status ramp_init(const dc_init_args *args)
{
    ramp r;
    r.sigma0 = *(const float *)args->values[RAMP_SIGMA0];
    r.slope = *(const float *)args->values[RAMP_SLOPE];
    r.curvature = *(const float *)args->values[RAMP_CURVATURE];
    memcpy(r.albedo, args->values[RAMP_ALBEDO], sizeof r.albedo);
    r.cell = *(const float *)args->values[RAMP_CELL];
    /* The quadratic's minimum over [-1, 1]: at an end or at its vertex. */
    double lo = fmin(r.sigma0 - r.slope + r.curvature, r.sigma0 + r.slope + r.curvature);
    if (r.curvature > 0.0f) {
        double xv = -r.slope / (2.0 * r.curvature);
        if (xv > -1.0 && xv < 1.0) lo = fmin(lo, r.sigma0 + r.slope * xv + r.curvature * xv * xv);
    }
    if (lo < 0.0) {
        log_error(args, "test_ramp: extinction is negative inside the box");
        return DC_ERROR_INVALID_ARGUMENT;
    }
    ramp *inst = (ramp *)malloc(sizeof *inst);
    if (!inst) return DC_ERROR_OUT_OF_MEMORY;
    *inst = r;
    *args->instance = inst;
    return DC_OK;
}

static uint32_t ramp_samples(const dc_interval_args *args)
{
    return samples_per_cell(args, ((const ramp *)args->instance)->cell);
}

static void ramp_eval(const dc_eval_args *args)
{
    const ramp *r = (const ramp *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        float x = args->px[i];
        float st = r->sigma0 + r->slope * x + r->curvature * x * x;
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = r->albedo[c] * st;
            args->out.sigma_a[c][i] = (1.0f - r->albedo[c]) * st;
        }
    }
}

const dc_shader_desc dct_ramp_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "test_ramp",
    "Quadratic extinction ramp along object x with a closed-form optical depth.",
    0u,
    ramp_params,
    RAMP_COUNT,
    ramp_init,
    release_instance,
    unit_box_bounds,
    ramp_samples,
    ramp_eval,
    NULL,
    NULL,
    NULL,
};

double dct_ramp_optical_depth(double sigma0, double slope, double curvature, const double o[3],
                              const double d[3], double t0, double t1)
{
    /* sigma(x(t)) with x = o_x + d_x t is A + B t + C t^2. */
    double a = sigma0 + slope * o[0] + curvature * o[0] * o[0];
    double b = slope * d[0] + 2.0 * curvature * o[0] * d[0];
    double c = curvature * d[0] * d[0];
    return a * (t1 - t0) + b * (t1 * t1 - t0 * t0) / 2.0 + c * (t1 * t1 * t1 - t0 * t0 * t0) / 3.0;
}

/*==== test_smooth ==========================================================*/

typedef struct smooth {
    float density;
    float scatter[3], absorb[3], emission[3];
    float g, cell;
} smooth;

enum { SM_DENSITY, SM_SCATTER, SM_ABSORB, SM_EMISSION, SM_G, SM_CELL, SM_COUNT };

static const dc_param_desc smooth_params[SM_COUNT] = {
    PARAM_FLOAT("density", 1.0f, DC_PARAM_HAS_MIN, 0.0, 0.0, "Scale of the field."),
    PARAM_COLOR("scatter", 0.8f, 0.6f, 0.4f, DC_PARAM_HAS_MIN, 0.0, 0.0,
                "Scattering per unit density."),
    PARAM_COLOR("absorb", 0.1f, 0.2f, 0.3f, DC_PARAM_HAS_MIN, 0.0, 0.0,
                "Absorption per unit density."),
    PARAM_COLOR("emission", 0.0f, 0.0f, 0.0f, DC_PARAM_HAS_MIN, 0.0, 0.0,
                "Emission per unit density."),
    PARAM_FLOAT("g", 0.0f, DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, -0.9, 0.9, "HG asymmetry."),
    PARAM_FLOAT("cell", 0.05f, DC_PARAM_HAS_MIN, 1e-4, 0.0, "Object length per sample."),
};

double dct_smooth_field(double x, double y, double z)
{
    return 1.0 + 0.6 * sin(3.0 * x + 0.5) * sin(2.0 * y + 1.0) * cos(2.5 * z);
}

static dc_status smooth_init(const dc_init_args *args)
{
    smooth *s = (smooth *)malloc(sizeof *s);
    if (!s) return DC_ERROR_OUT_OF_MEMORY;
    s->density = *(const float *)args->values[SM_DENSITY];
    memcpy(s->scatter, args->values[SM_SCATTER], sizeof s->scatter);
    memcpy(s->absorb, args->values[SM_ABSORB], sizeof s->absorb);
    memcpy(s->emission, args->values[SM_EMISSION], sizeof s->emission);
    s->g = *(const float *)args->values[SM_G];
    s->cell = *(const float *)args->values[SM_CELL];
    *args->instance = s;
    return DC_OK;
}

static uint32_t smooth_samples(const dc_interval_args *args)
{
    return samples_per_cell(args, ((const smooth *)args->instance)->cell);
}

static void smooth_eval(const dc_eval_args *args)
{
    const smooth *s = (const smooth *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        float rho = s->density *
                    (float)dct_smooth_field(args->px[i], args->py[i], args->pz[i]);
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = rho * s->scatter[c];
            args->out.sigma_a[c][i] = rho * s->absorb[c];
            args->out.emission[c][i] = rho * s->emission[c];
        }
        args->out.g[i] = s->g;
    }
}

static dc_status smooth_majorant(const dc_interval_args *args, float *out)
{
    const smooth *s = (const smooth *)args->instance;
    float m = 0.0f;
    for (int c = 0; c < 3; ++c) m = fmaxf(m, s->scatter[c] + s->absorb[c]);
    *out = 1.6f * s->density * m * 1.0001f; /* the field's maximum, rounded up */
    return DC_OK;
}

const dc_shader_desc dct_smooth_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "test_smooth",
    "A smooth positive density field with chromatic scattering and absorption.",
    0u,
    smooth_params,
    SM_COUNT,
    smooth_init,
    release_instance,
    unit_box_bounds,
    smooth_samples,
    smooth_eval,
    smooth_majorant,
    NULL,
    NULL,
};

/*==== test_bad =============================================================*/

typedef struct bad {
    int32_t mode, samples;
} bad;

enum { BAD_MODE, BAD_SAMPLES, BAD_COUNT };

static const dc_param_desc bad_params[BAD_COUNT] = {
    PARAM_INT("mode", 0, 0.0, 6.0, "Which closure value to corrupt (dct_bad_mode)."),
    PARAM_INT("samples", 4, 1.0, 1024.0, "Samples per interval."),
};

static dc_status bad_init(const dc_init_args *args)
{
    bad *b = (bad *)malloc(sizeof *b);
    if (!b) return DC_ERROR_OUT_OF_MEMORY;
    b->mode = *(const int32_t *)args->values[BAD_MODE];
    b->samples = *(const int32_t *)args->values[BAD_SAMPLES];
    *args->instance = b;
    return DC_OK;
}

static uint32_t bad_samples(const dc_interval_args *args)
{
    return (uint32_t)((const bad *)args->instance)->samples;
}

static void bad_eval(const dc_eval_args *args)
{
    const bad *b = (const bad *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = DCT_BAD_SIGMA_S;
            args->out.sigma_a[c][i] = DCT_BAD_SIGMA_A;
            args->out.emission[c][i] = DCT_BAD_EMISSION;
        }
        switch ((dct_bad_mode)b->mode) {
        case DCT_BAD_NONE: break;
        case DCT_BAD_NAN_SIGMA_S1: args->out.sigma_s[1][i] = NAN; break;
        case DCT_BAD_INF_SIGMA_A0: args->out.sigma_a[0][i] = INFINITY; break;
        case DCT_BAD_NEG_EMISSION2: args->out.emission[2][i] = -3.0f; break;
        case DCT_BAD_NEGINF_SIGMA_S2: args->out.sigma_s[2][i] = -INFINITY; break;
        case DCT_BAD_NAN_EMISSION0: args->out.emission[0][i] = NAN; break;
        case DCT_BAD_NEG_SIGMA_A1: args->out.sigma_a[1][i] = -0.5f; break;
        }
    }
}

const dc_shader_desc dct_bad_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "test_bad",
    "A constant medium with one closure value corrupted (NaN, Inf or negative).",
    0u,
    bad_params,
    BAD_COUNT,
    bad_init,
    release_instance,
    unit_box_bounds,
    bad_samples,
    bad_eval,
    NULL,
    NULL,
    NULL,
};

/*==== Plugin table =========================================================*/

static const dc_shader_desc *const test_shaders[] = {&dct_ramp_shader, &dct_smooth_shader,
                                                     &dct_bad_shader};

const dc_plugin_desc dct_test_plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "dct_test", "1.0.0", test_shaders,
    (uint32_t)(sizeof test_shaders / sizeof test_shaders[0]),
};
