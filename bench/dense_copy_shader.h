/*
 * dense_copy_shader.h - a shader that holds another (grid) shader's
 * extinction as a dense float array and looks it up by trilinear
 * interpolation, to set the cost of a grid's lookups against the cheapest
 * there is.
 *
 * At init the wrapped shader is instantiated with the same parameters and
 * evaluated, through its eval(), at every voxel centre of its bounds: the
 * lattice of spacing bounds extent / samples() along each axis, whose
 * outermost nodes are the bounds' faces (vdb.so pads the active voxels'
 * index box by one voxel for trilinear reads, so these are its voxel
 * centres). eval() then interpolates that array; bounds(), samples(),
 * spans(), majorant() and phase() are the wrapped shader's own, so a march
 * places the same steps through both and only the lookups differ.
 * Supported: extinction that is the same in every channel, a uniform albedo
 * and g, no emission (init fails, with a message, otherwise).
 */
#ifndef BENCH_DENSE_COPY_SHADER_H
#define BENCH_DENSE_COPY_SHADER_H

#include <stdint.h>

#include "decoupled_shader.h"

/* A plugin table with one shader, "dense_<inner name>", taking the inner
 * shader's parameters. */
typedef struct dense_copy_shader {
    dc_shader_desc desc;
    const dc_shader_desc *shaders[1];
    dc_plugin_desc plugin;
    const dc_shader_desc *inner;
    char name[96];
    uint64_t nodes; /* lattice nodes of the last instance made (for reports) */
} dense_copy_shader;

/*! dense_copy_shader_init() : wrap inner into *dc (which must stay in place
 *  while any context uses it); register dc->plugin with
 *  dc_context_register_plugin. */
void dense_copy_shader_init(dense_copy_shader *dc, const dc_shader_desc *inner);

#endif
