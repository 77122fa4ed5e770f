#pragma once
// Reproducible large scenes for clustering: many small surfaces with occlusion, lit by a
// large emitting "sky" quad above them so light reaches most surfaces directly or after one
// bounce off the ground. Sizes in metres, y up.
//
//   cubes    floating boxes of random size and orientation above a ground plane
//   city     a grid of buildings with subdivided facades along streets
//   forest   trees: a box trunk and a faceted canopy ellipsoid, on rough ground
//   spheres  faceted spheres of random radius resting on the ground

#include <cstdint>
#include <string_view>

#include "scene/scene.h"

namespace wavelux::tools {

enum class LargeSceneKind { Cubes, City, Forest, Spheres };
LargeSceneKind ParseLargeSceneKind(std::string_view name);  // throws SettingsError

// About `polygons` input polygons (within a few percent), the same scene for the same seed.
// The scene is finalized and carries a camera looking at it from above one corner.
// With `glossy`, the ground and the objects get Phong lobes the directional grid resolves
// (ground K_s 0.25, n 30; objects K_s 0.15, n 10), their diffuse parts lowered to keep
// ρ_d + K_s below 0.8.
Scene GenerateLargeScene(LargeSceneKind kind, std::size_t polygons, std::uint64_t seed,
                         bool glossy = false);

}  // namespace wavelux::tools
