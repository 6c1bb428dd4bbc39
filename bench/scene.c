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
                           char buf[10][600], const char *settings[10])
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
    case MEDIUM_CLOUD_DENSE_COPY:
    case MEDIUM_SMOKE:
        *name = "vdb";
        snprintf(buf[n++], sizeof buf[0], "filename=%s/vdb/%s", paths->data_dir,
                 opt->medium == MEDIUM_SMOKE ? "smoke.vdb" : "wdas_cloud_sixteenth.vdb");
        snprintf(buf[n++], sizeof buf[0], "density_scale=%.9g", (double)opt->density);
        snprintf(buf[n++], sizeof buf[0], "albedo=%.9g", (double)opt->albedo);
        snprintf(buf[n++], sizeof buf[0], "g=%.9g", (double)opt->g);
        if (opt->levels > 0) snprintf(buf[n++], sizeof buf[0], "levels=%d", opt->levels);
        break;
    case MEDIUM_FOG_CLOUD:
        *name = "noise";
        snprintf(buf[n++], sizeof buf[0], "shape=sphere");
        snprintf(buf[n++], sizeof buf[0], "radius=%.9g", (double)FOG_CLOUD_RADIUS);
        snprintf(buf[n++], sizeof buf[0], "falloff=%.9g", (double)(0.35f * FOG_CLOUD_RADIUS));
        snprintf(buf[n++], sizeof buf[0], "octaves=%d", FOG_CLOUD_OCTAVES);
        snprintf(buf[n++], sizeof buf[0], "frequency=%.9g", (double)(1.3f / FOG_CLOUD_RADIUS));
        snprintf(buf[n++], sizeof buf[0], "coverage=0.35");
        snprintf(buf[n++], sizeof buf[0], "density=%.9g", (double)opt->density);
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

/* The fog of the fog-cloud medium: the built-in homogeneous shader over
 * the fog box, with the cloud's albedo and phase. */
static dc_status add_fog(dc_context *ctx, const scene_options *opt)
{
    const dc_shader_desc *desc = dc_context_find_shader(ctx, "homogeneous");
    if (!desc) return DC_ERROR_INVALID_ARGUMENT;
    const float lo[3] = FOG_LOWER_XYZ, hi[3] = FOG_UPPER_XYZ;
    char buf[5][600];
    const char *settings[5] = {buf[0], buf[1], buf[2], buf[3], buf[4]};
    snprintf(buf[0], sizeof buf[0], "sigma_s=%.9g", (double)(opt->albedo * opt->fog));
    snprintf(buf[1], sizeof buf[0], "sigma_a=%.9g", (double)((1.0f - opt->albedo) * opt->fog));
    snprintf(buf[2], sizeof buf[0], "g=%.9g", (double)opt->g);
    snprintf(buf[3], sizeof buf[0], "lower=%.9g,%.9g,%.9g", (double)lo[0], (double)lo[1], (double)lo[2]);
    snprintf(buf[4], sizeof buf[0], "upper=%.9g,%.9g,%.9g", (double)hi[0], (double)hi[1], (double)hi[2]);
    dc_volume *fog = NULL;
    dc_status st = dc_volume_create(ctx, "homogeneous", &fog);
    if (st == DC_OK) st = dc_volume_set_name(fog, "fog");
    if (st == DC_OK) st = volume_apply_params(fog, desc, settings, 5);
    return st;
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

    const char *name = NULL, *settings[10];
    char buf[10][600];
    const int n = medium_settings(paths, opt, &name, buf, settings);
    if (opt->medium == MEDIUM_FOG_CLOUD && (opt->own_instance || opt->timed)) {
        fprintf(stderr, "dcbench: the fog-cloud medium has two volumes: no own instance, no timing shim\n");
        st = DC_ERROR_INVALID_ARGUMENT;
        goto fail;
    }
    if (opt->medium == MEDIUM_DENSE) st = dc_context_register_plugin(sc->ctx, &dense_shader_plugin, NULL);
    else if (opt->medium == MEDIUM_FOG_CLOUD) st = dc_context_load_plugin(sc->ctx, "noise", NULL);
    else if (opt->medium != MEDIUM_HOMOGENEOUS) st = dc_context_load_plugin(sc->ctx, "vdb", NULL);
    if (st != DC_OK) goto fail;
    sc->inner = dc_context_find_shader(sc->ctx, name);
    if (!sc->inner) {
        st = DC_ERROR_INVALID_ARGUMENT;
        fprintf(stderr, "dcbench: shader '%s' is not registered\n", name);
        goto fail;
    }
    if (opt->medium == MEDIUM_CLOUD_DENSE_COPY) {
        if (opt->timed) {
            fprintf(stderr, "dcbench: the dense copy of the cloud has no timing shim\n");
            st = DC_ERROR_INVALID_ARGUMENT;
            goto fail;
        }
        dense_copy_shader_init(&sc->dense_copy, sc->inner);
        if ((st = dc_context_register_plugin(sc->ctx, &sc->dense_copy.plugin, NULL)) != DC_OK) goto fail;
        name = sc->dense_copy.name;
    }
    if (opt->timed) {
        timed_shader_init(&sc->timed, sc->inner);
        if ((st = dc_context_register_plugin(sc->ctx, &sc->timed.plugin, NULL)) != DC_OK) goto fail;
        name = sc->timed.name;
    }
    dc_volume *vol = NULL;
    if ((st = dc_volume_create(sc->ctx, name, &vol)) != DC_OK) goto fail;
    if ((st = volume_apply_params(vol, sc->inner, settings, n)) != DC_OK) goto fail;
    if (opt->medium == MEDIUM_FOG_CLOUD && (st = add_fog(sc->ctx, opt)) != DC_OK) goto fail;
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
