#pragma once
// Lightmap atlases: every input surface gets a chart, a rectangle of texels over its surface
// parameter square (a triangle uses the lower-left half), sized by one texel density for the
// whole scene, with a gutter of `gutter` texels on every side that repeats the chart's edge
// (bilinear filtering at a chart's border never reads another chart). Charts are shelf-packed
// without overlap into pages of at most page_size² texels, the charts of one surface group
// (surface name) next to each other, the density chosen so all texels fit `texels`.

#include <cstdint>
#include <vector>

#include "geometry/vec.h"

namespace wavelux {

struct Scene;

struct LightmapSettings {
    // Budget over all pages, gutters included; 0: AutoLightmapTexels().
    std::uint64_t texels = 0;
    int page_size = 2048;  // largest page side
    int gutter = 2;        // texels around each chart
    int spp = 4;           // stratified samples per texel when baking
};

struct LightmapChart {
    std::uint32_t page = 0;
    int x = 0, y = 0;           // first texel of the chart's interior (gutter excluded)
    int width = 0, height = 0;  // interior texels
};

struct LightmapPage {
    int width = 0, height = 0;
};

struct LightmapAtlas {
    int gutter = 0;
    double texels_per_metre = 0;
    std::vector<LightmapChart> charts;  // one per scene surface
    std::vector<LightmapPage> pages;
    // Where surface parameter (u, v) of surface `s` lies on its page, in texels (x right, y
    // down; texel (i, j) covers [i, i + 1) × [j, j + 1)).
    Vec2 TexelPosition(std::uint32_t s, double u, double v) const;
    // The same as glTF texture coordinates ((0, 0) the page's top-left corner, (1, 1) its
    // bottom-right).
    Vec2 TexCoord(std::uint32_t s, double u, double v) const;
    std::uint64_t Texels() const;
};

// The automatic budget: 2^20 texels, or 100 a surface (a 6 × 6 interior with gutters of 2)
// in scenes of more than 10^4 surfaces.
std::uint64_t AutoLightmapTexels(const Scene& scene);

// Throws SettingsError for a budget below one texel per chart, a page below 16 texels, a
// negative gutter, or a chart that cannot fit a page.
LightmapAtlas LayOutLightmaps(const Scene& scene, const LightmapSettings& settings);

}  // namespace wavelux
