/*
 * test_harness.c - the benchmark's own parts checked against closed forms,
 * so that its figures measure the library and not a mistake of the harness:
 * light sampling (sphere, point and spot lights; the pdf lights_pdf gives
 * against the one lights_sample draws with), film stratification, the
 * renderer's paths of all orders (roulette and the cap; the library's own
 * free flight is tested in tests/test_free_flight.c), exact step counts of
 * the test medium, the reference-noise correction of the RMSE, the bound on
 * a reference's bias, the timing shim (spans and phase forwarded too), the
 * dense copy of a grid shader (exact for a linear field), the counting
 * allocator, and the shadow section's parts (its rays, their exact values
 * and cache, the error figures per lookup, the render settings' shadow
 * estimator). (make check-bench; the benchmark itself is `make bench` and
 * never part of `make check`.)
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "counting_allocator.h"
#include "dense_copy_shader.h"
#include "dense_shader.h"
#include "film_samples.h"
#include "ground_truth.h"
#include "image.h"
#include "lights.h"
#include "render.h"
#include "scene.h"
#include "shader_params.h"
#include "shadow_rays.h"
#include "sweep.h"
#include "timed_shader.h"

#define PI 3.14159265358979323846

static const bench_paths no_paths = {".", ".", ".", NULL, NULL, NULL, NULL, NULL, NULL};

/* The parameter interval [*t0, *t1] (t >= 0) where o + t d lies in the box. */
static int dct_ray_box_harness(const double o[3], const double d[3], const double lo[3], const double hi[3],
                               double *t0, double *t1)
{
    double a = 0.0, b = INFINITY;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (o[k] < lo[k] || o[k] > hi[k]) return 0;
            continue;
        }
        double n = (lo[k] - o[k]) / d[k], f = (hi[k] - o[k]) / d[k];
        if (n > f) {
            const double x = n;
            n = f;
            f = x;
        }
        if (n > a) a = n;
        if (f < b) b = f;
    }
    *t0 = a;
    *t1 = b;
    return a < b;
}

/* The scene's lights as the library's set (bench/lights.c), in a context
 * of their own. */
typedef struct lit {
    dc_context *ctx;
    dc_lights *lights;
} lit;

static lit make_lights(const light_set *set, int mis)
{
    lit l = {NULL, NULL};
    assert_int_equal(dc_context_create(NULL, &l.ctx), DC_OK);
    assert_int_equal(light_set_create(set, l.ctx, mis, &l.lights), DC_OK);
    return l;
}

static void free_lights(lit *l)
{
    dc_lights_destroy(l->lights);
    dc_context_destroy(l->ctx);
}

static int sample(const lit *l, const float P[3], const float u[3], dc_light_query *q)
{
    memset(q, 0, sizeof *q);
    q->struct_size = (uint32_t)sizeof *q;
    return dc_lights_sample(l->lights, P, 0.0f, u, q);
}

/* A sphere light seen from P: Monte Carlo irradiance on a surface facing it
 * against pi L R^2 / d^2, and every sampled distance lands on the sphere. */
