#pragma once
// In-memory floating-point RGB pictures. Pixels are stored row by row; row 0 is the top row,
// so (0, 0) is the top-left pixel, matching EXR and PNG scanline order.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "util/check.h"
#include "util/rgb.h"

namespace wavelux {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<Rgb> pixels;  // width * height entries, index y * width + x

    Image() = default;
    // A width x height picture filled with `fill`. Negative sizes are a programming error.
    Image(int w, int h, Rgb fill = Rgb());

    bool empty() const { return pixels.empty(); }
    Rgb& at(int x, int y) { return pixels[Index(x, y)]; }
    const Rgb& at(int x, int y) const { return pixels[Index(x, y)]; }

  private:
    size_t Index(int x, int y) const {
        WAVELUX_DCHECK(x >= 0 && x < width && y >= 0 && y < height);
        return static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
    }
};

// A main picture plus named auxiliary pictures of the same size (e.g. "display",
// "samples"), stored together as layers of one EXR file.
struct ImageLayers {
    Image main;
    std::vector<std::pair<std::string, Image>> layers;

    // The layer called `name`, or nullptr.
    const Image* Find(std::string_view name) const;
};

}  // namespace wavelux
