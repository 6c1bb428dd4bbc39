/*
 * test_errors.c - every bad call returns its documented status, and the
 * message, kept for dc_context_last_error_message() or
 * dc_segments_last_error_message() and handed once to the error callback,
 * names the culprit. Also: dc_status_string() for every code, and shader
 * output that is NaN, Inf or negative is clamped to zero and counted.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "test_shaders.h"
#include "test_support.h"

/*==== Checking one failure =================================================*/

/* The failure's status, one callback with the same status and message, and
 * every culprit string (NULL-terminated list) in that message. */
static void check_failure(dct_error_log *log, const char *kept, dc_status got, dc_status want,
                          const char *const *culprits, const char *call, const char *file, int line)
{
    if (got != want) {
        print_error("%s returned %s, expected %s (message: %s)\n", call, dc_status_string(got),
                    dc_status_string(want), kept);
        _fail(file, line);
    }
    if (log->calls != 1 || log->status != want || strcmp(log->message, kept) != 0) {
        print_error("%s: the error callback got %d call(s), last %s \"%s\"; kept message \"%s\"\n", call,
                    log->calls, dc_status_string(log->status), log->message, kept);
        _fail(file, line);
    }
    for (; *culprits; ++culprits) {
        if (!strstr(kept, *culprits)) {
            print_error("%s: message \"%s\" does not name \"%s\"\n", call, kept, *culprits);
            _fail(file, line);
        }
    }
    log->calls = 0;
}

/* A build-time call on ctx that must fail with status naming the culprits. */
#define EXPECT_CTX_FAIL(ctx, log, call, status, ...)                                               \
    do {                                                                                           \
        (log)->calls = 0;                                                                          \
        dc_status st_ = (call);                                                                    \
        const char *const culprits_[] = {__VA_ARGS__, NULL};                                       \
        check_failure((log), dc_context_last_error_message(ctx), st_, (status), culprits_, #call, \
                      __FILE__, __LINE__);                                                         \
    } while (0)

/* A per-ray call on seg. */
#define EXPECT_SEG_FAIL(seg, log, call, status, ...)                                                \
    do {                                                                                            \
        (log)->calls = 0;                                                                           \
        dc_status st_ = (call);                                                                     \
        const char *const culprits_[] = {__VA_ARGS__, NULL};                                        \
        check_failure((log), dc_segments_last_error_message(seg), st_, (status), culprits_, #call, \
                      __FILE__, __LINE__);                                                          \
    } while (0)

/* A context with one homogeneous volume named "smoke" (not committed). */
typedef struct fixture {
    dct_error_log log;
    dc_context *ctx;
    dc_volume *vol;
    dc_segments *seg;
} fixture;

static int fixture_setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    if (!f) return -1;
    unsetenv("DC_PLUGIN_PATH"); /* unknown names must stay unknown */
    f->ctx = dct_context_new(&f->log);
    if (dc_volume_create(f->ctx, "homogeneous", &f->vol) != DC_OK) return -1;
    if (dc_volume_set_name(f->vol, "smoke") != DC_OK) return -1;
    if (dc_segments_create(f->ctx, &f->seg) != DC_OK) return -1;
    *state = f;
    return 0;
}

static int fixture_teardown(void **state)
{
    fixture *f = (fixture *)*state;
    dc_segments_destroy(f->seg);
    dc_context_destroy(f->ctx);
    free(f);
    return 0;
}

static void commit(fixture *f)
{
    if (dc_context_commit(f->ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(f->ctx));
    f->log.calls = 0;
}

static dc_ray good_ray(void) { return dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 1); }

/*==== Status strings =======================================================*/

