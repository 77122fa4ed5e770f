#pragma once
// Small fixed-size vectors and bounding boxes. Geometry is computed in double precision;
// Vec3f is the compact storage type for hot arrays.

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>

namespace wavelux {

template <typename T>
struct Vec3T {
    T x = 0, y = 0, z = 0;

    constexpr Vec3T() = default;
    constexpr Vec3T(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
    template <typename U>
    constexpr explicit Vec3T(const Vec3T<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

    constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

    constexpr Vec3T operator+(const Vec3T& o) const { return {x + o.x, y + o.y, z + o.z}; }
    constexpr Vec3T operator-(const Vec3T& o) const { return {x - o.x, y - o.y, z - o.z}; }
    constexpr Vec3T operator-() const { return {-x, -y, -z}; }
    constexpr Vec3T operator*(T s) const { return {x * s, y * s, z * s}; }
    constexpr Vec3T operator/(T s) const { return {x / s, y / s, z / s}; }
    constexpr Vec3T& operator+=(const Vec3T& o) {
        x += o.x;
        y += o.y;
        z += o.z;
        return *this;
    }
    constexpr Vec3T& operator-=(const Vec3T& o) {
        x -= o.x;
        y -= o.y;
        z -= o.z;
        return *this;
    }
    constexpr Vec3T& operator*=(T s) {
        x *= s;
        y *= s;
        z *= s;
        return *this;
    }
    constexpr bool operator==(const Vec3T& o) const { return x == o.x && y == o.y && z == o.z; }
};

template <typename T>
constexpr Vec3T<T> operator*(T s, const Vec3T<T>& v) {
    return v * s;
}
template <typename T>
constexpr T Dot(const Vec3T<T>& a, const Vec3T<T>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr Vec3T<T> Cross(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
inline T Length(const Vec3T<T>& v) {
    return std::sqrt(Dot(v, v));
}
template <typename T>
constexpr T LengthSquared(const Vec3T<T>& v) {
    return Dot(v, v);
}
template <typename T>
inline Vec3T<T> Normalize(const Vec3T<T>& v) {
    const T l = Length(v);
    return l > 0 ? v / l : v;
}
template <typename T>
constexpr Vec3T<T> Min(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
template <typename T>
constexpr Vec3T<T> Max(const Vec3T<T>& a, const Vec3T<T>& b) {
    return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
template <typename T>
inline bool IsFinite(const Vec3T<T>& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
template <typename T>
inline T MaxComponent(const Vec3T<T>& v) {
    return std::max({v.x, v.y, v.z});
}
template <typename T>
std::ostream& operator<<(std::ostream& os, const Vec3T<T>& v) {
    return os << '(' << v.x << ", " << v.y << ", " << v.z << ')';
}

using Vec3 = Vec3T<double>;
using Vec3f = Vec3T<float>;

struct Vec2 {
    double x = 0, y = 0;
};

// Axis-aligned bounding box; empty when lo > hi.
struct Bounds3 {
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity()};
    Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
            -std::numeric_limits<double>::infinity()};

    bool Empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void Extend(const Vec3& p) {
        lo = Min(lo, p);
        hi = Max(hi, p);
    }
    void Extend(const Bounds3& b) {
        lo = Min(lo, b.lo);
        hi = Max(hi, b.hi);
    }
    Vec3 Center() const { return (lo + hi) * 0.5; }
    Vec3 Diagonal() const { return Empty() ? Vec3{} : hi - lo; }
    double Volume() const {
        const Vec3 d = Diagonal();
        return d.x * d.y * d.z;
    }
};

// An orthonormal frame around a unit normal (Duff et al. 2017 branchless construction).
inline void OrthonormalBasis(const Vec3& n, Vec3& t, Vec3& b) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double bb = n.x * n.y * a;
    t = {1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x};
    b = {bb, sign + n.y * n.y * a, -n.y};
}

}  // namespace wavelux
