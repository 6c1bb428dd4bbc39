/*
 * format_text.c - dcinfo's human-readable listing, in the spirit of
 * `oslinfo -v`: one block per shader, one indented block per parameter.
 */
#include "dcinfo.h"

/* A string in double quotes, with quotes, backslashes and control
 * characters escaped so that every value stays on one line. */
static void print_quoted(FILE *out, const char *s)
{
    fputc('"', out);
    for (const unsigned char *c = (const unsigned char *)s; *c; ++c) {
        if (*c == '"' || *c == '\\') fprintf(out, "\\%c", *c);
        else if (*c == '\n') fputs("\\n", out);
        else if (*c < 0x20) fprintf(out, "\\x%02x", *c);
        else fputc(*c, out);
    }
    fputc('"', out);
}

static void print_default(FILE *out, const dc_param_desc *p)
{
    char num[32];
    switch (p->type) {
    case DC_PARAM_FLOAT:
        dcinfo_format_float(num, sizeof num, p->default_value.f[0]);
        fputs(num, out);
        break;
    case DC_PARAM_INT:
        fprintf(out, "%ld", (long)p->default_value.i);
        break;
    case DC_PARAM_COLOR:
    case DC_PARAM_VECTOR:
    case DC_PARAM_POINT:
        for (int k = 0; k < 3; ++k) {
            dcinfo_format_float(num, sizeof num, p->default_value.f[k]);
            fprintf(out, k ? " %s" : "%s", num);
        }
        break;
    case DC_PARAM_STRING:
        if (p->default_value.s) print_quoted(out, p->default_value.s);
        else fputs("(none)", out);
        break;
    }
}

static void print_metadata(FILE *out, const char *key, const char *value)
{
    if (!value) return;
    fprintf(out, "        %s: ", key);
    print_quoted(out, value);
    fputc('\n', out);
}

static void print_param(FILE *out, const dc_param_desc *p)
{
    fputs("    ", out);
    print_quoted(out, p->name);
    fprintf(out, " %s", dc_param_type_string(p->type));
    if (p->array_length) fprintf(out, "[%lu]", (unsigned long)p->array_length);
    fputs("\n        default: ", out);
    print_default(out, p);
    if (p->array_length) fputs(" (every element)", out);
    fputc('\n', out);
    char num[32];
    if (p->flags & DC_PARAM_HAS_MIN) {
        dcinfo_format_double(num, sizeof num, p->min);
        fprintf(out, "        min: %s\n", num);
    }
    if (p->flags & DC_PARAM_HAS_MAX) {
        dcinfo_format_double(num, sizeof num, p->max);
        fprintf(out, "        max: %s\n", num);
    }
    print_metadata(out, "help", p->help);
    print_metadata(out, "label", p->label);
    print_metadata(out, "widget", p->widget);
    print_metadata(out, "page", p->page);
}

int dcinfo_print_text(FILE *out, const dc_plugin *plugin)
{
    const dc_plugin_desc *desc = dc_plugin_desc_get(plugin);
    fputs("plugin ", out);
    print_quoted(out, desc->name ? desc->name : "");
    fprintf(out, " version %s, ABI %u.%u\n", desc->version ? desc->version : "(none)",
            (unsigned)DC_ABI_MAJOR(desc->abi_version), (unsigned)DC_ABI_MINOR(desc->abi_version));
    fprintf(out, "file: %s\n", dc_plugin_path(plugin));
    for (uint32_t s = 0; s < desc->shader_count; ++s) {
        const dc_shader_desc *sh = desc->shaders[s];
        fputs("\nshader ", out);
        print_quoted(out, sh->name);
        fputc('\n', out);
        if (sh->help) fprintf(out, "    %s\n", sh->help);
        fprintf(out, "    threading: %s\n",
                sh->flags & DC_SHADER_THREAD_UNSAFE ? "serialized by the host (thread-unsafe)"
                                                    : "reentrant");
        fprintf(out, "    majorant: %s\n",
                sh->majorant ? "yes (usable by the reference estimator)" : "no");
        fprintf(out, "    parameters: %lu\n", (unsigned long)sh->param_count);
        for (uint32_t i = 0; i < sh->param_count; ++i) print_param(out, &sh->params[i]);
    }
    return ferror(out) ? 1 : 0;
}
