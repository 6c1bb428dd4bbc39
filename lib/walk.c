/*
 * walk.c - step placement along a ray and batched shader evaluation.
 *
 * The walker is shared by the recording march (dc_march, march.c), the
 * shadow rays (transmittance.c), the brute-force and reference estimators
 * (estimate.c, reference.c) and free flight (free_flight.c): it intersects
 * the ray with every volume's bounds, asks each shader how many samples it
 * needs over its interval, splits the ray where intervals begin and end,
 * and places steps in each piece at the finest step size among the volumes
 * active there (or, for tracking walks, tentative collisions at the
 * majorant rate). One sample point per step; each volume is evaluated for
 * a whole batch of points in one call and the closures are summed.
 */
#include <float.h> /* FLT_MAX */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "decoupled.h"
#include "dc_affine.h"
#include "dc_alloc.h"
#include "dc_context.h"
#include "dc_errors.h"
#include "dc_options.h"
#include "dc_phase_mix.h"
#include "dc_random.h"
#include "dc_segments.h"
#include "dc_volume.h"
#include "dc_walk.h"

/*==== Scratch ==============================================================*/

static dc_status scratch_reserve(const dc_context *ctx, dc_walk_scratch *s, uint32_t n, int mix)
{
    if (!s->batch) {
        s->batch = (dc_batch *)dc_alloc(ctx, sizeof(dc_batch));
        if (!s->batch) return DC_ERROR_OUT_OF_MEMORY;
    }
    if (mix && !s->mix) {
        s->mix = (dc_phase *)dc_alloc(ctx, DC_BATCH * sizeof(dc_phase));
        if (!s->mix) return DC_ERROR_OUT_OF_MEMORY;
    }
    if (ctx->has_spans && !s->spans) {
        s->spans = (dc_span *)dc_alloc(ctx, DC_SPANS_CAPACITY * sizeof(dc_span));
        if (!s->spans) return DC_ERROR_OUT_OF_MEMORY;
    }
    if (n <= s->cap) return DC_OK;
    dc_interval *iv = (dc_interval *)dc_alloc(ctx, n * sizeof *iv);
    dc_walk_event *ev = (dc_walk_event *)dc_alloc(ctx, 2 * n * sizeof *ev);
    uint32_t *a = (uint32_t *)dc_alloc(ctx, n * sizeof *a);
    if (!iv || !ev || !a) {
        dc_free(ctx, iv);
        dc_free(ctx, ev);
        dc_free(ctx, a);
        return DC_ERROR_OUT_OF_MEMORY;
    }
    dc_free(ctx, s->intervals);
    dc_free(ctx, s->events);
    dc_free(ctx, s->active);
    s->intervals = iv;
    s->events = ev;
    s->active = a;
    s->cap = n;
    return DC_OK;
}

void dc_walk_scratch_free(const dc_context *ctx, dc_walk_scratch *s)
{
    dc_free(ctx, s->intervals);
    dc_free(ctx, s->events);
    dc_free(ctx, s->active);
    dc_free(ctx, s->batch);
    dc_free(ctx, s->mix);
    dc_free(ctx, s->spans);
    memset(s, 0, sizeof *s);
}

/*==== Intervals ============================================================*/

/* Slab test of an object-space ray against a box; 1 and [t0, t1] on a hit. */
static int ray_box(const float o[3], const float d[3], const float lo[3], const float hi[3], float *t0,
                   float *t1)
{
    float a = *t0, b = *t1;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0f) {
            if (o[k] < lo[k] || o[k] > hi[k]) return 0;
            continue;
        }
        float inv = 1.0f / d[k];
        float n = (lo[k] - o[k]) * inv, f = (hi[k] - o[k]) * inv;
        if (n > f) {
            float tmp = n;
            n = f;
            f = tmp;
        }
        if (n > a) a = n;
        if (f < b) b = f;
        if (!(a < b)) return 0;
    }
    *t0 = a;
    *t1 = b;
    return 1;
}

