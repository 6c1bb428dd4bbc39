/*
 * test_lod.c - levels of detail (ABI 1.2 dc_*_args.lod; library 0.3
 * dc_march_options.lod, dc_estimate_options.lod, dc_path_options.lod_bounce):
 * a probe shader whose extinction and step count depend on the level it is
 * asked for records every level it sees, so that the tests can check which
 * rays ask for which level:
 *   - by default every call asks for level 0 (and the probe's values at
 *     level 0 are the ones the tests integrate);
 *   - a march, a transmittance and an estimate at a level ask for it in
 *     samples(), spans() and eval(), read that level's values and take its
 *     step count;
 *   - dc_volume_path asks for lod_bounce[min(b, 8) - 1] at bounce b, for the
 *     continuing ray, its shadow rays and its free flight, and level 0 for
 *     the primary ray and its shadow rays;
 *   - a shader without levels (the built-in homogeneous) renders the same
 *     bits whatever the table says;
 *   - levels above DC_LOD_MAX are refused.
 * (1.0 and 1.1 plugins, whose structs end before the field: tests/compat.)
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

/*==== The probe ============================================================*/

#define PROBE_BOUNCES 40
#define PROBE_DENSITY 3.0f
#define PROBE_SAMPLES 16u

/* What the probe saw: eval points by (bounce the host's intersect callback
 * last reported, level), samples() and spans() calls by level. */
static struct {
    uint32_t bounce;
    uint64_t points[PROBE_BOUNCES][DC_LOD_MAX + 1];
    uint64_t samples[DC_LOD_MAX + 1], spans[DC_LOD_MAX + 1];
    int bad_size; /* a struct too small to hold lod */
} seen;

static void seen_reset(void) { memset(&seen, 0, sizeof seen); }

static uint32_t level_of(uint32_t abi_struct_size, size_t end, uint32_t lod)
{
    if (abi_struct_size < end) {
        seen.bad_size++;
        return 0;
    }
    return lod <= DC_LOD_MAX ? lod : DC_LOD_MAX;
}
#define LOD_OF(T, args) level_of((args)->struct_size, offsetof(T, lod) + sizeof(uint32_t), (args)->lod)

/* sigma_t at level l: the density halved per level (a stand-in for a
 * coarser version of the data), grey, albedo 1. */
static float probe_sigma(uint32_t l) { return PROBE_DENSITY / (float)(1u << (l < 8 ? l : 8)); }
/* Steps over the whole box at level l: 16, halved per level. */
static uint32_t probe_steps(uint32_t l) { return l < 4 ? PROBE_SAMPLES >> l : 1u; }

static dc_status probe_init(const dc_init_args *args)
{
    *args->instance = NULL;
    return DC_OK;
}
static void probe_release(void *instance) { (void)instance; }
static dc_status probe_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) args->lower[k] = -1.0f, args->upper[k] = 1.0f;
    return DC_OK;
}
static uint32_t interval_samples(const float *dir, float t0, float t1, uint32_t l)
{
    const float len = (t1 - t0) * sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const float n = ceilf(len / 2.0f * (float)probe_steps(l));
    return n >= 1.0f ? (uint32_t)n : 1u;
}
static uint32_t probe_samples(const dc_interval_args *args)
{
    const uint32_t l = LOD_OF(dc_interval_args, args);
    seen.samples[l]++;
    return interval_samples(args->dir, args->t0, args->t1, l);
}
static void probe_eval(const dc_eval_args *args)
{
    const uint32_t l = LOD_OF(dc_eval_args, args);
    seen.points[seen.bounce < PROBE_BOUNCES ? seen.bounce : PROBE_BOUNCES - 1][l] += args->count;
    for (uint32_t i = 0; i < args->count; ++i)
        for (int c = 0; c < 3; ++c) args->out.sigma_s[c][i] = probe_sigma(l);
}
static dc_status probe_majorant(const dc_interval_args *args, float *out)
{
    *out = probe_sigma(LOD_OF(dc_interval_args, args));
    return DC_OK;
}
static dc_status probe_spans(const dc_spans_args *args)
{
    const uint32_t l = LOD_OF(dc_spans_args, args);
    seen.spans[l]++;
    const dc_span s = {args->t0, args->t1, interval_samples(args->dir, args->t0, args->t1, l), probe_sigma(l)};
    args->spans[0] = s;
    *args->count = 1;
    return DC_OK;
}

