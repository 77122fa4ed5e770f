// Image error measures against closed forms, masks, size checks, and the error heatmap layout.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "metrics/image_metrics.h"
#include "util/error.h"

using namespace wavelux;

namespace {

Image Constant(int w, int h, Rgb c) {
    return Image(w, h, c);
}

double Luma(const std::array<std::uint8_t, 3>& c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

}  // namespace

TEST_CASE("Identical images compare as zero error", "[metrics]") {
    Image a(16, 16);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) a.at(x, y) = Rgb(0.1f * x, 0.05f * y, 1.0f);
    const ImageComparison c = CompareImages(a, a);
    CHECK(c.pixels == 256);
    CHECK(c.nonfinite_pixels == 0);
    for (const ChannelErrors& e : {c.channels[0], c.channels[1], c.channels[2], c.overall}) {
        CHECK(e.rmse == 0);
        CHECK(e.relative_rmse == 0);
        CHECK(e.mean_abs_relative_error == 0);
        CHECK(e.max_abs_error == 0);
    }
    CHECK(c.channels[2].reference_mean == Approx(1.0));
}

TEST_CASE("Constant offsets give the closed-form errors", "[metrics]") {
    // Reference 2 everywhere; the test adds 0.1 to R of every pixel and 0.4 to G of half of them.
    const Image ref = Constant(8, 8, Rgb(2.0f));
    Image test = ref;
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
            test.at(x, y).r += 0.1f;
            if (x < 4) test.at(x, y).g += 0.4f;
        }
    }
    const ImageComparison c = CompareImages(test, ref);
    const double eps = 1e-6;
    // R: every pixel off by 0.1.
    CHECK(c.channels[0].rmse == Approx(0.1).epsilon(eps));
    CHECK(c.channels[0].relative_rmse == Approx(0.05).epsilon(eps));
    CHECK(c.channels[0].mean_abs_relative_error == Approx(0.05).epsilon(eps));
    CHECK(c.channels[0].max_abs_error == Approx(0.1).epsilon(eps));
    // G: half the pixels off by 0.4: RMSE 0.4/√2, MARE 0.5·0.4/2.
    CHECK(c.channels[1].rmse == Approx(0.4 / std::sqrt(2.0)).epsilon(eps));
    CHECK(c.channels[1].relative_rmse == Approx(0.2 / std::sqrt(2.0)).epsilon(eps));
    CHECK(c.channels[1].mean_abs_relative_error == Approx(0.1).epsilon(eps));
    CHECK(c.channels[1].max_abs_error == Approx(0.4).epsilon(eps));
    CHECK(c.channels[2].rmse == 0);
    // Pooled: mean square (0.01 + 0.08 + 0) / 3 = 0.03.
    CHECK(c.overall.rmse == Approx(std::sqrt(0.03)).epsilon(eps));
    CHECK(c.overall.relative_rmse == Approx(std::sqrt(0.03) / 2.0).epsilon(eps));
    CHECK(c.overall.mean_abs_relative_error == Approx((0.05 + 0.1) / 3.0).epsilon(eps));
    CHECK(c.overall.max_abs_error == Approx(0.4).epsilon(eps));
    CHECK(c.overall.reference_mean == Approx(2.0));
}

TEST_CASE("Relative errors use a floor for black reference pixels", "[metrics]") {
    // Reference: half the pixels 1, half 0 (mean 0.5, floor 0.01 · 0.5); test = reference + 0.01.
    Image ref(4, 1);
    ref.at(0, 0) = ref.at(1, 0) = Rgb(1.0f);
    Image test = ref;
    for (Rgb& p : test.pixels) p += Rgb(0.01f);
    const ImageComparison c = CompareImages(test, ref);
    CHECK(c.floor == Approx(0.005));
    // (0.01/1 + 0.01/1 + 0.01/0.005 + 0.01/0.005) / 4 = 1.005.
    CHECK(c.overall.mean_abs_relative_error == Approx(1.005).epsilon(1e-5));
    const ImageComparison loose = CompareImages(test, ref, nullptr, 0.1);
    CHECK(loose.floor == Approx(0.05));
    CHECK(loose.overall.mean_abs_relative_error == Approx((0.02 + 0.4) / 4).epsilon(1e-5));
}

