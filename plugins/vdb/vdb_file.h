/*
 * vdb_file.h - reading grids from an OpenVDB file that may be truncated or
 * corrupt, without trusting a single length or offset it holds.
 *
 * OpenVDB's own reader (openvdb::io::File) reads through a stream whose
 * errors it does not check: a file cut short loads as a partly empty grid,
 * and a corrupt length in the header makes it allocate what the length
 * says before it reads a byte. VdbFile first walks the file's structure
 * itself (header, file metadata, grid descriptors, each grid's metadata
 * and transform type), checking every length and offset against the bytes
 * the file really has; then it lets OpenVDB read each grid from a stream
 * confined to that grid's bytes, which throws on any read past them, and
 * checks that the grid used its bytes exactly.
 */
#ifndef DC_VDB_FILE_H
#define DC_VDB_FILE_H

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

namespace dcvdb {

class VdbFile {
public:
    /* One grid the file holds. */
    struct Grid {
        std::string name;       /* as OpenVDB names it ("density", "density[1]") */
        std::string unique;     /* the descriptor's unique name */
        std::string type;       /* grid type, "Tree_float_5_4_3" */
        std::string value_type; /* "float", "vec3s", ... */
        bool half = false;      /* saved as half floats */
        bool instance = false;  /* shares another grid's tree */
        int64_t grid_pos = 0, block_pos = 0, end_pos = 0;
    };

    /* Check the structure of the file at path. Throws Error(DC_ERROR_IO)
     * "LABEL: 'PATH' is not a readable VDB file (why)". */
    VdbFile(const std::string &label, const std::string &path);
    ~VdbFile();
    VdbFile(const VdbFile &) = delete;
    VdbFile &operator=(const VdbFile &) = delete;

    const std::vector<Grid> &grids() const { return grids_; }

    /* The grid of that name (the first one, when names repeat), or NULL. */
    const Grid *find(const std::string &name) const;

    /* Read a whole grid. Throws Error(DC_ERROR_IO)
     * "LABEL: cannot read grid 'NAME' of 'PATH': why" when its bytes are
     * truncated or corrupt. */
    openvdb::GridBase::Ptr read(const Grid &grid) const;

private:
    /* Closed with the VdbFile, or when its constructor throws. */
    struct Descriptor {
        int fd = -1;
        ~Descriptor();
    };
    std::string label_, path_;
    Descriptor file_;
    int &fd_ = file_.fd;
    int64_t size_ = 0;
    uint32_t version_ = 0;
    std::vector<Grid> grids_;
    struct Header;
    std::unique_ptr<Header> header_;
};

} // namespace dcvdb

#endif
