/*
 * test_plugins_util.h - helpers shared by the plugin test programs
 * (test_plugins_load.c, test_plugins_dcinfo.c, test_plugins_shaders.c):
 * where the built plugins are, contexts without test shaders, running a
 * command and substring assertions.
 *
 * Include after <cmocka.h>.
 */
#ifndef DCT_TEST_PLUGINS_UTIL_H
#define DCT_TEST_PLUGINS_UTIL_H

#include <stddef.h> /* size_t */

#include "decoupled.h"
#include "test_support.h" /* dct_error_log */

/* The build directory every path below is relative to ("build" unless the
 * program's first argument says otherwise). */
void tp_set_build_dir(int argc, char **argv);

/* "<build>/<rel>" in a static buffer of the slot-th kind (0..3), so that a
 * few can be alive at once. */
const char *tp_build_path(int slot, const char *rel);

/* "<build>/plugins/NAME.so" and "<build>/tests/broken_plugins/NAME.so". */
const char *tp_plugin(const char *name);
const char *tp_broken(const char *name);

/* A context with only the built-in shaders; errors are recorded in log
 * (may be NULL). plugin_path is the context's search path (may be NULL). */
dc_context *tp_context(dct_error_log *log, const char *plugin_path);

/* Load a plugin by path, failing the test with the library's message. */
dc_plugin *tp_load(dc_context *ctx, const char *path);

/* Run a shell command; its standard output goes to out (NUL-terminated,
 * truncated to size), standard error to err_out likewise (may be NULL).
 * @return the exit status, or -1 if it could not be run. */
int tp_run(const char *command, char *out, size_t size, char *err_out, size_t err_size);

/* Assert that haystack contains needle, printing both otherwise. */
#define TP_ASSERT_CONTAINS(haystack, needle) \
    tp_assert_contains((haystack), (needle), #haystack, __FILE__, __LINE__)
void tp_assert_contains(const char *haystack, const char *needle, const char *what,
                        const char *file, int line);

/* After a failed call: the context still edits, commits and marches. */
void tp_assert_context_usable(dc_context *ctx);

#endif
