/*
 * bake_params.c - parse and check shader parameter values for dcbake.
 */
#include "bake_params.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint32_t elements(const dc_param_desc *d) { return d->array_length ? d->array_length : 1; }

static uint32_t components(dc_param_type t)
{
    return t == DC_PARAM_COLOR || t == DC_PARAM_VECTOR || t == DC_PARAM_POINT ? 3 : 1;
}

int bake_params_init(bake_params *p, const dc_shader_desc *shader, char *err, size_t err_size)
{
    memset(p, 0, sizeof *p);
    p->shader = shader;
    p->values = calloc(shader->param_count ? shader->param_count : 1, sizeof *p->values);
    if (!p->values) goto oom;
    for (uint32_t i = 0; i < shader->param_count; ++i) {
        const dc_param_desc *d = &shader->params[i];
        const uint32_t n = elements(d), m = components(d->type);
        if (d->type == DC_PARAM_STRING) {
            const char **s = calloc(n, sizeof *s);
            if (!s) goto oom;
            for (uint32_t k = 0; k < n; ++k) s[k] = d->default_value.s ? d->default_value.s : "";
            p->values[i] = (void *)s;
        } else if (d->type == DC_PARAM_INT) {
            int32_t *v = calloc(n, sizeof *v);
            if (!v) goto oom;
            for (uint32_t k = 0; k < n; ++k) v[k] = d->default_value.i;
            p->values[i] = v;
        } else {
            float *v = calloc((size_t)n * m, sizeof *v);
            if (!v) goto oom;
            for (uint32_t k = 0; k < n; ++k) memcpy(v + k * m, d->default_value.f, m * sizeof *v);
            p->values[i] = v;
        }
    }
    return 0;
oom:
    snprintf(err, err_size, "out of memory");
    bake_params_free(p);
    return -1;
}

/* Check one number against the declared bounds. */
static int in_range(const dc_param_desc *d, double x, const char *text, char *err, size_t err_size)
{
    if (!isfinite(x)) {
        snprintf(err, err_size, "parameter '%s': '%s' is not a finite number", d->name, text);
        return 0;
    }
    if ((d->flags & DC_PARAM_HAS_MIN) && x < d->min) {
        snprintf(err, err_size, "parameter '%s': %g is below its minimum %g", d->name, x, d->min);
        return 0;
    }
    if ((d->flags & DC_PARAM_HAS_MAX) && x > d->max) {
        snprintf(err, err_size, "parameter '%s': %g is above its maximum %g", d->name, x, d->max);
        return 0;
    }
    return 1;
}

/* Parse a comma-separated list of exactly want numbers (or 1, broadcast,
 * when broadcast is set) into out. */
static int parse_numbers(const dc_param_desc *d, const char *text, uint32_t want, int broadcast,
                         int integer, double *out, char *err, size_t err_size)
{
    uint32_t got = 0;
    const char *s = text;
    for (;;) {
        char *end;
        errno = 0;
        double x = integer ? (double)strtol(s, &end, 10) : strtod(s, &end);
        if (end == s || errno == ERANGE || (*end != ',' && *end != '\0')) {
            snprintf(err, err_size, "parameter '%s': '%s' is not %s", d->name, text,
                     integer ? "an integer list" : "a number list");
            return 0;
        }
        if (got == want) {
            snprintf(err, err_size, "parameter '%s': '%s' has more than %u values", d->name, text,
                     want);
            return 0;
        }
        if (!in_range(d, x, text, err, err_size)) return 0;
        out[got++] = x;
        if (*end == '\0') break;
        s = end + 1;
    }
    if (got == 1 && broadcast) {
        for (uint32_t k = 1; k < want; ++k) out[k] = out[0];
        got = want;
    }
    if (got != want) {
        snprintf(err, err_size, "parameter '%s': '%s' has %u values, %u expected", d->name, text,
                 got, want);
        return 0;
    }
    return 1;
}

int bake_params_set(bake_params *p, const char *assignment, char *err, size_t err_size)
{
    const char *eq = strchr(assignment, '=');
    if (!eq || eq == assignment) {
        snprintf(err, err_size, "'%s' is not of the form name=value", assignment);
        return -1;
    }
    const size_t len = (size_t)(eq - assignment);
    const char *text = eq + 1;
    const dc_shader_desc *sh = p->shader;
    uint32_t i = 0;
    while (i < sh->param_count &&
           !(strlen(sh->params[i].name) == len && strncmp(sh->params[i].name, assignment, len) == 0))
        ++i;
    if (i == sh->param_count) {
        int used = snprintf(err, err_size, "shader '%s' has no parameter '%.*s' (it has:", sh->name,
                            (int)len, assignment);
        for (uint32_t k = 0; k < sh->param_count && used > 0 && (size_t)used < err_size; ++k)
            used += snprintf(err + used, err_size - (size_t)used, " %s", sh->params[k].name);
        if (used > 0 && (size_t)used < err_size) snprintf(err + used, err_size - (size_t)used, ")");
        return -1;
    }
    const dc_param_desc *d = &sh->params[i];
    const uint32_t n = elements(d), m = components(d->type);
    if (d->type == DC_PARAM_STRING) {
        if (n != 1) {
            snprintf(err, err_size, "parameter '%s': string arrays are not supported", d->name);
            return -1;
        }
        char *copy = malloc(strlen(text) + 1);
        char **grown = realloc(p->strings, (p->string_count + 1) * sizeof *grown);
        if (!copy || !grown) {
            free(copy);
            if (grown) p->strings = grown;
            snprintf(err, err_size, "out of memory");
            return -1;
        }
        strcpy(copy, text);
        p->strings = grown;
        p->strings[p->string_count++] = copy;
        ((const char **)p->values[i])[0] = copy;
        return 0;
    }
    double parsed[3 * 64];
    if ((size_t)n * m > sizeof parsed / sizeof *parsed) {
        snprintf(err, err_size, "parameter '%s': arrays of %u elements are not supported", d->name,
                 n);
        return -1;
    }
    if (!parse_numbers(d, text, n * m, m == 3 && n == 1, d->type == DC_PARAM_INT, parsed, err,
                       err_size))
        return -1;
    for (uint32_t k = 0; k < n * m; ++k) {
        if (d->type == DC_PARAM_INT)
            ((int32_t *)p->values[i])[k] = (int32_t)parsed[k];
        else
            ((float *)p->values[i])[k] = (float)parsed[k];
    }
    return 0;
}

void bake_params_free(bake_params *p)
{
    if (p->values)
        for (uint32_t i = 0; i < p->shader->param_count; ++i) free(p->values[i]);
    free(p->values);
    for (size_t k = 0; k < p->string_count; ++k) free(p->strings[k]);
    free(p->strings);
    memset(p, 0, sizeof *p);
}
