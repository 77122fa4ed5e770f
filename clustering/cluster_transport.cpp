#include "clustering/cluster_transport.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "clustering/cluster_oracle.h"
#include "clustering/cluster_sampling.h"
#include "clustering/density_grid.h"
#include "scene/scene.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"
#include "util/check.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/log.h"
#include "util/math.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

constexpr std::size_t kMaxChildren = 0xFFFF;  // Node::child_count
constexpr std::size_t kBundle = 4096;         // direct surfaces per bundle when too many
constexpr std::size_t kRecordSize = kClusterRecordSize;

Bounds3 ShapeBounds(const ElementShape& s) {
    Bounds3 b;
    for (int i = 0; i < s.count; ++i) b.Extend(Vec3(s.v[i]));
    return b;
}

}  // namespace

const char* ToString(ClusterTransfer transfer) {
    return transfer == ClusterTransfer::Oriented ? "oriented" : "isotropic";
}

const char* ToString(ClusterVisibility visibility) {
    return visibility == ClusterVisibility::Rays ? "rays" : "volume";
}

ClusterTransport::ClusterTransport(const RadiositySystem& system, const ClusterSettings& settings,
                                   ClusterOctree octree)
    : scene_(&system.scene()), settings_(settings), octree_(std::move(octree)) {}

ClusterTransport::~ClusterTransport() = default;

