/*
 * render.c - the benchmark's renderer.
 *
 * A camera sample is a path, continued the way dcrender continues one
 * (tools/dcrender/integrator.c), so that the bench measures what users run.
 * The camera ray's estimate gives single-scattered plus emitted radiance
 * along it; dc_bounce_sample() then gives the next scattering point and
 * direction with its weight: from the ray's record (decoupled, and brute
 * force after a dc_march_as), or by the library's free flight for the
 * unbiased estimator. Rays that continue a path are indirect rays: the
 * marching estimators estimate them as a camera ray, at the indirect step
 * rate with one light sample; the unbiased estimator follows them by free
 * flight, lighting each scattering collision with one light sample
 * (dc_direct_light, ratio-tracked shadow ray) and adding emission by the
 * collision estimator. Past roulette_depth bounces a path ends by Russian
 * roulette on its throughput; max_bounces is a hard cap. Lights are
 * reached only through next-event estimation, so no light is counted twice.
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "clock.h"
#include "film_samples.h"
#include "lights.h"
#include "render.h"

/* Host random streams (the library keeps below 0x10000): the path's own
 * decisions at one vertex, by index. */
enum { STREAM_PATH = 0x10001 };
enum { PATH_DISTANCE = 0, PATH_PHASE = 1, PATH_ROULETTE = 4, PATH_LIGHT = 5 };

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
    rs->shadow_factor = 1.0f;
    rs->light_samples = 1;
    rs->jitter = DC_JITTER_PER_STEP;
    rs->roulette_depth = 0;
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
        r->seg[t] = NULL;
    }
}

static void set_rates(dc_estimate_options *eo, float rate, float shadow_factor)
{
    eo->march.step_rate = rate;
    eo->shadow.step_rate = rate * shadow_factor;
}

/* The options of a camera ray and of the rays that continue its path. */
static void path_options(const scene *sc, const render_settings *rs, dc_estimate_options *primary,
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
    primary->light_sample = lights_sample;
    primary->light_pdf = decoupled && rs->light_mis ? lights_pdf : NULL;
    primary->light_user = (void *)&sc->lights;
    primary->distance_sampling = decoupled ? rs->distance_sampling : DC_DISTANCE_SCATTER;
    *indirect = *primary;
    set_rates(indirect, rs->indirect_rate, rs->shadow_factor);
    indirect->light_samples = 1;
    indirect->guide_points = 0;
    indirect->ray_type = DC_RAY_INDIRECT;
}

static float path_uniform(uint64_t seed, uint32_t index) { return dc_random_uniform(seed, STREAM_PATH, index); }

/* Russian roulette past roulette_depth bounces, as dcrender's: survive with
 * q = min(1, max channel of the throughput after this bounce), weight 1/q.
 * 0 when the path ends here. */
static int roulette(const render_settings *rs, int bounce, uint64_t seed, const float throughput[3], float weight[3])
{
    if (rs->roulette_depth <= 0 || bounce + 1 < rs->roulette_depth) return 1;
    float q = 0.0f;
    for (int c = 0; c < 3; ++c) q = fmaxf(q, throughput[c] * weight[c]);
    if (!(q < 1.0f)) return 1;
    if (!(q > 0.0f) || path_uniform(seed, PATH_ROULETTE) >= q) return 0;
    for (int c = 0; c < 3; ++c) weight[c] /= q;
    return 1;
}

/* The path's next ray after a scattering at org, in direction dir. */
static void next_ray(dc_ray *ray, const float org[3], const float dir[3])
{
    memcpy(ray->org, org, sizeof ray->org);
    memcpy(ray->dir, dir, sizeof ray->dir);
    ray->tmin = 0.0f;
    ray->tmax = INFINITY;
    ray->seed = bench_hash(ray->seed ^ 0x5bd1e995u);
}

/* An indirect vertex of the unbiased estimator: the first real collision
 * by free flight, its emission (collision estimator, Le / sigma_t) and, at
 * a scattering one, one light sample; then the next direction from the
 * phase function there. Sets *goes_on, with *ray and throughput moved on,
 * when the path continues. */
