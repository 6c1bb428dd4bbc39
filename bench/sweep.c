/*
 * sweep.c - progressive chains with pruning, on a few worker threads.
 */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sweep.h"

const double sweep_levels[SWEEP_LEVELS] = {0.10, 0.03, 0.01};

/* A doubling that shrinks the error by less than this is bias, not noise
 * (noise alone gives 1/sqrt(2) = 0.71). */
#define PLATEAU_RATIO 0.85

int sweep_add(sweep *s, const render_settings *rs, int grow_L)
{
    if (s->count >= SWEEP_MAX_CHAINS) return 0;
    chain *c = &s->chains[s->count++];
    memset(c, 0, sizeof *c);
    c->rs = *rs;
    c->grow_L = grow_L;
    c->end = END_RUNNING;
    return 1;
}

/* Fit error^2 = B + C / time to the chain's checkpoints (least squares on
 * relative residuals), B >= 0: the bias-plus-noise law. Returns 0 when the
 * fit is useless (fewer than two checkpoints, or C <= 0). */
static int fit_law(const chain *c, double *B, double *C)
{
    if (c->count < 2) return 0;
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int k = 0; k < c->count; ++k) {
        const double x = 1.0 / c->cp[k].seconds, y = c->cp[k].rmse * c->cp[k].rmse, w = 1.0 / (y * y);
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    const double det = sw * sxx - sx * sx;
    if (!(det > 0.0)) return 0;
    double slope = (sw * sxy - sx * sy) / det, icpt = (sy - slope * sx) / sw;
    if (icpt < 0.0) { /* no bias: refit C alone through the origin */
        icpt = 0.0;
        slope = sxy / sxx;
    }
    *B = icpt;
    *C = slope;
    return slope > 0.0;
}

level_time chain_time_to(const chain *c, double level)
{
    level_time lt = {INFINITY, 0, -1, 0.0, 0};
    if (c->count == 0) return lt;
    const checkpoint *first = &c->cp[0], *last = &c->cp[c->count - 1];
    if (first->rmse <= level) { /* nothing cheaper was allowed */
        lt.seconds = first->seconds;
        lt.rpp = first->rpp;
        lt.L = first->L;
        return lt;
    }
    double B, C;
    const int law = fit_law(c, &B, &C);
    for (int k = 1; k < c->count; ++k) {
        const checkpoint *p = &c->cp[k], *q = &c->cp[k - 1];
        if (p->rmse > level) continue;
        /* Crossed between q and p: the fitted law, which uses every
         * checkpoint and so is less noisy than the two, kept inside
         * [q, p]; log-log interpolation if the law does not reach it. */
        double t = law && level * level > B ? C / (level * level - B) : NAN;
        if (!(t >= q->seconds && t <= p->seconds)) {
            const double f = (log(level) - log(q->rmse)) / (log(p->rmse) - log(q->rmse));
            t = exp(log(q->seconds) + f * (log(p->seconds) - log(q->seconds)));
        }
        lt.seconds = t;
        lt.rpp = c->grow_L ? p->rpp : q->rpp * t / q->seconds;
        lt.L = c->grow_L ? (uint32_t)ceil(q->L * t / q->seconds) : p->L;
        return lt;
    }
    /* Not reached: the law, unless its bias is already above the level. */
    if (law && c->end != END_FIXED && B < level * level) {
        lt.seconds = C / (level * level - B);
        if (lt.seconds < last->seconds) lt.seconds = last->seconds;
        const double r = lt.seconds / last->seconds;
        lt.rpp = (double)last->rpp * (c->grow_L ? 1.0 : r);
        lt.L = c->grow_L ? (uint32_t)ceil(last->L * r) : last->L;
        lt.extrapolated = 1;
    }
    return lt;
}

/*==== Workers ==============================================================*/

typedef struct sweep_run_state {
    sweep *s;
    pthread_mutex_t lock;
    int order[SWEEP_MAX_CHAINS]; /* the chains of this round */
    int round_count;
    int next;       /* next entry of order to take */
    int failed;
} sweep_run_state;

/* Refresh s->best: measured crossings; with final set, a level nobody
 * reached takes the best extrapolation (caller holds the lock). */
