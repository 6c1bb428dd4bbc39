/*
 * vdb_pool.h - a float grid's values as a flat pool of dense blocks, read by
 * trilinear and nearest lookups without a tree walk.
 *
 * Block b holds the 9^3 voxels 8b .. 8b + 8 on each axis: its own brick
 * (one leaf node's 8^3 voxels) and the first voxel layer of the bricks
 * above it on every axis. The 2x2x2 stencil of a point whose lower corner
 * lies in brick b therefore reads block b alone, whatever leaves it spans:
 * one index load per point, then eight loads from one block, no branch.
 * Bricks whose 9^3 voxels all hold one value (a tile, the background)
 * share one block of that value. An index over a box of bricks gives each
 * brick's block: the box holds every leaf and every tile whose value is not
 * the background, grown by one brick below on each axis (whose blocks reach
 * into it); a stencil whose lower corner lies outside the box reads the
 * background alone.
 *
 * The reads equal StencilReader's (the same voxel values and the same
 * weights in the same order, so the same floats), and so OpenVDB's
 * BoxSampler and PointSampler up to float rounding. The tree stays the
 * file format; the pool is a copy made at init, immutable after it, read
 * by every thread without locking.
 */
#ifndef DC_VDB_POOL_H
#define DC_VDB_POOL_H

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <openvdb/openvdb.h>

#if defined(__GNUC__)
#define DC_POOL_INLINE inline __attribute__((always_inline))
#else
#define DC_POOL_INLINE inline
#endif

namespace dcvdb {

class BrickPool {
public:
    static constexpr int SIDE = 9;                           /* voxels per block edge */
    static constexpr int BLOCK = SIDE * SIDE * SIDE;         /* 729 */
    static constexpr int STRIDE = 736;                       /* BLOCK rounded up to 64 bytes */
    /* Bricks the index may cover (64 MB of indices). */
    static constexpr uint64_t MAX_BRICKS = uint64_t(1) << 24;

    /* Copy grid into blocks. False, with nothing kept, when the index box
     * holds more than MAX_BRICKS or the blocks would take more than
     * max_bytes; then the grid is read through its tree. */
    bool build(const openvdb::FloatGrid &grid, uint64_t max_bytes);

    bool built() const { return !index_.empty(); }
    /* Memory the pool holds: blocks and index. */
    uint64_t bytes() const { return uint64_t(pool_.size()) * sizeof(float) + uint64_t(index_.size()) * sizeof(uint32_t); }
    /* Blocks stored (the shared constant ones included). */
    uint64_t blocks() const { return uint64_t(pool_.size()) / STRIDE; }

    /* The trilinear blend of the 2x2x2 stencil whose lower corner is at d
     * (a voxel of a block) with weights (u, v, w) in [0, 1): z, then y,
     * then x, as BoxSampler does, so that the pool reads the tree
     * reader's floats. */
    static DC_POOL_INLINE float interpolate(const float *d, double u, double v, double w)
    {
        /* cN, N = 4a + 2b + c: the stencil's corner (i + a, j + b, k + c) */
        const float c0 = d[0], c1 = d[1], c2 = d[SIDE], c3 = d[SIDE + 1];
        const float c4 = d[SIDE * SIDE], c5 = d[SIDE * SIDE + 1], c6 = d[SIDE * SIDE + SIDE],
                    c7 = d[SIDE * SIDE + SIDE + 1];
        const double c00 = c0 + (c1 - c0) * w, c01 = c2 + (c3 - c2) * w;
        const double c10 = c4 + (c5 - c4) * w, c11 = c6 + (c7 - c6) * w;
        const double e0 = c00 + (c01 - c00) * v, e1 = c10 + (c11 - c10) * v;
        return (float)(e0 + (e1 - e0) * u);
    }

    /* Trilinear reconstruction at index-space point (x, y, z) (voxel
     * centres at integer coordinates), as StencilReader::trilinear. */
    DC_POOL_INLINE float trilinear(double x, double y, double z) const
    {
        if (!in_range(x, y, z)) return background_;
        const int i = floor_int(x), j = floor_int(y), k = floor_int(z);
        const float *d = block(i, j, k);
        if (!d) return background_;
        const double fx = i, fy = j, fz = k;
        return interpolate(d + offset(i, j, k), x - fx, y - fy, z - fz);
    }

