#pragma once
// SolveSettings: every setting of a solve and of its image, typed, and the one table that
// names each (JSON key and command-line flag), its type, range, default and help. The command
// line, a scene file's "solver" block, the report's "settings" and the README's option table
// are all made from the table, so a limit is written once.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "clustering/cluster_settings.h"
#include "oracle/oracle.h"
#include "radiance/glossy_settings.h"
#include "render/final_gather.h"
#include "scene/scene.h"
#include "solver/solver.h"
#include "system/error_norm.h"

namespace wavelux {

enum class BasisKind : std::uint8_t { Haar, F2, M2, M3 };
const char* ToString(BasisKind basis);
// none | isotropic | oriented | auto (oriented above kAutoClusterSurfaces surfaces)
enum class ClusteringMode : std::uint8_t { Auto, None, Isotropic, Oriented };
const char* ToString(ClusteringMode mode);
// radiance (glossy surfaces carry directional radiance) | radiosity (diffuse transport; glossy
// lobes only in the final gather) | auto (radiance when a material is glossy and the basis and
// solver support it)
enum class TransportMode : std::uint8_t { Auto, Radiance, Radiosity };
const char* ToString(TransportMode mode);
// adaptive (directional Haar cells split where the solution needs them) | uniform (every
// glossy element keeps its surface's full directional grid)
enum class DirectionMode : std::uint8_t { Adaptive, Uniform };
const char* ToString(DirectionMode mode);
enum class RenderMode : std::uint8_t { Gather, Display };
const char* ToString(RenderMode mode);

struct SolveSettings {
    // --- the solve -------------------------------------------------------------------------
    BasisKind basis = BasisKind::Haar;
    std::optional<OracleKind> oracle;  // empty: auto (bf for haar, interpolation otherwise)
    ErrorNorm norm = ErrorNorm::Power;
    double eps = 2e-5;
    double min_area = 1e-4;  // relative to the scene's total area (length in flatland)
    SolverKind solver = SolverKind::Jacobi;
    double tolerance = 1e-4;
    std::uint64_t max_iterations = 200;
    std::uint64_t visibility_rays = 16;
    std::uint64_t multigrid = 3;
    std::uint64_t seed = 1;
    std::uint64_t max_links = 0;  // 0: no limit
    double memory_budget = 0;     // GB; 0: no budget
    ClusteringMode clustering = ClusteringMode::Auto;
    ClusterVisibility cluster_visibility = ClusterVisibility::Rays;
    TransportMode transport = TransportMode::Auto;
    DirectionMode directions = DirectionMode::Adaptive;
    bool importance = false;
    std::uint64_t threads = 0;  // 0: all cores
    // --- the image --------------------------------------------------------------------------
    std::uint64_t spp = 4;
    std::uint64_t width = 0, height = 0;  // 0: the scene camera's
    RenderMode render = RenderMode::Gather;
    GatherSources gather_sources = GatherSources::Emitters;
    std::uint64_t gather_rays = 8;
    double gather_threshold = 0.02;
    std::uint64_t specular_depth = 4;  // reflections of sharp lobes traced per gather path
    double exposure = 0;
    std::uint64_t lightmap_texels = 0;  // --export-gltf-lightmaps; 0: automatic
    // --- the reference path tracer ---------------------------------------------------------
    std::uint64_t max_depth = 64;  // bounces per path
    std::uint64_t rr_depth = 3;    // bounces before Russian roulette
    // --- module details beyond the table (tests, benchmarks) -------------------------------
    // The clusters' octree and grid, and the glossy resolutions; their transfer, visibility and
    // adaptivity come from `clustering`, `cluster_visibility` and `directions` above.
    ClusterSettings clusters;
    GlossySettings glossy;
};

enum class SettingType : std::uint8_t { Real, Integer, Choice };
// Where a setting may be given: Solve settings on the command line of `solve` (and `flatland
// solve`) and in a scene file's "solver" block; Image settings on the command line of the
// commands that render; Reference settings on the command line of `reference`.
enum class SettingScope : std::uint8_t { Solve, Image, Reference };

struct SettingSpec {
    std::string_view key;   // JSON key and report key
    std::string_view flag;  // command-line flag
    SettingType type = SettingType::Real;
    SettingScope scope = SettingScope::Solve;
    // Real: the range [min, max], each end open when its flag is set; Integer: [min, max].
    double min = 0, max = 0;
    bool min_open = false, max_open = false;
    std::vector<std::string_view> choices;  // Choice: the accepted names
    std::string_view help;
    // The value's canonical text (a choice's name, a number's shortest round-trip form).
    std::string (*text)(const SolveSettings&) = nullptr;
    // Assigns canonical text that Parse() accepted.
    void (*assign)(SolveSettings&, std::string_view) = nullptr;

    // The range as written in messages and the README: "(0, 10]", "1 … 256", "a, b or c".
    std::string RangeText() const;
    // Checks `text` against the type and range; returns an error message, empty when valid.
    std::string Check(std::string_view text) const;
};

// The table, in the order of `wavelux solve --help` and the README.
std::span<const SettingSpec> SettingTable();
// The entry with JSON key `key` (or null).
const SettingSpec* FindSetting(std::string_view key);

// Applies `text` to setting `spec` of `settings`. Throws SettingsError "WHERE: message" when
// it is not a valid value, WHERE being what the user typed it as (a flag: "--eps").
void ApplySetting(SolveSettings& settings, const SettingSpec& spec, std::string_view text,
                  std::string_view where);
// Applies a scene file's "solver" block (Scene::solver_settings): unknown keys, image settings,
// values of the wrong JSON type and values out of range are SceneErrors naming the file and
// "/solver/<key>".
void ApplySolverBlock(SolveSettings& settings, const Scene& scene);
// Checks what single values cannot (combinations); throws SettingsError.
void CheckCombinations(const SolveSettings& settings);

// The option table of `wavelux solve` in the README (markdown, one row per Solve and Image
// setting).
std::string SettingsMarkdown();

// The most pixels an image may have (its buffers grow with it).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t(1) << 26;
// The camera of `scene` at the settings' width and height (0 keeps the camera's; one given
// keeps its aspect ratio). Throws SettingsError past kMaxImagePixels.
Camera ImageCamera(const SolveSettings& settings, const Scene& scene);

}  // namespace wavelux
