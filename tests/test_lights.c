/*
 * test_lights.c - the decoupled estimator's light samples.
 *
 * Stratified light choice: the L samples of a ray take their distance,
 * light choice and light position from one low-discrepancy point set, so
 * with several lights the error still falls about as L^-1.5 (it fell as
 * L^-0.5 when the light's uniforms were independent hashes). Measured on the
 * box of the POV-Ray isotropic slab ([-1, 1]^2 x [0, 1], chromatic), seen
 * along +z through pixel centres at 1 ray per pixel, against closed forms:
 *   - 1, 2 and 8 point lights around the box (their 1/r^2 and shadow vary
 *     along the ray, so there is something left to stratify): the log-log
 *     slope of the relative RMS error in L must be <= -1.2, and the mean
 *     error within 4 standard errors of 0 at every L;
 *   - 2 and 8 distant lights (the reproduction of the bug: 1.7e-2 relative
 *     RMS at L = 1024 with independent uniforms): with L a multiple of the
 *     light count the split between lights is exact, so only float rounding
 *     is left.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "decoupled.h"
#include "quadrature.h"
#include "test_support.h"

#define MAX_LIGHTS 8
static const double sigma_s[3] = {0.5, 1.0, 2.0}, sigma_a[3] = {0.2, 0.0, 0.5};

/* Lights around the box in the plane z = 0.5: point lights at radius 3, or
 * distant lights, at angles 2 pi j / n + 0.3. The host chooses one with
 * u[0], uniformly, and divides by that probability. */
typedef struct light_rig {
    int n, distant;
    double pos[MAX_LIGHTS][3]; /* point lights */
    double dir[MAX_LIGHTS][3]; /* distant lights: toward the light */
    double power;              /* intensity I (point) or irradiance E (distant) */
} light_rig;

static light_rig make_rig(int n, int distant)
{
    light_rig r;
    memset(&r, 0, sizeof r);
    r.n = n, r.distant = distant;
    r.power = distant ? 2.0 * DCT_PI : 4.0 * DCT_PI * 3.0;
    for (int j = 0; j < n; ++j) {
        const double a = 2.0 * DCT_PI * j / n + 0.3;
        r.pos[j][0] = 3.0 * cos(a), r.pos[j][1] = 3.0 * sin(a), r.pos[j][2] = 0.5;
        r.dir[j][0] = cos(a), r.dir[j][1] = sin(a), r.dir[j][2] = 0.0;
    }
    return r;
}

static int rig_sample(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    const light_rig *r = (const light_rig *)user;
    int j = (int)(u[0] * r->n);
    if (j >= r->n) j = r->n - 1;
    if (r->distant) {
        for (int k = 0; k < 3; ++k) out->dir[k] = (float)r->dir[j][k];
        out->distance = INFINITY;
        for (int k = 0; k < 3; ++k) out->radiance[k] = (float)(r->power * r->n);
        return 1;
    }
    double d[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) d[k] = r->pos[j][k] - P[k], r2 += d[k] * d[k];
    const double len = sqrt(r2);
    for (int k = 0; k < 3; ++k) out->dir[k] = (float)(d[k] / len);
    out->distance = (float)len;
    for (int k = 0; k < 3; ++k) out->radiance[k] = (float)(r->power * r->n / r2);
    return 1;
}

/*==== Closed form ==========================================================*/

/* Path length inside the box [-1, 1]^2 x [0, 1] from p along unit d, up to
 * max. */
static double inside_length(const double p[3], const double d[3], double max)
{
    const double lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    double t0 = 0.0, t1 = max;
    if (!dct_ray_box(p, d, lo, hi, &t0, &t1)) return 0.0;
    return t1 > max ? max : t1;
}

typedef struct pixel_point {
    const light_rig *rig;
    double x, y;
    int c;
} pixel_point;

