/*
 * image.c - sample sums, errors and the reference cache.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image.h"

#define REF_MAGIC "dcbench reference 2\n"

int image_create(image *img, int width, int height)
{
    memset(img, 0, sizeof *img);
    const size_t n = (size_t)width * (size_t)height * 3;
    img->sum = (double *)calloc(n, sizeof(double));
    img->sum2 = (double *)calloc(n, sizeof(double));
    if (!img->sum || !img->sum2) {
        image_destroy(img);
        return 0;
    }
    img->width = width;
    img->height = height;
    return 1;
}

void image_destroy(image *img)
{
    free(img->sum);
    free(img->sum2);
    free(img->var_mean);
    memset(img, 0, sizeof *img);
}

void image_clear(image *img)
{
    const size_t n = (size_t)img->width * (size_t)img->height * 3;
    memset(img->sum, 0, n * sizeof(double));
    memset(img->sum2, 0, n * sizeof(double));
    free(img->var_mean);
    img->var_mean = NULL;
    img->samples = 0;
}

static size_t values(const image *img) { return (size_t)img->width * (size_t)img->height * 3; }

double image_mean(const image *img)
{
    if (!img->samples) return 0.0;
    double acc = 0.0;
    for (size_t i = 0; i < values(img); ++i) acc += img->sum[i];
    return acc / ((double)values(img) * (double)img->samples);
}

/* Mean over pixels and channels of the variance of each pixel mean. */
static double mean_variance_of_mean(const image *img)
{
    const double n = (double)img->samples;
    double acc = 0.0;
    if (img->var_mean) {
        for (size_t i = 0; i < values(img); ++i) acc += img->var_mean[i];
        return acc / (double)values(img);
    }
    if (n < 2.0) return 0.0;
    for (size_t i = 0; i < values(img); ++i) {
        const double m = img->sum[i] / n;
        double var = (img->sum2[i] / n - m * m) * n / (n - 1.0);
        if (var < 0.0) var = 0.0;
        acc += var / n;
    }
    return acc / (double)values(img);
}

double image_noise(const image *img)
{
    const double mean = image_mean(img);
    return mean > 0.0 ? sqrt(mean_variance_of_mean(img)) / mean : 0.0;
}

double image_relative_rmse(const image *img, const image *ref)
{
    const double n = (double)img->samples, nr = (double)ref->samples;
    double acc = 0.0;
    for (size_t i = 0; i < values(img); ++i) {
        const double d = img->sum[i] / n - ref->sum[i] / nr;
        acc += d * d;
    }
    double ms = acc / (double)values(img) - mean_variance_of_mean(ref);
    if (ms < 0.0) ms = 0.0;
    const double mean = image_mean(ref);
    return mean > 0.0 ? sqrt(ms) / mean : 0.0;
}

int image_combine_replicas(const image *replicas, int count, image *out)
{
    if (!image_create(out, replicas[0].width, replicas[0].height)) return 0;
    const size_t n = values(out);
    out->var_mean = (double *)calloc(n, sizeof(double));
    if (!out->var_mean) {
        image_destroy(out);
        return 0;
    }
    for (int k = 0; k < count; ++k) {
        out->samples += replicas[k].samples;
        for (size_t i = 0; i < n; ++i) {
            out->sum[i] += replicas[k].sum[i];
            out->sum2[i] += replicas[k].sum2[i];
        }
    }
    /* Variance of the mean of count replica means, from their spread. */
    for (size_t i = 0; i < n && count > 1; ++i) {
        double m = 0.0, m2 = 0.0;
        for (int k = 0; k < count; ++k) {
            const double x = replicas[k].sum[i] / (double)replicas[k].samples;
            m += x;
            m2 += x * x;
        }
        m /= count;
        const double var = (m2 / count - m * m) * count / (count - 1.0);
        out->var_mean[i] = var > 0.0 ? var / count : 0.0;
    }
    return 1;
}

int image_save(const image *img, const char *path, const char *key)
{
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) return 0;
    const int32_t wh[2] = {img->width, img->height};
    int ok = fputs(REF_MAGIC, f) >= 0 && fprintf(f, "%s\n", key) > 0 && fwrite(wh, sizeof wh, 1, f) == 1 &&
             fwrite(&img->samples, sizeof img->samples, 1, f) == 1 &&
             fwrite(img->sum, sizeof(double), values(img), f) == values(img) &&
             fwrite(img->sum2, sizeof(double), values(img), f) == values(img);
    const uint32_t has_var = img->var_mean != NULL;
    ok = ok && fwrite(&has_var, sizeof has_var, 1, f) == 1;
    if (ok && has_var) ok = fwrite(img->var_mean, sizeof(double), values(img), f) == values(img);
    ok = fclose(f) == 0 && ok;
    if (ok) ok = rename(tmp, path) == 0;
    if (!ok) remove(tmp);
    return ok;
}

int image_load(image *img, const char *path, const char *key, int width, int height)
{
    FILE *f = fopen(path, "rb");
    if (!f) return 0;
    char line[4096];
    int32_t wh[2];
    int ok = fgets(line, sizeof line, f) && strcmp(line, REF_MAGIC) == 0 && fgets(line, sizeof line, f);
    if (ok) {
        line[strcspn(line, "\n")] = '\0';
        ok = strcmp(line, key) == 0 && fread(wh, sizeof wh, 1, f) == 1 && wh[0] == width && wh[1] == height;
    }
    if (ok) ok = image_create(img, width, height);
    if (ok) {
        ok = fread(&img->samples, sizeof img->samples, 1, f) == 1 &&
             fread(img->sum, sizeof(double), values(img), f) == values(img) &&
             fread(img->sum2, sizeof(double), values(img), f) == values(img);
        uint32_t has_var = 0;
        ok = ok && fread(&has_var, sizeof has_var, 1, f) == 1;
        if (ok && has_var) {
            img->var_mean = (double *)calloc(values(img), sizeof(double));
            ok = img->var_mean && fread(img->var_mean, sizeof(double), values(img), f) == values(img);
        }
        if (!ok) image_destroy(img);
    }
    fclose(f);
    return ok;
}

int image_write_pfm(const image *img, const char *path)
{
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    fprintf(f, "PF\n%d %d\n-1.0\n", img->width, img->height);
    const double n = img->samples ? (double)img->samples : 1.0;
    int ok = 1;
    for (int y = img->height - 1; y >= 0 && ok; --y) /* PFM rows run bottom to top */
        for (int x = 0; x < img->width && ok; ++x)
            for (int c = 0; c < 3 && ok; ++c) {
                const float v = (float)(img->sum[3 * ((size_t)y * img->width + x) + c] / n);
                ok = fwrite(&v, sizeof v, 1, f) == 1;
            }
    return fclose(f) == 0 && ok;
}
