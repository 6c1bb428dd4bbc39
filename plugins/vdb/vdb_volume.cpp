/*
 * vdb_volume.cpp - loading, checking and sampling the grids of one "vdb"
 * shader instance.
 *
 * Model: sigma_t = max(density, 0) * density_scale (grey), split by the
 * scattering albedo into sigma_s = albedo * sigma_t and
 * sigma_a = (1 - albedo) * sigma_t. Emission = emission_scale *
 * emission_color * max(emission, 0), times the black-body hue of the
 * temperature grid when one is given.
 */
#include "vdb_volume.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <climits>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

#include <sys/stat.h> /* stat: tell a missing file from a directory */

#include <openvdb/openvdb.h>
#include <openvdb/tools/Count.h>         /* countActiveVoxels */
#include <openvdb/tools/Interpolation.h> /* BoxSampler, PointSampler: velocity */

#include "vdb_blackbody.h"
#include "vdb_file.h"
#include "vdb_pool.h"
#include "vdb_reader.h"

namespace dcvdb {

using openvdb::FloatGrid;
using openvdb::Vec3d;

void initialize_library() { openvdb::initialize(); }

/* One grid the instance samples, with its own transform. */
struct SampledGrid {
    FloatGrid::ConstPtr grid;
    std::string name;
    openvdb::math::Mat4d to_index; /* world -> index (the map is linear) */
    /* The grid's map, held here so that samples() reads it without the
     * reference-count traffic of Transform::baseMap()'s shared_ptr copy. */
    openvdb::math::MapBase::ConstPtr map;
    /* The grid's values as dense blocks (vdb_pool.h), when built: eval
     * reads them instead of the tree. */
    BrickPool pool;

    /* to_index applied to a point, as Mat4d::transform computes it (the
     * same products and sums in the same order), inlined. */
    void index_of(double x, double y, double z, double &i, double &j, double &k) const
    {
        const double *m = to_index.asPointer();
        i = x * m[0] + y * m[4] + z * m[8] + m[12];
        j = x * m[1] + y * m[5] + z * m[9] + m[13];
        k = x * m[2] + y * m[6] + z * m[10] + m[14];
    }
};

namespace {

uint32_t float_bits(float v)
{
    uint32_t b;
    std::memcpy(&b, &v, sizeof b);
    return b;
}

} // namespace

bool BrickPool::build(const FloatGrid &grid, uint64_t max_bytes)
{
    index_.clear();
    pool_.clear();
    background_ = grid.background();
    const uint32_t bg = float_bits(background_);
    const FloatGrid::TreeType &tree = grid.tree();
    /* The bricks holding a leaf or a tile of another value than the background. */
    openvdb::Coord lo(INT32_MAX), hi(INT32_MIN);
    bool any = false;
    for (auto it = tree.cbeginLeaf(); it; ++it) {
        const openvdb::Coord b = it->origin() >> 3;
        lo.minComponent(b);
        hi.maxComponent(b);
        any = true;
    }
    auto tiles = tree.cbeginValueAll();
    tiles.setMaxDepth(FloatGrid::TreeType::ValueAllCIter::LEAF_DEPTH - 1); /* tiles only */
    for (; tiles; ++tiles) {
        if (float_bits(*tiles) == bg) continue;
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        lo.minComponent(box.min() >> 3);
        hi.maxComponent(box.max() >> 3);
        any = true;
    }
    if (!any) lo = hi = openvdb::Coord(0);
    /* The bricks below, whose blocks reach into the data (block lo - 1
     * reads voxel 8 lo). */
    lo.offset(-1);
    uint64_t volume = 1;
    for (int k = 0; k < 3; ++k) {
        const int64_t d = int64_t(hi[k]) - int64_t(lo[k]) + 1;
        if (d <= 0 || d > int64_t(MAX_BRICKS)) return false;
        volume *= uint64_t(d);
        if (volume > MAX_BRICKS) return false;
    }
    if (volume * sizeof(uint32_t) > max_bytes) return false;
    int dim[3];
    for (int k = 0; k < 3; ++k) dim[k] = hi[k] - lo[k] + 1;
    /* Each brick of the box and the layer above it: its leaf's voxels, or
     * the one value of a brick without a leaf. */
    const int ex[3] = {dim[0] + 1, dim[1] + 1, dim[2] + 1};
    const size_t ext = size_t(ex[0]) * size_t(ex[1]) * size_t(ex[2]);
    std::vector<const float *> leaf(ext, nullptr);
    std::vector<float> value(ext, background_);
    auto at = [&](int x, int y, int z) { return (size_t(x) * size_t(ex[1]) + size_t(y)) * size_t(ex[2]) + size_t(z); };
    auto acc = grid.getConstUnsafeAccessor();
    for (int x = 0; x < ex[0]; ++x)
        for (int y = 0; y < ex[1]; ++y)
            for (int z = 0; z < ex[2]; ++z) {
                const openvdb::Coord o((lo[0] + x) * 8, (lo[1] + y) * 8, (lo[2] + z) * 8);
                const FloatGrid::TreeType::LeafNodeType *l = acc.probeConstLeaf(o);
                if (l) leaf[at(x, y, z)] = l->buffer().data();
                else value[at(x, y, z)] = acc.getValue(o);
            }
    /* Pass 1: which bricks need a block of their own, which share a
     * constant one. */
    std::vector<uint32_t> index(static_cast<size_t>(volume));
    std::map<uint32_t, uint32_t> constants; /* value bits -> block */
    constants[bg] = 0;
    uint64_t own = 0;
    const uint32_t OWN = 0xffffffffu;
    for (int x = 0; x < dim[0]; ++x)
        for (int y = 0; y < dim[1]; ++y)
            for (int z = 0; z < dim[2]; ++z) {
                bool mixed = false;
                const uint32_t first = float_bits(value[at(x, y, z)]);
                for (int n = 0; n < 8 && !mixed; ++n) {
                    const size_t a = at(x + (n >> 2), y + ((n >> 1) & 1), z + (n & 1));
                    mixed = leaf[a] || float_bits(value[a]) != first;
                }
                uint32_t &slot = index[(size_t(x) * size_t(dim[1]) + size_t(y)) * size_t(dim[2]) + size_t(z)];
                if (mixed) {
                    slot = OWN;
                    ++own;
                } else {
                    auto c = constants.find(first);
                    if (c == constants.end()) c = constants.emplace(first, uint32_t(constants.size())).first;
                    slot = c->second;
                }
            }
    const uint64_t blocks = own + constants.size();
    if (blocks >= OWN || blocks * STRIDE * sizeof(float) + volume * sizeof(uint32_t) > max_bytes) return false;
    /* Pass 2: fill the blocks. */
    std::vector<float> pool(size_t(blocks) * STRIDE, 0.0f);
    for (const auto &c : constants) {
        float v;
        std::memcpy(&v, &c.first, sizeof v);
        std::fill(pool.begin() + ptrdiff_t(c.second) * STRIDE, pool.begin() + ptrdiff_t(c.second) * STRIDE + BLOCK, v);
    }
    uint32_t next = uint32_t(constants.size());
    for (int x = 0; x < dim[0]; ++x)
        for (int y = 0; y < dim[1]; ++y)
            for (int z = 0; z < dim[2]; ++z) {
                uint32_t &slot = index[(size_t(x) * size_t(dim[1]) + size_t(y)) * size_t(dim[2]) + size_t(z)];
                if (slot != OWN) continue;
                slot = next++;
                float *d = pool.data() + size_t(slot) * STRIDE;
                for (int u = 0; u < SIDE; ++u)
                    for (int v = 0; v < SIDE; ++v)
                        for (int w = 0; w < SIDE; ++w) {
                            const size_t a = at(x + (u >> 3), y + (v >> 3), z + (w >> 3));
                            d[(u * SIDE + v) * SIDE + w] =
                                leaf[a] ? leaf[a][((u & 7) << 6) | ((v & 7) << 3) | (w & 7)] : value[a];
                        }
            }
    for (int k = 0; k < 3; ++k) {
        min_[k] = lo[k];
        dim_[k] = dim[k];
    }
    index_ = std::move(index);
    pool_ = std::move(pool);
    return true;
}

/* A coarse grid of positive brick values over the bounding box of its
 * active values, as a flat array: the span walk reads one value per brick
 * it crosses, and an array read costs a fraction of a tree accessor's.
 * Outside the box every brick reads 0. */
class BrickArray {
public:
    /* Bricks a box may hold (64 MB of floats); a larger one is walked
     * through the tree instead. */
    static constexpr uint64_t MAX_BRICKS = uint64_t(1) << 24;

