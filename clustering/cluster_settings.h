#pragma once
// How a clustered solve transfers light through its clusters and tests their visibility
// (clustering/cluster_transport.h).

#include <cstdint>

#include "clustering/cluster_octree.h"

namespace wavelux {

// Oriented: a cluster sends and receives by its surfaces' own normals; isotropic: Sillion's
// volume model, ΣA/4 projected area in every direction.
enum class ClusterTransfer : std::uint8_t { Isotropic, Oriented };
// Rays: exact Embree rays between sampled surface points; volume: transmittance through the
// density grid for long links.
enum class ClusterVisibility : std::uint8_t { Rays, Volume };
const char* ToString(ClusterTransfer transfer);      // "isotropic" | "oriented"
const char* ToString(ClusterVisibility visibility);  // "rays" | "volume"

struct ClusterSettings {
    ClusterTransfer transfer = ClusterTransfer::Oriented;
    ClusterVisibility visibility = ClusterVisibility::Rays;
    ClusterOctreeSettings octree;
    double voxel_size = 0;  // density grid voxel; 0: scene bounding diagonal / 256
    // With volume visibility, links shorter than this many voxels still use exact rays.
    double exact_below_voxels = 8;
};

}  // namespace wavelux
