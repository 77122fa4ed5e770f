#pragma once
// Procedural scenes for benchmarks and tests (the `generate` command adds more kinds).

#include <cstdint>

#include "scene/scene.h"

namespace wavelux::tools {

// A closed 10×10×10 room with a ceiling light and `triangles` small random triangles floating
// inside (a stress test for visibility: many small occluders). Reproducible for a seed.
Scene RandomTrianglesScene(std::size_t triangles, std::uint64_t seed);

}  // namespace wavelux::tools
