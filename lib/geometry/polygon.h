#pragma once
// A planar triangle or quad, or a flatland segment: the shape of every input surface and every
// element.
//
// Parameterization over [0,1]^2:
//   quad     P(u,v) = bilinear(v0, v1, v2, v3) with v0=(0,0), v1=(1,0), v2=(1,1), v3=(0,1);
//   triangle P(u,v) = v0 + u (v1 - v0) + v (v2 - v0) on the half square u + v <= 1;
//   segment  P(u)   = v0 + u (v1 - v0), u in [0,1] (v is ignored and reported as 0).
// Midpoint subdivision gives four children (quads, triangles) or two (segments) of the same
// kind whose own parameterizations are the parent's restricted to a sub-square, sub-triangle
// or half.
//
// Segments (count 2) are flatland elements: they lie in the z = 0 plane, their "area" is their
// length and their normal is the direction v0 → v1 rotated by +90° about +z, i.e. for
// d = v1 − v0 the unit normal is (−d.y, d.x, 0) / |d| (a segment traversed counter-clockwise
// around a room faces into it, like a counter-clockwise polygon's normal faces its viewer).

#include <array>

#include "geometry/vec.h"

namespace wavelux {

struct Polygon {
    std::array<Vec3, 4> v{};
    int count = 0;  // 2 (flatland segment), 3 or 4

    static Polygon Segment(const Vec3& a, const Vec3& b);
    static Polygon Triangle(const Vec3& a, const Vec3& b, const Vec3& c);
    static Polygon Quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

    bool IsQuad() const { return count == 4; }
    bool IsSegment() const { return count == 2; }
    // Children of midpoint subdivision: 2 for segments, 4 otherwise.
    int ChildCount() const { return count == 2 ? 2 : 4; }
    // Area-weighted (unnormalized) normal: its length is the polygon's area (Newell's method);
    // for a segment (−d.y, d.x, 0) with d = v1 − v0 (length = the segment's length).
    Vec3 AreaVector() const;
    double Area() const { return Length(AreaVector()); }
    Vec3 Normal() const { return Normalize(AreaVector()); }
    Vec3 Centroid() const;  // area centroid
    Bounds3 Bounds() const;
    // Largest distance from the centroid to a vertex.
    double Radius() const;

    // Point at parameter (u,v) (see above); for triangles (u,v) must satisfy u + v <= 1;
    // segments ignore v.
    Vec3 At(double u, double v) const;
    // Inverse of At() for a point on (or near) the polygon's plane: the parameter (u, v)
    // whose image is closest to p, clamped to the parameter domain.
    Vec2 ParameterOf(const Vec3& p) const;
    // Surface-area Jacobian |dP/du x dP/dv| at (u,v); a segment's length |dP/du|.
    double Jacobian(double u, double v) const;
    // Uniformly distributed point on the polygon from two uniform numbers in [0,1) (segments
    // use only s).
    Vec3 Sample(double s, double t) const;

    // The children of midpoint subdivision, in a fixed order (the first ChildCount() entries
    // are used; a segment's entries 2 and 3 are empty polygons with count 0):
    //   quad: (0,0) (1/2,0) (1/2,1/2) (0,1/2) sub-squares;
    //   triangle: the three corner triangles, then the inverted middle one;
    //   segment: [0, 1/2] then [1/2, 1].
    std::array<Polygon, 4> Subdivide() const;

    // Largest distance of any vertex from the plane through v0 with the polygon's normal,
    // relative to the polygon's size; 0 for a planar polygon.
    double NonPlanarity() const;
};

std::ostream& operator<<(std::ostream& os, const Polygon& p);

}  // namespace wavelux
