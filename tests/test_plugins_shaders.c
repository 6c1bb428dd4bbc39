/*
 * test_plugins_shaders.c - what the plugin shaders compute, through the
 * library as a host uses them.
 *
 *   ramp       optical depth against its closed form: the error obeys the
 *              bound ramp's samples() is built on, vanishes at step
 *              midpoints, falls exactly as 1 / step rate with a shared
 *              jitter, and inside the chord falls as 1 / rate^2
 *   noise      rate r and 2r agree within a stated tolerance (and the
 *              tolerance is tight enough that a too-coarse march fails it);
 *              the march agrees with the unbiased reference estimator; the
 *              step count follows the finest octave; the majorant bounds
 *              every evaluated extinction; the noise primitive keeps its
 *              bound
 *   template   chords of the sphere converge to exp(-density * chord)
 *   homogeneous  the plugin build of the shader gives bit-identical records,
 *              transmittances and estimates to the built-in
 */
#include <dlfcn.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "gradient_noise.h"
#include "test_plugins_util.h"
#include "test_support.h"

/*==== Shared set-up ========================================================*/

static dc_context *plugin_context(void) { return tp_context(NULL, tp_build_path(2, "plugins")); }

static dc_volume *new_volume(dc_context *ctx, const char *shader)
{
    dc_volume *vol = NULL;
    if (dc_volume_create(ctx, shader, &vol) != DC_OK)
        fail_msg("%s: %s", shader, dc_context_last_error_message(ctx));
    return vol;
}

static void set_ok(dc_context *ctx, dc_status st)
{
    if (st != DC_OK) fail_msg("setting a parameter: %s", dc_context_last_error_message(ctx));
}

static void commit_ok(dc_context *ctx)
{
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
}

static void march_ok(const dc_context *ctx, const dc_ray *ray, const dc_march_options *opt, dc_segments *seg)
{
    if (dc_march(ctx, ray, opt, seg) != DC_OK) fail_msg("march: %s", dc_segments_last_error_message(seg));
}

static dc_march_options march_options(float rate, dc_jitter jitter)
{
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.step_rate = rate;
    opt.jitter = jitter;
    opt.rr_threshold = 0.0f;
    return opt;
}

/* Object-to-world: diagonal scale s, then translation t (row-major 4x4). */
static void scale_translate(float m[16], const double s[3], const double t[3])
{
    memset(m, 0, 16 * sizeof m[0]);
    for (int k = 0; k < 3; ++k) {
        m[5 * k] = (float)s[k];
        m[4 * k + 3] = (float)t[k];
    }
    m[15] = 1.0f;
}

/* A ray from a random point on a sphere of radius r around c toward a
 * random point of the box [lo, hi]: every ray crosses the box. */
static dc_ray aimed_ray(uint64_t *rng, const double c[3], double r, const double lo[3],
                        const double hi[3], uint64_t seed)
{
    double o[3], target[3], n = 0.0;
    double z = 2.0 * dct_rng_double(rng) - 1.0, phi = 2.0 * DCT_PI * dct_rng_double(rng);
    double s = sqrt(1.0 - z * z);
    const double dirs[3] = {s * cos(phi), s * sin(phi), z};
    for (int k = 0; k < 3; ++k) {
        o[k] = c[k] + r * dirs[k];
        target[k] = lo[k] + (hi[k] - lo[k]) * (0.1 + 0.8 * dct_rng_double(rng));
        n += (target[k] - o[k]) * (target[k] - o[k]);
    }
    n = sqrt(n);
    return dct_ray((float)o[0], (float)o[1], (float)o[2], (float)((target[0] - o[0]) / n),
                   (float)((target[1] - o[1]) / n), (float)((target[2] - o[2]) / n), 0.0f, 100.0f, seed);
}

/*==== Calling a shader descriptor directly, as a host would ===============*/

#define DIRECT_MAX_PARAMS 32
#define DIRECT_BATCH 256

typedef struct direct_shader {
    const dc_shader_desc *desc;
    float f[DIRECT_MAX_PARAMS][3];
    int32_t i[DIRECT_MAX_PARAMS];
    const char *s[DIRECT_MAX_PARAMS];
    const void *values[DIRECT_MAX_PARAMS];
    void *instance;
} direct_shader;

static char direct_log[1024];

static void direct_host_log(const dc_host *host, dc_log_level level, const char *message)
{
    (void)host;
    (void)level;
    snprintf(direct_log, sizeof direct_log, "%s", message);
}

static const dc_host direct_host = {DC_ABI_HEADER(dc_host), NULL, direct_host_log, NULL, NULL, 0};

/* Every parameter at its default (scalars only). */
static void direct_defaults(direct_shader *d, const dc_shader_desc *desc)
{
    memset(d, 0, sizeof *d);
    d->desc = desc;
    assert_true(desc->param_count <= DIRECT_MAX_PARAMS);
    for (uint32_t k = 0; k < desc->param_count; ++k) {
        const dc_param_desc *p = &desc->params[k];
        assert_int_equal(p->array_length, 0);
        memcpy(d->f[k], p->default_value.f, sizeof d->f[k]);
        d->i[k] = p->default_value.i;
        d->s[k] = p->default_value.s;
        d->values[k] = p->type == DC_PARAM_INT ? (const void *)&d->i[k]
                     : p->type == DC_PARAM_STRING ? (const void *)&d->s[k] : (const void *)d->f[k];
    }
}

static uint32_t direct_index(const direct_shader *d, const char *name)
{
    for (uint32_t k = 0; k < d->desc->param_count; ++k)
        if (strcmp(d->desc->params[k].name, name) == 0) return k;
    fail_msg("shader %s has no parameter %s", d->desc->name, name);
    return 0;
}

static void direct_float(direct_shader *d, const char *name, float v) { d->f[direct_index(d, name)][0] = v; }
static void direct_int(direct_shader *d, const char *name, int v) { d->i[direct_index(d, name)] = v; }
static void direct_string(direct_shader *d, const char *name, const char *v) { d->s[direct_index(d, name)] = v; }

static void direct_init(direct_shader *d)
{
    dc_init_args args = {DC_ABI_HEADER(dc_init_args), &direct_host, d->desc, d->values, "direct",
                         &d->instance};
    if (d->desc->init(&args) != DC_OK) fail_msg("%s init: %s", d->desc->name, direct_log);
}

static void direct_release(direct_shader *d) { d->desc->release(d->instance); }

