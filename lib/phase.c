/*
 * phase.c - isotropic and Henyey-Greenstein phase functions.
 */
#include <math.h>

#include "dc_internal.h"

#define DC_INV_4PI 0.0795774715459476678f

float dc_phase_isotropic(void) { return DC_INV_4PI; }

float dc_phase_hg(float g, float cos_theta)
{
    float g2 = g * g;
    /* 1 + g^2 - 2 g cos, written without the cancellation near g = cos = 1. */
    float denom = (1.0f - g) * (1.0f - g) + 2.0f * g * (1.0f - cos_theta);
    return DC_INV_4PI * (1.0f - g2) / (denom * sqrtf(denom));
}

/* Any unit vectors b1, b2 completing dir to an orthonormal basis
 * (Duff et al. 2017, "Building an orthonormal basis, revisited"). */
static void basis(const float n[3], float b1[3], float b2[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float b = n[0] * n[1] * a;
    b1[0] = 1.0f + sign * n[0] * n[0] * a;
    b1[1] = sign * b;
    b1[2] = -sign * n[0];
    b2[0] = b;
    b2[1] = sign + n[1] * n[1] * a;
    b2[2] = -n[1];
}

float dc_phase_hg_sample(float g, const float dir[3], float u1, float u2, float out[3])
{
    float cos_theta;
    if (fabsf(g) < 1e-3f) {
        cos_theta = 1.0f - 2.0f * u1;
    } else {
        /* Inverse CDF of HG in cos(theta), measured from dir. */
        float s = (1.0f - g * g) / (1.0f - g + 2.0f * g * u1);
        cos_theta = (1.0f + g * g - s * s) / (2.0f * g);
    }
    if (cos_theta > 1.0f) cos_theta = 1.0f;
    if (cos_theta < -1.0f) cos_theta = -1.0f;
    float sin_theta = sqrtf(fmaxf(0.0f, 1.0f - cos_theta * cos_theta));
    float phi = 6.28318530717958648f * u2;
    float b1[3], b2[3];
    basis(dir, b1, b2);
    float cp = cosf(phi) * sin_theta, sp = sinf(phi) * sin_theta;
    for (int k = 0; k < 3; ++k) out[k] = cp * b1[k] + sp * b2[k] + cos_theta * dir[k];
    return dc_phase_hg(g, cos_theta);
}
