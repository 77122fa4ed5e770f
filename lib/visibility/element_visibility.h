#pragma once
// Visibility between two polygons: the fraction of unoccluded segments between stratified,
// jittered points on both (ALGORITHMS.md §8). Deterministic for a given seed.

#include <cstdint>
#include <span>

#include "geometry/polygon.h"

namespace wavelux {

class Visibility;

// Fraction in [0, 1] of `rays` segments a_k → b_k that are unblocked. Points are stratified
// over each polygon (a √rays × √rays grid, jittered) and paired through a random permutation.
double EstimateVisibility(const Visibility& visibility, const Polygon& a, const Polygon& b,
                          int rays, std::uint64_t seed);

// Visible fraction of polygon `source` from the cell of each node of PolygonRule(receiver,
// order) (see SampleRuleCell): about `rays` rays in total, at least one per node, from
// jittered points of the node's cell to stratified jittered points of the source. Writes one
// fraction per node; returns the number of rays cast.
int EstimateCellVisibility(const Visibility& visibility, const Polygon& receiver, int order,
                           const Polygon& source, int rays, std::uint64_t seed,
                           std::span<float> fraction);

}  // namespace wavelux