static void test_sphere_light_irradiance(void **state)
{
    (void)state;
    light_set set = {0};
    const float centre[3] = {1, 2, 3}, L[3] = {2, 2, 2};
    assert_true(light_set_add_sphere(&set, centre, 0.5f, L));
    lit lights = make_lights(&set, 1);
    const float P[3] = {1, 2, -1}; /* d = 4 along +z */
    const int n = 200000;
    double E = 0.0;
    for (int i = 0; i < n; ++i) {
        const float u[3] = {dc_random_uniform(1, 0, (uint32_t)i), dc_random_uniform(1, 1, (uint32_t)i),
                            dc_random_uniform(1, 2, (uint32_t)i)};
        dc_light_query s;
        assert_int_equal(sample(&lights, P, u, &s), 1);
        assert_int_equal(s.flags & DC_LIGHT_DELTA, 0);
        assert_true(s.radiance[0] == 2.0f); /* the sphere's radiance, not divided by the pdf */
        E += s.radiance[0] / s.pdf * s.dir[2] / n;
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
    free_lights(&lights);
}

/* The choice among lights keeps the sum over lights unbiased:
 * E[radiance / pdf] = sum of L_k Omega_k (spheres) + I / d^2 (points) +
 * I f / d^2 (spots). */
static void test_light_choice_unbiased(void **state)
{
    (void)state;
    light_set set = {0};
    const float c0[3] = {0, 0, 5}, c1[3] = {0, 9, 0}, c2[3] = {-3, 0, 0};
    const float L0[3] = {1, 0.5f, 0.25f}, L1[3] = {4, 4, 4}, I2[3] = {3, 1, 2};
    light_set_add_sphere(&set, c0, 1.0f, L0);
    light_set_add_sphere(&set, c1, 2.0f, L1);
    light_set_add_point(&set, c2, I2);
    /* A spot at (4, 0, 0) shining along -x: P lies 2 degrees off its axis,
     * between the inner (1 degree) and outer (3 degrees) cones. */
    const float c3[3] = {4, 0, 0}, I3[3] = {2, 5, 1};
    const float a3[3] = {-cosf((float)(2 * PI / 180)), sinf((float)(2 * PI / 180)), 0};
    assert_true(light_set_add_spot(&set, c3, a3, I3, 1.0f, 3.0f));
    lit lights = make_lights(&set, 1);
    const double x = (cos(2 * PI / 180) - cos(3 * PI / 180)) / (cos(1 * PI / 180) - cos(3 * PI / 180));
    const double f3 = x * x * (3 - 2 * x);
    const float P[3] = {0, 0, 0};
    const int n = 400000;
    double sum[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        const float u[3] = {dc_random_uniform(2, 0, (uint32_t)i), dc_random_uniform(2, 1, (uint32_t)i),
                            dc_random_uniform(2, 2, (uint32_t)i)};
        dc_light_query s;
        if (!sample(&lights, P, u, &s)) continue;
        assert_true(s.pdf > 0.0f);
        for (int c = 0; c < 3; ++c) sum[c] += s.radiance[c] / s.pdf / n;
    }
    const double omega0 = 2 * PI * (1 - sqrt(1 - 1.0 / 25)), omega1 = 2 * PI * (1 - sqrt(1 - 4.0 / 81));
    for (int c = 0; c < 3; ++c) {
        const double exact = L0[c] * omega0 + L1[c] * omega1 + I2[c] / 9.0 + I3[c] * f3 / 16.0;
        assert_true(fabs(sum[c] / exact - 1.0) < 5e-3);
    }
    free_lights(&lights);
}

/* A spot light: a delta light whose radiance is I f / r^2 with f the
 * smoothstep falloff between its cones (1 inside the inner one, 0 outside
 * the outer one, the half-angles in degrees as the bench gives them);
 * where it does not shine it is never chosen, and the pdf it reports is
 * the probability of choosing it. */
static void test_spot_light(void **state)
{
    (void)state;
    light_set set = {0};
    const float pos[3] = {0, 2, 0}, down[3] = {0, -3, 0}, I[3] = {6, 3, 1.5f};
    assert_false(light_set_add_spot(&set, pos, down, I, 10.0f, 5.0f)); /* inner > outer */
    assert_true(light_set_add_spot(&set, pos, down, I, 5.0f, 10.0f));
    lit lights = make_lights(&set, 1);
    const float u[3] = {0.3f, 0.6f, 0.9f};
    /* On the axis, 2 below the light. */
    const float on_axis[3] = {0, 0, 0};
    dc_light_query q;
    assert_int_equal(sample(&lights, on_axis, u, &q), 1);
    assert_int_equal(q.flags & DC_LIGHT_DELTA, DC_LIGHT_DELTA);
    assert_true(fabsf(q.pdf - 1.0f) < 1e-6f);
    assert_true(fabsf(q.distance - 2.0f) < 1e-6f && fabsf(q.dir[1] - 1.0f) < 1e-6f);
    for (int c = 0; c < 3; ++c) assert_true(fabsf(q.radiance[c] - I[c] / 4.0f) < 1e-5f * I[c]);
    /* Between the cones, at 7.5 degrees off the axis: the smoothstep's middle. */
    const float r = 2.0f, ang = (float)(7.5 * PI / 180);
    const float between[3] = {r * sinf(ang), 2.0f - r * cosf(ang), 0};
    const double cx = (cos(7.5 * PI / 180) - cos(10 * PI / 180)) / (cos(5 * PI / 180) - cos(10 * PI / 180));
    const double f = cx * cx * (3 - 2 * cx);
    assert_int_equal(sample(&lights, between, u, &q), 1);
    for (int c = 0; c < 3; ++c) assert_true(fabs(q.radiance[c] - I[c] * f / 4.0) < 1e-4 * I[c]);
    /* Outside the outer cone it gives nothing, and with a point light
     * beside it, the point light is always the one chosen there. */
    const float outside[3] = {1.0f, 0.0f, 0.0f};
    assert_int_equal(sample(&lights, outside, u, &q), 0);
    free_lights(&lights);
    const float lamp[3] = {3, 0, 0}, I2[3] = {1, 1, 1};
    light_set_add_point(&set, lamp, I2);
    lights = make_lights(&set, 1);
    for (int i = 0; i < 64; ++i) {
        const float ui[3] = {((float)i + 0.5f) / 64.0f, 0.5f, 0.5f};
        assert_int_equal(sample(&lights, outside, ui, &q), 1);
        assert_true(fabsf(q.dir[0] - 1.0f) < 1e-6f && fabsf(q.pdf - 1.0f) < 1e-6f);
        for (int c = 0; c < 3; ++c) assert_true(fabsf(q.radiance[c] - 0.25f) < 1e-6f);
    }
    assert_false(light_set_has_area(&set));
    assert_true(dc_lights_hit(lights.lights, outside, 0.0f, q.dir, &q, 1) == 0); /* delta lights are never reached */
    free_lights(&lights);
}

/* dc_lights_hit() reports what dc_lights_sample() drew: for every sphere
 * light sample, the same light, distance, radiance and pdf along its
 * direction; over all directions the pdf integrates to the probability of
 * choosing a sphere light (the choice: in proportion to the light each
 * brings, L times the solid angle of a sphere, I / d^2 of a point). */
static void test_light_pdf_matches_sample(void **state)
{
    (void)state;
    light_set set = {0};
    const float c0[3] = {0, 0, 5}, c1[3] = {0, 6, 1}, c2[3] = {-3, 0, 0}, c3[3] = {4, -1, 0};
    const float L0[3] = {1, 0.5f, 0.25f}, L1[3] = {4, 4, 4}, I2[3] = {3, 1, 2}, L3[3] = {0.5f, 2, 1};
    light_set_add_sphere(&set, c0, 1.0f, L0);
    light_set_add_sphere(&set, c1, 2.0f, L1);
    light_set_add_point(&set, c2, I2);
    light_set_add_sphere(&set, c3, 0.5f, L3);
    assert_true(light_set_has_area(&set));
    lit lights = make_lights(&set, 1);
    const float P[3] = {0.2f, -0.1f, 0.3f};
    int spheres = 0;
    for (int i = 0; i < 20000; ++i) {
        const float u[3] = {dc_random_uniform(3, 0, (uint32_t)i), dc_random_uniform(3, 1, (uint32_t)i),
                            dc_random_uniform(3, 2, (uint32_t)i)};
        dc_light_query s, q;
        if (!sample(&lights, P, u, &s) || (s.flags & DC_LIGHT_DELTA)) continue;
        ++spheres;
        assert_int_equal(dc_lights_hit(lights.lights, P, 0.0f, s.dir, &q, 1), 1);
        assert_int_equal(q.flags & DC_LIGHT_DELTA, 0);
        assert_true(fabsf(q.distance - s.distance) < 1e-4f * s.distance);
        assert_true(fabsf(q.pdf - s.pdf) < 1e-4f * s.pdf);
        for (int c = 0; c < 3; ++c) assert_true(q.radiance[c] == s.radiance[c]);
    }
    assert_true(spheres > 10000);
    /* Uniform directions: E[4 pi pdf(dir)] = the choice probability of the
     * three spheres (their cones do not overlap from P). */
    double w[4], total = 0.0, want = 0.0;
    for (int k = 0; k < 4; ++k) {
        const light *l = &set.lights[k];
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) d2 += (l->position[a] - P[a]) * (l->position[a] - P[a]);
        const double avg = (l->value[0] + l->value[1] + l->value[2]) / 3.0;
        const double omega = 2 * PI * (1 - sqrt(1 - (double)l->radius * l->radius / d2));
        w[k] = l->kind == LIGHT_SPHERE ? avg * omega : avg / d2;
        total += w[k];
    }
    for (int k = 0; k < 4; ++k) want += set.lights[k].kind == LIGHT_SPHERE ? w[k] / total : 0.0;
    const int n = 400000;
    double acc = 0.0;
    for (int i = 0; i < n; ++i) {
        const float z = 1.0f - 2.0f * dc_random_uniform(4, 0, (uint32_t)i);
        const float phi = (float)(2 * PI) * dc_random_uniform(4, 1, (uint32_t)i);
        const float rho = sqrtf(fmaxf(0.0f, 1.0f - z * z));
        const float dir[3] = {rho * cosf(phi), rho * sinf(phi), z};
        dc_light_query q[4];
        const uint32_t hits = dc_lights_hit(lights.lights, P, 0.0f, dir, q, 4);
        for (uint32_t k = 0; k < hits; ++k) acc += 4.0 * PI * q[k].pdf / n;
    }
    assert_true(fabs(acc / want - 1.0) < 0.03);
    free_lights(&lights);
}

