#pragma once
// Accurate area-to-area form factors by adaptive quadrature (reference quality; the
// hierarchical solver uses cheaper estimates, and these validate them).
//
//   F_rs = (1/A_r) ∫_r ∫_s cosθr cosθs V / (π r²) dA_s dA_r    (one-sided surfaces)
//
// Without visibility the inner integral over the source is done exactly by Lambert's formula
// (PointToPolygonFormFactorOneSided) and only the receiver is integrated numerically: the
// receiver is first clipped to the front of the source's plane (behind it the integrand is 0,
// and the kink there would fool the error estimate), then integrated by global adaptive
// subdivision (Polygon::Subdivide), Gauss–Legendre at orders 3 and 4 on each piece, always
// refining the piece whose two estimates disagree most. The point form factor is smooth on the
// receiver except near an edge the receiver shares with the source, where its derivative is
// log-singular; the refinement concentrates pieces there.
//
// With a visibility function, kernel × visibility is integrated on both sides by nested adaptive
// quadrature (PointToPolygonFormFactorVisible inside the receiver integral). That is slow (the
// discontinuous visibility converges only like 1/pieces), so rel_tol is raised to at least 1e-4
// on that path and the piece budgets are capped (converged = false when they run out). Meant for
// tests and references.

#include <functional>

#include "geometry/polygon.h"
#include "geometry/vec.h"

namespace wavelux {

// True when the open segment from a (a receiver point) to b (a source point) is unoccluded;
// the callee handles self-intersection epsilons at both ends.
using VisibilityFn = std::function<bool(const Vec3& a, const Vec3& b)>;

struct FormFactorResult {
    double value = 0;       // the form factor
    double error = 0;       // estimated absolute error of value
    long evaluations = 0;   // point form factor (no visibility) or kernel (visibility) evaluations
    bool converged = true;  // false when the piece budget ran out before rel_tol was met
};

// Form factor from `receiver` to `source`, both one-sided (normals from their vertex order):
// 0 when the source faces away or lies behind the receiver. rel_tol is relative to the result
// (with an absolute floor of 1e-14; at least 1e-4 when vis is given).
FormFactorResult AreaFormFactorDetailed(const Polygon& receiver, const Polygon& source,
                                        const VisibilityFn* vis = nullptr, double rel_tol = 1e-6);
double AreaFormFactor(const Polygon& receiver, const Polygon& source,
                      const VisibilityFn* vis = nullptr, double rel_tol = 1e-6);

// Differential-area-to-polygon form factor with visibility, ∫_q PointKernel3D · V dA (q one-sided),
// by adaptive quadrature over the part of q above y's horizon; rel_tol is relative to the
// unoccluded value. Pieces whose samples (Gauss nodes plus corners) disagree about visibility are
// always refined; occluders that slip between all samples of the initial 4×4 pieces can be
// missed. Without visibility use PointToPolygonFormFactorOneSided (exact).
FormFactorResult PointToPolygonFormFactorVisible(const Vec3& y, const Vec3& ny, const Polygon& q,
                                                 const VisibilityFn& vis, double rel_tol = 1e-4);

}  // namespace wavelux
