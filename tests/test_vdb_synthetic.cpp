/*
 * test_vdb_synthetic.cpp - the vdb shader on grids this test writes itself
 * with OpenVDB, so every expected number is known in closed form: a linear
 * field (trilinear interpolation reproduces it exactly), rotated and
 * non-uniformly scaled transforms (bounds), voxel sizes (samples), maxima
 * (majorant), the closure model, black-body emission, and every error.
 *
 *   test_vdb_synthetic PLUGIN.so SCRATCH_DIR
 */
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <sys/stat.h> /* mkdir */

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h> /* the reference samplers */

#include "../plugins/vdb/vdb_blackbody.h"
#include "test_vdb_util.h"

/* cmocka last: its skip() macro would clash with OpenVDB's headers. */
#include <setjmp.h> /* cmocka needs these three first */
#include <stdarg.h>
#include <stddef.h>
extern "C" {
#include <cmocka.h>
}

namespace {

const char *plugin_path;
std::string scratch;
dc_context *ctx;
const dc_shader_desc *shader;

std::string path_of(const char *name) { return scratch + "/" + name; }

void write_grids(const std::string &path, const openvdb::GridPtrVec &grids)
{
    openvdb::io::File file(path);
    file.write(grids);
    file.close();
}

/* The linear field every "linear" grid holds, in world coordinates. */
/* Positive everywhere the tests look (the shader clamps negative density). */
double field(const openvdb::Vec3d &w) { return 40.0 + 0.75 * w.x() - 0.5 * w.y() + 0.25 * w.z(); }

/* An affine index-to-world transform with rotation and non-uniform scale:
 * world = R * diag(s) * ijk + T, R a rotation about the axis (1, 2, 3). */
struct Affine {
    double m[3][3], t[3];
    openvdb::Vec3d apply(const openvdb::Vec3d &p) const
    {
        openvdb::Vec3d w;
        for (int r = 0; r < 3; ++r) w[r] = m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + t[r];
        return w;
    }
};

Affine rotated_affine()
{
    const double axis[3] = {1 / std::sqrt(14.0), 2 / std::sqrt(14.0), 3 / std::sqrt(14.0)};
    const double a = 0.7, c = std::cos(a), s = std::sin(a), scale[3] = {0.5, 1.25, 2.0};
    const double x = axis[0], y = axis[1], z = axis[2];
    /* Rodrigues' rotation matrix */
    const double R[3][3] = {{c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s},
                            {y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s},
                            {z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)}};
    Affine A;
    for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) A.m[r][k] = R[r][k] * scale[k];
    A.t[0] = 1.5;
    A.t[1] = -2.0;
    A.t[2] = 0.25;
    return A;
}

/* The same affine as an OpenVDB transform (OpenVDB multiplies row vectors:
 * its matrix is the transpose of ours). */
openvdb::math::Transform::Ptr to_openvdb(const Affine &A)
{
    openvdb::math::Mat4d M = openvdb::math::Mat4d::identity();
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) M(k, r) = A.m[r][k];
        M(3, r) = A.t[r];
    }
    return openvdb::math::Transform::createLinearTransform(M);
}

/* A dense block of voxels [lo, hi] holding the linear field. */
openvdb::FloatGrid::Ptr linear_grid(openvdb::math::Transform::Ptr xf, const openvdb::Coord &lo,
                                    const openvdb::Coord &hi, const char *name)
{
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f);
    g->setTransform(xf);
    g->setName(name);
    auto acc = g->getAccessor();
    for (int i = lo.x(); i <= hi.x(); ++i)
        for (int j = lo.y(); j <= hi.y(); ++j)
            for (int k = lo.z(); k <= hi.z(); ++k)
                acc.setValue(openvdb::Coord(i, j, k),
                             (float)field(xf->indexToWorld(openvdb::Vec3d(i, j, k))));
    return g;
}

openvdb::FloatGrid::Ptr constant_block(double voxel, const openvdb::Coord &lo,
                                       const openvdb::Coord &hi, float value, const char *name)
{
    openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(voxel));
    g->setName(name);
    g->fill(openvdb::CoordBBox(lo, hi), value, true);
    g->tree().voxelizeActiveTiles();
    return g;
}

/* The velocity the uniform "vel" grids hold, world units per unit time. */
const openvdb::Vec3s UNIFORM_V(1.5f, -0.75f, 0.5f);

/* A vector grid of v everywhere: background v and a few active voxels. */
openvdb::Vec3SGrid::Ptr uniform_velocity(const openvdb::Vec3s &v, openvdb::math::Transform::Ptr xf)
{
    openvdb::Vec3SGrid::Ptr g = openvdb::Vec3SGrid::create(v);
    g->setName("vel");
    g->setTransform(xf);
    g->fill(openvdb::CoordBBox({0, 0, 0}, {3, 3, 3}), v, true);
    return g;
}

