/*
 * section_batching.c - the VDB shader's eval() called with a batch of
 * points against one point at a time, on the points a camera march of the
 * cloud visits (consecutive along each ray, as the library hands them
 * over), through a shader instance made outside any context.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "clock.h"
#include "sections.h"
#include "shader_params.h"
#include "stage.h"

#define BATCH_RAYS 96
#define BATCH_MAX 256

typedef struct point_set {
    float *x, *y, *z, *t;
    uint32_t *ray_start; /* first point of each ray; ray_start[rays] = count */
    uint32_t count, rays;
} point_set;

/* Points every voxel along camera rays through the cloud's bounds. */
static int make_points(const scene *sc, float voxel, point_set *ps)
{
    memset(ps, 0, sizeof *ps);
    const size_t cap = 4u << 20;
    ps->x = (float *)malloc(cap * sizeof(float));
    ps->y = (float *)malloc(cap * sizeof(float));
    ps->z = (float *)malloc(cap * sizeof(float));
    ps->t = (float *)malloc(cap * sizeof(float));
    ps->ray_start = (uint32_t *)malloc((BATCH_RAYS * BATCH_RAYS + 1) * sizeof(uint32_t));
    if (!ps->x || !ps->y || !ps->z || !ps->t || !ps->ray_start) return 0;
    for (int j = 0; j < BATCH_RAYS; ++j)
        for (int i = 0; i < BATCH_RAYS; ++i) {
            dc_ray r;
            camera_ray(&sc->cam, (i + 0.5f) / BATCH_RAYS, (j + 0.5f) / BATCH_RAYS, 0, &r);
            float t0 = 0.0f, t1 = INFINITY;
            for (int k = 0; k < 3; ++k) {
                const float inv = 1.0f / r.dir[k];
                float a = (sc->lower[k] - r.org[k]) * inv, b = (sc->upper[k] - r.org[k]) * inv;
                if (a > b) {
                    const float x = a;
                    a = b;
                    b = x;
                }
                t0 = a > t0 ? a : t0;
                t1 = b < t1 ? b : t1;
            }
            ps->ray_start[ps->rays++] = ps->count;
            for (float t = t0 + 0.5f * voxel; t < t1 && ps->count < cap; t += voxel) {
                ps->x[ps->count] = r.org[0] + t * r.dir[0];
                ps->y[ps->count] = r.org[1] + t * r.dir[1];
                ps->z[ps->count] = r.org[2] + t * r.dir[2];
                ps->t[ps->count++] = t;
            }
        }
    ps->ray_start[ps->rays] = ps->count;
    return ps->count > 0;
}

static void free_points(point_set *ps)
{
    free(ps->x);
    free(ps->y);
    free(ps->z);
    free(ps->t);
    free(ps->ray_start);
}

/* Aligned inputs and outputs of one eval() call. */
typedef struct eval_buffers {
    float px[BATCH_MAX], py[BATCH_MAX], pz[BATCH_MAX], t[BATCH_MAX];
    float out[10][BATCH_MAX];
} eval_buffers;

/* Evaluate every point in calls of at most batch points, never crossing a
 * ray; returns CPU seconds, and a checksum of sigma_s. */
static double run_eval(const shader_instance *si, const point_set *ps, uint32_t batch, eval_buffers *b,
                       double *checksum)
{
    const float dir[3] = {0, 0, 1};
    double sum = 0.0;
    const double t0 = clock_thread_cpu();
    for (uint32_t r = 0; r < ps->rays; ++r) {
        for (uint32_t first = ps->ray_start[r]; first < ps->ray_start[r + 1]; first += batch) {
            uint32_t n = ps->ray_start[r + 1] - first;
            if (n > batch) n = batch;
            memcpy(b->px, ps->x + first, n * sizeof(float));
            memcpy(b->py, ps->y + first, n * sizeof(float));
            memcpy(b->pz, ps->z + first, n * sizeof(float));
            memcpy(b->t, ps->t + first, n * sizeof(float));
            for (int k = 0; k < 10; ++k) memset(b->out[k], 0, n * sizeof(float));
            dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), si->instance, n, b->px, b->py, b->pz, b->t, dir, 0.0f,
                              {{b->out[0], b->out[1], b->out[2]}, {b->out[3], b->out[4], b->out[5]},
                               {b->out[6], b->out[7], b->out[8]}, b->out[9]}, 0};
            si->desc->eval(&a);
            for (uint32_t i = 0; i < n; ++i) sum += b->out[0][i];
        }
    }
    *checksum = sum;
    return clock_thread_cpu() - t0;
}

int section_batching(const bench_options *opt, results *res)
{
    static scene sc;
    scene_options so = {MEDIUM_CLOUD, 25, 0.05f, 0.9f, 0.3f, 0, NULL, 1, 0.0f, 0};
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    stage_cloud_front(&sc, 1.0f);
    point_set ps;
    void *mem = NULL;
    if (!make_points(&sc, 10.0f / 3.0f, &ps) || posix_memalign(&mem, DC_BATCH_ALIGN, sizeof(eval_buffers)) != 0) {
        free_points(&ps);
        scene_destroy(&sc);
        return 1;
    }
    eval_buffers *b = (eval_buffers *)mem;
    printf("\n== Batched against one-point-at-a-time eval() of the VDB shader (%u points on %u rays) ==\n",
           ps.count, ps.rays);
    static const uint32_t batches[] = {1, 8, 64, 256};
    double rate[4], check[4];
    int bad = 0;
    for (int i = 0; i < 4; ++i) {
        double best = INFINITY;
        for (int rep = 0; rep < (opt->quick ? 1 : 3); ++rep) {
            const double s = run_eval(&sc.own, &ps, batches[i], b, &check[i]);
            if (s < best) best = s;
        }
        rate[i] = ps.count / best;
        row_key k = row_key_empty("batching", "vdb", NULL);
        k.N = batches[i];
        results_row(res, &k, "points_per_second", rate[i]);
        printf("batch %3u: %6.2f M points/s (%.1f ns/point)%s\n", batches[i], 1e-6 * rate[i], 1e9 / rate[i],
               fabs(check[i] - check[0]) > 1e-6 * fabs(check[0]) ? "  [results differ!]" : "");
        if (fabs(check[i] - check[0]) > 1e-6 * fabs(check[0])) bad = 1;
    }
    printf("batched (256) / one at a time: %.2fx\n", rate[3] / rate[0]);
    results_summary(res, "batch_speedup", rate[3] / rate[0]);
    free(mem);
    free_points(&ps);
    scene_destroy(&sc);
    return bad;
}