    /* Copy coarse's active values; false (and nothing kept) when its box
     * holds more than MAX_BRICKS. */
    bool build(const FloatGrid &coarse)
    {
        const openvdb::CoordBBox box = coarse.evalActiveVoxelBoundingBox();
        if (box.empty()) return true; /* dim_ 0: every brick reads 0 */
        const uint64_t volume = uint64_t(box.dim()[0]) * uint64_t(box.dim()[1]) * uint64_t(box.dim()[2]);
        if (volume > MAX_BRICKS) return false;
        min_ = box.min();
        for (int k = 0; k < 3; ++k) dim_[k] = unsigned(box.dim()[k]);
        values_.assign(size_t(volume), 0.0f);
        for (auto it = coarse.tree().cbeginValueOn(); it; ++it) {
            openvdb::CoordBBox b;
            it.getBoundingBox(b);
            b.intersect(box);
            for (int x = b.min()[0]; x <= b.max()[0]; ++x)
                for (int y = b.min()[1]; y <= b.max()[1]; ++y)
                    for (int z = b.min()[2]; z <= b.max()[2]; ++z)
                        values_[index(unsigned(x - min_[0]), unsigned(y - min_[1]), unsigned(z - min_[2]))] = *it;
        }
        return true;
    }

    float at(const openvdb::Coord &c) const
    {
        /* unsigned: below the box wraps to far above it */
        const unsigned x = unsigned(c[0] - min_[0]), y = unsigned(c[1] - min_[1]), z = unsigned(c[2] - min_[2]);
        if (x >= dim_[0] || y >= dim_[1] || z >= dim_[2]) return 0.0f;
        return values_[index(x, y, z)];
    }

private:
    size_t index(unsigned x, unsigned y, unsigned z) const
    {
        return (size_t(x) * dim_[1] + y) * dim_[2] + z;
    }

    openvdb::Coord min_;
    unsigned dim_[3] = {0, 0, 0};
    std::vector<float> values_;
};

struct Volume::Impl {
    static constexpr uint32_t MAX_LEVELS = 2;
    Settings settings;
    const dc_host *host = nullptr;
    std::string label;
    SampledGrid density, emission, temperature; /* grid is null when unused */
    float lower[3], upper[3];
    float max_sigma_t = 0.0f;
    /* Neither extinction nor emission anywhere (density_scale 0 and no
     * emission that shows): spans() reports none, so nothing is marched. */
    bool empty = false;
    /* Max density per brick of BRICK^3 voxels (coarse index = voxel index
     * / BRICK), background = the max over the whole grid's background. */
    FloatGrid::Ptr brick_max;
    /* For spans() at each level of detail: per brick, the max over the
     * voxels a sample inside it can read (the brick grown by one voxel at
     * level 0, by 2 and 4 at levels 1 and 2, and with velocity blur by as
     * many bricks as a lookup point moves), and the same for the emission
     * grid; null when spans are not offered. */
    struct Reach {
        FloatGrid::Ptr reach, emission_reach;
        /* The same as arrays, when both fit (dense set). */
        bool dense = false;
        BrickArray reach_array, emission_reach_array;
    };
    Reach reach[1 + MAX_LEVELS];
    /* Levels of detail (settings.levels of them, 0 to MAX_LEVELS): each
     * sampled grid filtered by the mean over 2^l voxels per axis, with its
     * own map (the finest grid's index space scaled) and brick pool;
     * level[l - 1][k] is grid k (density, emission, temperature) at level l. */
    uint32_t levels = 0;
    SampledGrid level[MAX_LEVELS][3];
    vdb_blackbody_table blackbody;
    /* Velocity blur: the grid (null when off), its world-to-index map, and
     * the furthest any lookup point is moved within the shutter (object
     * units). */
    openvdb::Vec3SGrid::ConstPtr velocity;
    openvdb::math::Mat4d velocity_to_index;
    double motion_reach = 0.0;

    /* The level the host's lod asks for: the coarsest there is past it. */
    uint32_t level_of(uint32_t lod) const { return lod < levels ? lod : levels; }
    /* Grid k (0 density, 1 emission, 2 temperature) at level l. */
    const SampledGrid &grid_at(int k, uint32_t l) const
    {
        const SampledGrid *base[3] = {&density, &emission, &temperature};
        return l == 0 ? *base[k] : level[l - 1][k];
    }

