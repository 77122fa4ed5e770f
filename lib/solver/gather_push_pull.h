#pragma once
// The two operations of every iterative solve (seed §4.3.6):
//
//   Gather:   for each link r ← s:  E_r += K_rs · B_s        (matrix–vector product)
//   PushPull: push E down the hierarchy (irradiance arrives at many levels), apply ρ at the
//             leaves (B = B_e + ρ·E), pull B back up (area average / basis pull).
//
// Both run in parallel: Gather over receivers (links are grouped by receiver, so no atomics),
// PushPull over root nodes.

#include <span>
#include <vector>

#include "hierarchy/node.h"

namespace wavelux {

class RadiositySystem;
struct Link;

// Adds the transfer across one link into `gathered` (the receiver's stride-sized E buffer).
void GatherLink(const RadiositySystem& system, const Link& link, std::span<float> gathered);

// E = Σ over links into each node of K·B (E is overwritten). Jacobi's gather.
void GatherAll(RadiositySystem& system);

// What a push-pull pass saw at the leaves: the largest change of any radiosity channel, and
// the largest reflected radiosity (B − B_e), the scale convergence is measured against.
struct PushPullResult {
    double change = 0;
    double reflected = 0;
    void Merge(const PushPullResult& o) {
        change = change > o.change ? change : o.change;
        reflected = reflected > o.reflected ? reflected : o.reflected;
    }
};

// Push-pull over the tree rooted at `root`. When `gather_inline` is set, each node's E is first
// recomputed from its links using the current B (Gauss–Seidel order).
PushPullResult PushPullTree(RadiositySystem& system, NodeId root, bool gather_inline);

// PushPull over all roots in parallel.
PushPullResult PushPullAll(RadiositySystem& system);

// Root nodes of the hierarchy (nodes without a parent), ascending.
std::vector<NodeId> Roots(const RadiositySystem& system);

}  // namespace wavelux
