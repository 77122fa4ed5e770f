// Embree visibility: segments between surface points never hit their own surfaces, occluders
// block, batches agree with single queries, closest hits report the right surface and distance.

#include <catch2/catch.hpp>

#include <tbb/parallel_for.h>

#include "kernel/quadrature.h"
#include "scene/loader.h"
#include "test_util.h"
#include "util/rng.h"
#include "visibility/element_visibility.h"
#include "visibility/visibility.h"

using namespace wavelux;

TEST_CASE("segments between faces of a closed convex box are never blocked", "[visibility]") {
    // Inside a convex enclosure every segment between two wall points stays inside, so any
    // blocked ray would be a self-intersection at one of the ends.
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("wall", 0.5f));
    test::AddClosedBox(scene, {0, 0, 0}, {4, 3, 5}, 0);
    scene.Finalize();
    const Visibility vis(scene);
    Rng rng(3);
    std::vector<Segment> segs;
    for (int i = 0; i < 100000; ++i) {
        const auto a = rng.Next() % 6, b = rng.Next() % 6;
        if (a == b) continue;
        segs.push_back({Vec3f(scene.surfaces[a].shape.Sample(rng.Uniform(), rng.Uniform())),
                        Vec3f(scene.surfaces[b].shape.Sample(rng.Uniform(), rng.Uniform()))});
    }
    std::vector<std::uint8_t> visible(segs.size());
    vis.VisibleBatch(segs, visible);
    std::size_t blocked = 0;
    for (auto v : visible) blocked += v == 0;
    CHECK(blocked == 0);
}

TEST_CASE("an occluder blocks, batches equal single queries, threads agree", "[visibility]") {
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("w", 0.5f));
    // A unit square occluder in the plane z = 1.
    scene.AddPolygon({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, 0, "occluder", {});
    scene.Finalize();
    const Visibility vis(scene);
    CHECK_FALSE(vis.Visible({0.5, 0.5, 0}, {0.5, 0.5, 2}));
    CHECK(vis.Visible({1.5, 0.5, 0}, {1.5, 0.5, 2}));
    CHECK(vis.Visible({0.5, 0.5, 0}, {0.5, 0.5, 0.999}));  // stops short of the occluder
    Rng rng(5);
    std::vector<Segment> segs(20000);
    for (Segment& s : segs) {
        s.a = Vec3f(Vec3{2 * rng.Uniform() - 0.5, 2 * rng.Uniform() - 0.5, 0});
        s.b = Vec3f(Vec3{2 * rng.Uniform() - 0.5, 2 * rng.Uniform() - 0.5, 2});
    }
    std::vector<std::uint8_t> batch(segs.size()), parallel(segs.size());
    vis.VisibleBatch(segs, batch);
    tbb::parallel_for(std::size_t(0), segs.size(), [&](std::size_t i) {
        parallel[i] = vis.Visible(Vec3(segs[i].a), Vec3(segs[i].b)) ? 1 : 0;
    });
    std::size_t mismatches = 0, analytic_mismatches = 0;
    for (std::size_t i = 0; i < segs.size(); ++i) {
        mismatches += batch[i] != parallel[i];
        // Analytic answer: the segment crosses z = 1 at its midpoint.
        const Vec3 m = (Vec3(segs[i].a) + Vec3(segs[i].b)) * 0.5;
        const bool blocked = m.x > 0 && m.x < 1 && m.y > 0 && m.y < 1;
        const bool near_edge =
            std::min({std::abs(m.x), std::abs(m.x - 1), std::abs(m.y), std::abs(m.y - 1)}) < 1e-5;
        if (!near_edge) analytic_mismatches += (batch[i] == 0) != blocked;
    }
    CHECK(mismatches == 0);
    CHECK(analytic_mismatches == 0);
}

TEST_CASE("closest hit finds the nearest surface and resolves two-sided back copies",
          "[visibility]") {
    Scene scene;
    auto one = scene.AddMaterial(test::MakeMaterial("one", 0.5f));
    Material paper = test::MakeMaterial("paper", 0.5f);
    paper.two_sided = true;
    auto two = scene.AddMaterial(paper);
    scene.AddPolygon({{0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}}, one, "far", {});   // faces +z
    scene.AddPolygon({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, two, "near", {});  // faces +z
    scene.Finalize();
    const Visibility vis(scene);
    const RayHit hit = vis.Intersect({0.5, 0.5, 0}, {0, 0, 1});
    REQUIRE(hit.hit);
    CHECK(scene.surfaces[hit.surface].name == "near");
    CHECK(hit.t == Approx(1.0));
    CHECK(!scene.surfaces[hit.surface].back_side);  // Embree holds the front copies only
    CHECK_FALSE(vis.Intersect({5, 5, 0}, {0, 0, 1}).hit);
}

TEST_CASE("cell visibility estimates the shadowed fraction", "[visibility]") {
    // A receiver square under a half-covering occluder, source far above: about half of the
    // receiver's cells see the source. Kernel weighting leaves the expectation unchanged for a
    // distant source (all pairs have about the same kernel).
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("w", 0.5f));
    scene.AddPolygon({{-1, -1, 0.5}, {0.5, -1, 0.5}, {0.5, 2, 0.5}, {-1, 2, 0.5}}, 0, "blocker",
                     {});
    scene.Finalize();
    const Visibility vis(scene);
    const Polygon receiver = Polygon::Quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    const Polygon source =
        Polygon::Quad({0.45, 0.45, 100}, {0.45, 0.55, 100}, {0.55, 0.55, 100}, {0.55, 0.45, 100});
    std::vector<float> fractions(25);
    EstimateCellVisibility(vis, receiver, 5, source, 25 * 64, 11, fractions);
    double weighted = 0;
    std::vector<QuadraturePoint> pts;
    AppendPolygonRule(receiver, 5, pts);
    for (std::size_t q = 0; q < pts.size(); ++q) weighted += pts[q].w * fractions[q];
    CHECK(weighted == Approx(0.5).margin(0.03));
}
