// Importance (render/importance.h, oracle/importance_oracle.h): the adjoint solve on a closed-
// form two-patch case, duality (the camera's measurement from the emission equals that from the
// solution, with and without clusters), and view-dependent refinement beating uniform
// refinement at equal links.

#include <catch2/catch.hpp>

#include <cmath>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <utility>

#include "clustering/cluster_transport.h"
#include "metrics/image_metrics.h"
#include "oracle/importance_oracle.h"
#include "radiance/glossy_transport.h"
#include "reference/path_tracer.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "render/importance.h"
#include "scene/loader.h"
#include "solver/solver.h"
#include "system/directional_radiance.h"
#include "system/module.h"
#include "system/node_module.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// Solves `sys` with one link per pair of surfaces (no subdivision, one pass) and returns the
// importance weights for the scene's camera, iterated to convergence and barely clamped.
std::vector<float> OneLinkPerPairImportance(RadiositySystem& sys, const Visibility& vis) {
    HierarchicalSettings hs;
    hs.refine.eps = 1e6;
    hs.multigrid_levels = 1;
    SolveHierarchical(sys, vis, hs, nullptr);
    ImportanceSettings is;
    is.iterations = 200;
    is.floor = 1e-6;
    return SolveImportance(sys, vis, sys.scene().camera, is, nullptr).node;
}

// A closed grey room (ρ 0.5) of 6 × 6 patches per wall with `blocks` random blocks, lit by
// one ceiling patch (L_e 10, ρ 0); the camera is left to the caller.
Scene LitGridRoom(int blocks, std::uint64_t seed) {
    Scene base;
    const auto grey = base.AddMaterial(test::MakeMaterial("grey", 0.5f));
    Scene scene = test::GridRoom(6, blocks, grey, grey, std::move(base), seed);
    const auto light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 10.0f));
    for (Surface& surface : scene.surfaces)
        if (surface.name.str() == "y1_14") surface.material = light;
    return scene;
}

// One pass at ε 0.05 (power norm) down to a thousandth of the room's area, with clusters of
// `transfer` ("none": unclustered).
void SolveRoom(RadiositySystem& sys, const Visibility& vis, const char* transfer,
               const IterationSettings& iteration = {}) {
    if (std::string(transfer) != "none") {
        ClusterSettings cs;
        cs.transfer = test::ClusterTransferNamed(transfer);
        ClusterTransport::Attach(sys, cs, nullptr);
    }
    HierarchicalSettings hs;
    hs.norm = ErrorNorm::Power;
    hs.refine.eps = 0.05;
    hs.refine.min_area = 1e-3 * sys.scene().TotalArea();
    hs.refine.min_visibility_area = hs.refine.min_area;
    hs.multigrid_levels = 1;
    hs.iteration = iteration;
    SolveHierarchical(sys, vis, hs, nullptr);
}

// The duality tests' camera: above a corner of the 4 m grid room, looking down across it.
void CornerCamera(Scene& scene) {
    scene.camera.eye = {0.4, 3.5, 0.4};
    scene.camera.target = {3, 0.5, 3};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 50;
    scene.camera.width = scene.camera.height = 64;
}

