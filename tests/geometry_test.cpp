// Geometry (lib/geometry): the ear clipper that triangulates every input polygon with more
// than four corners or a non-convex outline, against areas and windings known in closed form.

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "geometry/triangulate.h"
#include "geometry/vec.h"

using namespace wavelux;

namespace {
// Σ over the triangles of their vector areas, and the sum of their (unsigned) areas.
struct Covered {
    Vec3 vector_area;
    double area = 0;
    std::size_t triangles = 0;
};
Covered Cover(const std::vector<Vec3>& p) {
    Covered c;
    for (const auto& t : Triangulate(p)) {
        const Vec3 a = Cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]) * 0.5;
        c.vector_area += a;
        c.area += Length(a);
        ++c.triangles;
    }
    return c;
}
}  // namespace

TEST_CASE("triangulation: convex and non-convex polygons are covered exactly once",
          "[geometry]") {
    // A regular 12-gon of circumradius 1 (area 3) and an L-shaped hexagon of area 3: n − 2
    // triangles whose areas add up to the polygon's, all wound like it (their vector areas add
    // up to the same total, so none is flipped or overlapping).
    std::vector<Vec3> dodecagon;
    for (int i = 0; i < 12; ++i)
        dodecagon.push_back({std::cos(i * M_PI / 6), std::sin(i * M_PI / 6), 0.0});
    const Covered d = Cover(dodecagon);
    CHECK(d.triangles == 10);
    CHECK(d.area == Approx(3.0).epsilon(1e-12));
    CHECK(d.vector_area.z == Approx(3.0).epsilon(1e-12));
    const std::vector<Vec3> ell{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    const Covered l = Cover(ell);
    CHECK(l.triangles == 4);
    CHECK(l.area == Approx(3.0).epsilon(1e-12));
    CHECK(l.vector_area.z == Approx(3.0).epsilon(1e-12));
}

TEST_CASE("triangulation: a hole joined by a seam is left open", "[geometry]") {
    // A 4 × 4 square with a 2 × 2 square hole, the hole joined to the outline by a seam (the
    // edge (0,0)–(1,1) walked both ways, as MGF writes holes): area 16 − 4 = 12.
    const std::vector<Vec3> holed{{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 0},
                                  {1, 1, 0}, {1, 3, 0}, {3, 3, 0}, {3, 1, 0}, {1, 1, 0}};
    const Covered h = Cover(holed);
    CHECK(h.area == Approx(12.0).epsilon(1e-12));
    CHECK(h.vector_area.z == Approx(12.0).epsilon(1e-12));
}

TEST_CASE("triangulation: degenerate polygons give no triangles, collinear corners none",
          "[geometry]") {
    // Collinear points, a bow-tie of zero vector area, and a square with a corner on an edge.
    CHECK(Triangulate({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}}).empty());
    const Covered bow = Cover({{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}});
    CHECK(std::abs(bow.vector_area.z) < 1e-12);
    CHECK(bow.triangles == 0);
    const Covered edge = Cover({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}});
    CHECK(edge.area == Approx(4.0).epsilon(1e-12));
    CHECK(edge.triangles == 3);
    // Non-finite input ends without reading past the polygon.
    const std::vector<Vec3> bad{{0, 0, 0}, {NAN, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    CHECK_NOTHROW(Triangulate(bad));
}
