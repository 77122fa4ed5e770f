// `wavelux study clustering SCENE... [--eps E1,E2,...] [--reference FILE]...`: the clustering
// study (study.h) as a command. All input is checked before any solve and before the output
// directory is touched; the outputs are written only once all runs are done: a Markdown table,
// all numbers as JSON, and two log-log plots (error vs time; links vs k, or vs ε for a single
// scene).

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "commands.h"
#include "io/atomic_file.h"
#include "io/png.h"
#include "output_files.h"
#include "pipeline/solve_run.h"
#include "plot.h"
#include "study/study.h"
#include "terminal.h"
#include "util/error.h"
#include "util/log.h"
#include "util/parallel.h"

namespace wavelux::tools {
namespace {

using namespace study;
namespace fs = std::filesystem;

constexpr const char* kDefaultEps = "1e-4,3e-5";
constexpr std::size_t kDefaultMaxUnclustered = 20000;

struct StudyOptions {
    std::vector<std::string> scenes;
    std::string eps = kDefaultEps;
    std::vector<std::string> references;
    std::string out = "clustering_study";
    std::size_t max_unclustered = kDefaultMaxUnclustered;
    int threads = 0;
    bool quiet = false;
};

// The --eps list: numbers in (0, 1), each listed once, sorted coarse to fine.
std::vector<double> ParseEpsList(const std::string& text) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        std::string item = text.substr(start, comma - start);
        item.erase(0, item.find_first_not_of(" \t"));
        item.erase(item.find_last_not_of(" \t") + 1);
        double v = 0;
        const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
        if (item.empty() || ec != std::errc() || end != item.data() + item.size())
            throw SettingsError(fmt::format(
                "--eps: '{}' is not a number (expected a comma-separated list such as {})", item,
                kDefaultEps));
        if (!(v > 0 && v < 1))
            throw SettingsError(fmt::format("--eps: {} is outside (0, 1)", item));
        if (std::find(out.begin(), out.end(), v) != out.end())
            throw SettingsError(fmt::format("--eps: {} is listed twice", item));
        out.push_back(v);
        start = comma + 1;
    }
    std::sort(out.begin(), out.end(), std::greater<>());  // coarse to fine
    return out;
}