// Both sides of the duality identity on `sys`'s converged solution: the camera's mean of
// B + π L_g (toward the eye, when `glossy` is set) over the importance solve's own n × n
// primary rays, and Σ_emitters A ψ B_e (the emitters have ρ = 0: their B is B_e).
struct Duality {
    double seen = 0, seen_glossy = 0, emitted = 0;
};
Duality MeasureBothWays(const RadiositySystem& sys, const Visibility& vis,
                        const GlossyTransport* glossy) {
    const Scene& scene = sys.scene();
    ImportanceSettings is;
    is.rays_per_side = 64;
    is.iterations = 300;
    is.tolerance = 1e-7;
    const std::vector<double> psi = SolveImportanceDensity(sys, vis, scene.camera, is, nullptr);
    const Hierarchy& h = sys.hierarchy();
    const CameraRays rays(scene.camera);
    const int n = is.rays_per_side;
    Duality out;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            std::uint32_t s = 0;
            Vec3 p;
            const Vec3 d = rays.Direction((i + 0.5) * scene.camera.width / n,
                                          (j + 0.5) * scene.camera.height / n);
            if (!ResolveVisibleSurface(scene, vis, rays.eye(), d, &s, &p)) continue;
            const Vec2 uv = scene.surfaces[s].shape.ParameterOf(p);
            const NodeId leaf = h.Locate(s, uv.x, uv.y);
            const double g =
                glossy ? std::numbers::pi * glossy->OutgoingRadiance(sys, leaf, -d)[0] : 0.0;
            out.seen += sys.solution().Average(leaf)[0] + g;
            out.seen_glossy += g;
        }
    out.seen /= double(n) * n;
    out.seen_glossy /= double(n) * n;
    for (std::uint32_t s = 0; s < scene.surfaces.size(); ++s)
        if (scene.materials[scene.surfaces[s].material].IsEmitter())
            out.emitted += scene.surfaces[s].area * psi[s] * sys.solution().Average(s)[0];
    return out;
}

// Jacobi iterated far past the defaults' tolerance, for identities of the discrete operators.
IterationSettings TightIteration() {
    IterationSettings tight;
    tight.tolerance = 1e-6;
    tight.max_iterations = 500;
    return tight;
}

}  // namespace

