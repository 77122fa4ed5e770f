#pragma once
// Traversals of the node hierarchy, written once: depth-first top-down (parents before
// children) and bottom-up (children before parents) over a subtree or the whole hierarchy, and
// the push-pull recursion that Gather/PushPull, the importance solve and the final gather's
// plan share (what a node inherits goes down to its children, what they make comes back up).
//
// Whole-hierarchy walks visit every root (surface roots without a parent and the node
// module's top node), so they make no assumption about how ids were assigned.

#include <cstddef>
#include <vector>

#include "hierarchy/hierarchy.h"

namespace wavelux {

// fn(node) for every node of the subtree of `root`, each before its children.
template <typename Fn>
void ForEachTopDown(const Hierarchy& h, NodeId root, Fn&& fn) {
    thread_local std::vector<NodeId> stack;
    const std::size_t base = stack.size();  // re-entrant: nested walks share the stack
    stack.push_back(root);
    while (stack.size() > base) {
        const NodeId node = stack.back();
        stack.pop_back();
        fn(node);
        const auto kids = h.Children(node);
        for (std::size_t i = kids.size(); i-- > 0;) stack.push_back(kids[i]);
    }
}

// fn(node) for every node of the subtree of `root`, each after its children.
template <typename Fn>
void ForEachBottomUp(const Hierarchy& h, NodeId root, Fn&& fn) {
    for (NodeId child : h.Children(root)) ForEachBottomUp(h, child, fn);
    fn(root);
}

// The parentless nodes of the hierarchy, ascending.
std::vector<NodeId> TopNodes(const Hierarchy& h);

// fn(node) for every node of the hierarchy, parents before children / children before parents.
template <typename Fn>
void ForEachNodeTopDown(const Hierarchy& h, Fn&& fn) {
    for (NodeId top : TopNodes(h)) ForEachTopDown(h, top, fn);
}
template <typename Fn>
void ForEachNodeBottomUp(const Hierarchy& h, Fn&& fn) {
    for (NodeId top : TopNodes(h)) ForEachBottomUp(h, top, fn);
}

// The push-pull recursion over the subtree of `root`, carrying a value of type T:
//   at every node:       own(node, inherited, total)  joins the node's own part to what it
//                                                     inherited, into `total`
//   at a leaf:           leaf(node, total)
//   at an inner node:    push(node, child index, total, child's inherited) for each child and
//                        the recursion below it, then up(node) once all children are done.
template <typename T, typename Own, typename Push, typename Leaf, typename Up>
void PushPullWalk(const Hierarchy& h, NodeId root, const T& inherited, Own&& own, Push&& push,
                  Leaf&& leaf, Up&& up) {
    T total;
    own(root, inherited, total);
    const auto kids = h.Children(root);
    if (kids.empty()) {
        leaf(root, total);
        return;
    }
    T below;
    for (std::size_t i = 0; i < kids.size(); ++i) {
        push(root, int(i), total, below);
        PushPullWalk(h, kids[i], below, own, push, leaf, up);
    }
    up(root);
}

}  // namespace wavelux
