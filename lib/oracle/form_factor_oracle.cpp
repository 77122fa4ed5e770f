#include "oracle/form_factor_oracle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "kernel/kernel.h"
#include "system/radiosity_system.h"
#include "util/error.h"

namespace wavelux {
namespace {
Vec3 Centroid(const ElementShape& s) {
    Vec3 c{};
    for (int i = 0; i < s.count; ++i) c += Vec3(s.v[i]);
    return c / double(s.count);
}
}  // namespace

// Largest cosine between `normal` at `from` and the directions to the vertices and centroid
// of `to`: an upper bound of the cosine over the other element that stays useful for large,
// adjacent elements whose centroids lie behind each other's planes.
double MaxCosine(const Vec3& from, const Vec3& normal, const ElementShape& to,
                 const Vec3& to_centroid) {
    double best = -1;
    auto consider = [&](const Vec3& p) {
        const Vec3 d = p - from;
        const double l = Length(d);
        if (l > 0) best = std::max(best, Dot(normal, d) / l);
    };
    consider(to_centroid);
    for (int i = 0; i < to.count; ++i) consider(Vec3(to.v[i]));
    return std::clamp(best, kMinCosine, 1.0);
}

DiscEstimate EstimateDiscFormFactor(const RadiositySystem& system, NodeId receiver, NodeId source) {
    const Hierarchy& h = system.hierarchy();
    const ElementShape& r = h.shape(receiver);
    const ElementShape& s = h.shape(source);
    const Vec3 cr = Centroid(r), cs = Centroid(s);
    const double dist2 = LengthSquared(cs - cr);
    const double cos_r = MaxCosine(cr, Vec3(r.normal), s, cs);
    const double cos_s = MaxCosine(cs, Vec3(s.normal), r, cr);
    const double ar = h.node(receiver).area, as = h.node(source).area;
    DiscEstimate e;
    if (s.count == 2) {
        // Flatland: the on-axis form factor of a segment of length L at distance d,
        // L / √(4d² + L²) (exact on the axis, at most 1), times the cosine bounds.
        const double d2 = 4 * dist2;
        e.f_rs = as * cos_r * cos_s / std::sqrt(d2 + as * as);
        e.f_sr = ar * cos_r * cos_s / std::sqrt(d2 + ar * ar);
        return e;
    }
    const double pi_d2 = std::numbers::pi * dist2;
    e.f_rs = as * cos_r * cos_s / (pi_d2 + as);
    e.f_sr = ar * cos_r * cos_s / (pi_d2 + ar);
    return e;
}

OracleEstimate FormFactorOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                          NodeId source) const {
    const DiscEstimate f = EstimateDiscFormFactor(system, receiver, source);
    return {f.Max(), f.f_sr > f.f_rs ? SplitEnd::Receiver : SplitEnd::Source};
}

OracleEstimate BrightnessOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                          NodeId source) const {
    const DiscEstimate f = EstimateDiscFormFactor(system, receiver, source);
    const double worst = system.LinkBrightness(receiver, source);
    return {NormalizeError(system, receiver, f.Max() * worst, norm_),
            f.f_sr > f.f_rs ? SplitEnd::Receiver : SplitEnd::Source};
}

namespace {
// Lambert's form factor from the corners and centre of `from` to polygon `to`: min, max, mean.
struct Spread {
    double lo = 1e300, hi = 0, mean = 0;
};
Spread PointFormFactors(const ElementShape& from, const Polygon& to) {
    Spread s;
    const Vec3 n(from.normal);
    Vec3 c{};
    for (int i = 0; i < from.count; ++i) c += Vec3(from.v[i]);
    c = c / double(from.count);
    double sum = 0;
    for (int i = 0; i <= from.count; ++i) {
        const Vec3 p = i < from.count ? Vec3(from.v[i]) : c;
        const double f = PointToPolygonFormFactor(p, n, to);
        s.lo = std::min(s.lo, f);
        s.hi = std::max(s.hi, f);
        sum += f;
    }
    s.mean = sum / double(from.count + 1);
    return s;
}
}  // namespace

OracleEstimate KernelVariationOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                               NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    const double worst = system.LinkBrightness(receiver, source);
    if (worst <= 0) return {0, SplitEnd::Receiver};
    const Spread at_r = PointFormFactors(h.shape(receiver), h.shape(source).ToPolygon());
    const Spread at_s = PointFormFactors(h.shape(source), h.shape(receiver).ToPolygon());
    const double err_r = at_r.hi - at_r.lo;
    const double err_s = at_s.mean > 0 ? at_r.mean * (at_s.hi - at_s.lo) / at_s.mean : 0;
    return {NormalizeError(system, receiver, std::max(err_r, err_s) * worst, norm_),
            err_r >= err_s ? SplitEnd::Receiver : SplitEnd::Source};
}

}  // namespace wavelux
