// `wavelux solve [SCENE] ...`: hierarchical radiosity end to end — load, link, solve, render,
// report. The main job of the program.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "clustering/density_grid.h"
#include "commands.h"
#include "io/atomic_file.h"
#include "io/exr.h"
#include "io/png.h"
#include "render/display.h"
#include "render/final_gather.h"
#include "render/mesh_export.h"
#include "scene_json.h"
#include "solve_pipeline.h"
#include "terminal.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {

void RegisterSolve(CLI::App& app, CommandRegistry& registry) {
    auto opt = std::make_shared<SolveCliOptions>();
    CLI::App* sub =
        app.add_subcommand("solve", "Solve a scene by hierarchical radiosity and render it");
    AddSolveOptions(*sub, *opt);
    sub->add_option("--out", opt->out, "Output image (OpenEXR); a PNG preview is written beside it")
        ->capture_default_str();
    sub->add_option("--report", opt->report, "Write a JSON report");
    sub->add_option("--export-mesh", opt->mesh,
                    "Write the leaf elements as a PLY mesh with radiance colours");
    sub->add_option("--exposure", opt->exposure, "Exposure (stops) of the PNG preview")
        ->capture_default_str();
    sub->add_option("--spp", opt->spp, "Samples per pixel of the image")->capture_default_str();
    sub->add_option("--width", opt->width, "Image width (default: the scene camera's)");
    sub->add_option("--height", opt->height, "Image height (default: the scene camera's)");
    sub->add_option("--render", opt->render,
                    "Image: gather (final gather of the strong links at every pixel) or display "
                    "(direct display of the element solution)")
        ->check(CLI::IsMember({"gather", "display"}))
        ->capture_default_str();
    sub->add_option("--gather-rays", opt->gather_rays,
                    "Fresh shadow rays per strong link and sample")
        ->check(CLI::Range(1, 64))
        ->capture_default_str();
    sub->add_option("--gather-sources", opt->gather_sources,
                    "Links re-gathered per pixel: from emitters (direct light) or from all sources")
        ->check(CLI::IsMember({"emitters", "all"}))
        ->capture_default_str();
    sub->add_option("--gather-threshold", opt->strong_fraction,
                    "Links carrying at least this fraction of an element's irradiance are "
                    "re-gathered per pixel")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "No progress or informational output");
    sub->add_flag("--verbose,-v", opt->verbose, "Debug output");
    sub->add_flag("--stats", opt->stats, "Print named counters at the end");
    registry.Add(sub, [opt]() { return RunSolve(*opt); });
}

int RunSolve(const SolveCliOptions& opt) {
    InstallStderrLog(opt.quiet, opt.verbose);
    TerminalProgress progress(opt.quiet);
    const ThreadLimit threads(opt.threads);
    stats::ResetAll();
    Timer total;

    // Check output paths before any work so a typo does not cost a whole solve.
    if (!opt.export_density.empty() &&
        std::filesystem::path(opt.export_density).extension() != ".vdb")
        throw SettingsError("--export-density must name a .vdb file: " + opt.export_density);
    for (const std::string* p : {&opt.out, &opt.report, &opt.mesh, &opt.export_density}) {
        if (p->empty()) continue;
        const auto dir = std::filesystem::path(*p).parent_path();
        if (!dir.empty() && !std::filesystem::is_directory(dir))
            throw IoError(*p, "output directory does not exist");
    }

    WithImageSize(Camera{}, opt.width, opt.height);  // validates the sizes
    SolveRun run = RunSolvePipeline(opt, &progress);
    const Camera camera = WithImageSize(run.scene.camera, opt.width, opt.height);

    Timer render_timer;
    DisplaySettings ds;
    ds.spp = opt.spp;
    ds.seed = run.settings.seed;
    const Image display = RenderDisplay(*run.system, *run.visibility, camera, ds, &progress);
    FinalGatherImages gathered;
    if (opt.render == "gather") {
        FinalGatherSettings gs;
        gs.spp = opt.spp;
        gs.shadow_rays = opt.gather_rays;
        gs.strong_fraction = opt.strong_fraction;
        gs.sources = opt.gather_sources == "all" ? GatherSources::All : GatherSources::Emitters;
        gs.seed = run.settings.seed;
        gathered = RenderFinalGather(*run.system, *run.visibility, camera, gs, &progress);
    }
    const Image& image = opt.render == "gather" ? gathered.image : display;
    run.times["render"] = render_timer.Seconds();

    Timer write_timer;
    if (!opt.out.empty()) {
        std::vector<std::pair<std::string, const Image*>> layers{{"display", &display}};
        if (opt.render == "gather") layers.emplace_back("samples", &gathered.samples);
        WriteExr(opt.out, image, layers);
        std::filesystem::path png = opt.out;
        png.replace_extension(".png");
        WritePngPreview(png.string(), image, opt.exposure);
        Log::Info("wrote {} and {}", opt.out, png.string());
    }
    if (!opt.mesh.empty()) {
        const std::size_t faces = ExportRadianceMesh(*run.system, opt.mesh, opt.exposure);
        Log::Info("wrote {} ({} faces)", opt.mesh, faces);
    }
    if (!opt.export_density.empty()) {
        if (!run.clusters)
            throw SettingsError(
                "--export-density needs clustering (this solve ran with "
                "--clustering none)");
        const DensityGrid& grid = run.clusters->density(&progress);
        grid.WriteVdb(opt.export_density);
        Log::Info("wrote {} ({} active voxels of {:.4g})", opt.export_density, grid.active_voxels(),
                  grid.voxel_size());
    }
    run.times["write"] = write_timer.Seconds();
    run.times["total"] = total.Seconds();
    if (!opt.report.empty()) {
        WriteFileAtomic(opt.report, SolveReportJson(run).dump(2) + "\n");
        Log::Info("wrote {}", opt.report);
    }
    if (!opt.quiet) {
        std::fprintf(
            stderr, "%s: %zu elements, %zu links, %d iterations, residual %.3g (%s), %.2f s\n",
            run.scene.source.c_str(), run.system->hierarchy().size(), run.system->links().size(),
            run.result.total_iterations, run.result.last.residual,
            run.result.converged ? "converged" : "not converged", run.times["total"]);
    }
    if (opt.stats) PrintStats();
    return 0;
}

}  // namespace wavelux::tools
