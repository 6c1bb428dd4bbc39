/*
 * test_vdb_bake.c - dcbake round trips: a shader baked to a .vdb and
 * rendered through the vdb shader must look like the shader itself.
 *
 *   test_vdb_bake VDB.so NOISE.so BOX.vdb NOISE.vdb
 * BOX.vdb: dcbake of the built-in homogeneous shader (sigma_s 0.6,
 * sigma_a 0.2, box [-1, 1]^3, 16 voxels a side) with --velocity
 * swirl:0.5,0.25. NOISE.vdb: dcbake of the
 * noise shader with NOISE_PARAMS below at 128 voxels a side (tests/vdb.mk
 * passes the same values to dcbake).
 */
#include <setjmp.h> /* cmocka needs these three first */
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_vdb_util.h"

static const char *vdb_so, *noise_so, *box_vdb, *noise_vdb;

static dc_context *context_with(const char *plugin)
{
    dc_context *c = vdbt_context(vdb_so);
    if (plugin) assert_int_equal(dc_context_load_plugin(c, plugin, NULL), DC_OK);
    return c;
}

/* The baked box holds sigma_t = 0.8 at every voxel centre, and the
 * trilinear ramps at its faces integrate to exactly the box's optical
 * depth, so axis rays see exp(-0.8 * 2). */
static void test_baked_box(void **state)
{
    (void)state;
    dc_context *c = context_with(NULL);
    const dc_shader_desc *sh = vdbt_shader(c, "vdb");
    vdbt_param p[] = {{"filename", box_vdb}, {"albedo", "0.75"}};
    vdbt_instance inst;
    if (vdbt_open(sh, p, 2, &inst) != DC_OK) fail_msg("%s", vdbt_log());
    float lo[3], hi[3];
    vdbt_bounds(&inst, lo, hi);
    for (int k = 0; k < 3; ++k) { /* box +- half a voxel of ramp */
        assert_float_equal(lo[k], -1.0625f, 1e-5);
        assert_float_equal(hi[k], 1.0625f, 1e-5);
    }
    for (int i = 0; i < 16; ++i) {
        float x = -1 + 0.125f * (i + 0.5f), y = 0.0625f, z = -0.9375f, st, ss[3];
        vdbt_eval(&inst, 1, &x, &y, &z, &st, ss, NULL);
        assert_float_equal(st, 0.8f, 1e-6);
        assert_float_equal(ss[1], 0.6f, 1e-6);
    }
    vdbt_close(&inst);

    dc_volume *vol;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", box_vdb), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    dc_segments *seg;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.jitter = DC_JITTER_MIDPOINT;
    const float starts[3][3] = {{-3, 0.3f, -0.2f}, {0.1f, -3, 0.7f}, {-0.4f, 0.55f, -3}};
    for (int axis = 0; axis < 3; ++axis) {
        dc_ray ray = {{starts[axis][0], starts[axis][1], starts[axis][2]}, {0, 0, 0}, 0, 6, 0, 1};
        ray.dir[axis] = 1;
        float T[3];
        assert_int_equal(dc_transmittance(c, &ray, &opt, seg, T), DC_OK);
        printf("  axis %d: T = %.6f, exp(-1.6) = %.6f\n", axis, T[0], exp(-1.6));
        assert_float_equal(T[0], exp(-1.6), 1e-5);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(c);
}

/* The box's velocity grid is dcbake's swirl v = (0.5 z, 0.25, -0.5 x)
 * (rate 0.5 about the y axis through the box centre, rising at 0.25): at
 * time 0.8 the vdb shader reads the box at p - 0.8 v(p), so a point is in
 * the box exactly when that moved point is. */
static void test_baked_swirl(void **state)
{
    (void)state;
    dc_context *c = context_with(NULL);
    vdbt_param p[] = {{"filename", box_vdb}, {"velocity_grid", "vel"}};
    vdbt_instance inst;
    if (vdbt_open(vdbt_shader(c, "vdb"), p, 2, &inst) != DC_OK) fail_msg("%s", vdbt_log());
    int inside = 0, outside = 0;
    for (int i = 0; i < 15; ++i)
        for (int j = 0; j < 15; ++j)
            for (int k = 0; k < 15; ++k) {
                /* inside the lattice's centres, where the swirl is exact */
                float x = -0.9f + 1.8f * i / 14, y = -0.9f + 1.8f * j / 14, z = -0.9f + 1.8f * k / 14, st;
                vdbt_eval_at(&inst, 0.8f, 1, &x, &y, &z, &st, NULL, NULL);
                const double m[3] = {x - 0.8 * 0.5 * z, y - 0.8 * 0.25, z + 0.8 * 0.5 * x};
                const double far = fmax(fabs(m[0]), fmax(fabs(m[1]), fabs(m[2])));
                if (far <= 0.9375) { /* among full voxels */
                    assert_float_equal(st, 0.8f, 1e-5);
                    ++inside;
                } else if (far >= 1.0625) { /* past the ramp */
                    assert_float_equal(st, 0.0f, 0.0f);
                    ++outside;
                }
                float st0;
                vdbt_eval(&inst, 1, &x, &y, &z, &st0, NULL, NULL); /* time 0: unmoved */
                assert_float_equal(st0, 0.8f, 1e-5);
            }
    printf("  at time 0.8: %d points read the box, %d read past it (3375 do at time 0)\n", inside, outside);
    assert_true(inside > 500 && outside > 300);
    vdbt_close(&inst);
    dc_context_destroy(c);
}

/* Noise parameters; tests/vdb.mk bakes NOISE.vdb with the same. */
static const char *const noise_params[][2] = {{"octaves", "4"}, {"seed", "3"}};
enum { NOISE_PARAM_COUNT = 2, W = 40, H = 40 };

static int sun(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user;
    (void)P;
    (void)u;
    const float d[3] = {0.48f, 0.6f, 0.64f}; /* unit */
    memcpy(out->dir, d, sizeof out->dir);
    out->distance = INFINITY;
    out->radiance[0] = out->radiance[1] = out->radiance[2] = 1.0f;
    return 1;
}

/* Render W x H orthographic pixels looking down -z over [-1.2, 1.2]^2. */
static void render(dc_context *c, float *radiance, float *transmittance)
{
    assert_int_equal(dc_context_commit(c), DC_OK);
    dc_segments *seg;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    opt.light = sun;
    opt.light_samples = 64; /* keep the comparison about the field, not noise */
    opt.march.jitter = DC_JITTER_MIDPOINT;
    opt.march.step_rate = 1.0f;
    opt.shadow = opt.march;
    opt.shadow.rr_threshold = 0.0f;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            dc_ray ray = {{-1.2f + 2.4f * (i + 0.5f) / W, -1.2f + 2.4f * (j + 0.5f) / H, 3.0f},
                          {0, 0, -1}, 0.0f, 6.0f, 0.0f, (uint64_t)(1 + i + W * j)};
            dc_estimate_result r;
            assert_int_equal(dc_estimate(c, &ray, &opt, seg, &r), DC_OK);
            radiance[i + W * j] = r.radiance[0];
            transmittance[i + W * j] = r.transmittance[0];
        }
    dc_stats st;
    dc_segments_stats(seg, &st);
    printf("    %llu rays, %llu steps, %llu shadow rays, %llu sanitized\n",
           (unsigned long long)st.rays, (unsigned long long)st.steps,
           (unsigned long long)st.shadow_rays, (unsigned long long)st.sanitized);
    assert_int_equal(st.sanitized, 0);
    dc_segments_destroy(seg);
}

