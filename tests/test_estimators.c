/*
 * test_estimators.c - dc_estimate against an independent reference: the
 * single-scattering integral of a medium lit by a point light,
 *
 *   L_c = integral over the camera ray of T_c(o, x) sigma_s,c(x) p(mu)
 *         T_c(x, light) I_c / r(x)^2 dt   (+ integral of T_c Le_c dt),
 *
 * computed here in double with adaptive Simpson over the ray and
 * Gauss-Legendre for the optical depths (tests/support/quadrature.c), and
 * compared with the mean of many Monte Carlo estimates (different seeds,
 * per-step jitter) within 4 standard errors, plus a small allowance for what
 * the estimator is allowed to differ by: float rounding (1e-5 relative), and
 * for the marching estimators in the heterogeneous field the bias of the
 * piecewise-constant model, O(h^2): measured at 3e-4 relative for steps of
 * h = 0.1, 3e-5 for h = 0.05 (the steps used here), so 2e-4 is allowed. A
 * wrong phase, weight or transmittance is off by far more.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "quadrature.h"
#include "test_shaders.h"
#include "test_support.h"

/* Agreement bound in standard errors, and the largest standard error (as a
 * fraction of the reference) for which a comparison still means something. */
#define N_SIGMA 4.0
#define MAX_REL_SE 0.02
/* Allowed deterministic differences, relative (see the top of the file). */
#define FLOAT_ROUNDING 1e-5
#define MODEL_BIAS 2e-4
/* Largest variance ratio, guided over plain, allowed on the shadowed case
 * (measured: 0.04-0.05 at L = 1, 0.12-0.13 at L = 4). */
#define GUIDED_VARIANCE_RATIO 0.3

/*==== The reference ========================================================*/

/* A medium inside a box: coefficients = density(x) * per-unit values. */
typedef struct medium {
    double lower[3], upper[3];
    double scatter[3], extinct[3], emit[3]; /* per unit density */
    double density;                         /* scale */
    int smooth;                             /* 0: constant, 1: dct_smooth_field */
    double g;
} medium;

static double density_at(const medium *m, const double p[3])
{
    for (int k = 0; k < 3; ++k)
        if (p[k] < m->lower[k] || p[k] > m->upper[k]) return 0.0;
    return m->density * (m->smooth ? dct_smooth_field(p[0], p[1], p[2]) : 1.0);
}

typedef struct line {
    const medium *m;
    double o[3], d[3];
} line;

static double density_on_line(double s, void *user)
{
    const line *l = (const line *)user;
    double p[3] = {l->o[0] + s * l->d[0], l->o[1] + s * l->d[1], l->o[2] + s * l->d[2]};
    return density_at(l->m, p);
}

/* Integral of the density along o + s d (d unit) for s in [a, b]. */
static double density_integral(const medium *m, const double o[3], const double d[3], double a, double b)
{
    double t0, t1;
    if (!dct_ray_box(o, d, m->lower, m->upper, &t0, &t1)) return 0.0;
    a = fmax(a, t0);
    b = fmin(b, t1);
    if (!(b > a)) return 0.0;
    if (!m->smooth) return m->density * (b - a);
    line l = {m, {o[0], o[1], o[2]}, {d[0], d[1], d[2]}};
    int panels = 1 + (int)((b - a) / 0.1);
    return dct_gauss_legendre(density_on_line, &l, a, b, 8, panels);
}

typedef struct scatter_integrand {
    const medium *m;
    const dct_point_light *light;
    double o[3], d[3]; /* camera ray, d unit */
    int c;             /* channel */
} scatter_integrand;

/* Radiance per unit length scattered (and emitted) toward o from o + t d. */
static double in_scattered(double t, void *user)
{
    const scatter_integrand *s = (const scatter_integrand *)user;
    const medium *m = s->m;
    const int c = s->c;
    double P[3], wl[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        P[k] = s->o[k] + t * s->d[k];
        wl[k] = s->light ? s->light->position[k] - P[k] : 0.0;
        r2 += wl[k] * wl[k];
    }
    double rho = density_at(m, P);
    if (rho == 0.0) return 0.0;
    double T_cam = exp(-m->extinct[c] * density_integral(m, s->o, s->d, 0.0, t));
    double f = T_cam * rho * m->emit[c];
    if (s->light) {
        double r = sqrt(r2);
        for (int k = 0; k < 3; ++k) wl[k] /= r;
        double T_sh = exp(-m->extinct[c] * density_integral(m, P, wl, 0.0, r));
        double mu = wl[0] * s->d[0] + wl[1] * s->d[1] + wl[2] * s->d[2];
        f += T_cam * rho * m->scatter[c] * dct_hg(m->g, mu) * T_sh * s->light->intensity[c] / r2;
    }
    return f;
}

