#pragma once
// Flatland coupling matrices of the seed chapter §3 (Figures 2–5): the Galerkin matrix of the
// flatland radiosity kernel between two unit segments in a tree-wavelet family's finest scaling
// basis (the "nodal" realization), its standard and non-standard wavelet realizations, and
// thresholding statistics (entries kept, error of the thresholded matrix–vector product);
// docs/flatland.md describes the bases, the quadrature of the entries and the realizations.
//
// Geometry (Configuration); rows index the receiver's functions, columns the source's:
//   parallel       receiver A = (0,0)→(1,0) facing +y, source B = (0,1)→(1,1) facing −y.
//   perpendicular  receiver A = (0,0)→(1,0) facing +y, source B = (0,0)→(0,1) facing +x;
//                  they meet at the origin (row 0, column 0), where the kernel is singular.
// Entries G_ij = ⟨φ_i | K φ_j⟩ with K = cosθx cosθy / (2r) (PointKernel2D); G is symmetric.
// Nodal basis, N = n·M functions per segment for n = 2^L elements of length h = 1/n, all
// L²-orthonormal: haar n boxes; f2 2n boxes of length h/2 (box 2e + c is half c of element e);
// m2/m3 M Legendre polynomials per element. Box–box entries are exact (crossed strings);
// polynomial ones use Gauss–Legendre on subdivided piece pairs, Duffy-split at the corner.
//
// Realizations: standard, the full pyramid on every row, then on every column; nonstandard,
// one level on rows and columns, recursing on the coarse–coarse block. One level is
// TwoScaleFilters::Analyze for haar, m2 and m3; f2 is projected with its primal functions on
// both sides (S = [H0 H1; G0 G1]): congruent, not similar, to the nodal matrix.
//
// Storage. Matrices are dense, row-major, N×N. Transforms run in place: level t pairs blocks
// (of M functions) b = 2k·2^t and b + 2^t, leaving the coarse coefficients in the first and the
// wavelet coefficients in the second (interleaved layout). PyramidLayout() reorders for
// display: standard per axis [φ_0 | ψ_0 | ψ_1,0 ψ_1,1 | …]; non-standard the nested quadrants
// [P G P, P G Q; Q G P, Q G Q] of Figure 5, the recursion in the top-left quadrant.
//
// Library code: throws SettingsError for bad arguments, never prints; long loops take an
// Interrupter (progress per phase, cancellation throws Cancelled).

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/vec.h"
#include "util/interrupter.h"

namespace wavelux::flatland {

enum class Configuration { kParallel, kPerpendicular };
enum class Realization { kNodal, kStandard, kNonStandard };

inline constexpr std::array<Realization, 3> kRealizations = {
    Realization::kNodal, Realization::kStandard, Realization::kNonStandard};

// "parallel" | "perpendicular"; "nodal" | "standard" | "nonstandard". Throw SettingsError.
Configuration ParseConfiguration(std::string_view name);
Realization ParseRealization(std::string_view name);
const char* Name(Configuration c);
const char* Name(Realization r);

struct Segment {
    Vec2 a, b;    // endpoints; the parameter s ∈ [0,1] runs from a to b (arc length)
    Vec2 normal;  // unit normal of the lit side
    Vec2 At(double s) const { return {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)}; }
};
struct Geometry {
    Segment receiver, source;
};
Geometry GeometryOf(Configuration c);

// ∫_a ∫_b K dy dx = L_a F_ab for two facing, unoccluded sub-segments a = a0a1, b = b0b1
// (Hottel's crossed strings): ½ |(|a0b1| + |a1b0|) − (|a0b0| + |a1b1|)|.
double CrossedStrings(Vec2 a0, Vec2 a1, Vec2 b0, Vec2 b1);

// n must be a power of two >= 2 (SettingsError otherwise, naming `what`).
void CheckElementCount(int n, std::string_view what = "n");
// Functions per segment in the nodal basis: n·M.
int NodalSize(std::string_view family, int n);

