// `wavelux bench --suite glossy`: the glossy Cornell box (builtin:cornell-glossy) at 256×256.
// One case solves it with the radiance transport at the `solve` defaults (coefficients, links,
// time per phase, peak RSS); the others render the final gather from that solution for the
// scene's camera and for a second view, against high-spp path-traced references, and time the
// path tracer to the same error on the second view (the view change a solution pays once).
// Two more solve it on the full directional grid and with importance for the scene camera.
// The RenderPark scenes cube.mgf (sharp lobes on every surface) and floor_gloss.mgf compare the
// default solve (radiance transport) with --transport radiosity: time and peak RSS of each.
// cube.mgf and the glossy box at 128² compare the default solve's final gather with 4096-spp
// path-traced references.

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/bench_case.h"
#include "bench/reference_view.h"
#include "peak_rss.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "radiance/glossy_transport.h"
#include "scene/loader.h"
#include "util/error.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

constexpr int kSize = 256;
constexpr int kReferenceSpp = 1024;

struct GlossyBench {
    std::unique_ptr<SolveRun> run;
    double solve_seconds = 0;
    ReferenceView views[2];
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
    g.run = std::make_unique<SolveRun>(RunSolve(BuiltinCornellBox(true), SolveSettings{}, nullptr));
    g.solve_seconds = t.Seconds();
}

GlossyBench& Ready() {
    GlossyBench& g = State();
    if (!g.run) Solve();
    if (!g.references) {
        for (int v = 0; v < 2; ++v)
            g.views[v] = MakeReferenceView(*g.run, View(g.run->scene, v), kReferenceSpp,
                                           101 + std::uint64_t(v));
        g.references = true;
    }
    return g;
}

nlohmann::json Gather(int view_index, int spp) {
    GlossyBench& g = Ready();
    const ReferenceView& view = g.views[view_index];
    double seconds = 0;
    const Image image = TimedGather(*g.run, view.camera, spp, GatherSources::All, seconds);
    return {{"view", view_index},
            {"spp", spp},
            {"width", kSize},
            {"height", kSize},
            {"gather_seconds", seconds},
            {"solve_seconds", g.solve_seconds},
            {"solve_plus_gather_seconds", g.solve_seconds + seconds},
            {"relative_rmse", view.Error(image)},
            {"reference_spp", kReferenceSpp},
            {"reference_seconds", view.reference_seconds}};
}

// A solve of the glossy box with other settings, and its 4-spp gather of `view`.
struct VariantSolve {
    SolveRun run;
    double solve_seconds = 0, gather_seconds = 0, relative_rmse = 0;
};

VariantSolve SolveVariant(const SolveSettings& settings, const ReferenceView& view) {
    Timer t;
    VariantSolve v{RunSolve(BuiltinCornellBox(true), settings, nullptr)};
    v.solve_seconds = t.Seconds();
    const Image image = TimedGather(v.run, view.camera, 4, GatherSources::All, v.gather_seconds);
    v.relative_rmse = view.Error(image);
    return v;
}

// The variant's size, times and error, as both variant cases report them.
nlohmann::json VariantJson(const VariantSolve& v) {
    return {{"links", v.run.system->links().size()},
            {"coefficients", v.run.glossy->coefficient_count()},
            {"directional_cells", v.run.glossy->cell_count()},
            {"radiance_bytes", v.run.glossy->MemoryBytes()},
            {"solve_seconds", v.solve_seconds},
            {"gather_seconds_view1_4spp", v.gather_seconds},
            {"relative_rmse_view1_4spp", v.relative_rmse}};
}

// The default solve of RenderPark scene `file` (under WAVELUX_SHARED_DIR or ../shared) against
// the same solve with diffuse transport: solve time, links and peak RSS of each, and ratios.
// The path of RenderPark scene `file` under WAVELUX_SHARED_DIR (or ../shared); a missing one is
// a SceneError naming the path (bad input, exit 2).
std::string SharedScene(const char* file) {
    const char* env = std::getenv("WAVELUX_SHARED_DIR");
    const std::filesystem::path shared = env && *env
                                             ? std::filesystem::path(env)
                                             : std::filesystem::current_path() / ".." / "shared";
    const std::string path = (shared / "scenes" / "mgf" / file).string();
    if (!std::filesystem::exists(path))
        throw SceneError({path, 0, {}},
                         "file does not exist (set WAVELUX_SHARED_DIR to the "
                         "folder holding scenes/mgf)");
    return path;
}

nlohmann::json TransportComparison(const char* file) {
    const std::string path = SharedScene(file);
    nlohmann::json j{{"scene", path}};
    for (const TransportMode mode : {TransportMode::Radiosity, TransportMode::Auto}) {
        SolveSettings settings;
        settings.transport = mode;
        Scene scene = LoadScene(path);
        ResetPeakRss();
        Timer t;
        const SolveRun run = RunSolve(std::move(scene), settings, nullptr);
        const double seconds = t.Seconds();
        j[mode == TransportMode::Auto ? "default" : "radiosity"] = {
            {"transport", ToString(run.transport)},
            {"solve_seconds", seconds},
            {"links", run.system->links().size()},
            {"elements", run.system->hierarchy().size()},
            {"converged", run.result.converged},
            {"directional_cells", run.glossy ? run.glossy->cell_count() : 0},
            {"peak_rss_bytes", PeakRssBytes()}};
    }
    j["time_ratio"] =
        j["default"]["solve_seconds"].get<double>() / j["radiosity"]["solve_seconds"].get<double>();
    j["peak_rss_ratio"] = double(j["default"]["peak_rss_bytes"].get<std::size_t>()) /
                          double(j["radiosity"]["peak_rss_bytes"].get<std::size_t>());
    return j;
}