/* The reference radiance along ray (unit direction taken from it). */
static void reference_radiance(const medium *m, const dct_point_light *light, const dc_ray *ray,
                               double out[3])
{
    scatter_integrand s = {m, light, {ray->org[0], ray->org[1], ray->org[2]}, {0, 0, 0}, 0};
    double len = sqrt((double)ray->dir[0] * ray->dir[0] + (double)ray->dir[1] * ray->dir[1] +
                      (double)ray->dir[2] * ray->dir[2]);
    for (int k = 0; k < 3; ++k) s.d[k] = ray->dir[k] / len;
    double t0, t1;
    if (!dct_ray_box(s.o, s.d, m->lower, m->upper, &t0, &t1)) {
        out[0] = out[1] = out[2] = 0.0;
        return;
    }
    t1 = fmin(t1, (double)ray->tmax);
    for (int c = 0; c < 3; ++c) {
        s.c = c;
        out[c] = dct_adaptive_simpson(in_scattered, &s, t0, t1, 1e-9, 30);
    }
}

/*==== Monte Carlo ==========================================================*/

typedef struct estimate_stats {
    dct_running radiance[3];
} estimate_stats;

/* Mean and standard error of n estimates of ray, seeds from seed0, with
 * guide_points points of light guide (0: the plain distance pdf). */
static estimate_stats run_guided(dc_context *ctx, const dc_ray *ray, dc_estimator estimator,
                                 uint32_t light_samples, uint32_t guide_points, dct_point_light *light,
                                 int n, uint64_t seed0)
{
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    opt.estimator = estimator;
    opt.light_samples = light_samples;
    opt.march.jitter = DC_JITTER_PER_STEP;
    opt.shadow.jitter = DC_JITTER_PER_STEP;
    opt.light = light ? dct_point_light_sample : NULL;
    opt.light_user = light;
    opt.guide_points = guide_points;
    estimate_stats st;
    memset(&st, 0, sizeof st);
    uint64_t rng = seed0;
    for (int i = 0; i < n; ++i) {
        dc_ray r = *ray;
        r.seed = dct_rng_next(&rng);
        dc_estimate_result res;
        dc_status s = dc_estimate(ctx, &r, &opt, seg, &res);
        if (s != DC_OK) fail_msg("dc_estimate: %s", dc_segments_last_error_message(seg));
        for (int c = 0; c < 3; ++c) dct_running_add(&st.radiance[c], res.radiance[c]);
    }
    dc_segments_destroy(seg);
    return st;
}

static estimate_stats run_estimator(dc_context *ctx, const dc_ray *ray, dc_estimator estimator,
                                    uint32_t light_samples, dct_point_light *light, int n,
                                    uint64_t seed0)
{
    return run_guided(ctx, ray, estimator, light_samples, 0, light, n, seed0);
}

static const char *estimator_name(dc_estimator e)
{
    return e == DC_ESTIMATOR_DECOUPLED ? "decoupled" : e == DC_ESTIMATOR_BRUTE_FORCE ? "brute force" : "reference";
}

/* |mean - want| <= N_SIGMA SE + allowed * |want| on every channel, with a
 * resolving SE. */
static void assert_agrees(const char *what, const estimate_stats *st, const double want[3],
                          double allowed)
{
    int ok = 1;
    for (int c = 0; c < 3; ++c) {
        double se = dct_running_se(&st->radiance[c]), err = st->radiance[c].mean - want[c];
        print_message("%-34s c%d: %.6f +- %.6f, reference %.6f (%+.2f SE, %+.1e rel)\n", what, c,
                      st->radiance[c].mean, se, want[c], err / se, err / want[c]);
        if (!(se <= MAX_REL_SE * fabs(want[c]))) ok = 0;
        if (!(fabs(err) <= N_SIGMA * se + allowed * fabs(want[c]))) ok = 0;
    }
    if (!ok) fail_msg("%s disagrees with the reference (or its SE is above %g of it)", what, MAX_REL_SE);
}