static void test_status_strings(void **state)
{
    (void)state;
    const struct {
        dc_status status;
        int value;
        const char *name;
    } codes[] = {
        {DC_OK, 0, "DC_OK"},
        {DC_ERROR_UNKNOWN, 1, "DC_ERROR_UNKNOWN"},
        {DC_ERROR_INVALID_ARGUMENT, 2, "DC_ERROR_INVALID_ARGUMENT"},
        {DC_ERROR_INVALID_OPERATION, 3, "DC_ERROR_INVALID_OPERATION"},
        {DC_ERROR_OUT_OF_MEMORY, 4, "DC_ERROR_OUT_OF_MEMORY"},
        {DC_ERROR_IO, 5, "DC_ERROR_IO"},
        {DC_ERROR_PLUGIN_ABI, 6, "DC_ERROR_PLUGIN_ABI"},
        {DC_ERROR_PLUGIN_FAILED, 7, "DC_ERROR_PLUGIN_FAILED"},
        {DC_ERROR_CANCELLED, 8, "DC_ERROR_CANCELLED"},
        {DC_ERROR_UNSUPPORTED, 9, "DC_ERROR_UNSUPPORTED"},
    };
    for (size_t i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
        assert_int_equal((int)codes[i].status, codes[i].value);
        assert_string_equal(dc_status_string(codes[i].status), codes[i].name);
    }
    assert_string_equal(dc_status_string((dc_status)10), "DC_ERROR_UNKNOWN");
    assert_string_equal(dc_status_string((dc_status)42), "DC_ERROR_UNKNOWN");
    assert_string_equal(dc_status_string((dc_status)-1), "DC_ERROR_UNKNOWN");
}

/*==== Context creation =====================================================*/

/* With no context to keep it, a create failure's message goes to
 * desc->error_fn. */
static void test_context_create_errors(void **state)
{
    (void)state;
    dct_error_log log;
    memset(&log, 0, sizeof log);
    dc_context_desc desc;
    dc_context_desc_init(&desc);
    desc.error_fn = dct_error_capture;
    desc.error_user = &log;
    assert_int_equal(dc_context_create(&desc, NULL), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(log.calls, 1);
    assert_int_equal(log.status, DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(log.message, "out"));
    assert_int_equal(dc_context_create(NULL, NULL), DC_ERROR_INVALID_ARGUMENT);

    dc_allocator half = {NULL, NULL, NULL};
    desc.allocator = &half;
    dc_context *ctx = (dc_context *)&desc; /* must be reset to NULL */
    log.calls = 0;
    assert_int_equal(dc_context_create(&desc, &ctx), DC_ERROR_INVALID_ARGUMENT);
    assert_null(ctx);
    assert_int_equal(log.calls, 1);
    assert_non_null(strstr(log.message, "alloc"));

    /* A struct_size the library cannot trust: refused, its callback unused. */
    dc_context_desc_init(&desc);
    desc.error_fn = dct_error_capture;
    desc.error_user = &log;
    desc.struct_size = 2;
    ctx = (dc_context *)&desc;
    log.calls = 0;
    assert_int_equal(dc_context_create(&desc, &ctx), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(log.calls, 0);
    desc.struct_size = (uint32_t)sizeof desc + 64;
    assert_int_equal(dc_context_create(&desc, &ctx), DC_ERROR_INVALID_ARGUMENT);

    /* A fresh context has no message yet. */
    assert_int_equal(dc_context_create(NULL, &ctx), DC_OK);
    assert_string_equal(dc_context_last_error_message(ctx), "");
    dc_context_destroy(ctx);
    dc_context_destroy(NULL); /* a no-op */
}

/*==== Volumes and parameters ===============================================*/

static void test_unknown_shader(void **state)
{
    fixture *f = (fixture *)*state;
    dc_volume *vol = (dc_volume *)f; /* must be reset to NULL */
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_create(f->ctx, "no_such_shader", &vol),
                    DC_ERROR_INVALID_ARGUMENT, "no_such_shader");
    assert_null(vol);
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_create(f->ctx, NULL, &vol), DC_ERROR_INVALID_ARGUMENT,
                    "shader_name");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_create(f->ctx, "homogeneous", NULL),
                    DC_ERROR_INVALID_ARGUMENT, "out");
    assert_null(dc_context_find_shader(f->ctx, "no_such_shader"));
    assert_non_null(dc_context_find_shader(f->ctx, "homogeneous"));
}

