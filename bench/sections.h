/*
 * sections.h - the seven parts of the benchmark. Each prints its table to
 * stdout, writes its rows to results.csv and adds its figures to the
 * summary line. @return 0 on success, non-zero when it could not run.
 */
#ifndef BENCH_SECTIONS_H
#define BENCH_SECTIONS_H

#include "results.h"
#include "scene.h"

/* Options shared by every section. */
typedef struct bench_options {
    bench_paths paths;
    int quick;          /* smaller sweeps, for a fast check of the harness */
    int threads;        /* threads used to build references */
    const char *regimes; /* equal-error regimes to run, e.g. "abcde" */
    int guide_points;    /* K of the guided decoupled sweep; 0 skips that sweep */
    float guide_rate;    /* its guide step rate (relative to the shadow step rate) */
    const char *estimators; /* equal-error sweeps to run (comma-separated names); NULL: all */
    int shadow_urm;      /* equal error: also sweep plain decoupled and brute force with their
                            shadow rays by unbiased ray marching (default 1) */
} bench_options;

int section_scaling(const bench_options *opt, results *res);
int section_equal_error(const bench_options *opt, results *res);
int section_overhead(const bench_options *opt, results *res);
int section_batching(const bench_options *opt, results *res);
int section_threads(const bench_options *opt, results *res);
int section_dense_copy(const bench_options *opt, results *res);
int section_batch(const bench_options *opt, results *res);
int section_shadow(const bench_options *opt, results *res);
int section_depth(const bench_options *opt, results *res);
/* The Mitsuba 3 integrator against Mitsuba's volpath at equal error
 * (bench/mitsuba_bench.py): summary keys mitsuba_speedup_ss, _ms. */
int section_mitsuba(const bench_options *opt, results *res);

#endif