/*==== Media ================================================================*/

/* A constant medium (density 1) in the box [lo, hi]; emission may be NULL. */
static medium constant_medium(const float lo[3], const float hi[3], const float ss[3], const float sa[3],
                         const float emission[3], float g)
{
    medium m;
    memset(&m, 0, sizeof m);
    for (int k = 0; k < 3; ++k) {
        m.lower[k] = lo[k];
        m.upper[k] = hi[k];
        m.scatter[k] = ss[k];
        m.extinct[k] = (double)ss[k] + sa[k];
        m.emit[k] = emission ? emission[k] : 0.0;
    }
    m.density = 1.0;
    m.g = g;
    return m;
}

/*==== Homogeneous slab lit by a point light ================================*/

static const float SLAB_SS[3] = {0.6f, 0.9f, 1.3f};
static const float SLAB_SA[3] = {0.2f, 0.1f, 0.3f};
static const float SLAB_LO[3] = {-1.0f, -1.5f, -1.5f}, SLAB_HI[3] = {1.0f, 1.5f, 1.5f};

static medium slab_medium(float g, const float emission[3])
{
    return constant_medium(SLAB_LO, SLAB_HI, SLAB_SS, SLAB_SA, emission, g);
}

static dc_context *slab_context(float g, const float emission[3])
{
    dc_context *ctx = dct_context_new(NULL);
    dct_homogeneous(ctx, SLAB_SS, SLAB_SA, emission, g, SLAB_LO, SLAB_HI);
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
    return ctx;
}

/* Light above the slab (side scattering) and beyond it (forward scattering
 * toward the camera), for isotropic, forward and backward phase. */
static void test_homogeneous_slab_matches_quadrature(void **state)
{
    (void)state;
    dct_point_light lights[2] = {{{0.4f, 2.5f, 0.3f}, {4.0f, 5.0f, 6.0f}},
                                 {{6.0f, 0.5f, -0.3f}, {20.0f, 30.0f, 40.0f}}};
    const float gs[3] = {0.0f, 0.6f, -0.5f};
    dc_ray ray = dct_ray(-3.0f, 0.1f, -0.2f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 0);
    const dc_estimator estimators[3] = {DC_ESTIMATOR_DECOUPLED, DC_ESTIMATOR_BRUTE_FORCE, DC_ESTIMATOR_REFERENCE};
    for (int li = 0; li < 2; ++li) {
        for (int gi = 0; gi < 3; ++gi) {
            medium m = slab_medium(gs[gi], NULL);
            double want[3];
            reference_radiance(&m, &lights[li], &ray, want);
            dc_context *ctx = slab_context(gs[gi], NULL);
            for (int e = 0; e < 3; ++e) {
                /* Tracking is the noisiest: it gets more rays. */
                int n = estimators[e] == DC_ESTIMATOR_REFERENCE ? 100000 : 20000;
                estimate_stats st = run_estimator(ctx, &ray, estimators[e], 1, &lights[li], n,
                                                  1000 + 100 * li + 10 * gi + e);
                char what[96];
                snprintf(what, sizeof what, "%s, light %d, g %+.1f", estimator_name(estimators[e]), li, gs[gi]);
                assert_agrees(what, &st, want, FLOAT_ROUNDING);
            }
            dc_context_destroy(ctx);
        }
    }
}

/* A dense slab (optical depth 12.8-25.6 across; T_max < 1e-3 past 54%)
 * marched with and without Russian roulette on the camera ray: the
 * brute-force camera march, and (since 0.2) the decoupled estimator's
 * record. Both must stay unbiased for the radiance and for the
 * transmittance they return; what roulette saves is counted by `cost`
 * (shadow rays for brute force, camera points for the decoupled record)
 * and must fall below `ratio` of its value without roulette. */