// The M×M block (row-major, rows = receiver element i's Legendre functions 0..M−1, columns =
// source element j's) of the nodal Legendre Galerkin matrix with n elements, by quadrature
// (docs/flatland.md). M = 1 gives the box entry by quadrature (used to check CrossedStrings).
void LegendreBlock(const Geometry& g, int m, int n, int i, int j, double* block);

// The nodal matrix into a[N·N] (N = NodalSize), rows in parallel.
template <typename T>
void FillNodal(Configuration c, std::string_view family, int n, T* a,
               Interrupter* interrupter = nullptr);

// In-place change of realization of a nodal matrix (forward) and back (inverse); Nodal is the
// identity. Interleaved layout (see above).
template <typename T>
void Transform(Realization r, std::string_view family, int n, T* a,
               Interrupter* interrupter = nullptr);
template <typename T>
void InverseTransform(Realization r, std::string_view family, int n, T* a,
                      Interrupter* interrupter = nullptr);

// Convenience for small n: the realization in double precision, interleaved layout.
std::vector<double> RealizedMatrix(Configuration c, std::string_view family, int n, Realization r,
                                   Interrupter* interrupter = nullptr);
// Reorders a realized matrix (interleaved layout) into the display layout described above.
std::vector<double> PyramidLayout(const std::vector<double>& a, std::string_view family, int n,
                                  Realization r);

// The test radiosity used for the matrix–vector error: a bright smooth spot on a uniform
// emitter, f(t) = 1 + 4 exp(−((t − 0.3)/0.1)²) on the source's parameter t ∈ [0,1].
double TestRadiosity(double t);
// L² projection of f onto the nodal basis (8-point Gauss per box or element).
std::vector<double> ProjectNodal(std::string_view family, int n,
                                 const std::function<double(double)>& f);

// y = A x computed in realization r of A: x (nodal coefficients of the source function) is
// transformed to the realization's coordinates, multiplied by the realized matrix `a`, and
// the result brought back to nodal coefficients (L² coordinates of the receiver function).
template <typename T>
std::vector<double> ApplyRealized(Realization r, std::string_view family, int n, const T* a,
                                  const std::vector<double>& x);

struct ThresholdCount {
    double eps = 0;
    std::uint64_t kept = 0;   // entries with |a| > eps · max|a|
    double matvec_error = 0;  // ‖(A − A_eps) x‖ / ‖A x‖, both in nodal (L²) coordinates
};
struct RealizationSparsity {
    Realization realization = Realization::kNodal;
    double max_abs = 0;
    std::vector<ThresholdCount> thresholds;  // in the order of `eps`
};

// Counts and product errors of the realized matrix `a` (realization r) for every eps,
// relative to its largest |entry|, with test vector x (nodal coefficients). One pass.
template <typename T>
RealizationSparsity Threshold(Realization r, std::string_view family, int n, const T* a,
                              std::span<const double> eps, const std::vector<double>& x,
                              Interrupter* interrupter = nullptr);

// The sparsity study for one n: the nodal matrix in float storage (N² · 4 bytes, the only
// large allocation), thresholded as nodal, transformed to standard, refilled and transformed
// to non-standard; x = ProjectNodal(TestRadiosity).
struct SparsityRow {
    int n = 0;
    int size = 0;  // N
    std::uint64_t entries = 0;
    std::array<RealizationSparsity, 3> realizations;  // kRealizations order
    double seconds = 0;
};
SparsityRow MeasureSparsity(Configuration c, std::string_view family, int n,
                            std::span<const double> eps, Interrupter* interrupter = nullptr);

// Least-squares slope of log y against log x (points with y <= 0 are skipped; 0 if fewer than
// two remain): the exponent p of y ≈ C x^p.
double GrowthExponent(std::span<const double> x, std::span<const double> y);

}  // namespace wavelux::flatland
