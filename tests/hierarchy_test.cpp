// Hierarchy and the Haar basis: lazy subdivision, parameter maps, point location, push/pull.

#include <catch2/catch.hpp>

#include "hierarchy/hierarchy.h"
#include "test_util.h"
#include "util/rng.h"

using namespace wavelux;

namespace {
Scene QuadAndTriangle() {
    Scene s;
    s.AddMaterial(test::MakeMaterial("w", 0.5f));
    s.AddPolygon({{0, 0, 0}, {2, 0, 0}, {2.5, 1, 0}, {0, 1.5, 0}}, 0, "quad", {});  // skewed quad
    s.AddPolygon({{0, 0, 1}, {1, 0, 1}, {0.2, 1, 1}}, 0, "tri", {});
    s.Finalize();
    return s;
}
}  // namespace

TEST_CASE("subdivision preserves area and geometry", "[hierarchy]") {
    const Scene scene = QuadAndTriangle();
    Hierarchy h(scene);
    for (NodeId root : {NodeId(0), NodeId(1)}) {
        h.Subdivide(root);
        const auto kids = h.Children(root);
        REQUIRE(kids.size() == 4);
        double area = 0;
        for (NodeId c : kids) {
            area += h.node(c).area;
            CHECK(h.node(c).parent == root);
            CHECK(h.node(c).level == 1);
            CHECK(h.Surface(c) == root);
        }
        CHECK(area == Approx(h.node(root).area).epsilon(1e-6));
        h.Subdivide(root);  // idempotent
        CHECK(h.Children(root).size() == 4);
    }
}

TEST_CASE("child parameter maps round-trip and locate the right leaf", "[hierarchy]") {
    const Scene scene = QuadAndTriangle();
    Hierarchy h(scene);
    // Two levels everywhere.
    for (NodeId root : {NodeId(0), NodeId(1)}) {
        h.Subdivide(root);
        const std::vector<NodeId> kids(h.Children(root).begin(), h.Children(root).end());
        for (NodeId c : kids) h.Subdivide(c);
    }
    Rng rng(2);
    for (int i = 0; i < 2000; ++i) {
        const std::uint32_t surface = i % 2;
        double u = rng.Uniform(), v = rng.Uniform();
        if (surface == 1 && u + v > 1) u = 1 - u, v = 1 - v;
        double lu = 0, lv = 0;
        const NodeId leaf = h.Locate(surface, u, v, &lu, &lv);
        CHECK(h.node(leaf).level == 2);
        // The leaf's own parameterization maps its local point back to the same position.
        const Vec3 p = scene.surfaces[surface].shape.At(u, v);
        const Vec3 q = h.shape(leaf).ToPolygon().At(lu, lv);
        CHECK(Length(p - q) < 1e-5);
        // And ToChildParameter/FromChildParameter are inverse.
        for (int c = 0; c < 4; ++c) {
            double cu = u, cv = v;
            const int count = surface == 0 ? 4 : 3;
            if (Hierarchy::ToChildParameter(count, c, cu, cv)) {
                Hierarchy::FromChildParameter(count, c, cu, cv);
                CHECK(cu == Approx(u).margin(1e-12));
                CHECK(cv == Approx(v).margin(1e-12));
            }
        }
    }
}