ClusterTransport& ClusterTransport::Attach(RadiositySystem& system, const ClusterSettings& settings,
                                           Interrupter* interrupter) {
    const Scene& scene = system.scene();
    if (scene.flatland) throw SettingsError("clustering is not available for flatland scenes");
    if (!(settings.exact_below_voxels >= 0) || !(settings.voxel_size >= 0))
        throw SettingsError("cluster voxel settings must be non-negative");
    Hierarchy& h = system.hierarchy();
    if (h.size() != h.surface_count())
        throw SettingsError("clusters must be attached before any element is subdivided");
    ClusterOctree octree = ClusterOctree::Build(scene, settings.octree, interrupter);
    std::unique_ptr<ClusterTransport> t(new ClusterTransport(system, settings, std::move(octree)));
    ClusterTransport& ct = *t;

    // Depth-first surface order and per-position data.
    const std::size_t k = scene.surfaces.size();
    ct.order_ = ct.octree_.surfaces();
    WAVELUX_CHECK(ct.order_.size() == k);
    ct.position_.assign(k, 0);
    ct.normal_.resize(k);
    ct.area_.resize(k);
    ct.area_prefix_.assign(k + 1, 0.0);
    ct.split_.resize(k);
    ct.shape_.resize(k);
    ct.power_.assign(k, Rgb{});
    for (std::uint32_t j = 0; j < k; ++j) {
        const std::uint32_t s = ct.order_[j];
        ct.position_[s] = j;
        ct.normal_[j] = Vec3f(scene.surfaces[s].normal);
        ct.area_[j] = float(scene.surfaces[s].area);
        ct.area_prefix_[j + 1] = ct.area_prefix_[j] + scene.surfaces[s].area;
        ct.split_[j] = QuadSplit(h.shape(s).v, h.shape(s).count);
        ct.shape_[j] = h.shape(s);
    }

    // Cluster nodes in post-order (children before parents, so Pull can run in id order).
    ct.first_cluster_ = NodeId(h.size());
    auto add_range = [&](std::uint32_t first, std::uint32_t count, std::span<const NodeId> children,
                         int depth) {
        ClusterNodeInfo info;
        info.first = first;
        info.count = count;
        Vec3 weighted;
        for (std::uint32_t j = first; j < first + count; ++j) {
            const Surface& s = scene.surfaces[ct.order_[j]];
            info.bounds.Extend(s.shape.Bounds());
            info.area += s.area;
            weighted += s.shape.Centroid() * s.area;
            info.rho_max = std::max(info.rho_max, system.Reflectance(ct.order_[j]).Max());
        }
        info.centroid = info.area > 0 ? weighted / info.area : info.bounds.Center();
        Node n;
        n.kind = NodeKind::Cluster;
        n.payload = std::uint32_t(ct.info_.size());
        n.area = float(info.area);
        n.level = std::uint8_t(std::min(depth, 255));
        info.node = h.AddNode(n, ElementShape{}, children);
        ct.info_.push_back(info);
        return info.node;
    };
    auto add_cluster = [&](auto& self, std::uint32_t ci) -> NodeId {
        const ClusterRecord& rec = ct.octree_.cluster(ci);
        std::vector<NodeId> kids;
        for (std::uint32_t child : ct.octree_.ChildClusters(ci)) kids.push_back(self(self, child));
        const auto direct = ct.octree_.DirectSurfaces(ci);
        if (kids.size() + direct.size() <= kMaxChildren) {
            kids.insert(kids.end(), direct.begin(), direct.end());
        } else {
            // Too many direct surfaces for one node: group consecutive ones into bundles.
            for (std::size_t start = 0; start < direct.size(); start += kBundle) {
                const std::size_t n = std::min(kBundle, direct.size() - start);
                const std::vector<NodeId> members(direct.begin() + std::ptrdiff_t(start),
                                                  direct.begin() + std::ptrdiff_t(start + n));
                kids.push_back(add_range(rec.first_direct + std::uint32_t(start), std::uint32_t(n),
                                         members, rec.depth + 1));
            }
            if (kids.size() > kMaxChildren)
                throw SettingsError("too many surfaces in one cluster (" +
                                    std::to_string(direct.size()) + ")");
        }
        return add_range(rec.first_surface, rec.surface_count, kids, rec.depth);
    };
    ct.root_ = add_cluster(add_cluster, ClusterOctree::root());
    // Anisotropy of each cluster's contents, over the 26 directions of a 3 × 3 × 3 grid.
    tbb::parallel_for(std::size_t(0), ct.info_.size(), [&](std::size_t i) {
        ClusterNodeInfo& c = ct.info_[i];
        if (!(c.area > 0)) return;
        double worst = 0;
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    if (dx == 0 && dy == 0 && dz == 0) continue;
                    const Vec3f d = Vec3f(Normalize(Vec3(dx, dy, dz)));
                    const double projected =
                        ProjectedSum(&ct.normal_[c.first], &ct.area_[c.first], c.count, d);
                    worst = std::max(worst, std::abs(4 * projected / c.area - 1));
                }
        c.anisotropy = float(worst);
    });
    ct.cube_area_.assign(ct.info_.size(), std::array<float, 6>{});
    for (std::size_t i = 0; i < ct.info_.size(); ++i) {
        const ClusterNodeInfo& c = ct.info_[i];
        std::array<double, 6> sum{};
        for (std::uint32_t j = c.first; j < c.first + c.count; ++j)
            for (int axis = 0; axis < 3; ++axis) {
                const double v = ct.normal_[j][axis];
                sum[std::size_t(v > 0 ? 2 * axis : 2 * axis + 1)] += ct.area_[j] * v * v;
            }
        for (int a = 0; a < 6; ++a) ct.cube_area_[i][std::size_t(a)] = float(sum[std::size_t(a)]);
    }
    // Each cluster's fixed set of sample points: area-uniform, stratified over its surfaces.
    ct.samples_.resize(ct.info_.size() * kClusterSamples);
    tbb::parallel_for(std::size_t(0), ct.info_.size(), [&](std::size_t i) {
        Rng rng(HashSeed(0x73616d70ULL, NodeId(i), 0));
        for (std::size_t k = 0; k < kClusterSamples; ++k)
            ct.DrawClusterPoint(ct.info_[i], rng.Uniform(), rng.Uniform(),
                                (double(k) + rng.Uniform()) / kClusterSamples,
                                ct.samples_[i * kClusterSamples + k]);
    });
    if (settings.visibility == ClusterVisibility::Volume) ct.density(interrupter);
    Log::Info("clusters {} ({} transfer, {} visibility), octree depth {}", ct.info_.size(),
              ToString(settings.transfer), ToString(settings.visibility), ct.octree_.Depth());
    system.Attach(std::move(t));
    return ct;
}

const ClusterNodeInfo& ClusterTransport::info(NodeId cluster_node) const {
    return info_[cluster_node - first_cluster_];
}

const DensityGrid& ClusterTransport::density(Interrupter* interrupter) const {
    if (!grid_) {
        double voxel = settings_.voxel_size;
        if (!(voxel > 0)) {
            const Bounds3& b = info(root_).bounds;
            voxel = std::max(1e-6, Length(b.Diagonal()) / 256.0);
        }
        grid_ = std::make_unique<DensityGrid>(DensityGrid::Build(*scene_, voxel, interrupter));
    }
    return *grid_;
}

