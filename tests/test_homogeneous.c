/*
 * test_homogeneous.c - the built-in "homogeneous" shader against closed
 * forms: T(d) = exp(-sigma_t d) per channel with one sample, emission
 * Le (1 - exp(-sigma_t d)) / sigma_t, the scatter probability, transforms,
 * and overlapping volumes adding their coefficients.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>

#include <cmocka.h>

#include "test_support.h"

/* Relative accuracy of a one-sample homogeneous march: float rounding only. */
#define EXACT 1e-6

static const float SIGMA_S[3] = {0.5f, 1.0f, 2.0f};
static const float SIGMA_A[3] = {0.1f, 0.2f, 0.3f};
static const float EMISSION[3] = {1.0f, 2.0f, 3.0f};

/* One committed context with one homogeneous volume and a segments buffer. */
typedef struct scene {
    dc_context *ctx;
    dc_segments *seg;
    dct_error_log log;
} scene;

static void scene_commit(scene *s)
{
    if (dc_context_commit(s->ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(s->ctx));
    assert_int_equal(dc_segments_create(s->ctx, &s->seg), DC_OK);
}

static void scene_free(scene *s)
{
    dc_segments_destroy(s->seg);
    dc_context_destroy(s->ctx);
}

static void march(scene *s, const dc_ray *ray, const dc_march_options *opt)
{
    dc_status st = dc_march(s->ctx, ray, opt, s->seg);
    if (st != DC_OK) fail_msg("dc_march: %s", dc_segments_last_error_message(s->seg));
}

static double sigma_t(int c) { return (double)SIGMA_S[c] + SIGMA_A[c]; }

/* Along +x from (-3, 0.2, -0.1) the default box [-1, 1]^3 is crossed for t in [2, 4]. */
static void test_transmittance_is_exponential_per_channel(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, NULL, 0.0f, NULL, NULL);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 0.2f, -0.1f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 17);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.step_rate = 1.0f;
    march(&s, &ray, &opt);

    /* One sample is exact: a single segment spanning the box. */
    assert_int_equal(dc_segments_count(s.seg), 1);
    dc_segment sg;
    assert_int_equal(dc_segments_get(s.seg, 0, &sg), DC_OK);
    DCT_ASSERT_CLOSE(sg.t0, 2.0, 0.0, 1e-6);
    DCT_ASSERT_CLOSE(sg.t1, 4.0, 0.0, 1e-6);
    for (int c = 0; c < 3; ++c) {
        DCT_ASSERT_CLOSE(sg.sigma_s[c], SIGMA_S[c], EXACT, 0.0);
        DCT_ASSERT_CLOSE(sg.sigma_a[c], SIGMA_A[c], EXACT, 0.0);
        DCT_ASSERT_CLOSE(sg.tau0[c], 0.0, 0.0, 1e-7);
    }
    float tmin, tmax;
    dc_segments_range(s.seg, &tmin, &tmax);
    assert_true(tmin == 0.0f && tmax == 10.0f);

    const float ts[] = {0.0f, 1.5f, 2.0f, 2.5f, 3.3f, 4.0f, 7.0f, 10.0f};
    for (size_t i = 0; i < sizeof ts / sizeof ts[0]; ++i) {
        double d = fmin(fmax((double)ts[i] - 2.0, 0.0), 2.0);
        float T[3], tau[3];
        dc_segments_transmittance(s.seg, ts[i], T);
        dc_segments_optical_depth(s.seg, ts[i], tau);
        for (int c = 0; c < 3; ++c) {
            DCT_ASSERT_CLOSE(T[c], exp(-sigma_t(c) * d), EXACT, 0.0);
            DCT_ASSERT_CLOSE(tau[c], sigma_t(c) * d, EXACT, 1e-7);
        }
    }

    /* The shadow march of the same ray agrees (no roulette: T stays above 1e-3,
     * and rr_threshold 0 turns it off anyway). */
    opt.rr_threshold = 0.0f;
    float Tsh[3];
    assert_int_equal(dc_transmittance(s.ctx, &ray, &opt, s.seg, Tsh), DC_OK);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(Tsh[c], exp(-2.0 * sigma_t(c)), EXACT, 0.0);
    /* ... and left the camera record alone. */
    assert_int_equal(dc_segments_count(s.seg), 1);
    scene_free(&s);
}