static dc_status free_flight_vertex(const scene *sc, dc_segments *seg, const render_settings *rs,
                                    const dc_estimate_options *indirect, int bounce, dc_ray *ray,
                                    float throughput[3], float radiance[3], int *goes_on)
{
    *goes_on = 0;
    dc_collision col;
    col.struct_size = (uint32_t)sizeof col;
    dc_status st = dc_free_flight(sc->ctx, ray, DC_RAY_INDIRECT, &indirect->march, throughput, seg, &col);
    if (st != DC_OK || col.event == DC_EVENT_ESCAPED) return st; /* nothing lies behind the media */
    for (int c = 0; c < 3; ++c) {
        const float sigma_t = col.sigma_s[c] + col.sigma_a[c];
        if (col.emission[c] > 0.0f && sigma_t > 0.0f)
            radiance[c] += throughput[c] * col.weight[c] * col.emission[c] / sigma_t;
    }
    if (col.event != DC_EVENT_SCATTERED) return DC_OK;
    float P[3], direct[3];
    for (int k = 0; k < 3; ++k) P[k] = ray->org[k] + col.t * ray->dir[k];
    const float ul[3] = {path_uniform(ray->seed, PATH_LIGHT), path_uniform(ray->seed, PATH_LIGHT + 1),
                         path_uniform(ray->seed, PATH_LIGHT + 2)};
    st = dc_direct_light(sc->ctx, P, ray->dir, ray->time, &col.phase, indirect, seg, ul,
                         bench_hash(ray->seed ^ 0x73686477u), direct);
    if (st != DC_OK) return st;
    for (int c = 0; c < 3; ++c) radiance[c] += throughput[c] * col.weight[c] * direct[c];
    if (bounce >= rs->max_bounces) return DC_OK;
    const float up[3] = {path_uniform(ray->seed, PATH_PHASE), path_uniform(ray->seed, PATH_PHASE + 1),
                         path_uniform(ray->seed, PATH_PHASE + 2)};
    float dir[3], f[3];
    const float pdf = dc_phase_sample(&col.phase, ray->dir, up, dir, f);
    if (!(pdf > 0.0f)) return DC_OK;
    float weight[3];
    for (int c = 0; c < 3; ++c) weight[c] = col.weight[c] * f[c] / pdf;
    if (!roulette(rs, bounce, ray->seed, throughput, weight)) return DC_OK;
    for (int c = 0; c < 3; ++c) throughput[c] *= weight[c];
    next_ray(ray, P, dir);
    *goes_on = 1;
    return DC_OK;
}

dc_status render_sample(const renderer *r, int tid, const render_settings *rs, const dc_ray *camera_ray,
                        float radiance[3])
{
    const scene *sc = r->sc;
    dc_segments *seg = r->seg[tid];
    dc_estimate_options primary, indirect;
    path_options(sc, rs, &primary, &indirect);
    const int unbiased = rs->estimator == DC_ESTIMATOR_REFERENCE;
    float throughput[3] = {1, 1, 1};
    dc_ray ray = *camera_ray;
    radiance[0] = radiance[1] = radiance[2] = 0.0f;
    for (int bounce = 0;; ++bounce) {
        dc_status st;
        if (bounce > 0 && unbiased) {
            int goes_on;
            st = free_flight_vertex(sc, seg, rs, &indirect, bounce, &ray, throughput, radiance, &goes_on);
            if (st != DC_OK || !goes_on) return st;
            continue;
        }
        const dc_estimate_options *eo = bounce == 0 ? &primary : &indirect;
        dc_estimate_result res;
        if ((st = dc_estimate(sc->ctx, &ray, eo, seg, &res)) != DC_OK) return st;
        for (int c = 0; c < 3; ++c) radiance[c] += throughput[c] * res.radiance[c];
        if (bounce >= rs->max_bounces) return DC_OK;

        /* Continue the path: the decoupled estimator left the ray's record;
         * brute force marches one; the unbiased estimator tracks. */
        if (rs->estimator == DC_ESTIMATOR_BRUTE_FORCE &&
            (st = dc_march_as(sc->ctx, &ray, eo->ray_type, &eo->march, seg)) != DC_OK)
            return st;
        const float u[4] = {path_uniform(ray.seed, PATH_DISTANCE), path_uniform(ray.seed, PATH_PHASE),
                            path_uniform(ray.seed, PATH_PHASE + 1), path_uniform(ray.seed, PATH_PHASE + 2)};
        dc_bounce b;
        b.struct_size = (uint32_t)sizeof b;
        if (unbiased) {
            dc_ray flight = ray;
            flight.seed = bench_hash(ray.seed ^ 0x666c6967u);
            st = dc_bounce_sample(sc->ctx, &flight, eo->ray_type, DC_CONTINUE_FREE_FLIGHT, &eo->march, throughput,
                                  seg, u, &b);
        } else {
            st = dc_bounce_sample(sc->ctx, &ray, eo->ray_type, DC_CONTINUE_FROM_RECORD, NULL, NULL, seg, u, &b);
        }
        if (st != DC_OK || !b.scattered) return st;
        if (!roulette(rs, bounce, ray.seed, throughput, b.weight)) return DC_OK;
        for (int c = 0; c < 3; ++c) throughput[c] *= b.weight[c];
        next_ray(&ray, b.org, b.dir);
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
