#include "basis/tree_basis.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "basis/source_coupling.h"
#include "basis/two_scale.h"
#include "hierarchy/hierarchy.h"
#include "kernel/kernel.h"
#include "kernel/quadrature.h"
#include "util/check.h"
#include "util/error.h"

namespace wavelux {
namespace {

constexpr int kMaxSize = 9;

struct RefPoint {
    double u, v, w;  // w normalized: Σ w = 1 over the reference domain
};

// Composite Gauss rule over the reference square or triangle: order 5 on each of the four
// midpoint children, so functions that are polynomial (degree ≤ 8) on every child integrate
// exactly, including f2's piecewise constants.
std::vector<RefPoint> ReferenceRule(int vertex_count) {
    const Polygon ref = vertex_count == 2 ? Polygon::Segment({0, 0, 0}, {1, 0, 0})
                        : vertex_count == 3
                            ? Polygon::Triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0})
                            : Polygon::Quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    const double area = ref.Area();
    std::vector<RefPoint> out;
    std::vector<QuadraturePoint> pts;
    const auto kids = ref.Subdivide();
    for (int c = 0; c < ref.ChildCount(); ++c) {
        const Polygon& child = kids[std::size_t(c)];
        pts.clear();
        AppendPolygonRule(child, 5, pts);
        for (const QuadraturePoint& q : pts) out.push_back({q.p.x, q.p.y, q.w / area});
    }
    return out;
}

// Which midpoint sub-triangle holds (u, v) (Polygon::Subdivide order).
int SubTriangle(double u, double v) {
    if (u + v < 0.5) return 0;
    if (u >= 0.5) return 1;
    if (v >= 0.5) return 2;
    return 3;
}

// Triangles, Legendre families: Gram–Schmidt on the monomials of total degree < M, in degree
// order (a separate function: inlined into BuildShape, GCC 12 misreports a free of the
// temporaries as -Wfree-nonheap-object).
[[gnu::noinline]] int BuildTrianglePolynomials(int m, const std::vector<RefPoint>& rule,
                                               std::vector<std::array<int, 2>>& monomials,
                                               std::vector<double>& poly) {
    for (int d = 0; d < m; ++d)
        for (int b = 0; b <= d; ++b) monomials.push_back({d - b, b});
    const std::size_t nm = monomials.size();
    poly.assign(nm * nm, 0.0);
    auto eval = [&](const std::vector<double>& c, double u, double v) {
        double sum = 0;
        for (std::size_t t = 0; t < nm; ++t)
            sum += c[t] * std::pow(u, monomials[t][0]) * std::pow(v, monomials[t][1]);
        return sum;
    };
    std::vector<std::vector<double>> done;
    for (std::size_t k = 0; k < nm; ++k) {
        std::vector<double> c(nm, 0.0);
        c[k] = 1;
        for (const auto& prev : done) {
            double dot = 0;
            for (const RefPoint& q : rule) dot += q.w * eval(c, q.u, q.v) * eval(prev, q.u, q.v);
            for (std::size_t t = 0; t < nm; ++t) c[t] -= dot * prev[t];
        }
        double norm = 0;
        for (const RefPoint& q : rule) norm += q.w * eval(c, q.u, q.v) * eval(c, q.u, q.v);
        for (double& x : c) x /= std::sqrt(norm);
        done.push_back(c);
        std::copy(c.begin(), c.end(), poly.begin() + std::ptrdiff_t(k * nm));
    }
    return int(nm);
}

}  // namespace

TreeBasis::TreeBasis(std::string_view family) {
    const TwoScaleFilters& f = FiltersFor(family);  // validates the name
    filters_ = &f;
    family_ = f.family;
    m_ = f.m;
    flatlet_ = family_ == "f2";
    BuildShape(4, quad_);
    BuildShape(3, tri_);
    BuildShape(2, seg_);
}

void TreeBasis::Values(int vertex_count, double u, double v, double* out) const {
    ValuesFor(vertex_count, Domain(vertex_count), u, v, out);
}

