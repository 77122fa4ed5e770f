#include "geometry/polygon.h"

#include <algorithm>
#include <cmath>

namespace wavelux {

Polygon Polygon::Segment(const Vec3& a, const Vec3& b) {
    Polygon p;
    p.v = {a, b, Vec3{}, Vec3{}};
    p.count = 2;
    return p;
}

Polygon Polygon::Triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    Polygon p;
    p.v = {a, b, c, Vec3{}};
    p.count = 3;
    return p;
}

Polygon Polygon::Quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    Polygon p;
    p.v = {a, b, c, d};
    p.count = 4;
    return p;
}

Vec3 Polygon::AreaVector() const {
    if (count == 2) {
        const Vec3 d = v[1] - v[0];
        return {-d.y, d.x, 0};
    }
    Vec3 n{};
    for (int i = 0; i < count; ++i) n += Cross(v[i], v[(i + 1) % count]);
    return n * 0.5;
}

Vec3 Polygon::Centroid() const {
    if (count == 2) return (v[0] + v[1]) * 0.5;
    if (count == 3) return (v[0] + v[1] + v[2]) / 3.0;
    // Split the quad along v0-v2 and weight the two triangle centroids by area.
    const double a1 = Length(Cross(v[1] - v[0], v[2] - v[0]));
    const double a2 = Length(Cross(v[2] - v[0], v[3] - v[0]));
    const Vec3 c1 = (v[0] + v[1] + v[2]) / 3.0;
    const Vec3 c2 = (v[0] + v[2] + v[3]) / 3.0;
    const double total = a1 + a2;
    if (total <= 0) return (v[0] + v[1] + v[2] + v[3]) * 0.25;
    return (c1 * a1 + c2 * a2) / total;
}

Bounds3 Polygon::Bounds() const {
    Bounds3 b;
    for (int i = 0; i < count; ++i) b.Extend(v[i]);
    return b;
}

double Polygon::Radius() const {
    const Vec3 c = Centroid();
    double r = 0;
    for (int i = 0; i < count; ++i) r = std::max(r, Length(v[i] - c));
    return r;
}

Vec3 Polygon::At(double u, double w) const {
    if (count == 2) return v[0] + (v[1] - v[0]) * u;
    if (count == 3) return v[0] + (v[1] - v[0]) * u + (v[2] - v[0]) * w;
    return v[0] * ((1 - u) * (1 - w)) + v[1] * (u * (1 - w)) + v[2] * (u * w) +
           v[3] * ((1 - u) * w);
}

Vec2 Polygon::ParameterOf(const Vec3& p) const {
    if (count == 2) {
        const Vec3 d = v[1] - v[0];
        const double len2 = Dot(d, d);
        return {len2 > 0 ? std::clamp(Dot(p - v[0], d) / len2, 0.0, 1.0) : 0.0, 0.0};
    }
    if (count == 3) {
        // Barycentric coordinates by least squares in the triangle's plane.
        const Vec3 e1 = v[1] - v[0], e2 = v[2] - v[0], d = p - v[0];
        const double a = Dot(e1, e1), b = Dot(e1, e2), c = Dot(e2, e2);
        const double r1 = Dot(d, e1), r2 = Dot(d, e2);
        const double det = a * c - b * b;
        if (!(std::abs(det) > 0)) return {0, 0};
        double u = (c * r1 - b * r2) / det, w = (a * r2 - b * r1) / det;
        u = std::clamp(u, 0.0, 1.0);
        w = std::clamp(w, 0.0, 1.0);
        if (u + w > 1) {
            const double s = u + w;
            u /= s, w /= s;
        }
        return {u, w};
    }
    // Gauss–Newton on the bilinear map; converges in a few steps for convex quads.
    double u = 0.5, w = 0.5;
    for (int it = 0; it < 12; ++it) {
        const Vec3 r = At(u, w) - p;
        const Vec3 du = (v[1] - v[0]) * (1 - w) + (v[2] - v[3]) * w;
        const Vec3 dw = (v[3] - v[0]) * (1 - u) + (v[2] - v[1]) * u;
        const double a = Dot(du, du), b = Dot(du, dw), c = Dot(dw, dw);
        const double g1 = Dot(du, r), g2 = Dot(dw, r);
        const double det = a * c - b * b;
        if (!(std::abs(det) > 0)) break;
        const double su = (c * g1 - b * g2) / det, sw = (a * g2 - b * g1) / det;
        u -= su;
        w -= sw;
        if (std::abs(su) + std::abs(sw) < 1e-12) break;
    }
    return {std::clamp(u, 0.0, 1.0), std::clamp(w, 0.0, 1.0)};
}

