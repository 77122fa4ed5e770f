#pragma once
// Gauss–Legendre quadrature on [0,1] and area quadrature rules over Polygon elements.
//
// Exactness (order n = Gauss points per parametric direction, 1 <= n <= kMaxGaussOrder):
//   1D:        exact for polynomials of degree <= 2n-1 on [0,1].
//   quad:      tensor product in (u,v) of the bilinear map; the weights carry the Jacobian, which
//              is affine in (u,v) for a planar quad. A polynomial of total degree k in position
//              becomes degree <= k+1 per variable, so the rule is exact for k <= 2n-2
//              (k <= 2n-1 on parallelograms, whose Jacobian is constant).
//   segment:   n Gauss–Legendre points along the segment (u = node, v = 0), weights × length;
//              exact for degree <= 2n-1.
//   triangle:  collapsed (Duffy) map of the unit square onto the triangle, radial from v0:
//              P(s,t) = v0 + s [(1-t)(v1-v0) + t (v2-v0)], dA = 2A s ds dt, Gauss–Legendre in
//              s and t. Exact for total degree <= 2n-2. Order 1 is the centroid rule instead
//              (exact for degree <= 1).
// In every case the weights sum to the polygon's area.

#include <array>
#include <vector>

#include "geometry/polygon.h"
#include "geometry/vec.h"

namespace wavelux {

inline constexpr int kMaxGaussOrder = 8;

// n-point Gauss–Legendre rule on [0,1]: nodes ascending, symmetric about 1/2, weights sum to 1.
struct GaussRule {
    int n = 0;
    std::array<double, kMaxGaussOrder> x{};  // nodes
    std::array<double, kMaxGaussOrder> w{};  // weights
};

// The rule of the given order (1..kMaxGaussOrder), computed once by Newton iteration on the
// Legendre polynomials in extended precision. Throws std::invalid_argument when out of range.
const GaussRule& GaussLegendre(int order);

// A quadrature node on a surface: position, area weight and the node's parameter (u,v) in the
// polygon's own parameterization (Polygon::At), so basis functions can be evaluated there.
struct QuadraturePoint {
    Vec3 p;
    double w = 0;
    double u = 0, v = 0;
};

// Tensor-product Gauss–Legendre rule over a quad (order^2 points).
std::vector<QuadraturePoint> QuadRule(const Polygon& quad, int order);
// Collapsed Gauss–Legendre rule over a triangle (order^2 points; 1 point for order 1).
std::vector<QuadraturePoint> TriangleRule(const Polygon& tri, int order);
// QuadRule, TriangleRule or the segment rule (order points) by the polygon's vertex count.
std::vector<QuadraturePoint> PolygonRule(const Polygon& poly, int order);
// Same as PolygonRule but appends to `out` (no allocation once `out` has grown).
void AppendPolygonRule(const Polygon& poly, int order, std::vector<QuadraturePoint>& out);

// A point in the cell of node `index` of PolygonRule(poly, order): the tensor rule's nodes
// partition the parameter square into cells whose sides are the cumulative Gauss weights;
// (s, t) in [0,1)² places the point uniformly (in parameter) inside that cell. Used to
// estimate visibility per quadrature node without the node's weight magnifying one ray.
// Segments: the cells are the intervals of cumulative weights along u; t is ignored.
Vec3 SampleRuleCell(const Polygon& poly, int order, int index, double s, double t);

}  // namespace wavelux
