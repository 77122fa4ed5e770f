#pragma once
// Final gather: turns the object-space solution into a clean image (ALGORITHMS.md §7).
//
// For each pixel sample hitting point y on leaf element p, the radiance toward the eye is
//
//   L(y) = W(y)/π + (ρ/π) Σ_{links p' ← q, p' = p or an ancestor, q gathered}  F(y→q) V(y→q) B_q
//
// where F is Lambert's exact point-to-polygon form factor of the source, V the visible
// fraction of q from y and B_q the source's solved radiosity. The gathered sources are the
// emitting surfaces (or every surface, `sources = All`): their links are re-evaluated at every
// pixel, which removes the element mesh from direct light and shadows, the light leaks at
// contact edges and the blur of contact shadows. V comes from fresh stratified shadow rays
// from y (kernel-weighted), except for fully visible links carrying less than
// `strong_fraction` of the leaf's gathered irradiance, which use the visibility stored on the
// link. The radiosity
// carried by all other links, W = B_e + ρ·E_rest, is reconstructed continuously over each
// surface exactly as in direct display. Because the split depends only on the source surface,
// W is consistent from element to element and shows no mesh.
//
// A glossy lobe is reflected by GlossyGather (render/glossy_gather.h), except a sharp one
// (bsdf/lobe_resolution.h), which no link-source integration can render: at a point of such a
// surface the lobe's own directions are traced (drawn by its importance sampling, one for a
// mirror-like lobe, up to 16 for the widest sharp lobes) and what each ray hits is shaded by
// this same gather, recursively up to `specular_depth` reflections; beyond that depth the lobe
// falls back to GlossyGather.

#include <cstdint>

#include "bsdf/lobe_resolution.h"
#include "io/image.h"

namespace wavelux {

class RadiositySystem;
class Visibility;
class Interrupter;
struct Camera;

enum class GatherSources : std::uint8_t { Emitters, All };
const char* ToString(GatherSources sources);  // "emitters" | "all"

// The deepest reflection of a sharp lobe the final gather traces.
inline constexpr int kMaxSpecularDepth = 16;

struct FinalGatherSettings {
    GatherSources sources = GatherSources::Emitters;
    int spp = 4;  // stratified samples per pixel (rounded up to a square)
    // Fresh shadow rays per sample, shared among the strong links in proportion to their
    // strength (at least one each).
    int shadow_rays = 16;
    // Fully visible gathered links carrying less than this fraction of a leaf's gathered
    // irradiance use the visibility stored on the link (1) instead of fresh rays; partially
    // visible and occluded links are always re-tested.
    double strong_fraction = 0.02;
    // Sharp lobes: reflections traced per path, and the finest directional grid (bins per
    // side) against which a lobe is sharp (the solve's GlossySettings::max_resolution).
    int specular_depth = 4;  // 0 … kMaxSpecularDepth
    int directional_resolution = kMaxDirectionalResolution;
    std::uint64_t seed = 1;
};

struct FinalGatherImages {
    Image image;    // the final gathered radiance
    Image samples;  // per pixel: r = standard error of the mean, g = gathered links per sample, b =
                    // shadow rays per sample
    std::uint64_t shadow_rays = 0;
    std::uint64_t strong_evaluations = 0;
};

FinalGatherImages RenderFinalGather(const RadiositySystem& system, const Visibility& visibility,
                                    const Camera& camera, const FinalGatherSettings& settings,
                                    Interrupter* interrupter);

}  // namespace wavelux
