/*
 * bake_params.h - a shader's parameter values as its init() reads them,
 * starting at the declared defaults and set from "name=value" text.
 */
#ifndef DCBAKE_PARAMS_H
#define DCBAKE_PARAMS_H

#include <stddef.h>

#include "decoupled_shader.h"

/* values[i] points at parameter i's storage, in the layout of
 * dc_init_args.values. Owns every string it holds. */
typedef struct bake_params {
    const dc_shader_desc *shader;
    void **values;
    char **strings; /* copies of set string values, freed with the struct */
    size_t string_count;
} bake_params;

/* Every parameter at its default. @return 0, or -1 with err filled. */
int bake_params_init(bake_params *p, const dc_shader_desc *shader, char *err, size_t err_size);

/* Set one parameter from "name=value": a number for float/int, "r,g,b" (or
 * one number for all three) for colours, vectors and points, any text for
 * strings; array parameters take array_length comma-separated elements.
 * Checks the declared min/max. @return 0, or -1 with err naming the
 * parameter and the value at fault. */
int bake_params_set(bake_params *p, const char *assignment, char *err, size_t err_size);

void bake_params_free(bake_params *p);

#endif
