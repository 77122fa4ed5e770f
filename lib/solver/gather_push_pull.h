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

// Adds the transfer across links()[index] into `gathered` (the receiver's stride-sized E
// buffer), by the link's transport.
void GatherLink(const RadiositySystem& system, std::size_t index, std::span<float> gathered);
// Adds the transfer across every link into `node` (runs of one kind go to their transport
// together).
void GatherInto(const RadiositySystem& system, NodeId node, std::span<float> gathered);

// E = Σ over links into each node of K·B (E is overwritten). Jacobi's gather.
void GatherAll(RadiositySystem& system);

// Gathers only the links into module (non-element) receivers, for solvers that gather the
// element receivers inline (Gauss–Seidel). No-op without modules.
void GatherModuleReceivers(RadiositySystem& system);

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

// Push-pull over the element tree rooted at input surface `root`, starting from the irradiance
// the node module's nodes above it pass down. When `gather_inline` is set, each node's E is
// first recomputed from its links using the current B (Gauss–Seidel order). Does not refresh
// the modules (PushPullAll does).
PushPullResult PushPullTree(RadiositySystem& system, NodeId root, bool gather_inline);

// PushPull over all surface roots in parallel, then every module's Pull.
PushPullResult PushPullAll(RadiositySystem& system);

// Root elements of the hierarchy (the input surfaces: elements without an element parent),
// ascending.
std::vector<NodeId> Roots(const RadiositySystem& system);

}  // namespace wavelux
