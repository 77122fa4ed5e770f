// Flatland radiosity through the same hierarchy, basis, refiner and solver as 3D: segments in
// the z = 0 plane (binary trees, kernel cosθ cosθ / (2r)) against closed forms (ALGORITHMS.md
// §9): Hottel's crossed strings, the flatland furnace, push/pull on segments and h^M
// convergence of the projected irradiance.

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

#include "basis/basis.h"
#include "basis/tree_basis.h"
#include "hierarchy/hierarchy.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "scene/loader.h"
#include "solver/gather_push_pull.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "uniform_refinement.h"
#include "util/rng.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

const double kSqrt2 = std::numbers::sqrt2;
// Hottel's crossed strings for unit segments: parallel at distance 1, and perpendicular
// sharing an end point.
const double kParallel = kSqrt2 - 1;
const double kPerpendicular = 1 - kSqrt2 / 2;

// Receiver [0,1] on the x axis facing +y (ρ = 0.5); emitter (ρ = 0, L_e = 1) either parallel
// at height 1 facing −y, or on the y axis from the origin facing +x.
Scene TwoSegments(bool perpendicular) {
    Scene s;
    const auto rec = s.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = s.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    s.AddSegment({0, 0}, {1, 0}, rec, "receiver", {});
    if (perpendicular)
        s.AddSegment({0, 1}, {0, 0}, em, "emitter", {});
    else
        s.AddSegment({1, 1}, {0, 1}, em, "emitter", {});
    s.Finalize();
    return s;
}

// A closed convex room: the polygon's vertices counter-clockwise, so every wall faces in.
Scene FlatFurnace(const std::vector<Vec2>& corners, float rho, float emission) {
    Scene s;
    const auto wall = s.AddMaterial(test::MakeMaterial("wall", rho, emission));
    for (std::size_t i = 0; i < corners.size(); ++i)
        s.AddSegment(corners[i], corners[(i + 1) % corners.size()], wall,
                     "wall" + std::to_string(i), {});
    s.Finalize();
    return s;
}

struct Solved {
    Scene scene;
    std::unique_ptr<Visibility> visibility;
    std::unique_ptr<RadiositySystem> system;
    HierarchicalResult result;
};

std::unique_ptr<Solved> Solve(Scene scene, const char* basis, double eps, double min_length_rel,
                              ErrorNorm norm = ErrorNorm::Power) {
    auto s = std::make_unique<Solved>();
    s->scene = std::move(scene);
    HierarchicalSettings hs;
    hs.oracle = std::string(basis) == "haar" ? OracleKind::Bf : OracleKind::Interpolation;
    hs.norm = norm;
    hs.refine.eps = eps;
    hs.refine.min_area = min_length_rel * s->scene.TotalArea();
    hs.refine.min_visibility_area = hs.refine.min_area;
    hs.iteration.tolerance = 1e-6;
    hs.iteration.max_iterations = 500;
    s->visibility = std::make_unique<Visibility>(s->scene);
    s->system = std::make_unique<RadiositySystem>(s->scene, MakeBasis(basis));
    s->result = SolveHierarchical(*s->system, *s->visibility, hs, nullptr);
    return s;
}

// ∫ over the receiver of the point-to-segment form factor, composite Gauss (the integrand is
// smooth; graded towards u = 0 for the shared corner), divided by the receiver's length.
double IntegratedFormFactor(const Polygon& receiver, const Polygon& source) {
    const GaussRule& g = GaussLegendre(8);
    double sum = 0, lo = 0;
    for (int piece = 0; piece < 40; ++piece) {
        const double hi = std::ldexp(1.0, piece - 39);
        for (int i = 0; i < g.n; ++i) {
            const double u = lo + (hi - lo) * g.x[i];
            sum += g.w[i] * (hi - lo) *
                   PointToPolygonFormFactorOneSided(receiver.At(u, 0), receiver.Normal(), source);
        }
        lo = hi;
    }
    return sum;
}

}  // namespace

