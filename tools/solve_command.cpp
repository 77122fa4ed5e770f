// `wavelux solve [SCENE] ...`: hierarchical radiosity end to end — load, link, solve, render,
// report. The main job of the program.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "clustering/cluster_transport.h"
#include "clustering/density_grid.h"
#include "commands.h"
#include "io/exr.h"
#include "output_files.h"
#include "pipeline/report.h"
#include "pipeline/solve_run.h"
#include "render/display.h"
#include "render/final_gather.h"
#include "render/gltf_export.h"
#include "render/lightmap_bake.h"
#include "render/mesh_export.h"
#include "render/point_gather.h"
#include "setting_flags.h"
#include "terminal.h"
#include "util/log.h"
#include "util/parallel.h"
#include "util/stats.h"
#include "util/timer.h"

namespace wavelux::tools {
namespace {

struct SolveOptions {
    std::string scene;
    SettingFlags settings;
    std::string export_density;  // .vdb path for the cluster density grid
    std::string out = "wavelux.exr";
    std::string report, mesh;
    std::string gltf;  // .glb path for the lit conforming mesh
    bool lightmaps = false;
    std::string gltf_compression = "auto";
    bool quiet = false, verbose = false, stats = false;
};

int RunSolveCommand(const SolveOptions& opt) {
    InstallStderrLog(opt.quiet, opt.verbose);
    TerminalProgress progress(opt.quiet);
    // The flags alone first, so a bad value fails before the scene is loaded.
    const SolveSettings flags = opt.settings.Resolve(nullptr);
    const ThreadLimit threads(int(flags.threads));
    stats::ResetAll();
    Timer total;

    // Check output paths before any work so a typo does not cost a whole solve.
    if (!opt.out.empty()) CheckImageOutput(opt.out, "--out");
    if (!opt.export_density.empty())
        CheckOutputFile(opt.export_density, ".vdb",
                        "--export-density must name a .vdb file: " + opt.export_density);
    if (!opt.mesh.empty())
        CheckOutputFile(opt.mesh, ".ply", "--export-mesh must name a .ply file: " + opt.mesh);
    if (!opt.gltf.empty())
        CheckOutputFile(opt.gltf, ".glb", "--export-gltf must name a .glb file: " + opt.gltf);
    if (opt.gltf_compression != "auto" && opt.gltf_compression != "none" &&
        opt.gltf_compression != "meshopt")
        throw SettingsError("--gltf-compression: must be auto, none or meshopt (got '" +
                            opt.gltf_compression + "')");
    if (opt.lightmaps && opt.gltf.empty())
        throw SettingsError("--export-gltf-lightmaps needs --export-gltf FILE.glb");
    CheckOutputDirectory(opt.report);

    Timer load;
    Scene scene = LoadSceneLogged(opt.scene);
    const double load_seconds = load.Seconds();
    if (scene.flatland)
        throw SettingsError(scene.source +
                            " is a flatland scene (segments); solve it with `wavelux flatland "
                            "solve`");
    const SolveSettings settings = opt.settings.Resolve(&scene);
    RequireSurfaces(scene);
    if (!opt.export_density.empty() && ResolveClustering(settings, scene) == ClusteringMode::None)
        throw SettingsError(
            "--export-density needs clustering (this solve would run with --clustering none)");
    // A lightmap budget the charts cannot fit fails now, not after the solve.
    if (opt.lightmaps) LayOutLightmaps(scene, MakeLightmapSettings(settings));
    const Camera camera = ImageCamera(settings, scene);
    const SceneStats st = scene.Stats();
    Log::Info("scene    {}: {} surfaces, {} emitters, loaded in {:.3f} s", scene.source,
              st.surfaces, st.emitters, load_seconds);
    if (st.emitters == 0)
        Log::Warning("{}: the scene has no emitters; the image will be black", scene.source);
    SolveRun run = RunSolve(std::move(scene), settings, &progress,
                            std::uint64_t(camera.width) * std::uint64_t(camera.height));
    run.times["load"] = load_seconds;

    Timer render_timer;
    DisplaySettings ds;
    ds.spp = int(settings.spp);
    ds.seed = settings.seed;
    const Image display = RenderDisplay(*run.system, *run.visibility, camera, ds, &progress);
    const bool gather = settings.render == RenderMode::Gather;
    FinalGatherImages gathered;
    if (gather) {
        gathered = RenderFinalGather(*run.system, *run.visibility, camera,
                                     MakeFinalGatherSettings(settings), &progress);
    }
    const Image& image = gather ? gathered.image : display;
    run.times["render"] = render_timer.Seconds();

    Timer write_timer;
    if (!opt.out.empty()) {
        std::vector<std::pair<std::string, const Image*>> layers{{"display", &display}};
        if (gather) layers.emplace_back("samples", &gathered.samples);
        WriteImageAndPreview(opt.out, image, layers, settings.exposure);
    }
    if (!opt.mesh.empty()) {
        const std::size_t faces = ExportRadianceMesh(*run.system, opt.mesh, settings.exposure);
        Log::Info("mesh     {} faces", faces);
    }
    std::vector<std::string> lightmap_files;
    if (!opt.gltf.empty()) {
        GltfExportSettings gs;
        gs.exposure = settings.exposure;
        gs.compression = opt.gltf_compression == "none"      ? GltfCompression::None
                         : opt.gltf_compression == "meshopt" ? GltfCompression::Meshopt
                                                             : GltfCompression::Auto;
        BakedLightmaps baked;
        if (opt.lightmaps) {
            Timer bake;
            const LightmapSettings ls = MakeLightmapSettings(settings);
            if (gather) {
                const PointGather point_gather(*run.system, *run.visibility,
                                               MakeFinalGatherSettings(settings));
                baked = BakeLightmaps(*run.system, ls, &point_gather, settings.seed, &progress);
            } else {
                baked = BakeLightmaps(*run.system, ls, nullptr, settings.seed, &progress);
            }
            // The linear pages beside the glb: NAME.lightmapN.exr (+ .png previews).
            for (std::size_t p = 0; p < baked.pages.size(); ++p) {
                std::filesystem::path exr = opt.gltf;
                exr.replace_extension(".lightmap" + std::to_string(p) + ".exr");
                WriteImageAndPreview(exr.string(), baked.pages[p], {}, settings.exposure);
                gs.lightmap_files.push_back(exr.filename().string());
                lightmap_files.push_back(exr.string());
            }
            gs.lightmaps = &baked;
            run.times["lightmaps"] = bake.Seconds();
            Log::Info(
                "lightmap {} pages, {} texels, {:.3g} texels per scene unit, baked ({}) in {:.2f} "
                "s",
                baked.pages.size(), baked.atlas.Texels(), baked.atlas.texels_per_metre,
                gather ? "final gather" : "elements", bake.Seconds());
        }
        const GltfExportSummary g = ExportGltf(*run.system, camera, gs, opt.gltf, &progress);
        Log::Info("gltf     {} elements, {} vertices, {} triangles, {} meshes, {:.1f} MB", g.cells,
                  g.vertices, g.triangles, g.meshes, double(g.bytes) / 1e6);
    }
    if (!opt.export_density.empty()) {
        const DensityGrid& grid = run.clusters->density(&progress);
        grid.WriteVdb(opt.export_density);
        Log::Info("density  {} active voxels of {:.4g}", grid.active_voxels(), grid.voxel_size());
    }
    run.times["write"] = write_timer.Seconds();
    run.times["total"] = total.Seconds();
    if (!opt.report.empty()) WriteJsonFile(opt.report, SolveReportJson(run));
    for (const std::string& p : {opt.out, opt.out.empty() ? std::string() : PreviewPath(opt.out),
                                 opt.mesh, opt.gltf, opt.export_density, opt.report})
        if (!p.empty()) Log::Info("wrote {}", p);
    for (const std::string& p : lightmap_files) Log::Info("wrote {} (+ .png)", p);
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

}  // namespace

void RegisterSolve(CLI::App& app, CommandRegistry& registry) {
    auto opt = std::make_shared<SolveOptions>();
    CLI::App* sub =
        app.add_subcommand("solve", "Solve a scene by hierarchical radiosity and render it");
    sub->add_option("scene", opt->scene,
                    "OBJ, MGF, glTF or JSON scene, or builtin:NAME (default: builtin:cornell)");
    opt->settings.Add(*sub);
    sub->add_option("--export-density", opt->export_density,
                    "Write the clusters' extinction grid (OpenVDB, grid \"density\") to FILE.vdb");
    sub->add_option("--out", opt->out, "Output image (OpenEXR); a PNG preview is written beside it")
        ->capture_default_str();
    sub->add_option("--report", opt->report, "Write a JSON report");
    sub->add_option("--export-mesh", opt->mesh,
                    "Write the leaf elements as a PLY mesh with radiance colours");
    sub->add_option("--export-gltf", opt->gltf,
                    "Write the lit scene as binary glTF (FILE.glb): the conforming leaf mesh with "
                    "radiance in COLOR_0 (unlit) and _RADIANCE, and the camera");
    sub->add_option("--gltf-compression", opt->gltf_compression,
                    "Vertex and index data of --export-gltf: none, meshopt "
                    "(EXT_meshopt_compression) or auto (meshopt past 64 MiB of plain data)")
        ->capture_default_str();
    sub->add_flag("--export-gltf-lightmaps", opt->lightmaps,
                  "With --export-gltf: bake lightmap atlases (TEXCOORD_1; FILE.lightmapN.exr "
                  "beside the glb, PNG textures in it), by the final gather with --render "
                  "gather; --lightmap-texels sets their size");
    sub->add_flag("--quiet,-q", opt->quiet, "No progress or informational output");
    sub->add_flag("--verbose,-v", opt->verbose, "Debug output");
    sub->add_flag("--stats", opt->stats, "Print named counters at the end");
    registry.Add(sub, [opt]() { return RunSolveCommand(*opt); });
}

}  // namespace wavelux::tools
