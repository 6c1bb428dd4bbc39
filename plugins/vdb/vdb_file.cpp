/*
 * vdb_file.cpp - a checked reader of OpenVDB files (see vdb_file.h).
 *
 * The layout walked here is OpenVDB's (io/Archive.cc, io/File.cc,
 * io/GridDescriptor.cc, MetaMap.cc):
 *   header: int64 magic, uint32 file version, [uint32 x 2 old version],
 *           [uint32 x 2 library version], [char has offsets],
 *           [char compressed], uuid (36 ASCII characters, or 16 bytes)
 *   file metadata: uint32 count, then per item: string name, string type,
 *           uint32 size, size bytes
 *   int32 grid count, then per grid: a descriptor (string unique name,
 *           string type, [string instance parent], int64 grid, block and
 *           end offsets), the grid at its grid offset, the next descriptor
 *           at its end offset
 *   grid:   [uint32 compression], metadata as above, the transform (string
 *           type, then its map), the topology, the leaf buffers
 * Strings are a uint32 length and that many bytes.
 */
#include "vdb_file.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <istream>
#include <limits>
#include <map>
#include <sstream>
#include <streambuf>
#include <utility>

#include <fcntl.h>    /* open */
#include <sys/stat.h> /* fstat */
#include <unistd.h>   /* pread, close */

#include <openvdb/io/Archive.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/io.h>

#include "vdb_volume.h" /* Error */

namespace dcvdb {

namespace {

std::string quoted(const std::string &s) { return "'" + s + "'"; }

/* Printable, short: names from a corrupt file may be anything. */
std::string printable(const std::string &s)
{
    std::string out;
    for (char c : s.substr(0, 64)) out += (c >= 32 && c < 127) ? c : '?';
    return s.size() > 64 ? out + "..." : out;
}

/* A structural problem, before any OpenVDB call. */
struct Malformed {
    explicit Malformed(std::string w, std::string g = std::string())
        : why(std::move(w)), grid(std::move(g)) {}
    std::string why;
    std::string grid; /* the grid whose bytes are at fault, if known */
};

ssize_t pread_all(int fd, void *buf, size_t n, int64_t at)
{
    size_t done = 0;
    while (done < n) {
        const ssize_t r = pread(fd, static_cast<char *>(buf) + done, n - done, (off_t)(at + (int64_t)done));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) break;
        done += (size_t)r;
    }
    return (ssize_t)done;
}

/* Reads from [pos, end) of the file, refusing anything that would go past. */
class Cursor {
public:
    Cursor(int fd, int64_t pos, int64_t end) : fd_(fd), pos_(pos), end_(end) {}
    int64_t pos() const { return pos_; }
    int64_t left() const { return end_ - pos_; }

