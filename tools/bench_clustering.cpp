// `wavelux bench --suite clustering`: generated city scenes of k = 1k … 256k input polygons
// solved with oriented clusters (and, up to 4k, without), then the fitted growth exponents of
// links and time in k. Each case records its medians-of-repeats metrics in a table the final
// `growth` case fits, so the exponents come from the same runs as the per-size numbers.

#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "bench_case.h"
#include "large_scene_generator.h"
#include "solve_pipeline.h"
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
    s.clustering = clustering;
    SolveRun run = RunSolveOnScene(std::move(scene), s, nullptr);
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

// Least-squares slope of log y against log x.
double LogLogSlope(const std::vector<std::pair<double, double>>& xy) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = double(xy.size());
    for (const auto& [x, y] : xy) {
        const double lx = std::log(x), ly = std::log(y);
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    }
    const double d = n * sxx - sx * sx;
    return d != 0 ? (n * sxy - sx * sy) / d : 0.0;
}

nlohmann::json Growth() {
    nlohmann::json j;
    for (const std::string mode : {"oriented", "none"}) {
        std::vector<std::pair<double, double>> links, time;
        nlohmann::json sizes = nlohmann::json::array();
        for (const auto& [key, p] : Points()) {
            if (key.first != mode) continue;
            links.emplace_back(p.k, p.links);
            time.emplace_back(p.k, p.seconds);
            sizes.push_back({{"k", p.k}, {"links", p.links}, {"seconds", p.seconds}});
        }
        if (links.size() < 2) continue;
        j[mode] = {{"sizes", sizes},
                   {"links_exponent", LogLogSlope(links)},
                   {"time_exponent", LogLogSlope(time)}};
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
