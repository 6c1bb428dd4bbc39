/*
 * test_harness.c - the benchmark's own parts checked against closed forms,
 * so that its figures measure the library and not a mistake of the harness:
 * light sampling, film stratification, delta tracking, exact step counts
 * of the test medium, the reference-noise correction of the RMSE, the
 * timing shim and the counting allocator. (make check-bench; the benchmark
 * itself is `make bench` and never part of `make check`.)
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "counting_allocator.h"
#include "dense_shader.h"
#include "film_samples.h"
#include "free_flight.h"
#include "image.h"
#include "lights.h"
#include "render.h"
#include "scene.h"
#include "shader_params.h"
#include "sweep.h"
#include "timed_shader.h"

#define PI 3.14159265358979323846

static const bench_paths no_paths = {".", ".", ".", NULL};

/* A sphere light seen from P: Monte Carlo irradiance on a surface facing it
 * against pi L R^2 / d^2, and every sampled distance lands on the sphere. */
static void test_sphere_light_irradiance(void **state)
{
    (void)state;
    light_set set = {0};
    const float centre[3] = {1, 2, 3}, L[3] = {2, 2, 2};
    assert_true(light_set_add_sphere(&set, centre, 0.5f, L));
    const float P[3] = {1, 2, -1}; /* d = 4 along +z */
    const int n = 200000;
    double E = 0.0;
    for (int i = 0; i < n; ++i) {
        const float u[3] = {dc_random_uniform(1, 0, (uint32_t)i), dc_random_uniform(1, 1, (uint32_t)i),
                            dc_random_uniform(1, 2, (uint32_t)i)};
        dc_light_sample s;
        assert_int_equal(lights_sample(&set, P, u, &s), 1);
        E += s.radiance[0] * s.dir[2] / n;
        float q[3], r2 = 0;
        for (int k = 0; k < 3; ++k) {
            q[k] = P[k] + s.distance * s.dir[k] - centre[k];
            r2 += q[k] * q[k];
        }
        assert_true(fabs(sqrt(r2) - 0.5) < 1e-4);
    }
    /* Exact for a sphere: E = pi L sin^2(theta_max) = pi L R^2 / d^2. */
    const double exact = PI * 2.0 * 0.25 / 16.0;
    assert_true(fabs(E / exact - 1.0) < 2e-3);
}

/* Light choice by unoccluded irradiance keeps the sum over lights
 * unbiased: E[radiance] = sum of L_k Omega_k (spheres) + I / d^2 (points). */
static void test_light_choice_unbiased(void **state)
{
    (void)state;
    light_set set = {0};
    const float c0[3] = {0, 0, 5}, c1[3] = {0, 9, 0}, c2[3] = {-3, 0, 0};
    const float L0[3] = {1, 0.5f, 0.25f}, L1[3] = {4, 4, 4}, I2[3] = {3, 1, 2};
    light_set_add_sphere(&set, c0, 1.0f, L0);
    light_set_add_sphere(&set, c1, 2.0f, L1);
    light_set_add_point(&set, c2, I2);
    const float P[3] = {0, 0, 0};
    const int n = 400000;
    double sum[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        const float u[3] = {dc_random_uniform(2, 0, (uint32_t)i), dc_random_uniform(2, 1, (uint32_t)i),
                            dc_random_uniform(2, 2, (uint32_t)i)};
        dc_light_sample s;
        if (!lights_sample(&set, P, u, &s)) continue;
        for (int c = 0; c < 3; ++c) sum[c] += s.radiance[c] / n;
    }
    const double omega0 = 2 * PI * (1 - sqrt(1 - 1.0 / 25)), omega1 = 2 * PI * (1 - sqrt(1 - 4.0 / 81));
    for (int c = 0; c < 3; ++c) {
        const double exact = L0[c] * omega0 + L1[c] * omega1 + I2[c] / 9.0;
        assert_true(fabs(sum[c] / exact - 1.0) < 5e-3);
    }
}

/* The first 2^k film samples of a pixel form a (0, k, 2)-net: every
 * elementary box of area 2^-k holds exactly one. */
