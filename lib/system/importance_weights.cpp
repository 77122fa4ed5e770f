#include "system/importance_weights.h"

#include "hierarchy/hierarchy.h"

namespace wavelux {

float ImportanceWeights::Weight(const Hierarchy& hierarchy, NodeId n) const {
    while (n != kNoNode && n >= node.size()) n = hierarchy.node(n).parent;
    return n == kNoNode ? 1.0f : node[n];
}

}  // namespace wavelux