static void test_unknown_parameter(void **state)
{
    fixture *f = (fixture *)*state;
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "sigma_z", 1.0f), DC_ERROR_INVALID_ARGUMENT,
                    "sigma_z", "homogeneous", "smoke");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, NULL, 1.0f), DC_ERROR_INVALID_ARGUMENT,
                    "name");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_param(f->vol, "g", DC_PARAM_FLOAT, NULL, 1),
                    DC_ERROR_INVALID_ARGUMENT, "data");
}

static void test_wrong_parameter_type_or_count(void **state)
{
    fixture *f = (fixture *)*state;
    const float rgb[6] = {1, 1, 1, 1, 1, 1};
    /* sigma_s is a colour, g a float, lower a point. */
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "sigma_s", 1.0f), DC_ERROR_INVALID_ARGUMENT,
                    "sigma_s", "smoke");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_color(f->vol, "g", rgb), DC_ERROR_INVALID_ARGUMENT,
                    "'g'");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_int(f->vol, "g", 0), DC_ERROR_INVALID_ARGUMENT, "'g'");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_string(f->vol, "g", "0.5"), DC_ERROR_INVALID_ARGUMENT,
                    "'g'");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_color(f->vol, "lower", rgb), DC_ERROR_INVALID_ARGUMENT,
                    "lower");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_param(f->vol, "sigma_s", DC_PARAM_COLOR, rgb, 2),
                    DC_ERROR_INVALID_ARGUMENT, "sigma_s");
    /* VECTOR and POINT are interchangeable for points. */
    const float corner[3] = {-1.0f, -1.0f, -1.0f};
    assert_int_equal(dc_volume_set_param(f->vol, "lower", DC_PARAM_POINT, corner, 1), DC_OK);
    assert_int_equal(dc_volume_set_param(f->vol, "lower", DC_PARAM_VECTOR, corner, 1), DC_OK);
}

/* homogeneous g has min -0.99 and max 0.99; colours have min 0. */
static void test_parameter_out_of_range(void **state)
{
    fixture *f = (fixture *)*state;
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "g", 0.995f), DC_ERROR_INVALID_ARGUMENT,
                    "'g'", "0.995", "smoke");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "g", -1.5f), DC_ERROR_INVALID_ARGUMENT,
                    "'g'", "-1.5");
    const float negative[3] = {1.0f, -0.5f, 1.0f};
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_color(f->vol, "sigma_s", negative), DC_ERROR_INVALID_ARGUMENT,
                    "sigma_s", "-0.5");
    /* A refused value leaves the old one in place: the default g = 0 still
     * commits, and the declared bounds themselves are accepted. */
    dc_status st = dc_volume_set_float(f->vol, "g", 0.99f);
    if (st != DC_OK) fail_msg("g = 0.99f (the declared max) refused: %s", dc_context_last_error_message(f->ctx));
    st = dc_volume_set_float(f->vol, "g", -0.99f);
    if (st != DC_OK) fail_msg("g = -0.99f (the declared min) refused: %s", dc_context_last_error_message(f->ctx));
    assert_int_equal(dc_volume_set_float(f->vol, "g", 0.0f), DC_OK);
}

static void test_non_finite_parameter(void **state)
{
    fixture *f = (fixture *)*state;
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "g", NAN), DC_ERROR_INVALID_ARGUMENT, "'g'",
                    "nan");
    const float inf[3] = {0.0f, INFINITY, 0.0f};
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_color(f->vol, "sigma_a", inf), DC_ERROR_INVALID_ARGUMENT,
                    "sigma_a", "inf");
    const float nan_point[3] = {NAN, 0.0f, 0.0f};
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_vector(f->vol, "upper", nan_point), DC_ERROR_INVALID_ARGUMENT,
                    "upper");
}

