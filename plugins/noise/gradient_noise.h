/*
 * gradient_noise.h - Perlin-style 3D gradient noise and its fractal sum
 * (fBm), the building blocks of the "noise" shader. Pure functions of their
 * arguments: reentrant, no tables, no global state.
 */
#ifndef DC_GRADIENT_NOISE_H
#define DC_GRADIENT_NOISE_H

#include <stdint.h> /* uint32_t */

/* A bound on |gradient_noise()| that holds everywhere (proof in the .c file).
 * Values seen in practice stay within about +-1. */
#define GRADIENT_NOISE_BOUND 1.5f

/* Gradient noise at (x, y, z): zero at every integer lattice point, smooth
 * (C2) everywhere, one lattice cell per unit, a different field per seed.
 * Defined for |x|, |y|, |z| < 2^31. */
float gradient_noise(float x, float y, float z, uint32_t seed);

/* Settings of a fractal sum of octaves. */
typedef struct fbm_settings {
    int octaves;       /* >= 1 */
    float frequency;   /* lattice cells per object unit of the first octave */
    float lacunarity;  /* frequency ratio between successive octaves, >= 1 */
    float gain;        /* amplitude ratio between successive octaves, in [0, 1] */
    uint32_t seed;
} fbm_settings;

/* sum_k gain^k noise(frequency lacunarity^k p) / sum_k gain^k over the
 * octaves, each octave with its own seed and offset so that their lattices do
 * not line up. Bounded by GRADIENT_NOISE_BOUND like one octave. */
float fbm(const fbm_settings *s, float x, float y, float z);

/* Wavelength of the finest octave, 1 / (frequency lacunarity^(octaves-1)):
 * the smallest feature the sum contains, in object units. */
float fbm_finest_wavelength(const fbm_settings *s);

#endif /* DC_GRADIENT_NOISE_H */