/* The occupied spans of one volume's interval [t0, t1] (a shader with
 * spans()); -1 when it has none or declines. Spans are clipped to the
 * interval; ones that end up empty are dropped. */
static int32_t volume_spans(const dc_volume *v, const dc_interval *iv, float t0, float t1, uint32_t lod,
                            dc_span *spans)
{
    if (!v->shader->spans) return -1;
    uint32_t count = 0;
    dc_spans_args a = {DC_ABI_HEADER(dc_spans_args), v->instance, iv->org, iv->dir, t0, t1, DC_SPANS_CAPACITY,
                       &count, spans, lod};
    if (v->shader->spans(&a) != DC_OK || count > DC_SPANS_CAPACITY) return -1;
    uint32_t kept = 0;
    float last = t0;
    for (uint32_t k = 0; k < count; ++k) {
        dc_span sp = spans[k];
        if (!(sp.t0 >= last)) sp.t0 = last; /* overlapping or unsorted: clip to what is left */
        if (sp.t1 > t1) sp.t1 = t1;
        if (!(sp.t1 > sp.t0)) continue;
        if (sp.samples < 1) sp.samples = 1;
        spans[kept++] = sp;
        last = sp.t1;
    }
    return (int32_t)kept;
}

/* Fill scratch->intervals with the ray's intervals through every volume
 * it sees, one per occupied span of shaders that describe their spans;
 * returns how many. Only tracking walks read the majorant, and a shader's
 * majorant() can cost as much as several eval() points (a brick walk), so
 * marching walks never call it. */
static uint32_t find_intervals(const dc_context *ctx, const dc_ray_unit *ray, float rate, uint32_t lod, int tracking,
                               uint32_t visibility, dc_walk_scratch *s)
{
    /* tracking: 1 asks for majorants (every shader has one: checked by
     * the caller); DC_MAJORANTS_WHERE_KNOWN (2) asks only the shaders that
     * have majorant(), the others' intervals get -1. */
    uint32_t n = 0;
    for (uint32_t i = 0; i < ctx->volume_count; ++i) {
        const dc_volume *v = ctx->volumes[i];
        if (!(v->visibility & visibility)) continue;
        dc_interval *iv = &s->intervals[n];
        if (v->motion_count) { /* a moving volume: its transform at the ray's time */
            dc_affine to_object;
            dc_volume_to_object(v, ray->time, &to_object);
            dc_affine_point(&to_object, ray->org, iv->org);
            dc_affine_vector(&to_object, ray->dir, iv->dir);
        } else {
            dc_affine_point(&v->to_object, ray->org, iv->org);
            dc_affine_vector(&v->to_object, ray->dir, iv->dir);
        }
        float t0 = ray->tmin, t1 = ray->tmax;
        if (!ray_box(iv->org, iv->dir, v->lower, v->upper, &t0, &t1)) continue;
        dc_interval_args a = {DC_ABI_HEADER(dc_interval_args), v->instance, iv->org, iv->dir, t0, t1, lod};
        iv->majorant = 0.0f;
        iv->volume = v;
        pthread_mutex_t *locked = v->lock;
        if (locked) pthread_mutex_lock(locked);
        const int32_t nspans = volume_spans(v, iv, t0, t1, lod, s->spans);
        if (nspans >= 0) {
            float whole = -1.0f; /* the interval's majorant, asked once if a span has none */
            for (int32_t k = 0; k < nspans; ++k) {
                const dc_span *sp = &s->spans[k];
                dc_interval *out = &s->intervals[n + (uint32_t)k];
                *out = *iv;
                out->t0 = sp->t0;
                out->t1 = sp->t1;
                out->step = (sp->t1 - sp->t0) / ((float)sp->samples * rate);
                if (tracking) {
                    if (!(sp->majorant >= 0.0f) && whole < 0.0f &&
                        (!v->shader->majorant || v->shader->majorant(&a, &whole) != DC_OK))
                        whole = v->shader->majorant ? INFINITY : -1.0f;
                    out->majorant = sp->majorant >= 0.0f ? sp->majorant : whole;
                }
            }
            if (locked) pthread_mutex_unlock(locked);
            n += (uint32_t)nspans;
            continue;
        }
        uint32_t samples = v->shader->samples(&a);
        if (tracking && !v->shader->majorant) iv->majorant = -1.0f; /* DC_MAJORANTS_WHERE_KNOWN */
        else if (tracking && v->shader->majorant(&a, &iv->majorant) != DC_OK) iv->majorant = INFINITY;
        if (locked) pthread_mutex_unlock(locked);
        if (samples < 1) samples = 1;
        iv->t0 = t0;
        iv->t1 = t1;
        iv->step = (t1 - t0) / ((float)samples * rate);
        ++n;
    }
    return n;
}

