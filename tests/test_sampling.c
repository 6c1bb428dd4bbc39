/*
 * test_sampling.c - the distance pdf of a march record and its sampler, and
 * the Henyey-Greenstein phase function and its sampler.
 *
 * The pdf must integrate to one and be proportional to the channel average
 * of sigma_s T; 10^6 drawn distances must fit it (chi-square at a fixed
 * seed); drawn samples must carry the exact pdf, transmittance and weights,
 * E[weight_c] must be the per-channel scatter probability, and the map from
 * u to t must be the monotone inverse of the CDF.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "quadrature.h"
#include "test_shaders.h"
#include "test_support.h"

/* Reject a fit when its chi-square p-value is below this (the seeds are
 * fixed, so a pass or a failure repeats). */
#define P_VALUE_MIN 1e-3
#define N_DRAWS 1000000

/* A chromatic homogeneous medium: the three channels decay at very different
 * rates, so the pdf is a true mixture of exponentials. */
static const float SS[3] = {0.3f, 1.2f, 2.5f};
static const float SA[3] = {0.4f, 0.1f, 0.6f};

typedef struct scene {
    dc_context *ctx;
    dc_segments *seg;
} scene;

static void scene_commit(scene *s)
{
    if (dc_context_commit(s->ctx) != DC_OK) fail_msg("commit: %s", dc_context_last_error_message(s->ctx));
    assert_int_equal(dc_segments_create(s->ctx, &s->seg), DC_OK);
}

static void scene_free(scene *s)
{
    dc_segments_destroy(s->seg);
    dc_context_destroy(s->ctx);
}

static void march(scene *s, const dc_ray *ray, dc_jitter jitter)
{
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.jitter = jitter;
    if (dc_march(s->ctx, ray, &opt, s->seg) != DC_OK)
        fail_msg("dc_march: %s", dc_segments_last_error_message(s->seg));
}

/* The chromatic slab crossed for t in [2, 4] along +x from x = -3. */
static scene chromatic_slab(void)
{
    scene s = {dct_context_new(NULL), NULL};
    dct_homogeneous(s.ctx, SS, SA, NULL, 0.0f, NULL, NULL);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 10.0f, 1);
    march(&s, &ray, DC_JITTER_PER_STEP);
    return s;
}

/* The smooth heterogeneous field on an oblique ray, at step midpoints: a
 * record of some fifty segments. */
static scene smooth_record(void)
{
    scene s = {dct_context_new(NULL), NULL};
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(s.ctx, "test_smooth", &vol), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density", 1.5f), DC_OK);
    scene_commit(&s);
    dc_ray ray = dct_ray(-3.0f, 0.3f, -0.2f, 1.0f, 0.05f, 0.1f, 0.0f, 10.0f, 1);
    march(&s, &ray, DC_JITTER_MIDPOINT);
    assert_true(dc_segments_count(s.seg) >= 20);
    return s;
}

/* Closed forms of the chromatic slab, d = t - 2 clipped to [0, 2]. */
static double slab_sigma_t(int c) { return (double)SS[c] + SA[c]; }

static double slab_mass(int c, double d) /* integral of sigma_s,c T_c over the first d */
{
    return SS[c] / slab_sigma_t(c) * (1.0 - exp(-slab_sigma_t(c) * d));
}

static double slab_probability(void)
{
    return (slab_mass(0, 2.0) + slab_mass(1, 2.0) + slab_mass(2, 2.0)) / 3.0;
}

static double slab_cdf(double t)
{
    double d = fmin(fmax(t - 2.0, 0.0), 2.0);
    return (slab_mass(0, d) + slab_mass(1, d) + slab_mass(2, d)) / 3.0 / slab_probability();
}

static double slab_pdf(double t)
{
    if (t <= 2.0 || t >= 4.0) return 0.0;
    double f = 0.0;
    for (int c = 0; c < 3; ++c) f += SS[c] * exp(-slab_sigma_t(c) * (t - 2.0)) / 3.0;
    return f / slab_probability();
}

