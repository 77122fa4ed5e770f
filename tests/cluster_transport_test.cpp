// Tests of clustered transport (clustering/cluster_transport, cluster_oracle) through the core
// refiner and solver: the furnace with clusters, self-link coverage of every pair of surfaces,
// the oriented and isotropic transfer against the projected area of a cube, and agreement of
// clustered and unclustered solutions.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "basis/basis.h"
#include "bsdf/hemisphere_map.h"
#include "clustering/cluster_oracle.h"
#include "clustering/cluster_transport.h"
#include "large_scene_generator.h"
#include "oracle/link_kind_oracle.h"
#include "pipeline/solve_run.h"
#include "scene/scene.h"
#include "solver/gather_push_pull.h"
#include "solver/refiner.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "util/error.h"
#include "util/rng.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// The pipeline's settings of a solve at ε with the given clustering ("none", "isotropic" or
// "oriented"), iterated to a tight tolerance; seed 0, the refiner's own default.
SolveSettings Settings(double eps, ErrorNorm norm, const char* clustering) {
    SolveSettings s;
    s.seed = 0;
    s.norm = norm;
    s.eps = eps;
    s.tolerance = 1e-6;
    s.max_iterations = 500;
    ApplySetting(s, *FindSetting("clustering"), clustering, "clustering");
    return s;
}

// A furnace solve at `eps` (power norm): it must converge with more than `min_share` of its
// links on clusters, or the furnace would not test the cluster transfer.
SolveRun SolveFurnace(const Scene& scene, double eps, const char* transfer, double min_share) {
    SolveRun s = RunSolve(scene, Settings(eps, ErrorNorm::Power, transfer), nullptr);
    const std::size_t cluster_links = s.system->links().CountKind(LinkKind::Cluster);
    INFO(transfer << ": " << s.system->links().size() << " links, " << cluster_links
                  << " cluster links");
    CHECK(s.result.converged);
    CHECK(double(cluster_links) > min_share * double(s.system->links().size()));
    return s;
}

double Radiance(const RadiositySystem& sys, std::uint32_t surface) {
    return sys.solution().Average(surface).Average() / std::numbers::pi;
}

// An oracle that accepts every pair as it comes (error 0).
class AcceptAll final : public Oracle {
  public:
    std::string_view name() const override { return "accept-all"; }
    OracleEstimate Estimate(const RadiositySystem&, NodeId, NodeId) const override { return {}; }
};

}  // namespace

