/*
 * duplicate_names.c - two different shaders that share the name "twin": the
 * host must refuse the whole plugin (DC_ERROR_INVALID_ARGUMENT) and register
 * neither.
 */
#include "broken_shader.h"

static const dc_shader_desc first = BROKEN_SHADER("twin", broken_init);
static const dc_shader_desc second = BROKEN_SHADER("twin", broken_init);
static const dc_shader_desc *const shaders[] = {&first, &second};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "duplicate_names", "1.0.0", shaders, 2,
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
