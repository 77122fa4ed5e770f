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
    void Pull(int vertex_count, const std::span<const float> children[4],
              const float child_area[4], float parent_area, std::span<float> parent) const override;
    double Evaluate(std::span<const float> coeffs, double u, double v) const override;
    // K = area-averaged point-to-polygon form factor F_rs (Lambert's formula at the
    // receiver's Gauss points) times the visibility fraction.
    void Coupling(const Polygon& receiver, const Vec3& receiver_normal, const Polygon& source,
                  const Vec3& source_normal, double visibility,
                  std::span<float> block) const override;
};

}  // namespace wavelux
