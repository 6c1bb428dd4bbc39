/*
 * free_flight.c - delta tracking with batched shader evaluation.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "free_flight.h"

#define FLIGHT_BATCH 16
#define STREAM_FLIGHT 0x20000u

struct free_flight_scratch {
    float px[FLIGHT_BATCH], py[FLIGHT_BATCH], pz[FLIGHT_BATCH], t[FLIGHT_BATCH];
    uint32_t id[FLIGHT_BATCH]; /* index of each point's random numbers */
    float ss[3][FLIGHT_BATCH], sa[3][FLIGHT_BATCH], le[3][FLIGHT_BATCH], g[FLIGHT_BATCH];
};

free_flight_scratch *free_flight_scratch_create(void)
{
    void *p = NULL;
    if (posix_memalign(&p, DC_BATCH_ALIGN, sizeof(free_flight_scratch)) != 0) return NULL;
    return (free_flight_scratch *)p;
}

void free_flight_scratch_destroy(free_flight_scratch *s) { free(s); }

/* Slab test; 1 with [*t0, *t1] clipped to the box on a hit. */
static int clip_box(const shader_instance *si, const dc_ray *r, float *t0, float *t1)
{
    float a = *t0, b = *t1;
    for (int k = 0; k < 3; ++k) {
        if (r->dir[k] == 0.0f) {
            if (r->org[k] < si->lower[k] || r->org[k] > si->upper[k]) return 0;
            continue;
        }
        const float inv = 1.0f / r->dir[k];
        float n = (si->lower[k] - r->org[k]) * inv, f = (si->upper[k] - r->org[k]) * inv;
        if (n > f) {
            const float x = n;
            n = f;
            f = x;
        }
        a = n > a ? n : a;
        b = f < b ? f : b;
        if (!(a < b)) return 0;
    }
    *t0 = a;
    *t1 = b;
    return 1;
}

int free_flight_sample(const shader_instance *si, const dc_ray *ray, free_flight_scratch *s,
                       free_flight_hit *hit)
{
    const float maj = si->majorant;
    float t0 = ray->tmin, t1 = ray->tmax;
    if (!(maj > 0.0f) || !clip_box(si, ray, &t0, &t1)) return 0;
    double x = t0;
    uint32_t index = 0;
    for (;;) {
        uint32_t n = 0;
        while (n < FLIGHT_BATCH) {
            x -= log1p(-(double)dc_random_uniform(ray->seed, STREAM_FLIGHT, 2 * index)) / maj;
            if (!(x < t1)) break;
            s->id[n] = index++;
            s->t[n] = (float)x;
            s->px[n] = ray->org[0] + s->t[n] * ray->dir[0];
            s->py[n] = ray->org[1] + s->t[n] * ray->dir[1];
            s->pz[n] = ray->org[2] + s->t[n] * ray->dir[2];
            ++n;
        }
        if (n > 0) {
            memset(s->ss, 0, sizeof s->ss);
            memset(s->sa, 0, sizeof s->sa);
            memset(s->le, 0, sizeof s->le);
            memset(s->g, 0, sizeof s->g);
            dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), si->instance, n, s->px, s->py, s->pz, s->t,
                              ray->dir, ray->time,
                              {{s->ss[0], s->ss[1], s->ss[2]}, {s->sa[0], s->sa[1], s->sa[2]},
                               {s->le[0], s->le[1], s->le[2]}, s->g}};
            si->desc->eval(&a);
            for (uint32_t i = 0; i < n; ++i) {
                float st = 0.0f;
                for (int c = 0; c < 3; ++c) {
                    const float v = s->ss[c][i] + s->sa[c][i];
                    st = v > st ? v : st;
                }
                const float u = dc_random_uniform(ray->seed, STREAM_FLIGHT, 2 * s->id[i] + 1);
                if (u * maj < st) {
                    hit->t = s->t[i];
                    for (int c = 0; c < 3; ++c) hit->weight[c] = st > 0.0f ? s->ss[c][i] / st : 0.0f;
                    hit->g = s->g[i];
                    return 1;
                }
            }
        }
        if (!(x < t1)) return 0;
    }
}
