/*
 * film_samples.c - Sobol (0, 2)-sequence with a digital shift.
 */
#include "film_samples.h"

/* Dimension 0: the van der Corput sequence (bit reversal). */
static uint32_t sobol_dim0(uint32_t i)
{
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    return ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
}

/* Dimension 1: generator matrix = the Pascal matrix mod 2. */
static uint32_t sobol_dim1(uint32_t i)
{
    uint32_t r = 0;
    for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
        if (i & 1u) r ^= v;
    return r;
}

/* The top 24 bits as a float in [0, 1). */
static float unit_float(uint32_t bits) { return (float)(bits >> 8) * (1.0f / 16777216.0f); }

void film_sample(uint32_t index, uint32_t shift_x, uint32_t shift_y, float out[2])
{
    out[0] = unit_float(sobol_dim0(index) ^ shift_x);
    out[1] = unit_float(sobol_dim1(index) ^ shift_y);
}
