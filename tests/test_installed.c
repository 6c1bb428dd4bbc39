/*
 * test_installed.c - a host built only from an installed decoupled (headers
 * and flags from pkg-config). Run as: test_installed LIBDIR. Checks that the
 * shared library it runs with comes from LIBDIR and that one homogeneous
 * march gives exp(-sigma_t d).
 */
#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <decoupled.h>

int main(int argc, char **argv)
{
    /* ISO C has no function-to-object pointer cast: copy the bits. */
    dc_status (*march)(const dc_context *, const dc_ray *, const dc_march_options *,
                       dc_segments *) = dc_march;
    void *address;
    memcpy(&address, &march, sizeof address);
    Dl_info info;
    if (argc != 2 || !dladdr(address, &info) || strncmp(info.dli_fname, argv[1], strlen(argv[1]))) {
        fprintf(stderr, "test_installed: dc_march does not come from %s\n",
                argc == 2 ? argv[1] : "LIBDIR");
        return 1;
    }
    dc_context *ctx = NULL;
    dc_volume *vol = NULL;
    dc_segments *seg = NULL;
    const float sigma_s[3] = {0.5f, 1.0f, 2.0f};
    dc_ray ray = {{-3.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 10.0f, 0.0f, 1};
    float T[3];
    if (dc_version_number() != DC_VERSION_NUMBER || dc_context_create(NULL, &ctx) != DC_OK ||
        dc_volume_create(ctx, "homogeneous", &vol) != DC_OK ||
        dc_volume_set_color(vol, "sigma_s", sigma_s) != DC_OK || dc_context_commit(ctx) != DC_OK ||
        dc_segments_create(ctx, &seg) != DC_OK || dc_march(ctx, &ray, NULL, seg) != DC_OK) {
        fprintf(stderr, "test_installed: %s\n", dc_context_last_error_message(ctx));
        return 1;
    }
    dc_segments_transmittance(seg, 10.0f, T);
    int ok = 1;
    for (int c = 0; c < 3; ++c) {
        double want = exp(-2.0 * sigma_s[c]);
        ok &= fabs(T[c] - want) < 1e-6 * want;
    }
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
    if (!ok)
        fprintf(stderr, "test_installed: T = %g %g %g, expected exp(-2 sigma_s)\n", T[0], T[1], T[2]);
    return ok ? 0 : 1;
}
