// The conforming leaf mesh: watertight wherever the input is (no T-junction cracks inside a
// surface or between surfaces sharing an edge, under any uneven refinement), covering exactly
// the input area, with vertex radiance equal to the display's reconstruction.

#include <catch2/catch.hpp>

#include <cstring>
#include <map>
#include <numbers>

#include "basis/basis.h"
#include "render/conforming_mesh.h"
#include "render/solution_field.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "util/rng.h"

using namespace wavelux;

namespace {

// A closed room of six quads and, inside it, a closed block whose faces are each two
// triangles: both are closed surfaces, so their meshes must be closed too.
Scene RoomWithTriangulatedBlock() {
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    test::AddClosedBox(scene, {0, 0, 0}, {4, 3, 5}, 0, "room");
    for (const auto& f : test::detail::BoxFaces({1, 0.5, 1}, {2.5, 2, 3})) {
        scene.AddPolygon({f[0], f[1], f[2]}, 0, "block", {"test", 0, {}});
        scene.AddPolygon({f[0], f[2], f[3]}, 0, "block", {"test", 0, {}});
    }
    scene.Finalize();
    return scene;
}

// Splits random leaves of every surface, so neighbouring leaves (and neighbouring surfaces)
// end at different levels.
void RefineUnevenly(RadiositySystem& system, int splits_per_surface, std::uint64_t seed) {
    Hierarchy& h = system.hierarchy();
    Rng rng(seed);
    for (std::uint32_t s = 0; s < h.surface_count(); ++s) {
        for (int k = 0; k < splits_per_surface; ++k) {
            NodeId n = s;
            while (!h.node(n).IsLeaf()) {
                const auto kids = h.Children(n);
                n = kids[std::size_t(rng.Uniform() * double(kids.size()))];
            }
            if (h.node(n).level < 7) h.Subdivide(n);
        }
    }
    system.SyncSolutionSize();
}

using Key = std::array<float, 3>;
Key KeyOf(const Vec3f& p) {
    return {p.x, p.y, p.z};
}

double TriangleArea(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
    return 0.5 * Length(Cross(Vec3(b) - Vec3(a), Vec3(c) - Vec3(a)));
}

}  // namespace

TEST_CASE("the leaf mesh of closed surfaces is closed under uneven refinement", "[mesh]") {
    // Every triangle edge a → b of a closed, consistently oriented mesh is matched by exactly
    // one edge b → a of another triangle, bit for bit. A T-junction (a large leaf beside small
    // ones, or two surfaces refined differently along their shared edge) leaves an edge
    // without its twin.
    const Scene scene = RoomWithTriangulatedBlock();
    RadiositySystem system(scene, MakeBasis("haar"));
    RefineUnevenly(system, 40, 7);
    const ConformingMesh mesh = BuildConformingMesh(system, 0, nullptr);

    std::size_t leaves = 0;
    for (NodeId n = 0; n < system.hierarchy().size(); ++n)
        if (system.hierarchy().IsElement(n) && system.hierarchy().node(n).IsLeaf()) ++leaves;
    CHECK(mesh.cells == leaves);
    REQUIRE(mesh.parts.size() == scene.surfaces.size());

    std::map<std::pair<Key, Key>, int> edges;
    double area = 0, smallest = 1e30;
    for (const ConformingMesh::Part& part : mesh.parts) {
        for (std::uint64_t i = part.first_index; i < part.first_index + part.index_count; i += 3) {
            Vec3f p[3];
            for (int k = 0; k < 3; ++k) {
                REQUIRE(mesh.indices[i + k] < part.vertex_count);
                p[k] = mesh.positions[part.first_vertex + mesh.indices[i + k]];
            }
            const double a = TriangleArea(p[0], p[1], p[2]);
            area += a;
            smallest = std::min(smallest, a);
            // Wound like its surface: the triangle's normal is the surface's front normal.
            const Vec3 n = Cross(Vec3(p[1]) - Vec3(p[0]), Vec3(p[2]) - Vec3(p[0]));
            CHECK(Dot(n, scene.surfaces[part.surface].normal) > 0);
            for (int k = 0; k < 3; ++k) ++edges[{KeyOf(p[k]), KeyOf(p[(k + 1) % 3])}];
        }
    }
    int unmatched = 0, repeated = 0;
    for (const auto& [e, count] : edges) {
        if (count != 1) ++repeated;
        const auto twin = edges.find({e.second, e.first});
        if (twin == edges.end() || twin->second != 1) ++unmatched;
    }
    CHECK(repeated == 0);
    CHECK(unmatched == 0);
    // The triangles tile the surfaces: their areas add up to the input's (float positions).
    double input_area = 0;
    for (const Surface& s : scene.surfaces) input_area += s.area;
    CHECK(area == Approx(input_area).epsilon(1e-6));
    CHECK(smallest > 1e-6 * input_area / double(leaves));  // no degenerate triangles
}