TEST_CASE("segments: length, normal (+90° about +z), parameterization, subdivision", "[flatland]") {
    const Polygon s = Polygon::Segment({1, 2, 0}, {4, 6, 0});
    CHECK(s.IsSegment());
    CHECK(s.ChildCount() == 2);
    CHECK(s.Area() == Approx(5));
    const Vec3 n = s.Normal();
    CHECK(n.x == Approx(-0.8));
    CHECK(n.y == Approx(0.6));
    CHECK(n.z == 0);
    CHECK(s.Centroid().x == Approx(2.5));
    CHECK(s.Radius() == Approx(2.5));
    const Vec3 p = s.At(0.25, 0.7);
    CHECK(p.x == Approx(1.75));
    CHECK(p.y == Approx(3));
    CHECK(s.ParameterOf(p + n * 3.0).x == Approx(0.25));
    CHECK(s.Jacobian(0.3, 0) == Approx(5));
    const auto kids = s.Subdivide();
    CHECK(kids[0].count == 2);
    CHECK(kids[1].count == 2);
    CHECK(kids[2].count == 0);
    CHECK(kids[0].Area() + kids[1].Area() == Approx(5));
    CHECK(kids[1].v[0].x == Approx(2.5));
    // Gauss rule on a segment: weights sum to the length, exact for degree 2n − 1.
    std::vector<QuadraturePoint> rule;
    AppendPolygonRule(s, 3, rule);
    REQUIRE(rule.size() == 3);
    double w = 0, m5 = 0;
    for (const QuadraturePoint& q : rule) w += q.w, m5 += q.w * std::pow(q.u, 5);
    CHECK(w == Approx(5));
    CHECK(m5 == Approx(5.0 / 6));
}

TEST_CASE("hierarchy: segments have binary trees, Locate finds the leaf", "[flatland]") {
    Scene scene = TwoSegments(false);
    Hierarchy h(scene);
    h.Subdivide(0);
    REQUIRE(h.Children(0).size() == 2);
    h.Subdivide(h.Children(0)[1]);
    double lu = 0, lv = 0;
    const NodeId leaf = h.Locate(0, 0.6, 0, &lu, &lv);
    CHECK(leaf == h.Children(h.Children(0)[1])[0]);
    CHECK(lu == Approx(0.4));  // u = 0.6: 0.2 in the right half, 0.4 in its left quarter
    CHECK(h.node(leaf).area == Approx(0.25));
    CHECK(h.Locate(0, 0.1, 0, &lu) == h.Children(0)[0]);
    CHECK(lu == Approx(0.2));
}

TEST_CASE("point-to-segment form factor integrates to Hottel's crossed strings", "[flatland]") {
    const Scene par = TwoSegments(false), perp = TwoSegments(true);
    CHECK(IntegratedFormFactor(par.surfaces[0].shape, par.surfaces[1].shape) ==
          Approx(kParallel).epsilon(1e-10));
    CHECK(IntegratedFormFactor(perp.surfaces[0].shape, perp.surfaces[1].shape) ==
          Approx(kPerpendicular).epsilon(1e-10));
    // The point value is (sin φ2 − sin φ1)/2: φ = ±atan(1/2) at the receiver's centre, and
    // from 0 to 45° at its left end.
    const Polygon& r = par.surfaces[0].shape;
    CHECK(PointToPolygonFormFactorOneSided(r.At(0.5, 0), r.Normal(), par.surfaces[1].shape) ==
          Approx(1 / std::sqrt(5.0)));
    CHECK(PointToPolygonFormFactorOneSided(r.At(0, 0), r.Normal(), par.surfaces[1].shape) ==
          Approx(kSqrt2 / 4));
    // One-sided: nothing from behind the source; the kernel integrates to the same value.
    CHECK(PointToPolygonFormFactorOneSided({0.5, 2, 0}, {0, -1, 0}, par.surfaces[1].shape) == 0);
    const Polygon& src = par.surfaces[1].shape;
    const Vec3 x = r.At(0.3, 0);
    double k = 0;
    const GaussRule& g = GaussLegendre(8);
    for (int i = 0; i < g.n; ++i)
        k += g.w[i] * src.Area() * ElementKernel(2, x, r.Normal(), src.At(g.x[i], 0), src.Normal());
    CHECK(k == Approx(PointToPolygonFormFactorOneSided(x, r.Normal(), src)).epsilon(1e-8));
    // A closed room: every point sees the walls with a total form factor of 1.
    const Scene room = FlatFurnace({{0, 0}, {2, 0}, {2, 1}, {0.5, 1.5}}, 0.5f, 1.0f);
    const Vec3 y{1.2, 0.4, 0};
    double total = 0;
    for (const Vec3& ny : {Vec3{0, 1, 0}, Normalize(Vec3{1, 1, 0})}) {
        total = 0;
        for (const Surface& s : room.surfaces) total += PointToPolygonFormFactor(y, ny, s.shape);
        CHECK(total == Approx(1).epsilon(1e-12));
    }
}

