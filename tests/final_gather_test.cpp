// Final gather against closed forms: the furnace image, and Lambert's point form factor on the
// two-square scene.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "bsdf/brdf.h"
#include "kernel/kernel.h"
#include "metrics/image_metrics.h"
#include "pipeline/solve_run.h"
#include "reference/path_tracer.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "render/final_gather.h"
#include "scene/loader.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {
SolveRun SolveScene(Scene scene, double eps, ErrorNorm norm) {
    SolveSettings settings;
    settings.norm = norm;
    settings.eps = eps;
    settings.tolerance = 1e-6;
    return RunSolve(std::move(scene), settings, nullptr);
}
Scene FurnaceScene() {
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("wall", 0.5f, 1.0f));
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1.5, 2}, 0);
    scene.camera.eye = {0.5, 0.75, 0.2};
    scene.camera.target = {0.3, 0.5, 2};
    scene.camera.fov_deg = 100;
    scene.camera.width = scene.camera.height = 32;
    scene.Finalize();
    return scene;
}

double WorstFurnacePixel(const Image& image) {
    double worst = 0;
    for (const Rgb& p : image.pixels) worst = std::max(worst, std::abs(p.g / 2.0 - 1));
    return worst;
}
}  // namespace

TEST_CASE("furnace: the final gather is exact for the exact solution", "[gather]") {
    // Every pixel re-gathers all its links with Lambert's exact point form factors, which sum
    // to 1 over the hemisphere of a closed box: given the furnace answer B = B_e/(1−ρ) on every
    // node, each pixel must show L_e/(1−ρ) = 2 (up to the float couplings), whatever the links.
    SolveRun s = SolveScene(FurnaceScene(), 1e-2, ErrorNorm::Radiance);
    const float b = float(2.0 * std::numbers::pi);
    for (float& v : s.system->solution().B) v = b;
    FinalGatherSettings gs;
    gs.sources = GatherSources::All;
    gs.spp = 1;
    const FinalGatherImages img =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr);
    const double worst = WorstFurnacePixel(img.image);
    INFO("largest pixel deviation " << worst);
    CHECK(worst < 0.005);
}

TEST_CASE("furnace: final gather of the solved system", "[gather][slow]") {
    // End to end, the pixel values inherit the element errors of the Haar solution, averaged
    // over the hemisphere by the gather, so the deviation shrinks with ε. This checks ε = 5e-3
    // (bf oracle, radiance norm) against a 2% bound on the largest pixel deviation; finer ε
    // is too slow for a unit test.
    SolveRun s = SolveScene(FurnaceScene(), 5e-3, ErrorNorm::Radiance);
    FinalGatherSettings gs;
    gs.sources = GatherSources::All;
    gs.spp = 1;
    const FinalGatherImages img =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr);
    const double worst = WorstFurnacePixel(img.image);
    WARN("furnace gather at eps 5e-3: largest pixel deviation " << worst);
    CHECK(worst < 0.02);
}

TEST_CASE("two squares: gathered radiance matches ρ F_point L_e", "[gather]") {
    // An emitter (L_e = 1, ρ = 0) above a receiver (ρ = 0.5): the receiver's radiance at y is
    // exactly ρ · F(y → emitter) · L_e with Lambert's point-to-polygon form factor. With vertex
    // normals on the receiver (smooth shading) the gather takes the irradiance about the
    // interpolated normal n_s(y): ρ · F(y, n_s(y) → emitter) · L_e; here the four normals differ,
    // so n_s varies across the receiver as its bilinear interpolation.
    const bool smooth = GENERATE(false, true);
    Scene scene;
    const auto rec = scene.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = scene.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    const Vec3 normals[4] = {Normalize(Vec3{-0.3, -0.2, 1}), Normalize(Vec3{0.4, -0.1, 1}),
                             Normalize(Vec3{0.2, 0.3, 1}), Normalize(Vec3{-0.1, 0.5, 1})};
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, rec, "receiver", {},
                     smooth ? std::span<const Vec3>(normals) : std::span<const Vec3>{});
    scene.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, em, "emitter", {});
    // A camera below the emitter looking straight down at the receiver.
    scene.camera.eye = {0.5, 0.5, 0.9};
    scene.camera.target = {0.5, 0.5, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 50;
    scene.camera.width = scene.camera.height = 16;
    scene.Finalize();
    SolveRun s = SolveScene(std::move(scene), 1e-3, ErrorNorm::Power);
    FinalGatherSettings gs;
    gs.spp = 16;  // 4×4 strata, matching the 4×4 sub-points of the expected value
    const FinalGatherImages img =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr);
    const Polygon emitter = s.scene.surfaces[1].shape;
    double worst = 0;
    // The pixel centre's ray hits the receiver at a known point: invert the pinhole.
    const double t = std::tan(0.5 * 50 * std::numbers::pi / 180);
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            // The 4×4 stratified samples are jittered inside their strata; compare with the form
            // factor averaged over the stratum centres.
            double f = 0;
            for (int k = 0; k < 16; ++k) {
                const double px = x + (k % 4 + 0.5) / 4, py = y + (k / 4 + 0.5) / 4;
                const double sx = (2 * px / 16 - 1) * t, sy = (1 - 2 * py / 16) * t;
                // forward (0,0,−1), up (0,1,0), right = forward × up = (1,0,0)
                const Vec3 hit{0.5 + 0.9 * sx, 0.5 + 0.9 * sy, 0};
                // The bilinear interpolation of the vertex normals at hit = (u, v, 0).
                const double u = hit.x, v = hit.y;
                const Vec3 ns =
                    smooth
                        ? Normalize(normals[0] * ((1 - u) * (1 - v)) + normals[1] * (u * (1 - v)) +
                                    normals[2] * (u * v) + normals[3] * ((1 - u) * v))
                        : Vec3{0, 0, 1};
                f += PointToPolygonFormFactorOneSided(hit, ns, emitter) / 16;
            }
            const double expected = 0.5 * f * 1.0;
            worst = std::max(worst, std::abs(img.image.at(x, y).g / expected - 1));
        }
    }
    INFO("largest relative deviation " << worst << (smooth ? " (smooth shading)" : ""));
    // Jitter inside a stratum moves a sample by at most 1/8 pixel: well under 1% here.
    CHECK(worst < 0.01);
}

