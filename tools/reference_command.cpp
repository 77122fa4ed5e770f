// `wavelux reference [SCENE] --spp N ...`: an unbiased path-traced reference image of the
// radiosity model (Lambertian, front-side emitters), with its per-pixel standard error, to
// compare radiosity solutions against (`wavelux compare`).

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "output_files.h"
#include "pipeline/report.h"
#include "pipeline/settings.h"
#include "reference/path_tracer.h"
#include "setting_flags.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/stats.h"
#include "util/timer.h"
#include "visibility/visibility.h"

namespace wavelux::tools {
namespace {

struct ReferenceOptions {
    std::string scene;
    SettingFlags settings;
    std::string out = "reference.exr";
    bool quiet = false, verbose = false, stats = false;
};

int RunReference(const ReferenceOptions& opt) {
    InstallStderrLog(opt.quiet, opt.verbose);
    TerminalProgress progress(opt.quiet);
    const SolveSettings settings = opt.settings.Resolve(nullptr);
    const ThreadLimit threads(int(settings.threads));
    stats::ResetAll();
    Timer total;

    // Check everything cheap before the render so a typo does not cost the whole run.
    CheckImageOutput(opt.out, "--out");
    const Scene scene = LoadSceneLogged(opt.scene);
    RequireSurfaces(scene);
    const Camera camera = ImageCamera(settings, scene);
    ReferenceSettings rs;
    rs.spp = int(settings.spp);
    rs.seed = settings.seed;
    rs.max_depth = int(settings.max_depth);
    rs.rr_depth = int(settings.rr_depth);

    const Visibility visibility(scene);
    Log::Info("scene    {}: {} surfaces, BVH built in {:.3f} s", scene.source,
              scene.surfaces.size(), visibility.build_seconds());

    Timer render_timer;
    Image standard_error;
    const Image image = RenderReference(scene, visibility, camera, rs, &progress, &standard_error);
    const double render_seconds = render_timer.Seconds();

    WriteImageAndPreview(opt.out, image, {{"stderr", &standard_error}}, settings.exposure);
    Log::Info("wrote {} and {}", opt.out, PreviewPath(opt.out));

    if (!opt.quiet) {
        // Mean relative standard error of the pixel means (over pixels with signal).
        double rel = 0, mean = 0;
        std::size_t n = 0;
        for (std::size_t i = 0; i < image.pixels.size(); ++i) {
            const double v = image.pixels[i].Average();
            mean += v;
            if (v > 0) {
                rel += standard_error.pixels[i].Average() / v;
                ++n;
            }
        }
        mean /= double(std::max<std::size_t>(1, image.pixels.size()));
        std::fprintf(stderr,
                     "%s: %dx%d, %d spp, %.2f s render (%.3f s per spp), image mean %.4g, mean "
                     "relative standard error %.2f%%, %.2f s total\n",
                     scene.source.c_str(), camera.width, camera.height, rs.spp, render_seconds,
                     render_seconds / rs.spp, mean, n > 0 ? 100.0 * rel / double(n) : 0.0,
                     total.Seconds());
    }
    if (opt.stats) PrintStats();
    return 0;
}

}  // namespace

void RegisterReference(CLI::App& app, CommandRegistry& registry) {
    auto opt = std::make_shared<ReferenceOptions>();
    CLI::App* sub = app.add_subcommand(
        "reference", "Render an unbiased path-traced reference image of the radiosity model");
    sub->add_option("scene", opt->scene,
                    "OBJ, MGF or JSON scene, or builtin:NAME (default: builtin:cornell)");
    SolveSettings defaults;
    defaults.spp = 64;
    opt->settings.Add(
        *sub, {"spp", "seed", "max_depth", "rr_depth", "width", "height", "exposure", "threads"},
        {}, defaults);
    sub->add_option(
           "--out", opt->out,
           "Output image (OpenEXR, with a 'stderr' layer); a PNG preview is written beside it")
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "No progress or informational output");
    sub->add_flag("--verbose,-v", opt->verbose, "Debug output");
    sub->add_flag("--stats", opt->stats, "Print named counters at the end");
    registry.Add(sub, [opt]() { return RunReference(*opt); });
}

}  // namespace wavelux::tools
