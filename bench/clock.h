/*
 * clock.h - the two clocks the benchmark reads.
 */
#ifndef BENCH_CLOCK_H
#define BENCH_CLOCK_H

/*! clock_wall() : seconds on a monotonic clock (differences only). */
double clock_wall(void);

/*! clock_thread_cpu() : CPU seconds used by the calling thread so far. A
 *  single-threaded render measured with it is not disturbed by work on the
 *  other core. */
double clock_thread_cpu(void);

#endif