TEST_CASE("Cornell box: final gather agrees with the path tracer, display is worse at contacts",
          "[gather][slow]") {
    // Final gather against an unbiased path-traced reference of the same scene and camera
    // (64×64). The reference's per-pixel standard errors are subtracted from the squared error
    // so its noise does not count as disagreement. Pixels covering a silhouette or an emitter
    // are left out: there both images are estimates of a pixel integral over a discontinuity,
    // and their sampling noise (not the solution) would dominate the comparison.
    Scene scene = BuiltinCornellBox();
    scene.camera.width = scene.camera.height = 64;
    // The `solve` defaults.
    const SolveRun s = RunSolve(std::move(scene), SolveSettings{}, nullptr);
    FinalGatherSettings gs;
    gs.spp = 16;
    const Image emitters_only =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr).image;
    gs.sources = GatherSources::All;
    const Image gathered =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr).image;
    DisplaySettings ds;
    ds.spp = 16;
    const Image display = RenderDisplay(*s.system, *s.visibility, s.scene.camera, ds, nullptr);
    ReferenceSettings rs;
    rs.spp = 1024;
    rs.seed = 5;
    Image stderr_img;
    const Image reference =
        RenderReference(s.scene, *s.visibility, s.scene.camera, rs, nullptr, &stderr_img);

    const std::vector<std::uint8_t> interior =
        InteriorPixelMask(s.scene, *s.visibility, s.scene.camera);
    const CameraRays rays(s.scene.camera);
    std::vector<std::uint8_t> contact(reference.pixels.size(), 0);
    std::size_t contact_pixels = 0;
    for (int y = 0; y < 64; ++y) {
        for (int x = 0; x < 64; ++x) {
            // Contact: interior floor pixels within 25 units of a block's side face.
            const std::size_t i = std::size_t(y) * 64 + x;
            std::uint32_t surf = 0;
            Vec3 p;
            if (!interior[i] ||
                !ResolveVisibleSurface(s.scene, *s.visibility, rays.eye(),
                                       rays.Direction(x + 0.5, y + 0.5), &surf, &p) ||
                s.scene.surfaces[surf].name != "floor")
                continue;
            for (const Surface& b : s.scene.surfaces) {
                if (b.name.str().find("block") == std::string::npos || std::abs(b.normal.y) > 0.5)
                    continue;
                const double d = Dot(p - b.shape.v[0], b.normal);
                const Vec3 foot = p - b.normal * d;
                const Vec2 uv = b.shape.ParameterOf(foot);
                if (std::abs(d) < 25 && Length(b.shape.At(uv.x, uv.y) - foot) < 25) {
                    contact[i] = 1;
                    ++contact_pixels;
                    break;
                }
            }
        }
    }
    REQUIRE(contact_pixels > 20);
    const double gather_all =
        NoiseCorrectedRelativeRmse(gathered, reference, stderr_img, &interior);
    const double emitters_all =
        NoiseCorrectedRelativeRmse(emitters_only, reference, stderr_img, &interior);
    const double display_all =
        NoiseCorrectedRelativeRmse(display, reference, stderr_img, &interior);
    const double gather_contact =
        NoiseCorrectedRelativeRmse(gathered, reference, stderr_img, &contact);
    const double display_contact =
        NoiseCorrectedRelativeRmse(display, reference, stderr_img, &contact);
    WARN("relative RMSE vs path tracer on interior pixels: gather (all sources) "
         << gather_all << ", gather (emitters) " << emitters_all << ", display " << display_all
         << "; near contacts (" << contact_pixels << " px): gather " << gather_contact
         << ", display " << display_contact);
    CHECK(gather_all < 0.03);
    CHECK(emitters_all < display_all);
    CHECK(display_contact > gather_contact);
}