TEST_CASE("importance: weights follow the camera and flow back along links", "[importance]") {
    // Two facing unit squares 1 apart; the camera sees only square A (ρ = 0.5). B is never
    // seen, but it lights A, so its importance is the adjoint transfer of A's:
    //   ψ_B = ρ_A F_AB (A_A / A_B) ψ_A = ρ_A F_AB ψ_A     (equal areas, one link each way)
    // and ψ_A = w_A + ρ_B F_BA ψ_B. With one link per direction the fixed point is
    //   ψ_A = w_A / (1 − ρ_A ρ_B F²),  ψ_B = ρ_A F ψ_A,
    // F = 0.1998 (unit squares at distance 1). Weights are ψ / ψ̄ with ψ̄ = (ψ_A + ψ_B)/2.
    Scene scene;
    const std::uint32_t a = scene.AddMaterial(test::MakeMaterial("a", 0.5f, 1));
    const std::uint32_t b = scene.AddMaterial(test::MakeMaterial("b", 0.8f));
    scene.AddPolygon({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, a, "A", {"test", 0, {}});
    scene.AddPolygon({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}}, b, "B", {"test", 0, {}});
    // The camera sits between the squares looking down at the middle of A: every primary
    // ray hits A, so w_A = 1/A_A = 1 and w_B = 0.
    scene.camera.eye = {0.5, 0.5, 0.9};
    scene.camera.target = {0.5, 0.5, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 30;  // sees only the middle of A
    scene.camera.width = scene.camera.height = 64;
    scene.Finalize();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    const std::vector<float> w = OneLinkPerPairImportance(sys, vis);
    REQUIRE(sys.links().size() == 2);
    const double f = sys.links().Block(sys.links().Into(0)[0], 1)[0];
    REQUIRE(f == Approx(0.1998).epsilon(0.01));
    const double psi_a = 1 / (1 - 0.5 * 0.8 * f * f), psi_b = 0.5 * f * psi_a;
    const double mean = (psi_a + psi_b) / 2;
    CHECK(w[0] == Approx(psi_a / mean).epsilon(1e-3));
    CHECK(w[1] == Approx(psi_b / mean).epsilon(1e-3));
    // The oracle scales errors by the receiver's weight (children inherit it).
    const std::unique_ptr<Oracle> bf = MakeOracle(OracleKind::Bf);
    const ImportanceOracle oracle(*bf, ImportanceWeights{w, {}});
    CHECK(oracle.weights().Weight(sys.hierarchy(), 1) == Approx(w[1]));
}

namespace {
// A square Phong floor (ρ_d 0.2, K_s 0.5, n 20) of half-size `half` at y = 0 facing +y, the
// scene's first surface.
void AddPhongFloor(Scene& scene, double half) {
    Material floor = test::MakeMaterial("floor", 0.2f);
    floor.phong = PhongLobe{Rgb(0.5f), 20.0f};
    const std::uint32_t glossy = scene.AddMaterial(floor);
    scene.AddPolygon({{-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}},
                     glossy, "floor", {"test", 0, {}});
}
}  // namespace

TEST_CASE("importance: a glossy floor passes its seen importance to the mirror direction",
          "[importance][glossy]") {
    // A unit Phong floor (ρ_d 0.2, K_s 0.5, n 20) seen by a narrow camera at 45° from −x, and
    // two unit squares at the same distance facing it: A in the mirror direction of the eye,
    // B 60° from it. The scene is symmetric under x ↔ z but for the eye, so with the lobe's
    // albedo as a direction-independent proxy A and B get equal importance. Light from A
    // reaches the eye through the lobe's peak, π f_g = K_s (n + 2)/2 = 5.5, and light from B
    // through its tail, π f_g = 5.5 cos²⁰ 60° ≈ 5e-6, so the floor's seen importance goes
    // back to A with 5.5 and to B with ρ_d alone: ψ_A / ψ_B ≈ (0.2 + 5.5) / 0.2 ≈ 28 (less
    // the share both get equally through ρ_d and what the floor passes on indirectly), so the
    // ratio is asserted between 10 and 28.5, where the direction-independent proxy gives 1.
    // Under the radiosity transport (the lobe reflects only in the final gather) the
    // first-bounce adjoint uses π f_g toward the eye's mean direction; with the radiance
    // transport the exact directional adjoint reads the floor's BRDF table, each bin's value
    // averaged over the bin, which lowers the peak below the point value.
    Scene scene;
    AddPhongFloor(scene, 0.5);
    const std::uint32_t grey = scene.AddMaterial(test::MakeMaterial("grey", 0.5f, 1));
    // A unit square centred at c, facing the origin.
    auto facing_origin = [&](const Vec3& c, const Vec3& u, const char* name) {
        const Vec3 v = Normalize(Cross(Normalize(-c), u)) * 0.5;
        const Vec3 uu = u * 0.5;
        std::vector<Vec3> q{c - uu - v, c + uu - v, c + uu + v, c - uu + v};
        if (Dot(Cross(q[1] - q[0], q[2] - q[0]), c) > 0) std::swap(q[1], q[3]);
        scene.AddPolygon(q, grey, name, {"test", 0, {}});
    };
    facing_origin({3, 3, 0}, {0, 0, 1}, "A");  // mirror of the eye at (−3, 3, 0)
    facing_origin({0, 3, 3}, {1, 0, 0}, "B");
    scene.camera.eye = {-3, 3, 0};
    scene.camera.target = {0, 0, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 5;  // only the middle of the floor
    scene.camera.width = scene.camera.height = 32;
    scene.Finalize();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    const std::vector<float> w = OneLinkPerPairImportance(sys, vis);
    const double ratio = w[1] / w[2];
    WARN("glossy floor: importance A " << w[1] << ", B " << w[2] << ", ratio " << ratio);
    CHECK(ratio > 10);
    CHECK(ratio < 28.5);
    // With the radiance transport the floor's importance is directional: the bins toward the
    // eye pass it back through the lobe's table rows, averaged over a bin each.
    RadiositySystem radiance(scene, MakeBasis("haar"));
    GlossyTransport::Attach(radiance);
    const std::vector<float> wr = OneLinkPerPairImportance(radiance, vis);
    const double ratio_r = wr[1] / wr[2];
    WARN("glossy floor, radiance: importance A " << wr[1] << ", B " << wr[2] << ", ratio "
                                                 << ratio_r);
    CHECK(ratio_r > 10);
    CHECK(ratio_r < 28.5);
}

TEST_CASE("importance: glossy cells refine toward the directions the camera sees",
          "[importance][glossy]") {
    // A Phong floor (ρ_d 0.2, K_s 0.5, n 20) under a square light, seen by a narrow camera 50°
    // from the vertical. The floor's directional cells refine where its radiance varies; with
    // importance, the per-direction weights (DirectionalAdjoint::BinWeights()) put the bins
    // toward the eye at the top weight and the rest at the floor, so on the leaves the camera
    // sees the cells toward the eye must be finer than without importance and finer than
    // toward the eye's mirror image across the plane x = 0, where nothing the camera sees
    // looks: asserted, the mean bins per cell on the seen leaves toward the eye under half of
    // either. Weighting all of a leaf's directions by its node weight instead refines the
    // mirrored directions as finely and fails the second check.
    Scene scene;
    AddPhongFloor(scene, 1);
    const std::uint32_t light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 10.0f));
    scene.AddPolygon({{-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}}, light,
                     "light", {"test", 0, {}});
    scene.camera.eye = {-2.5, 2.1, 0};
    scene.camera.target = {0, 0, 0};
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_deg = 10;
    scene.camera.width = scene.camera.height = 32;
    scene.Finalize();
    const Visibility vis(scene);
    auto cells = [&](bool importance, double* toward, double* mirrored) {
        RadiositySystem sys(scene, MakeBasis("haar"));
        const GlossyTransport& gt = GlossyTransport::Attach(sys);
        HierarchicalSettings hs;
        hs.refine.eps = 2e-3;
        hs.refine.min_area = 1e-2 * scene.TotalArea();
        hs.refine.min_visibility_area = hs.refine.min_area;
        hs.multigrid_levels = 3;
        if (importance)
            hs.importance = [&](const RadiositySystem& s) {
                return SolveImportance(s, vis, scene.camera, ImportanceSettings{}, nullptr);
            };
        SolveHierarchical(sys, vis, hs, nullptr);
        // Mean bins per cell over the floor's leaves the camera sees, toward the eye and its
        // mirror image.
        const Hierarchy& h = sys.hierarchy();
        const Vec3 axis = Normalize(scene.camera.target - scene.camera.eye);
        double t = 0, m = 0;
        int leaves = 0;
        for (NodeId n = 0; n < h.size(); ++n) {
            if (!h.node(n).IsLeaf() || h.Surface(n) != 0) continue;
            const Vec3 c = h.shape(n).ToPolygon().Centroid();
            const Vec3 eye = Normalize(scene.camera.eye - c);
            std::uint32_t hit = 0;
            Vec3 p;
            if (Dot(-eye, axis) < std::cos(0.5 * scene.camera.fov_deg * std::numbers::pi / 180) ||
                !ResolveVisibleSurface(scene, vis, scene.camera.eye, -eye, &hit, &p) || hit != 0)
                continue;
            t += gt.CellBins(sys, n, eye);
            m += gt.CellBins(sys, n, Normalize(Vec3{-eye.x, eye.y, eye.z}));
            ++leaves;
        }
        *toward = t / leaves;
        *mirrored = m / leaves;
    };
    double off_t = 0, off_m = 0, on_t = 0, on_m = 0;
    cells(false, &off_t, &off_m);
    cells(true, &on_t, &on_m);
    WARN("bins per floor cell: importance off " << off_t << " toward the eye, " << off_m
                                                << " mirrored; on " << on_t << ", " << on_m);
    CHECK(on_t * 2 < off_t);
    CHECK(on_t * 2 < on_m);
}

