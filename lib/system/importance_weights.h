#pragma once
// Importance weights ψ/ψ̄ for one camera (render/importance.h: SolveImportance()): how much
// each node's light matters for the camera's image relative to the scene's mean, per node and
// per direction of every element with directional radiance.

#include <span>
#include <vector>

#include "hierarchy/node.h"

namespace wavelux {

class Hierarchy;

struct ImportanceWeights {
    std::vector<float> node;  // per node
    // Per direction of each element with directional radiance, in the layout of the module
    // that keeps it (DirectionalAdjoint::BinWeights()); empty without one.
    std::vector<float> directional;

    // The weight of `node`; nodes created after the weights were computed take their nearest
    // ancestor's, and 1 when none has one.
    float Weight(const Hierarchy& hierarchy, NodeId node) const;
};

}  // namespace wavelux
