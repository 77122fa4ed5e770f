#include "visibility/element_visibility.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernel/quadrature.h"
#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {

int EstimateCellVisibility(const Visibility& visibility, const Polygon& receiver, int order,
                           const Polygon& source, int rays, std::uint64_t seed,
                           std::span<float> fraction) {
    const int points = int(fraction.size());
    if (points == 0) return 0;
    constexpr int kMaxRays = 512;
    const int per_point = std::max(1, (std::max(rays, 1) + points - 1) / points);
    const int k = std::max(1, std::min(kMaxRays, per_point * points) / points);
    const int total = k * points;
    Rng rng(seed);
    const int grid = int(std::ceil(std::sqrt(double(total))));
    // A random permutation of the source strata, so each cell sees a spread of the source.
    std::vector<int> perm(std::size_t(grid) * grid);
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = int(i);
    for (std::size_t i = perm.size() - 1; i > 0; --i)
        std::swap(perm[i], perm[rng.Next() % std::uint32_t(i + 1)]);
    std::vector<Segment> segments(static_cast<std::size_t>(total));
    for (int p = 0; p < points; ++p) {
        for (int j = 0; j < k; ++j) {
            // Stratify the k rays of a cell along its first parameter.
            const double cs = (j + rng.Uniform()) / k, ct = rng.Uniform();
            const int stratum = perm[std::size_t(p * k + j)];
            const double s = (stratum % grid + rng.Uniform()) / grid;
            const double t = (stratum / grid + rng.Uniform()) / grid;
            segments[std::size_t(p * k + j)] = {Vec3f(SampleRuleCell(receiver, order, p, cs, ct)),
                                                Vec3f(source.Sample(s, std::min(t, 0.999999)))};
        }
    }
    std::vector<std::uint8_t> visible(segments.size());
    visibility.VisibleBatch(segments, visible);
    // Kernel-weighted fraction: each ray counts with cosθ_r cosθ_s / r², so pairs that cannot
    // exchange light (a source point behind the receiver's plane, reached through the back of
    // a solid, say) neither help nor hurt, and near pairs count as much as they transfer.
    const Vec3 nr = receiver.Normal(), ns = source.Normal();
    for (int p = 0; p < points; ++p) {
        double wsum = 0, vsum = 0;
        for (int j = 0; j < k; ++j) {
            const Segment& seg = segments[std::size_t(p * k + j)];
            const Vec3 d = Vec3(seg.b) - Vec3(seg.a);
            const double r2 = LengthSquared(d);
            const double w =
                r2 > 0 ? std::max(0.0, Dot(nr, d)) * std::max(0.0, -Dot(ns, d)) / (r2 * r2) : 0;
            wsum += w;
            vsum += w * visible[std::size_t(p * k + j)];
        }
        fraction[std::size_t(p)] = wsum > 0 ? float(vsum / wsum) : 1.0f;
    }
    return total;
}

}  // namespace wavelux
