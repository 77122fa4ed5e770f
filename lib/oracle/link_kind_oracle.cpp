#include "oracle/link_kind_oracle.h"

#include "system/radiosity_system.h"

namespace wavelux {

// Defined with the oracles, where Oracle is complete (system/ sits below oracle/).
std::unique_ptr<Oracle> LinkTransport::MakeOracle(const Oracle& element_oracle,
                                                  ErrorNorm norm) const {
    (void)element_oracle, (void)norm;
    return nullptr;
}

LinkKindOracle::LinkKindOracle(const RadiositySystem& system, std::unique_ptr<Oracle> element,
                               ErrorNorm norm)
    : element_(std::move(element)) {
    for (int k = 0; k < kLinkKindCount; ++k)
        if (system.HasTransport(LinkKind(k)))
            by_kind_[std::size_t(k)] = system.transport(LinkKind(k)).MakeOracle(*element_, norm);
}

const Oracle& LinkKindOracle::For(const RadiositySystem& system, NodeId receiver,
                                  NodeId source) const {
    const auto& own = by_kind_[std::size_t(system.KindOf(receiver, source))];
    return own ? *own : *element_;
}

OracleEstimate LinkKindOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                        NodeId source) const {
    return For(system, receiver, source).Estimate(system, receiver, source);
}

double LinkKindOracle::PartiallyVisibleError(const RadiositySystem& system, NodeId receiver,
                                             NodeId source, const OracleEstimate& estimate,
                                             double visibility) const {
    return For(system, receiver, source)
        .PartiallyVisibleError(system, receiver, source, estimate, visibility);
}

}  // namespace wavelux
