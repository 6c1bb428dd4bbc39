/*
 * json_fields.c - strict typed getters over jansson values.
 */
#include <errno.h>  /* errno, ERANGE */
#include <float.h>  /* FLT_MAX */
#include <math.h>   /* isfinite, fabs */
#include <stdlib.h> /* strtod */
#include <stdarg.h> /* va_list */
#include <stdio.h>  /* snprintf */
#include <string.h> /* strcmp */

#include "json_fields.h"

const jr_range JR_ANY = {-FLT_MAX, FLT_MAX, 0};
const jr_range JR_NON_NEGATIVE = {0.0, FLT_MAX, 0};
const jr_range JR_POSITIVE = {0.0, FLT_MAX, 1};
const jr_range JR_UNIT = {0.0, 1.0, 0};

int jr_fail(const json_reader *r, const char *where, const char *fmt, ...)
{
    char message[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(message, sizeof message, fmt, ap);
    va_end(ap);
    snprintf(r->err, r->err_size, "%s: %s: %s", r->file, where, message);
    return -1;
}

const char *jr_type_name(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "an array";
    case JSON_STRING: return "a string";
    case JSON_INTEGER:
    case JSON_REAL: return "a number";
    case JSON_TRUE:
    case JSON_FALSE: return "a boolean";
    case JSON_NULL: return "null";
    }
    return "an unknown value";
}

int jr_object(const json_reader *r, const json_t *v, const char *where,
              const char *const *allowed)
{
    if (!json_is_object(v)) return jr_fail(r, where, "expected an object, got %s", jr_type_name(v));
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)v, key, value) {
        int known = 0;
        for (const char *const *a = allowed; *a; ++a)
            if (strcmp(*a, key) == 0) known = 1;
        if (!known) {
            char list[512] = "";
            size_t used = 0;
            for (const char *const *a = allowed; *a && used < sizeof list; ++a)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                                         a == allowed ? "" : ", ", *a);
            return jr_fail(r, where, "unknown key '%s' (expected one of: %s)", key, list);
        }
    }
    return 0;
}

/* Look up key; 0 with *v = NULL when an optional key is absent. */
static int field(const json_reader *r, const json_t *obj, const char *key, const char *where,
                 jr_need need, const json_t **v)
{
    *v = json_object_get(obj, key);
    if (!*v && need == JR_REQUIRED) return jr_fail(r, where, "missing required key '%s'", key);
    return 0;
}

static void range_text(jr_range range, char *out, size_t size)
{
    if (range.hi >= FLT_MAX)
        snprintf(out, size, "%s %g", range.lo_open ? ">" : ">=", range.lo);
    else
        snprintf(out, size, "in %s%g, %g]", range.lo_open ? "(" : "[", range.lo, range.hi);
}

int jr_number_value(const json_reader *r, const json_t *v, const char *what, jr_range range,
                    float *out)
{
    if (!json_is_number(v)) return jr_fail(r, what, "expected a number, got %s", jr_type_name(v));
    double x = json_number_value(v);
    if (!isfinite(x) || x > FLT_MAX || x < -FLT_MAX)
        return jr_fail(r, what, "%g is not a finite single-precision number", x);
    if (x != 0.0 && (float)x == 0.0f)
        return jr_fail(r, what, "%g underflows single precision to 0 (numbers other than 0 "
                                "must be at least %g in magnitude)", x, (double)JR_TINIEST);
    int below = range.lo_open ? !(x > range.lo) : !(x >= range.lo);
    if (below || x > range.hi) {
        char text[96];
        range_text(range, text, sizeof text);
        return jr_fail(r, what, "%g is out of range (must be %s)", x, text);
    }
    *out = (float)x;
    return 0;
}

/* "where.key" for messages. */
static void member_name(const char *where, const char *key, char *out, size_t size)
{
    snprintf(out, size, "%s.%s", where, key);
}

int jr_float(const json_reader *r, const json_t *obj, const char *key, const char *where,
             jr_need need, jr_range range, float *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    char what[256];
    member_name(where, key, what, sizeof what);
    return jr_number_value(r, v, what, range, out);
}

