/*
 * test_shaders.h - volume shaders written for the tests against the plugin
 * ABI alone, registered in-process with dc_context_register_plugin(). Each
 * lives in the object-space box [-1, 1]^3 and has a closed form or a
 * double-precision twin the tests integrate independently.
 *
 *   test_ramp    sigma_t(x) = sigma0 + slope x + curvature x^2 along object x;
 *                sigma_s = albedo sigma_t, sigma_a = (1 - albedo) sigma_t;
 *                samples(): one per `cell` of object length. No majorant.
 *   test_smooth  rho(p) = density * dct_smooth_field(p), a smooth positive
 *                field; sigma_s = rho scatter, sigma_a = rho absorb,
 *                emission = rho emission, constant g; one sample per `cell`;
 *                has a majorant.
 *   test_bad     a constant medium (sigma_s 1, sigma_a 0.5, emission 0.25,
 *                every channel) in which `mode` corrupts one closure value at
 *                every point (see dct_bad_mode); `samples` points per interval.
 */
#ifndef DCT_TEST_SHADERS_H
#define DCT_TEST_SHADERS_H

#include "decoupled_shader.h"

/* The plugin table holding the three shaders. */
extern const dc_plugin_desc dct_test_plugin;
extern const dc_shader_desc dct_ramp_shader, dct_smooth_shader, dct_bad_shader;

/* What test_bad writes into which value. */
typedef enum dct_bad_mode {
    DCT_BAD_NONE = 0,
    DCT_BAD_NAN_SIGMA_S1 = 1,   /* sigma_s green = NaN */
    DCT_BAD_INF_SIGMA_A0 = 2,   /* sigma_a red = +Inf */
    DCT_BAD_NEG_EMISSION2 = 3,  /* emission blue = -3 */
    DCT_BAD_NEGINF_SIGMA_S2 = 4, /* sigma_s blue = -Inf */
    DCT_BAD_NAN_EMISSION0 = 5,  /* emission red = NaN */
    DCT_BAD_NEG_SIGMA_A1 = 6    /* sigma_a green = -0.5 */
} dct_bad_mode;

/* Constant closure of test_bad before corruption. */
#define DCT_BAD_SIGMA_S 1.0f
#define DCT_BAD_SIGMA_A 0.5f
#define DCT_BAD_EMISSION 0.25f

/* Exact optical depth of test_ramp along o + t d (object space = world
 * space, d unit) from t0 to t1: the integral of a quadratic in t. */
double dct_ramp_optical_depth(double sigma0, double slope, double curvature, const double o[3],
                              const double d[3], double t0, double t1);

/* The shape of test_smooth, in [0.4, 1.6]: 1 + 0.6 sin(3x + 0.5) sin(2y + 1)
 * cos(2.5z). Evaluated in double for references. */
double dct_smooth_field(double x, double y, double z);

#endif
