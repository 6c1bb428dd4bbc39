/*
 * dcbench.c - the performance harness of the decoupled library: eight
 * sections (scaling in N, equal error, integrator overhead, batched
 * evaluation, threads, grid lookups against a dense copy, the Python
 * package's batches against dcrender, shadow rays at equal error), a table
 * on stdout, results.csv in the output
 * folder, and a last line of stdout that sums it all up:
 *   bench: N=100 L=1 points_ratio_dense=... threads2=...
 */
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "clock.h"
#include "sections.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: dcbench --data DIR --plugins DIR --out DIR [options]\n"
            "  --data DIR       folder holding vdb/wdas_cloud_sixteenth.vdb and vdb/smoke.vdb\n"
            "  --plugins DIR    folder holding vdb.so and noise.so\n"
            "  --out DIR        results.csv, cached references, scratch files\n"
            "  --dcrender FILE  the host renderer, for the threads and batch sections (optional)\n"
            "  --python FILE    the project's Python (build/venv/bin/python), for the batch section\n"
            "  --python-path DIR  the folder of the decoupled package (python/), for the batch section\n"
            "  --batch-script FILE  bench/batch_python.py, for the batch section\n"
            "  --mitsuba-script FILE  bench/mitsuba_bench.py, for the mitsuba section\n"
            "  --mitsuba-path DIR  hosts/mitsuba (the scenes module), for the mitsuba section\n"
            "  --sections LIST  comma-separated subset of scaling,error,overhead,batching,threads,\n"
            "                   dense_copy,batch,shadow,mitsuba,depth (depth: regime (c) per\n"
            "                   depth choice, not in the default run)\n"
            "  --regimes IDS    equal-error regimes to run (default abcde)\n"
            "  --threads N      threads for building references and sweeping (default 2)\n"
            "  --guide-points K light-guide points of the guided decoupled sweep (default 16;\n"
            "                   0 sweeps the plain sigma_s T pdf only)\n"
            "  --estimators LIST equal-error sweeps to run, a comma-separated subset of\n"
            "                   decoupled,decoupled_equiangular,decoupled_mis,decoupled_guided,\n"
            "                   brute_force,tracking (default all but decoupled_mis, which\n"
            "                   runs only when named and where a regime has a sphere light;\n"
            "                   speed-ups need brute_force, the equiangular ratio decoupled\n"
            "                   and decoupled_equiangular); the dense_copy section runs\n"
            "                   the decoupled and brute_force renders named here\n"
            "  --guide-rate R   step rate of the guide's shadow rays relative to the shadow\n"
            "                   step rate, (0, 1] (default 0.25)\n"
            "  --no-shadow-urm  equal error: do not sweep plain decoupled and brute force once\n"
            "                   more each with shadow rays by unbiased ray marching (by default\n"
            "                   they are, on budgets of their own, and every regime's speed-ups\n"
            "                   are given without them and, as speedup_X_Npct_urm, with them)\n"
            "  --quick          smaller sweeps: checks the harness, not the library\n");
}

static int wants(const char *list, const char *name)
{
    if (!list) return 1;
    const size_t n = strlen(name);
    for (const char *p = list; (p = strstr(p, name)); p += n)
        if ((p == list || p[-1] == ',') && (p[n] == ',' || p[n] == '\0')) return 1;
    return 0;
}