static void test_bad_transform(void **state)
{
    fixture *f = (fixture *)*state;
    float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    m[12] = 1.0f; /* projective, not affine */
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_transform(f->vol, m), DC_ERROR_INVALID_ARGUMENT, "smoke");
    m[12] = 0.0f;
    m[5] = 0.0f; /* collapses y: singular */
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_transform(f->vol, m), DC_ERROR_INVALID_ARGUMENT, "smoke",
                    "singular");
    m[5] = 1.0f;
    m[3] = NAN;
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_transform(f->vol, m), DC_ERROR_INVALID_ARGUMENT, "smoke",
                    "finite");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_transform(f->vol, NULL), DC_ERROR_INVALID_ARGUMENT, "m");
}

/*==== Commit and the frozen context ========================================*/

/* A failed init names the volume and carries the shader's reason; the
 * context stays editable and commits once fixed. */
static void test_failed_commit_is_recoverable(void **state)
{
    fixture *f = (fixture *)*state;
    const float lo[3] = {0.0f, 0.0f, 0.0f};
    assert_int_equal(dc_volume_set_vector(f->vol, "upper", lo), DC_OK);
    assert_int_equal(dc_volume_set_vector(f->vol, "lower", lo), DC_OK);
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_context_commit(f->ctx), DC_ERROR_PLUGIN_FAILED, "smoke", "homogeneous",
                    "lower");
    assert_false(dc_context_is_committed(f->ctx));
    const float hi[3] = {1.0f, 1.0f, 1.0f};
    assert_int_equal(dc_volume_set_vector(f->vol, "upper", hi), DC_OK);
    assert_int_equal(dc_context_commit(f->ctx), DC_OK);
    assert_true(dc_context_is_committed(f->ctx));
}

static void test_edits_after_commit(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    const float rgb[3] = {1, 1, 1};
    const float m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    dc_volume *vol = NULL;
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_float(f->vol, "g", 0.5f), DC_ERROR_INVALID_OPERATION,
                    "commit", "'g'");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_color(f->vol, "sigma_s", rgb), DC_ERROR_INVALID_OPERATION,
                    "commit", "sigma_s");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_create(f->ctx, "homogeneous", &vol), DC_ERROR_INVALID_OPERATION,
                    "commit");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_transform(f->vol, m), DC_ERROR_INVALID_OPERATION, "commit",
                    "smoke");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_volume_set_name(f->vol, "fog"), DC_ERROR_INVALID_OPERATION, "commit");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_context_register_plugin(f->ctx, &dct_test_plugin, NULL),
                    DC_ERROR_INVALID_OPERATION, "commit");
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_context_commit(f->ctx), DC_ERROR_INVALID_OPERATION, "commit");
    /* Nothing changed: the volume still marches with its committed values. */
    dc_ray ray = good_ray();
    float T[3];
    assert_int_equal(dc_transmittance(f->ctx, &ray, NULL, f->seg, T), DC_OK);
    DCT_ASSERT_CLOSE(T[0], exp(-2.0), 1e-6, 0.0);
}

/* A new error callback replaces the old one; NULL silences it, but the
 * message is still kept. */