    template <bool Nearest> void eval_with(const dc_eval_args &args, uint32_t l) const;
    /* The closure of points [first, first + n) of the batch, read at
     * (px, py, pz)[0, n), at level l. */
    template <bool Nearest>
    void eval_points(const dc_eval_args &args, uint32_t l, uint32_t first, uint32_t n, const float *px,
                     const float *py, const float *pz) const;
};

namespace {

std::string quoted(const std::string &s) { return "'" + s + "'"; }

/* Fails with DC_ERROR_IO unless path names a readable regular file. */
void check_readable(const std::string &label, const std::string &path)
{
    struct stat st;
    if (stat(path.c_str(), &st) != 0)
        throw Error(DC_ERROR_IO, label + ": cannot open file " + quoted(path) + ": " +
                                     std::strerror(errno));
    if (!S_ISREG(st.st_mode))
        throw Error(DC_ERROR_IO, label + ": " + quoted(path) + " is not a regular file");
    std::ifstream probe(path, std::ios::binary);
    if (!probe)
        throw Error(DC_ERROR_IO, label + ": cannot read file " + quoted(path) + ": " +
                                     std::strerror(errno));
}

/* "density (float), vel (vec3s)": what a file offers, for messages. */
std::string list_grids(const VdbFile &file)
{
    std::vector<std::string> names;
    for (const VdbFile::Grid &g : file.grids()) names.push_back(g.name + " (" + g.value_type + ")");
    std::sort(names.begin(), names.end());
    std::ostringstream out;
    for (size_t i = 0; i < names.size(); ++i) out << (i ? ", " : "") << names[i];
    return names.empty() ? std::string("none") : out.str();
}

/* Max over every value a sampler can read (active or not, and the
 * background), so that interpolation never exceeds it. */
float max_value(const FloatGrid &grid)
{
    float m = grid.background();
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) m = std::max(m, *it);
    return std::max(m, 0.0f);
}

/* Bricks of the majorant: one leaf node (8^3 voxels) each. */
const int BRICK_LOG2 = 3;

/* The max value of every brick of grid (voxels and tiles, active or not;
 * negative as 0). Tiles are aligned to whole bricks, so they fill whole
 * coarse boxes. */
FloatGrid::Ptr brick_maxima(const FloatGrid &grid)
{
    FloatGrid::Ptr coarse = FloatGrid::create(std::max(grid.background(), 0.0f));
    auto acc = coarse->getAccessor();
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        const float v = std::max(*it, 0.0f);
        if (it.isVoxelValue()) {
            const openvdb::Coord c = it.getCoord() >> BRICK_LOG2;
            if (!acc.isValueOn(c) || acc.getValue(c) < v) acc.setValue(c, v);
        } else {
            /* Tiles at or below the background cannot raise a brick's
             * bound; they are most of a sparse tree's values. */
            if (v <= coarse->background()) continue;
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            coarse->tree().fill(openvdb::CoordBBox(box.min() >> BRICK_LOG2,
                                                   box.max() >> BRICK_LOG2),
                                v, true);
        }
    }
    return coarse;
}

/* Per brick, the max over the voxels within pad voxels of it (voxel
 * indices 8k - pad .. 8k + 7 + pad on each axis; pad 1: what a trilinear
 * sample in the brick reads, 2 and 4: what it reads at levels of detail 1
 * and 2), positive values only, as a coarse grid of brick_maxima's layout.
 * A voxel within pad of a brick's face also counts for the brick beyond
 * that face; a tile counts for the bricks it covers grown by pad voxels.
 * Tighter than the max over the 26 neighbouring bricks: a brick beside the
 * data is empty unless the data comes within pad of its face (on the WDAS
 * cloud at pad 1, 0.72 instead of 1.27 million voxels are occupied). Tiles
 * are filled lowest first, since a fill overwrites; voxels are then merged
 * by max. */
FloatGrid::Ptr voxel_reach(const FloatGrid &grid, int pad)
{
    FloatGrid::Ptr out = FloatGrid::create(0.0f);
    std::vector<std::pair<float, openvdb::CoordBBox>> tiles;
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        if (it.isVoxelValue() || !(*it > 0.0f)) continue;
        openvdb::CoordBBox box;
        it.getBoundingBox(box);
        tiles.emplace_back(*it, openvdb::CoordBBox(box.min().offsetBy(-pad) >> BRICK_LOG2,
                                                   box.max().offsetBy(pad) >> BRICK_LOG2));
    }
    std::sort(tiles.begin(), tiles.end(),
              [](const std::pair<float, openvdb::CoordBBox> &a,
                 const std::pair<float, openvdb::CoordBBox> &b) { return a.first < b.first; });
    for (const auto &t : tiles) out->tree().fill(t.second, t.first, true);
    auto acc = out->getAccessor();
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) {
        if (!it.isVoxelValue() || !(*it > 0.0f)) continue;
        const float v = *it;
        const openvdb::Coord c = it.getCoord();
        /* per axis: the bricks whose grown box holds the voxel */
        const openvdb::Coord lo = c.offsetBy(-pad) >> BRICK_LOG2, hi = c.offsetBy(pad) >> BRICK_LOG2;
        for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y)
                for (int x = lo[0]; x <= hi[0]; ++x) {
                    const openvdb::Coord n(x, y, z);
                    if (!acc.isValueOn(n) || acc.getValue(n) < v) acc.setValue(n, v);
                }
    }
    return out;
}

/* Level of detail l of grid (l >= 1): the mean over each block of s = 2^l
 * voxels per axis, as a grid whose voxel c holds the mean of voxels
 * s c .. s c + s - 1 (every value a sampler reads, active or not: a leaf's
 * voxels, a tile's value, the background). Leaves and tiles are aligned to
 * 8 voxels, so every block lies in one of them (or in the background). */
FloatGrid::Ptr mean_level(const FloatGrid &grid, int l)
{
    const int s = 1 << l, per = 8 >> l;
    const uint32_t bg = float_bits(grid.background());
    FloatGrid::Ptr out = FloatGrid::create(grid.background());
    auto tiles = grid.tree().cbeginValueAll();
    tiles.setMaxDepth(FloatGrid::TreeType::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tiles; ++tiles) {
        if (float_bits(*tiles) == bg) continue;
        openvdb::CoordBBox box;
        tiles.getBoundingBox(box);
        out->tree().fill(openvdb::CoordBBox(box.min() >> l, box.max() >> l), *tiles, tiles.isValueOn());
    }
    auto acc = out->getAccessor();
    const double n = double(s) * s * s;
    for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
        const float *v = leaf->buffer().data();
        const openvdb::Coord o = leaf->origin() >> l;
        for (int x = 0; x < per; ++x)
            for (int y = 0; y < per; ++y)
                for (int z = 0; z < per; ++z) {
                    double sum = 0.0;
                    bool on = false;
                    for (int i = 0; i < s; ++i)
                        for (int j = 0; j < s; ++j)
                            for (int k = 0; k < s; ++k) {
                                const int at = ((x * s + i) << 6) | ((y * s + j) << 3) | (z * s + k);
                                sum += v[at];
                                on = on || leaf->isValueOn(openvdb::Index(at));
                            }
                    const openvdb::Coord c = o.offsetBy(x, y, z);
                    if (on) acc.setValue(c, float(sum / n));
                    else acc.setValueOff(c, float(sum / n));
                }
    }
    return out;
}

