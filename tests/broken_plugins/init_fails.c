/*
 * init_fails.c - a plugin that loads fine but whose shader's init() fails,
 * as a shader whose data file is missing would: it logs its reason through
 * the host and returns DC_ERROR_IO. The commit must fail with
 * DC_ERROR_PLUGIN_FAILED and carry that reason.
 */
#include "broken_shader.h"

#include "broken_reasons.h" /* INIT_FAILS_REASON */

static dc_status failing_init(const dc_init_args *args)
{
    args->host->log(args->host, DC_LOG_ERROR, INIT_FAILS_REASON);
    return DC_ERROR_IO;
}

static const dc_shader_desc shader = BROKEN_SHADER("init_fails", failing_init);
static const dc_shader_desc *const shaders[] = {&shader};

static const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "init_fails", "1.0.0", shaders, 1,
};

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    (void)host;
    *out = &plugin;
    return DC_OK;
}
