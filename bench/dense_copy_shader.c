/*
 * dense_copy_shader.c - the dense copy of a grid shader.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dense_copy_shader.h"
#include "forward.h"

typedef struct dense_copy {
    forward_target inner;   /* first: the wrapped shader and instance, which answer every callback
                               but eval() (desc set once the instance exists) */
    float origin[3];        /* object-space position of node (0, 0, 0) */
    float inv_spacing[3];   /* nodes per object-space unit along each axis */
    int32_t n[3];           /* nodes per axis, >= 2 */
    float albedo[3], g;
    float *sigma_t;         /* n[0] n[1] n[2] values, x fastest */
} dense_copy;

/* The init args name the wrapper's descriptor, the first member of its
 * dense_copy_shader. */
static dense_copy_shader *wrapper_of(const dc_init_args *args)
{
    return (dense_copy_shader *)(void *)args->shader;
}

static void say(const dc_init_args *args, const char *message)
{
    if (args->host && args->host->log) args->host->log(args->host, DC_LOG_ERROR, message);
    else fprintf(stderr, "%s\n", message);
}

/* The index of the inner shader's parameter of this name and type, or -1. */
static int find_param(const dc_shader_desc *inner, const char *name, dc_param_type type)
{
    for (uint32_t p = 0; p < inner->param_count; ++p)
        if (strcmp(inner->params[p].name, name) == 0 && inner->params[p].type == type) return (int)p;
    return -1;
}

/* The inner shader's step_scale parameter, if it has one: samples() counts
 * voxels times it. */
static float step_scale(const dc_init_args *args, const dc_shader_desc *inner)
{
    const int p = find_param(inner, "step_scale", DC_PARAM_FLOAT);
    return p >= 0 ? *(const float *)args->values[p] : 1.0f;
}

/* Aligned inputs and outputs of one eval() call of the inner shader. */
enum { SAMPLE_BATCH = 256 };
typedef struct sample_buffers {
    float px[SAMPLE_BATCH], py[SAMPLE_BATCH], pz[SAMPLE_BATCH], t[SAMPLE_BATCH];
    float out[10][SAMPLE_BATCH];
} sample_buffers;

/* The nodes as reader (an instance of inner) gives them. */
static int sample_with(const dc_init_args *args, const dc_shader_desc *inner, void *reader, dense_copy *d)
{
    void *mem = NULL;
    if (posix_memalign(&mem, DC_BATCH_ALIGN, sizeof(sample_buffers)) != 0) return 0;
    sample_buffers *b = (sample_buffers *)mem;
    const float dir[3] = {1, 0, 0};
    const float spacing[3] = {1.0f / d->inv_spacing[0], 1.0f / d->inv_spacing[1], 1.0f / d->inv_spacing[2]};
    const int64_t total = (int64_t)d->n[0] * d->n[1] * d->n[2];
    float densest = -1.0f;
    int ok = 1, have_g = 0;
    for (int64_t first = 0; first < total && ok; first += SAMPLE_BATCH) {
        const uint32_t count = (uint32_t)(total - first < SAMPLE_BATCH ? total - first : SAMPLE_BATCH);
        for (uint32_t i = 0; i < count; ++i) {
            const int64_t node = first + i;
            const int32_t x = (int32_t)(node % d->n[0]), y = (int32_t)(node / d->n[0] % d->n[1]),
                          z = (int32_t)(node / ((int64_t)d->n[0] * d->n[1]));
            b->px[i] = d->origin[0] + (float)x * spacing[0];
            b->py[i] = d->origin[1] + (float)y * spacing[1];
            b->pz[i] = d->origin[2] + (float)z * spacing[2];
            b->t[i] = 0.0f;
        }
        for (int k = 0; k < 10; ++k) memset(b->out[k], 0, count * sizeof(float));
        dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), reader, count, b->px, b->py, b->pz, b->t, dir, 0.0f,
                          {{b->out[0], b->out[1], b->out[2]}, {b->out[3], b->out[4], b->out[5]},
                           {b->out[6], b->out[7], b->out[8]}, b->out[9]}, 0};
        inner->eval(&a);
        for (uint32_t i = 0; i < count && ok; ++i) {
            float st[3];
            for (int c = 0; c < 3; ++c) st[c] = b->out[c][i] + b->out[3 + c][i];
            const int grey = fabsf(st[1] - st[0]) <= 1e-5f * st[0] && fabsf(st[2] - st[0]) <= 1e-5f * st[0];
            const int dark = b->out[6][i] == 0.0f && b->out[7][i] == 0.0f && b->out[8][i] == 0.0f;
            if (!have_g) d->g = b->out[9][i];
            have_g = 1;
            ok = grey && dark && b->out[9][i] == d->g;
            d->sigma_t[first + i] = st[0];
            if (st[0] > densest) { /* the albedo where it is best resolved */
                densest = st[0];
                for (int c = 0; c < 3; ++c) d->albedo[c] = st[0] > 0.0f ? b->out[c][i] / st[0] : 1.0f;
            }
        }
    }
    free(mem);
    if (!ok)
        say(args, "dense copy: the wrapped shader has emission, a coloured extinction or a varying g; only a "
                  "grey extinction with one albedo and g is copied");
    return ok;
}