static void update_best(sweep *s, int final)
{
    for (int l = 0; l < SWEEP_LEVELS; ++l) {
        level_time best = {INFINITY, 0, -1, 0.0, 0}, guess = best;
        for (int i = 0; i < s->count; ++i) {
            level_time t = chain_time_to(&s->chains[i], sweep_levels[l]);
            level_time *slot = t.extrapolated ? &guess : &best;
            if (t.seconds < slot->seconds) {
                *slot = t;
                slot->chain = i;
            }
        }
        s->best[l] = final && best.chain < 0 ? guess : best;
    }
}

/* Cost of level l for a chain whose last checkpoint is p, if its error
 * kept falling like noise (error^2 x time constant). */
static double naive_estimate(const checkpoint *p, double level)
{
    const double r = p->rmse / level;
    return r > 1.0 ? p->seconds * r * r : p->seconds;
}

/* Render chain index's next checkpoint (L chains render afresh with L
 * doubled; rays-per-pixel chains add samples to their own image, so the
 * time counted is cumulative). */
static int advance(sweep_run_state *st, renderer *r, int index)
{
    sweep *s = st->s;
    chain *c = &s->chains[index];
    const regime *g = s->g;
    const uint64_t seed = s->seed ^ bench_hash((uint64_t)index);
    render_settings rs = c->rs;
    uint32_t target = g->min_rpp;
    if (c->grow_L) {
        rs.light_samples = c->rs.light_samples << c->count;
        image_clear(&c->img);
        c->seconds = 0.0;
    } else {
        target = g->min_rpp << c->count;
    }
    const uint32_t have = (uint32_t)c->img.samples;
    if (render_pass(r, &rs, seed, have, target - have, &c->img) != DC_OK) return 0;
    double seconds = r->cpu_seconds, spent = seconds;
    /* A render this short is timed again (the same seed gives the same
     * image): the fastest of three. */
    for (int rep = 0; c->grow_L && seconds < 0.2 && rep < 2; ++rep) {
        image_clear(&c->img);
        if (render_pass(r, &rs, seed, 0, target, &c->img) != DC_OK) return 0;
        spent += r->cpu_seconds;
        if (r->cpu_seconds < seconds) seconds = r->cpu_seconds;
    }
    c->seconds += seconds;
    pthread_mutex_lock(&st->lock);
    s->spent += spent;
    checkpoint *p = &c->cp[c->count++];
    p->seconds = c->seconds;
    p->rmse = image_relative_rmse(&c->img, s->ref);
    p->rpp = target;
    p->L = rs.light_samples;
    pthread_mutex_unlock(&st->lock);
    return 1;
}

/* Workers take the chains of this round's list, one checkpoint each. */
static void *worker(void *arg)
{
    sweep_run_state *st = (sweep_run_state *)arg;
    renderer r;
    if (renderer_create(&r, st->s->sc, 1) != DC_OK) {
        st->failed = 1;
        return NULL;
    }
    for (;;) {
        pthread_mutex_lock(&st->lock);
        const int index = st->next < st->round_count && !st->failed ? st->order[st->next++] : -1;
        pthread_mutex_unlock(&st->lock);
        if (index < 0) break;
        if (!advance(st, &r, index)) st->failed = 1;
    }
    renderer_destroy(&r);
    return NULL;
}

static void run_round(sweep_run_state *st, int jobs)
{
    pthread_t t[8];
    int n = jobs < 1 ? 1 : jobs > 8 ? 8 : jobs, started = 0;
    if (n > st->round_count) n = st->round_count;
    st->next = 0;
    for (; started < n; ++started)
        if (pthread_create(&t[started], NULL, worker, st) != 0) break;
    if (started == 0) worker(st);
    for (int i = 0; i < started; ++i) pthread_join(t[i], NULL);
}

static const sweep *sort_sweep;
static int sort_level;
static int by_estimate(const void *a, const void *b)
{
    const chain *x = &sort_sweep->chains[*(const int *)a], *y = &sort_sweep->chains[*(const int *)b];
    const double ex = naive_estimate(&x->cp[x->count - 1], sweep_levels[sort_level]);
    const double ey = naive_estimate(&y->cp[y->count - 1], sweep_levels[sort_level]);
    return ex < ey ? -1 : ex > ey;
}

/* Choose the chains that get one more checkpoint: all of them while that
 * costs at most a quarter of the budget left; else, per error level not yet
 * reached, the third of the open chains with the lowest noise-law estimate
 * of the time to it (at least two) and the best of each step rate, unless
 * their next checkpoint would already be slower than the best time
 * measured for it. Chains that stop get their reason. Returns how many
 * were chosen (in st->order). */