TEST_CASE("gather: a mirror-like floor shows the light's mirror image", "[gather][glossy]") {
    // A black floor (ρ_d = 0) with a Ward lobe ρ_s = 0.9, α = 0.005 (sharp: far narrower than a
    // directional bin) under a square emitter L_e = 1, facing down, at height 1; the camera
    // at height 0.5 looks straight down. A pixel whose mirrored ray hits the emitter well
    // inside it sees L = L_e ∫ f cosθ dω = L_e a(ω_o), the lobe's directional albedo toward the
    // eye (the BRDF's own Monte Carlo estimate, 10⁵ samples, is the closed form), since the
    // whole lobe lies on the emitter; a pixel whose mirrored ray misses it by more than the
    // lobe sees nothing (nothing else is in the scene). The final gather traces the sharp lobe
    // (one draw per sample, 16 samples: tolerance 2%); integrating the emitter over a grid of
    // source points instead (--specular-depth 0) cannot resolve a lobe this narrow.
    Scene scene;
    Material floor = test::MakeMaterial("floor", 0.0f);
    floor.ward = WardLobe{Rgb(0.9f), 0.005f, 0.005f, {1, 0, 0}};
    const std::uint32_t fm = scene.AddMaterial(floor);
    const std::uint32_t lm = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 1.0f));
    scene.AddPolygon({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, fm, "floor",
                     {"test", 0, {}});
    scene.AddPolygon({{-0.3, -0.3, 1}, {-0.3, 0.3, 1}, {0.3, 0.3, 1}, {0.3, -0.3, 1}}, lm, "light",
                     {"test", 0, {}});
    scene.camera.eye = {0, 0, 0.5};
    scene.camera.target = {0, 0, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 40;
    scene.camera.width = scene.camera.height = 16;
    scene.Finalize();
    SolveSettings settings;
    settings.eps = 1e-3;
    settings.transport = TransportMode::Radiance;
    const SolveRun s = RunSolve(std::move(scene), settings, nullptr);
    FinalGatherSettings gs = MakeFinalGatherSettings(settings);
    gs.spp = 16;
    const Image img =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr).image;
    gs.specular_depth = 0;
    const Image integrated =
        RenderFinalGather(*s.system, *s.visibility, s.scene.camera, gs, nullptr).image;

    const Brdf brdf = Brdf::FromMaterial(s.scene.materials[fm]);
    const CameraRays rays(s.scene.camera);
    int inside = 0, outside = 0;
    double worst_inside = 0, worst_outside = 0, worst_integrated = 0;
    for (int y = 0; y < 16; ++y) {
        for (int x = 0; x < 16; ++x) {
            const Vec3 d = Normalize(rays.Direction(x + 0.5, y + 0.5));
            const Vec3 p = rays.eye() + d * (-rays.eye().z / d.z);
            const Vec3 r{d.x, d.y, -d.z};
            const Vec3 q = p + r * (1 / r.z);  // where the mirrored ray meets z = 1
            const double reach = std::max(std::abs(q.x), std::abs(q.y));
            const double l = img.at(x, y).g;
            if (reach < 0.25) {
                const double a = brdf.DirectionalAlbedo(-d, 100000, 5 + std::uint64_t(x))[1];
                worst_inside = std::max(worst_inside, std::abs(l / a - 1));
                worst_integrated =
                    std::max(worst_integrated, std::abs(integrated.at(x, y).g / a - 1));
                ++inside;
            } else if (reach > 0.35) {
                worst_outside = std::max(worst_outside, l);
                ++outside;
            }
        }
    }
    INFO(inside << " pixels inside the image, worst relative error " << worst_inside
                << " (integrated over source points: " << worst_integrated << "); " << outside
                << " outside, brightest " << worst_outside);
    REQUIRE(inside > 20);
    REQUIRE(outside > 20);
    CHECK(worst_inside < 0.02);
    CHECK(worst_outside < 1e-3);
    CHECK(worst_integrated > 0.1);  // the test tells tracing from the grid
}