TEST_CASE("importance: flows along cluster links as along element links", "[importance]") {
    // A closed room of 216 grey patches (ρ 0.5) lit by a ceiling patch, the camera seeing only
    // the floor. Every other wall matters only by lighting the floor, so all its importance
    // arrives backward along links; in the clustered solve some of those are cluster links
    // (far wall patches to floor clusters), followed through the clustering module's adjoint.
    // Each unseen surface must get the importance the unclustered solve's element links give
    // it within a factor of 2, with an area-weighted RMS below 35%. The adjoint is exact for
    // the clustered operator (next test), so these bounds cover the clustered forward model's
    // own error: a link has one direction, from centroid to centroid, so the light a
    // ceiling-corner cluster sends to the floor below is credited to its ceiling patches,
    // which face that direction (too much importance), not to the wall patches beside them,
    // which see the floor obliquely (too little). Not following the cluster links at all
    // leaves the surfaces they alone connect at the floor weight and fails the RMS bound.
    Scene scene = LitGridRoom(0, 3);
    scene.camera.eye = {2, 3.5, 2};
    scene.camera.target = {2, 0, 2};
    scene.camera.up = {0, 0, 1};
    scene.camera.fov_deg = 60;  // the floor fills the view
    scene.camera.width = scene.camera.height = 64;
    scene.Finalize();
    const Visibility vis(scene);
    ImportanceSettings is;
    is.iterations = 100;
    is.floor = 1e-4;
    auto weights = [&](bool clustered, std::size_t* cluster_links) {
        RadiositySystem sys(scene, MakeBasis("haar"));
        SolveRoom(sys, vis, clustered ? "oriented" : "none");
        *cluster_links = sys.links().CountKind(LinkKind::Cluster);
        std::vector<float> w = SolveImportance(sys, vis, scene.camera, is, nullptr).node;
        w.resize(scene.surfaces.size());  // the input surfaces' weights
        return w;
    };
    std::size_t none = 0, clustered_links = 0;
    const std::vector<float> reference = weights(false, &none);
    const std::vector<float> clustered = weights(true, &clustered_links);
    double sq = 0, area = 0, lo = 0, hi = 0;
    for (std::uint32_t i = 0; i < scene.surfaces.size(); ++i) {
        if (scene.surfaces[i].name.str().rfind("y0_", 0) == 0) continue;  // seen directly
        REQUIRE(reference[i] > 10 * is.floor);
        const double d = clustered[i] / reference[i] - 1;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
        sq += scene.surfaces[i].area * d * d;
        area += scene.surfaces[i].area;
    }
    const double rms = std::sqrt(sq / area);
    WARN("importance over " << clustered_links << " cluster links: unseen surfaces " << lo << " … "
                            << hi << ", rms " << rms);
    CHECK(clustered_links > 0);
    CHECK(lo > -0.5);
    CHECK(hi < 1.0);
    CHECK(rms < 0.35);
}

