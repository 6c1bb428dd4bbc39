/*
 * forward.h - the callbacks of a wrapper shader that hand a call on to the
 * shader it wraps unchanged (bench/timed_shader.c times some of them,
 * bench/dense_copy_shader.c replaces eval() alone).
 *
 * A wrapper's instance starts with a forward_target naming the wrapped
 * shader and its instance; each forward_*() calls the wrapped callback with
 * the same arguments but that instance. The wrapped shader must have the
 * callback (the wrapper leaves optional ones NULL where it has none).
 */
#ifndef BENCH_FORWARD_H
#define BENCH_FORWARD_H

#include "decoupled_shader.h"

typedef struct forward_target {
    const dc_shader_desc *desc; /* the wrapped shader */
    void *instance;             /* its instance */
} forward_target;

dc_status forward_bounds(const dc_bounds_args *args);
uint32_t forward_samples(const dc_interval_args *args);
dc_status forward_majorant(const dc_interval_args *args, float *out);
dc_status forward_spans(const dc_spans_args *args);
dc_status forward_phase(const dc_phase_args *args);

#endif
