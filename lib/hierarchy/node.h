#pragma once
// Node: anything in the hierarchy that sends and receives light. Nodes live in one contiguous
// array inside Hierarchy and refer to each other by index.
//
//   Element  — an input surface (level 0) or a piece of one (quadtree child, level ≥ 1).
//   Cluster  — a volume holding other nodes (octree clusters, clustering/ module).
//
// A node's children are listed in Hierarchy's child-index array, so elements (4 children made
// lazily) and clusters (any number of children made at build time) share one representation.

#include <cstdint>
#include <limits>

namespace wavelux {

using NodeId = std::uint32_t;
inline constexpr NodeId kNoNode = std::numeric_limits<NodeId>::max();

enum class NodeKind : std::uint8_t { Element = 0, Cluster = 1 };

struct Node {
    NodeId parent = kNoNode;
    std::uint32_t first_child = 0;  // index into Hierarchy's child-index array
    // Element: the input surface it belongs to. Cluster: a record index owned by the module
    // that created the node.
    std::uint32_t payload = 0;
    float area = 0;  // surface area; equivalent area 4κV = ΣA for a cluster
    std::uint16_t child_count = 0;
    NodeKind kind = NodeKind::Element;
    std::uint8_t level = 0;  // depth below its input surface (elements) or the root (clusters)

    bool IsLeaf() const { return child_count == 0; }
};

static_assert(sizeof(Node) == 20, "Node is meant to stay compact");

}  // namespace wavelux
