// The reference path tracer against closed forms: the furnace (every bounce, Russian roulette
// and both halves of the MIS estimator must be unbiased), direct light from a small and a large
// square (Lambert's point-to-polygon form factor), a glossy highlight (Phong, Ward, GGX) against
// a quadrature of the BRDF over the light, sidedness, determinism across thread counts, settings
// errors and cancellation.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <vector>

#include "bsdf/brdf.h"
#include "kernel/kernel.h"
#include "reference/path_tracer.h"
#include "render/camera_rays.h"
#include "render/display.h"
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
// `shading`: the receiver's vertex normals (all equal), or zero for none.
Scene DirectLightScene(double side, double height, const Vec3& shading = {}) {
    Scene s;
    const auto rec = s.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto light = s.AddMaterial(test::MakeMaterial("light", 0.0f, 1.0f));
    const double r = 4.0, h = 0.5 * side;
    const Vec3 normals[4] = {shading, shading, shading, shading};
    s.AddPolygon({{-r, -r, 0}, {r, -r, 0}, {r, r, 0}, {-r, r, 0}}, rec, "receiver", {"test", 0, {}},
                 Length(shading) > 0 ? std::span<const Vec3>(normals) : std::span<const Vec3>{});
    // Counter-clockwise seen from below: the front normal points down (−z).
    s.AddPolygon({{-h, -h, height}, {-h, h, height}, {h, h, height}, {h, -h, height}}, light,
                 "light", {"test", 0, {}});
    s.Finalize();
    return s;
}

// The glossy floor test: a one-sided emitting square (ρ = 0, radiance kGlossyLe) of side
// kGlossyLightSide centred at (kGlossyLightX, 0, kGlossyLightZ) facing down, above a floor square
// [-1, 1]² at z = 0 facing up. With `flipped` everything is mirrored through z = 0 (light below,
// facing up) while the floor keeps facing up with a two-sided material, so the camera sees the
// floor's back copy.
constexpr double kGlossyLe = 5.0, kGlossyLightSide = 0.4, kGlossyLightX = -0.6;
constexpr double kGlossyLightZ = 1.0;

Scene GlossyFloorScene(const Material& floor_material, bool flipped) {
    Scene s;
    Material fm = floor_material;
    fm.two_sided = flipped;
    const auto floor = s.AddMaterial(fm);
    const auto light = s.AddMaterial(test::MakeMaterial("light", 0.0f, float(kGlossyLe)));
    s.AddPolygon({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, floor, "floor", {"test", 0, {}});
    const double h = 0.5 * kGlossyLightSide, x0 = kGlossyLightX - h, x1 = kGlossyLightX + h;
    if (!flipped) {
        // Counter-clockwise seen from below: the normal points down.
        const double z = kGlossyLightZ;
        s.AddPolygon({{x0, -h, z}, {x0, h, z}, {x1, h, z}, {x1, -h, z}}, light, "light",
                     {"test", 0, {}});
    } else {
        const double z = -kGlossyLightZ;
        s.AddPolygon({{x0, -h, z}, {x1, -h, z}, {x1, h, z}, {x0, h, z}}, light, "light",
                     {"test", 0, {}});
    }
    s.Finalize();
    return s;
}

// L_e ∫_light f(wi, wo) cosθ_i dω_i at floor point p (z = 0, normal +z, light above) for the
// viewer direction wo, by the midpoint rule on an n × n grid over the light square with
// dω = cosθ_x dA / r² (cosθ_x = wi.z for the downward-facing light). `f(wi, wo)` takes
// directions in world coordinates, which are a valid local frame for the isotropic lobes here.
template <typename F>
double GlossyQuadrature(const Vec3& p, const Vec3& wo, int n, F f) {
    const double a = kGlossyLightSide, da = (a / n) * (a / n);
    double sum = 0;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const Vec3 x{kGlossyLightX + ((i + 0.5) / n - 0.5) * a, ((j + 0.5) / n - 0.5) * a,
                         kGlossyLightZ};
            const Vec3 w = x - p;
            const double r2 = Dot(w, w);
            const Vec3 wi = w / std::sqrt(r2);
            sum += f(wi, wo) * wi.z * wi.z / r2 * da;
        }
    }
    return kGlossyLe * sum;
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
    // gives a heavy lower tail at small spp. With 1024 paths per pixel the tail is close to
    // normal again, so 5 standard errors per pixel fail with probability well below 1 % per
    // image. The seed is fixed, so the test is deterministic.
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