/* Radiance density at depth z of the camera ray through (x, y). */
static double pixel_integrand(double z, void *user)
{
    const pixel_point *q = (const pixel_point *)user;
    const light_rig *r = q->rig;
    const double st = sigma_s[q->c] + sigma_a[q->c], p[3] = {q->x, q->y, z};
    double light = 0.0;
    for (int j = 0; j < r->n; ++j) {
        if (r->distant) {
            light += r->power * exp(-st * inside_length(p, r->dir[j], INFINITY));
        } else {
            double d[3], r2 = 0.0;
            for (int k = 0; k < 3; ++k) d[k] = r->pos[j][k] - p[k], r2 += d[k] * d[k];
            const double len = sqrt(r2);
            for (int k = 0; k < 3; ++k) d[k] /= len;
            light += r->power / r2 * exp(-st * inside_length(p, d, len));
        }
    }
    return sigma_s[q->c] / (4.0 * DCT_PI) * light * exp(-st * z);
}

/*==== The measurement ======================================================*/

#define GRID 8 /* pixels per side, centres of an 8 x 8 grid inside the box */

typedef struct error_stats {
    double rms;         /* relative RMS error over pixels, channels and repeats */
    double mean, se;    /* of the relative error */
} error_stats;

static error_stats measure(dc_context *ctx, dc_segments *seg, const light_rig *rig, uint32_t L, int repeats,
                           double ref[GRID][GRID][3])
{
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = rig_sample;
    eo.light_user = (void *)rig;
    eo.light_samples = L;
    eo.march.jitter = DC_JITTER_MIDPOINT;
    double sq = 0.0;
    dct_running rel = {0, 0, 0};
    for (int rep = 0; rep < repeats; ++rep) {
        for (int i = 0; i < GRID; ++i) {
            for (int j = 0; j < GRID; ++j) {
                const float x = -1.0f + 2.0f * (i + 0.5f) / GRID, y = -1.0f + 2.0f * (j + 0.5f) / GRID;
                dc_ray ray = dct_ray(x, y, -5.0f, 0.0f, 0.0f, 1.0f, 0.0f, 10.0f,
                                     (uint64_t)(rep * 7919 + i * GRID + j) * 0x9e3779b9u + L);
                dc_estimate_result er;
                assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &er), DC_OK);
                for (int c = 0; c < 3; ++c) {
                    const double e = er.radiance[c] / ref[i][j][c] - 1.0;
                    sq += e * e;
                    dct_running_add(&rel, e);
                }
            }
        }
    }
    error_stats s = {sqrt(sq / (double)rel.n), rel.mean, dct_running_se(&rel)};
    return s;
}

static void references(const light_rig *rig, double ref[GRID][GRID][3])
{
    for (int i = 0; i < GRID; ++i)
        for (int j = 0; j < GRID; ++j)
            for (int c = 0; c < 3; ++c) {
                pixel_point q = {rig, -1.0 + 2.0 * (i + 0.5) / GRID, -1.0 + 2.0 * (j + 0.5) / GRID, c};
                /* The shadow length has kinks in z where the light's path
                 * leaves through another face: many small panels. */
                ref[i][j][c] = dct_gauss_legendre(pixel_integrand, &q, 0.0, 1.0, 16, 64);
            }
}

static dc_context *slab_context(void)
{
    dc_context *ctx = dct_context_new(NULL);
    const float ss[3] = {(float)sigma_s[0], (float)sigma_s[1], (float)sigma_s[2]};
    const float sa[3] = {(float)sigma_a[0], (float)sigma_a[1], (float)sigma_a[2]};
    const float lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    dct_homogeneous(ctx, ss, sa, NULL, 0.0f, lo, hi);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    return ctx;
}