static const dc_shader_desc probe_shader = {
    DC_ABI_HEADER(dc_shader_desc), "lod_probe", NULL, 0u, NULL, 0, probe_init, probe_release, probe_bounds,
    probe_samples, probe_eval, probe_majorant, NULL, probe_spans};
static const dc_shader_desc *const probe_shaders[] = {&probe_shader};
static const dc_plugin_desc probe_plugin = {DC_ABI_HEADER(dc_plugin_desc), "lod_probe", "1.0.0", probe_shaders, 1};

/*==== Scene ================================================================*/

typedef struct scene {
    dct_error_log log;
    dc_context *ctx;
    dc_segments *seg;
    dc_lights *lights;
} scene;

/* The probe (or the homogeneous shader) in [-1, 1]^3 under a distant light. */
static void scene_open(scene *s, int homogeneous)
{
    memset(s, 0, sizeof *s);
    s->ctx = dct_context_new(&s->log);
    if (homogeneous) {
        const float ss[3] = {2.0f, 2.0f, 2.0f}, lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
        dct_homogeneous(s->ctx, ss, NULL, NULL, 0.3f, lo, hi);
    } else {
        assert_int_equal(dc_context_register_plugin(s->ctx, &probe_plugin, NULL), DC_OK);
        dc_volume *v = NULL;
        assert_int_equal(dc_volume_create(s->ctx, "lod_probe", &v), DC_OK);
    }
    assert_int_equal(dc_context_commit(s->ctx), DC_OK);
    assert_int_equal(dc_segments_create(s->ctx, &s->seg), DC_OK);
    dc_light l;
    dc_light_init(&l, DC_LIGHT_DISTANT);
    const float down[3] = {0.2f, -1.0f, 0.1f};
    memcpy(l.direction, down, sizeof l.direction);
    dc_lights_desc d;
    dc_lights_desc_init(&d);
    d.lights = &l;
    d.count = 1;
    assert_int_equal(dc_lights_create(s->ctx, &d, &s->lights), DC_OK);
}

static void scene_close(scene *s)
{
    dc_lights_destroy(s->lights);
    dc_segments_destroy(s->seg);
    dc_context_destroy(s->ctx);
}

static dc_ray probe_ray(uint64_t seed)
{
    return dct_ray(-3.0f, 0.1f, 0.05f, 1.0f, 0.0f, 0.0f, 0.0f, INFINITY, seed);
}

/* Every eval point, samples() and spans() call was at level l. */
static void all_at(uint32_t l)
{
    assert_int_equal(seen.bad_size, 0);
    for (uint32_t k = 0; k <= DC_LOD_MAX; ++k) {
        uint64_t points = 0;
        for (int b = 0; b < PROBE_BOUNCES; ++b) points += seen.points[b][k];
        if (k == l) {
            assert_true(points > 0);
            assert_true(seen.spans[k] > 0);
        } else {
            assert_true(points == 0 && seen.spans[k] == 0 && seen.samples[k] == 0);
        }
    }
}

/*==== Tests ================================================================*/

/* The defaults ask for level 0: marches, transmittance, estimates, paths. */
static void test_default_is_level_0(void **state)
{
    (void)state;
    scene s;
    scene_open(&s, 0);
    seen_reset();
    const dc_ray ray = probe_ray(1);
    assert_int_equal(dc_march(s.ctx, &ray, NULL, s.seg), DC_OK);
    float T[3];
    assert_int_equal(dc_transmittance(s.ctx, &ray, NULL, s.seg, T), DC_OK);
    assert_float_equal(T[0], expf(-2.0f * PROBE_DENSITY), 1e-5);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.lights = s.lights;
    dc_path_options po;
    dc_path_options_init(&po);
    po.primary = &eo;
    po.max_bounces = 6;
    for (uint32_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k) assert_int_equal(po.lod_bounce[k], 0);
    dc_path_result r;
    r.struct_size = sizeof r;
    for (uint64_t i = 0; i < 64; ++i) {
        const dc_ray pr = probe_ray(100 + i);
        assert_int_equal(dc_volume_path(s.ctx, &pr, &po, s.seg, &r, NULL), DC_OK);
    }
    all_at(0);
    scene_close(&s);
}