    void need(uint64_t n, const char *what) const
    {
        if (n > (uint64_t)left()) {
            std::ostringstream msg;
            msg << what << " at byte " << pos_ << " needs " << n << " bytes, but "
                << (left() > 0 ? left() : 0) << " are left"
                << (end_ == file_end_ ? " in the file: it is truncated or corrupt"
                                      : " in its grid: the file is corrupt");
            throw Malformed(msg.str());
        }
    }
    void bytes(void *out, uint64_t n, const char *what)
    {
        need(n, what);
        if (pread_all(fd_, out, (size_t)n, pos_) != (ssize_t)n)
            throw Malformed(std::string("cannot read ") + what + ": " + std::strerror(errno));
        pos_ += (int64_t)n;
    }
    template <class T> T get(const char *what)
    {
        T v;
        bytes(&v, sizeof v, what);
        return v;
    }
    std::string string(const char *what)
    {
        const uint32_t n = get<uint32_t>(what);
        need(n, what);
        std::string s(n, '\0');
        if (n) bytes(&s[0], n, what);
        return s;
    }
    void skip(uint64_t n, const char *what)
    {
        need(n, what);
        pos_ += (int64_t)n;
    }
    void set_file_end(int64_t e) { file_end_ = e; }

private:
    int fd_;
    int64_t pos_, end_, file_end_ = -1;
};

/* The bytes a registered metadata type occupies, or -1 when its size
 * varies (strings) or it is read in its own way. */
int64_t fixed_metadata_size(const std::string &type)
{
    if (type == "string" || type == "__delayedload" || !openvdb::Metadata::isRegisteredType(type))
        return -1;
    try {
        return (int64_t)openvdb::Metadata::createMetadata(type)->size();
    } catch (...) {
        return -1;
    }
}

/* A metadata table (file-level or a grid's): every size checked, every
 * fixed-size value of the size its type has. */
void walk_metadata(Cursor &c, int64_t file_size, const char *where)
{
    const uint32_t count = c.get<uint32_t>(where);
    for (uint32_t i = 0; i < count; ++i) {
        const std::string name = c.string(where), type = c.string(where);
        const uint32_t n = c.get<uint32_t>(where);
        c.need(n, where);
        const int64_t fixed = fixed_metadata_size(type);
        if (fixed >= 0 && (int64_t)n != fixed) {
            std::ostringstream msg;
            msg << where << " item " << quoted(printable(name)) << " of type " << printable(type)
                << " claims " << n << " bytes instead of " << fixed << ": the file is corrupt";
            throw Malformed(msg.str());
        }
        if (type == "__delayedload" && n > 0) {
            /* uint32 count, uint32 compressed bytes of the masks (0: count
             * mask bytes follow), then the sizes (below). */
            Cursor d = c;
            const uint32_t leaves = d.get<uint32_t>(where), masks = d.get<uint32_t>(where);
            if (leaves > (uint64_t)file_size)
                throw Malformed(std::string(where) + ": delayed-load metadata for more leaves "
                                                     "than the file has bytes: the file is corrupt");
            /* A blosc block is reserved at the size its own header claims
             * (DelayedLoadMetadata::readValue): it must be of the order of
             * what it holds, one byte per leaf for the masks, 8 for the
             * sizes (padded by the writer). And blosc reads as many bytes
             * as the header's compressed size says, from a buffer of the
             * block's stored size: the one may not exceed the other. */
            auto blosc_block = [&](uint32_t bytes, uint64_t holds) {
                unsigned char head[16];
                if (bytes < sizeof head)
                    throw Malformed(std::string(where) + ": a delayed-load block shorter than its "
                                                         "header: the file is corrupt");
                Cursor h = d;
                h.bytes(head, sizeof head, where);
                const uint32_t nbytes = head[4] | head[5] << 8 | head[6] << 16 | (uint32_t)head[7] << 24;
                const uint32_t cbytes = head[12] | head[13] << 8 | head[14] << 16 | (uint32_t)head[15] << 24;
                /* the writer pads the block: allow twice its content and some */
                if (nbytes > 2 * holds + 4096)
                    throw Malformed(std::string(where) + ": a delayed-load block claims " +
                                    std::to_string(nbytes) + " bytes for " + std::to_string(holds) +
                                    ": the file is corrupt");
                if (cbytes > bytes)
                    throw Malformed(std::string(where) + ": a delayed-load block of " + std::to_string(bytes) +
                                    " bytes claims " + std::to_string(cbytes) +
                                    " compressed bytes: the file is corrupt");
                d.skip(bytes, where);
            };
            if (masks) blosc_block(masks, leaves);
            else d.skip(leaves, where);
            /* the sizes: 0 means count raw int64s follow, the largest
             * uint32 none at all, anything else a blosc block */
            const uint32_t sizes = d.get<uint32_t>(where);
            if (sizes == 0) d.skip(8ull * leaves, where);
            else if (sizes != std::numeric_limits<uint32_t>::max()) blosc_block(sizes, 8ull * leaves);
            /* OpenVDB reads what the fields say and skips what is left of
             * the item (room for later fields), but never goes back: fields
             * that run past the item would misalign every item after it. */
            if (d.pos() - c.pos() > (int64_t)n)
                throw Malformed(std::string(where) + ": delayed-load metadata of " + std::to_string(n) +
                                " bytes holds " + std::to_string(d.pos() - c.pos()) + ": the file is corrupt");
        }
        c.skip(n, where);
    }
}

/* A read-only window [lo, hi) of the file as a seekable stream buffer whose
 * positions are file offsets: reads and seeks outside it fail, which an
 * istream with exceptions turns into a throw. */
class WindowBuf : public std::streambuf {
public:
    WindowBuf(int fd, int64_t lo, int64_t hi) : fd_(fd), lo_(lo), hi_(hi), base_(lo)
    {
        setg(buf_, buf_, buf_);
    }
    int64_t position() const { return base_ + (gptr() - eback()); }

protected:
    int_type underflow() override
    {
        const int64_t next = base_ + (egptr() - eback());
        if (next >= hi_) return traits_type::eof();
        const size_t want = (size_t)std::min<int64_t>((int64_t)sizeof buf_, hi_ - next);
        const ssize_t n = pread_all(fd_, buf_, want, next);
        if (n <= 0) return traits_type::eof();
        base_ = next;
        setg(buf_, buf_, buf_ + n);
        return traits_type::to_int_type(buf_[0]);
    }

