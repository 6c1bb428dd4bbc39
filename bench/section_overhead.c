/*
 * section_overhead.c - how much of a render is the integrator rather than
 * the shader: each medium's shader is wrapped in the timing shim
 * (timed_shader.h) and the time inside eval() is set against the render's
 * CPU time, for a trivial shader (homogeneous) and for the VDB shader.
 * "!eval" is the share outside eval(); "!shader" the share outside every
 * shader callback: samples() and spans() are called once per interval of
 * every camera and shadow ray, majorant() once per interval of a tracking
 * walk (none here); each is shown apart.
 * Then the fixed cost of a camera ray: decoupled renders of the dense block
 * at several step counts N, and the intercept of a line through their time
 * per camera ray.
 * Then the allocations per ray once warm, counted through the context's
 * allocator, for every estimator and for path continuation.
 */
#include <math.h>
#include <stdio.h>

#include "counting_allocator.h"
#include "render.h"
#include "sections.h"
#include "stage.h"

#define OVERHEAD_SIZE 64
#define OVERHEAD_SEED 0x0ca7ull

typedef struct overhead_case {
    const char *name;
    medium_kind medium;
    float density, rate;
} overhead_case;

/* The homogeneous box needs one sample; a rate of 100 gives it 100 steps
 * per camera ray, like the other media. */
static const overhead_case cases[] = {
    {"homogeneous", MEDIUM_HOMOGENEOUS, 1.0f, 100.0f},
    {"vdb", MEDIUM_CLOUD, 0.05f, 1.0f},
};

static void stage_case(scene *sc, medium_kind medium)
{
    if (medium == MEDIUM_CLOUD) {
        stage_cloud_front(sc, 1.0f);
        stage_point_sun(sc);
    } else {
        stage_dense_block(sc, 1.0f);
    }
}

static int measure_overhead(const bench_options *opt, results *res, const overhead_case *oc)
{
    static scene sc;
    scene_options so = {oc->medium, 25, oc->density, 0.8f, 0.3f, 1, NULL, 0, 0.0f, 0};
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    stage_case(&sc, oc->medium);
    renderer r;
    image img;
    if (renderer_create(&r, &sc, 1) != DC_OK || !image_create(&img, OVERHEAD_SIZE, OVERHEAD_SIZE)) {
        scene_destroy(&sc);
        return 1;
    }
    static const struct {
        dc_estimator est;
        uint32_t L;
        const char *name;
    } runs[] = {{DC_ESTIMATOR_DECOUPLED, 1, "decoupled"},
                {DC_ESTIMATOR_DECOUPLED, 4, "decoupled"},
                {DC_ESTIMATOR_BRUTE_FORCE, 1, "brute_force"}};
    int bad = 0;
    for (size_t i = 0; i < sizeof runs / sizeof runs[0] && !bad; ++i) {
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = runs[i].est;
        rs.light_samples = runs[i].L;
        rs.step_rate = oc->rate;
        rs.pixel_center = 1;
        /* Warm, then measure the fastest of a few passes (wall clock, as
         * the shim's: see timed_shader.c). */
        double best_total = INFINITY, best_share = 0.0, best_eval = 0.0, best_samples = 0.0, best_major = 0.0,
               best_spans = 0.0;
        uint64_t points = 0;
        for (int rep = 0; rep < (opt->quick ? 2 : 6) && !bad; ++rep) {
            image_clear(&img);
            timed_shader_reset(&sc.timed);
            if (render_pass(&r, &rs, OVERHEAD_SEED, 0, 1, &img) != DC_OK) bad = 1;
            const double eval = timed_shader_eval_seconds(&sc.timed);
            const double total = r.wall_seconds - timed_shader_instrument_seconds(&sc.timed);
            if (rep > 0 && total < best_total) {
                best_total = total;
                best_eval = eval;
                best_samples = timed_shader_samples_seconds(&sc.timed);
                best_major = timed_shader_majorant_seconds(&sc.timed);
                best_spans = timed_shader_spans_seconds(&sc.timed);
                best_share = 1.0 - eval / total;
                points = sc.timed.eval_points;
            }
        }
        if (bad) break;
        row_key k = row_key_empty("overhead", oc->name, runs[i].name);
        k.L = runs[i].L;
        k.step_rate = oc->rate;
        k.rpp = 1;
        const double best_other = best_samples + best_major + best_spans, per = 1e9 / (double)points;
        const double outside_shader = 1.0 - (best_eval + best_other) / best_total;
        results_row(res, &k, "overhead_fraction", best_share);
        results_row(res, &k, "overhead_fraction_all_callbacks", outside_shader);
        results_row(res, &k, "eval_ns_per_point", per * best_eval);
        results_row(res, &k, "samples_ns_per_point", per * best_samples);
        results_row(res, &k, "majorant_ns_per_point", per * best_major);
        results_row(res, &k, "spans_ns_per_point", per * best_spans);
        results_row(res, &k, "other_ns_per_point", per * (best_total - best_eval - best_other));
        printf("%-12s %-12s L=%u %7.1f ms %6.1f%% %6.1f%%  %7.1f %7.1f %7.1f %7.1f %7.1f\n", oc->name,
               runs[i].name, runs[i].L, 1e3 * best_total, 100 * best_share, 100 * outside_shader, per * best_eval,
               per * best_samples, per * best_major, per * best_spans, per * (best_total - best_eval - best_other));
        if (oc->medium == MEDIUM_CLOUD && i == 0) {
            results_summary(res, "overhead_vdb", best_share);
            results_summary(res, "vdb_ns_per_point", per * best_eval);
        }
    }
    image_destroy(&img);
    renderer_destroy(&r);
    scene_destroy(&sc);
    return bad;
}

