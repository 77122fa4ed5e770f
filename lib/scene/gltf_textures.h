#pragma once
// glTF base-colour textures: images decoded to linear RGB, reconstructed as their sampler
// says and averaged over triangles in texture space.
//
// For a triangle the texture is averaged over its footprint: texels are decoded from sRGB to
// linear first, the reconstruction is the sampler's (bilinear between texel centres, or
// constant texel squares for magFilter NEAREST) with its wrap modes, and it is integrated
// exactly over the UV triangle (clipped against the texel grid; polygon moments give the
// integral of the bilinear patch). Footprints covering more than kMaxExactCells cells use
// 32² jittered stratified samples instead. Images are decoded lazily (stb_image through
// tinygltf) and only for base-colour textures.

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/vec.h"

namespace wavelux::gltf {

// The sRGB transfer function: encoded value c ∈ [0, 1] to linear, and back.
double SrgbDecode(double c);
double SrgbEncode(double l);

// An image decoded to linear RGB (rows top to bottom, as glTF's v axis runs).
struct LinearImage {
    int width = 0, height = 0;
    std::vector<float> rgb;
};

// A base-colour texture: the image and how the sampler reconstructs it.
struct Texture {
    std::shared_ptr<const LinearImage> image;
    int wrap_s = TINYGLTF_TEXTURE_WRAP_REPEAT, wrap_t = TINYGLTF_TEXTURE_WRAP_REPEAT;
    bool nearest = false;  // magFilter NEAREST: constant texel squares; else bilinear

    static std::int64_t Wrap(std::int64_t i, std::int64_t n, int mode) {
        if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE)
            return std::clamp<std::int64_t>(i, 0, n - 1);
        if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) {
            std::int64_t m = i % (2 * n);
            if (m < 0) m += 2 * n;
            return m < n ? m : 2 * n - 1 - m;
        }
        std::int64_t m = i % n;
        return m < 0 ? m + n : m;
    }
    const float* Texel(std::int64_t i, std::int64_t j) const {
        const std::int64_t x = Wrap(i, image->width, wrap_s), y = Wrap(j, image->height, wrap_t);
        return &image->rgb[std::size_t((y * image->width + x) * 3)];
    }
    // The reconstruction at texel coordinates (x, y) = (u · width, v · height).
    std::array<double, 3> At(double x, double y) const {
        std::array<double, 3> c{};
        if (nearest) {
            const float* t = Texel(std::int64_t(std::floor(x)), std::int64_t(std::floor(y)));
            for (int k = 0; k < 3; ++k) c[std::size_t(k)] = t[k];
            return c;
        }
        const double fx = std::floor(x - 0.5), fy = std::floor(y - 0.5);
        const double s = x - 0.5 - fx, t = y - 0.5 - fy;
        const auto i = std::int64_t(fx), j = std::int64_t(fy);
        const float *a = Texel(i, j), *b = Texel(i + 1, j), *d = Texel(i, j + 1),
                    *e = Texel(i + 1, j + 1);
        for (int k = 0; k < 3; ++k)
            c[std::size_t(k)] =
                (1 - s) * (1 - t) * a[k] + s * (1 - t) * b[k] + (1 - s) * t * d[k] + s * t * e[k];
        return c;
    }
};

// Average of the texture over the triangle `uv` (texture coordinates), linear RGB.
std::array<double, 3> AverageOverTriangle(const Texture& tex, const std::array<Vec2, 3>& uv);

// Encoded bytes of every image, kept by the image callback so only base-colour textures are
// decoded (and a bad image does not fail the whole file).
struct ImageBytes {
    std::vector<std::vector<unsigned char>> bytes;
    std::vector<bool> present;
};

// tinygltf's image loader callback: stores `data` in the ImageBytes `user` points to.
bool KeepImageBytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int,
                    const unsigned char* data, int size, void* user);

// The base-colour textures of a model with their samplers, each decoded on first use.
class TextureCache {
  public:
    // `warn` receives a message for each texture or image that cannot be used.
    TextureCache(const tinygltf::Model& model, const ImageBytes& images,
                 std::function<void(const std::string&)> warn)
        : model_(model), images_(images), warn_(std::move(warn)) {}

    // Texture `index`, or null (warned) when it does not exist or its image cannot be read
    // or decoded (8- or 16-bit RGBA); the base-colour factor is used then.
    const Texture* Get(int index);

  private:
    std::shared_ptr<const LinearImage> Image(int index);

    const tinygltf::Model& model_;
    const ImageBytes& images_;
    std::function<void(const std::string&)> warn_;
    std::map<int, std::optional<Texture>> textures_;
    std::map<int, std::shared_ptr<const LinearImage>> decoded_;
};

}  // namespace wavelux::gltf
