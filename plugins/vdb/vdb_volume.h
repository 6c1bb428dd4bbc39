/*
 * vdb_volume.h - one instance of the "vdb" shader: the grids it reads from
 * one OpenVDB file and how it samples them. C++ (OpenVDB is C++); the C ABI
 * lives in vdb_plugin.cpp. OpenVDB stays out of this header.
 */
#ifndef DC_VDB_VOLUME_H
#define DC_VDB_VOLUME_H

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "decoupled_shader.h" /* dc_status, dc_eval_args, dc_host */

namespace dcvdb {

/* A failure of init(): the status to return and the message to log. */
class Error : public std::runtime_error {
public:
    Error(dc_status status, const std::string &message)
        : std::runtime_error(message), status_(status) {}
    dc_status status() const { return status_; }

private:
    dc_status status_;
};

enum class Interpolation { Trilinear, Nearest };

/* The parameter values of one instance, as init() received them. */
struct Settings {
    std::string filename;         /* resolved path of the .vdb file */
    std::string density_grid;     /* "" = no extinction */
    float density_scale = 1.0f;   /* sigma_t = density * density_scale */
    float albedo[3] = {1, 1, 1};  /* sigma_s = albedo * sigma_t */
    float g = 0.0f;
    std::string emission_grid;    /* "" = no emission */
    float emission_color[3] = {1, 1, 1};
    float emission_scale = 1.0f;
    std::string temperature_grid; /* "" = emission_color only */
    float temperature_scale = 1000.0f; /* kelvin per grid unit */
    float temperature_offset = 0.0f;   /* kelvin */
    Interpolation interpolation = Interpolation::Trilinear;
    float step_scale = 1.0f;      /* samples per voxel crossed */
    /* Eulerian motion blur: a ray of time t reads every grid at
     * p - velocity_scale * (t - velocity_time) * v(p), t clamped to
     * [shutter_open, shutter_close] (which also bounds the motion). */
    std::string velocity_grid;    /* "" = no velocity blur */
    float velocity_scale = 1.0f;  /* object units per time unit of a velocity of 1 */
    float velocity_time = 0.0f;   /* when the grids hold the volume as stored */
    float shutter_open = -1.0f, shutter_close = 1.0f;
    /* Memory (MB) the grids' brick pools may take (vdb_pool.h); a grid
     * whose pool does not fit, and every grid at 0, is read through its tree. */
    float brick_pool_mb = 1024.0f;
    /* Levels of detail the host may ask for (dc_eval_args.lod): 0 none,
     * 1 a 2x level, 2 also a 4x one; each the mean of the finer grid over
     * 2^l voxels per axis, stepped at its own voxel size. */
    int levels = 0;
};

/* Call once before anything else (dc_plugin_entry does). Idempotent. */
void initialize_library();

/* The loaded grids of one instance. Immutable after open(): every const
 * method is [thread-safe]. */
class Volume {
public:
    /* Read the grids the settings name from settings.filename (nothing
     * else), check them and precompute bounds and majorant. Non-fatal
     * remarks (a non-zero background) go to host->log as warnings.
     * Throws Error with a message naming the file, grid or value at fault. */
    static std::unique_ptr<Volume> open(const Settings &settings, const dc_host *host,
                                        const std::string &volume_name);
    ~Volume();

    /* Object-space (= VDB world-space) box around every voxel that can
     * contribute, padded by the interpolation footprint (and grown by the
     * furthest a voxel moves within the shutter, with velocity blur). */
    void bounds(float lower[3], float upper[3]) const;

    /* Steps needed over [t0, t1] of org + t * dir (object space): the
     * interval's length in voxels (of level lod) times step_scale, at
     * least 1. */
    uint32_t samples(const float org[3], const float dir[3], float t0, float t1, uint32_t lod = 0) const;

    /* Upper bound of sigma_t over [t0, t1] of org + t * dir: the max of the
     * density bricks (8^3 voxels) the interval crosses and their neighbours,
     * times density_scale; the whole grid's max for very long intervals or
     * with velocity blur. */
    float majorant(const float org[3], const float dir[3], float t0, float t1) const;

    /* The occupied stretches of [t0, t1] (ABI 1.1 spans): runs of bricks
     * whose reach (the voxels within one voxel of the brick, and with
     * velocity blur those of the bricks as far away as a lookup point
     * moves within the shutter) holds density or emission,
     * each with its own sample count and majorant; at most capacity (the
     * last grows to hold the rest). At level lod the reach is the level's:
     * the voxels within 2^lod of the brick. Returns how many, or -1 when it cannot
     * tell (a very long walk, grids in other spaces, a positive background):
     * then the whole interval is stepped. */
    int spans(const float org[3], const float dir[3], float t0, float t1, dc_span *out, uint32_t capacity,
              uint32_t lod = 0) const;

    /* Fill the closure of every point of the batch, read at level lod (the
     * coarsest there is past it). */
    void eval(const dc_eval_args &args, uint32_t lod = 0) const;

    /* The levels of detail built (Settings::levels, at most 2). */
    uint32_t levels() const;

    /* For messages: "vdb: volume 'NAME'". */
    const std::string &label() const;

private:
    struct Impl;
    explicit Volume(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

} // namespace dcvdb

#endif
