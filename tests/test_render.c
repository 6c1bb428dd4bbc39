/*
 * test_render.c - end-to-end tests of dcrender: scenes with closed-form
 * answers are written, rendered by the dcrender executable, and the OpenEXR
 * it writes is read back with the OpenEXR core library and compared.
 *
 *   test_render DCRENDER TMPDIR OCIO_CONFIG
 *
 * Every expected value below is computed here from the scene's parameters
 * (Beer-Lambert, single-scattering integrals of a slab, irradiance of point,
 * spot and sphere lights, the sRGB encoding), never taken from a render.
 */
#include <setjmp.h> /* cmocka */
#include <stdarg.h> /* cmocka */
#include <stddef.h> /* cmocka */

#include <cmocka.h>

#include <fcntl.h>  /* O_WRONLY */
#include <math.h>   /* exp, sqrt, fabs */
#include <spawn.h>  /* posix_spawn */
#include <stdint.h> /* uint8_t */
#include <stdio.h>  /* FILE, snprintf */
#include <stdlib.h> /* malloc, free */
#include <string.h> /* strstr, memcmp */
#include <sys/wait.h> /* waitpid */
#include <unistd.h> /* access, unlink */

#include <openexr.h> /* the OpenEXR core C API, to read renders back */
#include <png.h>     /* the preview */

#define PI 3.14159265358979323846

extern char **environ;

static const char *dcrender_path;
static const char *tmp_dir;
static const char *ocio_path;

/*==== Running dcrender =====================================================*/

/* tmp_dir/name */
static void tmp_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", tmp_dir, name);
}

static void write_text(const char *path, const char *text)
{
    FILE *fp = fopen(path, "w");
    assert_non_null(fp);
    fputs(text, fp);
    assert_int_equal(fclose(fp), 0);
}

/* Run dcrender with args (NULL-terminated), stderr to tmp_dir/stderr.txt.
 * Returns the exit status. */
static int run_dcrender(const char *const *args)
{
    const char *argv[32];
    int n = 0;
    argv[n++] = dcrender_path;
    for (; *args && n < 30; ++args) argv[n++] = *args;
    argv[n] = NULL;
    char err_path[1024];
    tmp_path(err_path, sizeof err_path, "stderr.txt");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid;
    int rc = posix_spawn(&pid, dcrender_path, &fa, NULL, (char *const *)argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    assert_int_equal(rc, 0);
    int status;
    assert_int_equal(waitpid(pid, &status, 0), pid);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* Write scene text to tmp_dir/NAME.json and render it to tmp_dir/NAME.exr
 * with extra options; the render must succeed. */
static void render_scene(const char *name, const char *json, const char *const *extra)
{
    char scene[1024], exr[1024];
    snprintf(scene, sizeof scene, "%s/%s.json", tmp_dir, name);
    snprintf(exr, sizeof exr, "%s/%s.exr", tmp_dir, name);
    write_text(scene, json);
    const char *args[24] = {scene, "-o", exr, "-q"};
    int n = 4;
    for (; extra && *extra; ++extra) args[n++] = *extra;
    args[n] = NULL;
    int rc = run_dcrender(args);
    if (rc != 0) {
        char err_path[1024], line[2048] = "";
        tmp_path(err_path, sizeof err_path, "stderr.txt");
        FILE *fp = fopen(err_path, "r");
        if (fp && fgets(line, sizeof line, fp)) print_error("dcrender said: %s", line);
        if (fp) fclose(fp);
    }
    assert_int_equal(rc, 0);
}

/*==== Reading OpenEXR back ================================================*/

typedef struct exr_image {
    int display_w, display_h;
    int x0, y0, w, h;  /* data window */
    float *rgba;       /* w * h * 4, rows from the top */
} exr_image;

/* Read the named float channels of an EXR (any others are skipped) into
 * out, planar: channel k of pixel i at out[k * w * h + i]. */
static void read_exr_channels(const char *path, const char *const *names, int n, float *out, int w, int h)
{
    exr_context_t f;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    assert_int_equal(exr_start_read(&f, path, &init), EXR_ERR_SUCCESS);
    exr_attr_box2i_t dw;
    assert_int_equal(exr_get_data_window(f, 0, &dw), EXR_ERR_SUCCESS);
    assert_int_equal(dw.max.x - dw.min.x + 1, w);
    assert_int_equal(dw.max.y - dw.min.y + 1, h);
    int32_t lines;
    assert_int_equal(exr_get_scanlines_per_chunk(f, 0, &lines), EXR_ERR_SUCCESS);
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    int found = 0;
    for (int y = dw.min.y; y <= dw.max.y; y += lines) {
        exr_chunk_info_t chunk;
        assert_int_equal(exr_read_scanline_chunk_info(f, 0, y, &chunk), EXR_ERR_SUCCESS);
        const int first = y == dw.min.y;
        if (first)
            assert_int_equal(exr_decoding_initialize(f, 0, &chunk, &dec), EXR_ERR_SUCCESS);
        else
            assert_int_equal(exr_decoding_update(f, 0, &chunk, &dec), EXR_ERR_SUCCESS);
        found = 0;
        for (int c = 0; c < dec.channel_count; ++c) {
            exr_coding_channel_info_t *ch = &dec.channels[c];
            ch->decode_to_ptr = NULL;
            for (int k = 0; k < n; ++k)
                if (!strcmp(ch->channel_name, names[k])) {
                    ch->decode_to_ptr =
                        (uint8_t *)(out + (size_t)k * w * h + (size_t)(chunk.start_y - dw.min.y) * (size_t)w);
                    ++found;
                }
            ch->user_pixel_stride = (int32_t)sizeof(float);
            ch->user_line_stride = (int32_t)sizeof(float) * w;
            ch->user_bytes_per_element = (int16_t)sizeof(float);
            ch->user_data_type = EXR_PIXEL_FLOAT;
        }
        if (first) assert_int_equal(exr_decoding_choose_default_routines(f, 0, &dec), EXR_ERR_SUCCESS);
        assert_int_equal(exr_decoding_run(f, 0, &dec), EXR_ERR_SUCCESS);
    }
    assert_int_equal(found, n); /* every name is a channel of the file */
    exr_decoding_destroy(f, &dec);
    exr_finish(&f);
}

/* Read R, G, B, A; asserts the file has exactly these four float channels
 * unless other_channels (then it has them among others). */
static void read_exr_with(const char *path, exr_image *img, int other_channels)
{
    exr_context_t f;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    assert_int_equal(exr_start_read(&f, path, &init), EXR_ERR_SUCCESS);
    const exr_attr_chlist_t *channels;
    assert_int_equal(exr_get_channels(f, 0, &channels), EXR_ERR_SUCCESS);
    if (!other_channels) {
        assert_int_equal(channels->num_channels, 4);
        static const char *const sorted[4] = {"A", "B", "G", "R"};
        for (int c = 0; c < 4; ++c) {
            assert_string_equal(channels->entries[c].name.str, sorted[c]);
            assert_int_equal(channels->entries[c].pixel_type, EXR_PIXEL_FLOAT);
        }
    }
    exr_attr_box2i_t dw, disp;
    assert_int_equal(exr_get_data_window(f, 0, &dw), EXR_ERR_SUCCESS);
    assert_int_equal(exr_get_display_window(f, 0, &disp), EXR_ERR_SUCCESS);
    exr_finish(&f);
    img->display_w = disp.max.x - disp.min.x + 1;
    img->display_h = disp.max.y - disp.min.y + 1;
    img->x0 = dw.min.x;
    img->y0 = dw.min.y;
    img->w = dw.max.x - dw.min.x + 1;
    img->h = dw.max.y - dw.min.y + 1;
    const size_t n = (size_t)img->w * (size_t)img->h;
    static const char *const rgba[4] = {"R", "G", "B", "A"};
    float *planar = malloc(n * 4 * sizeof(float));
    img->rgba = malloc(n * 4 * sizeof(float));
    assert_non_null(planar);
    assert_non_null(img->rgba);
    read_exr_channels(path, rgba, 4, planar, img->w, img->h);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 4; ++c) img->rgba[4 * i + (size_t)c] = planar[(size_t)c * n + i];
    free(planar);
}

static void read_exr(const char *path, exr_image *img) { read_exr_with(path, img, 0); }

static void read_render(const char *name, exr_image *img)
{
    char exr[1024];
    snprintf(exr, sizeof exr, "%s/%s.exr", tmp_dir, name);
    read_exr(exr, img);
}

/* read_render() of a file that may hold more channels (AOVs). */
static void read_render_any(const char *name, exr_image *img)
{
    char exr[1024];
    snprintf(exr, sizeof exr, "%s/%s.exr", tmp_dir, name);
    read_exr_with(exr, img, 1);
}

static const float *pixel(const exr_image *img, int i, int j)
{
    return img->rgba + 4 * ((size_t)(j - img->y0) * (size_t)img->w + (size_t)(i - img->x0));
}

/* |got - want| <= tol, with a message naming the pixel and channel. */
static int close_enough(double got, double want, double tol, const char *what, int i, int j, int c)
{
    static int reported = 0;
    if (fabs(got - want) <= tol) return 1;
    if (++reported > 8) return 0; /* the first few say enough */
    print_error("%s: pixel (%d, %d) channel %d: got %.7g, want %.7g (tolerance %.2g)\n", what, i,
                j, c, got, want, tol);
    return 0;
}

/*==== Scenes ==============================================================*/

/* An orthographic camera at z = -5 looking along +z, viewing [-2, 2]^2. */
#define ORTHO_CAMERA(hand)                                                                     \
    "\"camera\": {\"type\": \"orthographic\", \"position\": [0, 0, -5], \"look_at\": [0, 0, 0], " \
    "\"up\": [0, 1, 0], \"width\": 4, \"height\": 4, \"handedness\": \"" hand "\"},"

/* x, y of the centre of pixel (i, j) of the orthographic camera above. */
static double ortho_x(int i, int width) { return -2.0 + 4.0 * (i + 0.5) / width; }
static double ortho_y(int j, int height) { return 2.0 - 4.0 * (j + 0.5) / height; }

static const double slab_sigma_a[3] = {0.5, 1.0, 2.0};
static const double slab_sigma_s[3] = {0.25, 0.0, 0.5};
static const double plate_emission[3] = {0.8, 0.6, 0.4};

/* A homogeneous box |x|, |y| < 1, 0 < z < 1 in front of an emissive plate at
 * z = 3, no lights: each pixel behind the box sees Le exp(-sigma_t), the
 * others Le; alpha is 1 - the mean transmittance. */
static void test_absorbing_slab_orthographic(void **state)
{
    (void)state;
    enum { W = 32, H = 24 };
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": %d, \"height\": %d, \"samples\": 1, \"pixel_center\": true},"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 3], \"normal\": [0, 0, -1],"
             "  \"diffuse\": 0, \"emission\": [%g, %g, %g]}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_a\": [%g, %g, %g], \"sigma_s\": [%g, %g, %g],"
             "  \"lower\": [-1, -1, 0], \"upper\": [1, 1, 1]}}]}",
             W, H, plate_emission[0], plate_emission[1], plate_emission[2], slab_sigma_a[0],
             slab_sigma_a[1], slab_sigma_a[2], slab_sigma_s[0], slab_sigma_s[1], slab_sigma_s[2]);
    render_scene("slab_ortho", json, NULL);
    exr_image img;
    read_render("slab_ortho", &img);
    assert_int_equal(img.display_w, W);
    assert_int_equal(img.display_h, H);
    assert_int_equal(img.w, W);
    assert_int_equal(img.h, H);
    int ok = 1, inside = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double x = ortho_x(i, W), y = ortho_y(j, H);
            int in_box = fabs(x) < 1.0 && fabs(y) < 1.0;
            inside += in_box;
            double tmean = 0.0;
            for (int c = 0; c < 3; ++c) {
                double T = in_box ? exp(-(slab_sigma_a[c] + slab_sigma_s[c]) * 1.0) : 1.0;
                tmean += T / 3.0;
                ok &= close_enough(pixel(&img, i, j)[c], plate_emission[c] * T, 1e-4, "radiance", i, j, c);
            }
            ok &= close_enough(pixel(&img, i, j)[3], 1.0 - tmean, 1e-4, "alpha", i, j, 3);
        }
    assert_int_equal(inside, 16 * 12); /* the box covers half of each axis */
    assert_true(ok);
    free(img.rgba);
}

