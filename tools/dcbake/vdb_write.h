/*
 * vdb_write.h - write dense float arrays as sparse OpenVDB grids. A C
 * interface over C++ (OpenVDB), for dcbake.
 */
#ifndef DCBAKE_VDB_WRITE_H
#define DCBAKE_VDB_WRITE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One grid: values of n[0] x n[1] x n[2] voxels, x fastest. Voxels with a
 * value of exactly 0 stay inactive (the background). */
typedef struct vdbw_grid {
    const char *name;
    const float *values;
} vdbw_grid;

/* A vector grid: 3 values per voxel (x, y, z), voxels x fastest; voxels
 * equal to the background stay inactive. */
typedef struct vdbw_vector_grid {
    const char *name;
    const float *values;
    float background[3];
} vdbw_vector_grid;

/* A string metadata entry stored in the file. */
typedef struct vdbw_meta {
    const char *key;
    const char *value;
} vdbw_meta;

/* Write the grids (then the vector grids, which may be none) to path
 * through a temporary file in the same folder, renamed into place only when
 * complete (no partial output). Every grid gets the uniform-scale transform
 * that puts voxel (i, j, k)'s centre at first + voxel * (i, j, k) and the
 * metadata; scalar grids are of class "fog volume", vector grids hold
 * contravariant-relative vectors (velocities).
 * @return 0, or -1 with err naming the file and the reason. */
int vdbw_write(const char *path, const int n[3], const double first[3], double voxel,
               const vdbw_grid *grids, int grid_count, const vdbw_vector_grid *vectors,
               int vector_count, const vdbw_meta *meta, int meta_count, char *err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif
