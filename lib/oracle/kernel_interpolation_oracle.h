#pragma once
// Kernel-interpolation oracle of wavelet radiosity (ALGORITHMS.md §3; seed §4.3.5): a link
// receiver ← source is good enough when the receiver's basis reproduces what the source sends
// it, point by point.
//
// Receiver error. The radiosity the source delivers to a receiver point x is
//   t(x) = ∫_s G(x, y) B_s(y) dA_y = Σ_j B_s,j g_j(x)   (the same g_j as Basis::Coupling).
// The link stores its projection P t onto the receiver's M² functions (the Gauss rule of
// order M+1); the oracle evaluates t at test points that are not Gauss nodes (the corners,
// edge midpoints and centre) and takes  e_r = max_c ρ_c max_x |t_c(x) − (P t_c)(x)|.
// Source error. Over the source, the link sees the receiver through the averaged kernel
// h(y) = avg_x G(x, y); the part of h outside the source's basis multiplies the detail of
// B_s that the source element does not resolve, bounded by its average B̄_s:
//   e_s = max_c ρ_c B̄_s,c · A_s · max_y |h(y) − (P h)(y)|.
// error = max(e_r, e_s) through ErrorNorm; the end with the larger error is split.
//
// Touching elements (a vertex of one within 10⁻⁶·size of the other's boundary) have a
// singular kernel along the contact, where no polynomial rule is accurate (Zatz: 33% for
// perpendicular touching squares): for them the whole transfer counts as error, the BF
// estimate ρ B̄_s F, so they subdivide until that transfer is below ε. Partly occluded links
// are judged by the same bound (see Oracle::PartiallyVisibleError).

#include "geometry/polygon.h"
#include "oracle/oracle.h"

namespace wavelux {

class KernelInterpolationOracle final : public Oracle {
  public:
    explicit KernelInterpolationOracle(ErrorNorm norm) : norm_(norm) {}
    std::string_view name() const override { return "interpolation"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
    // The BF bound ρ B̄_s F: a shadow edge across the link is not smooth.
    double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver, NodeId source,
                                 const OracleEstimate& estimate, double visibility) const override;

  private:
    ErrorNorm norm_;
};

// True when two elements touch: a vertex of either lies (nearly) on the other's boundary.
bool ElementsTouch(const Polygon& a, const Polygon& b);

}  // namespace wavelux
