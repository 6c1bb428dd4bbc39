/*
 * test_compat.c - the compatibility matrix of ABI 1.1:
 *   1.0 plugin x 1.1 host   the compat_swirl shader built against the released
 *                           1.0 headers renders bit for bit as the same source
 *                           built against the current ones;
 *   1.2 plugin x 1.1 host   the same shader in larger, unknown-tailed structs
 *                           (future_plugin.c) loads, its parameter table is
 *                           read at the plugin's stride, and it renders the same;
 *   host structs            option structs of the 0.1 layout take defaults for
 *                           what they lack; smaller ones, and larger ones than
 *                           the library knows, are refused with both sizes.
 * (The 1.0 host program, tests/compat/compat_host.c, is run by core_compat.mk.)
 *
 *   test_compat BUILD_DIR
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "decoupled.h"
#include "test_support.h"

static const char *build_dir;

static void plugin_file(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/tests/compat/%s.so", build_dir, name);
}

/*==== Rendering one plugin =================================================*/

#define RAYS 48
#define OUTPUTS (RAYS * (3 * 3 + 3 + 3 + 1 + 3 + 6))

/* A light along -z (travelling toward +z), irradiance (1, 2, 3). */
static int light_down(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user, (void)P, (void)u;
    out->dir[0] = 0.0f, out->dir[1] = 0.0f, out->dir[2] = -1.0f;
    out->distance = INFINITY;
    out->radiance[0] = 1.0f, out->radiance[1] = 2.0f, out->radiance[2] = 3.0f;
    return 1;
}

/* Every answer the library gives for RAYS rays through one compat_swirl
 * volume (parameters set to non-defaults unless `defaults`), overlapped by
 * a homogeneous box of g = -0.4 (so the phase mixture is exercised too):
 * three estimators, a march's transmittance and emission, a shadow march,
 * the scatter probability and a path of 3 bounces; every call at level of
 * detail `lod` (the path's bounces at lod + 1, 2, ...). */
static void render_at(const char *plugin, int defaults, uint32_t lod, float out[OUTPUTS])
{
    dc_context *ctx = dct_context_new(NULL);
    char file[1024];
    plugin_file(file, sizeof file, plugin);
    assert_int_equal(dc_context_load_plugin(ctx, file, NULL), DC_OK);
    dc_volume *v = NULL;
    assert_int_equal(dc_volume_create(ctx, "compat_swirl", &v), DC_OK);
    if (!defaults) {
        const float tint[3] = {0.7f, 0.5f, 0.3f}, axis[3] = {0.6f, 0.8f, 0.0f}, center[3] = {0.1f, -0.2f, 0.3f};
        const float weights[3] = {0.1f, 0.2f, 0.3f};
        const char *mode = "cos";
        assert_int_equal(dc_volume_set_float(v, "density", 2.0f), DC_OK);
        assert_int_equal(dc_volume_set_int(v, "frequency", 3), DC_OK);
        assert_int_equal(dc_volume_set_color(v, "tint", tint), DC_OK);
        assert_int_equal(dc_volume_set_vector(v, "axis", axis), DC_OK);
        assert_int_equal(dc_volume_set_param(v, "center", DC_PARAM_POINT, center, 1), DC_OK);
        assert_int_equal(dc_volume_set_param(v, "mode", DC_PARAM_STRING, &mode, 1), DC_OK);
        assert_int_equal(dc_volume_set_param(v, "weights", DC_PARAM_FLOAT, weights, 3), DC_OK);
        assert_int_equal(dc_volume_set_float(v, "g", 0.6f), DC_OK);
    }
    const float lo[3] = {-0.5f, -0.5f, -0.5f}, hi[3] = {0.5f, 0.5f, 0.5f}, ss[3] = {0.3f, 0.3f, 0.3f};
    dct_homogeneous(ctx, ss, NULL, NULL, -0.4f, lo, hi);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    float *o = out;
    for (int i = 0; i < RAYS; ++i) {
        const float y = -0.9f + 1.8f * (float)i / (RAYS - 1);
        dc_ray ray = dct_ray(-2.0f, y, 0.1f * y, 1.0f, 0.05f, 0.02f, 0.0f, 5.0f, 77u + (uint64_t)i);
        for (int e = 0; e < 3; ++e) {
            dc_estimate_options eo;
            dc_estimate_options_init(&eo);
            eo.estimator = (dc_estimator)e;
            eo.light_samples = 4;
            eo.light = light_down;
            eo.lod = lod;
            dc_estimate_result er;
            assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &er), DC_OK);
            memcpy(o, er.radiance, sizeof er.radiance);
            o += 3;
        }
        dc_march_options mo;
        dc_march_options_init(&mo);
        mo.lod = lod;
        assert_int_equal(dc_march(ctx, &ray, &mo, seg), DC_OK);
        dc_segments_transmittance(seg, 5.0f, o);
        dc_segments_emission(seg, o + 3);
        o[6] = dc_segments_scatter_probability(seg);
        assert_int_equal(dc_transmittance(ctx, &ray, &mo, seg, o + 7), DC_OK);
        o += 10;
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        eo.light = light_down;
        eo.lod = lod;
        dc_path_options po;
        dc_path_options_init(&po);
        po.primary = &eo;
        po.max_bounces = 3;
        po.split = 2;
        for (uint32_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k) po.lod_bounce[k] = lod ? 1 + k : 0;
        dc_path_result pr;
        pr.struct_size = sizeof pr;
        assert_int_equal(dc_volume_path(ctx, &ray, &po, seg, &pr, NULL), DC_OK);
        memcpy(o, pr.radiance, sizeof pr.radiance);
        memcpy(o + 3, pr.transmittance, sizeof pr.transmittance);
        o += 6;
    }
    assert_int_equal((int)(o - out), OUTPUTS);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

