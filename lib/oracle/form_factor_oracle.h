#pragma once
// The classical hierarchical-radiosity oracles (Hanrahan, Salzman & Aupperle 1991; seed
// §4.3.4): a disc estimate of the form factor in both directions.
//
//   f_rs = A_s cosθ_r cosθ_s / (π d² + A_s),   f_sr = A_r cosθ_r cosθ_s / (π d² + A_r)
//
// with d the centroid distance and each cosine the largest over the other element's vertices
// and centroid (an upper bound that stays useful for large adjacent elements), clamped below
// at kMinCosine so grazing pairs still refine. The end whose area makes its form factor larger is the one to subdivide.

#include "oracle/oracle.h"

namespace wavelux {

struct DiscEstimate {
    double f_rs = 0, f_sr = 0;
    double Max() const { return f_rs > f_sr ? f_rs : f_sr; }
};

// Disc form-factor estimate between two element nodes (unoccluded).
DiscEstimate EstimateDiscFormFactor(const RadiositySystem& system, NodeId receiver, NodeId source);

// Error = max(f_rs, f_sr): refines purely by geometry.
class FormFactorOracle final : public Oracle {
public:
    std::string_view name() const override { return "ff"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
};

// Brightness-weighted (BF) oracle: error = ρ_r · max(f_rs, f_sr) · B_s / B_e,max (radiance
// norm, per colour channel maximum). Dark sources and black receivers accept coarse links.
class BrightnessOracle final : public Oracle {
public:
    std::string_view name() const override { return "bf"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
};

inline constexpr double kMinCosine = 0.05;

}  // namespace wavelux
