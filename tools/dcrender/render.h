/*
 * render.h - the image loop: tiles of the crop window handed to threads from
 * a shared counter, pixel samples, progress bar and statistics.
 */
#ifndef DCRENDER_RENDER_H
#define DCRENDER_RENDER_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint64_t */

#include "decoupled.h"
#include "scene.h"

typedef struct render_options {
    int threads;  /* >= 1 */
    int progress; /* draw a progress bar on stderr */
} render_options;

typedef struct render_stats {
    double seconds;       /* wall time of the pixel loop */
    int threads;
    uint64_t camera_rays; /* pixels x samples */
    dc_stats totals;      /* the library's counters summed over threads */
} render_stats;

/*! render_image() : render the scene's crop window into rgba (crop width x
 *  height pixels x 4 floats, rows from the top): the mean radiance of the
 *  pixel's samples, and alpha = 1 - the channel-average transmittance of
 *  the volumes along the camera rays. Each pixel depends only on the scene,
 *  so the image is the same for any thread count.
 *  @return 0; 1 when render_cancel() stopped it; -1 with a message in err
 *  when a ray failed. */
int render_image(const scene *sc, const render_options *opt, float *rgba, render_stats *stats,
                 char *err, size_t err_size);

/*! render_cancel() : ask a running render_image() to stop soon. Safe to call
 *  from a signal handler. */
void render_cancel(void);

#endif /* DCRENDER_RENDER_H */