/* Steps per camera ray (and per shadow ray) of the fixed-cost fit: short
 * rays, so that the intercept is read near the data rather than far below
 * it; 128 spans two of the library's batches. */
static const int fixed_N[] = {1, 2, 4, 8, 16, 32, 64, 128};
#define FIXED_COUNT (int)(sizeof fixed_N / sizeof fixed_N[0])
#define FIXED_SAMPLES 25 /* the dense block's steps per interval at rate 1 */

/* Least squares of y = a + b x with weights 1 / y^2, so that every point
 * counts by its relative error (the times span two decades). */
static void fit_line_relative(const double *x, const double *y, int n, double *a, double *b)
{
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
        const double w = 1.0 / (y[i] * y[i]);
        sw += w;
        sx += w * x[i];
        sy += w * y[i];
        sxx += w * x[i] * x[i];
        sxy += w * x[i] * y[i];
    }
    *b = (sw * sxy - sx * sy) / (sw * sxx - sx * sx);
    *a = (sy - *b * sx) / sw;
}

/* The fixed cost of a camera ray: what a decoupled L = 1 camera ray costs
 * whatever its step count (ray set-up, interval search, the distance
 * sample, the light call and the shadow ray's own set-up). On the dense
 * block every camera ray and its shadow ray have exactly N steps, so the
 * thread CPU time per camera ray is a + b N; a is the figure. */
static int measure_fixed_cost(const bench_options *opt, results *res)
{
    static scene sc;
    scene_options so = {MEDIUM_DENSE, FIXED_SAMPLES, 1.0f, 0.8f, 0.0f, 0, NULL, 0, 0.0f, 0};
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    stage_dense_block(&sc, 1.0f);
    renderer r;
    image img;
    if (renderer_create(&r, &sc, 1) != DC_OK || !image_create(&img, OVERHEAD_SIZE, OVERHEAD_SIZE)) {
        scene_destroy(&sc);
        return 1;
    }
    double N[FIXED_COUNT], per_ray[FIXED_COUNT];
    int bad = 0;
    for (int i = 0; i < FIXED_COUNT && !bad; ++i) {
        render_settings rs;
        render_settings_init(&rs);
        rs.step_rate = (float)fixed_N[i] / FIXED_SAMPLES;
        rs.pixel_center = 1;
        double best = INFINITY;
        for (int rep = 0; rep < (opt->quick ? 3 : 9) && !bad; ++rep) {
            image_clear(&img);
            bad = render_pass(&r, &rs, OVERHEAD_SEED, 0, 1, &img) != DC_OK;
            if (rep > 0 && r.cpu_seconds < best) best = r.cpu_seconds; /* the first pass warms */
        }
        if (bad) break;
        const double rays = (double)r.stats.rays;
        if ((double)r.stats.shader_points != rays * fixed_N[i]) {
            fprintf(stderr, "dcbench: fixed cost: %.2f camera points per ray at N = %d\n",
                    (double)r.stats.shader_points / rays, fixed_N[i]);
            bad = 1;
            break;
        }
        N[i] = fixed_N[i];
        per_ray[i] = best / rays;
        row_key k = row_key_empty("overhead", "fixed_cost_dense", "decoupled");
        k.N = N[i];
        k.L = 1;
        k.step_rate = rs.step_rate;
        k.jitter = jitter_name(rs.jitter);
        k.rpp = 1;
        results_row(res, &k, "cpu_us_per_ray", 1e6 * per_ray[i]);
    }
    if (!bad) {
        double a, b, worst = 0.0;
        fit_line_relative(N, per_ray, FIXED_COUNT, &a, &b);
        for (int i = 0; i < FIXED_COUNT; ++i) {
            const double off = fabs(per_ray[i] / (a + b * N[i]) - 1.0);
            if (off > worst) worst = off;
        }
        printf("fixed cost per camera ray (dense block, decoupled L=1, N = %d..%d steps per camera and shadow ray, "
               "thread CPU): %.3f us + %.1f ns x N (fit within %.1f%% at every N)\n",
               fixed_N[0], fixed_N[FIXED_COUNT - 1], 1e6 * a, 1e9 * b, 100 * worst);
        row_key k = row_key_empty("overhead", "fixed_cost_dense", "decoupled");
        k.L = 1;
        results_row(res, &k, "fixed_us_per_ray", 1e6 * a);
        results_row(res, &k, "ns_per_step", 1e9 * b);
        results_row(res, &k, "fit_worst_relative_residual", worst);
        results_summary(res, "fixed_us_per_ray", 1e6 * a);
    }
    image_destroy(&img);
    renderer_destroy(&r);
    scene_destroy(&sc);
    return bad;
}