int jr_int(const json_reader *r, const json_t *obj, const char *key, const char *where,
           jr_need need, long long lo, long long hi, int *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    char what[256];
    member_name(where, key, what, sizeof what);
    if (!json_is_integer(v))
        return jr_fail(r, what, "expected an integer, got %s",
                       json_is_real(v) ? "a fractional number" : jr_type_name(v));
    long long x = (long long)json_integer_value(v);
    if (x < lo || x > hi) return jr_fail(r, what, "%lld is out of range [%lld, %lld]", x, lo, hi);
    *out = (int)x;
    return 0;
}

int jr_uint64(const json_reader *r, const json_t *obj, const char *key, const char *where,
              jr_need need, uint64_t *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    char what[256];
    member_name(where, key, what, sizeof what);
    if (!json_is_integer(v))
        return jr_fail(r, what, "expected an integer, got %s",
                       json_is_real(v) ? "a fractional number" : jr_type_name(v));
    long long x = (long long)json_integer_value(v);
    if (x < 0) return jr_fail(r, what, "%lld is negative", x);
    *out = (uint64_t)x;
    return 0;
}

int jr_bool(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, int *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    if (!json_is_boolean(v)) {
        char what[256];
        member_name(where, key, what, sizeof what);
        return jr_fail(r, what, "expected true or false, got %s", jr_type_name(v));
    }
    *out = json_is_true(v);
    return 0;
}

int jr_vec3_value(const json_reader *r, const json_t *v, const char *what, jr_range range,
                  int allow_grey, vec3 *out)
{
    if (allow_grey && json_is_number(v)) {
        float g;
        if (jr_number_value(r, v, what, range, &g)) return -1;
        *out = v3(g, g, g);
        return 0;
    }
    if (!json_is_array(v) || json_array_size(v) != 3)
        return jr_fail(r, what, "expected an array of 3 numbers%s, got %s%s",
                       allow_grey ? " (or one number)" : "", jr_type_name(v),
                       json_is_array(v) ? " of another length" : "");
    float c[3];
    for (size_t i = 0; i < 3; ++i) {
        char element[300];
        snprintf(element, sizeof element, "%s[%zu]", what, i);
        if (jr_number_value(r, json_array_get(v, i), element, range, &c[i])) return -1;
    }
    *out = v3_load(c);
    return 0;
}

int jr_vec3(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, jr_range range, vec3 *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    char what[256];
    member_name(where, key, what, sizeof what);
    return jr_vec3_value(r, v, what, range, 0, out);
}

int jr_color(const json_reader *r, const json_t *obj, const char *key, const char *where,
             jr_need need, jr_range range, vec3 *out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    char what[256];
    member_name(where, key, what, sizeof what);
    return jr_vec3_value(r, v, what, range, 1, out);
}

int jr_string(const json_reader *r, const json_t *obj, const char *key, const char *where,
              jr_need need, const char **out)
{
    const json_t *v;
    if (field(r, obj, key, where, need, &v)) return -1;
    if (!v) return 0;
    if (!json_is_string(v)) {
        char what[256];
        member_name(where, key, what, sizeof what);
        return jr_fail(r, what, "expected a string, got %s", jr_type_name(v));
    }
    *out = json_string_value(v);
    return 0;
}

int jr_enum(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, const char *const *names, int *out)
{
    const char *s = NULL;
    if (jr_string(r, obj, key, where, need, &s)) return -1;
    if (!s) return 0;
    for (int i = 0; names[i]; ++i)
        if (strcmp(names[i], s) == 0) {
            *out = i;
            return 0;
        }
    char list[256] = "";
    size_t used = 0;
    for (int i = 0; names[i] && used < sizeof list; ++i)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s\"%s\"", i ? ", " : "",
                                 names[i]);
    char what[256];
    member_name(where, key, what, sizeof what);
    return jr_fail(r, what, "unknown value \"%s\" (expected one of: %s)", s, list);
}

/*==== Underflow in the text ===============================================*/

/* jansson reads a number too small for a double (1e-400) as 0 without a
 * word, so the text itself is scanned once it has parsed: a recursive walk
 * over valid JSON that keeps the path of the value it is in. */

enum { SCAN_PATH_DEPTH = 32 };

typedef struct scan_frame {
    int is_object;
    const char *key; /* object: the raw text of the current key */
    size_t key_len;
    size_t index;    /* array: the current element */
} scan_frame;

