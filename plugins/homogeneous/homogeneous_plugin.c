/*
 * homogeneous_plugin.c - entry point of build/plugins/homogeneous.so.
 *
 * The shader itself lives in homogeneous_shader.c, the same file libdecoupled
 * compiles as its built-in "homogeneous": one implementation, two ways in.
 * Because every context already registers the built-in under that name,
 * loading this object into a context is refused as a duplicate; it exists so
 * that the built-in can be checked against a plugin build of the same code,
 * and as the smallest real example of a plugin whose shader lives elsewhere.
 */
#include "decoupled_shader.h"   /* ABI structs, DC_PLUGIN_EXPORT */
#include "homogeneous_shader.h" /* dc_homogeneous_shader */

static const dc_shader_desc *const shaders[] = {&dc_homogeneous_shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "homogeneous", "1.0.0", shaders,
    (uint32_t)(sizeof shaders / sizeof shaders[0]),
};

/* Hand the host the one-shader table; nothing to set up. [load-time, serialized] */
DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
