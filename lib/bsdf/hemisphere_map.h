#pragma once
// Christensen's map between the square and the hemisphere of directions above a surface
// (ALGORITHMS §5), used to parameterise the directional half of the 4D radiance basis, and a
// local shading frame (z = normal) in which all BRDFs of this module are written.
//
// Square point p = (x, y) ∈ [−1, 1]²:
//     ρ = max(|x|, |y|),  φ = atan2(y, x),  θ = (π/2) ρ,
//     ω = (sinθ cosφ, sinθ sinφ, cosθ)  in the local frame.
// Concentric squares of "radius" ρ map to circles of constant polar angle θ; the square's
// boundary is the horizon and its centre the normal. The [0, 1]² form used by the 4D basis is
// u = (x + 1)/2, v = (y + 1)/2.
//
// Inverse: θ = atan2(√(ωx² + ωy²), ωz), ρ = 2θ/π and
//     (x, y) = ρ (cosφ, sinφ) / max(|cosφ|, |sinφ|) = ρ (ωx, ωy) / max(|ωx|, |ωy|).
//
// Solid-angle Jacobian. Write the square in "square polar" coordinates (ρ, φ): the Euclidean
// radius is r = √(x² + y²) = ρ / m(φ) with m(φ) = max(|cosφ|, |sinφ|). Ordinary polar area is
// dx dy = r dr dφ, and along a ray of fixed φ, dr = dρ / m(φ), so
//     dx dy = (ρ / m²) dρ dφ,   i.e.  dρ dφ = (m² / ρ) dx dy = ρ / (x² + y²) dx dy,
// using m² = ρ² / r². On the sphere dω = sinθ dθ dφ = (π/2) sin(πρ/2) dρ dφ, hence
//     dω / (dx dy) = J(x, y) = (π/2) sin(πρ/2) ρ / (x² + y²)
//                            = (π²/4) · sinc(πρ/2) · (ρ / r)²,   sinc t = sin t / t.
// The second form is what the code evaluates: it has no 0/0 near the origin. The factor
// (ρ/r)² = m(φ)² lies in [1/2, 1], so J is bounded everywhere (≤ π²/4) and tends to
// (π²/4) m(φ)² at the origin: a finite limit along every ray, but one that depends on the ray's
// direction (π²/4 along the axes, π²/8 along the diagonals). The single point (0, 0) has no
// area; there we return the φ = 0 limit π²/4, consistent with atan2(0, 0) = 0.
// Check: ∫∫ J dx dy = ∫₀^{2π} ∫₀¹ (π/2) sin(πρ/2) dρ dφ = 2π. On [0, 1]² the Jacobian is
// dω / (du dv) = 4 J(x, y).

#include <string>

#include "geometry/vec.h"

namespace wavelux {

// [−1, 1]² → upper hemisphere (unit vector, z ≥ 0). Inputs outside the square are clamped.
Vec3 SquareToHemisphere(Vec2 p);
// Upper hemisphere → [−1, 1]². `w` need not be normalised; directions below the horizon are
// clamped to it (they land on the square's boundary). The zero vector maps to the centre.
Vec2 HemisphereToSquare(const Vec3& w);
// dω / (dx dy) at p ∈ [−1, 1]² (see the derivation above).
double SquareToHemisphereJacobian(Vec2 p);

// The same map on [0, 1]²: u = (x + 1)/2, v = (y + 1)/2.
Vec3 UnitSquareToHemisphere(Vec2 uv);
Vec2 HemisphereToUnitSquare(const Vec3& w);
// dω / (du dv) = 4 dω / (dx dy).
double UnitSquareToHemisphereJacobian(Vec2 uv);

// A right-handed orthonormal frame (s, t, n): local x = s (the tangent), y = t, z = n.
struct Frame {
    Vec3 s{1, 0, 0}, t{0, 1, 0}, n{0, 0, 1};

    // Any tangent (a continuous choice, Duff et al. 2017); `normal` must be unit length.
    static Frame FromNormal(const Vec3& normal);
    // s is `tangent` projected into the plane of `normal` and normalised; when the tangent is
    // (nearly) parallel to the normal or not finite, falls back to FromNormal.
    static Frame FromNormalTangent(const Vec3& normal, const Vec3& tangent);

    Vec3 ToLocal(const Vec3& v) const { return {Dot(v, s), Dot(v, t), Dot(v, n)}; }
    Vec3 FromLocal(const Vec3& v) const { return s * v.x + t * v.y + n * v.z; }
    std::string ToString() const;
};

}  // namespace wavelux
