#pragma once
// Error measures between a test image and a reference image (e.g. a radiosity rendering against
// a path-traced reference), and a false-colour picture of the per-pixel relative error.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "io/image.h"

namespace wavelux {

struct ChannelErrors {
    double rmse = 0;                     // sqrt(mean (a − b)²)
    double relative_rmse = 0;            // rmse / mean(b); 0 if both are 0, +inf if only mean(b) is
    double mean_abs_relative_error = 0;  // mean |a − b| / max(|b|, floor)
    double max_abs_error = 0;            // max |a − b|
    double reference_mean = 0;           // mean(b)
};

struct ImageComparison {
    std::array<ChannelErrors, 3> channels;  // R, G, B
    ChannelErrors overall;                  // all channels of all compared pixels pooled
    std::size_t pixels = 0;                 // pixels compared (mask and finiteness applied)
    std::size_t nonfinite_pixels = 0;       // selected pixels skipped for a NaN or infinity
    double floor = 0;                       // the denominator floor used by the relative error
};

// The default floor of relative errors, as a fraction of the reference's mean (over the
// compared pixels and channels): keeps near-black reference pixels from dominating the MARE.
inline constexpr double kDefaultRelativeFloor = 0.01;

// Compares `test` against `reference` over the pixels whose mask entry is nonzero (all pixels
// without a mask; the mask has one entry per pixel, row by row). Pixels with a non-finite value
// in either image are skipped and counted. Throws SettingsError for images of different or zero
// size, a mask of the wrong size, or a mask that selects no pixel.
ImageComparison CompareImages(const Image& test, const Image& reference,
                              const std::vector<std::uint8_t>* mask = nullptr,
                              double relative_floor = kDefaultRelativeFloor);

// A false-colour picture of the per-pixel relative error e = mean over channels of
// |a − b| / max(|b|, floor) (floor as in CompareImages), as 8-bit RGB bytes (out_w × out_h × 3,
// top row first), for WritePng8. Below the image is a colour bar of the map from 0 (left) to the
// full-scale value (right) with tick marks at 0, 25, 50, 75 and 100 % of the scale. The colour
// map is a perceptually ordered, viridis-like ramp (dark blue → teal → green → yellow); errors
// above the scale are shown in the top colour, non-finite errors in magenta, masked-out pixels
// in grey.
// `scale`: if not null and *scale > 0 on entry, it is the full-scale error; otherwise the scale
// is chosen as the 99th percentile of the errors (at least 1e-6). The scale used is stored in
// *scale (when not null) so the caller can print it beside the picture.
// Throws SettingsError like CompareImages.
std::vector<std::uint8_t> ErrorHeatmap(const Image& test, const Image& reference, int& out_w,
                                       int& out_h, double* scale,
                                       const std::vector<std::uint8_t>* mask = nullptr,
                                       double relative_floor = kDefaultRelativeFloor);

// The colour of the heatmap ramp at t in [0, 1] (clamped), as 8-bit RGB.
std::array<std::uint8_t, 3> HeatmapColor(double t);

// Relative RMSE of `test` against a noisy `reference` with the reference's own noise removed:
// E[(a − b)²] = bias² + σ_b², so bias² ≈ mean((a − b)²) − mean(σ_b²) over the selected pixels
// and channels, divided by the reference's mean. `reference_stderr` holds σ_b per pixel.
double NoiseCorrectedRelativeRmse(const Image& test, const Image& reference,
                                  const Image& reference_stderr,
                                  const std::vector<std::uint8_t>* mask = nullptr);

}  // namespace wavelux

namespace wavelux {

struct Scene;
struct Camera;
class Visibility;

// Pixels whose 3×3 sub-pixel rays all hit the same non-emitting surface (1) — not silhouettes
// and not lights, where any two renderers' pixel values are dominated by their sampling of a
// discontinuity rather than by the lighting they computed.
std::vector<std::uint8_t> InteriorPixelMask(const Scene& scene, const Visibility& visibility,
                                            const Camera& camera);

}  // namespace wavelux