static void test_error_callback_replacement(void **state)
{
    fixture *f = (fixture *)*state;
    dct_error_log other;
    memset(&other, 0, sizeof other);
    dc_context_set_error_callback(f->ctx, dct_error_capture, &other);
    assert_int_equal(dc_volume_set_float(f->vol, "nope", 1.0f), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(other.calls, 1);
    assert_int_equal(f->log.calls, 0);
    dc_context_set_error_callback(f->ctx, NULL, NULL);
    assert_int_equal(dc_volume_set_float(f->vol, "nada", 1.0f), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(other.calls, 1);
    assert_non_null(strstr(dc_context_last_error_message(f->ctx), "nada"));
}

/*==== Per-ray calls ========================================================*/

static void test_march_before_commit(void **state)
{
    fixture *f = (fixture *)*state;
    dc_ray ray = good_ray();
    float T[3];
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    dc_estimate_result res;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_OPERATION, "commit");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_transmittance(f->ctx, &ray, NULL, f->seg, T), DC_ERROR_INVALID_OPERATION,
                    "commit");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_OPERATION,
                    "commit");
    assert_int_equal(dc_segments_count(f->seg), 0);
    float bl[3], bu[3];
    EXPECT_CTX_FAIL(f->ctx, &f->log, dc_context_bounds(f->ctx, bl, bu), DC_ERROR_INVALID_OPERATION, "commit");
}

static void test_null_arguments(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    dc_ray ray = good_ray();
    float T[3];
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    dc_estimate_result res;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, NULL, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "ray");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(NULL, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "ctx");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_transmittance(f->ctx, &ray, NULL, f->seg, NULL), DC_ERROR_INVALID_ARGUMENT,
                    "out");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, NULL, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "opt");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, NULL), DC_ERROR_INVALID_ARGUMENT,
                    "out");
    /* Without a buffer there is nowhere to keep a message: status only. */
    assert_int_equal(dc_march(f->ctx, &ray, NULL, NULL), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(dc_transmittance(f->ctx, &ray, NULL, NULL, T), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(dc_estimate(f->ctx, &ray, &eo, NULL, &res), DC_ERROR_INVALID_ARGUMENT);
    dc_segments *seg = (dc_segments *)f;
    assert_int_equal(dc_segments_create(NULL, &seg), DC_ERROR_INVALID_ARGUMENT);
    assert_null(seg);
    assert_int_equal(dc_segments_create(f->ctx, NULL), DC_ERROR_INVALID_ARGUMENT);
    dc_distance_sample ds;
    assert_int_equal(dc_segments_sample_distance(NULL, 0.5f, &ds), DC_ERROR_INVALID_ARGUMENT);
    dc_segments_destroy(NULL); /* a no-op */
}

static void test_bad_rays(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    dc_ray ray = good_ray();
    assert_int_equal(dc_march(f->ctx, &ray, NULL, f->seg), DC_OK);
    assert_int_equal(dc_segments_count(f->seg), 1);

    ray.dir[0] = 0.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "direction");
    assert_int_equal(dc_segments_count(f->seg), 0); /* an empty record after an error */
    ray.dir[0] = NAN;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "direction");
    ray.dir[0] = INFINITY;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "direction");
    ray = good_ray();
    ray.org[1] = NAN;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "origin");
    ray = good_ray();
    ray.tmin = 5.0f, ray.tmax = 4.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "tmax", "tmin");
    ray.tmin = NAN, ray.tmax = 4.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "tmin");
    ray.tmin = 0.0f, ray.tmax = NAN;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "tmax");
    /* The same checks guard the shadow march and the estimator. */
    ray = good_ray();
    ray.dir[0] = 0.0f;
    float T[3];
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_transmittance(f->ctx, &ray, NULL, f->seg, T), DC_ERROR_INVALID_ARGUMENT,
                    "direction");
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    dc_estimate_result res;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "direction");
    /* tmin == tmax is an empty but valid ray. */
    ray = good_ray();
    ray.tmin = ray.tmax = 3.0f;
    assert_int_equal(dc_march(f->ctx, &ray, NULL, f->seg), DC_OK);
}

