// `wavelux bench [--suite NAME] [--json FILE] [--repeats N] [--warmup W]`: named benchmark
// cases with warm-up runs and repeats; reports median, min and max wall time, peak RSS and
// counters. The suites' cases are in their own files (bench_case.h).
// One greppable line per case on stdout:
//   BENCH suite/case median_s=… min_s=… max_s=… key=value …

#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/bench_case.h"
#include "commands.h"
#include "output_files.h"
#include "pipeline/report.h"
#include "terminal.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

struct Suite {
    std::string name;
    std::string description;
    std::function<std::vector<BenchCase>()> cases;
};

std::vector<Suite> Suites() {
    return {
        {"visibility", "occlusion rays per second (Cornell box, 100k random triangles)",
         VisibilityCases},
        {"solve", "hierarchical radiosity on the Cornell box against a much finer solution",
         SolveCases},
        {"gather", "final gather vs the path tracer on the Cornell box at 256x256", GatherCases},
        {"wavelet",
         "haar, f2, m2, m3 at an eps sweep on the Cornell box and two parallel squares: error vs "
         "cost",
         WaveletCases},
        {"clustering",
         "generated city scenes k = 1k..256k with oriented clusters (unclustered up to 4k): "
         "links, time per phase, memory, growth exponents",
         ClusteringCases},
        {"glossy",
         "glossy Cornell box at 256x256: radiance solve, final gather from two views vs the path "
         "tracer, path-tracer time to equal error",
         GlossyCases},
        {"io",
         "scene loading: example MGF scenes (../shared or WAVELUX_SHARED_DIR), generated "
         "10^6-face MGF and glTF (plain and textured .glb) files",
         IoCases},
        {"export",
         "glTF export (Cornell box, 10^4-polygon city, 10^6 elements): time and MB per million "
         "elements, viewer frame time in headless Chromium",
         ExportCases}};
}

double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n == 0 ? 0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

}  // namespace

void RegisterBench(CLI::App& app, CommandRegistry& registry) {
    struct Options {
        std::vector<std::string> suites;
        std::string json, only;
        int repeats = 3;
        int warmup = 1;
        bool list = false;
    };
    auto opt = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand("bench", "Run benchmark suites (warm-up, repeats, medians)");
    sub->add_option("--suite", opt->suites, "Suite(s) to run (default: all); see --list");
    sub->add_option("--json", opt->json, "Write all results as JSON");
    sub->add_option("--repeats", opt->repeats, "Timed repeats per case after one warm-up")
        ->capture_default_str();
    sub->add_option("--warmup", opt->warmup, "Untimed warm-up runs per case")
        ->capture_default_str();
    sub->add_option("--case", opt->only, "Run only the cases whose name contains this text");
    sub->add_flag("--list", opt->list, "List the suites and exit");
    registry.Add(sub, [opt]() {
        InstallStderrLog(true, false);
        const std::vector<Suite> suites = Suites();
        if (opt->list) {
            for (const Suite& s : suites)
                std::printf("%-12s %s\n", s.name.c_str(), s.description.c_str());
            return 0;
        }
        if (opt->repeats < 1) throw SettingsError("--repeats must be at least 1");
        if (opt->warmup < 0) throw SettingsError("--warmup must be non-negative");
        for (const std::string& name : opt->suites) {
            if (std::none_of(suites.begin(), suites.end(),
                             [&](const Suite& s) { return s.name == name; }))
                throw SettingsError("unknown suite '" + name + "' (see wavelux bench --list)");
        }
        CheckOutputDirectory(opt->json);
        nlohmann::json all = nlohmann::json::object();
        all["hardware_threads"] = ThreadLimit::HardwareThreads();
        all["repeats"] = opt->repeats;
        for (const Suite& suite : suites) {
            if (!opt->suites.empty() &&
                std::find(opt->suites.begin(), opt->suites.end(), suite.name) == opt->suites.end())
                continue;
            nlohmann::json suite_json = nlohmann::json::object();
            for (const BenchCase& c : suite.cases()) {
                if (c.name.find(opt->only) == std::string::npos) continue;
                for (int w = 0; w < opt->warmup; ++w) c.run();
                std::vector<double> times;
                nlohmann::json metrics;
                for (int r = 0; r < opt->repeats; ++r) {
                    stats::ResetAll();
                    Timer t;
                    metrics = c.run();
                    times.push_back(t.Seconds());
                }
                metrics["median_seconds"] = Median(times);
                metrics["min_seconds"] = *std::min_element(times.begin(), times.end());
                metrics["max_seconds"] = *std::max_element(times.begin(), times.end());
                metrics["peak_rss_bytes"] = PeakRssBytes();
                metrics["counters"] = CountersJson();
                std::string line = "BENCH " + suite.name + "/" + c.name;
                line += " median_s=" + std::to_string(Median(times));
                line += " min_s=" + std::to_string(metrics["min_seconds"].get<double>());
                line += " max_s=" + std::to_string(metrics["max_seconds"].get<double>());
                for (const char* key :
                     {"rays_per_second", "rays_per_second_per_thread", "links", "elements",
                      "iterations", "surface_rel_rms", "surface_rel_max", "gather_seconds",
                      "solve_plus_gather_seconds", "relative_rmse", "seconds_to_2_percent",
                      "surfaces", "faces", "load_seconds", "faces_per_second", "load_peak_rss_mb",
                      "cluster_links", "solution_bytes"}) {
                    if (metrics.contains(key))
                        line += std::string(" ") + key + "=" + metrics[key].dump();
                }
                if (metrics.contains("times")) line += " phases=" + metrics["times"].dump();
                std::printf("%s\n", line.c_str());
                std::fflush(stdout);
                suite_json[c.name] = metrics;
            }
            all[suite.name] = suite_json;
        }
        if (!opt->json.empty()) WriteJsonFile(opt->json, all);
        return 0;
    });
}

}  // namespace wavelux::tools