/* The baked noise cloud through vdb.so against the procedural noise shader,
 * same camera, light, seeds and step rate (both shaders take about four
 * steps per finest wavelength: noise by design, vdb at one per voxel of
 * the 128^3 bake). Tolerances: transmittance within 0.01 per pixel,
 * radiance RMSE within 2% of the mean radiance (measured: 0.003 and 0.5%). */
static void test_baked_noise_matches_shader(void **state)
{
    (void)state;
    static float rad_noise[W * H], t_noise[W * H], rad_vdb[W * H], t_vdb[W * H];

    dc_context *c = context_with(noise_so);
    dc_volume *vol;
    assert_int_equal(dc_volume_create(c, "noise", &vol), DC_OK);
    for (int p = 0; p < NOISE_PARAM_COUNT; ++p) {
        int v = 0;
        sscanf(noise_params[p][1], "%d", &v);
        assert_int_equal(dc_volume_set_int(vol, noise_params[p][0], v), DC_OK);
    }
    printf("  procedural noise:\n");
    render(c, rad_noise, t_noise);
    dc_context_destroy(c);

    c = context_with(NULL);
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", noise_vdb), DC_OK);
    const float albedo[3] = {0.9f, 0.9f, 0.9f}; /* the noise shader's default */
    assert_int_equal(dc_volume_set_color(vol, "albedo", albedo), DC_OK);
    printf("  baked noise through vdb.so:\n");
    render(c, rad_vdb, t_vdb);
    dc_context_destroy(c);

    double worst_t = 0, se = 0, mean = 0;
    int cloud = 0;
    for (int k = 0; k < W * H; ++k) {
        worst_t = fmax(worst_t, fabs(t_noise[k] - t_vdb[k]));
        se += (rad_noise[k] - rad_vdb[k]) * (double)(rad_noise[k] - rad_vdb[k]);
        mean += rad_noise[k];
        if (t_noise[k] < 0.9f) ++cloud;
    }
    mean /= W * H;
    const double rmse = sqrt(se / (W * H));
    printf("  %d of %d pixels with T < 0.9; worst |dT| %.4f; radiance mean %.4f, RMSE %.5f "
           "(%.2f%% of the mean)\n",
           cloud, W * H, worst_t, mean, rmse, 100 * rmse / mean);
    assert_true(cloud > W * H / 4);
    assert_true(worst_t < 0.01);
    assert_true(rmse < 0.02 * mean);
}

int main(int argc, char **argv)
{
    if (argc != 5) {
        fprintf(stderr, "usage: %s VDB.so NOISE.so BOX.vdb NOISE.vdb\n", argv[0]);
        return 2;
    }
    vdb_so = argv[1];
    noise_so = argv[2];
    box_vdb = argv[3];
    noise_vdb = argv[4];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_baked_box),
        cmocka_unit_test(test_baked_swirl),
        cmocka_unit_test(test_baked_noise_matches_shader),
    };
    return cmocka_run_group_tests_name("vdb_bake", tests, NULL, NULL);
}
