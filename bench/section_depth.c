/*
 * section_depth.c - what the path costs at depth, and what coarser data
 * there buys: regime (c) (the WDAS cloud, every order of scattering, one
 * sphere light, its unbiased reference) rendered with one configuration
 * per row, each changing one per-depth choice of the plain decoupled
 * configuration that reached 3% first in the equal-error sweeps (camera
 * step rate 0.5, L 1, per-ray jitter; secondary segments at half the
 * camera rate; roulette from bounce 8, at most 64 bounces):
 *   - the roulette depth (1, 2, 3, 5, 8, 16);
 *   - the secondary segments' step rate (a quarter, half, the camera's);
 *   - free flight (delta tracking with one light sample) from bounce 1,
 *     2, 3 on instead of a recorded march;
 *   - levels of detail: the cloud with vdb.so's `levels` 2 (mean-filtered
 *     2x and 4x copies of the grid) and dc_path_options.lod_bounce asking
 *     for them from some bounce on.
 * For each row: the CPU time of a path (all its bounces, the camera rays
 * that miss the cloud included), the relative variance of one path, their
 * product's inverse (the efficiency: time to an error e is about pixels x
 * cost x variance / e^2), and the bias against the unbiased reference:
 * the mean's relative difference (with its standard error) and the RMS
 * difference per pixel beyond both images' noise. Rows render the same
 * camera samples with the same seeds, so the rows' mean differences from
 * the first row are also given paired (their noise partly cancels).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ground_truth.h"
#include "regimes.h"
#include "render.h"
#include "sections.h"

#define DEPTH_SEED 0x6465707468ull /* "depth" */
#define DEPTH_LEVELS 2             /* vdb.so's levels for the rows that ask for them */

typedef struct depth_row {
    const char *name;
    int roulette_depth;
    float indirect_factor; /* secondary rate / camera rate */
    uint32_t free_flight_depth;
    int levels; /* the scene with vdb.so's levels */
    uint32_t lod_bounce[DC_PATH_LOD_BOUNCES];
} depth_row;

static const depth_row rows[] = {
    {"as (c): roulette 8, secondary rate x0.5", 8, 0.5f, 0, 0, {0}},
    {"roulette from bounce 1", 1, 0.5f, 0, 0, {0}},
    {"roulette from bounce 2", 2, 0.5f, 0, 0, {0}},
    {"roulette from bounce 3", 3, 0.5f, 0, 0, {0}},
    {"roulette from bounce 5", 5, 0.5f, 0, 0, {0}},
    {"roulette from bounce 16", 16, 0.5f, 0, 0, {0}},
    {"secondary rate x0.25", 8, 0.25f, 0, 0, {0}},
    {"secondary rate x1", 8, 1.0f, 0, 0, {0}},
    {"free flight from bounce 1", 8, 0.5f, 1, 0, {0}},
    {"free flight from bounce 2", 8, 0.5f, 2, 0, {0}},
    {"free flight from bounce 3", 8, 0.5f, 3, 0, {0}},
    {"levels 2 built, every ray at level 0", 8, 0.5f, 0, DEPTH_LEVELS, {0}},
    {"level 1 from bounce 1", 8, 0.5f, 0, DEPTH_LEVELS, {1, 1, 1, 1, 1, 1, 1, 1}},
    {"level 1 from bounce 2", 8, 0.5f, 0, DEPTH_LEVELS, {0, 1, 1, 1, 1, 1, 1, 1}},
    {"level 1 from bounce 2, level 2 from bounce 4", 8, 0.5f, 0, DEPTH_LEVELS, {0, 1, 1, 2, 2, 2, 2, 2}},
    {"level 2 from bounce 1", 8, 0.5f, 0, DEPTH_LEVELS, {2, 2, 2, 2, 2, 2, 2, 2}},
    {"level 2 from bounce 2", 8, 0.5f, 0, DEPTH_LEVELS, {0, 2, 2, 2, 2, 2, 2, 2}},
    {"level 1 from bounce 1, secondary rate x1", 8, 1.0f, 0, DEPTH_LEVELS, {1, 1, 1, 1, 1, 1, 1, 1}},
    {"level 2 from bounce 1, secondary rate x1", 8, 1.0f, 0, DEPTH_LEVELS, {2, 2, 2, 2, 2, 2, 2, 2}},
};
#define ROWS (sizeof rows / sizeof rows[0])

typedef struct depth_figures {
    double cost_us, variance, efficiency;
    double mean_bias, mean_bias_error; /* against the reference */
    double rms_bias;                   /* per pixel, beyond both noises */
    double paired, paired_error;       /* mean difference from row 0, relative to the reference mean */
} depth_figures;

/* Variance of one pixel value's mean from the image's own samples. */
static double mean_variance(const image *img, size_t i)
{
    const double n = (double)img->samples, m = img->sum[i] / n;
    const double v = (img->sum2[i] / n - m * m) * n / (n - 1.0);
    return v > 0.0 ? v / n : 0.0;
}

static void compare(const image *img, const image *ref, const image *first, depth_figures *f)
{
    const size_t n = (size_t)img->width * (size_t)img->height * 3;
    const double nr = (double)ref->samples, ni = (double)img->samples, ref_mean = image_mean(ref);
    double sum_d = 0.0, var_sum = 0.0, ms = 0.0, var_img = 0.0, sum_p = 0.0, sum_p2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
        const double vi = mean_variance(img, i), vr = ref->var_mean ? ref->var_mean[i] : mean_variance(ref, i);
        const double d = img->sum[i] / ni - ref->sum[i] / nr;
        sum_d += d;
        var_sum += vi + vr;
        ms += d * d - vi - vr;
        var_img += vi;
        const double p = img->sum[i] / ni - first->sum[i] / (double)first->samples;
        sum_p += p;
        sum_p2 += p * p;
    }
    (void)var_img;
    f->mean_bias = sum_d / (double)n / ref_mean;
    f->mean_bias_error = sqrt(var_sum) / (double)n / ref_mean;
    f->rms_bias = ms > 0.0 ? sqrt(ms / (double)n) / ref_mean : 0.0;
    const double pm = sum_p / (double)n, pv = sum_p2 / (double)n - pm * pm;
    f->paired = pm / ref_mean;
    f->paired_error = sqrt(pv > 0.0 ? pv / (double)n : 0.0) / ref_mean;
}