static void roulette_in_dense_slab(dc_estimator estimator, float step_rate, uint32_t light_samples, double ratio)
{
    const float ss[3] = {4.8f, 7.2f, 10.4f}, sa[3] = {1.6f, 0.8f, 2.4f};
    const float lo[3] = {-1.0f, -0.3f, -1.5f}, hi[3] = {1.0f, 0.3f, 1.5f};
    const medium m = constant_medium(lo, hi, ss, sa, NULL, 0.0f);
    dct_point_light light = {{0.2f, 2.0f, 0.0f}, {40.0f, 50.0f, 60.0f}};
    dc_ray ray = dct_ray(-3.0f, 0.1f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 0);
    double want[3];
    reference_radiance(&m, &light, &ray, want);

    dc_context *ctx = dct_context_new(NULL);
    dct_homogeneous(ctx, ss, sa, NULL, 0.0f, lo, hi);
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    opt.estimator = estimator;
    opt.march.step_rate = step_rate;
    opt.light = dct_point_light_sample;
    opt.light_user = &light;
    opt.light_samples = light_samples;
    const int brute = estimator == DC_ESTIMATOR_BRUTE_FORCE;
    uint64_t cost[2];
    for (int pass = 0; pass < 2; ++pass) {
        opt.march.rr_threshold = pass == 0 ? 0.0f : 1e-3f;
        dc_segments_reset_stats(seg);
        estimate_stats st;
        dct_running T[3];
        memset(&st, 0, sizeof st);
        memset(T, 0, sizeof T);
        uint64_t rng = (brute ? 77 : 91) + (uint64_t)pass;
        for (int i = 0; i < 20000; ++i) {
            dc_ray r = ray;
            r.seed = dct_rng_next(&rng);
            dc_estimate_result res;
            if (dc_estimate(ctx, &r, &opt, seg, &res) != DC_OK)
                fail_msg("dc_estimate: %s", dc_segments_last_error_message(seg));
            for (int c = 0; c < 3; ++c) {
                dct_running_add(&st.radiance[c], res.radiance[c]);
                dct_running_add(&T[c], res.transmittance[c]);
            }
        }
        dc_stats stats;
        dc_segments_stats(seg, &stats);
        cost[pass] = brute ? stats.shadow_rays : stats.shader_points;
        char what[64];
        snprintf(what, sizeof what, "%s, dense, %s", brute ? "brute force" : "decoupled",
                 pass == 0 ? "no roulette" : "roulette");
        assert_agrees(what, &st, want, FLOAT_ROUNDING);
        /* Returned transmittance: exp(-sigma_t 2) exactly without roulette;
         * with it, 0 or a survivor's weight, unbiased for the same value. */
        for (int c = 0; c < 3; ++c) {
            const double exact = exp(-2.0 * m.extinct[c]), se = dct_running_se(&T[c]);
            print_message("transmittance c%d: %.3e +- %.1e, exact %.3e\n", c, T[c].mean, se, exact);
            if (pass == 0) assert_true(fabs(T[c].mean - exact) <= 1e-4 * exact);
            else assert_true(se < 0.25 * exact && fabs(T[c].mean - exact) <= N_SIGMA * se);
        }
    }
    print_message("%s: %llu without roulette, %llu with\n", brute ? "shadow rays" : "camera points",
                  (unsigned long long)cost[0], (unsigned long long)cost[1]);
    assert_true((double)cost[1] < ratio * (double)cost[0]);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* Brute force: it stops paying for shadow rays deep inside. */
static void test_brute_force_roulette_in_dense_slab(void **state)
{
    (void)state;
    roulette_in_dense_slab(DC_ESTIMATOR_BRUTE_FORCE, 32.0f, 1, 0.7);
}

/* The decoupled record: it stops being marched behind the opaque front. A
 * homogeneous medium needs one step; 256 make the roulette matter. The
 * record ends about 54% in, goes on for ~20 steps of roulette, and its
 * batches end a little past that: under 75% of the points. */
static void test_decoupled_record_roulette_in_dense_slab(void **state)
{
    (void)state;
    roulette_in_dense_slab(DC_ESTIMATOR_DECOUPLED, 256.0f, 4, 0.75);
}

/* L stratified light samples per ray: still unbiased, less noise per ray. */
static void test_decoupled_with_several_light_samples(void **state)
{
    (void)state;
    dct_point_light light = {{0.4f, 2.5f, 0.3f}, {4.0f, 5.0f, 6.0f}};
    dc_ray ray = dct_ray(-3.0f, 0.1f, -0.2f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 0);
    medium m = slab_medium(0.6f, NULL);
    double want[3];
    reference_radiance(&m, &light, &ray, want);
    dc_context *ctx = slab_context(0.6f, NULL);
    estimate_stats one = run_estimator(ctx, &ray, DC_ESTIMATOR_DECOUPLED, 1, &light, 4000, 5);
    estimate_stats eight = run_estimator(ctx, &ray, DC_ESTIMATOR_DECOUPLED, 8, &light, 4000, 6);
    assert_agrees("decoupled, L = 8", &eight, want, FLOAT_ROUNDING);
    /* Stratification: eight samples per ray cut the per-ray variance at
     * least eightfold (about 1/L^2 for a smooth integrand). */
    for (int c = 0; c < 3; ++c) assert_true(dct_running_se(&eight.radiance[c]) < dct_running_se(&one.radiance[c]) / sqrt(8.0));
    dc_context_destroy(ctx);
}

/* Without a light, the marching estimators return the emission integral
 * exactly in a constant medium, and T = exp(-sigma_t d); the reference
 * estimator is unbiased for it. A light callback that returns 0 adds nothing. */
static int no_light(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)user, (void)P, (void)u, (void)out;
    return 0;
}

