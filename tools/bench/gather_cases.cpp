// `wavelux bench --suite gather`: the final gather against the path tracer on the Cornell box
// at 256×256. One default and one fine solution and a 1024-spp path-traced reference are made
// before the first case; the gather cases vary spp, the sources (emitters or all) and the
// solution, and report gather time and noise-corrected error; the last sweeps the path tracer
// and extrapolates its time to 2% error.

#include <memory>
#include <string>
#include <vector>

#include "bench/bench_case.h"
#include "bench/reference_view.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "scene/loader.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

constexpr int kSize = 256;
constexpr int kReferenceSpp = 1024;

// Shared state of the suite: the solved Cornell box (default and fine) and its reference.
struct GatherBench {
    std::unique_ptr<SolveRun> run, fine;
    double solve_seconds = 0, fine_solve_seconds = 0;
    ReferenceView view;
};

std::shared_ptr<GatherBench> MakeGatherBench() {
    auto g = std::make_shared<GatherBench>();
    Timer t;
    g->run = std::make_unique<SolveRun>(RunSolve(BuiltinCornellBox(), SolveSettings{}, nullptr));
    g->solve_seconds = t.Seconds();
    SolveSettings fine;
    fine.eps = 5e-6;
    fine.min_area = 2.5e-5;
    t.Reset();
    g->fine = std::make_unique<SolveRun>(RunSolve(BuiltinCornellBox(), fine, nullptr));
    g->fine_solve_seconds = t.Seconds();
    Camera camera = g->run->scene.camera;
    camera.width = camera.height = kSize;
    g->view = MakeReferenceView(*g->run, camera, kReferenceSpp, 99);
    return g;
}

nlohmann::json Info(const GatherBench& g) {
    return {{"solve_seconds", g.solve_seconds},
            {"reference_spp", kReferenceSpp},
            {"reference_seconds", g.view.reference_seconds},
            {"width", g.view.camera.width},
            {"height", g.view.camera.height}};
}

}  // namespace

std::vector<BenchCase> GatherCases() {
    auto state = std::make_shared<std::shared_ptr<GatherBench>>();
    auto get = [state]() {
        if (!*state) *state = MakeGatherBench();
        return *state;
    };
    std::vector<BenchCase> cases;
    struct GatherCase {
        std::string name;
        int spp;
        bool all_sources, fine;
    };
    for (const GatherCase& gc :
         std::vector<GatherCase>{{"gather-1spp", 1, false, false},
                                 {"gather-4spp", 4, false, false},
                                 {"gather-16spp", 16, false, false},
                                 {"gather-all-sources-4spp", 4, true, false},
                                 {"fine-gather-4spp", 4, false, true},
                                 {"fine-gather-all-sources-4spp", 4, true, true}}) {
        cases.push_back(
            {gc.name, [=]() {
                 const auto g = get();
                 const SolveRun& run = gc.fine ? *g->fine : *g->run;
                 double gather_seconds = 0;
                 const Image img = TimedGather(
                     run, g->view.camera, gc.spp,
                     gc.all_sources ? GatherSources::All : GatherSources::Emitters, gather_seconds);
                 nlohmann::json j = Info(*g);
                 const double solve = gc.fine ? g->fine_solve_seconds : g->solve_seconds;
                 j["solve_seconds"] = solve;
                 j["solve_settings"] = SettingsJson(run.settings);
                 j["links"] = run.system->links().size();
                 j["gather_seconds"] = gather_seconds;
                 j["relative_rmse"] = g->view.Error(img);
                 j["solve_plus_gather_seconds"] = solve + gather_seconds;
                 return j;
             }});
    }
    cases.push_back(
        {"path-tracer-sweep", [=]() {
             const auto g = get();
             const nlohmann::json sweep = PathTracerSweep(*g->run, g->view, {4, 16, 64, 256});
             nlohmann::json j = Info(*g);
             j["sweep"] = sweep;
             // The path tracer's time to 2% error, from the last point of the sweep.
             const nlohmann::json& last = sweep.back();
             j["seconds_to_2_percent"] = SecondsToError(last["seconds"].get<double>(),
                                                        last["relative_rmse"].get<double>(), 0.02);
             return j;
         }});
    return cases;
}

}  // namespace wavelux::tools
