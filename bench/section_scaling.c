/*
 * section_scaling.c - cost against the number of steps N per camera ray:
 * brute force against decoupled (L = 1 and 4) on the dense procedural block
 * (every step scatters) and on the WDAS cloud (sparse), with the counts
 * from dc_segments_stats, the wall time, the ratios, and the bound the
 * counts allow.
 *
 * The bound: brute force costs N + N_s S_b shader points per camera ray
 * (N_s scattering steps, each with a shadow ray of S_b points on average)
 * and decoupled N + L h S_b if its shadow rays cost as much (h: the share
 * of camera rays that scatter at all). For the block N_s = N and S_b = N,
 * so the bound is (N + N^2) / (N + L N).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "clock.h"
#include "render.h"
#include "sections.h"
#include "stage.h"

#define SCALING_SIZE 64
#define SCALING_SEED 0x5ca1ab1eull

static const int scaling_N[] = {25, 50, 100, 200, 400};
#define SCALING_COUNT 5

/* What one estimator run costs per camera ray. */
typedef struct run_cost {
    double camera_points, shadow_points, shadow_rays;
    double cpu;  /* thread CPU seconds for the whole image, best of the repeats */
    double wall; /* wall seconds of the same pass */
} run_cost;

/* Counts of the camera march alone: steps and scattering segments. */
typedef struct march_counts {
    double steps, scattering, hit; /* per camera ray; hit = share that scatters */
} march_counts;

static void pixel_ray(const scene *sc, int x, int y, dc_ray *ray)
{
    const uint64_t p = (uint64_t)y * SCALING_SIZE + (uint64_t)x;
    /* the seeds render_pass uses for sample 0 */
    const uint64_t seed = bench_hash(bench_hash(SCALING_SEED ^ bench_hash(p)) + 0);
    camera_ray(&sc->cam, ((float)x + 0.5f) / SCALING_SIZE, ((float)y + 0.5f) / SCALING_SIZE, seed, ray);
}

static int count_march(const scene *sc, dc_segments *seg, float rate, march_counts *out)
{
    dc_march_options mo;
    dc_march_options_init(&mo);
    mo.step_rate = rate;
    memset(out, 0, sizeof *out);
    dc_segments_reset_stats(seg);
    for (int y = 0; y < SCALING_SIZE; ++y)
        for (int x = 0; x < SCALING_SIZE; ++x) {
            dc_ray ray;
            pixel_ray(sc, x, y, &ray);
            if (dc_march(sc->ctx, &ray, &mo, seg) != DC_OK) return 0;
            uint32_t n = dc_segments_count(seg), scattering = 0;
            for (uint32_t i = 0; i < n; ++i) {
                dc_segment s;
                dc_segments_get(seg, i, &s);
                scattering += s.sigma_s[0] > 0.0f || s.sigma_s[1] > 0.0f || s.sigma_s[2] > 0.0f;
            }
            out->scattering += scattering;
            out->hit += dc_segments_scatter_probability(seg) > 0.0f;
        }
    dc_stats st;
    dc_segments_stats(seg, &st);
    const double rays = (double)SCALING_SIZE * SCALING_SIZE;
    out->steps = (double)st.steps / rays;
    out->scattering /= rays;
    out->hit /= rays;
    return 1;
}

/* Render the image once (or, for short runs, several times keeping the
 * fastest) and read the counts. */
static int measure(renderer *r, const render_settings *rs, run_cost *out)
{
    image img;
    if (!image_create(&img, SCALING_SIZE, SCALING_SIZE)) return 0;
    double best = INFINITY, wall = INFINITY, spent = 0.0;
    for (int rep = 0; rep < 7 && (rep < 1 || spent < 1.0); ++rep) {
        image_clear(&img);
        if (render_pass(r, rs, SCALING_SEED, 0, 1, &img) != DC_OK) {
            image_destroy(&img);
            return 0;
        }
        spent += r->cpu_seconds;
        if (r->cpu_seconds < best) {
            best = r->cpu_seconds;
            wall = r->wall_seconds;
        }
    }
    const double rays = (double)r->stats.rays;
    out->camera_points = (double)r->stats.shader_points / rays;
    out->shadow_points = (double)r->stats.shadow_points / rays;
    out->shadow_rays = (double)r->stats.shadow_rays / rays;
    out->cpu = best;
    out->wall = wall;
    image_destroy(&img);
    return 1;
}