/* The max over each brick and its neighbours within radius bricks (1: the
 * 26 around it), as a coarse grid of the same layout: the bound of what a
 * trilinear sample inside the brick can read, found with one lookup. Only positive maxima count (spans need a
 * background of 0, and the inactive tiles of 0 around the data would
 * otherwise be grown into leaves). Tiles (boxes of bricks) are grown by one
 * brick and filled lowest first, since a fill overwrites; single bricks are
 * then merged by max. */
FloatGrid::Ptr dilated(const FloatGrid &coarse, int radius)
{
    FloatGrid::Ptr out = FloatGrid::create(coarse.background());
    std::vector<std::pair<float, openvdb::CoordBBox>> tiles;
    for (auto it = coarse.tree().cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue() || !(*it > 0.0f)) continue;
        openvdb::CoordBBox box;
        it.getBoundingBox(box);
        tiles.emplace_back(*it, openvdb::CoordBBox(box.min().offsetBy(-radius), box.max().offsetBy(radius)));
    }
    std::sort(tiles.begin(), tiles.end(),
              [](const std::pair<float, openvdb::CoordBBox> &a,
                 const std::pair<float, openvdb::CoordBBox> &b) { return a.first < b.first; });
    for (const auto &t : tiles) out->tree().fill(t.second, t.first, true);
    auto acc = out->getAccessor();
    for (auto it = coarse.tree().cbeginValueOn(); it; ++it) {
        if (!it.isVoxelValue() || !(*it > 0.0f)) continue;
        const float v = *it;
        const openvdb::Coord c = it.getCoord();
        for (int dz = -radius; dz <= radius; ++dz)
            for (int dy = -radius; dy <= radius; ++dy)
                for (int dx = -radius; dx <= radius; ++dx) {
                    const openvdb::Coord n = c.offsetBy(dx, dy, dz);
                    if (!acc.isValueOn(n) || acc.getValue(n) < v) acc.setValue(n, v);
                }
    }
    return out;
}

/* Max over the bricks the index-space segment a -> b passes through and
 * their 26 neighbours (a sample reads up to one voxel beyond its own
 * brick), by a 3D DDA over the bricks (Amanatides & Woo 1987). Returns
 * fallback when the walk would be very long. */
float max_along(const FloatGrid &coarse, const Vec3d &a, const Vec3d &b, float fallback)
{
    /* brick k holds voxel centres 8k .. 8k+7, i.e. index space [8k - 0.5, 8k + 7.5) */
    const double size = double(1 << BRICK_LOG2);
    const Vec3d u0 = (a + Vec3d(0.5)) / size, u1 = (b + Vec3d(0.5)) / size;
    int cell[3], last[3], step[3];
    double t_max[3], t_delta[3];
    const Vec3d d = u1 - u0;
    long walk = 1;
    for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(u0[k]) || !std::isfinite(u1[k]) || std::fabs(u0[k]) > 1e8 ||
            std::fabs(u1[k]) > 1e8)
            return fallback;
        cell[k] = (int)std::floor(u0[k]);
        last[k] = (int)std::floor(u1[k]);
        walk += std::abs(last[k] - cell[k]);
        step[k] = d[k] > 0 ? 1 : -1;
        const double boundary = d[k] > 0 ? cell[k] + 1.0 : (double)cell[k];
        t_delta[k] = d[k] != 0 ? std::fabs(1.0 / d[k]) : INFINITY;
        t_max[k] = d[k] != 0 ? (boundary - u0[k]) / d[k] : INFINITY;
    }
    if (walk > 4096) return fallback;
    auto acc = coarse.getConstUnsafeAccessor();
    float m = 0.0f;
    for (long n = 0; n < walk; ++n) {
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    m = std::max(m, acc.getValue(openvdb::Coord(cell[0] + dx, cell[1] + dy,
                                                                cell[2] + dz)));
        if (cell[0] == last[0] && cell[1] == last[1] && cell[2] == last[2]) break;
        const int k = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2)
                                          : (t_max[1] < t_max[2] ? 1 : 2);
        cell[k] += step[k];
        t_max[k] += t_delta[k];
    }
    return m;
}

/* The velocity grid called name (a vec3s or vec3d grid, converted once to
 * float), checked as read_grid() checks the scalar ones. */
openvdb::Vec3SGrid::Ptr read_velocity_grid(const VdbFile &file, const std::string &label,
                                           const std::string &path, const std::string &name)
{
    const VdbFile::Grid *g = file.find(name);
    if (!g)
        throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": velocity_grid " + quoted(name) + " is not in " +
                                                   quoted(path) + "; its grids are: " + list_grids(file));
    const std::string where = "grid " + quoted(name) + " of " + quoted(path);
    const std::string &type = g->value_type;
    if (type != "vec3s" && type != "vec3d")
        throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": " + where + " holds " + type +
                                                   " values, but velocity_grid needs a vector grid (vec3s "
                                                   "or vec3d)");
    openvdb::GridBase::Ptr base = file.read(*g); /* throws Error naming the file and grid */
    openvdb::Vec3SGrid::Ptr grid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
    if (!grid) {
        openvdb::Vec3DGrid::Ptr dgrid = openvdb::gridPtrCast<openvdb::Vec3DGrid>(base);
        if (!dgrid)
            throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": " + where + " of type " + type +
                                                       " could not be read as a vector grid");
        grid = openvdb::Vec3SGrid::create(std::make_shared<openvdb::Vec3STree>(dgrid->tree()));
        grid->setTransform(dgrid->transform().copy());
        grid->setName(name);
    }
    if (!grid->transform().isLinear())
        throw Error(DC_ERROR_UNSUPPORTED,
                    label + ": " + where + " has a non-linear (frustum) transform, which this "
                                           "shader does not support");
    return grid;
}

/* The largest speed in the velocity grid: every value a sampler can read. */
double max_speed(const openvdb::Vec3SGrid &grid)
{
    double m = grid.background().length();
    for (auto it = grid.tree().cbeginValueAll(); it; ++it) m = std::max(m, (double)it->length());
    return m;
}

/* An upper bound of how many index units one object unit can span under
 * grid's map: the Frobenius norm of its inverse linear part. */
double index_stretch(const openvdb::math::Mat4d &to_index)
{
    double f = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) f += to_index(r, c) * to_index(r, c);
    return std::sqrt(f);
}

/* The box around grid's active voxels in world space: the 8 corners of the
 * index box padded by pad voxels, through the transform. */