TEST_CASE("flatland visibility: segments block rays in the plane", "[flatland]") {
    Scene s;
    const auto m = s.AddMaterial(test::MakeMaterial("m", 0.5f));
    s.AddSegment({0, 0}, {1, 0}, m, "a", {});
    s.AddSegment({1, 2}, {0, 2}, m, "b", {});
    s.AddSegment({0.4, 1}, {0.6, 1}, m, "blocker", {});
    s.Finalize();
    const Visibility vis(s);
    CHECK_FALSE(vis.Visible({0.5, 0, 0}, {0.5, 2, 0}));
    CHECK(vis.Visible({0.1, 0, 0}, {0.1, 2, 0}));
    CHECK(vis.Visible({0.9, 0, 0}, {0.7, 2, 0}));
    CHECK_FALSE(vis.Visible({0.3, 0, 0}, {0.7, 2, 0}));
}

TEST_CASE("flatland form factors through the solver match Hottel's crossed strings", "[flatland]") {
    // The emitter does not reflect, so the receiver's average radiosity is ρ F B_e.
    for (const char* basis : {"haar", "f2", "m2", "m3"}) {
        for (const bool perpendicular : {false, true}) {
            const Scene scene = TwoSegments(perpendicular);
            auto s = Solve(scene, basis, 1e-4, 1e-4);
            const double be = s->system->EmittedRadiosity(1)[0];
            const double f = s->system->solution().Average(0)[0] / (0.5 * be);
            const double expected = perpendicular ? kPerpendicular : kParallel;
            INFO(basis << (perpendicular ? " perpendicular" : " parallel") << ": F " << f
                       << ", links " << s->system->links().size() << ", elements "
                       << s->system->hierarchy().size());
            CHECK(s->result.converged);
            CHECK(std::abs(f - expected) < 1e-4);
            WARN("flatland " << basis << (perpendicular ? " perpendicular" : " parallel")
                             << ": F - Hottel = " << f - expected << " ("
                             << s->system->links().size() << " links)");
        }
    }
}

TEST_CASE("flatland furnace: B = B_e / (1 − ρ) on every segment in every basis", "[flatland]") {
    const float rho = 0.5f, le = 1.0f;
    const std::vector<std::vector<Vec2>> rooms = {
        {{0, 0}, {1, 0}, {1, 1}, {0, 1}},
        {{0, 0}, {2, 0}, {2.5, 1}, {1, 2}, {-0.3, 1.2}},
    };
    for (const auto& corners : rooms) {
        for (const char* basis : {"haar", "f2", "m2", "m3"}) {
            const Scene scene = FlatFurnace(corners, rho, le);
            auto s = Solve(scene, basis, 1e-2, 1e-3, ErrorNorm::Radiance);
            const double expected = s->system->EmittedRadiosity(0)[0] / (1.0 - rho);
            INFO(basis << ", " << corners.size() << " walls, " << s->system->links().size()
                       << " links");
            CHECK(s->result.converged);
            double worst = 0;
            for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
                const double b = s->system->solution().Average(i)[0];
                INFO("segment " << i);
                CHECK(b == Approx(expected).epsilon(0.005));
                worst = std::max(worst, std::abs(b / expected - 1));
            }
            WARN("flatland furnace " << basis << ", " << corners.size()
                                     << " walls: largest segment deviation " << worst);
        }
    }
}