/*==== The pdf ==============================================================*/

static double pdf_of_record(double t, void *user) { return dc_segments_pdf((const dc_segments *)user, (float)t); }

/* Integral of dc_segments_pdf over the record: segment by segment (the pdf
 * jumps at segment ends), checking that the gaps carry no density. */
static double integrate_record_pdf(dc_segments *seg)
{
    double total = 0.0, last = 0.0;
    uint32_t n = dc_segments_count(seg);
    for (uint32_t i = 0; i < n; ++i) {
        dc_segment s;
        assert_int_equal(dc_segments_get(seg, i, &s), DC_OK);
        if (s.t0 > last + 1e-4) assert_true(dc_segments_pdf(seg, (float)(0.5 * (last + s.t0))) == 0.0f);
        total += dct_gauss_legendre(pdf_of_record, seg, s.t0, s.t1, 12, 1);
        last = s.t1;
    }
    return total;
}

static void test_pdf_integrates_to_one(void **state)
{
    (void)state;
    scene slab = chromatic_slab();
    DCT_ASSERT_CLOSE(integrate_record_pdf(slab.seg), 1.0, 1e-5, 0.0);
    /* Outside the medium the density is zero. */
    assert_true(dc_segments_pdf(slab.seg, 1.0f) == 0.0f);
    assert_true(dc_segments_pdf(slab.seg, 6.0f) == 0.0f);
    scene_free(&slab);

    scene smooth = smooth_record();
    DCT_ASSERT_CLOSE(integrate_record_pdf(smooth.seg), 1.0, 1e-5, 0.0);
    scene_free(&smooth);
}

/* pdf(t) = mean_c sigma_s,c T_c(t) / P with P the closed-form probability. */
static void test_pdf_and_probability_closed_form(void **state)
{
    (void)state;
    scene s = chromatic_slab();
    DCT_ASSERT_CLOSE(dc_segments_scatter_probability(s.seg), slab_probability(), 1e-6, 0.0);
    for (double t = 2.01; t < 4.0; t += 0.0625) DCT_ASSERT_CLOSE(dc_segments_pdf(s.seg, (float)t), slab_pdf(t), 2e-6, 0.0);
    scene_free(&s);
}

/* Every analytic query of a heterogeneous record agrees with the same
 * integrals done here in double from the recorded segments. */
static void test_record_queries_match_its_segments(void **state)
{
    (void)state;
    scene s = smooth_record();
    uint32_t n = dc_segments_count(s.seg);
    double tau[3] = {0, 0, 0}, P = 0.0, Le[3] = {0, 0, 0};
    dc_segment *segs = calloc(n, sizeof *segs);
    assert_non_null(segs);
    for (uint32_t i = 0; i < n; ++i) {
        dc_segment *sg = &segs[i];
        assert_int_equal(dc_segments_get(s.seg, i, sg), DC_OK);
        double len = (double)sg->t1 - sg->t0;
        for (int c = 0; c < 3; ++c) {
            double st = (double)sg->sigma_s[c] + sg->sigma_a[c], T0 = exp(-tau[c]);
            DCT_ASSERT_CLOSE(sg->tau0[c], tau[c], 1e-5, 1e-7);
            P += sg->sigma_s[c] * T0 * (1.0 - exp(-st * len)) / st / 3.0;
            Le[c] += sg->emission[c] * T0 * (1.0 - exp(-st * len)) / st;
            tau[c] += st * len;
        }
    }
    DCT_ASSERT_CLOSE(dc_segments_scatter_probability(s.seg), P, 1e-5, 0.0);
    float le[3], T[3];
    dc_segments_emission(s.seg, le);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(le[c], Le[c], 1e-5, 1e-9);
    dc_segments_transmittance(s.seg, 10.0f, T);
    for (int c = 0; c < 3; ++c) DCT_ASSERT_CLOSE(T[c], exp(-tau[c]), 1e-5, 0.0);
    /* Inside a segment, pdf and T follow its exponential. */
    for (uint32_t i = 0; i < n; i += 3) {
        const dc_segment *sg = &segs[i];
        double t = sg->t0 + 0.37 * ((double)sg->t1 - sg->t0), f = 0.0;
        dc_segments_transmittance(s.seg, (float)t, T);
        for (int c = 0; c < 3; ++c) {
            double st = (double)sg->sigma_s[c] + sg->sigma_a[c];
            double Tc = exp(-(sg->tau0[c] + st * (t - sg->t0)));
            DCT_ASSERT_CLOSE(T[c], Tc, 1e-5, 0.0);
            f += sg->sigma_s[c] * Tc / 3.0;
        }
        DCT_ASSERT_CLOSE(dc_segments_pdf(s.seg, (float)t), f / P, 1e-5, 0.0);
    }
    free(segs);
    scene_free(&s);
}

