/*
 * shader_params.h - shader parameters written as "name=value" text, applied
 * either to a dc_volume of a context or to a shader instance the benchmark
 * makes itself (to call eval() directly). One list of settings thus drives
 * both, so they describe the same medium.
 */
#ifndef BENCH_SHADER_PARAMS_H
#define BENCH_SHADER_PARAMS_H

#include <stddef.h>

#include "decoupled.h"

/*! volume_apply_params() : set each "name=value" of settings[0..count) on
 *  vol, parsed by the parameter's declared type (a colour is "r,g,b" or one
 *  number for all three). @return DC_OK or the first failure (message on
 *  stderr, naming the setting). */
dc_status volume_apply_params(dc_volume *vol, const dc_shader_desc *desc, const char *const *settings,
                              int count);

/* A shader instance made outside any context. */
typedef struct shader_instance {
    const dc_shader_desc *desc;
    void *instance;
    dc_host host;
    float lower[3], upper[3]; /* object-space bounds */
} shader_instance;

/*! shader_instance_create() : run desc->init() with the defaults overridden
 *  by settings, then query its bounds. @return DC_OK or the init
 *  failure (its message on stderr). */
dc_status shader_instance_create(const dc_shader_desc *desc, const char *const *settings, int count,
                                 shader_instance *out);

/*! shader_instance_destroy() : release the instance. */
void shader_instance_destroy(shader_instance *si);

#endif