TEST_CASE("Reference glossy furnace: the constant-albedo lobe gives L_e / (1 - rho_d - rho_g)",
          "[reference][glossy][slow]") {
    // The same closed box with walls of ρ_d = 0.3 plus the constant-albedo lobe ρ_g = 0.2
    // (bsdf/brdf.h): its albedo is 0.5 toward every direction, so the radiance is again
    // L_e / (1 − 0.5) = 2 everywhere. The lobe is sampled by cosine like the diffuse part (so
    // the mixture pdf is cos/π whatever its weights), but every path weight and every NEE
    // contribution evaluates it, and MIS weighs with its Pdf(): a wrong glossy evaluation or
    // pdf moves the mean. 1024 paths per pixel on 16 × 16 pixels, the mean within 4 standard
    // errors (below 1% of the value), every pixel within 5, Russian roulette off: its skew (see
    // the furnace above) is stronger here because the throughput varies from bounce to bounce,
    // so with it the estimated standard errors understate the mean's scatter over seeds.
    Scene scene;
    Material wall = test::MakeMaterial("wall", 0.3f, 1.0f);
    wall.constant_albedo = ConstantAlbedoLobe{Rgb(0.2f)};
    scene.AddMaterial(wall);
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1.5, 2}, 0);
    scene.Finalize();
    const Visibility vis(scene);
    const Camera cam = MakeCamera({0.5, 0.75, 1.0}, {0.9, 0.6, 2.0}, {0, 1, 0}, 100, 16, 16);
    ReferenceSettings rs;
    rs.max_depth = 40;  // no roulette (see above); truncation leaves 2·0.5^40
    rs.rr_depth = 40;
    rs.spp = 1024;
    rs.seed = 11;
    Image error;
    const Image image = RenderReference(scene, vis, cam, rs, nullptr, &error);
    const Agreement a = Compare(image, error, [](int, int) { return 2.0; });
    INFO("glossy furnace mean " << a.mean << " ± " << a.mean_error << ", worst pixel " << a.worst_z
                                << " standard errors");
    CHECK(std::abs(a.mean - 2.0) <= 4 * a.mean_error);
    CHECK(a.worst_z <= 5.0);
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
    // the furnace. With a tilted shading normal n_s on the receiver (smooth shading),
    // L(y) = ρ L_e F(y, n_s): the same closed form about n_s (the light lies above the
    // geometric plane, so no direction is lost below it).
    const double side = GENERATE(0.1, 3.0);
    const bool tilted = GENERATE(false, true);
    const Vec3 shading = tilted ? Normalize(Vec3{0.4, 0.3, 1}) : Vec3{};
    const double height = side < 1 ? 1.0 : 0.25;
    const Scene scene = DirectLightScene(side, height, shading);
    REQUIRE((scene.surfaces[0].shading_normals >= 0) == tilted);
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
                sum += rho * le *
                       PointToPolygonFormFactorOneSided(p, tilted ? shading : Vec3{0, 0, 1}, light);
            }
        }
        return sum / (kSub * kSub);
    };
    const Agreement a = Compare(image, error, expected);
    INFO("light side " << side << (tilted ? ", tilted shading normal" : "") << ": mean " << a.mean
                       << " expected " << a.expected << " ± " << a.mean_error << ", worst z "
                       << a.worst_z << ", worst rel " << a.worst_rel);
    CHECK(a.checked >= 16 * 16 / 2);
    CHECK(std::abs(a.mean - a.expected) <= 4 * a.mean_error);
    CHECK(a.worst_z <= 5.0);
    CHECK(a.mean_error < 0.01 * a.expected);
}

