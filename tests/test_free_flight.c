/*
 * test_free_flight.c - the library's unbiased free-flight sampling
 * (dc_free_flight: delta and spectral tracking) and ratio-tracking
 * transmittance (dc_transmittance_tracked) against closed forms and
 * quadratures: event probabilities and the scatter depth in a chromatic
 * homogeneous slab, and transmittance and escape through the heterogeneous
 * test_smooth field.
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
#include "quadrature.h"
#include "test_shaders.h"
#include "test_support.h"

static void assert_mean(const char *what, const dct_running *r, double want)
{
    const double se = dct_running_se(r);
    print_message("%-34s %.5f +- %.5f, closed form %.5f (%+.2f SE)\n", what, r->mean, se, want,
                  (r->mean - want) / (se > 0 ? se : 1e-30));
    assert_true(fabs(r->mean - want) <= 4.0 * se + 1e-6);
}

/* A chromatic slab crossed over length 1: per channel, E[w 1{escaped}] =
 * exp(-st), E[w 1{scattered}] = ss / st (1 - exp(-st)), E[w 1{absorbed}]
 * = sa / st (1 - exp(-st)), and the mean scatter depth
 * E[w t 1{scattered}] = ss int_0^1 t exp(-st t) dt. */
static void test_chromatic_slab_events(void **state)
{
    (void)state;
    const float ss[3] = {0.5f, 1.0f, 2.0f}, sa[3] = {0.2f, 0.0f, 0.5f};
    const float lo[3] = {0.0f, -5.0f, -5.0f}, hi[3] = {1.0f, 5.0f, 5.0f};
    dc_context *ctx = dct_context_new(NULL);
    dct_homogeneous(ctx, ss, sa, NULL, 0.3f, lo, hi);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dct_running esc[3], sca[3], abs_[3], depth[3];
    memset(esc, 0, sizeof esc), memset(sca, 0, sizeof sca), memset(abs_, 0, sizeof abs_), memset(depth, 0, sizeof depth);
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        dc_ray ray = dct_ray(-1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 3.0f, 17u + (uint64_t)i);
        dc_collision col;
        col.struct_size = (uint32_t)sizeof col;
        assert_int_equal(dc_free_flight(ctx, &ray, DC_RAY_CAMERA, NULL, NULL, seg, &col), DC_OK);
        for (int c = 0; c < 3; ++c) {
            dct_running_add(&esc[c], col.event == DC_EVENT_ESCAPED ? col.weight[c] : 0.0);
            dct_running_add(&sca[c], col.event == DC_EVENT_SCATTERED ? col.weight[c] : 0.0);
            dct_running_add(&abs_[c], col.event == DC_EVENT_ABSORBED ? col.weight[c] : 0.0);
            dct_running_add(&depth[c], col.event == DC_EVENT_SCATTERED ? col.weight[c] * (col.t - 1.0f) : 0.0);
        }
        if (col.event == DC_EVENT_SCATTERED) {
            assert_true(col.t >= 1.0f && col.t <= 2.0f);
            assert_int_equal(col.phase.count, 1);
            DCT_ASSERT_CLOSE(col.phase.lobes[0].param[0], 0.3, 1e-6, 0.0);
        }
        if (col.event == DC_EVENT_ESCAPED) DCT_ASSERT_CLOSE(col.t, 3.0, 1e-6, 0.0);
    }
    for (int c = 0; c < 3; ++c) {
        const double st = (double)ss[c] + sa[c], e = exp(-st);
        char what[64];
        snprintf(what, sizeof what, "escaped, channel %d", c);
        assert_mean(what, &esc[c], e);
        snprintf(what, sizeof what, "scattered, channel %d", c);
        assert_mean(what, &sca[c], ss[c] / st * (1.0 - e));
        snprintf(what, sizeof what, "absorbed, channel %d", c);
        assert_mean(what, &abs_[c], sa[c] / st * (1.0 - e));
        /* int_0^1 t exp(-st t) dt = (1 - (1 + st) e) / st^2 */
        snprintf(what, sizeof what, "scatter depth moment, channel %d", c);
        assert_mean(what, &depth[c], ss[c] * (1.0 - (1.0 + st) * e) / (st * st));
    }
    dc_collision small;
    small.struct_size = 8;
    dc_ray ray = dct_ray(-1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 3.0f, 1);
    assert_int_equal(dc_free_flight(ctx, &ray, DC_RAY_CAMERA, NULL, NULL, seg, &small), DC_ERROR_INVALID_ARGUMENT);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* The test_smooth field along one ray: optical depth by quadrature. */
