/*
 * test_convergence.c - step placement and the step rate, on test_ramp, whose
 * optical depth has a closed form (the integral of a quadratic).
 *
 * Midpoint steps integrate a linear extinction exactly and a quadratic one
 * with error -L h^2 sigma'' / 24: second order, so each doubling of the rate
 * divides the error by four. Per-step jitter samples each step's average
 * without bias; its per-ray spread shrinks as h^(3/2) and the mean over seeds
 * converges to the exact transmittance.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "test_shaders.h"
#include "test_support.h"

#define SIGMA0 1.0f
#define SLOPE 0.8f
#define CURVATURE 1.5f
#define CELL 0.25f

typedef struct ramp_scene {
    dc_context *ctx;
    dc_segments *seg;
    float curvature;
    dc_ray ray;
    double o[3], u[3]; /* the ray in double, u unit */
    double t0, t1;     /* where it crosses the box */
} ramp_scene;

static ramp_scene ramp_scene_new(float curvature)
{
    ramp_scene s;
    memset(&s, 0, sizeof s);
    s.ctx = dct_context_new(NULL);
    s.curvature = curvature;
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(s.ctx, "test_ramp", &vol), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "sigma0", SIGMA0), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "slope", SLOPE), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "curvature", curvature), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "cell", CELL), DC_OK);
    if (dc_context_commit(s.ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(s.ctx));
    assert_int_equal(dc_segments_create(s.ctx, &s.seg), DC_OK);
    s.ray = dct_ray(-3.0f, 0.2f, 0.1f, 1.0f, 0.1f, -0.05f, 0.0f, 10.0f, 0);
    double len = sqrt(1.0 + 0.01 + 0.0025);
    const double dir[3] = {1.0, 0.1, -0.05};
    for (int k = 0; k < 3; ++k) {
        s.o[k] = s.ray.org[k];
        s.u[k] = (double)(float)dir[k] / len;
    }
    const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    assert_true(dct_ray_box(s.o, s.u, lo, hi, &s.t0, &s.t1));
    return s;
}

static void ramp_scene_free(ramp_scene *s)
{
    dc_segments_destroy(s->seg);
    dc_context_destroy(s->ctx);
}

/* Exact transmittance through the whole box (grey: the same in every channel). */
static double exact_transmittance(const ramp_scene *s)
{
    return exp(-dct_ramp_optical_depth(SIGMA0, SLOPE, s->curvature, s->o, s->u, s->t0, s->t1));
}

/* Samples test_ramp asks for over the ray's interval at rate 1. */
static uint32_t base_samples(const ramp_scene *s) { return (uint32_t)ceil((s->t1 - s->t0) / CELL); }

static float march_transmittance(ramp_scene *s, float rate, dc_jitter jitter, uint64_t seed)
{
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.step_rate = rate;
    opt.jitter = jitter;
    dc_ray ray = s->ray;
    ray.seed = seed;
    if (dc_march(s->ctx, &ray, &opt, s->seg) != DC_OK)
        fail_msg("dc_march: %s", dc_segments_last_error_message(s->seg));
    float T[3];
    dc_segments_transmittance(s->seg, ray.tmax, T);
    return T[1];
}

/* A linear extinction: midpoint steps are exact at every rate. */
static void test_midpoint_is_exact_for_a_linear_ramp(void **state)
{
    (void)state;
    ramp_scene s = ramp_scene_new(0.0f);
    double want = exact_transmittance(&s);
    const float rates[] = {1.0f, 3.0f, 16.0f};
    for (int i = 0; i < 3; ++i) DCT_ASSERT_CLOSE(march_transmittance(&s, rates[i], DC_JITTER_MIDPOINT, 1), want, 2e-6, 0.0);
    ramp_scene_free(&s);
}

/* The step rate multiplies the shader's sample count: steps and points. */
static void test_step_rate_multiplies_samples(void **state)
{
    (void)state;
    ramp_scene s = ramp_scene_new(CURVATURE);
    const float rates[] = {1.0f, 2.0f, 4.0f, 8.0f};
    for (int i = 0; i < 4; ++i) {
        dc_segments_reset_stats(s.seg);
        march_transmittance(&s, rates[i], DC_JITTER_MIDPOINT, 1);
        dc_stats st;
        dc_segments_stats(s.seg, &st);
        uint32_t want = base_samples(&s) * (uint32_t)rates[i];
        assert_int_equal(st.rays, 1);
        assert_int_equal(st.steps, want);
        assert_int_equal(st.shader_points, want);
        assert_int_equal(dc_segments_count(s.seg), want);
        /* Midpoint steps are equal: each spans 1/n of the interval. */
        for (uint32_t k = 0; k < want; k += want / 4) {
            dc_segment sg;
            assert_int_equal(dc_segments_get(s.seg, k, &sg), DC_OK);
            DCT_ASSERT_CLOSE(sg.t1 - sg.t0, (s.t1 - s.t0) / want, 1e-4, 0.0);
        }
    }
    ramp_scene_free(&s);
}

/* Quadratic extinction, midpoint steps: the error falls monotonically and
 * about fourfold per doubling of the rate; the shadow march, with the same
 * step placement, gives the same transmittance. */
