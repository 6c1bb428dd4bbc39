/*
 * bake_sample.h - evaluate a shader at the centre of every voxel of a
 * regular lattice, in batches along x rows, on several threads.
 */
#ifndef DCBAKE_SAMPLE_H
#define DCBAKE_SAMPLE_H

#include <stddef.h>

#include "decoupled_shader.h"

/* A lattice of n[0] x n[1] x n[2] cubic voxels; voxel (i, j, k) has its
 * centre at first + voxel * (i, j, k) in the shader's object space. */
typedef struct bake_lattice {
    int n[3];
    double first[3];
    double voxel;
} bake_lattice;

/* Dense results, x fastest: index i + n0 * (j + n1 * k). */
typedef struct bake_result {
    float *sigma_t;         /* channel mean of sigma_s + sigma_a */
    float *emission;        /* channel mean of the emission */
    double sum_sigma_s[3];  /* over all voxels, for the mean albedo */
    double sum_sigma_t[3];
    float max_sigma_t;
    int has_emission;       /* some voxel emits */
    size_t nonzero;         /* voxels with sigma_t > 0 */
} bake_result;

/* Evaluate shader (instance made by its init()) over the lattice with
 * threads workers (>= 1). eval() must be reentrant unless the shader is
 * flagged DC_SHADER_THREAD_UNSAFE, in which case one worker is used.
 * @return 0, or -1 with err filled (out of memory, thread failure). */
int bake_sample(const dc_shader_desc *shader, void *instance, const bake_lattice *lattice,
                int threads, bake_result *out, char *err, size_t err_size);

void bake_result_free(bake_result *r);

#endif