Bounds3 ClusterTransport::NodeBounds(const RadiositySystem& system, NodeId n) const {
    const Hierarchy& h = system.hierarchy();
    return h.IsElement(n) ? ShapeBounds(h.shape(n)) : info(n).bounds;
}

Vec3 ClusterTransport::NodeCentre(const RadiositySystem& system, NodeId n) const {
    const Hierarchy& h = system.hierarchy();
    return h.IsElement(n) ? h.shape(n).ToPolygon().Centroid() : info(n).centroid;
}

double ClusterTransport::PowerBound(const RadiositySystem& system, NodeId n) const {
    const Hierarchy& h = system.hierarchy();
    const Rgb b = system.solution().Average(n);
    // Directional radiance (glossy surfaces) can send more toward one direction than B/π.
    const DirectionalRadiance* d = system.directional();
    const double directional =
        d ? std::numbers::pi * double(d->MaxOutgoingRadiance(system, n)) : 0.0;
    return double(h.node(n).area) * (double(std::max(0.0f, b.Max())) + directional);
}

float ClusterTransport::ReflectanceBound(const RadiositySystem& system, NodeId n) const {
    const Hierarchy& h = system.hierarchy();
    return h.IsElement(n) ? system.Reflectance(h.Surface(n)).Max() : info(n).rho_max;
}

float ClusterTransport::ModelError(const RadiositySystem& system, NodeId n) const {
    if (settings_.transfer != ClusterTransfer::Isotropic || system.hierarchy().IsElement(n))
        return 0;
    return info(n).anisotropy;
}

std::uint32_t ClusterTransport::SurfacesBelow(const RadiositySystem& system, NodeId n) const {
    return system.hierarchy().IsElement(n) ? 1u : info(n).count;
}

std::vector<std::pair<NodeId, NodeId>> ClusterTransport::InitialPairs(
    const RadiositySystem&) const {
    return {{root_, root_}};
}

std::unique_ptr<Oracle> ClusterTransport::MakeOracle(const Oracle& element_oracle,
                                                     ErrorNorm norm) const {
    (void)element_oracle;  // element pairs are the element transports' to judge
    return std::make_unique<ClusterOracle>(*this, norm);
}

bool ClusterTransport::CanExchange(const RadiositySystem& system, NodeId receiver,
                                   NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    // Some corner of the other end's bounds must lie in front of an element end's plane.
    auto in_front = [&](NodeId element, NodeId other) {
        const ElementShape& e = h.shape(element);
        const Vec3 n(e.normal), o(e.v[0]);
        const Bounds3 b = NodeBounds(system, other);
        const double tol = 1e-6 * std::max(1e-30, Length(b.Diagonal()));
        for (int c = 0; c < 8; ++c) {
            const Vec3 p{(c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y,
                         (c & 4) ? b.hi.z : b.lo.z};
            if (Dot(p - o, n) > tol) return true;
        }
        return false;
    };
    if (h.IsElement(receiver) && !in_front(receiver, source)) return false;
    if (h.IsElement(source) && !in_front(source, receiver)) return false;
    return true;
}

Rgb ClusterTransport::Intensity(const RadiositySystem& system, NodeId source,
                                const Vec3f& d) const {
    const Hierarchy& h = system.hierarchy();
    const Solution& sol = system.solution();
    const DirectionalRadiance* dir = system.directional();
    if (h.IsElement(source)) {
        const float c = std::max(0.0f, Dot(h.shape(source).normal, d));
        if (!(c > 0)) return {};
        Rgb radiance = sol.Average(source) * float(kInvPi);
        if (dir) radiance += dir->OutgoingRadiance(system, source, Vec3(d));
        return radiance * float(double(h.node(source).area) * c);
    }
    const Rgb directional = dir ? dir->DirectionalIntensity(system, source, Vec3(d)) : Rgb{};
    if (settings_.transfer == ClusterTransfer::Isotropic)
        return sol.Average(source) * float(double(h.node(source).area) * 0.25 * kInvPi) +
               directional;
    const ClusterNodeInfo& c = info(source);
    return ProjectedSum(&normal_[c.first], &power_[c.first], c.count, d) * float(kInvPi) +
           directional;
}

void ClusterTransport::BeginGather(const RadiositySystem& system) {
    // Links are grouped by receiver in node order and the cluster nodes are one id range, so
    // the links into clusters are one contiguous range of the store.
    const LinkStore& links = system.links();
    const NodeId end = first_cluster_ + NodeId(info_.size());
    received_first_ = links.Offset(first_cluster_);
    received_.assign(3 * (links.Offset(end) - received_first_), 0.0f);
    received_links_ = links.size();
}

void ClusterTransport::Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                              std::span<float> gathered) const {
    const Hierarchy& h = system.hierarchy();
    const DirectionalRadiance* directional = system.directional();
    const int m = system.solution().basis_size;
    for (std::size_t index = first; index < first + count; ++index) {
        const Link& l = system.links().links()[index];
        const std::span<const float> rec = system.links().Block(l, kRecordSize);
        const Vec3f d{rec[0], rec[1], rec[2]};
        const Rgb flux = Intensity(system, l.source, d) * rec[3];
        if (h.IsElement(l.receiver)) {
            const float c = std::max(0.0f, -Dot(h.shape(l.receiver).normal, d));
            const Rgb irradiance = flux * c;
            for (int ch = 0; ch < 3; ++ch) gathered[std::size_t(ch * m)] += irradiance[ch];
            if (directional && !irradiance.IsBlack())
                directional->ReceiveDirectional(system, l.receiver, -Vec3(d), irradiance);
            continue;
        }
        WAVELUX_DCHECK(index >= received_first_);
        const std::size_t slot = 3 * (index - received_first_);
        if (slot + 2 < received_.size())
            for (int ch = 0; ch < 3; ++ch) received_[slot + std::size_t(ch)] = flux[ch];
    }
}

