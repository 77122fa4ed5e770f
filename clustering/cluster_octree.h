#pragma once
// ClusterOctree: the volume-cluster hierarchy over a scene's input surfaces (ALGORITHMS.md §4;
// Sillion 1995, Smits et al. 1994), built top-down in O(k log k):
//
//   the root cluster holds every surface; its cube is split into octants; a surface whose size
//   (bounding-box diagonal) fits in an octant goes to the octant holding its centroid, a larger
//   one stays a direct child; an octant with more than `leaf_size` surfaces becomes a child
//   cluster and is split in turn, smaller octants' surfaces join the parent directly ("small
//   octants collapse"). Recursion stops at `max_depth`.
//
// Each cluster records tight bounds of its contents, total (one-sided) surface area ΣA, the
// extinction coefficient κ = ΣA / (4V) of its bounding volume V (Sillion's volume view; a
// two-sided surface counts with both sides, as the scene holds its back copy), the
// area-weighted mean normal and its length (1: all surfaces face one way, 0: no preferred
// orientation), and the range of its surfaces in a depth-first order, so every cluster's
// contents — direct and nested — are one contiguous range of `surfaces()`.
//
// The octree is standalone (indices into Scene::surfaces); attaching it to a Hierarchy as
// NodeKind::Cluster nodes is the transport's job.

#include <cstdint>
#include <span>
#include <vector>

#include "geometry/vec.h"

namespace wavelux {

struct Scene;
class Interrupter;

struct ClusterRecord {
    Bounds3 bounds;                                  // tight bounds of everything inside
    double area = 0;                                 // ΣA of the contained surfaces
    double volume = 0;                               // of `bounds`, with a floor for flat clusters
    double kappa = 0;                                // ΣA / (4V)
    Vec3 mean_normal;                                // Σ A_i n_i / ΣA
    std::uint32_t parent = 0;                        // cluster index; the root is its own parent
    std::uint32_t first_child = 0, child_count = 0;  // into child_clusters()
    std::uint32_t first_direct = 0, direct_count = 0;    // direct surfaces, into surfaces()
    std::uint32_t first_surface = 0, surface_count = 0;  // all contained surfaces
    std::uint8_t depth = 0;
};

struct ClusterOctreeSettings {
    int leaf_size = 4;  // octants with more surfaces than this become clusters
    int max_depth = 24;
};

class ClusterOctree {
  public:
    // Builds the octree over `scene` (which must be finalized). Progress and cancellation
    // through `interrupter` (may be null).
    static ClusterOctree Build(const Scene& scene, const ClusterOctreeSettings& settings = {},
                               Interrupter* interrupter = nullptr);

    std::size_t size() const { return clusters_.size(); }
    const ClusterRecord& cluster(std::uint32_t i) const { return clusters_[i]; }
    const std::vector<ClusterRecord>& clusters() const { return clusters_; }
    static constexpr std::uint32_t root() { return 0; }

    // Child clusters of cluster `i`.
    std::span<const std::uint32_t> ChildClusters(std::uint32_t i) const {
        const ClusterRecord& c = clusters_[i];
        return {child_clusters_.data() + c.first_child, c.child_count};
    }
    // Surfaces held directly by cluster `i` (not by a child cluster).
    std::span<const std::uint32_t> DirectSurfaces(std::uint32_t i) const {
        const ClusterRecord& c = clusters_[i];
        return {surfaces_.data() + c.first_direct, c.direct_count};
    }
    // Every surface inside cluster `i`, nested ones included.
    std::span<const std::uint32_t> ContainedSurfaces(std::uint32_t i) const {
        const ClusterRecord& c = clusters_[i];
        return {surfaces_.data() + c.first_surface, c.surface_count};
    }
    // All surfaces in depth-first order.
    const std::vector<std::uint32_t>& surfaces() const { return surfaces_; }
    // The cluster holding surface `s` directly.
    std::uint32_t ClusterOf(std::uint32_t s) const { return owner_[s]; }
    int Depth() const;

  private:
    std::vector<ClusterRecord> clusters_;
    std::vector<std::uint32_t> child_clusters_;
    std::vector<std::uint32_t> surfaces_;
    std::vector<std::uint32_t> owner_;
};

}  // namespace wavelux
