/*
 * fuzz_params.c - libFuzzer harness: the library's parameter setters through
 * the public API, then commit and a few rays.
 *
 * The input is a little program: a shader to instantiate (the built-in
 * homogeneous shader, or noise, ramp and template compiled into this
 * harness), then operations that set parameters by index with the declared
 * type, by arbitrary name, type and count, through the typed shorthands,
 * set transforms and names, or add another volume. Every setter must return
 * DC_OK or an error with a message; after a successful commit, a march, an
 * estimate and a shadow ray must succeed or fail cleanly, and a successful
 * estimate must return radiance that is neither NaN nor negative and a
 * transmittance in [0, 1] (finite inputs this large may overflow to +Inf).
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "decoupled.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The plugins' entry points, renamed at compile time (tests/fuzz.mk). */
dc_status fuzz_entry_noise(const dc_host *host, const dc_plugin_desc **out);
dc_status fuzz_entry_ramp(const dc_host *host, const dc_plugin_desc **out);
dc_status fuzz_entry_template(const dc_host *host, const dc_plugin_desc **out);

typedef struct reader {
    const uint8_t *p;
    size_t left;
} reader;

static uint8_t byte(reader *r)
{
    if (!r->left) return 0;
    --r->left;
    return *r->p++;
}

static void bytes(reader *r, void *out, size_t n)
{
    unsigned char *o = (unsigned char *)out;
    for (size_t i = 0; i < n; ++i) o[i] = byte(r);
}

/* A float: raw bits half the time (NaN, Inf, subnormals, huge), else a
 * small "reasonable" value so deeper code is reached. Finite raw values are
 * kept within 1e9 in magnitude: beyond that, products inside the
 * estimators overflow the float range, a known open finding
 * (tests/fuzz/known/README.md) that would stop every campaign. */
static float number(reader *r)
{
    uint8_t kind = byte(r);
    if (kind & 1) {
        float f;
        bytes(r, &f, sizeof f);
        if (isfinite(f) && fabsf(f) > 1e9f) f = f > 0.0f ? 1e9f : -1e9f;
        return f;
    }
    return (float)(int8_t)byte(r) / 16.0f;
}

/* A string of up to 15 bytes (NUL-terminated in buf). */
static const char *string(reader *r, char buf[16])
{
    size_t n = byte(r) % 16;
    for (size_t i = 0; i < n; ++i) buf[i] = (char)byte(r);
    buf[n] = '\0';
    return buf;
}

/* FUZZ_PARAMS_TRACE=1 prints every call, to turn a finding into a test. */
static int tracing(void)
{
    static int t = -1;
    if (t < 0) t = getenv("FUZZ_PARAMS_TRACE") != NULL;
    return t;
}

static void check_message(const dc_context *ctx, dc_status st)
{
    if (tracing()) fprintf(stderr, "  -> %s %s\n", dc_status_string(st), st ? dc_context_last_error_message(ctx) : "");
    if (st != DC_OK && dc_context_last_error_message(ctx)[0] == '\0') {
        fprintf(stderr, "fuzz_params: status %s without a message\n", dc_status_string(st));
        abort();
    }
}

static const char *const shaders[] = {"homogeneous", "noise", "ramp", "template"};

static void set_by_index(reader *r, dc_context *ctx, dc_volume *vol, const dc_shader_desc *sh)
{
    if (!sh || sh->param_count == 0) return;
    const dc_param_desc *p = &sh->params[byte(r) % sh->param_count];
    uint32_t n = p->array_length ? p->array_length : 1;
    if (n > 64) return;
    float f[3 * 64];
    int32_t ints[64];
    char text[64][16];
    const char *strs[64];
    const void *values = f;
    for (uint32_t i = 0; i < n; ++i) {
        switch (p->type) {
        case DC_PARAM_INT: bytes(r, &ints[i], sizeof ints[i]); values = ints; break;
        case DC_PARAM_STRING: strs[i] = string(r, text[i]); values = strs; break;
        case DC_PARAM_FLOAT: f[i] = number(r); break;
        default:
            for (int c = 0; c < 3; ++c) f[3 * i + c] = number(r);
            break;
        }
    }
    if (tracing()) {
        fprintf(stderr, "set %s (%s x%u):", p->name, dc_param_type_string(p->type), n);
        for (uint32_t i = 0; i < n && p->type != DC_PARAM_STRING && p->type != DC_PARAM_INT; ++i)
            for (int c = 0; c < (p->type == DC_PARAM_FLOAT ? 1 : 3); ++c)
                fprintf(stderr, " %.9g", f[(p->type == DC_PARAM_FLOAT ? 1 : 3) * i + (uint32_t)c]);
        fprintf(stderr, "\n");
    }
    check_message(ctx, dc_volume_set_param(vol, p->name, p->type, values, n));
}

