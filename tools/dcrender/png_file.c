/*
 * png_file.c - 8-bit RGB PNG output through libpng.
 */
#include <errno.h>  /* errno */
#include <stdio.h>  /* FILE, fopen, snprintf */
#include <string.h> /* strerror */

#include <png.h>

#include "image_io.h"

/* libpng reports errors through a callback that must not return: keep the
 * message and longjmp back to image_write_png(). */
typedef struct png_failure {
    char *err;
    size_t err_size;
    const char *path;
} png_failure;

static void on_png_error(png_structp png, png_const_charp message)
{
    png_failure *f = (png_failure *)png_get_error_ptr(png);
    snprintf(f->err, f->err_size, "cannot write PNG file '%s': %s", f->path, message);
    png_longjmp(png, 1);
}

static void on_png_warning(png_structp png, png_const_charp message)
{
    (void)png;
    (void)message;
}

int image_write_png(const char *path, const unsigned char *rgb8, int width, int height,
                    char *err, size_t err_size)
{
    FILE *fp = fopen(path, "wb");
    if (!fp) {
        snprintf(err, err_size, "cannot create PNG file '%s': %s", path, strerror(errno));
        return -1;
    }
    png_failure failure = {err, err_size, path};
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, on_png_error, on_png_warning);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        snprintf(err, err_size, "cannot write PNG file '%s': out of memory", path);
        png_destroy_write_struct(&png, NULL);
        fclose(fp);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        fclose(fp);
        return -1;
    }
    png_init_io(png, fp);
    png_set_IHDR(png, info, (png_uint_32)width, (png_uint_32)height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    png_write_info(png, info);
    for (int y = 0; y < height; ++y)
        png_write_row(png, rgb8 + (size_t)y * (size_t)width * 3u);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    if (fclose(fp) != 0) {
        snprintf(err, err_size, "cannot write PNG file '%s': %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