/*==== Drawing distances ====================================================*/

/* Chi-square statistic of N_DRAWS distances in bins with edges[0..nbins]
 * against expected[i] (probabilities summing to one); returns the p-value. */
static double chi_square_fit(dc_segments *seg, const double *edges, const double *expected,
                             int nbins, uint64_t seed)
{
    long *counts = calloc((size_t)nbins, sizeof *counts);
    assert_non_null(counts);
    uint64_t rng = seed;
    for (long k = 0; k < N_DRAWS; ++k) {
        dc_distance_sample ds;
        assert_int_equal(dc_segments_sample_distance(seg, dct_rng_float(&rng), &ds), DC_OK);
        int lo = 0, hi = nbins; /* the bin holding ds.t */
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (ds.t >= edges[mid]) lo = mid;
            else hi = mid;
        }
        if (!(ds.t >= edges[0] && ds.t <= edges[nbins])) fail_msg("sample t = %g outside the medium", ds.t);
        counts[lo]++;
    }
    double chi2 = 0.0, worst = 0.0;
    for (int i = 0; i < nbins; ++i) {
        double e = expected[i] * N_DRAWS;
        assert_true(e >= 5.0); /* the chi-square approximation needs it */
        double z = (counts[i] - e) * (counts[i] - e) / e;
        chi2 += z;
        if (z > worst) worst = z;
    }
    free(counts);
    double p = dct_chi2_survival(chi2, nbins - 1);
    if (p < P_VALUE_MIN)
        print_error("chi-square %.1f with %d dof (p = %.3g, worst bin %.1f)\n", chi2, nbins - 1, p, worst);
    return p;
}

/* 64 bins over the chromatic slab, expected mass from the closed-form CDF. */
static void test_sampled_distances_fit_the_pdf_homogeneous(void **state)
{
    (void)state;
    scene s = chromatic_slab();
    enum { NB = 64 };
    double edges[NB + 1], expected[NB];
    for (int i = 0; i <= NB; ++i) edges[i] = 2.0 + 2.0 * i / NB;
    for (int i = 0; i < NB; ++i) expected[i] = slab_cdf(edges[i + 1]) - slab_cdf(edges[i]);
    double p = chi_square_fit(s.seg, edges, expected, NB, 12345);
    assert_true(p >= P_VALUE_MIN);
    scene_free(&s);
}

/* Many segments: bins are the recorded segments split in three, expected mass
 * integrated here from each segment's coefficients. */
