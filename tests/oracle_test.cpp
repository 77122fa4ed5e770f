// Oracles (lib/oracle, clustering/cluster_oracle, the glossy oracle): the refiner's accept
// decision for a pair is exactly the oracle's own estimate against ε (ProjectKernel's
// Acceptable), for every oracle; the BF disc estimate against the closed-form form factor; and
// the per-kind dispatch of a solve with modules.

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

#include "basis/basis.h"
#include "clustering/cluster_oracle.h"
#include "clustering/cluster_transport.h"
#include "oracle/link_kind_oracle.h"
#include "oracle/oracle.h"
#include "radiance/glossy_transport.h"
#include "scene/loader.h"
#include "scene/scene.h"
#include "solver/refiner.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

// Two unit squares facing each other at distance `d` (a light above a grey floor).
Scene FacingSquares(double d) {
    Scene scene;
    const auto light = scene.AddMaterial(test::MakeMaterial("light", 0.0f, 1.0f));
    const auto grey = scene.AddMaterial(test::MakeMaterial("grey", 0.5f));
    scene.AddPolygon({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, grey, "floor", {});  // +y
    scene.AddPolygon({{0, d, 0}, {1, d, 0}, {1, d, 1}, {0, d, 1}}, light, "light", {});  // −y
    scene.Finalize();
    return scene;
}

// Refines the single pair receiver ← source from scratch with threshold `eps` and no area
// limit beyond one split: whether the refiner accepted it as one link.
bool AcceptedWhole(RadiositySystem& sys, const Visibility& vis, const Oracle& oracle, NodeId r,
                   NodeId s, double eps) {
    RefineSettings rs;
    rs.eps = eps;
    rs.visibility_rays = 4;
    Refiner refiner(sys, vis, oracle, rs);
    const RefineStats st = refiner.RefinePairs({{r, s}}, nullptr);
    return st.split_receiver + st.split_source == 0 && st.links == 1;
}

// The oracle's estimate for r ← s decides: just above it the pair is one link, just below it
// the pair is split. This is ProjectKernel's Acceptable(error ≤ ε), the contract between the
// refiner and every oracle.
void CheckDecision(RadiositySystem& sys, const Visibility& vis, const Oracle& oracle, NodeId r,
                   NodeId s) {
    const double e = oracle.Estimate(sys, r, s).error;
    INFO(oracle.name() << " estimate " << e);
    REQUIRE(e > 0);
    REQUIRE(std::isfinite(e));
    CHECK(AcceptedWhole(sys, vis, oracle, r, s, e * 1.001));
    CHECK_FALSE(AcceptedWhole(sys, vis, oracle, r, s, e * 0.999));
}

}  // namespace

TEST_CASE("oracles: the refiner accepts a pair exactly when the estimate is within ε",
          "[oracle]") {
    const Scene scene = FacingSquares(1.0);
    const Visibility vis(scene);
    for (const OracleKind kind : {OracleKind::Bf, OracleKind::Variation,
                                  OracleKind::Interpolation, OracleKind::FormFactor}) {
        for (const char* basis : {"haar", "m2"}) {
            RadiositySystem sys(scene, MakeBasis(basis));
            const std::unique_ptr<Oracle> oracle = MakeOracle(kind, ErrorNorm::Power);
            INFO(ToString(kind) << " with " << basis);
            CheckDecision(sys, vis, *oracle, 0, 1);
        }
    }
}

