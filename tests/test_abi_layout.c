/*
 * test_abi_layout.c - the binary contract: struct layouts pinned with
 * _Static_assert/offsetof (abi_version and struct_size first in every ABI
 * struct, every field of ABI 1.0 at its LP64 offset), pinned enum values,
 * documented defaults, the ABI version check at registration, and what the
 * host actually hands a shader (versioned args, aligned zero-filled batches).
 *
 * Built as C11 for _Static_assert; the headers are C99 and C11 alike.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "decoupled.h"
#include "decoupled_shader.h"
#include "test_support.h"

/*==== Static layout ========================================================*/

#define LEADS_WITH_VERSION(T)                                                        \
    _Static_assert(offsetof(T, abi_version) == 0, #T ": abi_version first");         \
    _Static_assert(offsetof(T, struct_size) == 4, #T ": struct_size second");        \
    _Static_assert(sizeof(((T *)0)->abi_version) == 4, #T ": abi_version is 32-bit"); \
    _Static_assert(sizeof(((T *)0)->struct_size) == 4, #T ": struct_size is 32-bit")

LEADS_WITH_VERSION(dc_host);
LEADS_WITH_VERSION(dc_param_desc);
LEADS_WITH_VERSION(dc_init_args);
LEADS_WITH_VERSION(dc_bounds_args);
LEADS_WITH_VERSION(dc_interval_args);
LEADS_WITH_VERSION(dc_eval_args);
LEADS_WITH_VERSION(dc_shader_desc);
LEADS_WITH_VERSION(dc_plugin_desc);
LEADS_WITH_VERSION(dc_phase_args);
LEADS_WITH_VERSION(dc_spans_args);

/* Host-side option structs start with their size. */
_Static_assert(offsetof(dc_context_desc, struct_size) == 0, "dc_context_desc: struct_size first");
_Static_assert(offsetof(dc_march_options, struct_size) == 0, "dc_march_options: struct_size first");
_Static_assert(offsetof(dc_estimate_options, struct_size) == 0, "dc_estimate_options: struct_size first");

/* Pinned values. */
_Static_assert(DC_OK == 0 && DC_ERROR_UNKNOWN == 1 && DC_ERROR_INVALID_ARGUMENT == 2 &&
                   DC_ERROR_INVALID_OPERATION == 3 && DC_ERROR_OUT_OF_MEMORY == 4 && DC_ERROR_IO == 5 &&
                   DC_ERROR_PLUGIN_ABI == 6 && DC_ERROR_PLUGIN_FAILED == 7 && DC_ERROR_CANCELLED == 8 &&
                   DC_ERROR_UNSUPPORTED == 9,
               "dc_status values are pinned");
_Static_assert(DC_PARAM_FLOAT == 1 && DC_PARAM_INT == 2 && DC_PARAM_COLOR == 3 && DC_PARAM_VECTOR == 4 &&
                   DC_PARAM_POINT == 5 && DC_PARAM_STRING == 6,
               "dc_param_type values are pinned");
_Static_assert(DC_LOG_DEBUG == 0 && DC_LOG_INFO == 1 && DC_LOG_WARNING == 2 && DC_LOG_ERROR == 3,
               "dc_log_level values are pinned");
_Static_assert(DC_PARAM_HAS_MIN == 1u && DC_PARAM_HAS_MAX == 2u && DC_SHADER_THREAD_UNSAFE == 1u,
               "flag bits are pinned");
_Static_assert(DC_JITTER_PER_STEP == 0 && DC_JITTER_PER_RAY == 1 && DC_JITTER_MIDPOINT == 2,
               "dc_jitter values are pinned");
_Static_assert(DC_ESTIMATOR_DECOUPLED == 0 && DC_ESTIMATOR_BRUTE_FORCE == 1 && DC_ESTIMATOR_REFERENCE == 2,
               "dc_estimator values are pinned");
_Static_assert(DC_PHASE_ISOTROPIC == 0 && DC_PHASE_HG == 1 && DC_PHASE_DOUBLE_HG == 2 && DC_PHASE_RAYLEIGH == 3 &&
                   DC_PHASE_DRAINE == 4 && DC_PHASE_FOURNIER_FORAND == 5 && DC_PHASE_MIE == 6 &&
                   DC_PHASE_MIE_HAZY == 7 && DC_PHASE_MIE_MURKY == 8,
               "dc_phase_type values are pinned");
_Static_assert(DC_RAY_CAMERA == 0 && DC_RAY_INDIRECT == 1 && DC_VISIBLE_CAMERA == 1 && DC_VISIBLE_SHADOW == 2 &&
                   DC_VISIBLE_INDIRECT == 4 && DC_DISTANCE_SCATTER == 0 && DC_DISTANCE_EQUIANGULAR == 1 &&
                   DC_LIGHT_DELTA == 1 && DC_SAMPLE_DISTANCE == 0 && DC_SAMPLE_LIGHT == 1 &&
                   DC_SAMPLE_TECHNIQUE == 4 && DC_SAMPLE_PHASE == 5 && DC_SAMPLE_ROULETTE == 8,
               "0.2 enum values are pinned");
_Static_assert(DC_ABI_VERSION == ((DC_ABI_VERSION_MAJOR << 16) | DC_ABI_VERSION_MINOR), "DC_ABI_VERSION");
_Static_assert(DC_ABI_VERSION_MAJOR == 1, "this layout is ABI 1");
_Static_assert(DC_ABI_MAJOR(0x00020003u) == 2 && DC_ABI_MINOR(0x00020003u) == 3, "DC_ABI_MAJOR/MINOR");
_Static_assert(DC_BATCH_ALIGN == 32, "batch alignment");
_Static_assert(DC_VERSION_NUMBER == DC_VERSION_MAJOR * 10000 + DC_VERSION_MINOR * 100 + DC_VERSION_PATCH,
               "DC_VERSION_NUMBER");
_Static_assert(sizeof(dc_status) == 4 && sizeof(dc_param_type) == 4, "enums crossing the ABI are 32-bit");

/* Every field of ABI 1.0 at its LP64 offset. Fields may only be appended, so
 * these hold for every 1.x; the sizes hold for 1.0 exactly. */
#if UINTPTR_MAX == 0xffffffffffffffffu
#define AT(T, field, off) _Static_assert(offsetof(T, field) == (off), #T "." #field " at " #off)
AT(dc_host, host_data, 8); AT(dc_host, log, 16); AT(dc_host, resolve_path, 24);
AT(dc_param_value, f, 0); AT(dc_param_value, i, 12); AT(dc_param_value, s, 16);
AT(dc_param_desc, name, 8); AT(dc_param_desc, type, 16); AT(dc_param_desc, array_length, 20);
AT(dc_param_desc, default_value, 24); AT(dc_param_desc, flags, 48); AT(dc_param_desc, min, 56);
AT(dc_param_desc, max, 64); AT(dc_param_desc, help, 72); AT(dc_param_desc, label, 80);
AT(dc_param_desc, widget, 88); AT(dc_param_desc, page, 96);
AT(dc_init_args, host, 8); AT(dc_init_args, shader, 16); AT(dc_init_args, values, 24);
AT(dc_init_args, volume_name, 32); AT(dc_init_args, instance, 40);
AT(dc_bounds_args, instance, 8); AT(dc_bounds_args, lower, 16); AT(dc_bounds_args, upper, 24);
AT(dc_interval_args, instance, 8); AT(dc_interval_args, org, 16); AT(dc_interval_args, dir, 24);
AT(dc_interval_args, t0, 32); AT(dc_interval_args, t1, 36);
AT(dc_closure_soa, sigma_s, 0); AT(dc_closure_soa, sigma_a, 24); AT(dc_closure_soa, emission, 48);
AT(dc_closure_soa, g, 72);
AT(dc_eval_args, instance, 8); AT(dc_eval_args, count, 16); AT(dc_eval_args, px, 24);
AT(dc_eval_args, py, 32); AT(dc_eval_args, pz, 40); AT(dc_eval_args, t, 48); AT(dc_eval_args, dir, 56);
AT(dc_eval_args, time, 64); AT(dc_eval_args, out, 72);
AT(dc_shader_desc, name, 8); AT(dc_shader_desc, help, 16); AT(dc_shader_desc, flags, 24);
AT(dc_shader_desc, params, 32); AT(dc_shader_desc, param_count, 40); AT(dc_shader_desc, init, 48);
AT(dc_shader_desc, release, 56); AT(dc_shader_desc, bounds, 64); AT(dc_shader_desc, samples, 72);
AT(dc_shader_desc, eval, 80); AT(dc_shader_desc, majorant, 88);
AT(dc_plugin_desc, name, 8); AT(dc_plugin_desc, version, 16); AT(dc_plugin_desc, shaders, 24);
AT(dc_plugin_desc, shader_count, 32);
/* The host API's plain structs (library ABI, soname major). */
AT(dc_context_desc, allocator, 8); AT(dc_context_desc, error_fn, 16); AT(dc_context_desc, error_user, 24);
AT(dc_context_desc, plugin_path, 32);
AT(dc_march_options, step_rate, 4); AT(dc_march_options, jitter, 8); AT(dc_march_options, rr_threshold, 12);
AT(dc_march_options, max_steps, 16);
AT(dc_estimate_options, estimator, 4); AT(dc_estimate_options, march, 8); AT(dc_estimate_options, shadow, 28);
AT(dc_estimate_options, light_samples, 48); AT(dc_estimate_options, light, 56);
AT(dc_estimate_options, light_user, 64);
AT(dc_estimate_options, guide_points, 72); AT(dc_estimate_options, guide_step_rate, 76);
AT(dc_ray, org, 0); AT(dc_ray, dir, 12); AT(dc_ray, tmin, 24); AT(dc_ray, tmax, 28); AT(dc_ray, time, 32);
AT(dc_ray, seed, 40);
AT(dc_segment, t0, 0); AT(dc_segment, t1, 4); AT(dc_segment, sigma_s, 8); AT(dc_segment, sigma_a, 20);
AT(dc_segment, emission, 32); AT(dc_segment, g, 44); AT(dc_segment, tau0, 48);
AT(dc_distance_sample, t, 0); AT(dc_distance_sample, pdf, 4); AT(dc_distance_sample, weight, 8);
AT(dc_distance_sample, transmittance, 20); AT(dc_distance_sample, sigma_s, 32);
AT(dc_distance_sample, sigma_a, 44); AT(dc_distance_sample, emission, 56); AT(dc_distance_sample, g, 68);
AT(dc_distance_sample, segment, 72);
AT(dc_light_sample, dir, 0); AT(dc_light_sample, distance, 12); AT(dc_light_sample, radiance, 16);
AT(dc_estimate_result, radiance, 0); AT(dc_estimate_result, transmittance, 12);
AT(dc_stats, rays, 0); AT(dc_stats, steps, 8); AT(dc_stats, shader_points, 16); AT(dc_stats, shadow_rays, 24);
AT(dc_stats, shadow_points, 32); AT(dc_stats, sanitized, 40);
/* Since ABI 1.1 (library 0.2), appended. */
AT(dc_shader_desc, phase, 96); AT(dc_shader_desc, spans, 104);
AT(dc_span, t0, 0); AT(dc_span, t1, 4); AT(dc_span, samples, 8); AT(dc_span, majorant, 12);
AT(dc_spans_args, instance, 8); AT(dc_spans_args, org, 16); AT(dc_spans_args, dir, 24); AT(dc_spans_args, t0, 32);
AT(dc_spans_args, t1, 36); AT(dc_spans_args, capacity, 40); AT(dc_spans_args, count, 48); AT(dc_spans_args, spans, 56);
AT(dc_phase_lobe, type, 0); AT(dc_phase_lobe, weight, 4); AT(dc_phase_lobe, param, 16);
AT(dc_phase_args, instance, 8); AT(dc_phase_args, capacity, 16); AT(dc_phase_args, count, 24);
AT(dc_phase_args, lobes, 32);
AT(dc_estimate_options, ray_type, 80); AT(dc_estimate_options, light_sample, 88);
AT(dc_estimate_options, light_pdf, 96); AT(dc_estimate_options, distance_sampling, 104);
AT(dc_estimate_options, max_points, 112); AT(dc_estimate_options, sampler, 120);
AT(dc_estimate_options, sampler_user, 128);
AT(dc_aovs, light_groups, 4); AT(dc_aovs, emission, 8); AT(dc_aovs, direct, 20); AT(dc_aovs, group, 32);
AT(dc_aovs, depth_mean, 128); AT(dc_aovs, depth_first, 132);
AT(dc_counters, struct_size, 0); AT(dc_counters, stats, 8); AT(dc_counters, capped, 56);
AT(dc_light_query, struct_size, 0); AT(dc_light_query, flags, 4); AT(dc_light_query, dir, 8);
AT(dc_light_query, distance, 20); AT(dc_light_query, radiance, 24); AT(dc_light_query, pdf, 36);
AT(dc_light_query, group, 40);
AT(dc_context_desc, host, 48); AT(dc_context_desc, cancel, 56);
AT(dc_phase, count, 0); AT(dc_phase, lobes, 4);
/* Library 0.3: what grew, at its end only. */
AT(dc_march_options, ray_type, 20); AT(dc_march_options, transmittance, 24);
AT(dc_estimate_options, shadow_transmittance, 136); AT(dc_estimate_options, lights, 144);
AT(dc_aovs, indirect, 136);
/* ABI 1.2: the host's task system, at the end of dc_host; the level of
 * detail at the end of the per-ray argument structs (library 0.3: of the
 * march and estimate options, and the path's table). */
AT(dc_host, parallel_for, 32); AT(dc_host, workers, 40);
AT(dc_interval_args, lod, 40); AT(dc_spans_args, lod, 64); AT(dc_eval_args, lod, 152);
AT(dc_march_options, lod, 28); AT(dc_estimate_options, lod, 152);
#undef AT
/* The 1.0 layouts end where they always did (the host accepts a struct this
 * large from a 1.0 plugin or host), and the structs that are frozen keep
 * their size. */
#define END(T, field) (offsetof(T, field) + sizeof(((T *)0)->field))
_Static_assert(END(dc_host, resolve_path) == 32 && END(dc_param_desc, page) == 104 &&
                   END(dc_init_args, instance) == 48 && END(dc_bounds_args, upper) == 32 &&
                   END(dc_interval_args, t1) == 40 && END(dc_eval_args, out) == 152 &&
                   END(dc_shader_desc, majorant) == 96 && END(dc_plugin_desc, shader_count) == 36 &&
                   END(dc_context_desc, flags) == 44 && END(dc_march_options, max_steps) == 20 &&
                   END(dc_estimate_options, guide_step_rate) == 80,
               "the ABI 1.0 / library 0.1 layouts");
#undef END
_Static_assert(sizeof(dc_param_desc) == 104 && sizeof(dc_closure_soa) == 80 && sizeof(dc_march_settings) == 20 &&
                   sizeof(dc_param_value) == 24 && sizeof(dc_ray) == 48 && sizeof(dc_segment) == 60 &&
                   sizeof(dc_distance_sample) == 76 && sizeof(dc_light_sample) == 28 &&
                   sizeof(dc_estimate_result) == 24 && sizeof(dc_stats) == 48 && sizeof(dc_phase_lobe) == 28,
               "frozen structs keep their size");
#if DC_ABI_VERSION_MINOR >= 1
_Static_assert(sizeof(dc_shader_desc) == 112 && sizeof(dc_phase_args) == 40 &&
                   offsetof(dc_estimate_options, sampler_user) + sizeof(void *) == 136 &&
                   offsetof(dc_aovs, depth_first) + sizeof(float) == 136 && sizeof(dc_counters) == 64 &&
                   sizeof(dc_phase) == 228 && sizeof(dc_light_query) == 44 && sizeof(dc_context_desc) == 64 &&
                   sizeof(dc_span) == 16 && offsetof(dc_spans_args, spans) + sizeof(void *) == 64,
               "ABI 1.1 / library 0.2 layouts");
#endif
_Static_assert(sizeof(dc_march_options) == 32 && sizeof(dc_estimate_options) == 160 && sizeof(dc_aovs) == 148,
               "library 0.3 struct sizes");
#if DC_ABI_VERSION_MINOR >= 2
_Static_assert(sizeof(dc_interval_args) == 48 && sizeof(dc_spans_args) == 72 && sizeof(dc_eval_args) == 160,
               "ABI 1.2: the level of detail at the end of the per-ray argument structs");
#endif
_Static_assert(sizeof(dc_host) == 48 && sizeof(dc_ray_batch) == 112 && sizeof(dc_batch_out) == 200,
               "ABI 1.2 / library 0.3 batch struct sizes");
#endif

/*==== Versions and defaults ================================================*/

static void test_library_matches_header(void **state)
{
    (void)state;
    assert_int_equal(dc_version_number(), DC_VERSION_NUMBER);
    assert_string_equal(dc_version_string(), DC_VERSION_STRING);
    char expect[32];
    snprintf(expect, sizeof expect, "%d.%d.%d", DC_VERSION_MAJOR, DC_VERSION_MINOR, DC_VERSION_PATCH);
    assert_string_equal(DC_VERSION_STRING, expect);
}

static void test_option_defaults(void **state)
{
    (void)state;
    dc_march_options m;
    memset(&m, 0xab, sizeof m);
    dc_march_options_init(&m);
    assert_int_equal(m.struct_size, sizeof m);
    assert_true(m.step_rate == 1.0f);
    assert_int_equal(m.jitter, DC_JITTER_PER_STEP);
    assert_true(m.rr_threshold == 1e-3f);
    assert_int_equal(m.max_steps, 1u << 20);

    dc_estimate_options e;
    memset(&e, 0xab, sizeof e);
    dc_estimate_options_init(&e);
    assert_int_equal(e.struct_size, sizeof e);
    assert_int_equal(e.estimator, DC_ESTIMATOR_DECOUPLED);
    assert_int_equal(e.light_samples, 1);
    assert_null(e.light);
    assert_null(e.light_user);
    assert_int_equal(e.guide_points, 0);
    assert_true(e.guide_step_rate == 0.25f);
    /* The embedded settings are the first fields of dc_march_options. */
    dc_march_settings s;
    memcpy(&s, &m, sizeof s);
    s.struct_size = (uint32_t)sizeof s;
    assert_memory_equal(&e.march, &s, sizeof s);
    assert_memory_equal(&e.shadow, &s, sizeof s);
    assert_int_equal(m.ray_type, DC_RAY_CAMERA);
    assert_int_equal(m.transmittance, DC_TRANSMITTANCE_MARCH);
    assert_int_equal(e.shadow_transmittance, DC_TRANSMITTANCE_MARCH);
    assert_null(e.lights);

    dc_context_desc d;
    memset(&d, 0xab, sizeof d);
    dc_context_desc_init(&d);
    assert_int_equal(d.struct_size, sizeof d);
    assert_null(d.allocator);
    assert_null(d.error_fn);
    assert_null(d.error_user);
    assert_null(d.plugin_path);
}

/* The built-in shader carries the ABI header and its documented parameters. */
static void test_builtin_homogeneous_descriptor(void **state)
{
    (void)state;
    dc_context *ctx = NULL;
    assert_int_equal(dc_context_create(NULL, &ctx), DC_OK);
    const dc_shader_desc *sh = dc_context_find_shader(ctx, "homogeneous");
    assert_non_null(sh);
    assert_int_equal(DC_ABI_MAJOR(sh->abi_version), DC_ABI_VERSION_MAJOR);
    assert_int_equal(sh->struct_size, sizeof *sh);
    assert_non_null(sh->majorant); /* homogeneous supports the reference estimator */
    const struct {
        const char *name;
        dc_param_type type;
    } want[] = {{"sigma_s", DC_PARAM_COLOR}, {"sigma_a", DC_PARAM_COLOR}, {"emission", DC_PARAM_COLOR},
                {"g", DC_PARAM_FLOAT},       {"lower", DC_PARAM_POINT},   {"upper", DC_PARAM_POINT}};
    /* The six of 1.0 first, then the phase lobe's seven (since ABI 1.1). */
    assert_int_equal(sh->param_count, 13);
    for (uint32_t i = 0; i < 6; ++i) {
        const dc_param_desc *p = &sh->params[i];
        assert_int_equal(DC_ABI_MAJOR(p->abi_version), DC_ABI_VERSION_MAJOR);
        assert_int_equal(p->struct_size, sizeof *p);
        assert_string_equal(p->name, want[i].name);
        assert_int_equal(p->type, want[i].type);
        if (p->type == DC_PARAM_COLOR) assert_true(p->flags & DC_PARAM_HAS_MIN);
    }
    const dc_param_desc *g = &sh->params[3];
    assert_int_equal(g->flags, DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX);
    assert_true(g->min == -0.99 && g->max == 0.99);
    assert_string_equal(sh->params[6].name, "phase");
    assert_int_equal(sh->params[6].type, DC_PARAM_STRING);
    assert_string_equal(sh->params[6].default_value.s, "hg");
    assert_non_null(sh->phase);
    dc_context_destroy(ctx);
}

/*==== Version negotiation at registration ==================================*/

/* A probe shader that records what the host passes it. */
typedef struct probe_log {
    int init_calls, bounds_calls, samples_calls, eval_calls, release_calls;
    int bad_header, misaligned, not_zeroed, bad_host, bad_count;
    double object_length; /* (t1 - t0) |dir| of the last samples() call */
    float density_seen;
} probe_log;
static probe_log probe;

static const dc_param_desc probe_params[1] = {
    {DC_ABI_HEADER(dc_param_desc), "density", DC_PARAM_FLOAT, 0, {{0.5f, 0, 0}, 0, NULL}, 0, 0.0, 0.0, NULL,
     NULL, NULL, NULL},
};

#define CHECK_HEADER(args, T) \
    probe.bad_header += (args)->abi_version != DC_ABI_VERSION || (args)->struct_size != sizeof(T)

static dc_status probe_init(const dc_init_args *args)
{
    probe.init_calls++;
    CHECK_HEADER(args, dc_init_args);
    const dc_host *h = args->host;
    probe.bad_host += !h || h->abi_version != DC_ABI_VERSION || h->struct_size != sizeof *h || !h->log ||
                      !h->resolve_path;
    probe.bad_host += !args->volume_name || strcmp(args->volume_name, "probe volume") != 0;
    probe.density_seen = *(const float *)args->values[0];
    *args->instance = &probe;
    return DC_OK;
}

static void probe_release(void *instance)
{
    if (instance == &probe) probe.release_calls++;
}

static dc_status probe_bounds(const dc_bounds_args *args)
{
    probe.bounds_calls++;
    CHECK_HEADER(args, dc_bounds_args);
    for (int k = 0; k < 3; ++k) args->lower[k] = -1.0f, args->upper[k] = 1.0f;
    return DC_OK;
}

static uint32_t probe_samples(const dc_interval_args *args)
{
    probe.samples_calls++;
    CHECK_HEADER(args, dc_interval_args);
    const float *d = args->dir;
    probe.object_length = (args->t1 - args->t0) * sqrt((double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2]);
    return 300; /* more than one batch */
}

static int aligned(const void *p) { return ((uintptr_t)p % DC_BATCH_ALIGN) == 0; }

static void probe_eval(const dc_eval_args *args)
{
    probe.eval_calls++;
    CHECK_HEADER(args, dc_eval_args);
    probe.bad_count += args->count < 1;
    const dc_closure_soa *o = &args->out;
    probe.misaligned += !aligned(args->px) + !aligned(args->py) + !aligned(args->pz) + !aligned(args->t) + !aligned(o->g);
    for (int c = 0; c < 3; ++c)
        probe.misaligned += !aligned(o->sigma_s[c]) + !aligned(o->sigma_a[c]) + !aligned(o->emission[c]);
    for (uint32_t i = 0; i < args->count; ++i) {
        for (int c = 0; c < 3; ++c)
            probe.not_zeroed += o->sigma_s[c][i] != 0.0f || o->sigma_a[c][i] != 0.0f || o->emission[c][i] != 0.0f;
        probe.not_zeroed += o->g[i] != 0.0f;
        for (int c = 0; c < 3; ++c) o->sigma_s[c][i] = 0.1f;
    }
}

static const dc_shader_desc probe_shader = {
    DC_ABI_HEADER(dc_shader_desc), "abi_probe", NULL, 0u, probe_params, 1, probe_init, probe_release,
    probe_bounds, probe_samples, probe_eval, NULL, NULL, NULL};
static const dc_shader_desc *const probe_shaders[] = {&probe_shader};

/* A table as a plugin of ABI `abi` would fill it. */
static dc_plugin_desc table_with(uint32_t abi, uint32_t size)
{
    dc_plugin_desc d = {abi, size, "abi_test_plugin", "1.0.0", probe_shaders, 1};
    return d;
}

static void test_abi_major_must_match(void **state)
{
    (void)state;
    dct_error_log log;
    dc_context *ctx = dct_context_new(&log);
    dc_plugin_desc future = table_with((DC_ABI_VERSION_MAJOR + 1u) << 16, sizeof(dc_plugin_desc));
    log.calls = 0;
    assert_int_equal(dc_context_register_plugin(ctx, &future, NULL), DC_ERROR_PLUGIN_ABI);
    assert_int_equal(log.calls, 1);
    assert_non_null(strstr(log.message, "abi_test_plugin"));
    assert_non_null(strstr(log.message, "2.0"));
    assert_null(dc_context_find_shader(ctx, "abi_probe")); /* nothing registered */

    dc_plugin_desc tiny = table_with(DC_ABI_VERSION, 8);
    assert_int_equal(dc_context_register_plugin(ctx, &tiny, NULL), DC_ERROR_PLUGIN_ABI);
    assert_non_null(strstr(dc_context_last_error_message(ctx), "struct_size"));
    assert_null(dc_context_find_shader(ctx, "abi_probe"));

    /* A shader descriptor of another major inside a current table. */
    dc_shader_desc old_shader = probe_shader;
    old_shader.abi_version = 0;
    const dc_shader_desc *const old_list[] = {&old_shader};
    dc_plugin_desc mixed = table_with(DC_ABI_VERSION, sizeof(dc_plugin_desc));
    mixed.shaders = old_list;
    assert_int_equal(dc_context_register_plugin(ctx, &mixed, NULL), DC_ERROR_PLUGIN_ABI);
    assert_non_null(strstr(dc_context_last_error_message(ctx), "abi_probe"));
    assert_null(dc_context_find_shader(ctx, "abi_probe"));

    /* A later minor of the same major is accepted. */
    dc_plugin_desc newer = table_with((DC_ABI_VERSION_MAJOR << 16) | 7u, sizeof(dc_plugin_desc));
    dc_plugin *pl = NULL;
    assert_int_equal(dc_context_register_plugin(ctx, &newer, &pl), DC_OK);
    assert_non_null(pl);
    /* The host hands back its own copy in its own layout. */
    const dc_plugin_desc *got = dc_plugin_desc_get(pl);
    assert_non_null(got);
    assert_int_equal(got->struct_size, sizeof *got);
    assert_string_equal(got->name, "abi_test_plugin");
    assert_int_equal(got->shader_count, 1);
    assert_string_equal(dc_plugin_path(pl), "");
    const dc_shader_desc *found = dc_context_find_shader(ctx, "abi_probe");
    assert_ptr_equal(found, got->shaders[0]);
    assert_ptr_equal(found->eval, probe_shader.eval);
    assert_string_equal(found->params[0].name, "density");
    /* Its shader names are now taken. */
    dc_plugin_desc again = table_with(DC_ABI_VERSION, sizeof(dc_plugin_desc));
    assert_int_equal(dc_context_register_plugin(ctx, &again, NULL), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_context_last_error_message(ctx), "abi_probe"));
    dc_context_destroy(ctx);
}

/* A shader without a mandatory callback is refused by name. */
static void test_malformed_shader_refused(void **state)
{
    (void)state;
    dc_context *ctx = dct_context_new(NULL);
    dc_shader_desc no_eval = probe_shader;
    no_eval.eval = NULL;
    const dc_shader_desc *const list[] = {&no_eval};
    dc_plugin_desc d = table_with(DC_ABI_VERSION, sizeof d);
    d.shaders = list;
    assert_int_equal(dc_context_register_plugin(ctx, &d, NULL), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_context_last_error_message(ctx), "eval"));
    assert_null(dc_context_find_shader(ctx, "abi_probe"));
    assert_int_equal(dc_context_register_plugin(ctx, NULL, NULL), DC_ERROR_INVALID_ARGUMENT);
    dc_context_destroy(ctx);
}

/* What the host hands a shader: versioned args, its host table, the
 * parameter values, object-space intervals, aligned and zero-filled batches. */
static void test_host_side_of_the_abi(void **state)
{
    (void)state;
    memset(&probe, 0, sizeof probe);
    dc_context *ctx = dct_context_new(NULL);
    dc_plugin_desc d = table_with(DC_ABI_VERSION, sizeof d);
    assert_int_equal(dc_context_register_plugin(ctx, &d, NULL), DC_OK);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(ctx, "abi_probe", &vol), DC_OK);
    assert_int_equal(dc_volume_set_name(vol, "probe volume"), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density", 0.25f), DC_OK);
    const float scale2[16] = {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 1};
    assert_int_equal(dc_volume_set_transform(vol, scale2), DC_OK);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    assert_int_equal(probe.init_calls, 1);
    assert_true(probe.density_seen == 0.25f);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_ray ray = dct_ray(-5.0f, 0.3f, 0.1f, 1.0f, 0.0f, 0.0f, 0.0f, 20.0f, 3);
    assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
    float T[3];
    assert_int_equal(dc_transmittance(ctx, &ray, NULL, seg, T), DC_OK);
    assert_true(probe.bounds_calls >= 1 && probe.samples_calls >= 1 && probe.eval_calls >= 2);
    assert_int_equal(probe.bad_header, 0);
    assert_int_equal(probe.bad_host, 0);
    assert_int_equal(probe.bad_count, 0);
    assert_int_equal(probe.misaligned, 0);
    assert_int_equal(probe.not_zeroed, 0);
    /* The world box is [-2, 2]^3, crossed over 4 world units = 2 object units. */
    DCT_ASSERT_CLOSE(probe.object_length, 2.0, 1e-5, 0.0);
    DCT_ASSERT_CLOSE(T[0], exp(-0.1 * 4.0), 1e-4, 0.0);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
    assert_int_equal(probe.release_calls, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_library_matches_header),
        cmocka_unit_test(test_option_defaults),
        cmocka_unit_test(test_builtin_homogeneous_descriptor),
        cmocka_unit_test(test_abi_major_must_match),
        cmocka_unit_test(test_malformed_shader_refused),
        cmocka_unit_test(test_host_side_of_the_abi),
    };
    return cmocka_run_group_tests_name("abi_layout", tests, NULL, NULL);
}
