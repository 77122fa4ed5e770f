#pragma once
// What a directional grid can carry of a glossy lobe (docs/glossy.md, "Sharp lobes").
//
// Glossy radiance lives on an n × n grid over the hemisphere square (radiance/brdf_table.h);
// the square spans about π radians per side, so a bin is about π/n wide. The grid resolves a
// lobe when a bin is at most half the lobe's width (Brdf::LobeWidth(), a half-width): the lobe
// then covers several bins in every direction. A surface gets the coarsest power-of-two grid
// that resolves its lobe, within [min, max]. A lobe that even the finest grid cannot resolve is
// *sharp*: the solve carries it at the finest grid's resolution, each bin holding the lobe's
// exact share of the reflected power (blurred to the bin width, energy kept), and the final
// gather renders it by tracing the lobe's own directions.

#include <numbers>

namespace wavelux {

// The finest directional grid by default, bins per side (GlossySettings::max_resolution).
inline constexpr int kMaxDirectionalResolution = 32;

// True when an n × n grid resolves a lobe of half-width `lobe_width` (radians).
inline bool GridResolvesLobe(int n, double lobe_width) {
    return std::numbers::pi / n <= 0.5 * lobe_width;
}

// Bins per side for a lobe of half-width `lobe_width`: the smallest power of two n ≥ min_n
// with GridResolvesLobe(n, lobe_width), capped at max_n (min_n, max_n powers of two).
inline int LobeGridResolution(double lobe_width, int min_n, int max_n) {
    int n = min_n;
    while (n < max_n && !GridResolvesLobe(n, lobe_width)) n *= 2;
    return n;
}

// True when no grid up to max_n bins per side resolves the lobe.
inline bool IsSharpLobe(double lobe_width, int max_n) {
    return !GridResolvesLobe(max_n, lobe_width);
}

// The half-width of the narrowest lobe an n × n grid resolves: what a sharp lobe is blurred to.
inline double GridLobeWidth(int n) {
    return 2 * std::numbers::pi / n;
}

}  // namespace wavelux
