/*
 * small_struct.c - a shader descriptor whose struct_size claims it ends
 * before the callbacks (as if built from an older, shorter header): the host
 * must refuse it with DC_ERROR_PLUGIN_ABI rather than read past its end.
 */
#include <stddef.h> /* offsetof */

#include "broken_shader.h"

static const dc_shader_desc shader = {
    DC_ABI_VERSION, (uint32_t)offsetof(dc_shader_desc, init), "small_struct", NULL, 0, NULL, 0,
    broken_init, broken_release, broken_bounds, broken_samples, broken_eval, NULL,
};
static const dc_shader_desc *const shaders[] = {&shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "small_struct", "1.0.0", shaders, 1,
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
