/*
 * vdb_plugin.cpp - the "vdb" volume shader: OpenVDB grids behind the C
 * plugin ABI. Its parameter table, its callbacks and the one exported
 * symbol, dc_plugin_entry(). No C++ exception crosses this file's callbacks.
 */
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include "decoupled_shader.h"
#include "phase_param.h"
#include "vdb_volume.h"

namespace {

enum {
    P_FILENAME,
    P_DENSITY_GRID,
    P_DENSITY_SCALE,
    P_ALBEDO,
    P_G,
    P_EMISSION_GRID,
    P_EMISSION_COLOR,
    P_EMISSION_SCALE,
    P_TEMPERATURE_GRID,
    P_TEMPERATURE_SCALE,
    P_TEMPERATURE_OFFSET,
    P_INTERPOLATION,
    P_STEP_SCALE,
    P_VELOCITY_GRID,
    P_VELOCITY_SCALE,
    P_VELOCITY_TIME,
    P_SHUTTER_OPEN,
    P_SHUTTER_CLOSE,
    P_BRICK_POOL_MB,
    P_LEVELS,
    P_PHASE,
    P_COUNT = P_PHASE + PHASE_PARAM_COUNT
};

dc_param_desc string_param(const char *name, const char *def, const char *help,
                           const char *label, const char *widget, const char *page)
{
    dc_param_desc d = {DC_ABI_HEADER(dc_param_desc), name, DC_PARAM_STRING, 0,
                       {{0, 0, 0}, 0, def}, 0, 0.0, 0.0, help, label, widget, page};
    return d;
}

dc_param_desc float_param(const char *name, float def, uint32_t flags, double lo, double hi,
                          const char *help, const char *label, const char *page)
{
    dc_param_desc d = {DC_ABI_HEADER(dc_param_desc), name, DC_PARAM_FLOAT, 0,
                       {{def, 0, 0}, 0, nullptr}, flags, lo, hi, help, label, "number", page};
    return d;
}

dc_param_desc int_param(const char *name, int32_t def, int32_t lo, int32_t hi, const char *help, const char *label,
                        const char *page)
{
    dc_param_desc d = {DC_ABI_HEADER(dc_param_desc), name, DC_PARAM_INT, 0, {{0, 0, 0}, def, nullptr},
                       DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX, double(lo), double(hi), help, label, "number", page};
    return d;
}

dc_param_desc color_param(const char *name, float def, uint32_t flags, double hi,
                          const char *help, const char *label, const char *page)
{
    dc_param_desc d = {DC_ABI_HEADER(dc_param_desc), name, DC_PARAM_COLOR, 0,
                       {{def, def, def}, 0, nullptr}, flags, 0.0, hi, help, label, "color", page};
    return d;
}

const uint32_t MIN = DC_PARAM_HAS_MIN, MINMAX = DC_PARAM_HAS_MIN | DC_PARAM_HAS_MAX;

const dc_param_desc params[P_COUNT] = {
    string_param("filename", "", "The OpenVDB file; its world space is the volume's object space.",
                 "File", "filename", "File"),
    string_param("density_grid", "density",
                 "Scalar grid giving the extinction: sigma_t = density * density_scale. Empty for "
                 "an emission-only volume.",
                 "Density grid", "string", "Density"),
    float_param("density_scale", 1.0f, MIN, 0.0, 0.0,
                "Extinction per world unit of a density value of 1.", "Density scale", "Density"),
    color_param("albedo", 1.0f, MINMAX, 1.0,
                "Single-scattering albedo: sigma_s = albedo * sigma_t, sigma_a = (1 - albedo) * "
                "sigma_t.",
                "Albedo", "Density"),
    float_param("g", 0.0f, MINMAX, -0.99, 0.99,
                "Henyey-Greenstein asymmetry: > 0 forward, < 0 backward, 0 isotropic.",
                "Anisotropy", "Density"),
    string_param("emission_grid", "",
                 "Scalar grid of emitted radiance (e.g. flames or temperature); empty for none.",
                 "Emission grid", "string", "Emission"),
    color_param("emission_color", 1.0f, MIN, 0.0,
                "Emission = emission_scale * emission_color * emission grid value.",
                "Emission colour", "Emission"),
    float_param("emission_scale", 1.0f, MIN, 0.0, 0.0,
                "Radiance per world unit of an emission value of 1.", "Emission scale", "Emission"),
    string_param("temperature_grid", "",
                 "Optional scalar grid that tints the emission with the hue of a black body at "
                 "temperature_offset + temperature_scale * value kelvin (luminance unchanged).",
                 "Temperature grid", "string", "Emission"),
    float_param("temperature_scale", 1000.0f, MIN, 0.0, 0.0,
                "Kelvin per unit of the temperature grid.", "Temperature scale", "Emission"),
    float_param("temperature_offset", 0.0f, MIN, 0.0, 0.0,
                "Kelvin added to the scaled temperature.", "Temperature offset", "Emission"),
    string_param("interpolation", "trilinear",
                 "Reconstruction between voxel centres: \"trilinear\" or \"nearest\".",
                 "Interpolation", "string", "Sampling"),
    float_param("step_scale", 1.0f, MINMAX, 1e-3, 1e3,
                "Samples per voxel crossed: samples over an interval = its length in voxels "
                "x step_scale. > 1 steps finer than the data, < 1 coarser.",
                "Step scale", "Sampling"),
    string_param("velocity_grid", "",
                 "Vector grid (vec3s or vec3d) of velocities for motion blur: a ray of time t reads "
                 "every grid at p - velocity_scale * (t - velocity_time) * v(p). Empty for none.",
                 "Velocity grid", "string", "Motion"),
    float_param("velocity_scale", 1.0f, 0, 0.0, 0.0,
                "Object-space units per unit of ray time of a velocity of 1 (e.g. 1/24 for a grid in "
                "units per second and ray times in frames at 24 fps).",
                "Velocity scale", "Motion"),
    float_param("velocity_time", 0.0f, 0, 0.0, 0.0,
                "The ray time at which the grids hold the volume as stored.", "Velocity time",
                "Motion"),
    float_param("shutter_open", -1.0f, 0, 0.0, 0.0,
                "Earliest ray time the volume moves to; earlier times read as this one. With "
                "shutter_close it bounds the motion (and the bounds grow by it).",
                "Shutter open", "Motion"),
    float_param("shutter_close", 1.0f, 0, 0.0, 0.0,
                "Latest ray time the volume moves to; later times read as this one.",
                "Shutter close", "Motion"),
    float_param("brick_pool_mb", 1024.0f, MIN, 0.0, 0.0,
                "Memory (MB) the grids may take as flat arrays of 9^3-voxel blocks that lookups read "
                "instead of the tree (the same values, several times faster); a grid whose blocks do "
                "not fit, and every grid at 0, is read through its tree.",
                "Brick pool (MB)", "Sampling"),
    int_param("levels", 0, 0, 2,
              "Coarser versions of the grids a host may ask deep rays to read (dc_eval_args.lod): 1 builds "
              "a 2x level, 2 also a 4x one, each the mean over 2^l voxels per axis, stepped at its own voxel "
              "size, with spans and majorants that bound it. 0: none (the host's lod is ignored).",
              "Levels of detail", "Sampling"),
    PHASE_PARAM_DESCS("Phase"),
};

/* What init() leaves in *instance. */
struct Instance {
    std::unique_ptr<dcvdb::Volume> volume;
    const dc_host *host;
    dc_phase_lobe lobe;
};

void log_message(const dc_host *host, dc_log_level level, const std::string &msg)
{
    if (host && host->log)
        host->log(host, level, msg.c_str());
    else
        std::fprintf(stderr, "%s\n", msg.c_str());
}

const char *string_value(const dc_init_args *args, int p)
{
    const char *s = *static_cast<const char *const *>(args->values[p]);
    return s ? s : "";
}

float float_value(const dc_init_args *args, int p)
{
    return *static_cast<const float *>(args->values[p]);
}

void color_value(const dc_init_args *args, int p, float out[3])
{
    std::memcpy(out, args->values[p], 3 * sizeof(float));
}

/* Why the host could not resolve a file name, for its message: the name as
 * given, seen from the working directory (a host's resolver may look
 * elsewhere, so anything but a clear case reads "not found"). */
std::string why_unresolved(const std::string &filename)
{
    struct stat st;
    if (stat(filename.c_str(), &st) != 0) return "not found";
    if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
    if (!S_ISREG(st.st_mode)) return "is not a regular file (a FIFO, socket or device)";
    if (access(filename.c_str(), R_OK) != 0) return "is not readable";
    return "not found";
}

/* The parameter values as dcvdb::Settings; throws dcvdb::Error. */
dcvdb::Settings read_settings(const dc_init_args *args, const std::string &label)
{
    dcvdb::Settings s;
    const std::string filename = string_value(args, P_FILENAME);
    if (filename.empty())
        throw dcvdb::Error(DC_ERROR_INVALID_ARGUMENT, label + ": parameter 'filename' is empty");
    s.filename = filename;
    const dc_host *host = args->host;
    if (host && host->struct_size >= offsetof(dc_host, resolve_path) + sizeof host->resolve_path &&
        host->resolve_path) {
        char path[4096];
        dc_status st = host->resolve_path(host, filename.c_str(), path, sizeof path);
        if (st == DC_ERROR_IO)
            throw dcvdb::Error(DC_ERROR_IO, label + ": file '" + filename + "' " + why_unresolved(filename));
        if (st != DC_OK)
            throw dcvdb::Error(st, label + ": cannot resolve file name '" + filename + "'");
        s.filename = path;
    }
    s.density_grid = string_value(args, P_DENSITY_GRID);
    s.density_scale = float_value(args, P_DENSITY_SCALE);
    color_value(args, P_ALBEDO, s.albedo);
    s.g = float_value(args, P_G);
    s.emission_grid = string_value(args, P_EMISSION_GRID);
    color_value(args, P_EMISSION_COLOR, s.emission_color);
    s.emission_scale = float_value(args, P_EMISSION_SCALE);
    s.temperature_grid = string_value(args, P_TEMPERATURE_GRID);
    s.temperature_scale = float_value(args, P_TEMPERATURE_SCALE);
    s.temperature_offset = float_value(args, P_TEMPERATURE_OFFSET);
    const std::string interp = string_value(args, P_INTERPOLATION);
    if (interp == "trilinear")
        s.interpolation = dcvdb::Interpolation::Trilinear;
    else if (interp == "nearest")
        s.interpolation = dcvdb::Interpolation::Nearest;
    else
        throw dcvdb::Error(DC_ERROR_INVALID_ARGUMENT,
                           label + ": interpolation '" + interp +
                               "' is not one of \"trilinear\", \"nearest\"");
    s.step_scale = float_value(args, P_STEP_SCALE);
    s.velocity_grid = string_value(args, P_VELOCITY_GRID);
    s.velocity_scale = float_value(args, P_VELOCITY_SCALE);
    s.velocity_time = float_value(args, P_VELOCITY_TIME);
    s.shutter_open = float_value(args, P_SHUTTER_OPEN);
    s.shutter_close = float_value(args, P_SHUTTER_CLOSE);
    s.brick_pool_mb = float_value(args, P_BRICK_POOL_MB);
    s.levels = *static_cast<const int32_t *>(args->values[P_LEVELS]);
    for (int p : {P_VELOCITY_SCALE, P_VELOCITY_TIME, P_SHUTTER_OPEN, P_SHUTTER_CLOSE})
        if (!std::isfinite(float_value(args, p)))
            throw dcvdb::Error(DC_ERROR_INVALID_ARGUMENT,
                               label + ": " + params[p].name + " must be finite, got " +
                                   std::to_string(float_value(args, p)));
    if (!(s.step_scale > 0.0f))
        throw dcvdb::Error(DC_ERROR_INVALID_ARGUMENT,
                           label + ": step_scale must be > 0, got " + std::to_string(s.step_scale));
    return s;
}

dc_status vdb_init(const dc_init_args *args)
{
    const std::string label =
        std::string("vdb: volume '") + (args->volume_name ? args->volume_name : "?") + "'";
    try {
        dcvdb::Settings settings = read_settings(args, label);
        dc_phase_lobe lobe;
        char why[200];
        if (!phase_param_lobe(args->values, P_G, P_PHASE, &lobe, why, sizeof why))
            throw dcvdb::Error(DC_ERROR_INVALID_ARGUMENT, label + ": " + why);
        auto inst = std::make_unique<Instance>();
        inst->lobe = lobe;
        inst->volume = dcvdb::Volume::open(settings, args->host,
                                           args->volume_name ? args->volume_name : "?");
        inst->host = args->host;
        *args->instance = inst.release();
        return DC_OK;
    } catch (const dcvdb::Error &e) {
        log_message(args->host, DC_LOG_ERROR, e.what());
        return e.status();
    } catch (const std::bad_alloc &) {
        log_message(args->host, DC_LOG_ERROR, label + ": out of memory loading the grids");
        return DC_ERROR_OUT_OF_MEMORY;
    } catch (const std::exception &e) {
        log_message(args->host, DC_LOG_ERROR, label + ": " + e.what());
        return DC_ERROR_PLUGIN_FAILED;
    } catch (...) {
        log_message(args->host, DC_LOG_ERROR, label + ": unknown error while loading");
        return DC_ERROR_PLUGIN_FAILED;
    }
}

void vdb_release(void *instance)
{
    try {
        delete static_cast<Instance *>(instance);
    } catch (...) {
        /* nothing useful to report from a destructor */
    }
}

dc_status vdb_bounds(const dc_bounds_args *args)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst) return DC_ERROR_INVALID_ARGUMENT;
    inst->volume->bounds(args->lower, args->upper); /* copies only: cannot throw */
    return DC_OK;
}