double Polygon::Jacobian(double u, double w) const {
    if (count == 2) return Length(v[1] - v[0]);
    if (count == 3) return Length(Cross(v[1] - v[0], v[2] - v[0]));
    const Vec3 du = (v[1] - v[0]) * (1 - w) + (v[2] - v[3]) * w;
    const Vec3 dw = (v[3] - v[0]) * (1 - u) + (v[2] - v[1]) * u;
    return Length(Cross(du, dw));
}

Vec3 Polygon::Sample(double s, double t) const {
    if (count == 2) return At(s, 0);
    if (count == 3) {
        // Square-root warp for uniform triangle sampling.
        const double su = std::sqrt(s);
        return v[0] * (1 - su) + v[1] * (su * (1 - t)) + v[2] * (su * t);
    }
    // Choose one of the two triangles (v0,v1,v2) and (v0,v2,v3) by area, then sample it.
    const double a1 = Length(Cross(v[1] - v[0], v[2] - v[0]));
    const double a2 = Length(Cross(v[2] - v[0], v[3] - v[0]));
    const double p1 = (a1 + a2) > 0 ? a1 / (a1 + a2) : 0.5;
    const Polygon tri = s < p1 ? Triangle(v[0], v[1], v[2]) : Triangle(v[0], v[2], v[3]);
    const double s2 = s < p1 ? s / p1 : (s - p1) / (1 - p1);
    return tri.Sample(std::min(s2, 0.9999999999), t);
}

std::array<Polygon, 4> Polygon::Subdivide() const {
    if (count == 2) {
        const Vec3 m = (v[0] + v[1]) * 0.5;
        return {Segment(v[0], m), Segment(m, v[1]), Polygon{}, Polygon{}};
    }
    if (count == 3) {
        const Vec3 m01 = (v[0] + v[1]) * 0.5, m12 = (v[1] + v[2]) * 0.5, m20 = (v[2] + v[0]) * 0.5;
        return {Triangle(v[0], m01, m20), Triangle(m01, v[1], m12), Triangle(m20, m12, v[2]),
                Triangle(m12, m20, m01)};
    }
    const Vec3 m01 = (v[0] + v[1]) * 0.5, m12 = (v[1] + v[2]) * 0.5, m23 = (v[2] + v[3]) * 0.5,
               m30 = (v[3] + v[0]) * 0.5;
    const Vec3 c = At(0.5, 0.5);
    return {Quad(v[0], m01, c, m30), Quad(m01, v[1], m12, c), Quad(c, m12, v[2], m23),
            Quad(m30, c, m23, v[3])};
}

double Polygon::NonPlanarity() const {
    if (count <= 3) return 0;
    const Vec3 n = Normal();
    double size = 0, dev = 0;
    for (int i = 0; i < 4; ++i) {
        size = std::max(size, Length(v[i] - v[0]));
        dev = std::max(dev, std::abs(Dot(v[i] - v[0], n)));
    }
    return size > 0 ? dev / size : 0;
}

std::ostream& operator<<(std::ostream& os, const Polygon& p) {
    os << (p.count == 2 ? "segment[" : p.count == 3 ? "triangle[" : "quad[");
    for (int i = 0; i < p.count; ++i) os << (i ? ", " : "") << p.v[i];
    return os << ']';
}

}  // namespace wavelux
