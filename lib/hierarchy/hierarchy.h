#pragma once
// The hierarchy of nodes over a scene: one root element per input surface (node id == surface
// index), quadtree children created lazily by Subdivide(), and any cluster nodes a clustering
// module adds above them. Storage is index-based and contiguous.

#include <span>
#include <vector>

#include "geometry/polygon.h"
#include "hierarchy/node.h"

namespace wavelux {

struct Scene;

// Geometry of an element in compact (float) form.
struct ElementShape {
    Vec3f v[4];
    Vec3f normal;
    // 2 (flatland segment), 3 or 4; 0 for nodes without a surface shape (clusters)
    std::uint8_t count = 0;

    Polygon ToPolygon() const;
    static ElementShape From(const Polygon& p, const Vec3& normal);
};

class Hierarchy {
  public:
    // Creates one root element per scene surface; ids 0..k-1 match Scene::surfaces.
    explicit Hierarchy(const Scene& scene);

    const Scene& scene() const { return *scene_; }
    std::size_t size() const { return nodes_.size(); }
    std::size_t surface_count() const { return surface_count_; }

    const Node& node(NodeId id) const { return nodes_[id]; }
    Node& node(NodeId id) { return nodes_[id]; }
    const ElementShape& shape(NodeId id) const { return shapes_[id]; }
    std::span<const NodeId> Children(NodeId id) const {
        const Node& n = nodes_[id];
        return {child_ids_.data() + n.first_child, n.child_count};
    }
    // The input surface (level-0 element) a node belongs to.
    std::uint32_t Surface(NodeId id) const { return nodes_[id].payload; }
    bool IsElement(NodeId id) const { return nodes_[id].kind == NodeKind::Element; }

    // Creates the children of a leaf element (midpoint subdivision: four, or two for a
    // segment) if it has none.
    // Not thread-safe: the refiner calls it from one thread between parallel phases.
    void Subdivide(NodeId id);

    // Adds a node with the given children (used by clustering); returns its id.
    NodeId AddNode(const Node& node, const ElementShape& shape, std::span<const NodeId> children);

    // The leaf element of surface `surface` containing surface parameter (u, v), and the
    // parameter of the point inside that leaf. Only descends through existing children.
    NodeId Locate(std::uint32_t surface, double u, double v, double* local_u = nullptr,
                  double* local_v = nullptr, int max_level = 255) const;

    // Maximum level of any leaf under the root element of `surface`.
    int MaxLevel(std::uint32_t surface) const;

    // Memory used by node storage, in bytes.
    std::size_t MemoryBytes() const;

    // Child parameter map (see Polygon): for child c of an element of `count` vertices, maps
    // the parent's (u, v) into the child's, returns false if (u, v) is not in child c.
    // Segments (count 2): child c covers u in [c/2, (c+1)/2]; v is left unchanged.
    static bool ToChildParameter(int count, int c, double& u, double& v);
    static void FromChildParameter(int count, int c, double& u, double& v);
    // The parameters, on its input surface, of element `element`'s corners (in its shape's
    // vertex order; shape(element).count of them). Exact dyadic numbers: a corner of a level-l
    // element is a multiple of 2^-l.
    void CornerParameters(NodeId element, double u[4], double v[4]) const;

  private:
    const Scene* scene_;
    std::size_t surface_count_ = 0;
    std::vector<Node> nodes_;
    std::vector<ElementShape> shapes_;
    std::vector<NodeId> child_ids_;
};

}  // namespace wavelux
