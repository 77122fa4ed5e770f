// Lightmap atlases and their baking: charts never overlap and stay on their pages, every mesh
// vertex's lightmap coordinate falls inside its own chart, a texel lookup at a vertex returns
// the vertex's own radiance (no bleeding from neighbouring charts), and the final-gather bake
// of a square under a parallel emitter matches the closed-form irradiance.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "basis/basis.h"
#include "pipeline/solve_run.h"
#include "render/conforming_mesh.h"
#include "render/lightmap_atlas.h"
#include "render/lightmap_bake.h"
#include "render/point_gather.h"
#include "scene/loader.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "util/error.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// Bilinear lookup of `page` at glTF-style texel position (x, y) (texel centres at +0.5),
// clamped at the page's border, as a GPU's linear filter.
Rgb Bilinear(const Image& page, double x, double y) {
    const double fx = x - 0.5, fy = y - 0.5;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const float ax = float(fx - x0), ay = float(fy - y0);
    auto at = [&](int i, int j) {
        return page.at(std::clamp(i, 0, page.width - 1), std::clamp(j, 0, page.height - 1));
    };
    return at(x0, y0) * ((1 - ax) * (1 - ay)) + at(x0 + 1, y0) * (ax * (1 - ay)) +
           at(x0, y0 + 1) * ((1 - ax) * ay) + at(x0 + 1, y0 + 1) * (ax * ay);
}

}  // namespace

TEST_CASE("lightmap charts are disjoint, on their pages and within the budget", "[lightmap]") {
    const Scene scene = LoadScene("builtin:cornell");
    LightmapSettings settings;
    settings.texels = 200000;
    const LightmapAtlas atlas = LayOutLightmaps(scene, settings);
    REQUIRE(atlas.charts.size() == scene.surfaces.size());
    CHECK(atlas.Texels() <= settings.texels);
    std::vector<std::vector<int>> owner;
    for (const LightmapPage& p : atlas.pages)
        owner.emplace_back(std::size_t(p.width) * std::size_t(p.height), -1);
    int overlaps = 0;
    const int g = atlas.gutter;
    for (std::size_t s = 0; s < atlas.charts.size(); ++s) {
        const LightmapChart& c = atlas.charts[s];
        REQUIRE(c.page < atlas.pages.size());
        const LightmapPage& p = atlas.pages[c.page];
        REQUIRE(c.x - g >= 0);
        REQUIRE(c.y - g >= 0);
        REQUIRE(c.x + c.width + g <= p.width);
        REQUIRE(c.y + c.height + g <= p.height);
        for (int j = c.y - g; j < c.y + c.height + g; ++j)
            for (int i = c.x - g; i < c.x + c.width + g; ++i) {
                int& o = owner[c.page][std::size_t(j) * std::size_t(p.width) + std::size_t(i)];
                if (o >= 0) ++overlaps;
                o = int(s);
            }
    }
    CHECK(overlaps == 0);
    // One density for the whole scene: a chart's texels follow its surface's size.
    const LightmapChart& floor = atlas.charts[0];
    CHECK(floor.width >= 8);
    settings.texels = 10;
    CHECK_THROWS_AS(LayOutLightmaps(scene, settings), SettingsError);
}