int setup(void **)
{
    openvdb::initialize();
    mkdir(scratch.c_str(), 0755);
    const openvdb::Coord lo(-4, -3, -2), hi(8, 9, 10);
    write_grids(path_of("linear.vdb"),
                {linear_grid(openvdb::math::Transform::createLinearTransform(0.5), lo, hi,
                             "density")});
    write_grids(path_of("linear_rotated.vdb"),
                {linear_grid(to_openvdb(rotated_affine()), lo, hi, "density")});

    /* Double precision, same field. */
    {
        auto xf = openvdb::math::Transform::createLinearTransform(0.5);
        openvdb::DoubleGrid::Ptr g = openvdb::DoubleGrid::create(0.0);
        g->setTransform(xf);
        g->setName("density");
        auto acc = g->getAccessor();
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k)
                    acc.setValue(openvdb::Coord(i, j, k),
                                 field(xf->indexToWorld(openvdb::Vec3d(i, j, k))));
        write_grids(path_of("double.vdb"), {g});
    }

    /* Voxel size 0.5 and 0.25 over the same world box [0, 8)^3. */
    write_grids(path_of("coarse.vdb"), {constant_block(0.5, {0, 0, 0}, {15, 15, 15}, 1.0f, "density")});
    write_grids(path_of("fine.vdb"), {constant_block(0.25, {0, 0, 0}, {31, 31, 31}, 1.0f, "density")});

    /* Non-uniform scale (1, 2, 4), no rotation. */
    {
        openvdb::FloatGrid::Ptr g = constant_block(1.0, {0, 0, 0}, {7, 7, 7}, 1.0f, "density");
        openvdb::math::Mat4d M = openvdb::math::Mat4d::identity();
        M(0, 0) = 1;
        M(1, 1) = 2;
        M(2, 2) = 4;
        g->setTransform(openvdb::math::Transform::createLinearTransform(M));
        write_grids(path_of("stretched.vdb"), {g});
    }

    /* A peak of 3.5 in a block of 1: the majorant. */
    {
        openvdb::FloatGrid::Ptr g = constant_block(1.0, {0, 0, 0}, {9, 9, 9}, 1.0f, "density");
        g->tree().setValue(openvdb::Coord(4, 5, 6), 3.5f);
        write_grids(path_of("peak.vdb"), {g});
    }

    /* Two blocks far apart (bricks of 8 voxels): 1 near the origin, 5 at 40..47. */
    {
        openvdb::FloatGrid::Ptr g = constant_block(1.0, {0, 0, 0}, {7, 7, 7}, 1.0f, "density");
        g->fill(openvdb::CoordBBox({40, 40, 40}, {47, 47, 47}), 5.0f, true);
        write_grids(path_of("two_blocks.vdb"), {g});
    }

    /* Sparse random voxels and a few tiles under the rotated, scaled transform. */
    {
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f);
        g->setTransform(to_openvdb(rotated_affine()));
        g->setName("density");
        uint32_t h = 99u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (h >> 8) * (1.0 / 16777216.0);
        };
        auto acc = g->getAccessor();
        for (int n = 0; n < 3000; ++n)
            acc.setValue(openvdb::Coord((int)(next() * 64) - 32, (int)(next() * 64) - 32,
                                        (int)(next() * 64) - 32),
                         (float)(4.0 * next() * next()));
        g->tree().addTile(1, openvdb::Coord(-64, 0, 0), 2.5f, true); /* a whole 8^3 brick */
        write_grids(path_of("sparse_random.vdb"), {g});
    }

    /* Mostly empty, for spans(): isolated voxels, a single-brick tile, a
     * 128^3 tile (a tile of the brick grid too) beside a denser brick-sized
     * tile, under the rotated transform; an emission grid in the same space
     * glowing where there is no density. */
    {
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.0f), e = openvdb::FloatGrid::create(0.0f);
        g->setTransform(to_openvdb(rotated_affine()));
        e->setTransform(to_openvdb(rotated_affine()));
        g->setName("density");
        e->setName("glow");
        uint32_t h = 5u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (h >> 8) * (1.0 / 16777216.0);
        };
        auto acc = g->getAccessor();
        for (int n = 0; n < 40; ++n)
            acc.setValue(openvdb::Coord((int)(next() * 256) - 128, (int)(next() * 256) - 128,
                                        (int)(next() * 256) - 128),
                         (float)(0.5 + 4.0 * next()));
        g->tree().addTile(1, openvdb::Coord(-64, 8, 16), 2.5f, true);
        g->tree().addTile(2, openvdb::Coord(128, 0, 0), 0.7f, true);
        g->tree().addTile(1, openvdb::Coord(256, 64, 64), 3.0f, true);
        e->fill(openvdb::CoordBBox({-100, 60, -20}, {-97, 63, -17}), 4.0f, true);
        write_grids(path_of("sparse_spans.vdb"), {g, e, uniform_velocity(UNIFORM_V, g->transform().copy())});

        /* One voxel of 1 at index (100, 3, 5), voxel size 1. */
        openvdb::FloatGrid::Ptr one = openvdb::FloatGrid::create(0.0f);
        one->setName("density");
        one->tree().setValue(openvdb::Coord(100, 3, 5), 1.0f);
        write_grids(path_of("one_voxel.vdb"), {one});
        /* And one on the +x face of its brick, at (103, 3, 5). */
        openvdb::FloatGrid::Ptr face = openvdb::FloatGrid::create(0.0f);
        face->setName("density");
        face->tree().setValue(openvdb::Coord(103, 3, 5), 1.0f);
        write_grids(path_of("face_voxel.vdb"), {face});
        /* The one voxel and another 2048 voxels away on every axis: a box of
         * 257^3 bricks, too many for the shader's brick array, so its spans
         * walk the tree. */
        openvdb::FloatGrid::Ptr far = openvdb::FloatGrid::create(0.0f);
        far->setName("density");
        far->tree().setValue(openvdb::Coord(100, 3, 5), 1.0f);
        far->tree().setValue(openvdb::Coord(2148, 2051, 2053), 1.0f);
        write_grids(path_of("far_voxels.vdb"), {far});
    }

    /* Motion: the linear block (voxel 0.5) with a uniform velocity, the
     * same block under the rotated transform with a swirl about the z axis. */
    {
        auto xf = openvdb::math::Transform::createLinearTransform(0.5);
        write_grids(path_of("moving.vdb"), {linear_grid(xf, lo, hi, "density"), uniform_velocity(UNIFORM_V, xf)});
        openvdb::Vec3SGrid::Ptr swirl = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        swirl->setName("vel");
        swirl->setTransform(xf);
        auto acc = swirl->getAccessor();
        for (int i = -8; i <= 12; ++i)
            for (int j = -8; j <= 12; ++j)
                for (int k = -8; k <= 12; ++k) {
                    const openvdb::Vec3d w = xf->indexToWorld(openvdb::Vec3d(i, j, k));
                    acc.setValue(openvdb::Coord(i, j, k), openvdb::Vec3s((float)(-0.8 * w.y()), (float)(0.8 * w.x()), 0.0f));
                }
        write_grids(path_of("swirl.vdb"), {linear_grid(xf, lo, hi, "density"), swirl});
    }

    /* Fire-like: a density, an emission and a temperature grid. */
    write_grids(path_of("fire.vdb"),
                {constant_block(1.0, {0, 0, 0}, {9, 9, 9}, 0.5f, "smoke"),
                 constant_block(1.0, {0, 0, 0}, {9, 9, 9}, 2.0f, "flames"),
                 constant_block(1.0, {-2, -2, -2}, {11, 11, 11}, 2.856f, "heat")});

    /* Grids of the wrong kind, and an empty one. */
    {
        openvdb::Vec3SGrid::Ptr vel = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        vel->setName("vel");
        vel->tree().setValue(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1, 2, 3));
        openvdb::Int32Grid::Ptr ids = openvdb::Int32Grid::create(0);
        ids->setName("ids");
        ids->tree().setValue(openvdb::Coord(1, 1, 1), 7);
        openvdb::FloatGrid::Ptr empty = openvdb::FloatGrid::create(0.0f);
        empty->setName("empty");
        write_grids(path_of("mixed.vdb"),
                    {constant_block(1.0, {0, 0, 0}, {3, 3, 3}, 1.0f, "smoke"), vel, ids, empty});
    }

    /* Not a VDB file; a truncated one. */
    {
        FILE *f = std::fopen(path_of("not_a_vdb.vdb").c_str(), "w");
        std::fputs("this is plain text, not an OpenVDB file\n", f);
        std::fclose(f);
        FILE *in = std::fopen(path_of("linear.vdb").c_str(), "rb");
        std::vector<char> bytes(1 << 20);
        size_t n = std::fread(bytes.data(), 1, bytes.size(), in);
        std::fclose(in);
        FILE *out = std::fopen(path_of("truncated.vdb").c_str(), "wb");
        std::fwrite(bytes.data(), 1, n * 2 / 3, out);
        std::fclose(out);
    }

    /* For the brick pool: a background of 0.25, scattered voxels, a tile
     * of another value and one of the background's, a negative tile, and
     * voxels on the faces of their bricks. */
    {
        openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create(0.25f);
        g->setTransform(openvdb::math::Transform::createLinearTransform(0.75));
        g->setName("density");
        uint32_t h = 9u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (h >> 8) * (1.0 / 16777216.0);
        };
        auto acc = g->getAccessor();
        for (int n = 0; n < 3000; ++n)
            acc.setValue(openvdb::Coord((int)(next() * 80) - 40, (int)(next() * 80) - 40, (int)(next() * 80) - 40),
                         (float)(3.0 * next() - 0.5));
        for (int n = 0; n < 64; ++n) /* on brick faces: x = 8k - 1 and 8k */
            acc.setValue(openvdb::Coord(8 * (n % 5) - (n & 1), (n * 7) % 40 - 20, (n * 13) % 40 - 20), 2.0f);
        g->tree().addTile(1, openvdb::Coord(48, 0, 0), 1.5f, true);
        g->tree().addTile(1, openvdb::Coord(56, 0, 0), 0.25f, true);
        g->tree().addTile(1, openvdb::Coord(48, 8, 0), -1.0f, true);
        write_grids(path_of("pool_background.vdb"), {g});
    }

    ctx = vdbt_context(plugin_path);
    shader = vdbt_shader(ctx, "vdb");
    return 0;
}

int teardown(void **)
{
    dc_context_destroy(ctx);
    return 0;
}

/* Open fname with extra parameters; asserts success. */
vdbt_instance open_ok(const std::string &fname, std::vector<vdbt_param> extra = {})
{
    extra.insert(extra.begin(), vdbt_param{"filename", fname.c_str()});
    vdbt_instance inst;
    dc_status st = vdbt_open(shader, extra.data(), (int)extra.size(), &inst);
    if (st != DC_OK) fail_msg("init of %s failed: %s", fname.c_str(), vdbt_log());
    return inst;
}

/* A deterministic point cloud inside the index box [lo, hi] of xf. */
std::vector<openvdb::Vec3d> points_inside(const openvdb::math::Transform &xf, double lo, double hi,
                                          int n)
{
    std::vector<openvdb::Vec3d> out;
    uint32_t h = 12345u;
    auto next = [&h]() {
        h = h * 1664525u + 1013904223u;
        return (h >> 8) * (1.0 / 16777216.0);
    };
    for (int i = 0; i < n; ++i) {
        openvdb::Vec3d ijk(lo + (hi - lo) * next(), lo + (hi - lo) * next(), lo + (hi - lo) * next());
        out.push_back(xf.indexToWorld(ijk));
    }
    return out;
}

/* Trilinear interpolation of a linear field is the field itself: the shader
 * must return it to float precision at arbitrary points, on an axis-aligned
 * and on a rotated, non-uniformly scaled grid. */
void check_linear_field(const char *file, openvdb::math::Transform::Ptr xf)
{
    vdbt_instance inst = open_ok(path_of(file), {{"density_scale", "1"}});
    /* interior: all 8 neighbours of every point lie in the block [-4,-3,-2]..[8,9,10] */
    std::vector<openvdb::Vec3d> pts = points_inside(*xf, -1.99, 7.99, 2000);
    std::vector<float> px, py, pz, st(pts.size());
    for (auto &p : pts) {
        px.push_back((float)p.x());
        py.push_back((float)p.y());
        pz.push_back((float)p.z());
    }
    vdbt_eval(&inst, (uint32_t)pts.size(), px.data(), py.data(), pz.data(), st.data(), nullptr,
              nullptr);
    double worst = 0.0;
    for (size_t i = 0; i < pts.size(); ++i) {
        /* the field at the float point the shader actually received */
        const double want = field(openvdb::Vec3d(px[i], py[i], pz[i]));
        worst = std::max(worst, std::fabs(st[i] - want) / std::max(1.0, std::fabs(want)));
    }
    std::printf("  %s: worst relative error of trilinear vs linear field %.3g (%zu points)\n", file,
                worst, pts.size());
    /* a handful of float roundings: values, weights and the point itself */
    assert_true(worst < 16 * FLT_EPSILON);
    vdbt_close(&inst);
}

