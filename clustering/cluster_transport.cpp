#include "clustering/cluster_transport.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/parallel_for.h>

#include "clustering/cluster_oracle.h"
#include "clustering/density_grid.h"
#include "scene/scene.h"
#include "solver/system.h"
#include "util/check.h"
#include "util/error.h"
#include "util/interrupter.h"
#include "util/log.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

constexpr std::size_t kMaxChildren = 0xFFFF;  // Node::child_count
constexpr std::size_t kBundle = 4096;         // direct surfaces per bundle when too many
constexpr double kInvPi = 1.0 / std::numbers::pi;
constexpr int kCouplingPairs = 128;
constexpr std::size_t kRecordSize =
    10;  // d (3), G (1), ambient cube (6)  // point pairs behind a cluster link's distance term

double Sq(double v) {
    return v * v;
}

// Area-uniform point on a triangle or a quad (split along v0–v2, the first triangle chosen
// with probability `split`, its share of the area): the hot loop of cluster sampling.
Vec3 SampleShape(const Vec3f* v, int count, float split, double u1, double u2) {
    int b = 1;
    if (count == 4) {
        if (u1 < split) {
            u1 = split > 0 ? u1 / split : 0;
        } else {
            u1 = split < 1 ? (u1 - split) / (1 - split) : 0;
            b = 2;
        }
    }
    const double su = std::sqrt(std::min(u1, 1.0));
    const Vec3 a(v[0]), p(v[b]), q(v[b + 1]);
    return a * (1 - su) + p * (su * (1 - u2)) + q * (su * u2);
}

float QuadSplit(const Vec3f* v, int count) {
    if (count != 4) return 1;
    const double a1 = Length(Cross(Vec3(v[1]) - Vec3(v[0]), Vec3(v[2]) - Vec3(v[0])));
    const double a2 = Length(Cross(Vec3(v[2]) - Vec3(v[0]), Vec3(v[3]) - Vec3(v[0])));
    return a1 + a2 > 0 ? float(a1 / (a1 + a2)) : 0.5f;
}

Bounds3 ShapeBounds(const ElementShape& s) {
    Bounds3 b;
    for (int i = 0; i < s.count; ++i) b.Extend(Vec3(s.v[i]));
    return b;
}

// Σ_j weight_j (n_j · d)₊ over a cluster's surfaces: its oriented projected area toward d
// (weights: areas) or its radiant intensity × π (weights: A·B).
template <typename T>
T ProjectedSum(const Vec3f* normal, const T* weight, std::uint32_t count, const Vec3f& d) {
    T sum{};
    for (std::uint32_t j = 0; j < count; ++j) {
        const float c = Dot(normal[j], d);
        if (c > 0) sum += weight[j] * c;
    }
    return sum;
}

}  // namespace

ClusterTransfer ParseClusterTransfer(std::string_view name) {
    if (name == "oriented") return ClusterTransfer::Oriented;
    if (name == "isotropic") return ClusterTransfer::Isotropic;
    throw SettingsError("unknown cluster transfer '" + std::string(name) +
                        "' (available: isotropic, oriented)");
}

ClusterVisibility ParseClusterVisibility(std::string_view name) {
    if (name == "rays") return ClusterVisibility::Rays;
    if (name == "volume") return ClusterVisibility::Volume;
    throw SettingsError("unknown cluster visibility '" + std::string(name) +
                        "' (available: rays, volume)");
}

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
    system.AttachExtension(std::move(t));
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
    const double directional = std::numbers::pi * double(system.MaxOutgoingRadiance(n));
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

