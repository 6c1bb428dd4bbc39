/*
 * image.h - per-pixel running sums of RGB samples, the error of an image
 * against a reference, and references cached on disk.
 */
#ifndef BENCH_IMAGE_H
#define BENCH_IMAGE_H

#include <stdint.h>

/* Sums over the samples of every pixel, channel-interleaved: sum[3 p + c].
 * var_mean, when not NULL, is the variance of each pixel mean measured
 * across independent replicas (set by image_combine_replicas); otherwise it
 * is estimated from sum2 as if the samples were independent. */
typedef struct image {
    int width, height;
    uint64_t samples; /* per pixel */
    double *sum, *sum2;
    double *var_mean;
} image;

/*! image_create() : an empty image. @return 0 when out of memory. */
int image_create(image *img, int width, int height);
void image_destroy(image *img);
void image_clear(image *img);

/*! image_mean() : mean of all pixels and channels of the pixel means. */
double image_mean(const image *img);

/*! image_noise() : the standard error of the image's pixel means as an RMS
 *  over pixels and channels, relative to image_mean(): from var_mean when
 *  set, else from each pixel's sample variance (at least 2 samples). */
double image_noise(const image *img);

/*! image_relative_rmse() : RMS over pixels and channels of (pixel mean -
 *  reference pixel mean), relative to the reference mean. The reference's
 *  own variance (its noise squared) is subtracted from the mean square, so
 *  what remains estimates the error against the exact image. */
double image_relative_rmse(const image *img, const image *ref);

/*! image_combine_replicas() : out = the sum of count independent renders
 *  of the same image (same sample count each), with var_mean measured from
 *  their spread. Stratified samples are not independent, so only replicas
 *  give an honest noise figure. @return 0 when out of memory. */
int image_combine_replicas(const image *replicas, int count, image *out);

/*! image_save() / image_load() : a reference with the key describing how it
 *  was made. image_load() returns 1 only when the file exists and its key
 *  and size match (else 0, leaving img empty). */
int image_save(const image *img, const char *path, const char *key);
int image_load(image *img, const char *path, const char *key, int width, int height);

/*! image_write_pfm() : the pixel means as a little-endian colour PFM, for
 *  looking at. @return 1 on success. */
int image_write_pfm(const image *img, const char *path);

#endif