void test_trilinear_reproduces_linear_field(void **)
{
    check_linear_field("linear.vdb", openvdb::math::Transform::createLinearTransform(0.5));
    check_linear_field("linear_rotated.vdb", to_openvdb(rotated_affine()));
}

/* Nearest returns the value of the voxel whose centre is closest. */
void test_nearest_returns_voxel_values(void **)
{
    auto xf = openvdb::math::Transform::createLinearTransform(0.5);
    vdbt_instance inst = open_ok(path_of("linear.vdb"), {{"interpolation", "nearest"}});
    std::vector<openvdb::Vec3d> pts = points_inside(*xf, -2.4, 8.4, 500);
    for (auto &p : pts) {
        float x = (float)p.x(), y = (float)p.y(), z = (float)p.z(), st;
        vdbt_eval(&inst, 1, &x, &y, &z, &st, nullptr, nullptr);
        openvdb::Vec3d ijk = xf->worldToIndex(openvdb::Vec3d(x, y, z));
        openvdb::Vec3d centre(std::floor(ijk.x() + 0.5), std::floor(ijk.y() + 0.5),
                              std::floor(ijk.z() + 0.5));
        const float want = (float)field(xf->indexToWorld(centre));
        assert_float_equal(st, want, 0.0f);
    }
    vdbt_close(&inst);
}

/* The shader's reads equal OpenVDB's own BoxSampler and PointSampler
 * (clamped at 0) on a grid of scattered voxels and a tile under the rotated
 * transform: points inside leaves, across leaf boundaries, in the tile and
 * in empty space. */
void test_matches_openvdb_samplers(void **)
{
    openvdb::io::File file(path_of("sparse_random.vdb"));
    file.open();
    openvdb::FloatGrid::Ptr grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    file.close();
    auto acc = grid->getConstAccessor();
    uint32_t h = 3u;
    auto next = [&h]() {
        h = h * 1664525u + 1013904223u;
        return (h >> 8) * (1.0 / 16777216.0);
    };
    for (int nearest = 0; nearest < 2; ++nearest) {
        vdbt_instance inst = open_ok(path_of("sparse_random.vdb"), {{"interpolation", nearest ? "nearest" : "trilinear"}});
        double worst = 0.0;
        int nonzero = 0;
        for (int n = 0; n < 20000; ++n) {
            /* most in the scattered voxels, one in eight about the tile at (-64, 0, 0) */
            const bool tile = n % 8 == 0;
            const openvdb::Vec3d ijk = tile ? openvdb::Vec3d(-66 + 12 * next(), -2 + 12 * next(), -2 + 12 * next())
                                            : openvdb::Vec3d(-34 + 68 * next(), -34 + 68 * next(), -34 + 68 * next());
            const openvdb::Vec3d w = grid->transform().indexToWorld(ijk);
            float x = (float)w.x(), y = (float)w.y(), z = (float)w.z(), st;
            vdbt_eval(&inst, 1, &x, &y, &z, &st, nullptr, nullptr);
            const openvdb::Vec3d at = grid->transform().worldToIndex(openvdb::Vec3d(x, y, z));
            const float ref = nearest ? openvdb::tools::PointSampler::sample(acc, at)
                                      : openvdb::tools::BoxSampler::sample(acc, at);
            const double want = std::max(ref, 0.0f), err = std::fabs(st - want);
            if (err > 1e-5 * (1.0 + want))
                fail_msg("index (%g, %g, %g): shader %.9g, OpenVDB %.9g", at.x(), at.y(), at.z(), st, want);
            worst = std::max(worst, err);
            nonzero += want > 0.0;
        }
        std::printf("  %s: %d of 20000 points non-zero, worst difference from OpenVDB's sampler %.2g\n",
                    nearest ? "nearest" : "trilinear", nonzero, worst);
        assert_true(nonzero > (nearest ? 500 : 1500));
        vdbt_close(&inst);
    }
}

/* The brick pool (plugins/vdb/vdb_pool.h) reads what the tree reader
 * reads, bit for bit: every file opened with brick_pool_mb 0 (through the
 * tree) and with the default, at points along random segments through and
 * past their bounds in batches (as a march hands them over), trilinear and
 * nearest; and a budget too small for the pool falls back to the tree. */
void compare_pool_with_tree(const char *file, std::vector<vdbt_param> extra, int *nonzero_out)
{
    for (int nearest = 0; nearest < 2; ++nearest) {
        std::vector<vdbt_param> p = extra;
        p.push_back({"interpolation", nearest ? "nearest" : "trilinear"});
        vdbt_instance pool = open_ok(path_of(file), p);
        if (!std::strstr(vdbt_log(), "brick pool of")) fail_msg("%s: no brick pool: %s", file, vdbt_log());
        if (!nearest) std::printf("  %s", vdbt_log());
        std::vector<vdbt_param> q = p, r = p;
        q.push_back({"brick_pool_mb", "0"});
        r.push_back({"brick_pool_mb", "0.0001"}); /* 105 bytes: no grid fits */
        vdbt_instance tree = open_ok(path_of(file), q);
        assert_null(std::strstr(vdbt_log(), "brick pool"));
        vdbt_instance small = open_ok(path_of(file), r);
        if (!std::strstr(vdbt_log(), "is read through its tree: its brick pool does not fit"))
            fail_msg("%s: a budget too small: %s", file, vdbt_log());
        if (nearest) std::printf("  %s", vdbt_log());
        float lo[3], hi[3];
        vdbt_bounds(&pool, lo, hi);
        const int n = 32768;
        std::vector<float> x(n), y(n), z(n), st[3], le[3];
        for (int k = 0; k < 3; ++k) {
            st[k].resize(n);
            le[k].resize(3 * n);
        }
        uint32_t h = 17u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (float)((h >> 8) * (1.0 / 16777216.0));
        };
        for (int i = 0; i < n; i += 128) {
            float a[3], b[3];
            for (int k = 0; k < 3; ++k) {
                const float ext = hi[k] - lo[k];
                a[k] = lo[k] - 0.1f * ext + 1.2f * ext * next();
                b[k] = lo[k] - 0.1f * ext + 1.2f * ext * next();
            }
            for (int j = 0; j < 128; ++j) {
                const float s = j / 128.0f;
                x[i + j] = a[0] + s * (b[0] - a[0]);
                y[i + j] = a[1] + s * (b[1] - a[1]);
                z[i + j] = a[2] + s * (b[2] - a[2]);
            }
        }
        const vdbt_instance *inst[3] = {&pool, &tree, &small};
        for (int k = 0; k < 3; ++k) vdbt_eval(inst[k], n, x.data(), y.data(), z.data(), st[k].data(), nullptr, le[k].data());
        int nonzero = 0;
        for (int i = 0; i < n; ++i) {
            for (int k = 1; k < 3; ++k)
                if (std::memcmp(&st[0][i], &st[k][i], sizeof(float)) != 0 ||
                    std::memcmp(&le[0][3 * i], &le[k][3 * i], 3 * sizeof(float)) != 0)
                    fail_msg("%s (%s): point (%.9g, %.9g, %.9g): pool %.9g, %s %.9g", file, nearest ? "nearest" : "trilinear",
                             x[i], y[i], z[i], st[0][i], k == 1 ? "tree" : "small budget", st[k][i]);
            nonzero += st[0][i] > 0.0f || le[0][3 * i] > 0.0f;
        }
        std::printf("  %s, %s: %d points (%d non-zero): pool, tree and a budget too small agree bit for bit\n", file,
                    nearest ? "nearest" : "trilinear", n, nonzero);
        *nonzero_out = nonzero;
        vdbt_close(&pool);
        vdbt_close(&tree);
        vdbt_close(&small);
    }
}

void test_brick_pool_equals_tree(void **)
{
    int nonzero = 0;
    compare_pool_with_tree("sparse_random.vdb", {}, &nonzero);
    assert_true(nonzero > 50);
    compare_pool_with_tree("sparse_spans.vdb", {{"emission_grid", "glow"}}, &nonzero);
    assert_true(nonzero > 0);
    compare_pool_with_tree("pool_background.vdb", {}, &nonzero);
    assert_true(nonzero > 10000);
    compare_pool_with_tree("linear_rotated.vdb", {}, &nonzero);
    assert_true(nonzero > 1000);
}

/* Levels of detail (`levels`, dc_eval_args.lod): level l is the mean over
 * 2^l voxels per axis, centred where those voxels are, so trilinear reads
 * of a linear field reproduce it at every level (where the coarse stencil
 * lies inside the data); it is stepped at its own voxel size; level 0 of an
 * instance with levels is the instance without, bit for bit; a lod past the
 * levels reads the coarsest; an instance without levels ignores the lod;
 * the bounds grow by what the coarsest level reads past the data. */
