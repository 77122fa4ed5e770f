// `wavelux bench --suite clustering`: generated city scenes of k = 1k … 256k input polygons
// solved with oriented clusters (and, up to 4k, without), then the fitted growth exponents of
// links and time in k. Each case records its last run's links and time in a table that the
// final `growth` case fits, so the exponents come from the same runs as the per-size numbers.

#include <map>
#include <string>
#include <utility>

#include "bench/bench_case.h"
#include "clustering/cluster_transport.h"
#include "flatland/operator_matrix.h"
#include "large_scene_generator.h"
#include "pipeline/solve_run.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

constexpr double kBenchEps = 1e-3;  // power norm; coarse enough for 256k on 2 cores

struct ScalePoint {
    double k = 0, links = 0, seconds = 0, rss = 0;
};
// (mode, k) → the last run's numbers.
std::map<std::pair<std::string, std::size_t>, ScalePoint>& Points() {
    static std::map<std::pair<std::string, std::size_t>, ScalePoint> points;
    return points;
}

nlohmann::json RunCity(std::size_t polygons, const std::string& clustering) {
    Scene scene = GenerateLargeScene(LargeSceneKind::City, polygons, 1);
    const std::size_t k = scene.surfaces.size();
    SolveSettings s;
    s.eps = kBenchEps;
    ApplySetting(s, *FindSetting("clustering"), clustering, "clustering");
    SolveRun run = RunSolve(std::move(scene), s, nullptr);
    const RadiositySystem& sys = *run.system;
    nlohmann::json j;
    j["surfaces"] = k;
    j["clustering"] = clustering;
    j["eps"] = kBenchEps;
    j["links"] = sys.links().size();
    j["cluster_links"] = sys.links().CountKind(LinkKind::Cluster);
    j["surface_links"] = sys.links().CountKind(LinkKind::Surface);
    j["elements"] = sys.hierarchy().size();
    j["clusters"] = run.clusters ? run.clusters->cluster_count() : 0;
    j["iterations"] = run.result.total_iterations;
    j["times"] = run.times;
    const double memory = double(sys.links().MemoryBytes() + sys.hierarchy().MemoryBytes() +
                                 (run.clusters ? run.clusters->MemoryBytes() : 0));
    j["solution_bytes"] = memory;
    double total = 0;
    for (const auto& [phase, seconds] : run.times) total += seconds;
    Points()[{clustering, polygons}] = {double(k), double(sys.links().size()), total,
                                        double(PeakRssBytes())};
    return j;
}

nlohmann::json Growth() {
    nlohmann::json j;
    for (const std::string mode : {"oriented", "none"}) {
        std::vector<double> k, links, time;
        nlohmann::json sizes = nlohmann::json::array();
        for (const auto& [key, p] : Points()) {
            if (key.first != mode) continue;
            k.push_back(p.k);
            links.push_back(p.links);
            time.push_back(p.seconds);
            sizes.push_back({{"k", p.k}, {"links", p.links}, {"seconds", p.seconds}});
        }
        if (k.size() < 2) continue;
        // Least-squares slopes of log links and log time against log k.
        j[mode] = {{"sizes", sizes},
                   {"links_exponent", flatland::GrowthExponent(k, links)},
                   {"time_exponent", flatland::GrowthExponent(k, time)}};
    }
    return j;
}

}  // namespace

std::vector<BenchCase> ClusteringCases() {
    std::vector<BenchCase> cases;
    for (std::size_t k : {1000, 4000, 16000, 64000, 256000})
        cases.push_back({"city-" + std::to_string(k / 1000) + "k-oriented",
                         [k] { return RunCity(k, "oriented"); }});
    // Unclustered initial linking enumerates all k² pairs: feasible only for small k.
    for (std::size_t k : {1000, 4000})
        cases.push_back({"city-" + std::to_string(k / 1000) + "k-unclustered",
                         [k] { return RunCity(k, "none"); }});
    cases.push_back({"growth", [] { return Growth(); }});
    return cases;
}

}  // namespace wavelux::tools
