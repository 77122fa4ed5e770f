#include "solve_pipeline.h"

#include "render/importance.h"

#include <fmt/format.h>

#include <numbers>

#include "basis/basis.h"
#include "oracle/oracle.h"
#include "scene_json.h"
#include "util/error.h"
#include "util/log.h"
#include "util/timer.h"

namespace wavelux::tools {

void AddSolveOptions(CLI::App& sub, SolveCliOptions& opt) {
    SolveSettings& f = opt.flags;
    sub.add_option("scene", opt.scene,
                   "OBJ, MGF or JSON scene, or builtin:NAME (default: builtin:cornell)");
    opt.o_basis = sub.add_option("--basis", f.basis,
                                 "Basis: haar (constant), f2 (flatlets), m2 (bilinear), m3 "
                                 "(biquadratic multiwavelets)")
                      ->capture_default_str();
    opt.o_oracle =
        sub.add_option("--oracle", f.oracle,
                       "Refinement oracle: auto (bf for haar, interpolation otherwise), bf "
                       "(brightness × form factor), variation (kernel variation × brightness), "
                       "interpolation (kernel-interpolation residual × brightness) or ff (form "
                       "factor only)")
            ->capture_default_str();
    opt.o_norm =
        sub.add_option("--norm", f.norm,
                       "Error norm of the oracle: power (error × receiver area / emitted power) "
                       "or radiance (error / brightest emitter)")
            ->capture_default_str();
    opt.o_eps =
        sub.add_option("--eps", f.eps, "Oracle threshold ε (relative to the brightest emitter)")
            ->capture_default_str();
    opt.o_min_area = sub.add_option("--min-area", f.min_area,
                                    "Smallest element area, relative to the scene's total area")
                         ->capture_default_str();
    opt.o_solver = sub.add_option("--solver", f.solver, "jacobi, gauss-seidel or southwell")
                       ->capture_default_str();
    opt.o_tolerance =
        sub.add_option("--tolerance", f.tolerance,
                       "Stop when the largest radiosity change is below this (relative)")
            ->capture_default_str();
    opt.o_max_iter =
        sub.add_option("--max-iterations", f.max_iterations, "Iteration limit per solve")
            ->capture_default_str();
    opt.o_rays = sub.add_option("--visibility-rays", f.visibility_rays, "Shadow rays per link")
                     ->capture_default_str();
    opt.o_levels = sub.add_option("--multigrid", f.multigrid_levels,
                                  "Multigridding passes (ε × 4^(n−1) … ε); 1 disables")
                       ->capture_default_str();
    opt.o_seed = sub.add_option("--seed", f.seed, "Random seed")->capture_default_str();
    opt.o_max_links =
        sub.add_option("--max-links", f.max_links, "Stop refining at this many links (0: no limit)")
            ->capture_default_str();
    opt.o_memory = sub.add_option("--memory-budget", f.memory_budget_gb,
                                  "Stop refining when links would exceed this many GB (0: no "
                                  "limit); the solve completes with the links it has")
                       ->capture_default_str();
    opt.o_clustering =
        sub.add_option("--clustering", f.clustering,
                       "Volume clustering: none, isotropic, oriented, or auto (oriented above " +
                           std::to_string(kAutoClusterSurfaces) + " surfaces)")
            ->capture_default_str();
    opt.o_cluster_vis = sub.add_option("--cluster-visibility", f.cluster_visibility,
                                       "Visibility of cluster links: rays (exact Embree rays) or "
                                       "volume (transmittance through the density grid; exact "
                                       "rays for short links)")
                            ->capture_default_str();
    opt.o_transport =
        sub.add_option("--transport", f.transport,
                       "radiance (directional radiance on glossy surfaces), radiosity (diffuse "
                       "transport, glossy lobes only in the final gather) or auto (radiance "
                       "when a material is glossy and the solve is unclustered haar)")
            ->capture_default_str();
    opt.o_directions =
        sub.add_option("--directions", f.directions,
                       "Directional radiance on glossy surfaces: adaptive (Haar cells split "
                       "where the solution needs them) or uniform (the full grid everywhere)")
            ->capture_default_str();
    opt.o_importance =
        sub.add_option("--importance", f.importance,
                       "on: refine where the scene camera's image needs it (importance from the "
                       "camera, solved on the same links after each multigrid pass); off")
            ->capture_default_str();
    sub.add_option("--export-density", opt.export_density,
                   "Write the clusters' extinction grid (OpenVDB, grid \"density\") to FILE.vdb");
    sub.add_option("--threads", opt.threads, "Worker threads (0: all cores)")
        ->capture_default_str();
}

namespace {
void CheckDirections(const std::string& directions) {
    if (directions != "adaptive" && directions != "uniform")
        throw SettingsError("--directions must be adaptive or uniform (got '" + directions + "')");
}
}  // namespace

SolveSettings ResolveSettings(const Scene& scene, const SolveCliOptions& opt) {
    SolveSettings s;
    const nlohmann::json block = nlohmann::json::parse(scene.solver_settings_json);
    auto fail = [&](const std::string& key, const std::string& what) -> void {
        throw SceneError({scene.source, 0, "/solver/" + key}, what);
    };
    for (auto it = block.begin(); it != block.end(); ++it) {
        const std::string& k = it.key();
        const nlohmann::json& v = it.value();
        auto num = [&]() {
            if (!v.is_number()) fail(k, "expected a number");
            return v.get<double>();
        };
        auto str = [&]() {
            if (!v.is_string()) fail(k, "expected a string");
            return v.get<std::string>();
        };
        if (k == "basis")
            s.basis = str();
        else if (k == "oracle")
            s.oracle = str();
        else if (k == "norm")
            s.norm = str();
        else if (k == "eps")
            s.eps = num();
        else if (k == "min_area")
            s.min_area = num();
        else if (k == "solver")
            s.solver = str();
        else if (k == "tolerance")
            s.tolerance = num();
        else if (k == "max_iterations")
            s.max_iterations = int(num());
        else if (k == "visibility_rays")
            s.visibility_rays = int(num());
        else if (k == "multigrid")
            s.multigrid_levels = int(num());
        else if (k == "seed")
            s.seed = std::uint64_t(num());
        else if (k == "max_links")
            s.max_links = std::size_t(num());
        else if (k == "memory_budget")
            s.memory_budget_gb = num();
        else if (k == "clustering")
            s.clustering = str();
        else if (k == "cluster_visibility")
            s.cluster_visibility = str();
        else if (k == "transport")
            s.transport = str();
        else if (k == "importance")
            s.importance = str();
        else if (k == "directions")
            s.directions = str();
        else
            fail(k,
                 "unknown solver setting (expected basis, oracle, norm, eps, min_area, solver, "
                 "tolerance, max_iterations, visibility_rays, multigrid, seed, max_links, "
                 "memory_budget, clustering, cluster_visibility, transport, "
                 "directions, importance)");
    }
    const SolveSettings& f = opt.flags;
    auto given = [](const CLI::Option* o) { return o && o->count() > 0; };
    if (given(opt.o_basis)) s.basis = f.basis;
    if (given(opt.o_oracle)) s.oracle = f.oracle;
    if (given(opt.o_norm)) s.norm = f.norm;
    if (given(opt.o_eps)) s.eps = f.eps;
    if (given(opt.o_min_area)) s.min_area = f.min_area;
    if (given(opt.o_solver)) s.solver = f.solver;
    if (given(opt.o_tolerance)) s.tolerance = f.tolerance;
    if (given(opt.o_max_iter)) s.max_iterations = f.max_iterations;
    if (given(opt.o_rays)) s.visibility_rays = f.visibility_rays;
    if (given(opt.o_levels)) s.multigrid_levels = f.multigrid_levels;
    if (given(opt.o_seed)) s.seed = f.seed;
    if (given(opt.o_max_links)) s.max_links = f.max_links;
    if (given(opt.o_memory)) s.memory_budget_gb = f.memory_budget_gb;
    if (given(opt.o_clustering)) s.clustering = f.clustering;
    if (given(opt.o_cluster_vis)) s.cluster_visibility = f.cluster_visibility;
    if (given(opt.o_transport)) s.transport = f.transport;
    if (given(opt.o_importance)) s.importance = f.importance;
    if (given(opt.o_directions)) s.directions = f.directions;
    CheckDirections(s.directions);
    if (s.importance != "on" && s.importance != "off")
        throw SettingsError("--importance must be on or off (got '" + s.importance + "')");
    if (s.importance == "on" && s.multigrid_levels < 2)
        throw SettingsError("--importance on needs --multigrid 2 or more");
    if (s.transport != "auto" && s.transport != "radiance" && s.transport != "radiosity")
        throw SettingsError("unknown transport '" + s.transport +
                            "' (expected radiance, radiosity or auto)");
    if (!(s.memory_budget_gb >= 0)) throw SettingsError("--memory-budget must be non-negative");
    if (s.clustering != "auto" && s.clustering != "none") ParseClusterTransfer(s.clustering);
    ParseClusterVisibility(s.cluster_visibility);
    if (s.solver == "southwell" && s.clustering != "none" && s.clustering != "auto")
        throw SettingsError(
            "--solver southwell does not support clustering (use jacobi or "
            "gauss-seidel, or --clustering none)");
    if (!(s.eps > 0)) throw SettingsError("--eps must be positive");
    if (!(s.min_area >= 0 && s.min_area < 1)) throw SettingsError("--min-area must be in [0, 1)");
    if (!(s.tolerance > 0)) throw SettingsError("--tolerance must be positive");
    if (s.max_iterations < 1) throw SettingsError("--max-iterations must be at least 1");
    if (s.visibility_rays < 1 || s.visibility_rays > 256)
        throw SettingsError("--visibility-rays must be in 1..256");
    if (s.multigrid_levels < 1 || s.multigrid_levels > 8)
        throw SettingsError("--multigrid must be in 1..8");
    ParseSolverKind(s.solver);  // validates the names
    ParseErrorNorm(s.norm);
    MakeBasis(s.basis);
    s.oracle = ResolveOracleName(s.oracle, s.basis);
    MakeOracle(s.oracle);
    return s;
}

std::string ResolveClustering(const SolveSettings& s, std::size_t surfaces) {
    if (s.clustering != "auto") return s.clustering;
    return surfaces > kAutoClusterSurfaces && s.solver != "southwell" ? "oriented" : "none";
}

std::string ResolveTransport(const SolveSettings& s, const Scene& scene) {
    bool glossy = false;
    for (const Material& m : scene.materials) glossy = glossy || m.IsGlossy();
    if (s.transport == "radiance") {
        if (!glossy)
            throw SettingsError("--transport radiance: " + scene.source +
                                " has no glossy material");
        if (s.basis != "haar")
            throw SettingsError("--transport radiance needs --basis haar (got " + s.basis + ")");
        if (s.solver == "southwell")
            throw SettingsError("--transport radiance needs --solver jacobi or gauss-seidel");
        return "radiance";
    }
    if (s.transport == "radiosity" || !glossy) return "radiosity";
    if (s.basis != "haar" || s.solver == "southwell") {
        Log::Warning(
            "{}: glossy materials solved with diffuse radiosity (--basis {}, --solver {}); their "
            "lobes appear only in the final gather",
            scene.source, s.basis, s.solver);
        return "radiosity";
    }
    return "radiance";
}

std::string ResolveOracleName(const std::string& oracle, const std::string& basis) {
    if (oracle != "auto") return oracle;
    return basis == "haar" ? "bf" : "interpolation";
}

SolveRun RunSolveOnScene(Scene scene, const SolveSettings& settings, Interrupter* interrupter) {
    SolveRun run(std::move(scene));
    run.settings = settings;
    Timer bvh;
    run.visibility = std::make_unique<Visibility>(run.scene);
    run.times["bvh"] = bvh.Seconds();
    run.system = std::make_unique<RadiositySystem>(run.scene, MakeBasis(settings.basis));
    run.clustering = ResolveClustering(settings, run.scene.surfaces.size());
    if (run.clustering != "none") {
        Timer t;
        ClusterSettings cs;
        cs.transfer = ParseClusterTransfer(run.clustering);
        cs.visibility = ParseClusterVisibility(settings.cluster_visibility);
        run.clusters = &ClusterTransport::Attach(*run.system, cs, interrupter);
        run.times["clustering"] = t.Seconds();
    }
    run.transport = ResolveTransport(settings, run.scene);
    if (run.transport == "radiance") {
        Timer t;
        CheckDirections(settings.directions);
        GlossySettings gs;
        gs.adaptive = settings.directions == "adaptive";
        run.glossy = &GlossyTransport::Attach(*run.system, gs);
        run.times["radiance_setup"] = t.Seconds();
    }

    HierarchicalSettings hs;
    hs.oracle = ResolveOracleName(settings.oracle, settings.basis);
    hs.norm = ParseErrorNorm(settings.norm);
    const double total_area = run.scene.TotalArea();
    hs.refine.eps = settings.eps;
    hs.refine.min_area = settings.min_area * total_area;
    hs.refine.min_visibility_area = settings.min_area * total_area;
    hs.refine.visibility_rays = settings.visibility_rays;
    hs.refine.seed = settings.seed;
    hs.refine.max_links = settings.max_links;
    if (settings.memory_budget_gb > 0) {
        // Refinement holds the previous pass's links, the new ones and the candidates: about
        // three times the link storage at its peak.
        // What is already resident (scene, BVH, clusters, hierarchy) comes off the budget.
        const double per_link = 3.0 * double(run.system->BytesPerLink() + 12);
        const double resident = double(CurrentRssBytes());
        const double available = settings.memory_budget_gb * 1e9 - resident;
        if (!(available > 0))
            throw SettingsError(fmt::format(
                "--memory-budget {:.3g} GB is below what the solve already holds before "
                "linking ({:.3g} GB)",
                settings.memory_budget_gb, resident / 1e9));
        const auto cap = std::size_t(std::max(1.0, available / per_link));
        hs.refine.max_links = hs.refine.max_links ? std::min(hs.refine.max_links, cap) : cap;
    }
    hs.iteration.kind = ParseSolverKind(settings.solver);
    hs.iteration.tolerance = settings.tolerance;
    hs.iteration.max_iterations = settings.max_iterations;
    hs.multigrid_levels = settings.multigrid_levels;
    if (settings.importance == "on") {
        const Visibility* vis = run.visibility.get();
        const Camera camera = run.scene.camera;
        hs.importance = [vis, camera, interrupter](const RadiositySystem& system) {
            return SolveImportance(system, *vis, camera, ImportanceSettings{}, interrupter);
        };
    }
    run.result = SolveHierarchical(*run.system, *run.visibility, hs, interrupter);
    const auto& refs = run.result.refinements;
    run.times["linking"] = refs.empty() ? 0 : refs.front().seconds;
    run.times["refinement"] = run.result.refine_seconds - run.times["linking"];
    run.times["solve"] = run.result.solve_seconds;
    if (settings.importance == "on") run.times["importance"] = run.result.importance_seconds;
    return run;
}

SolveRun RunSolvePipeline(const SolveCliOptions& opt, Interrupter* interrupter) {
    Timer load;
    Scene scene = LoadSceneVerbose(opt.scene);
    const double load_seconds = load.Seconds();
    if (scene.flatland)
        throw SettingsError(scene.source +
                            " is a flatland scene (segments); solve it with `wavelux flatland "
                            "solve`");
    const SolveSettings settings = ResolveSettings(scene, opt);
    if (!opt.export_density.empty() && ResolveClustering(settings, scene.surfaces.size()) == "none")
        throw SettingsError(
            "--export-density needs clustering (this solve would run with "
            "--clustering none)");
    const SceneStats st = scene.Stats();
    Log::Info("scene    {}: {} surfaces, {} emitters, loaded in {:.3f} s", scene.source,
              st.surfaces, st.emitters, load_seconds);
    if (st.emitters == 0)
        Log::Warning("{}: the scene has no emitters; the image will be black", scene.source);
    SolveRun run = RunSolveOnScene(std::move(scene), settings, interrupter);
    run.times["load"] = load_seconds;
    return run;
}

nlohmann::json RefinementPassesJson(const HierarchicalResult& result) {
    nlohmann::json passes = nlohmann::json::array();
    for (const RefineStats& r : result.refinements)
        passes.push_back({{"links", r.links},
                          {"kept", r.kept},
                          {"new", r.new_links},
                          {"split_receiver", r.split_receiver},
                          {"split_source", r.split_source},
                          {"split_visibility", r.split_visibility},
                          {"split_unreliable", r.split_unreliable},
                          {"split_self", r.split_self},
                          {"dropped_invisible", r.dropped_invisible},
                          {"rounds", r.rounds},
                          {"seconds", r.seconds}});
    return passes;
}

nlohmann::json SettingsJson(const SolveSettings& s) {
    return {{"basis", s.basis},
            {"oracle", s.oracle},
            {"norm", s.norm},
            {"eps", s.eps},
            {"min_area", s.min_area},
            {"solver", s.solver},
            {"tolerance", s.tolerance},
            {"max_iterations", s.max_iterations},
            {"visibility_rays", s.visibility_rays},
            {"multigrid", s.multigrid_levels},
            {"seed", s.seed},
            {"max_links", s.max_links},
            {"memory_budget_gb", s.memory_budget_gb},
            {"clustering", s.clustering},
            {"cluster_visibility", s.cluster_visibility},
            {"transport", s.transport},
            {"directions", s.directions},
            {"importance", s.importance}};
}

nlohmann::json SurfacesJson(const SolveRun& run) {
    nlohmann::json out = nlohmann::json::array();
    const RadiositySystem& sys = *run.system;
    for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i) {
        const Surface& s = run.scene.surfaces[i];
        const Rgb b = sys.solution().Average(i);
        const Rgb l = b * float(1.0 / std::numbers::pi);
        nlohmann::json e = {{"index", i},
                            {"name", s.name.str()},
                            {"side", s.back_side ? "back" : "front"},
                            {"material", run.scene.materials[s.material].name},
                            {"area", s.area},
                            {"radiance", ToJson(l)},
                            {"radiosity", ToJson(b)}};
        if (run.glossy && run.glossy->IsGlossy(i)) {
            // Glossy surfaces: the hemispherical average of the outgoing radiance and the
            // radiance leaving the surface's centre toward the camera.
            e["glossy"] = true;
            e["radiance_hemispherical"] = ToJson(l + run.glossy->AverageRadiance(sys, i));
            if (run.scene.has_camera) {
                const Vec3 to_eye = Normalize(run.scene.camera.eye - s.shape.Centroid());
                const Rgb toward = Dot(to_eye, s.normal) > 0
                                       ? l + run.glossy->OutgoingRadiance(sys, i, to_eye)
                                       : Rgb();
                e["radiance_to_camera"] = ToJson(toward);
            }
        }
        out.push_back(e);
    }
    return out;
}

