// Utilities: the interrupter cancels long work, counters count, the RNG is reproducible.

#include <catch2/catch.hpp>

#include <atomic>

#include "scene/loader.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/rng.h"
#include "util/stats.h"
#include "visibility/visibility.h"

using namespace wavelux;

namespace {
class CancelAfter final : public Interrupter {
  public:
    explicit CancelAfter(int calls) : left_(calls) {}
    void Begin(std::string_view phase) override { phases.push_back(std::string(phase)); }
    bool Progress(double) override { return --left_ > 0; }
    std::vector<std::string> phases;

  private:
    std::atomic<int> left_;
};
}  // namespace

TEST_CASE("an interrupter cancels a solve cleanly", "[util]") {
    const Scene scene = BuiltinCornellBox();
    const Visibility vis(scene);
    RadiositySystem sys(scene, MakeBasis("haar"));
    HierarchicalSettings hs;
    hs.refine.eps = 1e-6;
    hs.refine.min_area = 1e-6 * scene.TotalArea();
    CancelAfter cancel(3);
    CHECK_THROWS_AS(SolveHierarchical(sys, vis, hs, &cancel), Cancelled);
    REQUIRE(!cancel.phases.empty());
    CHECK(cancel.phases.front() == "Refine");
}

TEST_CASE("counters accumulate and reset", "[util]") {
    static StatCounter counter("Test/things");
    stats::ResetAll();
    counter += 5;
    ++counter;
    CHECK(stats::Snapshot().at("Test/things") == 6);
    stats::ResetAll();
    CHECK(stats::Snapshot().at("Test/things") == 0);
}

TEST_CASE("the RNG is reproducible and uniform", "[util]") {
    Rng a(42, 7), b(42, 7), c(43, 7);
    bool differs = false, same = true, in_range = true;
    double sum = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        const double x = a.Uniform();
        same = same && x == b.Uniform();
        differs = differs || x != c.Uniform();
        in_range = in_range && x >= 0 && x < 1;
        sum += x;
    }
    CHECK(same);
    CHECK(differs);
    CHECK(in_range);
    // Mean of n uniforms: 1/2 with standard error 1/√(12 n) ≈ 0.0009; allow 5σ.
    CHECK(sum / n == Approx(0.5).margin(5 * 0.000913));
}