TEST_CASE("tree bases on segments: push reproduces the parent, pull inverts it, power is kept",
          "[flatland]") {
    Rng rng(5);
    for (const char* name : {"haar", "f2", "m2", "m3"}) {
        const TreeBasis basis(name);
        const int n = basis.size();
        INFO(name);
        REQUIRE(basis.FunctionCount(2) == basis.order());
        std::vector<float> parent(std::size_t(n), 0.0f);
        for (int k = 0; k < basis.FunctionCount(2); ++k)
            parent[std::size_t(k)] = float(rng.Uniform() * 2 - 1);
        std::vector<float> kids[2];
        for (int c = 0; c < 2; ++c) {
            kids[c].assign(std::size_t(n), 0.0f);
            basis.Push(2, c, parent, kids[c]);
            for (int t = 0; t < 20; ++t) {
                const double u = rng.Uniform();
                double pu = u, pv = 0;
                Hierarchy::FromChildParameter(2, c, pu, pv);
                CHECK(basis.Evaluate(2, kids[c], u, 0) ==
                      Approx(basis.Evaluate(2, parent, pu, 0)).margin(1e-5));
            }
        }
        const std::span<const float> spans[2] = {kids[0], kids[1]};
        const float halves[2] = {0.5f, 0.5f};
        std::vector<float> back(static_cast<std::size_t>(n));
        basis.Pull(2, spans, halves, 1.0f, back);
        for (int k = 0; k < n; ++k)
            CHECK(back[std::size_t(k)] == Approx(parent[std::size_t(k)]).margin(1e-5));
        // Unequal lengths: the pull keeps the total power Σ L·B₀.
        std::vector<float> any[2];
        const float lengths[2] = {0.7f, 1.6f};
        double power = 0;
        for (int c = 0; c < 2; ++c) {
            any[c].assign(std::size_t(n), 0.0f);
            for (int k = 0; k < basis.FunctionCount(2); ++k)
                any[c][std::size_t(k)] = float(rng.Uniform());
            power += double(lengths[c]) * any[c][0];
        }
        const std::span<const float> anys[2] = {any[0], any[1]};
        basis.Pull(2, anys, lengths, 2.3f, back);
        CHECK(back[0] * 2.3 == Approx(power).epsilon(1e-6));
    }
}

TEST_CASE("flatland: push-pull through the solver conserves power", "[flatland]") {
    // Emitted power = absorbed power in a closed flatland room with an inner obstacle.
    Scene scene;
    const auto wall = scene.AddMaterial(test::MakeMaterial("wall", 0.6f));
    const auto lamp = scene.AddMaterial(test::MakeMaterial("lamp", 0.3f, 1.0f));
    const std::vector<Vec2> room = {{0, 0}, {4, 0}, {4, 3}, {0, 3}};
    for (std::size_t i = 0; i < room.size(); ++i)
        scene.AddSegment(room[i], room[(i + 1) % 4], i == 3 ? lamp : wall,
                         "wall" + std::to_string(i), {});
    // A solid block (walls facing out, clockwise) in the middle.
    const std::vector<Vec2> block = {{1.5, 1}, {1.5, 2}, {2.5, 2}, {2.5, 1}};
    for (std::size_t i = 0; i < block.size(); ++i)
        scene.AddSegment(block[i], block[(i + 1) % 4], wall, "block" + std::to_string(i), {});
    scene.Finalize();
    for (const char* basis : {"haar", "m2"}) {
        auto s = Solve(scene, basis, 3e-3, 1e-4);
        REQUIRE(s->result.converged);
        const RadiositySystem& sys = *s->system;
        const Hierarchy& h = sys.hierarchy();
        double emitted = 0, absorbed = 0;
        for (std::uint32_t i = 0; i < h.surface_count(); ++i)
            emitted += scene.surfaces[i].area * sys.EmittedRadiosity(i)[0];
        for (NodeId n = 0; n < h.size(); ++n) {
            if (!h.node(n).IsLeaf()) continue;
            double e = 0;
            for (NodeId a = n; a != kNoNode; a = h.node(a).parent) e += sys.solution().Ec(a, 0)[0];
            absorbed += double(h.node(n).area) * (1 - sys.Reflectance(h.Surface(n))[0]) * e;
        }
        INFO(basis << ": emitted " << emitted << " absorbed " << absorbed << ", "
                   << sys.links().size() << " links");
        CHECK(absorbed == Approx(emitted).epsilon(0.005));
    }
}