static void render(const char *plugin, int defaults, float out[OUTPUTS]) { render_at(plugin, defaults, 0, out); }

static int count_differences(const float *a, const float *b, int n)
{
    int d = 0;
    for (int i = 0; i < n; ++i) d += memcmp(&a[i], &b[i], sizeof a[i]) != 0;
    return d;
}

/*==== Plugins of other minors ==============================================*/

static void test_plugins_of_every_minor_render_alike(void **state)
{
    (void)state;
    static float v10[OUTPUTS], v11[OUTPUTS], v12[OUTPUTS], future[OUTPUTS], plain[OUTPUTS];
    render("compat_v1_0", 0, v10);
    render("compat_v1_1", 0, v11);
    render("compat_v1_2", 0, v12);
    render("compat_future", 0, future);
    render("compat_v1_1", 1, plain);
    assert_int_equal(count_differences(v10, v11, OUTPUTS), 0);
    assert_int_equal(count_differences(v12, v11, OUTPUTS), 0);
    assert_int_equal(count_differences(future, v11, OUTPUTS), 0);
    /* The parameters were really read: defaults give another image. */
    assert_true(count_differences(plain, v11, OUTPUTS) > OUTPUTS / 2);
    int positive = 0;
    for (int i = 0; i < OUTPUTS; ++i) positive += v11[i] > 0.0f;
    assert_true(positive > OUTPUTS / 2);
    print_message("1.0, 1.1, 1.2 and next-minor builds: %d outputs each, 0 differences; defaults differ in %d\n", OUTPUTS,
                  count_differences(plain, v11, OUTPUTS));
}

/* Levels of detail (ABI 1.2): a 1.0 and a 1.1 plugin, whose dc_eval_args,
 * dc_interval_args and dc_spans_args end before `lod`, render the same bits
 * whatever level a host asks for (estimates, marches, shadow rays, paths). */
static void test_plugins_without_levels_ignore_lod(void **state)
{
    (void)state;
    static float at0[OUTPUTS], at3[OUTPUTS];
    const char *names[2] = {"compat_v1_0", "compat_v1_1"};
    for (int k = 0; k < 2; ++k) {
        render_at(names[k], 0, 0, at0);
        render_at(names[k], 0, 3, at3);
        assert_int_equal(count_differences(at0, at3, OUTPUTS), 0);
    }
    print_message("1.0 and 1.1 builds at level of detail 0 and 3 (paths' bounces at 4, 5, ...): %d outputs each, "
                  "0 differences\n",
                  OUTPUTS);
}