    std::streamsize xsgetn(char *s, std::streamsize n) override
    {
        if (n <= 0) return 0; /* OpenVDB reads empty blocks, into a null buffer even */
        std::streamsize done = std::min<std::streamsize>(n, egptr() - gptr());
        if (done > 0) std::memcpy(s, gptr(), (size_t)done); /* no buffer yet: gptr() is null */
        gbump((int)done);
        if (done == n) return done;
        int64_t next = position();
        const std::streamsize want = (std::streamsize)std::min<int64_t>(n - done, hi_ - next);
        const ssize_t r = want > 0 ? pread_all(fd_, s + done, (size_t)want, next) : 0;
        if (r > 0) done += r, next += r;
        base_ = next;
        setg(buf_, buf_, buf_);
        return done;
    }

    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        const int64_t from = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? position() : hi_;
        int64_t target;
        if (__builtin_add_overflow(from, (int64_t)off, &target) || target < lo_ || target > hi_)
            return pos_type(off_type(-1));
        base_ = target;
        setg(buf_, buf_, buf_);
        return pos_type(target);
    }

    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    int fd_;
    int64_t lo_, hi_, base_;
    char buf_[1 << 16];
};

/* Archive's header reading and grid reading are protected: this subclass
 * lends them out. */
class Archive : public openvdb::io::Archive {
public:
    void read_header(std::istream &is) { readHeader(is); }
    /* Give a fresh stream the file's version numbers and compression, in
     * meta (which must outlive the stream's use). */
    void tag(std::istream &is, openvdb::io::StreamMetadata::Ptr &meta)
    {
        meta.reset(new openvdb::io::StreamMetadata);
        meta->setSeekable(true);
        openvdb::io::setStreamMetadataPtr(is, meta, /*transfer=*/false);
        setFormatVersion(is);
        setLibraryVersion(is);
        setDataCompression(is);
    }
    bool has_offsets() const { return inputHasGridOffsets(); }
    static void read_grid(openvdb::GridBase::Ptr grid, const openvdb::io::GridDescriptor &gd,
                          std::istream &is)
    {
        readGrid(grid, gd, is);
    }
};

/*==== The tree, walked before OpenVDB reads it =============================*/

/* OpenVDB 10 reads a chunk of node values by its stored size before it
 * checks that size (io/Compression.cc: an uncompressed chunk is read into a
 * buffer of the node's size, whatever size the file claims; a compressed
 * one is allocated at the size the file claims), and blosc trusts the sizes
 * in its own header. So the topology and every chunk header of a grid we
 * are about to read are walked here first, the way
 * Tree/RootNode/InternalNode/LeafNode::readTopology and ::readBuffers and
 * io::readCompressedValues read them, and each is checked: uncompressed
 * chunks of exactly the expected size, compressed ones inside the grid's
 * bytes, blosc headers that agree. Float, double, vec3s and vec3d trees of
 * the standard 5-4-3 configuration only (the ones this shader samples). */

enum {
    COMPRESS_ZIP = 0x1,
    COMPRESS_ACTIVE_MASK = 0x2,
    COMPRESS_BLOSC = 0x4,
    NO_MASK_AND_ALL_VALS = 6 /* io::readCompressedValues' per-node flag values */
};

class TreeWalk {
public:
    /* value_size: bytes of one value; half_size: of one value saved as
     * half floats (2 per scalar). */
    TreeWalk(Cursor &c, size_t value_size, size_t half_size, bool half, uint32_t compression)
        : c_(c), value_size_(value_size), half_size_(half_size), half_(half), compression_(compression) {}