TEST_CASE("oracles: cluster and glossy links are judged by their own oracle, alike", "[oracle]") {
    // An empty room of emitting grey walls (4 × 4 patches each) with a glossy floor: the
    // solve's oracle sends cluster pairs to the cluster oracle and glossy pairs to the glossy
    // oracle, and either one's estimate decides the refiner as the element oracle's does.
    Scene base;
    const auto grey = base.AddMaterial(test::MakeMaterial("grey", 0.5f, 1.0f));
    Material floor = test::MakeMaterial("floor", 0.3f, 1.0f);
    floor.phong = PhongLobe{Rgb(0.4f), 30.0f};
    const auto glossy = base.AddMaterial(floor);
    Scene scene = test::GridRoom(4, 0, grey, grey, std::move(base), 1);
    for (Surface& s : scene.surfaces)
        if (s.name.str().rfind("y0_", 0) == 0) s.material = glossy;
    scene.Finalize();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    const ClusterTransport& clusters = ClusterTransport::Attach(sys, {}, nullptr);
    GlossyTransport::Attach(sys);
    const Hierarchy& h = sys.hierarchy();
    const std::unique_ptr<Oracle> bf = MakeOracle(OracleKind::Bf, ErrorNorm::Power);
    const LinkKindOracle oracle(sys, MakeOracle(OracleKind::Bf, ErrorNorm::Power),
                                ErrorNorm::Power);
    const ClusterOracle cluster_oracle(clusters, ErrorNorm::Power);
    // A cluster pair: a cluster and the input surface farthest from it (their boxes apart).
    NodeId cluster = kNoNode, far = kNoNode;
    double farthest = 0;
    for (NodeId c = NodeId(h.surface_count()); c < h.size(); ++c) {
        if (h.IsElement(c) || c == clusters.root()) continue;
        for (NodeId s = 0; s < h.surface_count(); ++s) {
            const double d = Length(clusters.NodeCentre(sys, c) - clusters.NodeCentre(sys, s));
            const double e = cluster_oracle.Estimate(sys, c, s).error;
            if (d > farthest && e > 0 && e < 1e29) farthest = d, cluster = c, far = s;
        }
    }
    REQUIRE(cluster != kNoNode);
    REQUIRE(sys.KindOf(cluster, far) == LinkKind::Cluster);
    CHECK(oracle.Estimate(sys, cluster, far).error ==
          cluster_oracle.Estimate(sys, cluster, far).error);
    CheckDecision(sys, vis, oracle, cluster, far);
    // A glossy pair: a wall patch lit by a floor patch. The glossy oracle adds its BRDF bound
    // to the element oracle's, never less.
    NodeId wall = kNoNode, lit = kNoNode;
    for (NodeId r = 0; r < h.surface_count() && wall == kNoNode; ++r)
        for (NodeId s = 0; s < h.surface_count(); ++s)
            if (scene.surfaces[r].material == grey && scene.surfaces[s].material == glossy &&
                sys.element_transport().CanExchange(sys, r, s)) {
                wall = r, lit = s;
                break;
            }
    REQUIRE(wall != kNoNode);
    REQUIRE(sys.KindOf(wall, lit) == LinkKind::Radiance);
    CHECK(oracle.Estimate(sys, wall, lit).error >= bf->Estimate(sys, wall, lit).error);
    CheckDecision(sys, vis, oracle, wall, lit);
    // Diffuse element pairs keep the element oracle itself.
    NodeId a = kNoNode, b = kNoNode;
    for (NodeId r = 0; r < h.surface_count() && a == kNoNode; ++r)
        for (NodeId s = 0; s < h.surface_count(); ++s)
            if (scene.surfaces[r].material == grey && scene.surfaces[s].material == grey &&
                r != s && sys.element_transport().CanExchange(sys, r, s)) {
                a = r, b = s;
                break;
            }
    REQUIRE(a != kNoNode);
    REQUIRE(sys.KindOf(a, b) == LinkKind::Surface);
    CHECK(oracle.Estimate(sys, a, b).error == bf->Estimate(sys, a, b).error);
    CheckDecision(sys, vis, oracle, a, b);
}

TEST_CASE("oracles: the BF disc estimate brackets the closed-form form factor", "[oracle]") {
    // Two parallel unit squares at distance d: the exact form factor is Howell's C-11; the disc
    // estimate A cos cos / (π d² + A) with cosines bounded by their largest value over the other
    // square is exact for a disc at the same distance and tends to 1/(πd²) far away, so it lies
    // within a factor 2 of the exact value for d ≥ 1 and converges to it as d grows.
    for (const double d : {1.0, 2.0, 8.0}) {
        const Scene scene = FacingSquares(d);
        RadiositySystem sys(scene, MakeBasis("haar"));
        const std::unique_ptr<Oracle> ff = MakeOracle(OracleKind::FormFactor);
        const double estimate = ff->Estimate(sys, 0, 1).error;
        const double exact = test::HowellParallel(1, 1, d);
        INFO("d " << d << ": estimate " << estimate << ", exact " << exact);
        CHECK(estimate > 0.5 * exact);
        CHECK(estimate < 2.0 * exact);
        if (d >= 8) CHECK(estimate == Approx(exact).epsilon(0.05));
    }
}