void test_levels_of_detail(void **)
{
    const openvdb::math::Transform::Ptr xfs[2] = {openvdb::math::Transform::createLinearTransform(0.5),
                                                  to_openvdb(rotated_affine())};
    const char *files[2] = {"linear.vdb", "linear_rotated.vdb"};
    for (int f = 0; f < 2; ++f) {
        vdbt_instance inst = open_ok(path_of(files[f]), {{"levels", "2"}});
        std::printf("  %s", vdbt_log());
        /* index [1.6, 5.4]^3: inside the coarse voxels that hold only data at both levels */
        std::vector<openvdb::Vec3d> pts = points_inside(*xfs[f], 1.6, 5.4, 2000);
        std::vector<float> px, py, pz, st(pts.size());
        for (auto &p : pts) {
            px.push_back((float)p.x());
            py.push_back((float)p.y());
            pz.push_back((float)p.z());
        }
        for (uint32_t lod = 0; lod <= 3; ++lod) {
            vdbt_set_lod(lod);
            vdbt_eval(&inst, (uint32_t)pts.size(), px.data(), py.data(), pz.data(), st.data(), nullptr, nullptr);
            double worst = 0.0;
            for (size_t i = 0; i < pts.size(); ++i) {
                const double want = field(openvdb::Vec3d(px[i], py[i], pz[i]));
                worst = std::max(worst, std::fabs(st[i] - want) / std::max(1.0, std::fabs(want)));
            }
            std::printf("  %s, level %u: worst relative error against the linear field %.3g\n", files[f],
                        (unsigned)lod, worst);
            assert_true(worst < 16 * FLT_EPSILON);
        }
        vdbt_set_lod(0);
        vdbt_close(&inst);
    }

    /* Level 0 with levels built, and any lod without them, read the finest
     * grid bit for bit; lod 3 and up read level 2; a coarse level differs. */
    vdbt_instance none = open_ok(path_of("sparse_random.vdb")), two = open_ok(path_of("sparse_random.vdb"), {{"levels", "2"}});
    auto xf = openvdb::math::Transform::createLinearTransform(1.0);
    std::vector<openvdb::Vec3d> pts = points_inside(*xf, -34.0, 34.0, 20000);
    std::vector<float> px, py, pz;
    for (auto &p : pts) {
        px.push_back((float)p.x());
        py.push_back((float)p.y());
        pz.push_back((float)p.z());
    }
    const uint32_t n = (uint32_t)pts.size();
    std::vector<float> fine(n), a(n), b(n), c(n);
    vdbt_eval(&none, n, px.data(), py.data(), pz.data(), fine.data(), nullptr, nullptr);
    vdbt_eval(&two, n, px.data(), py.data(), pz.data(), a.data(), nullptr, nullptr);
    assert_memory_equal(fine.data(), a.data(), n * sizeof(float));
    vdbt_set_lod(2);
    vdbt_eval(&none, n, px.data(), py.data(), pz.data(), a.data(), nullptr, nullptr);
    assert_memory_equal(fine.data(), a.data(), n * sizeof(float));
    vdbt_eval(&two, n, px.data(), py.data(), pz.data(), b.data(), nullptr, nullptr);
    vdbt_set_lod(7);
    vdbt_eval(&two, n, px.data(), py.data(), pz.data(), c.data(), nullptr, nullptr);
    assert_memory_equal(b.data(), c.data(), n * sizeof(float));
    int differ = 0;
    double sum_fine = 0.0, sum_coarse = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        differ += b[i] != fine[i];
        sum_fine += fine[i];
        sum_coarse += b[i];
    }
    std::printf("  sparse_random.vdb: level 2 differs from level 0 at %d of %u points; mean %.5g against %.5g\n",
                differ, (unsigned)n, sum_coarse / n, sum_fine / n);
    assert_true(differ > (int)n / 20);
    /* the mean filter keeps the mass: the means over the points agree to their noise */
    assert_true(std::fabs(sum_coarse - sum_fine) < 0.15 * sum_fine);
    vdbt_set_lod(0);
    vdbt_close(&none);
    vdbt_close(&two);

    /* Steps: 8 world units along x of 0.5 voxels are 16 voxels, 8 at level 1,
     * 4 at level 2 (and 4 past it); 16 at any lod without levels. */
    vdbt_instance coarse = open_ok(path_of("coarse.vdb"), {{"levels", "2"}}), plain = open_ok(path_of("coarse.vdb"));
    const float org[3] = {0, 0, 0}, x[3] = {1, 0, 0};
    const uint32_t want[4] = {16, 8, 4, 4};
    for (uint32_t lod = 0; lod <= 3; ++lod) {
        vdbt_set_lod(lod);
        assert_int_equal(vdbt_samples(&coarse, org, x, 0.0f, 8.0f), want[lod]);
        assert_int_equal(vdbt_samples(&plain, org, x, 0.0f, 8.0f), 16);
    }
    vdbt_set_lod(0);
    /* Bounds: padded by 1 voxel without levels, by (3 * 4 - 1) / 2 = 5.5 with two. */
    float lo0[3], hi0[3], lo2[3], hi2[3];
    vdbt_bounds(&plain, lo0, hi0);
    vdbt_bounds(&coarse, lo2, hi2);
    for (int k = 0; k < 3; ++k) {
        assert_float_equal(lo0[k] - lo2[k], 4.5f * 0.5f, 1e-4);
        assert_float_equal(hi2[k] - hi0[k], 4.5f * 0.5f, 1e-4);
    }
    vdbt_close(&coarse);
    vdbt_close(&plain);
}

/* A double grid is read and sampled like a float one. */
void test_double_grid(void **)
{
    vdbt_instance inst = open_ok(path_of("double.vdb"));
    float x = 1.3f, y = 2.1f, z = 0.9f, st; /* index (2.6, 4.2, 1.8): interior */
    vdbt_eval(&inst, 1, &x, &y, &z, &st, nullptr, nullptr);
    assert_float_equal(st, field(openvdb::Vec3d(x, y, z)), 1e-5);
    vdbt_close(&inst);
}

/* Bounds: the 8 corners of the active index box, padded by 1 voxel
 * (trilinear) or 0.5 (nearest), through the rotated, scaled transform. */
void test_bounds_rotated_nonuniform(void **)
{
    const Affine A = rotated_affine();
    for (int nearest = 0; nearest < 2; ++nearest) {
        vdbt_instance inst =
            open_ok(path_of("linear_rotated.vdb"), {{"interpolation", nearest ? "nearest" : "trilinear"}});
        float lo[3], hi[3];
        vdbt_bounds(&inst, lo, hi);
        const double pad = nearest ? 0.5 : 1.0;
        double want_lo[3] = {INFINITY, INFINITY, INFINITY}, want_hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int c = 0; c < 8; ++c) {
            openvdb::Vec3d ijk((c & 1) ? 8 + pad : -4 - pad, (c & 2) ? 9 + pad : -3 - pad,
                               (c & 4) ? 10 + pad : -2 - pad);
            openvdb::Vec3d w = A.apply(ijk);
            for (int k = 0; k < 3; ++k) {
                want_lo[k] = std::min(want_lo[k], w[k]);
                want_hi[k] = std::max(want_hi[k], w[k]);
            }
        }
        for (int k = 0; k < 3; ++k) {
            assert_true(lo[k] <= want_lo[k] && lo[k] > want_lo[k] - 1e-4);
            assert_true(hi[k] >= want_hi[k] && hi[k] < want_hi[k] + 1e-4);
        }
        vdbt_close(&inst);
    }
}

/* One sample per voxel crossed: halving the voxel doubles the count, in any
 * direction, with unnormalised directions, scaled by step_scale. */
void test_samples_follow_voxel_size(void **)
{
    vdbt_instance coarse = open_ok(path_of("coarse.vdb"));
    vdbt_instance fine = open_ok(path_of("fine.vdb"));
    vdbt_instance fine_half = open_ok(path_of("fine.vdb"), {{"step_scale", "2"}});
    const float org[3] = {0, 0, 0}, x[3] = {1, 0, 0}, x3[3] = {3, 0, 0};
    const float diag[3] = {0.6f, 0.0f, 0.8f};
    assert_int_equal(vdbt_samples(&coarse, org, x, 0.0f, 8.0f), 16); /* 8 / 0.5 */
    assert_int_equal(vdbt_samples(&fine, org, x, 0.0f, 8.0f), 32);   /* 8 / 0.25 */
    assert_int_equal(vdbt_samples(&fine, org, x3, 0.0f, 1.0f), 12);  /* length 3 */
    assert_int_equal(vdbt_samples(&coarse, org, diag, 1.0f, 6.0f), 10);
    assert_int_equal(vdbt_samples(&fine, org, diag, 1.0f, 6.0f), 20);
    assert_int_equal(vdbt_samples(&fine_half, org, x, 0.0f, 8.0f), 64);
    assert_int_equal(vdbt_samples(&coarse, org, x, 2.0f, 2.1f), 1); /* never 0 */
    vdbt_close(&coarse);
    vdbt_close(&fine);
    vdbt_close(&fine_half);

    /* voxel (1, 2, 4): 8 world units are 8, 4 and 2 voxels along x, y, z */
    vdbt_instance st = open_ok(path_of("stretched.vdb"));
    const float y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
    assert_int_equal(vdbt_samples(&st, org, x, 0.0f, 8.0f), 8);
    assert_int_equal(vdbt_samples(&st, org, y, 0.0f, 8.0f), 4);
    assert_int_equal(vdbt_samples(&st, org, z, 0.0f, 8.0f), 2);
    float lo[3], hi[3];
    vdbt_bounds(&st, lo, hi); /* index [0,7] padded by 1: [-1, 8] times the scale */
    assert_float_equal(lo[1], -2.0f, 1e-5);
    assert_float_equal(hi[2], 32.0f, 1e-5);
    vdbt_close(&st);
}