static void test_sampled_distances_fit_the_pdf_heterogeneous(void **state)
{
    (void)state;
    scene s = smooth_record();
    uint32_t n = dc_segments_count(s.seg);
    int nb = 3 * (int)n;
    double *edges = calloc((size_t)nb + 1, sizeof *edges), *expected = calloc((size_t)nb, sizeof *expected);
    assert_true(edges && expected);
    double total = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        dc_segment sg;
        assert_int_equal(dc_segments_get(s.seg, i, &sg), DC_OK);
        if (i > 0) { /* bins must tile the record: no gaps in this field */
            dc_segment prev;
            dc_segments_get(s.seg, i - 1, &prev);
            DCT_ASSERT_CLOSE(sg.t0, prev.t1, 0.0, 1e-6);
        }
        for (int j = 0; j < 3; ++j) {
            double a = sg.t0 + ((double)sg.t1 - sg.t0) * j / 3.0, b = sg.t0 + ((double)sg.t1 - sg.t0) * (j + 1) / 3.0;
            double m = 0.0;
            for (int c = 0; c < 3; ++c) {
                double st = (double)sg.sigma_s[c] + sg.sigma_a[c];
                m += sg.sigma_s[c] * exp(-(sg.tau0[c] + st * (a - sg.t0))) * (1.0 - exp(-st * (b - a))) / st / 3.0;
            }
            edges[3 * i + j] = a;
            expected[3 * i + j] = m;
            total += m;
        }
        edges[3 * i + 3] = sg.t1;
    }
    for (int i = 0; i < nb; ++i) expected[i] /= total;
    double p = chi_square_fit(s.seg, edges, expected, nb, 777);
    assert_true(p >= P_VALUE_MIN);
    free(edges);
    free(expected);
    scene_free(&s);
}

/* The sampler inverts the CDF: F(t(u)) = u, so t(u) is monotone in u (the
 * header's promise that stratified u give stratified distances). */
static void test_sample_is_the_monotone_inverse_cdf(void **state)
{
    (void)state;
    scene s = chromatic_slab();
    enum { N = 4096 };
    float last = -1.0f, first_t = -1.0f;
    double worst = 0.0, worst_u = 0.0, drop_u = -1.0, drop_t = 0.0, drop_before = 0.0;
    for (int i = 0; i < N; ++i) {
        float u = (float)(i + 0.5) / N;
        dc_distance_sample ds;
        assert_int_equal(dc_segments_sample_distance(s.seg, u, &ds), DC_OK);
        if (ds.t < last && drop_u < 0.0) drop_u = u, drop_t = ds.t, drop_before = last;
        last = ds.t;
        double err = fabs(slab_cdf(ds.t) - u);
        if (err > worst) worst = err, worst_u = u;
    }
    dc_distance_sample ds0;
    assert_int_equal(dc_segments_sample_distance(s.seg, 0.0f, &ds0), DC_OK);
    first_t = ds0.t;
    scene_free(&s); /* before any failure: keeps the leak checker quiet */
    if (drop_u >= 0.0 || worst > 1e-5)
        fail_msg("t(u) is not the inverse CDF: max |F(t(u)) - u| = %.3g at u = %.6f; first decrease: "
                 "t(%.6f) = %.6f after %.6f",
                 worst, worst_u, drop_u, drop_t, drop_before);
    DCT_ASSERT_CLOSE(first_t, 2.0, 0.0, 1e-5);
}

/* What a drawn sample carries is exact at its t: pdf, T, coefficients and
 * weight_c = sigma_s,c T_c(t) / pdf(t). */
static void test_sample_fields_are_exact(void **state)
{
    (void)state;
    scene s = chromatic_slab();
    uint64_t rng = 99;
    for (int k = 0; k < 2000; ++k) {
        dc_distance_sample ds;
        assert_int_equal(dc_segments_sample_distance(s.seg, dct_rng_float(&rng), &ds), DC_OK);
        assert_true(ds.t >= 2.0f && ds.t <= 4.0f);
        assert_int_equal(ds.segment, 0);
        double pdf = slab_pdf(ds.t);
        DCT_ASSERT_CLOSE(ds.pdf, pdf, 2e-6, 0.0);
        DCT_ASSERT_CLOSE(ds.pdf, dc_segments_pdf(s.seg, ds.t), 1e-6, 0.0);
        for (int c = 0; c < 3; ++c) {
            double T = exp(-slab_sigma_t(c) * (ds.t - 2.0));
            DCT_ASSERT_CLOSE(ds.transmittance[c], T, 2e-6, 0.0);
            DCT_ASSERT_CLOSE(ds.sigma_s[c], SS[c], 1e-7, 0.0);
            DCT_ASSERT_CLOSE(ds.sigma_a[c], SA[c], 1e-7, 0.0);
            DCT_ASSERT_CLOSE(ds.weight[c], SS[c] * T / pdf, 4e-6, 0.0);
        }
    }
    scene_free(&s);
}

