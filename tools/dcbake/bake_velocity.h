/*
 * bake_velocity.h - procedural velocity fields dcbake can write beside a
 * baked density, so that motion blur has data to read (the vdb shader's
 * velocity_grid).
 */
#ifndef DCBAKE_VELOCITY_H
#define DCBAKE_VELOCITY_H

#include <stddef.h>

#include "bake_sample.h"

/* A field parsed from --velocity, in world (object) units per unit time:
 *   uniform:VX,VY,VZ   the same velocity everywhere
 *   swirl:RATE[,RISE]  rotation about the vertical (y) axis through the
 *                      lattice's centre at RATE radians per unit time
 *                      (counter-clockwise seen from +y), plus an upward
 *                      speed RISE (default 0) */
typedef struct bake_velocity {
    int swirl;         /* 0: uniform */
    double uniform[3];
    double rate, rise;
} bake_velocity;

/* Parse spec into *v. @return 0, or -1 with err naming what is wrong. */
int bake_velocity_parse(const char *spec, bake_velocity *v, char *err, size_t err_size);

/* The field at every voxel centre of the lattice, 3 floats per voxel, x
 * fastest (the layout of bake_result), in *out (caller frees), and in
 * background[3] the value it takes outside the lattice (the uniform
 * velocity, or 0 for a swirl). @return 0, or -1 with err filled (out of
 * memory). */
int bake_velocity_sample(const bake_velocity *v, const bake_lattice *lattice, float **out,
                         float background[3], char *err, size_t err_size);

#endif
