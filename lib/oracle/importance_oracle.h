#pragma once
// ImportanceOracle: view-dependent refinement (ALGORITHMS.md §6). Wraps another oracle and
// scales its errors by per-node importance weights ψ/ψ̄ (render/importance.h computes them for
// a camera), so the refiner spends links where the image needs them.

#include <span>
#include <utility>
#include <vector>

#include "oracle/oracle.h"
#include "system/importance_weights.h"

namespace wavelux {

// Wraps an oracle, scaling its errors by the importance weight of the receiver (nodes created
// after the weights were computed use their nearest ancestor's).
class ImportanceOracle final : public Oracle {
  public:
    ImportanceOracle(const Oracle& base, ImportanceWeights weights)
        : base_(base), weights_(std::move(weights)) {}
    std::string_view name() const override { return "importance"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
    double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver, NodeId source,
                                 const OracleEstimate& estimate, double visibility) const override;
    const ImportanceWeights& weights() const { return weights_; }

  private:
    const Oracle& base_;
    ImportanceWeights weights_;
};

}  // namespace wavelux