void world_bounds(const FloatGrid &grid, double pad, float lower[3], float upper[3])
{
    const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    const Vec3d lo = box.min().asVec3d() - Vec3d(pad), hi = box.max().asVec3d() + Vec3d(pad);
    for (int k = 0; k < 3; ++k) {
        lower[k] = INFINITY;
        upper[k] = -INFINITY;
    }
    for (int corner = 0; corner < 8; ++corner) {
        Vec3d ijk((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                  (corner & 4) ? hi.z() : lo.z());
        Vec3d w = grid.transform().indexToWorld(ijk);
        for (int k = 0; k < 3; ++k) {
            /* round outward so the float box still contains the double one */
            lower[k] = std::min(lower[k], std::nextafter((float)w[k], -INFINITY));
            upper[k] = std::max(upper[k], std::nextafter((float)w[k], INFINITY));
        }
    }
}

/* Read one scalar grid by name, as float, and check it is usable. */
FloatGrid::ConstPtr read_grid(const VdbFile &file, const std::string &label,
                              const std::string &path, const char *param,
                              const std::string &name)
{
    const VdbFile::Grid *g = file.find(name);
    if (!g)
        throw Error(DC_ERROR_INVALID_ARGUMENT,
                    label + ": " + param + " " + quoted(name) + " is not in " + quoted(path) +
                        "; its grids are: " + list_grids(file));

    const std::string where = "grid " + quoted(name) + " of " + quoted(path);
    const std::string &type = g->value_type;
    if (type != "float" && type != "double")
        throw Error(DC_ERROR_INVALID_ARGUMENT,
                    label + ": " + where + " holds " + type + " values, but " + param +
                        " needs a scalar grid (float or double)");
    openvdb::GridBase::Ptr base = file.read(*g); /* throws Error naming the file and grid */

    FloatGrid::Ptr grid = openvdb::gridPtrCast<FloatGrid>(base);
    if (!grid) {
        /* double: convert once, values rounded to float */
        openvdb::DoubleGrid::Ptr dgrid = openvdb::gridPtrCast<openvdb::DoubleGrid>(base);
        if (!dgrid)
            throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": " + where + " of type " + type +
                                                       " could not be read as a scalar grid");
        auto tree = std::make_shared<openvdb::FloatTree>(dgrid->tree());
        grid = FloatGrid::create(tree);
        grid->setTransform(dgrid->transform().copy());
        grid->setName(name);
    }
    /* Serial: OpenVDB's threaded count runs on TBB, which is not worth a
     * thread pool here (and is invisible to ThreadSanitizer). */
    if (openvdb::tools::countActiveVoxels(grid->tree(), /*threaded=*/false) == 0)
        throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": " + where + " has no active voxels");
    if (!grid->transform().isLinear())
        throw Error(DC_ERROR_UNSUPPORTED,
                    label + ": " + where + " has a non-linear (frustum) transform, which this "
                                           "shader does not support");
    /* A transform the file may have garbled: voxels of finite, non-zero
     * size whose box stays inside single precision. */
    const Vec3d voxel = grid->voxelSize();
    float lo[3], hi[3];
    world_bounds(*grid, 1.0, lo, hi);
    bool finite = std::isfinite(voxel[0]) && std::isfinite(voxel[1]) && std::isfinite(voxel[2]) &&
                  voxel[0] > 0.0 && voxel[1] > 0.0 && voxel[2] > 0.0;
    for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(lo[k]) && std::isfinite(hi[k]);
    if (!finite) {
        std::ostringstream msg;
        msg << label << ": " << where << " has a transform with voxels of size " << voxel
            << " whose box is not finite in single precision (the file may be corrupt)";
        throw Error(DC_ERROR_INVALID_ARGUMENT, msg.str());
    }
    return grid;
}

} // namespace

