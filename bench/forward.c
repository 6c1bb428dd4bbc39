/*
 * forward.c - wrapper callbacks that hand a call on unchanged.
 */
#include "forward.h"

/* The wrapper's instance begins with its forward_target. */
static const forward_target *target_of(const void *instance) { return (const forward_target *)instance; }

dc_status forward_bounds(const dc_bounds_args *args)
{
    const forward_target *t = target_of(args->instance);
    dc_bounds_args a = *args;
    a.instance = t->instance;
    return t->desc->bounds(&a);
}

uint32_t forward_samples(const dc_interval_args *args)
{
    const forward_target *t = target_of(args->instance);
    dc_interval_args a = *args;
    a.instance = t->instance;
    return t->desc->samples(&a);
}

dc_status forward_majorant(const dc_interval_args *args, float *out)
{
    const forward_target *t = target_of(args->instance);
    dc_interval_args a = *args;
    a.instance = t->instance;
    return t->desc->majorant(&a, out);
}

dc_status forward_spans(const dc_spans_args *args)
{
    const forward_target *t = target_of(args->instance);
    dc_spans_args a = *args;
    a.instance = t->instance;
    return t->desc->spans(&a);
}

dc_status forward_phase(const dc_phase_args *args)
{
    const forward_target *t = target_of(args->instance);
    dc_phase_args a = *args;
    a.instance = t->instance;
    return t->desc->phase(&a);
}