/* Sort the walk's events by t: insertion sort, linear on what is almost
 * sorted already (the spans of one volume come in order). */
static void sort_events(dc_walk_event *v, uint32_t n)
{
    for (uint32_t i = 1; i < n; ++i) {
        dc_walk_event x = v[i];
        uint32_t j = i;
        while (j > 0 && v[j - 1].t > x.t) {
            v[j] = v[j - 1];
            --j;
        }
        v[j] = x;
    }
}

/*==== Evaluation ===========================================================*/

/* Clamp NaN, Inf and negative coefficients to zero, g into [-0.999, 0.999]
 * (NaN g to 0); returns how many values were NaN, infinite or negative.
 * The common case is a clean batch, so all ten arrays are first scanned
 * together with branch-free operations that vectorise: a float is negative
 * (or -0) when its sign bit is set, and Inf or NaN when its exponent is all
 * ones, which adding one to the exponent carries into the sign bit. Only a
 * flagged batch is counted exactly and rewritten (-0 is flagged but kept). */
static inline uint32_t sign_or_special(float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    return bits | ((bits & 0x7f800000u) + 0x00800000u);
}

static uint32_t sanitize_array(float *x, uint32_t n)
{
    uint32_t bad = 0;
    for (uint32_t i = 0; i < n; ++i)
        if (!(x[i] >= 0.0f && x[i] < INFINITY)) { /* NaN fails both */
            ++bad;
            x[i] = 0.0f;
        }
    return bad;
}

static uint32_t sanitize(float *ss[3], float *sa[3], float *le[3], float *g, uint32_t n)
{
    uint32_t any = 0;
    int g_out = 0;
    for (uint32_t i = 0; i < n; ++i) {
        for (int c = 0; c < 3; ++c) any |= sign_or_special(ss[c][i]) | sign_or_special(sa[c][i]) | sign_or_special(le[c][i]);
        g_out |= (g[i] < -0.999f) | (g[i] > 0.999f) | (g[i] != g[i]);
    }
    if (!(any & 0x80000000u) && !g_out) return 0;
    uint32_t bad = 0;
    for (int c = 0; c < 3; ++c)
        bad += sanitize_array(ss[c], n) + sanitize_array(sa[c], n) + sanitize_array(le[c], n);
    for (uint32_t i = 0; i < n; ++i) {
        const float v = g[i];
        const int nan = v != v;
        bad += (uint32_t)nan;
        g[i] = nan ? 0.0f : v < -0.999f ? -0.999f : v > 0.999f ? 0.999f : v;
    }
    return bad;
}