TEST_CASE("the leaf mesh has the display's radiance at its vertices", "[mesh]") {
    const Scene scene = RoomWithTriangulatedBlock();
    RadiositySystem system(scene, MakeBasis("haar"));
    RefineUnevenly(system, 20, 11);
    // A radiosity varying from leaf to leaf, so the reconstruction is not trivially constant.
    Hierarchy& h = system.hierarchy();
    for (NodeId n = 0; n < h.size(); ++n) {
        const Vec3f c = h.shape(n).v[0];
        for (int ch = 0; ch < 3; ++ch)
            system.solution().Bc(n, ch)[0] = float(1 + c.x + 2 * c.y + 0.5 * ch * c.z);
    }
    const ConformingMesh mesh = BuildConformingMesh(system, 0, nullptr);
    const SolutionField field(system);
    double worst = 0;
    for (const ConformingMesh::Part& part : mesh.parts) {
        const Polygon& shape = scene.surfaces[part.surface].shape;
        for (std::uint32_t v = 0; v < part.vertex_count; ++v) {
            const Vec3f& p = mesh.positions[part.first_vertex + v];
            const Vec2 uv = shape.ParameterOf(Vec3(p));
            const Rgb expect =
                field.RadiosityAt(part.surface, uv.x, uv.y) / float(std::numbers::pi);
            const Rgb got = mesh.radiance[part.first_vertex + v];
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, double(std::abs(got[ch] - expect[ch]) / expect[ch]));
        }
    }
    // Float positions put ParameterOf() within ~1e-7 of the vertex's exact parameter.
    CHECK(worst < 1e-4);
}

TEST_CASE("a uniform solution gives every vertex the furnace radiance", "[mesh]") {
    // Closed furnace: B = B_e / (1 − ρ) everywhere; here set by hand to 2π, so L = 2 exactly
    // at every vertex, however the mesh was refined.
    const Scene scene = RoomWithTriangulatedBlock();
    RadiositySystem system(scene, MakeBasis("haar"));
    RefineUnevenly(system, 30, 3);
    for (NodeId n = 0; n < system.hierarchy().size(); ++n)
        for (int ch = 0; ch < 3; ++ch) system.solution().Bc(n, ch)[0] = float(2 * std::numbers::pi);
    const ConformingMesh mesh = BuildConformingMesh(system, 0, nullptr);
    REQUIRE(!mesh.radiance.empty());
    for (const Rgb& l : mesh.radiance) REQUIRE(l.g == Approx(2.0).epsilon(1e-6));
}

TEST_CASE("polynomial bases are meshed at the display's sub-cells", "[mesh]") {
    // Uniformly refined quads (no hanging vertices): two extra levels make 16 cells per leaf,
    // two triangles each.
    Scene scene;
    scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    test::AddClosedBox(scene, {0, 0, 0}, {1, 1, 1}, 0, "room");
    scene.Finalize();
    RadiositySystem system(scene, MakeBasis("m2"));
    for (std::uint32_t s = 0; s < 6; ++s) system.hierarchy().Subdivide(s);
    system.SyncSolutionSize();
    REQUIRE(DisplayExtraLevels(system) == 2);
    const ConformingMesh mesh = BuildConformingMesh(system, DisplayExtraLevels(system), nullptr);
    CHECK(mesh.cells == 6 * 4 * 16);
    CHECK(mesh.indices.size() == 3 * 2 * mesh.cells);
    CHECK(mesh.positions.size() == 6 * 9 * 9);  // a 9 × 9 vertex grid per face
}