/* Mean and standard error of render_sample() over n seeds of one ray. */
static void ray_mean(const renderer *r, const render_settings *rs, const dc_ray *ray, int n, double *mean,
                     double *se)
{
    double sum = 0.0, sum2 = 0.0;
    dc_ray rr = *ray;
    for (int i = 0; i < n; ++i) {
        rr.seed = bench_hash((uint64_t)i + 1);
        float L[3];
        assert_int_equal(render_sample(r, 0, rs, &rr, L), DC_OK);
        sum += L[1];
        sum2 += (double)L[1] * L[1];
    }
    *mean = sum / n;
    *se = sqrt(fmax(0.0, sum2 / n - *mean * *mean) / (n - 1));
}

/* The renderer's decoupled variants agree on a homogeneous box lit by a
 * sphere light, a point light and a spot light: light sampling alone,
 * light sampling MIS'd with phase sampling through lights_pdf(), and
 * equiangular distances (each within 4 standard errors of the plain one). */
static void test_renderer_variants_agree(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_HOMOGENEOUS, 0, 1.0f, 0.8f, 0.6f, 0, NULL, 0, 0.0f, 0};
    assert_int_equal(scene_create(&sc, &no_paths, &so), DC_OK);
    const float sphere[3] = {0.0f, 1.6f, 0.2f}, Ls[3] = {3, 3, 3};
    const float point[3] = {0.5f, -0.4f, 0.1f}, Ip[3] = {0.2f, 0.2f, 0.2f};
    const float spot[3] = {-1.5f, 0.0f, 0.0f}, axis[3] = {1, 0, 0}, Is[3] = {2, 2, 2};
    light_set_add_sphere(&sc.lights, sphere, 0.5f, Ls);
    light_set_add_point(&sc.lights, point, Ip);
    light_set_add_spot(&sc.lights, spot, axis, Is, 8.0f, 12.0f);
    renderer r;
    assert_int_equal(renderer_create(&r, &sc, 1), DC_OK);
    render_settings rs;
    render_settings_init(&rs);
    rs.light_samples = 4;
    const dc_ray ray = {{0.1f, 0.0f, -3.0f}, {0, 0, 1}, 0.0f, INFINITY, 0.0f, 1};
    double m0, s0, m1, s1, m2, s2;
    ray_mean(&r, &rs, &ray, 40000, &m0, &s0);
    rs.light_mis = 1;
    ray_mean(&r, &rs, &ray, 40000, &m1, &s1);
    rs.light_mis = 0;
    rs.distance_sampling = DC_DISTANCE_EQUIANGULAR;
    ray_mean(&r, &rs, &ray, 40000, &m2, &s2);
    print_message("plain %.5f +- %.5f, light/phase MIS %.5f +- %.5f, equiangular %.5f +- %.5f\n", m0, s0, m1, s1,
                  m2, s2);
    assert_true(m0 > 0.0);
    assert_true(fabs(m1 - m0) < 4.0 * sqrt(s0 * s0 + s1 * s1));
    assert_true(fabs(m2 - m0) < 4.0 * sqrt(s0 * s0 + s2 * s2));
    renderer_destroy(&r);
    scene_destroy(&sc);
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

