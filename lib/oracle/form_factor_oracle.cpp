#include "oracle/form_factor_oracle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "solver/system.h"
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
double MaxCosine(const Vec3& from, const Vec3& normal, const ElementShape& to, const Vec3& to_centroid) {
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

DiscEstimate EstimateDiscFormFactor(const RadiositySystem& system, NodeId receiver,
                                    NodeId source) {
    const Hierarchy& h = system.hierarchy();
    const ElementShape& r = h.shape(receiver);
    const ElementShape& s = h.shape(source);
    const Vec3 cr = Centroid(r), cs = Centroid(s);
    const double dist2 = LengthSquared(cs - cr);
    const double cos_r = MaxCosine(cr, Vec3(r.normal), s, cs);
    const double cos_s = MaxCosine(cs, Vec3(s.normal), r, cr);
    const double ar = h.node(receiver).area, as = h.node(source).area;
    const double pi_d2 = std::numbers::pi * dist2;
    DiscEstimate e;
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
    const Hierarchy& h = system.hierarchy();
    const Rgb& rho = system.Reflectance(h.Surface(receiver));
    const Rgb bs = system.solution().Average(source);
    double worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(rho[c]) * double(bs[c]));
    const double norm = std::max(1e-30, double(system.MaxEmittedRadiosity()));
    return {f.Max() * worst / norm, f.f_sr > f.f_rs ? SplitEnd::Receiver : SplitEnd::Source};
}

std::unique_ptr<Oracle> MakeOracle(std::string_view name) {
    if (name == "bf") return std::make_unique<BrightnessOracle>();
    if (name == "ff") return std::make_unique<FormFactorOracle>();
    throw SettingsError("unknown oracle '" + std::string(name) + "' (available: bf, ff)");
}

}  // namespace wavelux
