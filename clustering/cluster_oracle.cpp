#include "clustering/cluster_oracle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "clustering/cluster_transport.h"
#include "system/directional_radiance.h"
#include "system/radiosity_system.h"

namespace wavelux {
namespace {
constexpr double kSpreadAngle = 0.25;  // radians: the angular size at which the bound doubles
}  // namespace

double BoxDistanceSquared(const Bounds3& a, const Bounds3& b) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) {
        const double gap = std::max({0.0, a.lo[i] - b.hi[i], b.lo[i] - a.hi[i]});
        d2 += gap * gap;
    }
    return d2;
}

ClusterOracle::ClusterOracle(const ClusterTransport& transport, ErrorNorm norm)
    : transport_(transport), norm_(norm) {}

double CosineBound(const Vec3& normal, const Bounds3& from, const Bounds3& to) {
    // Every direction from a point of `from` to a point of `to` lies within angle
    // asin(R/|c|) of c = centre(to) − centre(from), R the sum of the boxes' half diagonals.
    const Vec3 c = to.Center() - from.Center();
    const double len = Length(c);
    const double radius = 0.5 * (Length(to.Diagonal()) + Length(from.Diagonal()));
    if (!(len > radius)) return 1;
    const double theta = std::acos(std::clamp(Dot(normal, c) / len, -1.0, 1.0));
    const double slack = std::asin(radius / len);
    if (theta <= slack) return 1;
    return std::max(0.0, std::cos(theta - slack));
}

OracleEstimate ClusterOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                       NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    const bool re = h.IsElement(receiver), se = h.IsElement(source);
    OracleEstimate e;
    const double ar = h.node(receiver).area, as = h.node(source).area;
    if (!re && !se)
        e.preferred = ar >= as ? SplitEnd::Receiver : SplitEnd::Source;
    else if (re)
        e.preferred = ar > as ? SplitEnd::Receiver : SplitEnd::Source;
    else
        e.preferred = as > ar ? SplitEnd::Source : SplitEnd::Receiver;
    const Bounds3 br = transport_.NodeBounds(system, receiver);
    const Bounds3 bs = transport_.NodeBounds(system, source);
    const double size = Length(br.Diagonal()) + Length(bs.Diagonal());
    const double dc2 = LengthSquared(transport_.NodeCentre(system, receiver) -
                                     transport_.NodeCentre(system, source));
    // A glossy receiver reflects the link's light into a lobe: its peak reflectance counts
    // as far as the lobe is narrower than the spread of directions the link lumps together.
    const DirectionalRadiance* directional = system.directional();
    const double rho = transport_.ReflectanceBound(system, receiver) +
                       (directional ? directional->DirectionalReflectance(
                                          system, receiver, size / std::sqrt(std::max(dc2, 1e-300)))
                                    : 0.0);
    const double intensity = transport_.PowerBound(system, source) / std::numbers::pi;
    if (!(rho > 0) || !(intensity > 0)) return e;  // nothing to carry: error 0
    const double d2 = BoxDistanceSquared(br, bs);
    if (!(d2 > 0)) {
        e.error = 1e30;  // touching ends: always refine
        return e;
    }
    // The transfer is evaluated along one direction: scale the bound up by how wide the pair
    // is seen from each other, α = (diagonal_r + diagonal_s) / centre distance, so links
    // whose direction is ill-defined (a large source over a cluster, neighbours) refine even
    // when they carry little light.
    const double spread = size * size / std::max(dc2, 1e-300) / (kSpreadAngle * kSpreadAngle);
    // α-type orientation bound: an element end contributes at most the largest cosine between
    // its normal and the directions to the other end's box (a cluster end's stays 1).
    double cosines = 1;
    if (re) cosines *= CosineBound(Vec3(h.shape(receiver).normal), br, bs);
    if (se) cosines *= CosineBound(Vec3(h.shape(source).normal), bs, br);
    // The isotropic model's ΣA/4 misstates a cluster's projected area by up to its anisotropy
    // (a flat cluster: from 0 behind it to 4× in front): that error scales the bound too.
    const double model =
        1 + transport_.ModelError(system, receiver) + transport_.ModelError(system, source);
    e.error = NormalizeError(system, receiver,
                             rho * intensity * cosines / d2 * (1 + spread) * model, norm_);
    return e;
}

double ClusterOracle::PartiallyVisibleError(const RadiositySystem& system, NodeId receiver,
                                            NodeId source, const OracleEstimate& estimate,
                                            double visibility) const {
    (void)system, (void)receiver, (void)source;
    // A partly occluded cluster link spreads one visible fraction over surfaces that are
    // occluded to different degrees; that misplaces at most the light it carries, the bound
    // times the visible fraction, so it refines while that is above ε. The volume model
    // instead accepts the transmittance as the cluster's transfer.
    if (transport_.settings().visibility == ClusterVisibility::Volume) return 0;
    return estimate.error * visibility;
}

}  // namespace wavelux
