#pragma once
// The leaf elements of a solution as a conforming triangle mesh with per-vertex radiance, for
// export to viewers (glTF). Conforming: no T-junctions. Where a large leaf meets smaller ones,
// the large leaf's edge takes their corners as vertices (and is triangulated around them), and
// input surfaces that share an edge (same two end points) take each other's vertices on it,
// computed once from the edge so both sides hold the same floats. The mesh is watertight where
// the input is.
//
// Radiance at a vertex is the display's continuous reconstruction (SolutionField) divided by
// π, plus, on surfaces with directional radiance, the cosine-weighted mean over the hemisphere
// of the directional part of the leaves around the vertex (the radiance a diffuse surface of
// the same exitance would have). Within a triangle viewers interpolate linearly.

#include <cstdint>
#include <vector>

#include "geometry/vec.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;
class Interrupter;

// A point's parameter (u, v) on its input surface (Polygon's parameterization).
struct SurfaceParameter {
    float u = 0, v = 0;
};

struct ConformingMesh {
    // One input surface's triangles; `indices` of `part` index its own vertices.
    struct Part {
        std::uint32_t surface = 0;
        std::uint64_t first_vertex = 0;
        std::uint32_t vertex_count = 0;
        std::uint64_t first_index = 0, index_count = 0;
    };
    std::vector<Vec3f> positions;
    std::vector<Rgb> radiance;                 // W/(m² sr), linear
    std::vector<SurfaceParameter> parameters;  // on the vertex's input surface
    std::vector<std::uint32_t> indices;        // three per triangle, local to their part
    std::vector<Part> parts;                   // one per input surface, in surface order
    std::uint64_t cells = 0;                   // leaf elements (or their display sub-cells) covered
};

// `extra_levels` splits every leaf that many times more (2 for polynomial bases, like the
// display). Throws Cancelled through `interrupter`.
ConformingMesh BuildConformingMesh(const RadiositySystem& system, int extra_levels,
                                   Interrupter* interrupter);

}  // namespace wavelux
