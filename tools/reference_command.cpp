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
#include "io/exr.h"
#include "io/png.h"
#include "render/path_tracer.h"
#include "scene_json.h"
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
    ReferenceSettings settings;
    std::string out = "reference.exr";
    int width = 0, height = 0;  // 0: the scene camera's
    double exposure = 0;
    int threads = 0;
    bool quiet = false, verbose = false, stats = false;
};

void CheckOutputPath(const std::string& out) {
    const std::filesystem::path path(out);
    if (path.filename().empty()) throw IoError(out, "output is not a file name");
    const auto dir = path.parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw IoError(out, "output directory does not exist");
    if (path.extension() == ".png" || path.extension() == ".PNG")
        throw SettingsError(fmt::format(
            "--out {}: the image is OpenEXR; the PNG preview is written beside it", out));
}

int RunReference(const ReferenceOptions& opt) {
    InstallStderrLog(opt.quiet, opt.verbose);
    TerminalProgress progress(opt.quiet);
    const ThreadLimit threads(opt.threads);
    stats::ResetAll();
    Timer total;

    // Check everything cheap before the render so a typo does not cost the whole run.
    CheckOutputPath(opt.out);
    WithImageSize(Camera{}, opt.width, opt.height);  // validates the sizes

    const Scene scene = LoadSceneVerbose(opt.scene);
    const Camera camera = WithImageSize(scene.camera, opt.width, opt.height);

    const Visibility visibility(scene);
    Log::Info("scene    {}: {} surfaces, BVH built in {:.3f} s", scene.source,
              scene.surfaces.size(), visibility.build_seconds());

    Timer render_timer;
    Image standard_error;
    const Image image =
        RenderReference(scene, visibility, camera, opt.settings, &progress, &standard_error);
    const double render_seconds = render_timer.Seconds();

    WriteExr(opt.out, image, {{"stderr", &standard_error}});
    std::filesystem::path png = opt.out;
    png.replace_extension(".png");
    WritePngPreview(png.string(), image, opt.exposure);
    Log::Info("wrote {} and {}", opt.out, png.string());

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
                     scene.source.c_str(), camera.width, camera.height, opt.settings.spp,
                     render_seconds, render_seconds / opt.settings.spp, mean,
                     n > 0 ? 100.0 * rel / double(n) : 0.0, total.Seconds());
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
    sub->add_option("--spp", opt->settings.spp, "Paths per pixel")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    sub->add_option("--seed", opt->settings.seed, "Random seed")->capture_default_str();
    sub->add_option("--max-depth", opt->settings.max_depth, "Maximum number of bounces")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    sub->add_option("--rr-depth", opt->settings.rr_depth, "Bounces before Russian roulette")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    sub->add_option(
           "--out", opt->out,
           "Output image (OpenEXR, with a 'stderr' layer); a PNG preview is written beside it")
        ->capture_default_str();
    sub->add_option("--width", opt->width, "Image width (default: the scene camera's)");
    sub->add_option("--height", opt->height, "Image height (default: the scene camera's)");
    sub->add_option("--exposure", opt->exposure, "Exposure (stops) of the PNG preview")
        ->capture_default_str();
    sub->add_option("--threads", opt->threads, "Worker threads (0: all cores)")
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "No progress or informational output");
    sub->add_flag("--verbose,-v", opt->verbose, "Debug output");
    sub->add_flag("--stats", opt->stats, "Print named counters at the end");
    registry.Add(sub, [opt]() { return RunReference(*opt); });
}

}  // namespace wavelux::tools
