/*
 * table_fit.h - fit extinction models to observations handed over in a
 * JSON file (e.g. pixel values of a rendered image against the path length
 * each pixel's ray crosses), and write the fits as JSON.
 *
 * Input:
 *   {"degree": 1, "fit_scale": true,
 *    "channels": [{"x": [...], "y": [...], "scale": 0.8,
 *                  "error_bound": [...] or a number (optional)}, ...]}
 * "scale" is A, fixed or the starting value when fit_scale is true.
 * Output:
 *   {"channels": [{"estimate", "std_error", "error_bound", "rss", ...,
 *                  "x", "y", "residual"}, ...]}
 */
#ifndef TABLE_FIT_H
#define TABLE_FIT_H

/*! table_fit_run() : read in_path, fit every channel, write out_path and
 *  print a one-line summary per channel.
 *  @return 0, or -1 with a message naming the file and the JSON member at
 *  fault (no output file is written then). */
int table_fit_run(const char *in_path, const char *out_path);

#endif /* TABLE_FIT_H */