    void tree()
    {
        c_.skip(4, "the tree's buffer count");
        c_.skip(value_size_, "the tree's background");
        const uint32_t tiles = c_.get<uint32_t>("the root's tile count");
        const uint32_t children = c_.get<uint32_t>("the root's child count");
        if (tiles == 0 && children == 0) return;
        /* The root's table, as RootNode::readTopology fills it: later
         * entries replace earlier ones; the buffers follow in table order. */
        std::map<std::array<int32_t, 3>, long> table;
        for (uint32_t i = 0; i < tiles; ++i) {
            std::array<int32_t, 3> origin;
            c_.bytes(origin.data(), sizeof origin, "a root tile");
            c_.skip(value_size_ + 1, "a root tile");
            table[origin] = -1;
        }
        /* Active counts of the leaves, per root child; grown child by child,
         * as each needs its bytes (the count itself may be corrupt). */
        std::vector<std::vector<uint16_t>> leaves;
        for (uint32_t i = 0; i < children; ++i) {
            std::array<int32_t, 3> origin;
            c_.bytes(origin.data(), sizeof origin, "a root child");
            leaves.emplace_back();
            internal(5, leaves.back());
            auto it = table.find(origin);
            if (it != table.end() && it->second >= 0)
                throw Malformed("two root children at the same origin: the file is corrupt");
            table[origin] = (long)i;
        }
        for (const auto &entry : table) {
            if (entry.second < 0) continue;
            for (uint16_t active : leaves[(size_t)entry.second]) {
                c_.skip(64, "a leaf's value mask"); /* seekable streams seek over it */
                values(active, 512, 64);
            }
        }
    }

private:
    /* An internal node of 2^(3 log2dim) entries and, depth first, its children. */
    void internal(int log2dim, std::vector<uint16_t> &leaves)
    {
        const size_t entries = size_t(1) << (3 * log2dim), mask_bytes = entries / 8;
        std::vector<uint64_t> child_mask(entries / 64), value_mask(entries / 64);
        c_.bytes(child_mask.data(), mask_bytes, "an internal node's child mask");
        c_.bytes(value_mask.data(), mask_bytes, "an internal node's value mask");
        values(count_on(value_mask), entries, mask_bytes);
        for (size_t w = 0; w < child_mask.size(); ++w)
            for (uint64_t bits = child_mask[w]; bits; bits &= bits - 1) {
                if (log2dim > 4) {
                    internal(log2dim - 1, leaves);
                } else {
                    uint64_t leaf_mask[8];
                    c_.bytes(leaf_mask, sizeof leaf_mask, "a leaf's value mask");
                    uint64_t on = 0;
                    for (uint64_t m : leaf_mask) on += (uint64_t)__builtin_popcountll(m);
                    leaves.push_back((uint16_t)on);
                }
            }
    }

    static uint64_t count_on(const std::vector<uint64_t> &mask)
    {
        uint64_t n = 0;
        for (uint64_t m : mask) n += (uint64_t)__builtin_popcountll(m);
        return n;
    }

    /* io::readCompressedValues of a node with `active` values on in its
     * value mask out of `entries`. */
    void values(uint64_t active, uint64_t entries, size_t mask_bytes)
    {
        const int8_t flags = c_.get<int8_t>("a node's value flags");
        if (flags == 2 || flags == 4 || flags == 5) c_.skip(value_size_, "a node's inactive value");
        if (flags == 5) c_.skip(value_size_, "a node's inactive value");
        if (flags == 3 || flags == 4 || flags == 5) c_.skip(mask_bytes, "a node's selection mask");
        uint64_t count = entries;
        if ((compression_ & COMPRESS_ACTIVE_MASK) && flags != NO_MASK_AND_ALL_VALS) count = active;
        if (half_ && count < 1) return; /* HalfReader reads nothing at all */
        chunk(count * (half_ ? half_size_ : value_size_));
    }

