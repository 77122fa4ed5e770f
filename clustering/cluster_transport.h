#pragma once
// ClusterTransport: octree volume clusters as NodeKind::Cluster nodes of a solve's hierarchy,
// and the light transfer of links with a cluster at either end (ALGORITHMS.md §4; Sillion
// 1995, Smits et al. 1994). It is the TransportExtension the core refiner and solver call for
// those links.
//
// Attach() builds the ClusterOctree over the input surfaces and adds one cluster node per
// octree cluster above the surface roots (children: child clusters and direct surfaces), then
// the initial linking is the root's self-link alone: it splits into every pair of children and
// each child cluster's self-link, so the O(k²) pairs of input surfaces are never enumerated.
//
// Transfer of a cluster link r ← s, from the area-weighted centres (c_r, c_s), d the unit
// direction from c_s to c_r, at distance ℓ, and visibility V:
//
//   source intensity toward d (per channel, W/sr per unit area of radiosity):
//     element      I = B_s A_s max(0, n_s·d) / π  + A_s max(0, n_s·d) L_dir,s(d)
//     oriented     I = Σ_j A_j B_j max(0, n_j·d) / π + I_dir(d)   over the cluster's surfaces j
//     isotropic    I = Σ_j A_j B_j / (4π) + I_dir(d)       (projected area ΣA/4)
//   where L_dir and I_dir are the directional (glossy) radiance and intensity other extensions
//   keep (RadiositySystem::OutgoingRadiance, DirectionalIntensity): with glossy radiance
//   attached these are Christensen's Ω-links.
//   irradiance delivered (gathered E, radiosity units, before reflection):
//     element      E_r += I V G max(0, −n_r·d)
//     oriented     each contained surface i: E_i += I V Σ_a (n_i·a)₊² H_a   (ambient cube)
//     isotropic    each contained surface i: E_i += I V G / 4
//   G and the ambient cube H_a (a = ±x, ±y, ±z) come from stratified point pairs of the two
//   ends at link creation (Coupling): a ratio estimator that makes each link's total equal
//   the ends' form-factor integral in expectation (far away G → 1/ℓ²), with the isotropic
//   model's 1/4 kept at isotropic ends.
//
// Cluster receivers pass their irradiance down to the contained input surfaces
// (ReceivedIrradiance walks each surface's ancestor clusters; DirectionalIrradiance gives the
// same by direction for glossy receivers, and light a link brings to an element receiver is
// also handed to RadiositySystem::ReceiveDirectional); after push-pull a cluster's
// radiosity is the area-weighted mean of its surfaces' (Pull). The approximations are one
// emission direction per link, one visible fraction for all its surfaces, and the smooth
// ambient-cube spread at receivers; the cluster oracle (ClusterOracle) keeps them small by
// refining until a link's transfer is negligible.
//
// Visibility: the fraction of unblocked segments between sampled points of the two ends whose
// surfaces face each other (exact Embree rays), or, with ClusterVisibility::Volume and for
// links longer than `exact_below_voxels` voxels, the mean transmittance exp(−∫κ) through the
// DensityGrid along the same segments.

#include <array>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "clustering/cluster_octree.h"
#include "geometry/vec.h"
#include "hierarchy/hierarchy.h"
#include "solver/transport_extension.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;
class Interrupter;
class DensityGrid;

enum class ClusterTransfer : std::uint8_t { Isotropic, Oriented };
enum class ClusterVisibility : std::uint8_t { Rays, Volume };
ClusterTransfer ParseClusterTransfer(std::string_view name);      // throws SettingsError
ClusterVisibility ParseClusterVisibility(std::string_view name);  // "rays" | "volume"
const char* ToString(ClusterTransfer transfer);
const char* ToString(ClusterVisibility visibility);

struct ClusterSettings {
    ClusterTransfer transfer = ClusterTransfer::Oriented;
    ClusterVisibility visibility = ClusterVisibility::Rays;
    ClusterOctreeSettings octree;
    double voxel_size = 0;  // density grid voxel; 0: scene bounding diagonal / 256
    // With volume visibility, links shorter than this many voxels still use exact rays.
    double exact_below_voxels = 8;
};