TEST_CASE("clusters: the root self-link covers every ordered pair of surfaces once",
          "[clustering]") {
    // 300 small squares on a sphere, all facing its centre: every ordered pair faces and sees
    // the other (a convex arrangement), so no pair is culled. With an oracle that accepts any
    // link, the root self-link's subdivision must produce links whose (receiver surfaces ×
    // source surfaces) products tile the set of ordered pairs i ≠ j exactly once.
    Scene scene;
    const auto mat = scene.AddMaterial(test::MakeMaterial("grey", 0.5f));
    Rng rng(std::getenv("SEED") ? std::atoi(std::getenv("SEED")) : 11);
    const int count = 300;
    for (int i = 0; i < count; ++i) {
        const double z = 2 * rng.Uniform() - 1, phi = 2 * std::numbers::pi * rng.Uniform();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 n{r * std::cos(phi), r * std::sin(phi), z};  // outward; the square faces −n
        Vec3 t, b;
        OrthonormalBasis(-n, t, b);
        const Vec3 c = n * 5.0;
        const double h = 0.05;
        scene.AddPolygon(
            {c - t * h - b * h, c + t * h - b * h, c + t * h + b * h, c - t * h + b * h}, mat, "s",
            {"test", 0, {}});
    }
    scene.Finalize();
    Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    ClusterTransport& ct = ClusterTransport::Attach(sys, {}, nullptr);
    REQUIRE(ct.cluster_count() > 10);
    const auto pairs = ct.InitialPairs(sys);
    REQUIRE(pairs.size() == 1);
    CHECK(pairs[0].first == ct.root());
    CHECK(pairs[0].second == ct.root());

    const std::unique_ptr<Oracle> oracle =
        std::make_unique<LinkKindOracle>(sys, std::make_unique<AcceptAll>(), ErrorNorm::Power);
    RefineSettings rs;
    rs.eps = 1;
    rs.visibility_rays = 4;
    Refiner refiner(sys, vis, *oracle, rs);
    const RefineStats st = refiner.LinkSurfaces(nullptr);
    INFO("links " << st.links << ", self splits " << st.split_self);
    CHECK(st.dropped_facing == 0);
    CHECK(st.dropped_invisible == 0);
    CHECK(sys.links().CountKind(LinkKind::Cluster) > 0);
    // Far fewer links than the k(k−1) pairs they stand for.
    CHECK(sys.links().size() < std::size_t(count) * (count - 1) / 4);

    const Hierarchy& h = sys.hierarchy();
    auto surfaces_below = [&](NodeId n) {
        std::vector<std::uint32_t> out;
        std::vector<NodeId> stack{n};
        while (!stack.empty()) {
            const NodeId m = stack.back();
            stack.pop_back();
            if (h.IsElement(m)) {
                out.push_back(h.Surface(m));
                continue;
            }
            for (NodeId c : h.Children(m)) stack.push_back(c);
        }
        return out;
    };
    std::vector<int> covered(std::size_t(count) * count, 0);
    for (const Link& l : sys.links().links())
        for (std::uint32_t i : surfaces_below(l.receiver))
            for (std::uint32_t j : surfaces_below(l.source)) ++covered[std::size_t(i) * count + j];
    int wrong = 0;
    for (int i = 0; i < count; ++i)
        for (int j = 0; j < count; ++j) wrong += covered[std::size_t(i) * count + j] != (i != j);
    CHECK(wrong == 0);
}

TEST_CASE("clusters: oriented and isotropic transfer from a cube match its projected area",
          "[clustering]") {
    // A small emitting cube (side a, radiance L on every face) far from a receiver square
    // that faces it. Oriented: the cube's intensity toward direction u is L times its
    // projected area a² (|u_x| + |u_y| + |u_z|), exact for a convex body. Isotropic: L times
    // the mean projected area ΣA/4 = 1.5 a² (Cauchy's formula). The irradiance at distance D
    // is I / D² (cosine 1 at the receiver). The transport's geometric term is a 128-pair
    // stratified estimate of the mean 1/r² between the ends, which varies by ±a/D ≈ 0.25%
    // over the cube, so its sampling error is about 0.25%/√128 ≈ 2e-4; the tolerance 1e-3 is
    // 5σ of that and still 70× below the 7% difference between the two models.
    const double a = 0.1, D = 40, le = 1.0;
    const Vec3 u = Normalize(Vec3{1, 2, 3});
    for (const char* transfer : {"oriented", "isotropic"}) {
        Scene scene;
        const auto em = scene.AddMaterial(test::MakeMaterial("light", 0.0f, float(le)));
        const auto rec = scene.AddMaterial(test::MakeMaterial("grey", 0.5f));
        test::AddBlock(scene, {0, 0, 0}, {a, a, a}, em, "cube");
        // A tiny receiver at centre + D u facing back toward the cube.
        const Vec3 c = Vec3{a / 2, a / 2, a / 2} + u * D;
        Vec3 t, b;
        OrthonormalBasis(-u, t, b);
        const double h = 1e-3;
        scene.AddPolygon(
            {c - t * h - b * h, c + t * h - b * h, c + t * h + b * h, c - t * h + b * h}, rec,
            "receiver", {"test", 0, {}});
        scene.Finalize();
        RadiositySystem sys(scene, MakeBasis("haar"));
        ClusterSettings cs;
        cs.transfer = test::ClusterTransferNamed(transfer);
        ClusterTransport& ct = ClusterTransport::Attach(sys, cs, nullptr);
        // The smallest cluster holding all six cube faces.
        NodeId cube = sys.hierarchy().node(0).parent;
        while (ct.info(cube).count < 6) cube = sys.hierarchy().node(cube).parent;
        REQUIRE(ct.info(cube).count == 6);
        const NodeId receiver = 6;
        std::vector<float> record(ct.RecordSize());
        ct.Couple(sys, receiver, cube, 1.0f, LinkSampling{}, record);
        Link l;
        l.receiver = receiver;
        l.source = cube;
        l.kind = LinkKind::Cluster;
        sys.links().Assign({l}, record, sys.hierarchy().size());
        GatherAll(sys);
        const double e = sys.solution().Ec(receiver, 0)[0];
        const double projected = std::string(transfer) == "oriented"
                                     ? a * a * (std::abs(u.x) + std::abs(u.y) + std::abs(u.z))
                                     : 1.5 * a * a;
        // Irradiance in radiosity units: E = L · A_proj / D² (B = πL, I = B A_proj / π).
        const double expected = le * projected / (D * D);
        INFO(transfer);
        CHECK(e == Approx(expected).epsilon(1e-3));
    }
}

