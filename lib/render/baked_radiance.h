#pragma once
// The view-independent radiance exports bake into vertices and lightmaps: the diffuse radiance
// B/π and, on surfaces with directional radiance, the cosine-weighted mean of the directional
// part over the hemisphere — the radiance of a diffuse surface with the same exitance.

#include "geometry/vec.h"
#include "hierarchy/node.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;
class DirectionalRadiance;

// The cosine-weighted mean over the front hemisphere (about unit `normal`) of leaf `leaf`'s
// directional radiance, from 16 stratified directions.
Rgb MeanDirectionalRadiance(const RadiositySystem& system, const DirectionalRadiance& directional,
                            NodeId leaf, const Vec3& normal);

}  // namespace wavelux
