/*
 * library_fits.h - extinction recovered from the library's own
 * transmittance estimates by nonlinear least squares, against the values
 * the media were built with.
 */
#ifndef LIBRARY_FITS_H
#define LIBRARY_FITS_H

#include "fit_report.h"

typedef struct library_fit_options {
    const char *plugin_path; /* folder holding ramp.so */
    const char *json_path;   /* where the fits and residuals go; NULL for none */
    int rays_per_distance;   /* for the noisy estimators (per-step jitter, reference) */
} library_fit_options;

/*! library_fits_run() : run every fit, print one line per check into tally.
 *  @return 0, or -1 when the library or the plugin could not be set up
 *  (message on stderr). */
int library_fits_run(const library_fit_options *opt, fit_tally *tally);

#endif /* LIBRARY_FITS_H */
