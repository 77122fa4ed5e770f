#pragma once
// The solve pipeline shared by `solve` and `bench`: options, settings resolution (scene file
// "solver" block, then command-line flags), load → BVH → link → solve, and the JSON report.

#include <CLI/CLI.hpp>

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "clustering/cluster_transport.h"
#include "radiance/glossy_transport.h"
#include "scene/scene.h"
#include "solver/solver.h"
#include "solver/system.h"
#include "util/interrupter.h"
#include "visibility/visibility.h"

namespace wavelux::tools {

// Settings of one solve after defaults, the scene's "solver" block and flags were applied.
struct SolveSettings {
    std::string basis = "haar";
    std::string oracle = "auto";  // auto: bf for haar, interpolation for the wavelet bases
    std::string norm = "power";
    double eps = 2e-5;
    double min_area = 1e-4;  // relative to the scene's total area
    std::string solver = "jacobi";
    double tolerance = 1e-4;
    int max_iterations = 200;
    int visibility_rays = 16;
    int multigrid_levels = 3;
    std::uint64_t seed = 1;
    std::size_t max_links = 0;
    double memory_budget_gb = 0;  // 0: no budget; otherwise caps the links (see README)
    // none | isotropic | oriented | auto (oriented above kAutoClusterSurfaces surfaces)
    std::string clustering = "auto";
    std::string cluster_visibility = "rays";  // rays | volume
    // radiance (glossy surfaces carry directional radiance, radiance/) | radiosity (diffuse
    // transport; glossy lobes appear only in the final gather) | auto (radiance when a
    // material is glossy and the solve is unclustered with the haar basis)
    std::string transport = "auto";
    // adaptive (directional Haar cells split where the solution needs them) | uniform (every
    // glossy element keeps its surface's full directional grid)
    std::string directions = "adaptive";
    // on: view-dependent refinement for the scene's camera (render/importance.h)
    std::string importance = "off";
};

// Surface count above which `--clustering auto` clusters.
inline constexpr std::size_t kAutoClusterSurfaces = 300;
// The clustering a solve of `surfaces` surfaces with these settings uses ("none" or a transfer).
std::string ResolveClustering(const SolveSettings& s, std::size_t surfaces);
// The transport a solve of `scene` uses ("radiance" or "radiosity"); throws SettingsError for
// an explicit radiance transport that cannot run (clusters, wavelet bases, no glossy surface).
std::string ResolveTransport(const SolveSettings& s, const Scene& scene);

struct SolveCliOptions {
    std::string scene;
    // Raw flag values; only flags given on the command line override the scene file.
    SolveSettings flags;
    CLI::Option *o_basis = nullptr, *o_oracle = nullptr, *o_norm = nullptr, *o_eps = nullptr,
                *o_min_area = nullptr, *o_solver = nullptr, *o_tolerance = nullptr,
                *o_max_iter = nullptr, *o_rays = nullptr, *o_levels = nullptr, *o_seed = nullptr,
                *o_max_links = nullptr, *o_memory = nullptr, *o_clustering = nullptr,
                *o_cluster_vis = nullptr, *o_transport = nullptr, *o_importance = nullptr,
                *o_directions = nullptr;
    std::string export_density;  // .vdb path for the cluster density grid
    int threads = 0;
    std::string out = "wavelux.exr";
    std::string report, mesh;
    double exposure = 0;
    int spp = 4;
    int width = 0, height = 0;  // image size; 0: the scene camera's
    std::string render = "gather";
    std::string gather_sources = "emitters";
    int gather_rays = 8;
    double strong_fraction = 0.02;
    bool quiet = false, verbose = false, stats = false;
};

void AddSolveOptions(CLI::App& sub, SolveCliOptions& opt);

// Applies the scene's "solver" block, then the flags that were given. Unknown keys in the
// block are SceneErrors naming "/solver/<key>".
SolveSettings ResolveSettings(const Scene& scene, const SolveCliOptions& opt);

// One solve and everything it refers to. The scene lives on the heap so the visibility and the
// system, which point at it, stay valid when a SolveRun is moved.
struct SolveRun {
    explicit SolveRun(Scene s)
        : scene_storage(std::make_unique<Scene>(std::move(s))), scene(*scene_storage) {}
    std::unique_ptr<Scene> scene_storage;
    Scene& scene;
    SolveSettings settings;
    std::unique_ptr<Visibility> visibility;
    std::unique_ptr<RadiositySystem> system;
    ClusterTransport* clusters = nullptr;  // owned by `system` when clustering is on
    std::string clustering = "none";       // as resolved
    GlossyTransport* glossy = nullptr;     // owned by `system` for the radiance transport
    std::string transport = "radiosity";   // as resolved
    HierarchicalResult result;
    std::map<std::string, double> times;  // seconds per phase
};

SolveRun RunSolvePipeline(const SolveCliOptions& opt, Interrupter* interrupter);
// "auto" → the default oracle of the basis (bf for haar, interpolation otherwise).
std::string ResolveOracleName(const std::string& oracle, const std::string& basis);
// Runs an already loaded scene with explicit settings (bench uses this).
SolveRun RunSolveOnScene(Scene scene, const SolveSettings& settings, Interrupter* interrupter);

nlohmann::json SettingsJson(const SolveSettings& s);
// One entry per refinement pass (links kept/new, splits, rounds, time) for reports.
nlohmann::json RefinementPassesJson(const HierarchicalResult& result);
nlohmann::json SolveReportJson(const SolveRun& run);
// Per input surface: name, material, area, area-averaged radiance and radiosity.
nlohmann::json SurfacesJson(const SolveRun& run);

int RunSolve(const SolveCliOptions& opt);

}  // namespace wavelux::tools