/* Evaluate the inner shader at every node; 0 if its closure is not one
 * this copy reproduces (message logged). A shader with an "interpolation"
 * parameter is read through an instance of its own set to "nearest": node
 * positions are voxel centres only up to float rounding, and a trilinear
 * read there would leak a little of each neighbour into the copy. */
static int sample_nodes(const dc_init_args *args, const dc_shader_desc *inner, dense_copy *d)
{
    const int interp = find_param(inner, "interpolation", DC_PARAM_STRING);
    void *reader = d->inner.instance;
    if (interp >= 0) {
        static const char *const nearest = "nearest";
        const void **values = (const void **)malloc(inner->param_count * sizeof *values);
        if (!values) return 0;
        memcpy(values, args->values, inner->param_count * sizeof *values);
        values[interp] = &nearest;
        dc_init_args a = *args;
        a.shader = inner;
        a.values = values;
        a.instance = &reader;
        const dc_status st = inner->init(&a);
        free(values);
        if (st != DC_OK) return 0;
    }
    const int ok = sample_with(args, inner, reader, d);
    if (reader != d->inner.instance && inner->release) inner->release(reader);
    return ok;
}

/* The lattice: the inner bounds, with as many cells along each axis as
 * samples() counts voxels across it. */
static int make_lattice(const dc_init_args *args, const dc_shader_desc *inner, dense_copy *d)
{
    float lower[3], upper[3];
    dc_bounds_args ba = {DC_ABI_HEADER(dc_bounds_args), d->inner.instance, lower, upper};
    if (inner->bounds(&ba) != DC_OK) return 0;
    const float scale = step_scale(args, inner);
    for (int k = 0; k < 3; ++k) {
        /* vdb.so rounds its float bounds one step outward; undo that. */
        lower[k] = nextafterf(lower[k], INFINITY);
        upper[k] = nextafterf(upper[k], -INFINITY);
    }
    for (int k = 0; k < 3; ++k) {
        const float extent = upper[k] - lower[k], dir[3] = {k == 0, k == 1, k == 2};
        dc_interval_args ia = {DC_ABI_HEADER(dc_interval_args), d->inner.instance, lower, dir, 0.0f, extent, 0};
        const double cells = floor((double)inner->samples(&ia) / scale + 0.5);
        if (!(extent > 0.0f) || !(cells >= 1.0) || cells > 65536.0) {
            say(args, "dense copy: the wrapped shader's bounds or sample counts give no lattice");
            return 0;
        }
        d->n[k] = (int32_t)cells + 1;
        d->origin[k] = lower[k];
        d->inv_spacing[k] = (float)(cells / (double)extent);
    }
    const size_t total = (size_t)d->n[0] * (size_t)d->n[1] * (size_t)d->n[2];
    d->sigma_t = (float *)malloc(total * sizeof(float));
    if (!d->sigma_t) return 0;
    wrapper_of(args)->nodes = total;
    return 1;
}