Volume::Volume(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Volume::~Volume() = default;

const std::string &Volume::label() const { return impl_->label; }

std::unique_ptr<Volume> Volume::open(const Settings &settings, const dc_host *host,
                                     const std::string &volume_name)
{
    auto impl = std::make_unique<Impl>();
    impl->settings = settings;
    impl->host = host;
    impl->label = "vdb: volume " + quoted(volume_name);
    const std::string &label = impl->label, &path = settings.filename;

    if (settings.density_grid.empty() && settings.emission_grid.empty())
        throw Error(DC_ERROR_INVALID_ARGUMENT,
                    label + ": density_grid and emission_grid are both empty: nothing to render");
    if (!settings.temperature_grid.empty() && settings.emission_grid.empty())
        throw Error(DC_ERROR_INVALID_ARGUMENT,
                    label + ": temperature_grid " + quoted(settings.temperature_grid) +
                        " only colours emission, but emission_grid is empty");
    check_readable(label, path);

    /* Every length and offset checked against the file, every grid read in
     * full now (no lazy I/O in eval) from its own bytes only. */
    VdbFile file(label, path);

    /* Each grid is read once even when several parameters name it. */
    std::map<std::string, FloatGrid::ConstPtr> loaded;
    auto use = [&](SampledGrid &slot, const char *param, const std::string &name) {
        if (name.empty()) return;
        auto it = loaded.find(name);
        slot.grid = it != loaded.end() ? it->second : read_grid(file, label, path, param, name);
        slot.name = name;
        slot.map = slot.grid->transform().baseMap();
        try {
            slot.to_index = slot.map->getAffineMap()->getMat4().inverse();
        } catch (const openvdb::Exception &) {
            throw Error(DC_ERROR_INVALID_ARGUMENT,
                        label + ": grid " + quoted(name) + " of " + quoted(path) + " has a singular transform");
        }
        loaded[name] = slot.grid;
        if (slot.grid->background() != 0.0f && host && host->log) {
            std::ostringstream msg;
            msg << label << ": grid " << quoted(name) << " of " << quoted(path)
                << " has background " << slot.grid->background()
                << "; it is treated as 0 outside the active voxels' bounds";
            host->log(host, DC_LOG_WARNING, msg.str().c_str());
        }
    };
    use(impl->density, "density_grid", settings.density_grid);
    use(impl->emission, "emission_grid", settings.emission_grid);
    use(impl->temperature, "temperature_grid", settings.temperature_grid);
    if (!settings.velocity_grid.empty()) {
        if (!(settings.shutter_open <= settings.shutter_close))
            throw Error(DC_ERROR_INVALID_ARGUMENT,
                        label + ": shutter_open " + std::to_string(settings.shutter_open) +
                            " is after shutter_close " + std::to_string(settings.shutter_close));
        openvdb::Vec3SGrid::Ptr v = read_velocity_grid(file, label, path, settings.velocity_grid);
        try {
            impl->velocity_to_index = v->transform().baseMap()->getAffineMap()->getMat4().inverse();
        } catch (const openvdb::Exception &) {
            throw Error(DC_ERROR_INVALID_ARGUMENT, label + ": grid " + quoted(settings.velocity_grid) + " of " +
                                                       quoted(path) + " has a singular transform");
        }
        const double dt = std::max(std::fabs((double)settings.shutter_open - settings.velocity_time),
                                   std::fabs((double)settings.shutter_close - settings.velocity_time));
        impl->motion_reach = max_speed(*v) * std::fabs((double)settings.velocity_scale) * dt;
        impl->velocity = v;
    }

    impl->levels = uint32_t(std::max(0, std::min(int(Impl::MAX_LEVELS), settings.levels)));
    /* Trilinear weights reach one voxel beyond a centre, nearest half one;
     * at level l, with s = 2^l, a coarse voxel holding data is read up to
     * (3 s - 1) / 2 and s - 1/2 voxels away. */
    const double top = double(1u << impl->levels);
    const double pad = settings.interpolation == Interpolation::Trilinear ? (3.0 * top - 1.0) / 2.0 : top - 0.5;
    for (int k = 0; k < 3; ++k) {
        impl->lower[k] = INFINITY;
        impl->upper[k] = -INFINITY;
    }
    for (const SampledGrid *s : {&impl->density, &impl->emission}) {
        if (!s->grid) continue;
        float lo[3], hi[3];
        world_bounds(*s->grid, pad, lo, hi);
        for (int k = 0; k < 3; ++k) {
            impl->lower[k] = std::min(impl->lower[k], lo[k]);
            impl->upper[k] = std::max(impl->upper[k], hi[k]);
        }
    }
    if (impl->velocity) { /* what moves within the shutter stays inside */
        const float grow = std::nextafter((float)impl->motion_reach, INFINITY);
        for (int k = 0; k < 3; ++k) {
            impl->lower[k] -= grow;
            impl->upper[k] += grow;
            if (!std::isfinite(impl->lower[k]) || !std::isfinite(impl->upper[k]))
                throw Error(DC_ERROR_INVALID_ARGUMENT,
                            label + ": velocity_grid " + quoted(settings.velocity_grid) +
                                " moves the volume out of float range within the shutter (max speed " +
                                std::to_string(max_speed(*impl->velocity)) + ")");
        }
    }
    if (impl->density.grid) {
        impl->max_sigma_t = max_value(*impl->density.grid) * settings.density_scale;
        impl->brick_max = brick_maxima(*impl->density.grid);
        /* Spans need every grid that makes the closure non-zero in the
         * density grid's index space, and backgrounds of 0. */
        const bool aligned = !impl->emission.grid ||
                             impl->emission.grid->transform() == impl->density.grid->transform();
        /* A sample reads one voxel past its brick; with velocity blur, a
         * lookup point lies up to `moved` bricks away, so the reach grows
         * by as many whole bricks. */
        const double moved = impl->motion_reach * index_stretch(impl->density.to_index) / (1 << BRICK_LOG2);
        const int radius = moved < 8.0 ? (int)std::ceil(moved) : -1;
        const auto reach_of = [radius](const FloatGrid &grid, uint32_t l) {
            /* level l reads up to 2^l voxels past the brick */
            FloatGrid::Ptr r = voxel_reach(grid, 1 << l);
            return radius > 0 ? dilated(*r, radius) : r;
        };
        if (aligned && radius >= 0 && !(impl->density.grid->background() > 0.0f) &&
            !(impl->emission.grid && impl->emission.grid->background() > 0.0f)) {
            for (uint32_t l = 0; l <= impl->levels; ++l) {
                Impl::Reach &r = impl->reach[l];
                r.reach = reach_of(*impl->density.grid, l);
                if (impl->emission.grid) r.emission_reach = reach_of(*impl->emission.grid, l);
                r.dense = r.reach_array.build(*r.reach) &&
                          (!r.emission_reach || r.emission_reach_array.build(*r.emission_reach));
            }
        }
    }
    /* The levels of detail: every sampled grid's means over 2^l voxels,
     * read through the finest grid's map scaled by 2^-l (coarse voxel c
     * centred on fine index 2^l c + (2^l - 1) / 2). */
    for (uint32_t l = 1; l <= impl->levels; ++l) {
        const double sl = double(1u << l);
        openvdb::math::Mat4d to_coarse = openvdb::math::Mat4d::identity();
        for (int k = 0; k < 3; ++k) {
            to_coarse(k, k) = 1.0 / sl;
            to_coarse(3, k) = -(sl - 1.0) / (2.0 * sl);
        }
        for (int k = 0; k < 3; ++k) {
            const SampledGrid &fine = impl->grid_at(k, 0);
            SampledGrid &g = impl->level[l - 1][k];
            if (!fine.grid) continue;
            /* a grid named by two parameters is filtered once */
            int same = -1;
            for (int j = 0; j < k; ++j)
                if (impl->grid_at(j, 0).grid == fine.grid) same = j;
            g.grid = same >= 0 ? impl->level[l - 1][same].grid : FloatGrid::ConstPtr(mean_level(*fine.grid, int(l)));
            g.name = fine.name + " (level " + std::to_string(l) + ")";
            g.map = fine.map;
            g.to_index = fine.to_index * to_coarse;
        }
    }
    /* The brick pools, within the memory the settings allow, the density
     * grid's first: a grid whose pool does not fit is read through its tree. */
    uint64_t budget = uint64_t(std::max(0.0, (double)settings.brick_pool_mb) * 1048576.0);
    std::vector<SampledGrid *> pooled = {&impl->density, &impl->emission, &impl->temperature};
    for (uint32_t l = 1; l <= impl->levels; ++l)
        for (int k = 0; k < 3; ++k) pooled.push_back(&impl->level[l - 1][k]);
    for (size_t i = 0; i < pooled.size(); ++i) {
        SampledGrid *g = pooled[i];
        if (!g->grid || budget == 0) continue;
        std::ostringstream msg;
        msg << label << ": grid '" << g->name << "'";
        if (g->pool.build(*g->grid, budget)) {
            budget -= std::min(budget, g->pool.bytes());
            msg << ": brick pool of " << g->pool.blocks() << " blocks, " << g->pool.bytes() / 1048576.0
                << " MB (the tree holds " << openvdb::tools::memUsage(g->grid->tree(), /*threaded=*/false) / 1048576.0
                << " MB)";
            if (host && host->log) host->log(host, DC_LOG_DEBUG, msg.str().c_str());
            /* A level's tree is read only where its pool is missing (the
             * finest grids' are the spans' and majorants' too). */
            if (i >= 3) g->grid = FloatGrid::create(g->grid->background());
        } else {
            msg << " is read through its tree: its brick pool does not fit in the " << budget / 1048576.0
                << " MB of brick_pool_mb left";
            if (host && host->log) host->log(host, DC_LOG_INFO, msg.str().c_str());
        }
    }
    if (impl->temperature.grid) vdb_blackbody_table_init(&impl->blackbody);
    const Settings &s = impl->settings;
    const bool glows = impl->emission.grid && s.emission_scale > 0.0f &&
                       (impl->temperature.grid || s.emission_color[0] > 0.0f || s.emission_color[1] > 0.0f ||
                        s.emission_color[2] > 0.0f);
    impl->empty = !(impl->density.grid && s.density_scale > 0.0f) && !glows;
    return std::unique_ptr<Volume>(new Volume(std::move(impl)));
}

void Volume::bounds(float lower[3], float upper[3]) const
{
    std::copy(impl_->lower, impl_->lower + 3, lower);
    std::copy(impl_->upper, impl_->upper + 3, upper);
}

uint32_t Volume::samples(const float org[3], const float dir[3], float t0, float t1, uint32_t lod) const
{
    (void)org;
    const double len = (double)t1 - (double)t0;
    const Vec3d span(dir[0] * len, dir[1] * len, dir[2] * len);
    double voxels = 0.0;
    for (const SampledGrid *s : {&impl_->density, &impl_->emission, &impl_->temperature}) {
        if (!s->grid) continue;
        /* the interval's extent in index units: voxels crossed, any transform */
        voxels = std::max(voxels, s->map->applyInverseJacobian(span).length());
    }
    /* a level's voxels are 2^l of the finest grid's */
    const uint32_t l = impl_->level_of(lod);
    if (l > 0) voxels /= double(1u << l);
    /* the tolerance keeps float noise from adding a step to an exact count */
    const double n = std::ceil(voxels * impl_->settings.step_scale - 1e-4);
    if (!(n >= 1.0)) return 1; /* also NaN */
    return n > 16777216.0 ? 16777216u : (uint32_t)n;
}

float Volume::majorant(const float org[3], const float dir[3], float t0, float t1) const
{
    if (!impl_->density.grid) return 0.0f;
    if (impl_->velocity) return impl_->max_sigma_t; /* the bricks read move with time */
    const openvdb::math::Transform &xf = impl_->density.grid->transform();
    const Vec3d o(org[0], org[1], org[2]), d(dir[0], dir[1], dir[2]);
    const Vec3d a = xf.worldToIndex(o + d * (double)t0), b = xf.worldToIndex(o + d * (double)t1);
    const float m = max_along(*impl_->brick_max, a, b, -1.0f);
    if (m < 0.0f) return impl_->max_sigma_t; /* too long a walk: the global bound */
    /* the same rounding as eval's d * density_scale, never above the global bound */
    return std::min(m * impl_->settings.density_scale, impl_->max_sigma_t);
}

namespace {

/* Brick values read through a tree accessor (boxes too large for a
 * BrickArray). */
class TreeBricks {
public:
    explicit TreeBricks(const FloatGrid &coarse) : acc_(coarse.getConstUnsafeAccessor()) {}
    float at(const openvdb::Coord &c) { return acc_.getValue(c); }

private:
    FloatGrid::ConstUnsafeAccessor acc_;
};

/* An array's reads, in the walk's interface. */
class ArrayBricks {
public:
    explicit ArrayBricks(const BrickArray &a) : array_(a) {}
    float at(const openvdb::Coord &c) const { return array_.at(c); }

private:
    const BrickArray &array_;
};

/* The DDA of max_along over the bricks from a to b (index space), s in
 * [0, 1] along the way mapped to [t0, t1]: runs of bricks where reach (or
 * emission, if given) is above 0 become spans, their majorant the max of
 * reach over the run times scale; at most capacity (the last grows to hold
 * the rest). Sample counts are left to the caller. Returns how many, or -1
 * for a walk too long or out of range. */
template <class Bricks>
int walk_spans(Bricks &reach, Bricks *emission, const Vec3d &a, const Vec3d &b, float t0, float t1, double scale,
               dc_span *out, uint32_t capacity)
{
    const double size = double(1 << BRICK_LOG2);
    const Vec3d u0 = (a + Vec3d(0.5)) / size, u1 = (b + Vec3d(0.5)) / size, du = u1 - u0;
    int cell[3], last[3], step[3];
    double s_next[3], s_delta[3];
    long walk = 1;
    for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(u0[k]) || !std::isfinite(u1[k]) || std::fabs(u0[k]) > 1e8 || std::fabs(u1[k]) > 1e8)
            return -1;
        cell[k] = (int)std::floor(u0[k]);
        last[k] = (int)std::floor(u1[k]);
        walk += std::abs(last[k] - cell[k]);
        step[k] = du[k] > 0 ? 1 : -1;
        const double boundary = du[k] > 0 ? cell[k] + 1.0 : (double)cell[k];
        s_delta[k] = du[k] != 0 ? std::fabs(1.0 / du[k]) : INFINITY;
        s_next[k] = du[k] != 0 ? (boundary - u0[k]) / du[k] : INFINITY;
    }
    if (walk > 65536) return -1;
    const double len = (double)t1 - (double)t0;
    uint32_t n = 0;
    double s = 0.0;
    bool open = false;
    for (long i = 0; i < walk; ++i) {
        const openvdb::Coord c(cell[0], cell[1], cell[2]);
        const float m = reach.at(c);
        const bool occupied = m > 0.0f || (emission && emission->at(c) > 0.0f);
        const int k = s_next[0] < s_next[1] ? (s_next[0] < s_next[2] ? 0 : 2) : (s_next[1] < s_next[2] ? 1 : 2);
        const bool end = (cell[0] == last[0] && cell[1] == last[1] && cell[2] == last[2]) || i + 1 == walk;
        const double s_out = end ? 1.0 : std::min(s_next[k], 1.0);
        if (occupied) {
            if (!open) { /* a new span, or the last one grown when there is no room */
                if (n == capacity) {
                    --n;
                } else {
                    out[n].t0 = (float)(t0 + s * len);
                    out[n].majorant = 0.0f;
                }
                open = true;
            }
            out[n].t1 = (float)(t0 + s_out * len);
            out[n].majorant = std::max(out[n].majorant, (float)(m * scale));
        } else if (open) {
            ++n;
            open = false;
        }
        if (end) break;
        s = s_out;
        cell[k] += step[k];
        s_next[k] += s_delta[k];
    }
    if (open) ++n;
    return (int)n;
}

} // namespace

