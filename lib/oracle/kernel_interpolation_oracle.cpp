#include "oracle/kernel_interpolation_oracle.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "basis/source_coupling.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "oracle/form_factor_oracle.h"
#include "system/radiosity_system.h"

namespace wavelux {
namespace {

constexpr int kMaxSize = 9;

double PointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double len2 = LengthSquared(ab);
    const double t = len2 > 0 ? std::clamp(Dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return Length(p - (a + ab * t));
}

// Test points: corners, edge midpoints and centre, in element parameters (segments: the end
// points, midpoint and quarter points).
std::span<const std::array<double, 2>> TestPoints(int count) {
    static constexpr std::array<std::array<double, 2>, 9> kQuad = {
        {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}, {0.5, 0.5}}};
    static constexpr std::array<std::array<double, 2>, 7> kTri = {
        {{0, 0}, {1, 0}, {0, 1}, {0.5, 0}, {0.5, 0.5}, {0, 0.5}, {1.0 / 3, 1.0 / 3}}};
    static constexpr std::array<std::array<double, 2>, 5> kSegment = {
        {{0, 0}, {1, 0}, {0.5, 0}, {0.25, 0}, {0.75, 0}}};
    if (count == 2) return kSegment;
    if (count == 3) return kTri;
    return kQuad;
}

// Largest deviation of `f` at the test points from its projection onto the element's basis,
// given f at the element's rule points (weights w, parameters u, v). `channels` functions.
template <class F>
void ProjectionResidual(const Basis& basis, const Polygon& element,
                        std::span<const QuadraturePoint> rule, const double* f_at_rule,
                        int channels, F&& f_at, double* residual) {
    const int used = basis.FunctionCount(element.count);
    double wsum = 0;
    for (const QuadraturePoint& q : rule) wsum += q.w;
    double coeff[3][kMaxSize] = {};
    double phi[kMaxSize];
    for (std::size_t q = 0; q < rule.size(); ++q) {
        basis.Values(element.count, rule[q].u, rule[q].v, phi);
        const double w = rule[q].w / wsum;
        for (int c = 0; c < channels; ++c)
            for (int i = 0; i < used; ++i) coeff[c][i] += w * phi[i] * f_at_rule[q * 3 + c];
    }
    for (int c = 0; c < channels; ++c) residual[c] = 0;
    double value[3];
    for (const auto& uv : TestPoints(element.count)) {
        f_at(element.At(uv[0], uv[1]), value);
        basis.Values(element.count, uv[0], uv[1], phi);
        for (int c = 0; c < channels; ++c) {
            double approx = 0;
            for (int i = 0; i < used; ++i) approx += coeff[c][i] * phi[i];
            residual[c] = std::max(residual[c], std::abs(value[c] - approx));
        }
    }
}

}  // namespace

bool ElementsTouch(const Polygon& a, const Polygon& b) {
    const double tol = 1e-6 * std::max(a.Radius(), b.Radius());
    auto near_boundary = [&](const Polygon& from, const Polygon& to) {
        for (int i = 0; i < from.count; ++i)
            for (int e = 0; e < to.count; ++e)
                if (PointSegmentDistance(from.v[std::size_t(i)], to.v[std::size_t(e)],
                                         to.v[std::size_t((e + 1) % to.count)]) <= tol)
                    return true;
        return false;
    };
    return near_boundary(a, b) || near_boundary(b, a);
}

namespace {
double BrightnessBound(const RadiositySystem& system, NodeId receiver, NodeId source,
                       DiscEstimate* disc) {
    *disc = EstimateDiscFormFactor(system, receiver, source);
    return disc->Max() * system.LinkBrightness(receiver, source);
}
}  // namespace

double KernelInterpolationOracle::PartiallyVisibleError(const RadiositySystem& system,
                                                        NodeId receiver, NodeId source,
                                                        const OracleEstimate&, double) const {
    DiscEstimate disc;
    return NormalizeError(system, receiver, BrightnessBound(system, receiver, source, &disc),
                          norm_);
}

OracleEstimate KernelInterpolationOracle::Estimate(const RadiositySystem& system, NodeId receiver,
                                                   NodeId source) const {
    const Hierarchy& h = system.hierarchy();
    const Solution& sol = system.solution();
    const Rgb& rho = system.Reflectance(h.Surface(receiver));
    const Rgb avg = sol.Average(source);
    // ρ_d B_s, and with directional radiance what the link's light is worth in all (≥ it).
    double diffuse = 0;
    for (int c = 0; c < 3; ++c)
        diffuse = std::max(diffuse, double(rho[c]) * std::max(0.0f, avg[c]));
    const double worst = system.LinkBrightness(receiver, source);
    if (worst <= 0) return {0, SplitEnd::Receiver};
    const Polygon rp = h.shape(receiver).ToPolygon();
    const Polygon sp = h.shape(source).ToPolygon();
    // Touching elements, or light the diffuse transfer below does not see at all: the bound.
    if (ElementsTouch(rp, sp) || !(diffuse > 0)) {
        DiscEstimate f;
        const double bound = BrightnessBound(system, receiver, source, &f);
        return {NormalizeError(system, receiver, bound, norm_),
                f.f_sr > f.f_rs ? SplitEnd::Receiver : SplitEnd::Source};
    }
    const Basis& basis = system.basis();
    const Vec3 nr(h.shape(receiver).normal), ns(h.shape(source).normal);
    const int order = basis.CouplingOrder(rp, sp);

    thread_local std::vector<QuadraturePoint> rrule, srule;
    thread_local std::vector<double> values;
    rrule.clear();
    AppendPolygonRule(rp, order, rrule);
    const SourceCoupling from(basis, sp, ns, order);
    const float* bs = sol.B.data() + std::size_t(source) * std::size_t(sol.stride());

    // Receiver side: t_c(x) = ρ_c Σ_j B_s,j g_j(x).
    auto transfer = [&](const Vec3& x, double* out) {
        from.Transfer(x, nr, bs, sol.basis_size, out);
        for (int c = 0; c < 3; ++c) out[c] *= double(rho[c]);
    };
    values.resize(rrule.size() * 3);
    for (std::size_t q = 0; q < rrule.size(); ++q) transfer(rrule[q].p, values.data() + q * 3);
    double res_r[3];
    ProjectionResidual(basis, rp, rrule, values.data(), 3, transfer, res_r);
    // The directional part of the link's light varies across the receiver like its diffuse
    // part: the residual scales with it.
    const double e_r = std::max({res_r[0], res_r[1], res_r[2]}) * (worst / diffuse);

    // Source side: h(y) = avg_x G(x, y) over the receiver's rule.
    double rw = 0;
    for (const QuadraturePoint& q : rrule) rw += q.w;
    auto averaged_kernel = [&](const Vec3& y, double* out) {
        double sum = 0;
        for (const QuadraturePoint& q : rrule) sum += q.w * ElementKernel(sp.count, q.p, nr, y, ns);
        out[0] = sum / rw;
    };
    srule.clear();
    basis.SourceRule(sp, order, srule);
    values.resize(srule.size() * 3);
    for (std::size_t p = 0; p < srule.size(); ++p)
        averaged_kernel(srule[p].p, values.data() + p * 3);
    double res_s[3];
    ProjectionResidual(basis, sp, srule, values.data(), 1, averaged_kernel, res_s);
    const double e_s = worst * double(h.node(source).area) * res_s[0];

    return {NormalizeError(system, receiver, std::max(e_r, e_s), norm_),
            e_r >= e_s ? SplitEnd::Receiver : SplitEnd::Source};
}

}  // namespace wavelux
