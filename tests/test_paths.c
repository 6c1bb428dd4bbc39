/*
 * test_paths.c - the path-tracing helpers: dc_bounce_sample (from the
 * record and by free flight) and dc_direct_light, against closed forms, and
 * a furnace: a white (albedo 1) medium inside a uniform environment of
 * radiance 1 has radiance 1 along every ray at every depth, whatever the
 * path does, which a path tracer built from the helpers, with Russian
 * roulette on its throughput, must reproduce without bias.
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

/* A slab x in [0, 1], wide in y and z; rays along +x from x = -1. */
static dc_context *slab(const float ss[3], const float sa[3], float g)
{
    dc_context *ctx = dct_context_new(NULL);
    const float lo[3] = {0.0f, -30.0f, -30.0f}, hi[3] = {1.0f, 30.0f, 30.0f};
    dct_homogeneous(ctx, ss, sa, NULL, g, lo, hi);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    return ctx;
}

static void test_bounce_weights(void **state)
{
    (void)state;
    const float ss[3] = {0.5f, 1.0f, 2.0f}, sa[3] = {0.2f, 0.0f, 0.5f};
    dc_context *ctx = slab(ss, sa, 0.6f);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    for (int how = 0; how < 2; ++how) {
        dct_running w[3], cosine = {0, 0, 0};
        memset(w, 0, sizeof w);
        uint64_t rng = 41;
        const int n = 100000;
        for (int i = 0; i < n; ++i) {
            dc_ray ray = dct_ray(-1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 4.0f, 7u + (uint64_t)i);
            if (how == DC_CONTINUE_FROM_RECORD) assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
            const float u[4] = {dct_rng_float(&rng), dct_rng_float(&rng), dct_rng_float(&rng), dct_rng_float(&rng)};
            dc_bounce b;
            b.struct_size = (uint32_t)sizeof b;
            assert_int_equal(dc_bounce_sample(ctx, &ray, DC_RAY_CAMERA, (dc_continuation)how, NULL, NULL, seg, u, &b), DC_OK);
            for (int c = 0; c < 3; ++c) dct_running_add(&w[c], b.scattered ? b.weight[c] : 0.0);
            if (b.scattered) {
                assert_true(b.t >= 1.0f && b.t <= 2.0f);
                DCT_ASSERT_CLOSE(b.org[0], b.t - 1.0f, 1e-5, 1e-5);
                dct_running_add(&cosine, b.dir[0]);
            }
        }
        /* E[weight] = the scattering probability sigma_s / sigma_t (1 - e^-sigma_t);
         * the phase is sampled exactly, so its f / pdf is 1 (grey, one lobe). */
        for (int c = 0; c < 3; ++c) {
            const double st = (double)ss[c] + sa[c], want = ss[c] / st * -expm1(-st);
            const double se = dct_running_se(&w[c]);
            print_message("%s c%d: E[weight] %.5f +- %.5f, closed form %.5f\n",
                          how ? "free flight" : "from record", c, w[c].mean, se, want);
            assert_true(fabs(w[c].mean - want) <= 4.0 * se + 1e-6);
        }
        /* The directions' mean cosine is g (one HG lobe). */
        DCT_ASSERT_CLOSE(cosine.mean, 0.6, 0.0, 4.0 * dct_running_se(&cosine) + 1e-3);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* A distant light along -y at a point inside the slab: phase times the
 * transmittance of its path to the slab's side (30 away: ~0) - so use a
 * light along +x instead: from P at depth x its path leaves after 1 - x. */
static int light_x(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user, (void)P, (void)u;
    out->dir[0] = 1.0f, out->dir[1] = 0.0f, out->dir[2] = 0.0f;
    out->distance = INFINITY;
    out->radiance[0] = out->radiance[1] = out->radiance[2] = 2.0f;
    return 1;
}

static void test_direct_light(void **state)
{
    (void)state;
    const float ss[3] = {0.5f, 1.0f, 2.0f}, sa[3] = {0.2f, 0.0f, 0.5f};
    dc_context *ctx = slab(ss, sa, 0.0f);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_phase hg;
    const float g[3] = {0.7f, 0.0f, 0.0f};
    assert_int_equal(dc_phase_init(&hg, DC_PHASE_HG, g), DC_OK);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = light_x;
    const float P[3] = {0.3f, 0.0f, 0.0f}, dir[3] = {0.0f, 0.6f, 0.8f}; /* arrived along dir */
    const float u[3] = {0.5f, 0.5f, 0.5f};
    float out[3];
    assert_int_equal(dc_direct_light(ctx, P, dir, 0.0f, &hg, &eo, seg, u, 99, out), DC_OK);
    for (int c = 0; c < 3; ++c) {
        /* cos between the light's direction (+x) and dir is 0. */
        const double want = dct_hg(0.7, 0.0) * exp(-((double)ss[c] + sa[c]) * 0.7) * 2.0;
        DCT_ASSERT_CLOSE(out[c], want, 1e-5, 0.0);
    }
    eo.estimator = DC_ESTIMATOR_REFERENCE; /* a ratio-tracked shadow ray: unbiased, so average */
    dct_running r = {0, 0, 0};
    for (int i = 0; i < 20000; ++i) {
        assert_int_equal(dc_direct_light(ctx, P, dir, 0.0f, &hg, &eo, seg, u, 1000u + (uint64_t)i, out), DC_OK);
        dct_running_add(&r, out[2]);
    }
    const double want = dct_hg(0.7, 0.0) * exp(-2.5 * 0.7) * 2.0;
    assert_true(fabs(r.mean - want) <= 4.0 * dct_running_se(&r) + 1e-6);
    dc_phase bad = hg;
    bad.count = 0;
    assert_int_equal(dc_direct_light(ctx, P, dir, 0.0f, &bad, &eo, seg, u, 1, out), DC_ERROR_INVALID_ARGUMENT);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/*==== The furnace ==========================================================*/

/* Radiance 1 from every direction outside the volumes, and a path tracer
 * built from the helpers: at each vertex the environment seen through the
 * volumes' transmittance (record) or on escape (free flight), then the
 * bounce; Russian roulette on the throughput past the third vertex (at
 * most 0.8 survives, so a white medium's paths are cut too). */
static double furnace_path(dc_context *ctx, dc_segments *seg, dc_continuation how, uint64_t seed, int *depth)
{
    dc_ray ray = dct_ray(-3.0f, 0.05f, 0.02f, 1.0f, 0.0f, 0.0f, 0.0f, INFINITY, seed);
    double L = 0.0, thr = 1.0;
    uint64_t rng = seed * 2654435761u + 1;
    for (int d = 0; d < 256; ++d) {
        *depth = d;
        if (how == DC_CONTINUE_FROM_RECORD) {
            assert_int_equal(dc_march(ctx, &ray, NULL, seg), DC_OK);
            float t0, t1, T[3];
            dc_segments_range(seg, &t0, &t1);
            dc_segments_transmittance(seg, t1, T);
            L += thr * T[0]; /* the environment behind the medium */
        }
        const float u[4] = {dct_rng_float(&rng), dct_rng_float(&rng), dct_rng_float(&rng), dct_rng_float(&rng)};
        dc_bounce b;
        b.struct_size = (uint32_t)sizeof b;
        const float history[3] = {(float)thr, (float)thr, (float)thr};
        assert_int_equal(dc_bounce_sample(ctx, &ray, DC_RAY_INDIRECT, how, NULL, history, seg, u, &b), DC_OK);
        if (!b.scattered) {
            if (how == DC_CONTINUE_FREE_FLIGHT) L += thr; /* escaped (a white medium never absorbs) */
            return L;
        }
        thr *= b.weight[0];
        if (d >= 3) { /* roulette: survive with the throughput, at most 0.8 */
            const double q = thr < 0.8 ? thr : 0.8;
            if (dct_rng_double(&rng) >= q) return L;
            thr /= q;
        }
        ray = dct_ray(b.org[0], b.org[1], b.org[2], b.dir[0], b.dir[1], b.dir[2], 0.0f, INFINITY,
                      dct_rng_next(&rng));
    }
    return L;
}

static void test_furnace_with_roulette(void **state)
{
    (void)state;
    const float ss[3] = {3.0f, 3.0f, 3.0f};
    dc_context *ctx = dct_context_new(NULL);
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    dct_homogeneous(ctx, ss, NULL, NULL, 0.5f, lo, hi); /* albedo 1, optical radius 3 */
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    for (int how = 0; how < 2; ++how) {
        dct_running r = {0, 0, 0}, depth = {0, 0, 0};
        for (int i = 0; i < 20000; ++i) {
            int d = 0;
            dct_running_add(&r, furnace_path(ctx, seg, (dc_continuation)how, 1u + (uint64_t)i, &d));
            dct_running_add(&depth, d);
        }
        print_message("furnace, %s: %.5f +- %.5f (exact 1), mean depth %.1f\n",
                      how ? "free flight" : "from record", r.mean, dct_running_se(&r), depth.mean);
        assert_true(fabs(r.mean - 1.0) <= 4.0 * dct_running_se(&r) + 1e-4);
        assert_true(depth.mean > 2.0); /* the paths do go deep */
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bounce_weights),
        cmocka_unit_test(test_direct_light),
        cmocka_unit_test(test_furnace_with_roulette),
    };
    return cmocka_run_group_tests_name("paths", tests, NULL, NULL);
}