/* A perspective camera at the origin looking along +z through a wide slab
 * 2 < z < 3: the path through it is 1 / cos(theta), theta the angle of the
 * pixel's ray to the axis, from the vertical field of view and the aspect. */
static void test_absorbing_slab_perspective(void **state)
{
    (void)state;
    enum { W = 30, H = 20 };
    const double fov = 70.0;
    char json[4096];
    snprintf(json, sizeof json,
             "{\"camera\": {\"position\": [0, 0, 0], \"look_at\": [0, 0, 1], \"fov\": %g},"
             "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 5], \"normal\": [0, 0, 1],"
             "  \"diffuse\": 0, \"emission\": [%g, %g, %g]}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_a\": [%g, %g, %g], \"sigma_s\": 0,"
             "  \"lower\": [-100, -100, 2], \"upper\": [100, 100, 3]}}]}",
             fov, W, H, plate_emission[0], plate_emission[1], plate_emission[2], slab_sigma_a[0],
             slab_sigma_a[1], slab_sigma_a[2]);
    render_scene("slab_persp", json, NULL);
    exr_image img;
    read_render("slab_persp", &img);
    double half = tan(0.5 * fov * PI / 180.0), aspect = (double)W / H;
    int ok = 1;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double dx = 2.0 * ((i + 0.5) / W - 0.5) * half * aspect;
            double dy = 2.0 * (0.5 - (j + 0.5) / H) * half;
            double path = sqrt(dx * dx + dy * dy + 1.0); /* / cos(theta), slab thickness 1 */
            for (int c = 0; c < 3; ++c)
                ok &= close_enough(pixel(&img, i, j)[c],
                                   plate_emission[c] * exp(-slab_sigma_a[c] * path), 1e-4,
                                   "radiance", i, j, c);
        }
    assert_true(ok);
    free(img.rgba);
}

/* POV-Ray's orthographic mapping and handedness: a bright box at
 * 0.5 < x < 1.5 shows in the right half of the image with "left" (POV-Ray:
 * image right = up x forward) and mirrored with "right". */
static void test_handedness(void **state)
{
    (void)state;
    enum { W = 16, H = 16 };
    for (int left = 0; left < 2; ++left) {
        char json[4096];
        snprintf(json, sizeof json,
                 "{%s"
                 "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
                 "\"surfaces\": [{\"type\": \"box\", \"lower\": [0.5, -0.5, 0], \"upper\": [1.5, 0.5, 1],"
                 "  \"diffuse\": 0, \"emission\": 1}]}",
                 left ? ORTHO_CAMERA("left") : ORTHO_CAMERA("right"), W, H);
        render_scene("hand", json, NULL);
        exr_image img;
        read_render("hand", &img);
        int ok = 1;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                double x = ortho_x(i, W), y = ortho_y(j, H);
                double world_x = left ? x : -x;
                int lit = world_x > 0.5 && world_x < 1.5 && fabs(y) < 0.5;
                ok &= close_enough(pixel(&img, i, j)[0], lit ? 1.0 : 0.0, 0.0, "box", i, j, 0);
            }
        assert_true(ok);
        free(img.rgba);
    }
}

