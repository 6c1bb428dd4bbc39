/*
 * homogeneous_shader.c - a constant medium inside an object-space box.
 *
 * One implementation, compiled twice: into libdecoupled as the built-in
 * "homogeneous" shader, and into build/plugins/homogeneous.so (with
 * homogeneous_plugin.c supplying the entry point).
 */
#include <stdio.h>  /* snprintf */
#include <stdlib.h> /* malloc, free */
#include <string.h> /* memcpy */

#include "decoupled_shader.h"
#include "homogeneous_shader.h"
#include "phase_param.h"

typedef struct homogeneous {
    float sigma_s[3], sigma_a[3], emission[3];
    float g;
    dc_phase_lobe lobe;
    float lower[3], upper[3];
} homogeneous;

enum { P_SIGMA_S, P_SIGMA_A, P_EMISSION, P_G, P_LOWER, P_UPPER, P_PHASE,
       P_COUNT = P_PHASE + PHASE_PARAM_COUNT };

#define COLOR_PARAM(nm, def, hlp)                                                         \
    {                                                                                     \
        DC_ABI_HEADER(dc_param_desc), nm, DC_PARAM_COLOR, 0, {{def, def, def}, 0, NULL},  \
            DC_PARAM_HAS_MIN, 0.0, 0.0, hlp, NULL, "color", "Medium"                      \
    }

static const dc_param_desc params[P_COUNT] = {
    COLOR_PARAM("sigma_s", 1.0f, "Scattering coefficient per world unit, per channel."),
    COLOR_PARAM("sigma_a", 0.0f, "Absorption coefficient per world unit, per channel."),
    COLOR_PARAM("emission", 0.0f, "Radiance emitted per world unit of path, per channel."),
    {DC_ABI_HEADER(dc_param_desc), "g", DC_PARAM_FLOAT, 0, {{0.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, -0.99, 0.99,
     "Henyey-Greenstein asymmetry: > 0 forward, < 0 backward, 0 isotropic.", "Anisotropy",
     "number", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "lower", DC_PARAM_POINT, 0, {{-1.0f, -1.0f, -1.0f}, 0, NULL},
     0, 0.0, 0.0, "Lower corner of the object-space box.", "Box min", NULL, "Bounds"},
    {DC_ABI_HEADER(dc_param_desc), "upper", DC_PARAM_POINT, 0, {{1.0f, 1.0f, 1.0f}, 0, NULL},
     0, 0.0, 0.0, "Upper corner of the object-space box.", "Box max", NULL, "Bounds"},
    PHASE_PARAM_DESCS("Medium"),
};

static dc_status homogeneous_init(const dc_init_args *args)
{
    const float *lower = (const float *)args->values[P_LOWER];
    const float *upper = (const float *)args->values[P_UPPER];
    for (int k = 0; k < 3; ++k) {
        if (!(lower[k] < upper[k])) {
            if (args->host && args->host->log)
                args->host->log(args->host, DC_LOG_ERROR,
                                "homogeneous: box 'lower' must be below 'upper' on every axis");
            return DC_ERROR_INVALID_ARGUMENT;
        }
    }
    dc_phase_lobe lobe;
    char why[256];
    if (!phase_param_lobe(args->values, P_G, P_PHASE, &lobe, why, sizeof why)) {
        char msg[320];
        snprintf(msg, sizeof msg, "homogeneous: volume '%s': %s", args->volume_name, why);
        if (args->host && args->host->log) args->host->log(args->host, DC_LOG_ERROR, msg);
        return DC_ERROR_INVALID_ARGUMENT;
    }
    homogeneous *h = (homogeneous *)malloc(sizeof *h);
    if (!h) return DC_ERROR_OUT_OF_MEMORY;
    h->lobe = lobe;
    memcpy(h->sigma_s, args->values[P_SIGMA_S], sizeof h->sigma_s);
    memcpy(h->sigma_a, args->values[P_SIGMA_A], sizeof h->sigma_a);
    memcpy(h->emission, args->values[P_EMISSION], sizeof h->emission);
    h->g = *(const float *)args->values[P_G];
    memcpy(h->lower, lower, sizeof h->lower);
    memcpy(h->upper, upper, sizeof h->upper);
    *args->instance = h;
    return DC_OK;
}

static void homogeneous_release(void *instance) { free(instance); }

static dc_status homogeneous_bounds(const dc_bounds_args *args)
{
    const homogeneous *h = (const homogeneous *)args->instance;
    memcpy(args->lower, h->lower, sizeof h->lower);
    memcpy(args->upper, h->upper, sizeof h->upper);
    return DC_OK;
}

/* A constant medium is exact with a single sample. */
static uint32_t homogeneous_samples(const dc_interval_args *args)
{
    (void)args;
    return 1;
}

static void homogeneous_eval(const dc_eval_args *args)
{
    const homogeneous *h = (const homogeneous *)args->instance;
    for (int c = 0; c < 3; ++c) {
        float *ss = args->out.sigma_s[c], *sa = args->out.sigma_a[c], *le = args->out.emission[c];
        for (uint32_t i = 0; i < args->count; ++i) {
            ss[i] = h->sigma_s[c];
            sa[i] = h->sigma_a[c];
            le[i] = h->emission[c];
        }
    }
    for (uint32_t i = 0; i < args->count; ++i) args->out.g[i] = h->g;
}

/* The lobe chosen at init; a 1.0 host never calls this and reads out.g,
 * which eval() keeps writing. */
static dc_status homogeneous_phase(const dc_phase_args *args)
{
    const homogeneous *h = (const homogeneous *)args->instance;
    args->lobes[0] = h->lobe;
    *args->count = 1;
    return DC_OK;
}

static dc_status homogeneous_majorant(const dc_interval_args *args, float *out)
{
    const homogeneous *h = (const homogeneous *)args->instance;
    float m = 0.0f;
    for (int c = 0; c < 3; ++c) {
        float st = h->sigma_s[c] + h->sigma_a[c];
        if (st > m) m = st;
    }
    *out = m;
    return DC_OK;
}

/* One span, the whole interval (ABI 1.1): a constant medium needs one
 * sample there, and its extinction bounds it. */
static dc_status homogeneous_spans(const dc_spans_args *args)
{
    const dc_interval_args whole = {DC_ABI_HEADER(dc_interval_args), args->instance, args->org, args->dir, args->t0,
                                    args->t1, 0};
    float majorant;
    homogeneous_majorant(&whole, &majorant);
    const dc_span span = {args->t0, args->t1, 1u, majorant};
    args->spans[0] = span;
    *args->count = 1;
    return DC_OK;
}

const dc_shader_desc dc_homogeneous_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "homogeneous",
    "A constant medium filling an object-space box: scattering, absorption and "
    "emission per world unit and a phase function of one lobe (Henyey-Greenstein by default).",
    0,
    params,
    P_COUNT,
    homogeneous_init,
    homogeneous_release,
    homogeneous_bounds,
    homogeneous_samples,
    homogeneous_eval,
    homogeneous_majorant,
    homogeneous_phase,
    homogeneous_spans,
};
