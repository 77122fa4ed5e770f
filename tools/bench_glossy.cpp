// `wavelux bench --suite glossy`: the glossy Cornell box (builtin:cornell-glossy) at 256×256.
// One case solves it with the radiance transport at the `solve` defaults (coefficients, links,
// time per phase, peak RSS); the others render the final gather from that solution for the
// scene's camera and for a second view, against high-spp path-traced references, and time the
// path tracer to the same error on the second view (the view change a solution pays once).
// One more solves with importance for the scene camera.

#include <cmath>
#include <memory>

#include "bench_case.h"
#include "render/final_gather.h"
#include "render/image_metrics.h"
#include "render/path_tracer.h"
#include "scene/loader.h"
#include "solve_pipeline.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

constexpr int kSize = 256;
constexpr int kReferenceSpp = 1024;

struct GlossyView {
    Camera camera;
    Image reference, reference_stderr;
    std::vector<std::uint8_t> interior;
    double reference_seconds = 0;
};

struct GlossyBench {
    std::unique_ptr<SolveRun> run;
    double solve_seconds = 0;
    GlossyView views[2];
    bool references = false;
};

GlossyBench& State() {
    static GlossyBench state;
    return state;
}

Camera View(const Scene& scene, int index) {
    Camera c = scene.camera;
    c.width = c.height = kSize;
    if (index == 1) {  // high in a front corner, looking down across the floor
        c.eye = {60, 420, 20};
        c.target = {360, 80, 400};
        c.fov_deg = 55;
    }
    return c;
}

void Solve() {
    GlossyBench& g = State();
    Timer t;
    g.run = std::make_unique<SolveRun>(
        RunSolveOnScene(BuiltinCornellBox(true), SolveSettings{}, nullptr));
    g.solve_seconds = t.Seconds();
}

GlossyBench& Ready() {
    GlossyBench& g = State();
    if (!g.run) Solve();
    if (!g.references) {
        for (int v = 0; v < 2; ++v) {
            GlossyView& view = g.views[v];
            view.camera = View(g.run->scene, v);
            ReferenceSettings rs;
            rs.spp = kReferenceSpp;
            rs.seed = 101 + std::uint64_t(v);
            Timer t;
            view.reference = RenderReference(g.run->scene, *g.run->visibility, view.camera, rs,
                                             nullptr, &view.reference_stderr);
            view.reference_seconds = t.Seconds();
            view.interior = InteriorPixelMask(g.run->scene, *g.run->visibility, view.camera);
        }
        g.references = true;
    }
    return g;
}

double Error(const GlossyView& v, const Image& image) {
    return NoiseCorrectedRelativeRmse(image, v.reference, v.reference_stderr, &v.interior);
}

nlohmann::json Gather(int view_index, int spp) {
    GlossyBench& g = Ready();
    const GlossyView& view = g.views[view_index];
    FinalGatherSettings gs;
    gs.spp = spp;
    gs.sources = GatherSources::All;
    Timer t;
    const Image image =
        RenderFinalGather(*g.run->system, *g.run->visibility, view.camera, gs, nullptr).image;
    const double seconds = t.Seconds();
    return {{"view", view_index},
            {"spp", spp},
            {"width", kSize},
            {"height", kSize},
            {"gather_seconds", seconds},
            {"solve_seconds", g.solve_seconds},
            {"solve_plus_gather_seconds", g.solve_seconds + seconds},
            {"relative_rmse", Error(view, image)},
            {"reference_spp", kReferenceSpp},
            {"reference_seconds", view.reference_seconds}};
}

}  // namespace

