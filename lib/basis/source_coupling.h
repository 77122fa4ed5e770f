#pragma once
// SourceCoupling: the source side of a point-to-element transfer, prepared once per source
// element and reused for many receiver points. For a receiver point x with normal n_x,
//
//   g_j(x) = ∫_s G(x, y) φ_j(y) dA_y,   G = cosθ_x cosθ_y / (π r²) (one-sided source),
// or for flatland segments G = cosθ_x cosθ_y / (2r) per unit length (ElementKernel),
//
// so the radiosity arriving at x from a source with coefficients B_j is Σ_j B_j g_j(x).
// g_0 (the constant) is Lambert's closed form (the flatland point-to-segment form factor for
// segments), exact also for near sources; the other
// functions use the basis' SourceRule. Shared by Basis couplings, the kernel-interpolation
// oracle and the final gather, so all three integrate the same way.

#include <array>
#include <span>

#include "basis/basis.h"

namespace wavelux {

class SourceCoupling {
  public:
    static constexpr int kMaxPoints = 64;
    static constexpr int kMaxFunctions = 9;

    // Keeps a reference to `source`, which must outlive this object.
    SourceCoupling(const Basis& basis, const Polygon& source, const Vec3& source_normal, int order);

    // Functions used on the source (g has this many entries).
    int count() const { return count_; }
    // g_j(x) for j < count().
    void Evaluate(const Vec3& x, const Vec3& normal, double* g) const;
    // Σ_j B_j g_j(x) for the three channels of a source's coefficients (Solution layout:
    // channel-major, `stride` = basis size).
    void Transfer(const Vec3& x, const Vec3& normal, const float* coefficients, int stride,
                  double out[3]) const;

  private:
    const Polygon& source_;
    Vec3 normal_;
    int count_ = 1, points_ = 0;
    std::array<Vec3, kMaxPoints> p_{};
    std::array<double, kMaxPoints> w_{};
    std::array<double, kMaxPoints * kMaxFunctions> phi_{};
};

}  // namespace wavelux