/* Arrays for one eval() batch, aligned as the ABI promises. */
typedef struct direct_batch {
    float *px, *py, *pz, *t;
    float *ss[3], *sa[3], *le[3], *g;
} direct_batch;

static float *aligned_floats(void)
{
    void *p = NULL;
    assert_int_equal(posix_memalign(&p, DC_BATCH_ALIGN, DIRECT_BATCH * sizeof(float)), 0);
    return (float *)p;
}

static void batch_create(direct_batch *b)
{
    float **all[] = {&b->px, &b->py, &b->pz, &b->t, &b->ss[0], &b->ss[1], &b->ss[2], &b->sa[0],
                     &b->sa[1], &b->sa[2], &b->le[0], &b->le[1], &b->le[2], &b->g};
    for (size_t k = 0; k < sizeof all / sizeof all[0]; ++k) *all[k] = aligned_floats();
}

static void batch_destroy(direct_batch *b)
{
    float *all[] = {b->px, b->py, b->pz, b->t, b->ss[0], b->ss[1], b->ss[2], b->sa[0],
                    b->sa[1], b->sa[2], b->le[0], b->le[1], b->le[2], b->g};
    for (size_t k = 0; k < sizeof all / sizeof all[0]; ++k) free(all[k]);
}

/* Evaluate the shader at n points org + t[i] dir (object space). */
static void batch_eval(const direct_shader *d, direct_batch *b, const float org[3], const float dir[3],
                       uint32_t n)
{
    for (uint32_t i = 0; i < n; ++i) {
        b->px[i] = org[0] + b->t[i] * dir[0];
        b->py[i] = org[1] + b->t[i] * dir[1];
        b->pz[i] = org[2] + b->t[i] * dir[2];
    }
    for (int c = 0; c < 3; ++c) {
        memset(b->ss[c], 0, n * sizeof(float));
        memset(b->sa[c], 0, n * sizeof(float));
        memset(b->le[c], 0, n * sizeof(float));
    }
    memset(b->g, 0, n * sizeof(float));
    dc_eval_args args = {DC_ABI_HEADER(dc_eval_args), d->instance, n, b->px, b->py, b->pz, b->t, dir,
                         0.0f, {{b->ss[0], b->ss[1], b->ss[2]}, {b->sa[0], b->sa[1], b->sa[2]},
                                {b->le[0], b->le[1], b->le[2]}, b->g}, 0};
    d->desc->eval(&args);
}

/*==== ramp =================================================================*/

/* The ramp used below: density 0.2 + 1.6 s along y of an object box, in a
 * world placed by a scale and translation. */
static const double ramp_lower[3] = {-1.0, -0.5, -2.0}, ramp_upper[3] = {1.5, 1.0, 0.5};
static const double ramp_scale[3] = {2.0, 0.5, 1.5}, ramp_shift[3] = {0.3, -0.2, 1.0};
static const double ramp_offset = 0.2, ramp_slope = 1.6;
static const float ramp_scattering[3] = {1.0f, 0.5f, 0.25f}, ramp_absorption[3] = {0.2f, 0.3f, 0.1f};

static dc_context *ramp_scene(void)
{
    dc_context *ctx = plugin_context();
    dc_volume *vol = new_volume(ctx, "ramp");
    const float lo[3] = {(float)ramp_lower[0], (float)ramp_lower[1], (float)ramp_lower[2]};
    const float hi[3] = {(float)ramp_upper[0], (float)ramp_upper[1], (float)ramp_upper[2]};
    set_ok(ctx, dc_volume_set_vector(vol, "lower", lo));
    set_ok(ctx, dc_volume_set_vector(vol, "upper", hi));
    set_ok(ctx, dc_volume_set_int(vol, "axis", 1));
    set_ok(ctx, dc_volume_set_float(vol, "offset", (float)ramp_offset));
    set_ok(ctx, dc_volume_set_float(vol, "slope", (float)ramp_slope));
    set_ok(ctx, dc_volume_set_color(vol, "scattering", ramp_scattering));
    set_ok(ctx, dc_volume_set_color(vol, "absorption", ramp_absorption));
    float m[16];
    scale_translate(m, ramp_scale, ramp_shift);
    set_ok(ctx, dc_volume_set_transform(vol, m));
    commit_ok(ctx);
    return ctx;
}

/* The closed form, in double precision from the scene's numbers: where the
 * ray is inside the box and the extinction at both ends. */
typedef struct ramp_chord {
    double t0, t1;
    double sigma0[3], sigma1[3]; /* sigma_t at t0 and t1 */
    double tau[3];               /* (t1 - t0) (sigma0 + sigma1) / 2 */
} ramp_chord;

static double ramp_rho(const double o[3], const double d[3], double t)
{
    const double y = o[1] + t * d[1];
    return ramp_offset + ramp_slope * (y - ramp_lower[1]) / (ramp_upper[1] - ramp_lower[1]);
}

static int ramp_closed_form(const dc_ray *ray, ramp_chord *c)
{
    double o[3], d[3];
    for (int k = 0; k < 3; ++k) {
        o[k] = ((double)ray->org[k] - ramp_shift[k]) / ramp_scale[k];
        d[k] = (double)ray->dir[k] / ramp_scale[k]; /* ray->dir is unit length */
    }
    if (!dct_ray_box(o, d, ramp_lower, ramp_upper, &c->t0, &c->t1)) return 0;
    const double rho0 = ramp_rho(o, d, c->t0), rho1 = ramp_rho(o, d, c->t1);
    for (int k = 0; k < 3; ++k) {
        const double st = (double)ramp_scattering[k] + (double)ramp_absorption[k];
        c->sigma0[k] = rho0 * st;
        c->sigma1[k] = rho1 * st;
        c->tau[k] = (c->t1 - c->t0) * 0.5 * (c->sigma0[k] + c->sigma1[k]);
    }
    return 1;
}

/* Error of the marched optical depth to tmax, per channel. */
static void ramp_tau_error(const dc_context *ctx, dc_segments *seg, const dc_ray *ray, float rate,
                           dc_jitter jitter, const ramp_chord *c, double err[3], uint32_t *steps)
{
    dc_march_options opt = march_options(rate, jitter);
    march_ok(ctx, ray, &opt, seg);
    float tau[3];
    dc_segments_optical_depth(seg, ray->tmax, tau);
    for (int k = 0; k < 3; ++k) err[k] = (double)tau[k] - c->tau[k];
    dc_stats stats;
    dc_segments_stats(seg, &stats);
    *steps = (uint32_t)stats.steps;
    dc_segments_reset_stats(seg);
}