/* E[weight_c] = integral of sigma_s,c T_c = sigma_s,c / sigma_t,c (1 - exp(-sigma_t,c d)). */
static void test_expected_weight_is_channel_scatter_probability(void **state)
{
    (void)state;
    scene s = chromatic_slab();
    dct_running w[3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    uint64_t rng = 2024;
    for (int k = 0; k < 200000; ++k) {
        dc_distance_sample ds;
        assert_int_equal(dc_segments_sample_distance(s.seg, dct_rng_float(&rng), &ds), DC_OK);
        for (int c = 0; c < 3; ++c) dct_running_add(&w[c], ds.weight[c]);
    }
    for (int c = 0; c < 3; ++c) {
        double want = slab_mass(c, 2.0), se = dct_running_se(&w[c]);
        assert_true(se < 0.01 * want); /* the test resolves a 1% error */
        DCT_ASSERT_CLOSE(w[c].mean, want, 0.0, 4.0 * se);
    }
    scene_free(&s);
}

/*==== Phase function =======================================================*/

/* Float evaluation: at g = 0.95 and cos = 1 the denominator (1 - g)^2 loses
 * about 4e-5 to cancellation in 1 + g^2 - 2g, hence 1e-4. */
static void test_phase_values(void **state)
{
    (void)state;
    DCT_ASSERT_CLOSE(dc_phase_isotropic(), 1.0 / (4.0 * DCT_PI), 1e-6, 0.0);
    const float gs[] = {-0.9f, -0.4f, 0.0f, 0.3f, 0.8f, 0.95f};
    for (size_t i = 0; i < sizeof gs / sizeof gs[0]; ++i)
        for (double mu = -1.0; mu <= 1.0; mu += 0.125)
            DCT_ASSERT_CLOSE(dc_phase_hg(gs[i], (float)mu), dct_hg(gs[i], mu), 1e-4, 0.0);
}

typedef struct phase_g {
    float g;
} phase_g;

static double phase_ring(double mu, void *user)
{
    return 2.0 * DCT_PI * dc_phase_hg(((const phase_g *)user)->g, (float)mu);
}

/* Integral over the sphere is one. */
static void test_phase_is_normalised(void **state)
{
    (void)state;
    const float gs[] = {-0.7f, 0.0f, 0.5f, 0.9f};
    for (size_t i = 0; i < sizeof gs / sizeof gs[0]; ++i) {
        phase_g p = {gs[i]};
        DCT_ASSERT_CLOSE(dct_adaptive_simpson(phase_ring, &p, -1.0, 1.0, 1e-9, 40), 1.0, 1e-5, 0.0);
    }
}

/* CDF of mu = cos(theta) under HG. */
static double hg_cdf(double g, double mu)
{
    if (fabs(g) < 1e-6) return 0.5 * (mu + 1.0);
    return (1.0 - g * g) / (2.0 * g) * (1.0 / sqrt(1.0 + g * g - 2.0 * g * mu) - 1.0 / (1.0 + g));
}

/* Drawn directions: unit, pdf = phase, cos(theta) fits the HG law and the
 * azimuth is uniform (chi-square each). */
static void test_phase_sampling(void **state)
{
    (void)state;
    const float gs[] = {-0.3f, 0.0f, 0.6f};
    const float dir[3] = {0.48f, -0.6f, 0.64f}; /* unit */
    /* An orthonormal frame (b1, b2) around dir for the azimuth. */
    const double n1 = sqrt((double)dir[0] * dir[0] + (double)dir[1] * dir[1]);
    const double b1[3] = {-dir[1] / n1, dir[0] / n1, 0.0};
    const double b2[3] = {dir[1] * b1[2] - dir[2] * b1[1], dir[2] * b1[0] - dir[0] * b1[2],
                          dir[0] * b1[1] - dir[1] * b1[0]};
    enum { N = 200000, NB = 40, NPHI = 16 };
    for (size_t i = 0; i < sizeof gs / sizeof gs[0]; ++i) {
        double g = gs[i];
        long mu_counts[NB] = {0}, phi_counts[NPHI] = {0};
        uint64_t rng = 31 + i;
        for (int k = 0; k < N; ++k) {
            float u1 = dct_rng_float(&rng), u2 = dct_rng_float(&rng), out[3];
            float pdf = dc_phase_hg_sample(gs[i], dir, u1, u2, out);
            double len = sqrt((double)out[0] * out[0] + (double)out[1] * out[1] + (double)out[2] * out[2]);
            DCT_ASSERT_CLOSE(len, 1.0, 1e-5, 0.0);
            double mu = (out[0] * dir[0] + out[1] * dir[1] + out[2] * dir[2]) / len;
            if (k < 1000) DCT_ASSERT_CLOSE(pdf, dct_hg(g, mu), 1e-4, 0.0);
            int b = (int)((mu + 1.0) * 0.5 * NB);
            mu_counts[b < 0 ? 0 : b >= NB ? NB - 1 : b]++;
            double phi = atan2(out[0] * b2[0] + out[1] * b2[1] + out[2] * b2[2],
                               out[0] * b1[0] + out[1] * b1[1] + out[2] * b1[2]);
            int bp = (int)((phi + DCT_PI) / (2.0 * DCT_PI) * NPHI);
            phi_counts[bp < 0 ? 0 : bp >= NPHI ? NPHI - 1 : bp]++;
        }
        double chi_mu = 0.0, chi_phi = 0.0;
        for (int b = 0; b < NB; ++b) {
            double e = N * (hg_cdf(g, -1.0 + 2.0 * (b + 1) / NB) - hg_cdf(g, -1.0 + 2.0 * b / NB));
            chi_mu += (mu_counts[b] - e) * (mu_counts[b] - e) / e;
        }
        for (int b = 0; b < NPHI; ++b) {
            double e = (double)N / NPHI;
            chi_phi += (phi_counts[b] - e) * (phi_counts[b] - e) / e;
        }
        double p_mu = dct_chi2_survival(chi_mu, NB - 1), p_phi = dct_chi2_survival(chi_phi, NPHI - 1);
        if (p_mu < P_VALUE_MIN || p_phi < P_VALUE_MIN)
            fail_msg("g = %g: cos(theta) chi-square %.1f (p %.3g), azimuth %.1f (p %.3g)", g, chi_mu,
                     p_mu, chi_phi, p_phi);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pdf_integrates_to_one),
        cmocka_unit_test(test_pdf_and_probability_closed_form),
        cmocka_unit_test(test_record_queries_match_its_segments),
        cmocka_unit_test(test_sampled_distances_fit_the_pdf_homogeneous),
        cmocka_unit_test(test_sampled_distances_fit_the_pdf_heterogeneous),
        cmocka_unit_test(test_sample_is_the_monotone_inverse_cdf),
        cmocka_unit_test(test_sample_fields_are_exact),
        cmocka_unit_test(test_expected_weight_is_channel_scatter_probability),
        cmocka_unit_test(test_phase_values),
        cmocka_unit_test(test_phase_is_normalised),
        cmocka_unit_test(test_phase_sampling),
    };
    return cmocka_run_group_tests_name("sampling", tests, NULL, NULL);
}