// Creates the output directory (if needed) and checks that files can be created in it; a
// directory this created is removed again unless Keep() is called.
class OutputDirectory {
  public:
    explicit OutputDirectory(const std::string& dir) : dir_(dir) {
        std::error_code ec;
        if (fs::exists(dir_, ec)) {
            if (!fs::is_directory(dir_, ec))
                throw SettingsError(fmt::format("--out {}: exists and is not a directory", dir_));
        } else {
            fs::create_directories(dir_, ec);
            if (ec)
                throw SettingsError(
                    fmt::format("--out {}: cannot create the directory ({})", dir_, ec.message()));
            created_ = true;
        }
        try {
            AtomicFile probe((fs::path(dir_) / "clustering_study.md").string());
        } catch (const IoError&) {
            RemoveIfCreated();
            throw SettingsError(fmt::format("--out {}: the directory is not writable", dir_));
        }
    }
    ~OutputDirectory() {
        if (!kept_) RemoveIfCreated();
    }
    OutputDirectory(const OutputDirectory&) = delete;
    OutputDirectory& operator=(const OutputDirectory&) = delete;
    void Keep() { kept_ = true; }
    std::string File(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  private:
    void RemoveIfCreated() noexcept {
        std::error_code ec;
        if (created_) fs::remove(dir_, ec);  // only if still empty
    }
    std::string dir_;
    bool created_ = false, kept_ = false;
};

int RunClusteringStudy(const StudyOptions& opt) {
    InstallStderrLog(opt.quiet, false);
    TerminalProgress progress(opt.quiet);
    const ThreadLimit threads(opt.threads);

    // All input is checked before any solve, and before the output directory is touched.
    const std::vector<double> eps = ParseEpsList(opt.eps);
    if (opt.threads < 0) throw SettingsError("--threads must be non-negative");
    if (!opt.references.empty() && opt.references.size() != opt.scenes.size())
        throw SettingsError(fmt::format(
            "--reference: give one per scene, in the order of the scenes ({} scene{}, {} "
            "reference{})",
            opt.scenes.size(), opt.scenes.size() == 1 ? "" : "s", opt.references.size(),
            opt.references.size() == 1 ? "" : "s"));
    std::vector<SceneStudy> studies;
    for (std::size_t i = 0; i < opt.scenes.size(); ++i) {
        SceneStudy st;
        st.spec = opt.scenes[i];
        st.scene = LoadSceneLogged(st.spec);
        if (st.scene.flatland)
            throw SettingsError(st.scene.source +
                                " is a flatland scene (segments); the clustering study needs "
                                "polygons");
        RequireSurfaces(st.scene);
        const SceneStats stats = st.scene.Stats();
        if (stats.emitters == 0)
            Log::Warning("{}: the scene has no emitters; every radiance is zero", st.scene.source);
        if (!st.scene.solver_settings.empty())
            Log::Warning(
                "{}: the scene's \"solver\" block is ignored (the study uses the solve "
                "defaults)",
                st.scene.source);
        st.fine_reference = opt.references.empty() || opt.references[i] == "auto";
        if (!st.fine_reference) st.reference = ReadReference(opt.references[i], st.scene);
        studies.push_back(std::move(st));
    }
    OutputDirectory out(opt.out);

    std::size_t run_count = 0;
    for (SceneStudy& st : studies) {
        Log::Info("scene    {}: {} surfaces", st.scene.source, st.scene.surfaces.size());
        if (st.fine_reference) ComputeFineReference(st, eps.back(), opt.max_unclustered, &progress);
        for (double e : eps)
            for (const char* mode : kModes) {
                st.rows.push_back(StudyRun(st, e, mode, opt.max_unclustered, &progress));
                run_count += !st.rows.back().skipped;
            }
    }

    // Everything is rendered in memory first, then written.
    const std::string md = StudyMarkdown(studies, eps, opt.max_unclustered);
    const std::string js = StudyJson(studies, eps, opt.max_unclustered, opt.threads).dump(2) + "\n";
    const Image error_plot = RenderPlot(ErrorVsTimePlot(studies));
    const Image links_plot = RenderPlot(LinksPlot(studies, eps));
    const std::string links_name = studies.size() == 1 ? "links_vs_eps.png" : "links_vs_k.png";
    WriteFileAtomic(out.File("clustering_study.md"), md);
    WriteFileAtomic(out.File("clustering_study.json"), js);
    WritePngPreview(out.File("error_vs_time.png"), error_plot);
    WritePngPreview(out.File(links_name), links_plot);
    out.Keep();

    if (!opt.quiet) {
        std::fputs(md.c_str(), stdout);
        std::fprintf(stderr,
                     "wrote %s: clustering_study.md, clustering_study.json, "
                     "error_vs_time.png, %s (%zu runs)\n",
                     opt.out.c_str(), links_name.c_str(), run_count);
    }
    return 0;
}

}  // namespace

void RegisterStudy(CLI::App& app, CommandRegistry& registry) {
    CLI::App* study = app.add_subcommand(
        "study",
        "Measurement studies: sweeps of one method against a reference, with tables "
        "and plots");
    study->require_subcommand(1);

    auto opt = std::make_shared<StudyOptions>();
    CLI::App* sub = study->add_subcommand(
        "clustering",
        "Clustered vs unclustered solves: links, time, memory and per-surface error against a "
        "reference, for every scene and ε");
    sub->add_option("scenes", opt->scenes,
                    "Scenes (any file `wavelux solve` loads, or builtin:NAME)")
        ->required();
    sub->add_option("--eps", opt->eps,
                    "Comma-separated oracle thresholds ε (relative to the brightest emitter)")
        ->capture_default_str();
    sub->add_option("--reference", opt->references,
                    "Reference per scene, in scene order: a `wavelux solve --report` JSON "
                    "(per-surface radiance), an EXR image of the scene camera, or auto (the "
                    "default: a fine solve at min(ε)/4, unclustered when k ≤ --max-unclustered, "
                    "else oriented); repeat the option for several scenes")
        ->allow_extra_args(false);
    sub->add_option("--out", opt->out,
                    "Output directory (created): clustering_study.md/.json, error_vs_time.png, "
                    "links_vs_k.png (links_vs_eps.png for one scene)")
        ->capture_default_str();
    sub->add_option("--max-unclustered", opt->max_unclustered,
                    "Run unclustered solves only for scenes of at most this many surfaces")
        ->capture_default_str();
    sub->add_option("--threads", opt->threads, "Worker threads (0: all cores)")
        ->capture_default_str();
    sub->add_flag("--quiet,-q", opt->quiet, "No progress, table or informational output");
    registry.Add(sub, [opt]() { return RunClusteringStudy(*opt); });
}

}  // namespace wavelux::tools