TEST_CASE("Masks exclude pixels", "[metrics]") {
    const Image ref = Constant(4, 4, Rgb(1.0f));
    Image test = ref;
    std::vector<std::uint8_t> mask(16, 1);
    // Huge errors and a NaN, all masked out; one selected pixel off by 0.5 in every channel.
    test.at(0, 0) = Rgb(100.0f);
    test.at(1, 0) = Rgb(std::nanf(""));
    mask[0] = mask[1] = 0;
    test.at(3, 3) = Rgb(1.5f);
    const ImageComparison c = CompareImages(test, ref, &mask);
    CHECK(c.pixels == 14);
    CHECK(c.nonfinite_pixels == 0);
    CHECK(c.overall.max_abs_error == Approx(0.5));
    CHECK(c.overall.rmse == Approx(std::sqrt(0.25 / 14)));
    // Without the mask the NaN pixel is skipped and counted, the 100 dominates.
    const ImageComparison all = CompareImages(test, ref);
    CHECK(all.pixels == 15);
    CHECK(all.nonfinite_pixels == 1);
    CHECK(all.overall.max_abs_error == Approx(99.0));
    std::vector<std::uint8_t> none(16, 0);
    CHECK_THROWS_AS(CompareImages(test, ref, &none), SettingsError);
}

TEST_CASE("Mismatched sizes are rejected", "[metrics]") {
    const Image a(4, 4), b(4, 5), empty;
    CHECK_THROWS_AS(CompareImages(a, b), SettingsError);
    CHECK_THROWS_AS(CompareImages(empty, empty), SettingsError);
    std::vector<std::uint8_t> short_mask(15, 1);
    CHECK_THROWS_AS(CompareImages(a, a, &short_mask), SettingsError);
    int w = 0, h = 0;
    double scale = 0;
    CHECK_THROWS_AS(ErrorHeatmap(a, b, w, h, &scale), SettingsError);
}

TEST_CASE("Heatmap colour map is perceptually ordered", "[metrics]") {
    double last = -1;
    for (int i = 0; i <= 64; ++i) {
        const double l = Luma(HeatmapColor(i / 64.0));
        CHECK(l > last);
        last = l;
    }
    CHECK(HeatmapColor(-1.0) == HeatmapColor(0.0));
    CHECK(HeatmapColor(7.0) == HeatmapColor(1.0));
}

TEST_CASE("Heatmap layout: picture, colour bar and ticks", "[metrics]") {
    const int W = 33, H = 20;
    const Image ref = Constant(W, H, Rgb(1.0f));
    Image test = ref;
    for (int x = 0; x < W; ++x) test.at(x, 0) = Rgb(1.0f + 0.5f * float(x) / (W - 1));
    std::vector<std::uint8_t> mask(std::size_t(W * H), 1);
    mask[std::size_t(W * 5 + 3)] = 0;
    int w = 0, h = 0;
    double scale = 0.5;  // given: kept
    const std::vector<std::uint8_t> rgb = ErrorHeatmap(test, ref, w, h, &scale, &mask);
    REQUIRE(w == W);
    REQUIRE(h > H + 6);
    REQUIRE(rgb.size() == std::size_t(w * h * 3));
    CHECK(scale == 0.5);
    auto at = [&](int x, int y) {
        const std::size_t o = (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
        return std::array<std::uint8_t, 3>{rgb[o], rgb[o + 1], rgb[o + 2]};
    };
    // Row 0 runs from zero error to the full scale; other rows show zero error.
    CHECK(at(0, 0) == HeatmapColor(0.0));
    CHECK(at(W - 1, 0) == HeatmapColor(1.0));
    CHECK(at(5, 10) == HeatmapColor(0.0));
    CHECK(at(3, 5) == std::array<std::uint8_t, 3>{128, 128, 128});  // masked out
    // Find the colour bar: the first row below the picture whose left end is the ramp's start.
    int bar = -1;
    for (int y = H; y < h && bar < 0; ++y)
        if (at(0, y) == HeatmapColor(0.0) && at(W - 1, y) == HeatmapColor(1.0)) bar = y;
    REQUIRE(bar > H);
    int tick_row = -1;
    for (int y = bar; y < h && tick_row < 0; ++y)
        if (!(at(0, y) == HeatmapColor(0.0))) tick_row = y;
    REQUIRE(tick_row > bar);
    // Tick marks at 0, 25, 50, 75 and 100 % of the width, background in between.
    const std::array<std::uint8_t, 3> tick = at(0, tick_row);
    for (int k = 0; k <= 4; ++k) CHECK(at(int(std::lround(0.25 * k * (W - 1))), tick_row) == tick);
    CHECK(!(at(4, tick_row) == tick));
    CHECK(!(at(20, tick_row) == tick));

    // Automatic scale: the 99th percentile of the per-pixel errors, here 0.5 · 32/32 ... > 0.
    double auto_scale = 0;
    ErrorHeatmap(test, ref, w, h, &auto_scale);
    CHECK(auto_scale > 0);
    CHECK(auto_scale <= 0.5 + 1e-6);
    double zero_scale = 0;
    ErrorHeatmap(ref, ref, w, h, &zero_scale);
    CHECK(zero_scale == Approx(1e-6));
}
