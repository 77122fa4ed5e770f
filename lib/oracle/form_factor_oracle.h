#pragma once
// The classical hierarchical-radiosity oracles (Hanrahan, Salzman & Aupperle 1991; seed
// §4.3.4): a disc estimate of the form factor in both directions.
//
//   f_rs = A_s cosθ_r cosθ_s / (π d² + A_s),   f_sr = A_r cosθ_r cosθ_s / (π d² + A_r)
//
// with d the centroid distance and each cosine the largest over the other element's vertices
// and centroid (an upper bound that stays useful for large adjacent elements), clamped below
// at kMinCosine so grazing pairs still refine. The end whose area makes its form factor larger is
// the one to subdivide.
//
// Flatland segments (length L, "area" = length): the analogue of the disc is the on-axis
// segment, whose form factor from a point at distance d is exactly L / √(4d² + L²) ≤ 1:
//   f_rs = L_s cosθ_r cosθ_s / √(4d² + L_s²),   f_sr = L_r cosθ_r cosθ_s / √(4d² + L_r²).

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

// Brightness-weighted (BF) oracle: radiosity error ρ_r · max(f_rs, f_sr) · B_s (largest colour
// channel), normalized as ErrorNorm says. Dark sources and black receivers accept coarse links.
class BrightnessOracle final : public Oracle {
  public:
    explicit BrightnessOracle(ErrorNorm norm) : norm_(norm) {}
    std::string_view name() const override { return "bf"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;

  private:
    ErrorNorm norm_;
};

inline constexpr double kMinCosine = 0.05;

}  // namespace wavelux

namespace wavelux {

// Kernel-variation oracle: the error of representing the coupling of a link by one constant
// (the Haar analogue of the kernel-interpolation oracle of wavelet radiosity). It evaluates
// Lambert's point-to-polygon form factor at the corners and centre of each end:
//   receiver error  ρ_r B_s · (max_y F(y→s) − min_y F(y→s))
//   source error    ρ_r B_s · F_rs · (max_x F(x→r) − min_x F(x→r)) / mean_x F(x→r)
// normalized as ErrorNorm says; the end with the larger error is subdivided.
// Unlike the disc estimate it accepts large, distant, smoothly varying interactions and
// refines where the kernel actually changes (near contact, at grazing angles).
class KernelVariationOracle final : public Oracle {
  public:
    explicit KernelVariationOracle(ErrorNorm norm) : norm_(norm) {}
    std::string_view name() const override { return "variation"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;

  private:
    ErrorNorm norm_;
};

}  // namespace wavelux
