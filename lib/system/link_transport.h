#pragma once
// LinkTransport: what one kind of link does. The refiner, Gather, the final gather and the
// importance solve ask a link's transport, found in RadiositySystem's table by the link's
// LinkKind, and never test the kind themselves. The core's element ← element transport
// (system/element_transport.h) is one entry; modules add theirs (clusters, glossy radiance).
//
// Refinement of a candidate pair r ← s of this kind: CanExchange() culls it; after the
// oracle accepts it, EstimateVisibility() measures the unoccluded fraction and Couple() writes the
// transfer record (RecordSize() floats in the link store's coupling pool); Unreliable() may
// veto a record, and the refiner then splits the pair whatever the oracle said.
// Solve: Gather() adds the transfer of a run of links into one receiver to its E. Views for
// consumers that do not evaluate the transfer themselves: UnitCoupling(), Direction(),
// Irradiance(). The importance solve runs the transpose of Gather through the module's
// LinkAdjoint (system/module.h: ModuleAdjoint).

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "geometry/vec.h"
#include "hierarchy/node.h"
#include "kernel/quadrature.h"
#include "link/link.h"
#include "util/rgb.h"

namespace wavelux {

class Oracle;
class RadiositySystem;
class Visibility;
struct ImportanceField;
enum class ErrorNorm : std::uint8_t;

// Irradiance (in radiosity units, before reflection) arriving from one direction.
struct IncomingIrradiance {
    Vec3 toward_source;  // unit world direction from the receiver toward the light
    Rgb irradiance;
};

// What EstimateVisibility() leaves for Couple() of the same pair (per refiner thread): the element
// transport's receiver quadrature points and the visible fraction from each one's cell.
struct LinkSampling {
    std::vector<QuadraturePoint> points;
    std::vector<float> fractions;
    std::uint64_t rays = 0;  // shadow rays the last EstimateVisibility() cast
};

class LinkTransport {
  public:
    virtual ~LinkTransport() = default;
    virtual LinkKind kind() const = 0;

    // --- refinement (every method must be thread-safe) ------------------------------------
    // Element ← element pairs this transport takes from the core's element transport (e.g.
    // pairs touching a glossy surface). Pairs with a module node belong to the node module's
    // transport. The default claims none.
    virtual bool ClaimsElementPair(const RadiositySystem& system, NodeId receiver,
                                   NodeId source) const {
        (void)system, (void)receiver, (void)source;
        return false;
    }
    // The oracle judging this kind's links, given the element oracle (which it may consult);
    // null (the default) judges them by the element oracle itself.
    virtual std::unique_ptr<Oracle> MakeOracle(const Oracle& element_oracle, ErrorNorm norm) const;
    // Floats of a record in the coupling pool.
    virtual std::size_t RecordSize() const = 0;
    // Cheap culling: false when no light can pass (back-to-back, behind a plane).
    virtual bool CanExchange(const RadiositySystem& system, NodeId receiver,
                             NodeId source) const = 0;
    // Estimated unoccluded fraction of receiver ← source from about `rays` shadow rays drawn
    // from `seed`; leaves what Couple() needs in `sampling` and sets sampling.rays to the
    // rays it cast.
    virtual float EstimateVisibility(const RadiositySystem& system, const Visibility& visibility,
                                     NodeId receiver, NodeId source, int rays, std::uint64_t seed,
                                     LinkSampling& sampling) const = 0;
    // Writes the transfer record of an accepted pair (visible fraction `visibility` > 0, from
    // the EstimateVisibility() call that filled `sampling`, or a kept link's).
    virtual void Couple(const RadiositySystem& system, NodeId receiver, NodeId source,
                        float visibility, const LinkSampling& sampling,
                        std::span<float> record) const = 0;
    // Whether a record Couple() just wrote is not to be trusted (a sampled transfer beyond
    // what any geometry allows); the refiner then splits the pair if it can.
    virtual bool Unreliable(const RadiositySystem& system, NodeId receiver, NodeId source,
                            std::span<const float> record) const {
        (void)system, (void)receiver, (void)source, (void)record;
        return false;
    }
    // Whether a pair no shadow ray got through is kept with a zero record (flagged
    // kLinkOccluded) rather than dropped: for the final gather to re-test per pixel, or for
    // re-refinement to re-open once its source is bright.
    virtual bool KeepsOccluded(const RadiositySystem& system, NodeId receiver,
                               NodeId source) const = 0;
    // Whether re-refinement re-tests a kept occluded link with more rays before judging it.
    virtual bool RetestsOccluded() const { return false; }

    // --- solve ------------------------------------------------------------------------------
    // Adds the transfer across links()[first, first + count), all into one receiver, to
    // `gathered` (the receiver's E coefficients; a module receiver's transport may keep it
    // itself). Thread-safe for distinct receivers.
    virtual void Gather(const RadiositySystem& system, std::size_t first, std::size_t count,
                        std::span<float> gathered) const = 0;

    // --- views ------------------------------------------------------------------------------
    // The coupling of link `links()[index]` for a uniform unit radiosity at its source: the
    // irradiance its receiver gets, averaged over the receiver's area (the form factor from
    // receiver to source).
    virtual double UnitCoupling(const RadiositySystem& system, std::size_t index) const = 0;
    // The irradiance link `links()[index]` delivers to its element receiver and the direction
    // it comes from, for the final gather's view of links it does not re-integrate; false when
    // the transport leaves the link to re-integration (element sources).
    virtual bool Irradiance(const RadiositySystem& system, std::size_t index,
                            IncomingIrradiance* out) const {
        (void)system, (void)index, (void)out;
        return false;
    }
};

}  // namespace wavelux
