/*
 * clock.c - monotonic and per-thread CPU clocks (POSIX clock_gettime).
 */
#include <time.h>

#include "clock.h"

static double read_clock(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double clock_wall(void) { return read_clock(CLOCK_MONOTONIC); }

double clock_thread_cpu(void) { return read_clock(CLOCK_THREAD_CPUTIME_ID); }
