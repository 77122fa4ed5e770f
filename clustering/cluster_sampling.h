#pragma once
// Point sampling on the ends of cluster links and projected sums over a cluster's surfaces,
// shared by the cluster transport's coupling, visibility and adjoint.

#include <cstddef>
#include <cstdint>

#include "geometry/vec.h"

namespace wavelux {

// Floats of a cluster link's record: d (3), G (1), ambient cube (6).
inline constexpr std::size_t kClusterRecordSize = 10;

// Area-uniform point on a triangle or a quad (split along v0–v2, the first triangle chosen
// with probability `split`, its share of the area): the hot loop of cluster sampling.
Vec3 SampleShape(const Vec3f* v, int count, float split, double u1, double u2);
// The area share of a quad's first triangle (v0 v1 v2); 1 for a triangle.
float QuadSplit(const Vec3f* v, int count);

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

}  // namespace wavelux
