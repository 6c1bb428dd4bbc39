/*
 * results.c - results.csv and the summary line.
 */
#include <math.h>
#include <string.h>

#include "decoupled.h"
#include "results.h"

row_key row_key_empty(const char *section, const char *case_name, const char *estimator)
{
    row_key k = {section, case_name, estimator, -1, -1, -1, -1, NULL, -1};
    return k;
}

int results_open(results *r, const char *path)
{
    memset(r, 0, sizeof *r);
    r->csv = fopen(path, "w");
    if (!r->csv) return 0;
    fprintf(r->csv, "section,case,estimator,N,L,step_rate,shadow_rate,jitter,rpp,metric,value\n");
    return 1;
}

void results_close(results *r)
{
    if (r->csv) fclose(r->csv);
    r->csv = NULL;
}

static void number(FILE *f, double v)
{
    if (v >= 0.0) fprintf(f, "%.6g", v);
    fputc(',', f);
}

void results_row(results *r, const row_key *k, const char *metric, double value)
{
    if (!r->csv) return;
    fprintf(r->csv, "%s,%s,%s,", k->section ? k->section : "", k->case_name ? k->case_name : "",
            k->estimator ? k->estimator : "");
    number(r->csv, k->N);
    number(r->csv, k->L);
    number(r->csv, k->step_rate);
    number(r->csv, k->shadow_rate);
    fprintf(r->csv, "%s,", k->jitter ? k->jitter : "");
    number(r->csv, k->rpp);
    if (isfinite(value)) fprintf(r->csv, "%s,%.9g\n", metric, value);
    else fprintf(r->csv, "%s,\n", metric);
    fflush(r->csv);
}

void results_summary(results *r, const char *key, double value)
{
    const size_t used = strlen(r->summary);
    char *p = r->summary + used;
    const size_t left = sizeof r->summary - used;
    if (isfinite(value)) snprintf(p, left, " %s=%.3g", key, value);
    else snprintf(p, left, " %s=na", key);
}

void results_note_extrapolated(results *r, const char *name)
{
    const size_t used = strlen(r->extrapolated);
    snprintf(r->extrapolated + used, sizeof r->extrapolated - used, "%s%s", used ? "," : "", name);
}

void results_note_unsound(results *r, const char *name)
{
    const size_t used = strlen(r->unsound);
    snprintf(r->unsound + used, sizeof r->unsound - used, "%s%s", used ? "," : "", name);
}

const char *results_summary_line(results *r)
{
    const size_t used = strlen(r->summary);
    snprintf(r->summary + used, sizeof r->summary - used, " extrapolated=%s unsound_reference=%s",
             r->extrapolated[0] ? r->extrapolated : "none", r->unsound[0] ? r->unsound : "none");
    return r->summary;
}

const char *jitter_name(int jitter)
{
    switch (jitter) {
    case DC_JITTER_PER_STEP: return "step";
    case DC_JITTER_PER_RAY: return "ray";
    case DC_JITTER_MIDPOINT: return "midpoint";
    }
    return "?";
}
