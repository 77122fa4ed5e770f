#pragma once
// Procedural scenes and scene files for the benchmark suites (large_scene_generator.h holds the
// `generate` command's kinds).

#include <cstdint>
#include <string>

#include "scene/scene.h"

namespace wavelux::tools {

// A closed 10×10×10 room with a ceiling light and `triangles` small random triangles floating
// inside (a stress test for visibility: many small occluders). Reproducible for a seed.
Scene RandomTrianglesScene(std::size_t triangles, std::uint64_t seed);

// Writes an MGF file of `faces` unit squares in the z = 0 plane (rows of up to ⌈√faces⌉), one
// two-sided grey material; every face defines its four vertices just before it (the verbose
// style of converted files). Throws IoError.
void WriteGridMgf(const std::string& path, std::size_t faces);

// Writes a binary glTF (.glb) with one mesh of `triangles` triangles: unit squares in the
// z = 0 plane split in two, indexed (uint32) with shared vertices, one one-sided material.
// With `texture_size` > 0 the material has a base-colour texture of texture_size² texels (an
// embedded PNG with a smooth pattern) mapped once over the grid through TEXCOORD_0.
// Throws IoError.
void WriteGridGlb(const std::string& path, std::size_t triangles, int texture_size = 0);

}  // namespace wavelux::tools
