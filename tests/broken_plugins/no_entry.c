/*
 * no_entry.c - a shared object that exports a function, but not
 * dc_plugin_entry: the host must refuse it with DC_ERROR_PLUGIN_ABI.
 */
#include "decoupled_shader.h"

DC_PLUGIN_EXPORT int dc_plugin_entry_point(void);
DC_PLUGIN_EXPORT int dc_plugin_entry_point(void) { return 0; }
