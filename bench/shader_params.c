/*
 * shader_params.c - "name=value" parameter settings.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shader_params.h"

/* A parsed setting. */
typedef struct param_value {
    const dc_param_desc *param;
    int index;
    float f[3];
    int32_t i;
    const char *s; /* points into the setting text */
} param_value;

static int parse_setting(const dc_shader_desc *desc, const char *setting, param_value *out)
{
    const char *eq = strchr(setting, '=');
    if (!eq) {
        fprintf(stderr, "dcbench: shader setting '%s' is not name=value\n", setting);
        return 0;
    }
    const size_t len = (size_t)(eq - setting);
    const char *text = eq + 1;
    for (uint32_t p = 0; p < desc->param_count; ++p) {
        const dc_param_desc *d = &desc->params[p];
        if (strlen(d->name) != len || strncmp(d->name, setting, len) != 0) continue;
        out->param = d;
        out->index = (int)p;
        char *end = NULL;
        switch (d->type) {
        case DC_PARAM_FLOAT: out->f[0] = strtof(text, &end); break;
        case DC_PARAM_INT: out->i = (int32_t)strtol(text, &end, 10); break;
        case DC_PARAM_COLOR:
        case DC_PARAM_VECTOR:
        case DC_PARAM_POINT: {
            int n = sscanf(text, "%f,%f,%f", &out->f[0], &out->f[1], &out->f[2]);
            if (n == 1) out->f[1] = out->f[2] = out->f[0];
            end = (char *)(n == 1 || n == 3 ? "" : text);
            break;
        }
        case DC_PARAM_STRING: out->s = text; end = (char *)""; break;
        }
        if (!end || *end != '\0') {
            fprintf(stderr, "dcbench: shader '%s': cannot parse '%s' as the value of parameter '%s'\n",
                    desc->name, text, d->name);
            return 0;
        }
        return 1;
    }
    fprintf(stderr, "dcbench: shader '%s' has no parameter named in '%s'\n", desc->name, setting);
    return 0;
}

dc_status volume_apply_params(dc_volume *vol, const dc_shader_desc *desc, const char *const *settings,
                              int count)
{
    for (int k = 0; k < count; ++k) {
        param_value v;
        if (!parse_setting(desc, settings[k], &v)) return DC_ERROR_INVALID_ARGUMENT;
        dc_status st = DC_OK;
        switch (v.param->type) {
        case DC_PARAM_FLOAT: st = dc_volume_set_float(vol, v.param->name, v.f[0]); break;
        case DC_PARAM_INT: st = dc_volume_set_int(vol, v.param->name, v.i); break;
        case DC_PARAM_COLOR: st = dc_volume_set_color(vol, v.param->name, v.f); break;
        case DC_PARAM_VECTOR:
        case DC_PARAM_POINT: st = dc_volume_set_vector(vol, v.param->name, v.f); break;
        case DC_PARAM_STRING: st = dc_volume_set_string(vol, v.param->name, v.s); break;
        }
        if (st != DC_OK) {
            fprintf(stderr, "dcbench: setting '%s' failed: %s\n", settings[k], dc_status_string(st));
            return st;
        }
    }
    return DC_OK;
}

static void host_log(const dc_host *host, dc_log_level level, const char *message)
{
    (void)host;
    if (level >= DC_LOG_WARNING) fprintf(stderr, "dcbench: shader: %s\n", message);
}

/* Storage of one parameter's value for init(); strings point at settings. */
typedef union param_storage {
    float f[3];
    int32_t i;
    const char *s;
} param_storage;

dc_status shader_instance_create(const dc_shader_desc *desc, const char *const *settings, int count,
                                 shader_instance *out)
{
    memset(out, 0, sizeof *out);
    out->desc = desc;
    out->host.abi_version = DC_ABI_VERSION;
    out->host.struct_size = (uint32_t)sizeof out->host;
    out->host.log = host_log;
    out->host.resolve_path = NULL; /* file names are used as given */

    const uint32_t n = desc->param_count;
    param_storage *store = (param_storage *)calloc(n ? n : 1, sizeof *store);
    const void **values = (const void **)calloc(n ? n : 1, sizeof *values);
    if (!store || !values) {
        free(store);
        free(values);
        return DC_ERROR_OUT_OF_MEMORY;
    }
    for (uint32_t p = 0; p < n; ++p) {
        const dc_param_desc *d = &desc->params[p];
        if (d->array_length > 1) {
            fprintf(stderr, "dcbench: shader '%s': array parameter '%s' is not supported here\n", desc->name,
                    d->name);
            free(store);
            free(values);
            return DC_ERROR_UNSUPPORTED;
        }
        memcpy(store[p].f, d->default_value.f, sizeof store[p].f);
        if (d->type == DC_PARAM_INT) store[p].i = d->default_value.i;
        if (d->type == DC_PARAM_STRING) store[p].s = d->default_value.s ? d->default_value.s : "";
        values[p] = &store[p];
    }
    dc_status st = DC_OK;
    for (int k = 0; k < count && st == DC_OK; ++k) {
        param_value v;
        if (!parse_setting(desc, settings[k], &v)) {
            st = DC_ERROR_INVALID_ARGUMENT;
            break;
        }
        param_storage *s = &store[v.index];
        if (v.param->type == DC_PARAM_INT) s->i = v.i;
        else if (v.param->type == DC_PARAM_STRING) s->s = v.s;
        else memcpy(s->f, v.f, sizeof s->f);
    }
    if (st == DC_OK) {
        dc_init_args a = {DC_ABI_HEADER(dc_init_args), &out->host, desc, values, "dcbench", &out->instance};
        st = desc->init(&a);
        if (st != DC_OK) fprintf(stderr, "dcbench: shader '%s' init failed: %s\n", desc->name, dc_status_string(st));
    }
    free(store);
    free(values);
    if (st != DC_OK) return st;

    dc_bounds_args b = {DC_ABI_HEADER(dc_bounds_args), out->instance, out->lower, out->upper};
    st = desc->bounds(&b);
    if (st != DC_OK) shader_instance_destroy(out);
    return st;
}

void shader_instance_destroy(shader_instance *si)
{
    if (si->desc && si->desc->release) si->desc->release(si->instance);
    si->instance = NULL;
}