TEST_CASE("clusters: furnace L = L_e / (1 − ρ) on every surface, both transfers", "[clustering]") {
    // A closed room of 216 wall patches, every surface emitting L_e and reflecting ρ: each
    // point's hemisphere sees only surfaces of radiosity B, so B = B_e / (1 − ρ) everywhere.
    // At this coarse ε (power norm) over 5% of the links (asserted) are cluster links carrying
    // the far-wall exchanges; they must deliver each receiver's share of the hemisphere exactly
    // once (the self-link tiling) with the right magnitude, as a 1% error in a surface's total
    // form factor shows as ρ/(1 − ρ) = 1 × that in its radiance. The convex room has no
    // occluders, so this checks the transfer itself (visibility is checked by agreement with
    // the unclustered solve below). Isotropic clusters are not energy-conserving for flat
    // contents, which this scene shows as well.
    const float rho = 0.5f, le = 1.0f;
    const double expected = le / (1.0 - rho);
    Scene base;
    const auto mat = base.AddMaterial(test::MakeMaterial("wall", rho, le));
    Scene scene = test::GridRoom(6, 0, mat, mat, std::move(base), 5);
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 216);
    for (const char* transfer : {"oriented", "isotropic"}) {
        const SolveRun s = SolveFurnace(scene, 1.0, transfer, 0.05);
        const std::size_t cluster_links = s.system->links().CountKind(LinkKind::Cluster);
        double worst = 0, mean = 0;
        for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
            const double d = Radiance(*s.system, i) / expected - 1;
            worst = std::max(worst, std::abs(d));
            mean += d / double(scene.surfaces.size());
        }
        WARN("furnace with " << transfer << " clusters: " << s.system->links().size() << " links ("
                             << cluster_links << " cluster), worst surface " << worst << ", mean "
                             << mean);
        if (std::string(transfer) == "oriented") {
            CHECK(worst < 0.01);
        } else {
            // Sillion's isotropic volume sends ΣA/4 of projected area in every direction; a
            // cluster of wall patches really sends its light only into the room, so about
            // half of what its links carry is missing: the model, not a tiling error, and
            // the reason oriented clusters are the default. The cluster oracle scales its
            // bound by the contents' anisotropy (3 for a flat cluster), so a finer ε removes
            // the error with the cluster links; at this coarse ε it shows. Where the contents are
            // isotropic the model conserves energy: see the furnace with a cloud of leaves below.
            CHECK(mean < -0.1);
        }
    }
}