static void test_bad_march_options(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    dc_ray ray = good_ray();
    dc_march_options o;
    const float bad_rates[] = {0.0f, -1.0f, NAN, 2e4f, INFINITY};
    for (size_t i = 0; i < sizeof bad_rates / sizeof bad_rates[0]; ++i) {
        dc_march_options_init(&o);
        o.step_rate = bad_rates[i];
        EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, &o, f->seg), DC_ERROR_INVALID_ARGUMENT, "step_rate");
        float T[3];
        EXPECT_SEG_FAIL(f->seg, &f->log, dc_transmittance(f->ctx, &ray, &o, f->seg, T), DC_ERROR_INVALID_ARGUMENT,
                        "step_rate");
    }
    dc_march_options_init(&o);
    o.step_rate = 1e4f; /* the documented maximum is allowed */
    assert_int_equal(dc_march(f->ctx, &ray, &o, f->seg), DC_OK);
    dc_march_options_init(&o);
    o.jitter = (dc_jitter)7;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, &o, f->seg), DC_ERROR_INVALID_ARGUMENT, "jitter");
    dc_march_options_init(&o);
    o.rr_threshold = 1.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, &o, f->seg), DC_ERROR_INVALID_ARGUMENT, "rr_threshold");
    o.rr_threshold = -0.1f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, &o, f->seg), DC_ERROR_INVALID_ARGUMENT, "rr_threshold");
    dc_march_options_init(&o);
    o.struct_size = 0;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(f->ctx, &ray, &o, f->seg), DC_ERROR_INVALID_ARGUMENT, "struct_size");

    /* The estimator checks both of its march options and its own. */
    dc_estimate_options eo;
    dc_estimate_result res;
    dc_estimate_options_init(&eo);
    eo.shadow.step_rate = -2.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "step_rate", "shadow");
    dc_estimate_options_init(&eo);
    eo.light_samples = 0;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "light_samples");
    eo.light_samples = 4097;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "light_samples", "4097");
    dc_estimate_options_init(&eo);
    eo.guide_points = 257;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "guide_points", "257");
    dc_estimate_options_init(&eo);
    eo.guide_step_rate = 0.0f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "guide_step_rate");
    eo.guide_step_rate = 1.5f;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "guide_step_rate", "1.5");
    eo.guide_step_rate = NAN;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "guide_step_rate");
    dc_estimate_options_init(&eo);
    eo.guide_points = 256;
    eo.guide_step_rate = 1.0f;
    assert_int_equal(dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_OK); /* the range's ends */
    dc_estimate_options_init(&eo);
    eo.estimator = (dc_estimator)9;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "estimator");
    dc_estimate_options_init(&eo);
    eo.struct_size = 8;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_INVALID_ARGUMENT,
                    "struct_size");
}

static void test_sample_distance_errors(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    dc_ray ray = good_ray();
    assert_int_equal(dc_march(f->ctx, &ray, NULL, f->seg), DC_OK);
    dc_distance_sample ds;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_segments_sample_distance(f->seg, 1.0f, &ds), DC_ERROR_INVALID_ARGUMENT, "u");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_segments_sample_distance(f->seg, -0.25f, &ds), DC_ERROR_INVALID_ARGUMENT,
                    "-0.25");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_segments_sample_distance(f->seg, NAN, &ds), DC_ERROR_INVALID_ARGUMENT, "nan");
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_segments_sample_distance(f->seg, 1.5f, &ds), DC_ERROR_INVALID_ARGUMENT, "1.5");
    assert_int_equal(dc_segments_sample_distance(f->seg, 0.99999994f, &ds), DC_OK); /* largest float below 1 */
    dc_segment sg;
    assert_int_equal(dc_segments_get(f->seg, 1, &sg), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(dc_segments_get(f->seg, 0, NULL), DC_ERROR_INVALID_ARGUMENT);
}

/* A medium that only absorbs: nothing to sample. */
static void test_nothing_scatters(void **state)
{
    fixture *f = (fixture *)*state;
    const float zero[3] = {0, 0, 0}, absorb[3] = {1, 1, 1};
    assert_int_equal(dc_volume_set_color(f->vol, "sigma_s", zero), DC_OK);
    assert_int_equal(dc_volume_set_color(f->vol, "sigma_a", absorb), DC_OK);
    commit(f);
    dc_ray ray = good_ray();
    assert_int_equal(dc_march(f->ctx, &ray, NULL, f->seg), DC_OK);
    assert_true(dc_segments_scatter_probability(f->seg) == 0.0f);
    assert_true(dc_segments_pdf(f->seg, 3.0f) == 0.0f);
    dc_distance_sample ds;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_segments_sample_distance(f->seg, 0.5f, &ds), DC_ERROR_INVALID_OPERATION,
                    "scatter");
}