static void test_emission_only(void **state)
{
    (void)state;
    const float le[3] = {0.5f, 1.0f, 2.0f};
    dc_context *ctx = slab_context(0.0f, le);
    medium m = slab_medium(0.0f, le);
    dc_ray ray = dct_ray(-3.0f, 0.1f, -0.2f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 3);
    double want[3];
    reference_radiance(&m, NULL, &ray, want);
    for (int c = 0; c < 3; ++c) /* the quadrature against the closed form */
        DCT_ASSERT_CLOSE(want[c], le[c] * (1.0 - exp(-2.0 * m.extinct[c])) / m.extinct[c], 1e-9, 0.0);

    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    dc_estimate_options opt;
    dc_estimate_options_init(&opt);
    const dc_estimator marching[2] = {DC_ESTIMATOR_DECOUPLED, DC_ESTIMATOR_BRUTE_FORCE};
    for (int e = 0; e < 2; ++e) {
        for (int with_cb = 0; with_cb < 2; ++with_cb) {
            opt.estimator = marching[e];
            opt.light = with_cb ? no_light : NULL;
            dc_estimate_result res;
            assert_int_equal(dc_estimate(ctx, &ray, &opt, seg, &res), DC_OK);
            for (int c = 0; c < 3; ++c) {
                DCT_ASSERT_CLOSE(res.radiance[c], want[c], 1e-5, 0.0);
                DCT_ASSERT_CLOSE(res.transmittance[c], exp(-2.0 * m.extinct[c]), 1e-5, 0.0);
            }
        }
    }
    dc_segments_destroy(seg);
    estimate_stats st = run_estimator(ctx, &ray, DC_ESTIMATOR_REFERENCE, 1, NULL, 20000, 77);
    assert_agrees("reference, emission only", &st, want, FLOAT_ROUNDING);
    dc_context_destroy(ctx);
}

/*==== Heterogeneous field ==================================================*/

static const float SM_SCATTER[3] = {0.8f, 0.6f, 0.4f}, SM_ABSORB[3] = {0.1f, 0.2f, 0.3f},
                   SM_EMIT[3] = {0.05f, 0.1f, 0.0f};
#define SM_DENSITY 1.2f
#define SM_G 0.3f

static dc_context *smooth_context(void)
{
    dc_context *ctx = dct_context_new(NULL);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(ctx, "test_smooth", &vol), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density", SM_DENSITY), DC_OK);
    assert_int_equal(dc_volume_set_color(vol, "scatter", SM_SCATTER), DC_OK);
    assert_int_equal(dc_volume_set_color(vol, "absorb", SM_ABSORB), DC_OK);
    assert_int_equal(dc_volume_set_color(vol, "emission", SM_EMIT), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "g", SM_G), DC_OK);
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
    return ctx;
}

static medium smooth_medium(void)
{
    const float lo[3] = {-1.0f, -1.0f, -1.0f}, hi[3] = {1.0f, 1.0f, 1.0f};
    medium m = constant_medium(lo, hi, SM_SCATTER, SM_ABSORB, SM_EMIT, SM_G);
    m.density = SM_DENSITY;
    m.smooth = 1;
    return m;
}

/* Decoupled and brute force agree with each other within their combined
 * standard errors, and with the quadrature; so does the unbiased reference. */
