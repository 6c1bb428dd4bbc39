/*
 * timed_shader.c - the timing shim.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "forward.h"
#include "timed_shader.h"

typedef struct timed_instance {
    forward_target inner; /* first: the forward_*() callbacks read it */
    timed_shader *ts;
} timed_instance;

/* A monotonic clock: cheap to read (the thread CPU clock costs a system
 * call, as long as a small eval() itself). Renders timed with the shim
 * are therefore timed by the wall clock too, best of several passes. */
static uint64_t now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000000000u + (uint64_t)t.tv_nsec;
}

/* The init args name the wrapper's descriptor, which is the first member of
 * its timed_shader. */
static dc_status timed_init(const dc_init_args *args)
{
    timed_shader *ts = (timed_shader *)(void *)args->shader;
    timed_instance *ti = (timed_instance *)calloc(1, sizeof *ti);
    if (!ti) return DC_ERROR_OUT_OF_MEMORY;
    ti->ts = ts;
    ti->inner.desc = ts->inner;
    dc_init_args inner = *args;
    inner.shader = ts->inner;
    inner.instance = &ti->inner.instance;
    dc_status st = ts->inner->init(&inner);
    if (st != DC_OK) {
        free(ti);
        return st;
    }
    *args->instance = ti;
    return DC_OK;
}

static void timed_release(void *instance)
{
    timed_instance *ti = (timed_instance *)instance;
    if (!ti) return;
    if (ti->inner.desc->release) ti->inner.desc->release(ti->inner.instance);
    free(ti);
}

static void count_call(uint64_t *ns, uint64_t *calls, uint64_t t0, uint64_t t1)
{
    __atomic_fetch_add(ns, t1 - t0, __ATOMIC_RELAXED);
    __atomic_fetch_add(calls, 1, __ATOMIC_RELAXED);
}

static uint32_t timed_samples(const dc_interval_args *args)
{
    const timed_instance *ti = (const timed_instance *)args->instance;
    const uint64_t t0 = now_ns();
    const uint32_t n = forward_samples(args);
    count_call(&ti->ts->samples_ns, &ti->ts->samples_calls, t0, now_ns());
    return n;
}

static dc_status timed_majorant(const dc_interval_args *args, float *out)
{
    const timed_instance *ti = (const timed_instance *)args->instance;
    const uint64_t t0 = now_ns();
    const dc_status st = forward_majorant(args, out);
    count_call(&ti->ts->majorant_ns, &ti->ts->majorant_calls, t0, now_ns());
    return st;
}

static dc_status timed_spans(const dc_spans_args *args)
{
    const timed_instance *ti = (const timed_instance *)args->instance;
    const uint64_t t0 = now_ns();
    const dc_status st = forward_spans(args);
    count_call(&ti->ts->spans_ns, &ti->ts->spans_calls, t0, now_ns());
    return st;
}

static void timed_eval(const dc_eval_args *args)
{
    const timed_instance *ti = (const timed_instance *)args->instance;
    dc_eval_args a = *args;
    a.instance = ti->inner.instance;
    const uint64_t t0 = now_ns();
    ti->inner.desc->eval(&a);
    const uint64_t t1 = now_ns();
    __atomic_fetch_add(&ti->ts->eval_ns, t1 - t0, __ATOMIC_RELAXED);
    __atomic_fetch_add(&ti->ts->eval_calls, 1, __ATOMIC_RELAXED);
    __atomic_fetch_add(&ti->ts->eval_points, args->count, __ATOMIC_RELAXED);
}

/* Cost of one now_ns() pair, measured once: the median of many rounds. */
static double clock_pair_ns(void)
{
    enum { ROUNDS = 31, PAIRS = 2000 };
    double best[ROUNDS];
    for (int r = 0; r < ROUNDS; ++r) {
        uint64_t t0 = now_ns(), sink = 0;
        for (int i = 0; i < PAIRS; ++i) sink += now_ns() - now_ns();
        best[r] = (double)(now_ns() - t0 + (sink & 1)) / PAIRS;
    }
    for (int i = 1; i < ROUNDS; ++i)
        for (int j = i; j > 0 && best[j - 1] > best[j]; --j) {
            double x = best[j];
            best[j] = best[j - 1];
            best[j - 1] = x;
        }
    return best[ROUNDS / 2];
}

void timed_shader_init(timed_shader *ts, const dc_shader_desc *inner)
{
    memset(ts, 0, sizeof *ts);
    ts->inner = inner;
    snprintf(ts->name, sizeof ts->name, "timed_%s", inner->name);
    ts->desc = *inner;
    ts->desc.name = ts->name;
    ts->desc.help = "Timing shim: forwards to the wrapped shader and times its eval().";
    ts->desc.init = timed_init;
    ts->desc.release = timed_release;
    ts->desc.bounds = forward_bounds; /* bounds and phase: called at commit, not timed */
    ts->desc.samples = timed_samples;
    ts->desc.eval = timed_eval;
    ts->desc.majorant = inner->majorant ? timed_majorant : NULL;
    ts->desc.phase = inner->phase ? forward_phase : NULL;
    ts->desc.spans = inner->spans ? timed_spans : NULL;
    ts->shaders[0] = &ts->desc;
    dc_plugin_desc p = {DC_ABI_HEADER(dc_plugin_desc), ts->name, "1.0.0", ts->shaders, 1};
    ts->plugin = p;
    ts->clock_pair_ns = clock_pair_ns();
}

void timed_shader_reset(timed_shader *ts)
{
    __atomic_store_n(&ts->eval_ns, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->eval_calls, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->eval_points, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->samples_ns, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->samples_calls, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->majorant_ns, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->majorant_calls, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->spans_ns, 0, __ATOMIC_RELAXED);
    __atomic_store_n(&ts->spans_calls, 0, __ATOMIC_RELAXED);
}

/* ns measured over calls timed calls, less half a clock pair each. */
static double corrected_seconds(const uint64_t *ns, const uint64_t *calls, double pair_ns)
{
    const double t = (double)__atomic_load_n(ns, __ATOMIC_RELAXED);
    const double n = (double)__atomic_load_n(calls, __ATOMIC_RELAXED);
    /* Each call measured one clock read more than it should: half a pair. */
    const double s = (t - 0.5 * pair_ns * n) * 1e-9;
    return s > 0.0 ? s : 0.0;
}

double timed_shader_eval_seconds(const timed_shader *ts)
{
    return corrected_seconds(&ts->eval_ns, &ts->eval_calls, ts->clock_pair_ns);
}

double timed_shader_samples_seconds(const timed_shader *ts)
{
    return corrected_seconds(&ts->samples_ns, &ts->samples_calls, ts->clock_pair_ns);
}

double timed_shader_majorant_seconds(const timed_shader *ts)
{
    return corrected_seconds(&ts->majorant_ns, &ts->majorant_calls, ts->clock_pair_ns);
}

double timed_shader_spans_seconds(const timed_shader *ts)
{
    return corrected_seconds(&ts->spans_ns, &ts->spans_calls, ts->clock_pair_ns);
}

double timed_shader_instrument_seconds(const timed_shader *ts)
{
    const double calls = (double)(__atomic_load_n(&ts->eval_calls, __ATOMIC_RELAXED) +
                                  __atomic_load_n(&ts->samples_calls, __ATOMIC_RELAXED) +
                                  __atomic_load_n(&ts->majorant_calls, __ATOMIC_RELAXED) +
                                  __atomic_load_n(&ts->spans_calls, __ATOMIC_RELAXED));
    return calls * ts->clock_pair_ns * 1e-9;
}
