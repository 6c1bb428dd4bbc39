// fuzz_vdb.cpp - libFuzzer harness: the vdb plugin's init() (its checked
// file reader and the grid checks) on arbitrary bytes as a .vdb file, then
// a ray through the volume when it loads.
//
// The plugin is compiled into the harness (entry renamed fuzz_entry_vdb) and
// registered through the public API. init() must succeed or fail with a
// message naming the file; a crash, a sanitizer report, an allocation over
// -malloc_limit_mb, or a silent failure is a finding.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <unistd.h>

#include "decoupled.h"

extern "C" dc_status fuzz_entry_vdb(const dc_host *host, const dc_plugin_desc **out);


namespace {

std::string g_path;
std::string g_log;

void on_error(void *, dc_status, const char *message) { g_log = message ? message : ""; }

} // namespace

void remove_input() { unlink(g_path.c_str()); }

extern "C" int LLVMFuzzerInitialize(int *, char ***)
{
    const char *dir = std::getenv("TMPDIR");
    g_path = std::string(dir && *dir ? dir : "/tmp") + "/fuzz_vdb." + std::to_string(getpid()) + ".vdb";
    std::atexit(remove_input);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    FILE *f = std::fopen(g_path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();

    dc_context_desc desc;
    dc_context_desc_init(&desc);
    desc.error_fn = on_error;
    dc_context *ctx;
    if (dc_context_create(&desc, &ctx) != DC_OK) std::abort();
    const dc_plugin_desc *plugin;
    if (fuzz_entry_vdb(nullptr, &plugin) != DC_OK ||
        dc_context_register_plugin(ctx, plugin, nullptr) != DC_OK)
        std::abort();
    // The grid names the shared data and dcbake use; the first byte picks
    // whether an emission grid is asked for too.
    dc_volume *vol;
    if (dc_volume_create(ctx, "vdb", &vol) != DC_OK ||
        dc_volume_set_string(vol, "filename", g_path.c_str()) != DC_OK)
        std::abort();
    const int choice = size ? data[size / 2] % 4 : 0;
    static const char *const density[] = {"density", "density", "temperature", "density"};
    if (dc_volume_set_string(vol, "density_grid", density[choice]) != DC_OK) std::abort();
    if (choice == 3 && (dc_volume_set_string(vol, "emission_grid", "density") != DC_OK ||
                        dc_volume_set_string(vol, "temperature_grid", "density") != DC_OK))
        std::abort();
    g_log.clear();
    const dc_status st = dc_context_commit(ctx);
    if (st != DC_OK) {
        if (g_log.find(g_path) == std::string::npos && g_log.find("fuzz_vdb") == std::string::npos) {
            std::fprintf(stderr, "fuzz_vdb: the failure does not name the file: %s\n", g_log.c_str());
            std::abort();
        }
    } else {
        float lo[3], hi[3];
        if (dc_context_bounds(ctx, lo, hi) != DC_OK) std::abort();
        dc_segments *seg;
        if (dc_segments_create(ctx, &seg) != DC_OK) std::abort();
        dc_ray ray;
        for (int c = 0; c < 3; ++c) {
            const float mid = 0.5f * (lo[c] + hi[c]);
            ray.org[c] = std::isfinite(mid) ? mid : 0.0f;
            ray.dir[c] = c == 2 ? 1.0f : 0.25f;
        }
        ray.org[2] = std::isfinite(lo[2]) ? lo[2] - 1.0f : -1.0f;
        ray.tmin = 0.0f;
        ray.tmax = INFINITY;
        ray.time = 0.0f;
        ray.seed = 1;
        dc_march_options mo;
        dc_march_options_init(&mo);
        mo.max_steps = 1u << 12;
        (void)dc_march(ctx, &ray, &mo, seg);
        dc_segments_destroy(seg);
    }
    dc_context_destroy(ctx);
    // Every descriptor the plugin opened is closed again, whatever happened.
    static int first_free = -1;
    const int fd = dup(0);
    if (fd >= 0) close(fd);
    if (first_free < 0) first_free = fd;
    if (fd > first_free + 4) {
        std::fprintf(stderr, "fuzz_vdb: file descriptors leak (next free: %d, was %d)\n", fd, first_free);
        std::abort();
    }
    return 0;
}
