/*
 * dense_shader.h - "bench_dense", the benchmark's procedural test medium:
 * a box [-1, 1]^3 filled everywhere (every step scatters) with a smoothly
 * varying density, whose samples() returns a fixed count so that the number
 * of steps of every ray through it is exactly samples x step rate.
 */
#ifndef BENCH_DENSE_SHADER_H
#define BENCH_DENSE_SHADER_H

#include "decoupled_shader.h"

/* The in-process plugin table holding "bench_dense"; register it with
 * dc_context_register_plugin(). Parameters: samples (int, steps per
 * interval at step rate 1), density (float, mean extinction per unit),
 * albedo (colour). */
extern const dc_plugin_desc dense_shader_plugin;

/* Bounds of the box on every axis. */
#define DENSE_BOX_HALF 1.0f

/*! dense_shader_sigma_t() : the extinction the shader returns at (x, y, z),
 *  for checks: density * (1 + 0.5 sin(3x) sin(3y) sin(3z)) inside the box. */
float dense_shader_sigma_t(float density, float x, float y, float z);

#endif
