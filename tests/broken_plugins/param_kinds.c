/*
 * param_kinds.c - not broken: a valid plugin with one parameter of every
 * type, arrays among them, and parameters without metadata, so the tests
 * can check how dcinfo prints each and how the host type-checks values.
 */
#include "broken_shader.h"

#define NO_META NULL, NULL, NULL, NULL

static const dc_param_desc params[] = {
    {DC_ABI_HEADER(dc_param_desc), "weights", DC_PARAM_FLOAT, 4, {{0.25f, 0, 0}, 0, NULL},
     DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, 0.0, 1.0, "Four weights.", "Weights", "number", "Arrays"},
    {DC_ABI_HEADER(dc_param_desc), "count", DC_PARAM_INT, 0, {{0, 0, 0}, -3, NULL},
     DC_PARAM_HAS_MAX, 0.0, 10.0, NO_META},
    {DC_ABI_HEADER(dc_param_desc), "tint", DC_PARAM_COLOR, 0, {{0.1f, 0.2f, 0.3f}, 0, NULL}, 0,
     0.0, 0.0, NO_META},
    {DC_ABI_HEADER(dc_param_desc), "up", DC_PARAM_VECTOR, 0, {{0.0f, 1.0f, 0.0f}, 0, NULL}, 0,
     0.0, 0.0, NO_META},
    {DC_ABI_HEADER(dc_param_desc), "corners", DC_PARAM_POINT, 2, {{-1.5f, 0.0f, 2.5f}, 0, NULL},
     0, 0.0, 0.0, NO_META},
    {DC_ABI_HEADER(dc_param_desc), "file", DC_PARAM_STRING, 0, {{0, 0, 0}, 0, "a \"quoted\" name"},
     0, 0.0, 0.0, "A file name.", NULL, "filename", NULL},
    {DC_ABI_HEADER(dc_param_desc), "nothing", DC_PARAM_STRING, 0, {{0, 0, 0}, 0, NULL}, 0, 0.0,
     0.0, NO_META},
};

static const dc_shader_desc shader = {
    DC_ABI_HEADER(dc_shader_desc), "param_kinds", "Every kind of parameter.",
    DC_SHADER_THREAD_UNSAFE, params, (uint32_t)(sizeof params / sizeof params[0]), broken_init,
    broken_release, broken_bounds, broken_samples, broken_eval, NULL,
};
static const dc_shader_desc *const shaders[] = {&shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "param_kinds", "0.3.1", shaders, 1,
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
