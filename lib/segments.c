/*
 * segments.c - the per-thread record of a march: piecewise-homogeneous
 * segments with running optical depth, and everything computed from it in
 * closed form: transmittance, emission, and the distance pdf proportional
 * to the channel average of sigma_s(t) T(t).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dc_internal.h"

/*==== Life cycle, errors, stats ============================================*/

dc_status dc_segments_create(const dc_context *ctx, dc_segments **out)
{
    if (out) *out = NULL;
    if (!ctx || !out) return DC_ERROR_INVALID_ARGUMENT;
    dc_segments *seg = (dc_segments *)dc_calloc(ctx, sizeof *seg);
    if (!seg) return DC_ERROR_OUT_OF_MEMORY;
    seg->ctx = ctx;
    *out = seg;
    return DC_OK;
}

void dc_segments_destroy(dc_segments *seg)
{
    if (!seg) return;
    const dc_context *ctx = seg->ctx;
    dc_walk_scratch_free(ctx, &seg->camera);
    dc_walk_scratch_free(ctx, &seg->shadow);
    dc_free(ctx, seg->seg);
    dc_free(ctx, seg->cdf);
    dc_free(ctx, seg->guide);
    dc_free(ctx, seg);
}

dc_status dc_segments_fail(dc_segments *seg, dc_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(seg->message, sizeof seg->message, fmt, ap);
    va_end(ap);
    if (seg->ctx->error_fn) seg->ctx->error_fn(seg->ctx->error_user, status, seg->message);
    return status;
}

const char *dc_segments_last_error_message(const dc_segments *seg) { return seg ? seg->message : ""; }

void dc_segments_stats(const dc_segments *seg, dc_stats *out)
{
    if (!seg || !out) return;
    *out = seg->stats;
}

void dc_segments_reset_stats(dc_segments *seg)
{
    if (seg) memset(&seg->stats, 0, sizeof seg->stats);
}

/*==== Recording ============================================================*/

typedef struct recorder {
    dc_segments *seg;
    double tau[3]; /* optical depth up to the end of the last step */
    double T[3];   /* exp(-tau), kept as a running product */
    double mass;
    dc_status status;
    /* Per-step scratch of one batch, channel by channel: the step's optical
     * depth od, transmittance exp(-od) and scatter weight
     * sigma_s len (1 - exp(-od)) / od (its mass is that times T(t0)). */
    float od[3][DC_BATCH], e[3][DC_BATCH], w[3][DC_BATCH];
    uint8_t empty[DC_BATCH]; /* no coefficient at all: a gap, not a segment */
} recorder;

static dc_status reserve(dc_segments *seg, uint32_t need)
{
    if (need <= seg->cap) return DC_OK;
    uint32_t cap = seg->cap;
    void *s = seg->seg;
    dc_status st = dc_grow(seg->ctx, &s, &cap, need, sizeof(dc_segment));
    if (st != DC_OK) return st;
    seg->seg = (dc_segment *)s;
    uint32_t cap2 = seg->cap;
    void *c = seg->cdf;
    st = dc_grow(seg->ctx, &c, &cap2, need, sizeof(double));
    seg->cdf = (double *)c;
    if (st != DC_OK) return st; /* seg->seg grew; cap stays the smaller one */
    seg->cap = cap;
    return DC_OK;
}

/* A step's own exponentials do not depend on what came before it, so they
 * are computed for the whole batch first, in loops that vectorise (the
 * exponential is dc_exp_neg, not libm's scalar expf); the running sums that
 * chain the steps follow in one serial pass. */