/* The majorant is the grid max times density_scale, and bounds every
 * sample. */
void test_majorant(void **)
{
    vdbt_instance inst = open_ok(path_of("peak.vdb"), {{"density_scale", "2"}});
    const float org[3] = {0, 0, 0}, dir[3] = {1, 0, 0};
    const float m = vdbt_majorant(&inst, org, dir, 0.0f, 10.0f);
    assert_float_equal(m, 7.0f, 0.0f);
    auto xf = openvdb::math::Transform::createLinearTransform(1.0);
    std::vector<openvdb::Vec3d> pts = points_inside(*xf, -1.0, 10.0, 3000);
    float peak = 0.0f;
    for (auto &p : pts) {
        float x = (float)p.x(), y = (float)p.y(), z = (float)p.z(), st;
        vdbt_eval(&inst, 1, &x, &y, &z, &st, nullptr, nullptr);
        assert_true(st <= m);
        peak = std::max(peak, st);
    }
    float x = 4, y = 5, z = 6, st; /* the peak voxel's centre */
    vdbt_eval(&inst, 1, &x, &y, &z, &st, nullptr, nullptr);
    assert_float_equal(st, 7.0f, 0.0f);
    vdbt_close(&inst);
}

/* The majorant of an interval only looks at the bricks it crosses: a ray
 * through the block of 1 gets 1 * density_scale, one through the block of
 * 5 gets 5 * density_scale. */
void test_majorant_per_interval(void **)
{
    vdbt_instance inst = open_ok(path_of("two_blocks.vdb"), {{"density_scale", "2"}});
    const float x[3] = {1, 0, 0}, diag[3] = {1, 1, 1};
    const float near_org[3] = {-5, 3.5f, 3.5f}, far_org[3] = {30, 43.5f, 43.5f},
                corner[3] = {3, 3, 3};
    assert_float_equal(vdbt_majorant(&inst, near_org, x, 0.0f, 25.0f), 2.0f, 0.0f);
    assert_float_equal(vdbt_majorant(&inst, far_org, x, 0.0f, 20.0f), 10.0f, 0.0f);
    assert_float_equal(vdbt_majorant(&inst, corner, diag, 0.0f, 40.0f), 10.0f, 0.0f);
    /* nothing near: empty space between the blocks */
    const float between[3] = {24, 24, -10}, z[3] = {0, 0, 1};
    assert_float_equal(vdbt_majorant(&inst, between, z, 0.0f, 60.0f), 0.0f, 0.0f);
    vdbt_close(&inst);
}

/* A volume whose density is scaled to 0, with no emission, reports no
 * spans: the library marches nothing through it (0.2 evaluated every step
 * of the box, 0.12 s against 0.01 s without the volume). */
void test_scaled_to_nothing_costs_nothing(void **)
{
    vdbt_instance none = open_ok(path_of("two_blocks.vdb"), {{"density_scale", "0"}});
    dc_span spans[8];
    uint32_t count = 99;
    const float org[3] = {-5, 3.5f, 3.5f}, x[3] = {1, 0, 0};
    assert_int_equal(vdbt_spans(&none, org, x, 0.0f, 80.0f, spans, 8, &count), DC_OK);
    assert_int_equal(count, 0);
    vdbt_close(&none);
    vdbt_instance some = open_ok(path_of("two_blocks.vdb"), {{"density_scale", "2"}});
    assert_int_equal(vdbt_spans(&some, org, x, 0.0f, 80.0f, spans, 8, &count), DC_OK);
    assert_true(count > 0);
    vdbt_close(&some);
    /* Through the library: no shader point for the volume scaled to 0. */
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", path_of("two_blocks.vdb").c_str()), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", 0.0f), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    const dc_ray ray = {{-5, 3.5f, 3.5f}, {1, 0, 0}, 0.0f, 80.0f, 0.0f, 1};
    assert_int_equal(dc_march(c, &ray, NULL, seg), DC_OK);
    dc_counters n;
    n.struct_size = (uint32_t)sizeof n;
    assert_int_equal(dc_segments_counters(seg, &n), DC_OK);
    assert_int_equal(n.stats.shader_points, 0);
    assert_int_equal(dc_segments_count(seg), 0);
    dc_segments_destroy(seg);
    dc_context_destroy(c);
}

/* The per-interval majorant is never below a sample on the interval: 400
 * random segments through a sparse random grid (rotated, scaled, with a
 * tile), 256 samples each, trilinear and nearest. */
void test_majorant_is_conservative(void **)
{
    for (int nearest = 0; nearest < 2; ++nearest) {
        vdbt_instance inst = open_ok(path_of("sparse_random.vdb"),
                                     {{"density_scale", "1.5"},
                                      {"interpolation", nearest ? "nearest" : "trilinear"}});
        float lo[3], hi[3];
        vdbt_bounds(&inst, lo, hi);
        const float org0[3] = {0, 0, 0}, big[3] = {1, 0, 0};
        const float global = vdbt_majorant(&inst, org0, big, -1e9f, 1e9f); /* fallback */
        uint32_t h = 7u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (float)((h >> 8) * (1.0 / 16777216.0));
        };
        double sum_ratio = 0;
        for (int r = 0; r < 400; ++r) {
            float a[3], b[3], d[3];
            for (int k = 0; k < 3; ++k) {
                a[k] = lo[k] + (hi[k] - lo[k]) * next();
                b[k] = lo[k] + (hi[k] - lo[k]) * next();
                d[k] = b[k] - a[k];
            }
            const float len = 0.05f + 0.95f * next(); /* part of the chord */
            const float m = vdbt_majorant(&inst, a, d, 0.0f, len);
            std::vector<float> px(256), py(256), pz(256), st(256);
            for (int i = 0; i < 256; ++i) {
                const float t = len * (i + 0.5f) / 256;
                px[i] = a[0] + t * d[0];
                py[i] = a[1] + t * d[1];
                pz[i] = a[2] + t * d[2];
            }
            vdbt_eval(&inst, 256, px.data(), py.data(), pz.data(), st.data(), nullptr, nullptr);
            for (int i = 0; i < 256; ++i)
                if (st[i] > m) fail_msg("ray %d: sample %g above majorant %g", r, st[i], m);
            assert_true(m <= global);
            sum_ratio += m / global;
        }
        std::printf("  %s: mean per-interval majorant / grid majorant %.3f\n",
                    nearest ? "nearest" : "trilinear", sum_ratio / 400);
        vdbt_close(&inst);
    }
}

/* Room for spans, the least a host offers (decoupled_shader.h). */
const uint32_t SPAN_ROOM = 64;

/* spans() is conservative: along random rays through a mostly empty grid,
 * every point whose closure is not zero (density or emission) lies inside
 * a span, under that span's majorant; spans are sorted, disjoint, inside
 * the interval, and their samples() are the shader's count over them. */