/* Diffuse plate at z = 4 lit by a distant light travelling (sin a, 0, cos a)
 * through an absorbing slab 1 < z < 2 that the camera also looks through:
 * L = rho / pi * E cos(a) exp(-sigma_a / cos a) exp(-sigma_a). */
static void test_surface_shadow_through_volume(void **state)
{
    (void)state;
    enum { W = 8, H = 8 };
    const double a = 40.0 * PI / 180.0, E = 3.0, rho[3] = {0.9, 0.5, 0.2};
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
             "\"lights\": [{\"type\": \"distant\", \"direction\": [%.17g, 0, %.17g], \"irradiance\": %g}],"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 4], \"normal\": [0, 0, -1],"
             "  \"diffuse\": [%g, %g, %g]}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_a\": [%g, %g, %g], \"sigma_s\": 0,"
             "  \"lower\": [-50, -50, 1], \"upper\": [50, 50, 2]}}]}",
             W, H, sin(a), cos(a), E, rho[0], rho[1], rho[2], slab_sigma_a[0], slab_sigma_a[1],
             slab_sigma_a[2]);
    render_scene("shadow", json, NULL);
    exr_image img;
    read_render("shadow", &img);
    int ok = 1;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            for (int c = 0; c < 3; ++c) {
                double want = rho[c] / PI * E * cos(a) * exp(-slab_sigma_a[c] / cos(a)) *
                              exp(-slab_sigma_a[c]);
                ok &= close_enough(pixel(&img, i, j)[c], want, 1e-5, "shadowed plate", i, j, c);
            }
    assert_true(ok);
    free(img.rgba);
}

/* Point light of intensity I at distance h in front of a diffuse plate:
 * L = rho / pi * I h / r^3; a spot light adds its cone (nothing outside the
 * outer angle, the full point-light value inside the inner one, a smoothstep
 * of the cosine between). */
static void test_point_and_spot_lights(void **state)
{
    (void)state;
    enum { W = 24, H = 24 };
    const double I = 5.0, h = 1.5, rho = 0.8;
    const double inner = 20.0, outer = 35.0;
    for (int spot = 0; spot < 2; ++spot) {
        char light[512], json[4096];
        if (spot)
            snprintf(light, sizeof light,
                     "{\"type\": \"spot\", \"position\": [0, 0, %g], \"look_at\": [0, 0, 4],"
                     " \"intensity\": %g, \"inner_angle\": %g, \"outer_angle\": %g}",
                     4.0 - h, I, inner, outer);
        else
            snprintf(light, sizeof light,
                     "{\"type\": \"point\", \"position\": [0, 0, %g], \"intensity\": %g}", 4.0 - h, I);
        snprintf(json, sizeof json,
                 "{" ORTHO_CAMERA("left")
                 "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
                 "\"lights\": [%s],"
                 "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 4], \"normal\": [0, 0, -1],"
                 "  \"diffuse\": %g}]}",
                 W, H, light, rho);
        render_scene("point", json, NULL);
        exr_image img;
        read_render("point", &img);
        int ok = 1, checked = 0;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                double x = ortho_x(i, W), y = ortho_y(j, H);
                double r = sqrt(x * x + y * y + h * h);
                double want = rho / PI * I * h / (r * r * r);
                double angle = acos(h / r) * 180.0 / PI;
                if (spot && angle >= outer) {
                    want = 0.0;
                } else if (spot && angle > inner) {
                    /* The documented edge: a smoothstep of the cosine. */
                    double e = (h / r - cos(outer * PI / 180.0)) /
                               (cos(inner * PI / 180.0) - cos(outer * PI / 180.0));
                    want *= e * e * (3.0 - 2.0 * e);
                }
                ++checked;
                ok &= close_enough(pixel(&img, i, j)[1], want, 1e-5 + 1e-5 * want, "lit plate", i, j, 1);
            }
        assert_int_equal(checked, W * H);
        assert_true(ok);
        free(img.rgba);
    }
}

/* A sphere light of radiance L and radius R entirely above a diffuse
 * plate acts like a point light of intensity pi R^2 L:
 * E = pi L R^2 cos(beta) / d^2 (d to the centre, beta from the normal).
 * Monte Carlo over the subtended cone: 1024 samples per pixel put the
 * standard error near 0.2 %. */
static void test_sphere_light(void **state)
{
    (void)state;
    enum { W = 9, H = 9 };
    const double L = 40.0, R = 0.3, h = 2.0, rho = 0.5;
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": %d, \"height\": %d, \"samples\": 1024, \"pixel_center\": true},"
             "\"lights\": [{\"type\": \"sphere\", \"position\": [0, 0, %g], \"radius\": %g,"
             "  \"radiance\": %g}],"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 4], \"normal\": [0, 0, -1],"
             "  \"diffuse\": %g}]}",
             W, H, 4.0 - h, R, L, rho);
    render_scene("sphere", json, NULL);
    exr_image img;
    read_render("sphere", &img);
    int ok = 1;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double x = ortho_x(i, W), y = ortho_y(j, H);
            double d2 = x * x + y * y + h * h, cos_beta = h / sqrt(d2);
            double want = rho / PI * PI * L * R * R * cos_beta / d2;
            ok &= close_enough(pixel(&img, i, j)[0], want, 0.01 * want, "sphere-lit plate", i, j, 0);
        }
    assert_true(ok);
    free(img.rgba);
}

/* A mirror facing the camera reflects an emissive plate behind it. */
static void test_mirror(void **state)
{
    (void)state;
    const double m[3] = {0.5, 0.7, 0.9}, le[3] = {1.0, 2.0, 3.0};
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": 4, \"height\": 4, \"pixel_center\": true},"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 2], \"normal\": [0, 0, -1],"
             "  \"diffuse\": 0, \"mirror\": [%g, %g, %g]},"
             " {\"type\": \"plane\", \"point\": [0, 0, -10], \"normal\": [0, 0, 1],"
             "  \"diffuse\": 0, \"emission\": [%g, %g, %g]}]}",
             m[0], m[1], m[2], le[0], le[1], le[2]);
    render_scene("mirror", json, NULL);
    exr_image img;
    read_render("mirror", &img);
    int ok = 1;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            for (int c = 0; c < 3; ++c)
                ok &= close_enough(pixel(&img, i, j)[c], m[c] * le[c], 1e-6, "mirror", i, j, c);
    assert_true(ok);
    free(img.rgba);
}

/* A unit homogeneous box (object space [-1, 1]^3) scaled by (0.5, 1, 2),
 * rotated 90 degrees about z and moved by (0.33, 0.02, 1) fills world
 * x in [-0.67, 1.33], y in [-0.48, 0.52], z in [-1, 3] (no pixel centre on an
 * edge): rays along +z through it cross 4 units. The same transform given as a row-major matrix must give
 * the same image. */
static void test_volume_transform(void **state)
{
    (void)state;
    enum { W = 20, H = 20 };
    static const char *const forms[2] = {
        "{\"scale\": [0.5, 1, 2], \"rotate\": [0, 0, 90], \"translate\": [0.33, 0.02, 1]}",
        "{\"matrix\": [0, -1, 0, 0.33,  0.5, 0, 0, 0.02,  0, 0, 2, 1,  0, 0, 0, 1]}"};
    const double sigma = 0.3;
    for (int f = 0; f < 2; ++f) {
        char json[4096];
        snprintf(json, sizeof json,
                 "{" ORTHO_CAMERA("left")
                 "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
                 "\"background\": 1,"
                 "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_a\": %g, \"sigma_s\": 0},"
                 "  \"transform\": %s}]}",
                 W, H, sigma, forms[f]);
        render_scene("transform", json, NULL);
        exr_image img;
        read_render("transform", &img);
        int ok = 1, inside = 0;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                double x = ortho_x(i, W), y = ortho_y(j, H);
                int in = x > -0.67 && x < 1.33 && y > -0.48 && y < 0.52;
                inside += in;
                ok &= close_enough(pixel(&img, i, j)[0], in ? exp(-sigma * 4.0) : 1.0, 1e-5,
                                   forms[f], i, j, 0);
            }
        assert_int_equal(inside, 10 * 5);
        assert_true(ok);
        free(img.rgba);
    }
}

