/*
 * table_fit.c - extinction fits of observations read from JSON (see
 * table_fit.h).
 */
#include "table_fit.h"

#include <stdio.h>
#include <stdlib.h>

#include <jansson.h> /* reading the observations, writing the fits */

#include "extinction_fit.h"
#include "fit_report.h"

/* A JSON array of numbers into a new double array; NULL with a message. */
static double *read_numbers(const char *file, int channel, const char *member, json_t *a, size_t want,
                            size_t *n)
{
    if (!json_is_array(a)) {
        fprintf(stderr, "dcfit: %s: channels[%d].%s must be an array of numbers\n", file, channel, member);
        return NULL;
    }
    *n = json_array_size(a);
    if (want && *n != want) {
        fprintf(stderr, "dcfit: %s: channels[%d].%s has %zu values, x has %zu\n", file, channel, member, *n,
                want);
        return NULL;
    }
    double *v = (double *)malloc((*n ? *n : 1) * sizeof *v);
    if (!v) return NULL;
    for (size_t i = 0; i < *n; ++i) {
        json_t *e = json_array_get(a, i);
        if (!json_is_number(e)) {
            fprintf(stderr, "dcfit: %s: channels[%d].%s[%zu] is not a number\n", file, channel, member, i);
            free(v);
            return NULL;
        }
        v[i] = json_number_value(e);
    }
    return v;
}

static int fit_channel(const char *file, int c, json_t *ch, int degree, int fit_scale, json_t *out)
{
    size_t n = 0, ny = 0, nb = 0;
    double *x = read_numbers(file, c, "x", json_object_get(ch, "x"), 0, &n);
    double *y = x ? read_numbers(file, c, "y", json_object_get(ch, "y"), n, &ny) : NULL;
    double *bound = NULL, *res = NULL;
    int status = -1;
    json_t *jb = json_object_get(ch, "error_bound"), *js = json_object_get(ch, "scale");
    if (!y) goto done;
    if (js && !json_is_number(js)) {
        fprintf(stderr, "dcfit: %s: channels[%d].scale must be a number\n", file, c);
        goto done;
    }
    if (json_is_number(jb)) {
        bound = (double *)malloc(n * sizeof *bound);
        if (!bound) goto done;
        for (size_t i = 0; i < n; ++i) bound[i] = json_number_value(jb);
    } else if (jb && !(bound = read_numbers(file, c, "error_bound", jb, n, &nb))) {
        goto done;
    }
    res = (double *)malloc(n * sizeof *res);
    if (!res) goto done;
    fit_problem p = {x, y, n, degree, fit_scale, js ? json_number_value(js) : 1.0, NULL, bound};
    fit_result r;
    if (fit_extinction(&p, &r, res) != 0) {
        fprintf(stderr, "dcfit: %s: channels[%d]: the fit failed: %s\n", file, c, r.message);
        goto done;
    }
    printf("channel %d: sigma_t = %.9g +- %.2g (std error), first-order error bound %.2g, "
           "max |residual| %.2g, %d obs\n",
           c, r.estimate[0], r.std_error[0], r.error_bound[0], r.max_abs_residual, (int)n);
    json_array_append_new(out, fit_result_json(&r, x, y, res, n));
    status = 0;
done:
    free(x);
    free(y);
    free(bound);
    free(res);
    return status;
}

int table_fit_run(const char *in_path, const char *out_path)
{
    json_error_t err;
    json_t *root = json_load_file(in_path, 0, &err);
    if (!root) {
        fprintf(stderr, "dcfit: %s:%d:%d: %s\n", in_path, err.line, err.column, err.text);
        return -1;
    }
    int status = -1;
    json_t *jd = json_object_get(root, "degree"), *jf = json_object_get(root, "fit_scale");
    json_t *chans = json_object_get(root, "channels");
    json_t *out = json_array();
    if (!json_is_integer(jd) || json_integer_value(jd) < 1 || json_integer_value(jd) > FIT_MAX_DEGREE) {
        fprintf(stderr, "dcfit: %s: 'degree' must be an integer in [1, %d]\n", in_path, FIT_MAX_DEGREE);
    } else if (!json_is_boolean(jf)) {
        fprintf(stderr, "dcfit: %s: 'fit_scale' must be true or false\n", in_path);
    } else if (!json_is_array(chans) || json_array_size(chans) == 0) {
        fprintf(stderr, "dcfit: %s: 'channels' must be a non-empty array\n", in_path);
    } else {
        status = 0;
        for (size_t c = 0; c < json_array_size(chans) && status == 0; ++c)
            status = fit_channel(in_path, (int)c, json_array_get(chans, c), (int)json_integer_value(jd),
                                 json_is_true(jf), out);
    }
    if (status == 0) {
        json_t *doc = json_pack("{s:O}", "channels", out);
        status = fit_write_json(doc, out_path);
        json_decref(doc);
    }
    json_decref(out);
    json_decref(root);
    return status;
}
