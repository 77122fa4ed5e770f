#pragma once
// ImportanceOracle: view-dependent refinement (ALGORITHMS.md §6). Wraps another oracle and
// scales its errors by per-node importance weights ψ/ψ̄ (render/importance.h computes them for
// a camera), so the refiner spends links where the image needs them.

#include <span>
#include <utility>
#include <vector>

#include "oracle/oracle.h"

namespace wavelux {

// Importance weights ψ/ψ̄ for one camera (render/importance.h: SolveImportance()).
struct ImportanceWeights {
    std::vector<float> node;  // per node
    // Per direction of each element with directional radiance, in the layout of the module
    // that keeps it (DirectionalAdjoint::BinWeights()); empty without one.
    std::vector<float> directional;
};

// Wraps an oracle, scaling its errors by the importance weight of the receiver (nodes created
// after the weights were computed use their nearest ancestor's).
class ImportanceOracle final : public Oracle {
  public:
    ImportanceOracle(const Oracle& base, ImportanceWeights weights)
        : base_(base),
          weights_(std::move(weights.node)),
          directional_(std::move(weights.directional)) {}
    std::string_view name() const override { return "importance"; }
    OracleEstimate Estimate(const RadiositySystem& system, NodeId receiver,
                            NodeId source) const override;
    double PartiallyVisibleError(const RadiositySystem& system, NodeId receiver, NodeId source,
                                 const OracleEstimate& estimate, double visibility) const override;
    float Weight(const RadiositySystem& system, NodeId node) const;
    // The directional weights (ImportanceWeights::directional), for the module that made them.
    std::span<const float> directional() const { return directional_; }

  private:
    const Oracle& base_;
    std::vector<float> weights_, directional_;
};

}  // namespace wavelux
