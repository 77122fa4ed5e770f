#pragma once
// ClusterOracle: the refinement oracle of links with a cluster at either end (element ←
// element links are judged by the element oracle), a Smits-style bound on the irradiance the
// link carries (ALGORITHMS.md §4):
//
//   E ≤ ⌈I_s⌉ / d²_min,  ⌈I_s⌉ = Σ_s A_s B_s / π   (every cosine bounded by 1)
//
// with d_min the distance between the two ends' bounding boxes, turned into a radiosity error
// ρ_max(receiver) · E · (1 + (α/α₀)²) and normalized like the element oracle's (ErrorNorm;
// the power norm multiplies by the receiver's area, giving the β bound
// ΣA_R ⌈1/r²⌉ Σ B_s A_s / π). α = (diagonal_r + diagonal_s) / centre distance is how wide the
// pair looks from each other and α₀ = 0.25 rad: the transfer is evaluated along one
// direction, which a wide pair (a large sky over a cluster of facades) does not have. The
// approximation error of a cluster transfer is at most the transfer itself, so a link whose
// bound is below ε is safe to keep; overlapping or touching boxes (d_min = 0) always refine.
//
// Which end opens: between two clusters the one with more surface area; between an element
// and a cluster the cluster, unless the element is the larger (then the element splits while
// it can). A partly occluded cluster link refines like an element link with exact-ray
// visibility while the bound times its visible fraction exceeds the partial-visibility ε (one
// visible fraction spread over surfaces occluded to different degrees misplaces at most the
// light it carries); with volume visibility the transmittance is part of the cluster
// transfer and does not force refinement.

#include <memory>
#include <string>

#include "geometry/vec.h"
#include "oracle/oracle.h"

namespace wavelux {

class ClusterTransport;

class ClusterOracle final : public Oracle {
  public:
    ClusterOracle(const ClusterTransport& transport, ErrorNorm norm);
    std::string_view name() const override { return "cluster"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
    double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver, NodeId source,
                                 const OracleEstimate& estimate, double visibility) const override;

  private:
    const ClusterTransport& transport_;
    ErrorNorm norm_;
};

// Squared distance between two boxes (0 when they overlap or touch).
double BoxDistanceSquared(const Bounds3& a, const Bounds3& b);
// Largest cosine between unit `normal` and any direction from a point of `from` to a point of
// `to` (1 when the boxes are close enough to surround each other's directions; conservative).
double CosineBound(const Vec3& normal, const Bounds3& from, const Bounds3& to);

}  // namespace wavelux
