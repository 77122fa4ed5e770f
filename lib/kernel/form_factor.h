#pragma once
// Accurate area-to-area form factors by adaptive quadrature (reference quality; the
// hierarchical solver uses cheaper estimates, and these validate them).
//
//   F_rs = (1/A_r) ∫_r ∫_s cosθr cosθs V / (π r²) dA_s dA_r    (one-sided surfaces)
//
// Without visibility the inner integral over the source is done exactly by Lambert's formula
// (PointToPolygonFormFactorOneSided) and only the receiver is integrated numerically: global
// adaptive subdivision (Polygon::Subdivide) of the receiver, Gauss–Legendre on each piece at two
// orders, always refining the piece whose two estimates disagree most. The point form factor is
// smooth on the receiver except near an edge the receiver shares with the source, where its
// derivative is log-singular; the adaptive refinement concentrates pieces there. Typical accuracy:
// separated surfaces ~1e-8 relative, touching ones ~1e-6 relative at the default tolerance.
//
// With a visibility function the kernel times visibility is integrated on both sides with nested
// adaptive quadrature: slow (the discontinuous visibility converges only like 1/pieces) and
// meant for tests and references with occluders.

#include <functional>

#include "geometry/polygon.h"
#include "geometry/vec.h"

namespace wavelux {

// True when the open segment from a (a receiver point) to b (a source point) is unoccluded.
using VisibilityFn = std::function<bool(const Vec3& a, const Vec3& b)>;

struct FormFactorResult {
    double value = 0;       // the form factor
    double error = 0;       // estimated absolute error of value
    long evaluations = 0;   // point form factor (no visibility) or kernel (visibility) evaluations
    bool converged = true;  // false when the piece budget ran out before rel_tol was met
};

// Form factor from `receiver` to `source`, both one-sided (normals from their vertex order).
// rel_tol is relative to the result (an absolute floor of 1e-14 applies).
FormFactorResult AreaFormFactorDetailed(const Polygon& receiver, const Polygon& source,
                                        const VisibilityFn* vis = nullptr, double rel_tol = 1e-6);
double AreaFormFactor(const Polygon& receiver, const Polygon& source,
                      const VisibilityFn* vis = nullptr, double rel_tol = 1e-6);

// Differential-area-to-polygon form factor with visibility: ∫_q PointKernel3D · V dA, by
// adaptive quadrature over q (rel_tol relative to the unoccluded value). Without visibility use
// PointToPolygonFormFactorOneSided (exact).
FormFactorResult PointToPolygonFormFactorVisible(const Vec3& y, const Vec3& ny, const Polygon& q,
                                                 const VisibilityFn& vis, double rel_tol = 1e-4);

}  // namespace wavelux
