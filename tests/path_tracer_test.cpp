// The reference path tracer against closed forms: the furnace (every bounce, Russian roulette
// and both halves of the MIS estimator must be unbiased), direct light from a small and a large
// square (Lambert's point-to-polygon form factor), sidedness, determinism across thread counts,
// settings errors and cancellation.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "kernel/kernel.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "render/path_tracer.h"
#include "scene/loader.h"
#include "test_util.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/parallel.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// Agreement of an image with per-pixel expected values, in units of the estimated standard
// errors. Pixels use independent random streams, so the variances of their means add up: the
// image mean of N pixels has standard error sqrt(Σ se²) / N. The channels of one pixel share
// their paths (fully correlated for grey scenes), so the mean is taken over the per-pixel channel
// average, whose standard error is at most the average of the channel errors.
struct Agreement {
    double mean = 0;          // mean of the checked pixels (channel average)
    double expected = 0;      // mean of their expected values
    double mean_error = 0;    // standard error of `mean`
    double worst_z = 0;       // max |value − expected| / se over pixel channels
    double worst_rel = 0;     // max |value − expected| / expected over pixel channels
    std::size_t checked = 0;  // pixels checked
};

// `expected(x, y)` returns the expected pixel value, or a negative number to skip the pixel.
template <typename Expected>
Agreement Compare(const Image& image, const Image& error, Expected expected) {
    Agreement a;
    double sum = 0, sum_expected = 0, sum_var = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const double e = expected(x, y);
            if (e < 0) continue;
            double value = 0, se_avg = 0;
            for (int c = 0; c < 3; ++c) {
                const double v = image.at(x, y)[c];
                const double se = error.at(x, y)[c];
                REQUIRE(se > 0);
                a.worst_z = std::max(a.worst_z, std::abs(v - e) / se);
                if (e > 0) a.worst_rel = std::max(a.worst_rel, std::abs(v - e) / e);
                value += v / 3;
                se_avg += se / 3;
            }
            sum += value;
            sum_expected += e;
            sum_var += se_avg * se_avg;
            ++a.checked;
        }
    }
    REQUIRE(a.checked > 0);
    a.mean = sum / double(a.checked);
    a.expected = sum_expected / double(a.checked);
    a.mean_error = std::sqrt(sum_var) / double(a.checked);
    return a;
}

Camera MakeCamera(Vec3 eye, Vec3 target, Vec3 up, double fov, int w, int h) {
    Camera c;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.fov_deg = fov;
    c.width = w;
    c.height = h;
    return c;
}

// A closed box, every wall ρ = 0.5 and L_e = 1, seen from inside.
Scene FurnaceScene() {
    Scene s;
    s.AddMaterial(test::MakeMaterial("wall", 0.5f, 1.0f));
    test::AddClosedBox(s, {0, 0, 0}, {1, 1.5, 2}, 0);
    s.Finalize();
    return s;
}

// A square emitter of side `side` (ρ = 0, L_e = 1) at height `height` facing down onto a large
// receiver (ρ = 0.5) facing up. No other surfaces: light reflected by the receiver either
// escapes or is absorbed by the black emitter, so there is no interreflection.
Scene DirectLightScene(double side, double height) {
    Scene s;
    const auto rec = s.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto light = s.AddMaterial(test::MakeMaterial("light", 0.0f, 1.0f));
    const double r = 4.0, h = 0.5 * side;
    s.AddPolygon({{-r, -r, 0}, {r, -r, 0}, {r, r, 0}, {-r, r, 0}}, rec, "receiver",
                 {"test", 0, {}});
    // Counter-clockwise seen from below: the front normal points down (−z).
    s.AddPolygon({{-h, -h, height}, {-h, h, height}, {h, h, height}, {h, -h, height}}, light,
                 "light", {"test", 0, {}});
    s.Finalize();
    return s;
}

class CancelImmediately final : public Interrupter {
  public:
    bool Progress(double) override { return false; }
};

}  // namespace