nlohmann::json SolveReportJson(const SolveRun& run) {
    const RadiositySystem& sys = *run.system;
    nlohmann::json j;
    j["wavelux_version"] = "0.1.0";
    j["scene"] = SceneStatsJson(run.scene);
    j["settings"] = SettingsJson(run.settings);
    j["elements"] = sys.hierarchy().size();
    std::size_t leaves = 0;
    for (NodeId n = 0; n < sys.hierarchy().size(); ++n) leaves += sys.hierarchy().node(n).IsLeaf();
    j["leaf_elements"] = leaves;
    nlohmann::json links;
    links["total"] = sys.links().size();
    nlohmann::json kinds;
    for (int k = 0; k < kLinkKindCount; ++k)
        kinds[ToString(LinkKind(k))] = sys.links().CountKind(LinkKind(k));
    links["by_kind"] = kinds;
    links["bytes_per_link"] = sys.BytesPerLink();
    j["links"] = links;
    if (run.clusters) {
        j["clusters"] = {{"transfer", run.clustering},
                         {"visibility", ToString(run.clusters->settings().visibility)},
                         {"count", run.clusters->cluster_count()},
                         {"octree_depth", run.clusters->octree().Depth()},
                         {"bytes", run.clusters->MemoryBytes()}};
    } else {
        j["clusters"] = nullptr;
    }
    j["transport"] = run.transport;
    if (run.glossy) {
        std::size_t glossy_surfaces = 0;
        for (std::uint32_t i = 0; i < run.scene.surfaces.size(); ++i)
            glossy_surfaces += run.glossy->IsGlossy(i);
        j["radiance"] = {{"glossy_surfaces", glossy_surfaces},
                         {"coefficients", run.glossy->coefficient_count()},
                         {"directional_cells", run.glossy->cell_count()},
                         {"cluster_tables", run.glossy->cluster_table_count()},
                         {"bytes", run.glossy->MemoryBytes()}};
    } else {
        j["radiance"] = nullptr;
    }
    j["iterations"] = run.result.total_iterations;
    j["residual"] = run.result.last.residual;
    j["converged"] = run.result.converged;
    j["budget_reached"] = run.result.budget_reached;
    j["refinement_passes"] = RefinementPassesJson(run.result);
    j["memory"] = {{"peak_rss_bytes", PeakRssBytes()},
                   {"nodes_bytes", sys.hierarchy().MemoryBytes()},
                   {"links_bytes", sys.links().MemoryBytes()}};
    j["times"] = run.times;
    j["counters"] = CountersJson();
    j["surfaces"] = SurfacesJson(run);
    return j;
}

}  // namespace wavelux::tools
