/*
 * bake_sample.c - the sampling loop of dcbake. Each worker takes whole z
 * slices and calls the shader's eval() once per batch of up to BATCH
 * points of one x row, exactly as the host's march batches points.
 */
#include "bake_sample.h"

#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define BATCH 256
#define ALIGNED __attribute__((aligned(DC_BATCH_ALIGN)))

typedef struct worker {
    const dc_shader_desc *shader;
    void *instance;
    const bake_lattice *lat;
    bake_result *out;
    int index, count;
    /* per-worker sums, merged after the join */
    double sum_s[3], sum_t[3];
    float max_t;
    int emits;
    size_t nonzero;
} worker;

typedef struct batch {
    ALIGNED float x[BATCH];
    ALIGNED float y[BATCH];
    ALIGNED float z[BATCH];
    ALIGNED float t[BATCH];
    ALIGNED float ss[3][BATCH];
    ALIGNED float sa[3][BATCH];
    ALIGNED float le[3][BATCH];
    ALIGNED float g[BATCH];
} batch;

static void *work(void *arg)
{
    worker *w = (worker *)arg;
    const bake_lattice *L = w->lat;
    /* malloc only promises 16-byte alignment; the arrays need DC_BATCH_ALIGN */
    batch *aligned = NULL;
    void *raw = NULL;
    if (posix_memalign(&raw, DC_BATCH_ALIGN, sizeof *aligned) != 0) return (void *)1;
    aligned = (batch *)raw;
    const float dir[3] = {1.0f, 0.0f, 0.0f};
    for (int k = w->index; k < L->n[2]; k += w->count) {
        for (int j = 0; j < L->n[1]; ++j) {
            for (int i0 = 0; i0 < L->n[0]; i0 += BATCH) {
                const uint32_t m = (uint32_t)(L->n[0] - i0 < BATCH ? L->n[0] - i0 : BATCH);
                for (uint32_t i = 0; i < m; ++i) {
                    aligned->x[i] = (float)(L->first[0] + L->voxel * (i0 + (int)i));
                    aligned->y[i] = (float)(L->first[1] + L->voxel * j);
                    aligned->z[i] = (float)(L->first[2] + L->voxel * k);
                    aligned->t[i] = (float)(L->voxel * (i0 + (int)i));
                }
                memset(aligned->ss, 0, sizeof aligned->ss);
                memset(aligned->sa, 0, sizeof aligned->sa);
                memset(aligned->le, 0, sizeof aligned->le);
                memset(aligned->g, 0, sizeof aligned->g);
                dc_eval_args a = {DC_ABI_HEADER(dc_eval_args), w->instance, m,
                                  aligned->x, aligned->y, aligned->z, aligned->t, dir, 0.0f,
                                  {{aligned->ss[0], aligned->ss[1], aligned->ss[2]},
                                   {aligned->sa[0], aligned->sa[1], aligned->sa[2]},
                                   {aligned->le[0], aligned->le[1], aligned->le[2]},
                                   aligned->g}, 0};
                w->shader->eval(&a);
                const size_t row = (size_t)L->n[0] * ((size_t)j + (size_t)L->n[1] * (size_t)k);
                for (uint32_t i = 0; i < m; ++i) {
                    float st = 0.0f, le = 0.0f;
                    for (int c = 0; c < 3; ++c) {
                        /* like the host: bad values (NaN, negative) count as 0 */
                        float s = aligned->ss[c][i] > 0.0f ? aligned->ss[c][i] : 0.0f;
                        float t = s + (aligned->sa[c][i] > 0.0f ? aligned->sa[c][i] : 0.0f);
                        w->sum_s[c] += s;
                        w->sum_t[c] += t;
                        st += t;
                        le += aligned->le[c][i] > 0.0f ? aligned->le[c][i] : 0.0f;
                    }
                    st /= 3.0f;
                    le /= 3.0f;
                    w->out->sigma_t[row + (size_t)i0 + i] = st;
                    w->out->emission[row + (size_t)i0 + i] = le;
                    if (st > w->max_t) w->max_t = st;
                    if (st > 0.0f) ++w->nonzero;
                    if (le > 0.0f) w->emits = 1;
                }
            }
        }
    }
    free(raw);
    return NULL;
}

int bake_sample(const dc_shader_desc *shader, void *instance, const bake_lattice *lattice,
                int threads, bake_result *out, char *err, size_t err_size)
{
    memset(out, 0, sizeof *out);
    const size_t count = (size_t)lattice->n[0] * (size_t)lattice->n[1] * (size_t)lattice->n[2];
    out->sigma_t = malloc(count * sizeof *out->sigma_t);
    out->emission = malloc(count * sizeof *out->emission);
    if (!out->sigma_t || !out->emission) {
        snprintf(err, err_size, "out of memory for %zu voxels", count);
        bake_result_free(out);
        return -1;
    }
    if (shader->flags & DC_SHADER_THREAD_UNSAFE) threads = 1;
    if (threads > lattice->n[2]) threads = lattice->n[2];
    if (threads < 1) threads = 1;
    worker *w = calloc((size_t)threads, sizeof *w);
    pthread_t *tid = calloc((size_t)threads, sizeof *tid);
    if (!w || !tid) {
        free(w);
        free(tid);
        snprintf(err, err_size, "out of memory");
        bake_result_free(out);
        return -1;
    }
    int started = 0, failed = 0;
    for (int t = 0; t < threads; ++t) {
        w[t] = (worker){shader, instance, lattice, out, t, threads, {0, 0, 0}, {0, 0, 0}, 0, 0, 0};
        if (pthread_create(&tid[t], NULL, work, &w[t]) != 0) {
            failed = 1;
            break;
        }
        ++started;
    }
    for (int t = 0; t < started; ++t) {
        void *rc = NULL;
        pthread_join(tid[t], &rc);
        if (rc) failed = 1;
    }
    if (failed) {
        snprintf(err, err_size, "a sampling thread could not run");
        free(w);
        free(tid);
        bake_result_free(out);
        return -1;
    }
    for (int t = 0; t < threads; ++t) {
        for (int c = 0; c < 3; ++c) {
            out->sum_sigma_s[c] += w[t].sum_s[c];
            out->sum_sigma_t[c] += w[t].sum_t[c];
        }
        if (w[t].max_t > out->max_sigma_t) out->max_sigma_t = w[t].max_t;
        out->has_emission |= w[t].emits;
        out->nonzero += w[t].nonzero;
    }
    free(w);
    free(tid);
    return 0;
}

void bake_result_free(bake_result *r)
{
    free(r->sigma_t);
    free(r->emission);
    r->sigma_t = r->emission = NULL;
}