template <typename Fn>
void ClusterTransport::ForEachReceived(const RadiositySystem& system, std::uint32_t surface,
                                       Fn&& fn) const {
    const Hierarchy& h = system.hierarchy();
    const LinkStore& links = system.links();
    if (received_links_ != links.size()) return;  // not gathered since the last refine
    const Link* base = links.links().data();
    const Vec3f n = normal_[position_[surface]];
    const bool oriented = settings_.transfer == ClusterTransfer::Oriented;
    for (NodeId p = h.node(surface).parent; p != kNoNode; p = h.node(p).parent) {
        for (const Link& l : links.Into(p)) {
            const std::size_t i = std::size_t(&l - base);
            const std::span<const float> rec = links.Block(l, kRecordSize);
            float w = 0.25f;
            if (oriented) {
                // The link's ambient cube at this surface's normal.
                w = 0;
                for (int axis = 0; axis < 3; ++axis) {
                    const float c = n[axis];
                    w += c * c * rec[std::size_t(c > 0 ? 4 + 2 * axis : 5 + 2 * axis)];
                }
            }
            const std::size_t slot = 3 * (i - received_first_);
            const Rgb flux{received_[slot], received_[slot + 1], received_[slot + 2]};
            fn(-Vec3(rec[0], rec[1], rec[2]), flux * w);
        }
    }
}

void ClusterTransport::ReceivedIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                          std::span<float> down) const {
    std::fill(down.begin(), down.end(), 0.0f);
    double e[3] = {0, 0, 0};
    ForEachReceived(system, surface, [&](const Vec3&, const Rgb& irradiance) {
        for (int c = 0; c < 3; ++c) e[c] += double(irradiance[c]);
    });
    const int m = system.solution().basis_size;
    for (int c = 0; c < 3; ++c) down[std::size_t(c * m)] = float(e[c]);
}

void ClusterTransport::DirectionalIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                             std::vector<IncomingIrradiance>& out) const {
    ForEachReceived(system, surface, [&](const Vec3& toward_source, const Rgb& irradiance) {
        if (!irradiance.IsBlack()) out.push_back({toward_source, irradiance});
    });
}

double ClusterTransport::UnitCoupling(const RadiositySystem& system, std::size_t index) const {
    const Link& l = system.links().links()[index];
    return FormFactor(system, l.receiver, l.source, system.links().Block(l, kRecordSize));
}

bool ClusterTransport::Unreliable(const RadiositySystem& system, NodeId receiver, NodeId source,
                                  std::span<const float> record) const {
    // A form factor cannot exceed 1 (the receiver's whole hemisphere). A lumped transfer
    // that claims more than half of it comes from sample pairs a small fraction of the ends'
    // size apart, where one direction and 128 pairs do not resolve the kernel (facades a
    // hand's width apart). Left in, a receiver whose couplings sum above 1/ρ makes the
    // iteration diverge, however little light the oracle saw on the link (a first pass links
    // dark sources its solve lights).
    // The bound takes the source as facing the receiver: a source whose surfaces show no area
    // along the record's direction still sends its glossy light there, and a near-field record
    // (sample pairs almost touching) would multiply that light without limit.
    return FormFactor(system, receiver, source, record, true) > 0.5;
}

