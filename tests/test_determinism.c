/*
 * test_determinism.c - the same seed gives bit-identical results; a buffer's
 * history does not leak into the next ray; two threads sharing one committed
 * context, each with its own dc_segments, reproduce one thread bit for bit;
 * dc_random_uniform is a pure function of its arguments.
 */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "test_shaders.h"
#include "test_support.h"

/* A scene with overlapping volumes: the smooth field and a chromatic
 * homogeneous box, lit by a point light. */
static dct_point_light LIGHT = {{0.3f, 2.5f, -0.4f}, {3.0f, 4.0f, 5.0f}};

static dc_context *scene_new(void)
{
    dc_context *ctx = dct_context_new(NULL);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(ctx, "test_smooth", &vol), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "g", 0.4f), DC_OK);
    const float ss[3] = {0.2f, 0.4f, 0.6f}, lo[3] = {0.0f, -0.5f, -0.5f}, hi[3] = {1.5f, 0.5f, 0.5f};
    dct_homogeneous(ctx, ss, NULL, NULL, -0.2f, lo, hi);
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
    return ctx;
}

/* The i-th test ray: varied origin, direction and seed. */
static dc_ray ray_i(int i)
{
    float a = 0.1f * (float)(i % 17), b = 0.07f * (float)(i % 11);
    return dct_ray(-3.0f, -0.6f + a * 0.7f, -0.5f + b, 1.0f, 0.05f * (float)(i % 5) - 0.1f, 0.02f, 0.0f, 10.0f,
                   0x1234567ull * (uint64_t)(i + 1));
}

/* Everything one ray produces, compared with memcmp. */
typedef struct ray_result {
    dc_estimate_result estimate[4]; /* brute force, reference, guided decoupled, decoupled */
    float transmittance[3];
    uint32_t count;
    uint64_t record_hash; /* FNV-1a over the recorded segments */
    dc_distance_sample sample;
} ray_result;

static uint64_t fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = (const unsigned char *)data;
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

/* Run ray i through every per-ray entry point. Returns 0 on an error (no
 * cmocka calls: this runs on worker threads too). */
static int run_ray(const dc_context *ctx, dc_segments *seg, int i, ray_result *out)
{
    memset(out, 0, sizeof *out);
    dc_ray ray = ray_i(i);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = dct_point_light_sample;
    eo.light_user = &LIGHT;
    eo.light_samples = 2;
    const dc_estimator est[4] = {DC_ESTIMATOR_BRUTE_FORCE, DC_ESTIMATOR_REFERENCE, DC_ESTIMATOR_DECOUPLED,
                                 DC_ESTIMATOR_DECOUPLED};
    for (int e = 0; e < 4; ++e) {
        eo.estimator = est[e];
        eo.guide_points = e == 2 ? 8 : 0; /* the light guide's proxy rays too */
        if (dc_estimate(ctx, &ray, &eo, seg, &out->estimate[e]) != DC_OK) return 0;
    }
    /* The decoupled estimate ran last and left its record. */
    out->count = dc_segments_count(seg);
    uint64_t h = 0xcbf29ce484222325ull;
    for (uint32_t k = 0; k < out->count; ++k) {
        dc_segment s;
        if (dc_segments_get(seg, k, &s) != DC_OK) return 0;
        h = fnv1a(h, &s, sizeof s);
    }
    out->record_hash = h;
    if (out->count && dc_segments_sample_distance(seg, 0.37f, &out->sample) != DC_OK) return 0;
    if (dc_transmittance(ctx, &ray, NULL, seg, out->transmittance) != DC_OK) return 0;
    return 1;
}

enum { N_RAYS = 400 };

static void run_all(const dc_context *ctx, ray_result *results)
{
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    for (int i = 0; i < N_RAYS; ++i)
        if (!run_ray(ctx, seg, i, &results[i])) fail_msg("ray %d: %s", i, dc_segments_last_error_message(seg));
    dc_segments_destroy(seg);
}

/*==== Same seed, same bits =================================================*/

static void test_same_seed_same_bits(void **state)
{
    (void)state;
    dc_context *ctx = scene_new();
    ray_result *a = calloc(N_RAYS, sizeof *a), *b = calloc(N_RAYS, sizeof *b);
    assert_true(a && b);
    run_all(ctx, a);
    run_all(ctx, b);
    assert_memory_equal(a, b, N_RAYS * sizeof *a);
    /* ... and the seed matters: the same ray with another seed differs. */
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_ray ray = ray_i(3);
    assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
    dc_segment s1, s2;
    assert_int_equal(dc_segments_get(seg, 2, &s1), DC_OK);
    ray.seed ^= 0xdeadbeefull;
    assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
    assert_int_equal(dc_segments_get(seg, 2, &s2), DC_OK);
    assert_true(memcmp(&s1, &s2, sizeof s1) != 0); /* per-step jitter moved */
    dc_segments_destroy(seg);
    free(a);
    free(b);
    dc_context_destroy(ctx);
}