static void test_heterogeneous_estimators_agree(void **state)
{
    (void)state;
    dct_point_light light = {{0.3f, 2.2f, 0.4f}, {3.0f, 3.5f, 4.0f}};
    dc_ray ray = dct_ray(-3.0f, 0.2f, -0.1f, 1.0f, 0.05f, 0.02f, 0.0f, 10.0f, 0);
    medium m = smooth_medium();
    double want[3];
    reference_radiance(&m, &light, &ray, want);
    dc_context *ctx = smooth_context();
    estimate_stats dec = run_estimator(ctx, &ray, DC_ESTIMATOR_DECOUPLED, 1, &light, 20000, 4242);
    estimate_stats bf = run_estimator(ctx, &ray, DC_ESTIMATOR_BRUTE_FORCE, 1, &light, 3000, 4343);
    estimate_stats ref = run_estimator(ctx, &ray, DC_ESTIMATOR_REFERENCE, 1, &light, 20000, 4444);
    assert_agrees("decoupled, smooth field", &dec, want, MODEL_BIAS);
    assert_agrees("brute force, smooth field", &bf, want, MODEL_BIAS);
    assert_agrees("reference, smooth field", &ref, want, FLOAT_ROUNDING);
    for (int c = 0; c < 3; ++c) {
        double sd = dct_running_se(&dec.radiance[c]), sb = dct_running_se(&bf.radiance[c]);
        double diff = dec.radiance[c].mean - bf.radiance[c].mean;
        if (!(fabs(diff) <= N_SIGMA * sqrt(sd * sd + sb * sb)))
            fail_msg("channel %d: decoupled %.6f and brute force %.6f differ by %.2f combined SE", c,
                     dec.radiance[c].mean, bf.radiance[c].mean, diff / sqrt(sd * sd + sb * sb));
    }
    dc_context_destroy(ctx);
}

/*==== Light-aware distance pdf ============================================*/

/* With the light guide on, the decoupled estimator still agrees with the
 * quadrature: on the slab (side and forward light, three phase functions)
 * and in the smooth field. */
static void test_guided_matches_quadrature(void **state)
{
    (void)state;
    dct_point_light lights[2] = {{{0.4f, 2.5f, 0.3f}, {4.0f, 5.0f, 6.0f}},
                                 {{6.0f, 0.5f, -0.3f}, {20.0f, 30.0f, 40.0f}}};
    const float gs[3] = {0.0f, 0.6f, -0.5f};
    dc_ray ray = dct_ray(-3.0f, 0.1f, -0.2f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 0);
    for (int li = 0; li < 2; ++li) {
        for (int gi = 0; gi < 3; ++gi) {
            medium m = slab_medium(gs[gi], NULL);
            double want[3];
            reference_radiance(&m, &lights[li], &ray, want);
            dc_context *ctx = slab_context(gs[gi], NULL);
            /* One guide point (a constant guide), and several with L = 3. */
            estimate_stats one = run_guided(ctx, &ray, DC_ESTIMATOR_DECOUPLED, 1, 1, &lights[li], 20000,
                                            7000 + 10 * li + gi);
            estimate_stats eight = run_guided(ctx, &ray, DC_ESTIMATOR_DECOUPLED, 3, 8, &lights[li], 20000,
                                              7100 + 10 * li + gi);
            char what[96];
            snprintf(what, sizeof what, "guided K 1, light %d, g %+.1f", li, gs[gi]);
            assert_agrees(what, &one, want, FLOAT_ROUNDING);
            snprintf(what, sizeof what, "guided K 8 L 3, light %d, g %+.1f", li, gs[gi]);
            assert_agrees(what, &eight, want, FLOAT_ROUNDING);
            dc_context_destroy(ctx);
        }
    }
    dct_point_light light = {{0.3f, 2.2f, 0.4f}, {3.0f, 3.5f, 4.0f}};
    dc_ray sray = dct_ray(-3.0f, 0.2f, -0.1f, 1.0f, 0.05f, 0.02f, 0.0f, 10.0f, 0);
    medium m = smooth_medium();
    double want[3];
    reference_radiance(&m, &light, &sray, want);
    dc_context *ctx = smooth_context();
    estimate_stats st = run_guided(ctx, &sray, DC_ESTIMATOR_DECOUPLED, 2, 16, &light, 20000, 4545);
    assert_agrees("guided K 16 L 2, smooth field", &st, want, MODEL_BIAS);
    dc_context_destroy(ctx);
}

