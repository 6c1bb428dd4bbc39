/*
 * test_vdb_data.c - the vdb shader on real production files: the WDAS cloud,
 * a Houdini smoke simulation and an EmberGen fire. Expected numbers come
 * from `vdb_print -l` (OpenVDB's own tool, output kept beside the files);
 * it prints three significant digits, so voxel sizes and translations are
 * compared to half a unit of the last printed digit.
 *
 * The WDAS cloud is the Walt Disney Animation Studios Cloud Data Set,
 * Copyright 2017 Disney Enterprises, Inc., CC BY-SA 3.0.
 *
 *   test_vdb_data PLUGIN.so DATA_DIR
 * When DATA_DIR is missing every test is skipped with a message, unless
 * CI=true, where a missing folder is a failure.
 */
#include <setjmp.h> /* cmocka needs these three first */
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h> /* stat: is the data folder there? */

#include "test_vdb_util.h"

static const char *plugin_path, *data_dir;
static char wdas[4096], smoke[4096], fire[4096];
static dc_context *ctx;
static const dc_shader_desc *shader;

static int have_data(void)
{
    struct stat st;
    return stat(wdas, &st) == 0 && stat(smoke, &st) == 0 && stat(fire, &st) == 0;
}

/* Skip (or, in CI, fail) when the real files are not there. */
static void require_data(void)
{
    if (have_data()) return;
    const char *ci = getenv("CI");
    if (ci && strcmp(ci, "true") == 0)
        fail_msg("CI=true and the real VDB files are missing from %s (set DC_DATA)", data_dir);
    printf("  SKIPPED: real VDB files not found in %s (set DC_DATA to the folder holding vdb/)\n",
           data_dir);
    skip();
}

static vdbt_instance open_ok(const char *file, const vdbt_param *extra, int n)
{
    vdbt_param p[16] = {{"filename", file}};
    memcpy(p + 1, extra, (size_t)n * sizeof *p);
    vdbt_instance inst;
    if (vdbt_open(shader, p, n + 1, &inst) != DC_OK) fail_msg("init of %s: %s", file, vdbt_log());
    return inst;
}

/* Bounds of an active index box [imin, imax] padded by pad voxels under a
 * uniform-scale transform (voxel v, translation t) must match what the
 * shader reports; v and t are known to +-dv, +-dt (print precision). */
static void check_box(const float lo[3], const float hi[3], const int imin[3], const int imax[3],
                      double pad, double v, double dv, const double t[3], const double dt[3])
{
    for (int k = 0; k < 3; ++k) {
        double want_lo = t[k] + (imin[k] - pad) * v, want_hi = t[k] + (imax[k] + pad) * v;
        double tol_lo = dt[k] + fabs(imin[k] - pad) * dv + 1e-4;
        double tol_hi = dt[k] + fabs(imax[k] + pad) * dv + 1e-4;
        printf("  axis %d: [%.4f, %.4f], vdb_print says [%.4f, %.4f] +- (%.3g, %.3g)\n", k, lo[k],
               hi[k], want_lo, want_hi, tol_lo, tol_hi);
        assert_true(fabs(lo[k] - want_lo) <= tol_lo);
        assert_true(fabs(hi[k] - want_hi) <= tol_hi);
    }
}

/* The voxel size seen through samples(): over the box's x extent, which
 * is (imax - imin + 2 pad) voxels, the shader asks for exactly that many. */
static double voxel_from_bounds(const float lo[3], const float hi[3], int voxels_x)
{
    return (hi[0] - lo[0]) / voxels_x;
}