static void test_midpoint_converges_quadratically(void **state)
{
    (void)state;
    ramp_scene s = ramp_scene_new(CURVATURE);
    double want = exact_transmittance(&s), err[5];
    const float rates[5] = {1.0f, 2.0f, 4.0f, 8.0f, 16.0f};
    for (int i = 0; i < 5; ++i) {
        float T = march_transmittance(&s, rates[i], DC_JITTER_MIDPOINT, 1);
        err[i] = fabs(T - want);
        dc_march_options opt;
        dc_march_options_init(&opt);
        opt.step_rate = rates[i];
        opt.jitter = DC_JITTER_MIDPOINT;
        opt.rr_threshold = 0.0f;
        float Tsh[3];
        assert_int_equal(dc_transmittance(s.ctx, &s.ray, &opt, s.seg, Tsh), DC_OK);
        DCT_ASSERT_CLOSE(Tsh[1], T, 1e-5, 0.0);
        print_message("midpoint, rate %4.0f: T = %.8f, exact %.8f, error %.3e\n", rates[i], T, want, err[i]);
    }
    /* Midpoint rule: tau_h - tau = -(t1 - t0) h^2 sigma''(t) / 24 with
     * sigma'' = 2 curvature u_x^2 (constant), so the error at rate 1 is known
     * to leading order. */
    double h = (s.t1 - s.t0) / base_samples(&s);
    double dtau = (s.t1 - s.t0) * h * h * 2.0 * CURVATURE * s.u[0] * s.u[0] / 24.0;
    DCT_ASSERT_CLOSE(err[0], want * dtau, 0.05, 0.0);
    for (int i = 1; i < 5; ++i) {
        double ratio = err[i - 1] / err[i];
        if (!(ratio > 3.5 && ratio < 4.5))
            fail_msg("rate %g -> %g: error ratio %.3f, expected about 4", rates[i - 1], rates[i], ratio);
    }
    ramp_scene_free(&s);
}

/* Per-step jitter: over many seeds, the spread of T shrinks as h^(3/2) and
 * the mean converges to the exact value. */
static void test_jittered_mean_converges(void **state)
{
    (void)state;
    ramp_scene s = ramp_scene_new(CURVATURE);
    double want = exact_transmittance(&s);
    enum { SEEDS = 40000 };
    const float rates[5] = {1.0f, 2.0f, 4.0f, 8.0f, 16.0f};
    double spread[5], bias[5], se[5];
    uint64_t rng = 8;
    for (int i = 0; i < 5; ++i) {
        dct_running r = {0, 0, 0};
        for (int k = 0; k < SEEDS; ++k)
            dct_running_add(&r, march_transmittance(&s, rates[i], DC_JITTER_PER_STEP, dct_rng_next(&rng)));
        spread[i] = sqrt(r.m2 / (r.n - 1));
        se[i] = dct_running_se(&r);
        bias[i] = r.mean - want;
        print_message("per-step jitter, rate %4.0f: mean T - exact = %+.3e +- %.1e, spread %.3e\n", rates[i],
                      bias[i], se[i], spread[i]);
    }
    for (int i = 1; i < 5; ++i) {
        double ratio = spread[i - 1] / spread[i];
        if (!(ratio > 2.0 && ratio < 4.0))
            fail_msg("rate %g -> %g: spread ratio %.3f, expected about 2^1.5 = 2.83", rates[i - 1], rates[i], ratio);
    }
    /* The optical depth is unbiased, so the mean of T = exp(-tau) is biased
     * only by Jensen's inequality: T Var(tau) / 2 to leading order, with
     * Var(tau) = (spread / T)^2. The mean must show exactly that bias (10%
     * room for the next order) -- an h^3 term, so it vanishes fast. */
    for (int i = 0; i < 5; ++i) {
        double jensen = 0.5 * want * (spread[i] / want) * (spread[i] / want);
        if (!(fabs(bias[i] - jensen) <= 4.0 * se[i] + 0.1 * jensen))
            fail_msg("rate %g: mean error %.3e, expected the Jensen bias %.3e +- 4 SE (%.1e)", rates[i], bias[i],
                     jensen, se[i]);
    }
    /* At rate 16 the mean is resolved to 1e-5 of T, and is within it. */
    assert_true(se[4] < 1e-5 * want);
    assert_true(fabs(bias[4]) < 4.0 * se[4]);
    ramp_scene_free(&s);
}

/* One offset shared by the whole ray: a shifted rectangle rule, whose error
 * on a single ray is h (xi - 1/2) (sigma(t1) - sigma(t0)) to first order. */
static void test_per_ray_jitter_error_is_first_order(void **state)
{
    (void)state;
    ramp_scene s = ramp_scene_new(CURVATURE);
    double want = exact_transmittance(&s);
    double worst[2] = {0.0, 0.0};
    const float rates[2] = {2.0f, 8.0f};
    uint64_t rng = 9;
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 200; ++k) {
            double e = fabs(march_transmittance(&s, rates[i], DC_JITTER_PER_RAY, dct_rng_next(&rng)) - want);
            if (e > worst[i]) worst[i] = e;
        }
    /* Here sigma(t1) - sigma(t0) = 2 slope u_x, so |tau error| <= 0.8 h: a
     * fourfold rate cuts the worst error about fourfold. */
    print_message("per-ray jitter: worst |T - exact| %.3e at rate 2, %.3e at rate 8\n", worst[0], worst[1]);
    assert_true(worst[1] < worst[0] / 3.0);
    double h8 = (s.t1 - s.t0) / (8.0 * base_samples(&s));
    assert_true(worst[1] < 1.25 * want * 0.8 * h8); /* the bound, plus room for O(h^2) */
    ramp_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_midpoint_is_exact_for_a_linear_ramp),
        cmocka_unit_test(test_step_rate_multiplies_samples),
        cmocka_unit_test(test_midpoint_converges_quadratically),
        cmocka_unit_test(test_jittered_mean_converges),
        cmocka_unit_test(test_per_ray_jitter_error_is_first_order),
    };
    return cmocka_run_group_tests_name("convergence", tests, NULL, NULL);
}