TEST_CASE("clusters: furnace with isotropic contents holds in the mean, both transfers",
          "[clustering]") {
    // The furnace where Sillion's isotropic model is the right one: a closed room of 96 wall
    // patches around a cloud of 300 small two-sided squares ("leaves", 600 surfaces) in
    // uniformly random orientations. Every ray from a front face still ends on a front face,
    // so B = B_e / (1 − ρ) on every surface, walls and leaves. A cluster of leaves sends about
    // ΣA/4 of projected area in every direction, as the isotropic model assumes, so its
    // cluster links stay (over a third of all links at this ε, asserted) and must deliver each
    // receiver's share of the hemisphere with the right magnitude: a 1% error in a group's total
    // form factor shows as ρ/(1 − ρ) = 1 × that in its mean radiance. Each leaf receives its
    // cluster's mean irradiance through a visibility measured between cluster sample points, not
    // from the leaf itself, so a leaf shadowed by a touching neighbour gets too much and an exposed
    // one too little: the area-weighted means conserve energy (within 1%, the form-factor
    // argument above) while single leaves scatter, so their area RMS is only held below 10%.
    const float rho = 0.5f, le = 1.0f;
    const double expected = le / (1.0 - rho);
    Scene base;
    const auto wall = base.AddMaterial(test::MakeMaterial("wall", rho, le));
    Material leaf = test::MakeMaterial("leaf", rho, le);
    leaf.two_sided = true;
    const auto leaves = base.AddMaterial(leaf);
    Scene scene = test::GridRoom(4, 0, wall, wall, std::move(base), 5);
    Rng rng(11);
    const double side = 0.15;
    for (int i = 0; i < 300; ++i) {
        const double z = 2 * rng.Uniform() - 1, phi = 2 * std::numbers::pi * rng.Uniform();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Frame f = Frame::FromNormal({r * std::cos(phi), r * std::sin(phi), z});
        const Vec3 c{0.8 + 2.4 * rng.Uniform(), 0.8 + 2.4 * rng.Uniform(),
                     0.8 + 2.4 * rng.Uniform()};
        const Vec3 u = f.s * (side / 2), v = f.t * (side / 2);
        scene.AddPolygon({c - u - v, c + u - v, c + u + v, c - u + v}, leaves,
                         "leaf" + std::to_string(i), {"test", 0, {}});
    }
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 696);
    for (const char* transfer : {"oriented", "isotropic"}) {
        const SolveRun s = SolveFurnace(scene, 0.1, transfer, 1.0 / 3);
        const std::size_t cluster_links = s.system->links().CountKind(LinkKind::Cluster);
        double area[2] = {0, 0}, mean[2] = {0, 0}, square[2] = {0, 0};
        for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
            const double d = Radiance(*s.system, i) / expected - 1, a = scene.surfaces[i].area;
            const int g = scene.surfaces[i].material == wall ? 0 : 1;
            area[g] += a;
            mean[g] += a * d;
            square[g] += a * d * d;
        }
        const double wall_mean = mean[0] / area[0], leaf_mean = mean[1] / area[1];
        const double leaf_rms = std::sqrt(square[1] / area[1]);
        WARN("furnace cloud, " << transfer << " clusters: " << s.system->links().size()
                               << " links (" << cluster_links << " cluster); mean error walls "
                               << wall_mean << ", leaves " << leaf_mean << ", leaf RMS "
                               << leaf_rms);
        CHECK(std::abs(wall_mean) < 0.01);
        CHECK(std::abs(leaf_mean) < 0.01);
        CHECK(leaf_rms < 0.1);
    }
}