// Per cluster node: what the transfer and the oracle need.
struct ClusterNodeInfo {
    Bounds3 bounds;
    Vec3 centroid;  // area-weighted centroid of the contained surfaces
    double area = 0;
    float rho_max = 0;  // largest reflectance channel of any contained surface
    // How far the contents are from isotropic: max over directions d of |P(d)/(A/4) − 1|, P(d) =
    // Σ_j A_j max(0, n_j·d) the projected area toward d (0 for an isotropic cloud, 3 for a flat
    // cluster), the relative error bound of the isotropic transfer's ΣA/4.
    float anisotropy = 0;
    std::uint32_t first = 0, count = 0;  // contained surfaces: range of the depth-first order
    NodeId node = kNoNode;
};

class ClusterTransport final : public TransportExtension {
  public:
    // Builds the clusters over `system`'s surfaces, adds the cluster nodes to its hierarchy
    // and attaches itself (dropping any links). Returns the attached transport.
    static ClusterTransport& Attach(RadiositySystem& system, const ClusterSettings& settings,
                                    Interrupter* interrupter);
    ~ClusterTransport() override;

    const ClusterSettings& settings() const { return settings_; }
    const ClusterOctree& octree() const { return octree_; }
    std::size_t cluster_count() const { return info_.size(); }
    NodeId root() const { return root_; }
    const ClusterNodeInfo& info(NodeId cluster_node) const;
    // The density grid (built on first use for volume visibility or export).
    const DensityGrid& density(Interrupter* interrupter = nullptr) const;

    // Bounds and transfer centre of any node (element or cluster).
    Bounds3 NodeBounds(const RadiositySystem& system, NodeId n) const;
    Vec3 NodeCentre(const RadiositySystem& system, NodeId n) const;
    // Largest channel of the node's emitted-direction-independent power bound Σ A B (for an
    // element: A·B of its average radiosity).
    double PowerBound(const RadiositySystem& system, NodeId n) const;
    float ReflectanceBound(const RadiositySystem& system, NodeId n) const;
    // The relative error of this transport's transfer model at node `n`: the anisotropy of a
    // cluster with isotropic transfer, 0 otherwise (elements, oriented clusters).
    float ModelError(const RadiositySystem& system, NodeId n) const;
    // Input surfaces below a node (an element: its own surface), as depth-first positions.
    std::uint32_t SurfacesBelow(const RadiositySystem& system, NodeId n) const;

    // TransportExtension
    std::string_view name() const override { return "clustering"; }
    LinkKind link_kind() const override { return LinkKind::Cluster; }
    bool OwnsModuleNodes() const override { return true; }
    std::vector<std::pair<NodeId, NodeId>> InitialPairs(
        const RadiositySystem& system) const override;
    std::unique_ptr<Oracle> WrapOracle(std::unique_ptr<Oracle> element_oracle,
                                       ErrorNorm norm) const override;
    bool CanExchange(const RadiositySystem& system, NodeId receiver, NodeId source) const override;
    float EstimateVisibility(const RadiositySystem& system, const Visibility& visibility,
                             NodeId receiver, NodeId source, int ray_budget, std::uint64_t seed,
                             std::uint64_t* rays) const override;
    std::size_t RecordSize() const override { return 10; }
    void Coupling(const RadiositySystem& system, NodeId receiver, NodeId source, float visibility,
                  std::span<float> record) const override;
    void BeginGather(const RadiositySystem& system) override;
    void Gather(const RadiositySystem& system, std::size_t link_index,
                std::span<float> gathered) const override;
    void ReceivedIrradiance(const RadiositySystem& system, std::uint32_t surface,
                            std::span<float> down) const override;
    void DirectionalIrradiance(const RadiositySystem& system, std::uint32_t surface,
                               std::vector<IncomingIrradiance>& out) const override;
    bool LinkDirection(const RadiositySystem& system, std::size_t link_index,
                       Vec3* source_to_receiver) const override;
    bool LinkIrradiance(const RadiositySystem& system, std::size_t link_index,
                        IncomingIrradiance* out) const override;
    double LinkCoupling(const RadiositySystem& system, std::size_t link_index) const override;
    // The exact adjoint of the transfer above (class Adjoint in the .cpp): importance a link
    // takes back to a source cluster reaches surface j in the share (n_j·d)₊ A_j / P(d) with
    // which j's radiosity makes the cluster's intensity toward d (A_j / A isotropic), and a
    // cluster receiver passes back its surfaces' reflected importance weighted by the link's
    // ambient cube, the share of its light each gets (the area mean isotropic).
    std::unique_ptr<ModuleAdjoint> MakeAdjoint(const RadiositySystem& system) const override;
    // A record whose form factor (FormFactor) exceeds ½: its samples met the near field.
    bool CouplingUnreliable(const RadiositySystem& system, NodeId receiver, NodeId source,
                            std::span<const float> record) const override;
    // The form factor of record `record` of link receiver ← source: the irradiance its receiver
    // gets for a uniform unit radiosity at the source, averaged over the receiver's area.
    double FormFactor(const RadiositySystem& system, NodeId receiver, NodeId source,
                      std::span<const float> record) const;
    double Pull(RadiositySystem& system) override;
    std::size_t MemoryBytes() const override;