/* All orders of scattering in an emitting homogeneous medium (sigma_s 6,
 * sigma_a 2, emission Le 1 per unit length), seen from its centre: the
 * radiance of paths with up to K bounces is (Le / sigma_t) sum_{k<=K} a^k
 * (albedo a, whatever the phase function), Le / sigma_a for all orders.
 * The box reaches 32 optical depths from the centre, so what leaks out is
 * far below the test's noise. Both path continuations (the decoupled
 * record, and free flight for the unbiased estimator) must agree with it:
 * with the hard cap alone, and ended by Russian roulette (whose
 * unbiasedness this checks), with the cap at 64 bounces (a^65 < 1e-8). */
static void test_paths_all_orders(void **state)
{
    (void)state;
    scene sc;
    memset(&sc, 0, sizeof sc);
    assert_int_equal(dc_context_create(NULL, &sc.ctx), DC_OK);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(sc.ctx, "homogeneous", &vol), DC_OK);
    const float ss[3] = {6, 6, 6}, sa[3] = {2, 2, 2}, le[3] = {1, 1, 1};
    const float lo[3] = {-4, -4, -4}, hi[3] = {4, 4, 4};
    assert_int_equal(dc_volume_set_color(vol, "sigma_s", ss), DC_OK);
    assert_int_equal(dc_volume_set_color(vol, "sigma_a", sa), DC_OK);
    assert_int_equal(dc_volume_set_color(vol, "emission", le), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "g", 0.5f), DC_OK);
    assert_int_equal(dc_volume_set_vector(vol, "lower", lo), DC_OK);
    assert_int_equal(dc_volume_set_vector(vol, "upper", hi), DC_OK);
    assert_int_equal(dc_context_commit(sc.ctx), DC_OK); /* no lights: emission only */
    renderer r;
    assert_int_equal(renderer_create(&r, &sc, 1), DC_OK);
    static const struct {
        dc_estimator est;
        int max_bounces, roulette_depth;
    } runs[] = {{DC_ESTIMATOR_DECOUPLED, 2, 0},  {DC_ESTIMATOR_REFERENCE, 2, 0},
                {DC_ESTIMATOR_DECOUPLED, 64, 1}, {DC_ESTIMATOR_REFERENCE, 64, 1},
                {DC_ESTIMATOR_DECOUPLED, 64, 3}};
    const double a = 0.75, sigma_t = 8.0;
    const dc_ray ray = {{0.0f, 0.0f, 0.0f}, {0.3f, -0.2f, 1.0f}, 0.0f, INFINITY, 0.0f, 1};
    for (size_t i = 0; i < sizeof runs / sizeof runs[0]; ++i) {
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = runs[i].est;
        rs.max_bounces = runs[i].max_bounces;
        rs.roulette_depth = runs[i].roulette_depth;
        rs.indirect_rate = 0.5f;
        double exact = 0.0;
        for (int k = 0; k <= rs.max_bounces; ++k) exact += pow(a, k) / sigma_t;
        double mean, se;
        ray_mean(&r, &rs, &ray, 40000, &mean, &se);
        print_message("%s, cap %d, roulette from %d: %.5f +- %.5f, closed form %.5f\n",
                      rs.estimator == DC_ESTIMATOR_REFERENCE ? "free flight" : "record", rs.max_bounces,
                      rs.roulette_depth, mean, se, exact);
        /* Without roulette the record's paths are exact here (every weight
         * is the albedo), hence the small absolute tolerance. */
        assert_true(se < 0.01 * exact);
        assert_true(fabs(mean - exact) < 4.0 * se + 1e-5 * exact);
    }
    renderer_destroy(&r);
    scene_destroy(&sc);
}