static void dense_copy_release(void *instance)
{
    dense_copy *d = (dense_copy *)instance;
    if (!d) return;
    if (d->inner.desc && d->inner.desc->release) d->inner.desc->release(d->inner.instance);
    free(d->sigma_t);
    free(d);
}

static dc_status dense_copy_init(const dc_init_args *args)
{
    const dc_shader_desc *inner = wrapper_of(args)->inner;
    dense_copy *d = (dense_copy *)calloc(1, sizeof *d);
    if (!d) return DC_ERROR_OUT_OF_MEMORY;
    dc_init_args a = *args;
    a.shader = inner;
    a.instance = &d->inner.instance;
    const dc_status st = inner->init(&a);
    if (st != DC_OK) {
        free(d);
        return st;
    }
    d->inner.desc = inner;
    if (!make_lattice(args, inner, d) || !sample_nodes(args, inner, d)) {
        dense_copy_release(d);
        return DC_ERROR_UNSUPPORTED;
    }
    *args->instance = d;
    return DC_OK;
}

/* Trilinear interpolation between the nodes; beyond the lattice a point
 * reads the nearest face, whose nodes lie outside the data (zero). */
static float lookup(const dense_copy *d, float x, float y, float z)
{
    const float p[3] = {x, y, z};
    int32_t cell[3];
    float f[3];
    for (int k = 0; k < 3; ++k) {
        float u = (p[k] - d->origin[k]) * d->inv_spacing[k];
        if (!(u > 0.0f)) u = 0.0f; /* also NaN */
        const float last = (float)(d->n[k] - 1);
        if (u > last) u = last;
        int32_t c = (int32_t)u;
        if (c > d->n[k] - 2) c = d->n[k] - 2;
        cell[k] = c;
        f[k] = u - (float)c;
    }
    const size_t sx = 1, sy = (size_t)d->n[0], sz = (size_t)d->n[0] * (size_t)d->n[1];
    const float *v = d->sigma_t + (size_t)cell[0] + sy * (size_t)cell[1] + sz * (size_t)cell[2];
    const float c00 = v[0] + f[0] * (v[sx] - v[0]), c10 = v[sy] + f[0] * (v[sy + sx] - v[sy]);
    const float c01 = v[sz] + f[0] * (v[sz + sx] - v[sz]), c11 = v[sz + sy] + f[0] * (v[sz + sy + sx] - v[sz + sy]);
    const float c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);
    return c0 + f[2] * (c1 - c0);
}

static void dense_copy_eval(const dc_eval_args *args)
{
    const dense_copy *d = (const dense_copy *)args->instance;
    for (uint32_t i = 0; i < args->count; ++i) {
        const float st = lookup(d, args->px[i], args->py[i], args->pz[i]);
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = d->albedo[c] * st;
            args->out.sigma_a[c][i] = (1.0f - d->albedo[c]) * st;
        }
        args->out.g[i] = d->g;
    }
}

void dense_copy_shader_init(dense_copy_shader *dc, const dc_shader_desc *inner)
{
    memset(dc, 0, sizeof *dc);
    dc->inner = inner;
    snprintf(dc->name, sizeof dc->name, "dense_%s", inner->name);
    dc->desc = *inner;
    dc->desc.name = dc->name;
    dc->desc.help = "Dense copy: the wrapped shader's extinction sampled at its voxel centres into a float "
                    "array, read back by trilinear interpolation; every other callback is the wrapped one.";
    dc->desc.init = dense_copy_init;
    dc->desc.release = dense_copy_release;
    /* Everything that places steps is the wrapped shader's. */
    dc->desc.bounds = forward_bounds;
    dc->desc.samples = forward_samples;
    dc->desc.eval = dense_copy_eval;
    dc->desc.majorant = inner->majorant ? forward_majorant : NULL;
    dc->desc.phase = inner->phase ? forward_phase : NULL;
    dc->desc.spans = inner->spans ? forward_spans : NULL;
    dc->shaders[0] = &dc->desc;
    dc_plugin_desc p = {DC_ABI_HEADER(dc_plugin_desc), dc->name, "1.0.0", dc->shaders, 1};
    dc->plugin = p;
}
