/*
 * section_dense_copy.c - what the grid lookups cost in a whole render: the
 * WDAS cloud through vdb.so against the same render through a dense copy of
 * its grid (dense_copy_shader.h), sampled from vdb.so at its voxel centres.
 * Both place the same steps (samples() and spans() are vdb.so's in both),
 * run the same estimator with the same random numbers and differ only in
 * eval(). The copy is checked first: marches of the same rays through both
 * must give the same segments, up to float rounding of the interpolation.
 * Times are thread CPU seconds of single-threaded renders, best of a few.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "render.h"
#include "sections.h"
#include "stage.h"

#define COPY_SIZE 64
#define COPY_SEED 0xde45eull
#define COPY_CHECK_RAYS 32 /* per side of the grid of rays the copy is checked on */

/* The cloud as the overhead section renders it. */
static dc_status make_scene(const bench_options *opt, medium_kind medium, scene *sc)
{
    scene_options so = {medium, 25, 0.05f, 0.8f, 0.3f, 0, NULL, 0, 0.0f, 0};
    const dc_status st = scene_create(sc, &opt->paths, &so);
    if (st != DC_OK) return st;
    stage_cloud_front(sc, 1.0f);
    stage_point_sun(sc);
    return DC_OK;
}

/* Whether --estimators names this run (no list: every run). */
static int wants_run(const bench_options *opt, const char *name)
{
    if (!opt->estimators) return 1;
    const size_t n = strlen(name);
    for (const char *p = opt->estimators; (p = strstr(p, name)); p += n)
        if ((p == opt->estimators || p[-1] == ',') && (p[n] == ',' || p[n] == '\0')) return 1;
    return 0;
}

static double sigma_t(const dc_segment *s) { return (double)s->sigma_s[0] + s->sigma_a[0]; }

/* The largest difference of extinction between the two scenes at any step
 * of the same camera rays, relative to the largest extinction met (a step
 * the record of one leaves out is an empty one there); -1 when the marches
 * place different steps. */
static double field_difference(const scene *vdb, const scene *copy)
{
    dc_segments *a = NULL, *b = NULL;
    double worst = 0.0, densest = 0.0;
    int same_steps = dc_segments_create(vdb->ctx, &a) == DC_OK && dc_segments_create(copy->ctx, &b) == DC_OK;
    for (int y = 0; y < COPY_CHECK_RAYS && same_steps; ++y)
        for (int x = 0; x < COPY_CHECK_RAYS && same_steps; ++x) {
            dc_ray ray;
            camera_ray(&vdb->cam, (x + 0.5f) / COPY_CHECK_RAYS, (y + 0.5f) / COPY_CHECK_RAYS, 1, &ray);
            dc_segments_reset_stats(a);
            dc_segments_reset_stats(b);
            if (dc_march(vdb->ctx, &ray, NULL, a) != DC_OK || dc_march(copy->ctx, &ray, NULL, b) != DC_OK) {
                same_steps = 0;
                break;
            }
            dc_stats sa, sb;
            dc_segments_stats(a, &sa);
            dc_segments_stats(b, &sb);
            same_steps = sa.steps == sb.steps;
            const uint32_t na = dc_segments_count(a), nb = dc_segments_count(b);
            for (uint32_t i = 0, j = 0; i < na || j < nb;) {
                dc_segment s, t;
                if (i < na) dc_segments_get(a, i, &s);
                if (j < nb) dc_segments_get(b, j, &t);
                double diff;
                if (i < na && j < nb && s.t0 == t.t0) {
                    diff = fabs(sigma_t(&s) - sigma_t(&t));
                    if (sigma_t(&s) > densest) densest = sigma_t(&s);
                    ++i, ++j;
                } else if (j >= nb || (i < na && s.t0 < t.t0)) {
                    diff = sigma_t(&s);
                    ++i;
                } else {
                    diff = sigma_t(&t);
                    ++j;
                }
                if (diff > worst) worst = diff;
            }
        }
    dc_segments_destroy(a);
    dc_segments_destroy(b);
    return !same_steps || densest == 0.0 ? -1.0 : worst / densest;
}

/* RMS over pixels and channels of the difference of two one-sample
 * images, relative to the mean of the first. */
static double image_difference(const image *a, const image *b)
{
    const size_t n = (size_t)a->width * (size_t)a->height * 3;
    double ms = 0.0;
    for (size_t i = 0; i < n; ++i) ms += (a->sum[i] - b->sum[i]) * (a->sum[i] - b->sum[i]);
    return sqrt(ms / (double)n) / image_mean(a);
}

