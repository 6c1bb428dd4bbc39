// test_headers_cxx.cpp - both public headers compile as C++11 under
// -Wall -Wextra -Werror -pedantic, their macros expand to valid C++, and the
// C library links and runs from C++ (extern "C" linkage).
#include "decoupled.h"
#include "decoupled_shader.h" // a second include must be harmless

#include <cmath>
#include <cstdio>
#include <cstring>

namespace {

// A plugin table written the way a C++ plugin author would.
const dc_param_desc density_param = {
    DC_ABI_HEADER(dc_param_desc), "density", DC_PARAM_FLOAT, 0, {{1.0f, 0.0f, 0.0f}, 0, nullptr},
    DC_PARAM_HAS_MIN, 0.0, 0.0, "Density.", nullptr, "number", nullptr};

dc_status cxx_init(const dc_init_args *args)
{
    *args->instance = nullptr;
    return DC_OK;
}
void cxx_release(void *) {}
dc_status cxx_bounds(const dc_bounds_args *args)
{
    for (int k = 0; k < 3; ++k) {
        args->lower[k] = -1.0f;
        args->upper[k] = 1.0f;
    }
    return DC_OK;
}
uint32_t cxx_samples(const dc_interval_args *) { return 1; }
void cxx_eval(const dc_eval_args *args)
{
    for (uint32_t i = 0; i < args->count; ++i) args->out.sigma_s[0][i] = 1.0f;
}

const dc_shader_desc cxx_shader = {DC_ABI_HEADER(dc_shader_desc), "cxx_shader", nullptr, 0,
                                   &density_param, 1, cxx_init, cxx_release, cxx_bounds,
                                   cxx_samples, cxx_eval, nullptr, nullptr, nullptr};
const dc_shader_desc *const cxx_shaders[] = {&cxx_shader};
const dc_plugin_desc cxx_plugin = {DC_ABI_HEADER(dc_plugin_desc), "cxx", "1.0.0", cxx_shaders, 1};

} // namespace

int main()
{
    static_assert(DC_ABI_MAJOR(DC_ABI_VERSION) == DC_ABI_VERSION_MAJOR, "DC_ABI_MAJOR");
    if (dc_version_number() != DC_VERSION_NUMBER ||
        std::strcmp(dc_version_string(), DC_VERSION_STRING) != 0) {
        std::fprintf(stderr, "headers-cxx: library version differs from the header's\n");
        return 1;
    }
    dc_context *ctx = nullptr;
    dc_volume *vol = nullptr;
    dc_segments *seg = nullptr;
    if (dc_context_create(nullptr, &ctx) != DC_OK ||
        dc_context_register_plugin(ctx, &cxx_plugin, nullptr) != DC_OK ||
        dc_volume_create(ctx, "cxx_shader", &vol) != DC_OK || dc_context_commit(ctx) != DC_OK ||
        dc_segments_create(ctx, &seg) != DC_OK) {
        std::fprintf(stderr, "headers-cxx: %s\n", dc_context_last_error_message(ctx));
        return 1;
    }
    dc_ray ray = {{-3.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, 0.0f, 10.0f, 0.0f, 7u};
    float T[3] = {0.0f, 0.0f, 0.0f};
    dc_status st = dc_march(ctx, &ray, nullptr, seg);
    dc_segments_transmittance(seg, 10.0f, T);
    dc_segments_destroy(seg);
    dc_context_destroy(ctx);
    // Red crosses 2 units of sigma_s = 1; green and blue see nothing.
    if (st != DC_OK || std::fabs(T[0] - std::exp(-2.0f)) > 1e-6f || T[1] != 1.0f || T[2] != 1.0f) {
        std::fprintf(stderr, "headers-cxx: march from C++ gave %s, T = %g %g %g\n",
                     dc_status_string(st), T[0], T[1], T[2]);
        return 1;
    }
    std::printf("headers-cxx: both headers compile as C++11 and the library runs from C++\n");
    return 0;
}