int Volume::spans(const float org[3], const float dir[3], float t0, float t1, dc_span *out,
                  uint32_t capacity, uint32_t lod) const
{
    if (impl_->empty) return 0; /* a volume scaled to nothing costs nothing */
    const Impl::Reach &r = impl_->reach[impl_->level_of(lod)];
    if (!r.reach || capacity < 2) return -1;
    const openvdb::math::Transform &xf = impl_->density.grid->transform();
    const Vec3d o(org[0], org[1], org[2]), d(dir[0], dir[1], dir[2]);
    const Vec3d a = xf.worldToIndex(o + d * (double)t0), b = xf.worldToIndex(o + d * (double)t1);
    const double scale = impl_->settings.density_scale;
    int n;
    if (r.dense) {
        ArrayBricks reach(r.reach_array), emission(r.emission_reach_array);
        n = walk_spans(reach, r.emission_reach ? &emission : nullptr, a, b, t0, t1, scale, out, capacity);
    } else {
        /* on the stack, as the arrays: no allocation per ray */
        TreeBricks reach(*r.reach), emission(r.emission_reach ? *r.emission_reach : *r.reach);
        n = walk_spans(reach, r.emission_reach ? &emission : nullptr, a, b, t0, t1, scale, out, capacity);
    }
    for (int k = 0; k < n; ++k) {
        if (k == 0) out[k].t0 = std::max(out[k].t0, t0);
        out[k].t1 = std::min(out[k].t1, t1);
        out[k].samples = samples(org, dir, out[k].t0, out[k].t1, lod);
        /* rounding of eval's d * density_scale, never above the global bound */
        out[k].majorant = std::min(out[k].majorant * (1.0f + 1e-5f), impl_->max_sigma_t);
    }
    return n;
}

