/*
 * template_plugin.c - the smallest complete shader plugin: a sphere of
 * constant density. Copy this folder to start a new plugin:
 *
 *     cp -r plugins/template plugins/myshader
 *     rename template -> myshader in plugin.mk and in the names below
 *     make build/plugins/myshader.so
 *
 * The walk-through in docs/PLUGINS.md follows this file section by section.
 */

/* The only header a plugin includes: the ABI structs and macros. A plugin
 * never includes decoupled.h and never links libdecoupled; everything it
 * needs from the host arrives through the dc_host table. */
#include "decoupled_shader.h"

#include <math.h>   /* ceilf, sqrtf */
#include <stdio.h>  /* snprintf, for error messages */
#include <stdlib.h> /* malloc, free */
#include <string.h> /* memcpy */

/*---- 1. The instance: what init() keeps --------------------------------------
 * The host owns the parameter values and lends them to init() only for the
 * duration of the call, so copy what the shader needs later into a struct
 * of your own. The host hands the pointer back to every other callback. */
typedef struct template_sphere {
    float radius;
    float density;   /* extinction per world unit */
    float albedo[3]; /* sigma_s / sigma_t per channel */
    float g;
} template_sphere;

/*---- 2. The parameter table ------------------------------------------------
 * One static, const entry per parameter, OSL-style: name, type, array length
 * (0 for a scalar), default, then metadata. The host refuses values outside
 * min/max when DC_PARAM_HAS_MIN / DC_PARAM_HAS_MAX are set, so init() never
 * sees them. init() finds each value at the same index as its descriptor;
 * an enum keeps the two in step. */
enum { P_RADIUS, P_DENSITY, P_ALBEDO, P_G, P_COUNT };