/* Direction need not be unit length: t is world distance along dir/|dir|. */
static void test_oblique_unnormalised_direction(void **state)
{
    (void)state;
    const float ss[3] = {0.2f, 0.3f, 0.45f}, sa[3] = {0.05f, 0.1f, 0.15f};
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, ss, sa, NULL, 0.0f, NULL, NULL);
    scene_commit(&s);
    const double o[3] = {-2.5, -1.2, 0.3}, dir[3] = {2.0, 1.0, -0.25};
    dc_ray ray = dct_ray((float)o[0], (float)o[1], (float)o[2], (float)dir[0], (float)dir[1],
                         (float)dir[2], 0.0f, 20.0f, 5);
    march(&s, &ray, NULL);

    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]), u[3];
    for (int k = 0; k < 3; ++k) u[k] = dir[k] / len;
    const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    double t0, t1;
    assert_true(dct_ray_box(o, u, lo, hi, &t0, &t1));
    float T[3];
    dc_segments_transmittance(s.seg, 20.0f, T);
    /* Float ray-box clipping moves each end by about one ulp of t (~5e-7), so
     * the exponent carries that much times sigma_t (<= 0.6) on top of EXACT. */
    for (int c = 0; c < 3; ++c)
        DCT_ASSERT_CLOSE(T[c], exp(-((double)ss[c] + sa[c]) * (t1 - t0)), EXACT, 1e-6);
    dc_segments_transmittance(s.seg, (float)(0.5 * (t0 + t1)), T);
    for (int c = 0; c < 3; ++c)
        DCT_ASSERT_CLOSE(T[c], exp(-((double)ss[c] + sa[c]) * 0.5 * (t1 - t0)), EXACT, 1e-6);
    scene_free(&s);
}

/* Ray origin inside the box, tmin > 0, tmax inside or infinite. */
static void test_partial_and_infinite_rays(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, NULL, 0.0f, NULL, NULL);
    scene_commit(&s);
    float T[3], tmin, tmax;

    /* From the centre along +y, starting at 0.25: 0.75 units of medium. */
    dc_ray inside = dct_ray(0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.25f, 5.0f, 1);
    march(&s, &inside, NULL);
    dc_segments_transmittance(s.seg, 0.25f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], 1.0, EXACT, 0.0);
    dc_segments_transmittance(s.seg, 5.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-0.75 * sigma_t(c)), EXACT, 0.0);

    /* tmax inside the box: only [2, 3] counts. */
    dc_ray shortray = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 3.0f, 1);
    march(&s, &shortray, NULL);
    dc_segments_range(s.seg, &tmin, &tmax);
    assert_true(tmin == 0.0f && tmax == 3.0f);
    dc_segments_transmittance(s.seg, 3.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-sigma_t(c)), EXACT, 0.0);

    /* Infinite tmax: the range is clipped to the exit at t = 4. */
    dc_ray infinite = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, INFINITY, 1);
    march(&s, &infinite, NULL);
    dc_segments_range(s.seg, &tmin, &tmax);
    DCT_ASSERT_CLOSE(tmax, 4.0, 0.0, 1e-6);
    dc_segments_transmittance(s.seg, INFINITY, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-2.0 * sigma_t(c)), EXACT, 0.0);
    float Tsh[3];
    assert_int_equal(dc_transmittance(s.ctx, &infinite, NULL, s.seg, Tsh), DC_OK);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(Tsh[c], exp(-2.0 * sigma_t(c)), EXACT, 0.0);
    scene_free(&s);
}

/* A ray that misses every volume: nothing recorded, nothing to sample. */
static void test_ray_missing_the_volume(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, EMISSION, 0.0f, NULL, NULL);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 5.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 1);
    march(&s, &ray, NULL);
    assert_int_equal(dc_segments_count(s.seg), 0);
    float T[3], Le[3];
    dc_segments_transmittance(s.seg, 10.0f, T);
    dc_segments_emission(s.seg, Le);
    for (int c = 0; c < 3; ++c) {
        assert_true(T[c] == 1.0f);
        assert_true(Le[c] == 0.0f);
    }
    assert_true(dc_segments_scatter_probability(s.seg) == 0.0f);
    assert_true(dc_segments_pdf(s.seg, 3.0f) == 0.0f);
    dc_distance_sample ds;
    assert_int_equal(dc_segments_sample_distance(s.seg, 0.5f, &ds), DC_ERROR_INVALID_OPERATION);
    float Tsh[3];
    assert_int_equal(dc_transmittance(s.ctx, &ray, NULL, s.seg, Tsh), DC_OK);
    for (int c = 0; c < 3; ++c) assert_true(Tsh[c] == 1.0f);
    scene_free(&s);
}

