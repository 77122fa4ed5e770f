// `wavelux bench --suite solve`: hierarchical radiosity on the Cornell box at the solve
// defaults and at a finer ε and area limit. Each case reports elements, links, iterations,
// bytes per link and phase times, and the relative RMS and largest difference of the
// per-surface radiosity (every channel of every non-emitter) against a much finer solution,
// computed once before the first case.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "bench/bench_case.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

// Per surface the average radiosity, R, G, B.
std::vector<double> SurfaceRadiosity(const SolveRun& run) {
    std::vector<double> out;
    for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i) {
        const Rgb b = run.system->solution().Average(i);
        out.insert(out.end(), {b.r, b.g, b.b});
    }
    return out;
}

// Relative RMS and max difference of per-surface radiosity (all channels of non-emitters).
nlohmann::json SurfaceError(const SolveRun& run, const std::vector<double>& reference) {
    const std::vector<double> v = SurfaceRadiosity(run);
    double sum = 0, worst = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        const Surface& s = run.scene.surfaces[i / 3];
        if (run.scene.materials[s.material].IsEmitter() || reference[i] <= 0) continue;
        const double rel = v[i] / reference[i] - 1;
        sum += rel * rel;
        worst = std::max(worst, std::abs(rel));
        ++n;
    }
    return {{"surface_rel_rms", n ? std::sqrt(sum / double(n)) : 0.0}, {"surface_rel_max", worst}};
}

nlohmann::json SolveMetrics(const SolveRun& run) {
    return {{"elements", run.system->hierarchy().size()},   {"links", run.system->links().size()},
            {"iterations", run.result.total_iterations},    {"converged", run.result.converged},
            {"bytes_per_link", run.system->BytesPerLink()}, {"times", run.times}};
}

}  // namespace

std::vector<BenchCase> SolveCases() {
    auto reference = std::make_shared<std::vector<double>>();
    auto reference_info = std::make_shared<nlohmann::json>();
    // The "much finer" solution the cases are measured against, computed once.
    auto ensure_reference = [reference, reference_info]() {
        if (!reference->empty()) return;
        SolveSettings fine;
        fine.eps = 3e-6;
        fine.min_area = 2e-6;
        fine.visibility_rays = 64;
        fine.tolerance = 1e-6;
        Timer t;
        const SolveRun run = RunSolve(BuiltinCornellBox(), fine, nullptr);
        *reference = SurfaceRadiosity(run);
        *reference_info = {{"eps", fine.eps},
                           {"min_area", fine.min_area},
                           {"visibility_rays", fine.visibility_rays},
                           {"links", run.system->links().size()},
                           {"seconds", t.Seconds()}};
    };
    auto solve_case = [=](const char* name, SolveSettings settings) {
        return BenchCase{name, [=]() {
                             ensure_reference();
                             const SolveRun run = RunSolve(BuiltinCornellBox(), settings, nullptr);
                             nlohmann::json j = SolveMetrics(run);
                             j.update(SurfaceError(run, *reference));
                             j["settings"] = SettingsJson(settings);
                             j["reference"] = *reference_info;
                             return j;
                         }};
    };
    SolveSettings fine;
    fine.eps = 1e-5;
    fine.min_area = 2.5e-5;
    return {solve_case("cornell-default", SolveSettings{}), solve_case("cornell-fine", fine)};
}

}  // namespace wavelux::tools