/* Least-squares slope of log(err) against log(L). */
static double loglog_slope(const uint32_t *L, const double *err, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) {
        const double x = log((double)L[i]), y = log(err[i]);
        sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void test_error_slope_with_point_lights(void **state)
{
    (void)state;
    dc_context *ctx = slab_context();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    static const uint32_t Ls[5] = {8, 32, 128, 512, 2048};
    static const int counts[3] = {1, 2, 8};
    static double ref[GRID][GRID][3];
    for (int n = 0; n < 3; ++n) {
        const light_rig rig = make_rig(counts[n], 0);
        references(&rig, ref);
        double err[5];
        for (int k = 0; k < 5; ++k) {
            const error_stats s = measure(ctx, seg, &rig, Ls[k], 8, ref);
            err[k] = s.rms;
            print_message("%d point light%s, L %4u: relative RMS error %.3e, mean %+.2e +- %.2e\n", counts[n],
                          counts[n] > 1 ? "s" : " ", (unsigned)Ls[k], s.rms, s.mean, s.se);
            assert_true(fabs(s.mean) <= 4.0 * s.se + 1e-6);
        }
        const double slope = loglog_slope(Ls, err, 5);
        print_message("%d point light%s: slope of the error in L %.2f\n", counts[n], counts[n] > 1 ? "s" : "", slope);
        assert_true(slope <= -1.2);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

static void test_distant_lights_split_exactly(void **state)
{
    (void)state;
    dc_context *ctx = slab_context();
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    static double ref[GRID][GRID][3];
    static const int counts[3] = {1, 2, 8};
    for (int n = 0; n < 3; ++n) {
        const light_rig rig = make_rig(counts[n], 1);
        references(&rig, ref);
        const error_stats s = measure(ctx, seg, &rig, 1024, 1, ref);
        print_message("%d distant light%s, L 1024: relative RMS error %.2e\n", counts[n], counts[n] > 1 ? "s" : " ",
                      s.rms);
        assert_true(s.rms < 1e-4);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/*==== Equiangular sampling =================================================*/

/* A point light of intensity I (radiance I / r^2), or a spot light with a
 * hard cone of half-angle acos(cos_cone) around axis (the direction the
 * light travels). */
typedef struct lamp {
    double pos[3], intensity;
    double axis[3], cos_cone; /* cos_cone < -1: a point light */
} lamp;

static int lamp_sample(void *user, const float P[3], const float u[3], dc_light_sample *out)
{
    (void)u;
    const lamp *l = (const lamp *)user;
    double d[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) d[k] = l->pos[k] - P[k], r2 += d[k] * d[k];
    const double r = sqrt(r2);
    if (l->cos_cone >= -1.0 && -(d[0] * l->axis[0] + d[1] * l->axis[1] + d[2] * l->axis[2]) / r < l->cos_cone)
        return 0;
    for (int k = 0; k < 3; ++k) out->dir[k] = (float)(d[k] / r);
    out->distance = (float)r;
    for (int k = 0; k < 3; ++k) out->radiance[k] = (float)(l->intensity / r2);
    return 1;
}

typedef struct lamp_point {
    const lamp *l;
    double org[3], dir[3];
    double sigma_s, sigma_t;
} lamp_point;

/* In-scattered radiance density at t along the ray: the lamp's light at
 * x(t), through the fog box [-1, 1]^2 x [0, 1], isotropic phase. */
static double lamp_integrand(double t, void *user)
{
    const lamp_point *q = (const lamp_point *)user;
    const lamp *l = q->l;
    double x[3], d[3], r2 = 0.0;
    for (int k = 0; k < 3; ++k) x[k] = q->org[k] + t * q->dir[k];
    const double lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    double inside0 = 0.0, inside1 = 0.0;
    if (!dct_ray_box(q->org, q->dir, lo, hi, &inside0, &inside1) || t < inside0 || t > inside1) return 0.0;
    for (int k = 0; k < 3; ++k) d[k] = l->pos[k] - x[k], r2 += d[k] * d[k];
    const double r = sqrt(r2);
    for (int k = 0; k < 3; ++k) d[k] /= r;
    if (l->cos_cone >= -1.0 && -(d[0] * l->axis[0] + d[1] * l->axis[1] + d[2] * l->axis[2]) < l->cos_cone) return 0.0;
    const double view = exp(-q->sigma_t * (t - inside0));
    const double shadow = exp(-q->sigma_t * inside_length(x, d, r));
    return q->sigma_s / (4.0 * DCT_PI) * l->intensity / r2 * shadow * view;
}

/* Mean and variance of the estimates of one pixel ray over n seeds. */
static void lamp_estimates(dc_context *ctx, dc_segments *seg, const lamp *l, const dc_ray *ray,
                           dc_distance_sampling technique, int n, double *mean, double *variance)
{
    dc_estimate_options eo;
    dc_estimate_options_init(&eo);
    eo.light = lamp_sample;
    eo.light_user = (void *)l;
    eo.light_samples = 4;
    eo.distance_sampling = technique;
    dct_running r = {0, 0, 0};
    dc_ray rr = *ray;
    for (int i = 0; i < n; ++i) {
        rr.seed = 0x51ed27u * (uint64_t)(i + 1);
        dc_estimate_result er;
        assert_int_equal(dc_estimate(ctx, &rr, &eo, seg, &er), DC_OK);
        dct_running_add(&r, er.radiance[1]);
    }
    *mean = r.mean;
    *variance = r.n > 1 ? r.m2 / (double)(r.n - 1) : 0.0;
}

static dc_context *fog_context(double sigma_s_fog, double sigma_a_fog)
{
    dc_context *ctx = dct_context_new(NULL);
    const float ss[3] = {(float)sigma_s_fog, (float)sigma_s_fog, (float)sigma_s_fog};
    const float sa[3] = {(float)sigma_a_fog, (float)sigma_a_fog, (float)sigma_a_fog};
    const float lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    dct_homogeneous(ctx, ss, sa, NULL, 0.0f, lo, hi);
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    return ctx;
}

/* Rays through thin fog past a point light inside the fog, at its edge and
 * outside: both techniques agree with the quadrature; equiangular MIS has
 * far less variance where the ray passes near the light. */
static void test_equiangular_point_light(void **state)
{
    (void)state;
    const double ss = 0.3, sa = 0.05;
    dc_context *ctx = fog_context(ss, sa);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    static const double where[3][3] = {{0.0, 0.05, 0.5}, {1.0, 0.05, 0.5}, {1.6, 0.05, 0.5}};
    static const char *const names[3] = {"inside", "at the edge", "outside"};
    for (int w = 0; w < 3; ++w) {
        lamp l = {{where[w][0], where[w][1], where[w][2]}, 1.0, {0, 0, 0}, -2.0};
        /* Rays along +z at x passing 0.05 .. 0.4 from the light. */
        static const double xs[3] = {0.05, 0.15, 0.4};
        for (int p = 0; p < 3; ++p) {
            const double x = where[w][0] > 0.9 ? 0.95 - xs[p] : where[w][0] + xs[p];
            lamp_point q = {&l, {x, 0.0, -1.0}, {0.0, 0.0, 1.0}, ss, ss + sa};
            const double want = dct_gauss_legendre(lamp_integrand, &q, 1.0, 2.0, 16, 256);
            dc_ray ray = dct_ray((float)x, 0.0f, -1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 4.0f, 0);
            double m_sc, v_sc, m_eq, v_eq;
            const int n = 4000;
            lamp_estimates(ctx, seg, &l, &ray, DC_DISTANCE_SCATTER, n, &m_sc, &v_sc);
            lamp_estimates(ctx, seg, &l, &ray, DC_DISTANCE_EQUIANGULAR, n, &m_eq, &v_eq);
            const double se_sc = sqrt(v_sc / n), se_eq = sqrt(v_eq / n);
            print_message("light %-11s ray %.2f away: quadrature %.5f, sigma_s T %.5f (%+.1f SE), "
                          "equiangular MIS %.5f (%+.1f SE), variance ratio %.1f\n",
                          names[w], fabs(x - where[w][0]), want, m_sc, (m_sc - want) / se_sc, m_eq,
                          (m_eq - want) / se_eq, v_sc / v_eq);
            assert_true(fabs(m_sc - want) <= 4.0 * se_sc + 1e-6 * want);
            assert_true(fabs(m_eq - want) <= 4.0 * se_eq + 1e-6 * want);
            if (w == 0 && p == 0) assert_true(v_sc > 4.0 * v_eq); /* the case it exists for */
        }
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* A narrow spot light inside the fog, shining across the rays: its cone
 * cuts a bright shaft out of each ray. */
static void test_equiangular_spot_light(void **state)
{
    (void)state;
    const double ss = 0.3, sa = 0.05;
    dc_context *ctx = fog_context(ss, sa);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    /* At (-0.9, 0, 0.5) pointing along +x, 10 degrees half-angle. */
    lamp l = {{-0.9, 0.0, 0.5}, 2.0, {1.0, 0.0, 0.0}, cos(10.0 * DCT_PI / 180.0)};
    static const double xs[3] = {-0.7, -0.3, 0.4};
    for (int p = 0; p < 3; ++p) {
        lamp_point q = {&l, {xs[p], 0.01, -1.0}, {0.0, 0.0, 1.0}, ss, ss + sa};
        const double want = dct_gauss_legendre(lamp_integrand, &q, 1.0, 2.0, 16, 512);
        dc_ray ray = dct_ray((float)xs[p], 0.01f, -1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 4.0f, 0);
        double m_sc, v_sc, m_eq, v_eq;
        const int n = 6000;
        lamp_estimates(ctx, seg, &l, &ray, DC_DISTANCE_SCATTER, n, &m_sc, &v_sc);
        lamp_estimates(ctx, seg, &l, &ray, DC_DISTANCE_EQUIANGULAR, n, &m_eq, &v_eq);
        const double se_sc = sqrt(v_sc / n), se_eq = sqrt(v_eq / n);
        print_message("spot, ray at x %+.1f: quadrature %.5f, sigma_s T %.5f (%+.1f SE), equiangular MIS %.5f "
                      "(%+.1f SE), variance ratio %.1f\n",
                      xs[p], want, m_sc, (m_sc - want) / se_sc, m_eq, (m_eq - want) / se_eq, v_sc / v_eq);
        assert_true(fabs(m_sc - want) <= 4.0 * se_sc + 1e-6 * want);
        assert_true(fabs(m_eq - want) <= 4.0 * se_eq + 1e-6 * want);
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/*==== MIS with phase sampling ==============================================*/

/* A sphere light of radiance Le on the axis of the ray, far behind the fog:
 * light sampling draws directions uniformly in the cone it subtends, with
 * pdf 1 / (2 pi (1 - cos_max)); light_pdf finds the sphere along a
 * direction. */
typedef struct sphere_lamp {
    double centre[3], radius, radiance;
} sphere_lamp;

static double cone_cos(const sphere_lamp *s, const float P[3], double axis[3], double *dist)
{
    double d2 = 0.0;
    for (int k = 0; k < 3; ++k) axis[k] = s->centre[k] - P[k], d2 += axis[k] * axis[k];
    *dist = sqrt(d2);
    for (int k = 0; k < 3; ++k) axis[k] /= *dist;
    return sqrt(1.0 - s->radius * s->radius / d2);
}

/* Distance along the unit dir from P to the sphere, or -1. */
static double sphere_hit(const sphere_lamp *s, const float P[3], const double dir[3])
{
    double oc[3], b = 0.0, c = -s->radius * s->radius;
    for (int k = 0; k < 3; ++k) oc[k] = P[k] - s->centre[k], b += oc[k] * dir[k], c += oc[k] * oc[k];
    const double disc = b * b - c;
    if (disc < 0.0) return -1.0;
    const double t = -b - sqrt(disc);
    return t > 0.0 ? t : -1.0;
}

static int sphere_sample(void *user, const float P[3], const float u[3], dc_light_query *out)
{
    const sphere_lamp *s = (const sphere_lamp *)user;
    double axis[3], dist;
    const double cos_max = cone_cos(s, P, axis, &dist);
    const double cos_t = 1.0 - u[1] * (1.0 - cos_max), sin_t = sqrt(fmax(0.0, 1.0 - cos_t * cos_t));
    const double phi = 2.0 * DCT_PI * u[2];
    /* A basis around the axis. */
    double t1[3] = {0, 0, 0}, t2[3];
    t1[fabs(axis[0]) < 0.9 ? 0 : 1] = 1.0;
    double dt = t1[0] * axis[0] + t1[1] * axis[1] + t1[2] * axis[2], n1 = 0.0;
    for (int k = 0; k < 3; ++k) t1[k] -= dt * axis[k], n1 += t1[k] * t1[k];
    for (int k = 0; k < 3; ++k) t1[k] /= sqrt(n1);
    t2[0] = axis[1] * t1[2] - axis[2] * t1[1], t2[1] = axis[2] * t1[0] - axis[0] * t1[2],
    t2[2] = axis[0] * t1[1] - axis[1] * t1[0];
    double dir[3];
    for (int k = 0; k < 3; ++k) dir[k] = cos_t * axis[k] + sin_t * (cos(phi) * t1[k] + sin(phi) * t2[k]);
    const double hit = sphere_hit(s, P, dir);
    for (int k = 0; k < 3; ++k) out->dir[k] = (float)dir[k];
    out->distance = (float)(hit > 0.0 ? hit : dist);
    out->radiance[0] = out->radiance[1] = out->radiance[2] = (float)s->radiance;
    out->pdf = (float)(1.0 / (2.0 * DCT_PI * (1.0 - cos_max)));
    return 1;
}

static int sphere_pdf(void *user, const float P[3], const float dir[3], dc_light_query *out)
{
    const sphere_lamp *s = (const sphere_lamp *)user;
    const double d[3] = {dir[0], dir[1], dir[2]};
    const double hit = sphere_hit(s, P, d);
    if (!(hit > 0.0)) return 0;
    double axis[3], dist;
    const double cos_max = cone_cos(s, P, axis, &dist);
    memcpy(out->dir, dir, sizeof out->dir);
    out->distance = (float)hit;
    out->radiance[0] = out->radiance[1] = out->radiance[2] = (float)s->radiance;
    out->pdf = (float)(1.0 / (2.0 * DCT_PI * (1.0 - cos_max)));
    return 1;
}

typedef struct cone_point {
    const sphere_lamp *s;
    double g, sigma_s, sigma_t;
} cone_point;

/* The ray along +z from z = -1 on the sphere's axis, through fog at z in
 * [0, 1] that casts no shadow: at depth z the light is the cone integral of
 * HG, 2 pi int_{cos_max}^1 p(mu) dmu, in closed form. */
static double cone_integrand(double z, void *user)
{
    const cone_point *q = (const cone_point *)user;
    const double dz = q->s->centre[2] - z, cos_max = sqrt(1.0 - q->s->radius * q->s->radius / (dz * dz));
    const double g = q->g;
    /* int p_HG dOmega over mu in [c, 1] = (1 - g^2) / (2 g) [1/sqrt(1 + g^2 - 2 g mu)] from c to 1. */
    const double F = (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 - g) - 1.0 / sqrt(1.0 + g * g - 2.0 * g * cos_max));
    return q->sigma_s * exp(-q->sigma_t * z) * q->s->radiance * F;
}

static void test_mis_with_phase_sampling(void **state)
{
    (void)state;
    const double ss = 0.5, sa = 0.1, g = 0.9;
    dc_context *ctx = dct_context_new(NULL);
    const float fs[3] = {(float)ss, (float)ss, (float)ss}, fa[3] = {(float)sa, (float)sa, (float)sa};
    const float lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    dc_volume *v = dct_homogeneous(ctx, fs, fa, NULL, (float)g, lo, hi);
    assert_int_equal(dc_volume_set_visibility(v, DC_VISIBLE_CAMERA), DC_OK); /* no shadows: a closed form */
    assert_int_equal(dc_context_commit(ctx), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(ctx, &seg), DC_OK);
    sphere_lamp lamp_s = {{0.0, 0.0, 3.0}, 1.5, 2.0}; /* subtends 30 degrees half-angle from z = 0 */
    cone_point q = {&lamp_s, g, ss, ss + sa};
    const double want = dct_gauss_legendre(cone_integrand, &q, 0.0, 1.0, 16, 16);
    double mean[2], var[2];
    for (int mis = 0; mis < 2; ++mis) {
        dc_estimate_options eo;
        dc_estimate_options_init(&eo);
        eo.light_sample = sphere_sample;
        eo.light_pdf = mis ? sphere_pdf : NULL;
        eo.light_user = &lamp_s;
        eo.light_samples = 2;
        dct_running r = {0, 0, 0};
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            dc_ray ray = dct_ray(0.0f, 0.0f, -1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 2.5f, 777u + (uint64_t)i);
            dc_estimate_result er;
            assert_int_equal(dc_estimate(ctx, &ray, &eo, seg, &er), DC_OK);
            dct_running_add(&r, er.radiance[0]);
        }
        mean[mis] = r.mean;
        var[mis] = r.m2 / (double)(r.n - 1);
        const double se = sqrt(var[mis] / n);
        print_message("sphere light, HG g 0.9, %s: %.5f +- %.5f, closed form %.5f (%+.1f SE)\n",
                      mis ? "light + phase sampling (MIS)" : "light sampling alone     ", mean[mis], se, want,
                      (mean[mis] - want) / se);
        assert_true(fabs(mean[mis] - want) <= 4.0 * se + 1e-6 * want);
    }
    print_message("variance: light sampling alone / MIS = %.1f\n", var[0] / var[1]);
    assert_true(var[0] > 3.0 * var[1]);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
}

/* The public Sobol points: one per stratum of 2^-m in every dimension for
 * the first 2^m points, a (0, m, 2)-net in dimensions 0 and 1, uniform
 * means, and 0 past the table. */
static void test_public_sobol_points(void **state)
{
    (void)state;
    const uint32_t m = 8, n = 1u << m;
    for (uint32_t scramble = 1; scramble < 4; ++scramble) {
        for (uint32_t d = 0; d < DC_SOBOL_MAX_DIMS; ++d) {
            unsigned hit[256] = {0};
            double mean = 0.0;
            for (uint32_t i = 0; i < n; ++i) {
                const float u = dc_random_sobol(scramble, i, d);
                assert_true(u >= 0.0f && u < 1.0f);
                hit[(uint32_t)(u * n)]++;
                mean += u / n;
            }
            for (uint32_t k = 0; k < n; ++k) assert_int_equal(hit[k], 1);
            DCT_ASSERT_CLOSE(mean, 0.5, 0.0, 1.0 / n);
        }
        /* Elementary intervals of dimensions 0 and 1: 2^a x 2^(m - a). */
        for (uint32_t a = 0; a <= m; ++a) {
            unsigned cells[256] = {0};
            for (uint32_t i = 0; i < n; ++i) {
                const uint32_t x = (uint32_t)(dc_random_sobol(scramble, i, 0) * (1u << a));
                const uint32_t y = (uint32_t)(dc_random_sobol(scramble, i, 1) * (1u << (m - a)));
                cells[x * (1u << (m - a)) + y]++;
            }
            for (uint32_t k = 0; k < n; ++k) assert_int_equal(cells[k], 1);
        }
    }
    assert_true(dc_random_sobol(1, 5, DC_SOBOL_MAX_DIMS) == 0.0f);
    assert_true(dc_random_sobol(1, 5, 2) != dc_random_sobol(2, 5, 2)); /* the scramble matters */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_slope_with_point_lights),
        cmocka_unit_test(test_distant_lights_split_exactly),
        cmocka_unit_test(test_public_sobol_points),
        cmocka_unit_test(test_equiangular_point_light),
        cmocka_unit_test(test_equiangular_spot_light),
        cmocka_unit_test(test_mis_with_phase_sampling),
    };
    return cmocka_run_group_tests_name("lights", tests, NULL, NULL);
}