TEST_CASE("Reference furnace: every pixel is L_e / (1 - rho)", "[reference]") {
    // Inside a closed box whose walls all have ρ = 0.5 and L_e = 1 the radiance is L_e/(1−ρ) = 2
    // everywhere, in every direction. Every wall is both an emitter and a reflector, so NEE, the
    // MIS-weighted emission found by BSDF sampling, and Russian roulette (from bounce 3, paths
    // reach tens of bounces) all enter; the image is only right on average if each of them is
    // unbiased. The truncation at max_depth = 64 leaves 2·0.5^64, far below the noise.
    // Bounds: the image mean of N = 32·32 independent pixels has standard error sqrt(Σ se²)/N;
    // an unbiased estimator lands within 4 of them except with probability ~6e-5.
    // Per pixel, the studentized mean (value − 2)/se is not quite normal: roulette makes the
    // path values skewed (a rare surviving path carries 1/q times the throughput), so a pixel
    // that happens to draw few long paths has both a low mean and a low sample variance, which
    // gives a heavy lower tail at small spp (at 64 spp, |z| > 5 occurs in ~1e-3 of the pixels).
    // With 1024 paths per pixel the tail is close to normal again (measured over 10 seeds of
    // 256 pixels: |z| > 4 in 4e-4 of the pixels, never > 5), so 5 standard errors fail with
    // probability well below 1 % per image. The seed is fixed, so the test is deterministic.
    const Scene scene = FurnaceScene();
    const Visibility vis(scene);
    const Camera cam = MakeCamera({0.5, 0.75, 1.0}, {0.9, 0.6, 2.0}, {0, 1, 0}, 100, 32, 32);
    ReferenceSettings rs;
    rs.spp = 1024;
    rs.seed = 7;
    Image error;
    const Image image = RenderReference(scene, vis, cam, rs, nullptr, &error);
    REQUIRE(image.width == 32);
    REQUIRE(error.height == 32);
    const Agreement a = Compare(image, error, [](int, int) { return 2.0; });
    INFO("furnace mean " << a.mean << " ± " << a.mean_error << ", worst pixel " << a.worst_z
                         << " standard errors, worst relative " << a.worst_rel);
    CHECK(std::abs(a.mean - 2.0) <= 4 * a.mean_error);
    CHECK(a.worst_z <= 5.0);
    // The bound is meaningful: 4 standard errors are below 0.5 % of the value.
    CHECK(4 * a.mean_error < 0.01);
}

TEST_CASE("Reference furnace without Russian roulette agrees", "[reference]") {
    // Same closed form with roulette disabled (rr_depth = max_depth): the mean must not move.
    const Scene scene = FurnaceScene();
    const Visibility vis(scene);
    const Camera cam = MakeCamera({0.5, 0.75, 1.0}, {0.2, 1.0, 0.0}, {0, 1, 0}, 90, 16, 16);
    ReferenceSettings rs;
    rs.spp = 32;
    rs.max_depth = 40;
    rs.rr_depth = 40;
    Image error;
    const Image image = RenderReference(scene, vis, cam, rs, nullptr, &error);
    const Agreement a = Compare(image, error, [](int, int) { return 2.0; });
    INFO("mean " << a.mean << " ± " << a.mean_error);
    CHECK(std::abs(a.mean - 2.0) <= 4 * a.mean_error);
    CHECK(a.worst_z <= 5.0);
}

TEST_CASE("Reference direct light matches rho L_e F_point", "[reference]") {
    // A camera pixel seeing receiver point y shows L(y) = ρ/π · L_e · ∫ cosθ_y cosθ_x / r² dA_x
    // = ρ L_e F(y) with F Lambert's one-sided point-to-polygon form factor. The pixel is the box
    // filter of that over its footprint; the expected value integrates F on a 6×6 sub-grid of
    // the pixel (F is smooth at this scale; the quadrature error is far below the noise).
    // A small light (side 0.1 at height 1) tests NEE, where BSDF sampling almost never finds
    // the light; a large one (side 3 at height 0.25) is where BSDF sampling carries the
    // estimate near the edges. Both must agree with the closed form within the same bounds as
    // the furnace.
    const double side = GENERATE(0.1, 3.0);
    const double height = side < 1 ? 1.0 : 0.25;
    const Scene scene = DirectLightScene(side, height);
    const Visibility vis(scene);
    // Looking down at the receiver: for the small light from beside it (out of view), for the
    // large one from outside its footprint, just under its plane, towards its edge, where the
    // form factor falls off fastest (pixels that see the light itself or the sky are skipped).
    const Camera cam = side < 1
                           ? MakeCamera({0.0, -1.2, 0.6}, {0.0, 0.0, 0.0}, {0, 0, 1}, 30, 16, 16)
                           : MakeCamera({0.0, -2.5, 0.2}, {0.0, -1.5, 0.0}, {0, 0, 1}, 30, 16, 16);
    ReferenceSettings rs;
    rs.spp = 1024;
    rs.seed = 3;
    Image error;
    const Image image = RenderReference(scene, vis, cam, rs, nullptr, &error);

    const Polygon& light = scene.surfaces[1].shape;
    REQUIRE(scene.surfaces[1].normal.z < -0.99);
    const CameraRays rays(cam);
    constexpr int kSub = 6;
    const double rho = 0.5, le = 1.0;
    auto expected = [&](int x, int y) {
        double sum = 0;
        for (int j = 0; j < kSub; ++j) {
            for (int i = 0; i < kSub; ++i) {
                std::uint32_t s = 0;
                Vec3 p;
                const Vec3 dir = rays.Direction(x + (i + 0.5) / kSub, y + (j + 0.5) / kSub);
                if (!ResolveVisibleSurface(scene, vis, rays.eye(), dir, &s, &p) || s != 0)
                    return -1.0;  // skip pixels that do not see only the receiver
                p.z = 0;
                sum += rho * le * PointToPolygonFormFactorOneSided(p, {0, 0, 1}, light);
            }
        }
        return sum / (kSub * kSub);
    };
    const Agreement a = Compare(image, error, expected);
    INFO("light side " << side << ": mean " << a.mean << " expected " << a.expected << " ± "
                       << a.mean_error << ", worst z " << a.worst_z << ", worst rel "
                       << a.worst_rel);
    CHECK(a.checked >= 16 * 16 / 2);
    CHECK(std::abs(a.mean - a.expected) <= 4 * a.mean_error);
    CHECK(a.worst_z <= 5.0);
    CHECK(a.mean_error < 0.01 * a.expected);
}

