// `wavelux bench [--suite NAME] [--json FILE] [--repeats N] [--warmup W]`: named benchmark
// cases with warm-up runs and repeats; reports median, min and max wall time, peak RSS and
// counters.
// One greppable line per case on stdout:
//   BENCH suite/case median_s=… min_s=… max_s=… key=value …

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "bench_case.h"
#include "commands.h"
#include "io/atomic_file.h"
#include "render/camera_rays.h"
#include "render/display.h"
#include "render/final_gather.h"
#include "render/image_metrics.h"
#include "render/path_tracer.h"
#include "scene/loader.h"
#include "scene_generators.h"
#include "scene_json.h"
#include "solve_pipeline.h"
#include "terminal.h"
#include "util/error.h"
#include "util/parallel.h"
#include "util/rng.h"
#include "util/stats.h"
#include "util/timer.h"
#include "visibility/visibility.h"

namespace wavelux::tools {
namespace {

struct Suite {
    std::string name;
    std::string description;
    std::function<std::vector<BenchCase>()> cases;
};

// ---- visibility ------------------------------------------------------------------------

nlohmann::json OcclusionThroughput(const Scene& scene, int threads, std::size_t rays) {
    const ThreadLimit limit(threads);
    const Visibility vis(scene);
    const Bounds3 b = scene.Bounds();
    const Vec3 lo = b.lo + b.Diagonal() * 0.01, d = b.Diagonal() * 0.98;
    // Segments between random points inside the bounds, made up front so only tracing is timed.
    std::vector<Segment> segments(rays);
    Rng rng(7);
    for (Segment& s : segments) {
        s.a = Vec3f(lo + Vec3{d.x * rng.Uniform(), d.y * rng.Uniform(), d.z * rng.Uniform()});
        s.b = Vec3f(lo + Vec3{d.x * rng.Uniform(), d.y * rng.Uniform(), d.z * rng.Uniform()});
    }
    std::vector<std::uint8_t> visible(rays);
    Timer t;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays, 4096), [&](const auto& r) {
        vis.VisibleBatch({segments.data() + r.begin(), r.size()},
                         {visible.data() + r.begin(), r.size()});
    });
    const double seconds = t.Seconds();
    std::size_t unblocked = 0;
    for (std::uint8_t v : visible) unblocked += v;
    const int used = threads > 0 ? threads : ThreadLimit::HardwareThreads();
    return {{"rays", rays},
            {"threads", used},
            {"trace_seconds", seconds},
            {"rays_per_second", double(rays) / seconds},
            {"rays_per_second_per_thread", double(rays) / seconds / used},
            {"unblocked_fraction", double(unblocked) / double(rays)},
            {"primitives", scene.surfaces.size()},
            {"bvh_seconds", vis.build_seconds()}};
}

std::vector<BenchCase> VisibilityCases() {
    auto cornell = std::make_shared<Scene>(BuiltinCornellBox());
    auto random = std::make_shared<Scene>(RandomTrianglesScene(100000, 1));
    constexpr std::size_t kRays = 2'000'000;
    return {
        {"cornell-1thread", [cornell] { return OcclusionThroughput(*cornell, 1, kRays); }},
        {"cornell-all-threads", [cornell] { return OcclusionThroughput(*cornell, 0, kRays); }},
        {"random100k-1thread", [random] { return OcclusionThroughput(*random, 1, kRays); }},
        {"random100k-all-threads", [random] { return OcclusionThroughput(*random, 0, kRays); }},
    };
}

// ---- solve -----------------------------------------------------------------------------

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
        const SolveRun run = RunSolveOnScene(BuiltinCornellBox(), fine, nullptr);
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
                             const SolveRun run =
                                 RunSolveOnScene(BuiltinCornellBox(), settings, nullptr);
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

// ---- gather ----------------------------------------------------------------------------