/* A march, a transmittance and an estimate at level l ask for l, read its
 * values and take its step count. */
static void test_march_and_estimate_at_a_level(void **state)
{
    (void)state;
    scene s;
    scene_open(&s, 0);
    const dc_ray ray = probe_ray(2);
    for (uint32_t l = 0; l <= 4; ++l) {
        seen_reset();
        dc_march_options mo;
        dc_march_options_init(&mo);
        mo.lod = l;
        dc_segments_reset_stats(s.seg);
        assert_int_equal(dc_march(s.ctx, &ray, &mo, s.seg), DC_OK);
        dc_stats st;
        dc_segments_stats(s.seg, &st);
        assert_int_equal(st.steps, probe_steps(l));
        dc_segment seg0;
        dc_segments_get(s.seg, 0, &seg0);
        assert_float_equal(seg0.sigma_s[0], probe_sigma(l), 0.0f);
        float T[3];
        assert_int_equal(dc_transmittance(s.ctx, &ray, &mo, s.seg, T), DC_OK);
        assert_float_equal(T[1], expf(-2.0f * probe_sigma(l)), 1e-5);
        all_at(l);

        seen_reset();
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        eo.lights = s.lights;
        eo.lod = l;
        eo.light_samples = 4;
        dc_estimate_result er;
        for (uint64_t i = 0; i < 16; ++i) {
            const dc_ray er_ray = probe_ray(200 + i);
            assert_int_equal(dc_estimate(s.ctx, &er_ray, &eo, s.seg, &er), DC_OK);
        }
        all_at(l); /* the camera march and every shadow ray */
        assert_float_equal(er.transmittance[2], expf(-2.0f * probe_sigma(l)), 1e-4);
        printf("  level %u: %u steps, sigma_t %g, T %.6f\n", (unsigned)l, (unsigned)probe_steps(l),
               (double)probe_sigma(l), (double)T[1]);
    }
    scene_close(&s);
}

static float record_bounce(void *user, const dc_ray *ray, uint32_t bounce)
{
    (void)user;
    (void)ray;
    seen.bounce = bounce;
    return INFINITY; /* no surfaces */
}

/* dc_volume_path: level lod_bounce[min(b, 8) - 1] at bounce b (the ray,
 * its shadow rays, its free flight), 0 for the primary ray; a base level in
 * the indirect options adds to it, capped at DC_LOD_MAX. */
static void run_paths(scene *s, const dc_path_options *po, uint64_t seed0)
{
    dc_path_result r;
    r.struct_size = sizeof r;
    for (uint64_t i = 0; i < 400; ++i) {
        seen.bounce = 0; /* the primary ray's estimate comes first */
        const dc_ray pr = probe_ray(seed0 + i);
        assert_int_equal(dc_volume_path(s->ctx, &pr, po, s->seg, &r, NULL), DC_OK);
    }
}

static void check_levels(const uint32_t table[DC_PATH_LOD_BOUNCES], uint32_t base, uint32_t *deepest)
{
    assert_int_equal(seen.bad_size, 0);
    *deepest = 0;
    for (uint32_t b = 0; b < PROBE_BOUNCES; ++b)
        for (uint32_t l = 0; l <= DC_LOD_MAX; ++l) {
            if (!seen.points[b][l]) continue;
            uint32_t want = 0;
            if (b > 0) {
                want = base + table[(b < DC_PATH_LOD_BOUNCES ? b : DC_PATH_LOD_BOUNCES) - 1];
                if (want > DC_LOD_MAX) want = DC_LOD_MAX;
            }
            if (l != want)
                fail_msg("bounce %u: %llu points at level %u, where %u was asked", (unsigned)b,
                         (unsigned long long)seen.points[b][l], (unsigned)l, (unsigned)want);
            if (b > *deepest) *deepest = b;
        }
}