std::unique_ptr<Oracle> ClusterTransport::WrapOracle(std::unique_ptr<Oracle> element_oracle,
                                                     ErrorNorm norm) const {
    return std::make_unique<ClusterOracle>(*this, std::move(element_oracle), norm);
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

ClusterTransport::EndSampler ClusterTransport::Sampler(const RadiositySystem& system,
                                                       NodeId n) const {
    const Hierarchy& h = system.hierarchy();
    EndSampler end;
    if (h.IsElement(n)) {
        end.shape = &h.shape(n);
        end.split = QuadSplit(end.shape->v, end.shape->count);
        end.area = h.node(n).area;
    } else {
        end.samples = &samples_[std::size_t(n - first_cluster_) * kClusterSamples];
    }
    return end;
}

void ClusterTransport::SamplePoint(const EndSampler& end, double u1, double u2, double u3, Vec3& p,
                                   Vec3& normal, double* area) {
    if (end.shape) {
        p = SampleShape(end.shape->v, end.shape->count, end.split, u1, u2);
        normal = Vec3(end.shape->normal);
        if (area) *area = end.area;
        return;
    }
    const ClusterSample& cs =
        end.samples[std::min<std::size_t>(kClusterSamples - 1, std::size_t(u3 * kClusterSamples))];
    p = Vec3(cs.point);
    normal = Vec3(cs.normal);
    if (area) *area = cs.area;
}

void ClusterTransport::DrawClusterPoint(const ClusterNodeInfo& c, double u1, double u2, double u3,
                                        ClusterSample& out) const {
    const double lo = area_prefix_[c.first], hi = area_prefix_[c.first + c.count];
    const double target = lo + u3 * (hi - lo);
    const auto begin = area_prefix_.begin() + std::ptrdiff_t(c.first) + 1;
    const auto end = area_prefix_.begin() + std::ptrdiff_t(c.first + c.count) + 1;
    std::size_t j = std::size_t(std::upper_bound(begin, end, target) - area_prefix_.begin()) - 1;
    j = std::min<std::size_t>(std::max<std::size_t>(j, c.first), c.first + c.count - 1);
    const ElementShape& e = shape_[j];
    out.point = Vec3f(SampleShape(e.v, e.count, split_[j], u1, u2));
    out.normal = normal_[j];
    out.area = area_[j];
}

float ClusterTransport::EstimateVisibility(const RadiositySystem& system,
                                           const Visibility& visibility, NodeId receiver,
                                           NodeId source, int ray_budget, std::uint64_t seed,
                                           std::uint64_t* rays) const {
    if (ray_budget <= 0) return 1.0f;
    constexpr int kMax = 64;
    const int budget = std::min(ray_budget, kMax);
    Rng rng(seed);
    Segment segs[kMax];
    double weight[kMax];  // the pair's kernel cos_x cos_y / r̃²: visibility is kernel-weighted
    int n = 0;
    const EndSampler rs = Sampler(system, receiver), ss = Sampler(system, source);
    for (int attempt = 0; attempt < 4 * budget && n < budget; ++attempt) {
        Vec3 y, ny, x, nx;
        double a = 0;
        // Drawn last to first: the order the three draws always had here with GCC, now fixed
        // in the code rather than left to the compiler's argument evaluation.
        const double t3 = rng.Uniform(), t2 = rng.Uniform(), t1 = rng.Uniform();
        SamplePoint(rs, t1, t2, t3, y, ny);
        const double s3 = rng.Uniform(), s2 = rng.Uniform(), s1 = rng.Uniform();
        SamplePoint(ss, s1, s2, s3, x, nx, &a);
        const Vec3 d = x - y;
        const double cy = Dot(ny, d), cx = -Dot(nx, d);
        if (cy <= 0 || cx <= 0) continue;  // the two points do not face
        const double r2 = LengthSquared(d);
        weight[n] = cx * cy / (r2 * std::max(r2, a / (std::numbers::pi * budget)));
        segs[n++] = {Vec3f(y), Vec3f(x)};
    }
    // No facing pair found: the cosine-weighted transfer is tiny; do not cut it off.
    if (n == 0) return 1.0f;
    const bool volume = settings_.visibility == ClusterVisibility::Volume && grid_ &&
                        Length(NodeCentre(system, receiver) - NodeCentre(system, source)) >
                            settings_.exact_below_voxels * grid_->voxel_size();
    if (volume) {
        // Transmittance between the ends, skipping one voxel at each end (the surfaces the
        // points lie on are deposited there).
        const double skip = grid_->voxel_size();
        double sum = 0, wsum = 0;
        for (int i = 0; i < n; ++i) {
            const Vec3 a(segs[i].a), b(segs[i].b);
            const double len = Length(b - a);
            double t = 1;
            if (len > 2 * skip) {
                const Vec3 dir = (b - a) / len;
                t = grid_->Transmittance(a + dir * skip, b - dir * skip);
            }
            sum += weight[i] * t;
            wsum += weight[i];
        }
        return wsum > 0 ? float(sum / wsum) : 1.0f;
    }
    std::uint8_t visible[kMax];
    visibility.VisibleBatch({segs, std::size_t(n)}, {visible, std::size_t(n)});
    *rays += std::uint64_t(n);
    double sum = 0, wsum = 0;
    for (int i = 0; i < n; ++i) {
        sum += weight[i] * visible[i];
        wsum += weight[i];
    }
    return wsum > 0 ? float(sum / wsum) : 1.0f;
}

void ClusterTransport::Coupling(const RadiositySystem& system, NodeId receiver, NodeId source,
                                float visibility, std::span<float> record) const {
    const Vec3 d = NodeCentre(system, receiver) - NodeCentre(system, source);
    const double l2 = std::max(LengthSquared(d), 1e-30);
    const Vec3 u = d / std::sqrt(l2);
    std::fill(record.begin(), record.end(), 0.0f);
    record[0] = float(u.x);
    record[1] = float(u.y);
    record[2] = float(u.z);
    // The geometric term G. Gather evaluates the transfer with the cosines of the centre
    // direction d (per surface f = max(0, ±n·d), or 1/4 for an isotropic cluster); G makes its
    // total over the two ends right: over area-uniform point pairs (x on the source, y on the
    // receiver),
    //   G = mean[g_x g_y / r̃²] / mean[f_x f_y],   r̃² = max(r², a/(πN)),
    // with g the pair's own cosine (1/4 again at an isotropic end, which keeps the volume
    // model; for two isotropic ends G is the mean of 1/r̃²),
    // so Σ_ij A_i A_j f_i f_j G equals the ends' unoccluded form-factor integral in
    // expectation (a ratio estimator). a is the sampled source surface's area and N the
    // number of pairs: the floor is the distance at which a disc of one sample's share of
    // that area would fill the hemisphere, so one near pair cannot dominate the estimate.
    const Hierarchy& h = system.hierarchy();
    const bool iso = settings_.transfer == ClusterTransfer::Isotropic;
    const bool iso_r = iso && !h.IsElement(receiver), iso_s = iso && !h.IsElement(source);
    // Stratified pairs: each end's surface choice and in-surface position are jittered
    // strata, the source's in a random permutation of the receiver's.
    Rng rng(HashSeed(0x636c7573ULL, receiver, source));
    constexpr int kGridU = 16, kGridV = kCouplingPairs / kGridU;
    int perm[kCouplingPairs];
    for (int k = 0; k < kCouplingPairs; ++k) perm[k] = k;
    for (int k = kCouplingPairs - 1; k > 0; --k)
        std::swap(perm[k], perm[int(rng.Next() % std::uint32_t(k + 1))]);
    auto stratum = [&](int k, double& u1, double& u2, double& u3) {
        u1 = (k % kGridU + rng.Uniform()) / kGridU;
        u2 = (k / kGridU + rng.Uniform()) / kGridV;
        u3 = (((k * 7) % kCouplingPairs) + rng.Uniform()) / kCouplingPairs;
    };
    // An oriented cluster receiver spreads a link's light over its surfaces by their normals
    // through an ambient cube: H_a for the six axis normals a = ±x, ±y, ±z, the irradiance a
    // surface facing a at the sampled receiver points would get (so a floor under facades at
    // the horizon still sees them, which the single centre direction would not), rescaled so
    // the cube evaluated at the sampled surfaces' own normals reproduces their actual total.
    const bool cube = !h.IsElement(receiver) && !iso_r;
    double num = 0, den = 0, fx_sum = 0;
    double cube_sum[6] = {0, 0, 0, 0, 0, 0}, normal_sq[6] = {0, 0, 0, 0, 0, 0};
    const EndSampler rs = Sampler(system, receiver), ss = Sampler(system, source);
    for (int k = 0; k < kCouplingPairs; ++k) {
        Vec3 y, ny, x, nx;
        double a = 0, u1, u2, u3;
        stratum(k, u1, u2, u3);
        SamplePoint(rs, u1, u2, u3, y, ny);
        stratum(perm[k], u1, u2, u3);
        SamplePoint(ss, u1, u2, u3, x, nx, &a);
        const Vec3 xy = x - y;
        const double r2 = LengthSquared(xy);
        const double fx = iso_s ? 0.25 : std::max(0.0, Dot(nx, u));
        fx_sum += fx;
        for (int axis = 0; axis < 3; ++axis) {
            normal_sq[2 * axis] += Sq(std::max(0.0, ny[axis]));
            normal_sq[2 * axis + 1] += Sq(std::max(0.0, -ny[axis]));
        }
        if (r2 > 0) {
            // An isotropic end keeps the volume model's 1/4 (projected area ΣA/4).
            const double r = std::sqrt(r2);
            const double cy = iso_r ? 0.25 : std::max(0.0, Dot(ny, xy) / r);
            const double cx = iso_s ? 0.25 : std::max(0.0, -Dot(nx, xy) / r);
            const double kernel = cx / std::max(r2, a / (std::numbers::pi * kCouplingPairs));
            num += cy * kernel;
            for (int axis = 0; axis < 3; ++axis) {
                cube_sum[2 * axis] += std::max(0.0, xy[axis] / r) * kernel;
                cube_sum[2 * axis + 1] += std::max(0.0, -xy[axis] / r) * kernel;
            }
        }
        const double fy = iso_r ? 0.25 : std::max(0.0, -Dot(ny, u));
        den += fx * fy;
    }
    if (!cube) {
        record[3] = den > 0 ? float(double(visibility) * num / den) : 0.0f;
        return;
    }
    // Receiver term per unit source intensity I(d) = Σ P f_x / π: H_a = mean[(a·ω)₊ g_x/r̃²] /
    // mean[f_x]; the scale makes Σ_a mean[(n_y·a)₊²] H_a equal mean[g_y g_x/r̃²] / mean[f_x].
    record[3] = 1.0f;
    double predicted = 0;
    for (int a = 0; a < 6; ++a) predicted += normal_sq[a] * cube_sum[a];
    const double scale = predicted > 0 && fx_sum > 0
                             ? double(visibility) * num / predicted * kCouplingPairs / fx_sum
                             : 0.0;
    if (scale > 0)
        for (int a = 0; a < 6; ++a) record[std::size_t(4 + a)] = float(cube_sum[a] * scale);
}

Rgb ClusterTransport::Intensity(const RadiositySystem& system, NodeId source,
                                const Vec3f& d) const {
    const Hierarchy& h = system.hierarchy();
    const Solution& sol = system.solution();
    if (h.IsElement(source)) {
        const float c = std::max(0.0f, Dot(h.shape(source).normal, d));
        if (!(c > 0)) return {};
        const Rgb radiance =
            sol.Average(source) * float(kInvPi) + system.OutgoingRadiance(source, Vec3(d));
        return radiance * float(double(h.node(source).area) * c);
    }
    const Rgb directional = system.DirectionalIntensity(source, Vec3(d));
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

void ClusterTransport::Gather(const RadiositySystem& system, std::size_t link_index,
                              std::span<float> gathered) const {
    const Link& l = system.links().links()[link_index];
    const std::span<const float> rec = system.links().Block(l, kRecordSize);
    const Vec3f d{rec[0], rec[1], rec[2]};
    const Rgb flux = Intensity(system, l.source, d) * rec[3];
    const Hierarchy& h = system.hierarchy();
    if (h.IsElement(l.receiver)) {
        const float c = std::max(0.0f, -Dot(h.shape(l.receiver).normal, d));
        const int m = system.solution().basis_size;
        const Rgb irradiance = flux * c;
        for (int ch = 0; ch < 3; ++ch) gathered[std::size_t(ch * m)] += irradiance[ch];
        if (!irradiance.IsBlack()) system.ReceiveDirectional(l.receiver, -Vec3(d), irradiance);
        return;
    }
    WAVELUX_DCHECK(link_index >= received_first_);
    const std::size_t slot = 3 * (link_index - received_first_);
    if (slot + 2 < received_.size())
        for (int ch = 0; ch < 3; ++ch) received_[slot + std::size_t(ch)] = flux[ch];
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

double ClusterTransport::LinkCoupling(const RadiositySystem& system, std::size_t link_index) const {
    const Link& l = system.links().links()[link_index];
    return FormFactor(system, l.receiver, l.source, system.links().Block(l, kRecordSize));
}

bool ClusterTransport::CouplingUnreliable(const RadiositySystem& system, NodeId receiver,
                                          NodeId source, std::span<const float> record) const {
    // A form factor cannot exceed 1 (the receiver's whole hemisphere). A lumped transfer
    // that claims more than half of it comes from sample pairs a small fraction of the ends'
    // size apart, where one direction and 128 pairs do not resolve the kernel: neighbouring
    // facades a hand's width apart gave sampled form factors of 50 and more. Left in, a
    // receiver whose couplings sum above 1/ρ makes the iteration diverge, however little
    // light the oracle saw on the link (a first pass links dark sources its solve lights).
    // Refining such links costs 2% more links on a 300k-polygon city; its first pass then
    // converges in 20 iterations instead of diverging (65 with a threshold of 1).
    return FormFactor(system, receiver, source, record) > 0.5;
}

double ClusterTransport::FormFactor(const RadiositySystem& system, NodeId receiver, NodeId source,
                                    std::span<const float> rec) const {
    const Hierarchy& h = system.hierarchy();
    const Vec3f d{rec[0], rec[1], rec[2]};
    // Intensity toward d per unit radiosity of every surface of the source.
    double intensity = 0;
    if (h.IsElement(source)) {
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

bool ClusterTransport::LinkDirection(const RadiositySystem& system, std::size_t link_index,
                                     Vec3* source_to_receiver) const {
    const Link& l = system.links().links()[link_index];
    const std::span<const float> rec = system.links().Block(l, kRecordSize);
    *source_to_receiver = Vec3(rec[0], rec[1], rec[2]);
    return true;
}

bool ClusterTransport::LinkIrradiance(const RadiositySystem& system, std::size_t link_index,
                                      IncomingIrradiance* out) const {
    const Link& l = system.links().links()[link_index];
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

// The adjoint of the cluster transfer, exactly transposed. Forward, surface j of a source
// cluster C adds A_j B_j (n_j·d)₊ / π to C's intensity toward the link's direction d (oriented
// transfer; A_j B_j / (4π) isotropic), so of the importance a link takes back from its
// receiver, j's radiosity gets the share A_j (n_j·d)₊ / P_C(d) (A_j / A_C): an importance
// density (per unit area) of importance × (n_j·d)₊ / P_C(d). Each link's d and 1/P_C(d) are
// kept, grouped by source cluster, and a surface sums the shares of the links out of all its
// ancestor clusters: per sweep the same work as the forward gather's intensities. A cluster
// receiver gives surface i the irradiance flux · Σ_a (n_i·a)₊² H_a (the link's ambient cube;
// flux / 4 isotropic), so its importance per unit of the link's irradiance is
// Σ_a H_a Σ_i A_i (n_i·a)₊² r_i / Σ_a H_a Σ_i A_i (n_i·a)₊², r_i surface i's reflected
// importance: six sums per cluster, added up the cluster tree each sweep. This transposes the
// diffuse transfer; the glossy intensity a source cluster adds (I_dir, Ω-links) takes the
// same share, which the importance solve hands to the glossy surfaces' directions spread by
// ∫cosθ dω (importance.h), as it does with the directional reflection of a cluster's light.
class ClusterTransport::Adjoint final : public ModuleAdjoint {
  public:
    Adjoint(const RadiositySystem& system, const ClusterTransport& ct)
        : system_(system), ct_(ct), oriented_(ct.settings_.transfer == ClusterTransfer::Oriented) {
        const std::size_t clusters = ct.info_.size();
        even_.assign(clusters, 0.0);
        reflected_.assign(clusters, {});
        if (!oriented_) return;
        // Links out of each cluster, grouped by source (a counting sort; within a source in
        // link order, so by_link_ below is sorted by link index).
        const std::vector<Link>& links = system.links().links();
        out_first_.assign(clusters + 1, 0);
        for (const Link& l : links)
            if (IsClusterSource(l)) ++out_first_[Cluster(l.source) + 1];
        for (std::size_t c = 0; c < clusters; ++c) out_first_[c + 1] += out_first_[c];
        out_.resize(out_first_[clusters]);
        by_link_.reserve(out_.size());
        std::vector<std::uint32_t> fill(out_first_.begin(), out_first_.end() - 1);
        for (std::size_t i = 0; i < links.size(); ++i) {
            if (!IsClusterSource(links[i])) continue;
            const std::uint32_t e = fill[Cluster(links[i].source)]++;
            out_[e].link = std::uint32_t(i);
            by_link_.push_back(e);
        }
        tbb::parallel_for(std::size_t(0), out_.size(), [&](std::size_t e) {
            const Link& l = links[out_[e].link];
            const std::span<const float> rec = system.links().Block(l, kRecordSize);
            const Vec3f d(rec[0], rec[1], rec[2]);
            const ClusterNodeInfo& info = ct.info(l.source);
            const float projected =
                ProjectedSum(&ct.normal_[info.first], &ct.area_[info.first], info.count, d);
            out_[e].direction = d;
            out_[e].inv_projected = projected > 0 ? 1 / projected : 0.0f;
        });
    }

    void BeginSweep(std::span<const double> reflected) override {
        // Each cluster's sums over its surfaces, added up the cluster tree (children come
        // before their parents): Σ A (n·a)₊² r per axis a (oriented), Σ A r (isotropic).
        const Hierarchy& h = system_.hierarchy();
        for (std::size_t c = 0; c < ct_.info_.size(); ++c) {
            std::array<double, 6> sum{};
            for (NodeId child : h.Children(ct_.info_[c].node)) {
                if (!h.IsElement(child)) {
                    const std::array<double, 6>& below = reflected_[Cluster(child)];
                    for (int a = 0; a < 6; ++a) sum[std::size_t(a)] += below[std::size_t(a)];
                    continue;
                }
                const std::uint32_t j = ct_.position_[h.Surface(child)];
                const double r = reflected[h.Surface(child)] * ct_.area_[j];
                if (!oriented_) {
                    sum[0] += r;
                    continue;
                }
                for (int axis = 0; axis < 3; ++axis) {
                    const double v = ct_.normal_[j][axis];
                    sum[std::size_t(v > 0 ? 2 * axis : 2 * axis + 1)] += r * v * v;
                }
            }
            reflected_[c] = sum;
        }
    }

    double ReceiverImportance(std::size_t link_index) const override {
        const Link& l = system_.links().links()[link_index];
        const std::size_t c = Cluster(l.receiver);
        if (!oriented_) {
            const double area = ct_.info_[c].area;
            return area > 0 ? reflected_[c][0] / area : 0.0;
        }
        const std::span<const float> rec = system_.links().Block(l, kRecordSize);
        double num = 0, den = 0;
        for (int a = 0; a < 6; ++a) {
            const double h = rec[std::size_t(4 + a)];
            num += h * reflected_[c][std::size_t(a)];
            den += h * ct_.cube_area_[c][std::size_t(a)];
        }
        return den > 0 ? num / den : 0.0;
    }

    void GatherAtSource(std::size_t link_index, double importance) override {
        if (oriented_) {
            const auto it = std::lower_bound(
                by_link_.begin(), by_link_.end(), link_index,
                [&](std::uint32_t e, std::size_t link) { return out_[e].link < link; });
            WAVELUX_CHECK(it != by_link_.end() && out_[*it].link == link_index);
            out_[*it].importance += importance;
            return;
        }
        const std::size_t c = Cluster(system_.links().links()[link_index].source);
        const double area = ct_.info_[c].area;
        if (area > 0) even_[c] += importance / area;
    }

    void PushDown(std::span<double> down) override {
        const Hierarchy& h = system_.hierarchy();
        for (OutLink& o : out_) o.importance *= o.inv_projected;  // per unit projected area
        tbb::parallel_for(std::size_t(0), down.size(), [&](std::size_t s) {
            const Vec3f& n = ct_.normal_[ct_.position_[s]];
            double v = 0;
            for (NodeId p = h.node(NodeId(s)).parent; p != kNoNode; p = h.node(p).parent) {
                const std::size_t c = Cluster(p);
                v += even_[c];
                if (!oriented_) continue;
                for (std::uint32_t e = out_first_[c]; e < out_first_[c + 1]; ++e) {
                    const OutLink& o = out_[e];
                    if (o.importance != 0) v += o.importance * std::max(0.0f, Dot(n, o.direction));
                }
            }
            down[s] = v;
        });
        std::fill(even_.begin(), even_.end(), 0.0);
        for (OutLink& o : out_) o.importance = 0;
    }

  private:
    std::size_t Cluster(NodeId node) const {
        WAVELUX_DCHECK(node >= ct_.first_cluster_ && node - ct_.first_cluster_ < ct_.info_.size());
        return node - ct_.first_cluster_;
    }
    bool IsClusterSource(const Link& l) const {
        return l.receiver != l.source && !system_.hierarchy().IsElement(l.source);
    }
    struct OutLink {
        Vec3f direction;          // from the source cluster toward the receiver
        float inv_projected = 0;  // 1 / P_C(direction)
        double importance = 0;    // gathered this sweep (per unit projected area in PushDown)
        std::uint32_t link = 0;   // index into the link store (its offsets are 32-bit too)
    };

    const RadiositySystem& system_;
    const ClusterTransport& ct_;
    bool oriented_;
    std::vector<std::uint32_t> out_first_;  // per cluster + 1: its range of out_
    std::vector<OutLink> out_;              // links out of clusters, grouped by source
    std::vector<std::uint32_t> by_link_;    // out_ entries in increasing link index
    std::vector<double> even_;              // per cluster: importance per unit area (isotropic)
    // Per cluster: Σ A (n·a)₊² r over its surfaces for the six axes (oriented), or Σ A r in
    // the first entry (isotropic).
    std::vector<std::array<double, 6>> reflected_;
};

std::unique_ptr<ModuleAdjoint> ClusterTransport::MakeAdjoint(const RadiositySystem& system) const {
    return std::make_unique<Adjoint>(system, *this);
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