/* The reference estimator needs a majorant, which test_ramp lacks. */
static void test_reference_needs_a_majorant(void **state)
{
    fixture *f = (fixture *)*state;
    dc_volume *ramp = NULL;
    assert_int_equal(dc_volume_create(f->ctx, "test_ramp", &ramp), DC_OK);
    commit(f);
    dc_ray ray = good_ray();
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.estimator = DC_ESTIMATOR_REFERENCE;
    dc_estimate_result res;
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_estimate(f->ctx, &ray, &eo, f->seg, &res), DC_ERROR_UNSUPPORTED,
                    "test_ramp");
}

/* A buffer made for one context cannot march another. */
static void test_buffer_of_another_context(void **state)
{
    fixture *f = (fixture *)*state;
    commit(f);
    dc_context *other = dct_context_new(NULL);
    dct_homogeneous(other, NULL, NULL, NULL, 0.0f, NULL, NULL);
    assert_int_equal(dc_context_commit(other), DC_OK);
    dc_ray ray = good_ray();
    EXPECT_SEG_FAIL(f->seg, &f->log, dc_march(other, &ray, NULL, f->seg), DC_ERROR_INVALID_ARGUMENT, "context");
    dc_context_destroy(other);
}

/*==== Bad shader output ====================================================*/

/* test_bad corrupts one value per point; it must arrive as zero, be counted
 * once per point, and leave every other value and every result intact. */