int main(int argc, char **argv)
{
    setvbuf(stdout, NULL, _IOLBF, 0); /* the table shows as it grows, even through tee */
    bench_options opt;
    memset(&opt, 0, sizeof opt);
    opt.threads = 2;
    opt.regimes = "abcde";
    opt.guide_points = 16;
    opt.guide_rate = 0.25f;
    opt.shadow_urm = 1;
    const char *sections = NULL;
    static const struct option longs[] = {
        {"data", required_argument, NULL, 'd'},     {"plugins", required_argument, NULL, 'p'},
        {"out", required_argument, NULL, 'o'},      {"dcrender", required_argument, NULL, 'r'},
        {"sections", required_argument, NULL, 's'}, {"regimes", required_argument, NULL, 'g'},
        {"threads", required_argument, NULL, 't'},  {"quick", no_argument, NULL, 'q'},
        {"guide-points", required_argument, NULL, 'k'}, {"guide-rate", required_argument, NULL, 'R'},
        {"estimators", required_argument, NULL, 'e'},   {"no-shadow-urm", no_argument, NULL, 'u'},
        {"python", required_argument, NULL, 'P'},   {"python-path", required_argument, NULL, 'Y'},
        {"batch-script", required_argument, NULL, 'B'},
        {"mitsuba-script", required_argument, NULL, 'M'}, {"mitsuba-path", required_argument, NULL, 'Z'},
        {"help", no_argument, NULL, 'h'},           {NULL, 0, NULL, 0}};
    int c;
    while ((c = getopt_long(argc, argv, "h", longs, NULL)) != -1) {
        switch (c) {
        case 'd': opt.paths.data_dir = optarg; break;
        case 'p': opt.paths.plugin_dir = optarg; break;
        case 'o': opt.paths.out_dir = optarg; break;
        case 'r': opt.paths.dcrender = optarg; break;
        case 'P': opt.paths.python = optarg; break;
        case 'Y': opt.paths.python_path = optarg; break;
        case 'B': opt.paths.batch_script = optarg; break;
        case 'M': opt.paths.mitsuba_script = optarg; break;
        case 'Z': opt.paths.mitsuba_path = optarg; break;
        case 's': sections = optarg; break;
        case 'g': opt.regimes = optarg; break;
        case 't':
            opt.threads = atoi(optarg);
            if (opt.threads < 1 || opt.threads > 8) {
                fprintf(stderr, "dcbench: --threads %s is not in [1, 8]\n", optarg);
                return 2;
            }
            break;
        case 'q': opt.quick = 1; break;
        case 'e': opt.estimators = optarg; break;
        case 'u': opt.shadow_urm = 0; break;
        case 'k':
            opt.guide_points = atoi(optarg);
            if (opt.guide_points < 0 || opt.guide_points > 256) {
                fprintf(stderr, "dcbench: --guide-points %s is not in [0, 256]\n", optarg);
                return 2;
            }
            break;
        case 'R':
            opt.guide_rate = (float)atof(optarg);
            if (!(opt.guide_rate > 0.0f && opt.guide_rate <= 1.0f)) {
                fprintf(stderr, "dcbench: --guide-rate %s is not in (0, 1]\n", optarg);
                return 2;
            }
            break;
        case 'h': usage(stdout); return 0;
        default: usage(stderr); return 2;
        }
    }
    if (!opt.paths.data_dir || !opt.paths.plugin_dir || !opt.paths.out_dir || optind != argc) {
        usage(stderr);
        return 2;
    }
    static const char *const known[] = {"scaling", "error",  "overhead", "batching", "threads",
                                        "dense_copy", "batch", "shadow", "mitsuba", "depth"};
    if (sections) {
        char copy[256];
        snprintf(copy, sizeof copy, "%s", sections);
        for (char *tok = strtok(copy, ","); tok; tok = strtok(NULL, ",")) {
            int ok = 0;
            for (size_t i = 0; i < sizeof known / sizeof known[0]; ++i) ok |= strcmp(tok, known[i]) == 0;
            if (!ok) {
                fprintf(stderr, "dcbench: --sections: unknown section '%s'\n", tok);
                return 2;
            }
        }
    }
    if (mkdir(opt.paths.out_dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "dcbench: cannot create '%s': %s\n", opt.paths.out_dir, strerror(errno));
        return 1;
    }
    char csv[4096];
    snprintf(csv, sizeof csv, "%s/results.csv", opt.paths.out_dir);
    results res;
    if (!results_open(&res, csv)) {
        fprintf(stderr, "dcbench: cannot write '%s': %s\n", csv, strerror(errno));
        return 1;
    }
    const double t0 = clock_wall();
    int bad = 0;
    if (wants(sections, "scaling")) bad |= section_scaling(&opt, &res);
    if (wants(sections, "error")) bad |= section_equal_error(&opt, &res);
    if (wants(sections, "overhead")) bad |= section_overhead(&opt, &res);
    if (wants(sections, "batching")) bad |= section_batching(&opt, &res);
    if (wants(sections, "threads")) bad |= section_threads(&opt, &res);
    if (wants(sections, "dense_copy")) bad |= section_dense_copy(&opt, &res);
    if (wants(sections, "batch")) bad |= section_batch(&opt, &res);
    if (wants(sections, "shadow")) bad |= section_shadow(&opt, &res);
    if (wants(sections, "mitsuba")) bad |= section_mitsuba(&opt, &res);
    if (sections && wants(sections, "depth")) bad |= section_depth(&opt, &res);
    results_close(&res);
    fprintf(stderr, "dcbench: %.0f s; results in %s\n", clock_wall() - t0, csv);
    if (bad) fprintf(stderr, "dcbench: some sections failed (see above)\n");
    printf("bench: N=100 L=1%s\n", results_summary_line(&res));
    return bad ? 1 : 0;
}
