#pragma once
// TransportExtension: how a module (clustering/, later radiance/) plugs its node and link kinds
// into the core Refiner, Gather and PushPull without copying them.
//
// The core handles element ← element links through the basis coupling block. A link with a
// module node at either end (NodeKind::Cluster, …) is a module link: the refiner asks the
// extension whether the pair can exchange light, for its visibility and for its transfer
// record; Gather asks it to evaluate the transfer; PushPull asks it for the irradiance the
// module's receivers pass down to each input surface and lets it refresh its nodes' radiosity
// afterwards. A module node is always splittable (into its existing children), and a
// self-link (a node linked to itself) splits into every ordered pair of distinct children plus
// each non-element child's self-link, so every pair of input surfaces below it is covered
// exactly once.
//
// Attach them with RadiositySystem::AttachExtension(): several may be attached (clusters and
// glossy radiance), each transporting the links of its own kind; at most one owns module nodes.
// They meet through the system's sums: a module link's source sends B/π plus every extension's
// OutgoingRadiance(), and a module delivering light to an element also hands it to
// ReceiveDirectional() so an extension with directional receivers can bin it.

#include <algorithm>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "geometry/vec.h"
#include "hierarchy/node.h"
#include "link/link.h"
#include "oracle/oracle.h"
#include "util/rgb.h"

