/*
 * format_number.c - shortest round-trip decimal forms of parameter values
 * and names of parameter types, for both output formats of dcinfo.
 */
#include <math.h>   /* fabs */
#include <stdlib.h> /* strtof, strtod */
#include <string.h> /* strchr */

#include "dcinfo.h"

/* Fewest %g digits (up to max_digits) whose text reads back as v; numbers of
 * moderate size are kept out of exponent form ("1000", not "1e+03"). */
static void format_shortest(char *buf, size_t size, double v, int max_digits, int as_float)
{
    int digits = 1;
    for (; digits <= max_digits; ++digits) {
        snprintf(buf, size, "%.*g", digits, v);
        if (as_float ? strtof(buf, NULL) == (float)v : strtod(buf, NULL) == v) break;
    }
    if (fabs(v) >= 1.0 && fabs(v) < 1e15)
        for (; strchr(buf, 'e') && digits <= 17; ++digits) snprintf(buf, size, "%.*g", digits, v);
}

void dcinfo_format_float(char *buf, size_t size, float v) { format_shortest(buf, size, v, 9, 1); }

void dcinfo_format_double(char *buf, size_t size, double v) { format_shortest(buf, size, v, 17, 0); }