/* With one jitter offset u shared by every step, each step of length h
 * misses k h^2 (u - 1/2) of optical depth (k the slope of sigma_t along
 * t), so the whole chord of N steps misses (u - 1/2) (sigma1 - sigma0) L / N:
 * first order in the step, exactly. error * N must therefore be the same at
 * every step rate, for any u, and at rate 1 the error must respect the
 * bound samples() is built on: |sigma1 - sigma0| L / (2 N) <= 0.01 (ramp.c,
 * RAMP_TAU_TOLERANCE). */
static void test_ramp_converges_as_one_over_rate(void **state)
{
    (void)state;
    dc_context *ctx = ramp_scene();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    uint64_t rng = 7;
    const double c[3] = {0.3, -0.2, 1.0};
    const double wlo[3] = {-1.7, -0.45, -2.0}, whi[3] = {3.3, 0.3, 1.75}; /* the world box */
    int checked = 0;
    for (int r = 0; r < 48; ++r) {
        dc_ray ray = aimed_ray(&rng, c, 8.0, wlo, whi, 1000 + (uint64_t)r);
        ramp_chord chord;
        assert_true(ramp_closed_form(&ray, &chord));
        double e1[3];
        uint32_t n1;
        ramp_tau_error(ctx, seg, &ray, 1.0f, DC_JITTER_PER_RAY, &chord, e1, &n1);
        const double L = chord.t1 - chord.t0;
        for (int k = 0; k < 3; ++k) {
            const double bound = fabs(chord.sigma1[k] - chord.sigma0[k]) * L / (2.0 * n1);
            if (!(fabs(e1[k]) <= bound + 1e-5))
                fail_msg("ray %d channel %d: error %g above the bound %g (%u steps)", r, k, e1[k],
                         bound, (unsigned)n1);
            if (!(fabs(e1[k]) <= 0.01 + 1e-5))
                fail_msg("ray %d: rate-1 error %g exceeds the 0.01 samples() aims for", r, e1[k]);
        }
        for (float rate = 2.0f; rate <= 16.0f; rate *= 2.0f) {
            double e[3];
            uint32_t n;
            ramp_tau_error(ctx, seg, &ray, rate, DC_JITTER_PER_RAY, &chord, e, &n);
            /* The host places ceil(samples * rate) steps, give or take the
             * rounding of the interval ends. */
            assert_true(fabs((double)n - rate * n1) <= 1.0);
            for (int k = 0; k < 3; ++k) DCT_ASSERT_CLOSE(e[k] * n, e1[k] * n1, 0.01, 2e-5 * n);
        }
        /* Transmittance to tmax at rate 16, against exp(-tau): within the
         * bound scaled by 1/16. */
        double e16[3];
        uint32_t n16;
        ramp_tau_error(ctx, seg, &ray, 16.0f, DC_JITTER_PER_RAY, &chord, e16, &n16);
        float T[3];
        dc_segments_transmittance(seg, ray.tmax, T);
        for (int k = 0; k < 3; ++k) DCT_ASSERT_CLOSE(T[k], exp(-chord.tau[k]), 0.01 / 16.0 + 1e-5, 0.0);
        checked++;
    }
    assert_int_equal(checked, 48);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* At step midpoints the rule is exact for a linear extinction; with
 * independent jitter per step the errors are bounded by the same
 * |sigma1 - sigma0| L / (2 N) and shrink as the rate grows. The shadow march
 * (dc_transmittance, no roulette) sees the same closed form. */
static void test_ramp_midpoint_exact_per_step_bounded(void **state)
{
    (void)state;
    dc_context *ctx = ramp_scene();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    uint64_t rng = 11;
    const double c[3] = {0.3, -0.2, 1.0};
    const double wlo[3] = {-1.7, -0.45, -2.0}, whi[3] = {3.3, 0.3, 1.75};
    double rms1 = 0.0, rms8 = 0.0;
    for (int r = 0; r < 48; ++r) {
        dc_ray ray = aimed_ray(&rng, c, 8.0, wlo, whi, 5000 + (uint64_t)r);
        ramp_chord chord;
        assert_true(ramp_closed_form(&ray, &chord));
        double e[3];
        uint32_t n;
        ramp_tau_error(ctx, seg, &ray, 1.0f, DC_JITTER_MIDPOINT, &chord, e, &n);
        for (int k = 0; k < 3; ++k) DCT_ASSERT_CLOSE(e[k] + chord.tau[k], chord.tau[k], 2e-6, 2e-6);
        ramp_tau_error(ctx, seg, &ray, 1.0f, DC_JITTER_PER_STEP, &chord, e, &n);
        const double L = chord.t1 - chord.t0;
        for (int k = 0; k < 3; ++k)
            assert_true(fabs(e[k]) <= fabs(chord.sigma1[k] - chord.sigma0[k]) * L / (2.0 * n) + 1e-5);
        rms1 += e[0] * e[0];
        ramp_tau_error(ctx, seg, &ray, 8.0f, DC_JITTER_PER_STEP, &chord, e, &n);
        rms8 += e[0] * e[0];

        dc_march_options opt = march_options(1.0f, DC_JITTER_MIDPOINT);
        float T[3];
        assert_int_equal(dc_transmittance(ctx, &ray, &opt, seg, T), DC_OK);
        for (int k = 0; k < 3; ++k) DCT_ASSERT_CLOSE(T[k], exp(-chord.tau[k]), 2e-6, 0.0);
    }
    /* Per-step errors are independent with zero mean: their sum grows as
     * sqrt(N) while each shrinks as h^2, so the RMS falls as rate^-1.5
     * (a factor 22.6 from rate 1 to 8); demand at least 8. */
    assert_true(sqrt(rms8) * 8.0 <= sqrt(rms1));
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* A ray across the axis sees one density: one step, and it is exact. */
static void test_ramp_constant_along_ray_needs_one_step(void **state)
{
    (void)state;
    dc_context *ctx = ramp_scene();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    /* World y = 0.1 is object y = 0.6: along world x. */
    dc_ray ray = dct_ray(-10.0f, 0.1f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 100.0f, 3);
    ramp_chord chord;
    assert_true(ramp_closed_form(&ray, &chord));
    dc_march_options opt = march_options(1.0f, DC_JITTER_PER_STEP);
    march_ok(ctx, &ray, &opt, seg);
    assert_int_equal(dc_segments_count(seg), 1);
    float tau[3];
    dc_segments_optical_depth(seg, ray.tmax, tau);
    for (int k = 0; k < 3; ++k) DCT_ASSERT_CLOSE(tau[k], chord.tau[k], 2e-6, 0.0);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* Inside the chord. With midpoints every step's own optical depth is exact,
 * so the error at an interior t is only that of the step holding it: for
 * a step of length h entered at t0, k x (x - h) / 2 at x = t - t0, at most
 * |k| h^2 / 8 = |sigma1 - sigma0| L / (8 N^2). Second order: four times the
 * steps, a sixteenth of the error. (The ramp's emission is rho times a
 * colour, proportional to its extinction, so the emitted radiance depends
 * on the total optical depth alone and is exact with midpoints too.) */
static void test_ramp_interior_second_order(void **state)
{
    (void)state;
    dc_context *ctx = ramp_scene();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    uint64_t rng = 19;
    const double c[3] = {0.3, -0.2, 1.0};
    const double wlo[3] = {-1.7, -0.45, -2.0}, whi[3] = {3.3, 0.3, 1.75};
    const float rates[2] = {1.0f / 8.0f, 0.5f};
    int measured = 0;
    for (int r = 0; r < 24; ++r) {
        dc_ray ray = aimed_ray(&rng, c, 8.0, wlo, whi, 9000 + (uint64_t)r);
        ramp_chord chord;
        assert_true(ramp_closed_form(&ray, &chord));
        const double L = chord.t1 - chord.t0;
        const double k = (chord.sigma1[0] - chord.sigma0[0]) / L;
        double worst[2];
        uint32_t steps[2];
        for (int pass = 0; pass < 2; ++pass) {
            dc_march_options opt = march_options(rates[pass], DC_JITTER_MIDPOINT);
            dc_segments_reset_stats(seg);
            march_ok(ctx, &ray, &opt, seg);
            dc_stats stats;
            dc_segments_stats(seg, &stats);
            steps[pass] = (uint32_t)stats.steps;
            worst[pass] = 0.0;
            for (int i = 0; i < 97; ++i) {
                const double t = chord.t0 + L * (i + 0.5) / 97.0, x = t - chord.t0;
                const double exact = x * (chord.sigma0[0] + 0.5 * k * x);
                float tau[3];
                dc_segments_optical_depth(seg, (float)t, tau);
                worst[pass] = fmax(worst[pass], fabs((double)tau[0] - exact));
            }
            const double bound = fabs(k) * L * L / (8.0 * steps[pass] * steps[pass]);
            if (!(worst[pass] <= bound + 3e-6 * (1.0 + chord.tau[0])))
                fail_msg("ray %d, %u steps: interior error %g above %g", r, (unsigned)steps[pass],
                         worst[pass], bound);
        }
        if (steps[0] >= 2 && worst[0] > 1e-4) {
            /* 4x the steps (up to rounding of the count): at least 10x better. */
            assert_true(worst[1] * 10.0 <= worst[0]);
            measured++;
        }
    }
    assert_true(measured >= 12);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* The majorant bounds sigma_s + sigma_a at every point of its interval. */
static void check_majorant(const direct_shader *d, uint64_t seed, int rays)
{
    direct_batch b;
    batch_create(&b);
    uint64_t rng = seed;
    float lower[3], upper[3];
    dc_bounds_args ba = {DC_ABI_HEADER(dc_bounds_args), d->instance, lower, upper};
    assert_int_equal(d->desc->bounds(&ba), DC_OK);
    double tightest = INFINITY;
    for (int r = 0; r < rays; ++r) {
        /* A random chord through the bounds, then a random part of it. */
        double o[3], dir[3], n = 0.0;
        for (int k = 0; k < 3; ++k) {
            const double ext = upper[k] - lower[k];
            o[k] = lower[k] - ext + 3.0 * ext * dct_rng_double(&rng);
            dir[k] = lower[k] + ext * dct_rng_double(&rng) - o[k];
            n += dir[k] * dir[k];
        }
        n = sqrt(n);
        double t0, t1;
        const double lo[3] = {lower[0], lower[1], lower[2]}, hi[3] = {upper[0], upper[1], upper[2]};
        for (int k = 0; k < 3; ++k) dir[k] /= n;
        if (!dct_ray_box(o, dir, lo, hi, &t0, &t1)) continue;
        const double a = t0 + (t1 - t0) * dct_rng_double(&rng) * 0.5;
        const double e = a + (t1 - a) * (0.2 + 0.8 * dct_rng_double(&rng));
        const float org[3] = {(float)o[0], (float)o[1], (float)o[2]};
        const float dv[3] = {(float)dir[0], (float)dir[1], (float)dir[2]};
        dc_interval_args ia = {DC_ABI_HEADER(dc_interval_args), d->instance, org, dv, (float)a, (float)e, 0};
        float majorant = -1.0f;
        assert_int_equal(d->desc->majorant(&ia, &majorant), DC_OK);
        for (uint32_t i = 0; i < DIRECT_BATCH; ++i)
            b.t[i] = (float)(a + (e - a) * (i + 0.5) / DIRECT_BATCH);
        batch_eval(d, &b, org, dv, DIRECT_BATCH);
        float highest = 0.0f;
        for (uint32_t i = 0; i < DIRECT_BATCH; ++i)
            for (int c = 0; c < 3; ++c) {
                const float st = b.ss[c][i] + b.sa[c][i];
                if (st > majorant)
                    fail_msg("%s: sigma_t %.9g at t = %g above the majorant %.9g of [%g, %g]",
                             d->desc->name, (double)st, (double)b.t[i], (double)majorant, a, e);
                if (st > highest) highest = st;
            }
        if (highest > 0.0f && majorant / highest < tightest) tightest = majorant / highest;
    }
    /* Not absurdly loose either: on some interval it is within 2x of the
     * largest value found. */
    assert_true(tightest < 2.0);
    batch_destroy(&b);
}

static void test_ramp_majorant_bounds_extinction(void **state)
{
    (void)state;
    dc_context *ctx = plugin_context();
    new_volume(ctx, "ramp"); /* loads the plugin */
    direct_shader d;
    direct_defaults(&d, dc_context_find_shader(ctx, "ramp"));
    direct_float(&d, "offset", 0.3f);
    direct_float(&d, "slope", 2.5f);
    direct_int(&d, "axis", 2);
    direct_init(&d);
    check_majorant(&d, 23, 400);
    direct_release(&d);
    dc_context_destroy(ctx);
}

/*==== noise ================================================================*/

static const float noise_emission[3] = {0.5f, 0.3f, 0.1f};
static const double noise_scale[3] = {1.5, 1.5, 1.5}, noise_shift[3] = {0.5, 0.0, 0.0};

static dc_context *noise_scene(int octaves)
{
    dc_context *ctx = plugin_context();
    dc_volume *vol = new_volume(ctx, "noise");
    set_ok(ctx, dc_volume_set_int(vol, "octaves", octaves));
    set_ok(ctx, dc_volume_set_color(vol, "emission", noise_emission));
    set_ok(ctx, dc_volume_set_int(vol, "seed", 17));
    float m[16];
    scale_translate(m, noise_scale, noise_shift);
    set_ok(ctx, dc_volume_set_transform(vol, m));
    commit_ok(ctx);
    return ctx;
}

/* A 16 x 16 grid of parallel rays along z through the world sphere
 * (radius 1.5 around (0.5, 0, 0)), covering 90% of its width. */
#define NOISE_GRID 16
static dc_ray noise_grid_ray(int i, int j)
{
    const float x = 0.5f + 1.35f * (2.0f * ((float)i + 0.5f) / NOISE_GRID - 1.0f);
    const float y = 1.35f * (2.0f * ((float)j + 0.5f) / NOISE_GRID - 1.0f);
    return dct_ray(x, y, -5.0f, 0.0f, 0.0f, 1.0f, 0.0f, 10.0f, (uint64_t)(i * NOISE_GRID + j + 1));
}

/* What a grid pass measures, per ray. */
typedef struct noise_pass {
    float T[NOISE_GRID * NOISE_GRID][3];
    float emission[NOISE_GRID * NOISE_GRID][3];
    float scatter[NOISE_GRID * NOISE_GRID];
} noise_pass;

static void noise_grid(const dc_context *ctx, dc_segments *seg, float rate, dc_jitter jitter, noise_pass *p)
{
    dc_march_options opt = march_options(rate, jitter);
    for (int i = 0; i < NOISE_GRID; ++i)
        for (int j = 0; j < NOISE_GRID; ++j) {
            const int r = i * NOISE_GRID + j;
            dc_ray ray = noise_grid_ray(i, j);
            march_ok(ctx, &ray, &opt, seg);
            dc_segments_transmittance(seg, ray.tmax, p->T[r]);
            dc_segments_emission(seg, p->emission[r]);
            p->scatter[r] = dc_segments_scatter_probability(seg);
        }
}

/* The largest differences between two passes: transmittance (absolute),
 * emission (relative to the largest emission of the grid) and scattering
 * probability (absolute). */
typedef struct noise_difference {
    double T, emission, scatter;
} noise_difference;

static noise_difference noise_compare(const noise_pass *a, const noise_pass *b)
{
    noise_difference d = {0.0, 0.0, 0.0};
    double peak = 0.0;
    for (int r = 0; r < NOISE_GRID * NOISE_GRID; ++r)
        for (int k = 0; k < 3; ++k) peak = fmax(peak, a->emission[r][k]);
    for (int r = 0; r < NOISE_GRID * NOISE_GRID; ++r) {
        for (int k = 0; k < 3; ++k) {
            d.T = fmax(d.T, fabs((double)a->T[r][k] - b->T[r][k]));
            d.emission = fmax(d.emission, fabs((double)a->emission[r][k] - b->emission[r][k]) / peak);
        }
        d.scatter = fmax(d.scatter, fabs((double)a->scatter[r] - b->scatter[r]));
    }
    return d;
}

/* Tolerance of the r-versus-2r comparison: 0.005 for every quantity, i.e.
 * transmittance within half a percentage point on every ray of the grid,
 * emission within 0.5% of the brightest ray, scattering probability within
 * 0.005. That is 1.3 codes of an 8-bit display (1/255 = 0.0039) on the worst
 * ray: a change no one would see. samples() asks for 4 steps per finest
 * wavelength; at that rate the default per-step jitter leaves about 0.001
 * between r and 2r (its noise, the bias is far smaller: midpoints agree to
 * 1e-6), so the tolerance has a margin of 5. It is also tight enough to
 * catch a shader asking for too few steps: at half a sample per finest
 * wavelength (rate 1/8 against 1/4) the difference is 0.02 and the check
 * below must fail. */
#define NOISE_RATE_TOLERANCE 0.005

static void test_noise_same_at_double_rate(void **state)
{
    (void)state;
    dc_context *ctx = noise_scene(5);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    noise_pass *p1 = malloc(sizeof *p1), *p2 = malloc(sizeof *p2);
    assert_non_null(p1);
    assert_non_null(p2);

    const dc_jitter jitters[3] = {DC_JITTER_PER_STEP, DC_JITTER_PER_RAY, DC_JITTER_MIDPOINT};
    const char *names[3] = {"per-step jitter", "per-ray jitter", "midpoint"};
    for (int j = 0; j < 3; ++j) {
        noise_grid(ctx, seg, 1.0f, jitters[j], p1);
        noise_grid(ctx, seg, 2.0f, jitters[j], p2);
        noise_difference d = noise_compare(p1, p2);
        print_message("noise rate 1 vs 2 (%s): max |dT| %.3g, max emission diff %.3g, max "
                      "scatter diff %.3g\n", names[j], d.T, d.emission, d.scatter);
        assert_true(d.T < NOISE_RATE_TOLERANCE);
        assert_true(d.emission < NOISE_RATE_TOLERANCE);
        assert_true(d.scatter < NOISE_RATE_TOLERANCE);
    }

    noise_grid(ctx, seg, 0.125f, DC_JITTER_PER_STEP, p1);
    noise_grid(ctx, seg, 0.25f, DC_JITTER_PER_STEP, p2);
    noise_difference coarse = noise_compare(p1, p2);
    print_message("noise rate 1/8 vs 1/4 (per-step jitter): max |dT| %.3g, max emission diff %.3g\n",
                  coarse.T, coarse.emission);
    assert_true(coarse.T > NOISE_RATE_TOLERANCE && coarse.emission > NOISE_RATE_TOLERANCE);
    free(p1);
    free(p2);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* Single-scattered radiance over the grid, from a point light, with many
 * stratified light samples per ray so that Monte Carlo noise stays far
 * below the tolerance: the grid mean at rate 1 and 2 agrees within 0.5%. */
static void test_noise_estimate_same_at_double_rate(void **state)
{
    (void)state;
    dc_context *ctx = noise_scene(5);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dct_point_light light = {{3.0f, 4.0f, -2.0f}, {30.0f, 30.0f, 30.0f}};
    double mean[2][3] = {{0, 0, 0}, {0, 0, 0}};
    for (int pass = 0; pass < 2; ++pass) {
        dc_estimate_options opt;
        dc_estimate_options_init(&opt);
        opt.march.step_rate = pass == 0 ? 1.0f : 2.0f;
        opt.shadow.step_rate = opt.march.step_rate;
        opt.light_samples = 64;
        opt.light = dct_point_light_sample;
        opt.light_user = &light;
        for (int i = 0; i < NOISE_GRID; ++i)
            for (int j = 0; j < NOISE_GRID; ++j) {
                dc_ray ray = noise_grid_ray(i, j);
                dc_estimate_result res;
                if (dc_estimate(ctx, &ray, &opt, seg, &res) != DC_OK)
                    fail_msg("estimate: %s", dc_segments_last_error_message(seg));
                for (int k = 0; k < 3; ++k) mean[pass][k] += res.radiance[k] / (NOISE_GRID * NOISE_GRID);
            }
    }
    print_message("noise estimate grid mean (red): rate 1 %.6g, rate 2 %.6g\n", mean[0][0], mean[1][0]);
    for (int k = 0; k < 3; ++k) {
        assert_true(mean[0][k] > 0.0);
        DCT_ASSERT_CLOSE(mean[1][k], mean[0][k], NOISE_RATE_TOLERANCE, 0.0);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* Against ground truth: the unbiased reference estimator (ratio tracking at
 * the shader's majorant, no steps at all) averaged over many seeds agrees
 * with the rate-1 march on transmittance and emission, within the
 * tolerance plus four standard errors. */
static void test_noise_march_matches_unbiased_reference(void **state)
{
    (void)state;
    dc_context *ctx = noise_scene(5);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_estimate_options ref;
    dc_estimate_options_init(&ref);
    ref.estimator = DC_ESTIMATOR_REFERENCE;
    dc_march_options opt = march_options(1.0f, DC_JITTER_MIDPOINT);
    const int samples = 400;
    for (int i = 2; i < NOISE_GRID; i += 4)
        for (int j = 2; j < NOISE_GRID; j += 4) {
            dc_ray ray = noise_grid_ray(i, j);
            march_ok(ctx, &ray, &opt, seg);
            float T[3], le[3];
            dc_segments_transmittance(seg, ray.tmax, T);
            dc_segments_emission(seg, le);
            dct_running rt, re;
            memset(&rt, 0, sizeof rt);
            memset(&re, 0, sizeof re);
            for (int s = 0; s < samples; ++s) {
                ray.seed = 0x5eed0000u + (uint64_t)(s * 977 + i * 31 + j);
                dc_estimate_result res;
                if (dc_estimate(ctx, &ray, &ref, seg, &res) != DC_OK)
                    fail_msg("reference: %s", dc_segments_last_error_message(seg));
                dct_running_add(&rt, res.transmittance[0]);
                dct_running_add(&re, res.radiance[0]);
            }
            DCT_ASSERT_CLOSE(T[0], rt.mean, 0.0, NOISE_RATE_TOLERANCE + 4.0 * dct_running_se(&rt));
            DCT_ASSERT_CLOSE(le[0], re.mean, NOISE_RATE_TOLERANCE, 4.0 * dct_running_se(&re));
        }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* samples() follows the finest octave: 4 steps per wavelength
 * 1 / (frequency lacunarity^(octaves-1)) of object-space path. Through the
 * centre the path is the sphere's diameter, 2 object units, so 1 octave at
 * frequency 2 takes 4 * 2 * 2 = 16 steps and 5 octaves 16 * 2^4 = 256. */
static void test_noise_steps_follow_finest_octave(void **state)
{
    (void)state;
    const int octaves[2] = {1, 5};
    const uint64_t want[2] = {16, 256};
    for (int k = 0; k < 2; ++k) {
        dc_context *ctx = noise_scene(octaves[k]);
        dc_segments *seg = NULL;
        assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
        /* Along world z through the centre (0.5, 0, 0): world length 3. */
        dc_ray ray = dct_ray(0.5f, 0.0f, -5.0f, 0.0f, 0.0f, 1.0f, 0.0f, 10.0f, 1);
        dc_march_options opt = march_options(1.0f, DC_JITTER_MIDPOINT);
        march_ok(ctx, &ray, &opt, seg);
        dc_stats stats;
        dc_segments_stats(seg, &stats);
        assert_int_equal(stats.steps, want[k]);
        opt.step_rate = 3.0f;
        dc_segments_reset_stats(seg);
        march_ok(ctx, &ray, &opt, seg);
        dc_segments_stats(seg, &stats);
        assert_int_equal(stats.steps, 3 * want[k]);
        dc_segments_destroy(seg);
        dc_context_destroy(ctx);
    }
}

static void test_noise_majorant_bounds_extinction(void **state)
{
    (void)state;
    dc_context *ctx = plugin_context();
    new_volume(ctx, "noise");
    const dc_shader_desc *desc = dc_context_find_shader(ctx, "noise");
    direct_shader d;
    /* Defaults; then a dense, fully covered cloud with a hard edge, where the
     * clamp at 1 is reached; then a box. */
    direct_defaults(&d, desc);
    direct_init(&d);
    check_majorant(&d, 29, 300);
    direct_release(&d);

    direct_defaults(&d, desc);
    direct_float(&d, "coverage", 1.0f);
    direct_float(&d, "density", 25.0f);
    direct_float(&d, "falloff", 0.0f);
    direct_int(&d, "octaves", 8);
    direct_init(&d);
    check_majorant(&d, 31, 300);
    direct_release(&d);

    direct_defaults(&d, desc);
    direct_string(&d, "shape", "box");
    direct_float(&d, "coverage", 0.8f);
    direct_init(&d);
    check_majorant(&d, 37, 300);
    direct_release(&d);
    dc_context_destroy(ctx);
}

/* The primitive: bounded by GRADIENT_NOISE_BOUND (proved in
 * gradient_noise.c) yet not degenerate, zero on the lattice, continuous
 * across cell faces, and a different field per seed. */
static void test_gradient_noise_properties(void **state)
{
    (void)state;
    uint64_t rng = 41;
    double highest = 0.0, sum = 0.0, sum2 = 0.0, cross = 0.0, other2 = 0.0;
    const int n = 400000;
    for (int i = 0; i < n; ++i) {
        const float x = (float)(dct_rng_double(&rng) * 200.0 - 100.0);
        const float y = (float)(dct_rng_double(&rng) * 200.0 - 100.0);
        const float z = (float)(dct_rng_double(&rng) * 200.0 - 100.0);
        const double v = gradient_noise(x, y, z, 5), w = gradient_noise(x, y, z, 6);
        if (!(fabs(v) <= GRADIENT_NOISE_BOUND)) fail_msg("|noise(%g, %g, %g)| = %g", x, y, z, v);
        highest = fmax(highest, fabs(v));
        sum += v;
        sum2 += v * v;
        cross += v * w;
        other2 += w * w;
    }
    const double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    print_message("gradient noise: max |n| %.4g, mean %.3g, sd %.3g, seed correlation %.3g\n",
                  highest, mean, sd, cross / sqrt(sum2 * other2));
    assert_true(highest > 0.7);
    assert_true(fabs(mean) < 0.01);
    assert_true(sd > 0.1);
    assert_true(fabs(cross / sqrt(sum2 * other2)) < 0.02);

    for (int ix = -3; ix <= 3; ++ix)
        for (int iy = -3; iy <= 3; ++iy)
            assert_true(gradient_noise((float)ix, (float)iy, 2.0f, 9) == 0.0f);
    for (int i = 0; i < 1000; ++i) {
        const float y = (float)dct_rng_double(&rng) * 10.0f, z = (float)dct_rng_double(&rng) * 10.0f;
        const float a = gradient_noise(3.0f - 1e-4f, y, z, 1), b = gradient_noise(3.0f + 1e-4f, y, z, 1);
        assert_true(fabsf(a - b) < 1e-3f); /* the slope is at most 3 per unit */
    }

    fbm_settings s = {5, 2.0f, 2.0f, 0.5f, 3};
    DCT_ASSERT_CLOSE(fbm_finest_wavelength(&s), 1.0 / 32.0, 1e-6, 0.0);
    for (int i = 0; i < 20000; ++i) {
        const float v = fbm(&s, (float)dct_rng_double(&rng) * 9.0f, (float)dct_rng_double(&rng) * 9.0f,
                            (float)dct_rng_double(&rng) * 9.0f);
        assert_true(fabsf(v) <= GRADIENT_NOISE_BOUND);
    }
}

/*==== template =============================================================*/

/* Chords of the template sphere (radius 1, density 1.5) at impact parameter
 * b: exact optical depth 1.5 * 2 sqrt(1 - b^2). A step straddling the
 * surface is off by at most density * step, two of them per chord. */
static void test_template_sphere_chords_converge(void **state)
{
    (void)state;
    dc_context *ctx = plugin_context();
    dc_volume *vol = new_volume(ctx, "template");
    set_ok(ctx, dc_volume_set_float(vol, "density", 1.5f));
    commit_ok(ctx);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    const float impact[4] = {0.0f, 0.35f, 0.7f, 0.93f};
    for (int k = 0; k < 4; ++k) {
        dc_ray ray = dct_ray(-4.0f, impact[k], 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 8.0f, 5);
        const double exact = 1.5 * 2.0 * sqrt(1.0 - (double)impact[k] * impact[k]);
        for (float rate = 1.0f; rate <= 64.0f; rate *= 4.0f) {
            dc_march_options opt = march_options(rate, DC_JITTER_PER_STEP);
            march_ok(ctx, &ray, &opt, seg);
            float tau[3];
            dc_segments_optical_depth(seg, ray.tmax, tau);
            const double step = 2.0 / (32.0 * rate); /* the bounds box is 2 wide */
            const double err = fabs((double)tau[0] - exact);
            if (!(err <= 2.0 * 1.5 * step + 1e-5))
                fail_msg("b = %g rate %g: error %g above %g", (double)impact[k], (double)rate, err,
                         2.0 * 1.5 * step);
        }
        /* 16 steps per radius of the chord at rate 1: its spans() (ABI
         * 1.1) leave the box's corners outside the sphere unstepped. */
        dc_march_options opt = march_options(1.0f, DC_JITTER_PER_STEP);
        dc_segments_reset_stats(seg);
        march_ok(ctx, &ray, &opt, seg);
        dc_stats stats;
        dc_segments_stats(seg, &stats);
        assert_int_equal(stats.steps, (uint64_t)ceil(16.0 * 2.0 * sqrt(1.0 - (double)impact[k] * impact[k]) - 1e-4));
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/*==== homogeneous: plugin build versus built-in ============================*/

/* The built-in is registered as "homogeneous", so the plugin's descriptor
 * (its own copy of the code, in build/plugins/homogeneous.so) is opened
 * here directly and registered under another name. Everything is then
 * marched, sampled and estimated through the library in two contexts that
 * differ only in which build of the shader they use. */
static void *homogeneous_so;
static dc_shader_desc homogeneous_renamed;
static const dc_shader_desc *const homogeneous_renamed_list[] = {&homogeneous_renamed};
static const dc_plugin_desc homogeneous_renamed_plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "homogeneous_plugin", "test", homogeneous_renamed_list, 1};

static const dc_shader_desc *open_homogeneous_plugin(void)
{
    homogeneous_so = dlopen(tp_plugin("homogeneous"), RTLD_NOW | RTLD_LOCAL);
    if (!homogeneous_so) fail_msg("dlopen: %s", dlerror());
    void *sym = dlsym(homogeneous_so, DC_PLUGIN_ENTRY_SYMBOL);
    assert_non_null(sym);
    dc_plugin_entry_fn entry;
    memcpy(&entry, &sym, sizeof entry);
    const dc_plugin_desc *desc = NULL;
    assert_int_equal(entry(&direct_host, &desc), DC_OK);
    assert_int_equal(desc->shader_count, 1);
    return desc->shaders[0];
}

static void homogeneous_volume(dc_context *ctx, const char *shader)
{
    dc_volume *vol = new_volume(ctx, shader);
    const float ss[3] = {0.7f, 0.4f, 0.2f}, sa[3] = {0.1f, 0.2f, 0.3f}, le[3] = {0.05f, 0.1f, 0.2f};
    const float lo[3] = {-1.0f, -0.5f, -0.75f}, hi[3] = {1.25f, 0.5f, 0.75f};
    set_ok(ctx, dc_volume_set_color(vol, "sigma_s", ss));
    set_ok(ctx, dc_volume_set_color(vol, "sigma_a", sa));
    set_ok(ctx, dc_volume_set_color(vol, "emission", le));
    set_ok(ctx, dc_volume_set_float(vol, "g", 0.3f));
    set_ok(ctx, dc_volume_set_vector(vol, "lower", lo));
    set_ok(ctx, dc_volume_set_vector(vol, "upper", hi));
    float m[16];
    const double s[3] = {1.5, 2.0, 1.0}, t[3] = {0.2, -0.1, 0.3};
    scale_translate(m, s, t);
    set_ok(ctx, dc_volume_set_transform(vol, m));
    commit_ok(ctx);
}

#define ASSERT_SAME_BITS(a, b) assert_memory_equal(&(a), &(b), sizeof(a))

static void test_homogeneous_plugin_bit_identical(void **state)
{
    (void)state;
    dc_context *builtin_ctx = tp_context(NULL, NULL);
    const dc_shader_desc *builtin = dc_context_find_shader(builtin_ctx, "homogeneous");
    const dc_shader_desc *plugin = open_homogeneous_plugin();
    /* Really another copy of the code, with the same declarations. */
    assert_ptr_not_equal(plugin, builtin);
    assert_true(memcmp(&plugin->eval, &builtin->eval, sizeof plugin->eval) != 0);
    assert_string_equal(plugin->name, builtin->name);
    assert_int_equal(plugin->param_count, builtin->param_count);
    for (uint32_t i = 0; i < plugin->param_count; ++i) {
        assert_string_equal(plugin->params[i].name, builtin->params[i].name);
        ASSERT_SAME_BITS(plugin->params[i].default_value.f, builtin->params[i].default_value.f);
    }
    homogeneous_renamed = *plugin;
    homogeneous_renamed.name = "homogeneous_plugin";
    dc_context *plugin_ctx = tp_context(NULL, NULL);
    assert_int_equal(dc_context_register_plugin(plugin_ctx, &homogeneous_renamed_plugin, NULL), DC_OK);

    homogeneous_volume(builtin_ctx, "homogeneous");
    homogeneous_volume(plugin_ctx, "homogeneous_plugin");
    dc_segments *sa = NULL, *sb = NULL;
    assert_int_equal(dc_segments_create(builtin_ctx, &sa), DC_OK);
    assert_int_equal(dc_segments_create(plugin_ctx, &sb), DC_OK);
    dct_point_light light = {{2.0f, 3.0f, 1.0f}, {10.0f, 8.0f, 6.0f}};
    uint64_t rng = 43;
    const double c[3] = {0.3, -0.1, 0.3}, lo[3] = {-1.3, -1.1, -0.45}, hi[3] = {2.1, 0.9, 1.05};
    int compared = 0;
    for (int r = 0; r < 64; ++r) {
        dc_ray ray = aimed_ray(&rng, c, 6.0, lo, hi, 77 + (uint64_t)r);
        dc_march_options opt = march_options(r % 3 + 1.0f, (dc_jitter)(r % 3));
        march_ok(builtin_ctx, &ray, &opt, sa);
        march_ok(plugin_ctx, &ray, &opt, sb);
        assert_int_equal(dc_segments_count(sa), dc_segments_count(sb));
        assert_true(dc_segments_count(sa) > 0);
        for (uint32_t i = 0; i < dc_segments_count(sa); ++i) {
            dc_segment a, b;
            assert_int_equal(dc_segments_get(sa, i, &a), DC_OK);
            assert_int_equal(dc_segments_get(sb, i, &b), DC_OK);
            ASSERT_SAME_BITS(a, b);
        }
        float ta[3], tb[3], ea[3], eb[3];
        dc_segments_transmittance(sa, ray.tmax, ta);
        dc_segments_transmittance(sb, ray.tmax, tb);
        ASSERT_SAME_BITS(ta, tb);
        dc_segments_emission(sa, ea);
        dc_segments_emission(sb, eb);
        ASSERT_SAME_BITS(ea, eb);
        for (int k = 0; k < 4; ++k) {
            const float u = (k + 0.37f) / 4.0f;
            dc_distance_sample da, db;
            memset(&da, 0, sizeof da);
            memset(&db, 0, sizeof db);
            assert_int_equal(dc_segments_sample_distance(sa, u, &da), dc_segments_sample_distance(sb, u, &db));
            ASSERT_SAME_BITS(da, db);
        }
        assert_int_equal(dc_transmittance(builtin_ctx, &ray, &opt, sa, ta), DC_OK);
        assert_int_equal(dc_transmittance(plugin_ctx, &ray, &opt, sb, tb), DC_OK);
        ASSERT_SAME_BITS(ta, tb);
        for (int e = 0; e < 3; ++e) {
            dc_estimate_options eo;
            dc_estimate_options_init(&eo);
            eo.estimator = (dc_estimator)e;
            eo.march = dc_march_settings_of(&opt);
            eo.light_samples = 4;
            eo.light = dct_point_light_sample;
            eo.light_user = &light;
            dc_estimate_result ra, rb;
            assert_int_equal(dc_estimate(builtin_ctx, &ray, &eo, sa, &ra), DC_OK);
            assert_int_equal(dc_estimate(plugin_ctx, &ray, &eo, sb, &rb), DC_OK);
            ASSERT_SAME_BITS(ra, rb);
        }
        compared++;
    }
    assert_int_equal(compared, 64);
    dc_segments_destroy(sa);
    dc_segments_destroy(sb);
    dc_context_destroy(builtin_ctx);
    dc_context_destroy(plugin_ctx);
    dlclose(homogeneous_so);
}

int main(int argc, char **argv)
{
    tp_set_build_dir(argc, argv);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ramp_converges_as_one_over_rate),
        cmocka_unit_test(test_ramp_midpoint_exact_per_step_bounded),
        cmocka_unit_test(test_ramp_constant_along_ray_needs_one_step),
        cmocka_unit_test(test_ramp_interior_second_order),
        cmocka_unit_test(test_ramp_majorant_bounds_extinction),
        cmocka_unit_test(test_noise_same_at_double_rate),
        cmocka_unit_test(test_noise_estimate_same_at_double_rate),
        cmocka_unit_test(test_noise_march_matches_unbiased_reference),
        cmocka_unit_test(test_noise_steps_follow_finest_octave),
        cmocka_unit_test(test_noise_majorant_bounds_extinction),
        cmocka_unit_test(test_gradient_noise_properties),
        cmocka_unit_test(test_template_sphere_chords_converge),
        cmocka_unit_test(test_homogeneous_plugin_bit_identical),
    };
    return cmocka_run_group_tests_name("plugins_shaders", tests, NULL, NULL);
}