void test_spans_cover_what_is_there(void **)
{
    for (int run = 0; run < 9; ++run) {
        /* trilinear, nearest, and trilinear under velocity blur (the glow
         * and the tiles moving up to 21 units, several bricks, each way),
         * each at levels of detail 0, 1 and 2 (`levels` 2 for the last two) */
        const int pass = run / 3;
        const uint32_t lod = (uint32_t)(run % 3);
        const bool nearest = pass == 1, moving = pass == 2;
        std::vector<vdbt_param> params = {{"density_scale", "1.5"},
                                          {"emission_grid", "glow"},
                                          {"interpolation", nearest ? "nearest" : "trilinear"}};
        if (moving) {
            params.push_back({"velocity_grid", "vel"});
            params.push_back({"velocity_scale", "12"});
        }
        if (lod > 0) params.push_back({"levels", "2"});
        vdbt_set_lod(lod);
        vdbt_instance inst = open_ok(path_of("sparse_spans.vdb"), params);
        float lo[3], hi[3];
        vdbt_bounds(&inst, lo, hi);
        uint32_t h = 11u;
        auto next = [&h]() {
            h = h * 1664525u + 1013904223u;
            return (float)((h >> 8) * (1.0 / 16777216.0));
        };
        const int N = 4096;
        std::vector<float> px(N), py(N), pz(N), st(N), le(3 * N);
        double covered = 0.0, total = 0.0;
        long nonzero = 0, glowing = 0;
        for (int r = 0; r < 300; ++r) {
            float a[3], d[3];
            for (int k = 0; k < 3; ++k) {
                a[k] = lo[k] + (hi[k] - lo[k]) * next();
                d[k] = lo[k] + (hi[k] - lo[k]) * next() - a[k];
            }
            /* Every third ray aims at the glow or the tiles, so they are met. */
            if (r % 3 == 0) {
                static const double targets[3][3] = {{-98.5, 61.5, -18.5}, {192, 64, 64}, {-60, 12, 20}};
                const openvdb::Vec3d w = to_openvdb(rotated_affine())->indexToWorld(
                    openvdb::Vec3d(targets[r / 3 % 3][0], targets[r / 3 % 3][1], targets[r / 3 % 3][2]));
                for (int k = 0; k < 3; ++k) d[k] = 2.0f * ((float)w[k] - a[k]);
            }
            const float t0 = 0.02f * next(), t1 = t0 + 0.05f + 0.95f * next();
            dc_span spans[SPAN_ROOM];
            uint32_t count = 0;
            assert_int_equal(vdbt_spans(&inst, a, d, t0, t1, spans, SPAN_ROOM, &count), DC_OK);
            for (uint32_t k = 0; k < count; ++k) {
                assert_true(spans[k].t0 < spans[k].t1);
                assert_true(spans[k].t0 >= t0 && spans[k].t1 <= t1);
                if (k) assert_true(spans[k].t0 >= spans[k - 1].t1);
                assert_int_equal(spans[k].samples, vdbt_samples(&inst, a, d, spans[k].t0, spans[k].t1));
                covered += spans[k].t1 - spans[k].t0;
            }
            total += t1 - t0;
            for (int i = 0; i < N; ++i) {
                const float t = t0 + (t1 - t0) * (i + 0.5f) / N;
                px[i] = a[0] + t * d[0];
                py[i] = a[1] + t * d[1];
                pz[i] = a[2] + t * d[2];
            }
            const float time = moving ? 2.0f * next() - 1.0f : 0.0f;
            vdbt_eval_at(&inst, time, N, px.data(), py.data(), pz.data(), st.data(), nullptr, le.data());
            for (int i = 0; i < N; ++i) {
                if (st[i] <= 0.0f && le[3 * i] <= 0.0f) continue;
                ++nonzero;
                if (st[i] <= 0.0f) ++glowing;
                const float t = t0 + (t1 - t0) * (i + 0.5f) / N;
                uint32_t k = 0;
                while (k < count && !(spans[k].t0 <= t && t <= spans[k].t1)) ++k;
                if (k == count) fail_msg("ray %d: sample at t = %g (sigma_t %g, emission %g) in no span", r, t, st[i], le[3 * i]);
                if (st[i] > spans[k].majorant)
                    fail_msg("ray %d: sample %g above its span's majorant %g", r, st[i], spans[k].majorant);
            }
        }
        std::printf("  %s, level %u: %ld non-zero samples (%ld glowing only), all inside spans covering %.1f%% of "
                    "the intervals\n",
                    moving ? "moving" : nearest ? "nearest" : "trilinear", (unsigned)lod, nonzero, glowing,
                    100.0 * covered / total);
        assert_true(nonzero > 1000 && glowing > 50); /* the rays met the volume and the glow */
        assert_true(covered < (moving ? 0.7 : 0.5) * total); /* and the spans skip much of it */
        vdbt_close(&inst);
    }
    vdbt_set_lod(0);
}

/* One voxel: one span at the voxel's value (bricks of 8 voxels, index
 * cell i spanning [i - 0.5, i + 0.5)). Inside its brick, the span is that
 * brick alone: no sample outside it reads the voxel. On the brick's +x
 * face, the brick beyond that face joins it (a sample there reads one
 * voxel back). A ray past the voxel gets none. The same through the tree
 * walk, where the bricks are too many for an array. */
void test_spans_of_one_voxel(void **)
{
    const float org[3] = {-50.0f, 3.0f, 5.0f}, dir[3] = {1.0f, 0.0f, 0.0f};
    const float past[3] = {-50.0f, 40.0f, 5.0f};
    const char *files[3] = {"one_voxel.vdb", "face_voxel.vdb", "far_voxels.vdb"};
    const float ends[3] = {103.5f, 111.5f, 103.5f}; /* brick 12: index [95.5, 103.5); 12..13: [95.5, 111.5) */
    for (int f = 0; f < 3; ++f) {
        vdbt_instance inst = open_ok(path_of(files[f]), {{"density_scale", "2"}});
        dc_span spans[SPAN_ROOM];
        uint32_t count = 0;
        assert_int_equal(vdbt_spans(&inst, org, dir, 0.0f, 400.0f, spans, SPAN_ROOM, &count), DC_OK);
        assert_int_equal(count, 1);
        std::printf("  %s: span [%g, %g), majorant %g, %u samples\n", files[f], spans[0].t0, spans[0].t1,
                    spans[0].majorant, spans[0].samples);
        assert_float_equal(spans[0].t0, 50.0f + 95.5f, 1e-3);
        assert_float_equal(spans[0].t1, 50.0f + ends[f], 1e-3);
        assert_float_equal(spans[0].majorant, 2.0f, 1e-4);
        assert_int_equal(vdbt_spans(&inst, past, dir, 0.0f, 400.0f, spans, SPAN_ROOM, &count), DC_OK);
        assert_int_equal(count, 0);
        vdbt_close(&inst);
    }
}

/* Through the library, which steps only the spans: the optical depth of
 * rays through the sparse grid matches a fine quadrature of eval(), with a
 * small fraction of the points the whole interval would take. */
void test_spans_in_the_march(void **)
{
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol = NULL;
    const std::string file = path_of("sparse_spans.vdb");
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_string(vol, "filename", file.c_str()), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", 1.5f), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);
    vdbt_instance inst = open_ok(file, {{"density_scale", "1.5"}});
    float lo[3], hi[3];
    vdbt_bounds(&inst, lo, hi);

    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.jitter = DC_JITTER_MIDPOINT;
    opt.step_rate = 4.0f;
    /* Through the 128^3 tile and the denser brick beside it, and a miss. */
    const openvdb::Vec3d from = to_openvdb(rotated_affine())->indexToWorld(openvdb::Vec3d(60, 40, 50)),
                         to = to_openvdb(rotated_affine())->indexToWorld(openvdb::Vec3d(300, 70, 70));
    const float org[3] = {(float)from[0], (float)from[1], (float)from[2]};
    float dir[3];
    for (int k = 0; k < 3; ++k) dir[k] = (float)(to[k] - from[k]);
    const float len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    for (int k = 0; k < 3; ++k) dir[k] /= len;
    dc_ray ray = {{org[0], org[1], org[2]}, {dir[0], dir[1], dir[2]}, 0.0f, len, 0.0f, 1u};
    assert_int_equal(dc_march(c, &ray, &opt, seg), DC_OK);
    float tau[3];
    dc_segments_optical_depth(seg, len, tau);
    dc_stats stats;
    dc_segments_stats(seg, &stats);

    const int N = 1 << 16;
    std::vector<float> px(N), py(N), pz(N), st(N);
    for (int i = 0; i < N; ++i) {
        const float t = len * (i + 0.5f) / N;
        px[i] = org[0] + t * dir[0];
        py[i] = org[1] + t * dir[1];
        pz[i] = org[2] + t * dir[2];
    }
    vdbt_eval(&inst, N, px.data(), py.data(), pz.data(), st.data(), nullptr, nullptr);
    double quad = 0.0;
    for (int i = 0; i < N; ++i) quad += st[i] * (double)len / N;
    const uint32_t whole = vdbt_samples(&inst, org, dir, 0.0f, len) * 4u;
    std::printf("  optical depth %.5f (quadrature %.5f), %llu points (the whole interval: %u)\n", tau[0], quad,
                (unsigned long long)stats.shader_points, whole);
    assert_true(quad > 5.0);
    assert_float_equal(tau[0], quad, 2e-3 * quad);
    assert_true(stats.shader_points < 0.8 * whole);

    dc_segments_destroy(seg);
    vdbt_close(&inst);
    dc_context_destroy(c);
}

/* Velocity blur reads the grids at p - scale * (t - t_ref) * v: with a
 * uniform velocity, a point at time t reads what the point moved back reads
 * at t_ref; times beyond the shutter read as its ends; the bounds grow by
 * the furthest motion; a swirl moves each point by its own velocity. */
