/*
 * section_threads.c - speed-up on two threads: dcrender (the host
 * renderer) rendering the WDAS cloud with -t 1 and -t 2, timed by its own
 * statistics line (render only, no file loading); and the benchmark's own
 * pthread renderer on the same view, for comparison and as the fallback
 * when dcrender is not built.
 */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "render.h"
#include "sections.h"
#include "stage.h"

#define THREADS_W 160
#define THREADS_H 120

/* Write a dcrender scene of the cloud as the benchmark stages it. */
static int write_scene(const scene *sc, const char *data_dir, const char *path, int spp)
{
    char data[PATH_MAX];
    if (!realpath(data_dir, data)) return 0;
    float c[3];
    scene_center(sc, c);
    const camera *cam = &sc->cam;
    const light *l = &sc->lights.lights[0];
    FILE *f = fopen(path, "w");
    if (!f) return 0;
    fprintf(f,
            "{\n"
            "  \"camera\": {\"type\": \"perspective\", \"position\": [%.6g, %.6g, %.6g],\n"
            "             \"look_at\": [%.6g, %.6g, %.6g], \"up\": [0, 1, 0], \"fov\": 14},\n"
            "  \"film\": {\"width\": %d, \"height\": %d, \"samples\": %d, \"seed\": 1},\n"
            "  \"integrator\": {\"estimator\": \"decoupled\", \"step_rate\": 1.0, \"light_samples\": 2,\n"
            "                 \"jitter\": \"per_step\", \"max_bounces\": 2},\n"
            "  \"lights\": [{\"type\": \"point\", \"position\": [%.6g, %.6g, %.6g], \"intensity\": %.6g}],\n"
            "  \"volumes\": [{\"name\": \"wdas_cloud\", \"shader\": \"vdb\",\n"
            "               \"params\": {\"filename\": \"%s/vdb/wdas_cloud_sixteenth.vdb\",\n"
            "                          \"density_scale\": 0.05, \"albedo\": [0.9, 0.9, 0.9], \"g\": 0.3}}]\n"
            "}\n",
            (double)cam->position[0], (double)cam->position[1], (double)cam->position[2], (double)c[0],
            (double)c[1], (double)c[2], THREADS_W, THREADS_H, spp, (double)l->position[0],
            (double)l->position[1], (double)l->position[2], (double)l->value[0], data);
    return fclose(f) == 0;
}

/* Run dcrender and read the render time from its statistics line. */
static double run_dcrender(const bench_options *opt, const char *scene_path, int threads)
{
    char cmd[3 * PATH_MAX], line[1024];
    snprintf(cmd, sizeof cmd, "'%s' '%s' -o '%s/threads.exr' -t %d --plugin-path '%s' 2>&1",
             opt->paths.dcrender, scene_path, opt->paths.out_dir, threads, opt->paths.plugin_dir);
    FILE *p = popen(cmd, "r");
    if (!p) return NAN;
    double seconds = NAN;
    while (fgets(line, sizeof line, p)) {
        const char *s = strstr(line, "dcrender: ");
        double v;
        if (s && sscanf(s, "dcrender: %lf s wall", &v) == 1) seconds = v;
    }
    if (pclose(p) != 0) return NAN;
    return seconds;
}

/* The benchmark's own renderer: wall seconds on the given threads. */
static double run_own(const scene *sc, int threads, int spp)
{
    renderer r;
    image img;
    if (renderer_create(&r, sc, threads) != DC_OK) return NAN;
    if (!image_create(&img, THREADS_W, THREADS_H)) {
        renderer_destroy(&r);
        return NAN;
    }
    render_settings rs;
    render_settings_init(&rs);
    rs.light_samples = 2;
    rs.max_bounces = 2;
    double best = INFINITY;
    for (int rep = 0; rep < 2; ++rep) {
        image_clear(&img);
        if (render_pass(&r, &rs, 7, 0, (uint32_t)spp, &img) != DC_OK) best = NAN;
        else if (r.wall_seconds < best) best = r.wall_seconds;
    }
    image_destroy(&img);
    renderer_destroy(&r);
    return best;
}

int section_threads(const bench_options *opt, results *res)
{
    static scene sc;
    scene_options so = {MEDIUM_CLOUD, 25, 0.05f, 0.9f, 0.3f, 0, NULL, 0, 0.0f, 0};
    if (scene_create(&sc, &opt->paths, &so) != DC_OK) return 1;
    stage_cloud_front(&sc, (float)THREADS_W / THREADS_H);
    stage_point_sun(&sc);
    const int spp = opt->quick ? 1 : 8;
    printf("\n== Threads: the WDAS cloud, %dx%d, %d rays per pixel, decoupled L=2, 2 bounces ==\n", THREADS_W,
           THREADS_H, spp);
    double dc1 = NAN, dc2 = NAN;
    char scene_path[PATH_MAX];
    snprintf(scene_path, sizeof scene_path, "%s/threads_cloud.json", opt->paths.out_dir);
    if (opt->paths.dcrender && access(opt->paths.dcrender, X_OK) == 0 &&
        write_scene(&sc, opt->paths.data_dir, scene_path, spp)) {
        for (int rep = 0; rep < 2; ++rep) {
            const double a = run_dcrender(opt, scene_path, 1), b = run_dcrender(opt, scene_path, 2);
            if (!(dc1 <= a)) dc1 = a;
            if (!(dc2 <= b)) dc2 = b;
        }
    }
    const double own1 = run_own(&sc, 1, spp), own2 = run_own(&sc, 2, spp);
    row_key k = row_key_empty("threads", "wdas", "dcrender");
    k.rpp = spp;
    results_row(res, &k, "seconds_1", dc1);
    results_row(res, &k, "seconds_2", dc2);
    results_row(res, &k, "speedup", dc1 / dc2);
    k.estimator = "dcbench";
    results_row(res, &k, "seconds_1", own1);
    results_row(res, &k, "seconds_2", own2);
    results_row(res, &k, "speedup", own1 / own2);
    if (isfinite(dc1) && isfinite(dc2))
        printf("dcrender -t 1: %.2f s, -t 2: %.2f s: speed-up %.2fx\n", dc1, dc2, dc1 / dc2);
    else
        printf("dcrender: not available (or failed); the figure below is the benchmark's own renderer\n");
    printf("dcbench renderer, 1 thread: %.2f s, 2 threads: %.2f s: speed-up %.2fx\n", own1, own2, own1 / own2);
    results_summary(res, "threads2", isfinite(dc1) && isfinite(dc2) ? dc1 / dc2 : own1 / own2);
    scene_destroy(&sc);
    return !(isfinite(own1) && isfinite(own2));
}
