/*
 * dcfit.c - extinction fits by nonlinear least squares (Ceres).
 *
 *   dcfit library --plugins DIR [--json OUT] [--rays N] [--result FILE]
 *       fit sigma_t and ramp coefficients to transmittance curves computed
 *       by the library itself, assert them against the media's true
 *       coefficients, print one line per check and "N passed, N failed".
 *       --result writes the line "fit-library P F 0" for make check.
 *   dcfit table IN.json OUT.json
 *       fit the observations in IN.json (see table_fit.h) and write the
 *       estimates, standard errors, error bounds and residuals to OUT.json.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "decoupled.h"
#include "library_fits.h"
#include "table_fit.h"

static int usage(void)
{
    fprintf(stderr, "usage: dcfit library --plugins DIR [--json OUT] [--rays N] [--result FILE]\n"
                    "       dcfit table IN.json OUT.json\n");
    return 2;
}

static int run_library(int argc, char **argv)
{
    library_fit_options opt = {NULL, NULL, 16};
    const char *result = NULL;
    for (int i = 2; i < argc; ++i) {
        if (i + 1 >= argc) {
            fprintf(stderr, "dcfit: option '%s' needs a value\n", argv[i]);
            return usage();
        }
        if (!strcmp(argv[i], "--plugins")) {
            opt.plugin_path = argv[++i];
        } else if (!strcmp(argv[i], "--json")) {
            opt.json_path = argv[++i];
        } else if (!strcmp(argv[i], "--result")) {
            result = argv[++i];
        } else if (!strcmp(argv[i], "--rays")) {
            char *end;
            long n = strtol(argv[++i], &end, 10);
            if (*end || n < 1 || n > 256) {
                fprintf(stderr, "dcfit: --rays '%s' is not an integer in [1, 256]\n", argv[i]);
                return 2;
            }
            opt.rays_per_distance = (int)n;
        } else {
            fprintf(stderr, "dcfit: unknown option '%s'\n", argv[i]);
            return usage();
        }
    }
    if (!opt.plugin_path) {
        fprintf(stderr, "dcfit: library needs --plugins DIR (the folder holding ramp.so)\n");
        return usage();
    }
    fit_tally tally = {0, 0};
    int rc = library_fits_run(&opt, &tally);
    if (rc != 0) tally.failed++;
    printf("fit-library: %d passed, %d failed\n", tally.passed, tally.failed);
    if (result && fit_write_result_line(result, "fit-library", &tally) != 0) return 1;
    return tally.failed ? 1 : 0;
}

int main(int argc, char **argv)
{
    if (dc_version_number() != DC_VERSION_NUMBER) {
        fprintf(stderr, "dcfit: built against decoupled %s but linked with %s\n", DC_VERSION_STRING,
                dc_version_string());
        return 1;
    }
    if (argc < 2) return usage();
    if (!strcmp(argv[1], "library")) return run_library(argc, argv);
    if (!strcmp(argv[1], "table")) {
        if (argc != 4) return usage();
        return table_fit_run(argv[2], argv[3]) == 0 ? 0 : 1;
    }
    return usage();
}