static void test_film_samples_stratified(void **state)
{
    (void)state;
    for (int k = 0; k <= 8; ++k) {
        const uint32_t n = 1u << k;
        for (int m1 = 0; m1 <= k; ++m1) {
            const int m2 = k - m1;
            int boxes[256] = {0};
            for (uint32_t i = 0; i < n; ++i) {
                float o[2];
                film_sample(i, 0x9e3779b9u, 0x7f4a7c15u, o);
                assert_true(o[0] >= 0.0f && o[0] < 1.0f && o[1] >= 0.0f && o[1] < 1.0f);
                const int a = (int)(o[0] * (float)(1 << m1)), b = (int)(o[1] * (float)(1 << m2));
                boxes[(a << m2) | b]++;
            }
            for (uint32_t b = 0; b < n; ++b) assert_int_equal(boxes[b], 1);
        }
    }
}

/* Delta tracking through a homogeneous box: escape probability exp(-s L),
 * weight albedo, and the mean depth of a collision given one. */
static void test_free_flight_homogeneous(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_HOMOGENEOUS, 0, 2.0f, 0.75f, 0.0f, 0, NULL, 1};
    assert_int_equal(scene_create(&sc, &no_paths, &so), DC_OK);
    free_flight_scratch *scratch = free_flight_scratch_create();
    assert_non_null(scratch);
    const int n = 100000;
    int hits = 0;
    double depth = 0.0;
    for (int i = 0; i < n; ++i) {
        dc_ray r = {{0.2f, -0.3f, -3.0f}, {0, 0, 1}, 0.0f, INFINITY, 0.0f, (uint64_t)i * 7919u + 1};
        free_flight_hit h;
        if (!free_flight_sample(&sc.own, &r, scratch, &h)) continue;
        ++hits;
        depth += h.t - 2.0; /* the box starts at t = 2 */
        for (int c = 0; c < 3; ++c) assert_true(fabs(h.weight[c] - 0.75f) < 1e-6f);
    }
    const double s = 2.0, Lz = 2.0, p = 1.0 - exp(-s * Lz);
    const double mean = 1.0 / s - Lz * exp(-s * Lz) / p;
    assert_true(fabs((double)hits / n - p) < 4.0 * sqrt(p * (1 - p) / n));
    assert_true(fabs(depth / hits / mean - 1.0) < 0.01);
    free_flight_scratch_destroy(scratch);
    scene_destroy(&sc);
}

/* The dense test medium: N = samples x rate steps on every camera and
 * shadow ray, and a fine march's optical depth matches a quadrature. */
static void test_dense_step_counts(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_DENSE, 25, 1.0f, 0.8f, 0.0f, 0, NULL, 0};
    assert_int_equal(scene_create(&sc, &no_paths, &so), DC_OK);
    dc_segments *seg;
    assert_int_equal(dc_segments_create(sc.ctx, &seg), DC_OK);
    dc_march_options mo;
    dc_march_options_init(&mo);
    mo.step_rate = 4.0f;
    const dc_ray r = {{0.3f, -0.2f, 3.0f}, {0, 0, -1}, 0.0f, INFINITY, 0.0f, 5};
    assert_int_equal(dc_march(sc.ctx, &r, &mo, seg), DC_OK);
    assert_int_equal(dc_segments_count(seg), 100);
    dc_stats st;
    dc_segments_stats(seg, &st);
    assert_int_equal(st.steps, 100);
    dc_segments_reset_stats(seg);
    const dc_ray shadow = {{0.1f, 0.1f, 0.1f}, {1, 1, 1}, 0.0f, 10.0f, 0.0f, 6};
    float T[3];
    assert_int_equal(dc_transmittance(sc.ctx, &shadow, &mo, seg, T), DC_OK);
    dc_segments_stats(seg, &st);
    assert_int_equal(st.shadow_points, 100);
    /* Optical depth along the camera ray at a fine step vs the midpoint rule. */
    mo.step_rate = 40.0f;
    assert_int_equal(dc_march(sc.ctx, &r, &mo, seg), DC_OK);
    float tmin, tmax, od[3];
    dc_segments_range(seg, &tmin, &tmax);
    dc_segments_optical_depth(seg, tmax, od);
    double tau = 0.0;
    for (int i = 0; i < 20000; ++i) {
        const float z = -1.0f + 2.0f * ((float)i + 0.5f) / 20000.0f;
        tau += dense_shader_sigma_t(1.0f, 0.3f, -0.2f, z) * (2.0 / 20000.0);
    }
    assert_true(fabs(od[0] / tau - 1.0) < 2e-3);
    dc_segments_destroy(seg);
    scene_destroy(&sc);
}

/* RMSE against a reference whose own variance is known: the variance is
 * taken out of the mean square. */