// Shared state of the gather suite: one solved Cornell box and a high-spp reference image.
struct GatherBench {
    std::unique_ptr<SolveRun> run, fine;
    double fine_solve_seconds = 0;
    Camera camera;
    Image reference, reference_stderr;
    std::vector<std::uint8_t> interior;
    double solve_seconds = 0, reference_seconds = 0;
    int reference_spp = 1024;
};

// Relative RMSE over interior pixels with the reference's noise removed.
double NoiseCorrectedError(const GatherBench& g, const Image& test) {
    return NoiseCorrectedRelativeRmse(test, g.reference, g.reference_stderr, &g.interior);
}

std::shared_ptr<GatherBench> MakeGatherBench() {
    auto g = std::make_shared<GatherBench>();
    Timer t;
    g->run =
        std::make_unique<SolveRun>(RunSolveOnScene(BuiltinCornellBox(), SolveSettings{}, nullptr));
    g->solve_seconds = t.Seconds();
    SolveSettings fine;
    fine.eps = 5e-6;
    fine.min_area = 2.5e-5;
    t.Reset();
    g->fine = std::make_unique<SolveRun>(RunSolveOnScene(BuiltinCornellBox(), fine, nullptr));
    g->fine_solve_seconds = t.Seconds();
    g->camera = g->run->scene.camera;
    g->camera.width = g->camera.height = 256;
    ReferenceSettings rs;
    rs.spp = g->reference_spp;
    rs.seed = 99;
    t.Reset();
    g->reference = RenderReference(g->run->scene, *g->run->visibility, g->camera, rs, nullptr,
                                   &g->reference_stderr);
    g->reference_seconds = t.Seconds();
    g->interior = InteriorPixelMask(g->run->scene, *g->run->visibility, g->camera);
    return g;
}

std::vector<BenchCase> GatherCases() {
    auto state = std::make_shared<std::shared_ptr<GatherBench>>();
    auto get = [state]() {
        if (!*state) *state = MakeGatherBench();
        return *state;
    };
    auto info = [](const GatherBench& g) {
        return nlohmann::json{{"solve_seconds", g.solve_seconds},
                              {"reference_spp", g.reference_spp},
                              {"reference_seconds", g.reference_seconds},
                              {"width", g.camera.width},
                              {"height", g.camera.height}};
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
                 FinalGatherSettings gs;
                 gs.spp = gc.spp;
                 gs.sources = gc.all_sources ? GatherSources::All : GatherSources::Emitters;
                 Timer t;
                 const Image img =
                     RenderFinalGather(*run.system, *run.visibility, g->camera, gs, nullptr).image;
                 nlohmann::json j = info(*g);
                 const double solve = gc.fine ? g->fine_solve_seconds : g->solve_seconds;
                 j["solve_seconds"] = solve;
                 j["solve_settings"] = SettingsJson(run.settings);
                 j["links"] = run.system->links().size();
                 j["gather_seconds"] = t.Seconds();
                 j["relative_rmse"] = NoiseCorrectedError(*g, img);
                 j["solve_plus_gather_seconds"] = solve + j["gather_seconds"].get<double>();
                 return j;
             }});
    }
    cases.push_back({"path-tracer-sweep", [=]() {
                         const auto g = get();
                         nlohmann::json sweep = nlohmann::json::array();
                         for (int spp : {4, 16, 64, 256}) {
                             ReferenceSettings rs;
                             rs.spp = spp;
                             rs.seed = 7;
                             Timer t;
                             const Image img = RenderReference(g->run->scene, *g->run->visibility,
                                                               g->camera, rs, nullptr);
                             sweep.push_back({{"spp", spp},
                                              {"seconds", t.Seconds()},
                                              {"relative_rmse", NoiseCorrectedError(*g, img)}});
                         }
                         nlohmann::json j = info(*g);
                         j["sweep"] = sweep;
                         // Path-tracing error falls like spp^(-1/2): the time to reach 2% from the
                         // last point of the sweep.
                         const auto& last = sweep.back();
                         const double e = last["relative_rmse"].get<double>();
                         const double factor = (e / 0.02) * (e / 0.02);
                         j["seconds_to_2_percent"] = last["seconds"].get<double>() * factor;
                         return j;
                     }});
    return cases;
}

