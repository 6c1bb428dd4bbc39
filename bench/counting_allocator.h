/*
 * counting_allocator.h - a dc_allocator that counts every allocation, so the
 * benchmark can show that the per-ray path allocates nothing once warm.
 */
#ifndef BENCH_COUNTING_ALLOCATOR_H
#define BENCH_COUNTING_ALLOCATOR_H

#include <stdint.h>

#include "decoupled.h"

/* Counters, updated atomically (the allocator must be thread-safe). */
typedef struct counting_allocator {
    uint64_t allocs;
    uint64_t frees;
    uint64_t bytes;
} counting_allocator;

/*! counting_allocator_init() : zero the counters and fill *out with an
 *  allocator (aligned_alloc underneath) whose user data is counts. */
void counting_allocator_init(counting_allocator *counts, dc_allocator *out);

/*! counting_allocator_allocs() : allocations so far (atomic read). */
uint64_t counting_allocator_allocs(const counting_allocator *counts);

#endif
