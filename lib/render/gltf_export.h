#pragma once
// The solution as a binary glTF 2.0 file (GLB) that any glTF viewer shows lit: the conforming
// leaf mesh (ConformingMesh) with
//   COLOR_0    clamp(L · 2^exposure, 0, 1) per channel, linear (unsigned short, normalized):
//              the display's tone curve before its sRGB encoding, which viewers apply;
//   _RADIANCE  the linear radiance L in W/(m² sr) (float), for viewers that set their own
//              exposure (wavelux view);
// every material KHR_materials_unlit with a white base colour, single-sided (a two-sided
// surface's back copy is its own, oppositely wound geometry), one mesh per input surface
// name with one primitive per material, the scene camera as a perspective camera, and the
// bounds of the top cluster levels (when the solve clustered) in the scene's extras; with
// lightmaps (GltfExportSettings::lightmaps), their atlas pages as textures.

#include <cstdint>
#include <string>
#include <vector>

namespace wavelux {

class RadiositySystem;
class Interrupter;
struct Camera;
struct BakedLightmaps;

// How vertex and index data are stored: plain, or EXT_meshopt_compression (meshoptimizer's
// codecs; three.js, Babylon.js and gltfpack read it, viewers without it refuse the file); auto
// compresses when the plain data pass 64 MiB.
enum class GltfCompression : std::uint8_t { Auto, None, Meshopt };

struct GltfExportSettings {
    double exposure = 0;  // stops, applied to COLOR_0
    // Most vertices one primitive holds; larger groups are split into several primitives.
    // The largest 32-bit index, 2^32 − 1, is reserved by glTF (primitive restart).
    std::uint64_t max_primitive_vertices = 0xFFFFFFFFull;
    int extra_levels = -1;  // display sub-cells per leaf side (log 2); −1: as the display
    GltfCompression compression = GltfCompression::Auto;
    int cluster_levels = 4;  // cluster boxes of levels 0..cluster_levels − 1 go to the extras
    // With lightmaps: TEXCOORD_1 into their pages, the pages embedded as PNG base-colour
    // textures of the unlit materials (one material per scene material and page) and no
    // COLOR_0 (glTF would multiply it with the texture); the names of the pages' files (the
    // linear radiance, e.g. OpenEXR) are listed in the scene's extras.
    const BakedLightmaps* lightmaps = nullptr;
    std::vector<std::string> lightmap_files;
};

struct GltfExportSummary {
    std::uint64_t cells = 0, vertices = 0, triangles = 0, meshes = 0, primitives = 0;
    std::uint64_t bytes = 0;
    bool compressed = false;  // EXT_meshopt_compression
};

// The GLB's bytes. Throws SettingsError when the file would pass GLB's 4 GiB limit, naming
// its size and element count; Cancelled through `interrupter`.
std::string BuildGlb(const RadiositySystem& system, const Camera& camera,
                     const GltfExportSettings& settings, Interrupter* interrupter,
                     GltfExportSummary* summary = nullptr);

// BuildGlb() written atomically to `path` (IoError when it cannot be written).
GltfExportSummary ExportGltf(const RadiositySystem& system, const Camera& camera,
                             const GltfExportSettings& settings, const std::string& path,
                             Interrupter* interrupter);

}  // namespace wavelux
