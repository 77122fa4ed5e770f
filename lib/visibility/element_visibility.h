#pragma once
// Visibility between a receiver and a source polygon from shadow rays between stratified,
// jittered points (ALGORITHMS.md §8). Deterministic for a given seed.

#include <cstdint>
#include <span>

#include "geometry/polygon.h"

namespace wavelux {

class Visibility;

// Visible fraction of polygon `source` from the cell of each node of PolygonRule(receiver,
// order) (see SampleRuleCell): about `rays` rays in total, at least one per node, from
// jittered points of the node's cell to stratified jittered points of the source. Writes one
// fraction per node; returns the number of rays cast.
int EstimateCellVisibility(const Visibility& visibility, const Polygon& receiver, int order,
                           const Polygon& source, int rays, std::uint64_t seed,
                           std::span<float> fraction);

}  // namespace wavelux
