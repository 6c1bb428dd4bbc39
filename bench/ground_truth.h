/*
 * ground_truth.h - the reference image of an equal-error regime, and the
 * check of that reference against the unbiased estimator.
 *
 * The reference is decoupled marching at a fine step with many light
 * samples (the brief allows a fine-step marcher; the unbiased tracker is
 * about twenty times less efficient on these scenes, so a reference from
 * it alone would take hours). Its bias is then measured against the
 * unbiased estimator (DC_ESTIMATOR_REFERENCE; its paths continue by the
 * library's free flight, dc_free_flight), run to a noise of about 1%.
 * A regime may take the unbiased estimator as its reference instead
 * (ref_unbiased: multiple scattering, where it is affordable), which then
 * needs no check.
 * Both are rendered as independent replicas, whose spread gives an honest
 * noise figure even though samples inside a replica are stratified.
 * Both are cached under the output folder, keyed by every number that
 * defines the regime.
 */
#ifndef BENCH_GROUND_TRUTH_H
#define BENCH_GROUND_TRUTH_H

#include "image.h"
#include "regimes.h"
#include "scene.h"
#include "sections.h"

typedef struct ground_truth {
    image ref;            /* what every estimate is scored against */
    image check;          /* the unbiased estimator (when has_check) */
    int has_check;        /* 0 when the reference is the unbiased estimator itself */
    double ref_noise, check_noise; /* relative standard errors */
    double mean_bias;     /* (mean(ref) - mean(check)) / mean(check) */
    double mean_bias_error; /* standard error of mean_bias */
    double rms_bias;      /* RMS of ref - check with both noises removed, relative */
    double rms_bias_bound; /* rms_bias with two standard errors of its estimate added:
                              the reference's own error, at the most */
    double ref_seconds, check_seconds; /* wall time it took to build them */
    int cached;           /* read from the cache */
} ground_truth;

/*! ground_truth_get() : load the regime's reference and check from the
 *  cache, or build them (on opt->threads threads) and save them.
 *  @return 1 on success. */
int ground_truth_get(const bench_options *opt, const regime *g, const scene *sc, ground_truth *gt);

/*! ground_truth_compare() : the mean_bias, rms_bias and rms_bias_bound
 *  of gt->ref against gt->check (both with var_mean set). */
void ground_truth_compare(ground_truth *gt);

void ground_truth_destroy(ground_truth *gt);

#endif