TEST_CASE("lightmap lookups at the mesh's vertices return their radiance", "[lightmap]") {
    // Distinct uniform radiosity per surface: a lookup that reached into a neighbouring chart
    // (bleeding) would return another surface's value.
    Scene scene = LoadScene("builtin:cornell");
    RadiositySystem system(scene, MakeBasis("haar"));
    Hierarchy& h = system.hierarchy();
    for (std::uint32_t s = 0; s < h.surface_count(); ++s)
        if (s % 3 == 0) h.Subdivide(s);
    system.SyncSolutionSize();
    for (NodeId n = 0; n < h.size(); ++n) {
        const std::uint32_t s = h.IsElement(n) ? h.Surface(n) : 0;
        for (int c = 0; c < 3; ++c) system.solution().Bc(n, c)[0] = float(1 + s + 0.25 * c);
    }
    LightmapSettings settings;
    settings.texels = 1 << 18;
    settings.spp = 1;
    const BakedLightmaps baked = BakeLightmaps(system, settings, nullptr, 1, nullptr);
    const ConformingMesh mesh = BuildConformingMesh(system, 0, nullptr);
    double worst = 0;
    int outside = 0;
    for (const ConformingMesh::Part& part : mesh.parts) {
        const LightmapChart& c = baked.atlas.charts[part.surface];
        for (std::uint32_t v = 0; v < part.vertex_count; ++v) {
            const SurfaceParameter& uv = mesh.parameters[part.first_vertex + v];
            const Vec2 t = baked.atlas.TexelPosition(part.surface, uv.u, uv.v);
            if (t.x < c.x || t.x > c.x + c.width || t.y < c.y || t.y > c.y + c.height) ++outside;
            const Rgb got = Bilinear(baked.pages[c.page], t.x, t.y);
            const Rgb want = mesh.radiance[part.first_vertex + v];
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, double(std::abs(got[ch] - want[ch]) / want[ch]));
        }
    }
    CHECK(outside == 0);
    CHECK(worst < 1e-5);
}

TEST_CASE("a lightmap baked by the final gather has the closed-form direct light", "[lightmap]") {
    // A unit square receiver (ρ = 0.5) under a parallel unit-square emitter at height 1
    // (L_e = 1, B_e = π, ρ = 0): nothing else reflects, so the receiver's radiance is
    // L(y) = ρ · B_e · F(y → emitter) / π = 0.5 · F(y), with F the point-to-polygon form factor
    // d²/(π r⁴) integrated over the emitter — here by a 400 × 400 midpoint rule, independent of
    // the gather's exact polygon formula (rule error below 1e-5). Fresh shadow rays see no
    // occluder, so each texel centre (one sample per texel) must match to float precision.
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 0.0f));
    scene.AddMaterial(test::MakeMaterial("lamp", 0.0f, 1.0f));
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0, "floor", {"test", 1, {}});
    scene.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, 1, "lamp", {"test", 2, {}});
    scene.Finalize();
    SolveSettings settings;
    settings.clustering = ClusteringMode::None;
    SolveRun run = RunSolve(std::move(scene), settings, nullptr);
    const PointGather gather(*run.system, *run.visibility, MakeFinalGatherSettings(settings));
    LightmapSettings ls;
    ls.texels = 64 * 64 * 2;
    ls.spp = 1;
    const BakedLightmaps baked = BakeLightmaps(*run.system, ls, &gather, 3, nullptr);
    const LightmapChart& c = baked.atlas.charts[0];
    REQUIRE(c.width >= 16);
    auto form_factor = [](double x, double y) {
        constexpr int n = 400;
        double sum = 0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double dx = (i + 0.5) / n - x, dy = (j + 0.5) / n - y;
                const double r2 = dx * dx + dy * dy + 1;
                sum += 1 / (std::numbers::pi * r2 * r2);
            }
        return sum / (n * n);
    };
    double worst = 0;
    for (int j = 0; j < c.height; j += 3)
        for (int i = 0; i < c.width; i += 3) {
            const double u = (i + 0.5) / c.width, v = (j + 0.5) / c.height;
            const double want = 0.5 * form_factor(u, v);
            const double got = baked.pages[c.page].at(c.x + i, c.y + j).g;
            worst = std::max(worst, std::abs(got - want) / want);
        }
    CHECK(worst < 1e-4);
    // The element bake of the same solution is piecewise: it misses the closed form by far
    // more at the receiver's corners (the reason to bake with the gather).
    const BakedLightmaps elements = BakeLightmaps(*run.system, ls, nullptr, 3, nullptr);
    const double corner = elements.pages[c.page].at(c.x, c.y).g;
    const double exact = 0.5 * form_factor(0.5 / c.width, 0.5 / c.height);
    CHECK(std::abs(corner - exact) / exact > 0.01);
}
