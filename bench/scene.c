/*
 * scene.c - contexts for the benchmark media.
 */
#include <stdio.h>
#include <string.h>

#include "dense_shader.h"
#include "scene.h"

static void print_error(void *user, dc_status status, const char *message)
{
    (void)user;
    fprintf(stderr, "dcbench: %s: %s\n", dc_status_string(status), message);
}

/* The shader name and the parameter settings of a medium. Settings texts
 * live in buf. Returns the number of settings. */
static int medium_settings(const bench_paths *paths, const scene_options *opt, const char **name,
                           char buf[8][600], const char *settings[8])
{
    int n = 0;
    switch (opt->medium) {
    case MEDIUM_DENSE:
        *name = "bench_dense";
        snprintf(buf[n++], sizeof buf[0], "samples=%d", opt->dense_samples);
        snprintf(buf[n++], sizeof buf[0], "density=%.9g", (double)opt->density);
        snprintf(buf[n++], sizeof buf[0], "albedo=%.9g", (double)opt->albedo);
        break;
    case MEDIUM_CLOUD:
    case MEDIUM_SMOKE:
        *name = "vdb";
        snprintf(buf[n++], sizeof buf[0], "filename=%s/vdb/%s", paths->data_dir,
                 opt->medium == MEDIUM_CLOUD ? "wdas_cloud_sixteenth.vdb" : "smoke.vdb");
        snprintf(buf[n++], sizeof buf[0], "density_scale=%.9g", (double)opt->density);
        snprintf(buf[n++], sizeof buf[0], "albedo=%.9g", (double)opt->albedo);
        snprintf(buf[n++], sizeof buf[0], "g=%.9g", (double)opt->g);
        break;
    case MEDIUM_HOMOGENEOUS:
        *name = "homogeneous";
        snprintf(buf[n++], sizeof buf[0], "sigma_s=%.9g", (double)(opt->albedo * opt->density));
        snprintf(buf[n++], sizeof buf[0], "sigma_a=%.9g", (double)((1.0f - opt->albedo) * opt->density));
        snprintf(buf[n++], sizeof buf[0], "g=%.9g", (double)opt->g);
        break;
    }
    for (int k = 0; k < n; ++k) settings[k] = buf[k];
    return n;
}

dc_status scene_create(scene *sc, const bench_paths *paths, const scene_options *opt)
{
    memset(sc, 0, sizeof *sc);
    sc->options = *opt;
    dc_context_desc cd;
    dc_context_desc_init(&cd);
    cd.allocator = opt->allocator;
    cd.error_fn = print_error;
    cd.plugin_path = paths->plugin_dir;
    dc_status st = dc_context_create(&cd, &sc->ctx);
    if (st != DC_OK) return st;

    const char *name = NULL, *settings[8];
    char buf[8][600];
    const int n = medium_settings(paths, opt, &name, buf, settings);
    if (opt->medium == MEDIUM_DENSE) st = dc_context_register_plugin(sc->ctx, &dense_shader_plugin, NULL);
    else if (opt->medium != MEDIUM_HOMOGENEOUS) st = dc_context_load_plugin(sc->ctx, "vdb", NULL);
    if (st != DC_OK) goto fail;
    sc->inner = dc_context_find_shader(sc->ctx, name);
    if (!sc->inner) {
        st = DC_ERROR_INVALID_ARGUMENT;
        fprintf(stderr, "dcbench: shader '%s' is not registered\n", name);
        goto fail;
    }
    if (opt->timed) {
        timed_shader_init(&sc->timed, sc->inner);
        if ((st = dc_context_register_plugin(sc->ctx, &sc->timed.plugin, NULL)) != DC_OK) goto fail;
        name = sc->timed.name;
    }
    dc_volume *vol = NULL;
    if ((st = dc_volume_create(sc->ctx, name, &vol)) != DC_OK) goto fail;
    if ((st = volume_apply_params(vol, sc->inner, settings, n)) != DC_OK) goto fail;
    if ((st = dc_context_commit(sc->ctx)) != DC_OK) goto fail;
    if ((st = dc_context_bounds(sc->ctx, sc->lower, sc->upper)) != DC_OK) goto fail;
    if (opt->own_instance) {
        if ((st = shader_instance_create(sc->inner, settings, n, &sc->own)) != DC_OK) goto fail;
        sc->has_own = 1;
    }
    return DC_OK;
fail:
    dc_context_destroy(sc->ctx);
    sc->ctx = NULL;
    return st;
}

void scene_destroy(scene *sc)
{
    if (sc->has_own) shader_instance_destroy(&sc->own);
    sc->has_own = 0;
    dc_context_destroy(sc->ctx);
    sc->ctx = NULL;
}

void scene_center(const scene *sc, float out[3])
{
    for (int k = 0; k < 3; ++k) out[k] = 0.5f * (sc->lower[k] + sc->upper[k]);
}

void scene_extent(const scene *sc, float out[3])
{
    for (int k = 0; k < 3; ++k) out[k] = sc->upper[k] - sc->lower[k];
}