static void test_wdas_cloud(void **state)
{
    (void)state;
    require_data();
    static const int imin[3] = {-66, -21, -90}, imax[3] = {59, 64, 63};
    static const double t[3] = {0, 0, 0}, dt[3] = {0, 0, 0};
    for (int nearest = 0; nearest < 2; ++nearest) {
        vdbt_param p[] = {{"interpolation", nearest ? "nearest" : "trilinear"}};
        vdbt_instance inst = open_ok(wdas, p, 1);
        float lo[3], hi[3];
        vdbt_bounds(&inst, lo, hi);
        const double pad = nearest ? 0.5 : 1.0;
        const int nx = imax[0] - imin[0] + (int)(2 * pad);
        const double v = voxel_from_bounds(lo, hi, nx);
        printf("  wdas (%s): voxel size %.5f (vdb_print: 3.33)\n", nearest ? "nearest" : "trilinear",
               v);
        assert_true(fabs(v - 3.33) <= 0.005);
        check_box(lo, hi, imin, imax, pad, v, 1e-5, t, dt);
        const float org[3] = {lo[0], 0, 0}, dir[3] = {1, 0, 0};
        assert_int_equal(vdbt_samples(&inst, org, dir, 0.0f, hi[0] - lo[0]), nx);
        vdbt_close(&inst);
    }
    /* its one grid, listed when asked for another */
    vdbt_param bad[] = {{"density_grid", "smoke"}};
    vdbt_param full[] = {{"filename", wdas}, bad[0]};
    vdbt_instance inst;
    assert_int_equal(vdbt_open(shader, full, 2, &inst), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(strstr(vdbt_log(), "its grids are: density (float)"));
}

static void test_smoke(void **state)
{
    (void)state;
    require_data();
    static const int imin[3] = {1, 2, 1}, imax[3] = {111, 223, 112};
    static const double t[3] = {-34, -13.1, -26.4}, dt[3] = {0.5, 0.05, 0.05};
    vdbt_param p[] = {{"density_scale", "2"}};
    vdbt_instance inst = open_ok(smoke, p, 1);
    float lo[3], hi[3];
    vdbt_bounds(&inst, lo, hi);
    const double v = voxel_from_bounds(lo, hi, imax[0] - imin[0] + 2);
    printf("  smoke: voxel size %.5f (vdb_print: 0.476)\n", v);
    assert_true(fabs(v - 0.476) <= 0.0005);
    check_box(lo, hi, imin, imax, 1.0, v, 1e-6, t, dt);
    /* Majorants of rays along y spaced one brick (8 voxels) apart reach
     * every brick, so their max is the grid's: 5.71484 (vdb_print) * 2. */
    const float dir[3] = {0, 1, 0};
    float m = 0;
    for (float x = lo[0]; x <= hi[0]; x += 8 * (float)v)
        for (float z = lo[2]; z <= hi[2]; z += 8 * (float)v) {
            const float o[3] = {x, 0, z};
            m = fmaxf(m, vdbt_majorant(&inst, o, dir, lo[1], hi[1]));
        }
    printf("  smoke: max of majorants %.5f (vdb_print max 5.71484 * 2)\n", m);
    assert_float_equal(m, 2 * 5.71484, 2e-5 * 2);
    const float org[3] = {0, 0, 0};
    /* 222 voxels along y, padded by one each side: 223 voxel lengths */
    assert_int_equal(vdbt_samples(&inst, org, dir, lo[1], hi[1]), 223);
    vdbt_close(&inst);
}

static void test_embergen_fire(void **state)
{
    (void)state;
    require_data();
    /* no density grid: the default fails and lists what is there */
    vdbt_param only[] = {{"filename", fire}};
    vdbt_instance inst;
    assert_int_equal(vdbt_open(shader, only, 1, &inst), DC_ERROR_INVALID_ARGUMENT);
    printf("  %s", vdbt_log());
    assert_non_null(strstr(vdbt_log(), "flames (float), temperature (float)"));

    /* emission only, from flames; its bounds are the flames box */
    vdbt_param em[] = {{"density_grid", ""},
                       {"emission_grid", "flames"},
                       {"temperature_grid", "temperature"},
                       {"temperature_scale", "1500"},
                       {"temperature_offset", "500"}};
    inst = open_ok(fire, em, 5);
    float lo[3], hi[3];
    vdbt_bounds(&inst, lo, hi);
    static const int fmin[3] = {46, 1, 0}, fmax[3] = {149, 124, 131};
    static const double t[3] = {-96.5, -96.5, -128}, dt[3] = {0.05, 0.05, 0.5};
    check_box(lo, hi, fmin, fmax, 1.0, 1.0, 0.0005, t, dt);
    /* fire glows warm: somewhere inside, red > green > blue */
    float best[3] = {0, 0, 0};
    for (int i = 0; i < 4000; ++i) {
        float x = lo[0] + (hi[0] - lo[0]) * ((i * 37) % 101) / 100.0f;
        float y = lo[1] + (hi[1] - lo[1]) * ((i * 53) % 97) / 96.0f;
        float z = lo[2] + (hi[2] - lo[2]) * ((i * 11) % 89) / 88.0f, st, le[3];
        vdbt_eval(&inst, 1, &x, &y, &z, &st, NULL, le);
        assert_float_equal(st, 0.0f, 0.0f);
        if (le[0] > best[0]) memcpy(best, le, sizeof best);
    }
    printf("  fire: brightest emission found (%.4f, %.4f, %.4f)\n", best[0], best[1], best[2]);
    assert_true(best[0] > 0.0f && best[0] > best[1] && best[1] > best[2]);
    vdbt_close(&inst);

    /* temperature as extinction: its own, larger box and max 1.27148 */
    vdbt_param te[] = {{"density_grid", "temperature"}, {"density_scale", "3"}};
    inst = open_ok(fire, te, 2);
    vdbt_bounds(&inst, lo, hi);
    static const int tmin[3] = {37, 0, 0}, tmax[3] = {152, 125, 134};
    check_box(lo, hi, tmin, tmax, 1.0, 1.0, 0.0005, t, dt);
    /* along the box diagonal: at most the grid max (1.27148 * 3), and most of it */
    const float dir[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    const float m = vdbt_majorant(&inst, lo, dir, 0, 1);
    printf("  fire: majorant over the diagonal %.5f (vdb_print max 1.27148 * 3)\n", m);
    assert_true(m <= 3 * 1.27148f + 3e-5f && m > 0.5f * 3 * 1.27148f);
    vdbt_close(&inst);
}

/* The brick pools (vdb_pool.h) read what the tree reader reads, bit for
 * bit: the same files opened with brick_pool_mb 0 (every grid through its
 * tree) and with the default, evaluated at the same points, trilinear and
 * nearest, density, emission and temperature. Points are along random
 * rays across each file's bounds at a third of a voxel, in batches of 64
 * as a march hands them over, plus points past the bounds. */
static void compare_pool(const char *file, const vdbt_param *extra, int n, const char *what)
{
    for (int nearest = 0; nearest < 2; ++nearest) {
        vdbt_param p[8];
        memcpy(p, extra, (size_t)n * sizeof *p);
        p[n].name = "interpolation";
        p[n].value = nearest ? "nearest" : "trilinear";
        p[n + 1].name = "brick_pool_mb";
        p[n + 1].value = "0";
        vdbt_instance pool = open_ok(file, p, n + 1), tree = open_ok(file, p, n + 2);
        float lo[3], hi[3];
        vdbt_bounds(&pool, lo, hi);
        enum { POINTS = 64 * 1024 };
        static float x[POINTS], y[POINTS], z[POINTS], st[2][POINTS], le[2][3 * POINTS];
        uint32_t h = 7u;
        for (int i = 0; i < POINTS; i += 64) {
            float a[3], b[3];
            for (int k = 0; k < 3; ++k) {
                const float ext = hi[k] - lo[k];
                h = h * 1664525u + 1013904223u;
                a[k] = lo[k] - 0.05f * ext + 1.1f * ext * (float)((h >> 8) * (1.0 / 16777216.0));
                h = h * 1664525u + 1013904223u;
                b[k] = lo[k] - 0.05f * ext + 1.1f * ext * (float)((h >> 8) * (1.0 / 16777216.0));
            }
            for (int j = 0; j < 64; ++j) {
                const float s = (float)j / 64.0f;
                x[i + j] = a[0] + s * (b[0] - a[0]);
                y[i + j] = a[1] + s * (b[1] - a[1]);
                z[i + j] = a[2] + s * (b[2] - a[2]);
            }
        }
        vdbt_eval(&pool, POINTS, x, y, z, st[0], NULL, le[0]);
        vdbt_eval(&tree, POINTS, x, y, z, st[1], NULL, le[1]);
        int nonzero = 0;
        for (int i = 0; i < POINTS; ++i) {
            if (memcmp(&st[0][i], &st[1][i], sizeof(float)) != 0 || memcmp(&le[0][3 * i], &le[1][3 * i], 3 * sizeof(float)) != 0)
                fail_msg("%s, %s: point (%.9g, %.9g, %.9g): pool %.9g (%.9g %.9g %.9g), tree %.9g (%.9g %.9g %.9g)", what,
                         p[n].value, x[i], y[i], z[i], st[0][i], le[0][3 * i], le[0][3 * i + 1], le[0][3 * i + 2],
                         st[1][i], le[1][3 * i], le[1][3 * i + 1], le[1][3 * i + 2]);
            nonzero += st[0][i] > 0.0f || le[0][3 * i] > 0.0f;
        }
        printf("  %s, %s: %d points, %d non-zero, pool and tree reads identical\n", what, p[n].value, POINTS, nonzero);
        assert_true(nonzero > POINTS / 50);
        vdbt_close(&pool);
        vdbt_close(&tree);
    }
}

static void test_brick_pool_equals_tree(void **state)
{
    (void)state;
    require_data();
    const vdbt_param cloud[] = {{"density_scale", "0.05"}};
    compare_pool(wdas, cloud, 1, "WDAS cloud");
    const vdbt_param plume[] = {{"density_scale", "2"}};
    compare_pool(smoke, plume, 1, "smoke");
    const vdbt_param flames[] = {{"density_grid", "temperature"},
                                 {"emission_grid", "flames"},
                                 {"temperature_grid", "temperature"},
                                 {"temperature_scale", "1500"},
                                 {"temperature_offset", "500"}};
    compare_pool(fire, flames, 5, "fire (temperature as density, flames, temperature)");
}

/* A directional light: radiance 1 from above and to the side. */
static int sun(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user;
    (void)P;
    (void)u;
    const float d[3] = {0.36f, 0.8f, 0.48f}; /* unit */
    memcpy(out->dir, d, sizeof out->dir);
    out->distance = INFINITY;
    out->radiance[0] = out->radiance[1] = out->radiance[2] = 1.0f;
    return 1;
}

/* A small orthographic render of the cloud with dc_estimate: radiance where
 * the cloud is, exactly the background where it is not, and transmittance
 * consistent with an independent fine quadrature of the optical depth. */
static void test_wdas_render(void **state)
{
    (void)state;
    require_data();
    printf("  rendering the WDAS cloud (Copyright 2017 Disney Enterprises, Inc., CC BY-SA 3.0)\n");
    const float density_scale = 0.02f;
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", wdas), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", density_scale), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    float lo[3], hi[3];
    assert_int_equal(dc_context_bounds(c, lo, hi), DC_OK);

    char scale[32];
    snprintf(scale, sizeof scale, "%g", density_scale);
    vdbt_param p[] = {{"density_scale", scale}};
    vdbt_instance probe = open_ok(wdas, p, 1); /* the same field, sampled directly */

    dc_segments *seg;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    opt.light = sun;
    opt.march.jitter = DC_JITTER_MIDPOINT;

    enum { W = 48, H = 36 };
    const float v = 10.0f / 3.0f, dz = v / 4;
    int empty = 0, cloud = 0, lit = 0;
    double sum_radiance = 0, worst_t = 0;
    for (int j = 0; j < H; ++j) {
        for (int i = 0; i < W; ++i) {
            /* the image covers the bounds plus a 10% margin */
            const float x = lo[0] + (hi[0] - lo[0]) * (-0.1f + 1.2f * (i + 0.5f) / W);
            const float y = lo[1] + (hi[1] - lo[1]) * (-0.1f + 1.2f * (j + 0.5f) / H);
            const float z0 = hi[2] + 1.0f, len = hi[2] - lo[2] + 2.0f;
            dc_ray ray = {{x, y, z0}, {0, 0, -1}, 0.0f, len, 0.0f, (uint64_t)(j * W + i + 1)};
            dc_estimate_result r;
            assert_int_equal(dc_estimate(c, &ray, &opt, seg, &r), DC_OK);

            /* reference optical depth: midpoint rule at a quarter voxel */
            double tau = 0;
            int nz = (int)ceilf(len / dz);
            for (int k = 0; k < nz; ++k) {
                float px = x, py = y, pz = z0 - (k + 0.5f) * len / nz, st;
                vdbt_eval(&probe, 1, &px, &py, &pz, &st, NULL, NULL);
                tau += st * (len / nz);
            }
            if (tau == 0.0) {
                ++empty;
                for (int ch = 0; ch < 3; ++ch) {
                    assert_float_equal(r.radiance[ch], 0.0f, 0.0f);
                    assert_float_equal(r.transmittance[ch], 1.0f, 0.0f);
                }
            } else {
                worst_t = fmax(worst_t, fabs(r.transmittance[0] - exp(-tau)));
                if (tau > 0.5) {
                    ++cloud;
                    assert_true(r.radiance[0] > 0.0f && r.transmittance[0] < 1.0f);
                }
            }
            if (r.radiance[0] > 0) ++lit;
            sum_radiance += r.radiance[0];
        }
    }
    dc_stats stats;
    dc_segments_stats(seg, &stats);
    printf("  %dx%d: %d pixels empty (exact background), %d with optical depth > 0.5, %d lit;"
           " mean radiance %.4f; worst |T - exp(-tau_ref)| %.2e\n",
           W, H, empty, cloud, lit, sum_radiance / (W * H), worst_t);
    printf("  stats: %llu rays, %llu steps, %llu shader points, %llu shadow rays, %llu shadow "
           "points, %llu sanitized\n",
           (unsigned long long)stats.rays, (unsigned long long)stats.steps,
           (unsigned long long)stats.shader_points, (unsigned long long)stats.shadow_rays,
           (unsigned long long)stats.shadow_points, (unsigned long long)stats.sanitized);
    assert_true(empty > W * H / 10 && cloud > W * H / 10); /* both kinds are present */
    assert_true(worst_t < 1e-3); /* one-voxel midpoint steps vs quarter-voxel quadrature */
    assert_int_equal(stats.sanitized, 0);
    vdbt_close(&probe);
    dc_segments_destroy(seg);
    dc_context_destroy(c);
}

/* One thread's share of a render: every other row. */
typedef struct render_job {
    const dc_context *ctx;
    const float *lo, *hi;
    int first_row, row_step, width, height;
    float *radiance; /* width * height */
    dc_status status;
} render_job;

static void *render_rows(void *arg)
{
    render_job *job = (render_job *)arg;
    dc_segments *seg = NULL;
    job->status = dc_segments_create(job->ctx, &seg);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    opt.light = sun;
    opt.light_samples = 4;
    for (int j = job->first_row; j < job->height && job->status == DC_OK; j += job->row_step) {
        for (int i = 0; i < job->width && job->status == DC_OK; ++i) {
            const float x = job->lo[0] + (job->hi[0] - job->lo[0]) * (i + 0.5f) / job->width;
            const float y = job->lo[1] + (job->hi[1] - job->lo[1]) * (j + 0.5f) / job->height;
            dc_ray ray = {{x, y, job->hi[2] + 1.0f}, {0, 0, -1}, 0.0f, INFINITY, 0.0f,
                          (uint64_t)(7 + j * job->width + i)};
            dc_estimate_result r;
            job->status = dc_estimate(job->ctx, &ray, &opt, seg, &r);
            job->radiance[j * job->width + i] = r.radiance[0] + r.radiance[1] + r.radiance[2];
        }
    }
    dc_segments_destroy(seg);
    return NULL;
}

/* The file is read once and shared: two threads sampling it concurrently
 * (per-step jitter, 4 light samples) give bit-identical pixels to one. */
static void test_wdas_threads(void **state)
{
    (void)state;
    require_data();
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", wdas), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", 0.02f), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    float lo[3], hi[3];
    assert_int_equal(dc_context_bounds(c, lo, hi), DC_OK);
    enum { W = 32, H = 24 };
    static float one[W * H], two[W * H];
    render_job solo = {c, lo, hi, 0, 1, W, H, one, DC_OK};
    render_rows(&solo);
    assert_int_equal(solo.status, DC_OK);
    render_job half[2] = {{c, lo, hi, 0, 2, W, H, two, DC_OK}, {c, lo, hi, 1, 2, W, H, two, DC_OK}};
    pthread_t tid[2];
    for (int t = 0; t < 2; ++t) assert_int_equal(pthread_create(&tid[t], NULL, render_rows, &half[t]), 0);
    for (int t = 0; t < 2; ++t) pthread_join(tid[t], NULL);
    assert_int_equal(half[0].status, DC_OK);
    assert_int_equal(half[1].status, DC_OK);
    int lit = 0;
    for (int k = 0; k < W * H; ++k) lit += one[k] > 0.0f;
    printf("  %d of %d pixels lit; two threads %s one\n", lit, W * H,
           memcmp(one, two, sizeof one) == 0 ? "match" : "DIFFER from");
    assert_true(lit > W * H / 10);
    assert_memory_equal(one, two, sizeof one);
    dc_context_destroy(c);
}

