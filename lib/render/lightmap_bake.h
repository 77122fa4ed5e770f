#pragma once
// Baking a solution into lightmap atlases (render/lightmap_atlas.h): every texel inside a
// chart gets the view-independent radiance (render/baked_radiance.h) averaged over `spp`
// stratified points of the texel's footprint on the surface (past a triangle's diagonal, the
// nearest points on it), and the gutter repeats the nearest edge texel — from the element
// solution's continuous reconstruction, or, given a PointGather, from the final gather's diffuse
// part, whose re-gathered links resolve contact shadows and light gradients the elements do not.

#include <cstdint>
#include <vector>

#include "io/image.h"
#include "render/lightmap_atlas.h"

namespace wavelux {

class RadiositySystem;
class PointGather;
class Interrupter;

struct BakedLightmaps {
    LightmapAtlas atlas;
    std::vector<Image> pages;  // linear radiance, W/(m² sr)
};

// Throws Cancelled through `interrupter`. Texel draws depend on the seed and the surface only.
BakedLightmaps BakeLightmaps(const RadiositySystem& system, const LightmapSettings& settings,
                             const PointGather* gather, std::uint64_t seed,
                             Interrupter* interrupter);

}  // namespace wavelux
