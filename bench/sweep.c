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

level_time chain_time_to(const chain *c, double level)
{
    level_time lt = {INFINITY, 0, -1, 0.0, 0};
    for (int k = 0; k < c->count; ++k) {
        const checkpoint *p = &c->cp[k];
        if (p->rmse > level) continue;
        lt.L = p->L;
        if (k == 0) { /* nothing cheaper was allowed */
            lt.seconds = p->seconds;
            lt.rpp = p->rpp;
            return lt;
        }
        const checkpoint *q = &c->cp[k - 1];
        const double f = (log(level) - log(q->rmse)) / (log(p->rmse) - log(q->rmse));
        lt.seconds = exp(log(q->seconds) + f * (log(p->seconds) - log(q->seconds)));
        lt.rpp = exp(log((double)q->rpp) + f * (log((double)p->rpp) - log((double)q->rpp)));
        return lt;
    }
    /* Not reached: extrapolate error ~ time^-1/2 from the last checkpoint,
     * if the chain was still converging like noise when it stopped. */
    if (c->count >= 2 && c->end != END_PLATEAU && c->end != END_FIXED) {
        const checkpoint *p = &c->cp[c->count - 1], *q = &c->cp[c->count - 2];
        if (p->rmse < PLATEAU_RATIO * q->rmse) {
            const double r = p->rmse / level;
            lt.seconds = p->seconds * r * r;
            lt.rpp = (double)p->rpp * (c->grow_L ? 1.0 : r * r);
            lt.L = c->grow_L ? (uint32_t)ceil(p->L * r * r) : p->L;
            lt.extrapolated = 1;
        }
    }
    return lt;
}

/*==== Workers ==============================================================*/

typedef struct sweep_run_state {
    sweep *s;
    pthread_mutex_t lock;
    int order[SWEEP_MAX_CHAINS];
    int next;       /* next entry of order to take */
    int stage;      /* 1: first checkpoints only; 2: onward */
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

/* Should chain c render its next checkpoint, which would take about
 * next_seconds in all? (caller holds the lock) It goes on only while it
 * could still be the fastest to some level it has not reached: faster
 * than the best measured time, or, for a level nobody has reached, not
 * far behind the best noise-law estimate of any chain. */
static chain_end verdict(const sweep *s, const chain *c, double next_seconds)
{
    const checkpoint *p = &c->cp[c->count - 1];
    if (c->count >= 2 && p->rmse > PLATEAU_RATIO * c->cp[c->count - 2].rmse) return END_PLATEAU;
    if (c->count >= SWEEP_MAX_CHECKPOINTS || next_seconds > s->chain_cap) return END_CAP;
    if (s->spent + next_seconds - p->seconds > s->budget) return END_BUDGET;
    for (int l = 0; l < SWEEP_LEVELS; ++l) {
        const double level = sweep_levels[l];
        if (p->rmse <= level) continue;
        double bar = s->best[l].seconds;
        if (!isfinite(bar)) {
            for (int i = 0; i < s->count; ++i) {
                const chain *o = &s->chains[i];
                if (o->count > 0 && o->end != END_PLATEAU) {
                    const double e = 1.5 * naive_estimate(&o->cp[o->count - 1], level);
                    if (e < bar) bar = e;
                }
            }
        }
        const double mine = naive_estimate(p, level);
        if (next_seconds < bar && mine <= bar) return END_RUNNING;
    }
    return END_BEATEN;
}

/* Render chain c's next checkpoint, and in stage 2 go on until the
 * verdict says stop. Rays-per-pixel chains add samples to the chain's own
 * image (the time counted is cumulative); L chains render afresh. */
static int advance(sweep_run_state *st, renderer *r, int index)
{
    sweep *s = st->s;
    chain *c = &s->chains[index];
    const regime *g = s->g;
    const uint64_t seed = s->seed ^ bench_hash((uint64_t)index);
    for (;;) {
        if (st->stage == 2) {
            /* The next checkpoint doubles the work: decide first. */
            pthread_mutex_lock(&st->lock);
            const chain_end e = verdict(s, c, 2.0 * c->cp[c->count - 1].seconds);
            c->end = e;
            pthread_mutex_unlock(&st->lock);
            if (e != END_RUNNING) return 1;
        }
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
        c->seconds += r->cpu_seconds;

        pthread_mutex_lock(&st->lock);
        s->spent += r->cpu_seconds;
        checkpoint *p = &c->cp[c->count++];
        p->seconds = c->seconds;
        p->rmse = image_relative_rmse(&c->img, s->ref);
        p->rpp = target;
        p->L = rs.light_samples;
        update_best(s, 0);
        if (g->fixed_rpp && !c->grow_L) c->end = END_FIXED;
        pthread_mutex_unlock(&st->lock);
        if (c->end != END_RUNNING || st->stage == 1) return 1;
    }
}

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
        int index = -1;
        while (st->next < st->s->count && index < 0) {
            const int i = st->order[st->next++];
            if (st->s->chains[i].end == END_RUNNING) index = i;
        }
        pthread_mutex_unlock(&st->lock);
        if (index < 0 || st->failed) break;
        if (!advance(st, &r, index)) st->failed = 1;
    }
    renderer_destroy(&r);
    return NULL;
}

static void run_stage(sweep_run_state *st, int jobs)
{
    pthread_t t[8];
    int n = jobs < 1 ? 1 : jobs > 8 ? 8 : jobs, started = 0;
    st->next = 0;
    for (; started < n; ++started)
        if (pthread_create(&t[started], NULL, worker, st) != 0) break;
    if (started == 0) worker(st);
    for (int i = 0; i < started; ++i) pthread_join(t[i], NULL);
}

/* Promise of a chain after its first checkpoint: error^2 x time, the cost
 * of a given error if it falls like noise (lower is better). */
static double promise(const chain *c)
{
    if (c->count == 0) return INFINITY;
    return c->cp[0].rmse * c->cp[0].rmse * c->cp[0].seconds;
}

static sweep *sort_target;
static int by_promise(const void *a, const void *b)
{
    const double pa = promise(&sort_target->chains[*(const int *)a]);
    const double pb = promise(&sort_target->chains[*(const int *)b]);
    return pa < pb ? -1 : pa > pb;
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
    st.stage = 1;
    run_stage(&st, s->jobs);
    sort_target = s;
    qsort(st.order, (size_t)s->count, sizeof st.order[0], by_promise);
    st.stage = 2;
    if (!st.failed) run_stage(&st, s->jobs);
    pthread_mutex_lock(&st.lock);
    update_best(s, 1);
    pthread_mutex_unlock(&st.lock);
    pthread_mutex_destroy(&st.lock);
    for (int i = 0; i < s->count; ++i) image_destroy(&s->chains[i].img);
    return !st.failed;
}