/* The descriptors a host reads back are in its own layout, whatever the
 * plugin's: a table of the next minor (larger parameter stride) reads as
 * the current one. */
static void test_descriptors_read_at_the_plugins_stride(void **state)
{
    (void)state;
    const char *names[4] = {"compat_v1_0", "compat_v1_1", "compat_v1_2", "compat_future"};
    const dc_shader_desc *sh[4];
    dc_context *ctx[4];
    for (int k = 0; k < 4; ++k) {
        ctx[k] = dct_context_new(NULL);
        char file[1024];
        plugin_file(file, sizeof file, names[k]);
        dc_plugin *pl = NULL;
        assert_int_equal(dc_context_load_plugin(ctx[k], file, &pl), DC_OK);
        const dc_plugin_desc *pd = dc_plugin_desc_get(pl);
        assert_int_equal(pd->struct_size, sizeof *pd);
        assert_int_equal(DC_ABI_MINOR(pd->abi_version), (uint32_t)k);
        assert_int_equal(pd->shader_count, 1);
        sh[k] = pd->shaders[0];
        assert_ptr_equal(sh[k], dc_context_find_shader(ctx[k], "compat_swirl"));
        assert_int_equal(sh[k]->struct_size, sizeof *sh[k]);
        assert_null(sh[k]->phase); /* none of them declares lobes */
    }
    for (int k = 0; k < 4; ++k) {
        assert_int_equal(sh[k]->param_count, sh[1]->param_count);
        for (uint32_t i = 0; i < sh[1]->param_count; ++i) {
            const dc_param_desc *a = &sh[k]->params[i], *b = &sh[1]->params[i];
            assert_int_equal(a->struct_size, sizeof *a);
            assert_string_equal(a->name, b->name);
            assert_int_equal(a->type, b->type);
            assert_int_equal(a->array_length, b->array_length);
            assert_memory_equal(a->default_value.f, b->default_value.f, sizeof a->default_value.f);
            assert_int_equal(a->default_value.i, b->default_value.i);
            assert_string_equal(a->help, b->help);
            assert_string_equal(a->label, b->label);
            assert_string_equal(a->page, b->page);
        }
    }
    assert_string_equal(sh[3]->params[5].default_value.s, "sin");
    for (int k = 0; k < 4; ++k) dc_context_destroy(ctx[k]);
}

static dc_status never_phase(const dc_phase_args *args)
{
    (void)args;
    abort(); /* past the 1.0 struct_size: the host must not see it */
}

/* Tables the host must refuse, whatever their minor: below the 1.0 layout,
 * and a parameter table whose elements disagree on their stride. */
static void test_broken_versioned_tables_refused(void **state)
{
    (void)state;
    dct_error_log log;
    dc_context *ctx = dct_context_new(&log);
    const dc_shader_desc *found = dc_context_find_shader(ctx, "homogeneous");
    assert_non_null(found);
    dc_param_desc params[2];
    memcpy(params, found->params, sizeof params);
    dc_shader_desc sh = *found;
    sh.name = "stride_test";
    sh.params = params;
    sh.param_count = 2;
    const dc_shader_desc *list[] = {&sh};
    dc_plugin_desc pd = {DC_ABI_HEADER(dc_plugin_desc), "stride_plugin", "1.0.0", list, 1};

    params[1].struct_size = 112; /* disagrees with params[0] */
    assert_int_equal(dc_context_register_plugin(ctx, &pd, NULL), DC_ERROR_PLUGIN_ABI);
    assert_non_null(strstr(log.message, "stride"));
    params[1].struct_size = params[0].struct_size;

    params[0].struct_size = params[1].struct_size = 64; /* below 1.0 */
    assert_int_equal(dc_context_register_plugin(ctx, &pd, NULL), DC_ERROR_PLUGIN_ABI);
    assert_non_null(strstr(log.message, "64"));
    assert_non_null(strstr(log.message, "104"));
    memcpy(params, found->params, sizeof params);

    sh.struct_size = 88; /* below 1.0 (96) */
    assert_int_equal(dc_context_register_plugin(ctx, &pd, NULL), DC_ERROR_PLUGIN_ABI);
    assert_non_null(strstr(log.message, "88"));
    assert_non_null(strstr(log.message, "96"));
    assert_null(dc_context_find_shader(ctx, "stride_test"));

    sh.struct_size = 96; /* exactly 1.0: accepted, phase() is absent */
    sh.phase = never_phase;
    assert_int_equal(dc_context_register_plugin(ctx, &pd, NULL), DC_OK);
    assert_null(dc_context_find_shader(ctx, "stride_test")->phase);
    dc_context_destroy(ctx);
}