/* A diffuse sphere under a distant light: where a camera ray hits it at
 * normal n, L = rho / pi * E * max(0, n . l), l toward the light; misses see
 * the background. Hits and normals are computed here from the ray. */
static void test_lit_sphere(void **state)
{
    (void)state;
    enum { W = 32, H = 32 };
    const double E = 2.0, rho = 0.7, R = 1.5, light[3] = {0.48, 0.6, -0.64}; /* unit, toward light */
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": %d, \"height\": %d, \"pixel_center\": true},"
             "\"background\": 0.25,"
             "\"lights\": [{\"type\": \"distant\", \"direction\": [%g, %g, %g], \"irradiance\": %g}],"
             "\"surfaces\": [{\"type\": \"sphere\", \"center\": [0, 0, 0], \"radius\": %g, \"diffuse\": %g}]}",
             W, H, -light[0], -light[1], -light[2], E, R, rho);
    render_scene("sphere_lit", json, NULL);
    exr_image img;
    read_render("sphere_lit", &img);
    int ok = 1;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double x = ortho_x(i, W), y = ortho_y(j, H), r2 = x * x + y * y;
            double want = 0.25;
            if (r2 < R * R) {
                double n[3] = {x / R, y / R, -sqrt(R * R - r2) / R}; /* the near side faces -z */
                double c = n[0] * light[0] + n[1] * light[1] + n[2] * light[2];
                want = rho / PI * E * (c > 0.0 ? c : 0.0);
            }
            ok &= close_enough(pixel(&img, i, j)[2], want, 2e-5, "lit sphere", i, j, 2);
        }
    assert_true(ok);
    free(img.rgba);
}

/*==== Single scattering: estimators against a closed form =================*/

/* A wide slab 0 < z < D seen along +z by the orthographic camera, lit by a
 * distant light travelling (sin a, 0, cos a) that enters through the front
 * face: at depth z the camera path is z and the light path z / cos a, so
 *   L = sigma_s E p(-cos a) (1 - exp(-sigma_t D k)) / (sigma_t k),
 *   k = 1 + 1 / cos a,
 * with p the Henyey-Greenstein phase function. Every pixel has this mean,
 * so the pixels' spread gives the Monte Carlo error of their average. */
static const double ss_sigma_s[3] = {0.6, 1.0, 1.5};
static const double ss_sigma_a[3] = {0.3, 0.1, 0.5};
static const double ss_depth = 1.5, ss_g = 0.4, ss_angle = 35.0, ss_E = 2.0;

static double hg(double g, double cos_theta)
{
    return (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * cos_theta, 1.5));
}

static double slab_single_scatter(int c)
{
    double a = ss_angle * PI / 180.0, st = ss_sigma_s[c] + ss_sigma_a[c], k = 1.0 + 1.0 / cos(a);
    return ss_sigma_s[c] * ss_E * hg(ss_g, -cos(a)) * (1.0 - exp(-st * ss_depth * k)) / (st * k);
}

static void write_single_scatter_scene(char *json, size_t size, const char *estimator,
                                       const char *jitter, int seed, int max_bounces, int spp)
{
    double a = ss_angle * PI / 180.0;
    snprintf(json, size,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": 48, \"height\": 48, \"samples\": %d, \"pixel_center\": true,"
             "  \"seed\": %d},"
             "\"integrator\": {\"estimator\": \"%s\", \"jitter\": \"%s\", \"step_rate\": 4,"
             "  \"light_samples\": 4, \"max_bounces\": %d},"
             "\"lights\": [{\"type\": \"distant\", \"direction\": [%.17g, 0, %.17g], \"irradiance\": %g}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_s\": [%g, %g, %g], \"sigma_a\": [%g, %g, %g], \"g\": %g,"
             "  \"lower\": [-50, -50, 0], \"upper\": [50, 50, %g]}}]}",
             spp, seed, estimator, jitter, max_bounces, sin(a), cos(a), ss_E, ss_sigma_s[0], ss_sigma_s[1],
             ss_sigma_s[2], ss_sigma_a[0], ss_sigma_a[1], ss_sigma_a[2], ss_g, ss_depth);
}

typedef struct pixel_stats {
    double mean[3], stderr_[3];
} pixel_stats;

static void image_stats(const exr_image *img, pixel_stats *out)
{
    size_t n = (size_t)img->w * (size_t)img->h;
    for (int c = 0; c < 3; ++c) {
        double s = 0.0, s2 = 0.0;
        for (size_t p = 0; p < n; ++p) {
            double v = img->rgba[4 * p + (size_t)c];
            s += v;
            s2 += v * v;
        }
        double mean = s / (double)n, var = (s2 / (double)n - mean * mean) * (double)n / (double)(n - 1);
        out->mean[c] = mean;
        out->stderr_[c] = sqrt(var > 0.0 ? var / (double)n : 0.0);
    }
}

static void render_single_scatter(const char *estimator, const char *jitter, int seed, int spp,
                                  pixel_stats *st)
{
    char json[4096];
    write_single_scatter_scene(json, sizeof json, estimator, jitter, seed, 0, spp);
    render_scene("single", json, NULL);
    exr_image img;
    read_render("single", &img);
    image_stats(&img, st);
    free(img.rgba);
}

static void test_estimators_single_scattering(void **state)
{
    (void)state;
    static const char *const estimators[] = {"decoupled", "brute_force", "reference"};
    static const int spp[] = {1, 1, 8}; /* tracking is noisier per sample */
    pixel_stats st[3];
    for (int e = 0; e < 3; ++e) {
        render_single_scatter(estimators[e], "per_step", 11 + e, spp[e], &st[e]);
        for (int c = 0; c < 3; ++c) {
            double ref = slab_single_scatter(c), se = st[e].stderr_[c];
            print_message("%-11s channel %d: mean %.6f +- %.6f, closed form %.6f\n",
                          estimators[e], c, st[e].mean[c], se, ref);
            /* The test has teeth only if its error bar is small. */
            assert_true(se < 0.02 * ref);
            assert_true(fabs(st[e].mean[c] - ref) < 5.0 * se + 1e-6);
        }
    }
    /* Decoupled and brute force against each other, within their joint error. */
    for (int c = 0; c < 3; ++c) {
        double se = sqrt(st[0].stderr_[c] * st[0].stderr_[c] + st[1].stderr_[c] * st[1].stderr_[c]);
        assert_true(fabs(st[0].mean[c] - st[1].mean[c]) < 5.0 * se);
    }
}

/* Light that scatters more than once adds radiance: max_bounces > 0 gives
 * more than single scattering, and never less than the closed form above. */
static void test_multiple_scattering_adds_light(void **state)
{
    (void)state;
    char json[4096];
    write_single_scatter_scene(json, sizeof json, "decoupled", "per_step", 5, 4, 1);
    render_scene("multi", json, NULL);
    exr_image img;
    read_render("multi", &img);
    pixel_stats st;
    image_stats(&img, &st);
    free(img.rgba);
    for (int c = 0; c < 3; ++c) {
        double single = slab_single_scatter(c);
        print_message("max_bounces 4, channel %d: %.6f +- %.6f (single %.6f)\n", c, st.mean[c],
                      st.stderr_[c], single);
        assert_true(st.mean[c] > single + 5.0 * st.stderr_[c]);
    }
}

