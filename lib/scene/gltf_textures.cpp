#include "scene/gltf_textures.h"

#include <fmt/format.h>

#include <cstring>

namespace wavelux::gltf {
namespace {

// Texture averaging (see gltf_textures.h).
constexpr double kMaxExactCells = 4096;
constexpr int kStratifiedSplits = 32;

// Sutherland–Hodgman step: keeps the part of the convex polygon `in` (n vertices) where
// coordinate `axis` is ≥ bound (upper = false) or ≤ bound (upper = true).
int Clip(const Vec2* in, int n, Vec2* out, int axis, double bound, bool upper) {
    auto dist = [&](const Vec2& p) {
        const double v = axis == 0 ? p.x : p.y;
        return upper ? bound - v : v - bound;
    };
    int m = 0;
    for (int k = 0; k < n; ++k) {
        const Vec2& a = in[k];
        const Vec2& b = in[(k + 1) % n];
        const double da = dist(a), db = dist(b);
        if (da >= 0) out[m++] = a;
        if ((da >= 0) != (db >= 0)) {
            const double t = da / (da - db);
            Vec2 q{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
            if (axis == 0)
                q.x = bound;
            else
                q.y = bound;
            out[m++] = q;
        }
    }
    return m;
}

}  // namespace

double SrgbDecode(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double SrgbEncode(double l) {
    return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
}

std::array<double, 3> AverageOverTriangle(const Texture& tex, const std::array<Vec2, 3>& uv) {
    const double w = tex.image->width, h = tex.image->height;
    std::array<Vec2, 3> p;
    for (int k = 0; k < 3; ++k)
        p[std::size_t(k)] = {uv[std::size_t(k)].x * w, uv[std::size_t(k)].y * h};
    const double area2 =
        (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    const double lo_x = std::min({p[0].x, p[1].x, p[2].x}),
                 hi_x = std::max({p[0].x, p[1].x, p[2].x});
    const double lo_y = std::min({p[0].y, p[1].y, p[2].y}),
                 hi_y = std::max({p[0].y, p[1].y, p[2].y});
    const double span = std::max(hi_x - lo_x, hi_y - lo_y);
    if (!(std::abs(area2) > 1e-9 * (1 + span * span))) {
        // No footprint (or a sliver too thin to clip reliably): the value at the centroid.
        return tex.At((p[0].x + p[1].x + p[2].x) / 3, (p[0].y + p[1].y + p[2].y) / 3);
    }
    // Cells of the reconstruction: texel squares [i, i+1] (nearest) or the squares between
    // texel centres [i + ½, i + 3/2] (bilinear). Shift to a local origin for precision.
    const double o = tex.nearest ? 0.0 : 0.5;
    const double ci0 = std::floor(lo_x - o), ci1 = std::floor(hi_x - o);
    const double cj0 = std::floor(lo_y - o), cj1 = std::floor(hi_y - o);
    if ((ci1 - ci0 + 1) * (cj1 - cj0 + 1) > kMaxExactCells) {
        // Large footprint: one jittered sample in each of the n² congruent sub-triangles.
        const int n = kStratifiedSplits;
        std::array<double, 3> sum{};
        std::uint64_t state = 0x9E3779B97F4A7C15ull;
        auto uniform = [&]() {
            state += 0x9E3779B97F4A7C15ull;
            std::uint64_t z = state;
            z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
            z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
            return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
        };
        const Vec2 e1{(p[1].x - p[0].x) / n, (p[1].y - p[0].y) / n};
        const Vec2 e2{(p[2].x - p[0].x) / n, (p[2].y - p[0].y) / n};
        for (int i = 0; i < n; ++i)
            for (int j = 0; i + j < n; ++j)
                for (int up = 0; up < (i + j < n - 1 ? 2 : 1); ++up) {
                    double a = uniform(), b = uniform();
                    if (a + b > 1) a = 1 - a, b = 1 - b;
                    // Upward sub-triangle at (i, j), or the downward one sharing its long edge.
                    const double bi = up ? i + 1 - a : i + a, bj = up ? j + 1 - b : j + b;
                    const auto c =
                        tex.At(p[0].x + bi * e1.x + bj * e2.x, p[0].y + bi * e1.y + bj * e2.y);
                    for (int k = 0; k < 3; ++k) sum[std::size_t(k)] += c[std::size_t(k)];
                }
        for (double& v : sum) v /= double(n) * n;
        return sum;
    }
    const auto i0 = std::int64_t(ci0), i1 = std::int64_t(ci1);
    const auto j0 = std::int64_t(cj0), j1 = std::int64_t(cj1);
    const Vec2 origin{double(i0) + o, double(j0) + o};
    Vec2 tri[3];
    for (int k = 0; k < 3; ++k)
        tri[k] = {p[std::size_t(k)].x - origin.x, p[std::size_t(k)].y - origin.y};
    std::array<double, 3> sum{};
    Vec2 a[8], strip[8], piece[8];
    for (std::int64_t j = j0; j <= j1; ++j) {
        const double y0 = double(j - j0);
        int n = Clip(tri, 3, a, 1, y0, false);
        n = Clip(a, n, strip, 1, y0 + 1, true);
        if (n < 3) continue;
        double sx0 = strip[0].x, sx1 = strip[0].x;
        for (int k = 1; k < n; ++k)
            sx0 = std::min(sx0, strip[k].x), sx1 = std::max(sx1, strip[k].x);
        const std::int64_t si0 = std::max(i0, i0 + std::int64_t(std::floor(sx0)));
        const std::int64_t si1 = std::min(i1, i0 + std::int64_t(std::floor(sx1)));
        for (std::int64_t i = si0; i <= si1; ++i) {
            const double x0 = double(i - i0);
            int m = Clip(strip, n, a, 0, x0, false);
            m = Clip(a, m, piece, 0, x0 + 1, true);
            if (m < 3) continue;
            // Moments of the piece in cell coordinates (s, t) ∈ [0, 1]²: ∫1, ∫s, ∫t, ∫st
            // (Green's theorem; signed like the triangle).
            double m0 = 0, ms = 0, mt = 0, mst = 0;
            for (int k = 0; k < m; ++k) {
                const double xs = piece[k].x - x0, ys = piece[k].y - y0;
                const double xe = piece[(k + 1) % m].x - x0, ye = piece[(k + 1) % m].y - y0;
                const double c = xs * ye - xe * ys;
                m0 += c;
                ms += (xs + xe) * c;
                mt += (ys + ye) * c;
                mst += (xs * ye + 2 * xs * ys + 2 * xe * ye + xe * ys) * c;
            }
            m0 /= 2, ms /= 6, mt /= 6, mst /= 24;
            if (tex.nearest) {
                const float* t = tex.Texel(i, j);
                for (int k = 0; k < 3; ++k) sum[std::size_t(k)] += m0 * t[k];
            } else {
                const float *t00 = tex.Texel(i, j), *t10 = tex.Texel(i + 1, j),
                            *t01 = tex.Texel(i, j + 1), *t11 = tex.Texel(i + 1, j + 1);
                const double w00 = m0 - ms - mt + mst, w10 = ms - mst, w01 = mt - mst;
                for (int k = 0; k < 3; ++k)
                    sum[std::size_t(k)] +=
                        w00 * t00[k] + w10 * t10[k] + w01 * t01[k] + mst * t11[k];
            }
        }
    }
    for (double& v : sum) v /= area2 / 2;
    return sum;
}

bool KeepImageBytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int,
                    const unsigned char* data, int size, void* user) {
    auto* store = static_cast<ImageBytes*>(user);
    if (index < 0) return true;
    const auto i = std::size_t(index);
    if (store->bytes.size() <= i) {
        store->bytes.resize(i + 1);
        store->present.resize(i + 1, false);
    }
    if (data && size > 0) {
        store->bytes[i].assign(data, data + size);
        store->present[i] = true;
    }
    return true;
}

const Texture* TextureCache::Get(int index) {
    auto found = textures_.find(index);
    if (found != textures_.end()) return found->second ? &*found->second : nullptr;
    std::optional<Texture>& slot = textures_[index];
    const std::string where = fmt::format("/textures/{}", index);
    if (index >= int(model_.textures.size())) {
        warn_(fmt::format("{}: texture does not exist; base-colour factor used", where));
        return nullptr;
    }
    const tinygltf::Texture& t = model_.textures[std::size_t(index)];
    if (t.source < 0 || t.source >= int(model_.images.size())) {
        warn_(
            fmt::format("{}: no PNG/JPEG image source (extension images are not supported); "
                        "base-colour factor used",
                        where));
        return nullptr;
    }
    auto image = Image(t.source);
    if (!image) return nullptr;
    Texture tex;
    tex.image = std::move(image);
    if (t.sampler >= 0 && t.sampler < int(model_.samplers.size())) {
        const tinygltf::Sampler& s = model_.samplers[std::size_t(t.sampler)];
        tex.wrap_s = s.wrapS;
        tex.wrap_t = s.wrapT;
        tex.nearest = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    slot = std::move(tex);
    return &*slot;
}

std::shared_ptr<const LinearImage> TextureCache::Image(int index) {
    auto found = decoded_.find(index);
    if (found != decoded_.end()) return found->second;
    std::shared_ptr<const LinearImage>& slot = decoded_[index];
    const tinygltf::Image& src = model_.images[std::size_t(index)];
    const std::string what = fmt::format("/images/{}{}", index,
                                         src.uri.empty() || src.uri.rfind("data:", 0) == 0
                                             ? std::string()
                                             : fmt::format(" ('{}')", src.uri));
    const auto i = std::size_t(index);
    if (i >= images_.present.size() || !images_.present[i]) {
        warn_(fmt::format("{}: image could not be read; base-colour factor used", what));
        return nullptr;
    }
    tinygltf::Image img;
    std::string err, warn;
    const std::vector<unsigned char>& bytes = images_.bytes[i];
    if (!tinygltf::LoadImageData(&img, index, &err, &warn, 0, 0, bytes.data(), int(bytes.size()),
                                 nullptr) ||
        img.width < 1 || img.height < 1 || img.component != 4 ||
        (img.bits != 8 && img.bits != 16)) {
        warn_(fmt::format("{}: image could not be decoded; base-colour factor used", what));
        return nullptr;
    }
    auto out = std::make_shared<LinearImage>();
    out->width = img.width;
    out->height = img.height;
    const std::size_t texels = std::size_t(img.width) * std::size_t(img.height);
    out->rgb.resize(texels * 3);
    if (img.bits == 8) {
        std::array<float, 256> lut;
        for (int c = 0; c < 256; ++c) lut[std::size_t(c)] = float(SrgbDecode(c / 255.0));
        for (std::size_t t = 0; t < texels; ++t)
            for (std::size_t k = 0; k < 3; ++k) out->rgb[t * 3 + k] = lut[img.image[t * 4 + k]];
    } else {
        for (std::size_t t = 0; t < texels; ++t)
            for (std::size_t k = 0; k < 3; ++k) {
                std::uint16_t v;
                std::memcpy(&v, &img.image[(t * 4 + k) * 2], 2);
                out->rgb[t * 3 + k] = float(SrgbDecode(v / 65535.0));
            }
    }
    slot = std::move(out);
    return slot;
}

}  // namespace wavelux::gltf