/* Evaluate one volume at the batch's points into the given outputs. */
static void eval_volume(const dc_interval *iv, dc_batch *b, uint32_t n, float time, uint32_t lod, float *ss[3],
                        float *sa[3], float *le[3], float *g)
{
    for (uint32_t i = 0; i < n; ++i) {
        b->px[i] = iv->org[0] + b->t[i] * iv->dir[0];
        b->py[i] = iv->org[1] + b->t[i] * iv->dir[1];
        b->pz[i] = iv->org[2] + b->t[i] * iv->dir[2];
    }
    for (int c = 0; c < 3; ++c) {
        memset(ss[c], 0, n * sizeof(float));
        memset(sa[c], 0, n * sizeof(float));
        memset(le[c], 0, n * sizeof(float));
    }
    memset(g, 0, n * sizeof(float));
    dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), iv->volume->instance, n, b->px, b->py, b->pz, b->t,
                      iv->dir, time, {{ss[0], ss[1], ss[2]}, {sa[0], sa[1], sa[2]}, {le[0], le[1], le[2]}, g}, lod};
    if (iv->volume->lock) {
        pthread_mutex_lock(iv->volume->lock);
        iv->volume->shader->eval(&a);
        pthread_mutex_unlock(iv->volume->lock);
    } else {
        iv->volume->shader->eval(&a);
    }
}

/* The phase function of one volume's points: its declared lobes (then g is
 * their mean cosine), or HG with the g the shader wrote. */
static void volume_phase(const dc_volume *v, float *g, uint32_t *code, uint32_t n)
{
    if (v->phase.count) {
        for (uint32_t i = 0; i < n; ++i) g[i] = v->phase_g;
        for (uint32_t i = 0; i < n; ++i) code[i] = v->phase_code;
    } else {
        for (uint32_t i = 0; i < n; ++i) code[i] = DC_PHASE_CODE_HG;
    }
}

/* Append the lobes of phase (code, g) to mix with their weights times w[c]
 * (the sigma_s of the volume they belong to). */
static void mix_append(const dc_context *ctx, dc_phase *mix, uint32_t code, float g, const float w[3])
{
    if (code == DC_PHASE_CODE_HG) {
        const dc_phase_lobe hg = {DC_PHASE_HG, {w[0], w[1], w[2]}, {g, 0.0f, 0.0f}};
        dc_phase_mix_add(mix, &hg);
        return;
    }
    const dc_phase *ph = &ctx->volumes[code - DC_PHASE_CODE_VOLUME]->phase;
    for (uint32_t k = 0; k < ph->count; ++k) {
        dc_phase_lobe l = ph->lobes[k];
        for (int c = 0; c < 3; ++c) l.weight[c] *= w[c];
        dc_phase_mix_add(mix, &l);
    }
}

/* Evaluate every active volume and leave the summed closure in b->ss etc.
 * For walks that light their points, b->phase names each point's phase
 * function: where volumes of different phase functions scatter at one
 * point, it is their sigma_s-weighted mixture (per channel), built in
 * s->mix, and b->g is its mean cosine. */
