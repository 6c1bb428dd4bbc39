/*
 * entry_fails.c - a plugin whose entry point refuses to hand out its table
 * (as one would whose licence check or GPU probe failed): the host must
 * report DC_ERROR_PLUGIN_FAILED with the reason the plugin logged.
 */
#include "decoupled_shader.h"

#include "broken_reasons.h" /* ENTRY_FAILS_REASON */

DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host, const dc_plugin_desc **out)
{
    *out = NULL;
    host->log(host, DC_LOG_ERROR, ENTRY_FAILS_REASON);
    return DC_ERROR_PLUGIN_FAILED;
}
