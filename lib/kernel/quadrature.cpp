#include "kernel/quadrature.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace wavelux {

namespace {

// Roots of P_n on [-1,1] by Newton iteration from Tricomi's initial guess, in long double;
// weights 2 / ((1 - x^2) P_n'(x)^2). Mapped to [0,1] and symmetrized exactly.
GaussRule ComputeGaussLegendre(int n) {
    GaussRule rule;
    rule.n = n;
    const int half = (n + 1) / 2;
    for (int i = 0; i < half; ++i) {
        // i-th largest root on [-1,1].
        long double x = std::cos(std::numbers::pi_v<long double> * (i + 0.75L) / (n + 0.5L));
        long double dp = 1;
        for (int iter = 0; iter < 100; ++iter) {
            // Three-term recurrence: (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}.
            long double p0 = 1, p1 = x;
            for (int k = 1; k < n; ++k) {
                const long double p2 = ((2 * k + 1) * x * p1 - k * p0) / (k + 1);
                p0 = p1;
                p1 = p2;
            }
            // P_n'(x) = n (x P_n - P_{n-1}) / (x^2 - 1).
            dp = n * (x * p1 - p0) / (x * x - 1);
            const long double dx = p1 / dp;
            x -= dx;
            if (std::fabs(dx) < 1e-19L) break;
        }
        // Recompute the derivative at the converged root.
        long double p0 = 1, p1 = x;
        for (int k = 1; k < n; ++k) {
            const long double p2 = ((2 * k + 1) * x * p1 - k * p0) / (k + 1);
            p0 = p1;
            p1 = p2;
        }
        dp = n * (x * p1 - p0) / (x * x - 1);
        const long double w = 2 / ((1 - x * x) * dp * dp);
        // Map t = (1 + x) / 2, weight w / 2; pair the node with its mirror image.
        const int hi = n - 1 - i, lo = i;
        rule.x[hi] = static_cast<double>((1 + x) / 2);
        rule.x[lo] = static_cast<double>((1 - x) / 2);
        rule.w[hi] = rule.w[lo] = static_cast<double>(w / 2);
    }
    if (n % 2 == 1) rule.x[n / 2] = 0.5;  // the middle root of an odd-degree P_n is exactly 0
    return rule;
}

struct GaussTable {
    std::array<GaussRule, kMaxGaussOrder + 1> rules;
    GaussTable() {
        for (int n = 1; n <= kMaxGaussOrder; ++n) rules[n] = ComputeGaussLegendre(n);
    }
};

void CheckOrder(int order) {
    if (order < 1 || order > kMaxGaussOrder)
        throw std::invalid_argument("Gauss-Legendre order out of range: " + std::to_string(order));
}

void AppendQuad(const Polygon& q, const GaussRule& g, std::vector<QuadraturePoint>& out) {
    for (int j = 0; j < g.n; ++j) {
        for (int i = 0; i < g.n; ++i) {
            const double u = g.x[i], v = g.x[j];
            out.push_back({q.At(u, v), g.w[i] * g.w[j] * q.Jacobian(u, v), u, v});
        }
    }
}

// Segments: n Gauss–Legendre points along u, weights × length, v = 0.
void AppendSegment(const Polygon& seg, const GaussRule& g, std::vector<QuadraturePoint>& out) {
    const double length = seg.Jacobian(0, 0);
    for (int i = 0; i < g.n; ++i) out.push_back({seg.At(g.x[i], 0), g.w[i] * length, g.x[i], 0});
}

void AppendTriangle(const Polygon& t, const GaussRule& g, std::vector<QuadraturePoint>& out) {
    const double jac = t.Jacobian(0, 0);  // |e1 x e2| = 2A, constant on a triangle
    if (g.n == 1) {
        out.push_back({t.At(1.0 / 3, 1.0 / 3), 0.5 * jac, 1.0 / 3, 1.0 / 3});
        return;
    }
    // (u,v) = (s(1-t), s t); dA = jac * s ds dt.
    for (int j = 0; j < g.n; ++j) {
        for (int i = 0; i < g.n; ++i) {
            const double s = g.x[i], tt = g.x[j];
            const double u = s * (1 - tt), v = s * tt;
            out.push_back({t.At(u, v), g.w[i] * g.w[j] * s * jac, u, v});
        }
    }
}

}  // namespace

const GaussRule& GaussLegendre(int order) {
    CheckOrder(order);
    static const GaussTable table;  // thread-safe one-time initialization
    return table.rules[order];
}

std::vector<QuadraturePoint> QuadRule(const Polygon& quad, int order) {
    std::vector<QuadraturePoint> out;
    out.reserve(order * order);
    AppendQuad(quad, GaussLegendre(order), out);
    return out;
}

std::vector<QuadraturePoint> TriangleRule(const Polygon& tri, int order) {
    std::vector<QuadraturePoint> out;
    out.reserve(order * order);
    AppendTriangle(tri, GaussLegendre(order), out);
    return out;
}

std::vector<QuadraturePoint> PolygonRule(const Polygon& poly, int order) {
    std::vector<QuadraturePoint> out;
    AppendPolygonRule(poly, order, out);
    return out;
}

void AppendPolygonRule(const Polygon& poly, int order, std::vector<QuadraturePoint>& out) {
    const GaussRule& g = GaussLegendre(order);
    if (poly.IsQuad()) {
        AppendQuad(poly, g, out);
    } else if (poly.IsSegment()) {
        AppendSegment(poly, g, out);
    } else {
        AppendTriangle(poly, g, out);
    }
}

Vec3 SampleRuleCell(const Polygon& poly, int order, int index, double s, double t) {
    const GaussRule& g = GaussLegendre(order);
    const bool segment = poly.IsSegment();
    const int i = segment ? index : index % g.n, j = segment ? 0 : index / g.n;
    auto edge = [&](int k) {
        double c = 0;
        for (int m = 0; m < k; ++m) c += g.w[m];
        return c;
    };
    const double a = edge(i) + s * g.w[i];
    if (segment) return poly.At(a, 0);
    const double b = edge(j) + t * g.w[j];
    if (poly.IsQuad()) return poly.At(a, b);
    if (g.n == 1) return poly.Sample(s, t);
    // The triangle rule's collapsed map (u, v) = (a (1 − b), a b).
    return poly.At(a * (1 - b), a * b);
}

}  // namespace wavelux
