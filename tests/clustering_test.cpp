// Tests of the clustering module: the octree's structure, and Sillion's extinction model of a
// volume full of small surfaces (exact shadow rays and the OpenVDB density grid against
// exp(−κ l)).

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "clustering/cluster_octree.h"
#include "clustering/density_grid.h"
#include "scene/scene.h"
#include "test_util.h"
#include "util/rng.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// `count` squares of side `side` with uniformly random centres in the unit cube and random
// orientations, two-sided (the scene holds a back copy of each).
Scene RandomSquares(int count, double side, std::uint64_t seed, bool two_sided,
                    bool with_floor = false) {
    Scene s;
    Material m = test::MakeMaterial("grey", 0.5f);
    m.two_sided = two_sided;
    const auto mat = s.AddMaterial(m);
    Rng rng(seed);
    for (int i = 0; i < count; ++i) {
        const Vec3 c{rng.Uniform(), rng.Uniform(), rng.Uniform()};
        // Uniform random normal, then an orthonormal frame around it.
        const double z = 2 * rng.Uniform() - 1, phi = 2 * std::numbers::pi * rng.Uniform();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 n{r * std::cos(phi), r * std::sin(phi), z};
        const Vec3 t =
            Normalize(std::abs(n.x) < 0.9 ? Cross(n, Vec3{1, 0, 0}) : Cross(n, Vec3{0, 1, 0}));
        const Vec3 b = Cross(n, t);
        const double h = 0.5 * side;
        s.AddPolygon({c - t * h - b * h, c + t * h - b * h, c + t * h + b * h, c - t * h + b * h},
                     mat, "square", {});
    }
    // A surface larger than most octants, which must stay high in the tree.
    if (with_floor)
        s.AddPolygon({{0, 0, -0.1}, {1, 0, -0.1}, {1, 1, -0.1}, {0, 1, -0.1}}, mat, "floor", {});
    s.Finalize();
    return s;
}

}  // namespace

TEST_CASE("cluster octree: every surface once, nested ranges, aggregates", "[clustering]") {
    const Scene scene = RandomSquares(3000, 0.01, 3, false, true);
    const ClusterOctree tree = ClusterOctree::Build(scene, {});
    const std::size_t k = scene.surfaces.size();
    REQUIRE(tree.surfaces().size() == k);
    std::vector<int> seen(k, 0);
    for (std::uint32_t s : tree.surfaces()) ++seen[s];
    for (std::size_t i = 0; i < k; ++i) CHECK(seen[i] == 1);
    const ClusterRecord& root = tree.cluster(ClusterOctree::root());
    CHECK(root.surface_count == k);
    double total = 0;
    for (const Surface& s : scene.surfaces) total += s.area;
    CHECK(root.area == Approx(total).epsilon(1e-9));
    // The big floor is a direct child of the root.
    CHECK(tree.ClusterOf(std::uint32_t(k - 1)) == ClusterOctree::root());
    for (std::uint32_t c = 0; c < tree.size(); ++c) {
        const ClusterRecord& r = tree.cluster(c);
        // Contained = direct + children's contained, as one contiguous range.
        std::uint32_t count = r.direct_count;
        double area = 0;
        for (std::uint32_t s : tree.DirectSurfaces(c)) area += scene.surfaces[s].area;
        for (std::uint32_t child : tree.ChildClusters(c)) {
            const ClusterRecord& cr = tree.cluster(child);
            CHECK(cr.parent == c);
            CHECK(cr.first_surface >= r.first_surface);
            CHECK(cr.first_surface + cr.surface_count <= r.first_surface + r.surface_count);
            count += cr.surface_count;
            area += cr.area;
        }
        CHECK(count == r.surface_count);
        CHECK(r.area == Approx(area).epsilon(1e-9));
        CHECK(r.kappa == Approx(r.area / (4 * r.volume)));
        for (std::uint32_t s : tree.ContainedSurfaces(c)) {
            const Bounds3 b = scene.surfaces[s].shape.Bounds();
            CHECK(r.bounds.lo.x <= b.lo.x + 1e-12);
            CHECK(r.bounds.hi.z >= b.hi.z - 1e-12);
        }
    }
    // Octree depth grows like log₈ k: 3000 surfaces, leaves of ≤ 4, so about 4–6 levels.
    CHECK(tree.Depth() <= 10);
    CHECK(tree.size() > 100);
}

TEST_CASE("extinction: a volume of small squares transmits exp(−ΣA l / 4V)", "[clustering]") {
    // 20,000 two-sided squares of side 0.02 in the unit cube: ΣA counts both sides (16), so
    // κ = ΣA / (4V) = 4 per unit length. A random segment of length 0.25 in the interior is
    // unoccluded with probability exp(−κ l) = e^−1 (Cauchy: a randomly oriented plate of area a
    // has mean projected area a/2 = (2a)/4). 20,000 rays give a binomial standard error of
    // 0.0034; we allow 4σ plus 0.01 for the model (finite squares, Poisson approximation).
    const Scene scene = RandomSquares(20000, 0.02, 5, true);
    REQUIRE(scene.surfaces.size() == 40000);
    double area = 0;
    for (const Surface& s : scene.surfaces) area += s.area;
    const double kappa = area / 4.0, length = 0.25;
    const double expected = std::exp(-kappa * length);
    const Visibility vis(scene);
    const DensityGrid grid = DensityGrid::Build(scene, 0.05);
    Rng rng(9);
    const int rays = 20000;
    std::vector<Segment> segments(rays);
    double grid_sum = 0, depth_sum = 0;
    for (Segment& seg : segments) {
        const Vec3 a{0.25 + 0.5 * rng.Uniform(), 0.25 + 0.5 * rng.Uniform(),
                     0.25 + 0.5 * rng.Uniform()};
        const double z = 2 * rng.Uniform() - 1, phi = 2 * std::numbers::pi * rng.Uniform();
        const double r = std::sqrt(std::max(0.0, 1 - z * z));
        const Vec3 b = a + Vec3{r * std::cos(phi), r * std::sin(phi), z} * length;
        seg = {Vec3f(a), Vec3f(b)};
        grid_sum += grid.Transmittance(a, b);
        depth_sum += grid.OpticalDepth(a, b);
    }
    std::vector<std::uint8_t> visible(rays);
    vis.VisibleBatch(segments, visible);
    double unblocked = 0;
    for (std::uint8_t v : visible) unblocked += v;
    const double observed = unblocked / rays;
    const double sigma = std::sqrt(expected * (1 - expected) / rays);
    INFO("observed " << observed << ", expected " << expected << ", grid " << grid_sum / rays);
    CHECK(std::abs(observed - expected) < 4 * sigma + 0.01);
    // The density grid holds the same area: its mean optical depth is κ l within 2%. Voxels
    // of 0.05 hold about 5 squares each; that noise raises the mean of exp(−τ) (Jensen), as
    // the random placement does for the exact rays, so the two mean transmittances agree.
    CHECK(depth_sum / rays == Approx(kappa * length).epsilon(0.02));
    CHECK(std::abs(grid_sum / rays - observed) < 0.015);
    CHECK(grid.Extinction({0.5, 0.5, 0.5}) > 0);
    CHECK(grid.Extinction({3, 3, 3}) == 0);

    test::TempDir dir;
    const std::string path = dir.File("density.vdb");
    grid.WriteVdb(path);
    CHECK(std::filesystem::file_size(path) > 1000);
}
