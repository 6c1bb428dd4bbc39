/*
 * output.h - where dcrender's images go: checking the output paths before
 * rendering, and writing the images all or nothing.
 *
 * Outputs are written to temporary files beside their destinations and
 * renamed into place once every one is complete. An output is refused when
 * it is one of the inputs or the other output (compared by device and inode,
 * or by folder and name for files that do not exist yet, never by spelling),
 * or when something that is not a regular file (a FIFO, a device, a folder)
 * is already at its path: rename() would replace it.
 */
#ifndef DCRENDER_OUTPUT_H
#define DCRENDER_OUTPUT_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* int32_t */

#include "image_io.h"

enum { OUTPUT_MAX_INPUTS = 4 };

typedef struct output_set {
    const char *exr_path; /* required */
    const char *png_path; /* NULL: no preview */
    /* Files the outputs must not replace, and how messages call them
     * ("the scene file"); NULL entries are skipped. */
    const char *input_path[OUTPUT_MAX_INPUTS];
    const char *input_what[OUTPUT_MAX_INPUTS];
} output_set;

/*! output_check() : refuse outputs that are an input, the same file as each
 *  other, or that exist and are not regular files.
 *  @return 0, or -1 with the reason in err. */
int output_check(const output_set *o, char *err, size_t err_size);

/*! output_check_writable() : fail early if an output's folder cannot be
 *  written. @return 0, or -1 with the reason in err. */
int output_check_writable(const output_set *o, char *err, size_t err_size);

/*! output_write() : write img as OpenEXR to o->exr_path and, when
 *  o->png_path is set, the 8-bit preview rgb8 (img->width x img->height x 3
 *  bytes) as PNG, each through a temporary file; the checks of output_check()
 *  run again just before the renames. When *cancel (atomic, may be NULL) is
 *  set before the renames, nothing is kept.
 *  @return 0; 1 when cancelled; -1 with the reason in err. In both failure
 *  cases no output and no temporary file is left. */
int output_write(const output_set *o, const image_rgba *img, const unsigned char *rgb8,
                 const int32_t *cancel, char *err, size_t err_size);

/*! output_discard_temporaries() : remove the temporary files output_write()
 *  has made and not yet renamed. Async-signal-safe: for a signal handler
 *  about to _exit(). The handler must run on the thread that calls
 *  output_write() (block the signals in every other thread). */
void output_discard_temporaries(void);

#endif /* DCRENDER_OUTPUT_H */