/* The level of detail a host of ABI 1.2 or later asks for (0 from older
 * hosts, whose structs end before the field). */
template <class Args> uint32_t lod_of(const Args *args)
{
    return args->struct_size >= offsetof(Args, lod) + sizeof args->lod ? args->lod : 0u;
}

uint32_t vdb_samples(const dc_interval_args *args)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst) return 1;
    try {
        return inst->volume->samples(args->org, args->dir, args->t0, args->t1, lod_of(args));
    } catch (...) {
        return 1;
    }
}

void vdb_eval(const dc_eval_args *args)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst) return;
    try {
        inst->volume->eval(*args, lod_of(args));
    } catch (const std::exception &e) {
        /* outputs stay as the host zero-filled them: an empty medium */
        log_message(inst->host, DC_LOG_ERROR, inst->volume->label() + ": eval failed: " + e.what());
    } catch (...) {
        log_message(inst->host, DC_LOG_ERROR, inst->volume->label() + ": eval failed");
    }
}

dc_status vdb_majorant(const dc_interval_args *args, float *out)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst || !out) return DC_ERROR_INVALID_ARGUMENT;
    try {
        *out = inst->volume->majorant(args->org, args->dir, args->t0, args->t1);
    } catch (...) {
        return DC_ERROR_PLUGIN_FAILED;
    }
    return DC_OK;
}