TEST_CASE("clusters: clustered and unclustered solutions agree per surface at a fine eps",
          "[clustering][slow]") {
    // A room of 150 grey wall patches lit by its centre ceiling patch, with 8 coloured blocks
    // (occluders: shadows, contacts). The cluster approximation (one direction per link, one
    // visible fraction spread over its surfaces) is only accepted where the oracle bounds its
    // transfer below ε, so at a fine ε every surface's radiance must match the unclustered
    // solve (same element oracle, same ε) within 2%. Isotropic clusters give light to block
    // faces turned away from the source (that is the model); the cluster oracle counts the
    // contents' anisotropy as model error and refines such links away, which brings them
    // within the same 2%; without the anisotropy term they fail it.
    Scene base;
    const auto wall = base.AddMaterial(test::MakeMaterial("wall", 0.6f));
    const auto block = base.AddMaterial(test::MakeMaterial("block", 0.4f));
    Scene scene = test::GridRoom(5, 8, wall, block, std::move(base), 9);
    const auto light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 10.0f));
    for (Surface& surface : scene.surfaces)
        if (surface.name.str() == "y1_12") surface.material = light;
    scene.Finalize();
    REQUIRE(scene.surfaces.size() == 198);
    const SolveRun reference =
        RunSolve(scene, Settings(1e-4, ErrorNorm::Radiance, "none"), nullptr);
    for (const char* transfer : {"oriented", "isotropic"}) {
        const SolveRun s = RunSolve(scene, Settings(1e-4, ErrorNorm::Radiance, transfer), nullptr);
        double worst = 0;
        std::uint32_t worst_surface = 0;
        for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
            const double ref = Radiance(*reference.system, i);
            if (ref <= 0) continue;
            const double d = std::abs(Radiance(*s.system, i) / ref - 1);
            if (d > worst) worst = d, worst_surface = i;
        }
        WARN(transfer << " clusters: " << s.system->links().size() << " links ("
                      << s.system->links().CountKind(LinkKind::Cluster) << " cluster) vs "
                      << reference.system->links().size() << " unclustered; worst surface " << worst
                      << " (" << scene.surfaces[worst_surface].name.str() << ")");
        CHECK(s.system->links().CountKind(LinkKind::Cluster) > 0);
        CHECK(worst < 0.02);
    }
}

TEST_CASE("clusters: near-field cluster links refine, so a tight street stays bounded",
          "[clustering]") {
    // A block of 49 box buildings under a sky (an open scene), neighbours from a few
    // centimetres to 2 m apart. A cluster link lumps a pair along one direction with 128
    // sample pairs; across a narrow gap those pairs are a small fraction of the ends' size
    // apart and the sampled form factor overshoots: here past the ½ asserted below, and between
    // facades centimetres apart far past 1, enough to make the first pass diverge.
    // One pass links everything while the walls are still dark, so the oracle accepts
    // such links whatever the norm. The transport flags records whose form factor exceeds ½
    // and the refiner splits them: no cluster link left claims more than half a hemisphere,
    // the solve converges, and no radiosity exceeds the open-scene bound B ≤ ρ B_sky / (1 − ρ).
    const float rho = 0.8f, sky = 1.0f;
    Scene scene;
    const auto wall = scene.AddMaterial(test::MakeMaterial("wall", rho));
    const auto light = scene.AddMaterial(test::MakeMaterial("sky", 0.0f, sky));
    test::AddGridWall(scene, {-2, 0, -2}, {0, 0, 28}, {28, 0, 0}, 4, wall, "ground");  // faces +y
    scene.AddPolygon({{-2, 12, -2}, {26, 12, -2}, {26, 12, 26}, {-2, 12, 26}}, light, "sky",
                     {"test", 0, {}});  // faces −y
    // Buildings of five faces (no floor) on 4 m lots, 2–4 m wide and deep and 3–9 m tall,
    // each face split 2 × 2: neighbours stand between a few centimetres and 2 m apart.
    Rng rng(3);
    for (int row = 0; row < 7; ++row)
        for (int b = 0; b < 7; ++b) {
            const double w = 2 + 2 * rng.Uniform(), d = 2 + 2 * rng.Uniform();
            const double t = 3 + 6 * rng.Uniform();
            const Vec3 lo{b * 4.0 + (4 - w) * rng.Uniform(), 0,
                          row * 4.0 + (4 - d) * rng.Uniform()};
            const Vec3 X{w, 0, 0}, Y{0, t, 0}, Z{0, 0, d};
            char name[16];
            std::snprintf(name, sizeof name, "b%d_", row * 7 + b);
            const std::string n = name;
            test::AddGridWall(scene, lo, Y, X, 2, wall, n + "a");      // −z
            test::AddGridWall(scene, lo + Z, X, Y, 2, wall, n + "b");  // +z
            test::AddGridWall(scene, lo, Z, Y, 2, wall, n + "c");      // −x
            test::AddGridWall(scene, lo + X, Y, Z, 2, wall, n + "d");  // +x
            test::AddGridWall(scene, lo + Y, Z, X, 2, wall, n + "e");  // top, +y
        }
    scene.Finalize();
    SolveSettings settings = Settings(0.05, ErrorNorm::Power, "oriented");
    settings.min_area = 2e-3;
    settings.multigrid = 1;  // one pass: its links are linked while every wall is dark
    const SolveRun s = RunSolve(scene, settings, nullptr);
    const RadiositySystem& sys = *s.system;
    const double bound = rho * sky / (1 - rho);
    double largest = 0;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i)
        if (scene.surfaces[i].material == wall)
            largest = std::max(largest, double(sys.solution().Average(i).Max()));
    double largest_ff = 0;
    std::size_t cluster_links = 0;
    for (std::size_t i = 0; i < sys.links().size(); ++i) {
        const LinkKind kind = sys.links().links()[i].kind;
        if (kind != LinkKind::Cluster) continue;
        ++cluster_links;
        largest_ff = std::max(largest_ff, s.clusters->UnitCoupling(sys, i));
    }
    std::size_t unreliable = 0;
    for (const RefineStats& r : s.result.refinements) unreliable += r.split_unreliable;
    WARN("tight street: " << sys.links().size() << " links (" << cluster_links << " cluster), "
                          << unreliable << " unreliable splits, largest cluster"
                          << " form factor " << largest_ff << ", largest B " << largest
                          << " (bound " << bound << ")");
    CHECK(cluster_links > 0);
    CHECK(unreliable > 0);
    CHECK(largest_ff <= 0.5);
    CHECK(s.result.converged);
    CHECK(largest <= bound);
}

