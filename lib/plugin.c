/*
 * plugin.c - loading shader plugins from disk, validating their descriptor
 * tables and registering their shaders.
 */
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dc_internal.h"
#include "homogeneous_shader.h"

/*==== Built-in shaders =====================================================*/

static const dc_shader_desc *const builtin_shaders[] = {&dc_homogeneous_shader};

const dc_plugin_desc dc_builtin_plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "builtin", DC_VERSION_STRING, builtin_shaders,
    (uint32_t)(sizeof builtin_shaders / sizeof builtin_shaders[0])};

/*==== Lookup ===============================================================*/

const dc_shader_desc *dc_shader_find(const dc_context *ctx, const char *name)
{
    for (uint32_t i = 0; i < ctx->shader_count; ++i)
        if (strcmp(ctx->shaders[i].desc->name, name) == 0) return ctx->shaders[i].desc;
    return NULL;
}

const dc_shader_desc *dc_context_find_shader(const dc_context *ctx, const char *name)
{
    return ctx && name ? dc_shader_find(ctx, name) : NULL;
}

const dc_plugin_desc *dc_plugin_desc_get(const dc_plugin *plugin) { return plugin ? plugin->desc : NULL; }

const char *dc_plugin_path(const dc_plugin *plugin) { return plugin ? plugin->path : ""; }

/*==== Validation ===========================================================*/

static int valid_identifier(const char *s)
{
    if (!s || !*s) return 0;
    for (const char *c = s; *c; ++c) {
        int alpha = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || *c == '_';
        int digit = *c >= '0' && *c <= '9';
        if (!alpha && !(digit && c != s) && !(*c == '.' && c != s)) return 0;
    }
    return 1;
}

/* Check the leading version fields of one ABI struct. */
static dc_status check_header(dc_context *ctx, const char *file, const char *what, uint32_t abi,
                              uint32_t size, size_t need)
{
    if (DC_ABI_MAJOR(abi) != DC_ABI_VERSION_MAJOR)
        return dc_context_fail(ctx, DC_ERROR_PLUGIN_ABI,
                               "plugin '%s': %s was built for ABI %u.%u, but this host implements ABI "
                               "%u.%u (major versions must match)",
                               file, what, (unsigned)DC_ABI_MAJOR(abi), (unsigned)DC_ABI_MINOR(abi),
                               (unsigned)DC_ABI_VERSION_MAJOR, (unsigned)DC_ABI_VERSION_MINOR);
    if (size < need)
        return dc_context_fail(ctx, DC_ERROR_PLUGIN_ABI,
                               "plugin '%s': %s has struct_size %u, smaller than the %u bytes of ABI "
                               "%u.0",
                               file, what, (unsigned)size, (unsigned)need, (unsigned)DC_ABI_VERSION_MAJOR);
    return DC_OK;
}

static dc_status check_shader(dc_context *ctx, const char *file, const dc_shader_desc *sh)
{
    char what[DC_NAME_SIZE + 32];
    if (!sh) return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': a shader entry is NULL", file);
    snprintf(what, sizeof what, "shader '%s'", sh->name && sh->struct_size >= sizeof *sh ? sh->name : "?");
    dc_status st = check_header(ctx, file, what, sh->abi_version, sh->struct_size, sizeof *sh);
    if (st != DC_OK) return st;
    if (!valid_identifier(sh->name))
        return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': shader name '%s' is not an identifier",
                               file, sh->name ? sh->name : "(null)");
    const char *missing = !sh->init ? "init" : !sh->bounds ? "bounds" : !sh->samples ? "samples"
                        : !sh->eval ? "eval" : NULL;
    if (missing)
        return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': shader '%s' has no %s callback",
                               file, sh->name, missing);
    if (sh->param_count && !sh->params)
        return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': shader '%s' lists %u parameters but no table",
                               file, sh->name, (unsigned)sh->param_count);
    for (uint32_t i = 0; i < sh->param_count; ++i) {
        const dc_param_desc *p = &sh->params[i];
        snprintf(what, sizeof what, "parameter %u of shader '%s'", (unsigned)i, sh->name);
        st = check_header(ctx, file, what, p->abi_version, p->struct_size, sizeof *p);
        if (st != DC_OK) return st;
        if (!valid_identifier(p->name) || p->type < DC_PARAM_FLOAT || p->type > DC_PARAM_STRING)
            return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT,
                                   "plugin '%s': shader '%s': parameter %u has a bad name or type", file,
                                   sh->name, (unsigned)i);
        for (uint32_t j = 0; j < i; ++j)
            if (strcmp(sh->params[j].name, p->name) == 0)
                return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT,
                                       "plugin '%s': shader '%s' declares parameter '%s' twice", file,
                                       sh->name, p->name);
    }
    return DC_OK;
}

