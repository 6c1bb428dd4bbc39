// color_preview.cpp - the display transform of the PNG preview, through
// OpenColorIO: scene_linear role -> the config's default display and view.
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include <OpenColorIO/OpenColorIO.h>

#include "image_io.h"

namespace OCIO = OCIO_NAMESPACE;

int image_display_srgb(const char *config_path, float exposure, const image_rgba *img,
                       unsigned char *rgb8, char *err, size_t err_size)
{
    try {
        OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(config_path);
        const char *display = config->getDefaultDisplay();
        const char *view = config->getDefaultView(display);
        OCIO::ConstProcessorRcPtr processor = config->getProcessor(
            OCIO::ROLE_SCENE_LINEAR, display, view, OCIO::TRANSFORM_DIR_FORWARD);
        OCIO::ConstCPUProcessorRcPtr cpu = processor->getDefaultCPUProcessor();

        const float gain = std::exp2(exposure);
        const size_t count = static_cast<size_t>(img->width) * static_cast<size_t>(img->height);
        std::vector<float> rgb(3 * count);
        for (size_t i = 0; i < count; ++i)
            for (int c = 0; c < 3; ++c) rgb[3 * i + c] = img->pixels[4 * i + c] * gain;
        OCIO::PackedImageDesc desc(rgb.data(), img->width, img->height, 3);
        cpu->apply(desc);
        for (size_t i = 0; i < 3 * count; ++i) {
            float v = rgb[i];
            v = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; // also maps NaN to 0
            rgb8[i] = static_cast<unsigned char>(std::lround(v * 255.0f));
        }
    } catch (const std::exception &e) {
        std::snprintf(err, err_size, "OpenColorIO config '%s': %s", config_path, e.what());
        return -1;
    }
    return 0;
}
