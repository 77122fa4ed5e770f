#pragma once
// The sRGB transfer function (IEC 61966-2-1) used to turn linear radiance into display values.

#include <cmath>
#include <cstdint>

namespace wavelux {

// Encodes a linear value in [0, 1] with the exact piecewise sRGB curve.
inline float SrgbEncode(float linear) {
    if (linear <= 0.0031308f) return 12.92f * linear;
    return 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

// Linear value -> 8-bit sRGB code: clamps to [0, 1] (NaN counts as 0), encodes and rounds.
inline uint8_t LinearToSrgb8(float linear) {
    if (!(linear > 0.0f)) return 0;
    if (linear >= 1.0f) return 255;
    return static_cast<uint8_t>(std::lround(SrgbEncode(linear) * 255.0f));
}

}  // namespace wavelux