std::vector<BenchCase> GlossyCases() {
    std::vector<BenchCase> cases;
    cases.push_back({"solve", []() {
                         Solve();
                         const SolveRun& run = *State().run;
                         const RadiositySystem& sys = *run.system;
                         nlohmann::json j;
                         j["transport"] = run.transport;
                         j["settings"] = SettingsJson(run.settings);
                         j["links"] = sys.links().size();
                         j["radiance_links"] = sys.links().CountKind(LinkKind::Radiance);
                         j["elements"] = sys.hierarchy().size();
                         j["coefficients"] = run.glossy ? run.glossy->coefficient_count() : 0;
                         j["directional_cells"] = run.glossy ? run.glossy->cell_count() : 0;
                         j["radiance_bytes"] = run.glossy ? run.glossy->MemoryBytes() : 0;
                         j["iterations"] = run.result.total_iterations;
                         j["converged"] = run.result.converged;
                         j["times"] = run.times;
                         j["peak_rss_bytes"] = PeakRssBytes();
                         return j;
                     }});
    // The same solve on the full directional grid: what the adaptive cells save, and the
    // image error they cost (view 1, 4 spp, against the same reference).
    cases.push_back({"solve-uniform-directions", []() {
                         GlossyBench& g = Ready();
                         SolveSettings settings;
                         settings.directions = "uniform";
                         Timer t;
                         const SolveRun run =
                             RunSolveOnScene(BuiltinCornellBox(true), settings, nullptr);
                         const double solve_seconds = t.Seconds();
                         FinalGatherSettings gs;
                         gs.spp = 4;
                         gs.sources = GatherSources::All;
                         Timer gather;
                         const Image image = RenderFinalGather(*run.system, *run.visibility,
                                                               g.views[0].camera, gs, nullptr)
                                                 .image;
                         const double gather_seconds = gather.Seconds();
                         const nlohmann::json adaptive = Gather(0, 4);
                         return nlohmann::json{
                             {"links", run.system->links().size()},
                             {"coefficients", run.glossy->coefficient_count()},
                             {"directional_cells", run.glossy->cell_count()},
                             {"radiance_bytes", run.glossy->MemoryBytes()},
                             {"solve_seconds", solve_seconds},
                             {"gather_seconds_view1_4spp", gather_seconds},
                             {"relative_rmse_view1_4spp", Error(g.views[0], image)},
                             {"adaptive_coefficients", g.run->glossy->coefficient_count()},
                             {"adaptive_solve_seconds", g.solve_seconds},
                             {"adaptive_gather_seconds_view1_4spp", adaptive["gather_seconds"]},
                             {"adaptive_relative_rmse_view1_4spp", adaptive["relative_rmse"]}};
                     }});
    // View-dependent refinement for the scene camera (view 1): importance through the glossy
    // transport's directional adjoint, links weighted by their receiver's importance and
    // directional cells by their directions'; against the default solve at the same view.
    cases.push_back(
        {"solve-importance", []() {
             GlossyBench& g = Ready();
             SolveSettings settings;
             settings.importance = "on";
             Timer t;
             const SolveRun run = RunSolveOnScene(BuiltinCornellBox(true), settings, nullptr);
             const double solve_seconds = t.Seconds();
             FinalGatherSettings gs;
             gs.spp = 4;
             gs.sources = GatherSources::All;
             Timer gather;
             const Image image =
                 RenderFinalGather(*run.system, *run.visibility, g.views[0].camera, gs, nullptr)
                     .image;
             const double gather_seconds = gather.Seconds();
             const nlohmann::json plain = Gather(0, 4);
             return nlohmann::json{{"links", run.system->links().size()},
                                   {"coefficients", run.glossy->coefficient_count()},
                                   {"directional_cells", run.glossy->cell_count()},
                                   {"radiance_bytes", run.glossy->MemoryBytes()},
                                   {"solve_seconds", solve_seconds},
                                   {"importance_seconds", run.times.at("importance")},
                                   {"gather_seconds_view1_4spp", gather_seconds},
                                   {"relative_rmse_view1_4spp", Error(g.views[0], image)},
                                   {"default_links", g.run->system->links().size()},
                                   {"default_coefficients", g.run->glossy->coefficient_count()},
                                   {"default_solve_seconds", g.solve_seconds},
                                   {"default_relative_rmse_view1_4spp", plain["relative_rmse"]}};
         }});
    for (int view = 0; view < 2; ++view)
        for (int spp : {4, 16})
            cases.push_back(
                {"gather-view" + std::to_string(view + 1) + "-" + std::to_string(spp) + "spp",
                 [view, spp]() { return Gather(view, spp); }});
    cases.push_back(
        {"path-tracer-view2", []() {
             GlossyBench& g = Ready();
             const GlossyView& view = g.views[1];
             nlohmann::json sweep = nlohmann::json::array();
             double seconds = 0, error = 0;
             for (int spp : {4, 16, 64}) {
                 ReferenceSettings rs;
                 rs.spp = spp;
                 rs.seed = 7;
                 Timer t;
                 const Image img =
                     RenderReference(g.run->scene, *g.run->visibility, view.camera, rs, nullptr);
                 seconds = t.Seconds();
                 error = Error(view, img);
                 sweep.push_back({{"spp", spp}, {"seconds", seconds}, {"relative_rmse", error}});
             }
             // The gather's error on this view (4 spp), and the path tracer's time
             // to reach it: its error falls like spp^(-1/2) from the last point.
             const nlohmann::json gather = Gather(1, 4);
             const double target = gather["relative_rmse"].get<double>();
             const double to_target = seconds * (error / target) * (error / target);
             return nlohmann::json{
                 {"sweep", sweep},
                 {"gather_relative_rmse", target},
                 {"gather_seconds", gather["gather_seconds"]},
                 {"path_tracer_seconds_to_gather_error", to_target},
                 {"gather_speedup", to_target / gather["gather_seconds"].get<double>()}};
         }});
    return cases;
}

}  // namespace wavelux::tools