    /* io::readData of `bytes` bytes of values. */
    void chunk(uint64_t bytes)
    {
        if (!(compression_ & (COMPRESS_BLOSC | COMPRESS_ZIP))) {
            c_.skip(bytes, "a node's values");
            return;
        }
        const int64_t n = c_.get<int64_t>("a compressed chunk's size");
        if (n <= 0) {
            const uint64_t raw = 0 - (uint64_t)n;
            if (raw != bytes) {
                std::ostringstream msg;
                msg << "an uncompressed chunk at byte " << c_.pos() << " claims " << raw
                    << " bytes where the node holds " << bytes << ": the file is corrupt";
                throw Malformed(msg.str());
            }
            c_.skip(bytes, "a node's values");
            return;
        }
        c_.need((uint64_t)n, "a compressed chunk");
        if (compression_ & COMPRESS_BLOSC) {
            /* blosc header: version, versionlz, flags, typesize, then uint32
             * uncompressed size, block size, compressed size (with header) */
            unsigned char head[16];
            if (n < (int64_t)sizeof head)
                throw Malformed("a blosc chunk shorter than its header: the file is corrupt");
            Cursor peek = c_;
            peek.bytes(head, sizeof head, "a blosc header");
            const uint32_t nbytes = head[4] | head[5] << 8 | head[6] << 16 | (uint32_t)head[7] << 24;
            const uint32_t cbytes = head[12] | head[13] << 8 | head[14] << 16 | (uint32_t)head[15] << 24;
            if (nbytes != bytes || cbytes > (uint64_t)n) {
                std::ostringstream msg;
                msg << "a blosc chunk at byte " << c_.pos() << " claims " << nbytes << " bytes ("
                    << cbytes << " compressed) where the node holds " << bytes << " (" << n
                    << " stored): the file is corrupt";
                throw Malformed(msg.str());
            }
        }
        c_.skip((uint64_t)n, "a compressed chunk");
    }

    Cursor &c_;
    size_t value_size_, half_size_;
    bool half_;
    uint32_t compression_;
};

} // namespace

struct VdbFile::Header {
    Archive archive;
};

VdbFile::Descriptor::~Descriptor()
{
    if (fd >= 0) close(fd);
}

VdbFile::~VdbFile() = default;

const VdbFile::Grid *VdbFile::find(const std::string &name) const
{
    for (const Grid &g : grids_)
        if (g.name == name) return &g;
    for (const Grid &g : grids_)
        if (g.unique == name) return &g;
    return nullptr;
}