/*==== Registration =========================================================*/

dc_status dc_plugin_register(dc_context *ctx, const dc_plugin_desc *desc, void *handle,
                             const char *path, dc_plugin **out)
{
    const char *file = path && *path ? path : (desc && desc->name ? desc->name : "(in-process)");
    if (!desc) return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': descriptor is NULL", file);
    dc_status st = check_header(ctx, file, "the plugin descriptor", desc->abi_version, desc->struct_size,
                                sizeof *desc);
    if (st != DC_OK) return st;
    if (desc->shader_count && !desc->shaders)
        return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "plugin '%s': shader table is NULL", file);
    for (uint32_t i = 0; i < desc->shader_count; ++i) {
        const dc_shader_desc *sh = desc->shaders[i];
        if ((st = check_shader(ctx, file, sh)) != DC_OK) return st;
        for (uint32_t j = 0; j < i; ++j)
            if (strcmp(desc->shaders[j]->name, sh->name) == 0)
                return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT,
                                       "plugin '%s': declares two shaders named '%s'", file, sh->name);
        if (dc_shader_find(ctx, sh->name))
            return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT,
                                   "plugin '%s': a shader named '%s' is already registered", file, sh->name);
    }
    st = dc_grow(ctx, (void **)&ctx->plugins, &ctx->plugin_cap, ctx->plugin_count + 1, sizeof(dc_plugin *));
    if (st == DC_OK)
        st = dc_grow(ctx, (void **)&ctx->shaders, &ctx->shader_cap, ctx->shader_count + desc->shader_count,
                     sizeof(dc_shader_entry));
    dc_plugin *pl = st == DC_OK ? (dc_plugin *)dc_calloc(ctx, sizeof *pl) : NULL;
    char *p = pl ? dc_strdup(ctx, path ? path : "") : NULL;
    if (!p) {
        dc_free(ctx, pl);
        return dc_context_fail(ctx, DC_ERROR_OUT_OF_MEMORY, "plugin '%s': out of memory", file);
    }
    pl->handle = handle;
    pl->path = p;
    pl->desc = desc;
    ctx->plugins[ctx->plugin_count++] = pl;
    for (uint32_t i = 0; i < desc->shader_count; ++i) {
        ctx->shaders[ctx->shader_count].desc = desc->shaders[i];
        ctx->shaders[ctx->shader_count].plugin = pl;
        ctx->shader_count++;
    }
    if (out) *out = pl;
    return DC_OK;
}

dc_status dc_context_register_plugin(dc_context *ctx, const dc_plugin_desc *desc, dc_plugin **out)
{
    if (out) *out = NULL;
    if (!ctx) return DC_ERROR_INVALID_ARGUMENT;
    if (ctx->committed)
        return dc_context_fail(ctx, DC_ERROR_INVALID_OPERATION,
                               "dc_context_register_plugin: context is committed");
    return dc_plugin_register(ctx, desc, NULL, "", out);
}

void dc_plugin_unload_all(dc_context *ctx)
{
    for (uint32_t i = ctx->plugin_count; i-- > 0;) {
        dc_plugin *pl = ctx->plugins[i];
        if (pl->handle) dlclose(pl->handle);
        dc_free(ctx, pl->path);
        dc_free(ctx, pl);
    }
    dc_free(ctx, ctx->plugins);
    ctx->plugins = NULL;
    ctx->plugin_count = ctx->plugin_cap = 0;
}

/*==== Loading from disk ====================================================*/

static int is_path(const char *s)
{
    size_t n = strlen(s);
    return strchr(s, '/') != NULL || (n > 3 && strcmp(s + n - 3, ".so") == 0);
}

