/*
 * test_motion.c - transform motion blur: a volume whose transform moves
 * during the shutter (dc_volume_set_motion) seen by rays of random times
 * averages to the mean of frames rendered at fixed times; a ray at a
 * sample's time sees exactly that sample; a volume without motion renders
 * bit for bit the same whatever the rays' time.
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
#include "test_support.h"

/* A unit box of sigma_t 1.5 translated along x from -0.5 to +0.7 over
 * [0, 1]. */
static const float open_m[16] = {1, 0, 0, -0.5f, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
static const float close_m[16] = {1, 0, 0, 0.7f, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

static dc_context *box_context(int moving, float fixed_x)
{
    dc_context *ctx = dct_context_new(NULL);
    const float ss[3] = {1.0f, 1.0f, 1.0f}, sa[3] = {0.5f, 0.5f, 0.5f};
    const float lo[3] = {-0.5f, -0.5f, -0.5f}, hi[3] = {0.5f, 0.5f, 0.5f};
    dc_volume *v = dct_homogeneous(ctx, ss, sa, NULL, 0.0f, lo, hi);
    if (moving) {
        float m[32];
        memcpy(m, open_m, sizeof open_m);
        memcpy(m + 16, close_m, sizeof close_m);
        const float times[2] = {0.0f, 1.0f};
        assert_int_equal(dc_volume_set_motion(v, 2, times, m), DC_OK);
    } else {
        const float m[16] = {1, 0, 0, fixed_x, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        assert_int_equal(dc_volume_set_transform(v, m), DC_OK);
    }
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    return ctx;
}


/* A ray along +z through x = 0.3: the box covers it for part of the shutter. */
static dc_ray probe_ray(float time, uint64_t seed)
{
    dc_ray r = dct_ray(0.3f, 0.1f, -3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 6.0f, seed);
    r.time = time;
    return r;
}

static void test_blur_is_the_mean_of_frames(void **state)
{
    (void)state;
    dc_context *moving = box_context(1, 0.0f);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(moving, &seg), DC_OK);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = dct_distant_light_sample;
    eo.light_user = (void *)&dct_light_from_above;
    eo.light_samples = 2;
    /* The blur: rays at random times. */
    dct_running blur_L = {0, 0, 0}, blur_T = {0, 0, 0};
    uint64_t rng = 3;
    for (int i = 0; i < 40000; ++i) {
        dc_ray r = probe_ray((float)dct_rng_double(&rng), 100u + (uint64_t)i);
        dc_estimate_result er;
        assert_int_equal(dc_estimate(moving, &r, &eo, seg, &er), DC_OK);
        dct_running_add(&blur_L, er.radiance[0]);
        dct_running_add(&blur_T, er.transmittance[0]);
    }
    /* The frames: fixed transforms at 256 evenly spaced times. */
    double frames_L = 0.0, frames_T = 0.0;
    const int nf = 256;
    for (int f = 0; f < nf; ++f) {
        const float t = ((float)f + 0.5f) / (float)nf;
        dc_context *frame = box_context(0, -0.5f + 1.2f * t);
        dc_segments *fs = NULL;
        assert_int_equal(dc_segments_create(frame, &fs), DC_OK);
        double L = 0.0;
        const int per = 64;
        for (int i = 0; i < per; ++i) {
            dc_ray r = probe_ray(0.0f, 9000u + (uint64_t)(f * per + i));
            dc_estimate_result er;
            assert_int_equal(dc_estimate(frame, &r, &eo, fs, &er), DC_OK);
            L += er.radiance[0] / per;
            if (i == 0) frames_T += er.transmittance[0] / nf;
        }
        frames_L += L / nf;
        dc_segments_destroy(fs);
        dc_context_destroy(frame);
    }
    /* The box covers x = 0.3 while its centre is in [-0.2, 0.8]: from
     * t = 0.25 to 1, so the mean transmittance is 0.25 + 0.75 exp(-1.5). */
    print_message("blur: radiance %.5f +- %.5f, transmittance %.5f +- %.5f; frames: %.5f, %.5f; exact T %.5f\n",
                  blur_L.mean, dct_running_se(&blur_L), blur_T.mean, dct_running_se(&blur_T), frames_L, frames_T,
                  0.25 + 0.75 * exp(-1.5));
    assert_true(fabs(blur_T.mean - (0.25 + 0.75 * exp(-1.5))) <= 4.0 * dct_running_se(&blur_T) + 1e-4);
    assert_true(fabs(frames_T - (0.25 + 0.75 * exp(-1.5))) <= 0.01); /* 256 frames: the edge is 1/256 wide */
    assert_true(fabs(blur_L.mean - frames_L) <= 4.0 * dct_running_se(&blur_L) + 0.005 * frames_L);
    dc_segments_destroy(seg);
    dc_context_destroy(moving);
}

/* At a sample's time the moving volume is exactly that sample; a still
 * volume ignores the time, bit for bit. */
static void test_sample_times_and_still_volumes(void **state)
{
    (void)state;
    dc_context *moving = box_context(1, 0.0f), *at_open = box_context(0, -0.5f), *at_close = box_context(0, 0.7f);
    dc_segments *a = NULL, *b = NULL;
    assert_int_equal(dc_segments_create(moving, &a), DC_OK);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = dct_distant_light_sample;
    eo.light_user = (void *)&dct_light_from_above;
    for (int side = 0; side < 2; ++side) {
        dc_context *fixed = side ? at_close : at_open;
        assert_int_equal(dc_segments_create(fixed, &b), DC_OK);
        for (int i = 0; i < 64; ++i) {
            dc_ray r = dct_ray(-0.9f + 0.03f * i, 0.1f, -3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 6.0f, (uint64_t)i);
            r.time = side ? 1.0f : 0.0f;
            dc_estimate_result x, y;
            assert_int_equal(dc_estimate(moving, &r, &eo, a, &x), DC_OK);
            r.time = 0.37f; /* ignored by a still volume */
            assert_int_equal(dc_estimate(fixed, &r, &eo, b, &y), DC_OK);
            r.time = 0.0f;
            dc_estimate_result z;
            assert_int_equal(dc_estimate(fixed, &r, &eo, b, &z), DC_OK);
            assert_memory_equal(&y, &z, sizeof y);
            assert_memory_equal(&x, &y, sizeof x);
        }
        dc_segments_destroy(b);
    }
    /* Bounds cover the whole motion. */
    float lo[3], hi[3];
    assert_int_equal(dc_context_bounds(moving, lo, hi), DC_OK);
    DCT_ASSERT_CLOSE(lo[0], -1.0, 1e-6, 0.0);
    DCT_ASSERT_CLOSE(hi[0], 1.2, 1e-6, 0.0);
    /* Refused: one sample, times out of order, a singular blend. */
    dc_context *ctx = dct_context_new(NULL);
    dc_volume *v = dct_homogeneous(ctx, NULL, NULL, NULL, 0.0f, NULL, NULL);
    float m[32];
    memcpy(m, open_m, sizeof open_m);
    memcpy(m + 16, close_m, sizeof close_m);
    const float bad_times[2] = {1.0f, 0.5f}, times[2] = {0.0f, 1.0f};
    assert_int_equal(dc_volume_set_motion(v, 1, times, m), DC_ERROR_INVALID_ARGUMENT);
    assert_int_equal(dc_volume_set_motion(v, 2, bad_times, m), DC_ERROR_INVALID_ARGUMENT);
    const float flip[16] = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; /* 180 degrees about z */
    const float ident[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    memcpy(m, ident, sizeof ident);
    memcpy(m + 16, flip, sizeof flip);
    assert_int_equal(dc_volume_set_motion(v, 2, times, m), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_context_last_error_message(ctx), "singular"));
    dc_context_destroy(ctx);
    dc_segments_destroy(a);
    dc_context_destroy(moving);
    dc_context_destroy(at_open);
    dc_context_destroy(at_close);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blur_is_the_mean_of_frames),
        cmocka_unit_test(test_sample_times_and_still_volumes),
    };
    return cmocka_run_group_tests_name("motion", tests, NULL, NULL);
}
