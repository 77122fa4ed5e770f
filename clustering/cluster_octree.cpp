#include "clustering/cluster_octree.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "scene/scene.h"
#include "util/interrupter.h"

namespace wavelux {
namespace {

struct SurfaceInfo {
    Bounds3 bounds;
    Vec3 centroid;
    double size = 0;  // bounding-box diagonal
};

class Builder {
  public:
    Builder(const Scene& scene, const ClusterOctreeSettings& settings,
            std::vector<ClusterRecord>& clusters, std::vector<std::uint32_t>& child_clusters,
            std::vector<std::uint32_t>& surfaces, Interrupter* interrupter)
        : scene_(scene),
          settings_(settings),
          clusters_(clusters),
          child_clusters_(child_clusters),
          surfaces_(surfaces),
          progress_(interrupter, "Cluster octree", scene.surfaces.size()) {
        info_.resize(scene.surfaces.size());
        for (std::size_t i = 0; i < scene.surfaces.size(); ++i) {
            const Polygon& p = scene.surfaces[i].shape;
            info_[i].bounds = p.Bounds();
            info_[i].centroid = p.Centroid();
            info_[i].size = Length(info_[i].bounds.Diagonal());
        }
    }

    std::uint32_t Node(Vec3 center, double half, std::vector<std::uint32_t> items, int depth,
                       std::uint32_t parent) {
        const std::uint32_t index = std::uint32_t(clusters_.size());
        clusters_.emplace_back();
        clusters_[index].parent = parent;
        clusters_[index].depth = std::uint8_t(std::min(depth, 255));

        std::vector<std::uint32_t> direct;
        std::array<std::vector<std::uint32_t>, 8> groups;
        std::vector<int> open;  // octants that become child clusters
        std::array<Vec3, 8> centers{};
        for (;;) {
            direct.clear();
            open.clear();
            for (auto& g : groups) g.clear();
            if (int(items.size()) <= settings_.leaf_size || depth >= settings_.max_depth) {
                direct = items;
                break;
            }
            // A surface fits an octant when its size is at most the octant's edge (= half).
            for (std::uint32_t s : items) {
                const SurfaceInfo& si = info_[s];
                if (si.size > half) {
                    direct.push_back(s);
                    continue;
                }
                const int o = (si.centroid.x >= center.x ? 1 : 0) |
                              (si.centroid.y >= center.y ? 2 : 0) |
                              (si.centroid.z >= center.z ? 4 : 0);
                groups[std::size_t(o)].push_back(s);
            }
            for (int o = 0; o < 8; ++o) {
                centers[std::size_t(o)] =
                    center + Vec3{(o & 1 ? 0.5 : -0.5) * half, (o & 2 ? 0.5 : -0.5) * half,
                                  (o & 4 ? 0.5 : -0.5) * half};
                auto& g = groups[std::size_t(o)];
                if (int(g.size()) > settings_.leaf_size)
                    open.push_back(o);
                else
                    direct.insert(direct.end(), g.begin(), g.end());
            }
            // Everything in one octant: shrink the cube instead of making a one-child cluster.
            if (direct.empty() && open.size() == 1 && depth < settings_.max_depth) {
                const int o = open.front();
                center = centers[std::size_t(o)];
                half *= 0.5;
                items.swap(groups[std::size_t(o)]);
                ++depth;
                continue;
            }
            break;
        }
        items.clear();
        items.shrink_to_fit();

        clusters_[index].first_direct = clusters_[index].first_surface =
            std::uint32_t(surfaces_.size());
        clusters_[index].direct_count = std::uint32_t(direct.size());
        surfaces_.insert(surfaces_.end(), direct.begin(), direct.end());
        progress_.Advance(direct.size());
        progress_.ThrowIfCancelled();

        const std::uint32_t first_child = std::uint32_t(child_clusters_.size());
        clusters_[index].first_child = first_child;
        clusters_[index].child_count = std::uint32_t(open.size());
        child_clusters_.resize(child_clusters_.size() + open.size());
        for (std::size_t i = 0; i < open.size(); ++i) {
            const int o = open[i];
            const std::uint32_t child = Node(centers[std::size_t(o)], 0.5 * half,
                                             std::move(groups[std::size_t(o)]), depth + 1, index);
            child_clusters_[first_child + i] = child;
        }
        ClusterRecord& rec = clusters_[index];
        rec.surface_count = std::uint32_t(surfaces_.size()) - rec.first_surface;

        // Aggregates over direct surfaces and child clusters.
        Vec3 normal_sum{};
        for (std::uint32_t s : direct) {
            const Surface& surf = scene_.surfaces[s];
            rec.bounds.Extend(info_[s].bounds);
            rec.area += surf.area;
            normal_sum += surf.normal * surf.area;
        }
        for (std::size_t i = 0; i < open.size(); ++i) {
            const ClusterRecord& c = clusters_[child_clusters_[first_child + i]];
            rec.bounds.Extend(c.bounds);
            rec.area += c.area;
            normal_sum += c.mean_normal * c.area;
        }
        rec.mean_normal = rec.area > 0 ? normal_sum / rec.area : Vec3{};
        const Vec3 d = rec.bounds.Diagonal();
        const double floor = 1e-3 * std::max(Length(d), 1e-12);
        rec.volume = std::max(d.x, floor) * std::max(d.y, floor) * std::max(d.z, floor);
        rec.kappa = rec.area / (4.0 * rec.volume);
        return index;
    }

  private:
    const Scene& scene_;
    const ClusterOctreeSettings& settings_;
    std::vector<ClusterRecord>& clusters_;
    std::vector<std::uint32_t>& child_clusters_;
    std::vector<std::uint32_t>& surfaces_;
    std::vector<SurfaceInfo> info_;
    ProgressTask progress_;
};

}  // namespace

ClusterOctree ClusterOctree::Build(const Scene& scene, const ClusterOctreeSettings& settings,
                                   Interrupter* interrupter) {
    ClusterOctree tree;
    const std::size_t k = scene.surfaces.size();
    tree.surfaces_.reserve(k);
    Builder builder(scene, settings, tree.clusters_, tree.child_clusters_, tree.surfaces_,
                    interrupter);
    const Bounds3 b = scene.Bounds();
    const Vec3 d = b.Diagonal();
    const double half = 0.5 * std::max({d.x, d.y, d.z, 1e-12}) * (1 + 1e-9);
    std::vector<std::uint32_t> all(k);
    for (std::size_t i = 0; i < k; ++i) all[i] = std::uint32_t(i);
    builder.Node(b.Center(), half, std::move(all), 0, 0);
    tree.owner_.assign(k, 0);
    for (std::uint32_t c = 0; c < tree.clusters_.size(); ++c)
        for (std::uint32_t s : tree.DirectSurfaces(c)) tree.owner_[s] = c;
    return tree;
}

int ClusterOctree::Depth() const {
    int depth = 0;
    for (const ClusterRecord& c : clusters_) depth = std::max(depth, int(c.depth));
    return depth;
}

}  // namespace wavelux
