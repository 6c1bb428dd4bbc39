/*
 * noise_shader.c - the "noise" shader plugin: a procedural cloud, a
 * hypertexture in the sense of Perlin & Hoffert (1989). A soft shape (a
 * sphere or a box whose density fades in over `falloff` from the surface)
 * is modulated by fractal gradient noise:
 *
 *     m(p) = shell(depth(p)) * clamp(coverage + fbm(p), 0, 1)      in [0, 1]
 *     sigma_t = density * m,  sigma_s = albedo * sigma_t,
 *     sigma_a = (1 - albedo) * sigma_t,  emission = emission colour * m.
 *
 * depth(p) is the distance inside the surface and shell() a smoothstep from
 * 0 at the surface to 1 at depth `falloff`.
 */
#include <math.h>   /* ceilf, sqrtf */
#include <stdio.h>  /* snprintf */
#include <stdlib.h> /* malloc, free */
#include <string.h> /* memcpy, strcmp */

#include "decoupled_shader.h" /* the plugin ABI */
#include "gradient_noise.h"   /* fbm, GRADIENT_NOISE_BOUND */
#include "phase_param.h"      /* phase, g2, ... (ABI 1.1 lobes) */

/* Samples per wavelength of the finest octave at a step rate of 1; see
 * noise_samples(). */
#define NOISE_SAMPLES_PER_WAVELENGTH 4.0f
#define NOISE_MAX_SAMPLES 65536u

typedef enum noise_shape { SHAPE_SPHERE, SHAPE_BOX } noise_shape;

typedef struct noise_cloud {
    fbm_settings fbm;
    float coverage, density;
    float albedo[3], emission[3];
    float g;
    dc_phase_lobe lobe;
    noise_shape shape;
    float radius;
    float lower[3], upper[3];
    float falloff;
    float finest_wavelength; /* object units */
    float peak;              /* bound on clamp(coverage + fbm, 0, 1) */
} noise_cloud;

enum {
    P_OCTAVES, P_FREQUENCY, P_LACUNARITY, P_GAIN, P_SEED, P_COVERAGE,
    P_DENSITY, P_ALBEDO, P_EMISSION, P_G,
    P_SHAPE, P_RADIUS, P_LOWER, P_UPPER, P_FALLOFF, P_PHASE,
    P_COUNT = P_PHASE + PHASE_PARAM_COUNT
};

#define HAS_RANGE (DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX)

