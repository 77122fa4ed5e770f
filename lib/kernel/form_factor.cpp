#include "kernel/form_factor.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "kernel/kernel.h"
#include "kernel/quadrature.h"

namespace wavelux {

int g_mode = 0, g_vlo = 2, g_vhi = 3, g_icap = 1024, g_ocap = 256, g_idepth = 2;
double g_ifac = 1;
namespace {

// Gauss orders compared on each piece: smooth integrands (receiver side) and the visible
// fraction on the source side (discontinuous, so low orders and many pieces).
constexpr int kLoOrder = 3, kHiOrder = 4;
constexpr int kVisLoOrder = 1, kVisHiOrder = 2;

struct AdaptiveOptions {
    double rel_tol = 1e-6;
    double abs_tol = 0;  // in integral units
    int min_depth = 1;   // uniform subdivision levels before adapting
    int max_pieces = 1 << 14;
};

struct AdaptiveResult {
    double value = 0;
    double error = 0;
    long evaluations = 0;
    bool converged = true;
};

// An estimate of the integral over one piece of the domain.
struct Estimate {
    double value = 0;
    double error = 0;  // estimated absolute error of value
};

struct Piece {
    Polygon poly;
    Estimate est;
};

struct ByError {
    bool operator()(const Piece& a, const Piece& b) const { return a.est.error < b.est.error; }
};

// Global adaptive cubature over `domain`: keep a heap of pieces ordered by their error estimate
// and split the worst (Polygon::Subdivide) until the summed error meets the tolerance.
// estimate(piece, evaluations&) returns the piece's integral and error estimate.
template <typename EstimateFn>
AdaptiveResult IntegrateAdaptive(const Polygon& domain, EstimateFn&& estimate,
                                 const AdaptiveOptions& opt) {
    AdaptiveResult res;
    auto make_piece = [&](const Polygon& p) { return Piece{p, estimate(p, res.evaluations)}; };

    // Uniform start: min_depth levels of subdivision.
    std::vector<Polygon> start{domain};
    for (int level = 0; level < opt.min_depth; ++level) {
        std::vector<Polygon> next;
        for (const Polygon& p : start)
            for (const Polygon& c : p.Subdivide()) next.push_back(c);
        start.swap(next);
    }
    // Max-heap on the error estimate (std::push_heap/pop_heap keep the storage iterable).
    std::vector<Piece> heap;
    for (const Polygon& p : start) heap.push_back(make_piece(p));
    std::make_heap(heap.begin(), heap.end(), ByError{});
    double total = 0, error = 0;
    auto resum = [&] {
        total = error = 0;
        for (const Piece& p : heap) {
            total += p.est.value;
            error += p.est.error;
        }
    };
    resum();

    auto tolerance = [&] { return std::max(opt.abs_tol, opt.rel_tol * std::abs(total)); };
    for (int splits = 1; error > tolerance(); ++splits) {
        if (int(heap.size()) + 3 > opt.max_pieces) {
            res.converged = false;
            break;
        }
        std::pop_heap(heap.begin(), heap.end(), ByError{});
        const Piece worst = heap.back();
        heap.pop_back();
        total -= worst.est.value;
        error -= worst.est.error;
        for (const Polygon& c : worst.poly.Subdivide()) {
            const Piece child = make_piece(c);
            total += child.est.value;
            error += child.est.error;
            heap.push_back(child);
            std::push_heap(heap.begin(), heap.end(), ByError{});
        }
        if (splits % 256 == 0) resum();  // remove the drift of the running sums
    }
    resum();
    res.value = total;
    res.error = error;
    return res;
}

// Piece estimator for a smooth integrand f: Gauss–Legendre at orders lo and hi, the difference
// being the error estimate of the (more accurate) high-order value.
template <typename F>
auto TwoOrderEstimator(F f, int lo, int hi) {
    return [f, lo, hi, pts = std::vector<QuadraturePoint>()](const Polygon& p,
                                                             long& evaluations) mutable {
        auto rule_sum = [&](int order) {
            pts.clear();
            AppendPolygonRule(p, order, pts);
            double s = 0;
            for (const QuadraturePoint& q : pts) s += q.w * f(q.p);
            evaluations += long(pts.size());
            return s;
        };
        const double v = rule_sum(hi);
        return Estimate{v, std::abs(v - rule_sum(lo))};
    };
}

}  // namespace

FormFactorResult PointToPolygonFormFactorVisible(const Vec3& y, const Vec3& ny, const Polygon& q,
                                                 const VisibilityFn& vis, double rel_tol) {
    FormFactorResult out;
    // The unoccluded value bounds the result and sets the absolute scale of the tolerance.
    const double unoccluded = PointToPolygonFormFactorOneSided(y, ny, q);
    out.evaluations = 1;
    if (unoccluded <= 0) return out;
    const Vec3 nq = q.Normal();
    AdaptiveOptions opt;
    opt.rel_tol = std::max(rel_tol, 1e-13) * g_ifac;
    opt.abs_tol = opt.rel_tol * unoccluded;
    opt.min_depth = g_idepth;
    opt.max_pieces = g_icap;
    // Piece estimate = (exact unoccluded piece value, Lambert) × (kernel-weighted visible
    // fraction at the Gauss points). Pieces whose sample points are all visible or all blocked
    // are thereby exact (error 0); a mixed piece's error is estimated by comparing the
    // fractions from two rules.
    std::vector<QuadraturePoint> pts;
    auto fraction = [&](const Polygon& p, int order, long& evaluations) {
        pts.clear();
        AppendPolygonRule(p, order, pts);
        double seen = 0, all = 0;
        for (const QuadraturePoint& qp : pts) {
            const double k = qp.w * PointKernel3D(qp.p, nq, y, ny);
            if (k <= 0) continue;
            all += k;
            if (vis(y, qp.p)) seen += k;
            ++evaluations;
        }
        return all > 0 ? seen / all : 1.0;
    };
    auto estimator = [&](const Polygon& p, long& evaluations) {
        const double lambert = PointToPolygonFormFactorOneSided(y, ny, p);
        const double hi = fraction(p, g_vhi, evaluations);
        const double lo = fraction(p, g_vlo, evaluations);
        return Estimate{lambert * hi, lambert * std::abs(hi - lo)};
    };
    const AdaptiveResult r = g_mode == 1 ? IntegrateAdaptive(q, estimator, opt) : IntegrateAdaptive(q, TwoOrderEstimator([&](const Vec3& x) {
            const double k = PointKernel3D(x, nq, y, ny);
            return (k > 0 && vis(y, x)) ? k : 0.0;
        }, g_vlo, g_vhi), opt);
    out.value = std::min(r.value, unoccluded);
    out.error = r.error;
    out.evaluations += r.evaluations;
    out.converged = r.converged;
    return out;
}

FormFactorResult AreaFormFactorDetailed(const Polygon& receiver, const Polygon& source,
                                        const VisibilityFn* vis, double rel_tol) {
    FormFactorResult out;
    const double area = receiver.Area();
    if (area <= 0 || source.Area() <= 0) return out;
    const Vec3 nr = receiver.Normal();
    rel_tol = std::max(rel_tol, 1e-13);

    AdaptiveOptions opt;
    opt.rel_tol = rel_tol;
    opt.abs_tol = 1e-14 * area;
    AdaptiveResult r;
    if (vis == nullptr) {
        r = IntegrateAdaptive(
            receiver,
            TwoOrderEstimator(
                [&](const Vec3& y) { return PointToPolygonFormFactorOneSided(y, nr, source); },
                kLoOrder, kHiOrder),
            opt);
        out.evaluations = r.evaluations;
        out.error = r.error / area;
    } else {
        // Nested: the outer integrand (visible point form factor) is continuous, so the
        // usual orders work on the receiver; the inner integral carries the visibility.
        long inner_evals = 0, inner_calls = 0;
        double inner_error = 0;
        bool inner_converged = true;
        opt.max_pieces = g_ocap;
        r = IntegrateAdaptive(receiver,
                              TwoOrderEstimator(
                                  [&](const Vec3& y) {
                                      const FormFactorResult g = PointToPolygonFormFactorVisible(
                                          y, nr, source, *vis, rel_tol);
                                      inner_evals += g.evaluations;
                                      inner_error += g.error;
                                      ++inner_calls;
                                      inner_converged = inner_converged && g.converged;
                                      return g.value;
                                  },
                                  kLoOrder, kHiOrder),
                              opt);
        out.evaluations = inner_evals;
        // Outer discretization error plus the mean error of the inner integrals.
        out.error = r.error / area + (inner_calls > 0 ? inner_error / double(inner_calls) : 0);
        out.converged = inner_converged;
    }
    out.value = r.value / area;
    out.converged = out.converged && r.converged;
    return out;
}

double AreaFormFactor(const Polygon& receiver, const Polygon& source, const VisibilityFn* vis,
                      double rel_tol) {
    return AreaFormFactorDetailed(receiver, source, vis, rel_tol).value;
}

}  // namespace wavelux
