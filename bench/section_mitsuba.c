/*
 * section_mitsuba.c - the Mitsuba 3 integrator (decoupled.mitsuba,
 * docs/HOSTS.md "Mitsuba 3") against Mitsuba's own volpath on the same
 * medium: the WDAS cloud over a diffuse ground under a sun and a sphere
 * light (hosts/mitsuba/mitsuba_scenes.py, scene 2), both in llvm_ad_rgb
 * on 2 threads, at equal error. bench/mitsuba_bench.py renders a long
 * volpath reference (cached in the output folder), then each renderer at
 * doubling sample counts, and prints the CPU seconds each needs for an
 * RMSE of 3e-2 and of 1e-2 against it, single scattering (max_depth 2)
 * and all orders.
 *   mitsuba_speedup_ss = volpath's CPU / ours at RMSE 1e-2, single scattering
 *   mitsuba_speedup_ms = the same with every order of scattering
 *   mitsuba_speedup_ss_cloud, _ms_cloud = the same over the cloud's
 *   pixels alone, at RMSE 3e-3 (single) and 1e-2 (all orders)
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "sections.h"

#define MITSUBA_KEYS 21

int section_mitsuba(const bench_options *opt, results *res)
{
    const int w = opt->quick ? 48 : 64, h = opt->quick ? 36 : 48;
    printf("\n== Mitsuba: the integrator decoupled against Mitsuba's volpath, the WDAS cloud over the "
           "ground %dx%d, llvm_ad_rgb, 2 threads ==\n", w, h);
    if (!opt->paths.python || !opt->paths.python_path || !opt->paths.mitsuba_script || !opt->paths.mitsuba_path) {
        printf("mitsuba: needs --python, --python-path, --mitsuba-script and --mitsuba-path (make bench "
               "gives them)\n");
        results_summary(res, "mitsuba_speedup_ss", NAN);
        results_summary(res, "mitsuba_speedup_ms", NAN);
        return 1;
    }
    char cmd[8192], line[1024];
    snprintf(cmd, sizeof cmd,
             "DC_PLUGIN_PATH='%s' PYTHONPATH='%s:%s' '%s' '%s' --data '%s' --out '%s' --width %d --height %d "
             "--threads 2%s 2>&1",
             opt->paths.plugin_dir, opt->paths.python_path, opt->paths.mitsuba_path, opt->paths.python,
             opt->paths.mitsuba_script, opt->paths.data_dir, opt->paths.out_dir, w, h,
             opt->quick ? " --quick" : "");
    static const char *const keys[MITSUBA_KEYS] = {
        "ss_ours_cpu_3e-2", "ss_volpath_cpu_3e-2", "ss_speedup_3e-2", "ss_ours_cpu_1e-2", "ss_volpath_cpu_1e-2",
        "ss_speedup_1e-2",  "ms_ours_cpu_3e-2",    "ms_volpath_cpu_3e-2", "ms_speedup_3e-2", "ms_ours_cpu_1e-2",
        "ms_volpath_cpu_1e-2", "ms_speedup_1e-2", "ss_reference_noise_rmse", "ms_reference_noise_rmse",
        "ss_ours_cpu_cloud_3e-3", "ss_volpath_cpu_cloud_3e-3", "ss_speedup_cloud_3e-3", "ms_ours_cpu_cloud_1e-2",
        "ms_volpath_cpu_cloud_1e-2", "ms_speedup_cloud_1e-2", "cloud_pixels"};
    double v[MITSUBA_KEYS];
    for (int k = 0; k < MITSUBA_KEYS; ++k) v[k] = NAN;
    FILE *p = popen(cmd, "r");
    if (!p) return 1;
    while (fgets(line, sizeof line, p)) {
        char key[64];
        double x;
        if (line[0] == '#') {
            fputs(line, stdout); /* the sweeps, as they go */
            continue;
        }
        if (sscanf(line, "%63[a-z0-9_-]=%lf", key, &x) != 2) {
            fputs(line, stderr); /* a traceback, say */
            continue;
        }
        for (int k = 0; k < MITSUBA_KEYS; ++k)
            if (strcmp(key, keys[k]) == 0) v[k] = x;
    }
    const int ok = pclose(p) == 0;
    printf("%-28s %14s %14s %10s\n", "CPU s to RMSE", "decoupled", "volpath", "speed-up");
    static const char *const labels[2] = {"single scattering", "all orders"};
    static const char *const cases[2] = {"ss", "ms"};
    for (int c = 0; c < 2; ++c)
        for (int e = 0; e < 2; ++e) {
            const double *r = &v[6 * c + 3 * e];
            printf("%-18s %-9s %14.3f %14.3f %9.2fx\n", labels[c], e ? "1e-2" : "3e-2", r[0], r[1], r[2]);
            row_key key = row_key_empty("mitsuba", cases[c], "decoupled");
            results_row(res, &key, e ? "cpu_s_to_rmse_1e-2" : "cpu_s_to_rmse_3e-2", r[0]);
            key.estimator = "volpath";
            results_row(res, &key, e ? "cpu_s_to_rmse_1e-2" : "cpu_s_to_rmse_3e-2", r[1]);
            results_row(res, &key, e ? "speedup_1e-2" : "speedup_3e-2", r[2]);
        }
    for (int c = 0; c < 2; ++c) {
        const double *r = &v[14 + 3 * c];
        static const char *const level[2] = {"3e-3", "1e-2"};
        char what[64];
        snprintf(what, sizeof what, "cloud %s", level[c]);
        printf("%-18s %-9s %14.3f %14.3f %9.2fx\n", labels[c], what, r[0], r[1], r[2]);
        row_key key = row_key_empty("mitsuba", cases[c], "decoupled");
        snprintf(what, sizeof what, "cpu_s_to_cloud_rmse_%s", level[c]);
        results_row(res, &key, what, r[0]);
        key.estimator = "volpath";
        results_row(res, &key, what, r[1]);
        snprintf(what, sizeof what, "speedup_cloud_%s", level[c]);
        results_row(res, &key, what, r[2]);
    }
    printf("(cloud: the %.0f pixels whose camera ray the cloud attenuates by more than 10%% and that see no surface)\n", v[20]);
    printf("reference noise (RMSE, taken off): %.5f single, %.5f all orders\n", v[12], v[13]);
    printf("mitsuba_speedup_ss = %.2fx (target >= 10), mitsuba_speedup_ms = %.2fx (target >= 3), at RMSE 1e-2\n",
           v[5], v[11]);
    results_summary(res, "mitsuba_speedup_ss", v[5]);
    results_summary(res, "mitsuba_speedup_ms", v[11]);
    results_summary(res, "mitsuba_speedup_ss_cloud", v[16]);
    results_summary(res, "mitsuba_speedup_ms_cloud", v[19]);
    return !(ok && isfinite(v[5]) && isfinite(v[11]));
}