/* The dense test medium: N = samples x rate steps on every camera and
 * shadow ray, and a fine march's optical depth matches a quadrature. */
static void test_dense_step_counts(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_DENSE, 25, 1.0f, 0.8f, 0.0f, 0, NULL, 0, 0.0f, 0};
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

/* The sweeps' shadow factor: the shadow rays of both marching estimators
 * take that share of the camera ray's steps (the dense test medium steps
 * every ray exactly samples x rate times). */
static void test_shadow_factor(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_DENSE, 25, 0.2f, 0.8f, 0.0f, 0, NULL, 0, 0.0f, 0};
    assert_int_equal(scene_create(&sc, &no_paths, &so), DC_OK);
    const float point[3] = {0.0f, 3.0f, 0.0f}, I[3] = {1, 1, 1};
    light_set_add_point(&sc.lights, point, I);
    renderer r;
    assert_int_equal(renderer_create(&r, &sc, 1), DC_OK);
    const dc_estimator kinds[2] = {DC_ESTIMATOR_DECOUPLED, DC_ESTIMATOR_BRUTE_FORCE};
    const float factors[3] = {1.0f, 0.5f, 0.25f};
    for (int e = 0; e < 2; ++e)
        for (int f = 0; f < 3; ++f) {
            render_settings rs;
            render_settings_init(&rs);
            rs.estimator = kinds[e];
            rs.step_rate = 4.0f;
            rs.shadow_factor = factors[f];
            rs.light_samples = 3;
            dc_segments_reset_stats(r.seg[0]);
            const dc_ray ray = {{0.3f, -0.2f, 3.0f}, {0, 0, -1}, 0.0f, INFINITY, 0.0f, 7};
            float L[3];
            assert_int_equal(render_sample(&r, 0, &rs, &ray, L), DC_OK);
            dc_stats st;
            dc_segments_stats(r.seg[0], &st);
            assert_true(L[1] > 0.0f);
            assert_int_equal(st.steps, 100);
            assert_true(st.shadow_rays > 0);
            assert_int_equal(st.shadow_points, st.shadow_rays * (uint64_t)(100 * factors[f]));
        }
    renderer_destroy(&r);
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

/* The reference's bias against the unbiased check: the RMS difference with
 * both noises taken out, and its bound, two standard errors above it. With
 * squared differences beyond the noises of 0.01 and 0.03 in equal numbers,
 * their mean is 0.02 and their spread 0.01, so the bound is
 * sqrt(0.02 + 2 * 0.01 / sqrt(n)) over the mean. */
