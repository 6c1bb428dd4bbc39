/*
 * ground_truth.c - building, caching and checking references.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "clock.h"
#include "ground_truth.h"
#include "render.h"

#define REPLICAS 8
#define REF_SEED 0x7265660000000000ull   /* "ref" */
#define CHECK_SEED 0x63686b0000000000ull /* "chk" */
#define REF_MAX_SECONDS 3600.0
#define CHECK_MAX_SECONDS 900.0
/* Names the way render.c continues paths; change it when that changes. */
#define PATH_MODEL "dc_bounce_sample; indirect rays L 1; unbiased: free flight + dc_direct_light"

/* FNV-1a over the bytes of a value. */
static void digest(uint64_t *h, const void *data, size_t size)
{
    const unsigned char *p = (const unsigned char *)data;
    for (size_t i = 0; i < size; ++i) *h = (*h ^ p[i]) * 0x100000001b3ull;
}

/* Everything that defines the regime's image: medium, staging, film,
 * scattering order, and the reference settings. */
static void cache_key(const regime *g, const scene *sc, double ref_noise, double check_noise, char *key,
                      size_t size)
{
    uint64_t h = 0xcbf29ce484222325ull;
    const scene_options *m = &g->medium;
    digest(&h, &m->medium, sizeof m->medium);
    digest(&h, &m->density, sizeof m->density);
    digest(&h, &m->albedo, sizeof m->albedo);
    digest(&h, &m->g, sizeof m->g);
    digest(&h, &m->fog, sizeof m->fog);
    digest(&h, &sc->cam, sizeof sc->cam);
    digest(&h, &sc->lights.count, sizeof sc->lights.count);
    digest(&h, sc->lights.lights, (size_t)sc->lights.count * sizeof sc->lights.lights[0]);
    digest(&h, sc->lower, sizeof sc->lower);
    digest(&h, sc->upper, sizeof sc->upper);
    const int film[8] = {g->width,       g->height, g->pixel_center,   g->max_bounces,
                         g->roulette_depth, (int)g->ref_L, g->ref_unbiased, REPLICAS};
    digest(&h, film, sizeof film);
    const float rates[2] = {g->ref_rate, g->indirect_factor};
    digest(&h, rates, sizeof rates);
    const int technique = (int)g->ref_distance;
    digest(&h, &technique, sizeof technique);
    /* How render.c continues paths is part of a multiple-scattering image;
     * single scattering never reaches that code, so its keys stay. */
    if (g->max_bounces > 0) digest(&h, PATH_MODEL, sizeof PATH_MODEL);
    snprintf(key, size, "%s %dx%d %s ref_rate=%g L=%u bounces=%d roulette=%d noise=%g/%g digest=%016llx", g->name,
             g->width, g->height, g->ref_unbiased ? "unbiased" : "decoupled", (double)g->ref_rate, (unsigned)g->ref_L,
             g->max_bounces, g->roulette_depth, ref_noise, check_noise, (unsigned long long)h);
}

/* Render REPLICAS independent images with rs, adding samples until their
 * combined noise is below target (or max_seconds pass). */
static int build(const regime *g, const scene *sc, int threads, const render_settings *rs, uint64_t seed,
                 double target, double max_seconds, const char *what, image *out, double *seconds)
{
    renderer r;
    image rep[REPLICAS];
    if (renderer_create(&r, sc, threads) != DC_OK) return 0;
    int ok = 1;
    for (int k = 0; k < REPLICAS; ++k) ok &= image_create(&rep[k], g->width, g->height);
    const double t0 = clock_wall();
    uint32_t add = 1;
    memset(out, 0, sizeof *out);
    while (ok) {
        for (int k = 0; k < REPLICAS && ok; ++k)
            ok = render_pass(&r, rs, seed + (uint64_t)k, (uint32_t)rep[k].samples, add, &rep[k]) == DC_OK;
        if (!ok) break;
        image_destroy(out);
        if (!(ok = image_combine_replicas(rep, REPLICAS, out))) break;
        const double noise = image_noise(out), spent = clock_wall() - t0;
        fprintf(stderr, "dcbench: %s %s: %llu samples per pixel, noise %.3f%%, %.0f s\n", g->name, what,
                (unsigned long long)out->samples, 100.0 * noise, spent);
        if (noise <= target || spent > max_seconds) break;
        /* Aim 10% past the prediction, at most 4x more per round. */
        const double have = (double)rep[0].samples;
        double want = have * (noise / target) * (noise / target) * 1.1 - have;
        if (want > 4.0 * have) want = 4.0 * have;
        add = want < 1.0 ? 1u : (uint32_t)ceil(want);
    }
    *seconds = clock_wall() - t0;
    for (int k = 0; k < REPLICAS; ++k) image_destroy(&rep[k]);
    renderer_destroy(&r);
    return ok;
}

