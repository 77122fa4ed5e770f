#pragma once
// Export of the leaf elements as a PLY mesh with per-vertex radiance (linear floats) and an
// sRGB preview colour, viewable in MeshLab or Blender. Written atomically.

#include <string>

namespace wavelux {

class RadiositySystem;

// Returns the number of faces written.
std::size_t ExportRadianceMesh(const RadiositySystem& system, const std::string& path,
                               double exposure_stops = 0.0);

}  // namespace wavelux
