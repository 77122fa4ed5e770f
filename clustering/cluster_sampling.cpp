#include "clustering/cluster_sampling.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "clustering/cluster_transport.h"
#include "clustering/density_grid.h"
#include "system/radiosity_system.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {
namespace {

constexpr int kCouplingPairs = 128;  // point pairs behind a cluster link's distance term

double Sq(double v) {
    return v * v;
}

}  // namespace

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
                                           LinkSampling& sampling) const {
    sampling.rays = 0;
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
        // Drawn last to first into named values, so the sequence of draws does not depend on
        // the order in which the compiler evaluates SamplePoint's arguments.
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
    sampling.rays = std::uint64_t(n);
    double sum = 0, wsum = 0;
    for (int i = 0; i < n; ++i) {
        sum += weight[i] * visible[i];
        wsum += weight[i];
    }
    return wsum > 0 ? float(sum / wsum) : 1.0f;
}

void ClusterTransport::Couple(const RadiositySystem& system, NodeId receiver, NodeId source,
                              float visibility, const LinkSampling& sampling,
                              std::span<float> record) const {
    (void)sampling;  // the coupling draws its own point pairs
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

}  // namespace wavelux
