/*
 * fit_report.c - check tally and JSON records of fits (see fit_report.h).
 */
#include "fit_report.h"

#include <stdarg.h>
#include <stdio.h>

void fit_check(fit_tally *tally, int ok, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    FILE *f = ok ? stdout : stderr;
    fputs(ok ? "  pass  " : "  FAIL  ", f);
    vfprintf(f, fmt, ap);
    fputc('\n', f);
    va_end(ap);
    if (ok)
        tally->passed++;
    else
        tally->failed++;
}

static json_t *json_doubles(const double *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && v && i < n; ++i) json_array_append_new(a, json_real(v[i]));
    return a;
}

json_t *fit_result_json(const fit_result *r, const double *x, const double *y, const double *residuals,
                        size_t n)
{
    const size_t np = (size_t)r->params;
    return json_pack("{s:o, s:o, s:o, s:o, s:f, s:f, s:i, s:b, s:s, s:o, s:o, s:o}", "estimate",
                     json_doubles(r->estimate, np), "std_error", json_doubles(r->std_error, np),
                     "robust_std_error", json_doubles(r->robust_std_error, np), "error_bound",
                     json_doubles(r->error_bound, np), "rss", r->rss, "max_abs_residual", r->max_abs_residual,
                     "iterations", r->iterations, "converged", r->converged, "solver", r->message, "x",
                     json_doubles(x, n), "y", json_doubles(y, n), "residual",
                     residuals ? json_doubles(residuals, n) : json_array());
}

int fit_write_json(json_t *root, const char *path)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp) {
        fprintf(stderr, "dcfit: output path '%s' is too long\n", path);
        return -1;
    }
    if (json_dump_file(root, tmp, JSON_INDENT(1) | JSON_REAL_PRECISION(17)) != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "dcfit: cannot write '%s'\n", path);
        remove(tmp);
        return -1;
    }
    return 0;
}

int fit_write_result_line(const char *path, const char *suite, const fit_tally *tally)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "dcfit: cannot write result file '%s'\n", path);
        return -1;
    }
    fprintf(f, "%s %d %d 0\n", suite, tally->passed, tally->failed);
    return fclose(f) == 0 ? 0 : -1;
}