  private:
    class Adjoint;
    ClusterTransport(const RadiositySystem& system, const ClusterSettings& settings,
                     ClusterOctree octree);
    // Intensity (W/sr per channel) a node sends toward unit direction d.
    Rgb Intensity(const RadiositySystem& system, NodeId source, const Vec3f& d) const;
    // Calls fn(direction from the receiver toward the source, irradiance) for every link into
    // an ancestor cluster of `surface`, with that surface's share of the link's light.
    template <typename Fn>
    void ForEachReceived(const RadiositySystem& system, std::uint32_t surface, Fn&& fn) const;
    // A point on a cluster's surfaces: position, normal and the area of its surface.
    struct ClusterSample {
        Vec3f point, normal;
        float area = 0;
    };
    // Sample points kept per cluster: SamplePoint picks one of them by u3, so links reuse
    // them instead of drawing fresh ones (the hot loop of cluster linking).
    static constexpr std::size_t kClusterSamples = 64;
    // Points on one end of a link, set up once per link: an element's shape with its quad
    // split, or a cluster's fixed sample points.
    struct EndSampler {
        const ElementShape* shape = nullptr;  // an element end
        float split = 1;
        double area = 0;
        const ClusterSample* samples = nullptr;  // a cluster end: kClusterSamples of them
    };
    EndSampler Sampler(const RadiositySystem& system, NodeId n) const;
    // A point on the end's surfaces (area-uniform) and its normal: an element's drawn from
    // (u1, u2); a cluster's the one of its fixed points that u3 selects. `area` is the area
    // the point stands for (the element's, or the cluster sample's).
    static void SamplePoint(const EndSampler& end, double u1, double u2, double u3, Vec3& p,
                            Vec3& normal, double* area = nullptr);
    // Draws an area-uniform point of cluster `c` (u3 picks the surface, (u1, u2) the point).
    void DrawClusterPoint(const ClusterNodeInfo& c, double u1, double u2, double u3,
                          ClusterSample& out) const;

    const Scene* scene_;
    ClusterSettings settings_;
    ClusterOctree octree_;
    NodeId first_cluster_ = 0, root_ = kNoNode;
    std::vector<ClusterNodeInfo> info_;    // per cluster node, indexed node − first_cluster_
    std::vector<std::uint32_t> order_;     // depth-first position → surface
    std::vector<std::uint32_t> position_;  // surface → depth-first position
    std::vector<Vec3f> normal_;            // per position
    std::vector<float> area_;              // per position
    std::vector<double> area_prefix_;      // per position + 1
    std::vector<float> split_;             // per position: quad triangle split (SampleShape)
    std::vector<ElementShape> shape_;      // per position: the surface, contiguous per cluster
    std::vector<Rgb> power_;               // A·B per position, refreshed by Pull
    std::vector<ClusterSample> samples_;   // kClusterSamples per cluster, in info_ order
    // Per cluster, Σ_i A_i (n_i·a)₊² over its surfaces for the six axes a = ±x, ±y, ±z: the
    // receiver's ambient cube summed over its area (LinkCoupling).
    std::vector<std::array<float, 6>> cube_area_;
    // Per link into a cluster (the store's range from received_first_): its flux I·G per
    // channel, filled by Gather; received_links_ is the link count it was sized for.
    mutable std::vector<float> received_;
    std::size_t received_first_ = 0, received_links_ = 0;
    mutable std::unique_ptr<DensityGrid> grid_;
};

}  // namespace wavelux