/* integral_0^d Le exp(-sigma_t t) dt = Le (1 - exp(-sigma_t d)) / sigma_t, and
 * Le d where sigma_t = 0. */
static void test_emission_integral(void **state)
{
    (void)state;
    const float ss[3] = {0.0f, 1.0f, 2.0f}, sa[3] = {0.0f, 0.2f, 0.3f};
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, ss, sa, EMISSION, 0.0f, NULL, NULL);
    scene_commit(&s);
    const float tmaxes[] = {10.0f, 3.25f};
    for (int i = 0; i < 2; ++i) {
        dc_ray ray = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, tmaxes[i], 3);
        march(&s, &ray, NULL);
        double d = fmin((double)tmaxes[i], 4.0) - 2.0;
        float Le[3];
        dc_segments_emission(s.seg, Le);
        for (int c = 0; c < 3; ++c) {
            double st = (double)ss[c] + sa[c];
            double want = st > 0.0 ? EMISSION[c] * (1.0 - exp(-st * d)) / st : EMISSION[c] * d;
            DCT_ASSERT_CLOSE(Le[c], want, EXACT, 0.0);
        }
    }
    scene_free(&s);
}

/* P = mean_c sigma_s,c / sigma_t,c (1 - exp(-sigma_t,c d)). */
static void test_scatter_probability_closed_form(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, NULL, 0.0f, NULL, NULL);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 3);
    march(&s, &ray, NULL);
    double want = 0.0;
    for (int c = 0; c < 3; ++c) want += SIGMA_S[c] / sigma_t(c) * (1.0 - exp(-2.0 * sigma_t(c))) / 3.0;
    DCT_ASSERT_CLOSE(dc_segments_scatter_probability(s.seg), want, EXACT, 0.0);
    scene_free(&s);
}

/* Coefficients are per world unit: a scaled and translated box is crossed
 * over its world length. */
static void test_object_to_world_transform(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dc_volume *vol = dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, NULL, 0.0f, NULL, NULL);
    /* Scale (2, 0.5, 1) then translate by (1, 0, 0): world box [-1, 3] x [-0.5, 0.5] x [-1, 1]. */
    const float m[16] = {2, 0, 0, 1, 0, 0.5f, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    assert_int_equal(dc_volume_set_transform(vol, m), DC_OK);
    scene_commit(&s);

    float lo[3], hi[3];
    assert_int_equal(dc_context_bounds(s.ctx, lo, hi), DC_OK);
    const float want_lo[3] = {-1.0f, -0.5f, -1.0f}, want_hi[3] = {3.0f, 0.5f, 1.0f};
    for (int k = 0; k < 3; ++k) {
        DCT_ASSERT_CLOSE(lo[k], want_lo[k], 0.0, 1e-6);
        DCT_ASSERT_CLOSE(hi[k], want_hi[k], 0.0, 1e-6);
    }

    float T[3];
    dc_ray along_x = dct_ray(-5.0f, 0.1f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 20.0f, 9);
    march(&s, &along_x, NULL);
    dc_segments_transmittance(s.seg, 20.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-4.0 * sigma_t(c)), EXACT, 0.0);

    dc_ray along_y = dct_ray(2.0f, -4.0f, 0.3f, 0.0f, 3.0f, 0.0f, 0.0f, 20.0f, 9);
    march(&s, &along_y, NULL);
    dc_segments_transmittance(s.seg, 20.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-1.0 * sigma_t(c)), EXACT, 0.0);

    dc_ray outside = dct_ray(3.5f, -4.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 20.0f, 9);
    march(&s, &outside, NULL);
    assert_int_equal(dc_segments_count(s.seg), 0);
    scene_free(&s);
}

/*==== Overlapping volumes ==================================================*/

/* Two coefficient sets and their sum. */
static const float A_SS[3] = {0.3f, 0.6f, 0.9f}, A_SA[3] = {0.2f, 0.1f, 0.0f},
                   A_LE[3] = {0.5f, 0.0f, 1.0f};
static const float B_SS[3] = {0.7f, 0.2f, 0.4f}, B_SA[3] = {0.0f, 0.3f, 0.5f},
                   B_LE[3] = {0.25f, 1.5f, 0.0f};

static void sum3(const float a[3], const float b[3], float out[3])
{
    for (int c = 0; c < 3; ++c) out[c] = a[c] + b[c];
}