TEST_CASE("flatland: wavelet bases converge like h^M on segments", "[flatland]") {
    // Receiver [0,1] facing +y; emitter parallel at height 1, offset by half its length. With
    // the receiver split uniformly into 2^L elements, each linked to the whole emitter, the
    // gathered irradiance on an element is the L² projection of the smooth point form factor
    // onto its M functions, whose error falls like h^M (h = 2^-L).
    Scene scene;
    const auto rec = scene.AddMaterial(test::MakeMaterial("receiver", 0.5f));
    const auto em = scene.AddMaterial(test::MakeMaterial("emitter", 0.0f, 1.0f));
    scene.AddSegment({0, 0}, {1, 0}, rec, "receiver", {});
    scene.AddSegment({1.5, 1}, {0.5, 1}, em, "emitter", {});
    scene.Finalize();
    const Polygon emitter = scene.surfaces[1].shape;
    const Polygon receiver = scene.surfaces[0].shape;
    double at_level2[3] = {};
    int bi = 0;
    for (const char* name : {"haar", "m2", "m3"}) {
        RadiositySystem sys(scene, MakeBasis(name));
        const Basis& basis = sys.basis();
        std::vector<NodeId> leaves{0};
        std::vector<double> log_h, log_err;
        for (int level = 1; level <= 6; ++level) {
            test::RefineAndLinkToSource(sys, leaves, 1, emitter);
            double err2 = 0;
            Rng rng(11);
            const int samples = 4096;
            for (int a = 0; a < samples; ++a) {
                const double u = rng.Uniform();
                double lu = 0;
                const NodeId leaf = sys.hierarchy().Locate(0, u, 0, &lu);
                const double value = basis.Evaluate(2, sys.solution().Ec(leaf, 0), lu, 0);
                const double exact =
                    sys.EmittedRadiosity(1)[0] *
                    PointToPolygonFormFactorOneSided(receiver.At(u, 0), receiver.Normal(), emitter);
                err2 += (value - exact) * (value - exact) / samples;
            }
            log_h.push_back(std::log(std::ldexp(1.0, -level)));
            log_err.push_back(0.5 * std::log(err2));
            if (level == 2) at_level2[bi] = std::sqrt(err2);
        }
        // Least-squares slope over levels 2..6.
        const double slope = test::LeastSquaresSlope(log_h, log_err, 1);
        INFO(name << ": slope " << slope << ", rms at h = 1/64 " << std::exp(log_err.back()));
        CHECK(std::abs(slope - basis.order()) < 0.3);
        WARN("flatland h^M: " << name << " slope " << slope);
        ++bi;
    }
    CHECK(at_level2[1] < 0.5 * at_level2[0]);
    CHECK(at_level2[2] < 0.5 * at_level2[1]);
}

