// Direct display and mesh export: the continuous reconstruction reproduces uniform solutions
// exactly, stays continuous across elements of different sizes, and the PLY is well formed.

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

#include "render/display.h"
#include "render/mesh_export.h"
#include "render/solution_field.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {
struct Furnace {
    Scene scene;
    std::unique_ptr<Visibility> vis;
    std::unique_ptr<RadiositySystem> sys;
};

std::unique_ptr<Furnace> SolvedFurnace() {
    auto f = std::make_unique<Furnace>();
    f->scene.AddMaterial(test::MakeMaterial("wall", 0.5f, 1.0f));
    test::AddClosedBox(f->scene, {0, 0, 0}, {1, 1, 1}, 0);
    f->scene.camera.eye = {0.5, 0.5, 0.1};
    f->scene.camera.target = {0.5, 0.5, 1};
    f->scene.camera.fov_deg = 90;
    f->scene.camera.width = f->scene.camera.height = 24;
    f->scene.Finalize();
    f->vis = std::make_unique<Visibility>(f->scene);
    f->sys = std::make_unique<RadiositySystem>(f->scene, MakeBasis("haar"));
    return f;
}
}  // namespace

TEST_CASE("display of a uniform solution is exactly uniform", "[render]") {
    // Set B = B_e/(1−ρ) on every node by hand (the furnace answer) and look from inside: the
    // reconstruction must reproduce a constant exactly, whatever the mesh.
    auto f = SolvedFurnace();
    Hierarchy& h = f->sys->hierarchy();
    h.Subdivide(0);
    h.Subdivide(h.Children(0)[2]);
    h.Subdivide(5);
    f->sys->SyncSolutionSize();
    const float b = float(2.0 * std::numbers::pi);
    for (NodeId n = 0; n < h.size(); ++n)
        for (int c = 0; c < 3; ++c) f->sys->solution().Bc(n, c)[0] = b;
    const Image img = RenderDisplay(*f->sys, *f->vis, f->scene.camera, DisplaySettings{}, nullptr);
    for (const Rgb& p : img.pixels) CHECK(p.g == Approx(2.0).epsilon(1e-5));
}

TEST_CASE("reconstruction is continuous across a coarse–fine element boundary", "[render]") {
    // A linear ramp B = u sampled on leaves of different sizes: the smooth field must stay
    // close to the ramp and have no jumps larger than its cell size allows.
    auto f = SolvedFurnace();
    Hierarchy& h = f->sys->hierarchy();
    h.Subdivide(0);
    const NodeId fine = h.Children(0)[1];
    h.Subdivide(fine);
    f->sys->SyncSolutionSize();
    // Leaf values = ramp at the leaf centre (u along the surface's first parameter).
    for (NodeId n = 0; n < h.size(); ++n) {
        if (!h.node(n).IsLeaf() || h.Surface(n) != 0) continue;
        const Polygon p = h.shape(n).ToPolygon();
        const Vec2 uv = f->scene.surfaces[0].shape.ParameterOf(p.Centroid());
        for (int c = 0; c < 3; ++c) f->sys->solution().Bc(n, c)[0] = float(uv.x);
    }
    const SolutionField field(*f->sys);
    double worst_jump = 0;
    const int steps = 400;
    for (double v : {0.1, 0.3, 0.7}) {
        double prev = field.RadiosityAt(0, 0, v).r;
        for (int i = 1; i <= steps; ++i) {
            const double cur = field.RadiosityAt(0, double(i) / steps, v).r;
            worst_jump = std::max(worst_jump, std::abs(cur - prev));
            prev = cur;
        }
    }
    // The ramp rises by 1 over 400 steps; a discontinuity would show as a jump of ~0.25.
    CHECK(worst_jump < 0.02);
}

TEST_CASE("mesh export writes a well-formed PLY", "[render]") {
    auto f = SolvedFurnace();
    f->sys->hierarchy().Subdivide(0);
    f->sys->SyncSolutionSize();
    test::TempDir dir;
    const std::string path = dir.File("mesh.ply");
    const std::size_t faces = ExportRadianceMesh(*f->sys, path);
    CHECK(faces == 9);  // 5 whole walls + 4 children
    std::ifstream in(path, std::ios::binary);
    std::string header, line;
    while (std::getline(in, line)) {
        header += line + "\n";
        if (line == "end_header") break;
    }
    CHECK(header.find("element vertex 36") != std::string::npos);
    CHECK(header.find("element face 9") != std::string::npos);
    // Binary body: 36 vertices of 27 bytes, 9 faces of 1 + 4·4 bytes.
    const auto body_start = in.tellg();
    in.seekg(0, std::ios::end);
    CHECK(std::size_t(in.tellg() - body_start) == 36 * 27 + 9 * 17);
}