static const dc_param_desc params[P_COUNT] = {
    {DC_ABI_HEADER(dc_param_desc), "octaves", DC_PARAM_INT, 0, {{0, 0, 0}, 5, NULL}, HAS_RANGE,
     1.0, 12.0, "Number of noise octaves summed; each adds detail lacunarity times finer.",
     "Octaves", "number", "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "frequency", DC_PARAM_FLOAT, 0, {{2.0f, 0, 0}, 0, NULL},
     HAS_RANGE, 0.001, 1000.0, "Noise lattice cells per object unit in the first octave.",
     "Frequency", "number", "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "lacunarity", DC_PARAM_FLOAT, 0, {{2.0f, 0, 0}, 0, NULL},
     HAS_RANGE, 1.0, 8.0, "Frequency ratio between successive octaves.", "Lacunarity",
     "number", "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "gain", DC_PARAM_FLOAT, 0, {{0.5f, 0, 0}, 0, NULL}, HAS_RANGE,
     0.0, 1.0, "Amplitude ratio between successive octaves (roughness).", "Gain", "number",
     "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "seed", DC_PARAM_INT, 0, {{0, 0, 0}, 0, NULL}, 0, 0.0, 0.0,
     "Selects one of many unrelated noise fields.", "Seed", "number", "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "coverage", DC_PARAM_FLOAT, 0, {{0.5f, 0, 0}, 0, NULL},
     HAS_RANGE, 0.0, 1.0,
     "Added to the noise before clamping to [0, 1]: higher fills more of the shape.",
     "Coverage", "number", "Noise"},
    {DC_ABI_HEADER(dc_param_desc), "density", DC_PARAM_FLOAT, 0, {{4.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0, "Extinction coefficient per world unit where the cloud is full.",
     "Density", "number", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "albedo", DC_PARAM_COLOR, 0, {{0.9f, 0.9f, 0.9f}, 0, NULL},
     HAS_RANGE, 0.0, 1.0, "Single-scattering albedo sigma_s / sigma_t, per channel.", "Albedo",
     "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "emission", DC_PARAM_COLOR, 0, {{0.0f, 0.0f, 0.0f}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Radiance emitted per world unit of path where the cloud is full, per channel.",
     "Emission", "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "g", DC_PARAM_FLOAT, 0, {{0.0f, 0, 0}, 0, NULL}, HAS_RANGE,
     -0.99, 0.99, "Henyey-Greenstein asymmetry: > 0 forward, < 0 backward, 0 isotropic.",
     "Anisotropy", "number", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "shape", DC_PARAM_STRING, 0, {{0, 0, 0}, 0, "sphere"}, 0, 0.0,
     0.0, "Region the cloud fills: \"sphere\" (centred at the origin) or \"box\".", "Shape",
     "popup", "Shape"},
    {DC_ABI_HEADER(dc_param_desc), "radius", DC_PARAM_FLOAT, 0, {{1.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0, "Radius of the sphere in object units (shape \"sphere\").",
     "Radius", "number", "Shape"},
    {DC_ABI_HEADER(dc_param_desc), "lower", DC_PARAM_POINT, 0, {{-1.0f, -1.0f, -1.0f}, 0, NULL},
     0, 0.0, 0.0, "Lower corner of the box (shape \"box\").", "Box min", NULL, "Shape"},
    {DC_ABI_HEADER(dc_param_desc), "upper", DC_PARAM_POINT, 0, {{1.0f, 1.0f, 1.0f}, 0, NULL}, 0,
     0.0, 0.0, "Upper corner of the box (shape \"box\").", "Box max", NULL, "Shape"},
    {DC_ABI_HEADER(dc_param_desc), "falloff", DC_PARAM_FLOAT, 0, {{0.25f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0,
     "Depth below the surface over which the density fades in; 0 is a hard edge.",
     "Falloff width", "number", "Shape"},
    PHASE_PARAM_DESCS("Medium"),
};

static dc_status noise_fail(const dc_init_args *args, const char *what)
{
    char msg[256];
    snprintf(msg, sizeof msg, "noise: volume '%s': %s", args->volume_name, what);
    if (args->host && args->host->log) args->host->log(args->host, DC_LOG_ERROR, msg);
    return DC_ERROR_INVALID_ARGUMENT;
}

static float param_float(const dc_init_args *args, int i) { return *(const float *)args->values[i]; }

static dc_status noise_init(const dc_init_args *args)
{
    const char *shape = *(const char *const *)args->values[P_SHAPE];
    noise_shape kind;
    if (shape && strcmp(shape, "sphere") == 0) {
        kind = SHAPE_SPHERE;
    } else if (shape && strcmp(shape, "box") == 0) {
        kind = SHAPE_BOX;
    } else {
        char what[160];
        snprintf(what, sizeof what, "shape \"%.64s\" is neither \"sphere\" nor \"box\"",
                 shape ? shape : "(null)");
        return noise_fail(args, what);
    }
    const float radius = param_float(args, P_RADIUS);
    if (kind == SHAPE_SPHERE && !(radius > 0.0f)) return noise_fail(args, "radius must be positive");
    const float *lower = (const float *)args->values[P_LOWER];
    const float *upper = (const float *)args->values[P_UPPER];
    if (kind == SHAPE_BOX)
        for (int k = 0; k < 3; ++k)
            if (!(lower[k] < upper[k]))
                return noise_fail(args, "box 'lower' must be below 'upper' on every axis");

    dc_phase_lobe lobe;
    char why[200];
    if (!phase_param_lobe(args->values, P_G, P_PHASE, &lobe, why, sizeof why)) return noise_fail(args, why);

    noise_cloud *n = (noise_cloud *)malloc(sizeof *n);
    if (!n) return DC_ERROR_OUT_OF_MEMORY;
    n->lobe = lobe;
    n->fbm.octaves = *(const int32_t *)args->values[P_OCTAVES];
    n->fbm.frequency = param_float(args, P_FREQUENCY);
    n->fbm.lacunarity = param_float(args, P_LACUNARITY);
    n->fbm.gain = param_float(args, P_GAIN);
    n->fbm.seed = (uint32_t)*(const int32_t *)args->values[P_SEED];
    n->coverage = param_float(args, P_COVERAGE);
    n->density = param_float(args, P_DENSITY);
    memcpy(n->albedo, args->values[P_ALBEDO], sizeof n->albedo);
    memcpy(n->emission, args->values[P_EMISSION], sizeof n->emission);
    n->g = param_float(args, P_G);
    n->shape = kind;
    n->radius = radius;
    memcpy(n->lower, lower, sizeof n->lower);
    memcpy(n->upper, upper, sizeof n->upper);
    n->falloff = param_float(args, P_FALLOFF);
    n->finest_wavelength = fbm_finest_wavelength(&n->fbm);
    const float peak = n->coverage + GRADIENT_NOISE_BOUND;
    n->peak = peak > 1.0f ? 1.0f : peak;
    *args->instance = n;
    return DC_OK;
}

static void noise_release(void *instance) { free(instance); }

static dc_status noise_bounds(const dc_bounds_args *args)
{
    const noise_cloud *n = (const noise_cloud *)args->instance;
    if (n->shape == SHAPE_SPHERE) {
        for (int k = 0; k < 3; ++k) {
            args->lower[k] = -n->radius;
            args->upper[k] = n->radius;
        }
    } else {
        memcpy(args->lower, n->lower, sizeof n->lower);
        memcpy(args->upper, n->upper, sizeof n->upper);
    }
    return DC_OK;
}

/* Distance of p inside the shape's surface (negative outside). */
static float noise_depth(const noise_cloud *n, float x, float y, float z)
{
    if (n->shape == SHAPE_SPHERE) return n->radius - sqrtf(x * x + y * y + z * z);
    const float p[3] = {x, y, z};
    float depth = p[0] - n->lower[0];
    for (int k = 0; k < 3; ++k) {
        const float below = p[k] - n->lower[k], above = n->upper[k] - p[k];
        if (below < depth) depth = below;
        if (above < depth) depth = above;
    }
    return depth;
}

/* Smoothstep from 0 at the surface to 1 at depth `falloff`; non-decreasing. */
static float noise_shell(const noise_cloud *n, float depth)
{
    if (depth <= 0.0f) return 0.0f;
    if (depth >= n->falloff) return 1.0f;
    const float s = depth / n->falloff;
    return s * s * (3.0f - 2.0f * s);
}

/* Steps from the finest feature. The smallest structure in the field is the
 * wavelength of the highest octave, lambda = 1 / (frequency
 * lacunarity^(octaves-1)) object units (one lattice cell of that octave).
 * NOISE_SAMPLES_PER_WAVELENGTH = 4 is twice the Nyquist rate of that octave:
 * the piecewise-constant record then follows every octave's bumps instead of
 * averaging them away, and the tests show that doubling the rate changes
 * transmittance and emission by well under 1%. A smooth cloud (few octaves)
 * thus asks for far fewer steps than a detailed one; the step rate scales
 * this to trade bias for cost. */
static uint32_t noise_samples(const dc_interval_args *args)
{
    const noise_cloud *n = (const noise_cloud *)args->instance;
    const float *d = args->dir;
    const float length = (args->t1 - args->t0) * sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    /* The slack keeps a count that is whole in exact arithmetic (a chord
     * through the centre) from rounding up because of float rounding. */
    const float count =
        ceilf(NOISE_SAMPLES_PER_WAVELENGTH * length / n->finest_wavelength * (1.0f - 1e-5f));
    if (!(count >= 1.0f)) return 1; /* also catches NaN */
    return count > (float)NOISE_MAX_SAMPLES ? NOISE_MAX_SAMPLES : (uint32_t)count;
}

static float clamp01(float x) { return x < 0.0f ? 0.0f : (x > 1.0f ? 1.0f : x); }

static void noise_eval(const dc_eval_args *args)
{
    const noise_cloud *n = (const noise_cloud *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        const float x = args->px[i], y = args->py[i], z = args->pz[i];
        const float shell = noise_shell(n, noise_depth(n, x, y, z));
        /* The host zero-filled the outputs: points outside the shape are done. */
        if (shell == 0.0f) continue;
        const float m = shell * clamp01(n->coverage + fbm(&n->fbm, x, y, z));
        const float sigma_t = n->density * m;
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = n->albedo[c] * sigma_t;
            args->out.sigma_a[c][i] = (1.0f - n->albedo[c]) * sigma_t;
            args->out.emission[c][i] = n->emission[c] * m;
        }
        args->out.g[i] = n->g;
    }
}

/* sigma_s + sigma_a = density * m in every channel, and m is at most
 * shell * clamp(coverage + GRADIENT_NOISE_BOUND, 0, 1) since |fbm| never
 * exceeds the bound of one octave. For a sphere the shell factor is bounded
 * by its value at the interval's closest approach to the centre. */
static dc_status noise_majorant(const dc_interval_args *args, float *out)
{
    const noise_cloud *n = (const noise_cloud *)args->instance;
    float shell = 1.0f;
    if (n->shape == SHAPE_SPHERE) {
        const float *o = args->org, *d = args->dir;
        const float dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        float t = dd > 0.0f ? -(o[0] * d[0] + o[1] * d[1] + o[2] * d[2]) / dd : args->t0;
        t = t < args->t0 ? args->t0 : (t > args->t1 ? args->t1 : t);
        const float c[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
        const float closest = sqrtf(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        /* Give the depth a little slack for rounding before the shell. */
        shell = noise_shell(n, n->radius - closest + 1e-4f * n->radius);
    }
    *out = n->density * n->peak * shell * (1.0f + 1e-5f);
    return DC_OK;
}

/* The lobe chosen at init (ABI 1.1); a 1.0 host reads eval()'s g instead. */
static dc_status noise_phase(const dc_phase_args *args)
{
    args->lobes[0] = ((const noise_cloud *)args->instance)->lobe;
    *args->count = 1;
    return DC_OK;
}

/* The occupied span of a sphere cloud (ABI 1.1): its chord, a little
 * longer for rounding (the box's corners outside the sphere are empty),
 * with the samples and majorant of that chord. A box cloud fills its
 * bounds: one span, the whole interval. */
static dc_status noise_spans(const dc_spans_args *args)
{
    const noise_cloud *n = (const noise_cloud *)args->instance;
    float t0 = args->t0, t1 = args->t1;
    if (n->shape == SHAPE_SPHERE) {
        const float *o = args->org, *d = args->dir;
        const double a = (double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2];
        const double b = (double)o[0] * d[0] + (double)o[1] * d[1] + (double)o[2] * d[2];
        const double r = n->radius * (1.0 + 1e-5);
        const double c = (double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2] - r * r;
        const double disc = b * b - a * c;
        if (!(a > 0.0) || !(disc > 0.0)) {
            *args->count = 0; /* the chord misses the sphere: empty */
            return DC_OK;
        }
        const double q = sqrt(disc);
        const double in = (-b - q) / a, out = (-b + q) / a;
        if (in > t0) t0 = (float)in;
        if (out < t1) t1 = (float)out;
        if (!(t1 > t0)) {
            *args->count = 0;
            return DC_OK;
        }
    }
    const dc_interval_args chord = {DC_ABI_HEADER(dc_interval_args), args->instance, args->org, args->dir, t0, t1, 0};
    dc_span span = {t0, t1, noise_samples(&chord), 0.0f};
    noise_majorant(&chord, &span.majorant);
    args->spans[0] = span;
    *args->count = 1;
    return DC_OK;
}

static const dc_shader_desc noise_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "noise",
    "A procedural cloud: a sphere or box with a soft edge, filled with fractal gradient "
    "noise (a Perlin-Hoffert hypertexture). Asks for four steps per wavelength of its "
    "finest octave.",
    0,
    params,
    P_COUNT,
    noise_init,
    noise_release,
    noise_bounds,
    noise_samples,
    noise_eval,
    noise_majorant,
    noise_phase,
    noise_spans,
};

static const dc_shader_desc *const shaders[] = {&noise_shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "noise", "1.0.0", shaders,
    (uint32_t)(sizeof shaders / sizeof shaders[0]),
};

/* Hand the host the one-shader table. [load-time, serialized] */
DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
