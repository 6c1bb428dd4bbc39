/*
 * sweep.h - finding the cheapest way for one estimator to reach an error
 * level: a set of configurations (step rate, L, jitter), each rendered
 * progressively as a chain of checkpoints (rays per pixel doubling, or L
 * doubling where rays per pixel are fixed), each checkpoint scored against
 * the reference. Successive halving: every configuration gets its first
 * checkpoint; then, round by round, all of them while the budget allows,
 * and once it does not, for each error level the third of the
 * chains nearest to it (by the noise law error^2 x time) and the best
 * chain of each step rate (bias depends on the rate, and the noise law
 * cannot see it) get one more; the others stop.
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

/* Why a chain stopped. */
typedef enum chain_end {
    END_RUNNING,
    END_PLATEAU, /* a doubling hardly lowered the error: bias, not noise */
    END_CAP,     /* the next checkpoint would pass the chain's time cap */
    END_BEATEN,  /* others are closer to every level it has not reached */
    END_BUDGET,  /* the estimator's time budget is spent */
    END_FIXED,   /* nothing to grow (one ray per pixel, fixed L) */
    END_DONE     /* below the lowest level */
} chain_end;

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
    int extrapolated;   /* beyond the checkpoints, from error^2 = bias^2 +
                           c / time fitted to them */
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

/*! chain_time_to() : when chain c first reaches error level: between the
 *  two checkpoints that straddle it, from the bias-plus-noise law fitted to
 *  all of them (or log-log interpolation); past the last one, extrapolated
 *  with that law; INFINITY if never. */
level_time chain_time_to(const chain *c, double level);

#endif