static uint64_t eval_batch(const dc_context *ctx, dc_walk_scratch *s, uint32_t nactive, dc_batch *b, uint32_t n,
                           float time, uint32_t lod, int lit, uint64_t *sanitized)
{
    float *ss[3] = {b->ss[0], b->ss[1], b->ss[2]}, *sa[3] = {b->sa[0], b->sa[1], b->sa[2]};
    float *le[3] = {b->le[0], b->le[1], b->le[2]};
    s->mix_count = 0;
    if (nactive == 1) {
        const dc_interval *iv = &s->intervals[s->active[0]];
        eval_volume(iv, b, n, time, lod, ss, sa, le, b->g);
        *sanitized += sanitize(ss, sa, le, b->g, n);
        if (lit) volume_phase(iv->volume, b->g, b->phase, n);
        return n;
    }
    float *vss[3] = {b->vss[0], b->vss[1], b->vss[2]}, *vsa[3] = {b->vsa[0], b->vsa[1], b->vsa[2]};
    float *vle[3] = {b->vle[0], b->vle[1], b->vle[2]};
    for (int c = 0; c < 3; ++c) {
        memset(ss[c], 0, n * sizeof(float));
        memset(sa[c], 0, n * sizeof(float));
        memset(le[c], 0, n * sizeof(float));
    }
    uint32_t vcode[DC_BATCH];
    for (uint32_t a = 0; a < nactive; ++a) {
        const dc_interval *iv = &s->intervals[s->active[a]];
        eval_volume(iv, b, n, time, lod, vss, vsa, vle, b->vg);
        *sanitized += sanitize(vss, vsa, vle, b->vg, n);
        if (lit) {
            volume_phase(iv->volume, b->vg, vcode, n);
            for (uint32_t i = 0; i < n; ++i) {
                const float w[3] = {vss[0][i], vss[1][i], vss[2][i]};
                if (!(w[0] + w[1] + w[2] > 0.0f)) continue; /* scatters nothing here */
                const float before[3] = {ss[0][i], ss[1][i], ss[2][i]};
                if (!(before[0] + before[1] + before[2] > 0.0f)) { /* the first that scatters */
                    b->phase[i] = vcode[i];
                    b->g[i] = b->vg[i];
                } else if (b->phase[i] & DC_PHASE_CODE_MIX) {
                    mix_append(ctx, &s->mix[b->phase[i] & ~DC_PHASE_CODE_MIX], vcode[i], b->vg[i], w);
                } else if (vcode[i] != b->phase[i] || (vcode[i] == DC_PHASE_CODE_HG && b->vg[i] != b->g[i])) {
                    /* A second phase function: the mixture starts with the
                     * first, weighted by the sigma_s summed so far. */
                    dc_phase *m = &s->mix[s->mix_count];
                    memset(m, 0, sizeof *m);
                    mix_append(ctx, m, b->phase[i], b->g[i], before);
                    mix_append(ctx, m, vcode[i], b->vg[i], w);
                    b->phase[i] = DC_PHASE_CODE_MIX | s->mix_count++;
                }
            }
        }
        for (int c = 0; c < 3; ++c)
            for (uint32_t i = 0; i < n; ++i) {
                ss[c][i] += vss[c][i];
                sa[c][i] += vsa[c][i];
                le[c][i] += vle[c][i];
            }
    }
    if (lit) {
        for (uint32_t i = 0; i < n; ++i) {
            if (!(ss[0][i] + ss[1][i] + ss[2][i] > 0.0f)) {
                b->phase[i] = DC_PHASE_CODE_HG; /* nothing scatters: never lit */
                b->g[i] = 0.0f;
            } else if (b->phase[i] & DC_PHASE_CODE_MIX) {
                dc_phase *m = &s->mix[b->phase[i] & ~DC_PHASE_CODE_MIX];
                dc_phase_mix_normalise(m);
                b->g[i] = dc_phase_mean_cosine(m);
            }
        }
    }
    return (uint64_t)n * nactive;
}

/*==== The walk =============================================================*/

/* Take n points from the estimate's budget; 0 (and counted as capped)
 * when it is spent: the walk then stops. */
static int spend(dc_walk *w, uint32_t n)
{
    dc_segments *seg = w->seg;
    if (seg->budget == UINT64_MAX) return 1;
    if (seg->budget < n) {
        seg->budget = 0;
        seg->capped++;
        return 0;
    }
    seg->budget -= n;
    return 1;
}

/* The host cancelled: the walk stops with DC_ERROR_CANCELLED. */
static dc_status walk_cancelled(dc_walk *w)
{
    return dc_segments_fail(w->seg, DC_ERROR_CANCELLED, "ray walk: cancelled by the host");
}

/* Tracking: tentative collisions as a Poisson process at the summed
 * majorant rate over [a, e]; each point becomes a zero-length "step". The
 * process does not depend on the medium, so points can be batched.
 * Returns nonzero when the callback stopped the walk (or the host
 * cancelled it: *status). */