static void test_reference_bias_bound(void **state)
{
    (void)state;
    ground_truth gt;
    memset(&gt, 0, sizeof gt);
    assert_true(image_create(&gt.ref, 4, 2));
    assert_true(image_create(&gt.check, 4, 2));
    gt.ref.samples = gt.check.samples = 1;
    gt.ref.var_mean = (double *)calloc(24, sizeof(double));
    gt.check.var_mean = (double *)calloc(24, sizeof(double));
    for (int i = 0; i < 24; ++i) {
        const double excess = i % 2 ? 0.03 : 0.01;
        gt.ref.var_mean[i] = 0.001;
        gt.check.var_mean[i] = 0.004;
        gt.check.sum[i] = 2.0;
        gt.ref.sum[i] = 2.0 + (i % 4 < 2 ? 1.0 : -1.0) * sqrt(excess + 0.005);
    }
    ground_truth_compare(&gt);
    const double mean_ref = image_mean(&gt.ref);
    assert_true(fabs(gt.rms_bias - sqrt(0.02) / mean_ref) < 1e-12);
    assert_true(fabs(gt.rms_bias_bound - sqrt(0.02 + 2.0 * 0.01 / sqrt(24.0)) / mean_ref) < 1e-12);
    ground_truth_destroy(&gt);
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
    scene_options so = {MEDIUM_DENSE, 25, 1.0f, 0.8f, 0.0f, 0, &alloc, 0, 0.0f, 0};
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

/* A shader with spans() and phase() (ABI 1.1), the homogeneous one: the
 * shim forwards both, so the timed march equals the plain one. */
static void test_timed_shader_forwards_spans(void **state)
{
    (void)state;
    scene plain, timed;
    scene_options so = {MEDIUM_HOMOGENEOUS, 0, 1.0f, 0.8f, 0.3f, 0, NULL, 0, 0.0f, 0};
    assert_int_equal(scene_create(&plain, &no_paths, &so), DC_OK);
    so.timed = 1;
    assert_int_equal(scene_create(&timed, &no_paths, &so), DC_OK);
    dc_segments *a, *b;
    assert_int_equal(dc_segments_create(plain.ctx, &a), DC_OK);
    assert_int_equal(dc_segments_create(timed.ctx, &b), DC_OK);
    const dc_ray r = {{0.3f, -0.2f, 3.0f}, {0, 0, -1}, 0.0f, INFINITY, 0.0f, 5};
    dc_march_options mo;
    dc_march_options_init(&mo);
    mo.step_rate = 10.0f;
    assert_int_equal(dc_march(plain.ctx, &r, &mo, a), DC_OK);
    assert_int_equal(dc_march(timed.ctx, &r, &mo, b), DC_OK);
    assert_true(dc_segments_count(a) > 0);
    assert_int_equal(dc_segments_count(a), dc_segments_count(b));
    for (uint32_t i = 0; i < dc_segments_count(a); ++i) {
        dc_segment x, y;
        dc_segments_get(a, i, &x);
        dc_segments_get(b, i, &y);
        assert_memory_equal(&x, &y, sizeof x);
    }
    assert_true(timed.timed.spans_calls > 0);
    dc_segments_destroy(a);
    dc_segments_destroy(b);
    scene_destroy(&plain);
    scene_destroy(&timed);
}

/* A grid-like test shader for the dense copy: the box [0, 2] x [0, 1] x
 * [0, 1] in voxels of 1/8, extinction linear in position. */
static float ramp_sigma_t(float x, float y, float z) { return 1.0f + 2.0f * x + 3.0f * y + 4.0f * z; }

static dc_status ramp_init(const dc_init_args *args)
{
    *args->instance = NULL;
    return DC_OK;
}

static dc_status ramp_bounds(const dc_bounds_args *args)
{
    const float hi[3] = {2, 1, 1};
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = 0.0f;
        args->upper[k] = hi[k];
    }
    return DC_OK;
}

static uint32_t ramp_samples(const dc_interval_args *args)
{
    const float *d = args->dir;
    const double voxels = 8.0 * (args->t1 - args->t0) * sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    return (uint32_t)ceil(voxels - 1e-4);
}

static void ramp_eval(const dc_eval_args *args)
{
    for (uint32_t i = 0; i < args->count; ++i) {
        const float st = ramp_sigma_t(args->px[i], args->py[i], args->pz[i]);
        for (int c = 0; c < 3; ++c) {
            args->out.sigma_s[c][i] = 0.75f * st;
            args->out.sigma_a[c][i] = 0.25f * st;
        }
        args->out.g[i] = 0.5f;
    }
}

