/*
 * sweep.h - finding the cheapest way for one estimator to reach an error
 * level: a set of configurations (step rate, L, jitter), each rendered
 * progressively as a chain of checkpoints (rays per pixel doubling, or L
 * doubling where rays per pixel are fixed), each checkpoint scored against
 * the reference. Chains that can no longer beat the best time found for
 * any error level still open to them are dropped, so the sweep spends its
 * budget near the frontier.
 */
#ifndef BENCH_SWEEP_H
#define BENCH_SWEEP_H

#include <stdint.h>

#include "image.h"
#include "regimes.h"
#include "render.h"
#include "scene.h"

#define SWEEP_LEVELS 3
#define SWEEP_MAX_CHAINS 64
#define SWEEP_MAX_CHECKPOINTS 16

/* The error levels (RMSE / mean) whose times are reported. */
extern const double sweep_levels[SWEEP_LEVELS];

typedef struct checkpoint {
    double seconds; /* thread CPU time of the render up to here */
    double rmse;    /* relative to the reference mean */
    uint32_t rpp, L;
} checkpoint;

typedef enum chain_end { END_RUNNING, END_PLATEAU, END_CAP, END_BEATEN, END_BUDGET, END_FIXED } chain_end;

typedef struct chain {
    render_settings rs;
    int grow_L;        /* checkpoints double L; otherwise rays per pixel */
    checkpoint cp[SWEEP_MAX_CHECKPOINTS];
    int count;
    chain_end end;
    image img;         /* while running: the samples so far */
    double seconds;    /* while running: CPU time so far */
} chain;

/* Where an estimator first reaches a level. */
typedef struct level_time {
    double seconds;     /* INFINITY when never reached */
    int extrapolated;   /* from the last checkpoint with error ~ time^-1/2 */
    int chain;          /* index, -1 if none */
    double rpp;         /* rays per pixel at the crossing (interpolated) */
    uint32_t L;
} level_time;

typedef struct sweep {
    const regime *g;
    const scene *sc;
    const image *ref;
    int jobs;            /* chains rendered at once (one thread each) */
    double budget;       /* CPU seconds for all chains */
    double chain_cap;    /* CPU seconds for one chain */
    uint64_t seed;
    chain chains[SWEEP_MAX_CHAINS];
    int count;
    double spent;
    level_time best[SWEEP_LEVELS];
} sweep;

/*! sweep_add() : a configuration to try. @return 0 when full. */
int sweep_add(sweep *s, const render_settings *rs, int grow_L);

/*! sweep_run() : render the chains (first every chain's first checkpoint,
 *  then the most promising onward) and fill s->best. @return 1 on success. */
int sweep_run(sweep *s);

/*! chain_time_to() : when chain c first reaches error level (interpolated
 *  in log-log between checkpoints, or extrapolated), INFINITY if never. */
level_time chain_time_to(const chain *c, double level);

#endif