/* Every analytic query of two records, compared at the same arguments. */
static void assert_records_equal(dc_segments *x, dc_segments *y)
{
    float tx[3], ty[3];
    dc_segments_emission(x, tx);
    dc_segments_emission(y, ty);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(tx[c], ty[c], EXACT, 0.0);
    DCT_ASSERT_CLOSE(dc_segments_scatter_probability(x), dc_segments_scatter_probability(y), EXACT, 0.0);
    for (float t = 0.0f; t <= 10.0f; t += 0.125f) {
        dc_segments_transmittance(x, t, tx);
        dc_segments_transmittance(y, t, ty);
        for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(tx[c], ty[c], EXACT, 0.0);
        DCT_ASSERT_CLOSE(dc_segments_pdf(x, t), dc_segments_pdf(y, t), EXACT, 0.0);
    }
    for (float u = 0.0f; u < 1.0f; u += 0.0625f) {
        dc_distance_sample dx, dy;
        assert_int_equal(dc_segments_sample_distance(x, u, &dx), DC_OK);
        assert_int_equal(dc_segments_sample_distance(y, u, &dy), DC_OK);
        DCT_ASSERT_CLOSE(dx.t, dy.t, EXACT, 0.0);
        DCT_ASSERT_CLOSE(dx.pdf, dy.pdf, EXACT, 0.0);
        for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(dx.weight[c], dy.weight[c], EXACT, 0.0);
    }
}

/* Two volumes filling the same box behave as one with summed coefficients. */
static void test_coincident_volumes_add(void **state)
{
    (void)state;
    float ss[3], sa[3], le[3];
    sum3(A_SS, B_SS, ss);
    sum3(A_SA, B_SA, sa);
    sum3(A_LE, B_LE, le);
    scene two = {dct_context_new(NULL), NULL, {0}}, one = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(two.ctx, A_SS, A_SA, A_LE, 0.3f, NULL, NULL);
    dct_homogeneous(two.ctx, B_SS, B_SA, B_LE, 0.3f, NULL, NULL);
    dct_homogeneous(one.ctx, ss, sa, le, 0.3f, NULL, NULL);
    scene_commit(&two);
    scene_commit(&one);
    dc_ray ray = dct_ray(-3.0f, 0.1f, 0.2f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 11);
    march(&two, &ray, NULL);
    march(&one, &ray, NULL);
    assert_records_equal(two.seg, one.seg);

    /* And both match the closed form of the summed medium. */
    float T[3];
    dc_segments_transmittance(two.seg, 10.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-2.0 * ((double)ss[c] + sa[c])), EXACT, 0.0);
    dc_distance_sample ds;
    assert_int_equal(dc_segments_sample_distance(two.seg, 0.4f, &ds), DC_OK);
    assert_true(ds.g == 0.3f || fabsf(ds.g - 0.3f) < 1e-6f); /* equal g stays g */
    for (int c = 0; c < 3; ++c) {
        DCT_ASSERT_CLOSE(ds.sigma_s[c], ss[c], EXACT, 0.0);
        DCT_ASSERT_CLOSE(ds.sigma_a[c], sa[c], EXACT, 0.0);
        DCT_ASSERT_CLOSE(ds.emission[c], le[c], EXACT, 0.0);
    }
    scene_free(&two);
    scene_free(&one);
}

/* Region r of the partial overlap along +x from x = -3: [2, 3] A, [3, 4] A + B, [4, 5] B. */
typedef struct region {
    double t0, t1, ss[3], st[3], le[3];
} region;

static void overlap_regions(region r[3])
{
    const double ends[4] = {2.0, 3.0, 4.0, 5.0};
    for (int i = 0; i < 3; ++i) {
        r[i].t0 = ends[i];
        r[i].t1 = ends[i + 1];
        int has_a = i <= 1, has_b = i >= 1;
        for (int c = 0; c < 3; ++c) {
            r[i].ss[c] = has_a * (double)A_SS[c] + has_b * (double)B_SS[c];
            r[i].st[c] = has_a * ((double)A_SS[c] + A_SA[c]) + has_b * ((double)B_SS[c] + B_SA[c]);
            r[i].le[c] = has_a * (double)A_LE[c] + has_b * (double)B_LE[c];
        }
    }
}

/* Optical depth of the partial overlap at t, channel c. */
static double overlap_tau(const region r[3], double t, int c)
{
    double tau = 0.0;
    for (int i = 0; i < 3; ++i) tau += r[i].st[c] * fmax(0.0, fmin(t, r[i].t1) - r[i].t0);
    return tau;
}

/* Two boxes overlapping in part: every query matches the piecewise closed
 * form, and the record is ordered, non-overlapping and covers [2, 5]. */