TEST_CASE("importance: the camera measures the same light from the emission as from the solution",
          "[importance]") {
    // Duality: with B = B_e + T B solved on a set of links and ψ = w + Tᵀ ψ the adjoint on the
    // same links (w the camera's direct importance), the image's mean radiosity is
    //     M = (1/n²) Σ_pixels B(leaf hit) = Σ_leaves A w B = ⟨ψ, B_e⟩ = Σ_emitters A ψ B_e,
    // an identity of the discrete operators, so it holds to the two iterations' tolerances
    // only when the adjoint is the exact transpose of the forward transfer. A grey room
    // (ρ 0.5) with four blocks, lit by one ceiling patch, seen from a corner; clustered, its
    // links out of clusters that mix orientations (block faces, room corners) collect their
    // surfaces' light by (n·d)₊ and spread it at receivers by the ambient cube, and the
    // adjoint must follow both (isotropic clusters: their even spread at both ends). Asserted
    // to 5e-4 relative, with both iterations run to 1e-6 (TightIteration()); an adjoint that
    // spreads importance evenly over a cluster's surfaces, or is exact at only one end, misses
    // by far more.
    Scene scene = LitGridRoom(4, 7);
    CornerCamera(scene);
    scene.Finalize();
    const Visibility vis(scene);
    for (const char* transfer : {"none", "oriented", "isotropic"}) {
        const bool clustered = std::string(transfer) != "none";
        RadiositySystem sys(scene, MakeBasis("haar"));
        SolveRoom(sys, vis, transfer, TightIteration());
        const Duality m = MeasureBothWays(sys, vis, nullptr);
        const std::size_t cluster_links = sys.links().CountKind(LinkKind::Cluster);
        WARN(transfer << " clusters"
                      << ": " << cluster_links << " cluster links, measured from B " << m.seen
                      << ", from B_e " << m.emitted);
        CHECK(clustered == (cluster_links > 100));
        CHECK(m.emitted == Approx(m.seen).epsilon(5e-4));
    }
}