/* Where the grids hold something along the interval (ABI 1.1). */
dc_status vdb_spans(const dc_spans_args *args)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst) return DC_ERROR_INVALID_ARGUMENT;
    try {
        const int n = inst->volume->spans(args->org, args->dir, args->t0, args->t1, args->spans, args->capacity,
                                          lod_of(args));
        if (n < 0) return DC_ERROR_UNSUPPORTED;
        *args->count = (uint32_t)n;
        return DC_OK;
    } catch (...) {
        return DC_ERROR_PLUGIN_FAILED;
    }
}

/* The lobe chosen at init (ABI 1.1); a 1.0 host reads eval()'s g instead. */
dc_status vdb_phase(const dc_phase_args *args)
{
    const Instance *inst = static_cast<const Instance *>(args->instance);
    if (!inst) return DC_ERROR_INVALID_ARGUMENT;
    args->lobes[0] = inst->lobe;
    *args->count = 1;
    return DC_OK;
}

const dc_shader_desc vdb_shader = {
    DC_ABI_HEADER(dc_shader_desc),
    "vdb",
    "A volume read from an OpenVDB file: a scalar density grid scaled to extinction, split "
    "into scattering and absorption by an albedo colour, a phase function of one lobe, and optional "
    "emission from a second grid, tinted by a black-body temperature grid if given. Points are "
    "in object space, which is the file's world space.",
    0,
    params,
    P_COUNT,
    vdb_init,
    vdb_release,
    vdb_bounds,
    vdb_samples,
    vdb_eval,
    vdb_majorant,
    vdb_phase,
    vdb_spans,
};

const dc_shader_desc *const shaders[] = {&vdb_shader};

const dc_plugin_desc plugin = {
    DC_ABI_HEADER(dc_plugin_desc), "vdb", "1.0.0", shaders, 1,
};

} // namespace

extern "C" DC_PLUGIN_EXPORT dc_status dc_plugin_entry(const dc_host *host,
                                                      const dc_plugin_desc **out)
{
    try {
        dcvdb::initialize_library(); /* idempotent: OpenVDB guards it */
    } catch (...) {
        log_message(host, DC_LOG_ERROR, "vdb: OpenVDB failed to initialise");
        return DC_ERROR_PLUGIN_FAILED;
    }
    if (!out) return DC_ERROR_INVALID_ARGUMENT;
    *out = &plugin;
    return DC_OK;
}