static const dc_param_desc params[P_COUNT] = {
    {
        DC_ABI_HEADER(dc_param_desc), /* abi_version, struct_size: always first */
        "radius",                     /* name: an identifier, unique in the shader */
        DC_PARAM_FLOAT,               /* type */
        0,                            /* array_length: 0 = scalar */
        {{1.0f, 0, 0}, 0, NULL},      /* default: f[] for float/colour/vector/point, i, s */
        DC_PARAM_HAS_MIN,             /* flags: which of min/max are enforced */
        0.0, 0.0,                     /* min, max (max unused here) */
        "Radius of the sphere in object units.", /* help: one sentence */
        "Radius",                     /* label for a UI */
        "number",                     /* widget hint, as in OSL */
        "Shape",                      /* page: UI grouping */
    },
    {DC_ABI_HEADER(dc_param_desc), "density", DC_PARAM_FLOAT, 0, {{1.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN, 0.0, 0.0, "Extinction coefficient per world unit.", "Density", "number",
     "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "albedo", DC_PARAM_COLOR, 0, {{0.8f, 0.8f, 0.8f}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 0.0, 1.0,
     "Fraction of extinction that scatters, per channel.", "Albedo", "color", "Medium"},
    {DC_ABI_HEADER(dc_param_desc), "g", DC_PARAM_FLOAT, 0, {{0.0f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, -0.99, 0.99,
     "Henyey-Greenstein asymmetry: > 0 forward, < 0 backward, 0 isotropic.", "Anisotropy",
     "number", "Medium"},
};

/*---- 3. init() and release() -------------------------------------------------
 * Called once per volume at dc_context_commit(), one call at a time
 * ([load-time, serialized]). Validate what min/max cannot express, then
 * build the instance. On failure, say why through host->log at
 * DC_LOG_ERROR, naming the volume and the parameter: the host puts that text
 * into the error message the user sees. values[i] points at float[1],
 * int32_t[1], float[3] or const char *[1] (more for arrays). */
static dc_status template_init(const dc_init_args *args)
{
    const float radius = *(const float *)args->values[P_RADIUS];
    if (!(radius > 0.0f)) {
        char msg[200];
        snprintf(msg, sizeof msg, "template: volume '%s': radius %g must be positive",
                 args->volume_name, (double)radius);
        args->host->log(args->host, DC_LOG_ERROR, msg);
        return DC_ERROR_INVALID_ARGUMENT;
    }
    template_sphere *s = (template_sphere *)malloc(sizeof *s);
    if (!s) return DC_ERROR_OUT_OF_MEMORY;
    s->radius = radius;
    s->density = *(const float *)args->values[P_DENSITY];
    memcpy(s->albedo, args->values[P_ALBEDO], sizeof s->albedo);
    s->g = *(const float *)args->values[P_G];
    *args->instance = s; /* handed back as args->instance from now on */
    return DC_OK;
}

/* Free what init() made. The plugin allocates and frees its own memory;
 * nothing allocated on one side of the ABI is freed on the other. */
static void template_release(void *instance) { free(instance); }

/*---- 4. bounds() ---------------------------------------------------------------
 * The object-space box outside of which the shader is zero. The host clips
 * every ray to it and never evaluates outside, so make it tight.
 * From here on every callback is [thread-safe]: called concurrently from
 * many threads, so read the instance, write only the outputs, keep no
 * mutable static or global state. */
static dc_status template_bounds(const dc_bounds_args *args)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = -s->radius;
        args->upper[k] = s->radius;
    }
    return DC_OK;
}

/*---- 5. samples() --------------------------------------------------------------
 * How many steps the interval [t0, t1] of a ray needs. The host records one
 * constant closure per step, so anything that varies inside a step is
 * averaged away: this count is the shader's bias/cost dial. Here the only
 * feature is the sphere's surface, which a step straddles with an error of
 * at most density * step length, so ask for 16 steps per radius of path.
 * t0 and t1 are world distances; the object-space length of the interval is
 * (t1 - t0) * |dir|. Must return >= 1; the host multiplies by its step rate. */
#define TEMPLATE_STEPS_PER_RADIUS 16.0f

static uint32_t template_samples(const dc_interval_args *args)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    const float *d = args->dir;
    const float length = (args->t1 - args->t0) * sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    /* (1 - 1e-5): a whole count must not round up to one more step because
     * the interval ends carry float rounding. */
    const float n = ceilf(TEMPLATE_STEPS_PER_RADIUS * length / s->radius * (1.0f - 1e-5f));
    /* Cap before converting: a float past the uint32 range (or Inf, for an
     * endless interval) has no defined conversion. NaN fails the test: 1. */
    if (!(n >= 1.0f)) return 1u;
    return n < 16777216.0f ? (uint32_t)n : 16777216u;
}

/*---- 6. eval() -----------------------------------------------------------------
 * A batch of count points (object space), structure of arrays. Write the
 * closure of each point: sigma_s and sigma_a per world unit, emission per
 * world unit, the phase asymmetry g. The host zero-filled every output, so
 * points outside the medium can simply be skipped. */
static void template_eval(const dc_eval_args *args)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    const float r2 = s->radius * s->radius;
    for (uint32_t i = 0; i < args->count; ++i) {
        const float x = args->px[i], y = args->py[i], z = args->pz[i];
        if (x * x + y * y + z * z > r2) continue;
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = s->density * s->albedo[c];
            args->out.sigma_a[c][i] = s->density * (1.0f - s->albedo[c]);
        }
        args->out.g[i] = s->g;
    }
}

/*---- 7. majorant() (optional) --------------------------------------------------
 * An upper bound of max over channels of sigma_s + sigma_a over the interval,
 * used only by the unbiased reference estimator. Leave the pointer NULL if
 * no cheap bound exists; that estimator then refuses the shader. */
static dc_status template_majorant(const dc_interval_args *args, float *out)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    *out = s->density;
    return DC_OK;
}

