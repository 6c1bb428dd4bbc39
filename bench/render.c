/*
 * render.c - the benchmark's renderer.
 *
 * A camera sample is a path: the estimator gives single-scattered plus
 * emitted radiance along each segment; to continue, a scattering distance
 * is drawn (dc_segments_sample_distance over the segment's recorded march,
 * or delta tracking for the unbiased reference estimator), the throughput
 * takes its weight, and the phase function gives the next direction
 * (dc_phase_hg_sample: its weight is 1). Lights are reached only through
 * next-event estimation, so no light is counted twice.
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "clock.h"
#include "film_samples.h"
#include "lights.h"
#include "render.h"

/* Host random streams (the library keeps below 0x10000). */
enum { STREAM_PATH = 0x10001 };

uint64_t bench_hash(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

void render_settings_init(render_settings *rs)
{
    memset(rs, 0, sizeof *rs);
    rs->estimator = DC_ESTIMATOR_DECOUPLED;
    rs->step_rate = 1.0f;
    rs->indirect_rate = 1.0f;
    rs->light_samples = 1;
    rs->jitter = DC_JITTER_PER_STEP;
    rs->guide_points = 0;
    rs->guide_step_rate = 0.25f;
    rs->light_mis = 0;
    rs->distance_sampling = DC_DISTANCE_SCATTER;
}

dc_status renderer_create(renderer *r, const scene *sc, int threads)
{
    memset(r, 0, sizeof *r);
    r->sc = sc;
    r->threads = threads < 1 ? 1 : threads > RENDER_MAX_THREADS ? RENDER_MAX_THREADS : threads;
    for (int t = 0; t < r->threads; ++t) {
        dc_status st = dc_segments_create(sc->ctx, &r->seg[t]);
        if (st == DC_OK && sc->has_own && !(r->flight[t] = free_flight_scratch_create()))
            st = DC_ERROR_OUT_OF_MEMORY;
        if (st != DC_OK) {
            renderer_destroy(r);
            return st;
        }
    }
    return DC_OK;
}

void renderer_destroy(renderer *r)
{
    for (int t = 0; t < RENDER_MAX_THREADS; ++t) {
        dc_segments_destroy(r->seg[t]);
        free_flight_scratch_destroy(r->flight[t]);
        r->seg[t] = NULL;
        r->flight[t] = NULL;
    }
}

static void set_rates(dc_estimate_options *eo, float rate)
{
    eo->march.step_rate = rate;
    eo->shadow.step_rate = rate;
}

dc_status render_sample(const renderer *r, int tid, const render_settings *rs, const dc_ray *camera_ray,
                        float radiance[3])
{
    const scene *sc = r->sc;
    dc_segments *seg = r->seg[tid];
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.estimator = rs->estimator;
    set_rates(&eo, rs->step_rate);
    eo.march.jitter = eo.shadow.jitter = rs->jitter;
    eo.light_samples = rs->light_samples;
    eo.guide_points = rs->guide_points;
    eo.guide_step_rate = rs->guide_step_rate;
    /* Brute force and tracking always sample lights alone (as the 0.1
     * callback did); MIS and equiangular distances are decoupled options. */
    const int decoupled = rs->estimator == DC_ESTIMATOR_DECOUPLED;
    eo.light_sample = lights_sample;
    eo.light_pdf = decoupled && rs->light_mis ? lights_pdf : NULL;
    eo.light_user = (void *)&sc->lights;
    eo.distance_sampling = decoupled ? rs->distance_sampling : DC_DISTANCE_SCATTER;

    float throughput[3] = {1, 1, 1};
    dc_ray ray = *camera_ray;
    radiance[0] = radiance[1] = radiance[2] = 0.0f;
    for (int depth = 0;; ++depth) {
        dc_estimate_result res;
        dc_status st = dc_estimate(sc->ctx, &ray, &eo, seg, &res);
        if (st != DC_OK) return st;
        for (int c = 0; c < 3; ++c) radiance[c] += throughput[c] * res.radiance[c];
        if (depth >= rs->max_bounces) return DC_OK;

        /* Continue the path: a scattering distance along this segment. */
        float t, g, weight[3];
        if (rs->estimator == DC_ESTIMATOR_REFERENCE) {
            free_flight_hit hit;
            if (!sc->has_own || !free_flight_sample(&sc->own, &ray, r->flight[tid], &hit)) return DC_OK;
            t = hit.t;
            g = hit.g;
            memcpy(weight, hit.weight, sizeof weight);
        } else {
            if (rs->estimator != DC_ESTIMATOR_DECOUPLED &&
                (st = dc_march(sc->ctx, &ray, &eo.march, seg)) != DC_OK)
                return st;
            if (!(dc_segments_scatter_probability(seg) > 0.0f)) return DC_OK;
            dc_distance_sample ds;
            const float u = dc_random_uniform(ray.seed, STREAM_PATH, 0);
            if (dc_segments_sample_distance(seg, u, &ds) != DC_OK) return DC_OK;
            t = ds.t;
            g = ds.g;
            memcpy(weight, ds.weight, sizeof weight);
        }
        for (int c = 0; c < 3; ++c) throughput[c] *= weight[c];
        if (!(throughput[0] > 0.0f || throughput[1] > 0.0f || throughput[2] > 0.0f)) return DC_OK;
        float dir[3];
        dc_phase_hg_sample(g, ray.dir, dc_random_uniform(ray.seed, STREAM_PATH, 1),
                           dc_random_uniform(ray.seed, STREAM_PATH, 2), dir);
        for (int k = 0; k < 3; ++k) {
            ray.org[k] += t * ray.dir[k];
            ray.dir[k] = dir[k];
        }
        ray.tmin = 0.0f;
        ray.tmax = INFINITY;
        ray.seed = bench_hash(ray.seed ^ 0x5bd1e995u);
        set_rates(&eo, rs->indirect_rate);
    }
}

/* One thread's share of a pass: every row y with y % threads == tid. */
typedef struct pass_job {
    renderer *r;
    int tid;
    const render_settings *rs;
    uint64_t seed;
    uint32_t first, count;
    image *img;
    dc_status status;
    double cpu;
} pass_job;

static void *run_job(void *arg)
{
    pass_job *j = (pass_job *)arg;
    const double cpu0 = clock_thread_cpu();
    const scene *sc = j->r->sc;
    image *img = j->img;
    const float inv_w = 1.0f / (float)img->width, inv_h = 1.0f / (float)img->height;
    for (int y = j->tid; y < img->height && j->status == DC_OK; y += j->r->threads) {
        for (int x = 0; x < img->width && j->status == DC_OK; ++x) {
            const size_t p = (size_t)y * (size_t)img->width + (size_t)x;
            const uint64_t pixel_seed = bench_hash(j->seed ^ bench_hash(p));
            const uint32_t shift_x = (uint32_t)pixel_seed, shift_y = (uint32_t)(pixel_seed >> 32);
            for (uint32_t s = j->first; s < j->first + j->count; ++s) {
                const uint64_t seed = bench_hash(pixel_seed + s);
                float ox = 0.5f, oy = 0.5f;
                if (!j->rs->pixel_center) {
                    float o[2];
                    film_sample(s, shift_x, shift_y, o);
                    ox = o[0];
                    oy = o[1];
                }
                dc_ray ray;
                camera_ray(&sc->cam, ((float)x + ox) * inv_w, ((float)y + oy) * inv_h, seed, &ray);
                float L[3];
                j->status = render_sample(j->r, j->tid, j->rs, &ray, L);
                if (j->status != DC_OK) break;
                for (int c = 0; c < 3; ++c) {
                    img->sum[3 * p + c] += L[c];
                    img->sum2[3 * p + c] += (double)L[c] * L[c];
                }
            }
        }
    }
    j->cpu = clock_thread_cpu() - cpu0;
    return NULL;
}

dc_status render_pass(renderer *r, const render_settings *rs, uint64_t seed, uint32_t first, uint32_t count,
                      image *img)
{
    pass_job jobs[RENDER_MAX_THREADS];
    pthread_t tids[RENDER_MAX_THREADS];
    for (int t = 0; t < r->threads; ++t) {
        dc_segments_reset_stats(r->seg[t]);
        pass_job j = {r, t, rs, seed, first, count, img, DC_OK, 0.0};
        jobs[t] = j;
    }
    const double wall0 = clock_wall();
    int started = 0;
    if (r->threads == 1) {
        run_job(&jobs[0]);
    } else {
        for (; started < r->threads; ++started)
            if (pthread_create(&tids[started], NULL, run_job, &jobs[started]) != 0) break;
        for (int t = 0; t < started; ++t) pthread_join(tids[t], NULL);
        for (int t = started; t < r->threads; ++t) run_job(&jobs[t]); /* could not start: run here */
    }
    r->wall_seconds = clock_wall() - wall0;
    memset(&r->stats, 0, sizeof r->stats);
    r->cpu_seconds = 0.0;
    dc_status st = DC_OK;
    for (int t = 0; t < r->threads; ++t) {
        dc_stats s;
        dc_segments_stats(r->seg[t], &s);
        r->stats.rays += s.rays;
        r->stats.steps += s.steps;
        r->stats.shader_points += s.shader_points;
        r->stats.shadow_rays += s.shadow_rays;
        r->stats.shadow_points += s.shadow_points;
        r->stats.sanitized += s.sanitized;
        r->cpu_seconds += jobs[t].cpu;
        if (st == DC_OK) st = jobs[t].status;
    }
    img->samples += count;
    return st;
}
