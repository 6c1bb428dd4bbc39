/*
 * main.c - dcrender: render a JSON scene with the decoupled library into an
 * OpenEXR image (and optionally a PNG preview through OpenColorIO).
 *
 *   dcrender SCENE.json -o OUT.exr [--png OUT.png] [-t N] [--exposure E]
 *            [--spp N] [--seed N] [--crop X0,Y0,X1,Y1] [--ocio CONFIG]
 *            [--plugin-path DIRS] [--no-scene-plugins] [-q]
 *
 * Outputs are written to temporary files beside their destination and
 * renamed into place, so a failed or interrupted run leaves no image at all.
 * An output that is the scene (or the other output, or the OpenColorIO
 * config), compared by device and inode, or that exists and is not a regular
 * file, is refused before anything is rendered.
 */
#include <errno.h>    /* errno */
#include <getopt.h>   /* getopt_long */
#include <limits.h>   /* INT_MAX */
#include <math.h>     /* isfinite */
#include <signal.h>   /* sigaction, sig_atomic_t */
#include <stdio.h>    /* fprintf, snprintf, rename */
#include <stdlib.h>   /* strtoll, strtof, malloc, getenv, mkstemp */
#include <string.h>   /* strrchr, strcmp, strerror, memset */
#include <unistd.h>   /* isatty, access, sysconf, write, _exit */

#include "decoupled.h"
#include "image_io.h"
#include "output.h"
#include "render.h"
#include "scene.h"

/* The preview's OpenColorIO config and the plugins are found relative to the
 * executable, so the build tree (build/bin, build/share, build/plugins) and an
 * installed tree (PREFIX/bin, PREFIX/share/decoupled, PREFIX/lib/decoupled)
 * both work without configuration. */
#define DCRENDER_OCIO_RELATIVE "../share/decoupled/ocio/config.ocio"
#define DCRENDER_PLUGINS_RELATIVE "../plugins:../lib/decoupled/plugins"

enum { EXIT_USAGE = 2, EXIT_INTERRUPTED = 130 };

typedef struct cli {
    const char *scene_path;
    const char *exr_path;
    const char *png_path;
    const char *ocio_path;
    const char *plugin_path;
    char default_ocio[4096];     /* beside the executable, see above */
    char default_plugins[8192];
    float exposure;
    int threads;
    int spp;            /* 0: from the scene */
    long long seed;     /* < 0: from the scene */
    int has_crop;
    int crop[4];
    int quiet;
    int no_scene_plugins; /* plugins only from the plugin path and built-ins */
} cli;

static void print_usage(FILE *out)
{
    fprintf(out,
            "usage: dcrender SCENE.json -o OUT.exr [options]\n"
            "Render a scene of volumes, surfaces and lights with decoupled ray marching.\n"
            "\n"
            "  -o, --output FILE       OpenEXR image to write (float R, G, B, A)\n"
            "      --png FILE          also write an 8-bit sRGB preview through OpenColorIO\n"
            "      --exposure STOPS    scale the preview by 2^STOPS (default 0)\n"
            "      --ocio FILE         OpenColorIO config of the preview (default: $OCIO,\n"
            "                          else the config shipped with dcrender)\n"
            "  -t, --threads N         render threads (default: all cores)\n"
            "      --spp N             samples per pixel (overrides film.samples)\n"
            "      --seed N            random seed (overrides film.seed)\n"
            "      --crop X0,Y0,X1,Y1  render only pixels [X0, X1) x [Y0, Y1) of the film\n"
            "      --plugin-path DIRS  colon-separated folders searched for shader plugins\n"
            "                          (before $DC_PLUGIN_PATH; default: ../plugins and\n"
            "                          ../lib/decoupled/plugins beside the executable)\n"
            "      --no-scene-plugins  refuse scenes whose 'plugin' (or 'shader') names a\n"
            "                          file: shaders come only from the plugin path and the\n"
            "                          built-ins (for scenes from untrusted sources)\n"
            "  -q, --quiet             no progress bar and no statistics line\n"
            "  -h, --help              show this help\n"
            "\n"
            "The scene format is described in docs/SCENE.md. Exit status: 0 on success,\n"
            "1 for a bad scene or a failed render or write, 2 for bad options (outputs\n"
            "that are an input, or not regular files, included), 130 when interrupted\n"
            "(a second SIGINT or SIGTERM stops at once); no output file is left behind\n"
            "on failure.\n");
}

