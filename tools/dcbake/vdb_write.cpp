/*
 * vdb_write.cpp - see vdb_write.h.
 */
#include "vdb_write.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include <sys/stat.h> /* fchmod */
#include <unistd.h>   /* mkstemp, close, unlink */

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h> /* copyFromDense */

namespace {

/* The transform, name and metadata every written grid gets. */
void describe(openvdb::GridBase &grid, const double first[3], double voxel, const char *name,
              const vdbw_meta *meta, int meta_count)
{
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(voxel);
    xf->postTranslate(openvdb::Vec3d(first[0], first[1], first[2]));
    grid.setTransform(xf);
    grid.setName(name);
    for (int m = 0; m < meta_count; ++m) grid.insertMeta(meta[m].key, openvdb::StringMetadata(meta[m].value));
}

openvdb::CoordBBox lattice_box(const int n[3])
{
    return openvdb::CoordBBox(openvdb::Coord(0, 0, 0), openvdb::Coord(n[0] - 1, n[1] - 1, n[2] - 1));
}

openvdb::FloatGrid::Ptr make_grid(const int n[3], const double first[3], double voxel,
                                  const vdbw_grid &g, const vdbw_meta *meta, int meta_count)
{
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    describe(*grid, first, voxel, g.name, meta, meta_count);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    /* LayoutXYZ: z varies slowest, x fastest, like the caller's arrays */
    openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(lattice_box(n), g.values);
    openvdb::tools::copyFromDense(dense, *grid, 0.0f);
    return grid;
}

openvdb::Vec3SGrid::Ptr make_vector_grid(const int n[3], const double first[3], double voxel,
                                         const vdbw_vector_grid &g, const vdbw_meta *meta, int meta_count)
{
    const openvdb::Vec3s background(g.background[0], g.background[1], g.background[2]);
    openvdb::Vec3SGrid::Ptr grid = openvdb::Vec3SGrid::create(background);
    describe(*grid, first, voxel, g.name, meta, meta_count);
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    static_assert(sizeof(openvdb::Vec3s) == 3 * sizeof(float), "Vec3s is three packed floats");
    openvdb::tools::Dense<const openvdb::Vec3s, openvdb::tools::LayoutXYZ> dense(
        lattice_box(n), reinterpret_cast<const openvdb::Vec3s *>(g.values));
    openvdb::tools::copyFromDense(dense, *grid, openvdb::Vec3s(0.0f));
    return grid;
}

} // namespace

extern "C" int vdbw_write(const char *path, const int n[3], const double first[3], double voxel,
                          const vdbw_grid *grids, int grid_count, const vdbw_vector_grid *vectors,
                          int vector_count, const vdbw_meta *meta, int meta_count, char *err,
                          size_t err_size)
{
    std::string tmp = std::string(path) + ".tmp-XXXXXX";
    int fd = mkstemp(&tmp[0]);
    if (fd < 0) {
        std::snprintf(err, err_size, "cannot create a file next to '%s': %s", path,
                      std::strerror(errno));
        return -1;
    }
    fchmod(fd, 0644); /* mkstemp makes it private; the result is an ordinary file */
    close(fd);
    try {
        openvdb::initialize();
        openvdb::GridPtrVec out;
        for (int g = 0; g < grid_count; ++g)
            out.push_back(make_grid(n, first, voxel, grids[g], meta, meta_count));
        for (int g = 0; g < vector_count; ++g)
            out.push_back(make_vector_grid(n, first, voxel, vectors[g], meta, meta_count));
        openvdb::io::File file(tmp);
        file.write(out);
        file.close();
    } catch (const std::exception &e) {
        unlink(tmp.c_str());
        std::snprintf(err, err_size, "writing '%s': %s", path, e.what());
        return -1;
    }
    if (std::rename(tmp.c_str(), path) != 0) {
        const int e = errno;
        unlink(tmp.c_str());
        std::snprintf(err, err_size, "cannot move the finished file to '%s': %s", path,
                      std::strerror(e));
        return -1;
    }
    return 0;
}