TEST_CASE(
    "importance: the camera measures the same glossy light from the emission as from the "
    "solution",
    "[importance][glossy]") {
    // Duality with directional radiance: the camera measures (1/n²) Σ_pixels (B + π L_g(ω
    // toward the eye)) at the leaf each ray hits, and the adjoint carries a density per bin on
    // glossy elements back through the BRDF tables, the source cells and the push-pull
    // (GlossyTransport's DirectionalAdjoint). The identity M = Σ_emitters A ψ_B B_e holds for
    // the discrete operators only when every glossy step is exactly transposed: the grey room
    // with a Phong floor (ρ_d 0.2, K_s 0.5, n 20) and three Ward blocks (ρ_d 0.2, ρ_s 0.4,
    // α 0.15), seen from above a corner so that the floor shows the blocks and the walls.
    // Without the directional adjoint (importance through glossy elements as diffuse beyond
    // their first bounce toward the eye) the two differ by several percent.
    Scene base;
    const auto grey = base.AddMaterial(test::MakeMaterial("grey", 0.5f));
    Material ward = test::MakeMaterial("ward", 0.2f);
    ward.ward = WardLobe{Rgb(0.4f), 0.15f, 0.15f};
    const auto blocks = base.AddMaterial(ward);
    Scene scene = test::GridRoom(6, 3, grey, blocks, std::move(base), 7);
    Material phong = test::MakeMaterial("phong", 0.2f);
    phong.phong = PhongLobe{Rgb(0.5f), 20.0f};
    const auto floor = scene.AddMaterial(phong);
    const auto light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 10.0f));
    for (Surface& surface : scene.surfaces) {
        if (surface.name.str() == "y1_14") surface.material = light;
        if (surface.name.str().rfind("y0_", 0) == 0) surface.material = floor;
    }
    CornerCamera(scene);
    scene.Finalize();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    const GlossyTransport& glossy = GlossyTransport::Attach(sys);
    SolveRoom(sys, vis, "none", TightIteration());
    const Duality m = MeasureBothWays(sys, vis, &glossy);
    const std::size_t glossy_links = sys.links().CountKind(LinkKind::Radiance);
    WARN(glossy_links << " glossy links, " << glossy.cell_count() << " cells; measured from B "
                      << m.seen << " (glossy part " << m.seen_glossy << "), from B_e "
                      << m.emitted);
    CHECK(glossy_links > 1000);
    CHECK(glossy.cell_count() > glossy.CellCount(0));  // directional cells were refined
    CHECK(m.seen_glossy > 0.1 * m.seen);               // the glossy light is a sizeable part of it
    CHECK(m.emitted == Approx(m.seen).epsilon(5e-4));
}

