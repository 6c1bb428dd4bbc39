// exr_to_npy.cpp - convert the R, G, B channels of an OpenEXR image to a
// NumPy .npy array (float32, shape height x width x 3, display window,
// zero outside the data window), so the validation scripts can read
// dcrender's output without an OpenEXR binding for Python.
//
//   exr_to_npy IN.exr OUT.npy
//
// The .npy format (version 1.0) is a magic string, a little-endian header
// length and a Python dict literal padded to 64 bytes, then the raw data.
// The output is written to OUT.npy.tmp and renamed, so a failure leaves
// nothing behind.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

namespace {

int write_npy(const char *path, const std::vector<float> &data, int height, int width)
{
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(height) + ", " +
                         std::to_string(width) + ", 3), }";
    const size_t prefix = 10; // magic (6) + version (2) + header length (2)
    size_t total = prefix + header.size() + 1;
    header.append((64 - total % 64) % 64, ' ');
    header.push_back('\n');
    const std::string tmp = std::string(path) + ".tmp";
    std::FILE *f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        std::fprintf(stderr, "exr_to_npy: cannot create '%s'\n", tmp.c_str());
        return -1;
    }
    const unsigned char magic[8] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0};
    const unsigned short hlen = static_cast<unsigned short>(header.size());
    const unsigned char len_le[2] = {static_cast<unsigned char>(hlen & 0xff), static_cast<unsigned char>(hlen >> 8)};
    bool ok = std::fwrite(magic, 1, 8, f) == 8 && std::fwrite(len_le, 1, 2, f) == 2 &&
              std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
              std::fwrite(data.data(), sizeof(float), data.size(), f) == data.size();
    ok = std::fclose(f) == 0 && ok;
    if (!ok || std::rename(tmp.c_str(), path) != 0) {
        std::remove(tmp.c_str());
        std::fprintf(stderr, "exr_to_npy: cannot write '%s'\n", path);
        return -1;
    }
    return 0;
}

} // namespace

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: exr_to_npy IN.exr OUT.npy\n");
        return 2;
    }
    try {
        Imf::InputFile file(argv[1]);
        const Imath::Box2i display = file.header().displayWindow();
        const Imath::Box2i dw = file.header().dataWindow();
        const int width = display.max.x - display.min.x + 1, height = display.max.y - display.min.y + 1;
        static const char *const names[3] = {"R", "G", "B"};
        for (const char *name : names)
            if (!file.header().channels().findChannel(name)) {
                std::fprintf(stderr, "exr_to_npy: '%s' has no channel '%s'\n", argv[1], name);
                return 1;
            }
        // Read the data window into its own buffer, then place it in the frame.
        const int dww = dw.max.x - dw.min.x + 1, dwh = dw.max.y - dw.min.y + 1;
        std::vector<float> part(static_cast<size_t>(dww) * dwh * 3, 0.0f);
        const size_t xs = 3 * sizeof(float), ys = xs * static_cast<size_t>(dww);
        char *base = reinterpret_cast<char *>(part.data()) - static_cast<ptrdiff_t>(dw.min.x) * xs -
                     static_cast<ptrdiff_t>(dw.min.y) * ys;
        Imf::FrameBuffer fb;
        for (int c = 0; c < 3; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
        file.setFrameBuffer(fb);
        file.readPixels(dw.min.y, dw.max.y);
        std::vector<float> frame(static_cast<size_t>(width) * height * 3, 0.0f);
        for (int y = dw.min.y; y <= dw.max.y; ++y)
            for (int x = dw.min.x; x <= dw.max.x; ++x) {
                const int fx = x - display.min.x, fy = y - display.min.y;
                if (fx < 0 || fy < 0 || fx >= width || fy >= height) continue;
                std::memcpy(&frame[(static_cast<size_t>(fy) * width + fx) * 3],
                            &part[(static_cast<size_t>(y - dw.min.y) * dww + (x - dw.min.x)) * 3], xs);
            }
        return write_npy(argv[2], frame, height, width) == 0 ? 0 : 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "exr_to_npy: cannot read '%s': %s\n", argv[1], e.what());
        return 1;
    }
}