static void test_rmse_correction(void **state)
{
    (void)state;
    image ref, img;
    assert_true(image_create(&ref, 4, 2));
    assert_true(image_create(&img, 4, 2));
    ref.samples = img.samples = 1;
    ref.var_mean = (double *)calloc(24, sizeof(double));
    for (int i = 0; i < 24; ++i) {
        ref.sum[i] = 2.0;
        ref.var_mean[i] = 0.09; /* noise 0.3 */
        img.sum[i] = 2.5;       /* off by 0.5 */
    }
    assert_true(fabs(image_relative_rmse(&img, &ref) - sqrt(0.25 - 0.09) / 2.0) < 1e-12);
    assert_true(fabs(image_noise(&ref) - 0.15) < 1e-12);
    image_destroy(&ref);
    image_destroy(&img);
}

/* The shim returns exactly what the wrapped shader returns and counts the
 * points; the allocator counts what the library asks for. */
static void test_timed_shader_and_allocator(void **state)
{
    (void)state;
    counting_allocator counts;
    dc_allocator alloc;
    counting_allocator_init(&counts, &alloc);
    scene plain, timed;
    scene_options so = {MEDIUM_DENSE, 25, 1.0f, 0.8f, 0.0f, 0, &alloc, 0};
    assert_int_equal(scene_create(&plain, &no_paths, &so), DC_OK);
    assert_true(counting_allocator_allocs(&counts) > 0);
    so.timed = 1;
    assert_int_equal(scene_create(&timed, &no_paths, &so), DC_OK);
    dc_segments *a, *b;
    assert_int_equal(dc_segments_create(plain.ctx, &a), DC_OK);
    assert_int_equal(dc_segments_create(timed.ctx, &b), DC_OK);
    const dc_ray r = {{0.3f, -0.2f, 3.0f}, {0, 0, -1}, 0.0f, INFINITY, 0.0f, 5};
    assert_int_equal(dc_march(plain.ctx, &r, NULL, a), DC_OK);
    assert_int_equal(dc_march(timed.ctx, &r, NULL, b), DC_OK);
    assert_int_equal(dc_segments_count(a), dc_segments_count(b));
    for (uint32_t i = 0; i < dc_segments_count(a); ++i) {
        dc_segment x, y;
        dc_segments_get(a, i, &x);
        dc_segments_get(b, i, &y);
        assert_memory_equal(&x, &y, sizeof x);
    }
    assert_int_equal(timed.timed.eval_points, 25);
    assert_true(timed_shader_eval_seconds(&timed.timed) >= 0.0);
    dc_segments_destroy(a);
    dc_segments_destroy(b);
    scene_destroy(&plain);
    scene_destroy(&timed);
}

/* Time to an error level from a chain that follows error^2 = B + C / t
 * exactly: between checkpoints and beyond them, the law's own answer;
 * unreachable below the bias; the first checkpoint when it is already
 * below the level. */
static void test_time_to_level(void **state)
{
    (void)state;
    chain c;
    memset(&c, 0, sizeof c);
    const double B = 0.0001, C = 0.004; /* bias 1%, noise 6.3% at 1 s */
    for (int k = 0; k < 5; ++k) {
        const double t = 0.5 * (double)(1 << k);
        c.cp[k].seconds = t;
        c.cp[k].rmse = sqrt(B + C / t);
        c.cp[k].rpp = 16u << k;
        c.cp[k].L = 1;
    }
    c.count = 5;
    c.end = END_CAP;
    level_time inside = chain_time_to(&c, 0.03); /* crossed between 4 s and 8 s */
    assert_false(inside.extrapolated);
    assert_true(fabs(inside.seconds - C / (0.03 * 0.03 - B)) < 1e-9);
    level_time beyond = chain_time_to(&c, 0.015);
    assert_true(beyond.extrapolated);
    assert_true(fabs(beyond.seconds - C / (0.015 * 0.015 - B)) < 1e-6);
    assert_true(isinf(chain_time_to(&c, 0.009).seconds)); /* below the bias */
    level_time easy = chain_time_to(&c, 0.5);
    assert_true(easy.seconds == 0.5 && easy.rpp == 16);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_light_irradiance), cmocka_unit_test(test_light_choice_unbiased),
        cmocka_unit_test(test_film_samples_stratified), cmocka_unit_test(test_free_flight_homogeneous),
        cmocka_unit_test(test_dense_step_counts),       cmocka_unit_test(test_rmse_correction),
        cmocka_unit_test(test_timed_shader_and_allocator), cmocka_unit_test(test_time_to_level),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