double ClusterTransport::FormFactor(const RadiositySystem& system, NodeId receiver, NodeId source,
                                    std::span<const float> rec, bool facing) const {
    const Hierarchy& h = system.hierarchy();
    const Vec3f d{rec[0], rec[1], rec[2]};
    // Intensity toward d per unit radiosity of every surface of the source.
    double intensity = 0;
    if (facing) {
        intensity = h.node(source).area;
    } else if (h.IsElement(source)) {
        intensity = h.node(source).area * std::max(0.0f, Dot(h.shape(source).normal, d));
    } else if (settings_.transfer == ClusterTransfer::Isotropic) {
        intensity = 0.25 * h.node(source).area;
    } else {
        const ClusterNodeInfo& c = info(source);
        intensity = ProjectedSum(&normal_[c.first], &area_[c.first], c.count, d);
    }
    const double flux = intensity * kInvPi * rec[3];
    if (h.IsElement(receiver)) return flux * std::max(0.0f, -Dot(h.shape(receiver).normal, d));
    const double area = h.node(receiver).area;
    if (!(area > 0)) return 0;
    if (settings_.transfer == ClusterTransfer::Isotropic) return flux * 0.25;
    // Oriented: each surface i gets flux · Σ_a (n_i·a)₊² H_a; averaged over the area.
    const std::array<float, 6>& cube = cube_area_[receiver - first_cluster_];
    double spread = 0;
    for (int a = 0; a < 6; ++a) spread += double(cube[std::size_t(a)]) * rec[std::size_t(4 + a)];
    return spread / area * intensity * kInvPi;
}

bool ClusterTransport::Irradiance(const RadiositySystem& system, std::size_t index,
                                  IncomingIrradiance* out) const {
    const Link& l = system.links().links()[index];
    const Hierarchy& h = system.hierarchy();
    if (!h.IsElement(l.receiver)) return false;
    const std::span<const float> rec = system.links().Block(l, kRecordSize);
    const Vec3f d{rec[0], rec[1], rec[2]};
    const float c = std::max(0.0f, -Dot(h.shape(l.receiver).normal, d));
    out->toward_source = -Vec3(d);
    out->irradiance = Intensity(system, l.source, d) * (rec[3] * c);
    return true;
}

double ClusterTransport::Pull(RadiositySystem& system) {
    Solution& sol = system.solution();
    const std::size_t k = order_.size();
    // Prefix sums of A·B over the depth-first order: each cluster is one range.
    std::vector<double> prefix(3 * (k + 1), 0.0);
    for (std::size_t j = 0; j < k; ++j) {
        power_[j] = sol.Average(order_[j]) * area_[j];
        for (int c = 0; c < 3; ++c) prefix[3 * (j + 1) + c] = prefix[3 * j + c] + power_[j][c];
    }
    for (const ClusterNodeInfo& c : info_) {
        for (int ch = 0; ch < 3; ++ch) {
            const double p = prefix[3 * (c.first + c.count) + std::size_t(ch)] -
                             prefix[3 * c.first + std::size_t(ch)];
            const std::span<float> b = sol.Bc(c.node, ch);
            std::fill(b.begin(), b.end(), 0.0f);
            b[0] = c.area > 0 ? float(p / c.area) : 0.0f;
        }
    }
    return 0;
}

std::size_t ClusterTransport::MemoryBytes() const {
    return info_.capacity() * sizeof(ClusterNodeInfo) +
           (order_.capacity() + position_.capacity()) * sizeof(std::uint32_t) +
           normal_.capacity() * sizeof(Vec3f) + area_.capacity() * sizeof(float) +
           area_prefix_.capacity() * sizeof(double) + split_.capacity() * sizeof(float) +
           shape_.capacity() * sizeof(ElementShape) + power_.capacity() * sizeof(Rgb) +
           samples_.capacity() * sizeof(ClusterSample) +
           cube_area_.capacity() * sizeof(std::array<float, 6>) +
           received_.capacity() * sizeof(float);
}

}  // namespace wavelux
