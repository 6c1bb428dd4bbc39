/*
 * fuzz_scene.c - libFuzzer harness: dcrender's scene loader on arbitrary
 * text, through to dc_context_commit() (scene_load_text() commits).
 *
 * Plugins come only from FUZZ_PLUGIN_DIR by name (--no-scene-plugins), so
 * an input cannot make the harness dlopen() files of its choosing. The
 * loader must either succeed or fail with a message that names the file;
 * any other outcome (a crash, a sanitizer report, an empty message) is a
 * finding.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"

#ifndef FUZZ_PLUGIN_DIR
#define FUZZ_PLUGIN_DIR "build/fuzz/plugins"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char path[] = "fuzz/scene.json";
    scene_load_options opt = {FUZZ_PLUGIN_DIR, 1};
    scene sc;
    char err[2048];
    err[0] = '\0';
    if (scene_load_text(path, (const char *)data, size, &opt, &sc, err, sizeof err) == 0) {
        if (!sc.ctx || sc.light_count < 0 || sc.film.samples < 1 || sc.film.crop[2] > sc.film.width)
            abort(); /* a loaded scene must be usable */
        scene_free(&sc);
    } else if (strncmp(err, path, sizeof path - 1) != 0) {
        fprintf(stderr, "fuzz_scene: message does not name the file: %s\n", err);
        abort();
    }
    return 0;
}