/* Render the furnace of test_furnace (below) with the given film seed,
 * samples per pixel and integrator keys, and check that every channel's
 * image mean is 1 within its standard error. */
static void check_furnace(const char *name, int seed, int samples, const char *integrator)
{
    char json[2048];
    snprintf(json, sizeof json,
             "{\"camera\": {\"position\": [0.1, -0.2, 0.05], \"look_at\": [1, 0.3, 0.2], \"fov\": 90},"
             "\"film\": {\"width\": 48, \"height\": 48, \"seed\": %d, \"samples\": %d},"
             "\"background\": 1,"
             "\"integrator\": {%s},"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_s\": [0.5, 1.0, 2.0], \"sigma_a\": 0, \"g\": 0.5}}]}",
             seed, samples, integrator);
    render_scene(name, json, NULL);
    exr_image img;
    read_render(name, &img);
    pixel_stats st;
    image_stats(&img, &st);
    free(img.rgba);
    for (int c = 0; c < 3; ++c) {
        print_message("%s channel %d: %.5f +- %.5f (exact 1)\n", name, c, st.mean[c], st.stderr_[c]);
        assert_true(st.stderr_[c] < 0.01);
        assert_true(fabs(st.mean[c] - 1.0) < 5.0 * st.stderr_[c] + 2e-4);
    }
}

/* The furnace test: a camera inside a box of non-absorbing medium under a
 * uniform background of radiance 1, no lights. Every path ends by escaping
 * and brings back exactly 1, whatever the (chromatic) coefficients and the
 * phase function, provided the bounce weights sigma_s T / pdf and the phase
 * sampling are right. With optical depth about 1 to the walls, paths still
 * inside after 64 bounces carry less than 1e-4 of the answer. */
static void test_furnace(void **state)
{
    (void)state;
    check_furnace("furnace", 3, 4, "\"max_bounces\": 64, \"indirect_step_rate\": 1");
}

/*==== A plane-parallel slab, order by order ==================================
 *
 * Reflection of a collimated beam at normal incidence by a homogeneous,
 * isotropically scattering slab of optical thickness TAU (sigma_t = 1),
 * seen straight back along the beam: the orders of scattering by a
 * quadrature of the plane-parallel transport equation, independent of the
 * library. With J_n(t) the source of order n at optical depth t (radiance
 * scattered per unit length),
 *   J_1(t) = w E / (4 pi) e^-t,
 *   J_n+1(t) = (w / 2) int_0^TAU J_n(t') E1(|t - t'|) dt',
 *   I_n = int_0^TAU J_n(t) e^-t dt,
 * E1 the exponential integral. J is taken constant on N cells; the kernel's
 * cell integrals are exact (in E3), so its log singularity costs nothing. */
#define SLAB_TAU 1.0
#define SLAB_ALBEDO 0.8
#define SLAB_CELLS 1000

/* E_n(x) for n = 1, 2, 3 and x >= 0 (E1(0) is not used). */
static void expint123(double x, double out[3])
{
    if (x == 0.0) {
        out[0] = INFINITY, out[1] = 1.0, out[2] = 0.5;
        return;
    }
    double e1;
    if (x < 1.0) { /* -gamma - ln x - sum (-x)^k / (k k!) */
        double sum = 0.0, term = 1.0;
        for (int k = 1; k < 40; ++k) {
            term *= -x / k;
            sum += term / k;
        }
        e1 = -0.57721566490153286061 - log(x) - sum;
    } else { /* continued fraction (modified Lentz) */
        double b = x + 1.0, c = 1e300, d = 1.0 / b, h = d;
        for (int i = 1; i < 300; ++i) {
            const double a = -(double)i * i;
            b += 2.0;
            d = 1.0 / (a * d + b);
            c = b + a / c;
            const double del = c * d;
            h *= del;
            if (fabs(del - 1.0) < 1e-16) break;
        }
        e1 = h * exp(-x);
    }
    out[0] = e1;
    out[1] = exp(-x) - x * e1;           /* E2 = e^-x - x E1 */
    out[2] = 0.5 * (exp(-x) - x * out[1]); /* E3 = (e^-x - x E2) / 2 */
}

static double expint3(double x)
{
    double e[3];
    expint123(x, e);
    return e[2];
}

/* orders[n - 1] = I_n / E for n = 1 .. count; the sum of all orders (the
 * series iterated until a term is below 1e-12 of it) in *all. */
static void slab_orders(int count, double *orders, double *all)
{
    enum { N = SLAB_CELLS };
    const double h = SLAB_TAU / N, w = SLAB_ALBEDO;
    static double kernel[N], J[N], next[N], escape[N];
    /* kernel[d]: (1/h) double integral of E1(|t - t'|) over two cells d apart. */
    kernel[0] = (2.0 * h + 2.0 * expint3(h) - 1.0) / h;
    for (int d = 1; d < N; ++d)
        kernel[d] = (expint3((d - 1) * h) - 2.0 * expint3(d * h) + expint3((d + 1) * h)) / h;
    for (int i = 0; i < N; ++i) {
        escape[i] = exp(-i * h) - exp(-(i + 1) * h); /* int over the cell of e^-t */
        J[i] = w / (4.0 * PI) * escape[i] / h;        /* the cell mean of J_1 */
    }
    *all = 0.0;
    for (int n = 1; n < 10000; ++n) {
        double I = 0.0;
        for (int i = 0; i < N; ++i) I += J[i] * escape[i];
        if (n <= count) orders[n - 1] = I;
        *all += I;
        if (n > count && I < 1e-12 * *all) break;
        for (int i = 0; i < N; ++i) {
            double sum = 0.0;
            for (int j = 0; j < N; ++j) sum += kernel[i > j ? i - j : j - i] * J[j];
            next[i] = 0.5 * w * sum;
        }
        memcpy(J, next, sizeof J);
    }
}

/* A slab 40 mean free paths wide (paths that leave its sides are lost: far
 * fewer than 1e-6 of them), the beam and the orthographic camera along +z.
 * max_bounces b renders orders 1 .. b + 1; roulette from roulette_depth. */
static void render_slab_orders(const char *name, const char *estimator, int max_bounces,
                               int roulette_depth, int spp, pixel_stats *st)
{
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": 32, \"height\": 32, \"samples\": %d, \"seed\": 5},"
             "\"integrator\": {\"estimator\": \"%s\", \"max_bounces\": %d, \"roulette_depth\": %d,"
             "  \"light_samples\": 2},"
             "\"lights\": [{\"type\": \"distant\", \"direction\": [0, 0, 1], \"irradiance\": 1}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_s\": %g, \"sigma_a\": %g, \"lower\": [-20, -20, 0], \"upper\": [20, 20, %g]}}]}",
             spp, estimator, max_bounces, roulette_depth, SLAB_ALBEDO, 1.0 - SLAB_ALBEDO, SLAB_TAU);
    render_scene(name, json, NULL);
    exr_image img;
    read_render(name, &img);
    image_stats(&img, st);
    free(img.rgba);
}

/* Russian roulette on path throughput against the quadrature: orders 1-4
 * with roulette from the second bounce (a hard cap at 3 bounces), and all
 * orders (cap 1024), for the decoupled record and for free flight. */