/* Strong shadowing along the camera ray: the ray crosses a homogeneous slab
 * lit from above, and a dense absorbing block between the light and the
 * left part of the slab darkens that part by a factor 1e-3 and more. Constant
 * boxes, so every optical depth has a closed form; the ray integral is
 * adaptive Simpson (it resolves the shadow's edge). */
typedef struct box_medium {
    double lower[3], upper[3];
    double scatter[3], extinct[3];
} box_medium;

static const box_medium SHADOW_BOXES[2] = {
    {{-1.0, -0.5, -0.5}, {1.0, 0.5, 0.5}, {0.6, 0.9, 1.3}, {0.8, 1.0, 1.6}},  /* lit slab */
    {{-1.3, 0.9, -1.0}, {0.0, 1.4, 1.0}, {0.0, 0.0, 0.0}, {14.0, 15.0, 16.0}}, /* occluder */
};
#define SHADOW_G 0.3

typedef struct shadow_integrand {
    const dct_point_light *light;
    double o[3], d[3];
    int c;
} shadow_integrand;

/* Optical depth of channel c along o + s d, s in [0, len]. */
static double boxes_depth(const double o[3], const double d[3], double len, int c)
{
    double tau = 0.0;
    for (int b = 0; b < 2; ++b) {
        double t0, t1;
        if (!dct_ray_box(o, d, SHADOW_BOXES[b].lower, SHADOW_BOXES[b].upper, &t0, &t1)) continue;
        t0 = fmax(t0, 0.0);
        t1 = fmin(t1, len);
        if (t1 > t0) tau += SHADOW_BOXES[b].extinct[c] * (t1 - t0);
    }
    return tau;
}

static double shadowed_in_scattered(double t, void *user)
{
    const shadow_integrand *s = (const shadow_integrand *)user;
    double P[3], wl[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        P[k] = s->o[k] + t * s->d[k];
        wl[k] = s->light->position[k] - P[k];
        r2 += wl[k] * wl[k];
    }
    const box_medium *slab = &SHADOW_BOXES[0];
    for (int k = 0; k < 3; ++k)
        if (P[k] < slab->lower[k] || P[k] > slab->upper[k]) return 0.0;
    const double r = sqrt(r2);
    for (int k = 0; k < 3; ++k) wl[k] /= r;
    const double mu = wl[0] * s->d[0] + wl[1] * s->d[1] + wl[2] * s->d[2];
    return exp(-boxes_depth(s->o, s->d, t, s->c)) * slab->scatter[s->c] * dct_hg(SHADOW_G, mu) *
           exp(-boxes_depth(P, wl, r, s->c)) * s->light->intensity[s->c] / r2;
}

static dc_context *shadowed_context(void)
{
    dc_context *ctx = dct_context_new(NULL);
    for (int b = 0; b < 2; ++b) {
        const box_medium *m = &SHADOW_BOXES[b];
        float ss[3], sa[3], lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
            ss[k] = (float)m->scatter[k];
            sa[k] = (float)(m->extinct[k] - m->scatter[k]);
            lo[k] = (float)m->lower[k];
            hi[k] = (float)m->upper[k];
        }
        dct_homogeneous(ctx, ss, sa, NULL, (float)SHADOW_G, lo, hi);
    }
    if (dc_context_commit(ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(ctx));
    return ctx;
}