typedef struct smooth_ray {
    double o[3], d[3], density, coefficient;
} smooth_ray;

static double smooth_sigma(double t, void *user)
{
    const smooth_ray *r = (const smooth_ray *)user;
    return r->density * r->coefficient *
           dct_smooth_field(r->o[0] + t * r->d[0], r->o[1] + t * r->d[1], r->o[2] + t * r->d[2]);
}

static void test_heterogeneous_transmittance(void **state)
{
    (void)state;
    dct_error_log log;
    dc_context *ctx = dct_context_new(&log);
    dc_volume *v = NULL;
    assert_int_equal(dc_volume_create(ctx, "test_smooth", &v), DC_OK);
    assert_int_equal(dc_volume_set_float(v, "density", 1.5f), DC_OK);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    /* scatter (0.8, 0.6, 0.4) + absorb (0.1, 0.2, 0.3): extinction
     * (0.9, 0.8, 0.7) times the field. */
    const double ext[3] = {0.9, 0.8, 0.7};
    const double dlen = sqrt(1.0 + 0.09 + 0.04);
    smooth_ray sr = {{-1.0, 0.2, -0.1}, {1.0 / dlen, 0.3 / dlen, 0.2 / dlen}, 1.5, 0.0};
    double t_in = 0.0, t_out = 0.0;
    const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    assert_true(dct_ray_box(sr.o, sr.d, lo, hi, &t_in, &t_out));
    dct_running T[3], esc[3];
    memset(T, 0, sizeof T), memset(esc, 0, sizeof esc);
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        dc_ray ray = dct_ray(-1.0f, 0.2f, -0.1f, 1.0f, 0.3f, 0.2f, 0.0f, 5.0f, 5u + (uint64_t)i);
        float tr[3];
        assert_int_equal(dc_transmittance_tracked(ctx, &ray, NULL, seg, tr), DC_OK);
        dc_collision col;
        col.struct_size = (uint32_t)sizeof col;
        assert_int_equal(dc_free_flight(ctx, &ray, DC_RAY_INDIRECT, NULL, NULL, seg, &col), DC_OK);
        for (int c = 0; c < 3; ++c) {
            dct_running_add(&T[c], tr[c]);
            dct_running_add(&esc[c], col.event == DC_EVENT_ESCAPED ? col.weight[c] : 0.0);
        }
    }
    for (int c = 0; c < 3; ++c) {
        sr.coefficient = ext[c];
        const double want = exp(-dct_gauss_legendre(smooth_sigma, &sr, t_in, t_out, 16, 32));
        char what[64];
        snprintf(what, sizeof what, "ratio tracking T, channel %d", c);
        assert_mean(what, &T[c], want);
        snprintf(what, sizeof what, "free flight escape, channel %d", c);
        assert_mean(what, &esc[c], want);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* Tracking needs majorants: a shader without one is refused by name. */
static void test_majorant_required(void **state)
{
    (void)state;
    dc_context *ctx = dct_context_new(NULL);
    dc_volume *v = NULL;
    assert_int_equal(dc_volume_create(ctx, "test_ramp", &v), DC_OK);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_ray ray = dct_ray(-2.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 5.0f, 1);
    dc_collision col;
    col.struct_size = (uint32_t)sizeof col;
    assert_int_equal(dc_free_flight(ctx, &ray, DC_RAY_CAMERA, NULL, NULL, seg, &col), DC_ERROR_UNSUPPORTED);
    assert_non_null(strstr(dc_segments_last_error_message(seg), "test_ramp"));
    float T[3];
    assert_int_equal(dc_transmittance_tracked(ctx, &ray, NULL, seg, T), DC_ERROR_UNSUPPORTED);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chromatic_slab_events),
        cmocka_unit_test(test_heterogeneous_transmittance),
        cmocka_unit_test(test_majorant_required),
    };
    return cmocka_run_group_tests_name("free_flight", tests, NULL, NULL);
}
