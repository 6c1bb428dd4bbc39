/*
 * test_support.c - see test_support.h.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "test_shaders.h"
#include "test_support.h"

/*==== Errors ===============================================================*/

void dct_error_capture(void *user, dc_status status, const char *message)
{
    dct_error_log *log = (dct_error_log *)user;
    log->calls++;
    log->status = status;
    snprintf(log->message, sizeof log->message, "%s", message ? message : "(null)");
}

/*==== Scenes ===============================================================*/

dc_context *dct_context_new(dct_error_log *log)
{
    dc_context_desc desc;
    dc_context_desc_init(&desc);
    if (log) {
        memset(log, 0, sizeof *log);
        desc.error_fn = dct_error_capture;
        desc.error_user = log;
    }
    dc_context *ctx = NULL;
    dc_status st = dc_context_create(&desc, &ctx);
    if (st != DC_OK) fail_msg("dc_context_create: %s", dc_context_last_error_message(NULL));
    st = dc_context_register_plugin(ctx, &dct_test_plugin, NULL);
    if (st != DC_OK) fail_msg("registering the test shaders: %s", dc_context_last_error_message(ctx));
    return ctx;
}

static void check_ok(dc_status st, dc_context *ctx, const char *what)
{
    if (st != DC_OK)
        fail_msg("%s: %s: %s", what, dc_status_string(st), dc_context_last_error_message(ctx));
}

dc_volume *dct_homogeneous(dc_context *ctx, const float sigma_s[3], const float sigma_a[3],
                           const float emission[3], float g, const float lower[3],
                           const float upper[3])
{
    dc_volume *vol = NULL;
    check_ok(dc_volume_create(ctx, "homogeneous", &vol), ctx, "homogeneous volume");
    if (sigma_s) check_ok(dc_volume_set_color(vol, "sigma_s", sigma_s), ctx, "sigma_s");
    if (sigma_a) check_ok(dc_volume_set_color(vol, "sigma_a", sigma_a), ctx, "sigma_a");
    if (emission) check_ok(dc_volume_set_color(vol, "emission", emission), ctx, "emission");
    check_ok(dc_volume_set_float(vol, "g", g), ctx, "g");
    if (lower) check_ok(dc_volume_set_vector(vol, "lower", lower), ctx, "lower");
    if (upper) check_ok(dc_volume_set_vector(vol, "upper", upper), ctx, "upper");
    return vol;
}

dc_ray dct_ray(float ox, float oy, float oz, float dx, float dy, float dz, float tmin, float tmax,
               uint64_t seed)
{
    dc_ray r;
    memset(&r, 0, sizeof r);
    r.org[0] = ox, r.org[1] = oy, r.org[2] = oz;
    r.dir[0] = dx, r.dir[1] = dy, r.dir[2] = dz;
    r.tmin = tmin, r.tmax = tmax;
    r.seed = seed;
    return r;
}

/*==== Lights ===============================================================*/

int dct_point_light_sample(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    const dct_point_light *light = (const dct_point_light *)user;
    (void)u;
    double d[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        d[k] = (double)light->position[k] - P[k];
        r2 += d[k] * d[k];
    }
    double r = sqrt(r2);
    for (int k = 0; k < 3; ++k) {
        out->dir[k] = (float)(d[k] / r);
        out->radiance[k] = (float)(light->intensity[k] / r2);
    }
    out->distance = (float)r;
    return 1;
}

int dct_distant_light_sample(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    const dct_distant_light *light = (const dct_distant_light *)user;
    (void)P, (void)u;
    memcpy(out->dir, light->dir, sizeof out->dir);
    out->distance = INFINITY;
    memcpy(out->radiance, light->radiance, sizeof out->radiance);
    return 1;
}

const dct_distant_light dct_light_from_above = {{0.0f, 1.0f, 0.0f}, {1.0f, 1.0f, 1.0f}};

/*==== Random numbers =======================================================*/

uint64_t dct_rng_next(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

double dct_rng_double(uint64_t *state) { return (double)(dct_rng_next(state) >> 11) * 0x1.0p-53; }

float dct_rng_float(uint64_t *state) { return (float)(dct_rng_next(state) >> 40) * 0x1.0p-24f; }

/*==== Statistics ===========================================================*/

void dct_running_add(dct_running *r, double x)
{
    r->n++;
    double d = x - r->mean;
    r->mean += d / (double)r->n;
    r->m2 += d * (x - r->mean);
}

double dct_running_se(const dct_running *r)
{
    if (r->n < 2) return INFINITY;
    return sqrt(r->m2 / (double)(r->n - 1) / (double)r->n);
}

/* Q(a, x) = Gamma(a, x) / Gamma(a): the power series of P for x < a + 1,
 * else the continued fraction of Q (modified Lentz). */
static double gamma_q(double a, double x)
{
    if (x <= 0.0) return 1.0;
    double log_prefix = a * log(x) - x - lgamma(a);
    if (x < a + 1.0) {
        double term = 1.0 / a, sum = term;
        for (int n = 1; n < 10000; ++n) {
            term *= x / (a + n);
            sum += term;
            if (fabs(term) < fabs(sum) * 1e-16) break;
        }
        return 1.0 - sum * exp(log_prefix);
    }
    const double tiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < tiny) d = tiny;
        c = b + an / c;
        if (fabs(c) < tiny) c = tiny;
        d = 1.0 / d;
        double delta = d * c;
        h *= delta;
        if (fabs(delta - 1.0) < 1e-16) break;
    }
    return exp(log_prefix) * h;
}

double dct_chi2_survival(double x, double df) { return gamma_q(0.5 * df, 0.5 * x); }

/*==== Reference geometry ===================================================*/

int dct_ray_box(const double o[3], const double d[3], const double lower[3],
                const double upper[3], double *t0, double *t1)
{
    double lo = 0.0, hi = INFINITY;
    for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
            if (o[k] < lower[k] || o[k] > upper[k]) return 0;
            continue;
        }
        double a = (lower[k] - o[k]) / d[k], b = (upper[k] - o[k]) / d[k];
        if (a > b) {
            double s = a;
            a = b;
            b = s;
        }
        if (a > lo) lo = a;
        if (b < hi) hi = b;
    }
    if (!(lo < hi)) return 0;
    *t0 = lo;
    *t1 = hi;
    return 1;
}

double dct_hg(double g, double cos_theta)
{
    double denom = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (4.0 * DCT_PI * denom * sqrt(denom));
}

void dct_assert_close(double got, double want, double rel, double abs_tol, const char *what,
                      const char *file, int line)
{
    double err = fabs(got - want), tol = rel * fabs(want) + abs_tol;
    if (!(err <= tol)) {
        print_error("%s = %.9g, expected %.9g (error %.3g > tolerance %.3g)\n", what, got, want,
                    err, tol);
        _fail(file, line);
    }
}

void dct_assert_status(dc_status got, dc_status want, const char *what, const char *file, int line)
{
    if (got != want) {
        print_error("%s returned %s, expected %s\n", what, dc_status_string(got),
                    dc_status_string(want));
        _fail(file, line);
    }
}