static int track_piece(dc_walk *w, dc_walk_scratch *s, uint32_t nactive, float a, float e,
                       uint32_t *counter, dc_status *status)
{
    float rate = 0.0f;
    for (uint32_t i = 0; i < nactive; ++i) rate += s->intervals[s->active[i]].majorant;
    if (!(rate > 0.0f)) {
        /* Nothing extinguishes here, but it may emit: null collisions only,
         * at one per piece on average, when the walk counts emission. */
        if (!w->emission_floor || !(e > a) || !isfinite(e - a)) return 0;
        rate = 1.0f / (e - a);
    }
    if (!isfinite(rate)) rate = 1e30f;
    dc_batch *b = s->batch;
    uint64_t *points = w->shadow ? &w->seg->stats.shadow_points : &w->seg->stats.shader_points;
    double x = a;
    uint32_t n = 0, budget = w->opt->max_steps;
    for (;;) {
        const float u = dc_random_uniform(w->ray->seed, DC_STREAM_TRACKING, (*counter)++);
        x -= log1p(-(double)u) / rate;
        const int capped = budget == 0 && x < e;
        const int done = !(x < e) || budget-- == 0;
        if (capped) w->seg->capped++;
        if (!done) {
            b->t[n] = b->t0[n] = b->t1[n] = (float)x;
            b->majorant[n] = rate;
            ++n;
        }
        if (n == w->batch || (done && n > 0)) {
            if (dc_cancelled(w->ctx)) {
                *status = walk_cancelled(w);
                return 1;
            }
            if (!spend(w, n)) return 1;
            *points += eval_batch(w->ctx, s, nactive, b, n, w->ray->time, w->opt->lod, w->lit,
                                  &w->seg->stats.sanitized);
            if (w->fn(w->user, b, n)) return 1;
            n = 0;
        }
        if (done) return 0;
    }
}

/* The ray's intervals through the volumes the walk sees (majorants: as
 * find_intervals' tracking), their ends sorted into events; *count of
 * them (0: nothing to walk). Sets w->tend. */
static dc_status walk_setup(dc_walk *w, dc_walk_scratch *s, int majorants, uint32_t *count)
{
    const dc_context *ctx = w->ctx;
    const dc_ray_unit *ray = w->ray;
    *count = 0;
    w->tend = ray->tmin;
    if (dc_cancelled(ctx)) return walk_cancelled(w);
    if (ctx->volume_count == 0 || !(ray->tmax > ray->tmin)) return DC_OK;
    if (scratch_reserve(ctx, s, ctx->max_intervals, w->lit && ctx->volume_count > 1) != DC_OK)
        return dc_segments_fail(w->seg, DC_ERROR_OUT_OF_MEMORY, "ray march: out of memory");

    if (majorants == 1) {
        for (uint32_t i = 0; i < ctx->volume_count; ++i)
            if ((ctx->volumes[i]->visibility & w->visibility) && !ctx->volumes[i]->shader->majorant)
                return dc_segments_fail(w->seg, DC_ERROR_UNSUPPORTED,
                                        "reference estimator: shader '%s' (%s) provides no majorant",
                                        ctx->volumes[i]->shader->name, ctx->volumes[i]->name);
    }
    const uint32_t nint = find_intervals(ctx, ray, w->opt->step_rate, w->opt->lod, majorants, w->visibility, s);
    if (nint == 0) return DC_OK;
    /* The ray is cut at every interval's ends; a sweep over them keeps the
     * set of intervals active in each piece. */
    for (uint32_t i = 0; i < nint; ++i) {
        /* A box far out under an extreme transform can put an end past the
         * float range (Inf, or NaN from Inf - Inf): keep the ends finite,
         * so that step placement never computes Inf * 0. */
        if (!(s->intervals[i].t0 >= -FLT_MAX)) s->intervals[i].t0 = -FLT_MAX;
        if (!(s->intervals[i].t1 <= FLT_MAX)) s->intervals[i].t1 = FLT_MAX;
        s->events[2 * i].t = s->intervals[i].t0;
        s->events[2 * i].code = 2 * i;     /* even: enters */
        s->events[2 * i + 1].t = s->intervals[i].t1;
        s->events[2 * i + 1].code = 2 * i + 1; /* odd: leaves */
        if (s->intervals[i].t1 > w->tend) w->tend = s->intervals[i].t1;
    }
    sort_events(s->events, 2 * nint);
    *count = nint;
    return DC_OK;
}