static void test_bad_shader_output_is_sanitized(void **state)
{
    (void)state;
    const dct_bad_mode modes[] = {DCT_BAD_NONE,           DCT_BAD_NAN_SIGMA_S1,  DCT_BAD_INF_SIGMA_A0,
                                  DCT_BAD_NEG_EMISSION2,  DCT_BAD_NEGINF_SIGMA_S2, DCT_BAD_NAN_EMISSION0,
                                  DCT_BAD_NEG_SIGMA_A1};
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; ++m) {
        dc_context *ctx = dct_context_new(NULL);
        dc_volume *vol = NULL;
        assert_int_equal(dc_volume_create(ctx, "test_bad", &vol), DC_OK);
        assert_int_equal(dc_volume_set_int(vol, "mode", (int)modes[m]), DC_OK);
        assert_int_equal(dc_volume_set_int(vol, "samples", 6), DC_OK);
        assert_int_equal(dc_context_commit(ctx), DC_OK);
        dc_segments *seg = NULL;
        assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
        dc_march_options opt;
        dc_march_options_init(&opt);
        opt.jitter = DC_JITTER_MIDPOINT;
        dc_ray ray = good_ray();
        assert_int_equal(dc_march(ctx, &ray, &opt, seg), DC_OK);

        /* The expected closure: the constant one with the bad value zeroed. */
        float ss[3], sa[3], le[3];
        for (int c = 0; c < 3; ++c) ss[c] = DCT_BAD_SIGMA_S, sa[c] = DCT_BAD_SIGMA_A, le[c] = DCT_BAD_EMISSION;
        switch (modes[m]) {
        case DCT_BAD_NONE: break;
        case DCT_BAD_NAN_SIGMA_S1: ss[1] = 0.0f; break;
        case DCT_BAD_INF_SIGMA_A0: sa[0] = 0.0f; break;
        case DCT_BAD_NEG_EMISSION2: le[2] = 0.0f; break;
        case DCT_BAD_NEGINF_SIGMA_S2: ss[2] = 0.0f; break;
        case DCT_BAD_NAN_EMISSION0: le[0] = 0.0f; break;
        case DCT_BAD_NEG_SIGMA_A1: sa[1] = 0.0f; break;
        }
        dc_stats st;
        dc_segments_stats(seg, &st);
        assert_int_equal(st.shader_points, 6);
        assert_int_equal(st.sanitized, modes[m] == DCT_BAD_NONE ? 0 : 6);
        assert_int_equal(dc_segments_count(seg), 6);
        for (uint32_t i = 0; i < 6; ++i) {
            dc_segment sg;
            assert_int_equal(dc_segments_get(seg, i, &sg), DC_OK);
            for (int c = 0; c < 3; ++c) {
                assert_true(sg.sigma_s[c] == ss[c]);
                assert_true(sg.sigma_a[c] == sa[c]);
                assert_true(sg.emission[c] == le[c]);
            }
        }
        /* Results are the closed forms of the sanitized medium. */
        float T[3], L[3];
        dc_segments_transmittance(seg, 10.0f, T);
        dc_segments_emission(seg, L);
        for (int c = 0; c < 3; ++c) {
            double stc = (double)ss[c] + sa[c];
            DCT_ASSERT_CLOSE(T[c], exp(-2.0 * stc), 1e-5, 0.0);
            DCT_ASSERT_CLOSE(L[c], stc > 0 ? le[c] * (1.0 - exp(-2.0 * stc)) / stc : 2.0 * le[c], 1e-5, 0.0);
        }
        /* The shadow march sanitizes too, and counts it. */
        dc_segments_reset_stats(seg);
        float Tsh[3];
        opt.rr_threshold = 0.0f;
        assert_int_equal(dc_transmittance(ctx, &ray, &opt, seg, Tsh), DC_OK);
        dc_segments_stats(seg, &st);
        assert_int_equal(st.sanitized, modes[m] == DCT_BAD_NONE ? 0 : st.shadow_points);
        assert_true(st.shadow_points >= 1);
        for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(Tsh[c], T[c], 1e-5, 0.0);
        /* And the estimators return finite, non-negative radiance. */
        dct_point_light light = {{0.0f, 3.0f, 0.0f}, {1.0f, 1.0f, 1.0f}};
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        eo.light = dct_point_light_sample;
        eo.light_user = &light;
        for (int e = 0; e < 2; ++e) {
            eo.estimator = e ? DC_ESTIMATOR_BRUTE_FORCE : DC_ESTIMATOR_DECOUPLED;
            dc_estimate_result res;
            assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &res), DC_OK);
            for (int c = 0; c < 3; ++c) {
                assert_true(isfinite(res.radiance[c]) && res.radiance[c] >= 0.0f);
                assert_true(isfinite(res.transmittance[c]) && res.transmittance[c] >= 0.0f);
            }
        }
        dc_segments_destroy(seg);
        dc_context_destroy(ctx);
    }
}

int main(void)
{
#define F(test) cmocka_unit_test_setup_teardown(test, fixture_setup, fixture_teardown)
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_status_strings),
        cmocka_unit_test(test_context_create_errors),
        F(test_unknown_shader),
        F(test_unknown_parameter),
        F(test_wrong_parameter_type_or_count),
        F(test_parameter_out_of_range),
        F(test_non_finite_parameter),
        F(test_bad_transform),
        F(test_failed_commit_is_recoverable),
        F(test_edits_after_commit),
        F(test_error_callback_replacement),
        F(test_march_before_commit),
        F(test_null_arguments),
        F(test_bad_rays),
        F(test_bad_march_options),
        F(test_sample_distance_errors),
        F(test_nothing_scatters),
        F(test_reference_needs_a_majorant),
        F(test_buffer_of_another_context),
        cmocka_unit_test(test_bad_shader_output_is_sanitized),
    };
#undef F
    return cmocka_run_group_tests_name("errors", tests, NULL, NULL);
}
