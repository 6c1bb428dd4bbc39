/*
 * bake_velocity.c - see bake_velocity.h.
 */
#include "bake_velocity.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Up to max comma-separated finite numbers; @return how many, or -1. */
static int parse_numbers(const char *s, double *out, int max)
{
    int n = 0;
    for (;;) {
        char *end;
        errno = 0;
        const double x = strtod(s, &end);
        if (end == s || errno || !isfinite(x) || n == max) return -1;
        out[n++] = x;
        if (*end == '\0') return n;
        if (*end != ',') return -1;
        s = end + 1;
    }
}

int bake_velocity_parse(const char *spec, bake_velocity *v, char *err, size_t err_size)
{
    memset(v, 0, sizeof *v);
    double x[3];
    if (!strncmp(spec, "uniform:", 8)) {
        if (parse_numbers(spec + 8, x, 3) != 3) goto bad;
        memcpy(v->uniform, x, sizeof x);
        return 0;
    }
    if (!strncmp(spec, "swirl:", 6)) {
        const int n = parse_numbers(spec + 6, x, 2);
        if (n < 1) goto bad;
        v->swirl = 1;
        v->rate = x[0];
        v->rise = n > 1 ? x[1] : 0.0;
        return 0;
    }
bad:
    snprintf(err, err_size, "--velocity '%s' is not uniform:VX,VY,VZ or swirl:RATE[,RISE]", spec);
    return -1;
}

int bake_velocity_sample(const bake_velocity *v, const bake_lattice *lat, float **out,
                         float background[3], char *err, size_t err_size)
{
    const size_t voxels = (size_t)lat->n[0] * (size_t)lat->n[1] * (size_t)lat->n[2];
    *out = voxels <= SIZE_MAX / (3 * sizeof(float)) ? malloc(3 * sizeof(float) * voxels) : NULL;
    if (!*out) {
        snprintf(err, err_size, "out of memory for a velocity grid of %zu voxels", voxels);
        return -1;
    }
    double centre[3];
    for (int k = 0; k < 3; ++k) centre[k] = lat->first[k] + 0.5 * lat->voxel * (lat->n[k] - 1);
    for (int k = 0; k < 3; ++k) background[k] = v->swirl ? 0.0f : (float)v->uniform[k];
    float *p = *out;
    for (int k = 0; k < lat->n[2]; ++k)
        for (int j = 0; j < lat->n[1]; ++j)
            for (int i = 0; i < lat->n[0]; ++i, p += 3) {
                if (!v->swirl) {
                    for (int c = 0; c < 3; ++c) p[c] = background[c];
                    continue;
                }
                /* omega = rate * y-axis; v = omega x r */
                const double rx = lat->first[0] + lat->voxel * i - centre[0];
                const double rz = lat->first[2] + lat->voxel * k - centre[2];
                p[0] = (float)(v->rate * rz);
                p[1] = (float)v->rise;
                p[2] = (float)(-v->rate * rx);
            }
    return 0;
}