static void test_guided_under_strong_shadowing(void **state)
{
    (void)state;
    dct_point_light light = {{0.3f, 3.0f, 0.0f}, {20.0f, 25.0f, 30.0f}};
    dc_ray ray = dct_ray(-3.0f, 0.05f, 0.1f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 0);
    shadow_integrand si = {&light, {-3.0, 0.05, 0.1}, {1.0, 0.0, 0.0}, 0};
    double want[3];
    for (int c = 0; c < 3; ++c) {
        si.c = c;
        want[c] = dct_adaptive_simpson(shadowed_in_scattered, &si, 2.0, 4.0, 1e-10, 40);
        /* The left 30% of the slab (x < -0.4) holds about half of the
         * camera ray's scatter mass but sends almost no light: the shadowing
         * is strong. */
        const double left = dct_adaptive_simpson(shadowed_in_scattered, &si, 2.0, 2.6, 1e-12, 40);
        const double ext = SHADOW_BOXES[0].extinct[c];
        const double mass_left = (1.0 - exp(-0.6 * ext)) / (1.0 - exp(-2.0 * ext));
        print_message("shadowed c%d: x < -0.4 holds %.0f%% of the scatter mass, %.2g%% of the light\n", c,
                      100.0 * mass_left, 100.0 * left / want[c]);
        assert_true(mass_left > 0.3 && left < 1e-2 * want[c]);
    }
    dc_context *ctx = shadowed_context();
    const uint32_t Ls[2] = {1, 4};
    for (int li = 0; li < 2; ++li) {
        estimate_stats plain = run_guided(ctx, &ray, DC_ESTIMATOR_DECOUPLED, Ls[li], 0, &light, 20000, 900 + li);
        estimate_stats guided = run_guided(ctx, &ray, DC_ESTIMATOR_DECOUPLED, Ls[li], 8, &light, 20000, 910 + li);
        char what[96];
        snprintf(what, sizeof what, "plain, shadowed, L %u", (unsigned)Ls[li]);
        assert_agrees(what, &plain, want, FLOAT_ROUNDING);
        snprintf(what, sizeof what, "guided K 8, shadowed, L %u", (unsigned)Ls[li]);
        assert_agrees(what, &guided, want, FLOAT_ROUNDING);
        /* Same L, same rays: the guide must cut the variance well below
         * the plain pdf's (a guide that did nothing would give a ratio
         * near 1). */
        for (int c = 0; c < 3; ++c) {
            const double sp = dct_running_se(&plain.radiance[c]), sg = dct_running_se(&guided.radiance[c]);
            const double ratio = (sg * sg) / (sp * sp);
            print_message("shadowed, L %u, c%d: variance guided / plain = %.3f\n", (unsigned)Ls[li], c, ratio);
            if (!(ratio < GUIDED_VARIANCE_RATIO))
                fail_msg("L %u channel %d: guided variance is %.3f of the plain one, not below %.2f",
                         (unsigned)Ls[li], c, ratio, GUIDED_VARIANCE_RATIO);
        }
    }
    dc_context_destroy(ctx);
}

/* The quadrature itself, on integrals with closed forms. */
static double sine(double x, void *user)
{
    (void)user;
    return sin(x);
}

static double narrow_peak(double x, void *user)
{
    (void)user;
    return 1.0 / (1e-4 + (x - 0.3) * (x - 0.3));
}

static void test_quadrature_on_closed_forms(void **state)
{
    (void)state;
    DCT_ASSERT_CLOSE(dct_adaptive_simpson(sine, NULL, 0.0, DCT_PI, 1e-12, 40), 2.0, 1e-10, 0.0);
    DCT_ASSERT_CLOSE(dct_gauss_legendre(sine, NULL, 0.0, DCT_PI, 10, 1), 2.0, 1e-12, 0.0);
    /* integral_0^1 dx / (a^2 + (x - 0.3)^2) = (atan(0.7 / a) + atan(0.3 / a)) / a, a = 0.01 */
    double want = (atan(70.0) + atan(30.0)) / 0.01;
    DCT_ASSERT_CLOSE(dct_adaptive_simpson(narrow_peak, NULL, 0.0, 1.0, 1e-8, 50), want, 1e-8, 0.0);
    /* The optical depth helper against a constant and a box clip. */
    medium m = slab_medium(0.0f, NULL);
    const double o[3] = {-3.0, 0.0, 0.0}, d[3] = {1.0, 0.0, 0.0};
    DCT_ASSERT_CLOSE(density_integral(&m, o, d, 0.0, 10.0), 2.0, 1e-12, 0.0);
    DCT_ASSERT_CLOSE(density_integral(&m, o, d, 0.0, 2.5), 0.5, 1e-12, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quadrature_on_closed_forms),
        cmocka_unit_test(test_homogeneous_slab_matches_quadrature),
        cmocka_unit_test(test_brute_force_roulette_in_dense_slab),
        cmocka_unit_test(test_decoupled_record_roulette_in_dense_slab),
        cmocka_unit_test(test_decoupled_with_several_light_samples),
        cmocka_unit_test(test_emission_only),
        cmocka_unit_test(test_heterogeneous_estimators_agree),
        cmocka_unit_test(test_guided_matches_quadrature),
        cmocka_unit_test(test_guided_under_strong_shadowing),
    };
    return cmocka_run_group_tests_name("estimators", tests, NULL, NULL);
}
