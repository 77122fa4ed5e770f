#pragma once
// Linear RGB triple used for reflectance, radiance and radiosity.

#include <algorithm>
#include <cmath>
#include <ostream>

namespace wavelux {

struct Rgb {
    float r = 0, g = 0, b = 0;

    constexpr Rgb() = default;
    constexpr Rgb(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
    constexpr explicit Rgb(float v) : r(v), g(v), b(v) {}

    constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
    constexpr float& operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }
    constexpr Rgb operator+(const Rgb& o) const { return {r + o.r, g + o.g, b + o.b}; }
    constexpr Rgb operator-(const Rgb& o) const { return {r - o.r, g - o.g, b - o.b}; }
    constexpr Rgb operator*(const Rgb& o) const { return {r * o.r, g * o.g, b * o.b}; }
    constexpr Rgb operator*(float s) const { return {r * s, g * s, b * s}; }
    constexpr Rgb operator/(float s) const { return {r / s, g / s, b / s}; }
    constexpr Rgb& operator+=(const Rgb& o) {
        r += o.r;
        g += o.g;
        b += o.b;
        return *this;
    }
    constexpr Rgb& operator*=(float s) {
        r *= s;
        g *= s;
        b *= s;
        return *this;
    }
    constexpr bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }

    float Max() const { return std::max({r, g, b}); }
    float Average() const { return (r + g + b) / 3.0f; }
    // Rec. 709 luminance of linear RGB.
    float Luminance() const { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }
    bool IsBlack() const { return r == 0 && g == 0 && b == 0; }
    bool IsFinite() const { return std::isfinite(r) && std::isfinite(g) && std::isfinite(b); }
};

inline constexpr Rgb operator*(float s, const Rgb& c) {
    return c * s;
}
inline std::ostream& operator<<(std::ostream& os, const Rgb& c) {
    return os << '[' << c.r << ", " << c.g << ", " << c.b << ']';
}

}  // namespace wavelux