namespace wavelux {

class ImportanceOracle;
class RadiositySystem;
class Visibility;

// Irradiance (in radiosity units, before reflection) arriving from one direction.
struct IncomingIrradiance {
    Vec3 toward_source;  // unit world direction from the receiver toward the light
    Rgb irradiance;
};

// The adjoint of a module's transfer through its module nodes (clusters), which the
// importance solve (render/importance.h) follows backward: importance reaching a module node
// along a link is spread over the input surfaces below it the way the module's forward
// transfer collects their light, and a module receiver passes back the importance of the
// surfaces its light lands on. Made for one importance solve by
// TransportExtension::MakeAdjoint(); not thread-safe.
class ModuleAdjoint {
  public:
    virtual ~ModuleAdjoint() = default;
    // Start of a sweep: `reflected[s]` is the importance input surface s (its surface root)
    // passes back per unit of irradiance it receives (its reflectance times its importance
    // density).
    virtual void BeginSweep(std::span<const double> reflected) = 0;
    // A link whose receiver is a module node: the importance per unit of the irradiance the
    // link delivers, integrated over the receiver's area (the `reflected` of its surfaces,
    // weighted by how the link's light is shared among them).
    virtual double ReceiverImportance(std::size_t link_index) const = 0;
    // A link whose source is a module node: takes `importance`, the link's coupling times
    // the receiver's area times its ReceiverImportance (or its own reflected importance), and
    // keeps it for the source's surfaces.
    virtual void GatherAtSource(std::size_t link_index, double importance) = 0;
    // End of a sweep: writes into `down[s]` the importance density input surface s gets from
    // what the module nodes above it gathered (its surface root's share in the push-pull),
    // and forgets what they gathered.
    virtual void PushDown(std::span<double> down) = 0;
};

// The adjoint of a module's directional radiance on elements (glossy surfaces), which the
// importance solve follows beside the importance of B: a directional element's importance is
// a density per unit area on each of its radiance's directions (bins), such that the camera
// measures Σ_elements A Σ_bins ψ(bin) π L(bin). It flows back through the module's BRDF
// tables (light arriving from a direction passes back the importance of the directions it is
// reflected into) and its sources' cells (a link reading a cell passes its importance to the
// cell's bins), and it is pushed and pulled over the element trees as the radiance is.
// Importance is a scalar per bin (the largest colour channel of the reflectance). Made for one
// importance solve by TransportExtension::MakeDirectionalAdjoint(); not thread-safe.
class DirectionalAdjoint {
  public:
    virtual ~DirectionalAdjoint() = default;
    // Whether element `node` keeps directional radiance (its importance has directions).
    virtual bool IsDirectional(NodeId node) const = 0;
    // Direct importance from the camera: `density` (per unit area) on the radiance leaf
    // element `leaf` sends toward unit world direction `toward_eye`.
    virtual void AddDirect(NodeId leaf, const Vec3& toward_eye, double density) = 0;
    // Start of a sweep: from the current importance, what each directional element passes back
    // per unit of irradiance by the direction it arrives from.
    virtual void BeginSweep() = 0;
    // Importance per unit irradiance arriving at directional element `node` from unit world
    // direction `toward_source`, through its directional reflection only (ρ_d ψ of its B is
    // the caller's). For the module's own links use LinkReceiverImportance().
    virtual double ReceiverImportance(NodeId node, const Vec3& toward_source) const = 0;
    // The same for the module's own link `links()[link_index]`, with the direction the forward
    // transfer bins its light by.
    virtual double LinkReceiverImportance(std::size_t link_index) const = 0;
    // The same for light of unknown direction (a cosine-weighted mean over directions).
    virtual double MeanReceiverImportance(NodeId node) const = 0;
    // The module's own link `links()[link_index]`: `importance` (the link's coupling × its
    // receiver's area × the importance the receiver passes back) on the radiance, as a
    // radiosity, that its directional source sends toward the receiver.
    virtual void GatherAtSource(std::size_t link_index, double importance) = 0;
    // Another module's link read directional element `node`'s radiance toward unit world
    // direction `direction` (OutgoingRadiance()): `importance` on that radiance.
    virtual void GatherToward(NodeId node, const Vec3& direction, double importance) = 0;
    // Another module's links read directional element `node`'s radiance in directions they do
    // not say: `importance` spread over its directions by their projected solid angle.
    virtual void GatherUniform(NodeId node, double importance) = 0;
    // End of a sweep: push-pull of what was gathered over the element trees. Returns the
    // largest change of a bin's importance and the largest importance a bin has from links,
    // both in the units of BinWeights() (× mean), comparable with the importance of B.
    virtual std::pair<double, double> EndSweep() = 0;
    // Σ_bins ψ of element `node` (0 when not directional): how much the camera cares about
    // its radiance in any direction, comparable with the importance density of B.
    virtual double TotalImportance(NodeId node) const = 0;
    // Per direction (bin) of every directional element, in the module's own layout: its
    // importance density relative to `mean` and to the bin's share π / ∫cosθ dω of the
    // directions, so that importance spread over directions like cosθ weighs each bin as its
    // element's TotalImportance() / mean (ImportanceWeights::directional, unclamped).
    virtual std::vector<float> BinWeights(double mean) const = 0;
};

class TransportExtension {
  public:
    virtual ~TransportExtension() = default;
    virtual std::string_view name() const = 0;
    // The kind the refiner gives this module's links.
    virtual LinkKind link_kind() const = 0;

    // --- refinement -------------------------------------------------------------------------
    // Element ← element pairs this module transports itself (e.g. links touching a glossy
    // surface); they get link_kind() and a transfer record, and the refiner writes the basis
    // coupling block into the first floats of the record before calling Coupling(). The
    // default claims none.
    virtual bool ClaimsElementLink(const RadiositySystem& system, NodeId receiver,
                                   NodeId source) const {
        (void)system, (void)receiver, (void)source;
        return false;
    }
    // True for the module that adds nodes of its own (clusters): links with a module node at
    // either end are its links.
    virtual bool OwnsModuleNodes() const { return false; }
    // Starting pairs of the initial linking replacing all pairs of input surfaces (e.g. the
    // root cluster's self-link); empty (the default) keeps the core's pairs.
    virtual std::vector<std::pair<NodeId, NodeId>> InitialPairs(
        const RadiositySystem& system) const {
        (void)system;
        return {};
    }
    // Wraps the element oracle into one that also judges module links, normalizing their
    // errors with `norm` as the element oracle does.
    virtual std::unique_ptr<Oracle> WrapOracle(std::unique_ptr<Oracle> element_oracle,
                                               ErrorNorm norm) const = 0;
    // Cheap culling of a module link: false when no light can pass (e.g. a cluster entirely
    // behind a receiver element's plane). Must be thread-safe.
    virtual bool CanExchange(const RadiositySystem& system, NodeId receiver,
                             NodeId source) const = 0;
    // Estimated unoccluded fraction of a module link; adds the rays it cast to `rays`.
    // Must be thread-safe.
    virtual float EstimateVisibility(const RadiositySystem& system, const Visibility& visibility,
                                     NodeId receiver, NodeId source, int ray_budget,
                                     std::uint64_t seed, std::uint64_t* rays) const = 0;
    // Floats of a module link's transfer record in the coupling pool.
    virtual std::size_t RecordSize() const = 0;
    // Fills a module link's transfer record. Must be thread-safe.
    virtual void Coupling(const RadiositySystem& system, NodeId receiver, NodeId source,
                          float visibility, std::span<float> record) const = 0;
    // Whether the record Coupling() just filled is not to be trusted (a sampled transfer whose
    // form factor exceeds what any geometry allows): the refiner then splits the pair if it
    // can, whatever the oracle said. Must be thread-safe.
    virtual bool CouplingUnreliable(const RadiositySystem& system, NodeId receiver, NodeId source,
                                    std::span<const float> record) const {
        (void)system, (void)receiver, (void)source, (void)record;
        return false;
    }

