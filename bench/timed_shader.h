/*
 * timed_shader.h - a shader that forwards every callback to another shader
 * and times (monotonic clock) its eval() calls (and, apart, samples(),
 * majorant() and spans()), so the benchmark can split the wall time of a
 * render into shader evaluation and everything else (the integrator).
 */
#ifndef BENCH_TIMED_SHADER_H
#define BENCH_TIMED_SHADER_H

#include <stdint.h>

#include "decoupled_shader.h"

/* A wrapping plugin table with one shader, "timed_<inner name>", taking the
 * inner shader's parameters. Counters are updated atomically. */
typedef struct timed_shader {
    dc_shader_desc desc;
    const dc_shader_desc *shaders[1];
    dc_plugin_desc plugin;
    const dc_shader_desc *inner;
    char name[96];
    uint64_t eval_ns;     /* time inside inner eval() calls */
    uint64_t eval_calls;
    uint64_t eval_points;
    uint64_t samples_ns;  /* time inside samples() */
    uint64_t samples_calls;
    uint64_t majorant_ns; /* time inside majorant() */
    uint64_t majorant_calls;
    uint64_t spans_ns;    /* time inside spans() (ABI 1.1) */
    uint64_t spans_calls;
    double clock_pair_ns; /* cost of two clock reads, measured at init */
} timed_shader;

/*! timed_shader_init() : wrap inner into *ts (which must stay in place while
 *  any context uses it); register ts->plugin with dc_context_register_plugin. */
void timed_shader_init(timed_shader *ts, const dc_shader_desc *inner);

/*! timed_shader_reset() : zero the counters. */
void timed_shader_reset(timed_shader *ts);

/*! timed_shader_eval_seconds() : time inside eval() since the last reset,
 *  minus the measured cost of the two clock reads around each call. */
double timed_shader_eval_seconds(const timed_shader *ts);

/*! timed_shader_samples_seconds() / timed_shader_majorant_seconds() /
 *  timed_shader_spans_seconds() : the same for samples(), majorant() and
 *  spans(). */
double timed_shader_samples_seconds(const timed_shader *ts);
double timed_shader_majorant_seconds(const timed_shader *ts);
double timed_shader_spans_seconds(const timed_shader *ts);

/*! timed_shader_instrument_seconds() : what the clock reads themselves
 *  added to the render (two per timed call), to take out of its total. */
double timed_shader_instrument_seconds(const timed_shader *ts);

#endif
