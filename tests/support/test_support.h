/*
 * test_support.h - helpers shared by the core library's unit tests: error
 * capture, scene set-up, a point light, an independent random number
 * generator, running statistics, the chi-square distribution and
 * double-precision reference geometry.
 *
 * Include after <cmocka.h> (which needs <stdarg.h>, <stddef.h>, <setjmp.h>).
 */
#ifndef DCT_TEST_SUPPORT_H
#define DCT_TEST_SUPPORT_H

#include <stdint.h>

#include "decoupled.h"

#define DCT_PI 3.14159265358979323846

/*==== Errors ===============================================================*/

/* What the context's error callback received. */
typedef struct dct_error_log {
    int calls;
    dc_status status;
    char message[1024];
} dct_error_log;

/* A dc_error_fn that records into the dct_error_log passed as user. */
void dct_error_capture(void *user, dc_status status, const char *message);

/*==== Scenes ===============================================================*/

/* A context whose error callback records into log (log may be NULL); the
 * test shaders of test_shaders.h are registered too. Fails the test on error. */
dc_context *dct_context_new(dct_error_log *log);

/* A "homogeneous" volume with the given coefficients and object-space box.
 * Any pointer may be NULL to keep the shader's default. */
dc_volume *dct_homogeneous(dc_context *ctx, const float sigma_s[3], const float sigma_a[3],
                           const float emission[3], float g, const float lower[3],
                           const float upper[3]);

/* A ray; dir need not be unit length. */
dc_ray dct_ray(float ox, float oy, float oz, float dx, float dy, float dz, float tmin, float tmax,
               uint64_t seed);

/*==== Lights ===============================================================*/

/* An isotropic point light of radiant intensity `intensity` per channel. */
typedef struct dct_point_light {
    float position[3];
    float intensity[3];
} dct_point_light;

/* dc_light_fn for a dct_point_light: direction and distance from P to the
 * light, radiance I / r^2. Always returns 1. */
int dct_point_light_sample(void *user, const float P[3], const float u[3], dc_light_sample *out);

/* A distant light: every point sees radiance (irradiance E per channel)
 * from the unit direction `dir` toward the light. */
typedef struct dct_distant_light {
    float dir[3];
    float radiance[3];
} dct_distant_light;

/* dc_light_fn for a dct_distant_light (user): always returns 1. */
int dct_distant_light_sample(void *user, const float P[3], const float u[3], dc_light_sample *out);

/* Light straight from above (+y), irradiance 1: the light of many tests
 * whose answer does not depend on it. */
extern const dct_distant_light dct_light_from_above;

/*==== Random numbers (independent of dc_random_uniform) ===================*/

/* splitmix64: state advances by the golden-ratio increment. */
uint64_t dct_rng_next(uint64_t *state);
/* Uniform in [0, 1) with 53 bits. */
double dct_rng_double(uint64_t *state);
/* Uniform in [0, 1) with 24 bits: exactly representable as a float. */
float dct_rng_float(uint64_t *state);

/*==== Statistics ===========================================================*/

/* Running mean and variance (Welford). */
typedef struct dct_running {
    uint64_t n;
    double mean, m2;
} dct_running;

void dct_running_add(dct_running *r, double x);
/* Standard error of the mean: sqrt(variance / n). */
double dct_running_se(const dct_running *r);

/*! dct_chi2_survival() : P(X >= x) for X chi-square with df degrees of
 *  freedom (the regularised upper incomplete gamma Q(df/2, x/2)). */
double dct_chi2_survival(double x, double df);

/*==== Reference geometry and optics (double precision) ====================*/

/* The parameter interval [*t0, *t1] (clipped to t >= 0) where o + t d lies in
 * the box; 0 if the ray misses it. d need not be unit length. */
int dct_ray_box(const double o[3], const double d[3], const double lower[3],
                const double upper[3], double *t0, double *t1);

/* Henyey-Greenstein phase function per steradian. */
double dct_hg(double g, double cos_theta);

/* Assert |got - want| <= rel * |want| (+ abs), printing both on failure. */
#define DCT_ASSERT_CLOSE(got, want, rel, abs_tol)                                                  \
    dct_assert_close((double)(got), (double)(want), (rel), (abs_tol), #got, __FILE__, __LINE__)
void dct_assert_close(double got, double want, double rel, double abs_tol, const char *what,
                      const char *file, int line);

/* Assert that status is `want` and that the message names `culprit`. */
#define DCT_ASSERT_STATUS(status, want) \
    dct_assert_status((status), (want), #status, __FILE__, __LINE__)
void dct_assert_status(dc_status got, dc_status want, const char *what, const char *file, int line);

#endif