/* With the light guide off (guide_points 0) its other option is not read:
 * the plain estimator's bits whatever guide_step_rate says; with it on, the
 * guide changes the answer (it is not silently ignored). */
static void test_guide_off_is_plain(void **state)
{
    (void)state;
    dc_context *ctx = scene_new();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = dct_point_light_sample;
    eo.light_user = &LIGHT;
    eo.light_samples = 3;
    const float rates[3] = {0.25f, 1.0f, 1e-3f};
    int differs = 0;
    for (int i = 0; i < 100; ++i) {
        dc_ray ray = ray_i(i);
        dc_estimate_result plain, other, guided;
        eo.guide_points = 0;
        eo.guide_step_rate = 0.25f;
        assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &plain), DC_OK);
        for (int r = 0; r < 3; ++r) {
            eo.guide_step_rate = rates[r];
            assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &other), DC_OK);
            assert_memory_equal(&plain, &other, sizeof plain);
        }
        eo.guide_points = 4;
        assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &guided), DC_OK);
        differs += memcmp(&plain.radiance, &guided.radiance, sizeof plain.radiance) != 0;
    }
    assert_true(differs > 50);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* A buffer that served other rays gives the same bits as a fresh one. */
static void test_buffer_history_does_not_leak(void **state)
{
    (void)state;
    dc_context *ctx = scene_new();
    dc_segments *used = NULL;
    assert_int_equal(dc_segments_create(ctx, &used), DC_OK);
    ray_result scratch, from_used, from_fresh;
    for (int i = 0; i < 50; ++i) assert_true(run_ray(ctx, used, i, &scratch));
    assert_true(run_ray(ctx, used, 123, &from_used));
    dc_segments *fresh = NULL;
    assert_int_equal(dc_segments_create(ctx, &fresh), DC_OK);
    assert_true(run_ray(ctx, fresh, 123, &from_fresh));
    assert_memory_equal(&from_used, &from_fresh, sizeof from_used);
    dc_segments_destroy(used);
    dc_segments_destroy(fresh);
    dc_context_destroy(ctx);
}

/*==== Threads ==============================================================*/

typedef struct worker {
    const dc_context *ctx;
    pthread_barrier_t *start;
    ray_result *results;
    int first, stride; /* the rays this worker runs */
    int ok;
    dc_stats stats;
} worker;

static void *worker_main(void *arg)
{
    worker *w = (worker *)arg;
    dc_segments *seg = NULL;
    w->ok = dc_segments_create(w->ctx, &seg) == DC_OK;
    pthread_barrier_wait(w->start); /* both threads march at the same time */
    for (int i = w->first; w->ok && i < N_RAYS; i += w->stride) w->ok = run_ray(w->ctx, seg, i, &w->results[i]);
    if (seg) dc_segments_stats(seg, &w->stats);
    dc_segments_destroy(seg);
    return NULL;
}

/* Run the rays on two threads: each all of them (own arrays), or
 * interleaved into one array. */
static void run_threads(const dc_context *ctx, ray_result *r0, ray_result *r1, int interleave, worker w[2])
{
    pthread_barrier_t start;
    assert_int_equal(pthread_barrier_init(&start, NULL, 2), 0);
    pthread_t th[2];
    for (int k = 0; k < 2; ++k) {
        memset(&w[k], 0, sizeof w[k]);
        w[k].ctx = ctx;
        w[k].start = &start;
        w[k].results = k == 0 ? r0 : r1;
        w[k].first = interleave ? k : 0;
        w[k].stride = interleave ? 2 : 1;
        assert_int_equal(pthread_create(&th[k], NULL, worker_main, &w[k]), 0);
    }
    for (int k = 0; k < 2; ++k) assert_int_equal(pthread_join(th[k], NULL), 0);
    pthread_barrier_destroy(&start);
    assert_true(w[0].ok && w[1].ok);
}

static void test_two_threads_match_one(void **state)
{
    (void)state;
    dc_context *ctx = scene_new();
    ray_result *one = calloc(N_RAYS, sizeof *one), *t0 = calloc(N_RAYS, sizeof *t0),
               *t1 = calloc(N_RAYS, sizeof *t1), *mixed = calloc(N_RAYS, sizeof *mixed);
    assert_true(one && t0 && t1 && mixed);
    run_all(ctx, one);
    worker w[2];
    run_threads(ctx, t0, t1, 0, w);
    assert_memory_equal(one, t0, N_RAYS * sizeof *one);
    assert_memory_equal(one, t1, N_RAYS * sizeof *one);
    /* Each buffer counted only its own work. */
    assert_int_equal(w[0].stats.rays, w[1].stats.rays);
    assert_int_equal(w[0].stats.rays, 4 * N_RAYS); /* four dc_estimate calls per ray */
    run_threads(ctx, mixed, mixed, 1, w);
    assert_memory_equal(one, mixed, N_RAYS * sizeof *one);
    assert_int_equal(w[0].stats.rays, 4 * N_RAYS / 2);
    free(one);
    free(t0);
    free(t1);
    free(mixed);
    dc_context_destroy(ctx);
}

