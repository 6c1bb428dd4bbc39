/*
 * film_samples.h - where in its pixel each camera ray goes: the first two
 * dimensions of the Sobol sequence, digitally shifted per pixel. Every
 * prefix of 2^k samples is then a (0, k, 2)-net, so the film stays
 * stratified at every checkpoint of a progressive render, for every
 * estimator alike.
 */
#ifndef BENCH_FILM_SAMPLES_H
#define BENCH_FILM_SAMPLES_H

#include <stdint.h>

/*! film_sample() : position of sample index in [0, 1)^2, under the
 *  digital shift (shift_x, shift_y) (XOR of the 32-bit fractions). */
void film_sample(uint32_t index, uint32_t shift_x, uint32_t shift_y, float out[2]);

#endif
