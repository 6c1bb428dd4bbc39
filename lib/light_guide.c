/*
 * light_guide.c - the light-aware distance pdf of the decoupled estimator.
 *
 * The plain pdf is proportional to sigma_s(t) T(t) along the camera ray and
 * knows nothing of the light: inside a cloud the transmittance toward the
 * light swings by orders of magnitude along the ray, and most distances
 * land where the light never arrives. Here a cheap proxy of the light
 * reaching the ray, f(t), multiplies that pdf:
 *
 *  - K guide points sit at the midpoint quantiles (k + 1/2) / K of the
 *    scatter mass, so they lie where scattering is;
 *  - at each, one host light sample and one shadow ray marched at a coarser
 *    step give f_k = mean_c phase * T_c * Li_c;
 *  - f is interpolated linearly between the points (constant beyond the
 *    first and last), evaluated at the middle of every recorded segment, and
 *    floored at GUIDE_FLOOR times its mass-weighted mean;
 *  - segment i gets the weight w_i = mass_i * max(f_i, floor): the segment is
 *    chosen by the CDF of w, the distance inside it exactly as the plain
 *    sampler does (dc_segments_sample_in), so the pdf is
 *    p(t) = (w_i / W) * density(t) / mass_i and the weight of a sample is
 *    the plain one times W / (total * max(f_i, floor)).
 *
 * The floor keeps p(t) > 0 wherever sigma_s T > 0, so the estimate stays
 * unbiased whatever the proxy says (a noisy or wrong proxy only costs
 * variance); the exact shadow rays are marched only at the L distances.
 * The proxy's own random numbers (light sample, shadow-ray jitter and
 * roulette) come from streams of their own.
 */
#include <math.h>

#include "dc_internal.h"

/* Floor of the guide, relative to the mass-weighted mean of f: bounds the
 * weight of a sample at 1 / GUIDE_FLOOR times the plain mean weight. */
#define GUIDE_FLOOR 0.05

/* f at the guide points, for one ray. */
typedef struct guide_points {
    float t[DC_GUIDE_MAX_POINTS];
    float f[DC_GUIDE_MAX_POINTS];
    uint32_t n;
} guide_points;

/* The proxy: K points at the scatter-mass quantiles, one light sample and a
 * coarse shadow ray each. */
static dc_status place_and_light(const dc_context *ctx, const dc_ray_unit *ray, const dc_estimate_options *opt,
                                 dc_segments *seg, guide_points *gp)
{
    const uint32_t K = opt->guide_points;
    dc_march_options coarse = opt->shadow;
    coarse.step_rate = opt->shadow.step_rate * opt->guide_step_rate;
    if (!(coarse.step_rate > 0.0f)) coarse.step_rate = 1e-30f;
    const uint64_t seed = ray->seed;
    gp->n = 0;
    for (uint32_t k = 0; k < K; ++k) {
        dc_distance_sample ds;
        if (dc_segments_sample_distance(seg, ((float)k + 0.5f) / (float)K, &ds) != DC_OK) continue;
        const float P[3] = {ray->org[0] + ds.t * ray->dir[0], ray->org[1] + ds.t * ray->dir[1],
                            ray->org[2] + ds.t * ray->dir[2]};
        const float u[3] = {dc_random_uniform(seed, DC_STREAM_GUIDE_LIGHT, 3 * k),
                            dc_random_uniform(seed, DC_STREAM_GUIDE_LIGHT, 3 * k + 1),
                            dc_random_uniform(seed, DC_STREAM_GUIDE_LIGHT, 3 * k + 2)};
        float f = 0.0f;
        dc_light_sample ls;
        if (opt->light(opt->light_user, P, u, &ls)) {
            const float Li = ls.radiance[0] + ls.radiance[1] + ls.radiance[2];
            if (Li > 0.0f && ls.distance > 0.0f) {
                dc_ray_unit shadow = {{P[0], P[1], P[2]},
                                      {ls.dir[0], ls.dir[1], ls.dir[2]},
                                      0.0f,
                                      ls.distance,
                                      ray->time,
                                      dc_hash64(seed ^ ((uint64_t)DC_STREAM_GUIDE_SHADOW << 32) ^ k)};
                float T[3];
                dc_status st = dc_shadow_march(ctx, &shadow, &coarse, seg, T);
                if (st != DC_OK) return st;
                const float cos_theta =
                    ls.dir[0] * ray->dir[0] + ls.dir[1] * ray->dir[1] + ls.dir[2] * ray->dir[2];
                const float phase = dc_phase_hg(ds.g, cos_theta);
                for (int c = 0; c < 3; ++c) f += phase * T[c] * ls.radiance[c];
                f *= 1.0f / 3.0f;
                if (!(f >= 0.0f) || !isfinite(f)) f = 0.0f;
            }
        }
        gp->t[gp->n] = ds.t;
        gp->f[gp->n] = f;
        gp->n++;
    }
    return DC_OK;
}