static void test_slab_orders_with_roulette(void **state)
{
    (void)state;
    double orders[4], all;
    slab_orders(4, orders, &all);
    const double four = orders[0] + orders[1] + orders[2] + orders[3];
    print_message("slab quadrature: orders %.6f %.6f %.6f %.6f, all %.6f\n", orders[0], orders[1],
                  orders[2], orders[3], all);
    /* The quadrature's own check: the first order in closed form. */
    const double single = SLAB_ALBEDO / (4.0 * PI) * (1.0 - exp(-2.0 * SLAB_TAU)) / 2.0;
    assert_true(fabs(orders[0] - single) < 1e-6 * single); /* cells: O(h^2) */
    static const struct {
        const char *estimator;
        int max_bounces, spp;
    } runs[] = {{"decoupled", 3, 16}, {"decoupled", 1024, 16}, {"reference", 1024, 48}};
    for (size_t r = 0; r < sizeof runs / sizeof runs[0]; ++r) {
        pixel_stats st;
        render_slab_orders("slab_orders", runs[r].estimator, runs[r].max_bounces, 2, runs[r].spp, &st);
        const double want = runs[r].max_bounces == 3 ? four : all;
        for (int c = 0; c < 3; ++c) {
            const double z = (st.mean[c] - want) / st.stderr_[c];
            print_message("%-9s max_bounces %4d channel %d: %.6f +- %.6f, quadrature %.6f (%+.2f SE)\n",
                          runs[r].estimator, runs[r].max_bounces, c, st.mean[c], st.stderr_[c], want, z);
            assert_true(st.stderr_[c] < 0.01 * want); /* teeth: order 4 alone is 6% of it */
            assert_true(fabs(z) < 4.5);
        }
    }
}

/* The same furnace with the indirect rays found by free flight and lit by
 * one light sample each (free_flight_depth), and roulette from the second
 * bounce: unbiased paths of every order. */
static void test_furnace_free_flight(void **state)
{
    (void)state;
    check_furnace("furnace_free_flight", 5, 4,
                  "\"max_bounces\": 1024, \"indirect_step_rate\": 1, \"free_flight_depth\": 1, \"roulette_depth\": 2");
}

/* The furnace again with four paths split from each camera ray's record
 * (indirect_samples: stratified distances, each path weighted 1/4) and
 * roulette from the second bounce: still exactly 1. */
static void test_furnace_split(void **state)
{
    (void)state;
    check_furnace("furnace_split", 7, 2,
                  "\"max_bounces\": 1024, \"indirect_step_rate\": 1, \"indirect_samples\": 4, \"roulette_depth\": 2");
}

/* The furnace with the reference estimator: unbiased tracking on the camera
 * ray and free flight for every continuation (from the camera ray too),
 * roulette from the second bounce: all orders, exactly 1. */
static void test_furnace_reference(void **state)
{
    (void)state;
    check_furnace("furnace_reference", 11, 12,
                  "\"estimator\": \"reference\", \"max_bounces\": 1024, \"roulette_depth\": 2");
}

/*==== Motion blur =========================================================*/

/* An absorbing box |x - c(t)| < 1, |y| < 1, 0 < z < 1 (sigma_t 0.7) moving
 * as c(t) = -0.5 + t ("motion": translations at times 0 and 1) in front of
 * an emissive plate, seen by an orthographic camera with pixel-centre rays.
 * The pixel at x sees the box for the part f(x) of [0, 1] when
 * |x - c(t)| < 1, so a shutter of [0, 1] gives Le (1 - f (1 - e^-0.7)) in
 * closed form; a shutter closed at time t gives the frame at t exactly. */
#define MOVING_BOX_SCENE                                                                              \
    "{\"camera\": {\"type\": \"orthographic\", \"position\": [0, 0, -5], \"look_at\": [0, 0, 0],"          \
    "  \"width\": 4, \"height\": 4, \"handedness\": \"left\", \"shutter\": [%g, %g]},"                     \
    "\"film\": {\"width\": %d, \"height\": 8, \"samples\": %d, \"pixel_center\": true, \"seed\": 2},"    \
    "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 3], \"normal\": [0, 0, -1],"                \
    "  \"diffuse\": 0, \"emission\": 1}],"                                                           \
    "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_a\": 0.7, \"sigma_s\": 0,"       \
    "  \"lower\": [-1, -1, 0], \"upper\": [1, 1, 1]}, \"motion\": {\"times\": [0, 1],"                 \
    "  \"transforms\": [{\"translate\": [-0.5, 0, 0]}, {\"translate\": [0.5, 0, 0]}]}}]}"

/* The part of [t0, t1] during which the box covers x. */
static double covered(double x, double t0, double t1)
{
    const double a = fmax(t0, x - 0.5), b = fmin(t1, x + 1.5); /* |x - (-0.5 + t)| < 1 */
    return b > a ? (b - a) / (t1 - t0) : 0.0;
}

static void test_motion_blur(void **state)
{
    (void)state;
    enum { W = 40, SPP = 64, FRAMES = 5 };
    const double absorbed = 1.0 - exp(-0.7);
    char json[4096];
    /* Frames at fixed times are exact. */
    double worst_frame = 0.0;
    for (int k = 0; k < FRAMES; ++k) {
        const double t = (k + 0.5) / FRAMES;
        snprintf(json, sizeof json, MOVING_BOX_SCENE, t, t, W, 1);
        render_scene("motion_frame", json, NULL);
        exr_image img;
        read_render("motion_frame", &img);
        for (int i = 0; i < W; ++i) {
            const double x = ortho_x(i, W), c = -0.5 + t;
            const double want = fabs(x - c) < 1.0 ? exp(-0.7) : 1.0;
            worst_frame = fmax(worst_frame, fabs(pixel(&img, i, 4)[0] - want));
        }
        free(img.rgba);
    }
    /* The open shutter: each pixel within 5 standard errors of the closed
     * form (a binomial over the samples' times), and the row's mean within
     * 4 of its own. */
    snprintf(json, sizeof json, MOVING_BOX_SCENE, 0.0, 1.0, W, SPP);
    render_scene("motion_blur", json, NULL);
    exr_image img;
    read_render("motion_blur", &img);
    double worst_z = 0.0, sum = 0.0, want_sum = 0.0, var_sum = 0.0;
    int partial = 0;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < W; ++i) {
            const double f = fabs(ortho_y(j, 8)) < 1.0 ? covered(ortho_x(i, W), 0.0, 1.0) : 0.0;
            const double want = 1.0 - f * absorbed, got = pixel(&img, i, j)[0];
            const double se = absorbed * sqrt(f * (1.0 - f) / SPP);
            if (se > 0.0) {
                worst_z = fmax(worst_z, fabs(got - want) / se);
                ++partial;
            } else {
                assert_float_equal(got, want, 1e-5);
            }
            sum += got;
            want_sum += want;
            var_sum += se * se;
        }
    free(img.rgba);
    const double z_mean = fabs(sum - want_sum) / sqrt(var_sum);
    print_message("frames at fixed times: worst error %.2g; open shutter: %d blurred pixels, worst %.2f "
                  "standard errors, image mean %.5f vs %.5f (%.2f SE)\n",
                  worst_frame, partial, worst_z, sum / (8 * W), want_sum / (8 * W), z_mean);
    assert_true(worst_frame < 1e-5);
    assert_true(partial >= 60); /* 4 rows x the columns the edges sweep */
    assert_true(worst_z < 5.0);
    assert_true(z_mean < 4.0);

    /* The same motion seen only through the shadow it casts on a white
     * plate lit along +z (the box hidden from the camera): the surface's
     * shadow rays carry the sample's time, so the shadow blurs the same way,
     * E / pi (1 - f (1 - e^-0.7)) with E = pi. */
    char shadow[4096];
    snprintf(shadow, sizeof shadow,
             "{\"camera\": {\"type\": \"orthographic\", \"position\": [0, 0, -5], \"look_at\": [0, 0, 0],"
             "  \"width\": 4, \"height\": 4, \"handedness\": \"left\", \"shutter\": [0, 1]},"
             "\"film\": {\"width\": %d, \"height\": 8, \"samples\": %d, \"pixel_center\": true, \"seed\": 3},"
             "\"lights\": [{\"type\": \"distant\", \"direction\": [0, 0, 1], \"irradiance\": 3.14159265}],"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 3], \"normal\": [0, 0, -1], \"diffuse\": 1}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_a\": 0.7, \"sigma_s\": 0,"
             "  \"lower\": [-1, -1, 0], \"upper\": [1, 1, 1]}, \"visibility\": {\"camera\": false},"
             "  \"motion\": {\"times\": [0, 1], \"transforms\": [{\"translate\": [-0.5, 0, 0]},"
             "  {\"translate\": [0.5, 0, 0]}]}}]}",
             W, SPP);
    render_scene("motion_shadow", shadow, NULL);
    read_render("motion_shadow", &img);
    worst_z = 0.0;
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < W; ++i) {
            const double f = fabs(ortho_y(j, 8)) < 1.0 ? covered(ortho_x(i, W), 0.0, 1.0) : 0.0;
            const double want = 1.0 - f * absorbed, got = pixel(&img, i, j)[0];
            const double se = absorbed * sqrt(f * (1.0 - f) / SPP);
            if (se > 0.0)
                worst_z = fmax(worst_z, fabs(got - want) / se);
            else
                assert_float_equal(got, want, 1e-5);
        }
    free(img.rgba);
    print_message("blurred shadow: worst %.2f standard errors\n", worst_z);
    assert_true(worst_z < 5.0);
}

