/*
 * render.c - the benchmark's renderer.
 *
 * A camera sample is a path traced by the library's volume path
 * (dc_volume_path), the one dcrender traces too, so that the bench
 * measures what users run: the camera ray's estimate (single-scattered
 * plus emitted radiance), then, while bounces remain, rays continued from
 * its record (or by free flight for the unbiased estimator) at the
 * indirect step rate with one light sample, Russian roulette past
 * roulette_depth bounces. The lights are the library's (dc_lights, built
 * from the scene's description in bench/lights.c).
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "clock.h"
#include "film_samples.h"
#include "lights.h"
#include "render.h"

uint64_t bench_hash(uint64_t x) { return dc_random_hash(x); }

void render_settings_init(render_settings *rs)
{
    memset(rs, 0, sizeof *rs);
    rs->estimator = DC_ESTIMATOR_DECOUPLED;
    rs->step_rate = 1.0f;
    rs->indirect_rate = 1.0f;
    rs->shadow_factor = 1.0f;
    rs->light_samples = 1;
    rs->jitter = DC_JITTER_PER_STEP;
    rs->roulette_depth = 0;
    rs->guide_points = 0;
    rs->guide_step_rate = 0.25f;
    rs->light_mis = 0;
    rs->distance_sampling = DC_DISTANCE_SCATTER;
    rs->shadow_transmittance = DC_TRANSMITTANCE_MARCH;
}

dc_status renderer_create(renderer *r, const scene *sc, int threads)
{
    memset(r, 0, sizeof *r);
    r->sc = sc;
    r->threads = threads < 1 ? 1 : threads > RENDER_MAX_THREADS ? RENDER_MAX_THREADS : threads;
    for (int t = 0; t < r->threads; ++t) {
        dc_status st = dc_segments_create(sc->ctx, &r->seg[t]);
        if (st != DC_OK) {
            renderer_destroy(r);
            return st;
        }
    }
    dc_status st = light_set_create(&sc->lights, sc->ctx, 0, &r->lights);
    if (st == DC_OK) st = light_set_create(&sc->lights, sc->ctx, 1, &r->lights_mis);
    if (st != DC_OK) renderer_destroy(r);
    return st;
}

void renderer_destroy(renderer *r)
{
    dc_lights_destroy(r->lights);
    dc_lights_destroy(r->lights_mis);
    r->lights = r->lights_mis = NULL;
    for (int t = 0; t < RENDER_MAX_THREADS; ++t) {
        dc_segments_destroy(r->seg[t]);
        r->seg[t] = NULL;
    }
}

static void set_rates(dc_estimate_options *eo, float rate, float shadow_factor)
{
    eo->march.step_rate = rate;
    eo->shadow.step_rate = rate * shadow_factor;
}

/* The options of a camera ray and of the rays that continue its path. */
static void path_options(const renderer *r, const render_settings *rs, dc_estimate_options *primary,
                         dc_estimate_options *indirect)
{
    dc_estimate_options_init(primary);
    primary->estimator = rs->estimator;
    set_rates(primary, rs->step_rate, rs->shadow_factor);
    primary->march.jitter = primary->shadow.jitter = rs->jitter;
    primary->light_samples = rs->light_samples;
    primary->guide_points = rs->guide_points;
    primary->guide_step_rate = rs->guide_step_rate;
    /* Brute force and tracking always sample lights alone (as the 0.1
     * callback did); MIS and equiangular distances are decoupled options. */
    const int decoupled = rs->estimator == DC_ESTIMATOR_DECOUPLED;
    primary->lights = decoupled && rs->light_mis ? r->lights_mis : r->lights;
    primary->distance_sampling = decoupled ? rs->distance_sampling : DC_DISTANCE_SCATTER;
    primary->shadow_transmittance = rs->shadow_transmittance;
    *indirect = *primary;
    set_rates(indirect, rs->indirect_rate, rs->shadow_factor);
    indirect->light_samples = 1;
    indirect->guide_points = 0;
    indirect->ray_type = DC_RAY_INDIRECT;
}

dc_status render_sample(const renderer *r, int tid, const render_settings *rs, const dc_ray *camera_ray,
                        float radiance[3])
{
    dc_estimate_options primary, indirect;
    path_options(r, rs, &primary, &indirect);
    dc_path_options po;
    dc_path_options_init(&po);
    po.primary = &primary;
    po.indirect = &indirect;
    po.max_bounces = rs->max_bounces > 0 ? (uint32_t)rs->max_bounces : 0u;
    po.roulette_depth = rs->roulette_depth > 0 ? (uint32_t)rs->roulette_depth : 0u;
    po.free_flight_depth = rs->free_flight_depth;
    memcpy(po.lod_bounce, rs->lod_bounce, sizeof po.lod_bounce);
    /* The media float in black space: no surfaces, nothing behind. */
    dc_path_result res;
    res.struct_size = (uint32_t)sizeof res;
    dc_status st = dc_volume_path(r->sc->ctx, camera_ray, &po, r->seg[tid], &res, NULL);
    memcpy(radiance, res.radiance, sizeof res.radiance);
    return st;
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