VdbFile::VdbFile(const std::string &label, const std::string &path)
    : label_(label), path_(path), header_(new Header)
{
    const std::string bad = label + ": " + quoted(path) + " is not a readable VDB file (";
    fd_ = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st;
    if (fd_ < 0 || fstat(fd_, &st) != 0)
        throw Error(DC_ERROR_IO, label + ": cannot read file " + quoted(path) + ": " + std::strerror(errno));
    size_ = (int64_t)st.st_size;
    try {
        Cursor c(fd_, 0, size_);
        c.set_file_end(size_);
        const int64_t magic = c.get<int64_t>("the header");
        if (magic != openvdb::OPENVDB_MAGIC) throw Malformed("no VDB magic number at its start");
        uint32_t version = c.get<uint32_t>("the header");
        if (version < 211) {
            const uint32_t minor = c.get<uint32_t>("the header"), patch = c.get<uint32_t>("the header");
            version = 100 * version + 10 * minor + patch;
        }
        if (version >= 211) c.skip(8, "the header"); /* library major, minor */
        bool offsets = true;
        if (version >= 212) offsets = c.get<char>("the header") != 0;
        if (version >= openvdb::OPENVDB_FILE_VERSION_SELECTIVE_COMPRESSION &&
            version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
            c.skip(1, "the header");
        if (version >= openvdb::OPENVDB_FILE_VERSION_BOOST_UUID) {
            /* operator>> skips white space, then reads 36 characters */
            char ch = ' ';
            while (ch == ' ' || ch == '\t' || ch == '\n' || ch == '\r' || ch == '\v' || ch == '\f')
                ch = c.get<char>("the header's uuid");
            c.skip(35, "the header's uuid");
        } else {
            c.skip(16, "the header's uuid");
        }
        if (!offsets)
            throw Malformed("it has no grid offsets (a stream, or a file older than OpenVDB "
                            "2.0): save it again with a current OpenVDB");
        if (version < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
            throw Malformed("its format version " + std::to_string(version) +
                            " is older than 222 (OpenVDB 2.0): save it again with a current OpenVDB");
        version_ = version;
        walk_metadata(c, size_, "the file metadata");
        const int32_t count = c.get<int32_t>("the grid count");
        if (count < 0) throw Malformed("a negative grid count");
        for (int32_t i = 0; i < count; ++i) {
            Grid g;
            g.unique = c.string("a grid descriptor");
            g.name = openvdb::io::GridDescriptor::nameAsString(g.unique);
            g.type = c.string("a grid descriptor");
            const std::string suffix = "_HalfFloat"; /* as GridDescriptor.cc writes it */
            if (g.type.size() > suffix.size() &&
                g.type.compare(g.type.size() - suffix.size(), suffix.size(), suffix) == 0) {
                g.half = true;
                g.type.erase(g.type.size() - suffix.size());
            }
            if (version >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING)
                g.instance = !c.string("a grid descriptor").empty();
            if (!openvdb::GridBase::isRegistered(g.type))
                throw Malformed("grid " + quoted(printable(g.name)) + " has the unknown type " +
                                quoted(printable(g.type)));
            g.value_type = openvdb::GridBase::createGrid(g.type)->valueType();
            g.grid_pos = c.get<int64_t>("a grid descriptor");
            g.block_pos = c.get<int64_t>("a grid descriptor");
            g.end_pos = c.get<int64_t>("a grid descriptor");
            if (!(c.pos() <= g.grid_pos && g.grid_pos <= g.block_pos && g.block_pos <= g.end_pos)) {
                std::ostringstream msg;
                msg << "grid " << quoted(printable(g.name)) << " has inconsistent offsets (descriptor "
                    << "ends at " << c.pos() << ", grid " << g.grid_pos << ", blocks " << g.block_pos
                    << ", end " << g.end_pos << "): the file is corrupt";
                throw Malformed(msg.str());
            }
            if (g.end_pos > size_) {
                std::ostringstream msg;
                msg << "it needs bytes up to " << g.end_pos << ", but the file has " << size_
                    << ": the file is truncated";
                throw Malformed(msg.str(), g.name);
            }
            /* The grid's own metadata and transform type, inside its bytes. */
            try {
                Cursor gc(fd_, g.grid_pos, g.end_pos);
                gc.set_file_end(g.end_pos == size_ ? size_ : -1);
                if (version >= openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
                    gc.skip(4, "its compression flags");
                walk_metadata(gc, size_, "its metadata");
                if (version >= openvdb::OPENVDB_FILE_VERSION_GRID_INSTANCING) gc.string("its transform");
            } catch (Malformed &m) {
                m.grid = g.name;
                throw;
            }
            grids_.push_back(g);
            c = Cursor(fd_, g.end_pos, size_);
            c.set_file_end(size_);
        }
    } catch (const Malformed &m) {
        if (!m.grid.empty())
            throw Error(DC_ERROR_IO, label + ": cannot read grid " + quoted(printable(m.grid)) +
                                         " of " + quoted(path) + ": " + m.why);
        throw Error(DC_ERROR_IO, bad + m.why + ")");
    }
    /* The header once more, by OpenVDB, for the version tags of the grid
     * streams: its lengths are all checked by now. */
    try {
        WindowBuf buf(fd_, 0, size_);
        std::istream is(&buf);
        is.exceptions(std::ios::failbit | std::ios::badbit);
        header_->archive.read_header(is);
    } catch (const std::ios_base::failure &) {
        throw Error(DC_ERROR_IO, bad + "its header is malformed)");
    } catch (const std::exception &e) {
        throw Error(DC_ERROR_IO, bad + e.what() + ")");
    }
}

openvdb::GridBase::Ptr VdbFile::read(const Grid &g) const
{
    const std::string where = "cannot read grid " + quoted(g.name) + " of " + quoted(path_) + ": ";
    if (g.instance)
        throw Error(DC_ERROR_UNSUPPORTED, label_ + ": grid " + quoted(g.name) + " of " +
                                              quoted(path_) + " is an instance of another grid, "
                                                              "which this shader does not read");
    /* The tree types read, with the bytes of one value and of one half-float value. */
    static const struct {
        const char *type;
        size_t value_size, half_size;
    } known[] = {{"Tree_float_5_4_3", 4, 2}, {"Tree_double_5_4_3", 8, 2},
                 {"Tree_vec3s_5_4_3", 12, 6}, {"Tree_vec3d_5_4_3", 24, 6}};
    size_t value_size = 0, half_size = 0;
    for (const auto &k : known)
        if (g.type == k.type) {
            value_size = k.value_size;
            half_size = k.half_size;
        }
    if (!value_size)
        throw Error(DC_ERROR_UNSUPPORTED, label_ + ": grid " + quoted(g.name) + " of " + quoted(path_) +
                                              " has the tree type " + g.type +
                                              "; this shader reads Tree_float_5_4_3, Tree_double_5_4_3, "
                                              "Tree_vec3s_5_4_3 and Tree_vec3d_5_4_3");
    try {
        /* The walk first: compression flags, metadata, the transform (read
         * by OpenVDB from the confined stream: fixed sizes once its type
         * name is checked), then the tree. */
        Cursor c(fd_, g.grid_pos, g.end_pos);
        c.set_file_end(g.end_pos == size_ ? size_ : -1);
        const uint32_t compression = c.get<uint32_t>("its compression flags");
        walk_metadata(c, size_, "its metadata");
        {
            WindowBuf tbuf(fd_, c.pos(), g.end_pos);
            std::istream ts(&tbuf);
            ts.exceptions(std::ios::failbit | std::ios::badbit);
            openvdb::io::StreamMetadata::Ptr tmeta;
            header_->archive.tag(ts, tmeta);
            ts.seekg(c.pos());
            openvdb::math::Transform transform;
            transform.read(ts);
            c = Cursor(fd_, tbuf.position(), g.end_pos);
            c.set_file_end(g.end_pos == size_ ? size_ : -1);
        }
        TreeWalk(c, value_size, half_size, g.half, compression).tree();
        if (c.pos() != g.end_pos) {
            std::ostringstream msg;
            msg << "its data ends at byte " << c.pos() << " instead of " << g.end_pos
                << ": the file is corrupt";
            throw Malformed(msg.str());
        }
    } catch (const Malformed &m) {
        throw Error(DC_ERROR_IO, label_ + ": " + where + m.why);
    } catch (const std::ios_base::failure &) {
        throw Error(DC_ERROR_IO, label_ + ": " + where +
                                     "its transform runs past its end: the file is corrupt");
    } catch (const std::exception &e) {
        throw Error(DC_ERROR_IO, label_ + ": " + where + e.what());
    }
    try {
        WindowBuf buf(fd_, g.grid_pos, g.end_pos);
        std::istream is(&buf);
        is.exceptions(std::ios::failbit | std::ios::badbit);
        openvdb::io::StreamMetadata::Ptr meta;
        header_->archive.tag(is, meta);
        openvdb::io::GridDescriptor gd(g.unique, g.type, g.half);
        gd.setGridPos(g.grid_pos);
        gd.setBlockPos(g.block_pos);
        gd.setEndPos(g.end_pos);
        openvdb::GridBase::Ptr grid = openvdb::GridBase::createGrid(g.type);
        grid->setSaveFloatAsHalf(g.half);
        is.seekg(g.grid_pos);
        Archive::read_grid(grid, gd, is);
        grid->setName(openvdb::io::GridDescriptor::stripSuffix(g.unique));
        const int64_t used = buf.position();
        if (used != g.end_pos) {
            std::ostringstream msg;
            msg << "its data ends at byte " << used << " instead of " << g.end_pos
                << ": the file is corrupt";
            throw Error(DC_ERROR_IO, label_ + ": " + where + msg.str());
        }
        return grid;
    } catch (const Error &) {
        throw;
    } catch (const std::ios_base::failure &) {
        throw Error(DC_ERROR_IO, label_ + ": " + where +
                                     "its data runs past its end: the file is truncated or corrupt");
    } catch (const std::bad_alloc &) {
        throw Error(DC_ERROR_IO, label_ + ": " + where +
                                     "it asks for more memory than there is: the file is corrupt");
    } catch (const std::exception &e) {
        throw Error(DC_ERROR_IO, label_ + ": " + where + e.what());
    }
}

} // namespace dcvdb