TEST_CASE("clusters: bad requests are refused with a clear error", "[clustering]") {
    Scene scene;
    const auto mat = scene.AddMaterial(test::MakeMaterial("grey", 0.5f));
    test::AddBlock(scene, {0, 0, 0}, {1, 1, 1}, mat);
    scene.Finalize();
    RadiositySystem sys(scene, MakeBasis("haar"));
    sys.hierarchy().Subdivide(0);
    CHECK_THROWS_AS(ClusterTransport::Attach(sys, {}, nullptr), SettingsError);

    Scene flat;
    const auto fm = flat.AddMaterial(test::MakeMaterial("grey", 0.5f));
    flat.AddSegment({0, 0}, {1, 0}, fm, "floor", {"test", 0, {}});
    flat.Finalize();
    RadiositySystem flat_system(flat, MakeBasis("haar"));
    CHECK_THROWS_AS(ClusterTransport::Attach(flat_system, {}, nullptr), SettingsError);

    SolveSettings southwell = Settings(1e-2, ErrorNorm::Power, "oriented");
    southwell.solver = SolverKind::Southwell;
    CHECK_THROWS_AS(RunSolve(scene, southwell, nullptr), SettingsError);
}

TEST_CASE("clusters: box distance", "[clustering]") {
    Bounds3 a, b;
    a.Extend(Vec3{0, 0, 0});
    a.Extend(Vec3{1, 1, 1});
    b.Extend(Vec3{4, 5, 1});
    b.Extend(Vec3{5, 6, 2});
    CHECK(BoxDistanceSquared(a, b) == Approx(9 + 16));
    CHECK(BoxDistanceSquared(a, a) == 0);
}