static int parse_int(const char *text, const char *option, long long lo, long long hi,
                     long long *out)
{
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (errno || end == text || *end != '\0' || v < lo || v > hi) {
        fprintf(stderr, "dcrender: %s: '%s' is not an integer in [%lld, %lld]\n", option, text,
                lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

static int parse_crop(const char *text, int crop[4])
{
    char *end;
    const char *p = text;
    for (int i = 0; i < 4; ++i) {
        errno = 0;
        long v = strtol(p, &end, 10);
        if (errno || end == p || v < 0 || v > INT_MAX || (i < 3 ? *end != ',' : *end != '\0')) {
            fprintf(stderr, "dcrender: --crop: '%s' is not X0,Y0,X1,Y1 (four non-negative "
                            "integers)\n", text);
            return -1;
        }
        crop[i] = (int)v;
        p = end + 1;
    }
    return 0;
}

static void paths_beside_executable(const char *relative, char *out, size_t size);

static int parse_cli(int argc, char **argv, cli *c)
{
    enum { OPT_PNG = 256, OPT_EXPOSURE, OPT_OCIO, OPT_SPP, OPT_SEED, OPT_CROP, OPT_PLUGIN_PATH,
           OPT_NO_SCENE_PLUGINS };
    static const struct option options[] = {
        {"output", required_argument, NULL, 'o'},
        {"png", required_argument, NULL, OPT_PNG},
        {"exposure", required_argument, NULL, OPT_EXPOSURE},
        {"ocio", required_argument, NULL, OPT_OCIO},
        {"threads", required_argument, NULL, 't'},
        {"spp", required_argument, NULL, OPT_SPP},
        {"seed", required_argument, NULL, OPT_SEED},
        {"crop", required_argument, NULL, OPT_CROP},
        {"plugin-path", required_argument, NULL, OPT_PLUGIN_PATH},
        {"no-scene-plugins", no_argument, NULL, OPT_NO_SCENE_PLUGINS},
        {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    memset(c, 0, sizeof *c);
    paths_beside_executable(DCRENDER_OCIO_RELATIVE, c->default_ocio, sizeof c->default_ocio);
    paths_beside_executable(DCRENDER_PLUGINS_RELATIVE, c->default_plugins, sizeof c->default_plugins);
    c->seed = -1;
    long long v;
    int ch;
    opterr = 0;
    while ((ch = getopt_long(argc, argv, ":o:t:qh", options, NULL)) != -1) {
        switch (ch) {
        case 'o': c->exr_path = optarg; break;
        case OPT_PNG: c->png_path = optarg; break;
        case OPT_OCIO: c->ocio_path = optarg; break;
        case OPT_PLUGIN_PATH: c->plugin_path = optarg; break;
        case OPT_NO_SCENE_PLUGINS: c->no_scene_plugins = 1; break;
        case OPT_EXPOSURE: {
            char *end;
            errno = 0;
            float e = strtof(optarg, &end);
            if (errno || end == optarg || *end != '\0' || !isfinite(e) || e < -64.0f || e > 64.0f) {
                fprintf(stderr, "dcrender: --exposure: '%s' is not a number in [-64, 64]\n", optarg);
                return -1;
            }
            c->exposure = e;
            break;
        }
        case 't':
            if (parse_int(optarg, "--threads", 1, 1024, &v)) return -1;
            c->threads = (int)v;
            break;
        case OPT_SPP:
            if (parse_int(optarg, "--spp", 1, 1 << 20, &v)) return -1;
            c->spp = (int)v;
            break;
        case OPT_SEED:
            if (parse_int(optarg, "--seed", 0, (long long)INT64_MAX, &v)) return -1;
            c->seed = v;
            break;
        case OPT_CROP:
            if (parse_crop(optarg, c->crop)) return -1;
            c->has_crop = 1;
            break;
        case 'q': c->quiet = 1; break;
        case 'h': print_usage(stdout); exit(0);
        case ':':
            fprintf(stderr, "dcrender: option '%s' needs a value\n", argv[optind - 1]);
            return -1;
        default:
            fprintf(stderr, "dcrender: unknown option '%s' (see dcrender --help)\n",
                    argv[optind - 1]);
            return -1;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, optind >= argc ? "dcrender: no scene file given (see dcrender --help)\n"
                                       : "dcrender: exactly one scene file expected\n");
        return -1;
    }
    c->scene_path = argv[optind];
    if (!c->exr_path) {
        fprintf(stderr, "dcrender: no output given: -o OUT.exr is required\n");
        return -1;
    }
    if (!c->ocio_path) c->ocio_path = getenv("OCIO");
    if (!c->ocio_path || !c->ocio_path[0]) c->ocio_path = c->default_ocio;
    if (!c->plugin_path) c->plugin_path = c->default_plugins;
    if (c->threads == 0) {
        long cores = sysconf(_SC_NPROCESSORS_ONLN);
        c->threads = cores > 0 ? (int)(cores < 1024 ? cores : 1024) : 1;
    }
    return 0;
}

/* Fill the defaults that live beside the executable: <exe dir>/REL, for each
 * colon-separated REL. Falls back to the relative paths themselves. */
static void paths_beside_executable(const char *relative, char *out, size_t size)
{
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    const char *slash = NULL;
    if (n > 0) {
        exe[n] = '\0';
        slash = strrchr(exe, '/');
    }
    size_t used = 0;
    out[0] = '\0';
    for (const char *rel = relative; *rel;) {
        const char *end = strchr(rel, ':');
        int len = end ? (int)(end - rel) : (int)strlen(rel);
        int w = slash ? snprintf(out + used, size - used, "%s%.*s/%.*s", used ? ":" : "", (int)(slash - exe), exe, len, rel)
                      : snprintf(out + used, size - used, "%s%.*s", used ? ":" : "", len, rel);
        if (w < 0 || (size_t)w >= size - used) break;
        used += (size_t)w;
        rel = end ? end + 1 : rel + len;
    }
}

/*==== Interrupts ==========================================================*/

/* Set by the first SIGINT/SIGTERM with an atomic store; the render's
 * workers read it with atomic loads before every camera ray, and the
 * library (dc_context_desc.cancel) inside every walk. */
static int32_t interrupted = 0;

static void on_signal(int sig)
{
    (void)sig;
    if (__atomic_exchange_n(&interrupted, 1, __ATOMIC_RELAXED)) {
        /* The second one: no waiting for the current camera ray. */
        output_discard_temporaries();
        static const char msg[] = "\ndcrender: interrupted again; stopped at once, nothing written\n";
        ssize_t w = write(STDERR_FILENO, msg, sizeof msg - 1);
        (void)w;
        _exit(EXIT_INTERRUPTED);
    }
}

static void install_signal_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

static int was_interrupted(void) { return __atomic_load_n(&interrupted, __ATOMIC_RELAXED) != 0; }
static void print_stats(const render_stats *st)
{
    double rays = (double)st->camera_rays;
    fprintf(stderr,
            "dcrender: %.2f s wall, %d threads, %llu camera rays (%.0f rays/s), "
            "%.1f shader points/ray, %.1f shadow points/ray, %llu sanitized, "
            "%llu non-finite samples\n",
            st->seconds, st->threads, (unsigned long long)st->camera_rays,
            st->seconds > 0.0 ? rays / st->seconds : 0.0,
            (double)st->totals.shader_points / rays, (double)st->totals.shadow_points / rays,
            (unsigned long long)st->totals.sanitized, (unsigned long long)st->nonfinite);
}

/* The outputs of this run, and the files they must not replace. */
static output_set outputs_of(const cli *c)
{
    output_set o = {c->exr_path, c->png_path, {c->scene_path, c->png_path ? c->ocio_path : NULL},
                    {"the scene file", "the OpenColorIO config"}};
    return o;
}

/* The preview through OpenColorIO, then both images into place.
 * @return 0, -1 on failure (reported), 1 when interrupted. */
/* The EXR layers of the AOVs (film.aovs), over the buffer render_image_aovs()
 * fills; names[] holds their names. @return how many. */
static int aov_channels(const scene *sc, const float *aov, image_channel *out, char names[][24])
{
    static const char *const layers[4] = {"emission", "direct", "indirect", "behind"};
    static const char rgb[3] = {'R', 'G', 'B'};
    const int stride = render_aov_floats(sc);
    int n = 0;
    for (int l = 0; l < 4 + sc->light_groups; ++l)
        for (int c = 0; c < 3; ++c) {
            if (l < 4)
                snprintf(names[n], 24, "%s.%c", layers[l], rgb[c]);
            else
                snprintf(names[n], 24, "lightgroup%d.%c", l - 4, rgb[c]);
            const int at = l < 4 ? 3 * l + c : AOV_GROUPS + 3 * (l - 4) + c;
            out[n] = (image_channel){names[n], aov + at, stride};
            ++n;
        }
    out[n] = (image_channel){"depth.Z", aov + AOV_DEPTH, stride};
    out[n + 1] = (image_channel){"depth_mean.Z", aov + AOV_DEPTH_MEAN, stride};
    return n + 2;
}

static int write_outputs(const cli *c, const scene *sc, const float *rgba, const float *aov)
{
    const film *f = &sc->film;
    enum { MAX_AOV_CHANNELS = 3 * (4 + DC_MAX_LIGHT_GROUPS) + 2 };
    image_channel channels[MAX_AOV_CHANNELS];
    char names[MAX_AOV_CHANNELS][24];
    image_rgba img = {f->width, f->height, f->crop[0], f->crop[1], f->crop[2] - f->crop[0],
                      f->crop[3] - f->crop[1], rgba, channels, aov ? aov_channels(sc, aov, channels, names) : 0};
    char err[3 * 4096]; /* room for two paths and a reason */
    unsigned char *rgb8 = NULL;
    if (c->png_path) {
        size_t n = (size_t)img.width * (size_t)img.height * 3u;
        rgb8 = malloc(n ? n : 1);
        if (!rgb8) {
            fprintf(stderr, "dcrender: out of memory for the preview\n");
            return -1;
        }
        if (image_display_srgb(c->ocio_path, c->exposure, &img, rgb8, err, sizeof err)) {
            fprintf(stderr, "dcrender: %s\n", err);
            free(rgb8);
            return -1;
        }
    }
    output_set o = outputs_of(c);
    int rc = output_write(&o, &img, rgb8, &interrupted, err, sizeof err);
    if (rc < 0) fprintf(stderr, "dcrender: %s\n", err);
    free(rgb8);
    return rc;
}

int main(int argc, char **argv)
{
    cli c;
    if (parse_cli(argc, argv, &c)) return EXIT_USAGE;
    if (dc_version_number() != DC_VERSION_NUMBER) {
        fprintf(stderr, "dcrender: built for decoupled %s but linked with %s\n",
                DC_VERSION_STRING, dc_version_string());
        return EXIT_FAILURE;
    }
    char err[2048];
    output_set outputs = outputs_of(&c);
    if (output_check(&outputs, err, sizeof err)) {
        fprintf(stderr, "dcrender: %s\n", err);
        return EXIT_USAGE;
    }
    if (output_check_writable(&outputs, err, sizeof err)) {
        fprintf(stderr, "dcrender: %s\n", err);
        return EXIT_FAILURE;
    }
    if (c.png_path && access(c.ocio_path, R_OK) != 0) {
        fprintf(stderr, "dcrender: cannot read OpenColorIO config '%s': %s\n", c.ocio_path,
                strerror(errno));
        return EXIT_FAILURE;
    }

    scene sc;
    scene_load_options lo = {c.plugin_path, c.no_scene_plugins, &interrupted};
    if (scene_load(c.scene_path, &lo, &sc, err, sizeof err)) {
        fprintf(stderr, "dcrender: %s\n", err);
        return EXIT_FAILURE;
    }
    if (c.spp) sc.film.samples = c.spp;
    if (c.seed >= 0) sc.film.seed = (uint64_t)c.seed;
    if (c.has_crop && scene_set_crop(&sc, c.crop, err, sizeof err)) {
        fprintf(stderr, "dcrender: --crop: %s\n", err);
        scene_free(&sc);
        return EXIT_USAGE;
    }

    const film *f = &sc.film;
    size_t pixels = (size_t)(f->crop[2] - f->crop[0]) * (size_t)(f->crop[3] - f->crop[1]);
    float *rgba = calloc(pixels * 4u, sizeof *rgba);
    float *aov = f->aovs ? calloc(pixels * (size_t)render_aov_floats(&sc), sizeof *aov) : NULL;
    if (!rgba || (f->aovs && !aov)) {
        fprintf(stderr, "dcrender: out of memory for a %zu-pixel image\n", pixels);
        free(rgba);
        free(aov);
        scene_free(&sc);
        return EXIT_FAILURE;
    }
    install_signal_handlers();
    render_options ro = {c.threads, !c.quiet && isatty(STDERR_FILENO), &interrupted};
    render_stats stats;
    int status = EXIT_SUCCESS;
    int rc = render_image_aovs(&sc, &ro, rgba, aov, &stats, err, sizeof err);
    if (rc == 0 && was_interrupted()) rc = 1;
    if (rc == 0) {
        rc = write_outputs(&c, &sc, rgba, aov);
        if (rc < 0) status = EXIT_FAILURE;
    } else if (rc < 0) {
        fprintf(stderr, "dcrender: render failed: %s\n", err);
        status = EXIT_FAILURE;
    }
    if (rc > 0) {
        fprintf(stderr, "dcrender: interrupted; nothing written\n");
        status = EXIT_INTERRUPTED;
    } else if (rc == 0) {
        if (!c.quiet) print_stats(&stats);
        if (stats.nonfinite)
            fprintf(stderr, "dcrender: warning: %llu of %llu camera-ray samples were NaN or Inf "
                            "and were counted as 0\n",
                    (unsigned long long)stats.nonfinite, (unsigned long long)stats.camera_rays);
    }
    free(rgba);
    free(aov);
    scene_free(&sc);
    return status;
}
