/*
 * abi_major.c - a plugin built against a future ABI 2.3: the host (ABI 1.x)
 * must refuse it with DC_ERROR_PLUGIN_ABI, naming both versions.
 */
#include "broken_shader.h"

static const dc_shader_desc shader = BROKEN_SHADER("abi_major", broken_init);
static const dc_shader_desc *const shaders[] = {&shader};

static const dc_plugin_desc plugin = {
    (2u << 16) | 3u, (uint32_t)sizeof(dc_plugin_desc), "abi_major", "2.3.0", shaders, 1,
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