/*---- 7b. phase() (optional, since ABI 1.1) -------------------------------------
 * The phase function as 1 to DC_SHADER_MAX_LOBES weighted lobes of the types
 * in dc_phase_type (HG, Rayleigh, Draine, approximate Mie, ...). The host
 * calls it once after init() and normalises the weights; where this volume
 * overlaps another, it mixes their lobes by sigma_s. Without it (NULL, as in
 * every 1.0 plugin) the phase function is HG with eval()'s out.g; with it,
 * out.g is ignored by a 1.1 host. Writing g in eval() as well keeps the
 * plugin rendering the same in a 1.0 host. For a cloud, two lobes, e.g.
 *     lobes[0] = HG(+0.8) weight 0.9, lobes[1] = HG(-0.3) weight 0.1,
 * or one DC_PHASE_MIE lobe with a droplet diameter. */
static dc_status template_phase(const dc_phase_args *args)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    const dc_phase_lobe hg = {DC_PHASE_HG, {1.0f, 1.0f, 1.0f}, {s->g, 0.0f, 0.0f}};
    args->lobes[0] = hg;
    *args->count = 1;
    return DC_OK;
}

/*---- 7c. spans() (optional, since ABI 1.1) -------------------------------------
 * Where along the interval the shader is not empty: everything outside the
 * spans written is skipped (no steps, no eval() calls), and each span has
 * its own sample count and majorant. The sphere fills only its chord of the
 * bounding box: one span, or none when the ray misses the sphere. */
static dc_status template_spans(const dc_spans_args *args)
{
    const template_sphere *s = (const template_sphere *)args->instance;
    const float *o = args->org, *d = args->dir;
    /* |o + t d| = radius, with a little slack for rounding. */
    const double a = (double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2];
    const double b = (double)o[0] * d[0] + (double)o[1] * d[1] + (double)o[2] * d[2];
    const double r = s->radius * (1.0 + 1e-5);
    const double disc = b * b - a * ((double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2] - r * r);
    *args->count = 0;
    if (!(a > 0.0) || !(disc > 0.0)) return DC_OK; /* a miss: the interval is empty */
    float t0 = (float)((-b - sqrt(disc)) / a), t1 = (float)((-b + sqrt(disc)) / a);
    if (t0 < args->t0) t0 = args->t0;
    if (t1 > args->t1) t1 = args->t1;
    if (!(t1 > t0)) return DC_OK;
    const dc_interval_args chord = {DC_ABI_HEADER(dc_interval_args), args->instance, args->org, args->dir, t0, t1, 0};
    const dc_span span = {t0, t1, template_samples(&chord), s->density};
    args->spans[0] = span;
    *args->count = 1;
    return DC_OK;
}

/*---- 8. The shader descriptor --------------------------------------------------
 * Static and const: the host keeps pointers into it while the plugin is
 * loaded. The name must be unique among every shader a context loads. */
static const dc_shader_desc template_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "template",
    "A sphere of constant density: the plugin to copy when writing a new shader.",
    0, /* flags: DC_SHADER_THREAD_UNSAFE if the callbacks above cannot be reentrant */
    params,
    P_COUNT,
    template_init,
    template_release,
    template_bounds,
    template_samples,
    template_eval,
    template_majorant,
    template_phase, /* since ABI 1.1; a field the plugin leaves out is NULL */
    template_spans, /* since ABI 1.1 */
};

/*---- 9. The entry point --------------------------------------------------------
 * The one exported symbol (everything else is hidden by -fvisibility=hidden).
 * The host calls it once after loading the file. Check the host's ABI major
 * if you rely on services newer than 1.0, store the table in *out and
 * return DC_OK. */
static const dc_shader_desc *const shaders[] = {&template_shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc),
    "template", /* plugin name: the file is template.so */
    "1.0.0",    /* the plugin's own version */
    shaders,
    (uint32_t)(sizeof shaders / sizeof shaders[0]),
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host; /* keep it if a shader needs host->resolve_path at init */
    *out = &plugin;
    return DC_OK;
}
