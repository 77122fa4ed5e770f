#pragma once
// DirectionalRadiance: the role of a module that keeps radiance by direction on elements
// (glossy surfaces) beyond the core's diffuse B. It is where other modules meet it: a cluster
// link's source sends B/π plus OutgoingRadiance() (element) or DirectionalIntensity() (a
// module node over glossy surfaces), and a module delivering light to an element hands it to
// ReceiveDirectional() so the directional receiver can bin it by direction. These are
// Christensen's Ω-links, with no code of either module in the other. At most one module of a
// system plays this role.

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "geometry/vec.h"
#include "hierarchy/node.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;

class DirectionalRadiance {
  public:
    virtual ~DirectionalRadiance() = default;
    // Whether input surface `surface` keeps directional radiance.
    virtual bool IsDirectional(std::uint32_t surface) const = 0;
    // Directional radiance element `node` leaves toward unit world direction `direction`
    // beyond the diffuse part B/π (W/(m² sr)); zero for diffuse surfaces.
    virtual Rgb OutgoingRadiance(const RadiositySystem& system, NodeId node,
                                 const Vec3& direction) const = 0;
    // A bound on OutgoingRadiance() of `node` over all directions (largest channel); for a
    // module node, on DirectionalIntensity() per unit of its area.
    virtual float MaxOutgoingRadiance(const RadiositySystem& system, NodeId node) const = 0;
    // Module node `node` (a cluster): the radiant intensity (W/sr per channel) its surfaces
    // send toward unit world direction `direction` beyond their diffuse part.
    virtual Rgb DirectionalIntensity(const RadiositySystem& system, NodeId node,
                                     const Vec3& direction) const = 0;
    // How much more than its diffuse ρ a node's surfaces may reflect into one direction, as a
    // reflectance (π·f beyond ρ_d), for light spread over `angular_size` radians.
    virtual double DirectionalReflectance(const RadiositySystem& system, NodeId node,
                                          double angular_size) const = 0;
    // The fraction of irradiance element `node` may reflect into its directional radiance
    // beyond ρ_d (a lobe's albedo), per channel.
    virtual Rgb DirectionalAlbedo(const RadiositySystem& system, NodeId node) const = 0;
    // Another module's Gather delivered `irradiance` from direction `toward_source` to element
    // `element` (already added to its E). Called between Module::BeginGather() and Pull();
    // thread-safe for distinct elements.
    virtual void ReceiveDirectional(const RadiositySystem& system, NodeId element,
                                    const Vec3& toward_source, const Rgb& irradiance) const = 0;
};

// The adjoint of a module's directional radiance for one importance solve, followed beside
// the importance of B: a directional element's importance is a density per unit area on each
// of its directions (bins), such that the camera measures Σ_elements A Σ_bins ψ(bin) π L(bin).
// It flows back through the module's reflection (light arriving from a direction passes back
// the importance of the directions it is reflected into) and through the radiance links read,
// and is pushed and pulled over the element trees as the radiance is. Importance is a scalar
// per bin (the largest colour channel of the reflectance). Not thread-safe.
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
    // direction `toward_source`, through its directional reflection only (0 elsewhere).
    virtual double ReceiverImportance(NodeId node, const Vec3& toward_source) const = 0;
    // The same for light of unknown direction (a cosine-weighted mean over directions).
    virtual double MeanReceiverImportance(NodeId node) const = 0;
    // A link read directional element `node`'s OutgoingRadiance() toward unit world direction
    // `direction`: `importance` on that radiance, as a radiosity.
    virtual void GatherToward(NodeId node, const Vec3& direction, double importance) = 0;
    // Links read directional element `node`'s radiance in directions they do not say:
    // `importance` spread over its directions by their projected solid angle.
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
    // directions (ImportanceWeights::directional, unclamped).
    virtual std::vector<float> BinWeights(double mean) const = 0;
};

}  // namespace wavelux