TEST_CASE("flatland JSON scenes: segments, materials, checked keys", "[flatland]") {
    const test::TempDir dir;
    const std::string good = dir.Write("room.json", R"({
  "flatland": true,
  "materials": {"w": {"diffuse": 0.5}, "lamp": {"emission": 2}},
  "segments": [
    {"name": "floor", "from": [0, 0], "to": [2, 0], "material": "w"},
    {"from": [2, 0], "to": [2, 1], "material": "lamp"}
  ],
  "solver": {"basis": "m2"}
})");
    const Scene scene = LoadScene(good);
    CHECK(scene.flatland);
    REQUIRE(scene.surfaces.size() == 2);
    CHECK(scene.surfaces[0].name == "floor");
    CHECK(scene.surfaces[1].name == "segment1");
    CHECK(scene.surfaces[0].area == Approx(2));
    CHECK(scene.surfaces[0].normal.y == Approx(1));
    CHECK(scene.surfaces[1].normal.x == Approx(-1));
    CHECK(scene.Stats().segments == 2);
    CHECK(scene.Stats().emitters == 1);

    struct Bad {
        const char* json;
        const char* where;
    };
    const Bad cases[] = {
        {R"({"flatland": true, "segments": [{"from": [0, 0], "to": [1, 0], "material": "x"}]})",
         "/segments/0/material"},
        {R"({"flatland": true, "materials": {"w": {}},
             "segments": [{"from": [0, 0], "to": [1], "material": "w"}]})",
         "/segments/0/to"},
        {R"({"flatland": true, "materials": {"w": {}},
             "segments": [{"from": [0, 0], "to": [1, 0], "material": "w", "colour": 1}]})",
         "/segments/0/colour"},
        {R"({"flatland": true, "materials": {"w": {}},
             "segments": [{"from": [1, 1], "to": [1, 1], "material": "w"}]})",
         "/segments/0"},
        {R"({"flatland": true, "materials": {"w": {}}, "segments": [{"to": [1, 0], "material": "w"}]})",
         "/segments/0"},
        {R"({"materials": {"w": {}}, "segments": []})", "/segments"},
        {R"({"flatland": true, "surfaces": []})", "/surfaces"},
        {R"({"flatland": true, "materials": {}})", "segments"},
        {R"({"flatland": 1})", "/flatland"},
    };
    int i = 0;
    for (const Bad& b : cases) {
        const std::string file = dir.Write("bad" + std::to_string(i++) + ".json", b.json);
        const std::string msg = test::SceneErrorOf([&] { LoadScene(file); });
        INFO(b.json << "\n-> " << msg);
        CHECK(msg.find(b.where) != std::string::npos);
    }
}

TEST_CASE("flatland: two-sided segments and the other oracles", "[flatland][slow]") {
    // A two-sided segment gets a back copy with reversed end points (normal flipped).
    Scene s;
    Material paper = test::MakeMaterial("paper", 0.5f);
    paper.two_sided = true;
    const auto m = s.AddMaterial(paper);
    s.AddSegment({0, 0}, {1, 0}, m, "paper", {});
    s.Finalize();
    REQUIRE(s.surfaces.size() == 2);
    CHECK(s.surfaces[1].back_side);
    CHECK(s.surfaces[1].shape.v[0].x == Approx(1));
    CHECK(s.surfaces[1].normal.y == Approx(-1));
    CHECK(s.surfaces[1].area == Approx(1));

    // The variation and form-factor oracles refine segments as well.
    for (const OracleKind oracle : {OracleKind::Variation, OracleKind::FormFactor}) {
        for (const bool perpendicular : {false, true}) {
            auto solved = std::make_unique<Solved>();
            solved->scene = TwoSegments(perpendicular);
            HierarchicalSettings hs;
            hs.oracle = oracle;
            hs.refine.eps = 1e-4;
            hs.refine.min_area = 1e-4 * solved->scene.TotalArea();
            hs.refine.min_visibility_area = hs.refine.min_area;
            hs.iteration.tolerance = 1e-6;
            solved->visibility = std::make_unique<Visibility>(solved->scene);
            solved->system = std::make_unique<RadiositySystem>(solved->scene, MakeBasis("haar"));
            solved->result = SolveHierarchical(*solved->system, *solved->visibility, hs, nullptr);
            const double be = solved->system->EmittedRadiosity(1)[0];
            const double f = solved->system->solution().Average(0)[0] / (0.5 * be);
            INFO(ToString(oracle) << (perpendicular ? " perpendicular" : " parallel") << ": F "
                                  << f);
            CHECK(std::abs(f - (perpendicular ? kPerpendicular : kParallel)) < 1e-4);
        }
    }
}
