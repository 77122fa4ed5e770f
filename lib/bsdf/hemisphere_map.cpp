#include "bsdf/hemisphere_map.h"
#include "util/math.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wavelux {
namespace {

// sin(t) / t, accurate for small t (Taylor series below 1e-4: error < t⁶/5040 < 1e-25).
double Sinc(double t) {
    if (std::abs(t) < 1e-4) return 1.0 - t * t / 6.0;
    return std::sin(t) / t;
}

}  // namespace

Vec3 SquareToHemisphere(Vec2 p) {
    const double x = std::clamp(p.x, -1.0, 1.0), y = std::clamp(p.y, -1.0, 1.0);
    const double rho = std::max(std::abs(x), std::abs(y));
    const double r = std::hypot(x, y);
    if (r == 0) return {0, 0, 1};
    const double theta = 0.5 * kPi * rho;
    const double sin_theta = std::sin(theta);
    // (cosφ, sinφ) = (x, y) / r: no atan2 round trip needed.
    return {sin_theta * (x / r), sin_theta * (y / r), std::cos(theta)};
}

Vec2 HemisphereToSquare(const Vec3& w) {
    const double m = std::max(std::abs(w.x), std::abs(w.y));
    if (m == 0) return {0, 0};  // the normal (or below it: the zero vector)
    const double r = std::hypot(w.x, w.y);
    const double theta = std::atan2(r, std::max(w.z, 0.0));  // in [0, π/2]
    const double rho = std::min(theta * (2.0 / kPi), 1.0);
    return {rho * (w.x / m), rho * (w.y / m)};
}

double SquareToHemisphereJacobian(Vec2 p) {
    const double x = std::clamp(p.x, -1.0, 1.0), y = std::clamp(p.y, -1.0, 1.0);
    const double rho = std::max(std::abs(x), std::abs(y));
    const double r = std::hypot(x, y);
    constexpr double kOriginLimit = kPi * kPi / 4;  // the φ = 0 limit
    if (r == 0) return kOriginLimit;
    const double q = rho / r;  // m(φ) ∈ [1/√2, 1]
    return kOriginLimit * Sinc(0.5 * kPi * rho) * q * q;
}

Vec3 UnitSquareToHemisphere(Vec2 uv) {
    return SquareToHemisphere({2 * uv.x - 1, 2 * uv.y - 1});
}

Vec2 HemisphereToUnitSquare(const Vec3& w) {
    const Vec2 p = HemisphereToSquare(w);
    return {0.5 * (p.x + 1), 0.5 * (p.y + 1)};
}

double UnitSquareToHemisphereJacobian(Vec2 uv) {
    return 4 * SquareToHemisphereJacobian({2 * uv.x - 1, 2 * uv.y - 1});
}

Frame Frame::FromNormal(const Vec3& normal) {
    Frame f;
    f.n = normal;
    OrthonormalBasis(normal, f.s, f.t);
    return f;
}

Frame Frame::FromNormalTangent(const Vec3& normal, const Vec3& tangent) {
    const Vec3 projected = tangent - normal * Dot(normal, tangent);
    const double len = Length(projected);
    // Relative to |tangent|: below ~1e-6 the projection is dominated by rounding.
    if (!(len > 1e-6 * Length(tangent)) || !IsFinite(projected)) return FromNormal(normal);
    Frame f;
    f.n = normal;
    f.s = projected / len;
    f.t = Cross(normal, f.s);
    return f;
}

std::string Frame::ToString() const {
    return fmt::format("Frame(s=({}, {}, {}), t=({}, {}, {}), n=({}, {}, {}))", s.x, s.y, s.z, t.x,
                       t.y, t.z, n.x, n.y, n.z);
}

}  // namespace wavelux
