/*
 * compat_plugin.c - compat_shader.h as a plugin of whichever ABI the
 * headers it is compiled against declare (1.0 from tests/abi/v1_0, or the
 * current one). Its descriptors are plain 1.0 initialisers.
 */
#include "compat_shader.h"

static const dc_shader_desc shader = {
    DC_ABI_HEADER(dc_shader_desc), "compat_swirl", "The compatibility tests' shader.", 0, compat_params, C_COUNT,
    compat_init, compat_release, compat_bounds, compat_samples, compat_eval, compat_majorant,
#if DC_ABI_VERSION_MINOR >= 1
    NULL, /* phase (since 1.1): a 1.0 shader has none */
    NULL, /* spans (since 1.1) */
#endif
};
static const dc_shader_desc *const shaders[] = {&shader};

static const dc_plugin_desc plugin = {DC_ABI_HEADER(dc_plugin_desc), "compat", "1.0.0", shaders, 1};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