void TreeBasis::ValuesFor(int vertex_count, const Shape& s, double u, double v, double* out) const {
    const int n = size();
    if (m_ == 1) {  // haar: the constant on every shape
        out[0] = 1;
        return;
    }
    std::fill(out, out + n, 0.0);
    const TwoScaleFilters& f = *filters_;
    if (vertex_count == 2) {
        for (int a = 0; a < m_; ++a) out[a] = f.Scaling(a, std::clamp(u, 0.0, 1.0));
        return;
    }
    if (vertex_count == 4) {
        double pu[3], pv[3];
        for (int a = 0; a < m_; ++a) {
            pu[a] = f.Scaling(a, std::clamp(u, 0.0, 1.0));
            pv[a] = f.Scaling(a, std::clamp(v, 0.0, 1.0));
        }
        for (int b = 0; b < m_; ++b)
            for (int a = 0; a < m_; ++a) out[a + m_ * b] = pu[a] * pv[b];
        return;
    }
    if (flatlet_) {
        const int piece = SubTriangle(u, v);
        for (int k = 0; k < s.count; ++k) out[k] = s.piece[std::size_t(k * 4 + piece)];
        return;
    }
    const std::size_t nm = s.monomials.size();
    for (int k = 0; k < s.count; ++k) {
        double sum = 0;
        for (std::size_t t = 0; t < nm; ++t)
            sum += s.poly[k * nm + t] * std::pow(u, s.monomials[t][0]) *
                   std::pow(v, s.monomials[t][1]);
        out[k] = sum;
    }
}

void TreeBasis::BuildShape(int vertex_count, Shape& shape) {
    const std::vector<RefPoint> rule = ReferenceRule(vertex_count);
    const int n = size();
    if (vertex_count == 4) {
        shape.count = n;
    } else if (vertex_count == 2) {
        shape.count = m_;  // φ_a(u), a < M
    } else if (flatlet_) {
        // Gram–Schmidt on {1, χ0, χ1, χ2} (χ: indicator of a corner sub-triangle), each
        // sub-triangle carrying a quarter of the measure; the span is all piecewise constants.
        shape.count = 4;
        shape.piece.assign(16, 0.0);
        for (int k = 0; k < 4; ++k) {
            double f[4];
            for (int p = 0; p < 4; ++p) f[p] = k == 0 ? 1.0 : (p == k - 1 ? 1.0 : 0.0);
            for (int j = 0; j < k; ++j) {
                double dot = 0;
                for (int p = 0; p < 4; ++p)
                    dot += 0.25 * f[p] * shape.piece[std::size_t(j * 4 + p)];
                for (int p = 0; p < 4; ++p) f[p] -= dot * shape.piece[std::size_t(j * 4 + p)];
            }
            double norm = 0;
            for (int p = 0; p < 4; ++p) norm += 0.25 * f[p] * f[p];
            norm = std::sqrt(norm);
            for (int p = 0; p < 4; ++p) shape.piece[std::size_t(k * 4 + p)] = f[p] / norm;
        }
    } else {
        shape.count = BuildTrianglePolynomials(m_, rule, shape.monomials, shape.poly);
    }
    // push[c](k, i) = ∫ φ_k(t) φ_i(child map(t)) dμ(t) over the child's own parameters.
    double phi_child[kMaxSize], phi_parent[kMaxSize];
    shape.children = vertex_count == 2 ? 2 : 4;
    for (int c = 0; c < shape.children; ++c) {
        shape.push[c].assign(std::size_t(n * n), 0.0);
        for (const RefPoint& q : rule) {
            double pu = q.u, pv = q.v;
            Hierarchy::FromChildParameter(vertex_count, c, pu, pv);
            ValuesFor(vertex_count, shape, q.u, q.v, phi_child);
            ValuesFor(vertex_count, shape, pu, pv, phi_parent);
            for (int k = 0; k < shape.count; ++k)
                for (int i = 0; i < shape.count; ++i)
                    shape.push[c][std::size_t(k * n + i)] += q.w * phi_child[k] * phi_parent[i];
        }
    }
}

void TreeBasis::Push(int vertex_count, int child, std::span<const float> parent,
                     std::span<float> child_coeffs) const {
    const Shape& s = Domain(vertex_count);
    const int n = size();
    const std::vector<double>& p = s.push[child];
    for (int k = 0; k < n; ++k) {
        double acc = 0;
        for (int i = 0; i < s.count; ++i) acc += p[std::size_t(k * n + i)] * parent[std::size_t(i)];
        child_coeffs[std::size_t(k)] = float(acc);
    }
}

