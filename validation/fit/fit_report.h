/*
 * fit_report.h - what the fit programs share: a tally of asserted checks,
 * and the JSON record of one fitted channel (estimate, standard error,
 * error bound, data and residuals) for the validation report.
 */
#ifndef FIT_REPORT_H
#define FIT_REPORT_H

#include <stddef.h> /* size_t */

#include <jansson.h> /* json_t */

#include "extinction_fit.h"

/* Counts of asserted checks; each failure is also printed. */
typedef struct fit_tally {
    int passed, failed;
} fit_tally;

/*! fit_check() : count one check and print it (FAIL lines to stderr). */
void fit_check(fit_tally *tally, int ok, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/*! fit_result_json() : a JSON object with the fit's estimate, std_error,
 *  error_bound, rss, iterations and converged flag, the observations (x, y)
 *  and residuals (n of each; residuals may be NULL). New reference. */
json_t *fit_result_json(const fit_result *r, const double *x, const double *y, const double *residuals,
                        size_t n);

/*! fit_write_json() : write root to path (pretty-printed), creating no file
 *  on failure. @return 0, or -1 with a message on stderr. */
int fit_write_json(json_t *root, const char *path);

/*! fit_write_result_line() : write "<suite> <passed> <failed> 0" to path
 *  (the line tests/summarize.sh reads). @return 0, or -1 with a message. */
int fit_write_result_line(const char *path, const char *suite, const fit_tally *tally);

#endif /* FIT_REPORT_H */