/* Trilinear interpolation reproduces a linear field exactly: the dense
 * copy of the ramp returns it at any point inside, with its albedo and g,
 * and makes as many nodes as samples() counts voxels (17 x 9 x 9). */
static void test_dense_copy_linear_field(void **state)
{
    (void)state;
    static const dc_shader_desc ramp = {DC_ABI_HEADER(dc_shader_desc), "ramp", NULL, 0, NULL, 0, ramp_init, NULL,
                                        ramp_bounds, ramp_samples, ramp_eval, NULL, NULL, NULL};
    static dense_copy_shader copy;
    dense_copy_shader_init(&copy, &ramp);
    shader_instance si;
    assert_int_equal(shader_instance_create(&copy.desc, NULL, 0, &si), DC_OK);
    assert_int_equal(copy.nodes, 17 * 9 * 9);
    enum { N = 64 };
    float px[N], py[N], pz[N], t[N], out[10][N];
    for (int i = 0; i < N; ++i) {
        px[i] = 2.0f * dc_random_uniform(7, 0, (uint32_t)i);
        py[i] = dc_random_uniform(7, 1, (uint32_t)i);
        pz[i] = dc_random_uniform(7, 2, (uint32_t)i);
        t[i] = 0.0f;
    }
    const float dir[3] = {1, 0, 0};
    dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), si.instance, N, px, py, pz, t, dir, 0.0f,
                      {{out[0], out[1], out[2]}, {out[3], out[4], out[5]}, {out[6], out[7], out[8]}, out[9]}, 0};
    copy.desc.eval(&a);
    for (int i = 0; i < N; ++i) {
        const float st = ramp_sigma_t(px[i], py[i], pz[i]);
        for (int c = 0; c < 3; ++c) {
            assert_true(fabsf(out[c][i] - 0.75f * st) <= 1e-5f * st);
            assert_true(fabsf(out[3 + c][i] - 0.25f * st) <= 1e-5f * st);
        }
        assert_true(out[9][i] == 0.5f);
    }
    shader_instance_destroy(&si);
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

/* The shadow section's parts: its rays start inside the medium and end at
 * the light, their exact values match the closed form of a homogeneous
 * box, the cache refuses another key, the error figures of synthetic
 * estimates are what they were made with, and a render's shadow
 * estimator reaches the library. */