/*==== Thread-unsafe shaders ================================================*/

/* A shader that notices when two threads are inside its callbacks at once:
 * each call sits in eval() for a while to widen the window. */
static int unsafe_inside, unsafe_overlaps;

static dc_status unsafe_init(const dc_init_args *args)
{
    *args->instance = NULL;
    return DC_OK;
}

static dc_status unsafe_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) args->lower[k] = -1.0f, args->upper[k] = 1.0f;
    return DC_OK;
}

static uint32_t unsafe_samples(const dc_interval_args *args)
{
    (void)args;
    return 4;
}

static void unsafe_eval(const dc_eval_args *args)
{
    if (__atomic_add_fetch(&unsafe_inside, 1, __ATOMIC_SEQ_CST) > 1)
        __atomic_add_fetch(&unsafe_overlaps, 1, __ATOMIC_SEQ_CST);
    const struct timespec nap = {0, 20000}; /* 20 us */
    nanosleep(&nap, NULL);
    for (uint32_t i = 0; i < args->count; ++i) args->out.sigma_s[0][i] = 0.5f;
    __atomic_sub_fetch(&unsafe_inside, 1, __ATOMIC_SEQ_CST);
}

static dc_status unsafe_majorant(const dc_interval_args *args, float *out)
{
    (void)args;
    *out = 0.5f;
    return DC_OK;
}

static int unsafe_overlaps_with(uint32_t flags)
{
    const dc_shader_desc sh = {DC_ABI_HEADER(dc_shader_desc), "unsafe_probe", NULL, flags, NULL, 0, unsafe_init,
                               NULL, unsafe_bounds, unsafe_samples, unsafe_eval, unsafe_majorant, NULL, NULL};
    const dc_shader_desc *const list[] = {&sh};
    const dc_plugin_desc plugin = {DC_ABI_HEADER(dc_plugin_desc), "unsafe", "1.0.0", list, 1};
    dc_context *ctx = dct_context_new(NULL);
    assert_int_equal(dc_context_register_plugin(ctx, &plugin, NULL), DC_OK);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(ctx, "unsafe_probe", &vol), DC_OK);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    unsafe_inside = unsafe_overlaps = 0;
    ray_result *r0 = calloc(N_RAYS, sizeof *r0), *r1 = calloc(N_RAYS, sizeof *r1);
    assert_true(r0 && r1);
    worker w[2];
    run_threads(ctx, r0, r1, 1, w);
    free(r0);
    free(r1);
    dc_context_destroy(ctx);
    return unsafe_overlaps;
}

/* DC_SHADER_THREAD_UNSAFE: the host never lets two threads into the shader
 * at once (without the flag the same load overlaps, shown for scale). */
static void test_thread_unsafe_shader_is_serialized(void **state)
{
    (void)state;
    int with_flag = unsafe_overlaps_with(DC_SHADER_THREAD_UNSAFE);
    int without = unsafe_overlaps_with(0u);
    print_message("concurrent eval() calls: %d with DC_SHADER_THREAD_UNSAFE, %d without\n", with_flag, without);
    assert_int_equal(with_flag, 0);
}

/*==== Random numbers =======================================================*/

static void test_random_uniform_is_a_pure_function(void **state)
{
    (void)state;
    dct_running r = {0, 0, 0};
    int same_as_other_stream = 0;
    long below_half = 0;
    enum { N = 200000 };
    for (uint32_t i = 0; i < N; ++i) {
        float u = dc_random_uniform(42, 0x10000, i);
        assert_true(u >= 0.0f && u < 1.0f);
        assert_true(u == dc_random_uniform(42, 0x10000, i));
        same_as_other_stream += u == dc_random_uniform(42, 0x10001, i);
        below_half += u < 0.5f;
        dct_running_add(&r, u);
    }
    /* Uniform: mean 1/2 within 4 SE (SE = sqrt(1/12 / N)), half below 1/2. */
    DCT_ASSERT_CLOSE(r.mean, 0.5, 0.0, 4.0 * sqrt(1.0 / 12.0 / N));
    DCT_ASSERT_CLOSE(r.m2 / (N - 1), 1.0 / 12.0, 0.01, 0.0);
    DCT_ASSERT_CLOSE((double)below_half, N / 2.0, 0.0, 4.0 * sqrt(N / 4.0));
    assert_true(same_as_other_stream < 10); /* 24-bit values: ~0.01 collisions expected */
    assert_true(dc_random_uniform(1, 0x10000, 0) != dc_random_uniform(2, 0x10000, 0));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_same_bits),
        cmocka_unit_test(test_guide_off_is_plain),
        cmocka_unit_test(test_buffer_history_does_not_leak),
        cmocka_unit_test(test_two_threads_match_one),
        cmocka_unit_test(test_thread_unsafe_shader_is_serialized),
        cmocka_unit_test(test_random_uniform_is_a_pure_function),
    };
    return cmocka_run_group_tests_name("determinism", tests, NULL, NULL);
}