static void test_path_levels_by_bounce(void **state)
{
    (void)state;
    scene s;
    scene_open(&s, 0);
    static const uint32_t table[DC_PATH_LOD_BOUNCES] = {0, 1, 2, 2, 3, 3, 3, 5};
    dc_estimate_options eo, ind;
    dc_estimate_options_init(&eo);
    eo.lights = s.lights;
    eo.light_samples = 2;
    dc_path_options po;
    dc_path_options_init(&po);
    po.primary = &eo;
    po.max_bounces = 30;
    po.roulette_depth = 0;
    po.intersect = record_bounce;
    memcpy(po.lod_bounce, table, sizeof table);
    for (int mode = 0; mode < 3; ++mode) {
        /* 0: marching vertices; 1: free flight from bounce 3; 2: a base level of 11 in the
         * indirect options (capped at DC_LOD_MAX) */
        uint32_t base = 0;
        po.free_flight_depth = mode == 1 ? 3 : 0;
        po.indirect = NULL;
        if (mode == 2) {
            ind = eo;
            ind.light_samples = 1;
            ind.ray_type = DC_RAY_INDIRECT;
            ind.lod = base = 11;
            po.indirect = &ind;
        }
        seen_reset();
        run_paths(&s, &po, 1000);
        uint32_t deepest;
        check_levels(table, base, &deepest);
        printf("  %s: levels as asked at every bounce up to %u (primary ray: level 0)\n",
               mode == 0 ? "marching" : mode == 1 ? "free flight from bounce 3" : "indirect base level 11",
               (unsigned)deepest);
        /* the last entry holds past bounce 8 (free flights in the thinner levels escape sooner) */
        assert_true(deepest > (mode == 1 ? po.free_flight_depth + 1 : DC_PATH_LOD_BOUNCES));
    }
    scene_close(&s);
}

/* A shader without levels renders the same bits whatever the table asks. */
static void test_shader_without_levels_ignores_it(void **state)
{
    (void)state;
    scene s;
    scene_open(&s, 1);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.lights = s.lights;
    dc_path_options po;
    dc_path_options_init(&po);
    po.primary = &eo;
    po.max_bounces = 12;
    double sum = 0.0;
    for (uint64_t i = 0; i < 256; ++i) {
        const dc_ray pr = probe_ray(3000 + i);
        dc_path_result a, b;
        a.struct_size = b.struct_size = sizeof a;
        for (uint32_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k) po.lod_bounce[k] = 0;
        assert_int_equal(dc_volume_path(s.ctx, &pr, &po, s.seg, &a, NULL), DC_OK);
        for (uint32_t k = 0; k < DC_PATH_LOD_BOUNCES; ++k) po.lod_bounce[k] = 1 + k;
        assert_int_equal(dc_volume_path(s.ctx, &pr, &po, s.seg, &b, NULL), DC_OK);
        assert_memory_equal(&a, &b, sizeof a);
        sum += a.radiance[0];
    }
    assert_true(sum > 0.0);
    scene_close(&s);
}

/* Levels above DC_LOD_MAX are refused, naming the field. */
static void test_levels_out_of_range(void **state)
{
    (void)state;
    scene s;
    scene_open(&s, 0);
    const dc_ray ray = probe_ray(4);
    dc_march_options mo;
    dc_march_options_init(&mo);
    mo.lod = DC_LOD_MAX + 1;
    assert_int_equal(dc_march(s.ctx, &ray, &mo, s.seg), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(s.seg), "lod 16 is outside [0, 15]"));
    mo.lod = DC_LOD_MAX;
    assert_int_equal(dc_march(s.ctx, &ray, &mo, s.seg), DC_OK);
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.lights = s.lights;
    eo.lod = 99;
    dc_estimate_result er;
    assert_int_equal(dc_estimate(s.ctx, &ray, &eo, s.seg, &er), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(s.seg), "lod 99"));
    eo.lod = 0;
    dc_path_options po;
    dc_path_options_init(&po);
    po.primary = &eo;
    po.lod_bounce[3] = 16;
    dc_path_result r;
    r.struct_size = sizeof r;
    assert_int_equal(dc_volume_path(s.ctx, &ray, &po, s.seg, &r, NULL), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(dc_segments_last_error_message(s.seg), "lod_bounce[3] 16 is outside [0, 15]"));
    scene_close(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_is_level_0),
        cmocka_unit_test(test_march_and_estimate_at_a_level),
        cmocka_unit_test(test_path_levels_by_bounce),
        cmocka_unit_test(test_shader_without_levels_ignores_it),
        cmocka_unit_test(test_levels_out_of_range),
    };
    return cmocka_run_group_tests_name("lod", tests, NULL, NULL);
}
