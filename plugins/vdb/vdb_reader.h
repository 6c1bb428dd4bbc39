/*
 * vdb_reader.h - trilinear and nearest reads of a float grid that keep the
 * last leaf node they touched.
 *
 * The points of one eval() batch come from one march, so consecutive points
 * mostly fall in the same 8^3 leaf. The reader keeps eight leaves, in slots
 * chosen by bit 3 of the leaf origin's coordinates, so the (up to eight)
 * leaves of any 2x2x2 stencil never evict one another. A stencil inside one
 * leaf (7^3 of the 8^3 cells) takes its eight values straight from the
 * leaf's buffer; one across leaves reads each corner from its slot. Where
 * there is no leaf (a tile or the background) every voxel of the leaf-sized
 * region holds one value, which is kept in the slot instead.
 *
 * The results equal openvdb::tools::BoxSampler and PointSampler on the same
 * index coordinates (same cells, same weights) up to float rounding. One
 * reader per batch and thread: it holds an unregistered accessor, which is
 * safe because the trees never change after init.
 */
#ifndef DC_VDB_READER_H
#define DC_VDB_READER_H

#include <cmath>

#include <openvdb/openvdb.h>

namespace dcvdb {

class StencilReader {
public:
    explicit StencilReader(const openvdb::FloatGrid &grid)
        : acc_(grid.getConstUnsafeAccessor()), background_(grid.background())
    {
    }

    /* Trilinear reconstruction at index-space point ijk (voxel centres at
     * integer coordinates). */
    float trilinear(const openvdb::Vec3d &ijk)
    {
        if (!in_range(ijk)) return background_;
        const int i = floor_int(ijk[0]), j = floor_int(ijk[1]), k = floor_int(ijk[2]);
        const double fx = i, fy = j, fz = k;
        const double u = ijk[0] - fx, v = ijk[1] - fy, w = ijk[2] - fz;
        float c[8]; /* c[4x + 2y + z]: the stencil's corner (i + x, j + y, k + z) */
        if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
            const Slot &leaf = slot(i, j, k);
            if (!leaf.data) return leaf.value;
            const float *d = leaf.data;
            const int o = offset(i, j, k);
            c[0] = d[o];
            c[1] = d[o + 1];
            c[2] = d[o + 8];
            c[3] = d[o + 9];
            c[4] = d[o + 64];
            c[5] = d[o + 65];
            c[6] = d[o + 72];
            c[7] = d[o + 73];
        } else {
            for (int n = 0; n < 8; ++n) c[n] = value(i + (n >> 2), j + ((n >> 1) & 1), k + (n & 1));
        }
        /* z, then y, then x, as BoxSampler does */
        const double c00 = c[0] + (c[1] - c[0]) * w, c01 = c[2] + (c[3] - c[2]) * w;
        const double c10 = c[4] + (c[5] - c[4]) * w, c11 = c[6] + (c[7] - c[6]) * w;
        const double c0 = c00 + (c01 - c00) * v, c1 = c10 + (c11 - c10) * v;
        return (float)(c0 + (c1 - c0) * u);
    }

    /* The value of the voxel nearest to ijk. */
    float nearest(const openvdb::Vec3d &ijk)
    {
        if (!in_range(ijk)) return background_;
        const int i = floor_int(ijk[0] + 0.5), j = floor_int(ijk[1] + 0.5), k = floor_int(ijk[2] + 0.5);
        return value(i, j, k);
    }

private:
    /* Far outside any grid a file can hold (and NaN): the background, and
     * no float-to-int conversion out of range. */
    static bool in_range(const openvdb::Vec3d &ijk)
    {
        const double lim = 1e9;
        return std::fabs(ijk[0]) < lim && std::fabs(ijk[1]) < lim && std::fabs(ijk[2]) < lim;
    }

    /* floor() of a value in range, without a libm call. */
    static int floor_int(double x)
    {
        const int t = (int)x; /* rounds toward zero */
        return t - (x < t);
    }

    /* A leaf-sized region: its leaf's buffer, or null and the one value of
     * a region without a leaf. */
    struct Slot {
        openvdb::Coord origin;
        bool filled = false;
        const float *data = nullptr;
        float value = 0.0f;
    };

    static int offset(int i, int j, int k) { return ((i & 7) << 6) | ((j & 7) << 3) | (k & 7); }

    /* The slot of the leaf-sized region holding voxel (i, j, k), filled
     * through the accessor when it held another region. */
    const Slot &slot(int i, int j, int k)
    {
        const openvdb::Coord origin(i & ~7, j & ~7, k & ~7);
        Slot &s = slots_[((i >> 1) & 4) | ((j >> 2) & 2) | ((k >> 3) & 1)];
        if (!s.filled || s.origin != origin) fill(s, origin);
        return s;
    }

#if defined(__GNUC__)
    __attribute__((noinline))
#endif
    void fill(Slot &s, const openvdb::Coord &origin)
    {
        const openvdb::FloatTree::LeafNodeType *leaf = acc_.probeConstLeaf(origin);
        s.data = leaf ? leaf->buffer().data() : nullptr;
        s.value = leaf ? 0.0f : acc_.getValue(origin);
        s.origin = origin;
        s.filled = true;
    }

    float value(int i, int j, int k)
    {
        const Slot &s = slot(i, j, k);
        return s.data ? s.data[offset(i, j, k)] : s.value;
    }

    openvdb::FloatGrid::ConstUnsafeAccessor acc_;
    float background_;
    Slot slots_[8];
};

} // namespace dcvdb

#endif
