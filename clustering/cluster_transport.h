#pragma once
// ClusterTransport: octree volume clusters as NodeKind::Cluster nodes of a solve's hierarchy,
// and the light transfer of links with a cluster at either end (ALGORITHMS.md §4; Sillion
// 1995, Smits et al. 1994). It is a module with two roles (system/module.h): the node module
// that adds the clusters, and the link transport of LinkKind::Cluster. docs/architecture.md
// (Clustering) describes how it plugs into the refiner, the gather and the push-pull.
//
// Attach() adds one cluster node per ClusterOctree cluster above the surface roots; the initial
// linking is the root's self-link alone, so the O(k²) surface pairs are never enumerated.
//
// Transfer of a cluster link r ← s along the unit direction d from the area-weighted centre c_s
// to c_r, with visibility V; L_dir and I_dir are the DirectionalRadiance's (Ω-links):
//   source intensity toward d (per channel, W/sr per unit area of radiosity):
//     element      I = B_s A_s max(0, n_s·d) / π  + A_s max(0, n_s·d) L_dir,s(d)
//     oriented     I = Σ_j A_j B_j max(0, n_j·d) / π + I_dir(d)   over the cluster's surfaces j
//     isotropic    I = Σ_j A_j B_j / (4π) + I_dir(d)       (projected area ΣA/4)
//   irradiance delivered (gathered E, radiosity units, before reflection):
//     element      E_r += I V G max(0, −n_r·d)
//     oriented     each contained surface i: E_i += I V Σ_a (n_i·a)₊² H_a   (ambient cube)
//     isotropic    each contained surface i: E_i += I V G / 4
//   G and the ambient cube H_a (a = ±x, ±y, ±z) come from stratified point pairs of the two
//   ends (Coupling), so each link's total is the ends' form-factor integral in expectation.
// Cluster receivers pass their irradiance down to the contained surfaces (ReceivedIrradiance,
// DirectionalIrradiance); a cluster's radiosity is its surfaces' area mean (Pull). V is the
// unblocked fraction of segments between sampled points of the ends (exact rays) or, with
// ClusterVisibility::Volume beyond exact_below_voxels, the DensityGrid's transmittance. The
// cluster oracle bounds what one direction and one visible fraction per link misplace.

#include <array>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "clustering/cluster_octree.h"
#include "clustering/cluster_settings.h"
#include "geometry/vec.h"
#include "hierarchy/hierarchy.h"
#include "system/link_transport.h"
#include "system/module.h"
#include "system/node_module.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;
class Interrupter;
class DensityGrid;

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

class ClusterTransport final : public Module, public NodeModule, public LinkTransport {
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
    // The form factor of record `record` of link receiver ← source: the irradiance its receiver
    // gets for a uniform unit radiosity at the source, averaged over the receiver's area. With
    // `facing`, as if the source's whole area faced along the record's direction: a bound on
    // what any directional light the source sends that way (glossy bins reach directions its
    // surfaces' projected area does not) can couple.
    double FormFactor(const RadiositySystem& system, NodeId receiver, NodeId source,
                      std::span<const float> record, bool facing = false) const;

    // Module
    std::string_view name() const override { return "clustering"; }
    const LinkTransport* link_transport() const override { return this; }
    const NodeModule* node_module() const override { return this; }
    void BeginGather(const RadiositySystem& system) override;
    // Cluster radiosity = the area-weighted mean of its surfaces'.
    double Pull(RadiositySystem& system) override;
    // The exact adjoint of the transfer (cluster_adjoint.cpp): importance a link takes back
    // to a source cluster reaches surface j in the share (n_j·d)₊ A_j / P(d) with which j's
    // radiosity makes the cluster's intensity toward d (A_j / A isotropic), and a cluster
    // receiver passes back its surfaces' reflected importance weighted by the link's ambient
    // cube, the share of its light each gets (the area mean isotropic).
    std::unique_ptr<ModuleAdjoint> MakeAdjoint(const RadiositySystem& system,
                                               ImportanceField& field) const override;
    std::size_t MemoryBytes() const override;

    // NodeModule
    LinkKind link_kind() const override { return LinkKind::Cluster; }
    std::vector<std::pair<NodeId, NodeId>> InitialPairs(
        const RadiositySystem& system) const override;
    void ReceivedIrradiance(const RadiositySystem& system, std::uint32_t surface,
                            std::span<float> down) const override;
    void DirectionalIrradiance(const RadiositySystem& system, std::uint32_t surface,
                               std::vector<IncomingIrradiance>& out) const override;

    // LinkTransport
    LinkKind kind() const override { return LinkKind::Cluster; }
    std::unique_ptr<Oracle> MakeOracle(const Oracle& element_oracle, ErrorNorm norm) const override;
    std::size_t RecordSize() const override { return 10; }
    bool CanExchange(const RadiositySystem& system, NodeId receiver, NodeId source) const override;
    float EstimateVisibility(const RadiositySystem& system, const Visibility& visibility,
                             NodeId receiver, NodeId source, int rays, std::uint64_t seed,
                             LinkSampling& sampling) const override;
    void Couple(const RadiositySystem& system, NodeId receiver, NodeId source, float visibility,
                const LinkSampling& sampling, std::span<float> record) const override;
    // A record whose form factor with the source facing it (FormFactor) exceeds ½: its samples
    // met the near field.
    bool Unreliable(const RadiositySystem& system, NodeId receiver, NodeId source,
                    std::span<const float> record) const override;
    // Occluded cluster links are kept with a zero record and re-tested with 4× the rays on the
    // next pass: a first pass sees dark sources, and re-refinement can open them once bright.
    bool KeepsOccluded(const RadiositySystem&, NodeId, NodeId) const override { return true; }
    bool RetestsOccluded() const override { return true; }
    void Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                std::span<float> gathered) const override;
    double UnitCoupling(const RadiositySystem& system, std::size_t index) const override;
    bool Irradiance(const RadiositySystem& system, std::size_t index,
                    IncomingIrradiance* out) const override;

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
