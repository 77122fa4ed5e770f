#pragma once
// GlossyOracle: the oracle of the glossy module's links (element pairs with a glossy end). It
// takes the element oracle's estimate and raises it to the error of treating the BRDF as
// constant across the link, at a glossy receiver
//     π f_peak,r · (B_s + π L̂_g,s) · F̂ · min(1, Θ / w_r)
// and likewise for a glossy source's lobe, F̂ = A_s/(π d²), Θ the pair's angular size and w the
// lobe width (docs/glossy.md). The larger end is split when the glossy bound decides.

#include <string_view>

#include "oracle/oracle.h"

namespace wavelux {

class GlossyTransport;

class GlossyOracle final : public Oracle {
  public:
    GlossyOracle(const Oracle& base, const GlossyTransport& transport, ErrorNorm norm)
        : base_(base), transport_(transport), norm_(norm) {}
    std::string_view name() const override { return "glossy"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId r, NodeId s) const override;
    // The element oracle's.
    double PartiallyVisibleError(const RadiositySystem& system, NodeId r, NodeId s,
                                 const OracleEstimate& estimate, double visibility) const override;

  private:
    const Oracle& base_;
    const GlossyTransport& transport_;
    ErrorNorm norm_;
};

}  // namespace wavelux
