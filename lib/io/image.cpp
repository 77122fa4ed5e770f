#include "io/image.h"

#include "util/check.h"

namespace wavelux {

Image::Image(int w, int h, Rgb fill) : width(w), height(h) {
    WAVELUX_CHECK(w >= 0 && h >= 0);
    pixels.assign(static_cast<size_t>(w) * static_cast<size_t>(h), fill);
}

const Image* ImageLayers::Find(std::string_view name) const {
    for (const auto& [layer_name, image] : layers) {
        if (layer_name == name) return &image;
    }
    return nullptr;
}

}  // namespace wavelux
