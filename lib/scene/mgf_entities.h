#pragma once
// The values of MGF's contexts: colours (c), transforms (xf), vertices (v) and materials (m),
// and how they become wavelux quantities.
//
// Colour: MGF colours are CIE 1931 (x, y) chromaticities or spectra. They are converted to
// linear RGB with the Rec. 709 / sRGB primaries but the equal-energy white point E
// (x = y = 1/3) instead of D65: MGF's neutral is equal-energy white ("c" alone is neutral
// grey, x = y = 1/3), so E maps it to neutral RGB (1, 1, 1) with no chromatic adaptation.
// Every colour is scaled to luminance Y = 1, so "rd 0.5" with any colour gives a diffuse
// reflectance whose luminance is 0.5 (for in-gamut colours).
//
// Units: `ed` is diffuse emittance in lm/m²; a Lambertian emitter of exitance M has luminance
// M/π cd/m². wavelux emission is radiance in W/(sr·m²), so the luminance is divided by
// 179 lm/W, the luminous efficacy Radiance uses for equal-energy white:
//     emission = colour × ed / (π × 179).
// Lengths are metres.

#include <array>
#include <cstdint>
#include <vector>

#include "geometry/vec.h"
#include "scene/material.h"
#include "util/error.h"
#include "util/rgb.h"

namespace wavelux::mgf {

using Mat3 = std::array<std::array<double, 3>, 3>;

inline Vec3 Mul(const Mat3& m, const Vec3& v) {
    return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

// ---------------------------------------------------------------------------------------
// Colour

// A colour: CIE XYZ normalized to Y = 1.
struct Color {
    Vec3 xyz{1, 1, 1};  // equal-energy neutral
};

// XYZ at Y = 1 of the chromaticity (x, y); needs y > 0.
Vec3 ChromaticityXyz(double x, double y);
// XYZ of a spectrum sampled at `values.size()` ≥ 2 equally spaced wavelengths from `lo` to
// `hi` > `lo` nm, linear in between and zero outside, over the CIE 1931 2° observer.
Vec3 SampledSpectrumXyz(double lo, double hi, const std::vector<double>& values);
// XYZ (arbitrary scale) of a black body at `kelvin` > 0 (Planck's law).
Vec3 BlackbodyXyz(double kelvin);
// Linear RGB of a colour (Rec. 709 primaries, white point E; see the top of this file).
Rgb ToRgb(const Color& c);

// ---------------------------------------------------------------------------------------
// Transforms: similarity transforms p → s R p + t (R orthogonal, possibly a reflection).

struct Xform {
    Mat3 m{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};  // s R
    Vec3 t{};
    double det = 1;  // sign tells whether the transform mirrors

    Vec3 Point(const Vec3& p) const { return Mul(m, p) + t; }
    Vec3 Dir(const Vec3& d) const { return Mul(m, d); }
};

// `b` applied after `a`.
Xform Then(const Xform& a, const Xform& b);
// Rotation by `degrees` counter-clockwise about axis 0 (x), 1 (y) or 2 (z).
Xform Rotation(int axis, double degrees);

// ---------------------------------------------------------------------------------------
// Vertices and materials

struct Vertex {
    Vec3 p{};
    Vec3 n{};
    bool has_normal = false;
};

struct MgfMaterial {
    double rd = 0, rs = 0, alpha = 0, td = 0, ts = 0, ed = 0;
    Color rd_color, rs_color, ed_color;
    int sides = 2;
    SourceLocation origin;  // where it was defined
    // Bookkeeping: the wavelux material made from the current values (-1 when stale).
    std::int64_t index = -1;
    int version = 0;
};

// The wavelux material of `mm`, without name and origin: diffuse ρ = rd × colour, a Ward lobe
// rs × colour with α = max(alpha, 0.005) when rs > 0, emission ed × colour / (π × 179) and
// two-sided unless `sides 1`. Negative channels become 0 and each channel's diffuse plus
// specular is scaled below 0.999 (the material model needs ρ < 1); `clamped` tells whether
// any value was changed. Transmission and refraction are not modelled.
Material ToMaterial(const MgfMaterial& mm, bool& clamped);

}  // namespace wavelux::mgf
