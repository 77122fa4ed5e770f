#pragma once
// Radiosity transport kernels without visibility, and Lambert's closed-form point-to-polygon
// form factor. All normals passed in must be unit length.

#include "geometry/polygon.h"
#include "geometry/vec.h"

namespace wavelux {

// 3D form-factor kernel  cosθx cosθy / (π r²)  between surface points x (normal nx) and
// y (normal ny): the density of F_{dA_y -> dA_x} per unit area of x (symmetric in x and y).
// Zero when either cosine is <= 0 (the points do not face each other) or when x == y.
double PointKernel3D(const Vec3& x, const Vec3& nx, const Vec3& y, const Vec3& ny);

// Flatland kernel  cosθx cosθy / (2 r)  between points on segments in the plane (per unit
// length); same conventions as PointKernel3D.
double PointKernel2D(Vec2 x, Vec2 nx, Vec2 y, Vec2 ny);

// The point kernel of an element shape: PointKernel2D on the (x, y) components for flatland
// segments (vertex_count 2), PointKernel3D otherwise.
inline double ElementKernel(int vertex_count, const Vec3& x, const Vec3& nx, const Vec3& y,
                            const Vec3& ny) {
    if (vertex_count == 2) return PointKernel2D({x.x, x.y}, {nx.x, nx.y}, {y.x, y.y}, {ny.x, ny.y});
    return PointKernel3D(x, nx, y, ny);
}

// Unoccluded form factor from the differential area at y (unit normal ny) to polygon q:
//   F = (1/π) ∫_q cosθy cosθx / r² dA_x  taken over the part of q above y's tangent plane,
// with the source treated as two-sided (|cosθx|): it is the projected solid angle of q seen
// from y divided by π, purely a receiver-side geometric quantity. Implementation: clip q to
// the half-space ny·(x − y) >= 0 (Sutherland–Hodgman), then Lambert's contour formula
//   F = (1/2π) |Σ_i γ_i ny·(R_i × R_{i+1}) / |R_i × R_{i+1}||,  R_i = v_i − y,
// γ_i the angle between R_i and R_{i+1}. Returns 0 when y lies in q's plane (edge-on).
//
// Flatland segments (q.count == 2, everything in z = 0): the form factor from a differential
// element at y to the segment is  F = ½ ∫ cosφ dφ = |sin φ_b − sin φ_a| / 2,  φ_a and φ_b
// the angles of the directions to the segment's end points measured from ny (signed, about
// +z), after clipping the segment to y's visible half-plane ny·(x − y) >= 0 (a clipped end
// lies at φ = ±90°). It is the integral of PointKernel2D over the segment. 0 when y lies on
// the segment's line.
double PointToPolygonFormFactor(const Vec3& y, const Vec3& ny, const Polygon& q);

// As PointToPolygonFormFactor but for a one-sided source emitting only on the side its normal
// (Polygon::Normal, from the vertex order) points to: 0 when y is on or behind q's plane.
// This equals the integral of PointKernel3D over q.
double PointToPolygonFormFactorOneSided(const Vec3& y, const Vec3& ny, const Polygon& q);

}  // namespace wavelux