dc_status dc_walk_ray(dc_walk *w)
{
    const dc_context *ctx = w->ctx;
    const dc_ray_unit *ray = w->ray;
    const dc_march_options *opt = w->opt;
    dc_walk_scratch *s = w->shadow ? &w->seg->shadow : &w->seg->camera;
    uint32_t nint;
    dc_status st0 = walk_setup(w, s, w->tracking ? 1 : 0, &nint);
    if (st0 != DC_OK || nint == 0) return st0;

    dc_batch *b = s->batch;
    const float ray_jitter =
        opt->jitter == DC_JITTER_PER_RAY ? dc_random_uniform(ray->seed, DC_STREAM_RAY_JITTER, 0) : 0.5f;
    /* dc_random_uniform(seed, stream, i) is hash(key + i) with this key:
     * hoisted out of the step loop. */
    const uint64_t step_key = dc_hash64(ray->seed ^ ((uint64_t)DC_STREAM_STEP_JITTER << 32));
    uint64_t *points = w->shadow ? &w->seg->stats.shadow_points : &w->seg->stats.shader_points;
    uint64_t *sanitized = &w->seg->stats.sanitized;
    uint32_t step_index = 0, steps_left = opt->max_steps;
    int capped = 0;

    uint32_t nactive = 0;
    for (uint32_t k = 0; k + 1 < 2 * nint; ++k) {
        const uint32_t code = s->events[k].code;
        if (code & 1u) { /* leaves: drop it from the active set */
            for (uint32_t j = 0; j < nactive; ++j)
                if (s->active[j] == code >> 1) {
                    s->active[j] = s->active[--nactive];
                    break;
                }
        } else {
            s->active[nactive++] = code >> 1;
        }
        const float a = s->events[k].t, e = s->events[k + 1].t;
        if (!(e > a) || nactive == 0) continue;
        float h = INFINITY;
        for (uint32_t j = 0; j < nactive; ++j)
            if (s->intervals[s->active[j]].step < h) h = s->intervals[s->active[j]].step;
        if (w->tracking) {
            dc_status st = DC_OK;
            if (track_piece(w, s, nactive, a, e, &step_index, &st)) return st;
            continue;
        }
        /* The finest step rules; the slack keeps an exact count from
         * rounding up to one more step. */
        double want = ceil((double)(e - a) / (double)h - 1e-4);
        if (want > (double)steps_left && !capped) {
            capped = 1; /* the rest of the ray gets one step per piece */
            w->seg->capped++;
        }
        /* NaN (a step of Inf/Inf under an extreme transform) takes one step. */
        uint32_t nsteps = !(want >= 1.0) ? 1u : want > (double)steps_left ? steps_left : (uint32_t)want;
        if (nsteps == 0) nsteps = 1;
        steps_left = steps_left > nsteps ? steps_left - nsteps : 1;
        const double dt = ((double)e - (double)a) / nsteps;

        /* w->batch is read per batch: a recording march that may soon end
         * by roulette asks for smaller ones. */
        for (uint32_t first = 0, n = 0; first < nsteps; first += n) {
            n = nsteps - first < w->batch ? nsteps - first : w->batch;
            /* Both ends from the same formula, so steps tile exactly. */
            for (uint32_t i = 0; i < n; ++i) b->t0[i] = (float)(a + dt * (double)(first + i));
            for (uint32_t i = 0; i + 1 < n; ++i) b->t1[i] = b->t0[i + 1];
            b->t1[n - 1] = first + n == nsteps ? e : (float)(a + dt * (double)(first + n));
            if (opt->jitter == DC_JITTER_PER_STEP) {
                for (uint32_t i = 0; i < n; ++i)
                    b->t[i] = b->t0[i] + dc_uniform_from_hash(dc_hash64(step_key + step_index + i)) *
                                             (b->t1[i] - b->t0[i]);
            } else {
                const float xi = opt->jitter == DC_JITTER_MIDPOINT ? 0.5f : ray_jitter;
                for (uint32_t i = 0; i < n; ++i) b->t[i] = b->t0[i] + xi * (b->t1[i] - b->t0[i]);
            }
            step_index += n;
            if (dc_cancelled(ctx)) return walk_cancelled(w);
            if (!spend(w, n)) return DC_OK;
            *points += eval_batch(ctx, s, nactive, b, n, ray->time, opt->lod, w->lit, sanitized);
            if (!w->shadow) w->seg->stats.steps += n;
            if (w->fn(w->user, b, n)) return DC_OK;
        }
    }
    return DC_OK;
}

