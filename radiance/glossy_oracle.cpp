#include "radiance/glossy_oracle.h"

#include <algorithm>
#include <cmath>

#include "radiance/glossy_transport.h"
#include "system/radiosity_system.h"
#include "util/math.h"

namespace wavelux {

OracleEstimate GlossyOracle::Estimate(const RadiositySystem& system, NodeId r, NodeId s) const {
    OracleEstimate est = base_.Estimate(system, r, s);
    const Hierarchy& h = system.hierarchy();
    const std::uint32_t sr = h.Surface(r), ss = h.Surface(s);
    const Polygon rp = h.shape(r).ToPolygon(), sp = h.shape(s).ToPolygon();
    const double d2 = std::max(1e-30, LengthSquared(rp.Centroid() - sp.Centroid()));
    const double ar = h.node(r).area, as = h.node(s).area;
    const double spread = (std::sqrt(ar) + std::sqrt(as)) / std::sqrt(d2);
    const double ff = std::min(1.0, as / (kPi * d2));
    const double bs = system.solution().Average(s).Max();
    // The source's glossy light as a radiosity, its brightest bin; a sharp lobe's scaled to
    // the peak the oracle weighs it by (GlossyTransport::OracleRadianceScale()).
    const double ls = kPi * transport_.MaxRadiance(s) * transport_.OracleRadianceScale(ss);
    // What the receiver's lobe makes of the link's light: its peak, or for a sharp lobe, which
    // the final gather traces where it is seen, its reflectance: the solve carries only where
    // the sharp lobe's power goes.
    const double peak = transport_.IsSharp(sr) ? transport_.brdf(sr).glossy().Max()
                                               : transport_.PeakReflectance(sr);
    double error = 0;
    if (transport_.IsGlossy(sr))
        error += peak * (bs + ls) * ff * std::min(1.0, spread / transport_.LobeWidth(sr));
    if (transport_.IsGlossy(ss))
        error += system.Reflectance(sr).Max() * ls * ff *
                 std::min(1.0, spread / transport_.LobeWidth(ss));
    const double normalized = NormalizeError(system, r, error, norm_);
    if (normalized > est.error) {
        est.error = normalized;
        est.preferred = ar >= as ? SplitEnd::Receiver : SplitEnd::Source;
    }
    return est;
}

double GlossyOracle::PartiallyVisibleError(const RadiositySystem& system, NodeId r, NodeId s,
                                           const OracleEstimate& estimate,
                                           double visibility) const {
    return base_.PartiallyVisibleError(system, r, s, estimate, visibility);
}

}  // namespace wavelux