TEST_CASE("Reference sidedness: one-sided surfaces are black from behind", "[reference]") {
    // An emitting square facing +z, seen from below (its back) and from above (its front); as a
    // two-sided material the back copy emits too.
    for (const bool two_sided : {false, true}) {
        Scene s;
        Material m = test::MakeMaterial("light", 0.0f, 3.0f);
        m.two_sided = two_sided;
        const auto mat = s.AddMaterial(m);
        s.AddPolygon({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, mat, "light",
                     {"test", 0, {}});
        s.Finalize();
        const Visibility vis(s);
        ReferenceSettings rs;
        rs.spp = 4;
        const Camera above = MakeCamera({0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 20, 4, 4);
        const Camera below = MakeCamera({0, 0, -2}, {0, 0, 0}, {0, 1, 0}, 20, 4, 4);
        const Image front = RenderReference(s, vis, above, rs, nullptr);
        const Image back = RenderReference(s, vis, below, rs, nullptr);
        for (const Rgb& p : front.pixels) CHECK(p.r == Approx(3.0f));
        for (const Rgb& p : back.pixels) CHECK(p.r == Approx(two_sided ? 3.0f : 0.0f));
    }
}

TEST_CASE("Reference is deterministic across thread counts", "[reference]") {
    Scene scene = LoadScene("builtin:cornell");
    const Visibility vis(scene);
    Camera cam = scene.camera;
    cam.width = 40;
    cam.height = 24;  // not a multiple of the tile size
    ReferenceSettings rs;
    rs.spp = 5;  // not a square: a random subset of a 3×2 stratum grid
    rs.seed = 11;
    Image e1, e2;
    Image one, two;
    {
        const ThreadLimit limit(1);
        one = RenderReference(scene, vis, cam, rs, nullptr, &e1);
    }
    {
        const ThreadLimit limit(2);
        two = RenderReference(scene, vis, cam, rs, nullptr, &e2);
    }
    REQUIRE(one.pixels.size() == two.pixels.size());
    CHECK(std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(Rgb)) == 0);
    CHECK(std::memcmp(e1.pixels.data(), e2.pixels.data(), e1.pixels.size() * sizeof(Rgb)) == 0);
    double sum = 0;
    for (const Rgb& p : one.pixels) sum += p.Average();
    CHECK(sum > 0);
    rs.seed = 12;
    const Image other = RenderReference(scene, vis, cam, rs, nullptr);
    CHECK(std::memcmp(one.pixels.data(), other.pixels.data(), one.pixels.size() * sizeof(Rgb)) !=
          0);
}

TEST_CASE("Reference rejects bad settings and honours cancellation", "[reference]") {
    const Scene scene = FurnaceScene();
    const Visibility vis(scene);
    const Camera cam = MakeCamera({0.5, 0.75, 1.0}, {0.5, 0.75, 2.0}, {0, 1, 0}, 60, 8, 8);
    ReferenceSettings rs;
    rs.spp = 0;
    CHECK_THROWS_AS(RenderReference(scene, vis, cam, rs, nullptr), SettingsError);
    rs.spp = 1;
    rs.max_depth = 0;
    CHECK_THROWS_AS(RenderReference(scene, vis, cam, rs, nullptr), SettingsError);
    rs.max_depth = 4;
    rs.rr_depth = -1;
    CHECK_THROWS_AS(RenderReference(scene, vis, cam, rs, nullptr), SettingsError);
    rs.rr_depth = 3;
    Camera empty = cam;
    empty.width = 0;
    CHECK_THROWS_AS(RenderReference(scene, vis, empty, rs, nullptr), SettingsError);
    CancelImmediately cancel;
    CHECK_THROWS_AS(RenderReference(scene, vis, cam, rs, &cancel), Cancelled);
    // One path per pixel has no variance estimate: the error layer is zero.
    Image error;
    RenderReference(scene, vis, cam, rs, nullptr, &error);
    for (const Rgb& e : error.pixels) CHECK(e.IsBlack());
}