typedef struct scan {
    const json_reader *r;
    const char *text, *p;
    int depth;
    scan_frame frame[SCAN_PATH_DEPTH];
} scan;

static void scan_ws(scan *s)
{
    while (*s->p == ' ' || *s->p == '\t' || *s->p == '\n' || *s->p == '\r') ++s->p;
}

/* Past a string; *start and *len: its raw content. */
static void scan_string(scan *s, const char **start, size_t *len)
{
    ++s->p; /* opening quote */
    *start = s->p;
    while (*s->p && *s->p != '"') s->p += (*s->p == '\\' && s->p[1]) ? 2 : 1;
    *len = (size_t)(s->p - *start);
    if (*s->p) ++s->p;
}

static void scan_path(const scan *s, char *out, size_t size)
{
    size_t used = 0;
    out[0] = '\0';
    int n = s->depth < SCAN_PATH_DEPTH ? s->depth : SCAN_PATH_DEPTH;
    for (int i = 0; i < n && used < size; ++i) {
        const scan_frame *f = &s->frame[i];
        int w = f->is_object ? snprintf(out + used, size - used, "%s%.*s", i ? "." : "",
                                        (int)(f->key_len > 200 ? 200 : f->key_len), f->key)
                             : snprintf(out + used, size - used, "[%zu]", f->index);
        if (w < 0) break;
        used += (size_t)w;
    }
    if (s->depth > SCAN_PATH_DEPTH && used < size) snprintf(out + used, size - used, "...");
    if (!out[0]) snprintf(out, size, "scene");
}

static int scan_number(scan *s)
{
    const char *start = s->p;
    char *end;
    errno = 0;
    double v = strtod(start, &end);
    int underflow = errno == ERANGE && fabs(v) < 1.0;
    s->p = end > start ? end : start + 1;
    if (!underflow) return 0;
    int line = 1, col = 1;
    for (const char *c = s->text; c < start; ++c) {
        if (*c == '\n') line++, col = 1;
        else ++col;
    }
    char path[512];
    scan_path(s, path, sizeof path);
    snprintf(s->r->err, s->r->err_size,
             "%s:%d:%d: %s: %.*s underflows to 0 (numbers other than 0 must be at least %g in "
             "magnitude)",
             s->r->file, line, col, path, (int)(end - start > 60 ? 60 : end - start), start,
             (double)JR_TINIEST);
    return -1;
}

static int scan_value(scan *s)
{
    scan_ws(s);
    char c = *s->p;
    if (c == '{' || c == '[') {
        int is_object = c == '{';
        char close = is_object ? '}' : ']';
        ++s->p;
        int d = s->depth++;
        scan_frame *f = d < SCAN_PATH_DEPTH ? &s->frame[d] : NULL;
        if (f) {
            f->is_object = is_object;
            f->key = "";
            f->key_len = 0;
            f->index = 0;
        }
        scan_ws(s);
        for (size_t i = 0; *s->p && *s->p != close; ++i) {
            if (is_object) {
                const char *key;
                size_t len;
                scan_string(s, &key, &len);
                if (f) f->key = key, f->key_len = len;
                scan_ws(s);
                if (*s->p == ':') ++s->p;
            } else if (f) {
                f->index = i;
            }
            if (scan_value(s)) return -1;
            scan_ws(s);
            if (*s->p == ',') ++s->p;
            scan_ws(s);
        }
        if (*s->p) ++s->p;
        --s->depth;
        return 0;
    }
    if (c == '"') {
        const char *start;
        size_t len;
        scan_string(s, &start, &len);
        return 0;
    }
    if (c == '-' || (c >= '0' && c <= '9')) return scan_number(s);
    const char *before = s->p;
    while (*s->p >= 'a' && *s->p <= 'z') ++s->p; /* true, false, null */
    if (s->p == before && *s->p) ++s->p;       /* not JSON: never stall */
    return 0;
}

int jr_check_text_underflow(const json_reader *r, const char *text)
{
    scan s;
    memset(&s, 0, sizeof s);
    s.r = r;
    s.text = s.p = text;
    while (*s.p) {
        const char *before = s.p;
        if (scan_value(&s)) return -1;
        scan_ws(&s);
        if (s.p == before) ++s.p; /* never stall on unexpected text */
    }
    return 0;
}
