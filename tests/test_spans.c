/*
 * test_spans.c - occupancy spans (shader ABI 1.1): a shader that says where
 * it is empty is not stepped or evaluated there, renders the same as its
 * twin without spans (within noise), and its local majorants drive the
 * tracking walks. The test shader is a spherical shell (a volume with a
 * hole) whose closed-form transmittance is exp(-rho * chord length in the
 * shell).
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

#define R_OUT 1.0
#define R_IN 0.6
#define RHO 2.0f

typedef struct shell_counts {
    uint64_t inside_hole; /* points eval() was asked for in the empty core */
} shell_counts;
static shell_counts counts;

static dc_status shell_init(const dc_init_args *args)
{
    *args->instance = NULL;
    return DC_OK;
}

static void shell_release(void *instance) { (void)instance; }

static dc_status shell_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) args->lower[k] = (float)-R_OUT, args->upper[k] = (float)R_OUT;
    return DC_OK;
}

/* Eight steps per object unit: the shell's surfaces are the only feature. */
static uint32_t samples_over(const float *dir, float t0, float t1)
{
    const float len = (t1 - t0) * sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const float n = ceilf(8.0f * len);
    return n >= 1.0f ? (uint32_t)n : 1u;
}

static uint32_t shell_samples(const dc_interval_args *args) { return samples_over(args->dir, args->t0, args->t1); }

static void shell_eval(const dc_eval_args *args)
{
    for (uint32_t i = 0; i < args->count; ++i) {
        const double r2 = (double)args->px[i] * args->px[i] + (double)args->py[i] * args->py[i] +
                          (double)args->pz[i] * args->pz[i];
        if (r2 < R_IN * R_IN) {
            counts.inside_hole++;
            continue;
        }
        if (r2 > R_OUT * R_OUT) continue;
        for (int c = 0; c < 3; ++c) args->out.sigma_s[c][i] = 0.7f * RHO, args->out.sigma_a[c][i] = 0.3f * RHO;
    }
}

static dc_status shell_majorant(const dc_interval_args *args, float *out)
{
    (void)args;
    *out = RHO * 1.0001f;
    return DC_OK;
}

/* Where o + t d crosses the sphere of radius r: 1 and [*a, *b], or 0. */
static int chord(const float *o, const float *d, double r, double *a, double *b)
{
    const double dd = (double)d[0] * d[0] + (double)d[1] * d[1] + (double)d[2] * d[2];
    const double od = (double)o[0] * d[0] + (double)o[1] * d[1] + (double)o[2] * d[2];
    const double oo = (double)o[0] * o[0] + (double)o[1] * o[1] + (double)o[2] * o[2];
    const double disc = od * od - dd * (oo - r * r);
    if (!(disc > 0.0)) return 0;
    *a = (-od - sqrt(disc)) / dd;
    *b = (-od + sqrt(disc)) / dd;
    return 1;
}

/* The shell's one or two occupied stretches, with their own counts and a
 * local majorant; nothing in the hole. */
static dc_status shell_spans(const dc_spans_args *args)
{
    double a, b, c, e;
    uint32_t n = 0;
    if (chord(args->org, args->dir, R_OUT * (1 + 1e-6), &a, &b)) {
        const int hole = chord(args->org, args->dir, R_IN * (1 - 1e-6), &c, &e);
        const double pieces[2][2] = {{a, hole ? c : b}, {hole ? e : b, b}};
        for (int k = 0; k < (hole ? 2 : 1); ++k) {
            float t0 = (float)pieces[k][0], t1 = (float)pieces[k][1];
            if (t0 < args->t0) t0 = args->t0;
            if (t1 > args->t1) t1 = args->t1;
            if (!(t1 > t0)) continue;
            const dc_span sp = {t0, t1, samples_over(args->dir, t0, t1), RHO * 1.0001f};
            args->spans[n++] = sp;
        }
    }
    *args->count = n;
    return DC_OK;
}

static const dc_param_desc no_params[1] = {{0}};
static const dc_shader_desc shell_with = {
    DC_ABI_HEADER(dc_shader_desc), "shell_spans", NULL, 0u, no_params, 0, shell_init, shell_release,
    shell_bounds, shell_samples, shell_eval, shell_majorant, NULL, shell_spans};
static const dc_shader_desc shell_without = {
    DC_ABI_HEADER(dc_shader_desc), "shell_plain", NULL, 0u, no_params, 0, shell_init, shell_release,
    shell_bounds, shell_samples, shell_eval, shell_majorant, NULL, NULL};
static const dc_shader_desc *const shell_list[] = {&shell_with, &shell_without};
static const dc_plugin_desc shell_plugin = {DC_ABI_HEADER(dc_plugin_desc), "shells", "1.0.0", shell_list, 2};

static dc_context *shell_context(const char *shader)
{
    dc_context *ctx = dct_context_new(NULL);
    assert_int_equal(dc_context_register_plugin(ctx, &shell_plugin, NULL), DC_OK);
    dc_volume *v = NULL;
    assert_int_equal(dc_volume_create(ctx, shader, &v), DC_OK);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    return ctx;
}

/* The exact transmittance through the shell along the unit ray. */
static double shell_transmittance(const dc_ray *ray)
{
    double a, b, c, e, len = 0.0;
    if (chord(ray->org, ray->dir, R_OUT, &a, &b)) {
        len = b - a;
        if (chord(ray->org, ray->dir, R_IN, &c, &e)) len -= e - c;
    }
    return exp(-RHO * len);
}


