/*
 * broken_shader.h - a valid do-nothing shader the deliberately broken test
 * plugins build on, so that each of them is wrong in exactly one way.
 * Every file here is compiled on its own into one .so; the functions are
 * static inline so each object carries its own copy and unused ones do not
 * warn.
 */
#ifndef DCT_BROKEN_SHADER_H
#define DCT_BROKEN_SHADER_H

#include "decoupled_shader.h"

static inline dc_status broken_init(const dc_init_args *args)
{
    *args->instance = NULL;
    return DC_OK;
}

static inline void broken_release(void *instance) { (void)instance; }

static inline dc_status broken_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = -1.0f;
        args->upper[k] = 1.0f;
    }
    return DC_OK;
}

static inline uint32_t broken_samples(const dc_interval_args *args)
{
    (void)args;
    return 1;
}

static inline void broken_eval(const dc_eval_args *args) { (void)args; }

/* A complete descriptor named `nm` with init function `ini`. */
#define BROKEN_SHADER(nm, ini)                                                               \
    {                                                                                        \
        DC_ABI_HEADER(dc_shader_desc), nm, NULL, 0, NULL, 0, ini, broken_release,            \
            broken_bounds, broken_samples, broken_eval, NULL                                 \
    }

#endif