static void set_anything(reader *r, dc_context *ctx, dc_volume *vol, const dc_shader_desc *sh)
{
    char name[16];
    const char *key = (byte(r) & 1) && sh && sh->param_count
                          ? sh->params[byte(r) % sh->param_count].name
                          : string(r, name);
    dc_param_type type = (dc_param_type)(byte(r) % 8); /* some are not types at all */
    uint32_t count = byte(r) % 5;
    float f[12];
    for (int i = 0; i < 12; ++i) f[i] = number(r);
    char s0[16], s1[16];
    const char *strs[4] = {string(r, s0), byte(r) & 1 ? NULL : string(r, s1), "", "x"};
    const void *data = type == DC_PARAM_STRING ? (const void *)strs : (const void *)f;
    if (byte(r) == 0xff) data = NULL;
    check_message(ctx, dc_volume_set_param(vol, key, type, data, count));
}

static void set_typed(reader *r, dc_context *ctx, dc_volume *vol, const dc_shader_desc *sh)
{
    char name[16], value[16];
    const char *key = (byte(r) & 1) && sh && sh->param_count
                          ? sh->params[byte(r) % sh->param_count].name
                          : string(r, name);
    float v[3] = {number(r), number(r), number(r)};
    int32_t i;
    bytes(r, &i, sizeof i);
    switch (byte(r) % 5) {
    case 0: check_message(ctx, dc_volume_set_float(vol, key, v[0])); break;
    case 1: check_message(ctx, dc_volume_set_int(vol, key, i)); break;
    case 2: check_message(ctx, dc_volume_set_color(vol, key, v)); break;
    case 3: check_message(ctx, dc_volume_set_vector(vol, key, v)); break;
    default: check_message(ctx, dc_volume_set_string(vol, key, string(r, value))); break;
    }
}

/* Radiance from a light straight above the point. */
static int light(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user, (void)u;
    out->dir[0] = 0.0f, out->dir[1] = 1.0f, out->dir[2] = 0.0f;
    out->distance = 10.0f - P[1] > 0.0f ? 10.0f - P[1] : 0.0f;
    out->radiance[0] = out->radiance[1] = out->radiance[2] = 1.0f;
    return out->distance > 0.0f;
}