void TreeBasis::Pull(int vertex_count, std::span<const std::span<const float>> children,
                     std::span<const float> child_area, float parent_area,
                     std::span<float> parent) const {
    const Shape& s = Domain(vertex_count);
    WAVELUX_DCHECK(int(children.size()) == s.children && child_area.size() == children.size());
    const int n = size();
    double acc[kMaxSize] = {};
    for (int c = 0; c < s.children; ++c) {
        const double weight = double(child_area[c]) / double(parent_area);
        const std::vector<double>& p = s.push[c];
        for (int k = 0; k < s.count; ++k) {
            const double ck = weight * children[c][std::size_t(k)];
            if (ck == 0) continue;
            for (int i = 0; i < s.count; ++i) acc[i] += p[std::size_t(k * n + i)] * ck;
        }
    }
    for (int i = 0; i < n; ++i) parent[std::size_t(i)] = float(acc[i]);
}

double TreeBasis::Evaluate(int vertex_count, std::span<const float> coeffs, double u,
                           double v) const {
    if (m_ == 1) return coeffs[0];
    double phi[kMaxSize];
    Values(vertex_count, u, v, phi);
    double sum = 0;
    for (int k = 0; k < size(); ++k) sum += phi[k] * coeffs[std::size_t(k)];
    return sum;
}

int TreeBasis::CouplingOrder(const Polygon& receiver, const Polygon& source) const {
    const double d = Length(receiver.Centroid() - source.Centroid());
    const bool close = d < 2.0 * (receiver.Radius() + source.Radius());
    if (m_ == 1) return close ? 5 : 3;
    if (flatlet_) return close ? 6 : 4;
    return std::min(kMaxGaussOrder, m_ + (close ? 3 : 1));
}

void TreeBasis::SourceRule(const Polygon& source, int order,
                           std::vector<QuadraturePoint>& out) const {
    out.clear();
    if (!flatlet_) {
        AppendPolygonRule(source, order, out);
        return;
    }
    const std::array<Polygon, 4> kids = source.Subdivide();
    for (int c = 0; c < source.ChildCount(); ++c) {
        const std::size_t first = out.size();
        AppendPolygonRule(kids[std::size_t(c)], std::max(2, order / 2), out);
        for (std::size_t i = first; i < out.size(); ++i)
            Hierarchy::FromChildParameter(source.count, c, out[i].u, out[i].v);
    }
}

void TreeBasis::Coupling(const Polygon& receiver, const Vec3& receiver_normal,
                         const Polygon& source, const Vec3& source_normal,
                         std::span<const QuadraturePoint> points,
                         std::span<const float> point_visibility, std::span<float> block) const {
    const int n = size();
    std::fill(block.begin(), block.end(), 0.0f);
    const int nr = FunctionCount(receiver.count);
    double wsum = 0;
    for (const QuadraturePoint& q : points) wsum += q.w;
    if (wsum <= 0) return;
    const SourceCoupling from(*this, source, source_normal, CouplingOrder(receiver, source));
    const int ns = from.count();
    double acc[kMaxSize * kMaxSize] = {};
    double phi_r[kMaxSize], g[kMaxSize];
    for (std::size_t q = 0; q < points.size(); ++q) {
        const double vis = point_visibility[q];
        if (vis <= 0) continue;
        from.Evaluate(points[q].p, receiver_normal, g);
        Values(receiver.count, points[q].u, points[q].v, phi_r);
        const double w = points[q].w / wsum * vis;
        for (int i = 0; i < nr; ++i)
            for (int j = 0; j < ns; ++j) acc[i * n + j] += w * phi_r[i] * g[j];
    }
    for (int i = 0; i < n * n; ++i) block[std::size_t(i)] = float(acc[i]);
}

std::unique_ptr<Basis> MakeBasis(std::string_view name) {
    if (name == "haar" || name == "f2" || name == "m2" || name == "m3")
        return std::make_unique<TreeBasis>(name);
    throw SettingsError("unknown basis '" + std::string(name) +
                        "' (available: " + std::string(BasisNames()) + ")");
}

std::string_view BasisNames() {
    return "haar, f2, m2, m3";
}

}  // namespace wavelux
