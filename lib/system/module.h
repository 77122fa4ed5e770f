#pragma once
// Module: a plug-in of the solve (clustering/, radiance/), attached to a RadiositySystem. A
// module is the set of roles it plays, each a small interface of its own:
//
//   LinkTransport        (system/link_transport.h)      a link kind: visibility, record, gather
//   NodeModule           (system/node_module.h)         nodes above the surface roots
//   DirectionalRadiance  (system/directional_radiance.h) radiance by direction on elements
//
// plus the lifecycle hooks below, which the solver calls on every module. The refiner,
// Gather/PushPull and the importance solve walk the same traversal and ask the roles; the
// importance solve's adjoint of each role comes from MakeAdjoint(). A module implements only
// the roles it has, and a module feature adds to its module, not to these headers.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

namespace wavelux {

class RadiositySystem;
class LinkTransport;
class NodeModule;
class DirectionalRadiance;
class NodeAdjoint;
class DirectionalAdjoint;
struct ImportanceField;
struct ImportanceWeights;
enum class ErrorNorm : std::uint8_t;

// The transpose of a link transport's Gather for one importance solve: importance flows from
// each link's receiver back to its source. Not thread-safe.
class LinkAdjoint {
  public:
    virtual ~LinkAdjoint() = default;
    // Passes importance back across links()[first, first + count) of this adjoint's kind: the
    // importance the receiver passes back per unit of the link's irradiance (from `field` at
    // element receivers, from the module's own nodes at module receivers), times the link's
    // unit coupling and the receiver's area, deposited on the source (on `field` at element
    // sources). Self-links carry nothing and are skipped.
    virtual void Transpose(std::size_t first, std::size_t count, ImportanceField& field) = 0;
};

// A module's adjoint for one importance solve: one facet per role it plays (null for the
// others). The importance solve refuses a module lacking the facet of a role it has.
class ModuleAdjoint {
  public:
    virtual ~ModuleAdjoint() = default;
    virtual LinkAdjoint* link_adjoint() { return nullptr; }
    virtual NodeAdjoint* node_adjoint() { return nullptr; }
    virtual DirectionalAdjoint* directional_adjoint() { return nullptr; }
};

class Module {
  public:
    virtual ~Module() = default;
    virtual std::string_view name() const = 0;

    // --- roles (null for those the module does not play) -------------------------------
    virtual const LinkTransport* link_transport() const { return nullptr; }
    virtual const NodeModule* node_module() const { return nullptr; }
    virtual const DirectionalRadiance* directional_radiance() const { return nullptr; }

    // --- lifecycle ------------------------------------------------------------------------
    // Before each Gather over all links (the link set and the hierarchy may have changed).
    virtual void BeginGather(const RadiositySystem& system) { (void)system; }
    // After the surface trees' push-pull: refreshes what the module derives from the
    // solution (module nodes' radiosity, directional radiance) and returns the largest change
    // of a radiosity the module solves for itself (π·L for directional radiance; 0 when it
    // only aggregates the surfaces'), which joins the convergence test. Module storage Gather
    // writes for receivers is written only between BeginGather() and Pull(); a Gather outside
    // that bracket (the final gather's plan) only adds to its `gathered`.
    virtual double Pull(RadiositySystem& system) {
        (void)system;
        return 0;
    }
    // RadiositySystem::ResetToEmission(): drop whatever the module gathered (before Pull()).
    virtual void ResetToEmission(RadiositySystem& system) { (void)system; }
    // After each multigrid pass's solve: a module with an adaptive representation of its own
    // (directional Haar trees) refines it wherever the solution just found shows a truncation
    // error above `eps` (normalized with `norm`, weighted by `importance` when set) and
    // returns how many coefficients it added; after the last pass the solver iterates again
    // while any were.
    virtual std::size_t RefineRepresentation(RadiositySystem& system, double eps, ErrorNorm norm,
                                             const ImportanceWeights* importance) {
        (void)system, (void)eps, (void)norm, (void)importance;
        return 0;
    }
    // The adjoint of the module's roles for one importance solve on the current links
    // (render/importance.h); `field` is the solve's state at element ends, alive as long as
    // the adjoint. Null (the default) when the module has none.
    virtual std::unique_ptr<ModuleAdjoint> MakeAdjoint(const RadiositySystem& system,
                                                       ImportanceField& field) const {
        (void)system, (void)field;
        return nullptr;
    }
    virtual std::size_t MemoryBytes() const = 0;
};

}  // namespace wavelux