/* Build seg->guide_cdf: cumulative mass_i * max(f(t_i), floor) over the
 * recorded segments. Returns W, or 0 when the proxy saw no light anywhere
 * (the caller then samples the plain pdf). */
static double build_guided_cdf(dc_segments *seg, const guide_points *gp)
{
    const uint32_t n = seg->count;
    double *w = seg->guide_cdf;
    /* First pass: f at each segment's middle, into w; its mass-weighted sum. */
    double before = 0.0, fsum = 0.0;
    uint32_t j = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const dc_segment *s = &seg->seg[i];
        const float tm = 0.5f * (s->t0 + s->t1);
        while (j + 1 < gp->n && gp->t[j + 1] <= tm) ++j;
        double f;
        if (tm <= gp->t[0]) f = gp->f[0];
        else if (j + 1 >= gp->n) f = gp->f[gp->n - 1];
        else {
            const double span = (double)gp->t[j + 1] - gp->t[j];
            const double a = span > 0.0 ? ((double)tm - gp->t[j]) / span : 0.0;
            f = gp->f[j] + a * ((double)gp->f[j + 1] - gp->f[j]);
        }
        const double mass = seg->cdf[i] - before;
        before = seg->cdf[i];
        w[i] = f;
        fsum += mass * f;
    }
    const double total = seg->cdf[n - 1];
    if (!(fsum > 0.0) || !(total > 0.0)) return 0.0;
    const double floor = GUIDE_FLOOR * fsum / total;
    /* Second pass: the cumulative weights. */
    double acc = 0.0;
    before = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        const double mass = seg->cdf[i] - before;
        before = seg->cdf[i];
        const double f = w[i] > floor ? w[i] : floor;
        acc += mass * f;
        w[i] = acc;
    }
    return acc;
}

dc_status dc_light_guided(const dc_context *ctx, const dc_ray_unit *ray, const dc_estimate_options *opt,
                          dc_segments *seg, float radiance[3])
{
    const uint32_t n = seg->count;
    const double total = n ? seg->cdf[n - 1] : 0.0;
    if (!(total > 0.0)) return DC_OK;
    if (n > seg->guide_cap) {
        void *p = seg->guide_cdf;
        dc_status st = dc_grow(ctx, &p, &seg->guide_cap, n, sizeof(double));
        seg->guide_cdf = (double *)p;
        if (st != DC_OK)
            return dc_segments_fail(seg, st, "dc_estimate: out of memory for the light guide of %u segments",
                                    (unsigned)n);
    }
    guide_points gp;
    dc_status st = place_and_light(ctx, ray, opt, seg, &gp);
    if (st != DC_OK) return st;
    const double W = gp.n ? build_guided_cdf(seg, &gp) : 0.0;

    /* L distances stratified over the guided CDF (or the plain one when the
     * proxy saw no light), each stratum jittered on its own. */
    const uint32_t L = opt->light_samples;
    const float inv_L = 1.0f / (float)L;
    const double *cdf = W > 0.0 ? seg->guide_cdf : seg->cdf;
    const double norm = W > 0.0 ? W : total;
    for (uint32_t k = 0; k < L; ++k) {
        float u = ((float)k + dc_random_uniform(ray->seed, DC_STREAM_STRATUM, k)) * inv_L;
        if (u >= 1.0f) u = 0.99999994f;
        const double target = u * norm;
        uint32_t lo = 0, hi = n - 1;
        while (lo < hi) {
            uint32_t mid = lo + (hi - lo) / 2;
            if (cdf[mid] > target) hi = mid;
            else lo = mid + 1;
        }
        const double before = lo ? cdf[lo - 1] : 0.0;
        const double wi = cdf[lo] - before;
        if (!(wi > 0.0)) continue;
        dc_distance_sample ds;
        dc_segments_sample_in(seg, lo, (target - before) / wi, total, &ds);
        /* Plain weight sigma_s T total / density, times the guide's
         * correction W mass_i / (total w_i). */
        double scale = 1.0;
        if (W > 0.0) {
            const double mass = seg->cdf[lo] - (lo ? seg->cdf[lo - 1] : 0.0);
            scale = W * mass / (total * wi);
        }
        const float s = (float)scale * inv_L;
        float w[3] = {ds.weight[0] * s, ds.weight[1] * s, ds.weight[2] * s};
        st = dc_light_point(ctx, opt, seg, ray, ds.t, ds.g, w, k, 0, radiance);
        if (st != DC_OK) return st;
    }
    return DC_OK;
}