static int record_steps(void *user, const dc_batch *b, uint32_t n)
{
    recorder *r = (recorder *)user;
    dc_segments *seg = r->seg;
    if (reserve(seg, seg->count + n) != DC_OK) {
        r->status = DC_ERROR_OUT_OF_MEMORY;
        return 1;
    }
    for (uint32_t i = 0; i < n; ++i) {
        const float len = b->t1[i] - b->t0[i];
        float sum = 0.0f;
        for (int c = 0; c < 3; ++c) {
            const float ss = b->ss[c][i], od = (ss + b->sa[c][i]) * len, e = dc_exp_neg(od);
            const int big = od > 1e-3f;
            const float q = (1.0f - e) / (big ? od : 1.0f); /* both sides, no branch */
            r->od[c][i] = od;
            r->e[c][i] = e;
            r->w[c][i] = ss * len * (big ? q : 1.0f - 0.5f * od);
            sum += ss + b->sa[c][i] + b->le[c][i];
        }
        r->empty[i] = sum == 0.0f;
    }
    /* Running sums in locals: the stores into the record cannot alias them. */
    double tau[3] = {r->tau[0], r->tau[1], r->tau[2]}, T[3] = {r->T[0], r->T[1], r->T[2]};
    double mass = r->mass;
    uint32_t count = seg->count;
    int emissive = 0;
    for (uint32_t i = 0; i < n; ++i) {
        if (r->empty[i]) continue;
        dc_segment *s = &seg->seg[count];
        s->t0 = b->t0[i];
        s->t1 = b->t1[i];
        s->g = b->g[i];
        double m = 0.0;
        for (int c = 0; c < 3; ++c) {
            s->sigma_s[c] = b->ss[c][i];
            s->sigma_a[c] = b->sa[c][i];
            s->emission[c] = b->le[c][i];
            s->tau0[c] = (float)tau[c];
            m += r->w[c][i] * T[c];
            tau[c] += r->od[c][i];
            T[c] *= r->e[c][i];
        }
        emissive |= (s->emission[0] + s->emission[1] + s->emission[2]) > 0.0f;
        mass += m * (1.0 / 3.0);
        seg->cdf[count++] = mass;
    }
    for (int c = 0; c < 3; ++c) {
        r->tau[c] = tau[c];
        r->T[c] = T[c];
    }
    r->mass = mass;
    seg->count = count;
    seg->emissive |= emissive;
    return 0;
}

dc_status dc_march_unit(const dc_context *ctx, const dc_ray_unit *r, const dc_march_options *opt, dc_segments *seg)
{
    seg->count = 0;
    seg->emissive = 0;
    seg->stats.rays++;
    recorder rec;
    rec.seg = seg;
    for (int c = 0; c < 3; ++c) rec.tau[c] = 0.0, rec.T[c] = 1.0;
    rec.mass = 0.0;
    rec.status = DC_OK;
    dc_walk w = {ctx, seg, r, opt, DC_BATCH, 0, 0, record_steps, &rec, 0.0f};
    dc_status st = dc_walk_ray(&w);
    if (st == DC_OK && rec.status != DC_OK)
        st = dc_segments_fail(seg, rec.status, "dc_march: out of memory recording segments");
    if (st != DC_OK) {
        seg->count = 0;
        return st;
    }
    seg->tmin = r->tmin;
    seg->tmax = isfinite(r->tmax) ? r->tmax : (w.tend > r->tmin ? w.tend : r->tmin);
    return DC_OK;
}

dc_status dc_march(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt, dc_segments *seg)
{
    if (!seg) return DC_ERROR_INVALID_ARGUMENT;
    seg->count = 0;
    seg->emissive = 0;
    seg->tmin = seg->tmax = 0.0f;
    if (!ctx || !ray)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT, "dc_march: %s is NULL", ctx ? "ray" : "ctx");
    if (ctx != seg->ctx)
        return dc_segments_fail(seg, DC_ERROR_INVALID_ARGUMENT,
                                "dc_march: the segments buffer belongs to another context");
    if (!ctx->committed)
        return dc_segments_fail(seg, DC_ERROR_INVALID_OPERATION,
                                "dc_march: context is not committed (call dc_context_commit first)");
    dc_march_options defaults;
    if (!opt) {
        dc_march_options_init(&defaults);
        opt = &defaults;
    }
    dc_status st = dc_march_options_check(seg, opt, "dc_march");
    if (st != DC_OK) return st;
    dc_ray_unit r;
    if ((st = dc_ray_normalize(seg, ray, &r)) != DC_OK) return st;
    return dc_march_unit(ctx, &r, opt, seg);
}

/*==== Queries ==============================================================*/

uint32_t dc_segments_count(const dc_segments *seg) { return seg ? seg->count : 0; }

