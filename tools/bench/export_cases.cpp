// `wavelux bench --suite export`: the glTF export of solved scenes (the Cornell box, with and
// without lightmaps, a generated 10^4-polygon city) and of a synthetic 10^6-element solution (a
// 10^4-polygon city refined uniformly, radiosity set by hand: the export's cost does not depend on
// the values), with the viewer's frame time for that file in headless Chromium when node, Chromium
// and the viewer's npm packages are installed (software WebGL, so a lower bound on what a GPU
// does).

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "basis/basis.h"
#include "bench/bench_case.h"
#include "large_scene_generator.h"
#include "peak_rss.h"
#include "pipeline/solve_run.h"
#include "render/gltf_export.h"
#include "render/lightmap_bake.h"
#include "render/point_gather.h"
#include "scene/loader.h"
#include "system/radiosity_system.h"
#include "util/timer.h"
#include "viewer_assets.h"

namespace wavelux::tools {
namespace {

namespace fs = std::filesystem;

nlohmann::json ExportMetrics(const RadiositySystem& system, const Camera& camera,
                             const std::string& keep_path = {}) {
    Timer t;
    GltfExportSummary s;
    const std::string glb = BuildGlb(system, camera, {}, nullptr, &s);
    const double seconds = t.Seconds();
    if (!keep_path.empty()) std::ofstream(keep_path, std::ios::binary) << glb;
    const double millions = double(s.cells) / 1e6;
    return {{"elements", s.cells},
            {"vertices", s.vertices},
            {"triangles", s.triangles},
            {"meshes", s.meshes},
            {"primitives", s.primitives},
            {"bytes", s.bytes},
            {"compressed", s.compressed},
            {"export_seconds", seconds},
            {"seconds_per_million_elements", seconds / millions},
            {"mb_per_million_elements", double(s.bytes) / 1e6 / millions},
            {"bytes_per_element", double(s.bytes) / double(s.cells)}};
}

// Runs the viewer on `glb` in headless Chromium: its frame-time metrics, or why they are absent.
nlohmann::json ViewerFrameTime(const std::string& glb) {
    const fs::path viewer = ViewerAssetDir();
    const fs::path script = viewer / "tests" / "browser_test.mjs";
    if (!fs::exists(viewer / "node_modules" / "playwright-core") ||
        !fs::exists("/usr/bin/chromium") || std::system("command -v node >/dev/null 2>&1") != 0)
        return {{"viewer", "not measured: node, /usr/bin/chromium or viewer/node_modules missing"}};
    char self[4096] = {};
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n <= 0) return {{"viewer", "not measured: cannot find the wavelux binary"}};
    const fs::path dir =
        fs::temp_directory_path() / ("wavelux_bench_viewer_" + std::to_string(::getpid()));
    const std::string frames = (dir.string() + "-frames.json");
    const std::string command = "node '" + script.string() + "' '" + std::string(self) + "' '" +
                                glb + "' '" + dir.string() + "' '" + dir.string() + "-shot.png' '" +
                                frames + "' >/dev/null 2>&1";
    Timer t;
    const int rc = std::system(command.c_str());
    const double seconds = t.Seconds();
    nlohmann::json j;
    std::ifstream in(frames);
    if (rc == 0 && in) {
        const nlohmann::json f = nlohmann::json::parse(in, nullptr, false);
        j["viewer_frame_ms_median"] = f.value("frame_ms_median", -1.0);
        j["viewer_pixels"] = f.value("pixels", nlohmann::json());
        j["viewer_load_and_measure_seconds"] = seconds;
        j["viewer_gl"] = "headless Chromium, SwiftShader (software WebGL), 2 cores";
    } else {
        j["viewer"] = "not measured: the browser run failed (exit " + std::to_string(rc) + ")";
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::remove(frames, ec);
    fs::remove(dir.string() + "-shot.png", ec);
    return j;
}

nlohmann::json SolvedExport(Scene scene, double eps, double memory_budget = 0) {
    SolveSettings settings;
    if (eps > 0) settings.eps = eps;
    settings.memory_budget = memory_budget;
    const Camera camera = ImageCamera(settings, scene);
    SolveRun run = RunSolve(std::move(scene), settings, nullptr);
    const std::string glb = (fs::temp_directory_path() /
                             ("wavelux_bench_export_" + std::to_string(::getpid()) + ".glb"))
                                .string();
    nlohmann::json j = ExportMetrics(*run.system, camera, glb);
    if (run.system->hierarchy().size() > 500000) j.update(ViewerFrameTime(glb));
    std::error_code ec;
    fs::remove(glb, ec);
    double solve = 0;
    for (const auto& [phase, seconds] : run.times) solve += seconds;
    j["solve_seconds"] = solve;
    return j;
}

// The Cornell box's lightmaps at the default budget, baked from the elements and by the final
// gather, and the glb that embeds them.
nlohmann::json LightmapExport() {
    SolveSettings settings;
    Scene scene = LoadScene("builtin:cornell");
    const Camera camera = ImageCamera(settings, scene);
    SolveRun run = RunSolve(std::move(scene), settings, nullptr);
    const LightmapSettings ls = MakeLightmapSettings(settings);
    Timer elements_timer;
    const BakedLightmaps elements = BakeLightmaps(*run.system, ls, nullptr, 1, nullptr);
    const double elements_seconds = elements_timer.Seconds();
    Timer gather_timer;
    const PointGather gather(*run.system, *run.visibility, MakeFinalGatherSettings(settings));
    BakedLightmaps gathered = BakeLightmaps(*run.system, ls, &gather, 1, nullptr);
    const double gather_seconds = gather_timer.Seconds();
    GltfExportSettings gs;
    gs.lightmaps = &gathered;
    Timer t;
    GltfExportSummary s;
    BuildGlb(*run.system, camera, gs, nullptr, &s);
    return {{"texels", gathered.atlas.Texels()},
            {"pages", gathered.pages.size()},
            {"spp_per_texel", ls.spp},
            {"bake_elements_seconds", elements_seconds},
            {"bake_gather_seconds", gather_seconds},
            {"gather_texels_per_second", double(gathered.atlas.Texels()) / gather_seconds},
            {"glb_seconds", t.Seconds()},
            {"glb_bytes", s.bytes}};
}

}  // namespace

std::vector<BenchCase> ExportCases() {
    std::vector<BenchCase> cases;
    cases.push_back({"cornell", [] { return SolvedExport(LoadScene("builtin:cornell"), 0); }});
    cases.push_back({"cornell-lightmaps", LightmapExport});
    cases.push_back(
        {"city-10k",
         [] { return SolvedExport(GenerateLargeScene(LargeSceneKind::City, 10000, 1), 1e-3); }});
    // The generated 10^6-polygon city solved at the defaults with --memory-budget 4 (about
    // 2 minutes and 3 GB on 2 cores): every element its own surface, 4 vertices each, so the
    // export passes 64 MiB and is meshopt-compressed.
    cases.push_back(
        {"city-1M",
         [] { return SolvedExport(GenerateLargeScene(LargeSceneKind::City, 1000000, 1), 0, 4); }});
    cases.push_back({"uniform-1M", [] {
                         Scene scene = GenerateLargeScene(LargeSceneKind::City, 10000, 1);
                         const Camera camera = scene.camera;
                         RadiositySystem system(scene, MakeBasis("haar"));
                         Hierarchy& h = system.hierarchy();
                         // Split every leaf until there are 10^6 of them (area order).
                         std::size_t leaves = h.surface_count();
                         for (int level = 0; leaves < 1000000 && level < 8; ++level) {
                             const std::size_t n = h.size();
                             for (NodeId id = 0; id < n && leaves < 1000000; ++id)
                                 if (h.IsElement(id) && h.node(id).IsLeaf() &&
                                     h.node(id).level == level) {
                                     h.Subdivide(id);
                                     leaves += 3;
                                 }
                         }
                         system.SyncSolutionSize();
                         for (NodeId id = 0; id < h.size(); ++id)
                             for (int c = 0; c < 3; ++c)
                                 system.solution().Bc(id, c)[0] = float(1 + 0.1 * c);
                         const std::string glb =
                             (fs::temp_directory_path() / "wavelux_bench_export_1M.glb").string();
                         nlohmann::json j = ExportMetrics(system, camera, glb);
                         j.update(ViewerFrameTime(glb));
                         std::error_code ec;
                         fs::remove(glb, ec);
                         return j;
                     }});
    return cases;
}

}  // namespace wavelux::tools