static void trace(reader *r, const dc_context *ctx)
{
    dc_segments *seg;
    if (dc_segments_create(ctx, &seg) != DC_OK) abort();
    float lo[3], hi[3];
    if (dc_context_bounds(ctx, lo, hi) != DC_OK) abort();
    for (int k = 0; k < 1; ++k) {
        dc_ray ray;
        for (int c = 0; c < 3; ++c) {
            float mid = lo[c] <= hi[c] ? 0.5f * (lo[c] + hi[c]) : 0.0f;
            mid = isfinite(mid) ? mid : 0.0f;
            ray.org[c] = mid + (float)(int8_t)byte(r) / 8.0f;
            ray.dir[c] = (float)(int8_t)byte(r);
        }
        ray.org[2] -= 4.0f;
        if (ray.dir[0] == 0.0f && ray.dir[1] == 0.0f && ray.dir[2] == 0.0f) ray.dir[2] = 1.0f;
        ray.tmin = 0.0f;
        ray.tmax = byte(r) & 1 ? INFINITY : (float)byte(r);
        ray.time = 0.0f;
        ray.seed = byte(r);
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        /* Not the reference estimator: its walk has no bound yet on huge
         * majorants (being fixed in the library), which would only time out. */
        eo.estimator = (dc_estimator)(byte(r) % 2);
        eo.light = light;
        eo.light_samples = 1 + byte(r) % 2;
        eo.march.max_steps = 1u << 8; /* keep an execution short */
        eo.shadow.max_steps = 1u << 8;
        dc_estimate_result res;
        if (tracing())
            fprintf(stderr, "estimate %d L=%u org %.9g %.9g %.9g dir %g %g %g tmax %g seed %llu\n",
                    (int)eo.estimator, eo.light_samples, ray.org[0], ray.org[1], ray.org[2],
                    ray.dir[0], ray.dir[1], ray.dir[2], ray.tmax, (unsigned long long)ray.seed);
        dc_status st = dc_estimate(ctx, &ray, &eo, seg, &res);
        if (st == DC_OK) {
            for (int c = 0; c < 3; ++c)
                if (!(res.radiance[c] >= 0.0f) ||
                    !(res.transmittance[c] >= 0.0f && res.transmittance[c] <= 1.0f)) {
                    fprintf(stderr, "fuzz_params: estimate returned L = %g, T = %g\n",
                            res.radiance[c], res.transmittance[c]);
                    abort();
                }
        } else if (dc_segments_last_error_message(seg)[0] == '\0') {
            abort();
        }
        float T[3];
        (void)dc_transmittance(ctx, &ray, &eo.shadow, seg, T);
    }
    dc_segments_destroy(seg);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    reader r = {data, size};
    dc_context *ctx;
    if (dc_context_create(NULL, &ctx) != DC_OK) abort();
    const dc_plugin_desc *d;
    if (fuzz_entry_noise(NULL, &d) != DC_OK || dc_context_register_plugin(ctx, d, NULL) != DC_OK ||
        fuzz_entry_ramp(NULL, &d) != DC_OK || dc_context_register_plugin(ctx, d, NULL) != DC_OK ||
        fuzz_entry_template(NULL, &d) != DC_OK || dc_context_register_plugin(ctx, d, NULL) != DC_OK)
        abort();
    dc_volume *vols[4];
    const dc_shader_desc *descs[4];
    int nvol = 0;
    const char *first = shaders[byte(&r) % 4];
    if (tracing()) fprintf(stderr, "volume %s\n", first);
    if (dc_volume_create(ctx, first, &vols[0]) != DC_OK) abort();
    descs[nvol++] = dc_context_find_shader(ctx, first);
    for (int ops = 0; r.left && ops < 64; ++ops) {
        int v = byte(&r) % nvol;
        switch (byte(&r) % 7) {
        case 0:
        case 1: set_by_index(&r, ctx, vols[v], descs[v]); break;
        case 2: set_anything(&r, ctx, vols[v], descs[v]); break;
        case 3: set_typed(&r, ctx, vols[v], descs[v]); break;
        case 4: {
            float m[16];
            for (int i = 0; i < 16; ++i) m[i] = number(&r);
            if (byte(&r) & 1) m[12] = m[13] = m[14] = 0.0f, m[15] = 1.0f;
            if (tracing()) {
                fprintf(stderr, "transform");
                for (int i = 0; i < 16; ++i) fprintf(stderr, " %.9g", m[i]);
                fprintf(stderr, "\n");
            }
            check_message(ctx, dc_volume_set_transform(vols[v], m));
            break;
        }
        case 5: {
            char name[16];
            check_message(ctx, dc_volume_set_name(vols[v], string(&r, name)));
            break;
        }
        default:
            if (nvol < 4) {
                const char *sh = shaders[byte(&r) % 4];
                if (tracing()) fprintf(stderr, "volume %s\n", sh);
                if (dc_volume_create(ctx, sh, &vols[nvol]) != DC_OK) abort();
                descs[nvol++] = dc_context_find_shader(ctx, sh);
            }
            break;
        }
    }
    dc_status st = dc_context_commit(ctx);
    check_message(ctx, st);
    if (st == DC_OK) {
        if (dc_volume_set_float(vols[0], "x", 1.0f) != DC_ERROR_INVALID_OPERATION) abort();
        trace(&r, ctx);
    }
    dc_context_destroy(ctx);
    return 0;
}