    // --- solve ------------------------------------------------------------------------------
    // Called once before each Gather over all links (the link set may have changed).
    virtual void BeginGather(const RadiositySystem& system) = 0;
    // Transfer across module link `links()[link_index]`. Element receivers: adds to
    // `gathered` (the receiver's E coefficients). Module receivers: the extension keeps what
    // it needs for ReceivedIrradiance. Thread-safe for distinct receivers.
    virtual void Gather(const RadiositySystem& system, std::size_t link_index,
                        std::span<float> gathered) const = 0;
    // Irradiance coefficients the module nodes above input surface `surface` pass down to it
    // (the surface root's `down` in PushPull), written (not added) into `down`.
    // The default passes nothing.
    virtual void ReceivedIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                    std::span<float> down) const {
        (void)system, (void)surface;
        std::fill(down.begin(), down.end(), 0.0f);
    }
    // The same irradiance by direction (appended to `out`), for receivers that reflect
    // directionally; the default has none.
    virtual void DirectionalIrradiance(const RadiositySystem& system, std::uint32_t surface,
                                       std::vector<IncomingIrradiance>& out) const {
        (void)system, (void)surface, (void)out;
    }
    // Another module's Gather delivered `irradiance` from direction `toward_source` to element
    // `element` (already added to its E): an extension with directional receivers bins it.
    // Called between BeginGather() and Pull(); thread-safe for distinct elements.
    virtual void ReceiveDirectional(const RadiositySystem& system, NodeId element,
                                    const Vec3& toward_source, const Rgb& irradiance) const {
        (void)system, (void)element, (void)toward_source, (void)irradiance;
    }
    // After the surface trees' push-pull: refreshes the module nodes' radiosity and returns
    // the largest change of a radiosity the module solves for itself (π·L for directional
    // radiance; 0 when it only aggregates the surfaces'), which joins the convergence test. Module
    // storage written by Gather for receivers is written only between BeginGather() and
    // Pull(); a Gather outside that bracket (the final gather's plan) only adds to `gathered`.
    virtual double Pull(RadiositySystem& system) = 0;
    // After each multigrid pass's solve: a module with an adaptive representation of its own
    // (the directional Haar trees of glossy radiance) refines it wherever the solution just
    // found shows a truncation error above `eps` (normalized with `norm`, scaled by the
    // receiver's importance when `importance` is set) and returns how many coefficients it
    // added; after the last pass the solver iterates again while any were. The default adds
    // none.
    virtual std::size_t RefineRepresentation(RadiositySystem& system, double eps, ErrorNorm norm,
                                             const ImportanceOracle* importance) {
        (void)system, (void)eps, (void)norm, (void)importance;
        return 0;
    }
    // RadiositySystem::ResetToEmission(): drop whatever the module gathered (before Pull()).
    virtual void ResetToEmission(RadiositySystem& system) { (void)system; }
    // Whether the module keeps directional radiance on surfaces (OutgoingRadiance() and the
    // hooks below it may be non-zero); the system skips those hooks when no module does.
    virtual bool HasDirectionalRadiance() const { return false; }
    // Directional radiance element `node` leaves toward unit world direction `direction`
    // beyond the diffuse part B/π (W/(m² sr)); zero for modules without one.
    virtual Rgb OutgoingRadiance(const RadiositySystem& system, NodeId node,
                                 const Vec3& direction) const {
        (void)system, (void)node, (void)direction;
        return {};
    }
    // A bound on OutgoingRadiance() of `node` over all directions (largest channel); for a
    // module node, on DirectionalIntensity() per unit of its area.
    virtual float MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const {
        (void)system, (void)node;
        return 0;
    }
    // Module node `node` (a cluster): the radiant intensity (W/sr per channel) its surfaces
    // send toward unit world direction `direction` beyond their diffuse part, which the node
    // module computes from B itself (the glossy part, aggregated by this extension).
    virtual Rgb DirectionalIntensity(const RadiositySystem& system, NodeId node,
                                     const Vec3& direction) const {
        (void)system, (void)node, (void)direction;
        return {};
    }
    // How much more than its diffuse ρ a node's surfaces may reflect into one direction, as a
    // reflectance (π·f beyond ρ_d), for light spread over `angular_size` radians: 0 for
    // diffuse surfaces. Oracles of other modules add it to ρ at glossy receivers.
    virtual double DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                          double angular_size) const {
        (void)system, (void)node, (void)angular_size;
        return 0;
    }
    // The fraction of irradiance element `node` may reflect into the module's directional
    // radiance beyond its diffuse ρ (a glossy lobe's albedo), per channel, which the element
    // oracles add to ρ (RadiositySystem::LinkBrightness()); zero by default.
    virtual Rgb DirectionalAlbedo(const RadiositySystem& system, NodeId node) const {
        (void)system, (void)node;
        return {};
    }
    // The coupling of module link `links()[link_index]` for a uniform unit radiosity at its
    // source: the irradiance its receiver gets, averaged over the receiver's area (the form
    // factor from receiver to source), which the importance adjoint follows backward. The
    // default reads the first float of the record (a claimed element link's basis block).
    virtual double LinkCoupling(const RadiositySystem& system, std::size_t link_index) const;
    // The adjoint of this module's transfer for one importance solve. A module that owns
    // module nodes must provide one (the importance solve refuses one that does not); the
    // default has none.
    virtual std::unique_ptr<ModuleAdjoint> MakeAdjoint(const RadiositySystem& system) const {
        (void)system;
        return nullptr;
    }
    // The adjoint of this module's directional radiance (HasDirectionalRadiance()) for one
    // importance solve. A module with directional radiance must provide one (the importance
    // solve refuses one that does not); the default has none.
    virtual std::unique_ptr<DirectionalAdjoint> MakeDirectionalAdjoint(
        const RadiositySystem& system) const {
        (void)system;
        return nullptr;
    }
    // The direction module link `links()[link_index]` carries light along, from its source
    // toward its receiver (the one its source's OutgoingRadiance() is read in); false when
    // the module cannot say.
    virtual bool LinkDirection(const RadiositySystem& system, std::size_t link_index,
                               Vec3* source_to_receiver) const {
        (void)system, (void)link_index, (void)source_to_receiver;
        return false;
    }
    // The irradiance module link `links()[link_index]` delivers to its element receiver and the
    // direction it comes from (the final gather's view of a link it does not re-integrate);
    // false when the module cannot say.
    virtual bool LinkIrradiance(const RadiositySystem& system, std::size_t link_index,
                                IncomingIrradiance* out) const {
        (void)system, (void)link_index, (void)out;
        return false;
    }

    // --- accounting -------------------------------------------------------------------------
    virtual std::size_t MemoryBytes() const = 0;
};

}  // namespace wavelux
