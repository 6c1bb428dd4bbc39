/*
 * test_plugins_util.c - see test_plugins_util.h.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "test_plugins_util.h"

static const char *build_dir = "build";

void tp_set_build_dir(int argc, char **argv)
{
    if (argc > 1 && argv[1][0]) build_dir = argv[1];
}

const char *tp_build_path(int slot, const char *rel)
{
    static char buffers[4][1024];
    char *buf = buffers[slot & 3];
    snprintf(buf, sizeof buffers[0], "%s/%s", build_dir, rel);
    return buf;
}

const char *tp_plugin(const char *name)
{
    char rel[256];
    snprintf(rel, sizeof rel, "plugins/%s.so", name);
    return tp_build_path(0, rel);
}

const char *tp_broken(const char *name)
{
    char rel[256];
    snprintf(rel, sizeof rel, "tests/broken_plugins/%s.so", name);
    return tp_build_path(1, rel);
}

dc_context *tp_context(dct_error_log *log, const char *plugin_path)
{
    dc_context_desc desc;
    dc_context_desc_init(&desc);
    if (log) {
        memset(log, 0, sizeof *log);
        desc.error_fn = dct_error_capture;
        desc.error_user = log;
    }
    desc.plugin_path = plugin_path;
    dc_context *ctx = NULL;
    if (dc_context_create(&desc, &ctx) != DC_OK)
        fail_msg("dc_context_create: %s", dc_context_last_error_message(NULL));
    return ctx;
}

dc_plugin *tp_load(dc_context *ctx, const char *path)
{
    dc_plugin *plugin = NULL;
    if (dc_context_load_plugin(ctx, path, &plugin) != DC_OK || !plugin)
        fail_msg("loading %s: %s", path, dc_context_last_error_message(ctx));
    return plugin;
}

static void slurp(const char *path, char *out, size_t size)
{
    out[0] = '\0';
    FILE *f = fopen(path, "rb");
    if (!f) return;
    size_t n = fread(out, 1, size - 1, f);
    out[n] = '\0';
    fclose(f);
}

int tp_run(const char *command, char *out, size_t size, char *err_out, size_t err_size)
{
    char err_path[] = "/tmp/dc-test-stderr-XXXXXX";
    int fd = mkstemp(err_path);
    if (fd < 0) return -1;
    char full[4096];
    snprintf(full, sizeof full, "%s 2>%s", command, err_path);
    FILE *p = popen(full, "r");
    if (!p) {
        remove(err_path);
        return -1;
    }
    size_t n = fread(out, 1, size - 1, p);
    out[n] = '\0';
    while (fgetc(p) != EOF) {
        /* drain what did not fit, so the child is not blocked on a full pipe */
    }
    int status = pclose(p);
    if (err_out) slurp(err_path, err_out, err_size);
    remove(err_path);
    return status < 0 ? -1 : (status >> 8) & 0xff;
}

void tp_assert_contains(const char *haystack, const char *needle, const char *what,
                        const char *file, int line)
{
    if (!haystack || !strstr(haystack, needle)) {
        print_error("%s does not contain \"%s\"; it is:\n%s\n", what, needle,
                    haystack ? haystack : "(null)");
        _fail(file, line);
    }
}

void tp_assert_context_usable(dc_context *ctx)
{
    dc_volume *vol = NULL;
    if (dc_volume_create(ctx, "homogeneous", &vol) != DC_OK)
        fail_msg("context unusable: dc_volume_create: %s", dc_context_last_error_message(ctx));
    const float sigma[3] = {0.5f, 0.5f, 0.5f};
    assert_int_equal(dc_volume_set_color(vol, "sigma_s", sigma), DC_OK);
    if (dc_context_commit(ctx) != DC_OK)
        fail_msg("context unusable: dc_context_commit: %s", dc_context_last_error_message(ctx));
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    /* Through the default box [-1, 1]^3 along x: optical depth 2 * 0.5. */
    dc_ray ray = dct_ray(-5.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 1);
    assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
    float T[3];
    dc_segments_transmittance(seg, 10.0f, T);
    DCT_ASSERT_CLOSE(T[0], exp(-1.0), 1e-5, 0.0);
    dc_segments_destroy(seg);
}