/* Look NAME.so up in a colon-separated folder list; 1 and the path on a hit. */
static int search_dirs(const char *dirs, const char *name, char *out, size_t out_size)
{
    while (dirs && *dirs) {
        const char *end = strchr(dirs, ':');
        size_t len = end ? (size_t)(end - dirs) : strlen(dirs);
        if (len > 0) {
            int n = snprintf(out, out_size, "%.*s/%s.so", (int)len, dirs, name);
            if (n > 0 && (size_t)n < out_size && access(out, F_OK) == 0) return 1;
        }
        dirs = end ? end + 1 : NULL;
    }
    return 0;
}

dc_status dc_context_load_plugin(dc_context *ctx, const char *path_or_name, dc_plugin **out)
{
    if (out) *out = NULL;
    if (!ctx) return DC_ERROR_INVALID_ARGUMENT;
    if (!path_or_name || !*path_or_name)
        return dc_context_fail(ctx, DC_ERROR_INVALID_ARGUMENT, "dc_context_load_plugin: no path or name given");
    if (ctx->committed)
        return dc_context_fail(ctx, DC_ERROR_INVALID_OPERATION,
                               "dc_context_load_plugin('%s'): context is committed", path_or_name);
    char path[PATH_MAX];
    if (is_path(path_or_name)) {
        snprintf(path, sizeof path, "%s", path_or_name);
    } else if (!search_dirs(ctx->plugin_path, path_or_name, path, sizeof path) &&
               !search_dirs(getenv("DC_PLUGIN_PATH"), path_or_name, path, sizeof path)) {
        return dc_context_fail(ctx, DC_ERROR_IO,
                               "plugin '%s': no %s.so in the plugin path (context: '%s', DC_PLUGIN_PATH: '%s')",
                               path_or_name, path_or_name, ctx->plugin_path ? ctx->plugin_path : "",
                               getenv("DC_PLUGIN_PATH") ? getenv("DC_PLUGIN_PATH") : "");
    }
    if (access(path, R_OK) != 0)
        return dc_context_fail(ctx, DC_ERROR_IO, "plugin '%s': cannot read file: %s", path, strerror(errno));

    char real[PATH_MAX];
    if (!realpath(path, real)) snprintf(real, sizeof real, "%s", path);
    for (uint32_t i = 0; i < ctx->plugin_count; ++i) {
        if (ctx->plugins[i]->handle && strcmp(ctx->plugins[i]->path, real) == 0) {
            if (out) *out = ctx->plugins[i];
            return DC_OK;
        }
    }

    dlerror();
    void *handle = dlopen(real, RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char *why = dlerror();
        return dc_context_fail(ctx, DC_ERROR_IO, "plugin '%s': not a loadable shared object: %s", path,
                               why ? why : "unknown dlopen error");
    }
    /* ISO C forbids converting void* to a function pointer; copy the bits. */
    void *sym = dlsym(handle, DC_PLUGIN_ENTRY_SYMBOL);
    dc_plugin_entry_fn entry = NULL;
    memcpy(&entry, &sym, sizeof entry);
    if (!entry) {
        dlclose(handle);
        return dc_context_fail(ctx, DC_ERROR_PLUGIN_ABI, "plugin '%s': no entry symbol '%s' (is it a decoupled shader plugin?)",
                               path, DC_PLUGIN_ENTRY_SYMBOL);
    }
    const dc_plugin_desc *desc = NULL;
    ctx->shader_message[0] = '\0';
    dc_status st = entry(&ctx->host, &desc);
    if (st != DC_OK || !desc) {
        dlclose(handle);
        return dc_context_fail(ctx, DC_ERROR_PLUGIN_FAILED, "plugin '%s': entry failed (%s)%s%s", path,
                               dc_status_string(st), ctx->shader_message[0] ? ": " : "", ctx->shader_message);
    }
    st = dc_plugin_register(ctx, desc, handle, real, out);
    if (st != DC_OK) {
        /* The message already names the file; keep it, but do not unload
         * before formatting (it may point into the plugin's strings). */
        dlclose(handle);
    }
    return st;
}
