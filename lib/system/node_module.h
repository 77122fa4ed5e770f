#pragma once
// NodeModule: the role of a module that adds nodes of its own above the surface roots
// (clusters). Links with a module node at either end are its links: they get link_kind(), and
// the module's LinkTransport (system/link_transport.h) transports them.
//
// A module node is always splittable into its existing children, and a self-link (a node
// linked to itself) splits into every ordered pair of distinct children plus each non-element
// child's self-link, so every pair of input surfaces below it is covered exactly once; the
// initial linking starts from InitialPairs() instead of all surface pairs. What module
// receivers gather reaches the input surfaces through ReceivedIrradiance() (the surface
// root's start in the push-pull), and Module::Pull() refreshes the module nodes' radiosity
// from the surfaces'.

#include <span>
#include <utility>
#include <vector>

#include "hierarchy/node.h"
#include "link/link.h"
#include "system/link_transport.h"

namespace wavelux {

class RadiositySystem;

class NodeModule {
  public:
    virtual ~NodeModule() = default;
    // The kind of every link with a module node at either end.
    virtual LinkKind link_kind() const = 0;
    // The pairs the initial linking starts from (e.g. the root cluster's self-link).
    virtual std::vector<std::pair<NodeId, NodeId>> InitialPairs(
        const RadiositySystem& system) const = 0;
    // Irradiance coefficients the module nodes above input surface `surface` pass down to it,
    // written (not added) into `down` (stride-sized). Thread-safe.
    virtual void ReceivedIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                    std::span<float> down) const = 0;
    // The same irradiance by direction, appended to `out`, for surfaces that reflect
    // directionally. Thread-safe.
    virtual void DirectionalIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                       std::vector<IncomingIrradiance>& out) const = 0;
};

// The adjoint of a node module's nodes for one importance solve: importance reaching a module
// node along a link (through the module's LinkAdjoint) is spread over the input surfaces below
// it the way the forward transfer collects their light. Not thread-safe.
class NodeAdjoint {
  public:
    virtual ~NodeAdjoint() = default;
    // Start of a sweep: `reflected[s]` is the importance input surface s (its surface root)
    // passes back per unit of irradiance it receives.
    virtual void BeginSweep(std::span<const double> reflected) = 0;
    // End of a sweep: writes into `down[s]` the importance density input surface s gets from
    // what the module nodes above it gathered (its surface root's share in the push-pull),
    // and forgets what they gathered.
    virtual void PushDown(std::span<double> down) = 0;
};

}  // namespace wavelux
