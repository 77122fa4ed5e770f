#pragma once
// Continuous reconstruction of the element solution over each input surface, for direct
// display and mesh export. Every surface gets a conforming grid at its finest leaf level
// (plus extra levels for higher-order bases); the value at a grid vertex is the average of the
// leaf expansions that touch it, and values inside a grid cell are interpolated (bilinearly on
// quads, linearly on triangles). The result is continuous across elements of a surface, also
// where a large element meets small ones, so the mesh does not show as blocks.

#include <vector>

#include "hierarchy/node.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;

// The extra levels the display's reconstruction uses for `system`'s basis: 2 for polynomial
// bases (their variation inside a leaf), 0 for constant ones.
int DisplayExtraLevels(const RadiositySystem& system);

class SolutionField {
  public:
    // Reconstructs the solved radiosity B. `extra_levels` refines the display grid below the
    // finest leaf (for polynomial bases).
    explicit SolutionField(const RadiositySystem& system, int extra_levels = 0);
    // Reconstructs any per-node coefficient array laid out like Solution::B (node-major,
    // channel, basis coefficient), e.g. the part of the radiosity final gather does not redo.
    SolutionField(const RadiositySystem& system, const std::vector<float>& coefficients,
                  int extra_levels = 0);

    // Radiosity at surface parameter (u, v) of input surface `surface`.
    Rgb RadiosityAt(std::uint32_t surface, double u, double v) const;
    // Radiosity of the leaf expansion containing (u, v) — the blocky, unsmoothed value.
    Rgb LeafRadiosityAt(std::uint32_t surface, double u, double v) const;
    // Grid resolution (cells per side) used on a surface.
    int GridSize(std::uint32_t surface) const { return 1 << levels_[surface]; }

  private:
    Rgb VertexValue(std::uint32_t surface, int i, int j) const;
    Rgb EvaluateLeaf(std::uint32_t surface, double u, double v, double probe_u,
                     double probe_v) const;

    Rgb CachedVertex(std::uint32_t surface, int i, int j) const;

    const RadiositySystem& system_;
    const std::vector<float>& coefficients_;
    std::vector<int> levels_;
    // Vertex values per surface, (n+1)² entries for grid size n, precomputed when small enough;
    // empty vectors fall back to evaluation on demand.
    std::vector<std::vector<Rgb>> vertex_cache_;
};

}  // namespace wavelux
