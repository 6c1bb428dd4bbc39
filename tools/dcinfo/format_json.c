/*
 * format_json.c - dcinfo --json: the same listing as one JSON document, for
 * tools. Every key is always present; metadata a shader leaves out is null.
 *
 *   {"file", "plugin", "version", "abi_version": "1.0",
 *    "shaders": [{"name", "help", "thread_safe", "majorant",
 *                 "params": [{"name", "type", "array_length", "default",
 *                             "min", "max", "help", "label", "widget", "page"}]}]}
 *
 * "default" is a number (float, int), an array of three numbers (color,
 * vector, point) or a string; for an array parameter it is the value every
 * element starts at. Floats are written with their shortest round-trip
 * decimal form.
 */
#include <stdlib.h> /* strtod, free */

#include <jansson.h> /* JSON document building and encoding */

#include "dcinfo.h"

/* Digits jansson writes for a real: every float's shortest form fits. */
#define DCINFO_JSON_DIGITS 15

/* A JSON number holding the float's shortest decimal, so 0.9f reads as 0.9. */
static json_t *json_float(float v)
{
    char num[32];
    dcinfo_format_float(num, sizeof num, v);
    return json_real(strtod(num, NULL));
}

static json_t *json_string_or_null(const char *s) { return s ? json_string(s) : json_null(); }

static json_t *json_default(const dc_param_desc *p)
{
    switch (p->type) {
    case DC_PARAM_FLOAT: return json_float(p->default_value.f[0]);
    case DC_PARAM_INT: return json_integer(p->default_value.i);
    case DC_PARAM_COLOR:
    case DC_PARAM_VECTOR:
    case DC_PARAM_POINT:
        return json_pack("[o,o,o]", json_float(p->default_value.f[0]),
                         json_float(p->default_value.f[1]), json_float(p->default_value.f[2]));
    case DC_PARAM_STRING: return json_string_or_null(p->default_value.s);
    }
    return json_null();
}

static json_t *json_bound(const dc_param_desc *p, unsigned flag, double v)
{
    if (!(p->flags & flag)) return json_null();
    if (p->type == DC_PARAM_INT && v == (double)(json_int_t)v) return json_integer((json_int_t)v);
    return json_real(v);
}

static json_t *json_param(const dc_param_desc *p)
{
    return json_pack("{s:s, s:s, s:I, s:o, s:o, s:o, s:o, s:o, s:o, s:o}", "name", p->name, "type",
                     dc_param_type_string(p->type), "array_length", (json_int_t)p->array_length,
                     "default", json_default(p), "min", json_bound(p, DC_PARAM_HAS_MIN, p->min),
                     "max", json_bound(p, DC_PARAM_HAS_MAX, p->max), "help",
                     json_string_or_null(p->help), "label", json_string_or_null(p->label),
                     "widget", json_string_or_null(p->widget), "page",
                     json_string_or_null(p->page));
}

static json_t *json_shader(const dc_shader_desc *sh)
{
    json_t *params = json_array();
    for (uint32_t i = 0; params && i < sh->param_count; ++i) {
        if (json_array_append_new(params, json_param(&sh->params[i])) != 0) {
            json_decref(params);
            return NULL;
        }
    }
    if (!params) return NULL;
    return json_pack("{s:s, s:o, s:b, s:b, s:o}", "name", sh->name, "help",
                     json_string_or_null(sh->help), "thread_safe",
                     !(sh->flags & DC_SHADER_THREAD_UNSAFE), "majorant", sh->majorant != NULL,
                     "params", params);
}

int dcinfo_print_json(FILE *out, const dc_plugin *plugin)
{
    const dc_plugin_desc *desc = dc_plugin_desc_get(plugin);
    json_t *shaders = json_array();
    for (uint32_t s = 0; shaders && s < desc->shader_count; ++s) {
        if (json_array_append_new(shaders, json_shader(desc->shaders[s])) != 0) {
            json_decref(shaders);
            shaders = NULL;
        }
    }
    char abi[32];
    snprintf(abi, sizeof abi, "%u.%u", (unsigned)DC_ABI_MAJOR(desc->abi_version),
             (unsigned)DC_ABI_MINOR(desc->abi_version));
    json_t *doc = shaders ? json_pack("{s:s, s:o, s:o, s:s, s:o}", "file", dc_plugin_path(plugin),
                                      "plugin", json_string_or_null(desc->name), "version",
                                      json_string_or_null(desc->version), "abi_version", abi,
                                      "shaders", shaders)
                          : NULL;
    if (!doc) {
        fprintf(stderr, "dcinfo: could not build the JSON document (out of memory or invalid "
                        "UTF-8 in a descriptor string)\n");
        return 1;
    }
    const size_t flags = JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(DCINFO_JSON_DIGITS);
    int rc = json_dumpf(doc, out, flags);
    json_decref(doc);
    if (rc == 0) rc = fputc('\n', out) == EOF;
    return rc != 0 || ferror(out) ? 1 : 0;
}