/* The unbiased reference estimator (which tracks against this shader's
 * per-interval majorants) and decoupled marching at one-voxel steps agree
 * on a pixel through the WDAS cloud: radiance and transmittance, each
 * within 4 standard errors of their difference (20000 rays each). */
static void test_wdas_reference_estimator(void **state)
{
    (void)state;
    require_data();
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", wdas), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", 0.02f), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    dc_segments *seg;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    enum { N = 20000 };
    double mean[2][2], se[2][2]; /* [estimator][radiance, transmittance] */
    for (int e = 0; e < 2; ++e) {
        dc_estimate_options opt;
        dc_estimate_options_init(&opt);
        opt.light = sun;
        opt.estimator = e ? DC_ESTIMATOR_REFERENCE : DC_ESTIMATOR_DECOUPLED;
        double sum[2] = {0, 0}, sum2[2] = {0, 0};
        for (int i = 0; i < N; ++i) {
            dc_ray ray = {{-20, 30, 300}, {0, 0, -1}, 0.0f, INFINITY, 0.0f, (uint64_t)(i + 1)};
            dc_estimate_result r;
            assert_int_equal(dc_estimate(c, &ray, &opt, seg, &r), DC_OK);
            const double x[2] = {r.radiance[0], r.transmittance[0]};
            for (int q = 0; q < 2; ++q) {
                sum[q] += x[q];
                sum2[q] += x[q] * x[q];
            }
        }
        for (int q = 0; q < 2; ++q) {
            mean[e][q] = sum[q] / N;
            se[e][q] = sqrt(fmax(sum2[q] / N - mean[e][q] * mean[e][q], 0.0) / N);
        }
    }
    printf("  radiance: decoupled %.5f +- %.5f, reference %.5f +- %.5f\n", mean[0][0], se[0][0],
           mean[1][0], se[1][0]);
    printf("  transmittance: decoupled %.5f +- %.5f, reference %.5f +- %.5f\n", mean[0][1],
           se[0][1], mean[1][1], se[1][1]);
    for (int q = 0; q < 2; ++q) {
        assert_true(mean[1][q] > 0.01); /* the pixel sees the cloud, and some light */
        assert_true(fabs(mean[0][q] - mean[1][q]) <
                    4 * sqrt(se[0][q] * se[0][q] + se[1][q] * se[1][q]));
    }
    dc_segments_destroy(seg);
    dc_context_destroy(c);
}

static int setup(void **state)
{
    (void)state;
    snprintf(wdas, sizeof wdas, "%s/wdas_cloud_sixteenth.vdb", data_dir);
    snprintf(smoke, sizeof smoke, "%s/smoke.vdb", data_dir);
    snprintf(fire, sizeof fire, "%s/embergen_fire_a_73.vdb", data_dir);
    ctx = vdbt_context(plugin_path);
    shader = vdbt_shader(ctx, "vdb");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    dc_context_destroy(ctx);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s PLUGIN.so DATA_DIR\n", argv[0]);
        return 2;
    }
    plugin_path = argv[1];
    data_dir = argv[2];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wdas_cloud),
        cmocka_unit_test(test_smoke),
        cmocka_unit_test(test_embergen_fire),
        cmocka_unit_test(test_brick_pool_equals_tree),
        cmocka_unit_test(test_wdas_render),
        cmocka_unit_test(test_wdas_threads),
        cmocka_unit_test(test_wdas_reference_estimator),
    };
    return cmocka_run_group_tests_name("vdb_data", tests, setup, teardown);
}
