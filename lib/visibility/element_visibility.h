#pragma once
// Visibility between two polygons: the fraction of unoccluded segments between stratified,
// jittered points on both (ALGORITHMS.md §8). Deterministic for a given seed.

#include <cstdint>

#include "geometry/polygon.h"

namespace wavelux {

class Visibility;

// Fraction in [0, 1] of `rays` segments a_k → b_k that are unblocked. Points are stratified
// over each polygon (a √rays × √rays grid, jittered) and paired through a random permutation.
double EstimateVisibility(const Visibility& visibility, const Polygon& a, const Polygon& b,
                          int rays, std::uint64_t seed);

}  // namespace wavelux
