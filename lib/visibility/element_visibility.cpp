#include "visibility/element_visibility.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "util/rng.h"
#include "visibility/visibility.h"

namespace wavelux {

double EstimateVisibility(const Visibility& visibility, const Polygon& a, const Polygon& b,
                          int rays, std::uint64_t seed) {
    if (rays <= 0) return 1.0;
    constexpr int kMaxRays = 256;
    rays = std::min(rays, kMaxRays);
    Rng rng(seed);
    const int grid = int(std::ceil(std::sqrt(double(rays))));
    int perm[kMaxRays];
    for (int k = 0; k < rays; ++k) perm[k] = k;
    for (int k = rays - 1; k > 0; --k) std::swap(perm[k], perm[int(rng.Next() % std::uint32_t(k + 1))]);
    Segment segments[kMaxRays];
    for (int k = 0; k < rays; ++k) {
        const int ka = k, kb = perm[k];
        const double sa = (ka % grid + rng.Uniform()) / grid, ta = (ka / grid + rng.Uniform()) / grid;
        const double sb = (kb % grid + rng.Uniform()) / grid, tb = (kb / grid + rng.Uniform()) / grid;
        segments[k].a = Vec3f(a.Sample(sa, std::min(ta, 0.999999)));
        segments[k].b = Vec3f(b.Sample(sb, std::min(tb, 0.999999)));
    }
    std::uint8_t visible[kMaxRays];
    visibility.VisibleBatch({segments, std::size_t(rays)}, {visible, std::size_t(rays)});
    int count = 0;
    for (int k = 0; k < rays; ++k) count += visible[k];
    return double(count) / rays;
}

}  // namespace wavelux