static int choose_round(sweep_run_state *st)
{
    sweep *s = st->s;
    int open[SWEEP_MAX_CHAINS], n_open = 0;
    for (int i = 0; i < s->count; ++i) {
        chain *c = &s->chains[i];
        if (c->end != END_RUNNING) continue;
        const checkpoint *p = &c->cp[c->count - 1];
        if (c->count >= 2 && p->rmse > PLATEAU_RATIO * c->cp[c->count - 2].rmse) c->end = END_PLATEAU;
        else if (c->count >= SWEEP_MAX_CHECKPOINTS || 2.0 * p->seconds > s->chain_cap) c->end = END_CAP;
        else if (p->rmse <= sweep_levels[SWEEP_LEVELS - 1]) c->end = END_DONE;
        else open[n_open++] = i;
    }
    int chosen[SWEEP_MAX_CHAINS] = {0};
    for (int l = 0; l < SWEEP_LEVELS; ++l) {
        int cand[SWEEP_MAX_CHAINS], n = 0;
        for (int k = 0; k < n_open; ++k) {
            const chain *c = &s->chains[open[k]];
            const checkpoint *p = &c->cp[c->count - 1];
            if (p->rmse > sweep_levels[l] && 2.0 * p->seconds < s->best[l].seconds) cand[n++] = open[k];
        }
        sort_sweep = s;
        sort_level = l;
        qsort(cand, (size_t)n, sizeof cand[0], by_estimate);
        int keep = (n + 2) / 3;
        if (keep < 2) keep = n < 2 ? n : 2;
        for (int k = 0; k < keep; ++k) chosen[cand[k]] = 1;
        /* The noise law cannot see bias, which depends on the step rate:
         * the best chain of every step rate goes on too, until it shows
         * its plateau. */
        for (int k = keep; k < n; ++k) {
            int first_of_rate = 1;
            for (int j = 0; j < k; ++j)
                if (s->chains[cand[j]].rs.step_rate == s->chains[cand[k]].rs.step_rate) first_of_rate = 0;
            if (first_of_rate) chosen[cand[k]] = 1;
        }
    }
    /* While every open chain's next checkpoint fits in a quarter of what is
     * left of the budget, none needs to be dropped. */
    double all_next = 0.0;
    for (int k = 0; k < n_open; ++k) {
        const chain *c = &s->chains[open[k]];
        all_next += c->grow_L ? 2.0 * c->cp[c->count - 1].seconds : c->cp[c->count - 1].seconds;
    }
    if (all_next <= 0.25 * (s->budget - s->spent))
        for (int k = 0; k < n_open; ++k) chosen[open[k]] = 1;
    int count = 0;
    double planned = s->spent;
    for (int k = 0; k < n_open; ++k) {
        chain *c = &s->chains[open[k]];
        if (!chosen[open[k]]) {
            c->end = END_BEATEN;
            continue;
        }
        const double next = c->grow_L ? 2.0 * c->cp[c->count - 1].seconds : c->cp[c->count - 1].seconds;
        if (planned + next > s->budget) {
            c->end = END_BUDGET;
            continue;
        }
        planned += next;
        st->order[count++] = open[k];
    }
    return count;
}

int sweep_run(sweep *s)
{
    sweep_run_state st;
    memset(&st, 0, sizeof st);
    st.s = s;
    pthread_mutex_init(&st.lock, NULL);
    for (int i = 0; i < s->count; ++i) {
        st.order[i] = i;
        if (!image_create(&s->chains[i].img, s->g->width, s->g->height)) return 0;
    }
    for (int l = 0; l < SWEEP_LEVELS; ++l) {
        level_time none = {INFINITY, 0, -1, 0.0, 0};
        s->best[l] = none;
    }
    /* Round 0: every configuration's first checkpoint. */
    st.round_count = s->count;
    run_round(&st, s->jobs);
    for (int i = 0; i < s->count; ++i)
        if (s->g->fixed_rpp && !s->chains[i].grow_L) s->chains[i].end = END_FIXED;
    while (!st.failed) {
        update_best(s, 0);
        st.round_count = choose_round(&st);
        if (st.round_count == 0) break;
        run_round(&st, s->jobs);
    }
    update_best(s, 1);
    pthread_mutex_destroy(&st.lock);
    for (int i = 0; i < s->count; ++i) image_destroy(&s->chains[i].img);
    return !st.failed;
}
