#include "hierarchy/hierarchy.h"
#include "hierarchy/traversal.h"

#include <algorithm>

#include "scene/scene.h"
#include "util/check.h"

namespace wavelux {

Polygon ElementShape::ToPolygon() const {
    Polygon p;
    p.count = count;
    for (int i = 0; i < count; ++i) p.v[i] = Vec3(v[i]);
    return p;
}

ElementShape ElementShape::From(const Polygon& p, const Vec3& n) {
    ElementShape s;
    s.count = std::uint8_t(p.count);
    for (int i = 0; i < p.count; ++i) s.v[i] = Vec3f(p.v[i]);
    s.normal = Vec3f(n);
    return s;
}

Hierarchy::Hierarchy(const Scene& scene) : scene_(&scene), surface_count_(scene.surfaces.size()) {
    WAVELUX_CHECK(scene.finalized());
    nodes_.reserve(surface_count_ * 4);
    shapes_.reserve(surface_count_ * 4);
    for (std::uint32_t i = 0; i < surface_count_; ++i) {
        const wavelux::Surface& s = scene.surfaces[i];
        Node n;
        n.payload = i;
        n.area = float(s.area);
        nodes_.push_back(n);
        shapes_.push_back(ElementShape::From(s.shape, s.normal));
    }
}

void Hierarchy::Subdivide(NodeId id) {
    WAVELUX_CHECK(nodes_[id].kind == NodeKind::Element);
    if (nodes_[id].child_count != 0) return;
    const Polygon parent = shapes_[id].ToPolygon();
    const Vec3 normal = Vec3(shapes_[id].normal);
    const auto kids = parent.Subdivide();
    const int child_count = parent.ChildCount();
    const std::uint32_t first = std::uint32_t(child_ids_.size());
    for (int c = 0; c < child_count; ++c) {
        Node n;
        n.parent = id;
        n.payload = nodes_[id].payload;
        n.area = float(kids[c].Area());
        n.level = std::uint8_t(std::min(255, nodes_[id].level + 1));
        child_ids_.push_back(NodeId(nodes_.size()));
        nodes_.push_back(n);
        shapes_.push_back(ElementShape::From(kids[c], normal));
    }
    nodes_[id].first_child = first;
    nodes_[id].child_count = std::uint16_t(child_count);
}

NodeId Hierarchy::AddNode(const Node& node, const ElementShape& shape,
                          std::span<const NodeId> children) {
    Node n = node;
    n.first_child = std::uint32_t(child_ids_.size());
    n.child_count = std::uint16_t(children.size());
    WAVELUX_CHECK(children.size() <= 0xFFFF);
    const NodeId id = NodeId(nodes_.size());
    for (NodeId c : children) {
        child_ids_.push_back(c);
        nodes_[c].parent = id;
    }
    nodes_.push_back(n);
    shapes_.push_back(shape);
    return id;
}

bool Hierarchy::ToChildParameter(int count, int c, double& u, double& v) {
    if (count == 2) {
        if ((u >= 0.5) != (c == 1)) return false;
        u = 2 * u - c;
        return true;
    }
    if (count == 4) {
        const int cu = (c == 1 || c == 2) ? 1 : 0;
        const int cv = (c == 2 || c == 3) ? 1 : 0;
        if ((u >= 0.5) != bool(cu) || (v >= 0.5) != bool(cv)) return false;
        u = 2 * u - cu;
        v = 2 * v - cv;
        return true;
    }
    // Triangle children: three corner triangles, then the inverted middle one.
    switch (c) {
        case 0:
            if (u + v > 0.5) return false;
            u *= 2, v *= 2;
            return true;
        case 1:
            if (u < 0.5) return false;
            u = 2 * u - 1, v *= 2;
            return true;
        case 2:
            if (v < 0.5) return false;
            u *= 2, v = 2 * v - 1;
            return true;
        default:
            if (u >= 0.5 || v >= 0.5 || u + v < 0.5) return false;
            u = 1 - 2 * u, v = 1 - 2 * v;
            return true;
    }
}

void Hierarchy::FromChildParameter(int count, int c, double& u, double& v) {
    if (count == 2) {
        u = 0.5 * (u + c);
        return;
    }
    if (count == 4) {
        const int cu = (c == 1 || c == 2) ? 1 : 0;
        const int cv = (c == 2 || c == 3) ? 1 : 0;
        u = 0.5 * (u + cu);
        v = 0.5 * (v + cv);
        return;
    }
    switch (c) {
        case 0:
            u *= 0.5, v *= 0.5;
            break;
        case 1:
            u = 0.5 * (u + 1), v *= 0.5;
            break;
        case 2:
            u *= 0.5, v = 0.5 * (v + 1);
            break;
        default:
            u = 0.5 * (1 - u), v = 0.5 * (1 - v);
            break;
    }
}

void Hierarchy::CornerParameters(NodeId element, double u[4], double v[4]) const {
    const int count = shapes_[element].count;
    // A triangle's corners are (0,0), (1,0), (0,1); a quad's (0,0), (1,0), (1,1), (0,1).
    for (int k = 0; k < count; ++k) {
        u[k] = (k == 1 || (count == 4 && k == 2)) ? 1.0 : 0.0;
        v[k] = count == 3 ? (k == 2 ? 1.0 : 0.0) : (k >= 2 ? 1.0 : 0.0);
    }
    NodeId n = element;
    while (nodes_[n].parent != kNoNode && IsElement(nodes_[n].parent)) {
        const NodeId p = nodes_[n].parent;
        const auto kids = Children(p);
        int c = 0;
        while (kids[std::size_t(c)] != n) ++c;
        for (int k = 0; k < count; ++k) FromChildParameter(count, c, u[k], v[k]);
        n = p;
    }
}

NodeId Hierarchy::Locate(std::uint32_t surface, double u, double v, double* local_u,
                         double* local_v, int max_level) const {
    NodeId id = surface;
    const int count = shapes_[id].count;
    u = std::clamp(u, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0);
    if (count == 2) v = 0;
    if (count == 3 && u + v > 1) {
        const double s = u + v;
        u /= s, v /= s;
    }
    while (nodes_[id].child_count != 0 && nodes_[id].level < max_level) {
        const auto kids = Children(id);
        bool moved = false;
        for (int c = 0; c < int(kids.size()) && !moved; ++c) {
            double cu = u, cv = v;
            if (ToChildParameter(count, c, cu, cv)) {
                id = kids[c];
                u = cu, v = cv;
                moved = true;
            }
        }
        if (!moved) break;  // numerically on no child's side: stop at this level
    }
    if (local_u) *local_u = u;
    if (local_v) *local_v = v;
    return id;
}

int Hierarchy::MaxLevel(std::uint32_t surface) const {
    int best = 0;
    std::vector<NodeId> stack{surface};
    while (!stack.empty()) {
        const NodeId id = stack.back();
        stack.pop_back();
        best = std::max(best, int(nodes_[id].level));
        for (NodeId c : Children(id)) stack.push_back(c);
    }
    return best;
}

std::size_t Hierarchy::MemoryBytes() const {
    return nodes_.capacity() * sizeof(Node) + shapes_.capacity() * sizeof(ElementShape) +
           child_ids_.capacity() * sizeof(NodeId);
}

std::vector<NodeId> TopNodes(const Hierarchy& h) {
    std::vector<NodeId> tops;
    for (NodeId n = 0; n < h.size(); ++n)
        if (h.node(n).parent == kNoNode) tops.push_back(n);
    return tops;
}

}  // namespace wavelux