/* The same through the tree, for a grid without a pool: a leaf-caching
 * reader, made per batch. */
template <bool Nearest> class TreeSampler {
public:
    explicit TreeSampler(const SampledGrid &g) : reader_(*g.grid), to_index_(g.to_index) {}
    float operator()(float x, float y, float z)
    {
        const Vec3d ijk = to_index_.transform(Vec3d(x, y, z));
        return Nearest ? reader_.nearest(ijk) : reader_.trilinear(ijk);
    }

private:
    StencilReader reader_;
    const openvdb::math::Mat4d &to_index_;
};

/* The values of g at the n points (n <= EVAL_CHUNK) into out. */
const uint32_t EVAL_CHUNK = 64;
template <bool Nearest>
void sample_grid(const SampledGrid &g, uint32_t n, const float *px, const float *py, const float *pz, float *out)
{
    if (g.pool.built()) {
        g.pool.read<Nearest>(g.to_index.asPointer(), n, px, py, pz, out);
    } else {
        TreeSampler<Nearest> sample(g);
        for (uint32_t i = 0; i < n; ++i) out[i] = sample(px[i], py[i], pz[i]);
    }
}

template <bool Nearest>
void Volume::Impl::eval_points(const dc_eval_args &args, uint32_t l, uint32_t first, uint32_t count,
                               const float *px, const float *py, const float *pz) const
{
    const Settings &s = settings;
    const SampledGrid &dg = grid_at(0, l), &eg = grid_at(1, l), &tg = grid_at(2, l);
    float v[EVAL_CHUNK];
    for (uint32_t at = 0; at < count; at += EVAL_CHUNK) {
        const uint32_t n = std::min(EVAL_CHUNK, count - at), o = first + at;
        if (dg.grid) {
            sample_grid<Nearest>(dg, n, px + at, py + at, pz + at, v);
            for (uint32_t i = 0; i < n; ++i) v[i] = v[i] > 0.0f ? v[i] * s.density_scale : 0.0f; /* NaN reads as 0 */
            for (int c = 0; c < 3; ++c) {
                float *ss = args.out.sigma_s[c] + o, *sa = args.out.sigma_a[c] + o;
                const float a = s.albedo[c], b = 1.0f - s.albedo[c];
                for (uint32_t i = 0; i < n; ++i) {
                    ss[i] = a * v[i];
                    sa[i] = b * v[i];
                }
            }
        }
        for (uint32_t i = 0; i < n; ++i) args.out.g[o + i] = s.g;
        if (!eg.grid) continue;

        sample_grid<Nearest>(eg, n, px + at, py + at, pz + at, v);
        for (uint32_t i = 0; i < n; ++i) v[i] = v[i] > 0.0f ? v[i] * s.emission_scale : 0.0f;
        for (int c = 0; c < 3; ++c) {
            float *le = args.out.emission[c] + o;
            const float e = s.emission_color[c];
            for (uint32_t i = 0; i < n; ++i) le[i] = v[i] * e;
        }
        if (!tg.grid) continue;

        sample_grid<Nearest>(tg, n, px + at, py + at, pz + at, v);
        for (uint32_t i = 0; i < n; ++i) {
            float *rgb_out[3] = {&args.out.emission[0][o + i], &args.out.emission[1][o + i],
                                 &args.out.emission[2][o + i]};
            if (*rgb_out[0] == 0.0f && *rgb_out[1] == 0.0f && *rgb_out[2] == 0.0f) continue;
            const float kelvin = s.temperature_offset + s.temperature_scale * v[i];
            float rgb[3];
            vdb_blackbody_table_rgb(&blackbody, kelvin, rgb);
            for (int c = 0; c < 3; ++c) *rgb_out[c] *= rgb[c];
        }
    }
}

template <bool Nearest> void Volume::Impl::eval_with(const dc_eval_args &args, uint32_t l) const
{
    if (!velocity) {
        eval_points<Nearest>(args, l, 0, args.count, args.px, args.py, args.pz);
        return;
    }
    /* Velocity blur: every grid is read at the point moved back along the
     * velocity there, p - scale * (t - t_ref) * v(p), in chunks on the stack. */
    float t = args.time;
    if (!(t >= settings.shutter_open)) t = settings.shutter_open; /* also NaN */
    if (t > settings.shutter_close) t = settings.shutter_close;
    const double back = (double)settings.velocity_scale * ((double)t - settings.velocity_time);
    auto vacc = velocity->getConstUnsafeAccessor();
    const uint32_t CHUNK = 64;
    float x[CHUNK], y[CHUNK], z[CHUNK];
    for (uint32_t first = 0; first < args.count; first += CHUNK) {
        const uint32_t n = std::min(CHUNK, args.count - first);
        for (uint32_t i = 0; i < n; ++i) {
            const Vec3d p(args.px[first + i], args.py[first + i], args.pz[first + i]);
            const Vec3d ijk = velocity_to_index.transform(p);
            const openvdb::Vec3s v = Nearest ? openvdb::tools::PointSampler::sample(vacc, ijk)
                                             : openvdb::tools::BoxSampler::sample(vacc, ijk);
            x[i] = (float)(p[0] - back * v[0]);
            y[i] = (float)(p[1] - back * v[1]);
            z[i] = (float)(p[2] - back * v[2]);
        }
        eval_points<Nearest>(args, l, first, n, x, y, z);
    }
}

void Volume::eval(const dc_eval_args &args, uint32_t lod) const
{
    const uint32_t l = impl_->level_of(lod);
    if (impl_->settings.interpolation == Interpolation::Trilinear)
        impl_->eval_with<false>(args, l);
    else
        impl_->eval_with<true>(args, l);
}

uint32_t Volume::levels() const { return impl_->levels; }

} // namespace dcvdb