// The final gather of the default solve of `spec` (a RenderPark file name or a built-in scene)
// from its scene camera at `size`², at the default spp and at 16, against a `reference_spp`
// path-traced reference (lights and silhouettes masked, its noise removed from the error and
// stated as the mean relative standard error over the pixels compared).
nlohmann::json GatherAgainstReference(const std::string& spec, int size, int reference_spp) {
    const std::string path = spec.rfind("builtin:", 0) == 0 ? spec : SharedScene(spec.c_str());
    Timer t;
    const SolveRun run = RunSolve(LoadScene(path), SolveSettings{}, nullptr);
    const double solve_seconds = t.Seconds();
    Camera camera = run.scene.camera;
    camera.width = camera.height = size;
    const ReferenceView view = MakeReferenceView(run, camera, reference_spp, 4242);
    double noise = 0, count = 0;
    for (std::size_t i = 0; i < view.interior.size(); ++i) {
        if (!view.interior[i]) continue;
        const double mean = view.reference.pixels[i].Average();
        if (mean > 0) noise += view.reference_stderr.pixels[i].Average() / mean, ++count;
    }
    nlohmann::json j{{"scene", path},
                     {"transport", ToString(run.transport)},
                     {"links", run.system->links().size()},
                     {"solve_seconds", solve_seconds},
                     {"width", size},
                     {"height", size},
                     {"reference_spp", reference_spp},
                     {"reference_seconds", view.reference_seconds},
                     {"reference_mean_relative_stderr", count > 0 ? noise / count : 0.0},
                     {"pixels_compared", count}};
    nlohmann::json gathers = nlohmann::json::array();
    for (const int spp : {int(SolveSettings{}.spp), 16}) {
        double seconds = 0;
        const Image image = TimedGather(run, camera, spp, SolveSettings{}.gather_sources, seconds);
        gathers.push_back(
            {{"spp", spp}, {"gather_seconds", seconds}, {"relative_rmse", view.Error(image)}});
    }
    j["gathers"] = gathers;
    return j;
}

}  // namespace

std::vector<BenchCase> GlossyCases() {
    std::vector<BenchCase> cases;
    cases.push_back({"solve", []() {
                         Solve();
                         const SolveRun& run = *State().run;
                         const RadiositySystem& sys = *run.system;
                         nlohmann::json j;
                         j["transport"] = ToString(run.transport);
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
                         settings.directions = DirectionMode::Uniform;
                         const VariantSolve v = SolveVariant(settings, g.views[0]);
                         const nlohmann::json adaptive = Gather(0, 4);
                         nlohmann::json j = VariantJson(v);
                         j.update(
                             {{"adaptive_coefficients", g.run->glossy->coefficient_count()},
                              {"adaptive_solve_seconds", g.solve_seconds},
                              {"adaptive_gather_seconds_view1_4spp", adaptive["gather_seconds"]},
                              {"adaptive_relative_rmse_view1_4spp", adaptive["relative_rmse"]}});
                         return j;
                     }});
    // View-dependent refinement for the scene camera (view 1): importance through the glossy
    // transport's directional adjoint, links weighted by their receiver's importance and
    // directional cells by their directions'; against the default solve at the same view.
    cases.push_back({"solve-importance", []() {
                         GlossyBench& g = Ready();
                         SolveSettings settings;
                         settings.importance = true;
                         const VariantSolve v = SolveVariant(settings, g.views[0]);
                         const nlohmann::json plain = Gather(0, 4);
                         nlohmann::json j = VariantJson(v);
                         j.update({{"importance_seconds", v.run.times.at("importance")},
                                   {"default_links", g.run->system->links().size()},
                                   {"default_coefficients", g.run->glossy->coefficient_count()},
                                   {"default_solve_seconds", g.solve_seconds},
                                   {"default_relative_rmse_view1_4spp", plain["relative_rmse"]}});
                         return j;
                     }});
    for (int view = 0; view < 2; ++view)
        for (int spp : {4, 16})
            cases.push_back(
                {"gather-view" + std::to_string(view + 1) + "-" + std::to_string(spp) + "spp",
                 [view, spp]() { return Gather(view, spp); }});
    cases.push_back(
        {"path-tracer-view2", []() {
             GlossyBench& g = Ready();
             const nlohmann::json sweep = PathTracerSweep(*g.run, g.views[1], {4, 16, 64});
             // The gather's error on this view (4 spp), and the path tracer's time
             // to reach it from the last point of the sweep.
             const nlohmann::json gather = Gather(1, 4);
             const double target = gather["relative_rmse"].get<double>();
             const double to_target =
                 SecondsToError(sweep.back()["seconds"].get<double>(),
                                sweep.back()["relative_rmse"].get<double>(), target);
             return nlohmann::json{
                 {"sweep", sweep},
                 {"gather_relative_rmse", target},
                 {"gather_seconds", gather["gather_seconds"]},
                 {"path_tracer_seconds_to_gather_error", to_target},
                 {"gather_speedup", to_target / gather["gather_seconds"].get<double>()}};
         }});
    cases.push_back({"cube-mgf-transports", []() { return TransportComparison("cube.mgf"); }});
    cases.push_back(
        {"floor-gloss-mgf-transports", []() { return TransportComparison("floor_gloss.mgf"); }});
    cases.push_back({"cube-mgf-gather-vs-4096spp",
                     []() { return GatherAgainstReference("cube.mgf", 128, 4096); }});
    cases.push_back({"cornell-glossy-gather-vs-4096spp",
                     []() { return GatherAgainstReference("builtin:cornell-glossy", 128, 4096); }});
    return cases;
}

}  // namespace wavelux::tools