TEST_CASE("clusters: the α cosine bound is conservative", "[clustering]") {
    // Closed forms for point-like boxes, then random boxes: no sampled pair of points may see
    // a larger cosine than the bound (it covers every direction between the boxes).
    auto box = [](const Vec3& c, double h) {
        Bounds3 b;
        b.Extend(c - Vec3(h, h, h));
        b.Extend(c + Vec3(h, h, h));
        return b;
    };
    const Vec3 up{0, 0, 1};
    CHECK(CosineBound(up, box({0, 0, 0}, 1e-9), box({1, 0, 1}, 1e-9)) ==
          Approx(std::sqrt(0.5)).epsilon(1e-6));
    CHECK(CosineBound(up, box({0, 0, 0}, 1e-9), box({0, 0, -2}, 1e-9)) == 0);
    CHECK(CosineBound(up, box({0, 0, 0}, 1), box({0.5, 0, 0}, 1)) == 1);  // overlapping
    Rng rng(17);
    for (int trial = 0; trial < 200; ++trial) {
        const Vec3 n =
            Normalize(Vec3(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5));
        const Bounds3 a = box({rng.Uniform() * 4, rng.Uniform() * 4, rng.Uniform() * 4},
                              0.05 + 0.5 * rng.Uniform());
        const Bounds3 b = box({rng.Uniform() * 4, rng.Uniform() * 4, rng.Uniform() * 4},
                              0.05 + 0.5 * rng.Uniform());
        const double bound = CosineBound(n, a, b);
        for (int k = 0; k < 50; ++k) {
            auto inside = [&](const Bounds3& bx) {
                return Vec3(bx.lo.x + (bx.hi.x - bx.lo.x) * rng.Uniform(),
                            bx.lo.y + (bx.hi.y - bx.lo.y) * rng.Uniform(),
                            bx.lo.z + (bx.hi.z - bx.lo.z) * rng.Uniform());
            };
            const Vec3 p = inside(a), q = inside(b);
            const Vec3 d = q - p;
            if (LengthSquared(d) > 0) REQUIRE(Dot(n, Normalize(d)) <= bound + 1e-9);
        }
    }
}

TEST_CASE("clusters: a glossy city stays bounded (Ω-links in the near field)",
          "[clustering][glossy][slow]") {
    // A generated city of 6,000 polygons with glossy facades and ground (`wavelux generate
    // --kind city --glossy`: ρ_d + K_s ≤ 0.8), solved by the radiance transport under oriented
    // clusters in one pass at ε 3.2e-4. A cluster's glossy bins reach directions its surfaces
    // show no area toward (a bin holds grazing directions), so a near-field record judged by
    // its projected area alone looks harmless while its sampled kernel is far past a
    // hemisphere; such links made this solve diverge, with walls at 10⁷ times the sky's
    // radiosity. Judged as if the source faced the receiver, they refine. Then the radiance
    // obeys the maximum principle of the open scene, L ≤ L_sky / (1 − a), a ≤ 0.8 the largest
    // directional albedo, so every wall's diffuse radiosity ρ_d·E ≤ ρ_d π L_sky / (1 − a) ≤
    // 0.8 · B_sky / 0.2 (B_sky = π L_sky, the largest ρ_d below 0.8).
    const Scene scene = tools::GenerateLargeScene(tools::LargeSceneKind::City, 6000, 1, true);
    SolveSettings settings;  // the defaults (oriented clusters, radiance transport) but one pass
    settings.eps = 3.2e-4;
    settings.multigrid = 1;
    const SolveRun s = RunSolve(scene, settings, nullptr);
    REQUIRE(s.glossy != nullptr);
    REQUIRE(s.system->links().CountKind(LinkKind::Cluster) > 0);
    double sky = 0, largest = 0;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        const Material& m = scene.materials[scene.surfaces[i].material];
        const double b = s.system->solution().Average(i).Max();
        if (m.IsEmitter())
            sky = std::max(sky, b);
        else
            largest = std::max(largest, b);
    }
    const double bound = 0.8 * sky / (1 - 0.8);
    INFO("largest wall radiosity " << largest << ", sky " << sky << " (bound " << bound << ")");
    CHECK(s.result.converged);
    CHECK(largest <= bound);
}
