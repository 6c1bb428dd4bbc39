/*
 * results.h - where the sections put their numbers: rows of
 * results.csv (one measurement per row) and key=value pairs of the summary
 * line that ends the benchmark's output.
 */
#ifndef BENCH_RESULTS_H
#define BENCH_RESULTS_H

#include <stdio.h>

/* What a measurement belongs to; NULL strings and negative numbers are
 * written as empty fields. */
typedef struct row_key {
    const char *section;   /* "scaling", "equal_error", ... */
    const char *case_name; /* medium or regime */
    const char *estimator; /* "decoupled", "brute_force", "reference" */
    double N;              /* steps per camera ray (scaling) */
    double L;              /* light samples */
    double step_rate;
    double shadow_rate;    /* shadow rays' step rate (equal_error) */
    const char *jitter;
    double rpp;            /* camera rays per pixel */
} row_key;

/*! row_key_empty() : a key with every field unset. */
row_key row_key_empty(const char *section, const char *case_name, const char *estimator);

typedef struct results {
    FILE *csv;
    char summary[2048];
    char extrapolated[256]; /* comma-separated names of extrapolated figures */
    char unsound[256];      /* and of figures withheld for their reference */
} results;

/*! results_open() : create (truncate) the CSV at path and write its header.
 *  @return 1 on success. */
int results_open(results *r, const char *path);
void results_close(results *r);

/*! results_row() : one measurement. */
void results_row(results *r, const row_key *key, const char *metric, double value);

/*! results_summary() : append "key=value" (value printed with %.3g, or
 *  "na" when not finite) to the summary line. */
void results_summary(results *r, const char *key, double value);

/*! results_note_extrapolated() : name a summary figure that rests on an
 *  extrapolation; results_summary_line() lists them as extrapolated=... */
void results_note_extrapolated(results *r, const char *name);

/*! results_note_unsound() : name a summary figure withheld because its
 *  reference is not good enough at its level; results_summary_line() lists
 *  them as unsound_reference=... */
void results_note_unsound(results *r, const char *name);

/*! results_summary_line() : the summary pairs, then extrapolated=LIST and
 *  unsound_reference=LIST (each or none). Valid until the next call on r. */
const char *results_summary_line(results *r);

/*! jitter_name() : "step", "ray" or "midpoint". */
const char *jitter_name(int jitter);

#endif
