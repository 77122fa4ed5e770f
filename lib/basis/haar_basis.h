#pragma once
// Haar (piecewise-constant) basis, M = 1: classical hierarchical radiosity.

#include "basis/basis.h"

namespace wavelux {

class HaarBasis final : public Basis {
  public:
    std::string_view name() const override { return "haar"; }
    int order() const override { return 1; }
    void Push(int vertex_count, int child, std::span<const float> parent,
              std::span<float> child_coeffs) const override;
    void Pull(int vertex_count, const std::span<const float> children[4], const float child_area[4],
              float parent_area, std::span<float> parent) const override;
    double Evaluate(std::span<const float> coeffs, double u, double v) const override;
    // Gauss–Legendre points over the receiver: Lambert's formula integrates the source exactly
    // for each receiver point and the rule averages it. 3×3 points (1e-4 relative on Howell's
    // parallel and touching perpendicular squares; order 2 gives 0.2–0.7%), 5×5 when the two
    // elements are close compared with their size, where the point form factor varies fastest.
    int CouplingOrder(const Polygon& receiver, const Polygon& source) const override;
    // K = Σ_q w_q V_q F(y_q → s) / Σ_q w_q: Lambert's point-to-polygon form factor (exact for
    // the unoccluded source) at the receiver's Gauss points, each times the visible fraction
    // of the source seen from that point.
    void Coupling(const Polygon& receiver, const Vec3& receiver_normal, const Polygon& source,
                  const Vec3& source_normal, std::span<const QuadraturePoint> points,
                  std::span<const float> point_visibility, std::span<float> block) const override;
};

}  // namespace wavelux
