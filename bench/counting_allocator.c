/*
 * counting_allocator.c - aligned allocation with atomic counters.
 */
#include <stdlib.h>
#include <string.h>

#include "counting_allocator.h"

static void *counting_alloc(void *user, size_t size, size_t align)
{
    counting_allocator *c = (counting_allocator *)user;
    __atomic_fetch_add(&c->allocs, 1, __ATOMIC_RELAXED);
    __atomic_fetch_add(&c->bytes, (uint64_t)size, __ATOMIC_RELAXED);
    if (align < sizeof(void *)) align = sizeof(void *);
    void *p = NULL;
    if (posix_memalign(&p, align, size ? size : 1) != 0) return NULL;
    return p;
}

static void counting_free(void *user, void *ptr)
{
    counting_allocator *c = (counting_allocator *)user;
    if (ptr) __atomic_fetch_add(&c->frees, 1, __ATOMIC_RELAXED);
    free(ptr);
}

void counting_allocator_init(counting_allocator *counts, dc_allocator *out)
{
    memset(counts, 0, sizeof *counts);
    out->alloc = counting_alloc;
    out->free = counting_free;
    out->user = counts;
}

uint64_t counting_allocator_allocs(const counting_allocator *counts)
{
    return __atomic_load_n(&counts->allocs, __ATOMIC_RELAXED);
}