/* Motion whose transforms all equal the static one, and a shutter closed at
 * 0, render the same bytes as the scene without either. */
static void test_motion_at_time_zero_is_static(void **state)
{
    (void)state;
    char moving[4096], still[4096];
    snprintf(moving, sizeof moving,
             "{\"camera\": {\"position\": [0, 1, 5], \"look_at\": [0, 0.5, 0], \"fov\": 45, \"shutter\": [0, 0]},"
             "\"film\": {\"width\": 24, \"height\": 16, \"samples\": 2, \"seed\": 4},"
             "\"integrator\": {\"max_bounces\": 1, \"light_samples\": 2},"
             "\"lights\": [{\"type\": \"point\", \"position\": [2, 3, 1], \"intensity\": 5}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_s\": 1.5, \"sigma_a\": 0.3},"
             "  \"motion\": {\"times\": [0, 1], \"transforms\": [{\"scale\": 0.6, \"translate\": [0.1, 0.5, 0]},"
             "  {\"scale\": 0.6, \"translate\": [0.1, 0.5, 0]}]}}]}");
    snprintf(still, sizeof still,
             "{\"camera\": {\"position\": [0, 1, 5], \"look_at\": [0, 0.5, 0], \"fov\": 45},"
             "\"film\": {\"width\": 24, \"height\": 16, \"samples\": 2, \"seed\": 4},"
             "\"integrator\": {\"max_bounces\": 1, \"light_samples\": 2},"
             "\"lights\": [{\"type\": \"point\", \"position\": [2, 3, 1], \"intensity\": 5}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_s\": 1.5, \"sigma_a\": 0.3},"
             "  \"transform\": {\"scale\": 0.6, \"translate\": [0.1, 0.5, 0]}}]}");
    render_scene("motion_static", moving, NULL);
    render_scene("still", still, NULL);
    exr_image a, b;
    read_render("motion_static", &a);
    read_render("still", &b);
    assert_int_equal(a.w * a.h, b.w * b.h);
    assert_memory_equal(a.rgba, b.rgba, sizeof(float) * 4 * (size_t)a.w * (size_t)a.h);
    free(a.rgba);
    free(b.rgba);
}

/*==== AOVs ================================================================*/

/* film.aovs: an emissive, scattering box in front of a lit plane, two lights
 * in groups 0 and 1, two bounces. In every pixel the layers sum to the
 * beauty (emission + direct + indirect + behind) and the light groups to
 * direct; each term is present; depth.Z is where the camera ray enters the
 * box (5, the box's front seen from z = -5) and depth_mean.Z is the closed
 * form of the sigma_s T-weighted mean distance in a homogeneous slab of
 * sigma_t 1.5 and depth 1 (5.37947); rays missing the box have depth Inf. */
static void test_aovs_sum_to_the_beauty(void **state)
{
    (void)state;
    enum { W = 24, H = 16, N = 20 };
    char json[4096];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": %d, \"height\": %d, \"samples\": 4, \"aovs\": true, \"pixel_center\": true},"
             "\"integrator\": {\"max_bounces\": 2, \"light_samples\": 2},"
             "\"lights\": [{\"type\": \"point\", \"position\": [-1, 2, -1], \"intensity\": 4},"
             "  {\"type\": \"distant\", \"direction\": [0.3, -1, 0.2], \"irradiance\": 2, \"group\": 1}],"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 3], \"normal\": [0, 0, -1], \"diffuse\": 0.5}],"
             "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {"
             "  \"sigma_s\": 1, \"sigma_a\": 0.5, \"emission\": [0.3, 0.2, 0.1],"
             "  \"lower\": [-1, -1, 0], \"upper\": [1, 1, 1]}}]}",
             W, H);
    render_scene("aovs", json, NULL);
    exr_image img;
    read_render_any("aovs", &img);
    static const char *const names[N] = {"emission.R", "emission.G", "emission.B", "direct.R", "direct.G",
                                         "direct.B", "indirect.R", "indirect.G", "indirect.B", "behind.R",
                                         "behind.G", "behind.B", "lightgroup0.R", "lightgroup0.G",
                                         "lightgroup0.B", "lightgroup1.R", "lightgroup1.G", "lightgroup1.B",
                                         "depth.Z", "depth_mean.Z"};
    float *layer = malloc(sizeof(float) * N * W * H);
    assert_non_null(layer);
    char path[1024];
    snprintf(path, sizeof path, "%s/aovs.exr", tmp_dir);
    read_exr_channels(path, names, N, layer, W, H);
#define AOV(k, i) layer[(size_t)(k) * W * H + (size_t)(i)]
    double worst_sum = 0.0, worst_groups = 0.0, totals[6] = {0}, worst_depth = 0.0;
    int in_box = 0, missed = 0;
    const double st = 1.5, mean = 5.0 + 1.0 / st - exp(-st) / (1.0 - exp(-st));
    for (int i = 0; i < W * H; ++i) {
        for (int c = 0; c < 3; ++c) {
            const double beauty = img.rgba[4 * i + c];
            const double sum = AOV(c, i) + AOV(3 + c, i) + AOV(6 + c, i) + AOV(9 + c, i);
            worst_sum = fmax(worst_sum, fabs(sum - beauty) / (1e-3 + beauty));
            worst_groups = fmax(worst_groups, fabs(AOV(12 + c, i) + AOV(15 + c, i) - AOV(3 + c, i)) /
                                                  (1e-3 + AOV(3 + c, i)));
            for (int k = 0; k < 6; ++k) totals[k] += AOV(3 * k + c, i);
        }
        const int px = i % W, py = i / W;
        const double x = ortho_x(px, W), y = ortho_y(py, H);
        if (fabs(x) < 0.95 && fabs(y) < 0.95) {
            ++in_box;
            worst_depth = fmax(worst_depth, fabs(AOV(18, i) - 5.0));
            worst_depth = fmax(worst_depth, fabs(AOV(19, i) - mean));
        } else if (fabs(x) > 1.05 || fabs(y) > 1.05) {
            ++missed;
            assert_true(isinf(AOV(18, i)) && isinf(AOV(19, i)));
        }
    }
    print_message("layers vs beauty: worst relative difference %.2g; groups vs direct %.2g\n", worst_sum,
                  worst_groups);
    print_message("totals: emission %.3f direct %.3f indirect %.3f behind %.3f group0 %.3f group1 %.3f\n",
                  totals[0], totals[1], totals[2], totals[3], totals[4], totals[5]);
    print_message("%d pixels in the box: worst depth error %.2g (depth_mean %.5f exact); %d miss it\n", in_box,
                  worst_depth, mean, missed);
    assert_true(worst_sum < 1e-5);
    assert_true(worst_groups < 1e-5);
    for (int k = 0; k < 6; ++k) assert_true(totals[k] > 0.0);
    assert_true(in_box > 50 && missed > 50);
    assert_true(worst_depth < 1e-3);