/* Allocations per camera ray once warm, for every kind of per-ray call. */
static int measure_allocations(const bench_options *opt, results *res, double *worst)
{
    counting_allocator counts;
    dc_allocator alloc;
    counting_allocator_init(&counts, &alloc);
    static scene sc;
    scene_options so = {MEDIUM_CLOUD, 25, 0.05f, 0.9f, 0.3f, 0, &alloc, 1, 0.0f, 0};
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    stage_cloud_front(&sc, 1.0f);
    stage_eight_spheres(&sc);
    renderer r;
    image img;
    if (renderer_create(&r, &sc, 1) != DC_OK || !image_create(&img, 32, 32)) {
        scene_destroy(&sc);
        return 1;
    }
    static const struct {
        dc_estimator est;
        int bounces;
        uint32_t guide_points;
        const char *name;
    } runs[] = {{DC_ESTIMATOR_DECOUPLED, 0, 0, "decoupled"},
                {DC_ESTIMATOR_DECOUPLED, 0, 8, "decoupled_guided"},
                {DC_ESTIMATOR_BRUTE_FORCE, 0, 0, "brute_force"},
                {DC_ESTIMATOR_REFERENCE, 0, 0, "tracking"},
                {DC_ESTIMATOR_DECOUPLED, 4, 0, "decoupled_paths"},
                {DC_ESTIMATOR_BRUTE_FORCE, 4, 0, "brute_force_paths"}};
    int bad = 0;
    *worst = 0.0;
    (void)opt;
    for (size_t i = 0; i < sizeof runs / sizeof runs[0] && !bad; ++i) {
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = runs[i].est;
        rs.light_samples = 4;
        rs.max_bounces = runs[i].bounces;
        rs.guide_points = runs[i].guide_points;
        rs.indirect_rate = 0.5f;
        image_clear(&img);
        bad |= render_pass(&r, &rs, 1, 0, 2, &img) != DC_OK; /* warm up */
        const uint64_t before = counting_allocator_allocs(&counts);
        bad |= render_pass(&r, &rs, 2, 0, 4, &img) != DC_OK;
        const double per_ray = (double)(counting_allocator_allocs(&counts) - before) / (double)r.stats.rays;
        if (per_ray > *worst) *worst = per_ray;
        row_key k = row_key_empty("overhead", "allocations", runs[i].name);
        results_row(res, &k, "allocs_per_ray", per_ray);
        printf("allocations per ray once warm, %-18s %g (%llu rays)\n", runs[i].name, per_ray,
               (unsigned long long)r.stats.rays);
    }
    image_destroy(&img);
    renderer_destroy(&r);
    scene_destroy(&sc);
    return bad;
}

int section_overhead(const bench_options *opt, results *res)
{
    printf("\n== Integrator overhead: time outside shader eval (%dx%d, 1 ray per pixel centre, wall clock) ==\n",
           OVERHEAD_SIZE, OVERHEAD_SIZE);
    printf("%-12s %-16s %10s %7s %7s  %7s %7s %7s %7s %7s\n", "shader", "estimator", "time", "!eval", "!shader",
           "eval", "samples", "majrnt", "spans", "rest");
    printf("%-12s %-16s %10s %7s %7s  %7s %7s %7s %7s %7s\n", "", "", "", "", "", "ns/pt", "ns/pt", "ns/pt", "ns/pt",
           "ns/pt");
    int bad = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) bad |= measure_overhead(opt, res, &cases[i]);
    bad |= measure_fixed_cost(opt, res);
    double worst = 0.0;
    bad |= measure_allocations(opt, res, &worst);
    results_summary(res, "allocs_per_ray", worst);
    return bad;
}