TEST_CASE("Reference glossy highlight matches a quadrature over the light", "[reference]") {
    // Physics: the floor is the only reflector and the light (ρ = 0, one-sided, facing the
    // floor) the only emitter; the flat floor cannot see itself and light reflected towards the
    // light is absorbed by it, so the radiance leaving floor point y towards the eye is exactly
    // the single-bounce integral L(y, wo) = L_e ∫_light f(wi, wo) cosθ_i dω_i. The test
    // evaluates it independently of the path tracer: the BRDF by its closed form (Phong, Ward;
    // GGX through Brdf::Evaluate, whose formula the BRDF tests check), integrated by the
    // midpoint rule over the light square. The camera sits on the mirror direction of the
    // light's centre as seen from y = (0, 0, 0), so the pixels see the glossy highlight; its
    // field of view is narrow (each pixel sees a patch ~1.5e-3 wide), and the box filter over a
    // pixel is taken from the integral at its centre and corners (exact for a quadratic).
    // The flipped variant sees the back copy of a two-sided floor, which must use its own
    // normal and frame.
    //
    // Bounds: each path carries bounded energy (the NEE term's f, cosines and 1/p_light are
    // bounded for a light away from the floor, and the MIS weight bounds the BRDF-sampled term by
    // f·cos·p_bsdf/p_light²), so the pixel means of 16384 paths are very nearly normal and their
    // sample variances accurate; the mean over the 9 independent pixels then lies within 4
    // standard errors of its expectation except with probability ~6e-5. The deterministic part of
    // the tolerance is |Q(200) − Q(400)| (three times the midpoint rule's h² error estimate of
    // Q(400)) plus the whole box-filter correction (its own remainder is fourth order); both are
    // checked to stay below 1e-4 of the value. Seeds are fixed, so the test is deterministic.
    struct Case {
        const char* name;
        Material material;
        std::function<double(const Vec3&, const Vec3&)> f;
    };
    const double kd = 0.1;
    Material phong = test::MakeMaterial("phong", float(kd));
    phong.phong = PhongLobe{Rgb(0.8f), 20.0f};
    Material ward = test::MakeMaterial("ward", float(kd));
    ward.ward = WardLobe{Rgb(0.5f), 0.2f, 0.2f, {1, 0, 0}};
    Material ggx = test::MakeMaterial("ggx", float(kd));
    ggx.ggx = GgxLobe{Rgb(0.9f), 0.3f};
    const Brdf ggx_brdf = Brdf::Ggx(Rgb(float(kd)), Rgb(0.9f), 0.3);
    const double inv_pi = 1.0 / std::numbers::pi;
    const std::vector<Case> cases = {
        {"phong Kd=0.1 Ks=0.8 n=20", phong,
         [=](const Vec3& wi, const Vec3& wo) {
             const double cos_a = wo.z * wi.z - wo.x * wi.x - wo.y * wi.y;
             return kd * inv_pi + (cos_a > 0 ? 0.8 * 22 * 0.5 * inv_pi * std::pow(cos_a, 20) : 0);
         }},
        {"ward Kd=0.1 rho_s=0.5 alpha=0.2", ward,
         [=](const Vec3& wi, const Vec3& wo) {
             const Vec3 h = wi + wo;
             const double tan2 = (h.x * h.x + h.y * h.y) / (h.z * h.z), a2 = 0.2 * 0.2;
             return kd * inv_pi +
                    0.5 * std::exp(-tan2 / a2) * 0.25 * inv_pi / (a2 * std::sqrt(wi.z * wo.z));
         }},
        {"ggx Kd=0.1 R=0.9 alpha=0.3", ggx,
         [&](const Vec3& wi, const Vec3& wo) { return double(ggx_brdf.Evaluate(wi, wo).r); }},
    };
    const int which = GENERATE(0, 1, 2);
    const bool flipped = GENERATE(false, true);
    const Case& c = cases[std::size_t(which)];
    const Scene scene = GlossyFloorScene(c.material, flipped);
    const Visibility vis(scene);
    // The mirror image of the light's centre (kGlossyLightX, 0, kGlossyLightZ) seen from the
    // origin, twice as far away.
    const double zs = flipped ? -1.0 : 1.0;
    const Camera cam = MakeCamera({-2 * kGlossyLightX, 0, 2 * kGlossyLightZ * zs}, {0, 0, 0},
                                  {0, 0, 1}, 0.1, 3, 3);
    ReferenceSettings rs;
    rs.spp = 16384;
    rs.seed = 5 + 2 * std::uint64_t(which) + std::uint64_t(flipped);
    Image error;
    const Image image = RenderReference(scene, vis, cam, rs, nullptr, &error);

    // Expected values in the unflipped frame (the flipped scene is its mirror image). Q(u, v) is
    // the integral at the floor point seen through image position (u, v) in pixels.
    const CameraRays rays(cam);
    Vec3 eye = rays.eye();
    eye.z = std::abs(eye.z);
    double quadrature_error = 0;
    auto q = [&](double u, double v, int n, auto f) {
        Vec3 d = rays.Direction(u, v);
        d.z = -std::abs(d.z);
        const Vec3 p = eye + d * (-eye.z / d.z);
        return GlossyQuadrature(p, Normalize(eye - p), n, f);
    };
    std::vector<double> corner(16, 0.0);  // Q at the 4 × 4 pixel corners
    for (int v = 0; v <= 3; ++v)
        for (int u = 0; u <= 3; ++u) corner[std::size_t(v * 4 + u)] = q(u, v, 400, c.f);
    std::vector<double> expected(9, 0.0);
    double lambert = 0, box_correction = 0;
    for (int py = 0; py < 3; ++py) {
        for (int px = 0; px < 3; ++px) {
            const double q400 = q(px + 0.5, py + 0.5, 400, c.f);
            const double q200 = q(px + 0.5, py + 0.5, 200, c.f);
            quadrature_error = std::max(quadrature_error, std::abs(q400 - q200));
            // The pixel's box filter: for a quadratic, the mean over a square is the centre
            // value plus a third of (mean of the corners − centre).
            double corners = 0;
            for (int k = 0; k < 4; ++k)
                corners += corner[std::size_t((py + k / 2) * 4 + px + k % 2)] / 4;
            const double correction = (corners - q400) / 3;
            box_correction = std::max(box_correction, std::abs(correction));
            expected[std::size_t(py * 3 + px)] = q400 + correction;
            lambert +=
                q(px + 0.5, py + 0.5, 200, [&](const Vec3&, const Vec3&) { return kd * inv_pi; }) /
                9;
        }
    }
    const Agreement a =
        Compare(image, error, [&](int x, int y) { return expected[std::size_t(y * 3 + x)]; });
    const double tolerance = quadrature_error + box_correction;
    INFO(c.name << (flipped ? ", flipped two-sided" : "") << ": measured " << a.mean << " expected "
                << a.expected << " ± " << a.mean_error << " (se), quadrature " << quadrature_error
                << ", box correction " << box_correction << ", Lambert term alone " << lambert
                << ", worst z " << a.worst_z);
    CHECK(a.checked == 9);
    CHECK(tolerance < 1e-4 * a.expected);
    CHECK(std::abs(a.mean - a.expected) <= 4 * a.mean_error + tolerance);
    CHECK(a.worst_z <= 5.0);
    CHECK(a.mean_error < 0.01 * a.expected);
    // The highlight is mostly glossy: a tracer that dropped the lobe would miss by far more than
    // the bound.
    CHECK(a.expected - lambert > 20 * (4 * a.mean_error + tolerance));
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
