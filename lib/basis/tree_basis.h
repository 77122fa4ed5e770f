#pragma once
// TreeBasis: the tree-wavelet element bases of wavelet radiosity (ALGORITHMS.md §3): scaling
// functions on every element of the quadtree, with the two-scale relations as push/pull.
//
//   haar  M = 1: one constant per element (classical hierarchical radiosity).
//   m2    M = 2: Legendre multiwavelets, tensor products φ_a(u) φ_b(v), a, b < 2 (bilinear).
//   m3    M = 3: the same with a, b < 3 (biquadratic).
//   f2    flatlets: piecewise constant on the 2×2 sub-squares of an element.
//
// Coefficient k = a + M·b of a quad element is the coordinate of φ_a(u) φ_b(v), orthonormal in
// the element's normalized parameter measure, so coefficient 0 is the element's average.
//
// Triangles (documented choice). The tensor space is not invariant under the affine maps of
// a triangle's midpoint children (the inverted middle child shears u and v), so on triangles
// the Legendre families use the complete polynomials of total degree < M instead —
// orthonormalized monomials u^a v^b, a + b < M, ordered by degree: 1 function for haar, 3 for
// m2, 6 for m3 — and f2 uses the piecewise constants on the four midpoint sub-triangles
// (4 functions). Unused coefficient slots stay zero. Both spaces are refinable, so push is
// exact on triangles as on quads.
//
// Segments (flatland, documented choice): the 1D functions φ_a(u), a < M, of the family's
// TwoScaleFilters on [0,1] — M functions in the first M coefficient slots, two children.
//
// Push/pull matrices are computed once per element shape by composite Gauss quadrature over
// the four children (exact for all families). Pull weights child σ by A_σ/A_parent, which is
// ¼ on parallelograms and triangles (pull∘push = identity) and keeps the total power
// Σ A·B₀ exact on every quad.

#include <array>
#include <vector>

#include "basis/basis.h"

namespace wavelux {

struct TwoScaleFilters;

class TreeBasis final : public Basis {
  public:
    // family: "haar", "f2", "m2", "m3" (throws SettingsError otherwise).
    explicit TreeBasis(std::string_view family);

    std::string_view name() const override { return family_; }
    int order() const override { return m_; }
    // Functions actually used on an element with `vertex_count` vertices (≤ size()).
    int FunctionCount(int vertex_count) const override { return Domain(vertex_count).count; }
    void Values(int vertex_count, double u, double v, double* out) const override;

    void Push(int vertex_count, int child, std::span<const float> parent,
              std::span<float> child_coeffs) const override;
    void Pull(int vertex_count, std::span<const std::span<const float>> children,
              std::span<const float> child_area, float parent_area,
              std::span<float> parent) const override;
    double Evaluate(int vertex_count, std::span<const float> coeffs, double u,
                    double v) const override;
    // Gauss points per direction on the receiver and the source: haar 3 (5 when the elements
    // are close compared with their size); m2/m3 M+1 (M+3 close), f2 4 (6 close). F2's
    // receiver functions jump at the element's midlines; the even Gauss rules put half the
    // weight on each side, so each half is integrated by its own (non-Gauss) points.
    int CouplingOrder(const Polygon& receiver, const Polygon& source) const override;
    // K(i, j) = Σ_q w̄_q V_q φ_i(x_q) g_j(x_q) over the receiver's rule, with
    // g_j(x) = ∫_s G(x, y) φ_j(y) dA_y: Lambert's closed form for the constant j = 0 (exact,
    // also for near sources), Gauss quadrature on the source for the others (composite over
    // the source's four children for f2, whose functions are discontinuous).
    void Coupling(const Polygon& receiver, const Vec3& receiver_normal, const Polygon& source,
                  const Vec3& source_normal, std::span<const QuadraturePoint> points,
                  std::span<const float> point_visibility, std::span<float> block) const override;

    // PolygonRule of the order; f2: composite over the four children at half the order.
    void SourceRule(const Polygon& source, int order,
                    std::vector<QuadraturePoint>& out) const override;

  private:
    struct Shape {
        int count = 0;     // functions used
        int children = 4;  // children of midpoint subdivision (2 for segments)
        // push[c]: size()×size() row-major, child coefficient k = Σ_i push[c](k, i) parent_i.
        std::array<std::vector<double>, 4> push;
        // Triangles: the functions as polynomials (Legendre families) — coefficients of
        // u^a v^b for each function, in the order of `monomials`.
        std::vector<std::array<int, 2>> monomials;
        std::vector<double> poly;  // count × monomials.size()
        // f2 triangles: function values on the four sub-triangles, count × 4.
        std::vector<double> piece;
    };
    const Shape& Domain(int vertex_count) const {
        return vertex_count == 3 ? tri_ : vertex_count == 2 ? seg_ : quad_;
    }
    void BuildShape(int vertex_count, Shape& shape);
    void ValuesFor(int vertex_count, const Shape& shape, double u, double v, double* out) const;

    const TwoScaleFilters* filters_ = nullptr;
    std::string_view family_;
    int m_ = 1;
    bool flatlet_ = false;
    Shape quad_, tri_, seg_;
};

}  // namespace wavelux
