#include "basis/haar_basis.h"

#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "util/error.h"

namespace wavelux {

void HaarBasis::Push(int, int, std::span<const float> parent, std::span<float> child) const {
    child[0] = parent[0];  // irradiance is a density: children see the parent's value
}

void HaarBasis::Pull(int, const std::span<const float> children[4], const float child_area[4],
                     float parent_area, std::span<float> parent) const {
    // Radiosity is a density too: the parent holds the area average of its children.
    double sum = 0;
    for (int c = 0; c < 4; ++c) sum += double(child_area[c]) * children[c][0];
    parent[0] = float(sum / double(parent_area));
}

double HaarBasis::Evaluate(std::span<const float> coeffs, double, double) const {
    return coeffs[0];
}

int HaarBasis::CouplingOrder(const Polygon& receiver, const Polygon& source) const {
    const double d = Length(receiver.Centroid() - source.Centroid());
    return d < 2.0 * (receiver.Radius() + source.Radius()) ? 5 : 3;
}

void HaarBasis::Coupling(const Polygon&, const Vec3& receiver_normal, const Polygon& source,
                         const Vec3&, std::span<const QuadraturePoint> points,
                         std::span<const float> point_visibility, std::span<float> block) const {
    double sum = 0, wsum = 0;
    for (std::size_t q = 0; q < points.size(); ++q) {
        if (point_visibility[q] > 0)
            sum += points[q].w * point_visibility[q] *
                   PointToPolygonFormFactorOneSided(points[q].p, receiver_normal, source);
        wsum += points[q].w;
    }
    block[0] = float(wsum > 0 ? sum / wsum : 0.0);
}

std::unique_ptr<Basis> MakeBasis(std::string_view name) {
    if (name == "haar") return std::make_unique<HaarBasis>();
    throw SettingsError("unknown basis '" + std::string(name) +
                        "' (available: " + std::string(BasisNames()) + ")");
}

std::string_view BasisNames() {
    return "haar";
}

}  // namespace wavelux