/* Least-squares slope of log y against log x. */
static double loglog_slope(const double *x, const double *y, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
        const double lx = log(x[i]), ly = log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/* Camera-ray shader points per camera ray (all rays, those that miss the
 * cloud included) at the library's default step rate and jitter: the
 * figure that occupancy spans are meant to cut (issue 13). */
static int measure_default_rate(renderer *r, results *res)
{
    dc_estimate_options defaults;
    dc_estimate_options_init(&defaults);
    render_settings rs;
    render_settings_init(&rs);
    rs.estimator = DC_ESTIMATOR_DECOUPLED;
    rs.step_rate = defaults.march.step_rate;
    rs.jitter = defaults.march.jitter;
    rs.pixel_center = 1;
    run_cost cost;
    if (!measure(r, &rs, &cost)) return 0;
    row_key k = row_key_empty("scaling", "wdas", "decoupled");
    k.L = rs.light_samples;
    k.step_rate = rs.step_rate;
    k.jitter = jitter_name(rs.jitter);
    k.rpp = 1;
    results_row(res, &k, "camera_points_per_ray_default_rate", cost.camera_points);
    printf("at the default step rate (%g, %s jitter): %.1f camera points per camera ray\n", (double)rs.step_rate,
           jitter_name(rs.jitter), cost.camera_points);
    results_summary(res, "points_wdas_default", cost.camera_points);
    return 1;
}

enum { EST_BRUTE, EST_DEC1, EST_DEC4, EST_COUNT };
static const char *const est_names[EST_COUNT] = {"brute_force", "decoupled", "decoupled"};
static const uint32_t est_L[EST_COUNT] = {1, 1, 4};

static int run_medium(const bench_options *opt, results *res, medium_kind medium)
{
    const char *name = medium == MEDIUM_DENSE ? "dense" : "wdas";
    static scene sc; /* large (the timing shim lives inside); one at a time */
    scene_options so = {medium, 25, 1.0f, 0.8f, 0.3f, 0, NULL, 0, 0.0f, 0};
    if (medium == MEDIUM_CLOUD) so.density = 0.05f;
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    if (medium == MEDIUM_DENSE) {
        stage_dense_block(&sc, 1.0f);
    } else {
        stage_cloud_front(&sc, 1.0f);
        stage_point_sun(&sc);
    }
    renderer r;
    if (renderer_create(&r, &sc, 1) != DC_OK) {
        scene_destroy(&sc);
        return 1;
    }

    /* Steps per camera ray at rate 1, over the rays that meet the medium:
     * the rate for N is N over it. */
    march_counts base;
    if (!count_march(&sc, r.seg[0], 1.0f, &base)) goto fail;
    const double steps1 = base.hit > 0 ? base.steps / base.hit : 1.0;

    const int count = opt->quick ? 3 : SCALING_COUNT;
    double Ns[SCALING_COUNT], points[EST_COUNT][SCALING_COUNT], walls[EST_COUNT][SCALING_COUNT];
    printf("\n== Scaling in N: %s (%dx%d, 1 ray per pixel centre, one point light) ==\n", name, SCALING_SIZE,
           SCALING_SIZE);
    printf("%.0f%% of camera rays meet the medium; N is the steps on each of them (the per-ray columns average "
           "over all rays). Times: CPU of one thread.\n",
           100 * base.hit);
    if (medium == MEDIUM_CLOUD && !measure_default_rate(&r, res)) goto fail;
    printf("%5s %7s %-12s %2s %10s %10s %9s %8s %8s %8s %8s\n", "N", "rate", "estimator", "L", "camera/ray",
           "shadow/ray", "CPU ms", "pts x", "time x", "bound", "x/bound");
    for (int i = 0; i < count; ++i) {
        const double N = scaling_N[i];
        const float rate = (float)(N / steps1);
        march_counts mc;
        if (!count_march(&sc, r.seg[0], rate, &mc)) goto fail;
        run_cost cost[EST_COUNT];
        for (int e = 0; e < EST_COUNT; ++e) {
            render_settings rs;
            render_settings_init(&rs);
            rs.estimator = e == EST_BRUTE ? DC_ESTIMATOR_BRUTE_FORCE : DC_ESTIMATOR_DECOUPLED;
            rs.step_rate = rate;
            rs.light_samples = est_L[e];
            rs.pixel_center = 1;
            if (!measure(&r, &rs, &cost[e])) goto fail;
        }
        /* Mean points per brute-force shadow ray: the S_b of the bound. */
        const double Sb = cost[EST_BRUTE].shadow_rays > 0 ? cost[EST_BRUTE].shadow_points / cost[EST_BRUTE].shadow_rays
                                                          : 0.0;
        const double brute_total = cost[EST_BRUTE].camera_points + cost[EST_BRUTE].shadow_points;
        Ns[i] = N;
        for (int e = 0; e < EST_COUNT; ++e) {
            const double total = cost[e].camera_points + cost[e].shadow_points;
            points[e][i] = total;
            walls[e][i] = cost[e].cpu;
            row_key k = row_key_empty("scaling", name, est_names[e]);
            k.N = N;
            k.L = est_L[e];
            k.step_rate = rate;
            k.jitter = "step";
            k.rpp = 1;
            results_row(res, &k, "camera_points_per_ray", cost[e].camera_points);
            results_row(res, &k, "shadow_points_per_ray", cost[e].shadow_points);
            results_row(res, &k, "shadow_rays_per_ray", cost[e].shadow_rays);
            results_row(res, &k, "cpu_s", cost[e].cpu);
            results_row(res, &k, "wall_s", cost[e].wall);
            double px = NAN, wx = NAN, bound = NAN;
            if (e != EST_BRUTE) {
                px = brute_total / total;
                wx = cost[EST_BRUTE].cpu / cost[e].cpu;
                bound = (mc.steps + mc.scattering * Sb) / (mc.steps + est_L[e] * mc.hit * Sb);
                results_row(res, &k, "points_ratio", px);
                results_row(res, &k, "wall_ratio", wx);
                results_row(res, &k, "points_bound", bound);
                results_row(res, &k, "scattering_steps_per_ray", mc.scattering);
                if (N == 100 && est_L[e] == 1) {
                    char key[64];
                    snprintf(key, sizeof key, "points_ratio_%s", name);
                    results_summary(res, key, px);
                    snprintf(key, sizeof key, "points_bound_%s", name);
                    results_summary(res, key, px / bound);
                    if (medium == MEDIUM_DENSE) results_summary(res, "wall_ratio_dense", wx);
                }
            }
            printf("%5.0f %7.3f %-12s %2u %10.1f %10.1f %9.2f", N, (double)rate, est_names[e], est_L[e],
                   cost[e].camera_points, cost[e].shadow_points, 1e3 * cost[e].cpu);
            if (e == EST_BRUTE) printf("   (%.1f scattering steps/ray, %.1f points/shadow ray)\n", mc.scattering, Sb);
            else printf(" %8.2f %8.2f %8.2f %8.3f\n", px, wx, bound, px / bound);
        }
    }
    for (int e = 0; e < EST_COUNT; ++e) {
        const double sp = loglog_slope(Ns, points[e], count), sw = loglog_slope(Ns, walls[e], count);
        row_key k = row_key_empty("scaling", name, est_names[e]);
        k.L = est_L[e];
        results_row(res, &k, "slope_points", sp);
        results_row(res, &k, "slope_time", sw);
        printf("log-log slope in N, %s L=%u: points %.3f, time %.3f\n", est_names[e], est_L[e], sp, sw);
        if (medium == MEDIUM_DENSE && e == EST_DEC1) results_summary(res, "slope_decoupled", sw);
        if (medium == MEDIUM_DENSE && e == EST_BRUTE) results_summary(res, "slope_brute", sw);
    }
    renderer_destroy(&r);
    scene_destroy(&sc);
    return 0;
fail:
    fprintf(stderr, "dcbench: scaling (%s) failed\n", name);
    renderer_destroy(&r);
    scene_destroy(&sc);
    return 1;
}

int section_scaling(const bench_options *opt, results *res)
{
    int bad = run_medium(opt, res, MEDIUM_DENSE);
    bad |= run_medium(opt, res, MEDIUM_CLOUD);
    return bad;
}