dc_status dc_segments_get(const dc_segments *seg, uint32_t i, dc_segment *out)
{
    if (!seg || !out || i >= seg->count) return DC_ERROR_INVALID_ARGUMENT;
    *out = seg->seg[i];
    return DC_OK;
}

void dc_segments_range(const dc_segments *seg, float *tmin, float *tmax)
{
    if (tmin) *tmin = seg ? seg->tmin : 0.0f;
    if (tmax) *tmax = seg ? seg->tmax : 0.0f;
}

/* Index of the last segment with t0 <= t, or -1. */
static int32_t find_segment(const dc_segments *seg, float t)
{
    int32_t lo = 0, hi = (int32_t)seg->count - 1, ans = -1;
    while (lo <= hi) {
        int32_t mid = lo + (hi - lo) / 2;
        if (seg->seg[mid].t0 <= t) {
            ans = mid;
            lo = mid + 1;
        } else {
            hi = mid - 1;
        }
    }
    return ans;
}

void dc_segments_optical_depth(const dc_segments *seg, float t, float out[3])
{
    out[0] = out[1] = out[2] = 0.0f;
    if (!seg) return;
    int32_t i = find_segment(seg, t);
    if (i < 0) return;
    const dc_segment *s = &seg->seg[i];
    float d = (t < s->t1 ? t : s->t1) - s->t0;
    for (int c = 0; c < 3; ++c) out[c] = s->tau0[c] + (s->sigma_s[c] + s->sigma_a[c]) * d;
}

void dc_segments_transmittance(const dc_segments *seg, float t, float out[3])
{
    dc_segments_optical_depth(seg, t, out);
    for (int c = 0; c < 3; ++c) out[c] = expf(-out[c]);
}

void dc_segments_emission(const dc_segments *seg, float out[3])
{
    double acc[3] = {0, 0, 0};
    for (uint32_t i = 0; seg && seg->emissive && i < seg->count; ++i) {
        const dc_segment *s = &seg->seg[i];
        float len = s->t1 - s->t0;
        for (int c = 0; c < 3; ++c) {
            if (s->emission[c] == 0.0f) continue;
            float od = (s->sigma_s[c] + s->sigma_a[c]) * len;
            acc[c] += (double)s->emission[c] * exp(-(double)s->tau0[c]) * len * dc_one_minus_exp_over(od);
        }
    }
    for (int c = 0; c < 3; ++c) out[c] = (float)acc[c];
}

float dc_segments_scatter_probability(const dc_segments *seg)
{
    return seg && seg->count ? (float)seg->cdf[seg->count - 1] : 0.0f;
}

/* Unnormalised density at t inside segment s: mean_c sigma_s,c T_c(t). */
static float scatter_density(const dc_segment *s, float t, float T[3])
{
    float f = 0.0f, d = t - s->t0;
    for (int c = 0; c < 3; ++c) {
        T[c] = expf(-(s->tau0[c] + (s->sigma_s[c] + s->sigma_a[c]) * d));
        f += s->sigma_s[c] * T[c];
    }
    return f * (1.0f / 3.0f);
}

float dc_segments_pdf(const dc_segments *seg, float t)
{
    float total = dc_segments_scatter_probability(seg);
    if (!(total > 0.0f)) return 0.0f;
    int32_t i = find_segment(seg, t);
    if (i < 0 || t > seg->seg[i].t1) return 0.0f;
    float T[3];
    return scatter_density(&seg->seg[i], t, T) / total;
}

/* Distance d in [0, len) into segment s where its scatter mass reaches the
 * fraction v. One exponential in closed form when the extinction is the same
 * in every channel (grey extinction, any albedo); otherwise Newton's method
 * on the concave, increasing CDF, safeguarded by bisection. */