static void test_partially_overlapping_volumes(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    const float b_lo[3] = {0.0f, -1.0f, -1.0f}, b_hi[3] = {2.0f, 1.0f, 1.0f};
    dct_homogeneous(s.ctx, A_SS, A_SA, A_LE, 0.0f, NULL, NULL);
    dct_homogeneous(s.ctx, B_SS, B_SA, B_LE, 0.0f, b_lo, b_hi);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 0.0f, 0.5f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 13);
    march(&s, &ray, NULL);
    region r[3];
    overlap_regions(r);

    uint32_t n = dc_segments_count(s.seg);
    assert_true(n >= 3);
    double covered = 0.0, last_t1 = 2.0;
    for (uint32_t i = 0; i < n; ++i) {
        dc_segment sg;
        assert_int_equal(dc_segments_get(s.seg, i, &sg), DC_OK);
        assert_true(sg.t0 < sg.t1);
        assert_true(sg.t0 >= last_t1 - 1e-6);
        last_t1 = sg.t1;
        covered += sg.t1 - sg.t0;
    }
    DCT_ASSERT_CLOSE(covered, 3.0, 0.0, 1e-5);

    double P = 0.0, Le[3] = {0, 0, 0};
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) {
            double Tin = exp(-overlap_tau(r, r[i].t0, c)), x = 1.0 - exp(-r[i].st[c]);
            P += r[i].ss[c] / r[i].st[c] * Tin * x / 3.0;
            Le[c] += r[i].le[c] / r[i].st[c] * Tin * x;
        }
    DCT_ASSERT_CLOSE(dc_segments_scatter_probability(s.seg), P, EXACT, 0.0);
    float le[3];
    dc_segments_emission(s.seg, le);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(le[c], Le[c], EXACT, 0.0);

    for (double t = 0.0; t <= 10.0; t += 0.1875) {
        float T[3];
        dc_segments_transmittance(s.seg, (float)t, T);
        double pdf = 0.0;
        for (int c = 0; c < 3; ++c) {
            double Tc = exp(-overlap_tau(r, t, c));
            DCT_ASSERT_CLOSE(T[c], Tc, EXACT, 0.0);
            for (int i = 0; i < 3; ++i)
                if (t > r[i].t0 && t < r[i].t1) pdf += r[i].ss[c] * Tc / 3.0 / P;
        }
        if (fabs(t - 2.0) > 1e-3 && fabs(t - 3.0) > 1e-3 && fabs(t - 4.0) > 1e-3 && fabs(t - 5.0) > 1e-3)
            DCT_ASSERT_CLOSE(dc_segments_pdf(s.seg, (float)t), pdf, EXACT, 0.0);
    }
    scene_free(&s);
}

/* More steps than needed change nothing in a constant medium. */
static void test_step_rate_does_not_change_a_constant_medium(void **state)
{
    (void)state;
    scene s = {dct_context_new(NULL), NULL, {0}};
    dct_homogeneous(s.ctx, SIGMA_S, SIGMA_A, EMISSION, 0.0f, NULL, NULL);
    scene_commit(&s);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.step_rate = 7.5f;
    dc_ray ray = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 21);
    march(&s, &ray, &opt);
    assert_true(dc_segments_count(s.seg) >= 7);
    float T[3], Le[3];
    dc_segments_transmittance(s.seg, 10.0f, T);
    dc_segments_emission(s.seg, Le);
    for (int c = 0; c < 3; ++c) {
        /* Summing the optical depth over ~8 steps adds a few float roundings. */
        DCT_ASSERT_CLOSE(T[c], exp(-2.0 * sigma_t(c)), 4.0 * EXACT, 0.0);
        DCT_ASSERT_CLOSE(Le[c], EMISSION[c] * (1.0 - exp(-2.0 * sigma_t(c))) / sigma_t(c), 4.0 * EXACT, 0.0);
    }
    scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_transmittance_is_exponential_per_channel),
        cmocka_unit_test(test_oblique_unnormalised_direction),
        cmocka_unit_test(test_partial_and_infinite_rays),
        cmocka_unit_test(test_ray_missing_the_volume),
        cmocka_unit_test(test_emission_integral),
        cmocka_unit_test(test_scatter_probability_closed_form),
        cmocka_unit_test(test_object_to_world_transform),
        cmocka_unit_test(test_coincident_volumes_add),
        cmocka_unit_test(test_partially_overlapping_volumes),
        cmocka_unit_test(test_step_rate_does_not_change_a_constant_medium),
    };
    return cmocka_run_group_tests_name("homogeneous", tests, NULL, NULL);
}
