#include "basis/source_coupling.h"

#include <vector>

#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "util/check.h"

namespace wavelux {

SourceCoupling::SourceCoupling(const Basis& basis, const Polygon& source, const Vec3& source_normal,
                               int order)
    : source_(source), normal_(source_normal), count_(basis.FunctionCount(source.count)) {
    WAVELUX_CHECK(count_ <= kMaxFunctions);
    if (count_ <= 1) return;
    thread_local std::vector<QuadraturePoint> rule;
    basis.SourceRule(source, order, rule);
    WAVELUX_CHECK(rule.size() <= std::size_t(kMaxPoints));
    points_ = int(rule.size());
    double values[kMaxFunctions * kMaxFunctions];
    for (int p = 0; p < points_; ++p) {
        p_[std::size_t(p)] = rule[std::size_t(p)].p;
        w_[std::size_t(p)] = rule[std::size_t(p)].w;
        basis.Values(source.count, rule[std::size_t(p)].u, rule[std::size_t(p)].v, values);
        for (int j = 0; j < count_; ++j) phi_[std::size_t(p * kMaxFunctions + j)] = values[j];
    }
}

void SourceCoupling::Evaluate(const Vec3& x, const Vec3& normal, double* g) const {
    g[0] = PointToPolygonFormFactorOneSided(x, normal, source_);
    for (int j = 1; j < count_; ++j) g[j] = 0;
    for (int p = 0; p < points_; ++p) {
        const double k = w_[std::size_t(p)] *
                         ElementKernel(source_.count, x, normal, p_[std::size_t(p)], normal_);
        if (k == 0) continue;
        const double* phi = phi_.data() + std::size_t(p * kMaxFunctions);
        for (int j = 1; j < count_; ++j) g[j] += k * phi[j];
    }
}

void SourceCoupling::Transfer(const Vec3& x, const Vec3& normal, const float* coefficients,
                              int stride, double out[3]) const {
    double g[kMaxFunctions];
    Evaluate(x, normal, g);
    for (int c = 0; c < 3; ++c) {
        double t = 0;
        for (int j = 0; j < count_; ++j) t += double(coefficients[c * stride + j]) * g[j];
        out[c] = t;
    }
}

}  // namespace wavelux
