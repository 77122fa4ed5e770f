#include "oracle/importance_oracle.h"

#include "system/radiosity_system.h"

namespace wavelux {

OracleEstimate ImportanceOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                          NodeId source) const {
    OracleEstimate e = base_.Estimate(system, receiver, source);
    e.error *= weights_.Weight(system.hierarchy(), receiver);
    return e;
}

double ImportanceOracle::PartiallyVisibleError(const RadiositySystem& system, NodeId receiver,
                                               NodeId source, const OracleEstimate& estimate,
                                               double visibility) const {
    // `estimate` is already weighted; the base oracle's bound is weighted alike.
    const double w = weights_.Weight(system.hierarchy(), receiver);
    OracleEstimate unweighted = estimate;
    unweighted.error = w > 0 ? estimate.error / w : estimate.error;
    return w * base_.PartiallyVisibleError(system, receiver, source, unweighted, visibility);
}

}  // namespace wavelux