// ---- io ---------------------------------------------------------------------------------

// Lets VmHWM (PeakRssBytes) restart from the current RSS, so a case's peak is its own and not
// an earlier case's. Linux only; elsewhere the peak stays process-wide.
void ResetPeakRss() {
    if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
        std::fputs("5", f);
        std::fclose(f);
    }
}

std::vector<BenchCase> IoCases() {
    std::vector<BenchCase> cases;
    // faces: input polygons (front surfaces; two-sided materials add a back copy each).
    auto load_case = [](const std::string& name, const std::string& path) {
        return BenchCase{name, [path]() {
                             ResetPeakRss();
                             const std::uint64_t rss_before = CurrentRssBytes();
                             Timer t;
                             const Scene scene = LoadScene(path);
                             const double seconds = t.Seconds();
                             const std::uint64_t peak = PeakRssBytes();
                             const SceneStats st = scene.Stats();
                             const std::size_t faces = st.surfaces - st.two_sided;
                             return nlohmann::json{
                                 {"file", path},
                                 {"surfaces", st.surfaces},
                                 {"faces", faces},
                                 {"materials", st.materials},
                                 {"load_seconds", seconds},
                                 {"faces_per_second", double(faces) / seconds},
                                 {"load_peak_rss_mb", double(peak) / 1e6},
                                 {"load_rss_growth_mb", (double(peak) - double(rss_before)) / 1e6}};
                         }};
    };
    const char* env = std::getenv("WAVELUX_SHARED_DIR");
    const std::filesystem::path shared = env && *env
                                             ? std::filesystem::path(env)
                                             : std::filesystem::current_path() / ".." / "shared";
    for (const char* f : {"cube.mgf", "office3/office.mgf", "hospital/hosp.mgf", "soda.mgf"}) {
        const std::filesystem::path p = shared / "scenes" / "mgf" / f;
        if (std::filesystem::exists(p))
            cases.push_back(load_case(std::string("mgf-") + f, p.string()));
    }
    // Generated 10^6-face files, written once to the temporary directory.
    const std::filesystem::path tmp = std::filesystem::temp_directory_path();
    auto generated = [&](const std::string& name, const std::string& file,
                         std::function<void(const std::string&)> write) {
        const std::string path = (tmp / file).string();
        cases.push_back({name, [path, write, load_case]() {
                             if (!std::filesystem::exists(path)) write(path);
                             return load_case("", path).run();
                         }});
    };
    generated("mgf-generated-1M-faces", "wavelux_bench_1M.mgf",
              [](const std::string& p) { WriteGridMgf(p, 1000000); });
    generated("gltf-generated-1M-faces", "wavelux_bench_1M.glb",
              [](const std::string& p) { WriteGridGlb(p, 1000000); });
    generated("gltf-generated-1M-faces-textured", "wavelux_bench_1M_textured.glb",
              [](const std::string& p) { WriteGridGlb(p, 1000000, 256); });
    return cases;
}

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
         IoCases}};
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
        std::string json;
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
        nlohmann::json all = nlohmann::json::object();
        all["hardware_threads"] = ThreadLimit::HardwareThreads();
        all["repeats"] = opt->repeats;
        for (const Suite& suite : suites) {
            if (!opt->suites.empty() &&
                std::find(opt->suites.begin(), opt->suites.end(), suite.name) == opt->suites.end())
                continue;
            nlohmann::json suite_json = nlohmann::json::object();
            for (const BenchCase& c : suite.cases()) {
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
        if (!opt->json.empty()) WriteFileAtomic(opt->json, all.dump(2) + "\n");
        return 0;
    });
}

}  // namespace wavelux::tools
