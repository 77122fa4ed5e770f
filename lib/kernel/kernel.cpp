#include "kernel/kernel.h"
#include "util/math.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace wavelux {

namespace {

// y counts as lying in the source plane when its distance is below this fraction of the
// distance to the source's vertices (Lambert's formula degenerates to 0/0 there).
constexpr double kPlaneEps = 1e-12;

double Dot2(Vec2 a, Vec2 b) {
    return a.x * b.x + a.y * b.y;
}

// A polygon after clipping a quad by one plane has at most 5 vertices (6 if non-convex).
struct ClippedPolygon {
    std::array<Vec3, 8> v;
    int n = 0;
};

// Sutherland–Hodgman against a single plane: keep the part of q with d(x) = n·(x − y) >= 0,
// with vertices relative to y.
ClippedPolygon ClipAbove(const Polygon& q, const Vec3& y, const Vec3& n) {
    ClippedPolygon out;
    for (int i = 0; i < q.count; ++i) {
        const Vec3 a = q.v[i] - y, b = q.v[(i + 1) % q.count] - y;
        const double da = Dot(n, a), db = Dot(n, b);
        if (da >= 0) out.v[out.n++] = a;
        if ((da > 0 && db < 0) || (da < 0 && db > 0)) {
            const double t = da / (da - db);
            out.v[out.n++] = a + (b - a) * t;
        }
    }
    return out;
}

// Signed distance of y from q's plane along q's normal, and whether it is numerically zero.
double PlaneDistance(const Vec3& y, const Polygon& q, bool& in_plane) {
    const Vec3 nq = q.Normal();
    Vec3 mean{};
    for (int i = 0; i < q.count; ++i) mean += q.v[i];
    const double h = Dot(nq, y - mean / double(q.count));
    double scale = 0;
    for (int i = 0; i < q.count; ++i) scale = std::max(scale, Length(q.v[i] - y));
    in_plane = std::abs(h) <= kPlaneEps * scale;
    return h;
}

// Lambert's formula on the clipped polygon (vertices relative to y), unsigned.
double LambertClipped(const ClippedPolygon& c, const Vec3& ny) {
    if (c.n < 3) return 0;
    std::array<Vec3, 8> dir;
    for (int i = 0; i < c.n; ++i) dir[i] = Normalize(c.v[i]);
    double sum = 0;
    for (int i = 0; i < c.n; ++i) {
        const Vec3& a = dir[i];
        const Vec3& b = dir[(i + 1) % c.n];
        const Vec3 axb = Cross(a, b);
        const double s = Length(axb);
        if (s <= 0) continue;  // coincident or opposite directions: edge seen as a point
        // γ = angle between a and b (atan2 is accurate for small and near-π angles); the
        // edge's contribution is γ times the cosine between ny and the edge's great-circle
        // normal (the edge's projection onto the tangent plane, Stokes' theorem).
        const double gamma = std::atan2(s, Dot(a, b));
        sum += gamma * Dot(ny, axb) / s;
    }
    // The sign is the orientation of q as seen from y; the form factor is its magnitude.
    return std::abs(sum) / (2 * kPi);
}

// Flatland: the point-to-segment form factor (kernel.h) with y's visible half-plane applied.
double SegmentFormFactor(const Vec3& y, const Vec3& ny, const Polygon& q) {
    Vec3 a = q.v[0] - y, b = q.v[1] - y;
    a.z = b.z = 0;
    const double da = Dot(ny, a), db = Dot(ny, b);
    if (da <= 0 && db <= 0) return 0;
    // Clip to ny·x >= 0: the clipped end lies on y's tangent line.
    if (da < 0) a = a + (b - a) * (da / (da - db));
    if (db < 0) b = b + (a - b) * (db / (db - da));
    const double la = Length(a), lb = Length(b);
    if (!(la > 0) || !(lb > 0)) return 0;
    const Vec3 t{ny.y, -ny.x, 0};  // ny rotated by −90°: sin φ = t · direction
    return std::abs(Dot(t, a) / la - Dot(t, b) / lb) * 0.5;
}

}  // namespace

double PointKernel3D(const Vec3& x, const Vec3& nx, const Vec3& y, const Vec3& ny) {
    const Vec3 d = y - x;  // from x to y
    const double r2 = Dot(d, d);
    const double cx = Dot(nx, d), cy = -Dot(ny, d);  // cosines times r
    if (cx <= 0 || cy <= 0 || r2 <= 0) return 0;
    return cx * cy / (kPi * r2 * r2);
}

double PointKernel2D(Vec2 x, Vec2 nx, Vec2 y, Vec2 ny) {
    const Vec2 d{y.x - x.x, y.y - x.y};
    const double r2 = Dot2(d, d);
    const double cx = Dot2(nx, d), cy = -Dot2(ny, d);
    if (cx <= 0 || cy <= 0 || r2 <= 0) return 0;
    return cx * cy / (2 * r2 * std::sqrt(r2));
}

double PointToPolygonFormFactor(const Vec3& y, const Vec3& ny, const Polygon& q) {
    bool in_plane = false;
    PlaneDistance(y, q, in_plane);
    if (in_plane) return 0;
    if (q.count == 2) return SegmentFormFactor(y, ny, q);
    return LambertClipped(ClipAbove(q, y, ny), ny);
}

double PointToPolygonFormFactorOneSided(const Vec3& y, const Vec3& ny, const Polygon& q) {
    bool in_plane = false;
    const double h = PlaneDistance(y, q, in_plane);
    if (in_plane || h <= 0) return 0;
    if (q.count == 2) return SegmentFormFactor(y, ny, q);
    return LambertClipped(ClipAbove(q, y, ny), ny);
}

}  // namespace wavelux
