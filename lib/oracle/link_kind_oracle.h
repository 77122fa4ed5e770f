#pragma once
// LinkKindOracle: the oracle of a solve with modules. A candidate pair goes to the oracle of
// its link kind (RadiositySystem::KindOf): the one its transport made
// (LinkTransport::MakeOracle, e.g. the cluster oracle for links with a cluster end, or the
// element oracle plus a BRDF bound for glossy links), or the element oracle itself.

#include <array>
#include <memory>

#include "link/link.h"
#include "oracle/oracle.h"

namespace wavelux {

class LinkKindOracle final : public Oracle {
  public:
    // The oracles of `system`'s transports around `element`.
    LinkKindOracle(const RadiositySystem& system, std::unique_ptr<Oracle> element, ErrorNorm norm);
    std::string_view name() const override { return element_->name(); }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
    double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver, NodeId source,
                                 const OracleEstimate& estimate, double visibility) const override;

  private:
    const Oracle& For(const RadiositySystem& system, NodeId receiver, NodeId source) const;
    std::unique_ptr<Oracle> element_;
    std::array<std::unique_ptr<Oracle>, kLinkKindCount> by_kind_;
};

}  // namespace wavelux