static void test_shadow_section_parts(void **state)
{
    (void)state;
    scene sc;
    scene_options so = {MEDIUM_HOMOGENEOUS, 0, 1.5f, 0.8f, 0.0f, 0, NULL, 0, 0.0f, 0};
    assert_int_equal(scene_create(&sc, &no_paths, &so), DC_OK);
    const float pos[3] = {0.0f, 0.0f, -4.0f}, at[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    camera_look_at(&sc.cam, 0, pos, at, up, 30.0f, 1.0f);
    const float lamp[3] = {0.5f, 4.0f, 0.0f}, I[3] = {1, 1, 1};
    light_set_add_point(&sc.lights, lamp, I);
    shadow_set set;
    assert_true(shadow_set_build(&set, &sc, 8, 8, 100, 42));
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(sc.ctx, &seg), DC_OK);
    for (int i = 0; i < set.count; ++i) {
        const dc_ray *r = &set.rays[i];
        double o[3], d[3];
        for (int k = 0; k < 3; ++k) {
            o[k] = r->org[k];
            d[k] = r->dir[k];
            assert_true(r->org[k] >= -1.0001f && r->org[k] <= 1.0001f);
            assert_true(fabs(r->org[k] + r->tmax * r->dir[k] - lamp[k]) < 1e-4);
        }
        const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
        double t0 = 0.0, t1 = 0.0;
        assert_true(dct_ray_box_harness(o, d, lo, hi, &t0, &t1));
        float T[3];
        assert_int_equal(dc_transmittance(sc.ctx, r, NULL, seg, T), DC_OK);
        set.exact[i] = T[0];
        assert_true(fabs(T[0] - exp(-1.5 * (t1 - t0))) < 2e-6);
    }
    /* The cache: back as saved, and not under another key. */
    char path[256];
    snprintf(path, sizeof path, "test_shadow_exact_%d.bin", (int)getpid());
    assert_true(shadow_exact_save(&set, path, "key one"));
    const double first = set.exact[0];
    set.exact[0] = -1.0;
    assert_false(shadow_exact_load(&set, path, "key two"));
    assert_true(shadow_exact_load(&set, path, "key one"));
    assert_true(set.exact[0] == first);
    remove(path);

    /* Synthetic estimates: ray i's mean is exact + 0.2, its values spread
     * by +-0.1 (variance 0.01 n / (n - 1) as estimated), 1000 rays. */
    shadow_sums sums;
    assert_true(shadow_sums_create(&sums, 1000));
    double *exact = (double *)calloc(1000, sizeof *exact);
    assert_non_null(exact);
    const uint32_t n = 10;
    for (int i = 0; i < 1000; ++i) {
        exact[i] = 0.001 * i;
        for (uint32_t k = 0; k < n; ++k) {
            const double v = exact[i] + 0.2 + (k & 1 ? 0.1 : -0.1);
            sums.sum[i] += v;
            sums.sum2[i] += v * v;
        }
    }
    sums.per_ray = n;
    sums.lookups = 1000 * n * 7;
    shadow_error e = shadow_error_of(&sums, exact);
    const double var = 0.01 * n / (n - 1.0);
    print_message("synthetic: bias^2 %.6g (made %.6g less the mean's noise %.3g), variance %.4g (made %.4g), %.1f "
                  "lookups\n",
                  e.bias2, 0.04, var / n, e.variance, var, e.lookups);
    assert_true(fabs(e.variance - var) < 1e-12 && e.lookups == 7.0);
    assert_true(fabs(e.bias2 - (0.04 - var / n)) < 1e-9);
    /* No bias: the square's estimate is the mean's noise, cut to 0. */
    for (int i = 0; i < 1000; ++i) {
        sums.sum[i] -= 0.2 * n;
        sums.sum2[i] = 0.0;
        for (uint32_t k = 0; k < n; ++k) {
            const double v = exact[i] + (k & 1 ? 0.1 : -0.1);
            sums.sum2[i] += v * v;
        }
    }
    assert_true(shadow_error_of(&sums, exact).bias2 == 0.0);
    /* Lookups to an RMSE: at least one estimate, else lookups x V / (e^2 - B^2). */
    const shadow_error f = {1e-4, 0.0, 0.0, 0.01, 10.0, sqrt(1e-4 + 0.01), 0.0, 0.0};
    assert_true(fabs(shadow_lookups_to(&f, 0.05) - 10.0 * 0.01 / (0.0025 - 1e-4)) < 1e-9);
    assert_true(shadow_lookups_to(&f, 0.5) == 10.0);
    assert_true(isinf(shadow_lookups_to(&f, 0.005)));
    free(exact);
    shadow_sums_destroy(&sums);

    /* The render settings' shadow estimator: exact on this box either way,
     * but unbiased ray marching evaluates its combs. */
    renderer r;
    assert_int_equal(renderer_create(&r, &sc, 1), DC_OK);
    float L[2][3];
    uint64_t points[2];
    for (int m = 0; m < 2; ++m) {
        render_settings rs;
        render_settings_init(&rs);
        rs.light_samples = 4;
        rs.shadow_transmittance = m ? DC_TRANSMITTANCE_UNBIASED_MARCH : DC_TRANSMITTANCE_MARCH;
        dc_segments_reset_stats(r.seg[0]);
        const dc_ray ray = {{0.1f, 0.2f, -4.0f}, {0, 0, 1}, 0.0f, INFINITY, 0.0f, 99};
        assert_int_equal(render_sample(&r, 0, &rs, &ray, L[m]), DC_OK);
        dc_stats st;
        dc_segments_stats(r.seg[0], &st);
        assert_int_equal(st.shadow_rays, 4);
        points[m] = st.shadow_points;
    }
    print_message("render: radiance %.6f marched, %.6f by unbiased ray marching; shadow points %llu and %llu\n",
                  L[0][0], L[1][0], (unsigned long long)points[0], (unsigned long long)points[1]);
    assert_true(L[0][0] > 0.0f && fabs(L[1][0] - L[0][0]) < 1e-5 * L[0][0]);
    assert_true(points[1] > points[0]);
    renderer_destroy(&r);
    dc_segments_destroy(seg);
    shadow_set_destroy(&set);
    scene_destroy(&sc);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_light_irradiance), cmocka_unit_test(test_light_choice_unbiased),
        cmocka_unit_test(test_spot_light),              cmocka_unit_test(test_light_pdf_matches_sample),
        cmocka_unit_test(test_renderer_variants_agree),
        cmocka_unit_test(test_film_samples_stratified), cmocka_unit_test(test_paths_all_orders),
        cmocka_unit_test(test_dense_step_counts),       cmocka_unit_test(test_shadow_factor),
        cmocka_unit_test(test_rmse_correction),
        cmocka_unit_test(test_reference_bias_bound),
        cmocka_unit_test(test_timed_shader_and_allocator), cmocka_unit_test(test_timed_shader_forwards_spans),
        cmocka_unit_test(test_dense_copy_linear_field), cmocka_unit_test(test_time_to_level),
        cmocka_unit_test(test_shadow_section_parts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