void test_velocity_moves_the_lookup(void **)
{
    const double scale = 0.5, t_ref = 0.25;
    vdbt_instance inst = open_ok(path_of("moving.vdb"), {{"velocity_grid", "vel"},
                                                         {"velocity_scale", "0.5"},
                                                         {"velocity_time", "0.25"},
                                                         {"shutter_open", "-0.5"},
                                                         {"shutter_close", "1"}});
    vdbt_instance still = open_ok(path_of("moving.vdb"));
    float lo[3], hi[3], lo0[3], hi0[3];
    vdbt_bounds(&inst, lo, hi);
    vdbt_bounds(&still, lo0, hi0);
    const double reach = UNIFORM_V.length() * scale * 0.75; /* |t - t_ref| <= 0.75 */
    for (int k = 0; k < 3; ++k) {
        assert_float_equal(lo[k], lo0[k] - reach, 1e-4);
        assert_float_equal(hi[k], hi0[k] + reach, 1e-4);
    }
    auto xf = openvdb::math::Transform::createLinearTransform(0.5);
    std::vector<openvdb::Vec3d> pts = points_inside(*xf, -6, 10, 400);
    const float times[] = {-0.5f, 0.0f, 0.25f, 0.6f, 1.0f, -3.0f, 7.0f};
    double worst = 0.0;
    for (float t : times) {
        const double tc = std::min(std::max((double)t, -0.5), 1.0);
        for (const auto &p : pts) {
            float x = (float)p.x(), y = (float)p.y(), z = (float)p.z(), st, ref;
            vdbt_eval_at(&inst, t, 1, &x, &y, &z, &st, nullptr, nullptr);
            const double back = scale * (tc - t_ref);
            float bx = (float)(x - back * UNIFORM_V.x()), by = (float)(y - back * UNIFORM_V.y()),
                  bz = (float)(z - back * UNIFORM_V.z());
            vdbt_eval(&still, 1, &bx, &by, &bz, &ref, nullptr, nullptr);
            if (std::fabs(st - ref) > 1e-5f * (1.0f + ref))
                fail_msg("t = %g at (%g, %g, %g): %g, the moved point reads %g", t, x, y, z, st, ref);
            worst = std::max(worst, (double)std::fabs(st - ref));
        }
    }
    std::printf("  uniform velocity: worst difference from the moved lookup %.2g (%zu points x 7 times)\n", worst,
                pts.size());
    vdbt_close(&inst);

    /* A swirl v = 0.8 (-y, x, 0): the point moves back by its own v. */
    inst = open_ok(path_of("swirl.vdb"), {{"velocity_grid", "vel"}});
    worst = 0.0;
    for (const auto &p : points_inside(*xf, -2, 6, 300)) {
        float x = (float)p.x(), y = (float)p.y(), z = (float)p.z(), st, ref;
        vdbt_eval_at(&inst, 0.5f, 1, &x, &y, &z, &st, nullptr, nullptr);
        float bx = (float)(x + 0.5 * 0.8 * y), by = (float)(y - 0.5 * 0.8 * x), bz = z;
        vdbt_eval(&still, 1, &bx, &by, &bz, &ref, nullptr, nullptr);
        assert_float_equal(st, ref, 2e-4 * (1.0 + ref));
        worst = std::max(worst, (double)std::fabs(st - ref));
    }
    std::printf("  swirl: worst difference from the point moved by its own velocity %.2g\n", worst);
    vdbt_close(&inst);
    vdbt_close(&still);

    vdbt_instance bad;
    const std::string file = path_of("moving.vdb");
    vdbt_param wrong_type[] = {{"filename", file.c_str()}, {"velocity_grid", "density"}};
    assert_int_equal(vdbt_open(shader, wrong_type, 2, &bad), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(std::strstr(vdbt_log(), "needs a vector grid"));
    vdbt_param missing[] = {{"filename", file.c_str()}, {"velocity_grid", "v"}};
    assert_int_equal(vdbt_open(shader, missing, 2, &bad), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(std::strstr(vdbt_log(), "velocity_grid 'v' is not in"));
    vdbt_param reversed[] = {{"filename", file.c_str()}, {"velocity_grid", "vel"}, {"shutter_open", "1"}, {"shutter_close", "0"}};
    assert_int_equal(vdbt_open(shader, reversed, 4, &bad), DC_ERROR_INVALID_ARGUMENT);
    assert_non_null(std::strstr(vdbt_log(), "is after shutter_close"));
}

/* Through the library: velocity blur of a uniform velocity is the
 * transform blur of the same motion. A second context holds the volume
 * without velocity under dc_volume_set_motion() translations; rays at
 * times across the shutter see the same optical depth in both. */
void test_velocity_blur_equals_transform_blur(void **)
{
    const std::string file = path_of("moving.vdb");
    dc_context *vel = vdbt_context(plugin_path), *moved = vdbt_context(plugin_path);
    dc_volume *a = NULL, *b = NULL;
    assert_int_equal(dc_volume_create(vel, "vdb", &a), DC_OK);
    assert_int_equal(dc_volume_set_string(a, "filename", file.c_str()), DC_OK);
    assert_int_equal(dc_volume_set_string(a, "velocity_grid", "vel"), DC_OK);
    assert_int_equal(dc_volume_set_float(a, "velocity_scale", 2.0f), DC_OK);
    assert_int_equal(dc_volume_set_float(a, "density_scale", 0.05f), DC_OK);
    assert_int_equal(dc_context_commit(vel), DC_OK);
    assert_int_equal(dc_volume_create(moved, "vdb", &b), DC_OK);
    assert_int_equal(dc_volume_set_string(b, "filename", file.c_str()), DC_OK);
    assert_int_equal(dc_volume_set_float(b, "density_scale", 0.05f), DC_OK);
    /* translation by 2 * t * v at t = -1 and t = 1 (exact in between) */
    const float times[2] = {-1.0f, 1.0f};
    float m[32];
    for (int s = 0; s < 2; ++s) {
        float *M = m + 16 * s;
        for (int e = 0; e < 16; ++e) M[e] = (e % 5 == 0) ? 1.0f : 0.0f;
        for (int k = 0; k < 3; ++k) M[4 * k + 3] = 2.0f * times[s] * UNIFORM_V[k];
    }
    assert_int_equal(dc_volume_set_motion(b, 2, times, m), DC_OK);
    assert_int_equal(dc_context_commit(moved), DC_OK);

    dc_segments *sa = NULL, *sb = NULL;
    assert_int_equal(dc_segments_create(vel, &sa), DC_OK);
    assert_int_equal(dc_segments_create(moved, &sb), DC_OK);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.jitter = DC_JITTER_MIDPOINT;
    opt.step_rate = 16.0f;
    double worst = 0.0, sum = 0.0;
    int n = 0;
    for (float t : {-1.0f, -0.6f, -0.1f, 0.0f, 0.35f, 0.8f, 1.0f})
        for (int r = 0; r < 6; ++r) {
            const float y = -2.5f + 1.6f * r, z = 1.0f + 0.7f * r;
            dc_ray ray = {{-20.0f, y, z}, {1.0f, 0.05f * r, -0.03f * r}, 0.0f, 60.0f, t, 1u};
            float ta[3], tb[3];
            assert_int_equal(dc_march(vel, &ray, &opt, sa), DC_OK);
            assert_int_equal(dc_march(moved, &ray, &opt, sb), DC_OK);
            dc_segments_optical_depth(sa, 60.0f, ta);
            dc_segments_optical_depth(sb, 60.0f, tb);
            if (std::fabs(ta[0] - tb[0]) > 2e-3 * tb[0] + 1e-5)
                fail_msg("t = %g, ray %d: optical depth %g with velocity, %g moved by the transform", t, r,
                         ta[0], tb[0]);
            worst = std::max(worst, std::fabs((double)ta[0] - tb[0]) / std::max(1e-6, (double)tb[0]));
            sum += tb[0];
            ++n;
        }
    std::printf("  %d rays at 7 times: mean optical depth %.4f, worst relative difference %.2g\n", n, sum / n,
                worst);
    assert_true(sum / n > 0.2); /* the rays cross the moving block */
    dc_segments_destroy(sa);
    dc_segments_destroy(sb);
    dc_context_destroy(vel);
    dc_context_destroy(moved);
}

/* sigma_s = albedo sigma_t, sigma_a = (1 - albedo) sigma_t, g passed on;
 * emission = scale * colour * value; the temperature tints it with the
 * black-body hue (CIE illuminant A at 2856 K) at unchanged luminance. */
void test_closure_and_emission(void **)
{
    vdbt_instance inst = open_ok(path_of("fire.vdb"), {{"density_grid", "smoke"},
                                                       {"density_scale", "4"},
                                                       {"albedo", "0.2,0.5,0.9"},
                                                       {"g", "0.3"},
                                                       {"emission_grid", "flames"},
                                                       {"emission_scale", "3"},
                                                       {"emission_color", "1,0.5,0.25"}});
    float x = 4.5f, y = 4.5f, z = 4.5f, st, ss[3], le[3];
    vdbt_eval(&inst, 1, &x, &y, &z, &st, ss, le);
    assert_float_equal(st, 2.0f, 1e-6); /* 0.5 * 4 */
    assert_float_equal(ss[0], 0.4f, 1e-6);
    assert_float_equal(ss[1], 1.0f, 1e-6);
    assert_float_equal(ss[2], 1.8f, 1e-6);
    assert_float_equal(le[0], 6.0f, 1e-6); /* 2 * 3 * colour */
    assert_float_equal(le[1], 3.0f, 1e-6);
    assert_float_equal(le[2], 1.5f, 1e-6);
    vdbt_close(&inst);

    inst = open_ok(path_of("fire.vdb"), {{"density_grid", ""},
                                         {"emission_grid", "flames"},
                                         {"temperature_grid", "heat"},
                                         {"temperature_scale", "1000"}});
    vdbt_eval(&inst, 1, &x, &y, &z, &st, ss, le);
    assert_float_equal(st, 0.0f, 0.0f);
    /* linear Rec.709 to XYZ (IEC 61966-2-1), computed here independently */
    const double X = 0.4124564 * le[0] + 0.3575761 * le[1] + 0.1804375 * le[2];
    const double Y = 0.2126729 * le[0] + 0.7151522 * le[1] + 0.0721750 * le[2];
    const double Z = 0.0193339 * le[0] + 0.1191920 * le[1] + 0.9503041 * le[2];
    std::printf("  2856 K emission: xy = (%.4f, %.4f), Y = %.4f\n", X / (X + Y + Z),
                Y / (X + Y + Z), Y);
    assert_float_equal(Y, 2.0, 2e-3); /* the flames value: hue only */
    assert_float_equal(X / (X + Y + Z), 0.44757, 3e-3); /* CIE illuminant A */
    assert_float_equal(Y / (X + Y + Z), 0.40745, 3e-3);
    vdbt_close(&inst);
}

/* The black body's chromaticity against tabulated points of the Planckian
 * locus (CIE 15:2004, CIE 1931 2-degree observer). The colour matching
 * functions are a fit, least accurate in the deep red: 1500 K gets 0.006. */
void test_blackbody_locus(void **)
{
    struct { double kelvin, x, y, tol; } locus[] = {
        {1500, 0.5857, 0.3931, 6e-3}, {2856, 0.4476, 0.4074, 3e-3}, {4000, 0.3805, 0.3768, 2e-3},
        {6500, 0.3135, 0.3237, 2e-3}, {10000, 0.2807, 0.2884, 2e-3}};
    for (auto &l : locus) {
        double xyz[3];
        vdb_blackbody_xyz(l.kelvin, xyz);
        const double s = xyz[0] + xyz[1] + xyz[2];
        assert_float_equal(xyz[0] / s, l.x, l.tol);
        assert_float_equal(xyz[1] / s, l.y, l.tol);
        /* the table agrees with the direct evaluation */
        vdb_blackbody_table table;
        vdb_blackbody_table_init(&table);
        float direct[3], looked_up[3];
        vdb_blackbody_rgb(l.kelvin + 12.5, direct);
        vdb_blackbody_table_rgb(&table, (float)(l.kelvin + 12.5), looked_up);
        for (int c = 0; c < 3; ++c) assert_float_equal(looked_up[c], direct[c], 2e-3);
    }
}

/* Every bad input: a non-OK status and a message naming what is wrong. */
void expect_error(std::vector<vdbt_param> params, dc_status want, std::vector<const char *> words)
{
    vdbt_instance inst;
    const dc_status st = vdbt_open(shader, params.data(), (int)params.size(), &inst);
    std::printf("  [%s] %s", dc_status_string(st), vdbt_log());
    assert_int_equal(st, want);
    assert_null(inst.data);
    for (const char *w : words)
        if (!std::strstr(vdbt_log(), w)) fail_msg("message lacks '%s': %s", w, vdbt_log());
}

void test_errors(void **)
{
    const std::string missing = path_of("no_such_file.vdb"), text = path_of("not_a_vdb.vdb"),
                      mixed = path_of("mixed.vdb"), trunc = path_of("truncated.vdb"),
                      lin = path_of("linear.vdb");
    expect_error({}, DC_ERROR_INVALID_ARGUMENT, {"filename", "empty"});
    expect_error({{"filename", missing.c_str()}}, DC_ERROR_IO,
                 {missing.c_str(), "No such file"});
    expect_error({{"filename", scratch.c_str()}}, DC_ERROR_IO, {"not a regular file"});
    expect_error({{"filename", text.c_str()}}, DC_ERROR_IO, {text.c_str(), "not a readable VDB"});
    expect_error({{"filename", trunc.c_str()}}, DC_ERROR_IO, {"cannot read grid 'density'"});
    expect_error({{"filename", mixed.c_str()}}, DC_ERROR_INVALID_ARGUMENT,
                 {"density_grid 'density' is not in", "smoke (float)", "vel (vec3s)",
                  "ids (int32)", "empty (float)"});
    expect_error({{"filename", mixed.c_str()}, {"density_grid", "vel"}}, DC_ERROR_INVALID_ARGUMENT,
                 {"grid 'vel'", "vec3s", "scalar"});
    expect_error({{"filename", mixed.c_str()}, {"density_grid", "ids"}}, DC_ERROR_INVALID_ARGUMENT,
                 {"grid 'ids'", "int32"});
    expect_error({{"filename", mixed.c_str()}, {"density_grid", "empty"}},
                 DC_ERROR_INVALID_ARGUMENT, {"grid 'empty'", "no active voxels"});
    expect_error({{"filename", mixed.c_str()}, {"density_grid", "smoke"}, {"emission_grid", "fire"}},
                 DC_ERROR_INVALID_ARGUMENT, {"emission_grid 'fire' is not in"});
    expect_error({{"filename", lin.c_str()}, {"interpolation", "cubic"}}, DC_ERROR_INVALID_ARGUMENT,
                 {"interpolation 'cubic'", "trilinear"});
    expect_error({{"filename", lin.c_str()}, {"density_grid", ""}}, DC_ERROR_INVALID_ARGUMENT,
                 {"nothing to render"});
    expect_error({{"filename", lin.c_str()}, {"temperature_grid", "density"}},
                 DC_ERROR_INVALID_ARGUMENT, {"temperature_grid", "emission_grid is empty"});
}

/* Through the public API: a failed commit names the volume and the shader's
 * reason, and the same context commits once the parameter is fixed. */
void test_context_stays_usable(void **)
{
    dc_context *c = vdbt_context(plugin_path);
    dc_volume *vol = NULL;
    assert_int_equal(dc_volume_create(c, "vdb", &vol), DC_OK);
    assert_int_equal(dc_volume_set_name(vol, "puff"), DC_OK);
    const std::string missing = path_of("missing.vdb"), good = path_of("coarse.vdb");
    assert_int_equal(dc_volume_set_string(vol, "filename", missing.c_str()), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_ERROR_PLUGIN_FAILED);
    const char *msg = dc_context_last_error_message(c);
    std::printf("  commit: %s\n", msg);
    assert_non_null(std::strstr(msg, "puff"));
    assert_non_null(std::strstr(msg, "missing.vdb"));
    assert_int_equal(dc_volume_set_string(vol, "filename", good.c_str()), DC_OK);
    assert_int_equal(dc_volume_set_float(vol, "density_scale", 0.25f), DC_OK);
    assert_int_equal(dc_context_commit(c), DC_OK);

    /* A ray along x through the block [-0.5, 8) at density 1 * 0.25:
     * optical depth 0.25 * 8 plus the trilinear ramps at both faces, which
     * add 0.25 * 0.5 each side minus the same inside: exactly 0.25 * 8. */
    dc_segments *seg = NULL;
    assert_int_equal(dc_segments_create(c, &seg), DC_OK);
    dc_march_options opt;
    dc_march_options_init(&opt);
    opt.jitter = DC_JITTER_MIDPOINT;
    opt.step_rate = 8.0f;
    dc_ray ray = {{-5.0f, 3.6f, 4.1f}, {1.0f, 0.0f, 0.0f}, 0.0f, 20.0f, 0.0f, 1u};
    assert_int_equal(dc_march(c, &ray, &opt, seg), DC_OK);
    float tau[3];
    dc_segments_optical_depth(seg, 20.0f, tau);
    std::printf("  optical depth through the block: %.6f (exact 2)\n", tau[0]);
    assert_float_equal(tau[0], 2.0f, 1e-3);
    dc_segments_destroy(seg);
    dc_context_destroy(c);
}

} // namespace

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s PLUGIN.so SCRATCH_DIR\n", argv[0]);
        return 2;
    }
    plugin_path = argv[1];
    scratch = argv[2];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_trilinear_reproduces_linear_field),
        cmocka_unit_test(test_scaled_to_nothing_costs_nothing),
        cmocka_unit_test(test_nearest_returns_voxel_values),
        cmocka_unit_test(test_matches_openvdb_samplers),
        cmocka_unit_test(test_brick_pool_equals_tree),
        cmocka_unit_test(test_levels_of_detail),
        cmocka_unit_test(test_double_grid),
        cmocka_unit_test(test_bounds_rotated_nonuniform),
        cmocka_unit_test(test_samples_follow_voxel_size),
        cmocka_unit_test(test_majorant),
        cmocka_unit_test(test_majorant_per_interval),
        cmocka_unit_test(test_majorant_is_conservative),
        cmocka_unit_test(test_spans_cover_what_is_there),
        cmocka_unit_test(test_spans_of_one_voxel),
        cmocka_unit_test(test_spans_in_the_march),
        cmocka_unit_test(test_velocity_moves_the_lookup),
        cmocka_unit_test(test_velocity_blur_equals_transform_blur),
        cmocka_unit_test(test_closure_and_emission),
        cmocka_unit_test(test_blackbody_locus),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_context_stays_usable),
    };
    return cmocka_run_group_tests_name("vdb_synthetic", tests, setup, teardown);
}
