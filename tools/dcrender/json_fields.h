/*
 * json_fields.h - typed, strict access to the fields of a parsed JSON scene.
 *
 * Every getter checks the JSON type, the range and finiteness of the value,
 * and on failure writes "FILE: PATH.KEY: what is wrong" to the reader's
 * error buffer and returns -1. Optional fields that are absent leave *out
 * untouched (the caller's default). jr_object() refuses keys it was not told
 * about, so a misspelt field is an error rather than silently ignored.
 */
#ifndef DCRENDER_JSON_FIELDS_H
#define DCRENDER_JSON_FIELDS_H

#include <stddef.h> /* size_t */
#include <stdint.h> /* uint64_t */

#include <jansson.h>

#include "vec3.h"

typedef struct json_reader {
    const char *file; /* for messages */
    char *err;
    size_t err_size;
} json_reader;

typedef enum jr_need { JR_OPTIONAL = 0, JR_REQUIRED = 1 } jr_need;

/* Number ranges: [lo, hi], or (lo, hi] when lo_open. */
typedef struct jr_range {
    double lo, hi;
    int lo_open;
} jr_range;

extern const jr_range JR_ANY;          /* any finite float */
extern const jr_range JR_NON_NEGATIVE; /* [0, FLT_MAX] */
extern const jr_range JR_POSITIVE;     /* (0, FLT_MAX] */
extern const jr_range JR_UNIT;         /* [0, 1] */

/* The smallest magnitude a non-zero number may have: the least positive
 * float (a subnormal). Smaller non-zero numbers underflow to 0 and are
 * refused like numbers that overflow. */
#define JR_TINIEST 1.40129846e-45

/*! jr_fail() : format "FILE: WHERE: message" into the error buffer; returns -1. */
int jr_fail(const json_reader *r, const char *where, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/*! jr_type_name() : "a number", "an array", ... for messages. */
const char *jr_type_name(const json_t *v);

/*! jr_object() : v must be an object whose keys all appear in the
 *  NULL-terminated list allowed. */
int jr_object(const json_reader *r, const json_t *v, const char *where,
              const char *const *allowed);

/*! jr_float() : a finite number in range, stored as float. */
int jr_float(const json_reader *r, const json_t *obj, const char *key, const char *where,
             jr_need need, jr_range range, float *out);

/*! jr_number_value() : v itself as a float in range (for array elements);
 *  what names it in messages. */
int jr_number_value(const json_reader *r, const json_t *v, const char *what, jr_range range,
                    float *out);

/*! jr_vec3_value() : v itself as three numbers in range (or, with
 *  allow_grey, one number repeated); what names it in messages. */
int jr_vec3_value(const json_reader *r, const json_t *v, const char *what, jr_range range,
                  int allow_grey, vec3 *out);

/*! jr_check_text_underflow() : scan the text of a document jansson has
 *  parsed (NUL-terminated) for numbers that underflow a double to 0 or to a
 *  subnormal (jansson reads 1e-400 as 0), and fail with
 *  "FILE:LINE:COL: PATH: NUMBER underflows to 0". */
int jr_check_text_underflow(const json_reader *r, const char *text);

/*! jr_int() : a JSON integer in [lo, hi]. */
int jr_int(const json_reader *r, const json_t *obj, const char *key, const char *where,
           jr_need need, long long lo, long long hi, int *out);

/*! jr_uint64() : a non-negative JSON integer. */
int jr_uint64(const json_reader *r, const json_t *obj, const char *key, const char *where,
              jr_need need, uint64_t *out);

/*! jr_bool() : true or false. */
int jr_bool(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, int *out);

/*! jr_vec3() : an array of three numbers, each in range. */
int jr_vec3(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, jr_range range, vec3 *out);

/*! jr_color() : like jr_vec3(), or a single number for a grey (r = g = b). */
int jr_color(const json_reader *r, const json_t *obj, const char *key, const char *where,
             jr_need need, jr_range range, vec3 *out);

/*! jr_string() : a string; *out points into the JSON document. */
int jr_string(const json_reader *r, const json_t *obj, const char *key, const char *where,
              jr_need need, const char **out);

/*! jr_enum() : a string among the NULL-terminated names; *out is its index. */
int jr_enum(const json_reader *r, const json_t *obj, const char *key, const char *where,
            jr_need need, const char *const *names, int *out);

#endif /* DCRENDER_JSON_FIELDS_H */
