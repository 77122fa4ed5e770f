#pragma once
// Pointwise error of a solved radiosity field against a reference: the solution's own
// element expansions (SolutionField::LeafRadiosityAt, not the smoothed display) at stratified
// area-uniform points of every non-emitting surface, compared with a reference function.
// Used by benchmarks and tests that compare bases at matched error.

#include <cstdint>
#include <functional>

#include "geometry/vec.h"
#include "util/rgb.h"

namespace wavelux {

class RadiositySystem;

struct FieldError {
    double relative_l2 = 0;   // sqrt(∫ |B − B_ref|² dA / ∫ |B_ref|² dA), channel-averaged
    double relative_max = 0;  // largest |B − B_ref| / max |B_ref| over the samples
    std::size_t samples = 0;
};

// Reference radiosity at point p = surface(u, v).
using ReferenceField = std::function<Rgb(std::uint32_t surface, double u, double v, const Vec3& p)>;

// About `samples` points in total, spread over the non-emitting surfaces by area
// (at least 16 each), jittered on a grid in each surface's parameter domain.
FieldError CompareField(const RadiositySystem& system, const ReferenceField& reference,
                        std::size_t samples, std::uint64_t seed = 1);

// Reference = another solution of the same scene (its leaf expansions).
FieldError CompareField(const RadiositySystem& system, const RadiositySystem& reference,
                        std::size_t samples, std::uint64_t seed = 1);

}  // namespace wavelux
