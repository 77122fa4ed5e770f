// The refiner (solver/refiner.h): its results do not depend on the thread count, re-refining
// with an unchanged solution and ε keeps every link, occluded emitter links are kept for the
// final gather, a link budget bounds every pass, and links grow like the elements (O(n)).

#include <catch2/catch.hpp>

#include <tbb/global_control.h>

#include <cstring>
#include <memory>

#include "basis/basis.h"
#include "oracle/oracle.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "solver/refiner.h"
#include "system/radiosity_system.h"
#include "test_util.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {

SolveRun Solve(const Scene& scene, double eps, double min_area, std::uint64_t max_links = 0) {
    SolveSettings s;
    s.eps = eps;
    s.min_area = min_area;
    s.tolerance = 1e-6;
    s.max_iterations = 500;
    s.max_links = max_links;
    return RunSolve(scene, s, nullptr);
}

// A unit emitter 1 above a unit grey floor, and between them (at height 0.5) an opaque plate
// that covers the floor's view of it entirely.
Scene ShadowedFloor() {
    Scene s;
    const auto grey = s.AddMaterial(test::MakeMaterial("grey", 0.5f));
    const auto light = s.AddMaterial(test::MakeMaterial("light", 0.0f, 1.0f));
    s.AddPolygon({{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, grey, "floor", {});  // +y
    s.AddPolygon({{0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}}, light, "light", {});  // −y
    const auto black = s.AddMaterial(test::MakeMaterial("black", 0.0f));
    s.AddPolygon({{-2, 0.5, -2}, {3, 0.5, -2}, {3, 0.5, 3}, {-2, 0.5, 3}}, black, "plate", {});
    s.Finalize();
    return s;
}

}  // namespace

TEST_CASE("refinement is deterministic and independent of the thread count", "[refiner]") {
    // Decisions are taken in parallel but applied in candidate order by one thread, and every
    // random draw is seeded by the pair: one thread and all threads give the same links, bit
    // for bit, and so the same solution.
    const Scene cornell = BuiltinCornellBox();
    auto run_with = [&](int threads) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                        std::size_t(threads));
        return Solve(cornell, 2e-4, 1e-4);
    };
    const SolveRun one = run_with(1), all = run_with(4);
    const LinkStore& a = one.system->links();
    const LinkStore& b = all.system->links();
    REQUIRE(a.size() == b.size());
    REQUIRE(a.size() > 10000);
    CHECK(one.system->hierarchy().size() == all.system->hierarchy().size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Link &x = a.links()[i], &y = b.links()[i];
        differing += x.receiver != y.receiver || x.source != y.source ||
                     x.visibility != y.visibility || x.error != y.error || x.kind != y.kind;
    }
    CHECK(differing == 0);
    REQUIRE(a.coupling().size() == b.coupling().size());
    CHECK(std::memcmp(a.coupling().data(), b.coupling().data(),
                      a.coupling().size() * sizeof(float)) == 0);
    CHECK(one.system->solution().B == all.system->solution().B);
}

TEST_CASE("re-refining with an unchanged solution and ε keeps every link", "[refiner]") {
    // Every link the refiner made was accepted by the oracle (or stopped by the recursion
    // limit) with the solution it saw; judged again on the same solution it must stand.
    const Scene cornell = BuiltinCornellBox();
    const Visibility vis(cornell);
    RadiositySystem sys(cornell, MakeBasis("haar"));
    const std::unique_ptr<Oracle> oracle = MakeOracle(OracleKind::Bf);
    RefineSettings rs;
    rs.eps = 1e-3;
    rs.min_area = rs.min_visibility_area = 1e-4 * cornell.TotalArea();
    Refiner refiner(sys, vis, *oracle, rs);
    const RefineStats first = refiner.LinkSurfaces(nullptr);
    REQUIRE(first.links > 1000);
    const RefineStats again = refiner.Rerefine(nullptr);
    CHECK(again.kept + again.kept_occluded == first.links);
    CHECK(again.new_links == 0);
    CHECK(again.split_receiver + again.split_source == 0);
    CHECK(again.links == first.links);
}

TEST_CASE("links from an emitter no ray reaches are kept, flagged, for the final gather",
          "[refiner]") {
    // The plate hides the light from the whole floor: the floor ← light link carries nothing
    // (zero coupling) but is kept with kLinkOccluded so the final gather can re-test it per
    // pixel; the pair light ← floor has no emitter source and is dropped.
    const Scene scene = ShadowedFloor();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    const std::unique_ptr<Oracle> oracle = MakeOracle(OracleKind::Bf);
    RefineSettings rs;
    rs.eps = 1;  // accept at once: one link per visible pair
    Refiner refiner(sys, vis, *oracle, rs);
    const RefineStats st = refiner.RefinePairs({{0, 1}, {1, 0}}, nullptr);
    CHECK(st.kept_occluded == 1);
    CHECK(st.dropped_invisible == 1);
    REQUIRE(sys.links().size() == 1);
    const Link& l = sys.links().links()[0];
    CHECK(l.receiver == 0);
    CHECK(l.source == 1);
    CHECK((l.flags & kLinkOccluded) != 0);
    CHECK(sys.links().Block(l, 1)[0] == 0.0f);
}

TEST_CASE("a link budget bounds the links of every pass, the solve completes",
          "[refiner][slow]") {
    // The refiner stops splitting once the links it has plus the pairs still pending would
    // reach max_links; near the budget its chunks shrink to 64 pairs, so element splits
    // (three new pairs each) can overshoot by at most 3 × 64. Multigrid passes re-refine the
    // links of the pass before, so every pass must respect it.
    const Scene cornell = BuiltinCornellBox();
    const std::size_t unbounded = Solve(cornell, 1e-5, 1e-4).system->links().size();
    for (std::size_t budget : {std::size_t(3000), std::size_t(20000)}) {
        REQUIRE(unbounded > 2 * budget);
        const SolveRun s = Solve(cornell, 1e-5, 1e-4, budget);
        const std::size_t links = s.system->links().size();
        WARN("budget " << budget << ": " << links << " links (unbounded " << unbounded << ")");
        CHECK(s.result.budget_reached);
        CHECK(s.result.converged);
        for (const RefineStats& pass : s.result.refinements) CHECK(pass.links <= budget + 3 * 64);
        CHECK(links > budget / 2);  // the budget is used, not refused
    }
}

TEST_CASE("links per element stay bounded as the minimum area shrinks (O(n))",
          "[refiner][slow]") {
    // Hierarchical radiosity's claim: with the BF oracle the links grow linearly in the
    // elements, so the links per element may not grow by more than half per halving of the
    // element size.
    const Scene cornell = BuiltinCornellBox();
    std::vector<double> ratios;
    for (double min_area : {4e-4, 1e-4, 2.5e-5, 6.25e-6}) {
        const SolveRun s = Solve(cornell, 1e-5, min_area);
        ratios.push_back(double(s.system->links().size()) / double(s.system->hierarchy().size()));
        WARN("min area " << min_area << ": " << s.system->hierarchy().size() << " elements, "
                         << s.system->links().size() << " links, ratio " << ratios.back());
    }
    for (std::size_t i = 1; i < ratios.size(); ++i) CHECK(ratios[i] < 1.5 * ratios[i - 1]);
}