/*==== Point walks ==========================================================*/

dc_status dc_walk_points_begin(dc_walk *w, int majorants)
{
    dc_walk_scratch *s = w->shadow ? &w->seg->shadow : &w->seg->camera;
    w->nint = w->event = w->nactive = 0;
    return walk_setup(w, s, majorants ? DC_MAJORANTS_WHERE_KNOWN : 0, &w->nint);
}

void dc_walk_points_rewind(dc_walk *w)
{
    w->event = 0;
    w->nactive = 0;
}

int dc_walk_points_next(dc_walk *w, dc_piece *out)
{
    dc_walk_scratch *s = w->shadow ? &w->seg->shadow : &w->seg->camera;
    while (w->event + 1 < 2 * w->nint) {
        const uint32_t k = w->event++, code = s->events[k].code;
        if (code & 1u) {
            for (uint32_t j = 0; j < w->nactive; ++j)
                if (s->active[j] == code >> 1) {
                    s->active[j] = s->active[--w->nactive];
                    break;
                }
        } else {
            s->active[w->nactive++] = code >> 1;
        }
        const float a = s->events[k].t, e = s->events[k + 1].t;
        if (!(e > a) || w->nactive == 0) continue;
        float m = 0.0f, h = INFINITY;
        for (uint32_t j = 0; j < w->nactive; ++j)
            if (s->intervals[s->active[j]].step < h) h = s->intervals[s->active[j]].step;
        for (uint32_t j = 0; j < w->nactive; ++j) {
            const float mj = s->intervals[s->active[j]].majorant;
            if (!(mj >= 0.0f && mj < INFINITY)) { /* unknown, or no bound */
                m = -1.0f;
                break;
            }
            m += mj;
        }
        out->t0 = a;
        out->t1 = e;
        out->majorant = m < INFINITY ? m : -1.0f;
        out->step = h;
        return 1;
    }
    return 0;
}

dc_batch *dc_walk_points_batch(dc_walk *w) { return (w->shadow ? &w->seg->shadow : &w->seg->camera)->batch; }

dc_status dc_walk_points_eval(dc_walk *w, uint32_t n, int *stopped)
{
    dc_walk_scratch *s = w->shadow ? &w->seg->shadow : &w->seg->camera;
    *stopped = 0;
    if (n == 0) return DC_OK;
    if (dc_cancelled(w->ctx)) {
        *stopped = 1;
        return walk_cancelled(w);
    }
    if (!spend(w, n)) {
        *stopped = 1;
        return DC_OK;
    }
    uint64_t *points = w->shadow ? &w->seg->stats.shadow_points : &w->seg->stats.shader_points;
    *points += eval_batch(w->ctx, s, w->nactive, s->batch, n, w->ray->time, w->opt->lod, w->lit, &w->seg->stats.sanitized);
    return DC_OK;
}