/* The fastest of a few passes after a warm one; the image of the last. */
static int best_cpu(const bench_options *opt, renderer *r, const render_settings *rs, image *img, double *cpu,
                    dc_stats *stats)
{
    *cpu = INFINITY;
    for (int rep = 0; rep < (opt->quick ? 3 : 6); ++rep) {
        image_clear(img);
        if (render_pass(r, rs, COPY_SEED, 0, 1, img) != DC_OK) return 0;
        if (rep > 0 && r->cpu_seconds < *cpu) *cpu = r->cpu_seconds;
    }
    *stats = r->stats;
    return 1;
}

int section_dense_copy(const bench_options *opt, results *res)
{
    static scene vdb, copy; /* large (the timing shim lives inside) */
    printf("\n== Grid lookups: the cloud through vdb.so against a dense copy of its grid (%dx%d, 1 ray per pixel "
           "centre, one point light, thread CPU) ==\n",
           COPY_SIZE, COPY_SIZE);
    if (make_scene(opt, MEDIUM_CLOUD, &vdb) != DC_OK) return 1;
    if (make_scene(opt, MEDIUM_CLOUD_DENSE_COPY, &copy) != DC_OK) {
        scene_destroy(&vdb);
        return 1;
    }
    renderer rv, rc;
    image iv, ic;
    memset(&rv, 0, sizeof rv); /* so that a failed create leaves them safe to destroy */
    memset(&rc, 0, sizeof rc);
    memset(&iv, 0, sizeof iv);
    memset(&ic, 0, sizeof ic);
    int bad = renderer_create(&rv, &vdb, 1) != DC_OK || renderer_create(&rc, &copy, 1) != DC_OK ||
              !image_create(&iv, COPY_SIZE, COPY_SIZE) || !image_create(&ic, COPY_SIZE, COPY_SIZE);
    const double field = bad ? -1.0 : field_difference(&vdb, &copy);
    printf("dense copy: %llu nodes (%.1f MB); segments of %d camera rays through both: ",
           (unsigned long long)copy.dense_copy.nodes, 4e-6 * (double)copy.dense_copy.nodes,
           COPY_CHECK_RAYS * COPY_CHECK_RAYS);
    if (field < 0.0 || field > 1e-4) {
        printf("%s\n", field < 0.0 ? "the steps differ" : "the extinction differs");
        fprintf(stderr, "dcbench: the dense copy does not reproduce the cloud (relative difference %g)\n", field);
        bad = 1;
    } else {
        printf("the same steps, extinction within %.1e of its maximum\n", field);
    }
    row_key fk = row_key_empty("dense_copy", "wdas", NULL);
    results_row(res, &fk, "field_max_relative_difference", field);
    static const struct {
        dc_estimator est;
        const char *name;
    } runs[] = {{DC_ESTIMATOR_DECOUPLED, "decoupled"}, {DC_ESTIMATOR_BRUTE_FORCE, "brute_force"}};
    printf("%-12s %10s %10s %8s %12s %12s %10s\n", "estimator", "vdb ms", "dense ms", "vdb/dense", "points vdb",
           "points dense", "image diff");
    for (size_t i = 0; i < sizeof runs / sizeof runs[0] && !bad; ++i) {
        if (!wants_run(opt, runs[i].name)) continue;
        render_settings rs;
        render_settings_init(&rs);
        rs.estimator = runs[i].est;
        rs.pixel_center = 1;
        double tv, tc;
        dc_stats sv, sc;
        if (!best_cpu(opt, &rv, &rs, &iv, &tv, &sv) || !best_cpu(opt, &rc, &rs, &ic, &tc, &sc)) {
            bad = 1;
            break;
        }
        const double pv = (double)(sv.shader_points + sv.shadow_points) / (double)sv.rays;
        const double pc = (double)(sc.shader_points + sc.shadow_points) / (double)sc.rays;
        const double diff = image_difference(&iv, &ic);
        printf("%-12s %10.2f %10.2f %8.3f %12.1f %12.1f %10.1e\n", runs[i].name, 1e3 * tv, 1e3 * tc, tv / tc, pv, pc,
               diff);
        row_key k = row_key_empty("dense_copy", "wdas", runs[i].name);
        k.L = rs.light_samples;
        k.step_rate = rs.step_rate;
        k.jitter = jitter_name(rs.jitter);
        k.rpp = 1;
        results_row(res, &k, "vdb_cpu_s", tv);
        results_row(res, &k, "dense_cpu_s", tc);
        results_row(res, &k, "vdb_vs_dense", tv / tc);
        results_row(res, &k, "vdb_points_per_ray", pv);
        results_row(res, &k, "dense_points_per_ray", pc);
        results_row(res, &k, "image_relative_rms_difference", diff);
        if (runs[i].est == DC_ESTIMATOR_DECOUPLED) results_summary(res, "vdb_vs_dense", tv / tc);
    }
    image_destroy(&iv);
    image_destroy(&ic);
    renderer_destroy(&rv);
    renderer_destroy(&rc);
    scene_destroy(&copy);
    scene_destroy(&vdb);
    return bad;
}
