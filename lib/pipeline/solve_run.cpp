#include "pipeline/solve_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "basis/basis.h"
#include "bsdf/energy.h"
#include "clustering/cluster_transport.h"
#include "radiance/glossy_transport.h"
#include "render/importance.h"
#include "scene/loader.h"
#include "util/error.h"
#include "util/log.h"
#include "util/timer.h"

namespace wavelux {

ClusteringMode ResolveClustering(const SolveSettings& s, const Scene& scene) {
    if (s.clustering != ClusteringMode::Auto) return s.clustering;
    return scene.surfaces.size() > kAutoClusterSurfaces && !scene.flatland &&
                   s.solver != SolverKind::Southwell
               ? ClusteringMode::Oriented
               : ClusteringMode::None;
}

TransportMode ResolveTransport(const SolveSettings& s, const Scene& scene) {
    bool glossy = false;
    for (const Material& m : scene.materials) glossy = glossy || m.IsGlossy();
    if (s.transport == TransportMode::Radiance) {
        if (!glossy)
            throw SettingsError("--transport radiance: " + scene.source +
                                " has no glossy material");
        if (s.basis != BasisKind::Haar)
            throw SettingsError(std::string("--transport radiance needs --basis haar (got ") +
                                ToString(s.basis) + ")");
        if (s.solver == SolverKind::Southwell)
            throw SettingsError("--transport radiance needs --solver jacobi or gauss-seidel");
        if (scene.flatland) throw SettingsError("--transport radiance needs a 3D scene");
        return TransportMode::Radiance;
    }
    if (s.transport == TransportMode::Radiosity || !glossy || scene.flatland)
        return TransportMode::Radiosity;
    if (s.basis != BasisKind::Haar || s.solver == SolverKind::Southwell) {
        Log::Warning(
            "{}: glossy materials solved with diffuse radiosity (--basis {}, --solver {}); their "
            "lobes appear only in the final gather",
            scene.source, ToString(s.basis), ToString(s.solver));
        return TransportMode::Radiosity;
    }
    return TransportMode::Radiance;
}

OracleKind ResolveOracle(const SolveSettings& s) {
    if (s.oracle) return *s.oracle;
    return s.basis == BasisKind::Haar ? OracleKind::Bf : OracleKind::Interpolation;
}

MemoryPlan PlanMemory(const SolveSettings& settings, const RadiositySystem& system,
                      std::uint64_t pixels) {
    MemoryPlan m;
    m.explicit_budget = settings.memory_budget > 0;
    m.resident = double(CurrentRssBytes());
    m.budget = m.explicit_budget ? settings.memory_budget * 1e9
                                 : m.resident + double(AvailableMemoryBytes());
    // Display, gather and sample images (3 floats a pixel each) and the preview while written.
    m.images = double(pixels) * (3 * 3 * sizeof(float) + 4);
    if (!system.node_module()) {
        const double k = double(system.hierarchy().surface_count());
        m.initial_pairs = k * k * 16;
    }
    // Refinement holds the previous pass's links, the new ones and the candidates (about three
    // times the link storage at its peak); the final gather's plan keeps 8 bytes per link.
    m.per_link = 3.0 * double(system.BytesPerLink() + 12) + 8;
    const double fixed = m.resident + m.images + m.initial_pairs;
    const double available = m.budget - fixed;
    if (!(available > m.per_link * 1000)) {
        const std::string what =
            m.explicit_budget
                ? fmt::format("--memory-budget {:.3g} GB", settings.memory_budget)
                : fmt::format("the {:.3g} GB this machine has available", m.budget / 1e9);
        throw SettingsError(fmt::format(
            "the solve needs {:.3g} GB before its links ({:.3g} GB resident, {:.3g} GB of "
            "images, {:.3g} GB for the initial pairs), more than {}{}",
            fixed / 1e9, m.resident / 1e9, m.images / 1e9, m.initial_pairs / 1e9, what,
            m.initial_pairs > 0.5 * fixed ? "; cluster the scene (--clustering oriented)"
            : m.images > 0.5 * fixed      ? "; render a smaller image (--width, --height)"
                                          : ""));
    }
    m.link_cap = std::size_t(std::max(1.0, available / m.per_link));
    m.structure = StructureBytes(system);
    return m;
}

double StructureBytes(const RadiositySystem& system) {
    double bytes = double(system.hierarchy().MemoryBytes());
    for (const auto& module : system.modules()) bytes += double(module->MemoryBytes());
    return bytes;
}

FinalGatherSettings MakeFinalGatherSettings(const SolveSettings& settings) {
    FinalGatherSettings gs;
    gs.spp = int(settings.spp);
    gs.shadow_rays = int(settings.gather_rays);
    gs.strong_fraction = settings.gather_threshold;
    gs.sources = settings.gather_sources;
    gs.specular_depth = int(settings.specular_depth);
    gs.directional_resolution = settings.glossy.max_resolution;
    gs.seed = settings.seed;
    return gs;
}

LightmapSettings MakeLightmapSettings(const SolveSettings& settings) {
    LightmapSettings ls;
    ls.texels = settings.lightmap_texels;
    ls.spp = int(settings.spp);
    return ls;
}

HierarchicalSettings MakeHierarchicalSettings(const SolveSettings& settings,
                                              const RadiositySystem& system,
                                              const MemoryPlan& memory) {
    HierarchicalSettings hs;
    hs.oracle = ResolveOracle(settings);
    hs.norm = settings.norm;
    const double total_area = system.scene().TotalArea();
    hs.refine.eps = settings.eps;
    hs.refine.min_area = settings.min_area * total_area;
    hs.refine.min_visibility_area = settings.min_area * total_area;
    hs.refine.visibility_rays = int(settings.visibility_rays);
    hs.refine.seed = settings.seed;
    hs.refine.max_links = std::size_t(settings.max_links);
    if (memory.link_cap > 0)
        hs.refine.max_links =
            hs.refine.max_links ? std::min(hs.refine.max_links, memory.link_cap) : memory.link_cap;
    hs.iteration.kind = settings.solver;
    hs.iteration.tolerance = settings.tolerance;
    hs.iteration.max_iterations = int(settings.max_iterations);
    hs.multigrid_levels = int(settings.multigrid);
    if (memory.link_cap > 0) {
        const double links = double(memory.link_cap) * memory.per_link;
        hs.link_cap = [memory, links](const RadiositySystem& sys) {
            const double grown = std::max(0.0, StructureBytes(sys) - memory.structure);
            return std::size_t(std::max(1.0, (links - grown) / memory.per_link));
        };
    }
    return hs;
}

std::string BrightestSurface(const SolveRun& run) {
    const Hierarchy& h = run.system->hierarchy();
    const Solution& sol = run.system->solution();
    double emitter = 0, best = 0;
    std::uint32_t brightest = 0;
    for (NodeId n = 0; n < h.size(); ++n) {
        if (!h.IsElement(n) || !h.Children(n).empty()) continue;
        const std::uint32_t s = h.Surface(n);
        const double b = sol.Average(n).Max();
        if (!std::isfinite(b)) continue;
        if (run.scene.materials[run.scene.surfaces[s].material].IsEmitter())
            emitter = std::max(emitter, b);
        else if (b > best)
            best = b, brightest = s;
    }
    if (!(best > 0)) return "";
    const Surface& surf = run.scene.surfaces[brightest];
    std::string where = surf.origin.ToLocation().ToString();
    return fmt::format(
        "; the brightest is surface '{}'{}{}", surf.name.str(),
        where.empty() ? "" : " (" + where + ")",
        emitter > 0 ? fmt::format(", at {:.3g}× the brightest emitter's radiosity", best / emitter)
                    : "");
}

SolveRun RunSolve(Scene scene, const SolveSettings& settings, Interrupter* interrupter,
                  std::uint64_t pixels) {
    CheckCombinations(settings);
    RequireSurfaces(scene);
    CheckEnergyConservation(scene);
    SolveRun run(std::move(scene));
    run.settings = settings;
    Timer bvh;
    run.visibility = std::make_unique<Visibility>(run.scene);
    run.times["bvh"] = bvh.Seconds();
    run.system = std::make_unique<RadiositySystem>(run.scene, MakeBasis(ToString(settings.basis)));
    run.clustering = ResolveClustering(settings, run.scene);
    if (run.clustering != ClusteringMode::None) {
        Timer t;
        ClusterSettings cs = settings.clusters;
        cs.transfer = run.clustering == ClusteringMode::Isotropic ? ClusterTransfer::Isotropic
                                                                  : ClusterTransfer::Oriented;
        cs.visibility = settings.cluster_visibility;
        run.clusters = &ClusterTransport::Attach(*run.system, cs, interrupter);
        run.times["clustering"] = t.Seconds();
    }
    run.transport = ResolveTransport(settings, run.scene);
    if (run.transport == TransportMode::Radiance) {
        Timer t;
        GlossySettings gs = settings.glossy;
        gs.adaptive = settings.directions == DirectionMode::Adaptive;
        run.glossy = &GlossyTransport::Attach(*run.system, gs);
        run.times["radiance_setup"] = t.Seconds();
    }
    run.memory = PlanMemory(settings, *run.system, pixels);
    HierarchicalSettings hs = MakeHierarchicalSettings(settings, *run.system, run.memory);
    run.oracle = hs.oracle;
    if (settings.importance) {
        const Visibility* vis = run.visibility.get();
        const Camera camera = run.scene.camera;
        hs.importance = [vis, camera, interrupter](const RadiositySystem& system) {
            return SolveImportance(system, *vis, camera, ImportanceSettings{}, interrupter);
        };
    }
    run.result = SolveHierarchical(*run.system, *run.visibility, hs, interrupter);
    if (run.result.diverged && !std::isfinite(run.result.last.residual))
        throw DivergenceError(fmt::format(
            "{}: the solve failed: the solution became non-finite (NaN or infinite) in pass {}, "
            "iteration {}; this is a defect of the solver on this scene, please report it",
            run.scene.source, run.result.refinements.size(), run.result.last.iterations));
    if (run.result.diverged)
        throw DivergenceError(fmt::format(
            "{}: the solve diverged: its largest change grew for {} sweeps in a row (pass {}, "
            "{} iterations, residual {:.3g}); a surface may reflect more light than it "
            "receives{}",
            run.scene.source, kDivergingSweeps, run.result.refinements.size(),
            run.result.last.iterations, run.result.last.residual, BrightestSurface(run)));
    const auto& refs = run.result.refinements;
    run.times["linking"] = refs.empty() ? 0 : refs.front().seconds;
    run.times["refinement"] = run.result.refine_seconds - run.times["linking"];
    run.times["solve"] = run.result.solve_seconds;
    if (settings.importance) run.times["importance"] = run.result.importance_seconds;
    return run;
}

Scene LoadSceneLogged(const std::string& spec) {
    Scene scene = LoadScene(spec);
    for (const std::string& w : scene.warnings) Log::Warning("{}", w);
    return scene;
}

}  // namespace wavelux