    /* The value of the voxel nearest to (x, y, z). */
    DC_POOL_INLINE float nearest(double x, double y, double z) const
    {
        if (!in_range(x, y, z)) return background_;
        const int i = floor_int(x + 0.5), j = floor_int(y + 0.5), k = floor_int(z + 0.5);
        const float *d = block(i, j, k);
        return d ? d[offset(i, j, k)] : background_;
    }

    /* Most points of one batch read. */
    static constexpr uint32_t BATCH = 64;

    /* The reads of n <= BATCH points (px, py, pz)[0, n) through the affine
     * map m (OpenVDB's Mat4d layout, applied as Mat4d::transform does) into
     * out, trilinear or nearest. Two passes: the first finds each point's
     * block and weights and asks the memory for its rows, the second reads
     * and interpolates, so that the loads of a batch overlap. */
    template <bool Nearest>
    void read(const double *m, uint32_t n, const float *px, const float *py, const float *pz, float *out) const
    {
        const float *at[BATCH];
        double wu[BATCH], wv[BATCH], ww[BATCH];
        const float *const bg = pool_.data(); /* block 0: the background */
        for (uint32_t p = 0; p < n; ++p) {
            const double x0 = px[p], y0 = py[p], z0 = pz[p];
            double x = x0 * m[0] + y0 * m[4] + z0 * m[8] + m[12];
            double y = x0 * m[1] + y0 * m[5] + z0 * m[9] + m[13];
            double z = x0 * m[2] + y0 * m[6] + z0 * m[10] + m[14];
            if (Nearest) {
                x += 0.5;
                y += 0.5;
                z += 0.5;
            }
            const float *d = bg;
            double u = 0.0, v = 0.0, w = 0.0;
            if (in_range(x, y, z)) {
                const int i = floor_int(x), j = floor_int(y), k = floor_int(z);
                const float *b = block(i, j, k);
                if (b) {
                    d = b + offset(i, j, k);
                    if (!Nearest) {
                        const double fx = i, fy = j, fz = k;
                        u = x - fx;
                        v = y - fy;
                        w = z - fz;
                    }
                }
            }
            at[p] = d;
            wu[p] = u;
            wv[p] = v;
            ww[p] = w;
#if defined(__GNUC__)
            __builtin_prefetch(d);
            if (!Nearest) {
                __builtin_prefetch(d + SIDE + 1);
                __builtin_prefetch(d + SIDE * SIDE);
                __builtin_prefetch(d + SIDE * SIDE + SIDE + 1);
            }
#endif
        }
        for (uint32_t p = 0; p < n; ++p) {
            const float *d = at[p];
            if (Nearest) {
                out[p] = d[0];
                continue;
            }
            out[p] = interpolate(d, wu[p], wv[p], ww[p]);
        }
    }

    /* The stored value of voxel (i, j, k): what the tree holds there. */
    float voxel(int i, int j, int k) const
    {
        const float *d = block(i, j, k);
        return d ? d[offset(i, j, k)] : background_;
    }

private:
    /* Far outside any grid a file can hold (and NaN): the background, and
     * no float-to-int conversion out of range. */
    static bool in_range(double x, double y, double z)
    {
        const double lim = 1e9;
        return std::fabs(x) < lim && std::fabs(y) < lim && std::fabs(z) < lim;
    }
    /* floor() of a value in range, without a libm call. */
    static int floor_int(double x)
    {
        const int t = (int)x; /* rounds toward zero */
        return t - (x < t);
    }
    static int offset(int i, int j, int k) { return ((i & 7) * SIDE + (j & 7)) * SIDE + (k & 7); }

    /* The block of the brick holding voxel (i, j, k); null outside the
     * box, where a stencil reads the background alone. */
    const float *block(int i, int j, int k) const
    {
        const unsigned x = unsigned((i >> 3) - min_[0]), y = unsigned((j >> 3) - min_[1]),
                       z = unsigned((k >> 3) - min_[2]);
        if ((x >= dim_[0]) | (y >= dim_[1]) | (z >= dim_[2])) return nullptr;
        return pool_.data() + size_t(index_[(size_t(x) * dim_[1] + y) * dim_[2] + z]) * STRIDE;
    }

    int min_[3] = {0, 0, 0};
    unsigned dim_[3] = {0, 0, 0};
    std::vector<uint32_t> index_; /* block of each brick of the box, x slowest */
    std::vector<float> pool_;     /* blocks of STRIDE floats; block 0 is the background's */
    float background_ = 0.0f;
};

} // namespace dcvdb

#endif