void ground_truth_compare(ground_truth *gt)
{
    const image *a = &gt->ref, *b = &gt->check;
    const size_t n = (size_t)a->width * (size_t)a->height * 3;
    double ms = 0.0, var_b = 0.0, var_a = 0.0, excess2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
        const double d = a->sum[i] / (double)a->samples - b->sum[i] / (double)b->samples;
        const double excess = d * d - a->var_mean[i] - b->var_mean[i]; /* the squared bias, per value */
        ms += d * d;
        var_a += a->var_mean[i];
        var_b += b->var_mean[i];
        excess2 += excess * excess;
    }
    const double ma = image_mean(a), mb = image_mean(b);
    gt->mean_bias = (ma - mb) / mb;
    gt->mean_bias_error = sqrt(var_a + var_b) / (double)n / mb;
    const double resid = ms / (double)n - (var_a + var_b) / (double)n;
    gt->rms_bias = resid > 0.0 ? sqrt(resid) / ma : 0.0;
    /* The standard error of resid, from the spread of the per-value excesses. */
    const double spread = excess2 / (double)n - resid * resid;
    const double bound = resid + 2.0 * sqrt((spread > 0.0 ? spread : 0.0) / (double)n);
    gt->rms_bias_bound = bound > 0.0 ? sqrt(bound) / ma : 0.0;
}

static void info_path(const bench_options *opt, const regime *g, const char *what, char *out, size_t size)
{
    snprintf(out, size, "%s/%s_%s%s.info", opt->paths.out_dir, what, g->name, opt->quick ? "_quick" : "");
}

static void save_seconds(const char *path, double seconds)
{
    FILE *f = fopen(path, "w");
    if (!f) return;
    fprintf(f, "%.3f\n", seconds);
    fclose(f);
}

static double load_seconds(const char *path)
{
    double s = NAN;
    FILE *f = fopen(path, "r");
    if (!f) return s;
    if (fscanf(f, "%lf", &s) != 1) s = NAN;
    fclose(f);
    return s;
}

int ground_truth_get(const bench_options *opt, const regime *g, const scene *sc, ground_truth *gt)
{
    memset(gt, 0, sizeof *gt);
    char key[512], path[4096], ipath[4096];
    /* --quick builds rough references of its own, to exercise the code. */
    const double ref_noise = opt->quick ? 0.03 : g->ref_noise, check_noise = opt->quick ? 0.08 : g->check_noise;
    const char *suffix = opt->quick ? "_quick" : "";
    cache_key(g, sc, ref_noise, check_noise, key, sizeof key);
    int loaded = 1;

    /* The reference. */
    snprintf(path, sizeof path, "%s/ref_%s%s.bin", opt->paths.out_dir, g->name, suffix);
    info_path(opt, g, "ref", ipath, sizeof ipath);
    if (image_load(&gt->ref, path, key, g->width, g->height) && gt->ref.var_mean) {
        gt->ref_seconds = load_seconds(ipath);
    } else {
        loaded = 0;
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = g->ref_unbiased ? DC_ESTIMATOR_REFERENCE : DC_ESTIMATOR_DECOUPLED;
        if (!g->ref_unbiased) {
            rs.step_rate = g->ref_rate;
            rs.indirect_rate = g->ref_rate * g->indirect_factor;
            rs.light_samples = g->ref_L;
            rs.distance_sampling = g->ref_distance;
        }
        rs.pixel_center = g->pixel_center;
        rs.max_bounces = g->max_bounces;
        rs.roulette_depth = g->roulette_depth;
        if (!build(g, sc, opt->threads, &rs, REF_SEED, ref_noise, REF_MAX_SECONDS, "reference", &gt->ref,
                   &gt->ref_seconds))
            return 0;
        if (!image_save(&gt->ref, path, key)) fprintf(stderr, "dcbench: could not write %s\n", path);
        save_seconds(ipath, gt->ref_seconds);
    }

    /* The unbiased check, unless the reference is unbiased itself. */
    gt->has_check = !g->ref_unbiased;
    if (!gt->has_check) {
        gt->cached = loaded;
        gt->ref_noise = image_noise(&gt->ref);
        return 1;
    }
    snprintf(path, sizeof path, "%s/check_%s%s.bin", opt->paths.out_dir, g->name, suffix);
    info_path(opt, g, "check", ipath, sizeof ipath);
    if (image_load(&gt->check, path, key, g->width, g->height) && gt->check.var_mean) {
        gt->check_seconds = load_seconds(ipath);
    } else {
        loaded = 0;
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = DC_ESTIMATOR_REFERENCE;
        rs.pixel_center = g->pixel_center;
        rs.max_bounces = g->max_bounces;
        rs.roulette_depth = g->roulette_depth;
        if (!build(g, sc, opt->threads, &rs, CHECK_SEED, check_noise, CHECK_MAX_SECONDS, "unbiased check",
                   &gt->check, &gt->check_seconds))
            return 0;
        if (!image_save(&gt->check, path, key)) fprintf(stderr, "dcbench: could not write %s\n", path);
        save_seconds(ipath, gt->check_seconds);
    }
    gt->cached = loaded;
    gt->ref_noise = image_noise(&gt->ref);
    gt->check_noise = image_noise(&gt->check);
    ground_truth_compare(gt);
    return 1;
}

void ground_truth_destroy(ground_truth *gt)
{
    image_destroy(&gt->ref);
    image_destroy(&gt->check);
}
