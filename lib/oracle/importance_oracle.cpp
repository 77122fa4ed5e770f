#include "oracle/importance_oracle.h"

#include "solver/system.h"

namespace wavelux {

float ImportanceOracle::Weight(const RadiositySystem& system, NodeId node) const {
    const Hierarchy& h = system.hierarchy();
    while (node != kNoNode && node >= weights_.size()) node = h.node(node).parent;
    return node == kNoNode ? 1.0f : weights_[node];
}

OracleEstimate ImportanceOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                          NodeId source) const {
    OracleEstimate e = base_.Estimate(system, receiver, source);
    e.error *= Weight(system, receiver);
    return e;
}

double ImportanceOracle::PartiallyVisibleError(const RadiositySystem& system, NodeId receiver,
                                               NodeId source, const OracleEstimate& estimate,
                                               double visibility) const {
    // `estimate` is already weighted; the base oracle's bound is weighted alike.
    const double w = Weight(system, receiver);
    OracleEstimate unweighted = estimate;
    unweighted.error = w > 0 ? estimate.error / w : estimate.error;
    return w * base_.PartiallyVisibleError(system, receiver, source, unweighted, visibility);
}

}  // namespace wavelux