#undef AOV
    free(layer);
    free(img.rgba);
}

/*==== Determinism, crops, files ===========================================*/

static unsigned char *read_all(const char *path, size_t *size)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long n = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *data = malloc((size_t)n + 1);
    assert_non_null(data);
    assert_int_equal(fread(data, 1, (size_t)n, fp), (size_t)n);
    fclose(fp);
    *size = (size_t)n;
    return data;
}

/* A noisy scene (jittered steps, several samples, an area light, bounces). */
static const char noisy_scene[] =
    "{\"camera\": {\"position\": [0, 1, 5], \"look_at\": [0, 0.5, 0], \"fov\": 45},"
    "\"film\": {\"width\": 40, \"height\": 30, \"samples\": 3, \"seed\": 9},"
    "\"integrator\": {\"light_samples\": 2, \"max_bounces\": 2, \"jitter\": \"per_step\"},"
    "\"lights\": [{\"type\": \"sphere\", \"position\": [2, 4, 2], \"radius\": 0.5, \"power\": 400},"
    "  {\"type\": \"point\", \"position\": [-3, 2, 1], \"intensity\": 3}],"
    "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 0], \"normal\": [0, 1, 0]},"
    "  {\"type\": \"sphere\", \"center\": [1.2, 0.4, 0], \"radius\": 0.4, \"mirror\": 0.5, \"diffuse\": 0.3}],"
    "\"volumes\": [{\"shader\": \"homogeneous\", \"params\": {\"sigma_s\": [1.5, 1.2, 1.0],"
    "  \"sigma_a\": 0.2, \"g\": 0.3}, \"transform\": {\"scale\": 0.6, \"rotate\": [0, 30, 0],"
    "  \"translate\": [-0.3, 0.8, 0]}}]}";

static void test_threads_give_identical_bytes(void **state)
{
    (void)state;
    static const char *const one[] = {"-t", "1", NULL}, *const two[] = {"-t", "2", NULL};
    char p1[1024], p2[1024];
    render_scene("noisy_t1", noisy_scene, one);
    render_scene("noisy_t2", noisy_scene, two);
    snprintf(p1, sizeof p1, "%s/noisy_t1.exr", tmp_dir);
    snprintf(p2, sizeof p2, "%s/noisy_t2.exr", tmp_dir);
    size_t n1, n2;
    unsigned char *a = read_all(p1, &n1), *b = read_all(p2, &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(a, b, n1);
    free(a);
    free(b);
    /* ... and the image is not trivially black. */
    exr_image img;
    read_render("noisy_t1", &img);
    double sum = 0.0;
    for (int p = 0; p < img.w * img.h; ++p) sum += img.rgba[4 * p + 1];
    assert_true(sum / (img.w * img.h) > 0.01);
    free(img.rgba);
}

/* A crop of the frame is the same pixels as the full render, placed by the
 * EXR data window inside the full display window. */
static void test_crop_is_part_of_the_frame(void **state)
{
    (void)state;
    static const char *const crop[] = {"--crop", "7,5,33,21", "-t", "2", NULL};
    render_scene("full", noisy_scene, NULL);
    render_scene("crop", noisy_scene, crop);
    exr_image full, part;
    read_render("full", &full);
    read_render("crop", &part);
    assert_int_equal(part.display_w, 40);
    assert_int_equal(part.display_h, 30);
    assert_int_equal(part.x0, 7);
    assert_int_equal(part.y0, 5);
    assert_int_equal(part.w, 26);
    assert_int_equal(part.h, 16);
    for (int j = 5; j < 21; ++j)
        for (int i = 7; i < 33; ++i) assert_memory_equal(pixel(&part, i, j), pixel(&full, i, j), 16);
    free(full.rgba);
    free(part.rgba);
}

static double srgb_encode(double v)
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

/* The PNG preview goes through the sRGB display transform, after exposure. */
static void test_png_preview(void **state)
{
    (void)state;
    const double le[3] = {0.18, 0.05, 0.6}, exposure = 1.0;
    char json[1024], png[1024];
    snprintf(json, sizeof json,
             "{" ORTHO_CAMERA("left")
             "\"film\": {\"width\": 6, \"height\": 4},"
             "\"surfaces\": [{\"type\": \"plane\", \"point\": [0, 0, 1], \"normal\": [0, 0, -1],"
             "  \"diffuse\": 0, \"emission\": [%g, %g, %g]}]}",
             le[0], le[1], le[2]);
    tmp_path(png, sizeof png, "preview.png");
    unlink(png);
    const char *extra[] = {"--png", png, "--exposure", "1", "--ocio", ocio_path, NULL};
    render_scene("preview", json, extra);
    png_image image;
    memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    assert_true(png_image_begin_read_from_file(&image, png));
    assert_int_equal(image.width, 6);
    assert_int_equal(image.height, 4);
    image.format = PNG_FORMAT_RGB;
    unsigned char buf[6 * 4 * 3];
    assert_true(png_image_finish_read(&image, NULL, buf, 0, NULL));
    for (int p = 0; p < 24; ++p)
        for (int c = 0; c < 3; ++c) {
            double v = srgb_encode(le[c] * pow(2.0, exposure));
            long want = lround(255.0 * (v < 1.0 ? v : 1.0));
            assert_true(labs((long)buf[3 * p + c] - want) <= 1);
        }
}

static int setup_dir(void **state)
{
    (void)state;
    return access(tmp_dir, W_OK);
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: %s DCRENDER TMPDIR OCIO_CONFIG\n", argv[0]);
        return 2;
    }
    dcrender_path = argv[1];
    tmp_dir = argv[2];
    ocio_path = argv[3];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_absorbing_slab_orthographic),
        cmocka_unit_test(test_absorbing_slab_perspective),
        cmocka_unit_test(test_handedness),
        cmocka_unit_test(test_surface_shadow_through_volume),
        cmocka_unit_test(test_point_and_spot_lights),
        cmocka_unit_test(test_sphere_light),
        cmocka_unit_test(test_mirror),
        cmocka_unit_test(test_volume_transform),
        cmocka_unit_test(test_lit_sphere),
        cmocka_unit_test(test_estimators_single_scattering),
        cmocka_unit_test(test_multiple_scattering_adds_light),
        cmocka_unit_test(test_furnace),
        cmocka_unit_test(test_slab_orders_with_roulette),
        cmocka_unit_test(test_furnace_free_flight),
        cmocka_unit_test(test_furnace_split),
        cmocka_unit_test(test_furnace_reference),
        cmocka_unit_test(test_aovs_sum_to_the_beauty),
        cmocka_unit_test(test_motion_blur),
        cmocka_unit_test(test_motion_at_time_zero_is_static),
        cmocka_unit_test(test_threads_give_identical_bytes),
        cmocka_unit_test(test_crop_is_part_of_the_frame),
        cmocka_unit_test(test_png_preview),
    };
    return cmocka_run_group_tests_name("render", tests, setup_dir, NULL);
}