namespace {

// Sweeps ε with importance off and on, renders the displayed element solution (no final
// gather, so the image error is the solution's; glossy elements show their bins toward the
// eye) and compares it with a path-traced reference; returns how many importance runs fell
// inside the uniform sweep's link range and how many of those beat it at equal links
// (log–log interpolation of the uniform curve at each importance run's link count).
std::pair<int, int> CompareAtEqualLinks(const Scene& scene, bool glossy,
                                        std::initializer_list<double> eps_list) {
    const Visibility vis(scene);
    ReferenceSettings rs;
    rs.spp = 2048;
    rs.seed = 3;
    Image ref_err;
    const Image reference = RenderReference(scene, vis, scene.camera, rs, nullptr, &ref_err);
    const std::vector<std::uint8_t> interior = InteriorPixelMask(scene, vis, scene.camera);
    struct Point {
        double links, error;
    };
    auto sweep = [&](bool importance) {
        std::vector<Point> points;
        for (double eps : eps_list) {
            RadiositySystem sys(scene, MakeBasis("haar"));
            if (glossy) GlossyTransport::Attach(sys);
            HierarchicalSettings hs;
            hs.refine.eps = eps;
            hs.refine.min_area = 1e-4 * scene.TotalArea();
            hs.refine.min_visibility_area = hs.refine.min_area;
            hs.multigrid_levels = 2;
            if (importance)
                hs.importance = [&](const RadiositySystem& s) {
                    return SolveImportance(s, vis, scene.camera, ImportanceSettings{}, nullptr);
                };
            SolveHierarchical(sys, vis, hs, nullptr);
            DisplaySettings ds;
            ds.spp = 4;
            const Image image = RenderDisplay(sys, vis, scene.camera, ds, nullptr);
            points.push_back({double(sys.links().size()),
                              NoiseCorrectedRelativeRmse(image, reference, ref_err, &interior)});
        }
        return points;
    };
    const std::vector<Point> off = sweep(false), on = sweep(true);
    int compared = 0, better = 0;
    for (const Point& p : on) {
        for (std::size_t i = 0; i + 1 < off.size(); ++i) {
            const double lo = std::min(off[i].links, off[i + 1].links),
                         hi = std::max(off[i].links, off[i + 1].links);
            if (p.links < lo || p.links > hi) continue;
            const double t =
                std::log(p.links / off[i].links) / std::log(off[i + 1].links / off[i].links);
            const double uniform = std::exp(
                std::log(off[i].error) + t * (std::log(off[i + 1].error) - std::log(off[i].error)));
            ++compared;
            better += p.error < uniform;
            WARN((glossy ? "glossy " : "") << "importance on: " << p.links << " links, error "
                                           << p.error << "; uniform at equal links " << uniform);
            break;
        }
    }
    for (const Point& p : off)
        WARN((glossy ? "glossy " : "")
             << "importance off: " << p.links << " links, error " << p.error);
    return {compared, better};
}

// With a 40 × 40 camera at `eye` looking at `target`: importance must beat uniform refinement
// wherever their link counts overlap.
void CheckImportanceWins(Scene scene, bool glossy, const Vec3& eye, const Vec3& target,
                         double fov_deg, std::initializer_list<double> eps) {
    scene.camera.eye = eye;
    scene.camera.target = target;
    scene.camera.fov_deg = fov_deg;
    scene.camera.width = scene.camera.height = 40;
    const auto [compared, better] = CompareAtEqualLinks(scene, glossy, eps);
    REQUIRE(compared >= 1);
    CHECK(better == compared);
}

}  // namespace

TEST_CASE("importance: lower image error at equal links", "[importance][slow]") {
    // The camera looks down at the short block and the floor around it: most of the box is out
    // of view. Uniform refinement spends links everywhere; importance spends them on what the
    // image shows and what lights it, so the importance curve must lie below the uniform one
    // where their link counts overlap.
    CheckImportanceWins(BuiltinCornellBox(), false, {186, 330, -20}, {186, 100, 170}, 45,
                        {1e-3, 3e-4, 1e-4});
}

TEST_CASE("importance: lower glossy image error at equal links", "[importance][glossy][slow]") {
    // The same comparison on the glossy Cornell box with the radiance transport, the camera on
    // the Phong floor in front of the Ward tall block: the image shows the floor's reflection
    // of the blocks and the light, so what matters is the glossy elements' bins toward the
    // eye and what lights them. Importance passes on through glossy receivers toward the
    // sources their lobe reflects to what matters, at every bounce (the directional adjoint);
    // it must beat uniform refinement at equal links.
    CheckImportanceWins(BuiltinCornellBox(true), true, {278, 250, -100}, {330, 40, 300}, 40,
                        {1e-3, 4e-4, 1.6e-4});
}

TEST_CASE("importance: bad settings and a single pass are refused", "[importance]") {
    const Scene scene = BuiltinCornellBox();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    ImportanceSettings bad;
    bad.floor = 0;
    CHECK_THROWS_AS(SolveImportance(sys, vis, scene.camera, bad, nullptr), SettingsError);
    bad = ImportanceSettings{};
    bad.rays_per_side = 0;
    CHECK_THROWS_AS(SolveImportance(sys, vis, scene.camera, bad, nullptr), SettingsError);
    bad = ImportanceSettings{};
    bad.tolerance = 0;
    CHECK_THROWS_AS(SolveImportance(sys, vis, scene.camera, bad, nullptr), SettingsError);
    HierarchicalSettings hs;
    hs.multigrid_levels = 1;
    hs.importance = [&](const RadiositySystem& s) {
        return SolveImportance(s, vis, scene.camera, ImportanceSettings{}, nullptr);
    };
    CHECK_THROWS_AS(SolveHierarchical(sys, vis, hs, nullptr), SettingsError);
}