/*==== Host option structs ==================================================*/

static void test_option_structs_of_every_size(void **state)
{
    (void)state;
    dct_error_log log;
    dc_context *ctx = dct_context_new(&log);
    const float ss[3] = {1, 1, 1};
    dct_homogeneous(ctx, ss, NULL, NULL, 0.0f, NULL, NULL);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_ray ray = dct_ray(-3, 0.1f, 0, 1, 0, 0, 0, 10, 5);
    dct_point_light light = {{0, 3, 0}, {10, 10, 10}};

    /* The 0.1 layout of dc_estimate_options ends at guide_step_rate: such a
     * struct gets ray_type's default and the same answer. */
    dc_estimate_options full, small;
    dc_estimate_options_init(&full);
    full.light = dct_point_light_sample;
    full.light_user = &light;
    full.light_samples = 3;
    small = full;
    small.struct_size = (uint32_t)(offsetof(dc_estimate_options, guide_step_rate) + sizeof(float));
    small.ray_type = (dc_ray_type)12345; /* past its struct_size: must not be read */
    dc_estimate_result a, b;
    assert_int_equal(dc_estimate(ctx, &ray, &full, seg, &a), DC_OK);
    assert_int_equal(dc_estimate(ctx, &ray, &small, seg, &b), DC_OK);
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(a.radiance[0] > 0.0f);

    small.struct_size = 40; /* below the 0.1 layout */
    assert_int_equal(dc_estimate(ctx, &ray, &small, seg, &b), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(seg), "40"));
    assert_non_null(strstr(dc_segments_last_error_message(seg), "80"));
    small.struct_size = (uint32_t)sizeof full + 8; /* from a newer header */
    assert_int_equal(dc_estimate(ctx, &ray, &small, seg, &b), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(seg), "newer"));

    dc_march_options mo;
    dc_march_options_init(&mo);
    mo.struct_size = 16;
    assert_int_equal(dc_march(ctx, &ray, &mo, seg), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(seg), "16"));
    assert_non_null(strstr(dc_segments_last_error_message(seg), "20"));

    /* dc_context_desc: the 0.1 layout ends at flags. */
    dc_context_desc d;
    dc_context_desc_init(&d);
    d.error_fn = dct_error_capture;
    d.error_user = &log;
    d.struct_size = (uint32_t)(offsetof(dc_context_desc, flags) + sizeof(uint32_t));
    dc_context *c2 = NULL;
    assert_int_equal(dc_context_create(&d, &c2), DC_OK);
    dc_context_destroy(c2);
    d.struct_size = 40;
    log.calls = 0;
    assert_int_equal(dc_context_create(&d, &c2), DC_ERROR_INVALID_ARGUMENT);
    assert_null(c2);
    assert_int_equal(log.calls, 1);
    assert_non_null(strstr(log.message, "40"));
    assert_non_null(strstr(log.message, "44"));

    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_compat BUILD_DIR\n");
        return 2;
    }
    build_dir = argv[1];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plugins_of_every_minor_render_alike),
        cmocka_unit_test(test_plugins_without_levels_ignore_lod),
        cmocka_unit_test(test_descriptors_read_at_the_plugins_stride),
        cmocka_unit_test(test_broken_versioned_tables_refused),
        cmocka_unit_test(test_option_structs_of_every_size),
    };
    return cmocka_run_group_tests_name("compat", tests, NULL, NULL);
}
