/*
 * dcinfo.c - list the shaders of a decoupled plugin and their parameters,
 * like oslinfo: types, array lengths, defaults and metadata, read from the
 * plugin's descriptor table without creating an instance.
 *
 *   dcinfo [--json] PLUGIN
 *
 * PLUGIN is a file (a path with '/' or ending in ".so") or a plugin name
 * looked up as NAME.so in $DC_PLUGIN_PATH. Uses only the public API.
 * Exit status: 0 listed, 1 the plugin could not be loaded or printed,
 * 2 bad usage.
 */
#include <stdio.h>  /* fprintf */
#include <string.h> /* strcmp */

#include "dcinfo.h"

static void usage(FILE *out)
{
    fputs("usage: dcinfo [--json] PLUGIN\n"
          "\n"
          "List the shaders of a decoupled shader plugin with their parameters:\n"
          "type, array length, default, min/max and metadata (help, label,\n"
          "widget, page). Nothing is instantiated.\n"
          "\n"
          "  PLUGIN   a plugin file (path with '/' or ending in .so), or a name\n"
          "           looked up as NAME.so in $DC_PLUGIN_PATH (colon-separated)\n"
          "  --json   one JSON document instead of the human-readable listing\n"
          "  --help   this text\n"
          "\n"
          "Exit status: 0 success, 1 the plugin could not be loaded, 2 bad usage.\n",
          out);
}

int main(int argc, char **argv)
{
    int json = 0;
    const char *plugin_arg = NULL;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (argv[i][0] == '-' && argv[i][1] != '\0') {
            fprintf(stderr, "dcinfo: unknown option '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else if (plugin_arg) {
            fprintf(stderr, "dcinfo: one plugin at a time ('%s' and '%s' given)\n", plugin_arg,
                    argv[i]);
            return 2;
        } else {
            plugin_arg = argv[i];
        }
    }
    if (!plugin_arg) {
        fputs("dcinfo: no plugin given\n", stderr);
        usage(stderr);
        return 2;
    }

    /* No built-ins: the plugin is inspected on its own, so homogeneous.so
     * does not collide with the built-in shader of the same name. */
    dc_context_desc desc;
    dc_context_desc_init(&desc);
    desc.flags = DC_CONTEXT_NO_BUILTINS;
    dc_context *ctx = NULL;
    if (dc_context_create(&desc, &ctx) != DC_OK) {
        fputs("dcinfo: cannot create a library context (out of memory)\n", stderr);
        return 1;
    }
    dc_plugin *plugin = NULL;
    if (dc_context_load_plugin(ctx, plugin_arg, &plugin) != DC_OK) {
        /* The library's message names the file and the reason. */
        fprintf(stderr, "dcinfo: %s\n", dc_context_last_error_message(ctx));
        dc_context_destroy(ctx);
        return 1;
    }
    const int rc = json ? dcinfo_print_json(stdout, plugin) : dcinfo_print_text(stdout, plugin);
    const int write_failed = fflush(stdout) != 0 || ferror(stdout);
    if (write_failed) fprintf(stderr, "dcinfo: could not write the listing of '%s'\n", plugin_arg);
    if (rc != 0 || write_failed) {
        dc_context_destroy(ctx);
        return 1;
    }
    dc_context_destroy(ctx);
    return 0;
}