namespace {
// A module that adds module nodes, or keeps directional radiance, but cannot follow
// importance through them: it plays the role and makes no adjoint.
class NoAdjointModule final : public Module,
                              public NodeModule,
                              public LinkTransport,
                              public DirectionalRadiance {
  public:
    explicit NoAdjointModule(bool directional) : directional_(directional) {}
    std::string_view name() const override { return "no adjoint"; }
    const NodeModule* node_module() const override { return directional_ ? nullptr : this; }
    const LinkTransport* link_transport() const override { return directional_ ? nullptr : this; }
    const DirectionalRadiance* directional_radiance() const override {
        return directional_ ? this : nullptr;
    }
    std::size_t MemoryBytes() const override { return 0; }
    // NodeModule (a node module transports its own links: Cluster, which it leaves empty).
    LinkKind link_kind() const override { return LinkKind::Cluster; }
    std::vector<std::pair<NodeId, NodeId>> InitialPairs(const RadiositySystem&) const override {
        return {};
    }
    void ReceivedIrradiance(const RadiositySystem&, std::uint32_t,
                            std::span<float> down) const override {
        std::fill(down.begin(), down.end(), 0.0f);
    }
    void DirectionalIrradiance(const RadiositySystem&, std::uint32_t,
                               std::vector<IncomingIrradiance>&) const override {}
    // LinkTransport of the node module's (absent) links.
    LinkKind kind() const override { return LinkKind::Cluster; }
    std::size_t RecordSize() const override { return 1; }
    bool CanExchange(const RadiositySystem&, NodeId, NodeId) const override { return false; }
    float EstimateVisibility(const RadiositySystem&, const Visibility&, NodeId, NodeId, int,
                             std::uint64_t, LinkSampling&) const override {
        return 0;
    }
    void Couple(const RadiositySystem&, NodeId, NodeId, float, const LinkSampling&,
                std::span<float>) const override {}
    bool KeepsOccluded(const RadiositySystem&, NodeId, NodeId) const override { return false; }
    void Gather(const RadiositySystem&, std::size_t, std::size_t, std::span<float>) const override {
    }
    double UnitCoupling(const RadiositySystem&, std::size_t) const override { return 0; }
    // DirectionalRadiance
    bool IsDirectional(std::uint32_t) const override { return false; }
    Rgb OutgoingRadiance(const RadiositySystem&, NodeId, const Vec3&) const override { return {}; }
    float MaxOutgoingRadiance(const RadiositySystem&, NodeId) const override { return 0; }
    Rgb DirectionalIntensity(const RadiositySystem&, NodeId, const Vec3&) const override {
        return {};
    }
    double DirectionalReflectance(const RadiositySystem&, NodeId, double) const override {
        return 0;
    }
    Rgb DirectionalAlbedo(const RadiositySystem&, NodeId) const override { return {}; }
    void ReceiveDirectional(const RadiositySystem&, NodeId, const Vec3&,
                            const Rgb&) const override {}

  private:
    bool directional_;
};
}  // namespace

TEST_CASE("importance: a module without the adjoint it needs is refused", "[importance]") {
    // Importance through module nodes needs their module's adjoint (NodeAdjoint): without
    // one, the solve refuses rather than dropping what flows through them.
    const Scene scene = BuiltinCornellBox();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    sys.Attach(std::make_unique<NoAdjointModule>(false));
    CHECK_THROWS_WITH(SolveImportance(sys, vis, scene.camera, ImportanceSettings{}, nullptr),
                      Catch::Contains("'no adjoint' owns module nodes but has no adjoint"));
    // Likewise a module keeping directional radiance needs its DirectionalAdjoint.
    RadiositySystem directional(scene, MakeBasis("haar"));
    directional.Attach(std::make_unique<NoAdjointModule>(true));
    CHECK_THROWS_WITH(
        SolveImportance(directional, vis, scene.camera, ImportanceSettings{}, nullptr),
        Catch::Contains("'no adjoint' has directional radiance but no adjoint"));
}