/* Rays through the hole, through the shell only, and missing it. */
static dc_ray grid_ray(int i)
{
    const float y = -1.1f + 2.2f * (float)(i % 12) / 11.0f, z = -0.2f + 0.05f * (float)(i / 12);
    return dct_ray(-3.0f, y, z, 1.0f, 0.0f, 0.0f, 0.0f, 6.0f, 11u + (uint64_t)i);
}

static void test_spans_skip_the_hole(void **state)
{
    (void)state;
    dc_context *with = shell_context("shell_spans"), *without = shell_context("shell_plain");
    dc_segments *sw = NULL, *so = NULL;
    assert_int_equal(dc_segments_create(with, &sw), DC_OK);
    assert_int_equal(dc_segments_create(without, &so), DC_OK);
    double worst = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
        dc_context *ctx = pass ? with : without;
        dc_segments *seg = pass ? sw : so;
        counts.inside_hole = 0;
        dc_march_options mo;
        dc_march_options_init(&mo);
        mo.jitter = DC_JITTER_MIDPOINT;
        for (int i = 0; i < 96; ++i) {
            dc_ray ray = grid_ray(i);
            assert_int_equal(dc_march(ctx, &ray, &mo, seg), DC_OK);
            float tau[3];
            dc_segments_optical_depth(seg, 6.0f, tau);
            const double want = -log(shell_transmittance(&ray));
            /* Without spans a step straddling one of the four surfaces is
             * wrong by at most rho h (h = 1/8); with them the steps end on
             * the surfaces, so only rounding is left. */
            const double err = fabs(tau[0] - want);
            if (pass && err > worst) worst = err;
            assert_true(err <= (pass ? 1e-4 * (1.0 + want) : 4.0 * RHO * 0.125 + 1e-4));
        }
        dc_stats st;
        dc_segments_stats(seg, &st);
        print_message("%s: %llu camera points, %llu in the hole\n", pass ? "with spans" : "without spans",
                      (unsigned long long)st.shader_points, (unsigned long long)counts.inside_hole);
        if (pass) assert_int_equal(counts.inside_hole, 0);
        else assert_true(counts.inside_hole > 100);
    }
    print_message("worst optical-depth error with spans: %.2e\n", worst);
    dc_stats a, b;
    dc_segments_stats(sw, &a);
    dc_segments_stats(so, &b);
    assert_true(a.shader_points < 0.8 * b.shader_points);

    /* The estimators agree with and without spans, within noise. */
    for (int e = 0; e < 3; ++e) {
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        eo.estimator = (dc_estimator)e;
        eo.light = dct_distant_light_sample;
    eo.light_user = (void *)&dct_light_from_above;
        eo.light_samples = 4;
        eo.march.jitter = DC_JITTER_PER_STEP;
        dct_running rw = {0, 0, 0}, ro = {0, 0, 0}, tw = {0, 0, 0};
        for (int k = 0; k < 4000; ++k) {
            dc_ray ray = grid_ray(k % 96);
            ray.seed = 5000u + (uint64_t)k;
            dc_estimate_result x, y;
            assert_int_equal(dc_estimate(with, &ray, &eo, sw, &x), DC_OK);
            assert_int_equal(dc_estimate(without, &ray, &eo, so, &y), DC_OK);
            dct_running_add(&rw, x.radiance[0]);
            dct_running_add(&ro, y.radiance[0]);
            dct_running_add(&tw, x.transmittance[0] - shell_transmittance(&ray));
        }
        const double se = sqrt(dct_running_se(&rw) * dct_running_se(&rw) + dct_running_se(&ro) * dct_running_se(&ro));
        print_message("estimator %d: radiance %.5f with spans, %.5f without (%+.1f SE); transmittance error %+.2e\n", e,
                      rw.mean, ro.mean, (rw.mean - ro.mean) / se, tw.mean);
        /* Marching moves the steps (and their surface bias) a little. */
        assert_true(fabs(rw.mean - ro.mean) <= 4.0 * se + (e == 2 ? 0.0 : 0.01 * ro.mean));
        if (e == 2) assert_true(fabs(tw.mean) <= 4.0 * dct_running_se(&tw) + 1e-4); /* tracking: unbiased */
    }
    dc_segments_destroy(sw);
    dc_segments_destroy(so);
    dc_context_destroy(with);
    dc_context_destroy(without);
}

/* Free flight and ratio tracking take the spans' own majorants. */
static void test_spans_drive_tracking(void **state)
{
    (void)state;
    dc_context *ctx = shell_context("shell_spans");
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    counts.inside_hole = 0;
    for (int i = 0; i < 96; ++i) {
        dc_ray ray = grid_ray(i);
        dct_running T = {0, 0, 0};
        for (int k = 0; k < 400; ++k) {
            ray.seed = 77u + (uint64_t)(k * 96 + i);
            float t[3];
            assert_int_equal(dc_transmittance_tracked(ctx, &ray, NULL, seg, t), DC_OK);
            dct_running_add(&T, t[0]);
        }
        const double want = shell_transmittance(&ray);
        assert_true(fabs(T.mean - want) <= 4.0 * dct_running_se(&T) + 1e-6);
    }
    assert_int_equal(counts.inside_hole, 0);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spans_skip_the_hole),
        cmocka_unit_test(test_spans_drive_tracking),
    };
    return cmocka_run_group_tests_name("spans", tests, NULL, NULL);
}
