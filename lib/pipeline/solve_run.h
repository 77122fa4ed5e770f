#pragma once
// The solve pipeline: from a loaded scene and typed settings (pipeline/settings.h) to a solved
// system, as `wavelux solve`, `bench`, `study` and the tests run it. The auto rules (clustering
// above kAutoClusterSurfaces surfaces, the transport, the oracle of the basis), the memory
// budget's link cap and the module wiring live here.

#include <map>
#include <memory>
#include <string>

#include "pipeline/settings.h"
#include "render/lightmap_atlas.h"
#include "scene/scene.h"
#include "solver/solver.h"
#include "system/radiosity_system.h"
#include "visibility/visibility.h"

namespace wavelux {

class ClusterTransport;
class GlossyTransport;
class Interrupter;

// Surface count above which `clustering auto` clusters.
inline constexpr std::size_t kAutoClusterSurfaces = 300;

// What the auto settings become for `scene`: None, Isotropic or Oriented (flatland scenes and
// the southwell solver are never clustered by auto).
ClusteringMode ResolveClustering(const SolveSettings& settings, const Scene& scene);
// Radiance or Radiosity. Throws SettingsError for an explicit radiance transport that cannot
// run (no glossy material, a wavelet basis, the southwell solver, flatland); under auto, glossy
// materials that cannot be solved with radiance fall back to radiosity with a warning.
TransportMode ResolveTransport(const SolveSettings& settings, const Scene& scene);
// The oracle: the explicit one, or bf for haar and interpolation for the wavelet bases.
OracleKind ResolveOracle(const SolveSettings& settings);
// What a solve may spend on its links. Everything that grows with the input counts against the
// budget (`--memory-budget`, or without one the machine's available memory): what is resident
// before linking (scene, textures, BVH, clusters, hierarchy), the image buffers, the candidate
// pairs of an unclustered initial linking (k², 16 bytes each), and per link three copies of its
// record during refinement plus its share of the final gather's plan.
struct MemoryPlan {
    double budget = 0;         // bytes
    double resident = 0;       // bytes held before linking
    double images = 0;         // bytes of the image buffers
    double initial_pairs = 0;  // bytes of the initial linking's candidates
    double per_link = 0;       // bytes per link
    double structure = 0;      // bytes the nodes and modules held when planned
    std::size_t link_cap = 0;
    bool explicit_budget = false;
};
// The plan for `system` with the modules attached, rendering `pixels` pixels. Throws
// SettingsError when the fixed part alone does not fit, saying what would.
MemoryPlan PlanMemory(const SolveSettings& settings, const RadiositySystem& system,
                      std::uint64_t pixels);
// What the nodes and the modules of `system` hold (bytes): the memory that grows with the
// elements, beside the links.
double StructureBytes(const RadiositySystem& system);
// The refiner and solver settings of a solve of `system` (its scene's area scales min_area;
// `memory` caps the links, before each pass less what the nodes and modules grew by since the
// plan; importance is left unset).
HierarchicalSettings MakeHierarchicalSettings(const SolveSettings& settings,
                                              const RadiositySystem& system,
                                              const MemoryPlan& memory);
// The final gather's settings from the image settings (the solve's finest directional grid
// decides which lobes are sharp).
FinalGatherSettings MakeFinalGatherSettings(const SolveSettings& settings);
// The lightmap atlas and baking settings of --export-gltf-lightmaps.
LightmapSettings MakeLightmapSettings(const SolveSettings& settings);

// One solve and everything it refers to. The scene lives on the heap so the visibility and the
// system, which point at it, stay valid when a SolveRun is moved.
struct SolveRun {
    explicit SolveRun(Scene s)
        : scene_storage(std::make_unique<Scene>(std::move(s))), scene(*scene_storage) {}
    std::unique_ptr<Scene> scene_storage;
    Scene& scene;
    SolveSettings settings;
    // As resolved: None/Isotropic/Oriented; Radiance/Radiosity; the oracle used.
    ClusteringMode clustering = ClusteringMode::None;
    TransportMode transport = TransportMode::Radiosity;
    OracleKind oracle = OracleKind::Bf;
    std::unique_ptr<Visibility> visibility;
    std::unique_ptr<RadiositySystem> system;
    ClusterTransport* clusters = nullptr;  // owned by `system` when clustered
    GlossyTransport* glossy = nullptr;     // owned by `system` for the radiance transport
    HierarchicalResult result;
    MemoryPlan memory;
    std::map<std::string, double> times;  // seconds per phase
};

// Builds the visibility and the system, attaches the modules the settings resolve to, plans
// the memory (for an image of `pixels` pixels rendered afterwards) and links, solves and
// re-refines. Throws SceneError for a scene without surfaces or with a material that
// reflects more than it receives, SettingsError when the solve cannot fit its budget,
// DivergenceError when its iteration diverges, Cancelled when cancelled.
SolveRun RunSolve(Scene scene, const SolveSettings& settings, Interrupter* interrupter,
                  std::uint64_t pixels = 0);

// Where a solution is brightest, for the divergence error: "; the brightest is surface 'NAME'
// (FILE:LINE), at N× the brightest emitter's radiosity", from the leaf elements of
// non-emitting surfaces (empty when none is lit).
std::string BrightestSurface(const SolveRun& run);

// Loads a scene file (or builtin:NAME) and logs its warnings.
Scene LoadSceneLogged(const std::string& spec);

}  // namespace wavelux
