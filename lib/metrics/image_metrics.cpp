#include "metrics/image_metrics.h"

#include "render/camera_rays.h"
#include "render/display.h"
#include "scene/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace wavelux {
namespace {

void CheckInputs(const Image& test, const Image& reference, const std::vector<std::uint8_t>* mask) {
    if (test.empty() || reference.empty() || test.width <= 0 || test.height <= 0)
        throw SettingsError("image comparison: an image is empty");
    if (test.width != reference.width || test.height != reference.height)
        throw SettingsError(fmt::format("image comparison: sizes differ ({}x{} vs reference {}x{})",
                                        test.width, test.height, reference.width,
                                        reference.height));
    if (mask && mask->size() != test.pixels.size())
        throw SettingsError(
            fmt::format("image comparison: the mask has {} entries but the images have {} pixels",
                        mask->size(), test.pixels.size()));
}

inline bool Selected(const std::vector<std::uint8_t>* mask, std::size_t i) {
    return !mask || (*mask)[i] != 0;
}

inline bool Finite(const Image& a, const Image& b, std::size_t i) {
    return a.pixels[i].IsFinite() && b.pixels[i].IsFinite();
}

// The denominator floor: relative_floor × mean |reference| over the compared pixels.
double RelativeFloor(const Image& test, const Image& reference,
                     const std::vector<std::uint8_t>* mask, double relative_floor,
                     std::size_t* selected, std::size_t* nonfinite) {
    double sum = 0;
    std::size_t n = 0, bad = 0;
    for (std::size_t i = 0; i < reference.pixels.size(); ++i) {
        if (!Selected(mask, i)) continue;
        if (!Finite(test, reference, i)) {
            ++bad;
            continue;
        }
        const Rgb& b = reference.pixels[i];
        sum += std::abs(double(b.r)) + std::abs(double(b.g)) + std::abs(double(b.b));
        ++n;
    }
    if (selected) *selected = n;
    if (nonfinite) *nonfinite = bad;
    const double mean = n > 0 ? sum / (3.0 * double(n)) : 0.0;
    return std::max(relative_floor * mean, 1e-30);
}

struct Accumulator {
    double sum_sq = 0, sum_ref = 0, sum_rel = 0, max_abs = 0;
    std::size_t n = 0;

    void Add(double a, double b, double floor) {
        const double d = a - b;
        sum_sq += d * d;
        sum_ref += b;
        sum_rel += std::abs(d) / std::max(std::abs(b), floor);
        max_abs = std::max(max_abs, std::abs(d));
        ++n;
    }
    ChannelErrors Result() const {
        ChannelErrors e;
        if (n == 0) return e;
        e.rmse = std::sqrt(sum_sq / double(n));
        e.reference_mean = sum_ref / double(n);
        if (e.reference_mean != 0)
            e.relative_rmse = e.rmse / std::abs(e.reference_mean);
        else
            e.relative_rmse = e.rmse == 0 ? 0.0 : std::numeric_limits<double>::infinity();
        e.mean_abs_relative_error = sum_rel / double(n);
        e.max_abs_error = max_abs;
        return e;
    }
};

}  // namespace

ImageComparison CompareImages(const Image& test, const Image& reference,
                              const std::vector<std::uint8_t>* mask, double relative_floor) {
    CheckInputs(test, reference, mask);
    ImageComparison out;
    out.floor =
        RelativeFloor(test, reference, mask, relative_floor, &out.pixels, &out.nonfinite_pixels);
    if (out.pixels == 0) {
        if (out.nonfinite_pixels > 0)
            throw SettingsError("image comparison: every selected pixel is NaN or infinite");
        throw SettingsError("image comparison: the mask selects no pixel");
    }
    std::array<Accumulator, 3> channel;
    Accumulator all;
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        if (!Selected(mask, i) || !Finite(test, reference, i)) continue;
        for (int c = 0; c < 3; ++c) {
            const double a = test.pixels[i][c], b = reference.pixels[i][c];
            channel[std::size_t(c)].Add(a, b, out.floor);
            all.Add(a, b, out.floor);
        }
    }
    for (int c = 0; c < 3; ++c) out.channels[std::size_t(c)] = channel[std::size_t(c)].Result();
    out.overall = all.Result();
    return out;
}

std::array<std::uint8_t, 3> HeatmapColor(double t) {
    // Control points of a viridis-like ramp: monotonically rising lightness, blue → yellow.
    static constexpr std::uint8_t kRamp[][3] = {{68, 1, 84},    {71, 44, 123},  {59, 82, 139},
                                                {44, 114, 142}, {33, 145, 140}, {40, 174, 128},
                                                {94, 201, 98},  {170, 220, 50}, {253, 231, 37}};
    constexpr int kSegments = int(sizeof(kRamp) / sizeof(kRamp[0])) - 1;
    if (!(t > 0)) t = 0;  // also NaN
    if (t > 1) t = 1;
    const double x = t * kSegments;
    const int k = std::min(kSegments - 1, int(x));
    const double f = x - k;
    std::array<std::uint8_t, 3> rgb{};
    for (int c = 0; c < 3; ++c) {
        const double v = kRamp[k][c] + f * (kRamp[k + 1][c] - kRamp[k][c]);
        rgb[std::size_t(c)] = std::uint8_t(std::clamp(std::lround(v), 0L, 255L));
    }
    return rgb;
}