static double invert_segment_cdf(const dc_segment *s, double v, float len)
{
    /* Grey: the same extinction in every channel that scatters (the
     * segment was chosen for its mass, so some channel does). */
    double st[3], k = -1.0;
    int grey = 1;
    for (int c = 0; c < 3; ++c) {
        st[c] = (double)s->sigma_s[c] + s->sigma_a[c];
        if (!(s->sigma_s[c] > 0.0f)) continue;
        if (k < 0.0) k = st[c];
        else if (st[c] != k) grey = 0;
    }
    if (grey && k >= 0.0) {
        if (k * len < 1e-6) return v * len;
        return -log1p(v * expm1(-k * len)) / k;
    }
    double A[3], total = 0.0;
    for (int c = 0; c < 3; ++c) A[c] = (double)s->sigma_s[c] * exp(-(double)s->tau0[c]);
    /* mass(d) = sum_c A_c d (1 - exp(-st_c d)) / (st_c d) */
#define SEGMENT_MASS(dd, c) (A[c] * (dd) * (double)dc_one_minus_exp_over((float)(st[c] * (dd))))
    for (int c = 0; c < 3; ++c) total += SEGMENT_MASS((double)len, c);
    if (!(total > 0.0)) return v * len;
    const double target = v * total;
    double lo = 0.0, hi = len, d = v * len;
    for (int it = 0; it < 60; ++it) {
        double F = -target, dF = 0.0;
        for (int c = 0; c < 3; ++c) {
            if (A[c] <= 0.0) continue;
            F += st[c] * d < 1e-7 ? A[c] * d : A[c] * -expm1(-st[c] * d) / st[c];
            dF += A[c] * exp(-st[c] * d);
        }
        if (F > 0.0) hi = d;
        else lo = d;
        double next = dF > 0.0 ? d - F / dF : 0.5 * (lo + hi);
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        if (fabs(next - d) <= 1e-7 * len) return next;
        d = next;
    }
#undef SEGMENT_MASS
    return d;
}

/* The distance inside segment i where its scatter mass reaches the fraction
 * v (clamped to [0, 1)), with pdf and weight normalised by total. */
void dc_segments_sample_in(const dc_segments *seg, uint32_t i, double v, double total, dc_distance_sample *out)
{
    const dc_segment *s = &seg->seg[i];
    if (v < 0.0) v = 0.0;
    if (v >= 1.0) v = 0.99999994;

    /* Inside the segment the density is a mixture over channels,
     * f(d) = mean_c A_c exp(-sigma_t,c d) with A_c = sigma_s,c T_c(t0); its
     * CDF is inverted at v so that t is monotone in u. */
    const float len = s->t1 - s->t0;
    const double d = invert_segment_cdf(s, v, len);
    float t = s->t0 + (float)d;
    if (t >= s->t1) t = s->t1 - (s->t1 - s->t0) * 1e-6f;
    if (t < s->t0) t = s->t0;

    float T[3];
    float f = scatter_density(s, t, T);
    out->t = t;
    out->pdf = (float)(f / total);
    out->segment = i;
    out->g = s->g;
    for (int c = 0; c < 3; ++c) {
        out->transmittance[c] = T[c];
        out->sigma_s[c] = s->sigma_s[c];
        out->sigma_a[c] = s->sigma_a[c];
        out->emission[c] = s->emission[c];
        out->weight[c] = out->pdf > 0.0f ? s->sigma_s[c] * T[c] / out->pdf : 0.0f;
    }
}

dc_status dc_segments_sample_distance(const dc_segments *seg, float u, dc_distance_sample *out)
{
    if (!seg || !out) return DC_ERROR_INVALID_ARGUMENT;
    if (!(u >= 0.0f && u < 1.0f))
        return dc_segments_fail((dc_segments *)seg, DC_ERROR_INVALID_ARGUMENT,
                                "dc_segments_sample_distance: u = %g is outside [0, 1)", (double)u);
    const double total = seg->count ? seg->cdf[seg->count - 1] : 0.0;
    if (!(total > 0.0))
        return dc_segments_fail((dc_segments *)seg, DC_ERROR_INVALID_OPERATION,
                                "dc_segments_sample_distance: nothing along the ray scatters");
    /* Discrete choice of the segment by its share of the scatter mass. */
    const double target = u * total;
    uint32_t lo = 0, hi = seg->count - 1;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (seg->cdf[mid] > target) hi = mid;
        else lo = mid + 1;
    }
    const double before = lo ? seg->cdf[lo - 1] : 0.0;
    const double mass = seg->cdf[lo] - before;
    double v = mass > 0.0 ? (target - before) / mass : 0.5; /* in [0, 1) */
    dc_segments_sample_in(seg, lo, v, total, out);
    return DC_OK;
}
