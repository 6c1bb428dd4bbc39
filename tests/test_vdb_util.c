/*
 * test_vdb_util.c - see test_vdb_util.h.
 */
#include <setjmp.h> /* cmocka needs these three first */
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_vdb_util.h"

static char log_text[8192];
static uint32_t lod; /* the level of detail every call asks for (vdbt_set_lod) */

void vdbt_set_lod(uint32_t level) { lod = level; }

static void capture_log(const dc_host *host, dc_log_level level, const char *message)
{
    (void)host;
    (void)level;
    size_t used = strlen(log_text);
    snprintf(log_text + used, sizeof log_text - used, "%s\n", message);
}

/* Paths are used as given: the tests pass absolute or cwd-relative names. */
static const dc_host test_host = {DC_ABI_HEADER(dc_host), NULL, capture_log, NULL, NULL, 0};

const char *vdbt_log(void) { return log_text; }

dc_context *vdbt_context(const char *plugin_path)
{
    dc_context *ctx = NULL;
    assert_int_equal(dc_context_create(NULL, &ctx), DC_OK);
    dc_status st = dc_context_load_plugin(ctx, plugin_path, NULL);
    if (st != DC_OK) fail_msg("loading %s: %s", plugin_path, dc_context_last_error_message(ctx));
    return ctx;
}

const dc_shader_desc *vdbt_shader(const dc_context *ctx, const char *name)
{
    const dc_shader_desc *d = dc_context_find_shader(ctx, name);
    if (!d) fail_msg("shader '%s' is not registered", name);
    return d;
}

/* Storage for one parameter's value as init() reads it. */
typedef union value_slot {
    float f[3];
    int32_t i;
    const char *s;
} value_slot;

dc_status vdbt_open(const dc_shader_desc *shader, const vdbt_param *params, int count,
                    vdbt_instance *inst)
{
    value_slot slots[64];
    const void *values[64];
    assert_true(shader->param_count <= 64);
    for (uint32_t p = 0; p < shader->param_count; ++p) {
        const dc_param_desc *d = &shader->params[p];
        assert_int_equal(d->array_length, 0);
        memcpy(slots[p].f, d->default_value.f, sizeof slots[p].f);
        if (d->type == DC_PARAM_INT) slots[p].i = d->default_value.i;
        if (d->type == DC_PARAM_STRING) slots[p].s = d->default_value.s;
        values[p] = &slots[p];
    }
    for (int k = 0; k < count; ++k) {
        uint32_t p = 0;
        while (p < shader->param_count && strcmp(shader->params[p].name, params[k].name) != 0) ++p;
        if (p == shader->param_count) fail_msg("no parameter '%s'", params[k].name);
        const char *v = params[k].value;
        switch (shader->params[p].type) {
        case DC_PARAM_FLOAT: slots[p].f[0] = strtof(v, NULL); break;
        case DC_PARAM_INT: slots[p].i = (int32_t)strtol(v, NULL, 10); break;
        case DC_PARAM_STRING: slots[p].s = v; break;
        default: {
            int got = sscanf(v, "%f,%f,%f", &slots[p].f[0], &slots[p].f[1], &slots[p].f[2]);
            if (got == 1) slots[p].f[1] = slots[p].f[2] = slots[p].f[0];
            else assert_int_equal(got, 3);
        }
        }
    }
    log_text[0] = '\0';
    void *data = NULL;
    dc_init_args args = {DC_ABI_HEADER(dc_init_args), &test_host, shader, values, "test", &data};
    dc_status st = shader->init(&args);
    inst->shader = shader;
    inst->data = st == DC_OK ? data : NULL;
    return st;
}

void vdbt_close(vdbt_instance *inst)
{
    if (inst->shader && inst->data) inst->shader->release(inst->data);
    inst->data = NULL;
}

#define BATCH 256
#define ALIGNED __attribute__((aligned(DC_BATCH_ALIGN)))
void vdbt_eval(const vdbt_instance *inst, uint32_t n, const float *px, const float *py,
               const float *pz, float *sigma_t, float *sigma_s_rgb, float *emission_rgb)
{
    vdbt_eval_at(inst, 0.0f, n, px, py, pz, sigma_t, sigma_s_rgb, emission_rgb);
}

void vdbt_eval_at(const vdbt_instance *inst, float time, uint32_t n, const float *px, const float *py,
                  const float *pz, float *sigma_t, float *sigma_s_rgb, float *emission_rgb)
{
    static ALIGNED float x[BATCH], y[BATCH], z[BATCH], t[BATCH];
    static ALIGNED float ss[3][BATCH], sa[3][BATCH], le[3][BATCH], g[BATCH];
    static const float dir[3] = {1, 0, 0};
    for (uint32_t start = 0; start < n; start += BATCH) {
        uint32_t m = n - start < BATCH ? n - start : BATCH;
        memcpy(x, px + start, m * sizeof *x);
        memcpy(y, py + start, m * sizeof *y);
        memcpy(z, pz + start, m * sizeof *z);
        memset(ss, 0, sizeof ss);
        memset(sa, 0, sizeof sa);
        memset(le, 0, sizeof le);
        memset(g, 0, sizeof g);
        for (uint32_t i = 0; i < m; ++i) t[i] = (float)i;
        dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), inst->data, m, x, y, z, t, dir, time,
                          {{ss[0], ss[1], ss[2]}, {sa[0], sa[1], sa[2]}, {le[0], le[1], le[2]}, g}, lod};
        inst->shader->eval(&a);
        for (uint32_t i = 0; i < m; ++i) {
            if (sigma_t) sigma_t[start + i] = ss[0][i] + sa[0][i];
            for (int c = 0; c < 3; ++c) {
                if (sigma_s_rgb) sigma_s_rgb[3 * (start + i) + c] = ss[c][i];
                if (emission_rgb) emission_rgb[3 * (start + i) + c] = le[c][i];
            }
        }
    }
}

void vdbt_bounds(const vdbt_instance *inst, float lower[3], float upper[3])
{
    dc_bounds_args a = {DC_ABI_HEADER(dc_bounds_args), inst->data, lower, upper};
    assert_int_equal(inst->shader->bounds(&a), DC_OK);
}

uint32_t vdbt_samples(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                      float t1)
{
    dc_interval_args a = {DC_ABI_HEADER(dc_interval_args), inst->data, org, dir, t0, t1, lod};
    return inst->shader->samples(&a);
}

float vdbt_majorant(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                    float t1)
{
    dc_interval_args a = {DC_ABI_HEADER(dc_interval_args), inst->data, org, dir, t0, t1, lod};
    float m = -1.0f;
    assert_non_null(inst->shader->majorant);
    assert_int_equal(inst->shader->majorant(&a, &m), DC_OK);
    return m;
}

dc_status vdbt_spans(const vdbt_instance *inst, const float org[3], const float dir[3], float t0,
                     float t1, dc_span *spans, uint32_t capacity, uint32_t *count)
{
    dc_spans_args a = {DC_ABI_HEADER(dc_spans_args), inst->data, org, dir, t0, t1, capacity, count, spans, lod};
    assert_non_null(inst->shader->spans);
    *count = 0;
    return inst->shader->spans(&a);
}