std::vector<std::uint8_t> ErrorHeatmap(const Image& test, const Image& reference, int& out_w,
                                       int& out_h, double* scale,
                                       const std::vector<std::uint8_t>* mask,
                                       double relative_floor) {
    CheckInputs(test, reference, mask);
    std::size_t selected = 0;
    const double floor = RelativeFloor(test, reference, mask, relative_floor, &selected, nullptr);
    const int w = test.width, h = test.height;

    // Per-pixel relative error (NaN for non-finite inputs, -1 for masked-out pixels).
    std::vector<double> error(test.pixels.size(), -1.0);
    std::vector<double> finite_errors;
    finite_errors.reserve(selected);
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        if (!Selected(mask, i)) continue;
        if (!Finite(test, reference, i)) {
            error[i] = std::numeric_limits<double>::quiet_NaN();
            continue;
        }
        double e = 0;
        for (int c = 0; c < 3; ++c) {
            const double a = test.pixels[i][c], b = reference.pixels[i][c];
            e += std::abs(a - b) / std::max(std::abs(b), floor);
        }
        error[i] = e / 3.0;
        finite_errors.push_back(error[i]);
    }

    double full_scale = scale && *scale > 0 ? *scale : 0.0;
    if (!(full_scale > 0)) {
        if (!finite_errors.empty()) {
            const std::size_t k = std::size_t(0.99 * double(finite_errors.size() - 1));
            std::nth_element(finite_errors.begin(), finite_errors.begin() + std::ptrdiff_t(k),
                             finite_errors.end());
            full_scale = finite_errors[k];
        }
        full_scale = std::max(full_scale, 1e-6);
    }
    if (scale) *scale = full_scale;

    // Layout: image, gap, colour bar, tick marks, bottom margin.
    const int gap = 3;
    const int bar = std::clamp(h / 12, 6, 24);
    const int ticks = std::max(3, bar / 2);
    const int margin = 2;
    out_w = w;
    out_h = h + gap + bar + ticks + margin;
    constexpr std::uint8_t kBackground = 32, kMasked = 128, kTick = 235;
    std::vector<std::uint8_t> rgb(std::size_t(out_w) * std::size_t(out_h) * 3, kBackground);
    auto put = [&](int x, int y, std::array<std::uint8_t, 3> c) {
        const std::size_t o = (std::size_t(y) * std::size_t(out_w) + std::size_t(x)) * 3;
        rgb[o] = c[0];
        rgb[o + 1] = c[1];
        rgb[o + 2] = c[2];
    };

    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const double e = error[std::size_t(y) * std::size_t(w) + std::size_t(x)];
            if (std::isnan(e))
                put(x, y, {255, 0, 255});
            else if (e < 0)
                put(x, y, {kMasked, kMasked, kMasked});
            else
                put(x, y, HeatmapColor(e / full_scale));
        }
    }
    const int bar_top = h + gap;
    for (int x = 0; x < w; ++x) {
        const auto c = HeatmapColor(w > 1 ? double(x) / double(w - 1) : 0.0);
        for (int y = bar_top; y < bar_top + bar; ++y) put(x, y, c);
    }
    const int tick_top = bar_top + bar;
    const int tick_width = std::max(1, w / 128);
    for (int k = 0; k <= 4; ++k) {
        const int center = int(std::lround(0.25 * k * double(w - 1)));
        // Keep the mark inside the picture: left-aligned at 0, right-aligned at 100 %.
        const int x0 = std::clamp(center - tick_width / 2, 0, std::max(0, w - tick_width));
        for (int x = x0; x < std::min(w, x0 + tick_width); ++x)
            for (int y = tick_top; y < tick_top + ticks; ++y) put(x, y, {kTick, kTick, kTick});
    }
    return rgb;
}

double NoiseCorrectedRelativeRmse(const Image& test, const Image& reference,
                                  const Image& reference_stderr,
                                  const std::vector<std::uint8_t>* mask) {
    if (test.width != reference.width || test.height != reference.height ||
        reference_stderr.width != reference.width || reference_stderr.height != reference.height)
        throw SettingsError("NoiseCorrectedRelativeRmse: image sizes differ");
    double sq = 0, noise = 0, mean = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        if (mask && !(*mask)[i]) continue;
        for (int c = 0; c < 3; ++c) {
            const double d = double(test.pixels[i][c]) - reference.pixels[i][c];
            sq += d * d;
            noise += double(reference_stderr.pixels[i][c]) * reference_stderr.pixels[i][c];
            mean += reference.pixels[i][c];
        }
        n += 3;
    }
    if (n == 0 || mean <= 0) throw SettingsError("NoiseCorrectedRelativeRmse: nothing to compare");
    return std::sqrt(std::max(0.0, (sq - noise) / double(n))) / (mean / double(n));
}

std::vector<std::uint8_t> InteriorPixelMask(const Scene& scene, const Visibility& visibility,
                                            const Camera& camera) {
    const CameraRays rays(camera);
    std::vector<std::uint8_t> mask(std::size_t(camera.width) * std::size_t(camera.height), 1);
    for (int y = 0; y < camera.height; ++y) {
        for (int x = 0; x < camera.width; ++x) {
            int first = -2;
            std::uint8_t& m = mask[std::size_t(y) * std::size_t(camera.width) + std::size_t(x)];
            for (double dy : {0.02, 0.5, 0.98}) {
                for (double dx : {0.02, 0.5, 0.98}) {
                    std::uint32_t s = 0;
                    Vec3 p;
                    int id = -1;
                    const Vec3 view = rays.Direction(x + dx, y + dy);
                    if (ResolveVisibleSurface(scene, visibility, rays.Origin(view), view, &s, &p) &&
                        !scene.materials[scene.surfaces[s].material].IsEmitter())
                        id = int(s);
                    if (first == -2) first = id;
                    if (id != first || id < 0) m = 0;
                }
            }
        }
    }
    return mask;
}

}  // namespace wavelux
