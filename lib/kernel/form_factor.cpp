#include "kernel/form_factor.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "kernel/kernel.h"
#include "kernel/quadrature.h"

namespace wavelux {

namespace {

// Gauss orders compared on each piece: the smooth receiver-side integrand, and kernel times
// visibility on the source side.
constexpr int kLoOrder = 3, kHiOrder = 4;
constexpr int kVisLoOrder = 3, kVisHiOrder = 4;
// Corner visibility probes move this fraction of the way toward the centroid (so they do not
// graze the polygon's neighbours).
constexpr double kCornerInset = 1e-4;
// Minimum error of a piece whose visibility samples disagree, relative to its unoccluded value.
constexpr double kMixedErrorFloor = 0.05;
// Budgets (pieces) of the visibility path: inner (source) and outer (receiver) integrals.
constexpr int kVisInnerMaxPieces = 1 << 14;
constexpr int kVisOuterMaxPieces = 256;
// With visibility the work grows like 1/rel_tol² (nested, discontinuous); stop at this.
constexpr double kVisMinRelTol = 1e-4;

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

// Global adaptive cubature over `domain` (a union of pieces): keep a heap of pieces ordered by
// their error estimate and split the worst (Polygon::Subdivide) until the summed error meets the
// tolerance. estimate(piece, evaluations&) returns the piece's integral and error estimate.
template <typename EstimateFn>
AdaptiveResult IntegrateAdaptive(const std::vector<Polygon>& domain, EstimateFn&& estimate,
                                 const AdaptiveOptions& opt) {
    AdaptiveResult res;
    auto make_piece = [&](const Polygon& p) { return Piece{p, estimate(p, res.evaluations)}; };

    // Uniform start: min_depth levels of subdivision.
    std::vector<Polygon> start = domain;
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

// The part of polygon p on the front side of the plane through `origin` with normal n, as
// convex quads and triangles (p itself when it lies entirely in front; empty when entirely
// behind). Vertices within a relative 1e-12 of the plane count as on it, so surfaces sharing
// an edge with the plane are not cut into slivers.
std::vector<Polygon> FrontPart(const Polygon& p, const Vec3& origin, const Vec3& n) {
    const double eps = 1e-12 * (p.Radius() + Length(p.Centroid() - origin));
    std::array<double, 4> d{};
    int front = 0, back = 0;
    for (int i = 0; i < p.count; ++i) {
        d[i] = Dot(n, p.v[i] - origin);
        if (std::abs(d[i]) <= eps) d[i] = 0;
        front += d[i] > 0;
        back += d[i] < 0;
    }
    if (front == 0) return {};
    if (back == 0) return {p};
    // Sutherland–Hodgman against the plane, then split the convex result into a fan of quads
    // (and a final triangle).
    std::array<Vec3, 8> v;
    int m = 0;
    for (int i = 0; i < p.count; ++i) {
        const int j = (i + 1) % p.count;
        if (d[i] >= 0) v[m++] = p.v[i];
        if ((d[i] > 0 && d[j] < 0) || (d[i] < 0 && d[j] > 0))
            v[m++] = p.v[i] + (p.v[j] - p.v[i]) * (d[i] / (d[i] - d[j]));
    }
    std::vector<Polygon> out;
    for (int i = 1; i + 1 < m;) {
        if (i + 2 < m) {
            out.push_back(Polygon::Quad(v[0], v[i], v[i + 1], v[i + 2]));
            i += 2;
        } else {
            out.push_back(Polygon::Triangle(v[0], v[i], v[i + 1]));
            i += 1;
        }
    }
    // Drop degenerate slivers.
    const double min_area = 1e-14 * p.Area();
    std::erase_if(out, [&](const Polygon& piece) { return piece.Area() <= min_area; });
    return out;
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
    opt.rel_tol = std::max(rel_tol, 1e-13);
    opt.abs_tol = opt.rel_tol * unoccluded;
    opt.min_depth = 2;
    opt.max_pieces = kVisInnerMaxPieces;
    // Piece estimate: Gauss–Legendre on K·V at two orders. Visibility is discontinuous, and
    // a shadow boundary can fall between the sample points of both rules (e.g. in the margin
    // between a piece's outermost nodes and its edges, where neighbouring pieces have no nodes
    // either), making both rules agree on a wrong value. So visibility is also probed at the
    // piece's (slightly inset) corners, and a piece whose samples disagree about visibility
    // ("mixed") gets an error of at least a fixed fraction of its unoccluded value: it is
    // refined until it is small, whatever its two estimates say.
    std::vector<QuadraturePoint> pts;
    auto estimator = [&](const Polygon& p, long& evaluations) {
        bool seen = false, blocked = false;
        // Unoccluded kernel at x, and whether x is visible (only asked where the kernel is > 0).
        auto sample = [&](const Vec3& x, bool& visible) {
            ++evaluations;
            const double k = PointKernel3D(x, nq, y, ny);
            visible = k > 0 && vis(y, x);
            if (k > 0) (visible ? seen : blocked) = true;
            return k;
        };
        double unocc = 0;  // Σ w K at the high-order points
        auto rule_sum = [&](int order, bool hi) {
            pts.clear();
            AppendPolygonRule(p, order, pts);
            double sum = 0;
            for (const QuadraturePoint& qp : pts) {
                bool visible = false;
                const double wk = qp.w * sample(qp.p, visible);
                if (visible) sum += wk;
                if (hi) unocc += wk;
            }
            return sum;
        };
        const double hi = rule_sum(kVisHiOrder, true), lo = rule_sum(kVisLoOrder, false);
        const Vec3 c = p.Centroid();
        for (int i = 0; i < p.count; ++i) {
            bool visible = false;
            sample(p.v[i] + (c - p.v[i]) * kCornerInset, visible);
        }
        double err = std::abs(hi - lo);
        if (seen && blocked) err = std::max(err, kMixedErrorFloor * unocc);
        return Estimate{hi, err};
    };
    // Integrate over the part of q above y's horizon (the kernel's kink there stays on piece
    // boundaries).
    const std::vector<Polygon> above = FrontPart(q, y, ny);
    if (above.empty()) return out;
    const AdaptiveResult r = IntegrateAdaptive(above, estimator, opt);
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
    // Only the receiver's part in front of the source plane sees the source; cutting there
    // keeps the integrand's kink along the plane on piece boundaries.
    const std::vector<Polygon> front = FrontPart(receiver, source.Centroid(), source.Normal());
    if (front.empty()) return out;

    AdaptiveOptions opt;
    opt.rel_tol = rel_tol;
    opt.abs_tol = 1e-14 * area;
    AdaptiveResult r;
    if (vis == nullptr) {
        r = IntegrateAdaptive(
            front,
            TwoOrderEstimator(
                [&](const Vec3& y) { return PointToPolygonFormFactorOneSided(y, nr, source); },
                kLoOrder, kHiOrder),
            opt);
        out.evaluations = r.evaluations;
        out.error = r.error / area;
    } else {
        // Nested: the outer integrand (the visible point form factor) is continuous, so the
        // usual orders work on the receiver; the inner integral carries the visibility. The
        // inner tolerance is tighter so its noise does not drive the outer refinement.
        long inner_evals = 0, inner_calls = 0;
        double inner_error = 0;
        bool inner_converged = true;
        opt.rel_tol = std::max(rel_tol, kVisMinRelTol);
        opt.max_pieces = kVisOuterMaxPieces;
        const double inner_tol = 0.5 * opt.rel_tol;
        r = IntegrateAdaptive(front,
                              TwoOrderEstimator(
                                  [&](const Vec3& y) {
                                      const FormFactorResult g = PointToPolygonFormFactorVisible(
                                          y, nr, source, *vis, inner_tol);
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