int section_depth(const bench_options *opt, results *res)
{
    const regime *g = regime_find('c');
    static scene base, lod;
    printf("\n== Per depth: the cost and variance of a path and its bias, regime (c) (%dx%d, all orders, unbiased "
           "reference) ==\n",
           g->width, g->height);
    if (scene_create(&base, &opt->paths, &g->medium) != DC_OK) return 1;
    g->stage(&base, (float)g->width / (float)g->height);
    scene_options lo = g->medium;
    lo.levels = DEPTH_LEVELS;
    if (scene_create(&lod, &opt->paths, &lo) != DC_OK) {
        scene_destroy(&base);
        return 1;
    }
    /* The same camera and light as the plain cloud's (the levels' wider
     * bounds would frame another picture). */
    lod.cam = base.cam;
    lod.lights = base.lights;
    ground_truth gt;
    if (!ground_truth_get(opt, g, &base, &gt)) {
        scene_destroy(&lod);
        scene_destroy(&base);
        return 1;
    }
    printf("reference: unbiased, %llu rays per pixel, noise %.2f%% (%s)\n", (unsigned long long)gt.ref.samples,
           100 * gt.ref_noise, gt.cached ? "cached" : "new");
    const uint32_t rpp = opt->quick ? 64 : 2048;
    printf("%-48s %9s %9s %9s %16s %8s %16s %9s\n", "configuration (camera rate 0.5, L 1, per-ray jitter)", "us/path",
           "variance", "1/(c v)", "mean vs ref", "RMS bias", "mean vs row 1", "to 3% ms");
    image first, img;
    memset(&first, 0, sizeof first);
    memset(&img, 0, sizeof img);
    int bad = !image_create(&first, g->width, g->height) || !image_create(&img, g->width, g->height);
    for (size_t k = 0; k < ROWS && !bad; ++k) {
        const depth_row *row = &rows[k];
        const scene *sc = row->levels ? &lod : &base;
        render_settings rs;
        render_settings_init(&rs);
        rs.step_rate = 0.5f;
        rs.indirect_rate = rs.step_rate * row->indirect_factor;
        rs.jitter = DC_JITTER_PER_RAY;
        rs.max_bounces = g->max_bounces;
        rs.roulette_depth = row->roulette_depth;
        rs.free_flight_depth = row->free_flight_depth;
        memcpy(rs.lod_bounce, row->lod_bounce, sizeof rs.lod_bounce);
        renderer r;
        if (renderer_create(&r, sc, opt->threads) != DC_OK) {
            bad = 1;
            break;
        }
        image *out = k == 0 ? &first : &img;
        image_clear(out);
        bad = render_pass(&r, &rs, DEPTH_SEED, 0, rpp, out) != DC_OK;
        const double cpu = r.cpu_seconds;
        renderer_destroy(&r);
        if (bad) break;
        depth_figures f;
        const size_t n = (size_t)g->width * (size_t)g->height * 3;
        double var = 0.0;
        for (size_t i = 0; i < n; ++i) var += mean_variance(out, i) * rpp;
        const double ref_mean = image_mean(&gt.ref);
        f.variance = var / (double)n / (ref_mean * ref_mean);
        f.cost_us = 1e6 * cpu / ((double)g->width * g->height * rpp);
        f.efficiency = 1.0 / (f.cost_us * f.variance);
        compare(out, &gt.ref, &first, &f);
        /* time to 3% by the error law: pixels x cost x variance / (e^2 - bias^2) */
        const double e2 = 0.03 * 0.03 - f.rms_bias * f.rms_bias;
        const double to3 = e2 > 0.0 ? 1e-3 * (double)g->width * g->height * f.cost_us * f.variance / e2 : INFINITY;
        printf("%-48s %9.1f %9.3f %9.4f %+7.2f%% +-%.2f%% %7.2f%% %+7.2f%% +-%.2f%% %9.0f\n", row->name, f.cost_us,
               f.variance, f.efficiency, 100 * f.mean_bias, 100 * f.mean_bias_error, 100 * f.rms_bias,
               100 * f.paired, 100 * f.paired_error, to3);
        row_key key = row_key_empty("depth", g->name, row->name);
        key.step_rate = rs.step_rate;
        key.L = 1;
        key.jitter = jitter_name(rs.jitter);
        key.rpp = rpp;
        results_row(res, &key, "cost_per_path_us", f.cost_us);
        results_row(res, &key, "variance_per_path", f.variance);
        results_row(res, &key, "efficiency", f.efficiency);
        results_row(res, &key, "mean_bias", f.mean_bias);
        results_row(res, &key, "mean_bias_error", f.mean_bias_error);
        results_row(res, &key, "rms_bias", f.rms_bias);
        results_row(res, &key, "paired_mean_difference", f.paired);
        results_row(res, &key, "paired_mean_difference_error", f.paired_error);
        results_row(res, &key, "predicted_ms_to_3pct", to3);
    }
    image_destroy(&first);
    image_destroy(&img);
    ground_truth_destroy(&gt);
    scene_destroy(&lod);
    scene_destroy(&base);
    return bad;
}
